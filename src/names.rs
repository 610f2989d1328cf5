//! `named_enum!`: an enum whose variants each have one name, with `ALL`, `from_name` and `name`.

/// Declares the enum and its name table: `ALL` (declaration order), `from_name` and `name`.
/// `from_name` matches exactly, or ASCII case-insensitively after a leading `ignore_ascii_case;`.
macro_rules! named_enum {
    (ignore_ascii_case; $($body:tt)*) => {
        $crate::names::named_enum!(@define ignore_ascii_case, $($body)*);
    };
    (@equal exact, $a:expr, $b:expr) => {
        $a == $b
    };
    (@equal ignore_ascii_case, $a:expr, $b:expr) => {
        $a.eq_ignore_ascii_case($b)
    };
    (
        @define $case:ident,
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$variant_meta:meta])* $variant:ident => $text:literal, )+
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$variant_meta])* $variant, )+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($text),+].len()] = [$($name::$variant),+];

            /// The variant of this name, if any.
            pub fn from_name(name: &str) -> Option<$name> {
                $name::ALL
                    .into_iter()
                    .find(|variant| $crate::names::named_enum!(@equal $case, variant.name(), name))
            }

            /// Its name.
            pub fn name(self) -> &'static str {
                match self {
                    $( $name::$variant => $text, )+
                }
            }
        }
    };
    ($($body:tt)*) => {
        $crate::names::named_enum!(@define exact, $($body)*);
    };
}

pub(crate) use named_enum;
