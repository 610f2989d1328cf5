//! Distance from a cable span to a triangle mesh obstacle.

use super::segment::{self, Span};

/// Distance from `span` to a triangle mesh, or inf when it is at least `bound`: parry's BVH,
/// searched best first with an exact segment–box distance as each node's cost, after a cheap
/// reject (the segment misses the box grown by the best distance so far: a slab test).
/// Hand-written rather than parry's `distance(Segment, TriMesh)`: parry bounds a node by the
/// distance between boxes, the node's and the segment's; a span is long and diagonal, its box
/// covers most of a room-sized mesh, and the search then visits nearly every triangle (7 ms
/// for 10⁴ triangles, against a 5 µs budget).
pub(crate) fn mesh_distance(mesh: &parry3d_f64::shape::TriMesh, span: &Span, bound: f64) -> f64 {
    let nv = |v: parry3d_f64::math::Vector| nalgebra::Vector3::new(v.x, v.y, v.z);
    let max_cost = if bound.is_finite() { bound * bound } else { f64::MAX };
    let inv = span.d.map(|x| 1.0 / x);
    let best = mesh.bvh().find_best(
        max_cost,
        |node, best| {
            let (lo, hi) = (nv(node.mins()), nv(node.maxs()));
            if segment::segment_hits_box(span, &inv, &lo, &hi) {
                return 0.0;
            }
            // A cheap lower bound prunes; the nodes it keeps get their exact cost, which
            // orders the search well.
            if best < f64::MAX && segment::segment_box_lower_bound(span, &inv, &lo, &hi, best.sqrt()) >= best {
                return f64::MAX;
            }
            segment::segment_aabb_distance_squared(&span.p, &span.d, &lo, &hi)
        },
        |leaf, _| {
            let t = mesh.triangle(leaf);
            Some(segment::segment_triangle_distance_squared(
                span,
                &nv(t.a),
                &nv(t.b),
                &nv(t.c),
            ))
        },
    );
    best.map_or(f64::INFINITY, |(_, d2)| d2.sqrt())
}
