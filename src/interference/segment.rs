//! Closed-form segment–segment distance.
//!
//! Hand-written rather than parry's `distance(Segment, Segment)`: the budget for a whole pose of
//! an 8-cable robot is 0.5 µs, 28 pairs, under 20 ns a pair. parry's query goes through its
//! dynamic dispatcher (`&dyn Shape`, a `Pose` product) and a conversion of every point to glam;
//! this is the textbook clamped solution (Ericson, *Real-Time Collision Detection*, §5.1.9) on
//! nalgebra vectors, branch-light and bounded.

use nalgebra::Vector3;

/// Squared lengths below this treat a segment as a point.
const DEGENERATE: f64 = 1e-30;

/// Squared distance between segments [p1, q1] and [p2, q2].
#[inline]
pub fn segment_distance_squared(p1: &Vector3<f64>, q1: &Vector3<f64>, p2: &Vector3<f64>, q2: &Vector3<f64>) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= DEGENERATE && e <= DEGENERATE {
        return r.dot(&r);
    }
    if a <= DEGENERATE {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= DEGENERATE {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            // Parallel segments (denom 0): any s works; take 0 and let t's clamp fix it.
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    let gap = r + d1 * s - d2 * t;
    gap.dot(&gap)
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
