//! `scratch!`: a struct of preallocated scratch buffers and the `new` that sizes them.

/// Declares the struct and its `new(sizes…)`. Each field line names fields of one type and the
/// expression, in the sizes, that makes each of them:
///
/// ```ignore
/// scratch! {
///     pub struct Workspace;
///     pub fn new(max_n);
///     max_n: usize = max_n;
///     lo, hi: Vec<f64> = vec![0.0; max_n];
/// }
/// ```
macro_rules! scratch {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident;
        $(#[$new_meta:meta])*
        $new_vis:vis fn new($($size:ident),*);
        $( $($field:ident),+ : $ty:ty = $init:expr; )*
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $( $field: $ty, )+ )*
        }

        impl $name {
            $(#[$new_meta])*
            $new_vis fn new($($size: usize),*) -> Self {
                Self { $( $( $field: $init, )+ )* }
            }
        }
    };
}

pub(crate) use scratch;
