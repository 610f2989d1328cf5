//! Tests against independent references: hand-computed Newton–Euler, finite differences of
//! R(t), E(t) and the angular momentum, closed-form free fall, conservation laws of torque-free
//! rotation, and the reproduction of a reference trajectory from its own required tensions.

use super::*;
use crate::presets::{self, Design};
use crate::tensions::{distribute, Method, TensionWorkspace};
use crate::trajectory::{sample, sample_count, Path, Plane, Shape};
use crate::RobotSpec;
use std::f64::consts::FRAC_PI_2;

use crate::splitmix::SplitMix64 as Rng;

/// What these tests draw besides the generator's own numbers.
trait Draws {
    /// `len` numbers uniform in [lo, hi).
    fn vector(&mut self, len: usize, lo: f64, hi: f64) -> Vec<f64>;
}

impl Draws for Rng {
    fn vector(&mut self, len: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..len).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// Point-model robot of `motion`: frame anchors on a box (square) of half-size 1, platform
/// anchors on a small twisted box, mass 2 and the given platform-frame inertia.
fn box_robot(motion: Motion, inertia: Matrix3<f64>) -> Robot {
    let mut frame = Vec::new();
    let mut platform = Vec::new();
    for i in 0..8 {
        let angle = std::f64::consts::PI * (0.25 + 0.5 * (i % 4) as f64);
        let (s, c) = angle.sin_cos();
        let (ps, pc) = (angle + 0.6).sin_cos();
        if motion.is_planar() {
            if i < 4 {
                frame.push(Vector3::new(c, s, 0.0));
                platform.push(Vector3::new(0.1 * pc, 0.1 * ps, 0.0));
            }
        } else {
            let z = if i < 4 { 1.0 } else { -1.0 };
            frame.push(Vector3::new(c, s, z));
            platform.push(Vector3::new(0.1 * pc, 0.1 * ps, 0.05 * z));
        }
    }
    let mut spec = RobotSpec::point(motion, frame, platform);
    spec.mass = 2.0;
    spec.inertia = inertia;
    Robot::new(spec).unwrap()
}

fn general_inertia() -> Matrix3<f64> {
    Matrix3::new(0.02, 0.003, -0.002, 0.003, 0.03, 0.001, -0.002, 0.001, 0.04)
}

fn required(robot: &Robot, q: &[f64], v: &[f64], a: &[f64], external: Option<&[f64]>) -> Vec<f64> {
    let mut w = vec![f64::NAN; robot.dof()];
    robot.required_wrench_mut(q, v, a, external, &mut w).unwrap();
    w
}

/// Five-point central difference of f at t.
fn derivative<T>(f: impl Fn(f64) -> T, t: f64, h: f64) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    (f(t - 2.0 * h) - f(t + 2.0 * h) + (f(t + h) - f(t - h)) * 8.0) * (1.0 / (12.0 * h))
}

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)])
}

// ---------------------------------------------------------------------------------------------
// Required wrench

#[test]
fn static_point_mass_on_the_planar_robot() {
    for design in [Design::Conventional, Design::Reflective] {
        let robot = presets::seed_planar(design);
        let w = required(&robot, &[0.0, 0.3], &[0.0; 2], &[0.0; 2], None);
        assert_eq!(w, vec![0.0, 0.112 * 9.81]);
        // An external push up by half the weight halves the cables' share.
        let w = required(
            &robot,
            &[0.05, 0.25],
            &[0.0; 2],
            &[0.0; 2],
            Some(&[0.3, 0.5 * 0.112 * 9.81]),
        );
        assert_eq!(w, vec![-0.3, 0.5 * 0.112 * 9.81]);
    }
}

#[test]
fn planar_rotation_by_hand() {
    // 1R2T: τz = I_zz·φ̈ for any φ (R about z keeps I_zz); no gyroscopic term in the plane.
    let robot = box_robot(Motion::R1T2, general_inertia());
    let w = required(&robot, &[0.1, -0.1, 0.7], &[0.3, 0.2, -1.5], &[1.0, -2.0, 3.0], None);
    let expected = [2.0, 2.0 * (-2.0 + 9.81), 0.04 * 3.0];
    for (got, want) in w.iter().zip(expected) {
        assert!((got - want).abs() < 1e-14, "{w:?} vs {expected:?}");
    }
}

#[test]
fn spatial_euler_equations_by_hand() {
    // Platform turned by φz = π/2: R = Rz(90°), so I_w = diag(Iyy, Ixx, Izz) and
    // E = [[0, −1, 0], [1, 0, 0], [0, 0, 1]], Ė = [[−φ̇z, 0, 0], [0, −φ̇z, 0], [−φ̇y, 0, 0]].
    // φ̇ = (2, −1, 3) → ω = (1, 2, 3); φ̈ = (−4, −6.5, 0) → ω̇ = E·φ̈ + Ė·φ̇ = (0.5, −1, 2).
    let robot = box_robot(Motion::R3T3, Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03)));
    let q = [0.1, 0.0, -0.1, 0.0, 0.0, FRAC_PI_2];
    let v = [0.0, 0.0, 0.0, 2.0, -1.0, 3.0];
    let a = [0.1, -0.2, 0.3, -4.0, -6.5, 0.0];
    // I_w·ω = (0.02, 0.02, 0.09); ω × I_w·ω = (0.12, −0.03, −0.02); I_w·ω̇ = (0.01, −0.01, 0.06).
    let expected = [0.2, -0.4, 2.0 * (0.3 + 9.81), 0.13, -0.04, 0.04];
    let w = required(&robot, &q, &v, &a, None);
    for (got, want) in w.iter().zip(expected) {
        assert!((got - want).abs() < 1e-14, "{w:?} vs {expected:?}");
    }
    // The external wrench is subtracted row by row.
    let external = [1.0, 0.0, -2.0, 0.0, 0.5, 0.0];
    let w = required(&robot, &q, &v, &a, Some(&external));
    for ((got, want), e) in w.iter().zip(expected).zip(external) {
        assert!((got - (want - e)).abs() < 1e-14);
    }
    // 1R3T keeps (fx, fy, fz, τz): τz = I_zz·φ̈z, and the blocked τx, τy are not returned.
    let robot = box_robot(Motion::R1T3, general_inertia());
    let w = required(
        &robot,
        &[0.0, 0.0, 0.0, 0.4],
        &[0.0, 0.0, 0.0, 5.0],
        &[0.0, 0.0, 0.0, 2.0],
        None,
    );
    let expected = [0.0, 0.0, 2.0 * 9.81, 0.04 * 2.0];
    for (got, want) in w.iter().zip(expected) {
        assert!((got - want).abs() < 1e-14, "{w:?}");
    }
}

#[test]
fn torque_is_the_rate_of_angular_momentum() {
    // Along q(t) = q0 + a·sin t: ω from ω̂ = Ṙ·Rᵀ (finite differences of R(t)), then
    // d/dt(R·I·Rᵀ·ω) by finite differences against the torque rows; m·p̈ − m·g likewise.
    let robot = box_robot(Motion::R3T3, general_inertia());
    let mut rng = Rng(3);
    for _ in 0..20 {
        let q0 = rng.vector(6, -1.0, 1.0);
        let amp = rng.vector(6, -1.0, 1.0);
        let path = |t: f64| -> Vec<f64> { q0.iter().zip(&amp).map(|(q, a)| q + a * t.sin()).collect() };
        let rotation = |t: f64| {
            let q = path(t);
            rotation_matrix(&Vector3::new(q[3], q[4], q[5]))
        };
        let position = |t: f64| {
            let q = path(t);
            Vector3::new(q[0], q[1], q[2])
        };
        let omega = |t: f64| vee(&(derivative(rotation, t, 2e-3) * rotation(t).transpose()));
        let momentum = |t: f64| {
            let r = rotation(t);
            r * robot.inertia() * r.transpose() * omega(t)
        };
        let t = rng.uniform(0.0, 6.0);
        let v: Vec<f64> = amp.iter().map(|a| a * t.cos()).collect();
        let a: Vec<f64> = amp.iter().map(|a| -a * t.sin()).collect();
        let w = required(&robot, &path(t), &v, &a, None);
        let torque = derivative(momentum, t, 5e-3);
        let force = (derivative(|s| derivative(position, s, 3e-3), t, 3e-3) - robot.gravity_vector()) * robot.mass();
        for i in 0..3 {
            // Measured stencil errors: ≤ 1e-10 (force), ≤ 5e-11 (torque).
            assert!((w[i] - force[i]).abs() < 1e-9, "force {i}: {} vs {}", w[i], force[i]);
            assert!(
                (w[3 + i] - torque[i]).abs() < 1e-9,
                "torque {i}: {} vs {}",
                w[3 + i],
                torque[i]
            );
        }
    }
}

#[test]
fn e_dot_matches_finite_differences() {
    let mut rng = Rng(5);
    for _ in 0..50 {
        let q0 = Vector3::from_iterator(rng.vector(3, -1.5, 1.5));
        let amp = Vector3::from_iterator(rng.vector(3, -2.0, 2.0));
        let t = rng.uniform(0.0, 6.0);
        let fd = derivative(|s| angular_velocity_map(&(q0 + amp * s.sin())), t, 1e-4);
        let analytic = angular_velocity_map_derivative(&(q0 + amp * t.sin()), &(amp * t.cos()));
        // Rounding of the stencil: 1.5·ε·|E|/h ≈ 3e-12 per entry.
        assert!((fd - analytic).norm() < 1e-10, "{fd} vs {analytic}");
    }
}

// ---------------------------------------------------------------------------------------------
// Forward dynamics and simulation

/// 20 random states of `robot`: forward dynamics with random tensions t and an external wrench
/// gives an acceleration whose required wrench is A·t (relative tolerance `tol`). `more` gets
/// each state (q, v) with the robot's data for further checks.
fn assert_forward_dynamics_inverts_required(
    robot: &Robot,
    rng: &mut Rng,
    tol: f64,
    mut more: impl FnMut(&mut Rng, &mut Data, &[f64], &[f64]),
) {
    let motion = robot.motion();
    let (dof, n) = (robot.dof(), robot.n_cables());
    let mut data = robot.data();
    for _ in 0..20 {
        let q: Vec<f64> = motion
            .coordinates()
            .iter()
            .map(|&i| {
                if i < 3 {
                    rng.uniform(-0.2, 0.2)
                } else {
                    rng.uniform(-1.0, 1.0)
                }
            })
            .collect();
        let v = rng.vector(dof, -2.0, 2.0);
        let t = rng.vector(n, 0.0, 20.0);
        let external = rng.vector(dof, -1.0, 1.0);
        let mut acc = vec![f64::NAN; dof];
        robot
            .forward_dynamics_mut(&q, &v, &t, CableModel::Point, Some(&external), &mut data, &mut acc)
            .unwrap();
        let w = required(robot, &q, &v, &acc, Some(&external));
        for (row, w_row) in w.iter().enumerate() {
            let cables: f64 = (0..n).map(|j| data.structure[(row, j)] * t[j]).sum();
            assert!(
                (w_row - cables).abs() < tol * (1.0 + cables.abs()),
                "{motion:?} row {row}: {w_row} vs {cables}"
            );
        }
        more(rng, &mut data, &q, &v);
    }
}

#[test]
fn forward_dynamics_inverts_the_required_wrench() {
    let mut rng = Rng(11);
    for motion in Motion::ALL {
        let robot = box_robot(motion, general_inertia());
        assert_forward_dynamics_inverts_required(&robot, &mut rng, 1e-12, |_, _, _, _| {});
    }
}

#[test]
fn free_fall_is_a_parabola() {
    // Zero tensions: p(t) = p0 + v0·t + ½·g·t², the angles move at constant rate. RK4 is exact
    // for a quadratic, so only rounding separates the two.
    let spatial = presets::seed_spatial(Design::Reflective);
    let planar = presets::seed_planar(Design::Reflective);
    let spinning = box_robot(Motion::R1T2, general_inertia());
    let cases: [(&Robot, Vec<f64>, Vec<f64>); 3] = [
        (&spatial, vec![0.01, -0.02, 0.3, 0.1], vec![0.2, -0.1, 0.5, 0.7]),
        (&planar, vec![0.02, 0.3], vec![-0.3, 0.4]),
        (&spinning, vec![0.0, 0.0, 0.2], vec![0.1, 0.2, -3.0]),
    ];
    for (robot, q0, v0) in cases {
        let (dof, n) = (robot.dof(), robot.n_cables());
        let time: Vec<f64> = (0..21).map(|k| 0.01 * k as f64).collect();
        let tensions = vec![0.0; time.len() * n];
        let (mut q, mut v) = (vec![f64::NAN; time.len() * dof], vec![f64::NAN; time.len() * dof]);
        let report = robot
            .simulate(&q0, &v0, &time, &tensions, CableModel::Pulley, None, 3, &mut q, &mut v)
            .unwrap();
        assert_eq!(report.steps, 60);
        let g = robot.gravity_vector();
        for (k, &t) in time.iter().enumerate() {
            for (i, &index) in robot.motion().coordinates().iter().enumerate() {
                let g_i = if index < 3 { g[index] } else { 0.0 };
                let want_q = q0[i] + v0[i] * t + 0.5 * g_i * t * t;
                let want_v = v0[i] + g_i * t;
                assert!(
                    (q[k * dof + i] - want_q).abs() < 1e-10,
                    "{:?} k={k} i={i}",
                    robot.motion()
                );
                assert!((v[k * dof + i] - want_v).abs() < 1e-10);
            }
        }
    }
}

/// Samples of [`tumble`]: 1 s at 0.01 s.
const TUMBLE_SAMPLES: usize = 101;

/// Simulates a 3R3T `robot` with slack cables from the pose (0, 0, 0, 0.3, −0.4, 0.2) and the
/// velocity `v0` over [`TUMBLE_SAMPLES`] samples; returns the poses and velocities (6 a sample).
fn tumble(robot: &Robot, v0: [f64; 6]) -> (Vec<f64>, Vec<f64>) {
    let q0 = [0.0, 0.0, 0.0, 0.3, -0.4, 0.2];
    let time: Vec<f64> = (0..TUMBLE_SAMPLES).map(|k| 0.01 * k as f64).collect();
    let tensions = vec![0.0; time.len() * robot.n_cables()];
    let (mut q, mut v) = (vec![0.0; time.len() * 6], vec![0.0; time.len() * 6]);
    robot
        .simulate(&q0, &v0, &time, &tensions, CableModel::Point, None, 10, &mut q, &mut v)
        .unwrap();
    (q, v)
}

/// Sample k of a tumble: the rotation R, the angular velocity ω and the world angular momentum
/// R·I·Rᵀ·ω.
fn spin(robot: &Robot, q: &[f64], v: &[f64], k: usize) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let angles = Vector3::new(q[6 * k + 3], q[6 * k + 4], q[6 * k + 5]);
    let rates = Vector3::new(v[6 * k + 3], v[6 * k + 4], v[6 * k + 5]);
    let r = rotation_matrix(&angles);
    let omega = angular_velocity_map(&angles) * rates;
    (r, omega, r * robot.inertia() * r.transpose() * omega)
}

#[test]
fn torque_free_rotation_conserves_momentum_and_energy() {
    // 3R3T, no cable force: the world angular momentum I_w·ω and the energy ½ωᵀI_w·ω are constant.
    let robot = box_robot(Motion::R3T3, general_inertia());
    let (q, v) = tumble(&robot, [0.0, 0.0, 0.0, 1.0, -0.5, 2.0]);
    let momentum_energy = |k: usize| {
        let (_, omega, l) = spin(&robot, &q, &v, k);
        (l, 0.5 * omega.dot(&l))
    };
    let (l0, energy0) = momentum_energy(0);
    let mut moved = 0.0_f64;
    for k in 1..TUMBLE_SAMPLES {
        let (l, energy) = momentum_energy(k);
        assert!((l - l0).norm() < 1e-10 * l0.norm(), "k={k}: {l} vs {l0}");
        assert!((energy - energy0).abs() < 1e-10 * energy0);
        moved =
            moved.max((Vector3::new(v[6 * k + 3], v[6 * k + 4], v[6 * k + 5]) - Vector3::new(1.0, -0.5, 2.0)).norm());
    }
    // The rates do change (the test is not trivially constant).
    assert!(moved > 0.1, "{moved}");
}

/// Samples a circle, computes the required wrenches and tensions (A·t = w, Exact method nearest
/// to `reference`), simulates from the true initial state and returns the largest position
/// error over the samples. `debias` subtracts the mean interpolation error h²/12·ẗ from the
/// samples (ẗ by second differences).
fn reproduce_circle(
    robot: &Robot,
    path: &Path,
    rate: f64,
    substeps: usize,
    reference: Option<&[f64]>,
    debias: bool,
) -> f64 {
    let duration = 10.0;
    let motion = robot.motion();
    let (dof, n) = (robot.dof(), robot.n_cables());
    let samples = sample_count(duration, rate).unwrap();
    let mut time = vec![0.0; samples];
    let (mut p, mut pv, mut pa) = (
        vec![Vector3::zeros(); samples],
        vec![Vector3::zeros(); samples],
        vec![Vector3::zeros(); samples],
    );
    sample(path, duration, rate, &mut time, &mut p, &mut pv, &mut pa).unwrap();
    let coordinates = |x: &Vector3<f64>| -> Vec<f64> {
        motion
            .coordinates()
            .iter()
            .map(|&i| if i < 3 { x[i] } else { 0.0 })
            .collect()
    };
    let mut data = robot.data();
    let mut ws = TensionWorkspace::new(dof, n);
    let mut tensions = vec![0.0; samples * n];
    let mut w = vec![0.0; dof];
    for k in 0..samples {
        let q = coordinates(&p[k]);
        robot
            .required_wrench_mut(&q, &coordinates(&pv[k]), &coordinates(&pa[k]), None, &mut w)
            .unwrap();
        robot.structure_matrix_mut(&q, CableModel::Pulley, &mut data).unwrap();
        let report = distribute(
            &data.structure,
            &w,
            robot.tension_min(),
            robot.tension_max(),
            Method::Exact,
            reference,
            &mut ws,
            &mut tensions[k * n..(k + 1) * n],
        )
        .unwrap();
        assert!(report.feasible, "sample {k}: {report:?}");
    }
    if debias {
        let raw = tensions.clone();
        for k in 0..samples {
            let c = k.clamp(1, samples - 2);
            for j in 0..n {
                let second = raw[(c + 1) * n + j] - 2.0 * raw[c * n + j] + raw[(c - 1) * n + j];
                tensions[k * n + j] = raw[k * n + j] - second / 12.0;
            }
        }
    }
    let (mut q, mut v) = (vec![0.0; samples * dof], vec![0.0; samples * dof]);
    robot
        .simulate(
            &coordinates(&p[0]),
            &coordinates(&pv[0]),
            &time,
            &tensions,
            CableModel::Pulley,
            None,
            substeps,
            &mut q,
            &mut v,
        )
        .unwrap();
    let mut worst = 0.0_f64;
    for k in 0..samples {
        let simulated = expand(motion, &q[k * dof..(k + 1) * dof]);
        let error = (split(&simulated).0 - p[k]).norm();
        worst = worst.max(error);
        // Orientation stays where it was.
        assert!(split(&simulated).1.norm() < 1e-6);
    }
    worst
}

/// Between samples the linear interpolant exceeds t*(s) by ½·ẗ*·(s − t_k)(t_k+1 − s) + O(h³), on
/// average h²/12·ẗ* (the trapezoid bias): the simulated motion is that of t* + h²/12·ẗ*, an O(h²)
/// error, while RK4's O((h/substeps)⁴) stays far below it. Subtracting the bias from the samples
/// must leave a fourth-order residual.
#[test]
fn simulation_reproduces_the_reference_circle() {
    let planar = presets::seed_planar(Design::Reflective);
    let spatial = presets::seed_spatial(Design::Reflective);
    let conventional = presets::seed_spatial(Design::Conventional);
    let mid: Vec<f64> = spatial
        .tension_min()
        .iter()
        .zip(spatial.tension_max())
        .map(|(lo, hi)| 0.5 * (lo + hi))
        .collect();
    let planar_circle = Path::new(
        Vector3::new(0.0, 0.30, 0.0),
        Plane::XY,
        Shape::Circle { diameter: 0.100 },
    )
    .unwrap();
    let spatial_circle = Path::new(
        Vector3::new(0.0, 0.0, 0.30),
        Plane::XY,
        Shape::Circle { diameter: 0.150 },
    )
    .unwrap();
    let cases: [(&str, &Robot, Path, Option<&[f64]>); 4] = [
        ("planar reflective, d = 100 mm", &planar, planar_circle, None),
        (
            "spatial reflective, d = 150 mm, min-norm",
            &spatial,
            spatial_circle,
            None,
        ),
        (
            "spatial reflective, d = 150 mm, nearest mid-range",
            &spatial,
            spatial_circle,
            Some(&mid),
        ),
        (
            "spatial conventional, d = 150 mm, min-norm",
            &conventional,
            spatial_circle,
            None,
        ),
    ];
    for (name, robot, path, reference) in cases {
        let e100 = reproduce_circle(robot, &path, 100.0, 4, reference, false);
        let e100_fine = reproduce_circle(robot, &path, 100.0, 16, reference, false);
        let e200 = reproduce_circle(robot, &path, 200.0, 4, reference, false);
        let e400 = reproduce_circle(robot, &path, 400.0, 4, reference, false);
        let e100_debiased = reproduce_circle(robot, &path, 100.0, 4, reference, true);
        let e200_debiased = reproduce_circle(robot, &path, 200.0, 4, reference, true);
        println!(
            "{name}: max position error 100 Hz {e100:.4e} m (16 substeps {e100_fine:.4e}), 200 Hz {e200:.4e}, \
             400 Hz {e400:.4e}; ratios {:.4} {:.4}; debiased 100 Hz {e100_debiased:.4e}, 200 Hz {e200_debiased:.4e}",
            e100 / e200,
            e200 / e400
        );
        assert!(e100 < 1e-6, "{name}: {e100}");
        // The integrator is not the limit: 4 and 16 substeps agree.
        assert!((e100_fine - e100).abs() < 1e-3 * e100, "{name}: {e100} vs {e100_fine}");
        // Second order in the sample spacing.
        for ratio in [e100 / e200, e200 / e400] {
            assert!((ratio - 4.0).abs() < 0.05, "{name}: ratio {ratio}");
        }
        // Removing the interpolation bias removes the error (what is left is fourth order).
        assert!(e100_debiased < 1e-3 * e100, "{name}: {e100_debiased}");
        assert!((e100_debiased / e200_debiased - 16.0).abs() < 1.0, "{name}");
    }
}

// ---------------------------------------------------------------------------------------------
// Validation

#[test]
fn required_wrench_rejects_bad_input() {
    let robot = box_robot(Motion::R1T3, general_inertia());
    let ok = [0.0; 4];
    let mut out = [0.0; 4];
    let nan = [0.0, f64::NAN, 0.0, 0.0];
    type Case<'a> = (&'a [f64], &'a [f64], &'a [f64], Option<&'a [f64]>, &'static str);
    let cases: [Case; 8] = [
        (&ok[..3], &ok, &ok, None, "q"),
        (&nan, &ok, &ok, None, "q"),
        (&ok, &ok[..3], &ok, None, "velocity"),
        (&ok, &[f64::INFINITY; 4], &ok, None, "velocity"),
        (&ok, &ok, &[0.0; 5], None, "acceleration"),
        (&ok, &ok, &nan, None, "acceleration"),
        (&ok, &ok, &ok, Some(&ok[..2]), "external"),
        (&ok, &ok, &ok, Some(&nan), "external"),
    ];
    for (q, v, a, e, argument) in cases {
        let error = robot.required_wrench_mut(q, v, a, e, &mut out).unwrap_err();
        let named = match error {
            CdprError::WrongLength { argument, .. } | CdprError::NonFinite { argument } => argument,
            other => panic!("{other:?}"),
        };
        assert_eq!(named, argument);
    }
    assert!(matches!(
        robot.required_wrench_mut(&ok, &ok, &ok, None, &mut [0.0; 3]),
        Err(CdprError::WrongLength { argument: "out", .. })
    ));
}

#[test]
fn simulate_rejects_bad_input() {
    let robot = presets::seed_planar(Design::Conventional);
    let (q0, v0) = ([0.0, 0.3], [0.0, 0.0]);
    let time = [0.0, 0.1, 0.2];
    let tensions = [0.5; 6];
    let run = |q0: &[f64], v0: &[f64], time: &[f64], tensions: &[f64], external: Option<&[f64]>, substeps: usize| {
        let (mut q, mut v) = (vec![0.0; 2 * time.len()], vec![0.0; 2 * time.len()]);
        robot.simulate(
            q0,
            v0,
            time,
            tensions,
            CableModel::Point,
            external,
            substeps,
            &mut q,
            &mut v,
        )
    };
    assert!(run(&q0, &v0, &time, &tensions, None, 2).is_ok());
    let invalid = |r: Result<SimulationReport>| match r {
        Err(CdprError::InvalidArgument { argument, .. })
        | Err(CdprError::WrongLength { argument, .. })
        | Err(CdprError::NonFinite { argument }) => argument,
        other => panic!("{other:?}"),
    };
    assert_eq!(invalid(run(&[0.0], &v0, &time, &tensions, None, 2)), "q0");
    assert_eq!(invalid(run(&q0, &[f64::NAN, 0.0], &time, &tensions, None, 2)), "v0");
    assert_eq!(invalid(run(&q0, &v0, &[], &[], None, 2)), "time");
    assert_eq!(invalid(run(&q0, &v0, &[0.0, 0.1, 0.1], &tensions, None, 2)), "time");
    assert_eq!(invalid(run(&q0, &v0, &[0.0, 0.2, 0.1], &tensions, None, 2)), "time");
    assert_eq!(
        invalid(run(&q0, &v0, &[0.0, f64::NAN, 0.1], &tensions, None, 2)),
        "time"
    );
    assert_eq!(invalid(run(&q0, &v0, &time, &tensions[..5], None, 2)), "tensions");
    assert_eq!(
        invalid(run(&q0, &v0, &time, &[0.5, 0.5, -0.1, 0.5, 0.5, 0.5], None, 2)),
        "tensions"
    );
    assert_eq!(
        invalid(run(&q0, &v0, &time, &[0.5, 0.5, f64::NAN, 0.5, 0.5, 0.5], None, 2)),
        "tensions"
    );
    assert_eq!(invalid(run(&q0, &v0, &time, &tensions, Some(&[0.0]), 2)), "external");
    assert_eq!(invalid(run(&q0, &v0, &time, &tensions, None, 0)), "substeps");
    let (mut q, mut v) = (vec![0.0; 6], vec![0.0; 5]);
    let r = robot.simulate(&q0, &v0, &time, &tensions, CableModel::Point, None, 1, &mut q, &mut v);
    assert_eq!(invalid(r), "out_v");

    // One sample: no step, the initial state is the output.
    let (mut q, mut v) = (vec![f64::NAN; 2], vec![f64::NAN; 2]);
    let report = robot
        .simulate(
            &q0,
            &[0.1, 0.2],
            &[3.0],
            &[1.0, 1.0],
            CableModel::Point,
            None,
            4,
            &mut q,
            &mut v,
        )
        .unwrap();
    assert_eq!(
        report,
        SimulationReport {
            steps: 0,
            evaluations: 0
        }
    );
    assert_eq!((q, v), (q0.to_vec(), vec![0.1, 0.2]));
}

#[test]
fn rotational_motion_needs_inertia_and_a_regular_euler_map() {
    // The planar presets carry no I_xx, I_yy: fine for 2T, an error for a rotation about z when
    // I_zz = 0 too.
    let zero = Matrix3::zeros();
    let time = [0.0, 0.1];
    for motion in Motion::ALL {
        let robot = box_robot(motion, zero);
        let (dof, n) = (robot.dof(), robot.n_cables());
        let (mut q, mut v) = (vec![0.0; 2 * dof], vec![0.0; 2 * dof]);
        let tensions = vec![0.1; 2 * n];
        let result = robot.simulate(
            &vec![0.0; dof],
            &vec![0.0; dof],
            &time,
            &tensions,
            CableModel::Point,
            None,
            1,
            &mut q,
            &mut v,
        );
        let rotates = motion.coordinates().iter().any(|&i| i >= 3);
        match result {
            Ok(_) => assert!(!rotates, "{motion:?}"),
            Err(CdprError::InvalidArgument { argument, .. }) => {
                assert!(rotates, "{motion:?}");
                assert_eq!(argument, "inertia");
            }
            Err(other) => panic!("{other:?}"),
        }
        // Inverse dynamics needs no inverse: a zero inertia gives zero moments.
        let mut w = vec![f64::NAN; dof];
        robot
            .required_wrench_mut(&vec![0.0; dof], &vec![1.0; dof], &vec![1.0; dof], None, &mut w)
            .unwrap();
    }
    // 3R3T at φy = π/2: E is singular.
    let robot = box_robot(Motion::R3T3, general_inertia());
    let mut data = robot.data();
    let q = [0.0, 0.0, 0.0, 0.1, FRAC_PI_2, 0.2];
    let mut acc = [0.0; 6];
    let error = robot
        .forward_dynamics_mut(&q, &[0.0; 6], &[1.0; 8], CableModel::Point, None, &mut data, &mut acc)
        .unwrap_err();
    assert!(
        matches!(error, CdprError::InvalidArgument { argument: "q", .. }),
        "{error:?}"
    );
    // Near it but regular: fine.
    let q = [0.0, 0.0, 0.0, 0.1, FRAC_PI_2 - 1e-6, 0.2];
    robot
        .forward_dynamics_mut(&q, &[0.0; 6], &[1.0; 8], CableModel::Point, None, &mut data, &mut acc)
        .unwrap();
}

// ---------------------------------------------------------------------------------------------
// Centre of mass off the platform origin

/// `robot` with its centre of mass at `c` (platform frame) and gravity `gravity`.
fn with_centre_of_mass(robot: &Robot, c: Vector3<f64>, gravity: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.centre_of_mass = c;
    spec.gravity = gravity;
    Robot::new(spec).unwrap()
}

fn offset(motion: Motion) -> Vector3<f64> {
    if motion.is_planar() {
        Vector3::new(0.07, -0.04, 0.0)
    } else {
        Vector3::new(0.07, -0.04, 0.05)
    }
}

#[test]
fn offset_centre_of_mass_obeys_newton_euler_at_the_centre_of_mass() {
    // Along q(t) = q0 + a·sin t, by finite differences of the trajectory only: the centre of
    // mass x_c = p + R·c, its momentum m·ẋ_c and the angular momentum about it, L = I_w·ω
    // (ω from ω̂ = Ṙ·Rᵀ). The cable wrench must give m·ẍ_c = f + m·g and, about the centre of
    // mass, τ − (R·c) × f = dL/dt (gravity has no moment there).
    let mut rng = Rng(17);
    for motion in [Motion::R1T2, Motion::R1T3, Motion::R3T3] {
        let robot = with_centre_of_mass(&box_robot(motion, general_inertia()), offset(motion), 9.81);
        let coordinates = motion.coordinates();
        for _ in 0..10 {
            let q0 = rng.vector(robot.dof(), -1.0, 1.0);
            let amp = rng.vector(robot.dof(), -1.0, 1.0);
            let path = |t: f64| -> [f64; 6] {
                let q: Vec<f64> = q0.iter().zip(&amp).map(|(q, a)| q + a * t.sin()).collect();
                expand(motion, &q)
            };
            let rotation = |t: f64| {
                let q = path(t);
                rotation_matrix(&Vector3::new(q[3], q[4], q[5]))
            };
            let centre = |t: f64| {
                let q = path(t);
                Vector3::new(q[0], q[1], q[2]) + rotation(t) * robot.centre_of_mass()
            };
            let omega = |t: f64| vee(&(derivative(rotation, t, 2e-3) * rotation(t).transpose()));
            let momentum = |t: f64| {
                let r = rotation(t);
                r * robot.inertia() * r.transpose() * omega(t)
            };
            let t = rng.uniform(0.0, 6.0);
            let q: Vec<f64> = q0.iter().zip(&amp).map(|(q, a)| q + a * t.sin()).collect();
            let v: Vec<f64> = amp.iter().map(|a| a * t.cos()).collect();
            let a: Vec<f64> = amp.iter().map(|a| -a * t.sin()).collect();
            let w = required(&robot, &q, &v, &a, None);
            let force = (derivative(|s| derivative(centre, s, 3e-3), t, 3e-3) - robot.gravity_vector()) * robot.mass();
            let torque = derivative(momentum, t, 5e-3) + (rotation(t) * robot.centre_of_mass()).cross(&force);
            for (row, &index) in coordinates.iter().enumerate() {
                let expected = if index < 3 { force[index] } else { torque[index - 3] };
                assert!(
                    (w[row] - expected).abs() < 1e-8,
                    "{motion:?} row {row}: {} vs {expected}",
                    w[row]
                );
            }
        }
    }
}

#[test]
fn a_platform_hanging_at_rest_with_an_offset_centre_of_mass() {
    // 3R3T turned by φz = π/2: c = (0.1, 0, 0) lies at R·c = (0, 0.1, 0). Gravity's moment about
    // the origin is (R·c) × m·g = (0, 0.1, 0) × (0, 0, −19.62) = (−1.962, 0, 0), so the cables
    // must supply τ = (R·c) × m·(−g) = (1.962, 0, 0) and f = (0, 0, 19.62).
    let robot = with_centre_of_mass(
        &box_robot(Motion::R3T3, general_inertia()),
        Vector3::new(0.1, 0.0, 0.0),
        9.81,
    );
    let q = [0.01, -0.02, 0.03, 0.0, 0.0, FRAC_PI_2];
    let mut w = [f64::NAN; 6];
    robot.static_wrench(&q, None, &mut w).unwrap();
    let expected = [0.0, 0.0, 19.62, 1.962, 0.0, 0.0];
    for (got, want) in w.iter().zip(expected) {
        assert!((got - want).abs() < 1e-12, "{w:?}");
    }
    // The same as the rest case of the inverse dynamics.
    assert_eq!(required(&robot, &q, &[0.0; 6], &[0.0; 6], None), w.to_vec());
    // 1R2T (y up) at φ = 0 with c = (0.05, 0): τz = 0.05 · m·g = 0.981; at φ = π/2 the centre
    // of mass is straight above the origin and τz = 0.
    let planar = with_centre_of_mass(
        &box_robot(Motion::R1T2, general_inertia()),
        Vector3::new(0.05, 0.0, 0.0),
        9.81,
    );
    let mut w = [f64::NAN; 3];
    planar.static_wrench(&[0.0, 0.0, 0.0], None, &mut w).unwrap();
    assert!(
        (w[0]).abs() < 1e-15 && (w[1] - 19.62).abs() < 1e-12 && (w[2] - 0.981).abs() < 1e-12,
        "{w:?}"
    );
    planar.static_wrench(&[0.0, 0.0, FRAC_PI_2], None, &mut w).unwrap();
    assert!(w[2].abs() < 1e-15, "{w:?}");
    // Translation-only motions: the mechanism holds the moment; the force rows are m·(−g).
    let t3 = with_centre_of_mass(
        &box_robot(Motion::T3, general_inertia()),
        Vector3::new(0.1, 0.2, 0.3),
        9.81,
    );
    let mut w = [f64::NAN; 3];
    t3.static_wrench(&[0.1, 0.0, 0.0], None, &mut w).unwrap();
    assert_eq!(w, [0.0, 0.0, 19.62]);
}

#[test]
fn forward_dynamics_inverts_the_required_wrench_with_an_offset_centre_of_mass() {
    let mut rng = Rng(23);
    for motion in Motion::ALL {
        let robot = with_centre_of_mass(&box_robot(motion, general_inertia()), offset(motion), 9.81);
        let (dof, n) = (robot.dof(), robot.n_cables());
        assert_forward_dynamics_inverts_required(&robot, &mut rng, 1e-11, |rng, data, q, v| {
            // And the other way: the acceleration that a required wrench asks for comes back.
            let wanted = rng.vector(dof, -3.0, 3.0);
            let w = required(&robot, q, v, &wanted, None);
            let mut acc = vec![f64::NAN; dof];
            // Cables off, the required wrench as the external one.
            robot
                .forward_dynamics_mut(q, v, &vec![0.0; n], CableModel::Point, Some(&w), data, &mut acc)
                .unwrap();
            for (got, want) in acc.iter().zip(&wanted) {
                assert!(
                    (got - want).abs() < 1e-10 * (1.0 + want.abs()),
                    "{motion:?}: {acc:?} vs {wanted:?}"
                );
            }
        });
    }
}

#[test]
fn tumbling_with_an_offset_centre_of_mass_conserves_momenta_and_energy() {
    // 3R3T, no gravity, no cable force, c ≠ 0: the centre of mass moves at constant velocity
    // ṗ + ω × (R·c), the angular momentum about it (I_w·ω) is constant, and so is the energy
    // ½·m·|ẋ_c|² + ½·ωᵀ·I_w·ω. The platform origin itself does not move uniformly.
    let robot = with_centre_of_mass(
        &box_robot(Motion::R3T3, general_inertia()),
        Vector3::new(0.1, -0.05, 0.08),
        0.0,
    );
    let (q, v) = tumble(&robot, [0.1, -0.2, 0.05, 1.0, -0.5, 2.0]);
    let state = |k: usize| {
        let (r, omega, l) = spin(&robot, &q, &v, k);
        let com = r * robot.centre_of_mass();
        let velocity = Vector3::new(v[6 * k], v[6 * k + 1], v[6 * k + 2]) + omega.cross(&com);
        let energy = 0.5 * robot.mass() * velocity.norm_squared() + 0.5 * omega.dot(&l);
        let origin_velocity = Vector3::new(v[6 * k], v[6 * k + 1], v[6 * k + 2]);
        (velocity, l, energy, origin_velocity)
    };
    let (v_c0, l0, energy0, origin0) = state(0);
    let mut origin_change = 0.0_f64;
    for k in 1..TUMBLE_SAMPLES {
        let (v_c, l, energy, origin) = state(k);
        assert!((v_c - v_c0).norm() < 1e-10, "k={k}: {v_c} vs {v_c0}");
        assert!((l - l0).norm() < 1e-10 * l0.norm(), "k={k}: {l} vs {l0}");
        assert!((energy - energy0).abs() < 1e-10 * energy0);
        origin_change = origin_change.max((origin - origin0).norm());
    }
    assert!(origin_change > 0.05, "{origin_change}");
}
