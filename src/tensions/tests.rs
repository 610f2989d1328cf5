//! Tests against independent references: brute-force active-set enumeration and KKT checks
//! with nalgebra's own SVD, vertex enumeration for the centroid, Farkas certificates for
//! infeasibility, and a counting allocator for the real-time claim.

use super::active_set::NullSpaceBounds;
use super::polygon::{Built, PolygonWorkspace};
use super::*;
use nalgebra::{DMatrix, DMatrixView, DVector};

// ---------------------------------------------------------------------------------------------
// Helpers

use crate::splitmix::SplitMix64 as Rng;

#[derive(Clone, Debug)]
struct Case {
    a: DMatrix<f64>,
    w: Vec<f64>,
    t_min: Vec<f64>,
    t_max: Vec<f64>,
    reference: Option<Vec<f64>>,
}

impl Case {
    fn m(&self) -> usize {
        self.a.nrows()
    }
    fn n(&self) -> usize {
        self.a.ncols()
    }
    /// [`distribute`] on this case, into `t` (length n).
    fn distribute_into(
        &self,
        method: Method,
        ws: &mut TensionWorkspace,
        t: &mut [f64],
    ) -> Result<TensionReport, TensionError> {
        let reference = self.reference.as_deref();
        distribute(&self.a, &self.w, &self.t_min, &self.t_max, method, reference, ws, t)
    }
}

fn random_case(rng: &mut Rng, m: usize, n: usize) -> Case {
    let a = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
    let t_min: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 1.0)).collect();
    let t_max: Vec<f64> = t_min
        .iter()
        .map(|&lo| {
            if rng.chance(0.05) {
                lo
            } else {
                lo + rng.uniform(0.5, 5.0)
            }
        })
        .collect();
    // A tension vector inside the box (feasible wrench) or around it (often infeasible).
    let inside = rng.chance(0.6);
    let t0: Vec<f64> = (0..n)
        .map(|i| {
            let width = t_max[i] - t_min[i];
            if inside {
                t_min[i] + rng.uniform(0.0, 1.0) * width
            } else {
                t_min[i] + rng.uniform(-1.5, 2.5) * (width + 0.5)
            }
        })
        .collect();
    let w = (&a * DVector::from_vec(t0)).as_slice().to_vec();
    let reference = if rng.chance(0.5) {
        None
    } else {
        Some((0..n).map(|_| rng.uniform(-1.0, 7.0)).collect())
    };
    Case {
        a,
        w,
        t_min,
        t_max,
        reference,
    }
}

fn run_with(case: &Case, method: Method, ws: &mut TensionWorkspace) -> Result<(TensionReport, Vec<f64>), TensionError> {
    let mut t = vec![f64::NAN; case.n()];
    let report = case.distribute_into(method, ws, &mut t)?;
    Ok((report, t))
}

fn run(case: &Case, method: Method) -> Result<(TensionReport, Vec<f64>), TensionError> {
    let mut ws = TensionWorkspace::new(case.m(), case.n());
    run_with(case, method, &mut ws)
}

fn residual(case: &Case, t: &[f64]) -> f64 {
    (&case.a * DVector::from_column_slice(t) - DVector::from_column_slice(&case.w)).norm()
}

/// Every returned vector lies in the bounds; a feasible one also satisfies A·t = w to 1e-9;
/// the reported residual is the true one.
fn assert_answer_sane(case: &Case, report: &TensionReport, t: &[f64], label: &str) {
    for i in 0..case.n() {
        assert!(
            t[i] >= case.t_min[i] && t[i] <= case.t_max[i],
            "{label}: cable {i} tension {} outside [{}, {}]",
            t[i],
            case.t_min[i],
            case.t_max[i]
        );
    }
    let r = residual(case, t);
    assert!(
        (report.residual - r).abs() <= 1e-12 * (1.0 + r),
        "{label}: reported residual {} but ‖At − w‖ = {r}",
        report.residual
    );
    if report.feasible {
        assert!(r <= 1e-9, "{label}: feasible but ‖At − w‖ = {r:e}");
    }
}

fn reference_or_zero(case: &Case) -> Vec<f64> {
    case.reference.clone().unwrap_or_else(|| vec![0.0; case.n()])
}

fn numerical_rank(a: &DMatrix<f64>) -> usize {
    if a.nrows() == 0 || a.ncols() == 0 {
        return 0;
    }
    let sv = a.clone().svd(false, false).singular_values;
    let max = sv.iter().cloned().fold(0.0, f64::max);
    sv.iter().filter(|&&s| s > 1e-9 * max.max(1e-300)).count()
}

/// Brute force: every assignment of at most n − rank cables to a bound; the free cables solve
/// the equality-constrained least-distance problem by nalgebra's LU (KKT system) or, for a
/// rank-deficient A, its SVD pseudo-inverse. The
/// optimum has such an active set (Carathéodory), so the best feasible candidate is the optimum
/// and no feasible candidate means no feasible point.
fn brute_force_exact(case: &Case) -> Option<Vec<f64>> {
    let (m, n) = (case.m(), case.n());
    let reference = reference_or_zero(case);
    let rank = numerical_rank(&case.a);
    let full_rank = rank == m;
    let max_fixed = n - rank;
    let mut best: Option<(f64, Vec<f64>)> = None;
    let states = 3usize.pow(n as u32);
    let mut state_of = vec![0usize; n];
    for code in 0..states {
        let mut c = code;
        let mut fixed = 0;
        for s in state_of.iter_mut() {
            *s = c % 3;
            c /= 3;
            fixed += usize::from(*s != 0);
        }
        if fixed > max_fixed {
            continue;
        }
        let free: Vec<usize> = (0..n).filter(|&i| state_of[i] == 0).collect();
        let mut t = reference.clone();
        let mut w_rem = DVector::from_column_slice(&case.w);
        for i in 0..n {
            if state_of[i] != 0 {
                t[i] = if state_of[i] == 1 { case.t_min[i] } else { case.t_max[i] };
                w_rem -= case.a.column(i) * t[i];
            }
        }
        if !free.is_empty() {
            let k = free.len();
            let a_free = DMatrix::from_fn(m, k, |r, c| case.a[(r, free[c])]);
            let ref_free = DVector::from_iterator(k, free.iter().map(|&i| reference[i]));
            let t_free = if full_rank {
                // KKT system [I A_Sᵀ; A_S 0]·(t_S, −μ) = (ref_S, w_rem), by LU. A singular
                // system (A_S rank deficient) gives None or a point that the feasibility checks
                // below reject or that cannot beat the optimum.
                let mut kkt = DMatrix::zeros(k + m, k + m);
                kkt.view_mut((0, 0), (k, k)).fill_with_identity();
                kkt.view_mut((0, k), (k, m)).copy_from(&a_free.transpose());
                kkt.view_mut((k, 0), (m, k)).copy_from(&a_free);
                let mut rhs = DVector::zeros(k + m);
                rhs.rows_mut(0, k).copy_from(&ref_free);
                rhs.rows_mut(k, m).copy_from(&w_rem);
                let Some(sol) = kkt.lu().solve(&rhs) else {
                    continue;
                };
                sol.rows(0, k).into_owned()
            } else {
                let Ok(pinv) = a_free.clone().pseudo_inverse(1e-10) else {
                    continue;
                };
                &ref_free + pinv * (&w_rem - &a_free * &ref_free)
            };
            for (k, &i) in free.iter().enumerate() {
                t[i] = t_free[k];
            }
        }
        if residual(case, &t) > 1e-9 * (1.0 + DVector::from_column_slice(&case.w).norm()) {
            continue;
        }
        if (0..n).any(|i| t[i] < case.t_min[i] - 1e-9 || t[i] > case.t_max[i] + 1e-9) {
            continue;
        }
        let cost: f64 = (0..n).map(|i| (t[i] - reference[i]).powi(2)).sum();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, t));
        }
    }
    best.map(|(_, t)| t)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A Farkas certificate y: yᵀw exceeds max over the box of yᵀA·t, so no t exists.
fn farkas_certifies(case: &Case, y: &[f64]) -> bool {
    let y = DVector::from_column_slice(y);
    let c = case.a.transpose() * &y;
    let max_reachable: f64 = (0..case.n())
        .map(|i| (c[i] * case.t_min[i]).max(c[i] * case.t_max[i]))
        .sum();
    y.dot(&DVector::from_column_slice(&case.w)) > max_reachable + 1e-9
}

fn dual_iteration_cap(n: usize) -> usize {
    10 * (2 * n) + 50
}

// ---------------------------------------------------------------------------------------------
// Exact against brute force

#[test]
fn exact_matches_brute_force_on_random_problems() {
    let mut rng = Rng(0x5eed_0001);
    let mut feasible_cases = 0;
    let mut infeasible_cases = 0;
    for &m in &[2usize, 3, 4, 6] {
        for d in 0..=4usize {
            let cases = if m + d >= 9 { 8 } else { 16 };
            for k in 0..cases {
                let case = random_case(&mut rng, m, m + d);
                let label = format!("m={m} d={d} case {k}");
                let expected = brute_force_exact(&case);
                let mut ws = TensionWorkspace::new(m, m + d);
                for force_dual in [false, true] {
                    ws.force_dual = force_dual;
                    let (report, t) = run_with(&case, Method::Exact, &mut ws).expect("valid");
                    let label = format!("{label} force_dual={force_dual}");
                    assert_answer_sane(&case, &report, &t, &label);
                    assert!(report.iterations <= dual_iteration_cap(m + d), "{label}");
                    match &expected {
                        Some(t_ref) => {
                            assert!(report.feasible, "{label}: brute force found {t_ref:?}");
                            let diff = max_abs_diff(&t, t_ref);
                            assert!(diff <= 1e-8, "{label}: |t − t_ref|∞ = {diff:e}\n{t:?}\n{t_ref:?}");
                        }
                        None => assert!(!report.feasible, "{label}: brute force finds no point"),
                    }
                }
                // The heuristics never claim a point that brute force proves absent.
                for method in [Method::ClosedForm, Method::ImprovedClosedForm, Method::Centroid] {
                    if method == Method::Centroid && d != 2 {
                        continue;
                    }
                    let (report, t) = run(&case, method).expect("valid");
                    let label = format!("{label} {}", method.name());
                    assert_answer_sane(&case, &report, &t, &label);
                    if expected.is_none() {
                        assert!(!report.feasible, "{label}");
                    }
                    if method == Method::Centroid {
                        assert_eq!(report.feasible, expected.is_some(), "{label}");
                    }
                    if method == Method::ImprovedClosedForm {
                        assert!(report.iterations <= d + 1, "{label}: {} passes", report.iterations);
                    }
                }
                if expected.is_some() {
                    feasible_cases += 1;
                } else {
                    infeasible_cases += 1;
                }
            }
        }
    }
    // The generator must exercise both outcomes.
    assert!(feasible_cases >= 100, "{feasible_cases} feasible");
    assert!(infeasible_cases >= 50, "{infeasible_cases} infeasible");
}

/// KKT with multipliers from nalgebra's SVD least squares: t − ref = Aᵀμ + Σ_L ν e_i − Σ_U ν e_i,
/// ν ≥ 0 — optimality for sizes too large for brute force.
#[test]
fn exact_satisfies_kkt_on_larger_problems() {
    let mut rng = Rng(0x5eed_0002);
    let mut checked = 0;
    for &(m, n) in &[(3usize, 12usize), (6, 14), (4, 16), (2, 20)] {
        for _ in 0..25 {
            let mut case = random_case(&mut rng, m, n);
            case.t_max.iter_mut().zip(&case.t_min).for_each(|(hi, lo)| {
                if *hi <= *lo {
                    *hi = lo + 1.0;
                }
            });
            let (report, t) = run(&case, Method::Exact).expect("valid");
            assert_answer_sane(&case, &report, &t, "kkt");
            assert!(report.iterations <= dual_iteration_cap(n));
            if !report.feasible {
                continue;
            }
            let reference = reference_or_zero(&case);
            let at_lower: Vec<usize> = (0..n).filter(|&i| t[i] <= case.t_min[i] + 1e-9).collect();
            let at_upper: Vec<usize> = (0..n).filter(|&i| t[i] >= case.t_max[i] - 1e-9).collect();
            let cols = m + at_lower.len() + at_upper.len();
            let mut k = DMatrix::zeros(n, cols);
            k.view_mut((0, 0), (n, m)).copy_from(&case.a.transpose());
            for (c, &i) in at_lower.iter().enumerate() {
                k[(i, m + c)] = 1.0;
            }
            for (c, &i) in at_upper.iter().enumerate() {
                k[(i, m + at_lower.len() + c)] = -1.0;
            }
            let g = DVector::from_iterator(n, (0..n).map(|i| t[i] - reference[i]));
            let sol = k.clone().svd(true, true).solve(&g, 1e-12).expect("svd");
            let stationarity = (&k * &sol - &g).norm();
            assert!(stationarity <= 1e-8, "stationarity {stationarity:e}");
            for c in m..cols {
                assert!(sol[c] >= -1e-8, "negative bound multiplier {}", sol[c]);
            }
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} feasible problems checked");
}

#[test]
fn exact_reaches_reference_when_it_is_feasible() {
    let mut rng = Rng(7);
    let case0 = random_case(&mut rng, 3, 7);
    let t_star: Vec<f64> = (0..7).map(|i| 0.5 * (case0.t_min[i] + case0.t_max[i])).collect();
    let case = Case {
        w: (&case0.a * DVector::from_column_slice(&t_star)).as_slice().to_vec(),
        reference: Some(t_star.clone()),
        ..case0
    };
    let (report, t) = run(&case, Method::Exact).unwrap();
    assert!(report.feasible);
    assert!(max_abs_diff(&t, &t_star) <= 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Improved closed form gives up where Exact succeeds

/// Feasible λ (null-space coordinate) interval [0.219, 0.976], so the feasible set is a proper
/// segment. Closed form: (0.915, 0.953, 0.709) violates cables 1 and 2; ICF fixes the worst,
/// cable 2, at 0.6, then gets (0.726, 0.916), fixes cable 1 at 0.9 and is left with one cable for
/// a 2-D wrench. Exact: the minimum-norm point, where cable 0 sits at its lower bound.
#[test]
fn improved_closed_form_fails_where_exact_succeeds_hand_made() {
    let case = Case {
        a: DMatrix::from_row_slice(2, 3, &[-0.1, 0.8, -0.1, 0.4, 0.6, -0.9]),
        w: vec![0.6, 0.3],
        t_min: vec![0.0; 3],
        t_max: vec![2.5, 0.9, 0.6],
        reference: None,
    };
    let (exact, t_exact) = run(&case, Method::Exact).unwrap();
    assert!(exact.feasible);
    assert_answer_sane(&case, &exact, &t_exact, "exact");
    let expected = brute_force_exact(&case).expect("feasible");
    assert!(max_abs_diff(&t_exact, &expected) <= 1e-12);
    assert_eq!(t_exact[0], 0.0);
    // Feasible with margin: the midpoint of the λ interval keeps every cable 0.05 inside.
    let mut ws = TensionWorkspace::new(2, 3);
    let reference = [1.2, 0.5, 0.35];
    let mut t = [0.0; 3];
    let r = distribute(
        &case.a,
        &case.w,
        &case.t_min,
        &case.t_max,
        Method::Exact,
        Some(&reference),
        &mut ws,
        &mut t,
    )
    .unwrap();
    assert!(r.feasible);
    let (cf, _) = run(&case, Method::ClosedForm).unwrap();
    assert!(!cf.feasible);
    let (icf, t_icf) = run(&case, Method::ImprovedClosedForm).unwrap();
    assert_answer_sane(&case, &icf, &t_icf, "icf");
    assert!(!icf.feasible, "ICF found {t_icf:?}");
    assert_eq!(icf.iterations, 2);
    assert!(
        max_abs_diff(&t_icf, &[0.726_315_789_473_684_2, 0.9, 0.6]) <= 1e-12,
        "{t_icf:?}"
    );
}

#[test]
fn improved_closed_form_fails_where_exact_succeeds_random_search() {
    let mut rng = Rng(0x5eed_0003);
    let mut found = 0;
    let mut icf_successes = 0;
    for trial in 0..2000 {
        let m = [2usize, 3, 4, 6][trial % 4];
        let n = m + 1 + (trial / 4) % 3;
        let mut case = random_case(&mut rng, m, n);
        // Feasible wrenches only: from tensions inside the bounds.
        // Tensions biased towards the upper bounds make narrow feasible sets more likely.
        let t0: Vec<f64> = (0..n)
            .map(|i| {
                let u = rng.uniform(0.0, 1.0).sqrt();
                case.t_min[i] + u * (case.t_max[i] - case.t_min[i])
            })
            .collect();
        case.w = (&case.a * DVector::from_vec(t0)).as_slice().to_vec();
        let (exact, t_exact) = run(&case, Method::Exact).unwrap();
        assert!(exact.feasible, "feasible by construction");
        assert_answer_sane(&case, &exact, &t_exact, "exact");
        let (icf, t_icf) = run(&case, Method::ImprovedClosedForm).unwrap();
        assert_answer_sane(&case, &icf, &t_icf, "icf");
        if icf.feasible {
            icf_successes += 1;
        } else {
            found += 1;
        }
    }
    assert!(found >= 20, "only {found} cases where ICF gives up");
    assert!(icf_successes >= 1000, "ICF should mostly succeed: {icf_successes}");
}

// ---------------------------------------------------------------------------------------------
// Infeasible cases, certified independently

fn assert_all_methods_infeasible(case: &Case, y: &[f64]) {
    assert!(farkas_certifies(case, y), "certificate does not certify");
    assert!(brute_force_exact(case).is_none());
    for method in Method::ALL {
        if method == Method::Centroid && case.n() - case.m() != 2 {
            continue;
        }
        let (report, t) = run(case, method).unwrap();
        assert!(!report.feasible, "{} claims {t:?}", method.name());
        assert_answer_sane(case, &report, &t, method.name());
        assert!(report.residual > 1e-6, "{}", method.name());
    }
}

#[test]
fn wrench_too_large_for_t_max_is_infeasible() {
    let mut rng = Rng(11);
    for (m, n) in [(2, 4), (3, 5), (4, 8), (6, 8), (6, 10)] {
        let mut case = random_case(&mut rng, m, n);
        // |row 0 · t| ≤ Σ|A_0i| max(|t_min|, |t_max|) < w_0.
        let reach: f64 = (0..n)
            .map(|i| case.a[(0, i)].abs() * case.t_max[i].abs().max(case.t_min[i].abs()))
            .sum();
        case.w[0] = 1.01 * reach + 0.1;
        let mut y = vec![0.0; m];
        y[0] = 1.0;
        assert_all_methods_infeasible(&case, &y);
    }
}

/// Planar 2T robot, four cables all pulling upwards: a downward wrench larger than the minimum
/// tensions' pull is outside the wrench cone shifted by t_min.
#[test]
fn wrench_outside_cone_is_infeasible() {
    let anchors: [[f64; 2]; 4] = [[-0.5, 1.0], [0.5, 1.0], [-0.2, 0.8], [0.3, 0.9]];
    let p = [0.05, 0.3];
    let a = DMatrix::from_fn(2, 4, |r, c| {
        let d = [anchors[c][0] - p[0], anchors[c][1] - p[1]];
        d[r] / (d[0] * d[0] + d[1] * d[1]).sqrt()
    });
    let case = Case {
        a,
        w: vec![0.0, -0.5],
        t_min: vec![0.05; 4],
        t_max: vec![13.0; 4],
        reference: None,
    };
    assert_all_methods_infeasible(&case, &[0.0, -1.0]);
}

#[test]
fn wrench_outside_range_of_rank_deficient_matrix_is_infeasible() {
    let mut rng = Rng(12);
    let mut case = random_case(&mut rng, 3, 5);
    for c in 0..5 {
        case.a[(2, c)] = case.a[(0, c)] + case.a[(1, c)];
    }
    case.w = vec![1.0, 1.0, 5.0];
    case.t_max = vec![10.0; 5];
    // y = (1, 1, −1) annihilates A: yᵀA·t = 0 < yᵀw = −3 … use −y.
    assert_all_methods_infeasible(&case, &[-1.0, -1.0, 1.0]);
}

// ---------------------------------------------------------------------------------------------
// Rank-deficient but consistent, and other edge cases

#[test]
fn rank_deficient_consistent_matches_brute_force() {
    let mut rng = Rng(13);
    for k in 0..20 {
        let mut case = random_case(&mut rng, 3, 6);
        for c in 0..6 {
            case.a[(2, c)] = 2.0 * case.a[(0, c)] - case.a[(1, c)];
        }
        let t0: Vec<f64> = (0..6)
            .map(|i| case.t_min[i] + 0.5 * (case.t_max[i] - case.t_min[i]))
            .collect();
        case.w = (&case.a * DVector::from_vec(t0)).as_slice().to_vec();
        let expected = brute_force_exact(&case).expect("feasible by construction");
        let (report, t) = run(&case, Method::Exact).unwrap();
        assert!(report.feasible, "case {k}");
        assert_answer_sane(&case, &report, &t, "rank deficient");
        assert!(max_abs_diff(&t, &expected) <= 1e-8, "case {k}");
        for method in [Method::ClosedForm, Method::ImprovedClosedForm] {
            let (report, t) = run(&case, method).unwrap();
            assert_answer_sane(&case, &report, &t, method.name());
        }
    }
    // Centroid needs a two-dimensional feasible set: here it is three-dimensional.
    let mut case = random_case(&mut rng, 3, 5);
    for c in 0..5 {
        case.a[(2, c)] = case.a[(0, c)];
    }
    case.w = (&case.a * DVector::from_element(5, 0.5)).as_slice().to_vec();
    case.t_min = vec![0.0; 5];
    case.t_max = vec![1.0; 5];
    assert_eq!(run(&case, Method::Centroid).unwrap_err(), TensionError::RankDeficient);
}

#[test]
fn zero_rows_and_one_row_problems() {
    // m = 0: Exact is the projection of the reference onto the box.
    let case = Case {
        a: DMatrix::zeros(0, 3),
        w: vec![],
        t_min: vec![0.0, 1.0, 2.0],
        t_max: vec![1.0, 2.0, 3.0],
        reference: Some(vec![-5.0, 1.5, 9.0]),
    };
    let (report, t) = run(&case, Method::Exact).unwrap();
    assert!(report.feasible);
    assert_eq!(t, vec![0.0, 1.5, 3.0]);
    // Square, n = m: unique solution checked against LU.
    let mut rng = Rng(14);
    let mut case = random_case(&mut rng, 4, 4);
    case.t_min = vec![-100.0; 4];
    case.t_max = vec![100.0; 4];
    assert_unique_solution(&case, 1e-9);
}

/// A square case (n = m) with a solution within the bounds: the methods that solve A·t = w give
/// its unique solution (LU), within `tol`.
fn assert_unique_solution(case: &Case, tol: f64) {
    let lu = case.a.clone().lu().solve(&DVector::from_column_slice(&case.w)).unwrap();
    for method in [Method::Exact, Method::ClosedForm, Method::ImprovedClosedForm] {
        let (report, t) = run(case, method).unwrap();
        assert!(report.feasible, "{method:?}");
        assert!(max_abs_diff(&t, lu.as_slice()) <= tol, "{method:?}: {t:?} vs {lu:?}");
    }
}

#[test]
fn fixed_cables_with_equal_bounds() {
    let mut rng = Rng(15);
    let mut checked = 0;
    for k in 0..60 {
        let (m, n) = [(2, 5), (3, 7), (4, 8), (6, 9)][k % 4];
        let mut case = random_case(&mut rng, m, n);
        for i in 0..2 {
            case.t_max[i] = case.t_min[i];
        }
        let t0: Vec<f64> = (0..n)
            .map(|i| case.t_min[i] + rng.uniform(0.0, 1.0) * (case.t_max[i] - case.t_min[i]))
            .collect();
        case.w = (&case.a * DVector::from_vec(t0)).as_slice().to_vec();
        let expected = brute_force_exact(&case).expect("feasible by construction");
        let mut ws = TensionWorkspace::new(m, n);
        for force_dual in [false, true] {
            ws.force_dual = force_dual;
            let (report, t) = run_with(&case, Method::Exact, &mut ws).unwrap();
            assert!(report.feasible, "case {k}");
            assert!(max_abs_diff(&t, &expected) <= 1e-8, "case {k}");
            assert_eq!(t[0], case.t_min[0]);
            checked += 1;
        }
    }
    assert_eq!(checked, 120);
}

// ---------------------------------------------------------------------------------------------
// Centroid against vertex enumeration

/// An independent orthonormal null basis (n × d) from nalgebra's SVD of I − A⁺A.
fn svd_null_basis(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.ncols();
    let projector = DMatrix::identity(n, n) - a.clone().pseudo_inverse(1e-12).unwrap() * a;
    let svd = projector.svd(true, false);
    let u = svd.u.unwrap();
    let keep: Vec<usize> = (0..n).filter(|&k| svd.singular_values[k] > 0.5).collect();
    DMatrix::from_fn(n, keep.len(), |r, c| u[(r, keep[c])])
}

/// Centroid by vertex enumeration in an SVD null basis, mapped back to tensions.
fn centroid_by_vertex_enumeration(case: &Case) -> Option<Vec<f64>> {
    let n = case.n();
    let basis = svd_null_basis(&case.a);
    assert_eq!(basis.ncols(), 2);
    let t_p = case.a.clone().pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(&case.w);
    // Lines n_iᵀλ = bound − t_p_i.
    let lines: Vec<([f64; 2], f64)> = (0..n)
        .flat_map(|i| {
            let row = [basis[(i, 0)], basis[(i, 1)]];
            [(row, case.t_min[i] - t_p[i]), (row, case.t_max[i] - t_p[i])]
        })
        .collect();
    let feasible = |l: [f64; 2]| {
        (0..n).all(|i| {
            let t = t_p[i] + basis[(i, 0)] * l[0] + basis[(i, 1)] * l[1];
            t >= case.t_min[i] - 1e-9 && t <= case.t_max[i] + 1e-9
        })
    };
    let mut vertices: Vec<[f64; 2]> = Vec::new();
    for (k, (a, b)) in lines.iter().enumerate() {
        for (c, e) in &lines[k + 1..] {
            let det = a[0] * c[1] - a[1] * c[0];
            if det.abs() < 1e-12 {
                continue;
            }
            let l = [(b * c[1] - a[1] * e) / det, (a[0] * e - b * c[0]) / det];
            if feasible(l) && !vertices.iter().any(|v| (v[0] - l[0]).hypot(v[1] - l[1]) < 1e-9) {
                vertices.push(l);
            }
        }
    }
    if vertices.is_empty() {
        return None;
    }
    let mean = vertices.iter().fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]]);
    let mean = [mean[0] / vertices.len() as f64, mean[1] / vertices.len() as f64];
    vertices.sort_by(|p, q| {
        let ap = (p[1] - mean[1]).atan2(p[0] - mean[0]);
        let aq = (q[1] - mean[1]).atan2(q[0] - mean[0]);
        ap.partial_cmp(&aq).unwrap()
    });
    let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..vertices.len() {
        let (p, q) = (vertices[k], vertices[(k + 1) % vertices.len()]);
        let cross = p[0] * q[1] - q[0] * p[1];
        area2 += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    let mut diameter = 0.0;
    let mut chord = (vertices[0], vertices[0]);
    for p in &vertices {
        for q in &vertices {
            let dist = (p[0] - q[0]).hypot(p[1] - q[1]);
            if dist > diameter {
                diameter = dist;
                chord = (*p, *q);
            }
        }
    }
    let lambda = if area2.abs() <= 1e-10 * diameter * diameter {
        [0.5 * (chord.0[0] + chord.1[0]), 0.5 * (chord.0[1] + chord.1[1])]
    } else {
        [cx / (3.0 * area2), cy / (3.0 * area2)]
    };
    Some(
        (0..n)
            .map(|i| t_p[i] + basis[(i, 0)] * lambda[0] + basis[(i, 1)] * lambda[1])
            .collect(),
    )
}

#[test]
fn centroid_matches_vertex_enumeration() {
    let mut rng = Rng(0x5eed_0004);
    let (mut feasible, mut infeasible) = (0, 0);
    for k in 0..300 {
        let m = [2usize, 3, 4, 6][k % 4];
        let mut case = random_case(&mut rng, m, m + 2);
        case.t_max.iter_mut().zip(&case.t_min).for_each(|(hi, lo)| {
            if *hi <= *lo {
                *hi = lo + 1.0;
            }
        });
        let expected = centroid_by_vertex_enumeration(&case);
        let (report, t) = run(&case, Method::Centroid).unwrap();
        assert_answer_sane(&case, &report, &t, "centroid");
        match expected {
            Some(t_ref) => {
                assert!(report.feasible, "case {k}");
                let diff = max_abs_diff(&t, &t_ref);
                assert!(diff <= 1e-8, "case {k}: {diff:e}");
                feasible += 1;
            }
            None => {
                assert!(!report.feasible, "case {k}");
                infeasible += 1;
            }
        }
    }
    assert!(feasible >= 100 && infeasible >= 30, "{feasible} / {infeasible}");
}

#[test]
fn centroid_of_degenerate_polygons() {
    let mut rng = Rng(16);
    for k in 0..40 {
        let (m, n) = [(2, 4), (3, 5), (4, 6), (6, 8)][k % 4];
        let mut case = random_case(&mut rng, m, n);
        case.t_max
            .iter_mut()
            .zip(&case.t_min)
            .for_each(|(hi, lo)| *hi = lo + 2.0);
        // One fixed cable: a segment; two: a point.
        let fixed = 1 + k % 2;
        let t0: Vec<f64> = (0..n).map(|i| case.t_min[i] + rng.uniform(0.2, 1.8)).collect();
        case.t_min[..fixed].copy_from_slice(&t0[..fixed]);
        case.t_max[..fixed].copy_from_slice(&t0[..fixed]);
        case.w = (&case.a * DVector::from_column_slice(&t0)).as_slice().to_vec();
        let expected = centroid_by_vertex_enumeration(&case).expect("feasible by construction");
        let (report, t) = run(&case, Method::Centroid).unwrap();
        assert!(report.feasible, "case {k}");
        assert_answer_sane(&case, &report, &t, "degenerate centroid");
        let diff = max_abs_diff(&t, &expected);
        assert!(diff <= 1e-8, "case {k}, {fixed} fixed: {diff:e}");
        if fixed == 2 {
            assert!(max_abs_diff(&t, &t0) <= 1e-8, "the point itself");
        }
    }
}

/// The centroid mapped back to tensions does not depend on the null basis: rotating or
/// reflecting N gives the same tensions.
#[test]
fn centroid_is_basis_independent() {
    let mut rng = Rng(17);
    let mut checked = 0;
    for _ in 0..50 {
        let mut case = random_case(&mut rng, 3, 5);
        case.t_max
            .iter_mut()
            .zip(&case.t_min)
            .for_each(|(hi, lo)| *hi = lo + 3.0);
        let t0: Vec<f64> = (0..5).map(|i| case.t_min[i] + rng.uniform(0.5, 2.5)).collect();
        case.w = (&case.a * DVector::from_column_slice(&t0)).as_slice().to_vec();
        let (report, t) = run(&case, Method::Centroid).unwrap();
        assert!(report.feasible);
        let t_p = case.a.clone().pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(&case.w);
        let basis = svd_null_basis(&case.a);
        for (angle, reflect) in [(0.0, false), (0.7, false), (2.5, true), (-1.2, true)] {
            let (c, s) = (f64::cos(angle), f64::sin(angle));
            let sign = if reflect { -1.0 } else { 1.0 };
            let rotation = DMatrix::from_row_slice(2, 2, &[c, -s * sign, s, c * sign]);
            let rotated = &basis * rotation;
            let lo: Vec<f64> = (0..5).map(|i| case.t_min[i] - t_p[i]).collect();
            let hi: Vec<f64> = (0..5).map(|i| case.t_max[i] - t_p[i]).collect();
            let bounds = NullSpaceBounds {
                null_basis: rotated.as_slice(),
                n: 5,
                d: 2,
                lo: &lo,
                hi: &hi,
                t_min: &case.t_min,
                t_max: &case.t_max,
                tol_scale: 0.1,
                row_tiny: NULL_ROW_TINY,
            };
            let mut polygon = PolygonWorkspace::new(5);
            assert_eq!(polygon.build(&bounds, 100.0), Built::NonEmpty);
            let l = polygon.centroid();
            let t_rot: Vec<f64> = (0..5)
                .map(|i| t_p[i] + rotated[(i, 0)] * l[0] + rotated[(i, 1)] * l[1])
                .collect();
            assert!(max_abs_diff(&t, &t_rot) <= 1e-9, "angle {angle} reflect {reflect}");
            checked += 1;
        }
    }
    assert_eq!(checked, 200);
}

/// Along a smooth wrench path the centroid tensions move smoothly (the null basis may flip;
/// the tensions must not).
#[test]
fn centroid_is_continuous_along_a_trajectory() {
    let anchors: [[f64; 2]; 4] = [[-0.6, 1.0], [0.6, 1.0], [0.6, -0.2], [-0.6, -0.2]];
    let structure = |p: [f64; 2]| {
        DMatrix::from_fn(2, 4, |r, c| {
            let d = [anchors[c][0] - p[0], anchors[c][1] - p[1]];
            d[r] / d[0].hypot(d[1])
        })
    };
    let mut ws = TensionWorkspace::new(2, 4);
    let mut previous: Option<Vec<f64>> = None;
    let steps = 2000;
    for k in 0..=steps {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / steps as f64;
        let p = [0.2 * phase.cos(), 0.4 + 0.2 * phase.sin()];
        let w = vec![0.0, 0.112 * 9.81];
        path_sample(
            structure(p),
            w,
            Method::Centroid,
            &mut ws,
            &mut previous,
            k,
            "trajectory",
        );
    }
}

/// Sample k of a path: `method` on A and `w` with the bounds [0.05, 13] N on every cable is
/// feasible and sane, and no tension moves by 0.05 N or more from the `previous` sample's
/// (then replaced by this one's). Returns the case and the tensions.
fn path_sample(
    a: DMatrix<f64>,
    w: Vec<f64>,
    method: Method,
    ws: &mut TensionWorkspace,
    previous: &mut Option<Vec<f64>>,
    k: usize,
    what: &str,
) -> (Case, Vec<f64>) {
    let n = a.ncols();
    let case = Case {
        a,
        w,
        t_min: vec![0.05; n],
        t_max: vec![13.0; n],
        reference: None,
    };
    let (report, t) = run_with(&case, method, ws).unwrap();
    assert!(report.feasible, "sample {k}");
    assert_answer_sane(&case, &report, &t, what);
    if let Some(prev) = previous.as_ref() {
        let jump = max_abs_diff(prev, &t);
        assert!(jump < 0.05, "sample {k}: jump {jump}");
    }
    *previous = Some(t.clone());
    (case, t)
}

// ---------------------------------------------------------------------------------------------
// The seed's robots

/// Structure matrix of `seed_spatial` (1R3T, 8 cables) at pose (x, y, z, φz): rows fx, fy, fz, τz.
fn seed_spatial_structure(pose: [f64; 4]) -> DMatrix<f64> {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let mut a = DMatrix::zeros(4, 8);
    let (c, s) = (pose[3].cos(), pose[3].sin());
    for (k, &(sx, sy)) in corners.iter().enumerate() {
        for (j, (frame_z, platform_z)) in [(0.600, 0.030), (0.540, -0.030)].iter().enumerate() {
            let anchor = [sx * 0.283, sy * 0.283, *frame_z];
            let b = [sx * 0.045, sy * 0.0225, *platform_z];
            let rb = [c * b[0] - s * b[1], s * b[0] + c * b[1], b[2]];
            let e = [pose[0] + rb[0], pose[1] + rb[1], pose[2] + rb[2]];
            let d = [anchor[0] - e[0], anchor[1] - e[1], anchor[2] - e[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let u = [d[0] / l, d[1] / l, d[2] / l];
            let col = 2 * k + j;
            a[(0, col)] = u[0];
            a[(1, col)] = u[1];
            a[(2, col)] = u[2];
            a[(3, col)] = rb[0] * u[1] - rb[1] * u[0];
        }
    }
    a
}

#[test]
fn seed_spatial_robot_along_its_circle() {
    let mut ws = TensionWorkspace::new(4, 8);
    let mut previous: Option<Vec<f64>> = None;
    for k in 0..=200 {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / 200.0 - std::f64::consts::FRAC_PI_2;
        let pose = [0.075 * phase.cos(), 0.075 * phase.sin(), 0.30, 0.0];
        let a = seed_spatial_structure(pose);
        let w = vec![0.0, 0.0, 0.248 * 9.81, 0.0];
        let (case, t) = path_sample(a, w, Method::Exact, &mut ws, &mut previous, k, "seed spatial");
        if k % 20 == 0 {
            let expected = brute_force_exact(&case).unwrap();
            assert!(max_abs_diff(&t, &expected) <= 1e-8);
        }
        for method in [Method::ClosedForm, Method::ImprovedClosedForm] {
            let (report, t) = run_with(&case, method, &mut ws).unwrap();
            assert!(report.feasible, "{} sample {k}", method.name());
            assert_answer_sane(&case, &report, &t, method.name());
        }
        assert_eq!(
            run_with(&case, Method::Centroid, &mut ws).unwrap_err(),
            TensionError::MethodNeedsRedundancy2 { redundancy: 4 }
        );
    }
}

#[test]
fn seed_planar_robot_has_a_unique_solution() {
    let anchors: [[f64; 2]; 2] = [[-0.283, 0.600], [0.283, 0.600]];
    let platform = [[-0.040, 0.030], [0.040, 0.030]];
    let p = [0.02, 0.31];
    let a = DMatrix::from_fn(2, 2, |r, c| {
        let d = [
            anchors[c][0] - p[0] - platform[c][0],
            anchors[c][1] - p[1] - platform[c][1],
        ];
        d[r] / d[0].hypot(d[1])
    });
    let case = Case {
        a,
        w: vec![0.0, 0.112 * 9.81],
        t_min: vec![0.05; 2],
        t_max: vec![13.0; 2],
        reference: None,
    };
    assert_unique_solution(&case, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Validation and API

#[test]
fn invalid_inputs_are_errors() {
    let a = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, -1.0, 0.0, 1.0, 1.0]);
    let mut ws = TensionWorkspace::new(2, 3);
    let mut t = [0.0; 3];
    let good = (vec![0.0, 1.0], vec![0.0; 3], vec![5.0; 3]);
    let call =
        |w: &[f64], lo: &[f64], hi: &[f64], method, r: Option<&[f64]>, ws: &mut TensionWorkspace, t: &mut [f64]| {
            distribute(&a, w, lo, hi, method, r, ws, t)
        };
    assert!(call(&good.0, &good.1, &good.2, Method::Exact, None, &mut ws, &mut t).is_ok());
    let e = call(&[0.0], &good.1, &good.2, Method::Exact, None, &mut ws, &mut t).unwrap_err();
    assert!(matches!(e, TensionError::DimensionMismatch(_)));
    assert!(e.to_string().contains("w has length 1, expected 2"), "{e}");
    let e = call(&good.0, &good.1, &good.2, Method::Exact, None, &mut ws, &mut t[..2]).unwrap_err();
    assert!(matches!(e, TensionError::DimensionMismatch(_)));
    let e = call(&good.0, &good.1, &good.2, Method::Exact, Some(&[1.0]), &mut ws, &mut t).unwrap_err();
    assert!(matches!(e, TensionError::DimensionMismatch(_)));
    let e = call(&[f64::NAN, 0.0], &good.1, &good.2, Method::Exact, None, &mut ws, &mut t).unwrap_err();
    assert_eq!(e, TensionError::NonFinite("w"));
    // An infinite upper bound: exact only, and the same answer as a finite bound that is not active.
    let unbounded = [5.0, f64::INFINITY, 5.0];
    let report = call(&good.0, &good.1, &unbounded, Method::Exact, None, &mut ws, &mut t).unwrap();
    let mut t_finite = [0.0; 3];
    let finite = call(
        &good.0,
        &good.1,
        &[5.0, 1e3, 5.0],
        Method::Exact,
        None,
        &mut ws,
        &mut t_finite,
    )
    .unwrap();
    assert_eq!(report.feasible, finite.feasible);
    assert!(max_abs_diff(&t, &t_finite) < 1e-12, "{t:?} vs {t_finite:?}");
    let e = call(&good.0, &good.1, &unbounded, Method::ClosedForm, None, &mut ws, &mut t).unwrap_err();
    assert_eq!(e, TensionError::InfiniteUpperBound { method: "closed_form" });
    let e = call(
        &good.0,
        &good.1,
        &[5.0, f64::NAN, 5.0],
        Method::Exact,
        None,
        &mut ws,
        &mut t,
    )
    .unwrap_err();
    assert_eq!(e, TensionError::NonFinite("t_max"));
    let e = call(
        &good.0,
        &good.1,
        &good.2,
        Method::Exact,
        Some(&[0.0, f64::NAN, 0.0]),
        &mut ws,
        &mut t,
    )
    .unwrap_err();
    assert_eq!(e, TensionError::NonFinite("reference"));
    let e = call(&good.0, &[0.0, 6.0, 0.0], &good.2, Method::Exact, None, &mut ws, &mut t).unwrap_err();
    assert_eq!(
        e,
        TensionError::BoundsOrder {
            cable: 1,
            t_min: 6.0,
            t_max: 5.0
        }
    );
    assert!(e.to_string().contains("cable 1") && e.to_string().contains('6'), "{e}");
    let e = call(&good.0, &good.1, &good.2, Method::Centroid, None, &mut ws, &mut t).unwrap_err();
    assert_eq!(e, TensionError::MethodNeedsRedundancy2 { redundancy: 1 });
    assert!(e.to_string().contains("got 1"));
    let nan_a = DMatrix::from_row_slice(2, 3, &[1.0, f64::NAN, -1.0, 0.0, 1.0, 1.0]);
    let e = distribute(&nan_a, &good.0, &good.1, &good.2, Method::Exact, None, &mut ws, &mut t).unwrap_err();
    assert_eq!(e, TensionError::NonFinite("A"));
    let tall = DMatrix::zeros(3, 2);
    let e = distribute(
        &tall,
        &[0.0; 3],
        &[0.0; 2],
        &[1.0; 2],
        Method::Exact,
        None,
        &mut ws,
        &mut t[..2],
    )
    .unwrap_err();
    assert_eq!(e, TensionError::TooFewCables { m: 3, n: 2 });
    assert!(e.to_string().contains("2 cables") && e.to_string().contains('3'));
    let mut small = TensionWorkspace::new(2, 2);
    let e = call(&good.0, &good.1, &good.2, Method::Exact, None, &mut small, &mut t).unwrap_err();
    assert!(e.to_string().contains("exceeds the workspace"), "{e}");
    assert!(TensionError::RankDeficient.to_string().contains("rank deficient"));
}

#[test]
fn method_names_round_trip() {
    for method in Method::ALL {
        assert_eq!(Method::from_name(method.name()), Some(method));
    }
    assert_eq!(
        Method::from_name("improved_closed_form"),
        Some(Method::ImprovedClosedForm)
    );
    assert_eq!(Method::from_name("qp"), None);
    assert_eq!(Method::default(), Method::Exact);
}

#[test]
fn views_and_slices_give_the_same_answer() {
    let mut rng = Rng(18);
    let case = random_case(&mut rng, 3, 6);
    let (report, t) = run(&case, Method::Exact).unwrap();
    let mut ws = TensionWorkspace::new(3, 6);
    let mut t_view = vec![0.0; 6];
    let big = {
        let mut big = DMatrix::zeros(5, 8);
        big.view_mut((1, 2), (3, 6)).copy_from(&case.a);
        big
    };
    let view = big.view((1, 2), (3, 6));
    let (w, lo, hi, reference) = (&case.w, &case.t_min, &case.t_max, case.reference.as_deref());
    let r_view = distribute(&view, w, lo, hi, Method::Exact, reference, &mut ws, &mut t_view).unwrap();
    let mut t_slice = vec![0.0; 6];
    // The same A stored row-major (as NumPy holds it), read through its strides.
    let row_major = case.a.transpose();
    let strided = DMatrixView::from_slice_with_strides(row_major.as_slice(), 3, 6, 6, 1);
    let r_slice = distribute(&strided, w, lo, hi, Method::Exact, reference, &mut ws, &mut t_slice).unwrap();
    assert_eq!(report, r_view);
    assert_eq!(report, r_slice);
    assert_eq!(t, t_view);
    assert_eq!(t, t_slice);
}

// ---------------------------------------------------------------------------------------------
// Property test: invariants of every method on arbitrary problems

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn case_strategy() -> impl Strategy<Value = Case> {
        (1usize..=6, 0usize..=3).prop_flat_map(|(m, d)| {
            let n = m + d;
            (
                proptest::collection::vec(-1.0f64..1.0, m * n),
                proptest::collection::vec(-3.0f64..3.0, m),
                proptest::collection::vec(0.0f64..1.0, n),
                proptest::collection::vec(0.0f64..4.0, n),
            )
                .prop_map(move |(a, w, lo, width)| Case {
                    a: DMatrix::from_vec(m, n, a),
                    w,
                    t_max: lo.iter().zip(&width).map(|(l, w)| l + w).collect(),
                    t_min: lo,
                    reference: None,
                })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn invariants(case in case_strategy()) {
            let (exact, t_exact) = run(&case, Method::Exact).unwrap();
            assert_answer_sane(&case, &exact, &t_exact, "exact");
            let exact_cost: f64 = t_exact.iter().map(|v| v * v).sum();
            for method in [Method::ClosedForm, Method::ImprovedClosedForm, Method::Centroid] {
                if method == Method::Centroid && case.n() - case.m() != 2 {
                    continue;
                }
                let (report, t) = run(&case, method).unwrap();
                assert_answer_sane(&case, &report, &t, method.name());
                if report.feasible {
                    // Exact is complete and optimal among all feasible points.
                    prop_assert!(exact.feasible, "{} found a point Exact missed", method.name());
                    let cost: f64 = t.iter().map(|v| v * v).sum();
                    prop_assert!(exact_cost <= cost + 1e-9);
                }
                if method == Method::Centroid {
                    prop_assert_eq!(report.feasible, exact.feasible);
                }
            }
        }
    }

    /// Bounds wide enough that the solution nearest the reference often fits them, and a
    /// wrench made by tensions inside the bounds.
    fn wide_case_strategy() -> impl Strategy<Value = Case> {
        (1usize..=6, 0usize..=4, any::<bool>()).prop_flat_map(|(m, d, with_reference)| {
            let n = m + d;
            (
                proptest::collection::vec(-1.0f64..1.0, m * n),
                proptest::collection::vec(-2.0f64..0.5, n),
                proptest::collection::vec(0.0f64..6.0, n),
                proptest::collection::vec(0.0f64..1.0, n),
                proptest::collection::vec(-1.0f64..4.0, n),
            )
                .prop_map(move |(a, lo, width, inside, reference)| {
                    let a = DMatrix::from_vec(m, n, a);
                    let t_max: Vec<f64> = lo.iter().zip(&width).map(|(l, w)| l + w).collect();
                    let t0: Vec<f64> = (0..n).map(|i| lo[i] + inside[i] * width[i]).collect();
                    let w = (&a * DVector::from_vec(t0)).as_slice().to_vec();
                    Case {
                        a,
                        w,
                        t_min: lo,
                        t_max,
                        reference: with_reference.then_some(reference),
                    }
                })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(600))]
        /// When `r + A⁺(w − A·r)` (by nalgebra's SVD) lies inside the bounds, Exact returns it,
        /// whatever the redundancy and with either solver for d ≥ 1.
        #[test]
        fn exact_is_the_projection_of_the_reference_when_it_fits(case in wide_case_strategy()) {
            let (m, n) = (case.m(), case.n());
            let r = DVector::from_vec(reference_or_zero(&case));
            let w = DVector::from_column_slice(&case.w);
            let pinv = case.a.clone().pseudo_inverse(1e-12).unwrap();
            let projection = &r + pinv * (w - &case.a * &r);
            let margin = 1e-7;
            let fits = (0..n).all(|i| {
                projection[i] >= case.t_min[i] + margin && projection[i] <= case.t_max[i] - margin
            });
            let d = n - numerical_rank(&case.a);
            let mut ws = TensionWorkspace::new(m, n);
            for force_dual in [false, true] {
                ws.force_dual = force_dual;
                let (report, t) = run_with(&case, Method::Exact, &mut ws).unwrap();
                assert_answer_sane(&case, &report, &t, "exact");
                if fits {
                    prop_assert!(report.feasible);
                    let scale = 1.0 + projection.amax();
                    prop_assert!(max_abs_diff(&t, projection.as_slice()) <= 1e-9 * scale);
                    let by_dual = d >= 3 || (force_dual && d >= 1);
                    prop_assert_eq!(report.iterations, if by_dual { 0 } else { 1 });
                }
            }
        }
    }
}

/// The early exit and the general path agree on the boundary: a reference whose projection
/// sits just inside the bounds is returned as is, one just outside is moved onto them.
#[test]
fn projection_of_the_reference_at_the_bounds() {
    let mut rng = Rng(31);
    let mut inside_hits = 0;
    for trial in 0..300 {
        let (m, d) = (1 + trial % 6, 1 + trial % 4);
        let n = m + d;
        let mut case = random_case(&mut rng, m, n);
        // Bounds from a point t0 on the solution set: t0 is the projection of t0 itself.
        let t0: Vec<f64> = (0..n)
            .map(|i| case.t_min[i] + 0.5 * (case.t_max[i] - case.t_min[i]))
            .collect();
        case.w = (&case.a * DVector::from_column_slice(&t0)).as_slice().to_vec();
        case.reference = Some(t0.clone());
        let (report, t) = run(&case, Method::Exact).unwrap();
        assert_answer_sane(&case, &report, &t, "reference on the solution set");
        assert!(report.feasible);
        assert!(max_abs_diff(&t, &t0) <= 1e-9 * (1.0 + t0.iter().fold(0.0_f64, |s, v| s.max(v.abs()))));
        inside_hits += 1;
        // Shrink one free cable's upper bound below t0: the answer must move, and match the
        // brute force optimum.
        if let Some(i) = (0..n).find(|&i| case.t_max[i] - case.t_min[i] > 0.1) {
            case.t_max[i] = t0[i] - 0.05;
            let (report, t) = run(&case, Method::Exact).unwrap();
            assert_answer_sane(&case, &report, &t, "shrunk bound");
            match brute_force_exact(&case) {
                Some(best) => {
                    assert!(report.feasible, "trial {trial}: brute force found a point");
                    assert!(max_abs_diff(&t, &best) <= 1e-7, "trial {trial}: {t:?} vs {best:?}");
                }
                None => assert!(!report.feasible, "trial {trial}"),
            }
        }
    }
    assert_eq!(inside_hits, 300);
}

// ---------------------------------------------------------------------------------------------
// Real-time: no heap allocation per call

mod counting_allocator {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    /// Counts allocations made by the current thread, so parallel tests do not interfere.
    pub struct CountingAllocator;

    thread_local! {
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    fn bump() {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    }

    pub fn allocations() -> usize {
        ALLOCATIONS.with(Cell::get)
    }

    unsafe impl GlobalAlloc for CountingAllocator {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            bump();
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            bump();
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            bump();
            unsafe { System.realloc(ptr, layout, new_size) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    #[global_allocator]
    static GLOBAL: CountingAllocator = CountingAllocator;
}

#[test]
fn calls_do_not_allocate() {
    let mut rng = Rng(19);
    // Problems of many shapes and outcomes, all served by one workspace.
    let mut cases: Vec<Case> = Vec::new();
    for &(m, n) in &[(6, 10), (6, 6), (2, 4), (3, 5), (4, 8), (2, 3), (1, 5), (0, 3), (6, 8)] {
        for _ in 0..6 {
            cases.push(random_case(&mut rng, m, n));
        }
    }
    let mut deficient = random_case(&mut rng, 3, 6);
    for c in 0..6 {
        deficient.a[(2, c)] = deficient.a[(0, c)];
    }
    cases.push(deficient.clone());
    deficient.w = (&deficient.a * DVector::from_element(6, 1.0)).as_slice().to_vec();
    cases.push(deficient);
    let mut ws = TensionWorkspace::new(6, 10);
    let mut t = [0.0; 10];
    let mut outcomes = [0usize; 2];
    // Sanity check of the counter itself.
    let before = counting_allocator::allocations();
    let probe = std::hint::black_box(vec![1u8; 16]);
    assert!(counting_allocator::allocations() > before);
    drop(probe);
    let before = counting_allocator::allocations();
    for force_dual in [false, true] {
        ws.force_dual = force_dual;
        for case in &cases {
            for method in Method::ALL {
                let result = case.distribute_into(method, &mut ws, &mut t[..case.n()]);
                if let Ok(report) = result {
                    outcomes[usize::from(report.feasible)] += 1;
                }
            }
        }
    }
    let allocations = counting_allocator::allocations() - before;
    assert_eq!(
        allocations,
        0,
        "{allocations} heap allocations in {} calls",
        8 * cases.len()
    );
    assert!(outcomes[0] > 20 && outcomes[1] > 20, "{outcomes:?}");
}
