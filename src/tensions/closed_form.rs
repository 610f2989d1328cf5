//! Closed-form tension distribution (Pott et al. 2009) and its improved iteration (Pott 2013).

use super::{Problem, TensionWorkspace, EQUALITY_RTOL, RANK_RTOL};

/// Closed form on the cables `ws.cols[..k]` against the remaining wrench `ws.w_rem`:
/// `t_S = t_m + A_S⁺(w_rem − A_S·t_m)`, written into `t_out` at those cables.
/// Returns the rank of `A_S` and whether `A_S·t_S = w_rem` holds.
fn closed_form_pass(ws: &mut TensionWorkspace, p: &Problem<'_>, k: usize, t_out: &mut [f64]) -> (usize, bool) {
    let m = p.m;
    let middle = |c: usize| 0.5 * (p.t_min[c] + p.t_max[c]);
    let rank = ws.qr.factor(&ws.a, m, &ws.cols[..k], RANK_RTOL);
    for i in 0..m {
        ws.rhs[i] = ws.w_rem[i] - ws.cols[..k].iter().map(|&c| ws.a[i + c * m] * middle(c)).sum::<f64>();
    }
    ws.qr.solve_min_norm(&ws.rhs[..m], &mut ws.sub[..k]);
    for (s, &c) in ws.cols[..k].iter().enumerate() {
        t_out[c] = middle(c) + ws.sub[s];
    }
    let mut residual2 = 0.0;
    let mut a_max = 0.0_f64;
    let mut w_max = 0.0_f64;
    let mut t_sum = 0.0;
    for i in 0..m {
        let mut r = -ws.w_rem[i];
        for &c in &ws.cols[..k] {
            r += ws.a[i + c * m] * t_out[c];
            a_max = a_max.max(ws.a[i + c * m].abs());
        }
        residual2 += r * r;
        w_max = w_max.max(ws.w_rem[i].abs());
    }
    for &c in &ws.cols[..k] {
        t_sum += t_out[c].abs();
    }
    let consistent = residual2.sqrt() <= EQUALITY_RTOL * (1.0 + w_max + a_max * t_sum);
    (rank, consistent)
}

fn reset_cables(ws: &mut TensionWorkspace, p: &Problem<'_>) {
    for (j, c) in ws.cols[..p.n].iter_mut().enumerate() {
        *c = j;
    }
    ws.w_rem[..p.m].copy_from_slice(p.w);
}

/// Pott et al. 2009. Feasible iff the closed-form tensions respect the bounds.
pub(super) fn closed_form(ws: &mut TensionWorkspace, p: &Problem<'_>, t_out: &mut [f64]) -> (bool, usize) {
    reset_cables(ws, p);
    let (_, consistent) = closed_form_pass(ws, p, p.n, t_out);
    (consistent, 1)
}

/// Pott 2013: repeat the closed form on the free cables; while some violate a bound, fix the
/// worst violator at that bound and move its force to the wrench. Infeasible once fewer cables
/// remain than rank A or the reduced matrix loses rank. Returns (feasible, passes).
pub(super) fn improved_closed_form(ws: &mut TensionWorkspace, p: &Problem<'_>, t_out: &mut [f64]) -> (bool, usize) {
    reset_cables(ws, p);
    let mut free = p.n;
    let mut full_rank = None;
    for pass in 1..=p.n + 1 {
        let (rank, consistent) = closed_form_pass(ws, p, free, t_out);
        let full = *full_rank.get_or_insert(rank);
        if rank < full || !consistent {
            return (false, pass);
        }
        // Worst violator among the free cables: (position in cols, violation, bound).
        let mut worst: Option<(usize, f64, f64)> = None;
        for (pos, &c) in ws.cols[..free].iter().enumerate() {
            let below = p.t_min[c] - t_out[c];
            let above = t_out[c] - p.t_max[c];
            let (violation, bound) = if below >= above {
                (below, p.t_min[c])
            } else {
                (above, p.t_max[c])
            };
            if violation > super::bound_tol(bound) && worst.is_none_or(|(_, v, _)| violation > v) {
                worst = Some((pos, violation, bound));
            }
        }
        let Some((pos, _, bound)) = worst else {
            return (true, pass);
        };
        let cable = ws.cols[pos];
        t_out[cable] = bound;
        for i in 0..p.m {
            ws.w_rem[i] -= ws.a[i + cable * p.m] * bound;
        }
        ws.cols.copy_within(pos + 1..free, pos);
        free -= 1;
        if free < full {
            return (false, pass);
        }
    }
    (false, p.n + 1)
}
