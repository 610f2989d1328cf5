//! Closed-form segment–segment distance.
//!
//! Hand-written rather than parry's `distance(Segment, Segment)`: the budget for a whole pose of
//! an 8-cable robot is 0.5 µs, 28 pairs, under 15 ns a pair. parry's query goes through its
//! dynamic dispatcher (`&dyn Shape`, a `Pose` product) and a conversion of every point to glam.
//! This is the clamped solution of Ericson (*Real-Time Collision Detection*, §5.1.9) on a
//! [`Span`] whose direction, squared length and its inverse are computed once per pose, written
//! without branches: one division a pair, clamps that compile to min/max, no sqrt.

use nalgebra::Vector3;

/// Squared lengths below this treat a segment as a point.
pub(crate) const DEGENERATE: f64 = 1e-30;

/// A segment p + s·d, s ∈ [0, 1], with d·d and its inverse (0 for a degenerate segment).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Span {
    pub p: Vector3<f64>,
    pub d: Vector3<f64>,
    pub dd: f64,
    pub inv_dd: f64,
}

impl Span {
    /// The segment [p, q].
    #[inline]
    pub fn new(p: &Vector3<f64>, q: &Vector3<f64>) -> Span {
        let d = q - p;
        let dd = d.dot(&d);
        Span {
            p: *p,
            d,
            dd,
            inv_dd: if dd > DEGENERATE { 1.0 / dd } else { 0.0 },
        }
    }

    /// The end point p + d.
    #[inline]
    pub fn end(&self) -> Vector3<f64> {
        self.p + self.d
    }

    /// Squared distance to `other`.
    #[inline]
    pub fn distance_squared(&self, other: &Span) -> f64 {
        let r = self.p - other.p;
        let f = other.d.dot(&r);
        if self.dd <= DEGENERATE || other.dd <= DEGENERATE {
            return self.degenerate_distance_squared(other, &r, f);
        }
        let c = self.d.dot(&r);
        let b = self.d.dot(&other.d);
        let denom = self.dd * other.dd - b * b;
        // Lines not parallel: their closest s, clamped; parallel (denom 0): any s, take 0.
        let s = if denom > 0.0 {
            clamp01((b * f - c * other.dd) / denom)
        } else {
            0.0
        };
        // The best t for that s, clamped; then the best s for that t (the same s unless t was
        // clamped: Ericson's two cases t0 < 0 and t0 > 1 without a branch).
        let t = clamp01((b * s + f) * other.inv_dd);
        let s = clamp01((b * t - c) * self.inv_dd);
        (r + self.d * s - other.d * t).norm_squared()
    }

    #[cold]
    fn degenerate_distance_squared(&self, other: &Span, r: &Vector3<f64>, f: f64) -> f64 {
        match (self.dd <= DEGENERATE, other.dd <= DEGENERATE) {
            (true, true) => r.norm_squared(),
            (true, false) => (r - other.d * clamp01(f * other.inv_dd)).norm_squared(),
            _ => (r + self.d * clamp01(-self.d.dot(r) * self.inv_dd)).norm_squared(),
        }
    }
}

#[inline(always)]
fn clamp01(x: f64) -> f64 {
    x.clamp(0.0, 1.0)
}

/// Squared distance between segments [p1, q1] and [p2, q2].
#[inline]
pub fn segment_distance_squared(p1: &Vector3<f64>, q1: &Vector3<f64>, p2: &Vector3<f64>, q2: &Vector3<f64>) -> f64 {
    Span::new(p1, q1).distance_squared(&Span::new(p2, q2))
}

/// Distance between segments [p1, q1] and [p2, q2].
#[inline]
pub fn segment_distance(p1: &Vector3<f64>, q1: &Vector3<f64>, p2: &Vector3<f64>, q2: &Vector3<f64>) -> f64 {
    segment_distance_squared(p1, q1, p2, q2).sqrt()
}

/// Distance from point `x` to segment [p, q].
#[inline]
pub fn point_segment_distance(x: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let d = q - p;
    let a = d.dot(&d);
    let s = if a <= DEGENERATE {
        0.0
    } else {
        ((x - p).dot(&d) / a).clamp(0.0, 1.0)
    };
    (p + d * s - x).norm()
}

/// Squared distance between the segment `span` and triangle (a, b, c): 0 where the segment
/// crosses the triangle; else the least of the segment against the three edges and of an end
/// point against the face (where its projection falls inside), which is where the minimum lies.
#[inline]
pub fn segment_triangle_distance_squared(span: &Span, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    let (p, q) = (&span.p, &span.end());
    let n = (b - a).cross(&(c - a));
    let nn = n.dot(&n);
    let mut best = span
        .distance_squared(&Span::new(a, b))
        .min(span.distance_squared(&Span::new(b, c)))
        .min(span.distance_squared(&Span::new(c, a)));
    if nn <= DEGENERATE {
        return best;
    }
    let inside = |x: &Vector3<f64>| {
        (b - a).cross(&(x - a)).dot(&n) >= 0.0
            && (c - b).cross(&(x - b)).dot(&n) >= 0.0
            && (a - c).cross(&(x - c)).dot(&n) >= 0.0
    };
    let hp = n.dot(&(p - a));
    let hq = n.dot(&(q - a));
    if ((hp <= 0.0 && hq >= 0.0) || (hp >= 0.0 && hq <= 0.0)) && hp != hq {
        let x = p + (q - p) * (hp / (hp - hq));
        if inside(&x) {
            return 0.0;
        }
    }
    for (x, h) in [(p, hp), (q, hq)] {
        if inside(&(x - n * (h / nn))) {
            best = best.min(h * h / nn);
        }
    }
    best
}

/// Whether the segment `span` meets the box [lo, hi] (a slab test; `inv` holds 1/d per axis,
/// inf where d is 0). A box grown by m is met by every segment closer than m to the box.
#[inline]
pub fn segment_hits_box(span: &Span, inv: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> bool {
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for k in 0..3 {
        if span.d[k] == 0.0 {
            if span.p[k] < lo[k] || span.p[k] > hi[k] {
                return false;
            }
            continue;
        }
        let t0 = (lo[k] - span.p[k]) * inv[k];
        let t1 = (hi[k] - span.p[k]) * inv[k];
        enter = enter.max(t0.min(t1));
        leave = leave.min(t0.max(t1));
    }
    enter <= leave
}

/// A prune test for a BVH search: a value `≤ d²` whenever the distance `d` between the segment
/// `span` and the box [lo, hi] is below `grow` (so a value `≥ grow²` proves `d ≥ grow`), and
/// f64::MAX when no point of the segment is in the box grown by `grow`. It clips the segment to
/// the grown box (every point closer than `grow` lies in that part) and measures the box to
/// the clipped part's bounding box. Cheaper than [`segment_aabb_distance_squared`].
#[inline]
pub fn segment_box_lower_bound(
    span: &Span,
    inv: &Vector3<f64>,
    lo: &Vector3<f64>,
    hi: &Vector3<f64>,
    grow: f64,
) -> f64 {
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (l, h) = (lo[k] - grow, hi[k] + grow);
        if span.d[k] == 0.0 {
            if span.p[k] < l || span.p[k] > h {
                return f64::MAX;
            }
            continue;
        }
        let t0 = (l - span.p[k]) * inv[k];
        let t1 = (h - span.p[k]) * inv[k];
        enter = enter.max(t0.min(t1));
        leave = leave.min(t0.max(t1));
    }
    if enter > leave {
        return f64::MAX;
    }
    let (x0, x1) = (span.p + span.d * enter, span.p + span.d * leave);
    let mut d2 = 0.0;
    for k in 0..3 {
        let gap = (lo[k] - x0[k].max(x1[k])).max(x0[k].min(x1[k]) - hi[k]).max(0.0);
        d2 += gap * gap;
    }
    d2
}

/// Squared distance between the segment p + t·d (t ∈ [0, 1]) and the box [lo, hi]. Exact:
/// the squared distance is convex and piecewise quadratic in t, with pieces split where the
/// point crosses a slab face; each piece's minimum is closed form.
#[inline]
pub fn segment_aabb_distance_squared(p: &Vector3<f64>, d: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> f64 {
    let mut ts = [0.0f64; 8];
    ts[1] = 1.0;
    let mut k = 2;
    for axis in 0..3 {
        if d[axis] != 0.0 {
            for bound in [lo[axis], hi[axis]] {
                let t = (bound - p[axis]) / d[axis];
                if t > 0.0 && t < 1.0 {
                    ts[k] = t;
                    k += 1;
                }
            }
        }
    }
    let ts = &mut ts[..k];
    for i in 1..ts.len() {
        let mut j = i;
        while j > 0 && ts[j - 1] > ts[j] {
            ts.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut best = f64::INFINITY;
    for w in ts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let tm = 0.5 * (t0 + t1);
        let (mut qa, mut qb, mut qc) = (0.0, 0.0, 0.0);
        for axis in 0..3 {
            let x = p[axis] + d[axis] * tm;
            // The excess e(t) = α + β·t on this piece.
            let (alpha, beta) = if x < lo[axis] {
                (lo[axis] - p[axis], -d[axis])
            } else if x > hi[axis] {
                (p[axis] - hi[axis], d[axis])
            } else {
                continue;
            };
            qa += beta * beta;
            qb += 2.0 * alpha * beta;
            qc += alpha * alpha;
        }
        let t = if qa > 0.0 {
            (-qb / (2.0 * qa)).clamp(t0, t1)
        } else if qb > 0.0 {
            t0
        } else {
            t1
        };
        best = best.min((qa * t * t + qb * t + qc).max(0.0));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Brute force: the minimum over a fine grid of (s, t), refined by ternary search in s
    /// (the distance is convex in (s, t)).
    fn brute(p1: &Vector3<f64>, q1: &Vector3<f64>, p2: &Vector3<f64>, q2: &Vector3<f64>) -> f64 {
        let point_dist = |x: &Vector3<f64>| point_segment_distance(x, p2, q2);
        let f = |s: f64| point_dist(&(p1 + (q1 - p1) * s));
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let m1 = lo + (hi - lo) / 3.0;
            let m2 = hi - (hi - lo) / 3.0;
            if f(m1) <= f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
    }

    #[test]
    fn hand_cases() {
        // Crossing at right angles, 1 apart in z.
        let d = segment_distance(&v(-1., 0., 0.), &v(1., 0., 0.), &v(0., -1., 1.), &v(0., 1., 1.));
        assert!((d - 1.0).abs() < 1e-15);
        // Parallel, overlapping, 2 apart.
        let d = segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(0.5, 2., 0.), &v(3., 2., 0.));
        assert!((d - 2.0).abs() < 1e-15);
        // Collinear, end to end, gap 0.5.
        let d = segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(1.5, 0., 0.), &v(3., 0., 0.));
        assert!((d - 0.5).abs() < 1e-15);
        // Shared end point.
        let d = segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(1., 0., 0.), &v(1., 5., 0.));
        assert_eq!(d, 0.0);
        // A point against a segment.
        let d = segment_distance(&v(0., 3., 0.), &v(0., 3., 0.), &v(-1., 0., 0.), &v(1., 0., 0.));
        assert!((d - 3.0).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn triangle_and_box_distances_match_sampling(c in prop::collection::vec(-1.0f64..1.0, 15)) {
            let p = v(c[0], c[1], c[2]);
            let q = v(c[3], c[4], c[5]);
            let (a, b, t) = (v(c[6], c[7], c[8]), v(c[9], c[10], c[11]), v(c[12], c[13], c[14]));
            let tri = segment_triangle_distance_squared(&Span::new(&p, &q), &a, &b, &t).sqrt();
            // Sampled over the triangle (barycentric grid) and the segment: an upper bound.
            let mut sampled = f64::INFINITY;
            for i in 0..=60 {
                for j in 0..=(60 - i) {
                    let x = a + (b - a) * (i as f64 / 60.0) + (t - a) * (j as f64 / 60.0);
                    sampled = sampled.min(point_segment_distance(&x, &p, &q));
                }
            }
            prop_assert!(tri <= sampled + 1e-12, "{tri} above sampled {sampled}");
            let edge = (b - a).norm().max((t - a).norm()).max((t - b).norm());
            prop_assert!(sampled - tri <= edge / 60.0 + 1e-12, "{tri} far below sampled {sampled}");
            let lo = v(c[6].min(c[9]), c[7].min(c[10]), c[8].min(c[11]));
            let hi = v(c[6].max(c[9]), c[7].max(c[10]), c[8].max(c[11]));
            let boxed = segment_aabb_distance_squared(&p, &(q - p), &lo, &hi).sqrt();
            let mut sampled = f64::INFINITY;
            for i in 0..=2000 {
                let x = p + (q - p) * (i as f64 / 2000.0);
                let e = v((lo.x - x.x).max(x.x - hi.x).max(0.0), (lo.y - x.y).max(x.y - hi.y).max(0.0), (lo.z - x.z).max(x.z - hi.z).max(0.0));
                sampled = sampled.min(e.norm());
            }
            prop_assert!(boxed <= sampled + 1e-12 && sampled - boxed <= (q - p).norm() / 2000.0 + 1e-12, "{boxed} vs {sampled}");
            // The pruning tests: a lower bound below `grow`, a prune only at `grow` or more
            // away, and a hit exactly when the distance is 0.
            let span = Span::new(&p, &q);
            let inv = span.d.map(|x| 1.0 / x);
            for grow in [0.0, 0.05, 0.3, 2.0] {
                let bound = segment_box_lower_bound(&span, &inv, &lo, &hi, grow);
                if bound == f64::MAX || bound >= grow * grow {
                    prop_assert!(boxed >= grow - 1e-12, "pruned at {boxed} < {grow}");
                }
                if boxed < grow {
                    prop_assert!(bound <= boxed * boxed + 1e-12, "{bound} above {boxed}²");
                }
            }
            prop_assert_eq!(segment_hits_box(&span, &inv, &lo, &hi), boxed <= 1e-12);
        }

        #[test]
        fn matches_brute_force(c in prop::collection::vec(-1.0f64..1.0, 12)) {
            let p1 = v(c[0], c[1], c[2]);
            let q1 = v(c[3], c[4], c[5]);
            let p2 = v(c[6], c[7], c[8]);
            let q2 = v(c[9], c[10], c[11]);
            let d = segment_distance(&p1, &q1, &p2, &q2);
            let b = brute(&p1, &q1, &p2, &q2);
            prop_assert!(d <= b + 1e-12, "closed form {d} above brute force {b}");
            prop_assert!(b - d < 1e-7, "closed form {d} below brute force {b}");
            prop_assert!((d - segment_distance(&p2, &q2, &p1, &q1)).abs() < 1e-12);
        }
    }
}
