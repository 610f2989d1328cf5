//! Length of a cable span inside a solid obstacle (conventions, "Interference"): a box, sphere
//! or cylinder (convex: one ray cast from each end), or a closed mesh (the crossings of its
//! surface along the span, and the parity of a ray from the span's start). An open mesh is a
//! surface: nothing is inside it.

use nalgebra::Vector3;
use parry3d_f64::math::Vector;
use parry3d_f64::query::Ray;

use crate::shapes::{glam, Obstacle, ShapeKind};

/// Surface crossings followed along one ray, at most; past them the rest of the ray counts as
/// inside (the span then interferes).
const MAX_CROSSINGS: usize = 256;
/// Step past a crossing (m) so that the triangles meeting at the same point count once.
const STEP: f64 = 1e-9;
/// The direction of the parity ray: no axis, no diagonal (a ray along a mesh's edges or faces
/// is unlikely).
const PARITY_DIRECTION: [f64; 3] = [
    0.267_261_241_912_424_4,
    0.534_522_483_824_848_8,
    0.801_783_725_737_273_1,
];

/// Length (m) of the span [a, b] inside `obstacle`'s solid; 0 for an open mesh.
pub(crate) fn inside_length(obstacle: &Obstacle, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let len = (b - a).norm();
    if !(len > 0.0 && len.is_finite()) {
        return 0.0;
    }
    let (ga, gb) = (glam(a), glam(b));
    match obstacle.kind() {
        ShapeKind::Mesh(mesh) => {
            if !mesh.is_closed() {
                return 0.0;
            }
            // Inside at a: an odd number of crossings along a ray out past the mesh.
            let far = a.norm() + mesh.reach + 1.0;
            let dir = Vector::new(PARITY_DIRECTION[0], PARITY_DIRECTION[1], PARITY_DIRECTION[2]);
            let (count, complete) = crossings(obstacle, ga, dir, far, |_| {});
            let mut inside = !complete || count % 2 == 1;
            let (mut from, mut total) = (0.0, 0.0);
            let (_, complete) = crossings(obstacle, ga, gb - ga, 1.0, |t| {
                if inside {
                    total += t - from;
                }
                inside = !inside;
                from = t;
            });
            if inside || !complete {
                total += 1.0 - from;
            }
            total.clamp(0.0, 1.0) * len
        }
        _ => {
            let Some(enter) = obstacle
                .shape
                .cast_ray(&obstacle.pose, &Ray::new(ga, gb - ga), 1.0, true)
            else {
                return 0.0;
            };
            let leave = obstacle
                .shape
                .cast_ray(&obstacle.pose, &Ray::new(gb, ga - gb), 1.0, true)
                .unwrap_or(1.0);
            (1.0 - enter - leave).max(0.0) * len
        }
    }
}

/// The surface crossings along origin + t·dir, 0 < t ≤ max_t, in order (`at(t)` for each);
/// returns their count and whether the ray was followed to max_t (false past MAX_CROSSINGS).
fn crossings(obstacle: &Obstacle, origin: Vector, dir: Vector, max_t: f64, mut at: impl FnMut(f64)) -> (usize, bool) {
    let step = STEP / dir.length();
    let mut t0 = 0.0;
    for count in 0..MAX_CROSSINGS {
        let ray = Ray::new(origin + dir * t0, dir);
        match obstacle.shape.cast_ray(&obstacle.pose, &ray, max_t - t0, false) {
            Some(t) => {
                let t = t0 + t;
                at(t);
                t0 = t + step;
                if t0 >= max_t {
                    return (count + 1, true);
                }
            }
            None => return (count, true),
        }
    }
    (MAX_CROSSINGS, false)
}
