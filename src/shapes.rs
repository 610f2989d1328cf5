//! Obstacles (world frame) and the platform body (platform frame), with their parry shapes.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Mat3, Pose, Rot3, Vector};
use parry3d_f64::shape::{Ball, ConvexPolyhedron, Cuboid, Cylinder, SharedShape, TriMesh};

use crate::error::{CdprError, Result};

mod hull;
pub(crate) mod tree;

pub use hull::planar_hull;

pub(crate) fn glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn glam_rotation(r: &Matrix3<f64>) -> Rot3 {
    let m = Mat3::from_cols(
        glam(&r.column(0).into_owned()),
        glam(&r.column(1).into_owned()),
        glam(&r.column(2).into_owned()),
    );
    Rot3::from_mat3(&m).normalize()
}

/// Bytes a triangle of a [`Mesh`] takes, about: its parry mesh and tree and its search tree.
const MESH_BYTES_PER_TRIANGLE: usize = 512;

/// A triangle mesh: vertices and triangles (indices into the vertices), with parry's BVH.
#[derive(Clone)]
pub struct Mesh {
    vertices: Vec<Vector3<f64>>,
    triangles: Vec<[u32; 3]>,
    pub(crate) shape: SharedShape,
    /// Every edge is shared by exactly two triangles: the mesh bounds a solid.
    closed: bool,
    /// Largest distance of a vertex from the origin (m).
    pub(crate) reach: f64,
    /// The search tree for span distances (src/interference/mesh.rs).
    pub(crate) tree: tree::MeshTree,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Mesh({} vertices, {} triangles)",
            self.vertices.len(),
            self.triangles.len()
        )
    }
}

impl PartialEq for Mesh {
    fn eq(&self, other: &Mesh) -> bool {
        self.vertices == other.vertices && self.triangles == other.triangles
    }
}

impl Mesh {
    /// A mesh from vertices and triangles; errors name the argument.
    pub fn new(vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Mesh> {
        if triangles.is_empty() {
            return Err(CdprError::invalid("triangles", "a mesh needs at least one triangle"));
        }
        if let Some(i) = vertices.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
            return Err(CdprError::entry("vertices", i, "contains NaN or inf"));
        }
        let n = vertices.len();
        if let Some(i) = triangles.iter().position(|t| t.iter().any(|&k| k as usize >= n)) {
            return Err(CdprError::entry(
                "triangles",
                i,
                format!("indexes a vertex out of range (the mesh has {n} vertices)"),
            ));
        }
        // The mesh's structures (parry's mesh and tree, the search tree) need about
        // MESH_BYTES_PER_TRIANGLE bytes a triangle: reserved and released first, so a mesh too
        // large for the memory fails with an error here instead of aborting in an allocation.
        let need = triangles.len().saturating_mul(MESH_BYTES_PER_TRIANGLE);
        Vec::<u8>::new()
            .try_reserve_exact(need)
            .map_err(|_| CdprError::OutOfMemory {
                what: "a mesh",
                bytes: need,
            })?;
        let shape = TriMesh::new(vertices.iter().map(glam).collect(), triangles.clone())
            .map_err(|e| CdprError::invalid("triangles", format!("not a triangle mesh: {e:?}")))?;
        let tree = tree::MeshTree::new(&vertices, &triangles);
        let closed = is_closed(&triangles);
        let reach = vertices.iter().map(|v| v.norm()).fold(0.0, f64::max);
        Ok(Mesh {
            vertices,
            triangles,
            closed,
            reach,
            shape: SharedShape::new(shape),
            tree,
        })
    }
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Whether the mesh is closed (every edge shared by exactly two triangles): then it is the
    /// solid it bounds; else a surface.
    pub fn is_closed(&self) -> bool {
        self.closed
    }
}

/// Every undirected edge is used by exactly two triangles.
fn is_closed(triangles: &[[u32; 3]]) -> bool {
    let mut edges: Vec<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    let mut k = 0;
    while k < edges.len() {
        let mut m = k + 1;
        while m < edges.len() && edges[m] == edges[k] {
            m += 1;
        }
        if m - k != 2 {
            return false;
        }
        k = m;
    }
    true
}

/// An obstacle's geometry, as the user gave it.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeKind {
    /// Edge lengths, centre and orientation (world frame).
    Box {
        size: Vector3<f64>,
        centre: Vector3<f64>,
        rotation: Matrix3<f64>,
    },
    Sphere {
        radius: f64,
        centre: Vector3<f64>,
    },
    /// A solid cylinder: `centre` is the middle of its axis, `axis` a unit vector.
    Cylinder {
        radius: f64,
        height: f64,
        centre: Vector3<f64>,
        axis: Vector3<f64>,
    },
    /// Its triangle surface (world frame).
    Mesh(Arc<Mesh>),
    /// The convex hull of points (a platform body).
    ConvexHull {
        points: Vec<Vector3<f64>>,
    },
}

fn check_rotation(r: &Matrix3<f64>) -> Result<()> {
    if !r.iter().all(|c| c.is_finite()) {
        return Err(CdprError::NonFinite { argument: "rotation" });
    }
    if (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-9 || r.determinant() < 0.0 {
        return Err(CdprError::invalid(
            "rotation",
            "must be a rotation matrix (orthonormal, det +1)",
        ));
    }
    Ok(())
}

fn finite_positive(argument: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CdprError::invalid(argument, format!("must be finite and > 0, got {v}")))
    }
}

fn finite_vector(argument: &'static str, v: &Vector3<f64>) -> Result<()> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(CdprError::NonFinite { argument })
    }
}

impl ShapeKind {
    /// Checks the values; errors name the argument.
    pub fn validate(&self) -> Result<()> {
        match self {
            ShapeKind::Box { size, centre, rotation } => {
                for (k, s) in size.iter().enumerate() {
                    if !(s.is_finite() && *s >= 0.0) {
                        return Err(CdprError::entry("size", k, format!("must be finite and ≥ 0, got {s}")));
                    }
                }
                finite_vector("centre", centre)?;
                check_rotation(rotation)
            }
            ShapeKind::Sphere { radius, centre } => {
                finite_positive("radius", *radius)?;
                finite_vector("centre", centre)
            }
            ShapeKind::Cylinder {
                radius,
                height,
                centre,
                axis,
            } => {
                finite_positive("radius", *radius)?;
                finite_positive("height", *height)?;
                finite_vector("centre", centre)?;
                finite_vector("axis", axis)?;
                if axis.norm() < 1e-12 {
                    return Err(CdprError::invalid("axis", "must not be zero"));
                }
                Ok(())
            }
            ShapeKind::Mesh(_) => Ok(()),
            ShapeKind::ConvexHull { points } => {
                if let Some(i) = points.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
                    return Err(CdprError::entry("points", i, "contains NaN or inf"));
                }
                Ok(())
            }
        }
    }

    /// The parry shape and its pose.
    pub(crate) fn parry(&self) -> Result<(SharedShape, Pose)> {
        self.validate()?;
        Ok(match self {
            ShapeKind::Box { size, centre, rotation } => (
                SharedShape::new(Cuboid::new(glam(&(size * 0.5)))),
                Pose::from_parts(glam(centre), glam_rotation(rotation)),
            ),
            ShapeKind::Sphere { radius, centre } => (
                SharedShape::new(Ball::new(*radius)),
                Pose::from_translation(glam(centre)),
            ),
            ShapeKind::Cylinder {
                radius,
                height,
                centre,
                axis,
            } => {
                let k = glam(&axis.normalize());
                // parry's cylinder runs along its local y axis.
                let rotation = Rot3::from_rotation_arc(Vector::Y, k);
                (
                    SharedShape::new(Cylinder::new(0.5 * height, *radius)),
                    Pose::from_parts(glam(centre), rotation),
                )
            }
            ShapeKind::Mesh(mesh) => (mesh.shape.clone(), Pose::IDENTITY),
            ShapeKind::ConvexHull { points } => {
                let hull = hull(points)?;
                (SharedShape::new(hull), Pose::IDENTITY)
            }
        })
    }

    /// A box's edge lengths.
    pub fn size(&self) -> Option<&Vector3<f64>> {
        match self {
            ShapeKind::Box { size, .. } => Some(size),
            _ => None,
        }
    }
    /// A box's orientation.
    pub fn rotation(&self) -> Option<&Matrix3<f64>> {
        match self {
            ShapeKind::Box { rotation, .. } => Some(rotation),
            _ => None,
        }
    }
    /// The centre of a box, sphere or cylinder.
    pub fn centre(&self) -> Option<&Vector3<f64>> {
        match self {
            ShapeKind::Box { centre, .. } | ShapeKind::Sphere { centre, .. } | ShapeKind::Cylinder { centre, .. } => {
                Some(centre)
            }
            _ => None,
        }
    }
    /// The radius of a sphere or cylinder.
    pub fn radius(&self) -> Option<f64> {
        match self {
            ShapeKind::Sphere { radius, .. } | ShapeKind::Cylinder { radius, .. } => Some(*radius),
            _ => None,
        }
    }
    /// A cylinder's height.
    pub fn height(&self) -> Option<f64> {
        match self {
            ShapeKind::Cylinder { height, .. } => Some(*height),
            _ => None,
        }
    }
    /// A convex hull's points.
    pub fn points(&self) -> Option<&[Vector3<f64>]> {
        match self {
            ShapeKind::ConvexHull { points } => Some(points),
            _ => None,
        }
    }
    /// A cylinder's axis.
    pub fn axis(&self) -> Option<&Vector3<f64>> {
        match self {
            ShapeKind::Cylinder { axis, .. } => Some(axis),
            _ => None,
        }
    }

    /// The kind's name in files: "box", "sphere", "cylinder", "mesh", "convex_hull".
    pub fn name(&self) -> &'static str {
        match self {
            ShapeKind::Box { .. } => "box",
            ShapeKind::Sphere { .. } => "sphere",
            ShapeKind::Cylinder { .. } => "cylinder",
            ShapeKind::Mesh(_) => "mesh",
            ShapeKind::ConvexHull { .. } => "convex_hull",
        }
    }
}

fn hull(points: &[Vector3<f64>]) -> Result<ConvexPolyhedron> {
    let pts: Vec<Vector> = points.iter().map(glam).collect();
    ConvexPolyhedron::from_convex_hull(&pts).ok_or_else(|| {
        CdprError::invalid(
            "points",
            "the convex hull is degenerate (need at least 4 points not in one plane)",
        )
    })
}

/// An obstacle in the world frame, with its parry shape built once.
#[derive(Clone)]
pub struct Obstacle {
    kind: ShapeKind,
    pub(crate) shape: SharedShape,
    pub(crate) pose: Pose,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Obstacle({:?})", self.kind)
    }
}

impl PartialEq for Obstacle {
    fn eq(&self, other: &Obstacle) -> bool {
        self.kind == other.kind
    }
}

impl Obstacle {
    pub fn new(kind: ShapeKind) -> Result<Obstacle> {
        if matches!(kind, ShapeKind::ConvexHull { .. }) {
            return Err(CdprError::invalid(
                "obstacles",
                "a ConvexHull is a platform body; an obstacle is a Box, Sphere, Cylinder or Mesh",
            ));
        }
        let (shape, pose) = kind.parry()?;
        Ok(Obstacle { kind, shape, pose })
    }
    pub fn kind(&self) -> &ShapeKind {
        &self.kind
    }
}

/// The platform body: a convex polytope in the platform frame, as half-spaces n·x ≤ h (for
/// the Cyrus–Beck clip) and as a parry polyhedron (for the obstacles).
#[derive(Clone)]
pub struct Body {
    pub(crate) planes: Vec<(Vector3<f64>, f64)>,
    pub(crate) vertices: Vec<Vector3<f64>>,
    pub(crate) shape: SharedShape,
    /// Largest distance of a vertex from the platform origin.
    pub(crate) reach: f64,
}

/// Half-height of the prism that stands for a planar robot's body (its polygon, extruded).
const PLANAR_HALF_HEIGHT: f64 = 1e-3;

impl Body {
    /// The body of `kind` (a box or a convex hull, platform frame). A planar robot's body is
    /// the polygon in its plane, extruded ±1 mm for the obstacle queries.
    pub fn new(kind: &ShapeKind, planar: bool) -> Result<Body> {
        kind.validate()?;
        let mut points: Vec<Vector3<f64>> = match kind {
            ShapeKind::Box { size, centre, rotation } => {
                let half = size * 0.5;
                let mut corners = Vec::with_capacity(8);
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            let local = Vector3::new(sx * half.x, sy * half.y, sz * half.z);
                            corners.push(centre + rotation * local);
                        }
                    }
                }
                corners
            }
            ShapeKind::ConvexHull { points } => points.clone(),
            _ => {
                return Err(CdprError::invalid(
                    "platform_body",
                    "must be a ConvexHull or a Box (a convex polytope)",
                ))
            }
        };
        if planar {
            let flat: Vec<Vector3<f64>> = points.iter().map(|p| Vector3::new(p.x, p.y, 0.0)).collect();
            points = flat
                .iter()
                .flat_map(|p| {
                    [
                        Vector3::new(p.x, p.y, -PLANAR_HALF_HEIGHT),
                        Vector3::new(p.x, p.y, PLANAR_HALF_HEIGHT),
                    ]
                })
                .collect();
        }
        // parry returns a flat "hull" for coplanar points: ask for a volume first.
        let mean = points.iter().fold(Vector3::zeros(), |acc, p| acc + p) / points.len().max(1) as f64;
        let spread = points.iter().fold(nalgebra::Matrix3::zeros(), |acc, p| {
            acc + (p - mean) * (p - mean).transpose()
        });
        let eig = spread.symmetric_eigenvalues();
        let (lo, hi) = (eig.min(), eig.max());
        let has_volume = lo > 1e-18 * hi.max(f64::MIN_POSITIVE);
        if points.len() < 4 || !has_volume || hi <= 0.0 {
            return Err(CdprError::invalid(
                "platform_body",
                "the body is degenerate (its points span no volume, or no area for a planar robot)",
            ));
        }
        let poly = hull(&points).map_err(|_| {
            CdprError::invalid(
                "platform_body",
                "the body is degenerate (its points span no volume, or no area for a planar robot)",
            )
        })?;
        let vertices: Vec<Vector3<f64>> = poly.points().iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
        let mut planes: Vec<(Vector3<f64>, f64)> = Vec::new();
        for face in poly.faces() {
            let n = face.normal;
            let normal = Vector3::new(n.x, n.y, n.z);
            if planar && normal.z.abs() > 0.5 {
                // The prism's caps: a planar robot's spans lie in z = 0, between them.
                continue;
            }
            let vertex = vertices[poly.vertices_adj_to_face()[face.first_vertex_or_edge as usize] as usize];
            let h = normal.dot(&vertex);
            if !planes
                .iter()
                .any(|(m, g)| (m - normal).norm() < 1e-12 && (g - h).abs() < 1e-12)
            {
                planes.push((normal, h));
            }
        }
        let reach = vertices.iter().map(|v| v.norm()).fold(0.0, f64::max);
        Ok(Body {
            planes,
            vertices,
            shape: SharedShape::new(poly),
            reach,
        })
    }

    /// The hull's vertices and its faces (vertex indices, in order round each face).
    pub fn faces(&self) -> (Vec<Vector3<f64>>, Vec<Vec<usize>>) {
        let poly = self
            .shape
            .as_convex_polyhedron()
            .expect("a body is a convex polyhedron");
        let adj = poly.vertices_adj_to_face();
        let faces = poly
            .faces()
            .iter()
            .map(|f| {
                let start = f.first_vertex_or_edge as usize;
                (start..start + f.num_vertices_or_edges as usize)
                    .map(|k| adj[k] as usize)
                    .collect()
            })
            .collect();
        (self.vertices.clone(), faces)
    }

    /// Length of the segment [a, b] (platform frame) inside the body: the Cyrus–Beck clip
    /// against every face plane. A span in a face plane is on the surface, not inside.
    #[inline]
    pub fn inside_length(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        let d = b - a;
        let (mut enter, mut leave) = (0.0f64, 1.0f64);
        for (n, h) in &self.planes {
            let num = h - n.dot(a);
            let den = n.dot(&d);
            if den == 0.0 {
                if num <= 0.0 {
                    return 0.0;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    enter = enter.max(t);
                } else {
                    leave = leave.min(t);
                }
            }
            if enter >= leave {
                return 0.0;
            }
        }
        (leave - enter) * d.norm()
    }
}

/// A square grid of 2·k² triangles of side `size` centred on the z axis at height `z`, bumped by
/// `bump`·sin(7x)·cos(5y) so its search tree has depth: the surface the mesh tests and
/// benchmarks use.
pub fn bumpy_grid(k: usize, size: f64, z: f64, bump: f64) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let mut vertices = Vec::with_capacity((k + 1) * (k + 1));
    for i in 0..=k {
        for j in 0..=k {
            let (x, y) = (size * (i as f64 / k as f64 - 0.5), size * (j as f64 / k as f64 - 0.5));
            vertices.push(Vector3::new(x, y, z + bump * (7.0 * x).sin() * (5.0 * y).cos()));
        }
    }
    let at = |i: usize, j: usize| (i * (k + 1) + j) as u32;
    let mut triangles = Vec::with_capacity(2 * k * k);
    for i in 0..k {
        for j in 0..k {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    (vertices, triangles)
}
