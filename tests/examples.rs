//! The robot files in examples/: the presets' files equal the presets; the project's own designs
//! load, have finite inverse kinematics and are wrench-feasible at home.

use std::path::{Path, PathBuf};

use cdpr::presets::{self, Design};
use cdpr::{CableModel, Motion, Robot};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn presets() -> Vec<(&'static str, Robot)> {
    vec![
        (
            "seed_planar_conventional.toml",
            presets::seed_planar(Design::Conventional),
        ),
        ("seed_planar_reflective.toml", presets::seed_planar(Design::Reflective)),
        (
            "seed_spatial_conventional.toml",
            presets::seed_spatial(Design::Conventional),
        ),
        (
            "seed_spatial_reflective.toml",
            presets::seed_spatial(Design::Reflective),
        ),
        ("example_6dof.toml", presets::example_6dof()),
        ("example_6dof.json", presets::example_6dof()),
    ]
}

const OWN_DESIGNS: [(&str, Motion); 2] = [("planar_1r2t.toml", Motion::R1T2), ("suspended_3t.toml", Motion::T3)];

#[test]
fn preset_files_equal_the_presets() {
    for (file, preset) in presets() {
        let robot = Robot::from_file(examples().join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(robot, preset, "{file}");
        assert_eq!(robot.name(), preset.name());
    }
}

#[test]
fn own_designs_load_and_hold_their_weight_at_home() {
    for (file, motion) in OWN_DESIGNS {
        let robot = Robot::from_file(examples().join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(robot.motion(), motion, "{file}");
        let home = robot.home().expect("a home pose").to_vec();
        let mut data = robot.data();
        for model in [CableModel::Point, CableModel::Pulley] {
            robot.inverse_kinematics_mut(&home, model, &mut data).unwrap();
            assert!(
                data.lengths().iter().all(|l| l.is_finite() && *l > 0.0),
                "{file}: {:?}",
                data.lengths()
            );
            assert!(
                robot.wrench_feasible_mut(&home, model, None, &mut data).unwrap(),
                "{file} {model:?}: not wrench-feasible at home"
            );
        }
    }
}

/// Obstacle files (cdpr.interference), not robot files.
const OBSTACLE_FILES: [&str; 1] = ["room.toml"];

/// The interference example's room: a floor (box), a column (cylinder) and a table read from
/// the STL file beside it.
#[test]
fn the_room_loads_its_obstacles_and_the_table_mesh() {
    use cdpr::interference::{files::obstacles_from_file, ShapeKind};
    let room = obstacles_from_file(examples().join(OBSTACLE_FILES[0])).unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<&str> = room
        .iter()
        .map(|o| match o.kind() {
            ShapeKind::Box { .. } => "box",
            ShapeKind::Cylinder { .. } => "cylinder",
            ShapeKind::Mesh(_) => "mesh",
            _ => "other",
        })
        .collect();
    assert_eq!(kinds, ["box", "cylinder", "mesh"]);
}

#[test]
fn every_example_file_is_checked() {
    let mut checked: Vec<String> = presets().iter().map(|(f, _)| f.to_string()).collect();
    checked.extend(OWN_DESIGNS.iter().map(|(f, _)| f.to_string()));
    checked.extend(OBSTACLE_FILES.iter().map(|f| f.to_string()));
    for entry in std::fs::read_dir(examples()).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        // Sweep specs are not robot files; tests/test_design.py runs them.
        if (name.ends_with(".toml") || name.ends_with(".json")) && !name.contains("sweep") {
            assert!(checked.contains(&name), "examples/{name} has no test");
        }
    }
}

#[test]
fn preset_options_as_in_python() {
    use cdpr::{PlatformPulleys, Sense};
    use nalgebra::Vector3;
    // Defaults reproduce the plain presets.
    assert_eq!(
        presets::seed_planar_with(Design::Reflective, 0.030, [Sense::Cw, Sense::Ccw]).unwrap(),
        presets::seed_planar(Design::Reflective)
    );
    assert_eq!(
        presets::seed_spatial_with(Design::Reflective, 0.030, Vector3::z(), Motion::R1T3).unwrap(),
        presets::seed_spatial(Design::Reflective)
    );
    // Crossed winding and another radius reach the platform pulleys only.
    let crossed = presets::seed_planar_with(Design::Reflective, 0.02, [Sense::Ccw, Sense::Cw]).unwrap();
    assert_eq!(
        crossed.platform_pulleys(),
        Some(&PlatformPulleys::Fixed {
            radius: vec![0.02; 2],
            sense: vec![Sense::Ccw, Sense::Cw],
            end_angle: vec![-std::f64::consts::FRAC_PI_2; 2],
        })
    );
    assert_eq!(
        crossed.frame_pulleys(),
        presets::seed_planar(Design::Reflective).frame_pulleys()
    );
    let six = presets::seed_spatial_with(Design::Conventional, 0.03, Vector3::z(), Motion::R3T3).unwrap();
    assert_eq!(six.motion(), Motion::R3T3);
    assert_eq!(six.home(), Some(&presets::SPATIAL_HOME_6[..]));
    let tilted = Vector3::new(0.0, 0.6, 0.8);
    match presets::seed_spatial_with(Design::Reflective, 0.03, tilted, Motion::R1T3)
        .unwrap()
        .platform_pulleys()
    {
        Some(PlatformPulleys::Swivel { axis, .. }) => assert_eq!(axis, &vec![tilted; 8]),
        other => panic!("{other:?}"),
    }
    // Bad options are errors, named as for any robot.
    assert!(
        presets::seed_spatial_with(Design::Reflective, 0.03, Vector3::z(), Motion::T3)
            .unwrap_err()
            .to_string()
            .starts_with("motion:")
    );
    assert_eq!(
        presets::seed_planar_with(Design::Reflective, -0.01, [Sense::Cw, Sense::Ccw])
            .unwrap_err()
            .to_string(),
        "platform_pulleys.radius[0]: must be finite and > 0, got -0.01"
    );
    assert!(
        presets::seed_spatial_with(Design::Reflective, 0.03, Vector3::new(0.0, 0.0, 2.0), Motion::R1T3)
            .unwrap_err()
            .to_string()
            .starts_with("platform_pulleys.axis[0]: must be a finite unit vector")
    );
    // Names and homes.
    for (robot, name, home) in [
        (
            presets::seed_planar(Design::Conventional),
            "seed_planar_conventional",
            &presets::PLANAR_HOME[..],
        ),
        (
            presets::seed_spatial(Design::Reflective),
            "seed_spatial_reflective",
            &presets::SPATIAL_HOME[..],
        ),
        (presets::example_6dof(), "example_6dof", &presets::EXAMPLE_6DOF_HOME[..]),
    ] {
        assert_eq!(robot.name(), Some(name));
        assert_eq!(robot.home(), Some(home));
    }
}
