//! The feasible polygon of a problem with a two-dimensional null space:
//! `{λ ∈ ℝ² : lo_i ≤ n_iᵀλ ≤ hi_i}`, built by clipping a bounding square with the 2n half-planes
//! (Sutherland–Hodgman, convex input so at most one vertex more per clip). Then the exact
//! projection of a point onto it, and its area centroid.

use super::active_set::NullSpaceBounds;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Built {
    NonEmpty,
    Empty,
    /// The vertex buffer was too small (cannot happen for convex clipping).
    Overflow,
}

#[derive(Clone, Debug)]
pub(super) struct PolygonWorkspace {
    vertices: Vec<[f64; 2]>,
    scratch: Vec<[f64; 2]>,
    len: usize,
}

/// Polygons thinner than this fraction of their diameter count as segments: their vertices carry
/// rounding errors of about ε·diameter, which make the area centroid of a thinner polygon
/// inaccurate along its length by ε·diameter/width (and the widened clipping turns a true
/// segment into a sliver some 1e-12 wide).
const THIN_RTOL: f64 = 1e-6;

impl PolygonWorkspace {
    pub(super) fn new(max_n: usize) -> Self {
        let capacity = 4 * max_n + 16;
        Self {
            vertices: vec![[0.0; 2]; capacity],
            scratch: vec![[0.0; 2]; capacity],
            len: 0,
        }
    }

    pub(super) fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices[..self.len]
    }

    /// Builds the polygon (requires `bounds.d == 2`); each half-plane is widened by its bound's
    /// tolerance so that segments and points survive. `radius` bounds ‖λ‖ on the feasible set.
    pub(super) fn build(&mut self, bounds: &NullSpaceBounds<'_>, radius: f64) -> Built {
        let r = 2.0 * radius + 1.0;
        self.vertices[..4].copy_from_slice(&[[-r, -r], [r, -r], [r, r], [-r, r]]);
        self.len = 4;
        for i in 0..bounds.n {
            if bounds.row_norm(i) <= bounds.row_tiny {
                continue;
            }
            let normal = [bounds.null_basis[i], bounds.null_basis[i + bounds.n]];
            // n·λ ≤ hi and −n·λ ≤ −lo.
            let half_planes = [
                ([normal[0], normal[1]], bounds.hi[i], bounds.tol(2 * i + 1)),
                ([-normal[0], -normal[1]], -bounds.lo[i], bounds.tol(2 * i)),
            ];
            for (a, b, tol) in half_planes {
                if !self.clip(a, b, tol) {
                    self.len = 0;
                    return Built::Overflow;
                }
                if self.len == 0 {
                    return Built::Empty;
                }
            }
        }
        Built::NonEmpty
    }

    /// Keeps the part with `a·λ ≤ b + tol`. Returns false on buffer overflow.
    fn clip(&mut self, a: [f64; 2], b: f64, tol: f64) -> bool {
        let count = self.len;
        let vertices = &self.vertices[..count];
        let side = |v: [f64; 2]| a[0] * v[0] + a[1] * v[1] - b;
        // Most half-planes of a small problem cut nothing: the polygon stays as it is.
        if vertices.iter().all(|&v| side(v) <= tol) {
            return true;
        }
        let Some(&last) = vertices.last() else {
            return true;
        };
        let capacity = self.scratch.len();
        let mut out = 0;
        let (mut previous, mut s_prev) = (last, side(last));
        for &current in vertices {
            let s_cur = side(current);
            let (in_cur, in_prev) = (s_cur <= tol, s_prev <= tol);
            if in_cur != in_prev {
                let f = ((s_prev - tol) / (s_prev - s_cur)).clamp(0.0, 1.0);
                let crossing = [
                    previous[0] + f * (current[0] - previous[0]),
                    previous[1] + f * (current[1] - previous[1]),
                ];
                if out >= capacity {
                    return false;
                }
                self.scratch[out] = crossing;
                out += 1;
            }
            if in_cur {
                if out >= capacity {
                    return false;
                }
                self.scratch[out] = current;
                out += 1;
            }
            (previous, s_prev) = (current, s_cur);
        }
        std::mem::swap(&mut self.vertices, &mut self.scratch);
        self.len = out;
        true
    }

    /// The point of the (non-empty) polygon nearest to `p`, assuming `p` is outside.
    pub(super) fn nearest_boundary_point(&self, p: [f64; 2]) -> [f64; 2] {
        let v = self.vertices();
        let mut best = p;
        let mut best_dist = f64::INFINITY;
        for k in 0..v.len() {
            let (s, e) = (v[k], v[(k + 1) % v.len()]);
            let edge = [e[0] - s[0], e[1] - s[1]];
            let len2 = edge[0] * edge[0] + edge[1] * edge[1];
            let f = if len2 > 0.0 {
                (((p[0] - s[0]) * edge[0] + (p[1] - s[1]) * edge[1]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = [s[0] + f * edge[0], s[1] + f * edge[1]];
            let dist = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
            if dist < best_dist {
                best_dist = dist;
                best = q;
            }
        }
        best
    }

    /// Area centroid of the (non-empty) polygon; for a segment or point (a polygon thinner than
    /// `THIN_RTOL` of its diameter) the midpoint of its longest chord.
    pub(super) fn centroid(&self) -> [f64; 2] {
        let v = self.vertices();
        let Some(&first) = v.first() else {
            return [0.0, 0.0];
        };
        let (mut diameter2, mut a, mut b) = (0.0, first, first);
        for (k, p) in v.iter().enumerate() {
            for q in &v[k + 1..] {
                let dist2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                if dist2 > diameter2 {
                    (diameter2, a, b) = (dist2, *p, *q);
                }
            }
        }
        let midpoint = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        if diameter2 <= 0.0 {
            return midpoint;
        }
        let diameter = diameter2.sqrt();
        let axis = [(b[0] - a[0]) / diameter, (b[1] - a[1]) / diameter];
        let local = |p: [f64; 2]| {
            let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
            [dx * axis[0] + dy * axis[1], dy * axis[0] - dx * axis[1]]
        };
        let (mut y_min, mut y_max) = (0.0_f64, 0.0_f64);
        for p in v {
            let y = local(*p)[1];
            (y_min, y_max) = (y_min.min(y), y_max.max(y));
        }
        if y_max - y_min <= THIN_RTOL * diameter {
            return midpoint;
        }
        let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for k in 0..v.len() {
            let (s, e) = (local(v[k]), local(v[(k + 1) % v.len()]));
            let cross = s[0] * e[1] - e[0] * s[1];
            area2 += cross;
            cx += (s[0] + e[0]) * cross;
            cy += (s[1] + e[1]) * cross;
        }
        if area2 == 0.0 {
            return midpoint;
        }
        let (x, y) = (cx / (3.0 * area2), cy / (3.0 * area2));
        [a[0] + x * axis[0] - y * axis[1], a[1] + x * axis[1] + y * axis[0]]
    }
}
