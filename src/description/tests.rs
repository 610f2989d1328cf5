//! Robot files: exact round trips (proptest over random robots of every motion), the defaults,
//! inf in both formats, and one test per kind of bad file.

use super::*;
use crate::presets::{self, Design};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Random robots

use crate::splitmix::SplitMix64 as Rng;

/// What these tests draw besides the generator's own numbers.
trait Draws {
    /// A full-precision number of any sign and a scale from 1e-12 to 1e12, sometimes ±0.
    fn any(&mut self) -> f64;
    fn positive(&mut self) -> f64;
    fn unit_vector(&mut self) -> Vector3<f64>;
}

impl Draws for Rng {
    fn any(&mut self) -> f64 {
        match self.below(12) {
            0 => 0.0,
            1 => -0.0,
            _ => self.uniform(-1.0, 1.0) * 10f64.powi(self.below(25) as i32 - 12),
        }
    }
    fn positive(&mut self) -> f64 {
        self.uniform(0.5, 1.5) * 10f64.powi(self.below(13) as i32 - 6)
    }
    fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.1 {
                return v / n;
            }
        }
    }
}

fn random_robot(motion: Motion, seed: u64) -> Robot {
    let mut rng = Rng(seed);
    let n = motion.dof() + rng.below(4);
    let planar = motion.is_planar();
    let point = |rng: &mut Rng| Vector3::new(rng.any(), rng.any(), if planar { 0.0 } else { rng.any() });
    let frame: Vec<_> = (0..n).map(|_| point(&mut rng)).collect();
    let platform: Vec<_> = (0..n).map(|_| point(&mut rng)).collect();
    let mut spec = RobotSpec::point(motion, frame, platform);
    let names = [
        "",
        "a robot",
        "quote \" and \\ backslash",
        "line\nbreak",
        "[1, 2] = [[x]]",
        "αβγ",
    ];
    spec.name = (rng.below(4) > 0).then(|| names[rng.below(names.len())].to_string());
    spec.mass = rng.positive();
    let a = nalgebra::Matrix3::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    spec.inertia = match rng.below(3) {
        0 => Matrix3::zeros(),
        _ => (a * a.transpose() + Matrix3::identity()) * rng.positive(),
    };
    spec.centre_of_mass = point(&mut rng);
    spec.gravity = rng.any();
    spec.t_min = (0..n).map(|_| rng.uniform(0.0, 10.0)).collect();
    spec.t_max = spec
        .t_min
        .iter()
        .map(|&lo| {
            if rng.below(3) == 0 {
                f64::INFINITY
            } else {
                lo + rng.positive()
            }
        })
        .collect();
    spec.winch_radius = (rng.below(2) == 0).then(|| rng.positive());
    spec.home = (rng.below(2) == 0).then(|| (0..motion.dof()).map(|_| rng.any()).collect());
    let radius = |rng: &mut Rng| (0..n).map(|_| rng.positive()).collect::<Vec<_>>();
    let sense = |rng: &mut Rng| {
        (0..n)
            .map(|_| if rng.below(2) == 0 { Sense::Cw } else { Sense::Ccw })
            .collect::<Vec<_>>()
    };
    if rng.below(3) > 0 {
        if planar {
            spec.frame_pulleys = Some(FramePulleys::Fixed {
                radius: radius(&mut rng),
                sense: sense(&mut rng),
            });
            if rng.below(2) == 0 {
                spec.platform_pulleys = Some(PlatformPulleys::Fixed {
                    radius: radius(&mut rng),
                    sense: sense(&mut rng),
                    end_angle: (0..n).map(|_| rng.any()).collect(),
                });
            }
        } else {
            spec.frame_pulleys = Some(FramePulleys::Swivel {
                radius: radius(&mut rng),
                axis: (0..n).map(|_| rng.unit_vector()).collect(),
            });
            if rng.below(2) == 0 {
                spec.platform_pulleys = Some(PlatformPulleys::Swivel {
                    radius: radius(&mut rng),
                    axis: (0..n).map(|_| rng.unit_vector()).collect(),
                });
            }
        }
    }
    Robot::new(spec).expect("random robots are valid")
}

/// Every number of the specification, as bits (so that −0 ≠ +0 and every ulp counts).
fn bits(spec: &RobotSpec) -> Vec<u64> {
    let mut out = Vec::new();
    let mut push = |values: &[f64]| out.extend(values.iter().map(|v| v.to_bits()));
    for v in spec.frame_anchors.iter().chain(&spec.platform_anchors) {
        push(v.as_slice());
    }
    push(spec.inertia.as_slice());
    push(spec.centre_of_mass.as_slice());
    push(&[spec.mass, spec.gravity, spec.winch_radius.unwrap_or(-1.0)]);
    push(&spec.t_min);
    push(&spec.t_max);
    push(spec.home.as_deref().unwrap_or(&[]));
    match &spec.frame_pulleys {
        Some(FramePulleys::Fixed { radius, .. }) => push(radius),
        Some(FramePulleys::Swivel { radius, axis }) => {
            push(radius);
            axis.iter().for_each(|a| push(a.as_slice()));
        }
        None => {}
    }
    match &spec.platform_pulleys {
        Some(PlatformPulleys::Fixed { radius, end_angle, .. }) => {
            push(radius);
            push(end_angle);
        }
        Some(PlatformPulleys::Swivel { radius, axis }) => {
            push(radius);
            axis.iter().for_each(|a| push(a.as_slice()));
        }
        None => {}
    }
    out
}

fn assert_same(a: &Robot, b: &Robot) {
    assert_eq!(a, b);
    assert_eq!(bits(a.spec()), bits(b.spec()));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn files_round_trip_exactly(seed in any::<u64>(), motion in 0usize..5) {
        let robot = random_robot(Motion::ALL[motion], seed);
        let toml = robot.to_toml_string();
        let from_toml = Robot::from_toml_str(&toml).unwrap_or_else(|e| panic!("{e}\n{toml}"));
        assert_same(&from_toml, &robot);
        let json = robot.to_json_string();
        let from_json = Robot::from_json_str(&json).unwrap_or_else(|e| panic!("{e}\n{json}"));
        assert_same(&from_json, &robot);
        assert_same(&Robot::from_description(robot.description()).unwrap(), &robot);
        // The canonical form is a fixed point.
        prop_assert_eq!(from_toml.to_toml_string(), toml);
        prop_assert_eq!(from_json.to_json_string(), json);
    }
}

#[test]
fn presets_round_trip_through_files() {
    let dir = std::env::temp_dir().join(format!("cdpr-description-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for robot in [
        presets::seed_planar(Design::Conventional),
        presets::seed_planar(Design::Reflective),
        presets::seed_spatial(Design::Conventional),
        presets::seed_spatial(Design::Reflective),
        presets::example_6dof(),
    ] {
        for extension in ["toml", "json"] {
            let path = dir.join(format!("{}.{extension}", robot.name().unwrap()));
            robot.to_file(&path).unwrap();
            assert_same(&Robot::from_file(&path).unwrap(), &robot);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Defaults and the flexible forms

const MINIMAL: &str = r#"
format = 1
motion = "3T"
frame_anchors = [[1, 1, 1], [-1, 1, 1], [-1, -1, 1], [1, -1, 1]]
platform_anchors = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
"#;

#[test]
fn missing_keys_take_the_robot_defaults() {
    let robot = Robot::from_toml_str(MINIMAL).unwrap();
    assert_eq!(robot.mass(), 1.0);
    assert_eq!(*robot.inertia(), Matrix3::zeros());
    assert_eq!(*robot.centre_of_mass(), Vector3::zeros());
    assert_eq!(robot.gravity(), 9.81);
    assert_eq!(robot.tension_min(), &[0.0; 4]);
    assert_eq!(robot.tension_max(), &[f64::INFINITY; 4]);
    assert!(robot.frame_pulleys().is_none() && robot.platform_pulleys().is_none());
    assert!(robot.winch_radius().is_none() && robot.home().is_none() && robot.name().is_none());
    // Integers are numbers.
    assert_eq!(robot.frame_anchors()[1], Vector3::new(-1.0, 1.0, 1.0));
}

#[test]
fn scalars_and_single_vectors_mean_every_cable() {
    let text = format!(
        "{MINIMAL}tension_limits = [0.5, [10, 20, 30, inf]]\n\
         [frame_pulleys]\nkind = \"swivel\"\nradius = 0.02\naxis = [0, 0, 1]\n\
         [platform_pulleys]\nkind = \"swivel\"\nradius = [0.01, 0.02, 0.03, 0.04]\n\
         axis = [[0, 0, 1], [0, 0, -1], [0, 1, 0], [1, 0, 0]]\n"
    );
    let robot = Robot::from_toml_str(&text).unwrap();
    assert_eq!(robot.tension_min(), &[0.5; 4]);
    assert_eq!(robot.tension_max(), &[10.0, 20.0, 30.0, f64::INFINITY]);
    assert_eq!(
        robot.frame_pulleys(),
        Some(&FramePulleys::Swivel {
            radius: vec![0.02; 4],
            axis: vec![Vector3::z(); 4]
        })
    );
    match robot.platform_pulleys() {
        Some(PlatformPulleys::Swivel { radius, axis }) => {
            assert_eq!(radius, &[0.01, 0.02, 0.03, 0.04]);
            assert_eq!(axis[1], -Vector3::z());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn planar_files_take_a_scalar_inertia_and_fixed_pulleys() {
    let text = r#"
format = 1
name = "planar"
motion = "1R2T"
frame_anchors = [[-1, 1], [1, 1], [1, -1], [-1, -1]]
platform_anchors = [[-0.1, 0.1], [0.1, 0.1], [0.1, -0.1], [-0.1, -0.1]]
inertia = 0.25
centre_of_mass = [0.01, -0.02]
home = [0, 0, 0.1]
[frame_pulleys]
kind = "fixed"
radius = 0.02
sense = "cw"
[platform_pulleys]
kind = "fixed"
radius = 0.02
sense = ["cw", "ccw", "cw", "ccw"]
end_angle = 0.5
"#;
    let robot = Robot::from_toml_str(text).unwrap();
    assert_eq!(*robot.inertia(), Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, 0.25)));
    assert_eq!(*robot.centre_of_mass(), Vector3::new(0.01, -0.02, 0.0));
    assert_eq!(robot.home(), Some(&[0.0, 0.0, 0.1][..]));
    assert_eq!(robot.name(), Some("planar"));
    assert_eq!(
        robot.platform_pulleys(),
        Some(&PlatformPulleys::Fixed {
            radius: vec![0.02; 4],
            sense: vec![Sense::Cw, Sense::Ccw, Sense::Cw, Sense::Ccw],
            end_angle: vec![0.5; 4],
        })
    );
    // Fixed platform pulleys without end_angle end at the bottom, −π/2.
    let without = text.replace("end_angle = 0.5\n", "");
    match Robot::from_toml_str(&without).unwrap().platform_pulleys() {
        Some(PlatformPulleys::Fixed { end_angle, .. }) => assert_eq!(end_angle, &[-std::f64::consts::FRAC_PI_2; 4]),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unbounded_tension_is_inf_in_toml_and_null_in_json() {
    let robot = Robot::from_toml_str(MINIMAL).unwrap();
    let toml = robot.to_toml_string();
    assert!(toml.contains("[inf, inf, inf, inf]"), "{toml}");
    let json = robot.to_json_string();
    assert!(json.contains("[null, null, null, null]"), "{json}");
    assert_eq!(Robot::from_json_str(&json).unwrap(), robot);
    // The string "inf" is read in both formats.
    let text = MINIMAL.replace("format = 1", "format = 1\ntension_limits = [0, \"inf\"]");
    assert_eq!(Robot::from_toml_str(&text).unwrap().tension_max(), &[f64::INFINITY; 4]);
    let json = r#"{"format": 1, "motion": "2T", "frame_anchors": [[-1, 1], [1, 1]],
        "platform_anchors": [[0, 0], [0, 0]], "tension_limits": [0.1, [null, "inf"]]}"#;
    let robot = Robot::from_json_str(json).unwrap();
    assert_eq!(robot.tension_min(), &[0.1, 0.1]);
    assert_eq!(robot.tension_max(), &[f64::INFINITY; 2]);
}

// ---------------------------------------------------------------------------------------------
// Bad files

fn toml_error(text: &str) -> (String, String) {
    match Robot::from_toml_str(text) {
        Err(error @ CdprError::File { .. }) => {
            let message = error.to_string();
            assert!(!message.contains('\n'), "one line: {message}");
            let CdprError::File { field, reason, file } = error else {
                unreachable!()
            };
            assert!(file.is_none());
            (field, reason)
        }
        other => panic!("expected a file error, got {other:?}"),
    }
}

/// `MINIMAL` with `extra` appended (top-level keys, then tables).
fn with(extra: &str) -> String {
    format!("{MINIMAL}{extra}\n")
}

fn assert_error(text: &str, field: &str, reason: &str) {
    let (f, r) = toml_error(text);
    assert_eq!(f, field, "field of `{text}`: {r}");
    assert!(r.contains(reason), "reason of {f}: expected {reason:?} in {r:?}");
}

const SWIVEL: &str = "[frame_pulleys]\nkind = \"swivel\"\naxis = [0, 0, 1]\n";

#[test]
fn missing_and_unknown_keys() {
    assert_error(&MINIMAL.replace("motion = \"3T\"", ""), "motion", "missing key");
    assert_error(&MINIMAL.replace("format = 1", ""), "format", "missing key");
    assert_error(&with("colour = \"red\""), "colour", "unknown key");
    assert_error(&with(SWIVEL), "frame_pulleys.radius", "missing key");
    assert_error(
        &with("[frame_pulleys]\nkind = \"swivel\"\nradius = 0.1"),
        "frame_pulleys.axis",
        "missing key",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = 0.1\ndiameter = 0.2")),
        "frame_pulleys.diameter",
        "unknown key",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = 0.1\nsense = \"cw\"")),
        "frame_pulleys.sense",
        "unknown key",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = 0.1\nend_angle = 0.0")),
        "frame_pulleys.end_angle",
        "unknown key",
    );
    assert_error(
        &with("[frame_pulleys]\nkind = \"round\"\nradius = 0.1"),
        "frame_pulleys.kind",
        "round",
    );
}

#[test]
fn wrong_shapes() {
    assert_error(
        &MINIMAL.replace("[-1, -1, 1]", "[-1, -1]"),
        "frame_anchors[2]",
        "expected 3 numbers, got 2",
    );
    let planar = r#"
format = 1
motion = "2T"
frame_anchors = [[-1, 1], [1, 1]]
platform_anchors = [[0, 0], [0, 0, 0]]
"#;
    assert_error(planar, "platform_anchors[1]", "expected 2 numbers, got 3");
    assert_error(
        &with("centre_of_mass = [0, 0]"),
        "centre_of_mass",
        "expected 3 numbers, got 2",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = [0.1, 0.1, 0.1]")),
        "frame_pulleys.radius",
        "expected length 4, got 3",
    );
    assert_error(
        &with("[frame_pulleys]\nkind = \"swivel\"\nradius = 0.1\naxis = [[0, 0, 1], [0, 0, 1], [0, 1], [0, 0, 1]]"),
        "frame_pulleys.axis[2]",
        "expected 3 numbers, got 2",
    );
    assert_error(
        &with("[frame_pulleys]\nkind = \"swivel\"\nradius = 0.1\naxis = [0, 1]"),
        "frame_pulleys.axis",
        "expected 3 numbers, got 2",
    );
    assert_error(
        &with("inertia = [[1, 0, 0], [0, 1], [0, 0, 1]]"),
        "inertia[1]",
        "expected 3 numbers, got 2",
    );
    assert_error(
        &with("inertia = [[1, 0, 0], [0, 1, 0]]"),
        "inertia",
        "expected 3 rows, got 2",
    );
    assert_error(&with("inertia = 0.5"), "inertia", "planar motions only");
    assert_error(&with("home = [0, 0]"), "home", "expected length 3, got 2");
    assert_error(
        &with("tension_limits = [0, 1, 2]"),
        "tension_limits",
        "expected [t_min, t_max], got 3 entries",
    );
    assert_error(
        &with("tension_limits = [0]"),
        "tension_limits",
        "expected [t_min, t_max], got 1 entries",
    );
    assert_error(
        &MINIMAL.replace("platform_anchors = [[0, 0, 0], ", "platform_anchors = ["),
        "platform_anchors",
        "has 3 anchors but frame_anchors has 4",
    );
}

#[test]
fn bad_values_are_named_with_their_index() {
    assert_error(
        &with(&format!("{SWIVEL}radius = [0.03, 0.03, 0.03, -0.01]")),
        "frame_pulleys.radius[3]",
        "must be finite and > 0, got -0.01",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = -0.01")),
        "frame_pulleys.radius",
        "must be finite and > 0, got -0.01",
    );
    assert_error(
        &with("[platform_pulleys]\nkind = \"swivel\"\naxis = [0, 0, 1]\nradius = 0\n\n[frame_pulleys]\nkind = \"swivel\"\naxis = [0, 0, 1]\nradius = 0.03"),
        "platform_pulleys.radius",
        "must be finite and > 0",
    );
    assert_error(
        &with("[frame_pulleys]\nkind = \"swivel\"\nradius = 0.1\naxis = [[0, 0, 1], [0, 0, 1], [0, 0, 2], [0, 0, 1]]"),
        "frame_pulleys.axis[2]",
        "unit vector",
    );
    assert_error(
        &MINIMAL.replace("[-1, 1, 1]", "[-1, nan, 1]"),
        "frame_anchors[1]",
        "NaN or inf",
    );
    assert_error(&with("mass = nan"), "mass", "must be finite and > 0, got NaN");
    assert_error(&with("mass = -2"), "mass", "must be finite and > 0, got -2");
    assert_error(&with("gravity = inf"), "gravity", "NaN or inf");
    assert_error(&with("centre_of_mass = [0, nan, 0]"), "centre_of_mass", "NaN or inf");
    assert_error(&with("winch_radius = 0"), "winch_radius", "must be finite and > 0");
    assert_error(&with("home = [0, nan, 1]"), "home[1]", "must be finite");
    assert_error(
        &with("inertia = [[1, 0, 0], [0, 1, 0], [0.5, 0, 1]]"),
        "inertia",
        "symmetric",
    );
    assert_error(
        &with("inertia = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]"),
        "inertia",
        "positive semi-definite",
    );
    assert_error(
        &with("tension_limits = [[0, 0, -1, 0], 10]"),
        "tension_limits[0][2]",
        "cables only pull",
    );
    assert_error(
        &with("tension_limits = [0, [1, nan, 1, 1]]"),
        "tension_limits[1][1]",
        "NaN",
    );
    assert_error(
        &with("tension_limits = [5, 1]"),
        "tension_limits",
        "cable 0: need t_min ≤ t_max",
    );
    assert_error(
        &with("format = 2").replace("format = 1\n", ""),
        "format",
        "unsupported schema version 2",
    );
    assert_error(&MINIMAL.replace("\"3T\"", "\"2R\""), "motion", "expected one of");
    let planar_sense = r#"
format = 1
motion = "2T"
frame_anchors = [[-1, 1], [1, 1]]
platform_anchors = [[0, 0], [0, 0]]
[frame_pulleys]
kind = "fixed"
radius = 0.1
sense = ["cw", "up"]
"#;
    assert_error(
        planar_sense,
        "frame_pulleys.sense[1]",
        "expected 'cw' or 'ccw', got 'up'",
    );
    assert_error(
        &planar_sense
            .replace("[\"cw\", \"up\"]", "\"cw\"")
            .replace("fixed", "swivel")
            .replace("sense", "axis"),
        "frame_pulleys.axis",
        "wrong type",
    );
    // A swivel pulley on a planar robot: Robot::new's rule, named by the file's field.
    assert_error(
        &planar_sense
            .replace("\"fixed\"", "\"swivel\"")
            .replace("sense = [\"cw\", \"up\"]", "axis = [0, 0, 1]"),
        "frame_pulleys",
        "SwivelPulleys are spatial",
    );
}

#[test]
fn wrong_types() {
    assert_error(&with("mass = \"heavy\""), "mass", "wrong type");
    // Values are quoted as in every other message (Python's 'x'), not as serde writes them.
    assert_error(
        &with("mass = \"heavy\""),
        "mass",
        "wrong type: invalid type: string 'heavy', expected f64",
    );
    assert_error(
        &with("tension_limits = [0, \"lots\"]"),
        "tension_limits[1]",
        "invalid value: string 'lots', expected a number, inf, 'inf' or null (no limit)",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = \"big\"")),
        "frame_pulleys.radius",
        "wrong type",
    );
    assert_error(
        &with(&format!("{SWIVEL}radius = [0.1, 0.1, \"big\", 0.1]")),
        "frame_pulleys.radius[2]",
        "wrong type",
    );
    assert_error(
        &MINIMAL.replace("[-1, 1, 1]", "[-1, \"y\", 1]"),
        "frame_anchors[1][1]",
        "wrong type",
    );
    assert_error(&with("name = 3"), "name", "wrong type");
    assert_error(&MINIMAL.replace("format = 1", "format = 1.0"), "format", "wrong type");
    assert_error(&with("home = 0"), "home", "wrong type");
    assert_error(
        &with("[frame_pulleys]\nkind = \"swivel\"\nradius = 0.1\naxis = [[0, 0, 1], 1, [0, 0, 1], [0, 0, 1]]"),
        "frame_pulleys.axis",
        "mix of numbers and lists",
    );
}

#[test]
fn syntax_errors_give_the_position() {
    let (field, reason) = toml_error("format = 1\nmotion = \n");
    assert_eq!(field, "");
    assert!(reason.contains("TOML syntax error at line 2"), "{reason}");
    for (json, needle) in [
        ("{\"format\": 1,\n \"motion\": }", "JSON syntax error at line 2"),
        (
            "{\"format\": 1, \"motion\": \"2T\", \"frame_anchors\": [[-1, 1], [1, 1]], \"platform_anchors\": [[0, 0], [0, 0]]} extra",
            "JSON syntax error at line 1",
        ),
    ] {
        let message = Robot::from_json_str(json).unwrap_err().to_string();
        assert!(message.contains(needle), "{message}");
    }
}

#[test]
fn json_errors_name_the_field_too() {
    let base =
        r#"{"format": 1, "motion": "2T", "frame_anchors": [[-1, 1], [1, 1]], "platform_anchors": [[0, 0], [0, 0]]"#;
    let error = |extra: &str| {
        Robot::from_json_str(&format!("{base}{extra}}}"))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(error(", \"colour\": 1"), "colour: unknown key");
    assert_eq!(
        error(", \"frame_pulleys\": {\"kind\": \"fixed\", \"radius\": [0.1, -0.1], \"sense\": \"cw\"}"),
        "frame_pulleys.radius[1]: must be finite and > 0, got -0.1"
    );
    assert!(error(", \"mass\": \"heavy\"").starts_with("mass: wrong type"));
    assert!(error(", \"platform_anchors\": [[0, 0], [0]]").contains("duplicate"));
    let message = Robot::from_json_str(r#"{"format": 1, "motion": "2T", "frame_anchors": [[-1, 1], [1, 1]]}"#)
        .unwrap_err()
        .to_string();
    assert_eq!(message, "platform_anchors: missing key");
}

#[test]
fn file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("cdpr-bad-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, with(&format!("{SWIVEL}radius = [0.03, 0.03, 0.03, -0.01]"))).unwrap();
    let message = Robot::from_file(&bad).unwrap_err().to_string();
    assert_eq!(
        message,
        format!(
            "{}: frame_pulleys.radius[3]: must be finite and > 0, got -0.01",
            bad.display()
        )
    );
    let yaml = dir.join("robot.yaml");
    let message = Robot::from_file(&yaml).unwrap_err().to_string();
    assert!(message.starts_with(&yaml.display().to_string()) && message.contains(".toml or .json"));
    let robot = Robot::from_toml_str(MINIMAL).unwrap();
    assert!(robot.to_file(&yaml).is_err());
    let missing = dir.join("missing.json");
    assert!(Robot::from_file(&missing)
        .unwrap_err()
        .to_string()
        .contains("cannot read"));
    std::fs::remove_dir_all(&dir).unwrap();
}
