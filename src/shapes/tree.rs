//! The search tree of a triangle mesh, built once per mesh (the queries are in
//! src/interference/mesh.rs): four boxes per node, up to [`LEAF`] triangles per leaf with their
//! unit normals.

#![allow(clippy::needless_range_loop)]

use nalgebra::Vector3;

/// The instruction set the distance kernels run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Portable,
    Avx2,
    Avx512,
}

impl Kernel {
    /// The best this CPU has.
    pub fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx") && has!("avx2") && has!("avx512f") && has!("avx512vl") {
                return Kernel::Avx512;
            }
            if has!("avx") && has!("avx2") {
                return Kernel::Avx2;
            }
        }
        Kernel::Portable
    }
}

/// Triangles per leaf, at most.
pub(crate) const LEAF: usize = 4;
/// Children per node, at most.
pub(crate) const WIDE: usize = 4;
/// Depth bound of the tree: median splits halve the triangles twice per level, so 2^32
/// triangles need at most 16 levels.
pub(crate) const MAX_DEPTH: usize = 24;
/// Entries of the search stack: each level pushes at most WIDE − 1 siblings.
pub(crate) const STACK: usize = MAX_DEPTH * (WIDE - 1) + WIDE;

/// A child box: centre and half size (grown by a few ulps so rounding never shrinks it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Child {
    pub(crate) centre: [f64; 3],
    pub(crate) half: [f64; 3],
    /// Internal child: the node index. Leaf: the first triangle.
    pub(crate) first: u32,
    /// 0 for an internal child, else the number of triangles of the leaf.
    pub(crate) count: u32,
}

pub(crate) const EMPTY: Child = Child {
    centre: [0.0; 3],
    half: [0.0; 3],
    first: 0,
    count: 0,
};

#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub(crate) children: [Child; WIDE],
    pub(crate) len: usize,
    /// The children's boxes by axis, for their four bounds at once (unused lanes: copies of
    /// the first child, never read).
    pub(crate) centre: [[f64; WIDE]; 3],
    pub(crate) half: [[f64; WIDE]; 3],
}

/// A triangle with its unit normal (zero for a degenerate triangle).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Triangle {
    pub(crate) a: Vector3<f64>,
    pub(crate) b: Vector3<f64>,
    pub(crate) c: Vector3<f64>,
    pub(crate) normal: Vector3<f64>,
    /// Its box.
    pub(crate) bounds: Child,
}

/// A mesh's search tree, built once (the obstacle is immutable).
#[derive(Clone, Debug)]
pub struct MeshTree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) triangles: Vec<Triangle>,
    /// The root's box, as a child (for ordering the spans).
    pub(crate) root: Child,
    /// The instruction set for the triangles' edges.
    pub(crate) kernel: Kernel,
}

fn bounds(tris: &[Triangle]) -> ([f64; 3], [f64; 3]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for t in tris {
        for v in [&t.a, &t.b, &t.c] {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
    }
    (lo, hi)
}

pub(crate) fn child(tris: &[Triangle], first: u32, count: u32) -> Child {
    let (lo, hi) = bounds(tris);
    let mut centre = [0.0; 3];
    let mut half = [0.0; 3];
    for k in 0..3 {
        centre[k] = 0.5 * (lo[k] + hi[k]);
        // Grown by 8 ulps of the largest coordinate: the box holds its triangles after rounding.
        half[k] = 0.5 * (hi[k] - lo[k]) + 8.0 * f64::EPSILON * lo[k].abs().max(hi[k].abs());
    }
    Child {
        centre,
        half,
        first,
        count,
    }
}

fn centroid(t: &Triangle, k: usize) -> f64 {
    t.a[k] + t.b[k] + t.c[k]
}

/// Splits `tris` at the median of the centroids along the axis of their largest spread.
fn split(tris: &mut [Triangle]) -> usize {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for t in tris.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(centroid(t, k));
            hi[k] = hi[k].max(centroid(t, k));
        }
    }
    let axis = (0..3)
        .max_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])))
        .unwrap_or(0);
    let mid = tris.len() / 2;
    tris.select_nth_unstable_by(mid, |x, y| centroid(x, axis).total_cmp(&centroid(y, axis)));
    mid
}

impl MeshTree {
    /// The tree of the triangles (indices into `vertices`, already checked in range).
    pub fn new(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> MeshTree {
        let mut tris: Vec<Triangle> = triangles
            .iter()
            .map(|t| {
                let (a, b, c) = (
                    vertices[t[0] as usize],
                    vertices[t[1] as usize],
                    vertices[t[2] as usize],
                );
                let n = (b - a).cross(&(c - a));
                let norm = n.norm();
                let normal = if norm > 1e-300 && norm.is_finite() {
                    n / norm
                } else {
                    Vector3::zeros()
                };
                Triangle {
                    a,
                    b,
                    c,
                    normal,
                    bounds: EMPTY,
                }
            })
            .collect();
        for t in tris.iter_mut() {
            t.bounds = child(std::slice::from_ref(t), 0, 0);
        }
        let mut nodes = Vec::new();
        let len = tris.len();
        let root = child(&tris, 0, 0);
        build(&mut nodes, &mut tris, 0, 1);
        debug_assert!(nodes.len() <= len.max(1));
        MeshTree {
            nodes,
            triangles: tris,
            root,
            kernel: Kernel::detect(),
        }
    }
}

/// Builds the node for `tris` (which start at triangle `offset`), returns its index.
fn build(nodes: &mut Vec<Node>, tris: &mut [Triangle], offset: usize, depth: usize) -> u32 {
    let index = nodes.len();
    nodes.push(Node {
        children: [Child {
            centre: [0.0; 3],
            half: [0.0; 3],
            first: 0,
            count: 0,
        }; WIDE],
        len: 0,
        centre: [[0.0; WIDE]; 3],
        half: [[0.0; WIDE]; 3],
    });
    // Up to four groups: two levels of median splits (fewer for small sets).
    let mut groups: [(usize, usize); WIDE] = [(0, 0); WIDE];
    let mut len = 0;
    // (Median splits never reach MAX_DEPTH; past it, the rest would be one leaf.)
    if tris.len() <= LEAF || depth >= MAX_DEPTH {
        groups[0] = (0, tris.len());
        len = 1;
    } else {
        let mid = split(tris);
        for (start, end) in [(0, mid), (mid, tris.len())] {
            if end - start <= LEAF {
                groups[len] = (start, end);
                len += 1;
            } else {
                let m = start + split(&mut tris[start..end]);
                groups[len] = (start, m);
                groups[len + 1] = (m, end);
                len += 2;
            }
        }
    }
    let mut children = nodes[index].children;
    for (slot, &(start, end)) in children.iter_mut().zip(&groups[..len]) {
        let part = &mut tris[start..end];
        *slot = if part.len() <= LEAF || depth >= MAX_DEPTH {
            child(part, (offset + start) as u32, part.len() as u32)
        } else {
            let node = build(nodes, part, offset + start, depth + 1);
            child(part, node, 0)
        };
    }
    let node = &mut nodes[index];
    node.children = children;
    node.len = len;
    for (lane, c) in children.iter().enumerate() {
        let c = if lane < len { c } else { &children[0] };
        for k in 0..3 {
            node.centre[k][lane] = c.centre[k];
            node.half[k][lane] = c.half[k];
        }
    }
    index as u32
}
