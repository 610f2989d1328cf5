//! Cable mechanics against independent references: IK∘FK round trips, finite differences of
//! the cable wrench, closed-form catenaries and the limits ρ → 0 and EA → ∞.

use cdpr::cables::{catenary, solve_catenary};
use cdpr::presets::{self, Design};
use cdpr::tensions::Method;
use cdpr::{CableKind, CableModel, CableWorkspace, Cables, EquilibriumOptions, Robot};

fn with_cables(robot: &Robot, ea: f64, rho: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), ea, rho));
    Robot::new(spec).unwrap()
}

/// Steel wire rope, 6 mm: EA ≈ 2.8 MN, 0.15 kg/m. Dyneema, 2 mm: EA ≈ 100 kN, 2.5 g/m.
const STEEL: (f64, f64) = (2.8e6, 0.15);
const DYNEEMA: (f64, f64) = (1.0e5, 0.0025);

fn round_trip(robot: &Robot, q: &[f64], kind: CableKind, model: CableModel) -> f64 {
    let mut ws = CableWorkspace::new(robot);
    let report = robot
        .unstrained_lengths_mut(q, kind, model, Method::Exact, None, &mut ws)
        .unwrap();
    assert!(report.feasible, "{report:?} {:?}", ws.tensions);
    let l0 = ws.unstrained.clone();
    let mut fk = CableWorkspace::new(robot);
    let mut out = vec![0.0; robot.dof()];
    let eq = robot
        .equilibrium_mut(
            &l0,
            kind,
            model,
            None,
            None,
            &EquilibriumOptions::default(),
            &mut fk,
            &mut out,
        )
        .unwrap();
    assert!(eq.converged, "{eq:?}");
    // The equilibrium's tensions are the IK's.
    for (a, b) in fk.tensions.iter().zip(&ws.tensions) {
        assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "{a} vs {b}");
    }
    out.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

#[test]
fn elastic_and_sagging_round_trips_on_the_6dof_robot() {
    let base = presets::example_6dof();
    let poses: [[f64; 6]; 3] = [
        [0.0, 0.0, 1.5, 0.0, 0.0, 0.0],
        [1.5, -1.0, 2.0, 0.05, -0.04, 0.1],
        [-2.0, 1.5, 1.0, -0.03, 0.02, -0.2],
    ];
    // 6 mm steel weighs 12 N over the 8 m lower spans: more than the preset's 10 N minimum
    // tension can hold up (no catenary exists), so the steel robot gets t_min = 60 N.
    let mut heavy = base.spec().clone();
    heavy.t_min = vec![60.0; 8];
    let heavy = Robot::new(heavy).unwrap();
    for (robot, (ea, rho)) in [(&heavy, STEEL), (&base, DYNEEMA)] {
        let robot = with_cables(robot, ea, rho);
        for q in &poses {
            for kind in [CableKind::Elastic, CableKind::Sagging] {
                let err = round_trip(&robot, q, kind, CableModel::Point);
                assert!(err <= 1e-9, "{kind:?} EA={ea} at {q:?}: {err:e}");
            }
        }
    }
}

#[test]
fn round_trips_on_the_seed_presets() {
    for design in [Design::Conventional, Design::Reflective] {
        let planar = with_cables(&presets::seed_planar(design), 200.0, 1e-4);
        let spatial = with_cables(&presets::seed_spatial(design), 500.0, 1e-4);
        for (robot, q) in [
            (&planar, vec![0.03, 0.28]),
            (&planar, vec![-0.04, 0.33]),
            (&spatial, vec![0.03, -0.02, 0.31, 0.05]),
        ] {
            for model in [CableModel::Point, CableModel::Pulley] {
                let err = round_trip(robot, &q, CableKind::Elastic, model);
                assert!(err <= 1e-9, "{design:?} {model:?} at {q:?}: {err:e}");
            }
            let err = round_trip(robot, &q, CableKind::Sagging, CableModel::Point);
            assert!(err <= 1e-9, "{design:?} sagging at {q:?}: {err:e}");
        }
    }
}

#[test]
fn elastic_unstrained_lengths_are_the_closed_form() {
    let robot = with_cables(&presets::example_6dof(), STEEL.0, 0.0);
    let q = [0.5, 0.3, 1.8, 0.02, 0.0, 0.1];
    let mut ws = CableWorkspace::new(&robot);
    robot
        .unstrained_lengths_mut(&q, CableKind::Elastic, CableModel::Point, Method::Exact, None, &mut ws)
        .unwrap();
    let mut data = robot.data();
    robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
    for i in 0..8 {
        let (l, l0, t) = (data.lengths()[i], ws.unstrained[i], ws.tensions[i]);
        assert!((STEEL.0 * (l - l0) / l0 - t).abs() <= 1e-8 * t.max(1.0));
    }
}

/// Cable wrench at fixed L0 (motion rows).
fn wrench(robot: &Robot, q: &[f64], l0: &[f64], kind: CableKind, ws: &mut CableWorkspace) -> Vec<f64> {
    assert!(robot.cable_state_mut(q, l0, kind, CableModel::Point, ws).unwrap());
    let mut w = vec![0.0; robot.dof()];
    robot.cable_wrench_of(ws, &mut w).unwrap();
    w
}

#[test]
fn stiffness_matches_finite_differences_of_the_cable_wrench() {
    let cases: Vec<(Robot, Vec<f64>)> = vec![
        (
            with_cables(&presets::example_6dof(), 2e5, 0.02),
            vec![0.8, -0.6, 1.9, 0.1, -0.08, 0.3],
        ),
        (
            with_cables(&presets::seed_spatial(Design::Conventional), 300.0, 0.002),
            vec![0.02, 0.01, 0.32, 0.2],
        ),
        (
            with_cables(
                &presets::seed_spatial_with(Design::Conventional, 0.03, nalgebra::Vector3::z(), cdpr::Motion::R3T3)
                    .unwrap(),
                300.0,
                0.002,
            ),
            vec![0.02, 0.01, 0.32, 0.05, -0.04, 0.2],
        ),
        (
            with_cables(&presets::seed_planar(Design::Conventional), 150.0, 0.003),
            vec![0.03, 0.28],
        ),
    ];
    for (robot, q) in &cases {
        let dof = robot.dof();
        for kind in [CableKind::Elastic, CableKind::Sagging] {
            let mut ws = CableWorkspace::new(robot);
            robot
                .unstrained_lengths_mut(q, kind, CableModel::Point, Method::Exact, None, &mut ws)
                .unwrap();
            let (l0, t) = (ws.unstrained.clone(), ws.tensions.clone());
            let mut k = vec![0.0; dof * dof];
            robot
                .stiffness_matrix_mut(q, &t, kind, CableModel::Point, &mut ws, &mut k)
                .unwrap();
            // δx = [δp; δθ] with δθ a world rotation vector: move the pose by exp([δθ]) R.
            let full = cdpr::pose::expand_coordinates(robot.motion(), q);
            let rotation = cdpr::pose::rotation_matrix(&nalgebra::Vector3::new(full[3], full[4], full[5]));
            let idx = robot.motion().coordinates();
            for (col, &j) in idx.iter().enumerate() {
                let h = 1e-6;
                let mut sides = Vec::new();
                for sign in [1.0, -1.0] {
                    let mut delta = nalgebra::Vector6::zeros();
                    delta[j] = sign * h;
                    let r = nalgebra::Rotation3::new(delta.fixed_rows::<3>(3).into_owned()).into_inner() * rotation;
                    let (rx, ry, rz) = nalgebra::Rotation3::from_matrix_unchecked(r).euler_angles();
                    let moved = [full[0] + delta[0], full[1] + delta[1], full[2] + delta[2], rx, ry, rz];
                    let qm: Vec<f64> = idx.iter().map(|&i| moved[i]).collect();
                    sides.push(wrench(robot, &qm, &l0, kind, &mut ws));
                }
                let scale = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for row in 0..dof {
                    let fd = -(sides[0][row] - sides[1][row]) / (2.0 * h);
                    let an = k[row * dof + col];
                    assert!(
                        (fd - an).abs() <= 1e-5 * scale,
                        "{kind:?} {} K[{row},{col}] = {an}, FD {fd}",
                        robot.name().unwrap_or("")
                    );
                }
            }
        }
    }
}

#[test]
fn sagging_tends_to_elastic_as_the_mass_vanishes() {
    let base = presets::example_6dof();
    let q = [1.0, 0.5, 1.7, 0.02, -0.03, 0.1];
    let elastic = with_cables(&base, STEEL.0, 0.0);
    let mut ws = CableWorkspace::new(&elastic);
    elastic
        .unstrained_lengths_mut(&q, CableKind::Elastic, CableModel::Point, Method::Exact, None, &mut ws)
        .unwrap();
    let reference = ws.unstrained.clone();
    let mut previous = f64::INFINITY;
    for rho in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        let robot = with_cables(&base, STEEL.0, rho);
        let mut ws = CableWorkspace::new(&robot);
        robot
            .unstrained_lengths_mut(&q, CableKind::Sagging, CableModel::Point, Method::Exact, None, &mut ws)
            .unwrap();
        let diff = ws
            .unstrained
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // The tangents turn by O(ρ) and the sag takes O(ρ²): ten times lighter, at least
        // five times closer.
        assert!(diff < previous / 5.0, "rho {rho}: {diff:e} after {previous:e}");
        previous = diff;
    }
    assert!(previous < 1e-9);
    // ρ = 0 exactly is the elastic model itself.
    let massless = with_cables(&base, STEEL.0, 0.0);
    let mut ws = CableWorkspace::new(&massless);
    massless
        .unstrained_lengths_mut(&q, CableKind::Sagging, CableModel::Point, Method::Exact, None, &mut ws)
        .unwrap();
    for (a, b) in ws.unstrained.iter().zip(&reference) {
        assert!((a - b).abs() <= 1e-12 * b);
    }
}

#[test]
fn catenary_limits_and_the_level_span() {
    // Level span, inextensible: L0 = 2H/w·sinh(wX/2H), sag = H/w·(cosh(wX/2H) − 1).
    let (h, w, x): (f64, f64, f64) = (40.0, 2.5, 12.0);
    let l0 = 2.0 * h / w * (w * x / (2.0 * h)).sinh();
    let (fx, fz, ok) = solve_catenary(l0, x, 0.0, 0.0, w, None);
    assert!(ok);
    assert!(
        (fx - h).abs() < 1e-8 * h && (fz - w * l0 / 2.0).abs() < 1e-8 * h,
        "{fx} {fz}"
    );
    // The half cable from the platform end to the lowest point: it ends where V = 0.
    let (half_x, half_z, _) = catenary(h, 0.0, l0 / 2.0, 0.0, w);
    let sag = h / w * ((w * x / (2.0 * h)).cosh() - 1.0);
    assert!((half_x - x / 2.0).abs() < 1e-12 * x);
    assert!((half_z + sag).abs() < 1e-12 * x, "{half_z} vs {}", -sag);
    // EA → ∞: the elastic catenary's forces tend to the inextensible one's.
    let mut previous = f64::INFINITY;
    for ea in [1e6, 1e8, 1e10] {
        let (fxe, fze, ok) = solve_catenary(l0, x, 0.0, 1.0 / ea, w, None);
        assert!(ok);
        // At fixed L0 a stiffer cable pulls harder on the same span; the difference ∝ 1/EA.
        let diff = (fxe - fx).abs() + (fze - fz).abs();
        assert!(diff < previous / 50.0, "EA {ea}: {diff:e}");
        previous = diff;
    }
    assert!(previous < 1e-5);
}

#[test]
fn sagging_unstrained_lengths_are_an_equilibrium() {
    // Too little tension for a heavy cable: no catenary, and the IK says so.
    let steel = with_cables(&presets::example_6dof(), STEEL.0, STEEL.1);
    let mut ws = CableWorkspace::new(&steel);
    let report = steel
        .unstrained_lengths_mut(
            &[0.8, -0.6, 1.9, 0.1, -0.08, 0.3],
            CableKind::Sagging,
            CableModel::Point,
            Method::Exact,
            None,
            &mut ws,
        )
        .unwrap();
    assert!(!report.feasible);
    // The fixed point's L0, put back into the catenaries at the pose, balance gravity.
    let robot = with_cables(&presets::example_6dof(), DYNEEMA.0, 0.05);
    let q = [1.0, -1.2, 2.1, 0.04, 0.03, -0.15];
    let mut ws = CableWorkspace::new(&robot);
    let report = robot
        .unstrained_lengths_mut(&q, CableKind::Sagging, CableModel::Point, Method::Exact, None, &mut ws)
        .unwrap();
    assert!(report.feasible && report.iterations > 1, "{report:?}");
    let l0 = ws.unstrained.clone();
    let mut check = CableWorkspace::new(&robot);
    let w = wrench(&robot, &q, &l0, CableKind::Sagging, &mut check);
    let mut need = vec![0.0; 6];
    robot.static_wrench(&q, None, &mut need).unwrap();
    let err = w.iter().zip(&need).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7, "{w:?} vs {need:?}");
    // And the sag is real: the catenary needs more cable than the chord minus the stretch.
    let mut data = robot.data();
    robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
    assert!((0..8).any(|i| l0[i] > data.lengths()[i] / (1.0 + ws.tensions[i] / DYNEEMA.0) + 1e-6));
}

#[test]
fn natural_frequency_of_a_planar_two_cable_robot_by_hand() {
    // 2T robot, two horizontal cables from (±1, 0) to the origin, no gravity: K = diag(2EA/L0, 2t/l).
    let mut spec = cdpr::RobotSpec::point(
        cdpr::Motion::T2,
        vec![
            nalgebra::Vector3::new(-1.0, 0.0, 0.0),
            nalgebra::Vector3::new(1.0, 0.0, 0.0),
        ],
        vec![nalgebra::Vector3::zeros(); 2],
    );
    spec.gravity = 0.0;
    spec.mass = 2.0;
    spec.cables = Some(Cables::uniform(2, 1000.0, 0.0));
    let robot = Robot::new(spec).unwrap();
    let t = [10.0, 10.0];
    let mut ws = CableWorkspace::new(&robot);
    let mut f = [0.0; 2];
    robot
        .natural_frequencies_mut(&[0.0, 0.0], &t, CableKind::Elastic, CableModel::Point, &mut ws, &mut f)
        .unwrap();
    let l0 = 1.0 / (1.0 + 10.0 / 1000.0);
    let axial = 2.0 * 1000.0 / l0;
    let lateral = 2.0 * 10.0 / 1.0;
    let two_pi = 2.0 * std::f64::consts::PI;
    assert!((f[0] - (lateral / 2.0f64).sqrt() / two_pi).abs() < 1e-9);
    assert!((f[1] - (axial / 2.0f64).sqrt() / two_pi).abs() < 1e-9);
}

#[test]
fn cables_in_robot_files_round_trip_and_are_checked() {
    let mut spec = presets::example_6dof().spec().clone();
    spec.cables = Some(Cables {
        axial_stiffness: vec![1.0e5, 2.0e5, 3.1e5, f64::INFINITY, 1.0e5, 1.0e5, 0.1 + 0.2, 7.0],
        linear_mass: vec![0.0025, 0.0, 0.1, 0.2, 0.3, 1.0 / 3.0, 0.0, 0.0],
        diameter: vec![0.0; 8],
        layer: vec![0.0; 8],
        damping: vec![0.0; 8],
    });
    let robot = Robot::new(spec).unwrap();
    assert_eq!(Robot::from_toml_str(&robot.to_toml_string()).unwrap(), robot);
    assert_eq!(Robot::from_json_str(&robot.to_json_string()).unwrap(), robot);
    let base = presets::example_6dof().to_toml_string();
    let scalar = format!("{base}\n[cables]\naxial_stiffness = 1e5\nlinear_mass = 0.01\n");
    let read = Robot::from_toml_str(&scalar).unwrap();
    assert_eq!(read.cables().unwrap(), &Cables::uniform(8, 1e5, 0.01));
    let unknown = format!("{base}\n[cables]\naxial_stiffness = 1e5\ncolour = 0.002\n");
    let message = Robot::from_toml_str(&unknown).unwrap_err().to_string();
    assert!(
        message.contains("cables.colour") && message.contains("unknown"),
        "{message}"
    );
    let negative = format!("{base}\n[cables]\naxial_stiffness = [1e5, 1e5, -1, 1e5, 1e5, 1e5, 1e5, 1e5]\n");
    let message = Robot::from_toml_str(&negative).unwrap_err().to_string();
    assert!(message.contains("cables.axial_stiffness[2]"), "{message}");
    let short = format!("{base}\n[cables]\naxial_stiffness = [1e5, 1e5]\n");
    assert!(Robot::from_toml_str(&short)
        .unwrap_err()
        .to_string()
        .contains("cables.axial_stiffness"));
    // Rigid robots have no cables table at all.
    assert!(!base.contains("cables"));
}

#[test]
fn elastic_equilibrium_needs_finite_stiffness_and_reports_bad_input() {
    let rigid = presets::example_6dof();
    let mut ws = CableWorkspace::new(&rigid);
    let mut out = [0.0; 6];
    let err = rigid
        .equilibrium_mut(
            &[7.0; 8],
            CableKind::Elastic,
            CableModel::Point,
            None,
            None,
            &EquilibriumOptions::default(),
            &mut ws,
            &mut out,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("axial_stiffness"), "{err}");
    let robot = with_cables(&rigid, 1e5, 0.0);
    let err = robot
        .equilibrium_mut(
            &[7.0, 7.0, -1.0, 7.0, 7.0, 7.0, 7.0, 7.0],
            CableKind::Elastic,
            CableModel::Point,
            None,
            None,
            &EquilibriumOptions::default(),
            &mut ws,
            &mut out,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("unstrained_lengths[2]"), "{err}");
    // Iteration bound honoured, and the flag says so.
    let mut ik = CableWorkspace::new(&robot);
    robot
        .unstrained_lengths_mut(
            &[1.0, 0.0, 1.5, 0.0, 0.0, 0.0],
            CableKind::Elastic,
            CableModel::Point,
            Method::Exact,
            None,
            &mut ik,
        )
        .unwrap();
    let options = EquilibriumOptions {
        max_iterations: 1,
        ..Default::default()
    };
    let report = robot
        .equilibrium_mut(
            &ik.unstrained.clone(),
            CableKind::Elastic,
            CableModel::Point,
            None,
            None,
            &options,
            &mut ws,
            &mut out,
        )
        .unwrap();
    assert!(report.iterations <= 1);
    assert_eq!(
        report.converged,
        report.residual <= 1e-10 * (1.0 + 30.0 * 9.81 + ws.tensions.iter().sum::<f64>())
    );
}

/// Fuzz seed 2871059052881971639 (cable target): a guess with a huge angle (−1e300 rad) whose
/// unstrained lengths hold it. Wrapping −1e300 by the inexact 2π gives another rotation
/// (0.72 rad): `converged` and the residual must be those of the wrapped pose returned (a check
/// before the wrap would report 4e-10 N where the returned pose has 1045 N).
#[test]
fn equilibrium_from_a_huge_angle_reports_the_returned_pose() {
    let q = [
        -0.04008330581779168,
        0.01341870038762509,
        1.536865698900914,
        0.020728832456798768,
        -1e300,
        -0.0412071452829543,
    ];
    let mut converged = 0;
    for (robot, model) in [
        (presets::example_6dof(), CableModel::Point),
        (presets::example_6dof(), CableModel::Pulley),
    ] {
        let robot = with_cables(&robot, 1.0e5, 0.0);
        let mut ws = CableWorkspace::new(&robot);
        let report = robot
            .unstrained_lengths_mut(&q, CableKind::Elastic, model, Method::Exact, None, &mut ws)
            .unwrap();
        assert!(report.feasible, "{model:?}: {report:?}");
        let l0 = ws.unstrained.clone();
        let mut pose = vec![0.0; 6];
        let eq = robot
            .equilibrium_mut(
                &l0,
                CableKind::Elastic,
                model,
                Some(&q),
                None,
                &EquilibriumOptions::default(),
                &mut ws,
                &mut pose,
            )
            .unwrap();
        assert!(eq.converged, "{model:?}: {eq:?}");
        converged += 1;
        assert!(pose[3..].iter().all(|a| a.abs() <= std::f64::consts::PI), "{pose:?}");
        // The same rotation as the guess (the one whose cables hold it), and the position.
        let (r_guess, r_out) = (
            cdpr::pose::rotation_matrix(&nalgebra::Vector3::new(q[3], q[4], q[5])),
            cdpr::pose::rotation_matrix(&nalgebra::Vector3::new(pose[3], pose[4], pose[5])),
        );
        assert!((r_guess - r_out).norm() < 1e-9, "{model:?}: {pose:?}");
        assert!((0..3).all(|k| (pose[k] - q[k]).abs() < 1e-9), "{model:?}: {pose:?}");
        // The residual re-evaluated at the returned pose is the one reported.
        let (mut w, mut g) = (vec![0.0; 6], vec![0.0; 6]);
        assert!(robot
            .cable_state_mut(&pose, &l0, CableKind::Elastic, model, &mut ws)
            .unwrap());
        robot.cable_wrench_of(&ws, &mut w).unwrap();
        robot.static_wrench(&pose, None, &mut g).unwrap();
        let r = w.iter().zip(&g).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        assert!((r - eq.residual).abs() <= 1e-9 * (1.0 + r), "{model:?}: {r} vs {eq:?}");
    }
    assert_eq!(converged, 2);
}
