//! The exact feasible set of (u, x) = (s̈, ṡ²) at one grid point: the projection of the tension
//! box through the path dynamics, a convex polygon.
//!
//! The cable wrench along the path is w = a·u + b·x + c (a = M·q′, b = M·q″ + C(q, q′), c the
//! static wrench). With Wᵀ·P = Q·R (column-pivoted Householder QR of Wᵀ, rank r), every solution
//! of W·t = w is t = g₀ + g_u·u + g_x·x + N·λ, with N = Q[:, r..] (n × d, d = n − r) an
//! orthonormal null basis, and r − m consistency rows must vanish when r < m. The polygon is the
//! projection onto (u, x) of {(u, x, λ) : t_min ≤ t ≤ t_max}. Its exact H-representation comes
//! from the circuits of the null space (the vectors γ ≠ 0 with γᵀN = 0 and minimal support):
//! (u, x) is feasible if and only if Σ_k γ_k·t_k(u, x) ∈ [Σ min(γ_k t_min,k, γ_k t_max,k),
//! Σ max(…)] for every circuit γ (Farkas; every vector of the subspace is a conformal sum of
//! circuits). Every circuit is the unique left null vector of N_S for a (d + 1)-subset S of
//! the cables on which N_S has rank d, so the subsets are enumerated, C(n, d + 1) of them:
//! 56 for 8 cables and 6 DoF. This is the zonotope's facet description (toppra's H-representation)
//! computed in the null space, where each facet costs a d × d determinant instead of an
//! m × m one. The half-planes are then intersected exactly (each vertex is the intersection of
//! its two lines, never an interpolation).

use nalgebra::DMatrix;

/// Which constraint a half-plane comes from (for error messages).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The artificial bounding box (never binding in a bounded problem).
    Box,
    /// The tension box; the cable with the largest weight in the circuit.
    Tension(usize),
    /// W·t = w has no solution at all (the structure matrix is rank deficient).
    Range,
    Velocity(usize),
    Acceleration(usize),
    CableSpeed(usize),
    /// A speed cap from tightening.
    Cap,
}

/// A half-plane that no (u, x) satisfies (0·u + 0·x ≤ c with c < 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Violated;

/// The half-plane a·u + b·x ≤ c, with (a, b) of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub source: Source,
    /// The line's position in the list it was clipped from (to warm-start the next point).
    pub id: u32,
}

impl Line {
    /// The normalised half-plane a·u + b·x ≤ c. `Err(Violated)` when (a, b) is zero and c < 0
    /// (violated everywhere), `Ok(None)` when it holds everywhere.
    pub fn new(a: f64, b: f64, c: f64, source: Source) -> Result<Option<Line>, Violated> {
        let norm = match (a * a + b * b).sqrt() {
            n if n.is_finite() && n > 1e-150 => n,
            _ => a.hypot(b),
        };
        if c == f64::INFINITY {
            return Ok(None);
        }
        if !(norm > 1e-300) || !(c / norm).is_finite() {
            return if c >= 0.0 || (c.is_finite() && c > -1e-300) {
                Ok(None)
            } else {
                Err(Violated)
            };
        }
        Ok(Some(Line {
            a: a / norm,
            b: b / norm,
            c: c / norm,
            source,
            id: u32::MAX,
        }))
    }

    fn value(&self, p: [f64; 2]) -> f64 {
        self.a * p[0] + self.b * p[1] - self.c
    }
}

/// Intersection of two lines (the vertex between consecutive edges).
fn intersect(l: &Line, m: &Line) -> [f64; 2] {
    let det = l.a * m.b - m.a * l.b;
    [(l.c * m.b - m.c * l.b) / det, (l.a * m.c - m.a * l.c) / det]
}

/// Largest |u| and x of the bounding box that starts every polygon: speeds ṡ ≥ 1e9 (the path
/// in a nanosecond) count as unbounded.
pub const BIG: f64 = 1e18;

/// A convex polygon as its edges' lines in counter-clockwise order; vertex j is the intersection
/// of lines j and j + 1. It keeps a disc that holds every vertex (centre their mean, radius the
/// largest distance from it), so that a half-plane containing the disc is known not to cut the
/// polygon without visiting its vertices.
#[derive(Clone, Debug, Default)]
pub struct Polygon {
    pub lines: Vec<Line>,
    pub vertices: Vec<[f64; 2]>,
    scratch: Vec<Line>,
    inside: Vec<bool>,
    centre: [f64; 2],
    radius: f64,
    done: Vec<bool>,
}

impl Polygon {
    /// The box −BIG ≤ u ≤ BIG, 0 ≤ x ≤ BIG.
    pub fn reset(&mut self) {
        self.lines.clear();
        let edge = |a: f64, b: f64, c: f64| Line {
            a,
            b,
            c,
            source: Source::Box,
            id: u32::MAX,
        };
        // Bottom, right, top, left.
        self.lines.extend([
            edge(0.0, -1.0, 0.0),
            edge(1.0, 0.0, BIG),
            edge(0.0, 1.0, BIG),
            edge(-1.0, 0.0, BIG),
        ]);
        self.update_vertices();
    }

    /// Copies another polygon's lines and vertices.
    pub fn copy_from(&mut self, lines: &[Line], vertices: &[[f64; 2]]) {
        self.lines.clear();
        self.lines.extend_from_slice(lines);
        self.vertices.clear();
        self.vertices.extend_from_slice(vertices);
        self.update_disc();
    }

    fn update_vertices(&mut self) {
        let k = self.lines.len();
        self.vertices.clear();
        for j in 0..k {
            let v = intersect(&self.lines[j], &self.lines[(j + 1) % k]);
            self.vertices.push(v);
        }
        self.update_disc();
    }

    fn update_disc(&mut self) {
        let k = self.vertices.len().max(1) as f64;
        let (sx, sy) = self.vertices.iter().fold((0.0, 0.0), |(x, y), v| (x + v[0], y + v[1]));
        self.centre = [sx / k, sy / k];
        let far = self.vertices.iter().fold(0.0, |r: f64, v| {
            r.max((v[0] - self.centre[0]).powi(2) + (v[1] - self.centre[1]).powi(2))
        });
        self.radius = far.sqrt() * (1.0 + 1e-9);
        let finite = self.vertices.iter().all(|v| v[0].is_finite() && v[1].is_finite());
        if !(finite && self.radius.is_finite() && self.centre.iter().all(|c| c.is_finite())) {
            // A degenerate vertex: no disc, every clip visits the vertices.
            self.centre = [0.0, 0.0];
            self.radius = f64::INFINITY;
        }
    }

    /// Intersects with the half-plane `h`. Returns false when the polygon becomes empty.
    pub fn clip(&mut self, h: &Line) -> bool {
        // The disc inside the half-plane: no vertex is cut (the rounding of the test is far
        // below the vertex tolerance below).
        if h.value(self.centre) + self.radius <= 0.0 {
            return true;
        }
        let k = self.lines.len();
        // The rounding of a·u + b·x − c.
        let outside =
            |v: &[f64; 2]| h.value(*v) > 1e-12 * ((h.a * v[0]).abs() + (h.b * v[1]).abs() + h.c.abs()) + 1e-300;
        if !self.vertices.iter().any(outside) {
            return true;
        }
        self.inside.clear();
        self.inside.extend(self.vertices.iter().map(|v| !outside(v)));
        if !self.inside.iter().any(|&i| i) {
            self.lines.clear();
            self.vertices.clear();
            return false;
        }
        // Edge j runs from vertex j − 1 to vertex j along line j.
        self.scratch.clear();
        for j in 0..k {
            let start = self.inside[(j + k - 1) % k];
            let end = self.inside[j];
            if start || end {
                self.scratch.push(self.lines[j]);
            }
            if start && !end {
                self.scratch.push(*h);
            }
        }
        std::mem::swap(&mut self.lines, &mut self.scratch);
        self.update_vertices();
        true
    }

    /// Intersects the box with every line of `lines` (the same polygon as clipping them in
    /// order): first the lines whose ids are in `first` (the edges of a neighbouring polygon,
    /// which usually cut it to its final size at once, so that the disc test skips most of the
    /// rest), then the others in order. Err: the source of the line that empties it when the
    /// lines are clipped in order.
    pub fn clip_all(&mut self, lines: &[Line], first: &[u32]) -> Result<(), Source> {
        self.reset();
        self.done.clear();
        self.done.resize(lines.len(), false);
        let mut empty = false;
        for &id in first {
            let k = id as usize;
            if k < lines.len() && !self.done[k] {
                self.done[k] = true;
                if !self.clip(&lines[k]) {
                    empty = true;
                    break;
                }
            }
        }
        if !empty {
            for (k, line) in lines.iter().enumerate() {
                if !self.done[k] && !self.clip(line) {
                    if first.is_empty() {
                        return Err(line.source);
                    }
                    empty = true;
                    break;
                }
            }
        }
        if !empty {
            return Ok(());
        }
        // The diagnosis: the first line in order that empties the polygon.
        self.reset();
        for line in lines {
            if !self.clip(line) {
                return Err(line.source);
            }
        }
        Ok(())
    }

    /// Smallest and largest x over the vertices.
    pub fn x_range(&self) -> (f64, f64) {
        self.vertices
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[1]), hi.max(v[1]))
            })
    }
}

/// The range of u on the horizontal line x = `x` through a polygon given by its lines
/// (lo > hi when the line misses it).
pub fn u_range(lines: &[Line], x: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for l in lines {
        let rest = l.c - l.b * x;
        if l.a > 1e-15 {
            hi = hi.min(rest / l.a);
        } else if l.a < -1e-15 {
            lo = lo.max(rest / l.a);
        }
    }
    (lo, hi)
}

/// [α, β, offset, lo, hi] of the circuit γ (`gamma` on `cables`): α, β and offset are Σ γ_k·g_k
/// for g = `tension` (g_u, g_x, g₀), lo and hi the sums of min and max(γ_k t_min,k, γ_k t_max,k)
/// (`bounds` = t_min, t_max, span); and the cable with the largest |γ_k|·span_k.
#[inline]
fn slab_sums(cables: &[usize], gamma: &[f64], tension: [&[f64]; 3], bounds: [&[f64]; 3]) -> ([f64; 5], usize) {
    let [gu, gx, g0] = tension;
    let [t_min, t_max, span] = bounds;
    let mut sums = [0.0; 5];
    let (mut heaviest, mut weight) = (cables[0], 0.0);
    for (&c, &gc) in cables.iter().zip(gamma) {
        let (p, q) = (gc * t_min[c], gc * t_max[c]);
        let (p, q) = if gc >= 0.0 { (p, q) } else { (q, p) };
        sums[0] += gc * gu[c];
        sums[1] += gc * gx[c];
        sums[2] += gc * g0[c];
        sums[3] += p;
        sums[4] += q;
        let heft = gc.abs() * span[c];
        if heft > weight {
            weight = heft;
            heaviest = c;
        }
    }
    (sums, heaviest)
}

/// The slab lo ≤ α·u + β·x + offset ≤ hi of one circuit as two half-planes (`sums` =
/// [α, β, offset, lo, hi]), normalised as [`Line::new`] does, into `lines`.
fn push_slab(lines: &mut Vec<Line>, sums: [f64; 5], source: Source) -> Result<(), Source> {
    let [alpha, beta, offset, lo, hi] = sums;
    let (upper, lower) = (hi - offset, offset - lo);
    let norm = (alpha * alpha + beta * beta).sqrt();
    let inv = 1.0 / norm;
    let (c_upper, c_lower) = (upper * inv, lower * inv);
    if norm.is_finite() && norm > 1e-150 && c_upper.is_finite() && c_lower.is_finite() {
        // The common case of [`Line::new`], with one norm for both lines.
        let (a, b) = (alpha * inv, beta * inv);
        let line = |a: f64, b: f64, c: f64| Line {
            a,
            b,
            c,
            source,
            id: u32::MAX,
        };
        lines.push(line(a, b, c_upper));
        lines.push(line(-a, -b, c_lower));
        return Ok(());
    }
    for (sa, sb, sc) in [(alpha, beta, upper), (-alpha, -beta, lower)] {
        let sc = if sc.is_nan() { f64::INFINITY } else { sc };
        match Line::new(sa, sb, sc, source) {
            Ok(Some(l)) => lines.push(l),
            Ok(None) => {}
            Err(Violated) => return Err(source),
        }
    }
    Ok(())
}

/// Cable subsets above this per grid point are refused (the enumeration is C(n, n − rank + 1)).
pub const MAX_SUBSETS: u64 = 200_000;

/// C(n, k), saturating.
pub fn binomial(n: usize, k: usize) -> u64 {
    let k = k.min(n.saturating_sub(k));
    let mut c: u64 = 1;
    for i in 0..k {
        c = c.saturating_mul((n - i) as u64) / (i as u64 + 1);
    }
    c
}

/// Scratch of the projection for n cables and m wrench rows.
#[derive(Clone, Debug)]
pub struct Projector {
    n: usize,
    m: usize,
    /// Wᵀ, n × m column-major, then R above the diagonal and the reflectors below.
    b: Vec<f64>,
    perm: Vec<usize>,
    tau: Vec<f64>,
    /// Q, n × n column-major.
    q: Vec<f64>,
    rank: usize,
    /// t(u, x) = g0 + gu·u + gx·x + N·λ.
    pub g0: Vec<f64>,
    pub gu: Vec<f64>,
    pub gx: Vec<f64>,
    z: [Vec<f64>; 3],
    subset: Vec<usize>,
    gamma: Vec<f64>,
    elim: Vec<f64>,
    order: Vec<usize>,
    /// 2-D cross products of the null-basis rows of cable pairs (n × n, upper triangle).
    cross: Vec<f64>,
    /// min(t_max − t_min, 1e300) per cable (the weight that names a circuit's cable).
    span: Vec<f64>,
    /// The half-planes of the last [`Projector::tension_lines`].
    pub lines: Vec<Line>,
}

/// Rank tolerance of the QR, relative to the largest column norm of Wᵀ.
const RANK_RTOL: f64 = 1e-11;
/// Circuits whose normalised left null vector has a residual above this are dropped as
/// rank-deficient subsets.
const CIRCUIT_TOL: f64 = 1e-10;

impl Projector {
    pub fn new(n: usize, m: usize) -> Projector {
        Projector {
            n,
            m,
            b: vec![0.0; n * m],
            perm: vec![0; m],
            tau: vec![0.0; m],
            q: vec![0.0; n * n],
            rank: 0,
            g0: vec![0.0; n],
            gu: vec![0.0; n],
            gx: vec![0.0; n],
            z: [vec![0.0; m], vec![0.0; m], vec![0.0; m]],
            subset: vec![0; n],
            gamma: vec![0.0; n],
            elim: vec![0.0; n * (n + 1)],
            order: vec![0; n + 1],
            cross: vec![0.0; n * n],
            span: vec![0.0; n],
            lines: Vec::with_capacity(4 * n + 16),
        }
    }

    /// The number of cable subsets the projection enumerates for a full-rank W.
    pub fn subsets(n: usize, m: usize) -> u64 {
        binomial(n, n.saturating_sub(m) + 1)
    }

    /// Factors W (m × n) and maps w = a·u + b·x + c into tension space; then writes the tension
    /// box's half-planes (bounds `t_min`, `t_max`) into `self.lines`. Returns Err(source) when a
    /// constraint independent of (u, x) fails (no (u, x) at all), with its source in `self.lines`'s
    /// last entry.
    pub fn tension_lines(
        &mut self,
        w: &DMatrix<f64>,
        a: &[f64],
        b: &[f64],
        c: &[f64],
        t_min: &[f64],
        t_max: &[f64],
    ) -> Result<(), Source> {
        let (n, m) = (self.n, self.m);
        self.lines.clear();
        for (i, span) in self.span.iter_mut().enumerate() {
            *span = (t_max[i] - t_min[i]).min(1e300);
        }
        self.factor(w);
        let r = self.rank;
        // Particular solutions z = R₁⁻ᵀ·Pᵀ·w for w = a, b, c; consistency rows j ≥ r.
        let mut residual = [[0.0; 3]; 6];
        let mut residual_rows = 0;
        for (slot, rhs) in [a, b, c].into_iter().enumerate() {
            for j in 0..m {
                let mut value = rhs[self.perm[j]];
                for k in 0..j.min(r) {
                    value -= self.b[j * n + k] * self.z[slot][k];
                }
                if j < r {
                    self.z[slot][j] = value / self.b[j * n + j];
                } else if j - r < 6 {
                    residual[j - r][slot] = value;
                    residual_rows = residual_rows.max(j - r + 1);
                }
            }
        }
        for (slot, g) in [&mut self.g0, &mut self.gu, &mut self.gx].into_iter().enumerate() {
            let z = &self.z[[2, 0, 1][slot]];
            for (i, gi) in g.iter_mut().enumerate() {
                *gi = (0..r).map(|k| self.q[k * n + i] * z[k]).sum();
            }
        }
        // Consistency: each residual row must vanish (a line, as two half-planes with a slack).
        for row in residual.iter().take(residual_rows) {
            let scale = 1e-9 * (1.0 + row[2].abs());
            for sign in [1.0, -1.0] {
                match Line::new(sign * row[0], sign * row[1], -sign * row[2] + scale, Source::Range) {
                    Ok(Some(l)) => self.lines.push(l),
                    Ok(None) => {}
                    Err(Violated) => return Err(Source::Range),
                }
            }
        }
        // Circuits of the null space.
        let d = n - r;
        let size = d + 1;
        if r == 0 || size > n {
            return Ok(());
        }
        if d == 2 {
            return self.pair_circuits(t_min, t_max);
        }
        for (k, s) in self.subset.iter_mut().enumerate().take(size) {
            *s = k;
        }
        loop {
            if self.circuit(size) {
                self.circuit_lines(size, t_min, t_max)?;
            }
            // Next subset in lexicographic order.
            let mut k = size;
            let mut advanced = false;
            while k > 0 {
                k -= 1;
                if self.subset[k] < n - size + k {
                    advanced = true;
                    break;
                }
            }
            if !advanced {
                return Ok(());
            }
            self.subset[k] += 1;
            for j in k + 1..size {
                self.subset[j] = self.subset[j - 1] + 1;
            }
        }
    }

    /// The circuits of a 2-D null space, in the lexicographic order of their cable triples
    /// {i, j, k}: γ = (n_j × n_k, n_k × n_i, n_i × n_j) with n_i the null-basis row of cable i
    /// (the 2-D cross products are computed once per pair), then [`Projector::circuit_lines`].
    fn pair_circuits(&mut self, t_min: &[f64], t_max: &[f64]) -> Result<(), Source> {
        let (n, r) = (self.n, self.rank);
        for i in 0..n {
            for j in i + 1..n {
                let (ai, bi) = (self.q[r * n + i], self.q[(r + 1) * n + i]);
                let (aj, bj) = (self.q[r * n + j], self.q[(r + 1) * n + j]);
                self.cross[i * n + j] = ai * bj - aj * bi;
            }
        }
        let (gu, gx, g0) = (&self.gu[..n], &self.gx[..n], &self.g0[..n]);
        let (t_min, t_max, span) = (&t_min[..n], &t_max[..n], &self.span[..n]);
        let (null0, null1) = (&self.q[r * n..(r + 1) * n], &self.q[(r + 1) * n..(r + 2) * n]);
        let cross = &self.cross[..n * n];
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    let cables = [i, j, k];
                    let g = [cross[j * n + k], -cross[i * n + k], cross[i * n + j]];
                    // The tests of [`Projector::normalise_circuit`] on the unnormalised γ (the
                    // half-planes do not depend on its scale): |γ| > 1e-9, and γᵀ·N_S, which
                    // vanishes up to rounding unless the triple is nearly degenerate.
                    let norm2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                    if !(norm2 > 1e-18) || !norm2.is_finite() {
                        continue;
                    }
                    let tol2 = CIRCUIT_TOL * CIRCUIT_TOL * norm2;
                    let residual2 = |null: &[f64]| (g[0] * null[i] + g[1] * null[j] + g[2] * null[k]).powi(2);
                    if residual2(null0) > tol2 || residual2(null1) > tol2 {
                        continue;
                    }
                    let (sums, heaviest) = slab_sums(&cables, &g, [gu, gx, g0], [t_min, t_max, span]);
                    push_slab(&mut self.lines, sums, Source::Tension(heaviest))?;
                }
            }
        }
        Ok(())
    }

    /// The two half-planes of the circuit γ (`self.gamma` on `self.subset[..size]`): Σ γ_k t_k
    /// within [Σ min(γ_k t_min,k, γ_k t_max,k), Σ max(…)], into `self.lines`.
    fn circuit_lines(&mut self, size: usize, t_min: &[f64], t_max: &[f64]) -> Result<(), Source> {
        let tension = [&self.gu[..], &self.gx[..], &self.g0[..]];
        let (sums, heaviest) = slab_sums(
            &self.subset[..size],
            &self.gamma[..size],
            tension,
            [t_min, t_max, &self.span],
        );
        push_slab(&mut self.lines, sums, Source::Tension(heaviest))
    }

    /// The left null vector γ of N_S (S = `self.subset[..size]`) into `self.gamma`, of unit
    /// length; false when N_S has rank below d (no circuit on S).
    fn circuit(&mut self, size: usize) -> bool {
        let (n, r) = (self.n, self.rank);
        let d = size - 1;
        let null = |row: usize, col: usize| self.q[(r + col) * n + row];
        match d {
            0 => self.gamma[0] = 1.0,
            1 => {
                let (p, q) = (null(self.subset[0], 0), null(self.subset[1], 0));
                self.gamma[0] = q;
                self.gamma[1] = -p;
            }
            _ => {
                // Gaussian elimination with complete pivoting on N_Sᵀ (d × (d + 1), row-major):
                // the column left without a pivot is the free one (γ may vanish on any column).
                let cols = size;
                for row in 0..d {
                    for col in 0..cols {
                        self.elim[row * cols + col] = null(self.subset[col], row);
                    }
                }
                let order = &mut self.order[..cols];
                for (k, o) in order.iter_mut().enumerate() {
                    *o = k;
                }
                for p in 0..d {
                    let (mut best_row, mut best_col, mut value) = (p, p, -1.0);
                    for row in p..d {
                        for c in p..cols {
                            let v = self.elim[row * cols + order[c]].abs();
                            if v > value {
                                (best_row, best_col, value) = (row, c, v);
                            }
                        }
                    }
                    if !(value > 1e-9) {
                        return false;
                    }
                    if best_row != p {
                        for col in 0..cols {
                            self.elim.swap(p * cols + col, best_row * cols + col);
                        }
                    }
                    order.swap(p, best_col);
                    let pivot = self.elim[p * cols + order[p]];
                    for row in p + 1..d {
                        let f = self.elim[row * cols + order[p]] / pivot;
                        for c in p..cols {
                            self.elim[row * cols + order[c]] -= f * self.elim[p * cols + order[c]];
                        }
                    }
                }
                // The free column gets 1; back substitution in pivot order.
                let free = order[d];
                self.gamma.iter_mut().take(cols).for_each(|g| *g = 0.0);
                self.gamma[free] = 1.0;
                for p in (0..d).rev() {
                    let mut value = -self.elim[p * cols + free];
                    for c in p + 1..d {
                        value -= self.elim[p * cols + order[c]] * self.gamma[order[c]];
                    }
                    self.gamma[order[p]] = value / self.elim[p * cols + order[p]];
                }
            }
        }
        self.normalise_circuit(size)
    }

    /// Scales γ (`self.gamma[..size]`) to unit length and checks γᵀ·N_S = 0; false when γ
    /// vanishes (N_S has rank below d) or the residual is above [`CIRCUIT_TOL`].
    fn normalise_circuit(&mut self, size: usize) -> bool {
        let (n, r, d) = (self.n, self.rank, size - 1);
        let null = |row: usize, col: usize| self.q[(r + col) * n + row];
        let norm = self.gamma[..size].iter().map(|g| g * g).sum::<f64>().sqrt();
        if !(norm > 1e-9) || !norm.is_finite() {
            return false;
        }
        for g in &mut self.gamma[..size] {
            *g /= norm;
        }
        // γᵀ·N_S must vanish (it does up to rounding unless the subset is nearly degenerate).
        for col in 0..d {
            let dot: f64 = (0..size).map(|k| self.gamma[k] * null(self.subset[k], col)).sum();
            if dot.abs() > CIRCUIT_TOL {
                return false;
            }
        }
        true
    }

    /// Column-pivoted Householder QR of Wᵀ (n × m) and the explicit Q.
    fn factor(&mut self, w: &DMatrix<f64>) {
        let (n, m) = (self.n, self.m);
        for j in 0..m {
            for i in 0..n {
                self.b[j * n + i] = w[(j, i)];
            }
            self.perm[j] = j;
        }
        let col_norm =
            |b: &[f64], j: usize, from: usize| b[j * n + from..(j + 1) * n].iter().map(|v| v * v).sum::<f64>();
        let first = (0..m).map(|j| col_norm(&self.b, j, 0)).fold(0.0, f64::max).sqrt();
        let mut rank = 0;
        for k in 0..m.min(n) {
            let (best, norm2) =
                (k..m)
                    .map(|j| (j, col_norm(&self.b, j, k)))
                    .fold((k, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            let norm = norm2.sqrt();
            if !(norm > RANK_RTOL * first) {
                break;
            }
            if best != k {
                for i in 0..n {
                    self.b.swap(k * n + i, best * n + i);
                }
                self.perm.swap(k, best);
            }
            // Reflector H = I − τ·v·vᵀ with v = (1, b[k+1..]/(b_kk − α)), α = −sign(b_kk)·norm.
            let bkk = self.b[k * n + k];
            let alpha = if bkk >= 0.0 { -norm } else { norm };
            let v0 = bkk - alpha;
            for i in k + 1..n {
                self.b[k * n + i] /= v0;
            }
            let tau = -v0 / alpha;
            self.tau[k] = tau;
            self.b[k * n + k] = alpha;
            for j in k + 1..m {
                let mut dot = self.b[j * n + k];
                for i in k + 1..n {
                    dot += self.b[k * n + i] * self.b[j * n + i];
                }
                dot *= tau;
                self.b[j * n + k] -= dot;
                for i in k + 1..n {
                    self.b[j * n + i] -= dot * self.b[k * n + i];
                }
            }
            rank = k + 1;
        }
        self.rank = rank;
        // Q = H_0·H_1·…·H_{r−1}, applied to the identity from the right-most reflector.
        self.q.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.q[i * n + i] = 1.0;
        }
        for k in (0..rank).rev() {
            let tau = self.tau[k];
            for col in 0..n {
                let mut dot = self.q[col * n + k];
                for i in k + 1..n {
                    dot += self.b[k * n + i] * self.q[col * n + i];
                }
                dot *= tau;
                self.q[col * n + k] -= dot;
                for i in k + 1..n {
                    self.q[col * n + i] -= dot * self.b[k * n + i];
                }
            }
        }
    }

    /// Rank of the last factored W.
    pub fn rank(&self) -> usize {
        self.rank
    }
}
