//! Reference trajectories of the seed's experiments (seed §4.2.1, §4.3.1).
//!
//! A [`Path`] is a closed curve (circle or rhombus) in a coordinate plane, parametrised
//! by s ∈ [0, 1]. The Bézier [`time_law`] maps normalised time τ = t/T onto s, and
//! [`sample`] fills position, velocity and acceleration at `rate` Hz, both ends included.
//!
//! `point`, `distance`, `time_law` and `sample` allocate nothing and never panic on their
//! success path; only the construction of an error message allocates.

use nalgebra::Vector3;
use std::f64::consts::{PI, SQRT_2};

use crate::names::named_enum;

named_enum! {
    ignore_ascii_case;
    /// Coordinate plane of a path: `XY` → axes (x, y), `XZ` → (x, z), `YZ` → (y, z).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Plane {
        XY => "xy",
        XZ => "xz",
        YZ => "yz",
    }
}

impl Plane {
    /// The plane's first and second unit axes.
    pub fn axes(&self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Plane::XY => (Vector3::x(), Vector3::y()),
            Plane::XZ => (Vector3::x(), Vector3::z()),
            Plane::YZ => (Vector3::y(), Vector3::z()),
        }
    }
}

/// Shape of a path. Sizes in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Circle of the given diameter.
    Circle { diameter: f64 },
    /// Square of the given side turned 45°: vertices at centre ± side/√2 along the axes.
    Rhombus { side: f64 },
}

/// A closed reference path about `centre` in `plane`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path {
    pub centre: Vector3<f64>,
    pub plane: Plane,
    pub shape: Shape,
}

/// Errors of this module.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

fn invalid(msg: &str) -> TrajectoryError {
    TrajectoryError::InvalidInput(msg.to_string())
}

/// Bézier time law s(τ) with control values (0, 0, ½, 1, 1): returns (s, ds/dτ, d²s/dτ²).
///
/// The quartic Bernstein form reduces to s = 3τ² − 2τ³, so s' = 6τ(1 − τ), s'' = 6 − 12τ.
/// τ is clamped to [0, 1]: before the start the result is (0, 0, 0), after the end (1, 0, 0).
/// A NaN τ gives NaN.
pub fn time_law(tau: f64) -> (f64, f64, f64) {
    if tau < 0.0 {
        (0.0, 0.0, 0.0)
    } else if tau > 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let t2 = tau * tau;
        (3.0 * t2 - 2.0 * t2 * tau, 6.0 * tau * (1.0 - tau), 6.0 - 12.0 * tau)
    }
}

impl Path {
    /// Validated constructor: finite centre, finite size > 0.
    pub fn new(centre: Vector3<f64>, plane: Plane, shape: Shape) -> Result<Path, TrajectoryError> {
        let path = Path { centre, plane, shape };
        path.validate()?;
        Ok(path)
    }

    /// Checks a path whose public fields may have been set directly.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        if !self.centre.iter().all(|c| c.is_finite()) {
            return Err(invalid("path centre must be finite"));
        }
        let size = self.size();
        if !(size.is_finite() && size > 0.0) {
            return Err(invalid("path size (diameter or side) must be finite and > 0"));
        }
        Ok(())
    }

    /// Diameter of a circle, side of a rhombus.
    pub fn size(&self) -> f64 {
        match self.shape {
            Shape::Circle { diameter } => diameter,
            Shape::Rhombus { side } => side,
        }
    }

    /// Length of the closed path.
    pub fn perimeter(&self) -> f64 {
        match self.shape {
            Shape::Circle { diameter } => PI * diameter,
            Shape::Rhombus { side } => 4.0 * side,
        }
    }

    /// Rhombus vertices in travel order: bottom (−axis2), +axis1, top (+axis2), −axis1.
    /// For a circle, the four points at the same places on the circle (s = 0, ¼, ½, ¾).
    pub fn vertices(&self) -> [Vector3<f64>; 4] {
        let (e1, e2) = self.plane.axes();
        let h = match self.shape {
            Shape::Circle { diameter } => 0.5 * diameter,
            Shape::Rhombus { side } => side / SQRT_2,
        };
        let c = self.centre;
        [c - e2 * h, c + e1 * h, c + e2 * h, c - e1 * h]
    }

    /// Position and its first and second derivatives with respect to the path parameter
    /// s ∈ [0, 1].
    ///
    /// Circle: θ(s) = −π/2 + 2πs from the first axis towards the second.
    /// Rhombus: constant speed 4·side in s, each side a quarter of s. At a corner
    /// (s = ¼, ½, ¾, and s = 0) the derivatives are those of the side being entered; at s = 1
    /// they are those of the last side (no side is entered at the end of the path).
    /// Outside [0, 1] the (closed) path repeats with period 1.
    pub fn point(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (e1, e2) = self.plane.axes();
        match self.shape {
            Shape::Circle { diameter } => {
                let r = 0.5 * diameter;
                let w = 2.0 * PI;
                let (sin, cos) = (-0.5 * PI + w * s).sin_cos();
                let radial = e1 * cos + e2 * sin;
                let tangent = e2 * cos - e1 * sin;
                (self.centre + radial * r, tangent * (r * w), radial * (-r * w * w))
            }
            Shape::Rhombus { .. } => {
                let s = if (0.0..=1.0).contains(&s) { s } else { s.rem_euclid(1.0) };
                let v = self.vertices();
                let x = 4.0 * s;
                // Side index 0..=3; NaN casts to 0 and saturates, so no out-of-range index.
                let k = (x.floor() as usize).min(3);
                let u = x - k as f64;
                let (a, b) = (v[k], v[(k + 1) % 4]);
                // (1−u)·a + u·b hits the vertices exactly at u = 0 and u = 1.
                (a * (1.0 - u) + b * u, (b - a) * 4.0, Vector3::zeros())
            }
        }
    }

    /// Distance from a point to the reference path (the closed curve) in 3-D.
    pub fn distance(&self, q: &Vector3<f64>) -> f64 {
        match self.shape {
            Shape::Circle { diameter } => {
                let (e1, e2) = self.plane.axes();
                let d = q - self.centre;
                let (x, y) = (d.dot(&e1), d.dot(&e2));
                let n = d - e1 * x - e2 * y;
                // At the centre x = y = 0 and this is sqrt(R² + q_n²).
                (x.hypot(y) - 0.5 * diameter).hypot(n.norm())
            }
            Shape::Rhombus { .. } => {
                let v = self.vertices();
                let mut best = f64::INFINITY;
                for k in 0..4 {
                    best = best.min(segment_distance(q, &v[k], &v[(k + 1) % 4]));
                }
                best
            }
        }
    }
}

/// Distance from q to the segment [a, b].
fn segment_distance(q: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((q - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q - (a + ab * t)).norm()
}

/// Largest number of trajectory samples, both ends included: 10⁷ (1000 s at 10 kHz).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Number of samples of a trajectory: duration·rate + 1, both ends included.
///
/// Rejects non-finite or non-positive inputs, duration·rate farther than 1e-9 from an
/// integer, fewer than 2 samples, and more than [`MAX_SAMPLES`] samples (a trajectory is held
/// in memory: 10⁷ samples of position, velocity and acceleration take 0.8 GB).
pub fn sample_count(duration: f64, rate: f64) -> Result<usize, TrajectoryError> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(invalid("duration must be finite and > 0"));
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(invalid("rate must be finite and > 0"));
    }
    let n = duration * rate;
    let m = n.round();
    if !n.is_finite() || (n - m).abs() > 1e-9 {
        return Err(invalid("duration * rate must be an integer (within 1e-9)"));
    }
    if m < 1.0 {
        return Err(invalid("duration * rate must be at least 1"));
    }
    if m >= MAX_SAMPLES as f64 {
        return Err(invalid("too many samples: duration * rate must be below 10^7"));
    }
    Ok(m as usize + 1)
}

/// Samples `path` under the time law over `duration` seconds at `rate` Hz.
///
/// Fills t_k = k/rate, p = point(s(τ)), v = p'(s)·ṡ and a = p''(s)·ṡ² + p'(s)·s̈, with
/// ṡ = s'(τ)/T and s̈ = s''(τ)/T². τ_k = k/(N−1), which equals t_k/T (exactly so when
/// duration·rate is an integer), so the last sample is exactly at τ = 1. All slices must have
/// length [`sample_count`]`(duration, rate)`.
///
/// For a rhombus the velocity direction jumps at the corners; a sample exactly on a corner
/// gets the derivative of the side being entered (see [`Path::point`]).
pub fn sample(
    path: &Path,
    duration: f64,
    rate: f64,
    time: &mut [f64],
    pos: &mut [Vector3<f64>],
    vel: &mut [Vector3<f64>],
    acc: &mut [Vector3<f64>],
) -> Result<(), TrajectoryError> {
    path.validate()?;
    let n = sample_count(duration, rate)?;
    if time.len() != n || pos.len() != n || vel.len() != n || acc.len() != n {
        return Err(invalid(
            "time, pos, vel and acc must all have length sample_count(duration, rate)",
        ));
    }
    let last = (n - 1) as f64;
    let inv_t = 1.0 / duration;
    let samples = time
        .iter_mut()
        .zip(pos.iter_mut())
        .zip(vel.iter_mut())
        .zip(acc.iter_mut());
    for (k, (((t, p), v), a)) in samples.enumerate() {
        let kf = k as f64;
        *t = kf / rate;
        let (s, ds, dds) = time_law(kf / last);
        let (sd, sdd) = (ds * inv_t, dds * inv_t * inv_t);
        let (x, dx, ddx) = path.point(s);
        *p = x;
        *v = dx * sd;
        *a = ddx * (sd * sd) + dx * sdd;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_1_SQRT_2;

    const PLANES: [Plane; 3] = [Plane::XY, Plane::XZ, Plane::YZ];

    fn centre() -> Vector3<f64> {
        Vector3::new(0.1, -0.2, 0.3)
    }

    fn circle(plane: Plane, d: f64) -> Path {
        Path::new(centre(), plane, Shape::Circle { diameter: d }).unwrap()
    }

    fn rhombus(plane: Plane, side: f64) -> Path {
        Path::new(centre(), plane, Shape::Rhombus { side }).unwrap()
    }

    struct Samples {
        t: Vec<f64>,
        p: Vec<Vector3<f64>>,
        v: Vec<Vector3<f64>>,
        a: Vec<Vector3<f64>>,
    }

    fn run(path: &Path, duration: f64, rate: f64) -> Samples {
        let n = sample_count(duration, rate).unwrap();
        let mut s = Samples {
            t: vec![f64::NAN; n],
            p: vec![Vector3::repeat(f64::NAN); n],
            v: vec![Vector3::repeat(f64::NAN); n],
            a: vec![Vector3::repeat(f64::NAN); n],
        };
        sample(path, duration, rate, &mut s.t, &mut s.p, &mut s.v, &mut s.a).unwrap();
        s
    }

    /// Bézier value, first and second derivative from the Bernstein basis directly.
    fn bernstein(tau: f64) -> (f64, f64, f64) {
        let p = [0.0, 0.0, 0.5, 1.0, 1.0];
        let binom = |n: i32, i: i32| -> f64 { (1..=i).map(|j| (n - i + j) as f64 / j as f64).product() };
        let b = |n: i32, i: i32| binom(n, i) * tau.powi(i) * (1.0 - tau).powi(n - i);
        let s: f64 = (0..=4).map(|i| p[i as usize] * b(4, i)).sum();
        let ds: f64 = (0..=3)
            .map(|i| 4.0 * (p[i as usize + 1] - p[i as usize]) * b(3, i))
            .sum();
        let dds: f64 = (0..=2)
            .map(|i| {
                let i_ = i as usize;
                12.0 * (p[i_ + 2] - 2.0 * p[i_ + 1] + p[i_]) * b(2, i)
            })
            .sum();
        (s, ds, dds)
    }

    #[test]
    fn time_law_matches_bernstein() {
        for k in 0..=1000 {
            let tau = k as f64 / 1000.0;
            let (s, ds, dds) = time_law(tau);
            let (bs, bds, bdds) = bernstein(tau);
            assert!((s - bs).abs() < 1e-14, "s at {tau}");
            assert!((ds - bds).abs() < 1e-13, "s' at {tau}");
            assert!((dds - bdds).abs() < 1e-12, "s'' at {tau}");
        }
    }

    #[test]
    fn time_law_ends() {
        assert_eq!(time_law(0.0), (0.0, 0.0, 6.0));
        assert_eq!(time_law(1.0), (1.0, 0.0, -6.0));
        assert_eq!(time_law(0.5).0, 0.5);
        assert_eq!(time_law(-0.1), (0.0, 0.0, 0.0));
        assert_eq!(time_law(1.1), (1.0, 0.0, 0.0));
        assert!(time_law(f64::NAN).0.is_nan());
        // Monotone on [0, 1].
        let mut prev = -1.0;
        for k in 0..=100 {
            let s = time_law(k as f64 / 100.0).0;
            assert!(s > prev);
            prev = s;
        }
    }

    #[test]
    fn plane_names_and_axes() {
        for p in PLANES {
            assert_eq!(Plane::from_name(p.name()), Some(p));
            assert_eq!(Plane::from_name(&p.name().to_uppercase()), Some(p));
            let (a, b) = p.axes();
            assert_eq!(a.norm(), 1.0);
            assert_eq!(b.norm(), 1.0);
            assert_eq!(a.dot(&b), 0.0);
        }
        assert_eq!(Plane::from_name("yx"), None);
        assert_eq!(Plane::from_name(""), None);
        assert_eq!(Plane::XZ.axes(), (Vector3::x(), Vector3::z()));
        assert_eq!(Plane::YZ.axes(), (Vector3::y(), Vector3::z()));
    }

    #[test]
    fn path_new_validates() {
        let c = centre();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Path::new(c, Plane::XY, Shape::Circle { diameter: bad }).is_err());
            assert!(Path::new(c, Plane::XY, Shape::Rhombus { side: bad }).is_err());
        }
        let bad_c = Vector3::new(0.0, f64::NAN, 0.0);
        assert!(Path::new(bad_c, Plane::XY, Shape::Circle { diameter: 1.0 }).is_err());
        let e = Path::new(c, Plane::XY, Shape::Circle { diameter: 0.0 }).unwrap_err();
        assert!(e.to_string().starts_with("invalid input: "));
    }

    #[test]
    fn sample_count_cases() {
        assert_eq!(sample_count(10.0, 100.0), Ok(1001));
        assert_eq!(sample_count(1.0, 1.0), Ok(2));
        assert_eq!(sample_count(0.7, 10.0), Ok(8));
        assert_eq!(sample_count(0.1, 30.0), Ok(4)); // 0.1·30 = 3.0000000000000004
        assert_eq!(sample_count(10.0, 100.0 + 1e-12), Ok(1001));
        for (d, r) in [
            (0.0, 100.0),
            (-1.0, 100.0),
            (f64::NAN, 100.0),
            (f64::INFINITY, 100.0),
            (10.0, 0.0),
            (10.0, -5.0),
            (10.0, f64::NAN),
            (10.0, f64::INFINITY),
            (10.0, 100.05),       // 1000.5
            (1.0, 1000.0 + 1e-8), // 1e-8 off an integer
            (1e-12, 1.0),         // rounds to 0 intervals
            (1e300, 1e10),
            (1e300, 1e300), // overflows to inf
            (1e9, 1e6),     // 10^15 samples: too many
            (1e3, 1e4),     // 10^7 + 1 samples: too many
        ] {
            assert!(sample_count(d, r).is_err(), "({d}, {r})");
        }
    }

    #[test]
    fn sample_rejects_bad_slices_and_paths() {
        let path = circle(Plane::XY, 0.1);
        let mut t = vec![0.0; 11];
        let mut p = vec![Vector3::zeros(); 11];
        let mut v = vec![Vector3::zeros(); 11];
        let mut a = vec![Vector3::zeros(); 11];
        assert!(sample(&path, 1.0, 10.0, &mut t, &mut p, &mut v, &mut a).is_ok());
        assert!(sample(&path, 1.0, 10.0, &mut t[..10], &mut p, &mut v, &mut a).is_err());
        assert!(sample(&path, 1.0, 10.0, &mut t, &mut p[..10], &mut v, &mut a).is_err());
        assert!(sample(&path, 1.0, 10.0, &mut t, &mut p, &mut v[..10], &mut a).is_err());
        assert!(sample(&path, 1.0, 10.0, &mut t, &mut p, &mut v, &mut a[..10]).is_err());
        assert!(sample(&path, 1.0, 20.0, &mut t, &mut p, &mut v, &mut a).is_err());
        assert!(sample(&path, 1.0, 10.5, &mut t, &mut p, &mut v, &mut a).is_err());
        let bad = Path {
            shape: Shape::Circle { diameter: -1.0 },
            ..path
        };
        assert!(sample(&bad, 1.0, 10.0, &mut t, &mut p, &mut v, &mut a).is_err());
    }

    #[test]
    fn sample_times_and_ends() {
        for path in [circle(Plane::XZ, 0.15), rhombus(Plane::YZ, 0.075)] {
            let s = run(&path, 10.0, 100.0);
            assert_eq!(s.t.len(), 1001);
            for (k, t) in s.t.iter().enumerate() {
                assert_eq!(*t, k as f64 / 100.0);
            }
            assert_eq!(s.t[1000], 10.0);
            let start = path.vertices()[0];
            let n = s.p.len() - 1;
            for k in [0, n] {
                assert!((s.p[k] - start).norm() < 1e-15);
                assert_eq!(s.v[k], Vector3::zeros());
            }
        }
    }

    /// Central differences of the sampled positions against the analytic v and a.
    fn check_fd(path: &Path, duration: f64, rate: f64, skip: impl Fn(f64, f64) -> bool) {
        let s = run(path, duration, rate);
        let h = 1.0 / rate;
        let scale = path.size();
        let mut checked = 0;
        for k in 1..s.p.len() - 1 {
            let s0 = time_law(s.t[k - 1] / duration).0;
            let s1 = time_law(s.t[k + 1] / duration).0;
            if skip(s0, s1) {
                continue;
            }
            let fv = (s.p[k + 1] - s.p[k - 1]) / (2.0 * h);
            let fa = (s.p[k + 1] - s.p[k] * 2.0 + s.p[k - 1]) / (h * h);
            assert!((fv - s.v[k]).norm() < 1e-5 * scale, "v at k={k}: {fv} vs {}", s.v[k]);
            assert!((fa - s.a[k]).norm() < 1e-4 * scale, "a at k={k}: {fa} vs {}", s.a[k]);
            checked += 1;
        }
        assert!(checked > s.p.len() / 2);
    }

    #[test]
    fn circle_derivatives_vs_finite_differences() {
        for plane in PLANES {
            check_fd(&circle(plane, 0.15), 10.0, 100.0, |_, _| false);
            check_fd(&circle(plane, 1.0), 2.0, 1000.0, |_, _| false);
        }
    }

    #[test]
    fn rhombus_derivatives_vs_finite_differences() {
        // Skip stencils that straddle a corner.
        let straddles = |s0: f64, s1: f64| (4.0 * s0).floor() != (4.0 * s1).floor();
        for plane in PLANES {
            check_fd(&rhombus(plane, 0.075), 10.0, 100.0, straddles);
            check_fd(&rhombus(plane, 1.0), 2.0, 1000.0, straddles);
        }
    }

    #[test]
    fn circle_geometry() {
        for plane in PLANES {
            let (e1, e2) = plane.axes();
            let d = 0.15;
            let path = circle(plane, d);
            // Start −90° from the first axis.
            let (p0, dp0, _) = path.point(0.0);
            assert!((p0 - (centre() - e2 * (d / 2.0))).norm() < 1e-15);
            // Runs from the first axis towards the second.
            assert!((dp0 - e1 * (PI * d)).norm() < 1e-14);
            let p_quarter = path.point(0.25).0;
            assert!((p_quarter - (centre() + e1 * (d / 2.0))).norm() < 1e-15);
            let p_half = path.point(0.5).0;
            assert!((p_half - (centre() + e2 * (d / 2.0))).norm() < 1e-15);
            let s = run(&path, 10.0, 100.0);
            assert!((s.p[1] - s.p[0]).dot(&e1) > 0.0);
            assert!((s.p[1] - s.p[0]).dot(&e2).abs() < (s.p[1] - s.p[0]).dot(&e1));
            let n = e1.cross(&e2);
            for p in &s.p {
                let r = p - centre();
                assert!((r.norm() - d / 2.0).abs() < 1e-15);
                assert!(r.dot(&n).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn rhombus_vertices_exact() {
        for plane in PLANES {
            let (e1, e2) = plane.axes();
            let side = 0.05;
            let h = side / 2f64.sqrt();
            let c = centre();
            let expected = [c - e2 * h, c + e1 * h, c + e2 * h, c - e1 * h, c - e2 * h];
            let path = rhombus(plane, side);
            for (k, want) in expected.iter().enumerate() {
                let got = path.point(k as f64 / 4.0).0;
                assert_eq!(got, *want, "vertex {k} in {plane:?}");
                assert_eq!(got, path.vertices()[k % 4]);
            }
            // Side lengths are `side`; constant speed 4·side.
            for k in 0..4 {
                assert!(((expected[k + 1] - expected[k]).norm() - side).abs() < 1e-15);
                let dp = path.point(k as f64 / 4.0 + 0.1).1;
                assert!((dp.norm() - 4.0 * side).abs() < 1e-14);
                assert_eq!(path.point(k as f64 / 4.0 + 0.1).2, Vector3::zeros());
            }
            // At a corner: the derivative of the side being entered.
            for k in 0..4 {
                let dp = path.point(k as f64 / 4.0).1;
                let want = (expected[k + 1] - expected[k]) * 4.0;
                assert!((dp - want).norm() < 1e-14, "corner {k}");
            }
            // s = 1 ends the last side.
            let dp1 = path.point(1.0).1;
            assert!((dp1 - (expected[4] - expected[3]) * 4.0).norm() < 1e-14);
            // Midpoint of the first side, counter-clockwise: towards +axis1.
            let mid = path.point(0.125).0;
            assert!((mid - (c + (e1 - e2) * (h / 2.0))).norm() < 1e-15);
            // Periodic outside [0, 1].
            assert!((path.point(1.125).0 - mid).norm() < 1e-15);
            assert!((path.point(-0.875).0 - mid).norm() < 1e-15);
        }
    }

    #[test]
    fn distance_zero_on_samples() {
        for plane in PLANES {
            for path in [circle(plane, 0.1), rhombus(plane, 0.05)] {
                let s = run(&path, 10.0, 100.0);
                for p in &s.p {
                    assert!(path.distance(p) < 1e-15, "{:?}", path.shape);
                }
            }
        }
    }

    #[test]
    fn distance_hand_values() {
        let c = centre();
        for plane in PLANES {
            let (e1, e2) = plane.axes();
            let n = e1.cross(&e2);
            let circ = circle(plane, 0.2); // R = 0.1
            assert!((circ.distance(&c) - 0.1).abs() < 1e-15);
            // 0.3 above the centre: sqrt(0.1² + 0.3²).
            let above = c + n * 0.3;
            assert!((circ.distance(&above) - 0.1f64.hypot(0.3)).abs() < 1e-15);
            // In-plane radius 0.4 (3-4-5 in-plane), 0.4 out of plane: hypot(0.3, 0.4) = 0.5.
            let q = c + e1 * 0.24 + e2 * 0.32 + n * 0.4;
            assert!((circ.distance(&q) - 0.5).abs() < 1e-15);

            // Rhombus of side √2: vertices at ±1.
            let rh = rhombus(plane, 2f64.sqrt());
            // Centre to each side: 1/√2.
            assert!((rh.distance(&c) - FRAC_1_SQRT_2).abs() < 1e-15);
            // 2 along +axis1: nearest is the vertex at 1, distance 1.
            assert!((rh.distance(&(c + e1 * 2.0)) - 1.0).abs() < 1e-15);
            // Outside the bottom corner, plus 1 above the plane: sqrt(0.5² + 1²).
            let q = c - e2 * 1.5 + n;
            assert!((rh.distance(&q) - 0.5f64.hypot(1.0)).abs() < 1e-15);
            // Beyond the middle of side 0 (bottom→+axis1) along its outward normal.
            let mid = c + (e1 - e2) * 0.5;
            let out = (e1 - e2) / 2f64.sqrt();
            assert!((rh.distance(&(mid + out * 0.25)) - 0.25).abs() < 1e-15);
        }
    }

    fn arb_path() -> impl Strategy<Value = Path> {
        (
            prop::array::uniform3(-1.0..1.0f64),
            0usize..3,
            any::<bool>(),
            0.01..2.0f64,
        )
            .prop_map(|(c, p, is_circle, size)| {
                let shape = if is_circle {
                    Shape::Circle { diameter: size }
                } else {
                    Shape::Rhombus { side: size }
                };
                Path::new(Vector3::from(c), PLANES[p], shape).unwrap()
            })
    }

    proptest! {
        #[test]
        fn distance_bounds(path in arb_path(), q in prop::array::uniform3(-3.0..3.0f64)) {
            let q = Vector3::from(q);
            let d = path.distance(&q);
            prop_assert!(d >= 0.0);
            let m = 2000;
            let mut nearest = f64::INFINITY;
            for j in 0..m {
                let dj = (q - path.point(j as f64 / m as f64).0).norm();
                prop_assert!(d <= dj + 1e-12, "d={} > {} at j={}", d, dj, j);
                nearest = nearest.min(dj);
            }
            // The nearest curve point is within half a sample spacing of a sample.
            let spacing = path.perimeter() / m as f64;
            prop_assert!(d >= nearest - 0.5 * spacing - 1e-12, "d={} nearest={}", d, nearest);
        }
    }
}
