//! Hostile inputs to the public Rust API (tension feasibility, FK residuals, cable counts, huge
//! wrenches). Each class gets a result or a documented error, never a panic, an abort or a wrong
//! answer.

use cdpr::tensions::{distribute, Method, TensionWorkspace};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn exact(a: &DMatrix<f64>, w: &[f64], t_min: &[f64], t_max: &[f64]) -> (bool, Vec<f64>) {
    let (m, n) = a.shape();
    let mut ws = TensionWorkspace::new(m, n);
    let mut t = vec![0.0; n];
    let report = distribute(a, w, t_min, t_max, Method::Exact, None, &mut ws, &mut t).unwrap();
    (report.feasible, t)
}

/// `feasible` is True only when A·t = w and the bounds hold for the tensions returned.
fn assert_honest(a: &DMatrix<f64>, w: &[f64], t_min: &[f64], t_max: &[f64], t: &[f64]) {
    let r = a * DVector::from_column_slice(t) - DVector::from_column_slice(w);
    let scale = 1.0 + t.iter().map(|v| v.abs()).sum::<f64>() * a.amax() + w.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    assert!(r.norm() <= 1e-9 * scale, "residual {} scale {scale}", r.norm());
    for i in 0..t.len() {
        assert!(
            t[i] >= t_min[i] && t[i] <= t_max[i],
            "cable {i}: {} not in [{}, {}]",
            t[i],
            t_min[i],
            t_max[i]
        );
    }
}

/// The issue's example: feasible with t = (4, 6, 1, 1) for t_max = 100, so for every larger t_max.
#[test]
fn a_larger_upper_bound_keeps_the_issue_example_feasible() {
    let a = DMatrix::from_row_slice(2, 4, &[-2.0, 1.0, 1.0, 1.0, 2.0, -2.0, 0.0, 2.0]);
    let w = [0.0, -2.0];
    let t_min = [1.0; 4];
    for t_max in [100.0, 1e3, 1e5, 1e7, 1e15, 1e300, f64::INFINITY] {
        let (feasible, t) = exact(&a, &w, &t_min, &[t_max; 4]);
        assert!(feasible, "t_max = {t_max}: {t:?}");
        assert_honest(&a, &w, &t_min, &[t_max; 4], &t);
        // The minimum-norm feasible point is (4, 6, 1, 1) whatever the upper bound.
        for (got, want) in t.iter().zip([4.0, 6.0, 1.0, 1.0]) {
            assert!((got - want).abs() <= 1e-9, "t_max = {t_max}: {t:?}");
        }
    }
}

fn problem() -> impl Strategy<Value = (DMatrix<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..=6, 0usize..=4).prop_flat_map(|(m, extra)| {
        let n = m + extra;
        (
            prop::collection::vec(-1.0f64..1.0, m * n),
            prop::collection::vec(0.0f64..3.0, n),
            prop::collection::vec(0.0f64..1.0, n),
        )
            .prop_map(move |(a, t0, t_min)| {
                let a = DMatrix::from_column_slice(m, n, &a);
                // Wrenches from tensions above t_min: feasible for a large enough t_max.
                let t: Vec<f64> = t0.iter().zip(&t_min).map(|(x, lo)| x + lo).collect();
                let w = (&a * DVector::from_column_slice(&t)).as_slice().to_vec();
                (a, w, t_min)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// A larger upper bound never shrinks feasibility, and every claim is honest.
    #[test]
    fn feasibility_is_monotone_in_t_max((a, w, t_min) in problem()) {
        let n = a.ncols();
        let mut was_feasible = false;
        for t_max in [2.0, 10.0, 1e3, 1e5, 1e7, 1e12, f64::INFINITY] {
            let upper = vec![t_max; n];
            let (feasible, t) = exact(&a, &w, &t_min, &upper);
            prop_assert!(feasible || !was_feasible, "feasible below, infeasible at t_max = {}", t_max);
            if feasible {
                assert_honest(&a, &w, &t_min, &upper, &t);
            }
            was_feasible = feasible;
        }
        // The wrench was built from tensions below 4: feasible from t_max = 10 on.
        prop_assert!(was_feasible);
    }
}

/// FK's residual is that of the pose it returns, whatever angle the guess holds (1e150 rad is a
/// different rotation once reduced by a floating-point 2π).
#[test]
fn fk_residual_is_that_of_the_wrapped_pose() {
    use cdpr::presets::{self, Design};
    use cdpr::{CableModel, FkOptions};
    let mut checked = 0;
    for robot in [presets::seed_spatial(Design::Conventional), presets::example_6dof()] {
        let dof = robot.dof();
        let home = robot.home().unwrap().to_vec();
        let mut data = robot.data();
        robot
            .inverse_kinematics_mut(&home, CableModel::Point, &mut data)
            .unwrap();
        let lengths = data.lengths().to_vec();
        for big in [1e14, 1e150, -1e300, 7.0, f64::MAX] {
            let mut guess = home.clone();
            guess[dof - 1] = big;
            let mut q = vec![0.0; dof];
            let fk = robot
                .forward_kinematics_mut(
                    &lengths,
                    CableModel::Point,
                    Some(&guess),
                    &FkOptions::default(),
                    &mut data,
                    &mut q,
                )
                .unwrap();
            assert!(q[dof - 1].abs() <= std::f64::consts::PI);
            robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
            let true_residual = data
                .lengths()
                .iter()
                .zip(&lengths)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                (fk.residual - true_residual).abs() <= 1e-12 + 1e-9 * true_residual,
                "{big}"
            );
            assert!(
                !fk.converged || true_residual <= 1e-6,
                "{big}: converged with {true_residual}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 10);
}

/// More cables than the documented maximum is an error, not an n × n allocation.
#[test]
fn more_than_max_cables_is_an_error() {
    use cdpr::model::MAX_CABLES;
    use cdpr::{Motion, Robot, RobotSpec};
    use nalgebra::Vector3;
    let spec = |n: usize| {
        RobotSpec::point(
            Motion::T3,
            (0..n)
                .map(|i| Vector3::new((i as f64).cos(), (i as f64).sin(), 1.0 + (i % 7) as f64))
                .collect(),
            vec![Vector3::zeros(); n],
        )
    };
    assert_eq!(Robot::new(spec(MAX_CABLES)).unwrap().n_cables(), MAX_CABLES);
    for n in [MAX_CABLES + 1, 60_000] {
        let err = Robot::new(spec(n)).unwrap_err().to_string();
        assert!(err.contains(&MAX_CABLES.to_string()), "{err}");
    }
}

/// A residual whose squares overflow is still finite; one that is not finite is an error.
#[test]
fn huge_wrenches_give_a_finite_residual_or_an_overflow_error() {
    use cdpr::tensions::TensionError;
    let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let mut ws = TensionWorkspace::new(1, 2);
    let mut t = [0.0; 2];
    // Infeasible by 1e200 N: the residual is 1e200, not inf.
    let report = distribute(&a, &[3e200], &[0.0; 2], &[1.0; 2], Method::Exact, None, &mut ws, &mut t).unwrap();
    assert!(
        !report.feasible && (report.residual / 3e200 - 1.0).abs() < 1e-12,
        "{report:?}"
    );
    let err = distribute(
        &a,
        &[f64::MAX],
        &[0.0; 2],
        &[f64::MAX; 2],
        Method::Exact,
        None,
        &mut ws,
        &mut t,
    );
    assert!(matches!(err, Ok(_) | Err(TensionError::Overflow)), "{err:?}");
}
