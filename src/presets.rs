//! The seed's test-beds as fixed by the conventions, and this project's 6-DoF example, each
//! with its name and home pose. These are the only definitions: `cdpr.presets` in Python
//! obtains the same robots from here, and `examples/*.toml` are these robots written out.

use nalgebra::{Matrix3, Vector3};

use crate::error::{CdprError, Result};
use crate::model::Sense;
use crate::model::{FramePulleys, Motion, PlatformPulleys, Robot, RobotSpec};
use crate::names::named_enum;

named_enum! {
    /// Without (`Conventional`) or with (`Reflective`) platform pulleys.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Design {
        Conventional => "conventional",
        Reflective => "reflective",
    }
}

/// Names of the presets (`cdpr.presets.<name>` in Python).
pub const PRESETS: [&str; 3] = ["seed_planar", "seed_spatial", "example_6dof"];

/// The seed's pulley radius (m), frame and platform.
pub const PULLEY_RADIUS: f64 = 0.030;
/// The seed's winch radius (m).
pub const WINCH_RADIUS: f64 = 0.030;
/// The seed's tension limits (t_min, t_max) in N.
pub const TENSION_LIMITS: (f64, f64) = (0.05, 13.0);
/// The seed's planar home (x, y).
pub const PLANAR_HOME: [f64; 2] = [0.0, 0.30];
/// The seed's spatial home (x, y, z, φz).
pub const SPATIAL_HOME: [f64; 4] = [0.0, 0.0, 0.30, 0.0];
/// The seed's spatial home with all six coordinates (`seed_spatial_with(.., Motion::R3T3)`).
pub const SPATIAL_HOME_6: [f64; 6] = [0.0, 0.0, 0.30, 0.0, 0.0, 0.0];
/// The senses of the seed's planar pulleys, frame and platform.
pub const PLANAR_SENSES: [Sense; 2] = [Sense::Cw, Sense::Ccw];

/// Inertia of a uniform box about its centre: m/12·diag(ly² + lz², lx² + lz², lx² + ly²).
fn box_inertia(mass: f64, lx: f64, ly: f64, lz: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(
        mass * (ly * ly + lz * lz) / 12.0,
        mass * (lx * lx + lz * lz) / 12.0,
        mass * (lx * lx + ly * ly) / 12.0,
    ))
}

/// The seed's planar robot: "2T", 2 cables over fixed pulleys. Name `seed_planar_<design>`.
pub fn seed_planar(design: Design) -> Robot {
    seed_planar_with(design, PULLEY_RADIUS, PLANAR_SENSES).expect("the seed's planar preset is valid")
}

/// [`seed_planar`] with other platform pulleys (used by the reflective design only): radius
/// `platform_radius` and senses `platform_sense`, to study what happens when the seed's
/// conditions fail. The frame pulleys stay the seed's. An error for an invalid radius.
pub fn seed_planar_with(design: Design, platform_radius: f64, platform_sense: [Sense; 2]) -> Result<Robot> {
    let (mass, width, height) = (0.112, 0.080, 0.060);
    let spec = RobotSpec {
        name: Some(format!("seed_planar_{}", design.name())),
        motion: Motion::T2,
        frame_anchors: vec![Vector3::new(-0.283, 0.600, 0.0), Vector3::new(0.283, 0.600, 0.0)],
        platform_anchors: vec![Vector3::new(-0.040, 0.030, 0.0), Vector3::new(0.040, 0.030, 0.0)],
        frame_pulleys: Some(FramePulleys::Fixed {
            radius: vec![PULLEY_RADIUS; 2],
            sense: PLANAR_SENSES.to_vec(),
        }),
        platform_pulleys: (design == Design::Reflective).then(|| PlatformPulleys::Fixed {
            radius: vec![platform_radius; 2],
            sense: platform_sense.to_vec(),
            end_angle: vec![-std::f64::consts::FRAC_PI_2; 2],
        }),
        mass,
        inertia: Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, mass * (width * width + height * height) / 12.0)),
        centre_of_mass: Vector3::zeros(),
        gravity: RobotSpec::GRAVITY,
        t_min: vec![TENSION_LIMITS.0; 2],
        t_max: vec![TENSION_LIMITS.1; 2],
        winch_radius: Some(WINCH_RADIUS),
        home: Some(PLANAR_HOME.to_vec()),
        cables: None,
        platform_body: None,
    };
    Robot::new(spec)
}

/// The seed's spatial robot: "1R3T", 8 cables in four vertical parallelogram pairs over swivel
/// pulleys. Name `seed_spatial_<design>`.
pub fn seed_spatial(design: Design) -> Robot {
    seed_spatial_with(design, PULLEY_RADIUS, Vector3::z(), Motion::R1T3).expect("the seed's spatial preset is valid")
}

/// [`seed_spatial`] with other platform pulleys (reflective design only): radius
/// `platform_radius` and platform-frame axis `platform_axis` (a unit vector) for every cable;
/// and `motion` `R1T3` (the seed's) or `R3T3` (the same robot with all six coordinates, home
/// (0, 0, 0.30, 0, 0, 0), to study tilt). An error for another motion or invalid pulleys.
pub fn seed_spatial_with(
    design: Design,
    platform_radius: f64,
    platform_axis: Vector3<f64>,
    motion: Motion,
) -> Result<Robot> {
    let home = match motion {
        Motion::R1T3 => SPATIAL_HOME.to_vec(),
        Motion::R3T3 => SPATIAL_HOME_6.to_vec(),
        other => {
            return Err(CdprError::invalid(
                "motion",
                format!("seed_spatial is '1R3T' or '3R3T', got '{}'", other.name()),
            ))
        }
    };
    let mut frame_anchors = Vec::new();
    let mut platform_anchors = Vec::new();
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        for (frame_z, platform_z) in [(0.600, 0.030), (0.540, -0.030)] {
            frame_anchors.push(Vector3::new(sx * 0.283, sy * 0.283, frame_z));
            platform_anchors.push(Vector3::new(sx * 0.045, sy * 0.0225, platform_z));
        }
    }
    let mass = 0.248;
    let spec = RobotSpec {
        name: Some(format!("seed_spatial_{}", design.name())),
        motion,
        frame_anchors,
        platform_anchors,
        frame_pulleys: Some(FramePulleys::Swivel {
            radius: vec![PULLEY_RADIUS; 8],
            axis: vec![Vector3::z(); 8],
        }),
        platform_pulleys: (design == Design::Reflective).then(|| PlatformPulleys::Swivel {
            radius: vec![platform_radius; 8],
            axis: vec![platform_axis; 8],
        }),
        mass,
        inertia: box_inertia(mass, 0.090, 0.045, 0.060),
        centre_of_mass: Vector3::zeros(),
        gravity: RobotSpec::GRAVITY,
        t_min: vec![TENSION_LIMITS.0; 8],
        t_max: vec![TENSION_LIMITS.1; 8],
        winch_radius: Some(WINCH_RADIUS),
        home: Some(home),
        cables: None,
        platform_body: None,
    };
    Robot::new(spec)
}

/// The 6-DoF example's home (x, y, z, φx, φy, φz).
pub const EXAMPLE_6DOF_HOME: [f64; 6] = [0.0, 0.0, 1.5, 0.0, 0.0, 0.0];

/// A 6-DoF, 8-cable robot of hall size (this project's own layout, not any lab's file): a
/// 12 × 9 × 3.5 m frame, a 0.6 × 0.5 × 0.4 m, 30 kg box platform. At each corner, in the order
/// (−,−), (+,−), (+,+), (−,+), the upper cable runs to the platform's upper corner on the same
/// side and the lower cable crosses in x to the opposite lower corner, which keeps the structure
/// matrix well conditioned (≈ 13 at home). No pulleys; tensions (10, 3000) N; home (0, 0, 1.5).
/// Name `example_6dof`.
/// A tilted pose of [`example_6dof`] where its least-norm tensions break t_min: the exact method's
/// bounds are active there (cables 0 and 5 end at t_min). Benchmarks time this hard case.
pub const EXAMPLE_6DOF_BOUNDS_ACTIVE: [f64; 6] = [0.55, -0.75, 1.85, -0.25, 0.3, 0.03];

pub fn example_6dof() -> Robot {
    let (half_x, half_y, height) = (6.0, 4.5, 3.5);
    let (lx, ly, lz): (f64, f64, f64) = (0.6, 0.5, 0.4);
    let mut frame_anchors = Vec::new();
    let mut platform_anchors = Vec::new();
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        frame_anchors.push(Vector3::new(sx * half_x, sy * half_y, height));
        platform_anchors.push(Vector3::new(sx * lx / 2.0, sy * ly / 2.0, lz / 2.0));
        frame_anchors.push(Vector3::new(sx * half_x, sy * half_y, 0.0));
        platform_anchors.push(Vector3::new(-sx * lx / 2.0, sy * ly / 2.0, -lz / 2.0));
    }
    let mass = 30.0;
    let spec = RobotSpec {
        name: Some("example_6dof".to_string()),
        motion: Motion::R3T3,
        frame_anchors,
        platform_anchors,
        frame_pulleys: None,
        platform_pulleys: None,
        mass,
        inertia: box_inertia(mass, lx, ly, lz),
        centre_of_mass: Vector3::zeros(),
        gravity: RobotSpec::GRAVITY,
        t_min: vec![10.0; 8],
        t_max: vec![3000.0; 8],
        winch_radius: Some(0.05),
        home: Some(EXAMPLE_6DOF_HOME.to_vec()),
        cables: None,
        platform_body: None,
    };
    Robot::new(spec).expect("the 6-DoF example is valid")
}
