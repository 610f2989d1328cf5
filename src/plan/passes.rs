//! TOPP-RA's two passes: on interval i the pair (u_i, x_i) lies in the interval's polygon
//! (feasible at both ends and the midpoint), and x_{i+1} = x_i + 2·Δ_i·u_i (s̈ constant over
//! [s_i, s_{i+1}]). The backward pass computes the controllable sets K_i (the x_i from which the
//! end can still be reached), each an exact 2-D LP over P_i cut by x + 2Δu ∈ K_{i+1}; the
//! forward pass picks the largest u_i that keeps x_{i+1} in K_{i+1} (greedy, which is the
//! time-optimal choice on this discretisation).

use super::projection::{u_range, Line, Polygon};

/// The polygons of every grid point: lines and vertices of point i are `lines[offsets[i]..
/// offsets[i + 1]]` (and the same range of `vertices`).
#[derive(Clone, Debug, Default)]
pub struct Polygons {
    pub lines: Vec<Line>,
    pub vertices: Vec<[f64; 2]>,
    pub offsets: Vec<usize>,
}

impl Polygons {
    pub fn lines(&self, i: usize) -> &[Line] {
        &self.lines[self.offsets[i]..self.offsets[i + 1]]
    }

    pub fn vertices(&self, i: usize) -> &[[f64; 2]] {
        &self.vertices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Smallest and largest x of polygon i.
    pub fn x_range(&self, i: usize) -> (f64, f64) {
        self.vertices(i)
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[1]), hi.max(v[1]))
            })
    }
}

/// The strip lo ≤ x + 2Δ·u ≤ hi as two lines.
fn strip(delta: f64, lo: f64, hi: f64) -> [Option<Line>; 2] {
    use super::projection::Source;
    let upper = Line::new(2.0 * delta, 1.0, hi, Source::Box).ok().flatten();
    let lower = Line::new(-2.0 * delta, -1.0, -lo, Source::Box).ok().flatten();
    [upper, lower]
}

/// A polygon point of P_i nearest to the strip (for error messages): the vertex that
/// minimises the distance of x + 2Δu to [lo, hi].
pub fn nearest_vertex(polygons: &Polygons, i: usize, delta: f64, lo: f64, hi: f64) -> usize {
    let miss = |v: &[f64; 2]| {
        let y = v[1] + 2.0 * delta * v[0];
        (lo - y).max(y - hi).max(0.0)
    };
    let vs = polygons.vertices(i);
    (0..vs.len())
        .min_by(|&p, &q| miss(&vs[p]).total_cmp(&miss(&vs[q])))
        .unwrap_or(0)
}

/// Controllable sets K_i = [lo, hi] (in x = ṡ²) from K_{N−1} = `last` (already intersected with
/// P_{N−1}'s x-range). Err(i) when K_i is empty.
pub fn backward(
    polygons: &Polygons,
    grid: &[f64],
    last: (f64, f64),
    scratch: &mut Polygon,
) -> Result<Vec<(f64, f64)>, usize> {
    let count = grid.len();
    let mut sets = vec![(0.0, 0.0); count];
    sets[count - 1] = last;
    for i in (0..count - 1).rev() {
        let delta = grid[i + 1] - grid[i];
        let (lo, hi) = sets[i + 1];
        scratch.copy_from(polygons.lines(i), polygons.vertices(i));
        for line in strip(delta, lo, hi).into_iter().flatten() {
            if !scratch.clip(&line) {
                return Err(i);
            }
        }
        let (a, b) = scratch.x_range();
        if !(a <= b) {
            return Err(i);
        }
        sets[i] = (a.max(0.0), b.max(0.0));
    }
    Ok(sets)
}

/// The forward pass from x_0 = `start` (inside K_0): x_i at every grid point and u_i on every
/// interval. `fastest`: the largest u_i (TOPP-RA); otherwise the smallest (the slowest profile,
/// for the range of reachable end speeds).
pub fn forward(
    polygons: &Polygons,
    grid: &[f64],
    sets: &[(f64, f64)],
    start: f64,
    fastest: bool,
) -> (Vec<f64>, Vec<f64>) {
    let count = grid.len();
    let mut x = vec![0.0; count];
    let mut u = vec![0.0; count - 1];
    x[0] = start.clamp(sets[0].0, sets[0].1);
    for i in 0..count - 1 {
        let delta = grid[i + 1] - grid[i];
        let (lo, hi) = sets[i + 1];
        let (ul, uh) = u_range(polygons.lines(i), x[i]);
        let (sl, sh) = ((lo - x[i]) / (2.0 * delta), (hi - x[i]) / (2.0 * delta));
        let (a, b) = (ul.max(sl), uh.min(sh));
        // a ≤ b holds for x_i ∈ K_i up to rounding; a crossing of the two is rounding.
        let choice = if a <= b {
            if fastest {
                b
            } else {
                a
            }
        } else {
            0.5 * (a + b)
        };
        let next = (x[i] + 2.0 * delta * choice).clamp(lo, hi).max(0.0);
        x[i + 1] = next;
        u[i] = (next - x[i]) / (2.0 * delta);
    }
    (x, u)
}
