//! The immutable robot description, validated once at construction.

use nalgebra::{Matrix3, Vector3};

use crate::error::{CdprError, Result};
use crate::names::named_enum;
use crate::shapes::{Body, ShapeKind};

/// The schema version of the robot and obstacle files that this library reads and writes.
pub const FORMAT: u32 = 1;

named_enum! {
    /// Winding sense seen from +z.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Sense {
        Cw => "cw",
        Ccw => "ccw",
    }
}

impl Sense {
    /// σ = +1 for Cw (polar angle decreasing along the cable), −1 for Ccw.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Sense::Cw => 1.0,
            Sense::Ccw => -1.0,
        }
    }
}

named_enum! {
    /// Motion pattern: which of (x, y, z, φx, φy, φz) the pose vector holds.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum Motion {
        /// Planar translations (x, y).
        T2 => "2T",
        /// Planar (x, y, φ), φ about +z.
        R1T2 => "1R2T",
        /// Spatial translations (x, y, z).
        T3 => "3T",
        /// Schönflies (x, y, z, φz).
        R1T3 => "1R3T",
        /// Full pose (x, y, z, φx, φy, φz).
        R3T3 => "3R3T",
    }
}

impl Motion {
    /// Indices into (x, y, z, φx, φy, φz) of the pose coordinates; the same indices
    /// select the wrench rows (fx, fy, fz, τx, τy, τz) of the structure matrix.
    pub fn coordinates(self) -> &'static [usize] {
        match self {
            Motion::T2 => &[0, 1],
            Motion::R1T2 => &[0, 1, 5],
            Motion::T3 => &[0, 1, 2],
            Motion::R1T3 => &[0, 1, 2, 5],
            Motion::R3T3 => &[0, 1, 2, 3, 4, 5],
        }
    }

    /// Degrees of freedom: the length of a pose vector.
    pub fn dof(self) -> usize {
        self.coordinates().len()
    }

    /// Whether the motion is planar (2T, 1R2T).
    pub fn is_planar(self) -> bool {
        matches!(self, Motion::T2 | Motion::R1T2)
    }

    /// Number of position coordinates (2 planar, 3 spatial).
    pub fn position_dim(self) -> usize {
        if self.is_planar() {
            2
        } else {
            3
        }
    }

    /// Index of the vertical axis (y for planar, z for spatial): gravity acts along −it.
    pub fn vertical_axis(self) -> usize {
        if self.is_planar() {
            1
        } else {
            2
        }
    }
}

/// Frame pulleys of all cables, in world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum FramePulleys {
    Fixed {
        radius: Vec<f64>,
        sense: Vec<Sense>,
    },
    /// `axis[i]`: unit direction of the incoming cable along the swivel axis at a_i.
    Swivel {
        radius: Vec<f64>,
        axis: Vec<Vector3<f64>>,
    },
}

/// Platform pulleys of all cables, in the platform frame.
#[derive(Clone, Debug, PartialEq)]
pub enum PlatformPulleys {
    /// Centred at the platform anchors; `end_angle[i]` is the platform-frame angle of the
    /// point on the pulley where the cable ends (−π/2, the bottom, by default).
    Fixed {
        radius: Vec<f64>,
        sense: Vec<Sense>,
        end_angle: Vec<f64>,
    },
    /// Swivel axis through the platform anchor; `axis[i]` is the direction in which the
    /// cable travels along it at its end b_i (platform frame).
    Swivel { radius: Vec<f64>, axis: Vec<Vector3<f64>> },
}

/// Everything needed to build a [`Robot`]; planar vectors carry z = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSpec {
    /// A label for the robot (presets and files carry one); no effect on the physics.
    pub name: Option<String>,
    pub motion: Motion,
    pub frame_anchors: Vec<Vector3<f64>>,
    pub platform_anchors: Vec<Vector3<f64>>,
    pub frame_pulleys: Option<FramePulleys>,
    pub platform_pulleys: Option<PlatformPulleys>,
    pub mass: f64,
    /// Inertia about the centre of mass, in the platform frame.
    pub inertia: Matrix3<f64>,
    /// Centre of mass c in the platform frame (z = 0 for planar motions).
    pub centre_of_mass: Vector3<f64>,
    pub gravity: f64,
    pub t_min: Vec<f64>,
    pub t_max: Vec<f64>,
    pub winch_radius: Option<f64>,
    /// Home pose (length dof): where actuator angles are zero and studies are calibrated.
    pub home: Option<Vec<f64>>,
    /// Cable properties (EA, ρ per cable); None: rigid, massless cables.
    pub cables: Option<crate::cable_properties::Cables>,
    /// The platform body (platform frame, a convex polytope) for the interference checks.
    pub platform_body: Option<ShapeKind>,
}

impl RobotSpec {
    /// Default gravitational acceleration (m/s²), along −y (planar) or −z (spatial).
    pub const GRAVITY: f64 = 9.81;
    /// Default platform mass (kg).
    pub const MASS: f64 = 1.0;
    /// Default inertia about the centre of mass: 0, a point mass (the conventions' "a point mass
    /// has I = 0"; robot files and `cdpr.Robot` without `inertia` get it too).
    pub const INERTIA: Matrix3<f64> = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);

    /// A point-model robot with the default mass ([`RobotSpec::MASS`]) at the platform origin,
    /// inertia [`RobotSpec::INERTIA`] and gravity [`RobotSpec::GRAVITY`], tension limits
    /// (0, inf), no pulleys, no name and no home.
    pub fn point(motion: Motion, frame_anchors: Vec<Vector3<f64>>, platform_anchors: Vec<Vector3<f64>>) -> Self {
        let n = frame_anchors.len();
        RobotSpec {
            name: None,
            motion,
            frame_anchors,
            platform_anchors,
            frame_pulleys: None,
            platform_pulleys: None,
            mass: RobotSpec::MASS,
            inertia: RobotSpec::INERTIA,
            centre_of_mass: Vector3::zeros(),
            gravity: RobotSpec::GRAVITY,
            t_min: vec![0.0; n],
            t_max: vec![f64::INFINITY; n],
            winch_radius: None,
            home: None,
            cables: None,
            platform_body: None,
        }
    }
}

/// The immutable, validated robot model. Per-pose scratch lives in [`crate::Data`].
#[derive(Clone, Debug)]
pub struct Robot {
    spec: RobotSpec,
    /// The platform body of `spec.platform_body`, built and validated once.
    body: Option<Body>,
    /// [`Robot::length_scale`], computed once.
    length_scale: f64,
}

/// Robots are equal when their descriptions are (the body is built from the description).
impl PartialEq for Robot {
    fn eq(&self, other: &Robot) -> bool {
        self.spec == other.spec
    }
}

/// Index of the first vector with a NaN or inf entry.
fn first_non_finite(v: &[Vector3<f64>]) -> Option<usize> {
    v.iter().position(|x| !x.iter().all(|c| c.is_finite()))
}

fn check_radii(argument: &'static str, radius: &[f64], n: usize) -> Result<()> {
    if radius.len() != n {
        return Err(CdprError::WrongLength {
            argument,
            expected: n,
            got: radius.len(),
        });
    }
    if let Some(i) = radius.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(CdprError::entry(
            argument,
            i,
            format!("must be finite and > 0, got {}", radius[i]),
        ));
    }
    Ok(())
}

fn check_axes(argument: &'static str, axis: &[Vector3<f64>], n: usize) -> Result<()> {
    if axis.len() != n {
        return Err(CdprError::WrongLength {
            argument,
            expected: n,
            got: axis.len(),
        });
    }
    if let Some(i) = axis
        .iter()
        .position(|k| !(k.iter().all(|c| c.is_finite()) && (k.norm() - 1.0).abs() < 1e-9))
    {
        return Err(CdprError::entry(
            argument,
            i,
            format!("must be a finite unit vector, got {:?}", axis[i].as_slice()),
        ));
    }
    Ok(())
}

/// The most cables a robot may have. Real robots have a few dozen at most (IPAnema 3 and
/// CoGiRo: 8; the largest built have fewer than 50); 256 leaves a wide margin while it bounds
/// every per-robot buffer (the tension solver's n × n null basis: 0.5 MB) and the time of one
/// exact tension solve (its active set changes at most O(n) times, O(n²) each: 0.5 s for 6 × 256
/// on a busy 2-core machine, where 800 cables took 15 s).
pub const MAX_CABLES: usize = 256;

/// Cables the stack buffers of the sagging equilibrium, the stiffness and calibration hold, at
/// most (below [`MAX_CABLES`]): those solves refuse more, naming this constant.
pub const STACK_CABLES: usize = 64;

impl Robot {
    /// Validates `spec` and builds the robot; every later call relies on these checks.
    pub fn new(spec: RobotSpec) -> Result<Robot> {
        let n = spec.frame_anchors.len();
        let dof = spec.motion.dof();
        if n > MAX_CABLES {
            return Err(CdprError::invalid(
                "frame_anchors",
                format!("{n} cables: at most {MAX_CABLES} are supported (real robots have a few dozen)"),
            ));
        }
        if spec.platform_anchors.len() != n {
            return Err(CdprError::invalid(
                "platform_anchors",
                format!("has {} anchors but frame_anchors has {n}", spec.platform_anchors.len()),
            ));
        }
        if n < dof {
            return Err(CdprError::invalid(
                "frame_anchors",
                format!("motion {} needs at least {dof} cables, got {n}", spec.motion.name()),
            ));
        }
        for (argument, anchors) in [
            ("frame_anchors", &spec.frame_anchors),
            ("platform_anchors", &spec.platform_anchors),
        ] {
            if let Some(i) = first_non_finite(anchors) {
                return Err(CdprError::entry(argument, i, "contains NaN or inf"));
            }
            if spec.motion.is_planar() {
                if let Some(i) = anchors.iter().position(|v| v.z != 0.0) {
                    return Err(CdprError::entry(argument, i, "planar anchors must have z = 0"));
                }
            }
        }
        if !(spec.mass.is_finite() && spec.mass > 0.0) {
            return Err(CdprError::invalid(
                "mass",
                format!("must be finite and > 0, got {}", spec.mass),
            ));
        }
        if !spec.inertia.iter().all(|c| c.is_finite()) {
            return Err(CdprError::NonFinite { argument: "inertia" });
        }
        if (spec.inertia - spec.inertia.transpose()).abs().max() > 1e-12 * (1.0 + spec.inertia.abs().max()) {
            return Err(CdprError::invalid("inertia", "must be symmetric"));
        }
        if spec.inertia.symmetric_eigenvalues().iter().any(|&e| e < 0.0) {
            return Err(CdprError::invalid("inertia", "must be positive semi-definite"));
        }
        if !spec.centre_of_mass.iter().all(|c| c.is_finite()) {
            return Err(CdprError::NonFinite {
                argument: "centre_of_mass",
            });
        }
        if spec.motion.is_planar() && spec.centre_of_mass.z != 0.0 {
            return Err(CdprError::invalid(
                "centre_of_mass",
                "a planar motion's centre of mass must have z = 0",
            ));
        }
        if !spec.gravity.is_finite() {
            return Err(CdprError::NonFinite { argument: "gravity" });
        }
        // tension_limits = (t_min, t_max): entry [0][i] is cable i's t_min, [1][i] its t_max.
        for (argument, limits) in [("tension_limits[0]", &spec.t_min), ("tension_limits[1]", &spec.t_max)] {
            if limits.len() != n {
                return Err(CdprError::WrongLength {
                    argument,
                    expected: n,
                    got: limits.len(),
                });
            }
        }
        for i in 0..n {
            let (lo, hi) = (spec.t_min[i], spec.t_max[i]);
            if !(lo.is_finite() && lo >= 0.0) {
                return Err(CdprError::entry(
                    "tension_limits[0]",
                    i,
                    format!("t_min must be finite and ≥ 0 (cables only pull), got {lo}"),
                ));
            }
            if hi.is_nan() {
                return Err(CdprError::entry("tension_limits[1]", i, "t_max is NaN"));
            }
            if lo > hi {
                return Err(CdprError::invalid(
                    "tension_limits",
                    format!("cable {i}: need t_min ≤ t_max, got ({lo}, {hi})"),
                ));
            }
        }
        if let Some(r) = spec.winch_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(CdprError::invalid(
                    "winch_radius",
                    format!("must be finite and > 0, got {r}"),
                ));
            }
        }
        match &spec.frame_pulleys {
            None => {}
            Some(FramePulleys::Fixed { radius, sense }) => {
                if !spec.motion.is_planar() {
                    return Err(CdprError::invalid(
                        "frame_pulleys",
                        "FixedPulleys are planar: use SwivelPulleys for a spatial motion",
                    ));
                }
                check_radii("frame_pulleys.radius", radius, n)?;
                if sense.len() != n {
                    return Err(CdprError::WrongLength {
                        argument: "frame_pulleys.sense",
                        expected: n,
                        got: sense.len(),
                    });
                }
            }
            Some(FramePulleys::Swivel { radius, axis }) => {
                if spec.motion.is_planar() {
                    return Err(CdprError::invalid(
                        "frame_pulleys",
                        "SwivelPulleys are spatial: use FixedPulleys for a planar motion",
                    ));
                }
                check_radii("frame_pulleys.radius", radius, n)?;
                check_axes("frame_pulleys.axis", axis, n)?;
            }
        }
        match &spec.platform_pulleys {
            None => {}
            Some(p) => {
                let frame_kind_matches = matches!(
                    (&spec.frame_pulleys, p),
                    (Some(FramePulleys::Fixed { .. }), PlatformPulleys::Fixed { .. })
                        | (Some(FramePulleys::Swivel { .. }), PlatformPulleys::Swivel { .. })
                );
                if !frame_kind_matches {
                    return Err(CdprError::invalid(
                        "platform_pulleys",
                        "need frame pulleys of the same kind (FixedPulleys for planar, SwivelPulleys for spatial)",
                    ));
                }
                match p {
                    PlatformPulleys::Fixed {
                        radius,
                        sense,
                        end_angle,
                    } => {
                        check_radii("platform_pulleys.radius", radius, n)?;
                        if sense.len() != n {
                            return Err(CdprError::WrongLength {
                                argument: "platform_pulleys.sense",
                                expected: n,
                                got: sense.len(),
                            });
                        }
                        if end_angle.len() != n {
                            return Err(CdprError::WrongLength {
                                argument: "platform_pulleys.end_angle",
                                expected: n,
                                got: end_angle.len(),
                            });
                        }
                        if let Some(i) = end_angle.iter().position(|a| !a.is_finite()) {
                            return Err(CdprError::entry(
                                "platform_pulleys.end_angle",
                                i,
                                format!("must be finite, got {}", end_angle[i]),
                            ));
                        }
                    }
                    PlatformPulleys::Swivel { radius, axis } => {
                        check_radii("platform_pulleys.radius", radius, n)?;
                        check_axes("platform_pulleys.axis", axis, n)?;
                    }
                }
            }
        }
        if let Some(home) = &spec.home {
            if home.len() != dof {
                return Err(CdprError::WrongLength {
                    argument: "home",
                    expected: dof,
                    got: home.len(),
                });
            }
            if let Some(i) = home.iter().position(|v| !v.is_finite()) {
                return Err(CdprError::entry("home", i, format!("must be finite, got {}", home[i])));
            }
        }
        if let Some(cables) = &spec.cables {
            cables.validate(n, spec.motion.is_planar())?;
        }
        let body = spec
            .platform_body
            .as_ref()
            .map(|kind| {
                Body::new(kind, spec.motion.is_planar()).map_err(|e| match e {
                    CdprError::InvalidArgument { reason, .. } => CdprError::invalid("platform_body", reason),
                    other => other,
                })
            })
            .transpose()?;
        let length_scale = length_scale(&spec.frame_anchors).max(length_scale(&spec.platform_anchors));
        let length_scale = if length_scale > 0.0 && length_scale.is_finite() {
            length_scale
        } else {
            1.0
        };
        Ok(Robot {
            spec,
            body,
            length_scale,
        })
    }

    /// The robot's length scale L (metres): the diagonal of the smallest axis-aligned box that
    /// holds the frame anchors, or that of the platform anchors when it is larger; 1 m when
    /// both are single points. Forward kinematics' tolerances are relative to it, so that a
    /// robot and the same robot scaled by any factor solve alike.
    pub fn length_scale(&self) -> f64 {
        self.length_scale
    }

    /// The platform body (platform frame) for the interference checks, if the robot has one.
    pub fn platform_body(&self) -> Option<&Body> {
        self.body.as_ref()
    }
    /// The description the robot was built from.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }
    /// The motion pattern.
    pub fn motion(&self) -> Motion {
        self.spec.motion
    }
    /// Degrees of freedom of the robot's motion.
    pub fn dof(&self) -> usize {
        self.spec.motion.dof()
    }
    /// The number of cables.
    pub fn n_cables(&self) -> usize {
        self.spec.frame_anchors.len()
    }
    /// The frame anchors a_i (world).
    pub fn frame_anchors(&self) -> &[Vector3<f64>] {
        &self.spec.frame_anchors
    }
    /// The platform anchors b_i (platform frame).
    pub fn platform_anchors(&self) -> &[Vector3<f64>] {
        &self.spec.platform_anchors
    }
    /// The frame pulleys, if any.
    pub fn frame_pulleys(&self) -> Option<&FramePulleys> {
        self.spec.frame_pulleys.as_ref()
    }
    /// The platform pulleys, if any.
    pub fn platform_pulleys(&self) -> Option<&PlatformPulleys> {
        self.spec.platform_pulleys.as_ref()
    }
    /// The platform's mass (kg).
    pub fn mass(&self) -> f64 {
        self.spec.mass
    }
    /// Inertia about the centre of mass, in the platform frame.
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.spec.inertia
    }
    /// Centre of mass in the platform frame.
    pub fn centre_of_mass(&self) -> &Vector3<f64> {
        &self.spec.centre_of_mass
    }
    /// The home pose, if any.
    pub fn home(&self) -> Option<&[f64]> {
        self.spec.home.as_deref()
    }
    /// The robot's label, if any.
    pub fn name(&self) -> Option<&str> {
        self.spec.name.as_deref()
    }
    /// The gravitational acceleration (m/s²).
    pub fn gravity(&self) -> f64 {
        self.spec.gravity
    }
    /// The lower tension limits, per cable (N).
    pub fn tension_min(&self) -> &[f64] {
        &self.spec.t_min
    }
    /// The upper tension limits, per cable (N; may be infinite).
    pub fn tension_max(&self) -> &[f64] {
        &self.spec.t_max
    }
    /// The winch radius (m), if any.
    pub fn winch_radius(&self) -> Option<f64> {
        self.spec.winch_radius
    }
    /// Whether the robot has frame pulleys (the pulley model differs from the point model).
    pub fn has_pulleys(&self) -> bool {
        self.spec.frame_pulleys.is_some()
    }
}

/// The diagonal of the smallest axis-aligned box that holds `points`.
fn length_scale(points: &[Vector3<f64>]) -> f64 {
    let mut lower = Vector3::repeat(f64::INFINITY);
    let mut upper = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        lower = lower.inf(p);
        upper = upper.sup(p);
    }
    (upper - lower).norm()
}
