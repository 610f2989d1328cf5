//! The fuzz corpus: random robots of every motion pattern, random and extreme poses,
//! both cable models, every tension method, FK from any start, the control loop, cable mechanics
//! (elastic and sagging: unstrained lengths, equilibrium, stiffness), and corrupted robot files. The invariant: every call returns `Ok` with a finite answer or `Err`, never a
//! panic; no NaN in a result that says it succeeded; no `converged` with a residual above
//! `max_residual`; no `feasible` where A·t ≠ w (relative 1e-9) or t is outside its limits.
//!
//! `CDPR_FUZZ_CASES` is the total number of cases over the targets below (default 600, so a
//! plain `cargo test` stays quick); `scripts/fuzz.sh` runs the full size.

use std::sync::Arc;

use cdpr::cables::{CableKind, CableWorkspace, Cables, EquilibriumOptions};
use cdpr::control::{ControlLoop, LoopSettings};
use cdpr::tensions::Method;
use cdpr::{CableModel, FkOptions, FramePulleys, Motion, PlatformPulleys, Robot, RobotSpec, Sense};
use nalgebra::{DVector, Matrix3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// Number of fuzz targets that share `CDPR_FUZZ_CASES`.
const TARGETS: u32 = 5;

fn cases() -> u32 {
    let total: u32 = std::env::var("CDPR_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(600);
    (total / TARGETS).max(1)
}

/// A fixed seed (override with `CDPR_FUZZ_SEED`), so that CI runs the same corpus every time
/// and a failure is reproducible; `scripts/fuzz.sh` can be run with other seeds.
fn config() -> ProptestConfig {
    let seed = std::env::var("CDPR_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x0c0d_9a11);
    ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..ProptestConfig::default()
    }
}

#[path = "../src/splitmix.rs"]
mod splitmix;

// The case's randomness, from one proptest seed (so a failure shrinks to a seed).
use splitmix::SplitMix64 as Rng;

/// What the fuzz cases draw besides the generator's own numbers.
trait Draws {
    fn range(&mut self, lo: f64, hi: f64) -> f64;
    fn extreme(&mut self) -> f64;
    fn value(&mut self, lo: f64, hi: f64, p: f64) -> f64;
    fn unit_vector(&mut self) -> Vector3<f64>;
}

impl Draws for Rng {
    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        self.uniform(lo, hi)
    }
    /// ±0, subnormals, the smallest normal, 1e±300, NaN, ±inf and large values.
    fn extreme(&mut self) -> f64 {
        const VALUES: [f64; 14] = [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            2.2250738585072014e-308,
            1e300,
            -1e300,
            1e-300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e10,
            -1e10,
            f64::MAX,
        ];
        VALUES[self.below(VALUES.len())]
    }
    /// A value in [lo, hi], replaced by an extreme one with probability `p`.
    fn value(&mut self, lo: f64, hi: f64, p: f64) -> f64 {
        if self.chance(p) {
            self.extreme()
        } else {
            self.range(lo, hi)
        }
    }
    fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

const MOTIONS: [Motion; 5] = [Motion::T2, Motion::R1T2, Motion::T3, Motion::R1T3, Motion::R3T3];

/// A random robot of a random motion pattern (frame and platform pulleys optional), or `None`
/// when the core rejects the description (also a valid outcome).
fn random_robot(rng: &mut Rng) -> Option<Robot> {
    let motion = MOTIONS[rng.below(MOTIONS.len())];
    let dof = motion.dof();
    let n = dof + rng.below(4) + usize::from(motion == Motion::T2 || motion == Motion::T3);
    let planar = motion.is_planar();
    let size = rng.range(0.3, 5.0);
    let point = |rng: &mut Rng, scale: f64| {
        Vector3::new(
            rng.range(-scale, scale),
            rng.range(-scale, scale),
            if planar { 0.0 } else { rng.range(-scale, scale) },
        )
    };
    let frame_anchors: Vec<_> = (0..n).map(|_| point(rng, size)).collect();
    let platform_anchors: Vec<_> = (0..n).map(|_| point(rng, 0.1 * size)).collect();
    let mut spec = RobotSpec::point(motion, frame_anchors, platform_anchors);
    spec.mass = rng.range(0.05, 20.0);
    spec.inertia = Matrix3::from_diagonal(&Vector3::new(
        rng.range(1e-4, 1.0),
        rng.range(1e-4, 1.0),
        rng.range(1e-4, 1.0),
    ));
    if rng.chance(0.3) {
        spec.centre_of_mass = point(rng, 0.02 * size);
    }
    spec.gravity = if rng.chance(0.8) { 9.81 } else { 0.0 };
    let t_min = rng.range(0.0, 1.0);
    spec.t_min = vec![t_min; n];
    spec.t_max = vec![
        if rng.chance(0.2) {
            f64::INFINITY
        } else {
            t_min + rng.range(1.0, 500.0)
        };
        n
    ];
    spec.winch_radius = rng.chance(0.7).then(|| rng.range(0.01, 0.1));
    let radius = |rng: &mut Rng| (0..n).map(|_| rng.range(0.002, 0.05 * size)).collect::<Vec<_>>();
    let sense = |rng: &mut Rng| {
        (0..n)
            .map(|_| if rng.chance(0.5) { Sense::Cw } else { Sense::Ccw })
            .collect::<Vec<_>>()
    };
    if rng.chance(0.6) {
        spec.frame_pulleys = Some(if planar {
            FramePulleys::Fixed {
                radius: radius(rng),
                sense: sense(rng),
            }
        } else {
            FramePulleys::Swivel {
                radius: radius(rng),
                axis: (0..n).map(|_| rng.unit_vector()).collect(),
            }
        });
        if rng.chance(0.5) {
            spec.platform_pulleys = Some(if planar {
                PlatformPulleys::Fixed {
                    radius: radius(rng),
                    sense: sense(rng),
                    end_angle: (0..n).map(|_| rng.range(-3.0, 3.0)).collect(),
                }
            } else {
                PlatformPulleys::Swivel {
                    radius: radius(rng),
                    axis: (0..n).map(|_| rng.unit_vector()).collect(),
                }
            });
        }
    }
    Robot::new(spec).ok()
}

/// A pose near the middle of the frame, sometimes with extreme coordinates.
fn random_pose(rng: &mut Rng, robot: &Robot, p_extreme: f64) -> Vec<f64> {
    let centre = robot.frame_anchors().iter().sum::<Vector3<f64>>() / robot.n_cables() as f64;
    let spread = robot
        .frame_anchors()
        .iter()
        .map(|a| (a - centre).norm())
        .fold(0.0, f64::max)
        .max(1e-3);
    let motion = robot.motion();
    let positions = motion.position_dim();
    (0..motion.dof())
        .map(|k| {
            if k < positions {
                rng.value(centre[k] - spread, centre[k] + spread, p_extreme)
            } else {
                rng.value(-3.5, 3.5, p_extreme)
            }
        })
        .collect()
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Result<(), TestCaseError> {
    if ok {
        Ok(())
    } else {
        Err(TestCaseError::fail(what()))
    }
}

/// A feasible answer must satisfy A·t = w and the limits, to 10× the tension solver's own
/// tolerance, 1e-10·(1 + |w|∞ + max|A|·Σ|t|) (so 1e-10 N absolute on tiny problems).
fn check_feasible(robot: &Robot, a: &nalgebra::DMatrix<f64>, w: &[f64], t: &[f64]) -> Result<(), TestCaseError> {
    ensure(finite(t), || format!("feasible with non-finite tensions {t:?}"))?;
    let tv = DVector::from_column_slice(t);
    let wv = DVector::from_column_slice(w);
    let miss = (a * &tv - &wv).norm();
    let scale = 1.0 + wv.norm() + a.norm() * tv.norm();
    ensure(miss <= 1e-9 * scale, || {
        format!("feasible but |A t - w| = {miss:e}, scale {scale:e}")
    })?;
    for (i, &ti) in t.iter().enumerate() {
        let (lo, hi) = (robot.tension_min()[i], robot.tension_max()[i]);
        let tol = 1e-9 * lo.abs().max(if hi.is_finite() { hi.abs() } else { ti.abs() }).max(1.0);
        ensure(ti >= lo - tol && ti <= hi + tol, || {
            format!("feasible but t[{i}] = {ti} outside [{lo}, {hi}]")
        })?;
    }
    Ok(())
}

#[test]
fn most_random_robots_are_valid() {
    // The corpus is only as good as its robots: most descriptions must pass validation.
    let valid = (0..1000u64).filter(|&s| random_robot(&mut Rng(s)).is_some()).count();
    assert!(valid > 500, "only {valid} of 1000 random robots are valid");
}

fn kinematics_case(seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed);
    let Some(robot) = random_robot(&mut rng) else {
        return Ok(());
    };
    let (n, dof) = (robot.n_cables(), robot.dof());
    let mut data = robot.data();
    let q = random_pose(&mut rng, &robot, 0.15);
    for model in [CableModel::Point, CableModel::Pulley] {
        if robot.inverse_kinematics_mut(&q, model, &mut data).is_ok() {
            for (name, v) in [
                ("lengths", data.lengths()),
                ("free_lengths", data.free_lengths()),
                ("frame_wrap", data.frame_wrap()),
                ("frame_swivel", data.frame_swivel()),
                ("platform_wrap", data.platform_wrap()),
                ("platform_swivel", data.platform_swivel()),
            ] {
                ensure(finite(v), || format!("IK Ok with non-finite {name} {v:?} at {q:?}"))?;
            }
            ensure(data.directions().iter().all(|u| (u.norm() - 1.0).abs() < 1e-9), || {
                format!("IK Ok with non-unit directions at {q:?}")
            })?;
        }
        if robot.structure_matrix_mut(&q, model, &mut data).is_ok() {
            ensure(finite(data.structure().as_slice()), || {
                format!("non-finite structure at {q:?}")
            })?;
        }
        // Tensions, every method, for the static wrench or a random one.
        let mut w = vec![0.0; dof];
        if rng.chance(0.7) {
            if robot.static_wrench(&q, None, &mut w).is_err() {
                w.iter_mut().for_each(|x| *x = rng.value(-50.0, 50.0, 0.1));
            }
        } else {
            w.iter_mut().for_each(|x| *x = rng.value(-50.0, 50.0, 0.1));
        }
        for method in Method::ALL {
            let mut t = vec![0.0; n];
            if let Ok(report) = robot.tensions_for_wrench_mut(&q, model, &w, method, &mut data, &mut t) {
                ensure(!report.residual.is_nan(), || format!("{method:?}: NaN residual"))?;
                if report.feasible {
                    let a = data.structure().clone();
                    check_feasible(&robot, &a, &w, &t).map_err(|e| TestCaseError::fail(format!("{method:?}: {e}")))?;
                }
            }
        }
        let _ = robot.wrench_feasibility_mut(&q, model, None, &mut data);

        // FK of reachable lengths (or random / extreme ones) from any start.
        let lengths: Vec<f64> = if rng.chance(0.6) && robot.inverse_kinematics_mut(&q, model, &mut data).is_ok() {
            data.lengths().to_vec()
        } else {
            (0..n).map(|_| rng.value(0.0, 5.0, 0.2)).collect()
        };
        let guess = rng.chance(0.6).then(|| random_pose(&mut rng, &robot, 0.1));
        let options = FkOptions {
            max_residual: [1e-3, 1e-6, f64::INFINITY][rng.below(3)],
            max_iterations: [1, 10, 100][rng.below(3)],
            ..FkOptions::default()
        };
        let mut out = vec![0.0; dof];
        if let Ok(report) =
            robot.forward_kinematics_mut(&lengths, model, guess.as_deref(), &options, &mut data, &mut out)
        {
            ensure(finite(&out), || format!("FK Ok with a non-finite pose {out:?}"))?;
            ensure(!report.residual.is_nan(), || "FK Ok with a NaN residual".to_string())?;
            ensure(!report.converged || report.residual <= options.max_residual, || {
                format!("converged with residual {} > {}", report.residual, options.max_residual)
            })?;
        }

        // Actuator angles and dynamics.
        let home = random_pose(&mut rng, &robot, 0.05);
        let mut angles = vec![0.0; n];
        if robot
            .actuator_angles_mut(&q, &home, model, &mut data, &mut angles)
            .is_ok()
        {
            ensure(finite(&angles), || format!("non-finite actuator angles {angles:?}"))?;
        }
        let v: Vec<f64> = (0..dof).map(|_| rng.value(-1.0, 1.0, 0.05)).collect();
        let t: Vec<f64> = (0..n).map(|_| rng.value(0.0, 20.0, 0.05)).collect();
        let mut acc = vec![0.0; dof];
        if robot
            .forward_dynamics_mut(&q, &v, &t, model, None, &mut data, &mut acc)
            .is_ok()
        {
            ensure(finite(&acc), || format!("non-finite forward dynamics {acc:?}"))?;
        }
        let mut wrench = vec![0.0; dof];
        if robot.required_wrench_mut(&q, &v, &v, None, &mut wrench).is_ok() {
            ensure(finite(&wrench), || format!("non-finite inverse dynamics {wrench:?}"))?;
        }
    }
    // A Data of another size must be an error.
    let other = Robot::new(RobotSpec::point(
        Motion::T2,
        vec![
            Vector3::new(-1.0, 1.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
        ],
        vec![Vector3::zeros(); 3],
    ))
    .unwrap();
    let mut wrong = other.data();
    if (n, dof) != (3, 2) {
        ensure(
            robot.inverse_kinematics_mut(&q, CableModel::Point, &mut wrong).is_err(),
            || "a Data of another robot was accepted".to_string(),
        )?;
    }
    Ok(())
}

fn control_case(seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed);
    let Some(robot) = random_robot(&mut rng) else {
        return Ok(());
    };
    let robot = Arc::new(robot);
    let n = robot.n_cables();
    let settings = LoopSettings {
        model: if rng.chance(0.5) {
            CableModel::Point
        } else {
            CableModel::Pulley
        },
        method: Method::ALL[rng.below(Method::ALL.len())],
        extrapolate: rng.chance(0.5),
        fk: FkOptions {
            max_residual: [1e-3, f64::INFINITY][rng.below(2)],
            ..FkOptions::default()
        },
    };
    let start = random_pose(&mut rng, &robot, 0.1);
    let home = random_pose(&mut rng, &robot, 0.05);
    let Ok(mut control) = ControlLoop::new(robot.clone(), settings, &start, &home) else {
        return Ok(());
    };
    let mut data = robot.data();
    for _ in 0..4 {
        let q = random_pose(&mut rng, &robot, 0.1);
        let measured: Vec<f64> =
            if rng.chance(0.7) && robot.inverse_kinematics_mut(&q, settings.model, &mut data).is_ok() {
                data.lengths().to_vec()
            } else {
                (0..n).map(|_| rng.value(0.0, 5.0, 0.2)).collect()
            };
        let target = random_pose(&mut rng, &robot, 0.1);
        if let Ok(out) = control.step(&measured, &target, None, None, None) {
            ensure(!out.fk.converged || out.fk.residual <= settings.fk.max_residual, || {
                format!("loop: converged with residual {}", out.fk.residual)
            })?;
            if out.fk.converged {
                ensure(finite(&out.pose), || {
                    format!("loop: converged with pose {:?}", out.pose)
                })?;
            }
            if out.tension_report.feasible {
                let t = out.tensions.clone();
                let mut w = vec![0.0; robot.dof()];
                robot
                    .static_wrench(&target, None, &mut w)
                    .map_err(|e| TestCaseError::fail(format!("loop: feasible but {e}")))?;
                robot
                    .structure_matrix_mut(&target, settings.model, &mut data)
                    .map_err(|e| TestCaseError::fail(format!("loop: feasible but {e}")))?;
                let a = data.structure().clone();
                check_feasible(&robot, &a, &w, &t).map_err(|e| TestCaseError::fail(format!("loop: {e}")))?;
            }
        }
    }
    Ok(())
}

/// Corrupts a robot file's text: flips, deletions, insertions, truncation, extreme numbers.
fn corrupt(rng: &mut Rng, text: &str) -> String {
    let mut bytes = text.as_bytes().to_vec();
    const TOKENS: [&str; 14] = [
        "nan",
        "inf",
        "-inf",
        "1e999",
        "-0",
        "1e-320",
        "[",
        "]",
        "{",
        "}",
        "\"",
        "=",
        ",",
        "\n[frame_pulleys]\n",
    ];
    for _ in 0..1 + rng.below(4) {
        if bytes.is_empty() {
            break;
        }
        let at = rng.below(bytes.len());
        match rng.below(5) {
            0 => bytes[at] = (rng.next_u64() & 0x7f) as u8,
            1 => {
                bytes.remove(at);
            }
            2 => {
                let token = TOKENS[rng.below(TOKENS.len())].as_bytes();
                bytes.splice(at..at, token.iter().copied());
            }
            3 => bytes.truncate(at),
            _ => {
                // Replace the number at or after `at` by an extreme one.
                if let Some(start) = bytes[at..].iter().position(|b| b.is_ascii_digit()).map(|p| p + at) {
                    let end = bytes[start..]
                        .iter()
                        .position(|b| !(b.is_ascii_digit() || *b == b'.' || *b == b'e' || *b == b'-'))
                        .map_or(bytes.len(), |p| p + start);
                    let token = ["1e999", "nan", "0", "-1", "1e-320", "1e300", "18446744073709551616"][rng.below(7)];
                    bytes.splice(start..end, token.bytes());
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn description_case(seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed);
    let Some(robot) = random_robot(&mut rng) else {
        return Ok(());
    };
    for json in [false, true] {
        let text = if json {
            robot.to_json_string()
        } else {
            robot.to_toml_string()
        };
        let parsed = if json {
            Robot::from_json_str(&text)
        } else {
            Robot::from_toml_str(&text)
        };
        ensure(parsed.is_ok(), || {
            format!("a written robot does not read back: {parsed:?}")
        })?;
        let bad = corrupt(&mut rng, &text);
        let read = if json {
            Robot::from_json_str(&bad)
        } else {
            Robot::from_toml_str(&bad)
        };
        if let Ok(r) = read {
            // A robot that reads is a valid robot: its functions answer or err.
            let mut data = r.data();
            let q = random_pose(&mut rng, &r, 0.0);
            if r.inverse_kinematics_mut(&q, CableModel::Pulley, &mut data).is_ok() {
                ensure(finite(data.lengths()), || {
                    "corrupted robot: non-finite lengths".to_string()
                })?;
            }
            let _ = r.to_toml_string();
            let _ = r.to_json_string();
        }
    }
    Ok(())
}

/// Cable mechanics: random robots with elastic or heavy cables, random poses, every method.
/// Unstrained lengths, their equilibrium and the stiffness are finite or an error; a feasible
/// answer has positive L0 and finite tensions; `converged` means the wrench residual is finite.
static CABLE_FEASIBLE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// Feasible cases of elastic cables over real pulleys (`model` pulley on a robot with pulleys).
static PULLEY_FEASIBLE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn cables_case(seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed);
    // Half the cases use the presets near home, where most poses hold; half random robots.
    let near_home = rng.chance(0.5);
    let robot = if near_home {
        use cdpr::presets::{self, Design};
        match rng.below(4) {
            0 => presets::example_6dof(),
            1 => presets::seed_spatial(Design::Conventional),
            2 => presets::seed_spatial(Design::Reflective),
            _ => presets::seed_planar(Design::Reflective),
        }
    } else {
        let Some(robot) = random_robot(&mut rng) else {
            return Ok(());
        };
        robot
    };
    let n = robot.n_cables();
    let axial_stiffness = 10f64.powf(rng.range(1.0, 9.0));
    let linear_mass = if rng.chance(0.5) {
        0.0
    } else {
        10f64.powf(rng.range(-4.0, 0.0))
    };
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(n, axial_stiffness, linear_mass));
    let Ok(robot) = Robot::new(spec) else {
        return Ok(());
    };
    let mut ws = CableWorkspace::new(&robot);
    let (kind, model) = match rng.below(3) {
        0 => (CableKind::Elastic, CableModel::Point),
        1 => (CableKind::Elastic, CableModel::Pulley),
        _ => (CableKind::Sagging, CableModel::Point),
    };
    let method = Method::ALL[rng.below(Method::ALL.len())];
    let q = match robot.home() {
        Some(home) if near_home => {
            let home = home.to_vec();
            home.iter().map(|h| rng.value(h - 0.05, h + 0.05, 0.05)).collect()
        }
        _ => random_pose(&mut rng, &robot, 0.1),
    };
    let Ok(report) = robot.unstrained_lengths_mut(&q, kind, model, method, None, &mut ws) else {
        return Ok(());
    };
    if !report.feasible {
        return Ok(());
    }
    CABLE_FEASIBLE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let over_pulleys = model == CableModel::Pulley && robot.has_pulleys();
    if over_pulleys {
        PULLEY_FEASIBLE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    let (l0, t) = (ws.unstrained.clone(), ws.tensions.clone());
    ensure(finite(&l0) && l0.iter().all(|l| *l > 0.0), || {
        format!("cables: feasible with unstrained lengths {l0:?}")
    })?;
    ensure(finite(&t), || format!("cables: feasible with tensions {t:?}"))?;
    let mut pose = vec![0.0; robot.dof()];
    let guess = if rng.chance(0.5) { Some(&q[..]) } else { None };
    if let Ok(eq) = robot.equilibrium_mut(
        &l0,
        kind,
        model,
        guess,
        None,
        &EquilibriumOptions::default(),
        &mut ws,
        &mut pose,
    ) {
        if eq.converged {
            ensure(eq.residual.is_finite() && finite(&pose), || {
                format!("cables: converged with residual {} at {pose:?}", eq.residual)
            })?;
            // `converged` is checked on the returned pose: the cables' wrench there balances
            // gravity as reported (both models).
            let mut w = vec![0.0; robot.dof()];
            let mut g = vec![0.0; robot.dof()];
            if robot.cable_state_mut(&pose, &l0, kind, model, &mut ws).unwrap_or(false)
                && robot.cable_wrench_of(&ws, &mut w).is_ok()
                && robot.static_wrench(&pose, None, &mut g).is_ok()
            {
                let r = w.iter().zip(&g).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
                ensure((r - eq.residual).abs() <= 1e-9 * (1.0 + r), || {
                    format!(
                        "cables ({model:?}): residual {r} at the returned pose, reported {}",
                        eq.residual
                    )
                })?;
            }
        }
    }
    let mut k = vec![0.0; robot.dof() * robot.dof()];
    if robot.stiffness_matrix_mut(&q, &t, kind, model, &mut ws, &mut k).is_ok() {
        ensure(finite(&k), || format!("cables: stiffness {k:?}"))?;
    }
    Ok(())
}

fn report(name: &str) {
    eprintln!("fuzz {name}: {} cases", cases());
}

#[test]
fn fuzz_kinematics_statics_fk() {
    report("kinematics_statics_fk");
    proptest!(config(), |(seed in any::<u64>())| { kinematics_case(seed)?; });
}

#[test]
fn fuzz_kinematics_extreme_poses() {
    // Same target, a second stream of seeds: extreme poses are common here.
    report("kinematics_extreme_poses");
    proptest!(config(), |(seed in any::<u64>())| { kinematics_case(seed ^ 0x5555_5555_5555_5555)?; });
}

#[test]
fn fuzz_control_loop() {
    report("control_loop");
    proptest!(config(), |(seed in any::<u64>())| { control_case(seed)?; });
}

#[test]
fn fuzz_robot_files() {
    report("robot_files");
    proptest!(config(), |(seed in any::<u64>())| { description_case(seed)?; });
}

#[test]
fn fuzz_cable_mechanics() {
    report("cable_mechanics");
    proptest!(config(), |(seed in any::<u64>())| { cables_case(seed)?; });
    let feasible = CABLE_FEASIBLE.load(std::sync::atomic::Ordering::Relaxed);
    let pulley = PULLEY_FEASIBLE.load(std::sync::atomic::Ordering::Relaxed);
    eprintln!("  (cable_mechanics: {feasible} cases reached a feasible equilibrium, {pulley} over pulleys)");
    assert!(cases() < 100 || pulley > 0, "no feasible case of the pulley model");
    // The corpus must exercise the equilibrium and stiffness paths, not only rejections.
    assert!(
        cases() < 100 || feasible as u32 * 20 > cases(),
        "only {feasible} feasible cases"
    );
}
