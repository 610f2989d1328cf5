//! The enum name tables: every variant's name parses back to it, and the spellings are the
//! documented ones.

use cdpr::calibration::Loss;
use cdpr::presets::Design;
use cdpr::signals::DriveMode;
use cdpr::tensions::Method;
use cdpr::trajectory::Plane;
use cdpr::workspace::Feasibility;
use cdpr::{CableKind, CableModel, Motion, Sense};

macro_rules! round_trip {
    ($enum:ty, $names:expr) => {{
        let names: Vec<&str> = <$enum>::ALL.iter().map(|v| v.name()).collect();
        assert_eq!(names, $names);
        for v in <$enum>::ALL {
            assert_eq!(<$enum>::from_name(v.name()), Some(v));
        }
        assert_eq!(<$enum>::from_name(""), None);
        assert_eq!(<$enum>::from_name(&names[0].to_uppercase().repeat(2)), None);
    }};
}

#[test]
fn every_name_parses_back_to_its_variant() {
    round_trip!(Sense, ["cw", "ccw"]);
    round_trip!(Motion, ["2T", "1R2T", "3T", "1R3T", "3R3T"]);
    round_trip!(CableModel, ["point", "pulley"]);
    round_trip!(CableKind, ["rigid", "elastic", "sagging"]);
    round_trip!(DriveMode, ["tension", "torque", "position", "velocity"]);
    round_trip!(Method, ["exact", "closed_form", "improved_closed_form", "centroid"]);
    round_trip!(Feasibility, ["feasible", "infeasible", "no_geometry", "solver_failed"]);
    round_trip!(Design, ["conventional", "reflective"]);
    round_trip!(Loss, ["linear", "huber", "soft_l1"]);
    round_trip!(Plane, ["xy", "xz", "yz"]);
}

#[test]
fn only_plane_names_ignore_ascii_case() {
    assert_eq!(Plane::from_name("Xz"), Some(Plane::XZ));
    assert_eq!(Sense::from_name("CW"), None);
    assert_eq!(Method::from_name("Exact"), None);
}
