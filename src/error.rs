//! Error type of the core. Per-pose errors carry only numbers and static text, so
//! building one never allocates.

use crate::tensions::TensionError;
use crate::trajectory::TrajectoryError;

/// Every error of the core; [`CdprError::kind`] says which kind of failure it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CdprError {
    /// Invalid robot description or argument, found by validation (may allocate).
    #[error("{argument}: {reason}")]
    InvalidArgument { argument: &'static str, reason: String },
    /// A vector or array has the wrong length.
    #[error("{argument}: expected length {expected}, got {got}")]
    WrongLength {
        argument: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{argument}: contains NaN or inf")]
    NonFinite { argument: &'static str },
    /// One entry (a cable's, or a coordinate's) of an argument is invalid: `argument[index]`.
    #[error("{argument}[{index}]: {reason}")]
    InvalidEntry {
        argument: &'static str,
        index: usize,
        reason: String,
    },
    /// A robot file or description is invalid. `field` is a dotted path with indices, such as
    /// `frame_pulleys.radius[3]` (empty for a syntax error); `file` is the file's path, if any.
    #[error("{}", file_message(file.as_deref(), field, reason))]
    File {
        file: Option<String>,
        field: String,
        reason: String,
    },
    #[error("cable {cable}: zero length (the platform anchor coincides with the frame anchor)")]
    ZeroLengthCable { cable: usize },
    /// The pose is finite but so far away that the cable geometry overflows (e.g. 1e300 m).
    #[error("cable {cable}: the cable geometry is not finite at this pose (coordinates too large)")]
    NonFiniteGeometry { cable: usize },
    #[error("cable {cable}: {source}")]
    Pulley { cable: usize, source: PulleyError },
    #[error("winch_radius: the robot has no winch radius, so actuator angles are undefined")]
    NoWinchRadius,
    #[error("forward kinematics: no starting pose where the cable geometry is defined; pass guess=")]
    FkNoStart,
    /// An allocation failed: the input needs more memory than there is (Python: `MemoryError`).
    #[error("{what}: cannot allocate {bytes} bytes")]
    OutOfMemory { what: &'static str, bytes: usize },
    #[error("tensions: {0}")]
    Tension(#[from] TensionError),
    #[error("trajectory: {0}")]
    Trajectory(#[from] TrajectoryError),
}

/// What kind of failure an error is. The one partition of [`CdprError`]: the bindings raise a
/// Python exception by it, and the workspace test ([`crate::workspace::Feasibility`]) reads an
/// outcome from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// Invalid input: a robot description, a file, an argument (Python: `InvalidInputError`, a
    /// `ValueError`).
    InvalidInput,
    /// The cable geometry is undefined at the pose: a cable through its anchor or inside its
    /// pulley, or a pose so far away that it overflows (Python: `GeometryError`).
    Geometry,
    /// An iterative solver did not converge (Python: `ConvergenceError`).
    Convergence,
    /// An allocation failed (Python: `MemoryError`).
    Memory,
}

impl CdprError {
    /// Which kind of failure this is (see [`ErrorKind`]).
    pub fn kind(&self) -> ErrorKind {
        match self {
            CdprError::Pulley {
                source: PulleyError::NotConverged { .. },
                ..
            }
            | CdprError::FkNoStart => ErrorKind::Convergence,
            CdprError::ZeroLengthCable { .. } | CdprError::Pulley { .. } | CdprError::NonFiniteGeometry { .. } => {
                ErrorKind::Geometry
            }
            CdprError::OutOfMemory { .. } => ErrorKind::Memory,
            _ => ErrorKind::InvalidInput,
        }
    }

    pub(crate) fn invalid(argument: &'static str, reason: impl Into<String>) -> Self {
        CdprError::InvalidArgument {
            argument,
            reason: reason.into(),
        }
    }

    pub(crate) fn entry(argument: &'static str, index: usize, reason: impl Into<String>) -> Self {
        CdprError::InvalidEntry {
            argument,
            index,
            reason: reason.into(),
        }
    }
}

fn file_message(file: Option<&str>, field: &str, reason: &str) -> String {
    let mut message = String::new();
    if let Some(file) = file {
        message.push_str(file);
        message.push_str(": ");
    }
    if !field.is_empty() {
        message.push_str(field);
        message.push_str(": ");
    }
    message.push_str(reason);
    message
}

/// Why the real geometry of one cable over its pulleys is undefined or was not found.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum PulleyError {
    /// The platform point / the other pulley lies inside or on the pulley circle (no tangent).
    #[error("no tangent: distance {distance} m is not larger than the effective radius {radius} m")]
    InsidePulley { distance: f64, radius: f64 },
    /// The platform point lies on the frame swivel axis, a planar point is not in the x-y plane, …
    #[error("degenerate pulley geometry: {0}")]
    Degenerate(&'static str),
    /// The iterative solve for non-parallel swivel axes did not converge.
    #[error("swivel pulley solve did not converge after {iterations} iterations (residual {residual:e} m)")]
    NotConverged { iterations: usize, residual: f64 },
    /// Non-finite or non-positive radius, non-unit axis, unsupported combination, …
    #[error("invalid pulley input: {0}")]
    InvalidInput(&'static str),
}

/// The core's result type.
pub type Result<T> = std::result::Result<T, CdprError>;

/// Checks a slice's length.
pub(crate) fn check_length(argument: &'static str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(CdprError::WrongLength {
            argument,
            expected,
            got: values.len(),
        })
    }
}

/// Checks a slice's length and that every entry is finite.
pub(crate) fn check_vector(argument: &'static str, values: &[f64], expected: usize) -> Result<()> {
    check_length(argument, values, expected)?;
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CdprError::NonFinite { argument })
    }
}

/// Checks that a row-major batch of `width`-long rows has a whole number of rows.
pub(crate) fn check_rows(argument: &'static str, values: &[f64], width: usize) -> Result<()> {
    if width > 0 && values.len().is_multiple_of(width) {
        Ok(())
    } else {
        Err(CdprError::invalid(
            argument,
            format!(
                "length {} is not a multiple of {width} (rows of the pose width)",
                values.len()
            ),
        ))
    }
}

/// Checks that a computed result is finite: finite inputs large enough to overflow give an
/// error that names the result, never a silent inf or NaN.
pub(crate) fn check_result(argument: &'static str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CdprError::invalid(
            argument,
            "the result is not finite (the inputs are too large: it overflows)",
        ))
    }
}

/// `vec![value; n]`, or [`CdprError::OutOfMemory`] naming `what` when the memory is not
/// there (a batch result too large for the machine must not abort the process).
pub fn try_filled<T: Clone>(what: &'static str, value: T, n: usize) -> Result<Vec<T>> {
    let bytes = n.saturating_mul(std::mem::size_of::<T>());
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| CdprError::OutOfMemory { what, bytes })?;
    v.resize(n, value);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulley_non_convergence_is_a_convergence_error() {
        let not_converged = CdprError::Pulley {
            cable: 2,
            source: PulleyError::NotConverged {
                iterations: 50,
                residual: 1e-3,
            },
        };
        assert_eq!(not_converged.kind(), ErrorKind::Convergence);
        let inside = CdprError::Pulley {
            cable: 0,
            source: PulleyError::InsidePulley {
                distance: 0.01,
                radius: 0.03,
            },
        };
        assert_eq!(inside.kind(), ErrorKind::Geometry);
        assert_eq!(CdprError::NonFiniteGeometry { cable: 1 }.kind(), ErrorKind::Geometry);
        assert_eq!(CdprError::ZeroLengthCable { cable: 1 }.kind(), ErrorKind::Geometry);
        assert_eq!(CdprError::FkNoStart.kind(), ErrorKind::Convergence);
        assert_eq!(
            CdprError::NonFinite { argument: "pose" }.kind(),
            ErrorKind::InvalidInput
        );
    }
}
