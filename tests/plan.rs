//! Time-optimal planning (`cdpr::plan`): the spline, the exact projection, closed-form optimal
//! durations, sample verification and bad input.

mod common;

use cdpr::plan::projection::{Polygon, Projector};
use cdpr::plan::{plan, PlanError, PlanOptions, SplinePath};
use cdpr::tensions::{distribute, Method, TensionWorkspace};
use cdpr::{Motion, Robot, RobotSpec};
use common::Lcg;
use nalgebra::{DMatrix, Vector3};

/// A 2T robot: two cables from (±half_width, height) to a point platform of mass m.
fn vertical_2t(half_width: f64, height: f64, mass: f64, t_min: f64, t_max: f64) -> Robot {
    let mut spec = RobotSpec::point(
        Motion::T2,
        vec![
            Vector3::new(-half_width, height, 0.0),
            Vector3::new(half_width, height, 0.0),
        ],
        vec![Vector3::zeros(), Vector3::zeros()],
    );
    spec.mass = mass;
    spec.t_min = vec![t_min; 2];
    spec.t_max = vec![t_max; 2];
    Robot::new(spec).unwrap()
}

#[test]
fn the_spline_interpolates_and_its_derivatives_are_exact() {
    let waypoints = [0.0, 0.0, 0.1, 0.3, 0.25, 0.1, 0.4, 0.5, 0.6, 0.2];
    let path = SplinePath::new(Motion::T2, &waypoints).unwrap();
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for (k, &s) in path.knots().iter().enumerate() {
        path.evaluate(s, &mut q, &mut dq, &mut ddq);
        assert!((q[0] - waypoints[2 * k]).abs() < 1e-14 && (q[1] - waypoints[2 * k + 1]).abs() < 1e-14);
    }
    // Natural ends.
    path.evaluate(0.0, &mut q, &mut dq, &mut ddq);
    assert!(ddq.iter().all(|v| v.abs() < 1e-12));
    // Central differences of q and q′.
    let h = 1e-6;
    for s in [0.05, 0.31, 0.5, 0.77, 0.93] {
        let (mut qp, mut qm, mut dp, mut dm, mut scratch) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        path.evaluate(s, &mut q, &mut dq, &mut ddq);
        path.evaluate(s + h, &mut qp, &mut dp, &mut scratch);
        path.evaluate(s - h, &mut qm, &mut dm, &mut scratch);
        for j in 0..2 {
            assert!(((qp[j] - qm[j]) / (2.0 * h) - dq[j]).abs() < 1e-6, "q′ at s = {s}");
            assert!(((dp[j] - dm[j]) / (2.0 * h) - ddq[j]).abs() < 1e-5, "q″ at s = {s}");
        }
    }
    // C² at an interior knot: both sides agree.
    let s = path.knots()[2];
    let (mut a, mut b) = (([0.0; 2], [0.0; 2], [0.0; 2]), ([0.0; 2], [0.0; 2], [0.0; 2]));
    path.evaluate(s - 1e-12, &mut a.0, &mut a.1, &mut a.2);
    path.evaluate(s + 1e-12, &mut b.0, &mut b.1, &mut b.2);
    for j in 0..2 {
        assert!((a.1[j] - b.1[j]).abs() < 1e-9 && (a.2[j] - b.2[j]).abs() < 1e-7);
    }
}

#[test]
fn angles_are_unwrapped() {
    let path = SplinePath::new(Motion::R1T2, &[0.0, 0.3, 3.0, 0.0, 0.3, -3.0]).unwrap();
    let w = path.waypoints();
    assert!((w[5] - (2.0 * std::f64::consts::PI - 3.0)).abs() < 1e-12, "{w:?}");
}

/// The polygon agrees with the exact tension distribution at random (u, x): inside ⇔ feasible.
#[test]
fn the_projection_is_exact() {
    check_projection(&cdpr::presets::example_6dof(), &cdpr::presets::EXAMPLE_6DOF_HOME, 0.2);
    let spatial = cdpr::presets::seed_spatial(cdpr::presets::Design::Conventional);
    check_projection(&spatial, &[0.0, 0.0, 0.3, 0.0], 0.05);
    let planar = cdpr::presets::seed_planar(cdpr::presets::Design::Conventional);
    check_projection(&planar, &[0.0, 0.3], 0.05);
}

fn check_projection(robot: &Robot, home: &[f64], spread: f64) {
    let (dof, n) = (robot.dof(), robot.n_cables());
    let mut rng = Lcg(7);
    let mut ws = TensionWorkspace::new(dof, n);
    let mut projector = Projector::new(n, dof);
    let mut polygon = Polygon::default();
    let mut data = robot.data();
    let (mut inside_count, mut outside_count) = (0, 0);
    for _ in 0..20 {
        let q: Vec<f64> = home.iter().map(|&h| h + rng.uniform(-spread, spread)).collect();
        robot
            .structure_matrix_mut(&q, cdpr::CableModel::Point, &mut data)
            .unwrap();
        let w: DMatrix<f64> = data.structure().clone();
        let a: Vec<f64> = (0..dof).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let b: Vec<f64> = (0..dof).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let mut c = vec![0.0; dof];
        robot.static_wrench(&q, None, &mut c).unwrap();
        if projector
            .tension_lines(&w, &a, &b, &c, robot.tension_min(), robot.tension_max())
            .is_err()
        {
            continue;
        }
        polygon.reset();
        let mut empty = false;
        for line in &projector.lines {
            if !polygon.clip(line) {
                empty = true;
                break;
            }
        }
        let (x_lo, x_hi) = if empty { (0.0, 1.0) } else { polygon.x_range() };
        let u_span = if empty {
            (-1.0, 1.0)
        } else {
            polygon
                .vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v[0]), hi.max(v[0]))
                })
        };
        for _ in 0..200 {
            let width = (u_span.1 - u_span.0).max(1e-6);
            let u = rng.uniform(u_span.0 - 0.3 * width, u_span.1 + 0.3 * width);
            let x = rng.uniform(0.0, x_hi.max(x_lo) * 1.3 + 1e-6);
            let inside = !empty && polygon.lines.iter().all(|l| l.a * u + l.b * x - l.c <= 0.0);
            let margin = if empty {
                f64::INFINITY
            } else {
                polygon
                    .lines
                    .iter()
                    .map(|l| (l.a * u + l.b * x - l.c).abs())
                    .fold(f64::INFINITY, f64::min)
            };
            if margin < 1e-7 * (1.0 + width) {
                continue; // on the boundary: either answer is right to rounding
            }
            let wrench: Vec<f64> = (0..dof).map(|r| a[r] * u + b[r] * x + c[r]).collect();
            let mut t = vec![0.0; n];
            let report = distribute(
                &w,
                &wrench,
                robot.tension_min(),
                robot.tension_max(),
                Method::Exact,
                None,
                &mut ws,
                &mut t,
            )
            .unwrap();
            assert_eq!(inside, report.feasible, "q {q:?} (u, x) = ({u}, {x})");
            if inside {
                inside_count += 1;
            } else {
                outside_count += 1;
            }
        }
    }
    assert!(
        inside_count > 100 && outside_count > 100,
        "{inside_count} inside, {outside_count} outside"
    );
    let _ = robot;
}

/// Rest to rest along a straight line with only |ÿ| ≤ a and |ẏ| ≤ v binding: the trapezoid,
/// T = D/v + v/a (D ≥ v²/a), and the error shrinks with the grid.
#[test]
fn a_trapezoid_is_time_optimal() {
    let robot = vertical_2t(0.5, 1.0, 1.0, 0.0, 1e6);
    let (d, v, a) = (0.4, 0.5, 2.0);
    let path = SplinePath::new(Motion::T2, &[0.0, 0.2, 0.0, 0.2 + d]).unwrap();
    let exact = d / v + v / a;
    let mut last = f64::INFINITY;
    for grid in [101, 1001, 10001] {
        let options = PlanOptions {
            grid,
            velocity_limits: Some(vec![10.0, v]),
            acceleration_limits: Some(vec![10.0, a]),
            ..PlanOptions::default()
        };
        let p = plan(&robot, path.clone(), &options).unwrap();
        let error = (p.duration() - exact).abs() / exact;
        assert!(p.duration() >= exact * (1.0 - 1e-9), "{} < {exact}", p.duration());
        assert!(error < last, "grid {grid}: error {error} did not shrink from {last}");
        last = error;
    }
    assert!(last < 1e-3, "{last}");
}

/// Time-optimal rest-to-rest vertical move of a 2T robot between two cables, limited by the
/// tensions: the reference integrates the bang-bang profile in closed form
/// (z = ẏ²: z_acc(y) = 2[(2 t_max/m)(L(y0) − L(y)) − g(y − y0)], z_dec(y) = 2[g(y1 − y) −
/// (2 t_min/m)(L(y) − L(y1))], L(y) = √(A² + (H − y)²)), then T = ∫ dy/√min(z_acc, z_dec).
#[test]
fn the_vertical_move_matches_its_closed_form() {
    let (half, height, mass, t_min, t_max, g) = (0.5, 1.0, 0.5, 0.5, 6.0, 9.81);
    let robot = vertical_2t(half, height, mass, t_min, t_max);
    let (y0, y1) = (0.2, 0.7);
    let length = |y: f64| (half * half + (height - y) * (height - y)).sqrt();
    let z_acc = |y: f64| 2.0 * ((2.0 * t_max / mass) * (length(y0) - length(y)) - g * (y - y0));
    let z_dec = |y: f64| 2.0 * (g * (y1 - y) - (2.0 * t_min / mass) * (length(y) - length(y1)));
    let (mut lo, mut hi) = (y0, y1);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if z_acc(mid) < z_dec(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let switch = 0.5 * (lo + hi);
    // ∫ dy/√z over [p, r] with y = p + (r − p)·w² (or from the far end), Simpson in w.
    let simpson = |f: &dyn Fn(f64) -> f64, k: usize| {
        let h = 1.0 / k as f64;
        (0..=k)
            .map(|i| {
                let c = if i == 0 || i == k {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c * f(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let accelerate = |w: f64| {
        if w == 0.0 {
            // limit of 2(r − p)·w/√z_acc as w → 0: z_acc ≈ z_acc'(y0)·(r − p)·w²
            let slope = 2.0 * ((2.0 * t_max / mass) * (height - y0) / length(y0) - g);
            return 2.0 * (switch - y0) / (slope * (switch - y0)).sqrt();
        }
        let y = y0 + (switch - y0) * w * w;
        2.0 * (switch - y0) * w / z_acc(y).sqrt()
    };
    let decelerate = |w: f64| {
        if w == 0.0 {
            let slope = 2.0 * (g - (2.0 * t_min / mass) * (height - y1) / length(y1));
            return 2.0 * (y1 - switch) / (slope * (y1 - switch)).sqrt();
        }
        let y = y1 - (y1 - switch) * w * w;
        2.0 * (y1 - switch) * w / z_dec(y).sqrt()
    };
    let exact = simpson(&accelerate, 20_000) + simpson(&decelerate, 20_000);
    let path = SplinePath::new(Motion::T2, &[0.0, y0, 0.0, y1]).unwrap();
    let mut last = f64::INFINITY;
    for grid in [101, 1001, 10001] {
        let options = PlanOptions {
            grid,
            ..PlanOptions::default()
        };
        let p = plan(&robot, path.clone(), &options).unwrap();
        let error = (p.duration() - exact).abs() / exact;
        assert!(error < last, "grid {grid}: {} against {exact}", p.duration());
        last = error;
    }
    assert!(last < 1e-3, "relative error {last} at 10001 points");
}

/// Every sample of a plan on the 6-DoF example is feasible with the exact distribution and
/// within the cable speed limits.
#[test]
fn samples_are_verified() {
    let robot = cdpr::presets::example_6dof();
    let home = cdpr::presets::EXAMPLE_6DOF_HOME;
    let target = [0.3, -0.2, 1.7, 0.1, -0.1, 0.2];
    let mid: Vec<f64> = home.iter().zip(&target).map(|(a, b)| 0.5 * (a + b) + 0.05).collect();
    let waypoints: Vec<f64> = home.iter().chain(mid.iter()).chain(target.iter()).copied().collect();
    let path = SplinePath::new(Motion::R3T3, &waypoints).unwrap();
    let options = PlanOptions {
        grid: 300,
        cable_speed_limits: Some(vec![0.5; 8]),
        ..PlanOptions::default()
    };
    let p = plan(&robot, path, &options).unwrap();
    let (sampled, samples) = p.sample(&robot, 500.0, Method::Exact).unwrap();
    assert!(samples.feasible.iter().all(|&f| f));
    assert!(samples.cable_speeds.iter().all(|v| v.abs() <= 0.5 * (1.0 + 1e-9)));
    assert!((samples.time.last().unwrap() - sampled.duration()).abs() < 1e-12);
    // Cable speeds are the derivative of the sampled lengths.
    let n = 8;
    let dt = samples.time[2] - samples.time[1];
    for k in [10, samples.time.len() / 2] {
        for i in 0..n {
            let fd = (samples.lengths[(k + 1) * n + i] - samples.lengths[(k - 1) * n + i]) / (2.0 * dt);
            assert!(
                (fd - samples.cable_speeds[k * n + i]).abs() < 1e-3,
                "cable {i} sample {k}"
            );
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let robot = cdpr::presets::seed_planar(cdpr::presets::Design::Conventional);
    let path = || SplinePath::new(Motion::T2, &[0.0, 0.25, 0.02, 0.3]).unwrap();
    assert!(SplinePath::new(Motion::T2, &[0.0, 0.25]).is_err());
    assert!(SplinePath::new(Motion::T2, &[0.0, 0.25, 0.0, 0.25]).is_err());
    assert!(SplinePath::new(Motion::T2, &[0.0, f64::NAN, 0.0, 0.25]).is_err());
    for grid in [0, 1, 1_000_001] {
        let options = PlanOptions {
            grid,
            ..PlanOptions::default()
        };
        assert!(matches!(plan(&robot, path(), &options), Err(PlanError::Core(_))));
    }
    for bad in [0.0, -1.0, f64::NAN] {
        let options = PlanOptions {
            velocity_limits: Some(vec![1.0, bad]),
            ..PlanOptions::default()
        };
        assert!(matches!(plan(&robot, path(), &options), Err(PlanError::Core(_))));
    }
    let options = PlanOptions {
        start_speed: 1e3,
        ..PlanOptions::default()
    };
    match plan(&robot, path(), &options) {
        Err(PlanError::Speed { end: false, hi, .. }) => assert!(hi > 0.0 && hi < 1e3),
        other => panic!("{other:?}"),
    }
    // Level with the frame anchors and outside them, the cables pull down: no speed holds a
    // horizontal line there.
    let low = SplinePath::new(Motion::T2, &[1.0, 0.6, 2.0, 0.6]).unwrap();
    assert!(matches!(
        plan(&robot, low, &PlanOptions::default()),
        Err(PlanError::Infeasible { .. })
    ));
}

#[test]
fn random_paths_sample_feasibly() {
    let robot = cdpr::presets::seed_spatial(cdpr::presets::Design::Conventional);
    let mut rng = Lcg(3);
    for _ in 0..5 {
        let mut waypoints = vec![0.0, 0.0, 0.3, 0.0];
        for _ in 0..3 {
            waypoints.extend([
                rng.uniform(-0.08, 0.08),
                rng.uniform(-0.08, 0.08),
                rng.uniform(0.22, 0.38),
                rng.uniform(-0.3, 0.3),
            ]);
        }
        let path = SplinePath::new(Motion::R1T3, &waypoints).unwrap();
        let options = PlanOptions {
            grid: 200,
            ..PlanOptions::default()
        };
        match plan(&robot, path, &options) {
            Ok(p) => {
                let (_, samples) = p.sample(&robot, 1000.0, Method::Exact).unwrap();
                assert!(samples.feasible.iter().all(|&f| f));
            }
            Err(PlanError::Infeasible { .. }) => {}
            Err(e) => panic!("{e}"),
        }
    }
}
