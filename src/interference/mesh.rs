//! Distance from cable spans to a triangle mesh obstacle.
//!
//! Hand-written rather than parry's `distance(Segment, TriMesh)`: parry bounds a node by the
//! distance between boxes, the node's and the segment's; a span is long and diagonal, its box
//! covers most of a room-sized mesh, and the search then visits nearly every triangle (7 ms for
//! 10⁴ triangles, against a 5 µs budget for a whole pose of 8 cables). parry's own BVH, searched
//! with an exact segment–box cost, spent 12.6 µs on that pose: one triangle per leaf (depth
//! ~14) and a costly node test. [`MeshTree`] is built once per mesh: four boxes per node, up to
//! [`LEAF`] triangles per leaf with their unit normals, and a branch-free lower bound per box.

#![allow(clippy::needless_range_loop)]

use nalgebra::Vector3;

use super::pairs::edges_distance_squared;
use super::segment::{segment_triangle_distance_squared_with, Span};
pub use crate::shapes::tree::MeshTree;
use crate::shapes::tree::{Child, Kernel, Node, STACK, WIDE};

/// A span with what the box bound needs, computed once per pose.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpanQuery {
    span: Span,
    /// Centre and half extent of the span's box.
    mid: [f64; 3],
    ext: [f64; 3],
    /// Unit axes d × e_k (zero when d ∥ e_k), then d̂ × (the longest of them): all normal to
    /// the span; the span's coordinate on each (constant along it), their absolute components.
    axes: [[f64; 3]; 4],
    along: [f64; 4],
    abs_axes: [[f64; 3]; 4],
    /// The axis that the fourth completes to a basis of the plane normal to the span.
    pair: usize,
}

impl SpanQuery {
    pub fn new(span: &Span) -> SpanQuery {
        let (p, d) = (&span.p, &span.d);
        let q = span.end();
        let mut mid = [0.0; 3];
        let mut ext = [0.0; 3];
        for k in 0..3 {
            mid[k] = 0.5 * (p[k] + q[k]);
            ext[k] = 0.5 * (p[k] - q[k]).abs();
        }
        let raw = [
            [0.0, d.z, -d.y], // d × e_x
            [-d.z, 0.0, d.x], // d × e_y
            [d.y, -d.x, 0.0], // d × e_z
        ];
        let mut axes = [[0.0; 3]; 4];
        let mut norms = [0.0; 3];
        for k in 0..3 {
            let a = raw[k];
            let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            norms[k] = norm;
            if norm > 1e-150 && norm.is_finite() {
                axes[k] = [a[0] / norm, a[1] / norm, a[2] / norm];
            }
        }
        let pair = (0..3).max_by(|&i, &j| norms[i].total_cmp(&norms[j])).unwrap_or(0);
        let len = span.dd.sqrt();
        if len > 1e-150 && len.is_finite() {
            let (u, n) = (d / len, Vector3::from(axes[pair]));
            let m = u.cross(&n);
            axes[3] = [m.x, m.y, m.z];
        }
        let mut along = [0.0; 4];
        let mut abs_axes = [[0.0; 3]; 4];
        for k in 0..4 {
            let u = axes[k];
            along[k] = u[0] * p.x + u[1] * p.y + u[2] * p.z;
            abs_axes[k] = [u[0].abs(), u[1].abs(), u[2].abs()];
        }
        SpanQuery {
            span: *span,
            mid,
            ext,
            axes,
            along,
            abs_axes,
            pair,
        }
    }

    /// A lower bound on the squared distance from the span to the box, the largest of four.
    /// Each projects both onto orthonormal axes, and a projection never lengthens a distance:
    /// on (e_k, d × e_k) the span becomes a segment across e_k at one coordinate on d × e_k; on
    /// the plane normal to the span it becomes a point; the box lies within the product of its
    /// intervals. And the distance between the span's box and the box.
    #[inline(always)]
    fn lower_bound(&self, b: &Child) -> f64 {
        self.box_lower_bound(&b.centre, &b.half)
    }

    /// [`lower_bound`](Self::lower_bound) of a node's children, lane by lane.
    #[inline(always)]
    fn lower_bounds(&self, node: &Node) -> [f64; WIDE] {
        let mut out = [0.0; WIDE];
        for (lane, o) in out.iter_mut().enumerate() {
            let centre = [node.centre[0][lane], node.centre[1][lane], node.centre[2][lane]];
            let half = [node.half[0][lane], node.half[1][lane], node.half[2][lane]];
            *o = self.box_lower_bound(&centre, &half);
        }
        out
    }

    #[inline(always)]
    fn box_lower_bound(&self, b_centre: &[f64; 3], b_half: &[f64; 3]) -> f64 {
        let mut gap = [0.0; 3];
        for k in 0..3 {
            gap[k] = ((b_centre[k] - self.mid[k]).abs() - (b_half[k] + self.ext[k])).max(0.0);
        }
        let mut cross = [0.0; 4];
        for k in 0..4 {
            let u = &self.axes[k];
            let w = &self.abs_axes[k];
            let centre = u[0] * b_centre[0] + u[1] * b_centre[1] + u[2] * b_centre[2];
            let radius = w[0] * b_half[0] + w[1] * b_half[1] + w[2] * b_half[2];
            cross[k] = ((centre - self.along[k]).abs() - radius).max(0.0);
        }
        let boxes = gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2];
        let normal = cross[self.pair] * cross[self.pair] + cross[3] * cross[3];
        let mut best = boxes.max(normal);
        for k in 0..3 {
            best = best.max(gap[k] * gap[k] + cross[k] * cross[k]);
        }
        best
    }
}

impl MeshTree {
    /// Squared lower bound from the span to the whole mesh (its root box).
    #[cfg(test)]
    pub fn root_lower_bound(&self, query: &SpanQuery) -> f64 {
        query.lower_bound(&self.root)
    }

    /// Distance from `span` to the mesh, or inf when it is at least `bound` (exact below it).
    /// Depth first, nearest box first; a box is skipped when its lower bound reaches the best
    /// distance so far, a triangle when the distance to its plane does.
    pub fn distance(&self, query: &SpanQuery, bound: f64) -> f64 {
        match self.kernel {
            // SAFETY: `kernel` is what `Kernel::detect` found this CPU to have.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { self.distance_avx512(query, bound) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { self.distance_avx2(query, bound) },
            _ => self.distance_lanes(query, bound),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2,avx512f,avx512vl")]
    fn distance_avx512(&self, query: &SpanQuery, bound: f64) -> f64 {
        self.distance_lanes(query, bound)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2")]
    fn distance_avx2(&self, query: &SpanQuery, bound: f64) -> f64 {
        self.distance_lanes(query, bound)
    }

    #[inline(always)]
    fn distance_lanes(&self, query: &SpanQuery, bound: f64) -> f64 {
        if self.nodes.is_empty() {
            return f64::INFINITY;
        }
        let span = &query.span;
        let mut best = if bound.is_finite() {
            bound * bound
        } else {
            f64::INFINITY
        };
        let mut found = false;
        let (p, q) = (span.p, span.end());
        // The stack holds (first, count, lower bound) of children, pushed farthest first.
        let mut stack: [(u32, u32, f64); STACK] = [(0, 0, 0.0); STACK];
        let lb = query.lower_bound(&self.root);
        if lb >= best {
            return f64::INFINITY;
        }
        stack[0] = (0, 0, lb);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (first, count, lb) = stack[top];
            if lb >= best {
                continue;
            }
            if count > 0 {
                let start = first as usize;
                let end = start + count as usize;
                for t in self.triangles.get(start..end).unwrap_or(&[]) {
                    let hp = t.normal.dot(&(p - t.a));
                    let hq = t.normal.dot(&(q - t.a));
                    // Both ends on one side: the plane is nearer than the triangle.
                    let plane = if hp * hq > 0.0 { hp.abs().min(hq.abs()) } else { 0.0 };
                    if plane * plane >= best || query.lower_bound(&t.bounds) >= best {
                        continue;
                    }
                    let d2 = segment_triangle_distance_squared_with(span, &t.a, &t.b, &t.c, || {
                        edges_distance_squared(self.kernel, span, &t.a, &t.b, &t.c)
                    });
                    if d2 < best {
                        best = d2;
                        found = true;
                    }
                }
                continue;
            }
            let Some(node) = self.nodes.get(first as usize) else {
                continue;
            };
            // Children nearer than the best, sorted farthest first (pushed first, popped last).
            let mut kids: [(usize, f64); WIDE] = [(0, f64::INFINITY); WIDE];
            let mut n = 0;
            let bounds = query.lower_bounds(node);
            for (i, &lb) in bounds.iter().enumerate().take(node.len.min(WIDE)) {
                if lb < best {
                    let mut j = n;
                    while j > 0 && kids[j - 1].1 < lb {
                        kids[j] = kids[j - 1];
                        j -= 1;
                    }
                    kids[j] = (i, lb);
                    n += 1;
                }
            }
            for &(i, lb) in &kids[..n] {
                // The depth bound keeps the stack in range (MAX_DEPTH levels of WIDE − 1 siblings).
                if top < STACK {
                    let c = &node.children[i];
                    stack[top] = (c.first, c.count, lb);
                    top += 1;
                }
            }
        }
        if found {
            best.sqrt()
        } else {
            f64::INFINITY
        }
    }
}

/// The cable–mesh terms (distance − allowed distance, allowed = radius + margin) of the spans
/// [a_i, b_i] into `terms`, exact for every span whose term could lower `clearance` or
/// interfere, inf for the others; returns the clearance lowered by them. Spans go nearest
/// first by a lower bound to the mesh's box, so the first search sets a tight bound for the
/// rest, and the loop stops at the first span whose bound cannot matter. `spans` and
/// `order` are scratch of the spans' length.
#[allow(clippy::too_many_arguments)]
pub(crate) fn span_terms(
    tree: &MeshTree,
    a: &[Vector3<f64>],
    b: &[Vector3<f64>],
    radii: &[f64],
    margin: f64,
    mut clearance: f64,
    spans: &mut [SpanQuery],
    order: &mut [(f64, usize)],
    terms: &mut [f64],
) -> f64 {
    let n = a
        .len()
        .min(b.len())
        .min(radii.len())
        .min(spans.len())
        .min(order.len())
        .min(terms.len());
    // Ordered by the distance between boxes, the span's and the mesh's: no division, no
    // setup; each search's own first test is the finer bound on the mesh's box.
    for i in 0..n {
        let mut gap2 = 0.0;
        for k in 0..3 {
            let (mid, ext) = (0.5 * (a[i][k] + b[i][k]), 0.5 * (a[i][k] - b[i][k]).abs());
            let gap = ((tree.root.centre[k] - mid).abs() - (tree.root.half[k] + ext)).max(0.0);
            gap2 += gap * gap;
        }
        order[i] = (gap2.sqrt() - (radii[i] + margin), i);
        terms[i] = f64::INFINITY;
        let mut j = i;
        while j > 0 && order[j - 1].0 > order[j].0 {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    for &(lower, i) in &order[..n] {
        // Terms at least this neither interfere nor lower the clearance; the rest are larger.
        let slack = clearance.max(0.0);
        if lower >= slack {
            break;
        }
        let allowed = radii[i] + margin;
        spans[i] = SpanQuery::new(&Span::new(&a[i], &b[i]));
        let term = tree.distance(&spans[i], allowed + slack) - allowed;
        terms[i] = term;
        clearance = clearance.min(term);
    }
    clearance
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interference::segment::segment_triangle_distance_squared;
    use crate::shapes::tree::{child, Triangle, EMPTY};
    use proptest::prelude::*;

    fn dist(tree: &MeshTree, span: &Span, bound: f64) -> f64 {
        tree.distance(&SpanQuery::new(span), bound)
    }

    fn brute(vertices: &[Vector3<f64>], triangles: &[[u32; 3]], span: &Span) -> f64 {
        triangles
            .iter()
            .map(|t| {
                segment_triangle_distance_squared(
                    span,
                    &vertices[t[0] as usize],
                    &vertices[t[1] as usize],
                    &vertices[t[2] as usize],
                )
            })
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }

    /// A bumpy k × k grid over [-0.5, 0.5]² at height z.
    fn grid(k: usize, z: f64, bump: f64) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        crate::shapes::bumpy_grid(k, 1.0, z, bump)
    }

    /// A span for the grid tests from six numbers in [-1, 1]: kind 0 skims the grid (within
    /// ±0.03 of it, so near or touching), 1 runs from above to below its footprint (crossing or
    /// nearly), 2 runs 0.5 to 1.5 above or below it (far).
    fn grid_span(s: &[f64], kind: usize) -> Span {
        let (p, q) = match kind {
            0 => (
                Vector3::new(s[0], s[1], 0.03 * s[2]),
                Vector3::new(s[3], s[4], 0.03 * s[5]),
            ),
            1 => (
                Vector3::new(0.6 * s[0], 0.6 * s[1], 0.1 + 0.5 * s[2].abs()),
                Vector3::new(0.6 * s[3], 0.6 * s[4], -0.1 - 0.5 * s[5].abs()),
            ),
            _ => {
                let lift = (1.0 + 0.5 * s[2]).copysign(s[5]);
                (
                    Vector3::new(3.0 * s[0], 3.0 * s[1], lift),
                    Vector3::new(3.0 * s[3], 3.0 * s[4], lift + 0.4 * s[5]),
                )
            }
        };
        Span::new(&p, &q)
    }

    fn check(vertices: &[Vector3<f64>], triangles: &[[u32; 3]], span: &Span, bound: f64) -> Result<f64, TestCaseError> {
        let tree = MeshTree::new(vertices, triangles);
        let exact = brute(vertices, triangles, span);
        let d = dist(&tree, span, f64::INFINITY);
        prop_assert!((d - exact).abs() <= 1e-12, "{d} vs brute force {exact}");
        prop_assert!(tree.root_lower_bound(&SpanQuery::new(span)) <= exact * exact + 1e-12);
        let bounded = dist(&tree, span, bound);
        if exact < bound - 1e-12 {
            prop_assert!(
                (bounded - exact).abs() <= 1e-12,
                "bounded {bounded} vs {exact} < {bound}"
            );
        } else if exact > bound + 1e-12 {
            prop_assert_eq!(bounded, f64::INFINITY);
        }
        Ok(exact)
    }

    #[test]
    fn hand_cases() {
        let (v, t) = grid(4, 0.0, 0.0);
        let tree = MeshTree::new(&v, &t);
        // 0.3 above the flat grid, across it; beside it; through it.
        let above = Span::new(&Vector3::new(-1.0, 0.1, 0.3), &Vector3::new(1.0, -0.2, 0.3));
        assert!((dist(&tree, &above, f64::INFINITY) - 0.3).abs() < 1e-15);
        let beside = Span::new(&Vector3::new(0.9, -2.0, 0.0), &Vector3::new(0.9, 2.0, 0.0));
        assert!((dist(&tree, &beside, f64::INFINITY) - 0.4).abs() < 1e-15);
        assert_eq!(dist(&tree, &beside, 0.4), f64::INFINITY);
        let through = Span::new(&Vector3::new(0.1, 0.1, -1.0), &Vector3::new(0.2, 0.0, 1.0));
        assert_eq!(dist(&tree, &through, f64::INFINITY), 0.0);
        // A one-triangle mesh and a degenerate (zero-area) triangle.
        let v = vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::x() * 2.0];
        let one = MeshTree::new(&v, &[[0, 1, 2]]);
        let point = Span::new(&Vector3::new(0.2, 0.2, 0.5), &Vector3::new(0.2, 0.2, 0.5));
        assert!((dist(&one, &point, f64::INFINITY) - 0.5).abs() < 1e-15);
        let flat = MeshTree::new(&v, &[[0, 1, 3]]);
        assert!((dist(&flat, &point, f64::INFINITY) - (0.2f64 * 0.2 + 0.25).sqrt()).abs() < 1e-15);
    }

    proptest! {
        /// Random triangle soups and random spans: far, near and crossing.
        #[test]
        fn matches_brute_force_on_soups(
            c in prop::collection::vec(-1.0f64..1.0, 9 * 40),
            n in 1usize..40,
            s in prop::collection::vec(-1.5f64..1.5, 6),
            scale in prop::sample::select(vec![0.0, 0.05, 1.0, 4.0]),
            bound in 0.0f64..1.0,
        ) {
            let vertices: Vec<Vector3<f64>> = c.chunks(3).map(|x| Vector3::new(x[0], x[1], x[2] * 0.3)).collect();
            let triangles: Vec<[u32; 3]> = (0..n).map(|i| [3 * i as u32, 3 * i as u32 + 1, 3 * i as u32 + 2]).collect();
            let p = Vector3::new(s[0], s[1], s[2]);
            let q = p + Vector3::new(s[3], s[4], s[5]) * scale;
            check(&vertices, &triangles, &Span::new(&p, &q), bound)?;
        }

        /// Bumpy grids (up to 3200 triangles, the bench's shape) and long spans skimming,
        /// crossing and far from them.
        #[test]
        fn matches_brute_force_on_grids(
            k in 1usize..40,
            bump in prop::sample::select(vec![0.0, 0.01, 0.2]),
            s in prop::collection::vec(-1.0f64..1.0, 6),
            kind in 0usize..3,
            bound in 0.0f64..0.5,
        ) {
            let (v, t) = grid(k, 0.0, bump);
            check(&v, &t, &grid_span(&s, kind), bound)?;
        }
    }

    proptest! {
        /// The box bound never exceeds the exact segment–box distance, and is often close.
        #[test]
        fn box_bound_is_below_the_exact_distance(c in prop::collection::vec(-1.0f64..1.0, 12)) {
            let p = Vector3::new(c[0], c[1], c[2]) * 2.0;
            let q = p + Vector3::new(c[3], c[4], c[5]) * 3.0;
            let lo = Vector3::new(c[6], c[7], c[8]);
            let hi = lo + Vector3::new(c[9], c[10], c[11]).abs() * 0.5;
            let corners = [
                Triangle { a: lo, b: hi, c: lo, normal: Vector3::zeros(), bounds: EMPTY },
            ];
            let bounds = child(&corners, 0, 0);
            let query = SpanQuery::new(&Span::new(&p, &q));
            let exact = super::super::segment::segment_aabb_distance_squared(&p, &(q - p), &lo, &hi);
            let bound = query.lower_bound(&bounds);
            prop_assert!(bound <= exact * (1.0 + 1e-12) + 1e-15, "{bound} above {exact}");
            prop_assert!(bound >= 0.0);
        }
    }

    proptest! {
        /// The ordered, bounded search over all spans of a pose gives the clearance of a
        /// search per span without a bound, and every contact.
        #[test]
        fn span_terms_match_one_search_per_span(
            s in prop::collection::vec(-1.0f64..1.0, 6 * 8),
            kinds in prop::collection::vec(0usize..3, 8),
            radii in prop::collection::vec(0.0f64..0.02, 8),
            margin in 0.0f64..0.01,
            clearance in prop::sample::select(vec![f64::INFINITY, 0.3, 0.01, 0.0, -0.01]),
        ) {
            let (v, t) = grid(12, 0.0, 0.01);
            let tree = MeshTree::new(&v, &t);
            let spans: Vec<Span> = (0..8).map(|i| grid_span(&s[6 * i..6 * i + 6], kinds[i])).collect();
            let a: Vec<Vector3<f64>> = spans.iter().map(|x| x.p).collect();
            let b: Vec<Vector3<f64>> = spans.iter().map(|x| x.end()).collect();
            let mut scratch = [SpanQuery::default(); 8];
            let mut order = [(0.0, 0); 8];
            let mut terms = [0.0; 8];
            let got = span_terms(&tree, &a, &b, &radii, margin, clearance, &mut scratch, &mut order, &mut terms);
            let mut expected = clearance;
            for i in 0..8 {
                let exact = brute(&v, &t, &spans[i]) - (radii[i] + margin);
                expected = expected.min(exact);
                if terms[i].is_finite() {
                    prop_assert!((terms[i] - exact).abs() <= 1e-12, "span {i}: {} vs {exact}", terms[i]);
                } else {
                    prop_assert!(exact >= clearance.max(0.0) - 1e-12 || exact >= got - 1e-12);
                }
                prop_assert_eq!(terms[i] < 0.0, exact < 0.0, "span {}: {} vs {}", i, terms[i], exact);
            }
            prop_assert!((got - expected).abs() <= 1e-12, "{got} vs {expected}");
        }
    }

    /// The grid spans are crossing (distance 0), near (< 0.05) and far (> 0.5) in turn: the
    /// property tests meet every case.
    #[test]
    fn the_grid_cases_cover_near_far_and_crossing() {
        let (v, t) = grid(10, 0.0, 0.01);
        let tree = MeshTree::new(&v, &t);
        let mut seed = 1u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut kinds = [[0; 3]; 3];
        for round in 0..300 {
            let s: Vec<f64> = (0..6).map(|_| next()).collect();
            let span = grid_span(&s, round % 3);
            let d = dist(&tree, &span, f64::INFINITY);
            assert!((d - brute(&v, &t, &span)).abs() <= 1e-12);
            let class = if d == 0.0 {
                0
            } else if d < 0.05 {
                1
            } else if d > 0.5 {
                2
            } else {
                continue;
            };
            kinds[round % 3][class] += 1;
        }
        // Skimming spans touch or pass near; crossing ones cross; far ones are far.
        assert!(kinds[0][0] > 10 && kinds[0][1] > 10, "{kinds:?}");
        assert!(kinds[1][0] > 50, "{kinds:?}");
        assert!(kinds[2][2] > 90, "{kinds:?}");
    }
}
