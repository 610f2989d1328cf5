//! The TOML schema of shapes: a robot file's `platform_body` and obstacle files
//! (`[[obstacles]]` tables with `kind = "box" | "sphere" | "cylinder" | "mesh"`).

use std::path::Path;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{CdprError, Result};
use crate::pose::Pose;
use crate::shapes::{Mesh, Obstacle, ShapeKind};

/// One shape as a table. Which keys apply depends on `kind`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeTable {
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec<f64>>,
    /// Three angles (φx, φy, φz; R = Rz·Ry·Rx) or a 3×3 matrix, row by row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Rotation>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<Vec<f64>>>,
    /// A mesh's STL file, relative to the obstacle file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangles: Option<Vec<[u32; 3]>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Rotation {
    Angles(Vec<f64>),
    Matrix(Vec<Vec<f64>>),
}

fn field_error(field: String, reason: impl Into<String>) -> CdprError {
    CdprError::File {
        file: None,
        field,
        reason: reason.into(),
    }
}

fn vector(prefix: &str, key: &str, v: &[f64], dim: usize) -> Result<Vector3<f64>> {
    if v.len() != dim {
        return Err(field_error(
            format!("{prefix}.{key}"),
            format!("expected {dim} numbers, got {}", v.len()),
        ));
    }
    Ok(Vector3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 }))
}

/// The rotation matrix of a table's `rotation`.
pub fn rotation_matrix(prefix: &str, rotation: &Rotation) -> Result<Matrix3<f64>> {
    match rotation {
        Rotation::Angles(a) if a.len() == 3 => Ok(Pose::from_full(&[0.0, 0.0, 0.0, a[0], a[1], a[2]]).rotation),
        Rotation::Matrix(rows) if rows.len() == 3 && rows.iter().all(|r| r.len() == 3) => {
            Ok(Matrix3::from_fn(|r, c| rows[r][c]))
        }
        _ => Err(field_error(
            format!("{prefix}.rotation"),
            "expected three angles (φx, φy, φz) or a 3×3 matrix",
        )),
    }
}

impl ShapeTable {
    /// The shape; `dim` is 2 for a planar robot's body, else 3; `folder` resolves `file`.
    pub fn to_kind(&self, prefix: &str, dim: usize, folder: Option<&Path>) -> Result<ShapeKind> {
        let need = |key: &str, present: bool| {
            if present {
                Ok(())
            } else {
                Err(field_error(format!("{prefix}.{key}"), "missing key"))
            }
        };
        let centre = match &self.centre {
            Some(c) => vector(prefix, "centre", c, dim)?,
            None => Vector3::zeros(),
        };
        let allowed: &[&str] = match self.kind.as_str() {
            "box" => &["size", "centre", "rotation"],
            "sphere" => &["radius", "centre"],
            "cylinder" => &["radius", "height", "centre", "axis"],
            "mesh" => &["file", "vertices", "triangles"],
            "convex_hull" => &["points"],
            other => {
                return Err(field_error(
                    format!("{prefix}.kind"),
                    format!("expected 'box', 'sphere', 'cylinder', 'mesh' or 'convex_hull', got '{other}'"),
                ))
            }
        };
        let present = [
            ("size", self.size.is_some()),
            ("radius", self.radius.is_some()),
            ("height", self.height.is_some()),
            ("centre", self.centre.is_some()),
            ("axis", self.axis.is_some()),
            ("rotation", self.rotation.is_some()),
            ("points", self.points.is_some()),
            ("file", self.file.is_some()),
            ("vertices", self.vertices.is_some()),
            ("triangles", self.triangles.is_some()),
        ];
        if let Some((key, _)) = present.iter().find(|(k, p)| *p && !allowed.contains(k)) {
            return Err(field_error(
                format!("{prefix}.{key}"),
                format!("not a key of a {}", self.kind),
            ));
        }
        let kind = match self.kind.as_str() {
            "box" => {
                need("size", self.size.is_some())?;
                let mut size = vector(prefix, "size", self.size.as_ref().unwrap(), dim)?;
                if dim == 2 {
                    size.z = 0.0;
                }
                let rotation = match &self.rotation {
                    Some(r) => rotation_matrix(prefix, r)?,
                    None => Matrix3::identity(),
                };
                ShapeKind::Box { size, centre, rotation }
            }
            "sphere" => {
                need("radius", self.radius.is_some())?;
                ShapeKind::Sphere {
                    radius: self.radius.unwrap(),
                    centre,
                }
            }
            "cylinder" => {
                need("radius", self.radius.is_some())?;
                need("height", self.height.is_some())?;
                let axis = match &self.axis {
                    Some(a) => vector(prefix, "axis", a, 3)?,
                    None => Vector3::z(),
                };
                ShapeKind::Cylinder {
                    radius: self.radius.unwrap(),
                    height: self.height.unwrap(),
                    centre,
                    axis,
                }
            }
            "mesh" => {
                let mesh = match (&self.file, &self.vertices, &self.triangles) {
                    (Some(file), None, None) => {
                        let path = folder.map_or_else(|| Path::new(file).to_path_buf(), |f| f.join(file));
                        if !path.is_file() {
                            return Err(field_error(
                                format!("{prefix}.file"),
                                format!("no such file: {}", path.display()),
                            ));
                        }
                        Mesh::from_stl(&path).map_err(|e| match e {
                            CdprError::OutOfMemory { .. } => e,
                            other => field_error(format!("{prefix}.file"), other.to_string()),
                        })?
                    }
                    (None, Some(v), Some(t)) => {
                        let vertices = v
                            .iter()
                            .map(|p| vector(prefix, "vertices", p, 3))
                            .collect::<Result<Vec<_>>>()?;
                        Mesh::new(vertices, t.clone()).map_err(|e| prefixed(prefix, e))?
                    }
                    _ => {
                        return Err(field_error(
                            format!("{prefix}.file"),
                            "a mesh needs `file` (an STL file), or `vertices` and `triangles`",
                        ))
                    }
                };
                ShapeKind::Mesh(Arc::new(mesh))
            }
            _ => {
                need("points", self.points.is_some())?;
                let points = self
                    .points
                    .as_ref()
                    .unwrap()
                    .iter()
                    .map(|p| vector(prefix, "points", p, dim))
                    .collect::<Result<Vec<_>>>()?;
                ShapeKind::ConvexHull { points }
            }
        };
        kind.validate().map_err(|e| prefixed(prefix, e))?;
        Ok(kind)
    }

    /// The table of a shape (`dim` 2 writes a planar body's 2-D values). Exact: reading it
    /// back gives the same shape.
    pub fn from_kind(kind: &ShapeKind, dim: usize) -> ShapeTable {
        let list = |v: &Vector3<f64>| v.as_slice()[..dim].to_vec();
        let mut t = ShapeTable {
            kind: kind.name().to_string(),
            size: None,
            radius: None,
            height: None,
            centre: None,
            axis: None,
            rotation: None,
            points: None,
            file: None,
            vertices: None,
            triangles: None,
        };
        t.size = kind.size().map(list);
        t.centre = kind.centre().map(list);
        t.radius = kind.radius();
        t.height = kind.height();
        t.axis = kind.axis().map(|a| a.as_slice().to_vec());
        t.rotation = kind
            .rotation()
            .filter(|r| **r != Matrix3::identity())
            .map(|r| Rotation::Matrix((0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect()).collect()));
        match kind {
            ShapeKind::Mesh(mesh) => {
                t.vertices = Some(mesh.vertices().iter().map(|v| v.as_slice().to_vec()).collect());
                t.triangles = Some(mesh.triangles().to_vec());
            }
            ShapeKind::ConvexHull { points } => t.points = Some(points.iter().map(list).collect()),
            _ => {}
        }
        t
    }
}

fn prefixed(prefix: &str, error: CdprError) -> CdprError {
    match error {
        CdprError::InvalidArgument { argument, reason } => field_error(format!("{prefix}.{argument}"), reason),
        CdprError::InvalidEntry {
            argument,
            index,
            reason,
        } => field_error(format!("{prefix}.{argument}[{index}]"), reason),
        CdprError::NonFinite { argument } => field_error(format!("{prefix}.{argument}"), "contains NaN or inf"),
        CdprError::File { field, reason, .. } if field.is_empty() => field_error(prefix.to_string(), reason),
        other => other,
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleFile {
    /// The schema version, optional; when given it must be the robot file's [`FORMAT`](crate::model::FORMAT).
    #[serde(default)]
    format: Option<u32>,
    #[serde(default)]
    obstacles: Vec<ShapeTable>,
}

/// Obstacles from the text of an obstacle file; `folder` resolves mesh files.
pub fn obstacles_from_toml_str(text: &str, folder: Option<&Path>) -> Result<Vec<Obstacle>> {
    let deserializer = toml::Deserializer::parse(text)
        .map_err(|e| field_error(String::new(), format!("TOML syntax error: {}", e.message().trim())))?;
    let file: ObstacleFile = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let message = e.inner().message().trim().to_string();
        let field = if path == "." { String::new() } else { path };
        match message
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next())
        {
            Some(key) if field.is_empty() => field_error(key.to_string(), "missing key"),
            Some(key) => field_error(format!("{field}.{key}"), "missing key"),
            None => field_error(field, message),
        }
    })?;
    if let Some(format) = file.format.filter(|&f| f != crate::model::FORMAT) {
        return Err(field_error(
            "format".to_string(),
            format!(
                "unsupported schema version {format}: this library reads format {}",
                crate::model::FORMAT
            ),
        ));
    }
    file.obstacles
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let prefix = format!("obstacles[{k}]");
            let kind = t.to_kind(&prefix, 3, folder)?;
            if matches!(kind, ShapeKind::ConvexHull { .. }) {
                return Err(field_error(
                    format!("{prefix}.kind"),
                    "an obstacle is a box, sphere, cylinder or mesh",
                ));
            }
            Obstacle::new(kind).map_err(|e| prefixed(&prefix, e))
        })
        .collect()
}

/// Obstacles from an obstacle file (TOML); errors name the file and the field.
pub fn obstacles_from_file(path: impl AsRef<Path>) -> Result<Vec<Obstacle>> {
    let path = path.as_ref();
    let with_file = |e: CdprError| match e {
        CdprError::File { field, reason, .. } => CdprError::File {
            file: Some(path.display().to_string()),
            field,
            reason,
        },
        other => other,
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| with_file(field_error(String::new(), format!("cannot read: {e}"))))?;
    obstacles_from_toml_str(&text, path.parent()).map_err(with_file)
}

// STL files. The reader is hand-written rather than `stl_io`: it checks the binary size against
// the triangle count before reading (a hostile header cannot make it allocate or read past the
// end), reserves every buffer with `try_reserve` (a huge file fails with an out-of-memory error
// instead of aborting), and reports the line of a malformed ASCII facet.

impl Mesh {
    /// Reads a binary or ASCII STL file; equal vertices are merged.
    pub fn from_stl(path: impl AsRef<Path>) -> Result<Mesh> {
        let path = path.as_ref();
        let error = |reason: String| CdprError::File {
            file: Some(path.display().to_string()),
            field: String::new(),
            reason,
        };
        let bytes = read_file(path).map_err(|e| match e {
            StlError::Memory(bytes) => CdprError::OutOfMemory {
                what: "an STL file",
                bytes,
            },
            StlError::Invalid(reason) => error(reason),
        })?;
        let soup = parse_stl(&bytes).map_err(|e| match e {
            StlError::Memory(bytes) => CdprError::OutOfMemory {
                what: "an STL mesh",
                bytes,
            },
            StlError::Invalid(reason) => error(reason),
        })?;
        drop(bytes);
        let memory = |bytes: usize| CdprError::OutOfMemory {
            what: "an STL mesh",
            bytes,
        };
        let mut index = std::collections::HashMap::new();
        index
            .try_reserve(soup.len())
            .map_err(|_| memory(soup.len().saturating_mul(40)))?;
        let mut vertices = Vec::new();
        vertices
            .try_reserve(soup.len())
            .map_err(|_| memory(soup.len().saturating_mul(24)))?;
        let mut triangles = Vec::new();
        triangles
            .try_reserve(soup.len())
            .map_err(|_| memory(soup.len().saturating_mul(12)))?;
        for tri in &soup {
            let mut t = [0u32; 3];
            for (k, p) in tri.iter().enumerate() {
                let key = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
                t[k] = *index.entry(key).or_insert_with(|| {
                    vertices.push(Vector3::new(p[0], p[1], p[2]));
                    (vertices.len() - 1) as u32
                });
            }
            // Degenerate facets (two equal corners) carry no surface.
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                triangles.push(t);
            }
        }
        drop(index);
        drop(soup);
        Mesh::new(vertices, triangles).map_err(|e| match e {
            CdprError::OutOfMemory { .. } => e,
            other => error(other.to_string()),
        })
    }
}

enum StlError {
    /// The bytes that could not be allocated.
    Memory(usize),
    Invalid(String),
}

impl From<String> for StlError {
    fn from(reason: String) -> StlError {
        StlError::Invalid(reason)
    }
}

fn read_file(path: &Path) -> std::result::Result<Vec<u8>, StlError> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let size = file.metadata().map(|m| m.len() as usize).unwrap_or(0);
    let mut bytes = Vec::new();
    bytes.try_reserve_exact(size).map_err(|_| StlError::Memory(size))?;
    file.read_to_end(&mut bytes).map_err(|e| format!("cannot read: {e}"))?;
    Ok(bytes)
}

/// Triangles of an STL file, binary or ASCII (an ASCII file starts with `solid` and is not
/// exactly the size its binary header announces).
fn parse_stl(bytes: &[u8]) -> std::result::Result<Vec<[[f64; 3]; 3]>, StlError> {
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if count.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            let mut out = Vec::new();
            out.try_reserve_exact(count)
                .map_err(|_| StlError::Memory(count.saturating_mul(72)))?;
            for k in 0..count {
                let base = 84 + 50 * k + 12;
                let f = |j: usize| {
                    let o = base + 4 * j;
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
                };
                out.push([[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]]);
            }
            return Ok(out);
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| "neither a binary STL (its size does not match the triangle count) nor ASCII".to_string())?;
    if !text.trim_start().starts_with("solid") {
        return Err(
            "not an STL file: an ASCII STL starts with 'solid', and the size does not match a binary STL"
                .to_string()
                .into(),
        );
    }
    let mut out: Vec<[[f64; 3]; 3]> = Vec::new();
    let mut corners: Vec<[f64; 3]> = Vec::with_capacity(3);
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    *c = words
                        .next()
                        .and_then(|w| w.parse::<f64>().ok())
                        .ok_or_else(|| format!("line {}: a vertex needs three numbers", line_no + 1))?;
                }
                corners.push(p);
            }
            Some("endloop") => {
                if corners.len() != 3 {
                    return Err(
                        format!("line {}: a facet needs 3 vertices, got {}", line_no + 1, corners.len()).into(),
                    );
                }
                out.try_reserve(1)
                    .map_err(|_| StlError::Memory(out.len().saturating_mul(144)))?;
                out.push([corners[0], corners[1], corners[2]]);
                corners.clear();
            }
            _ => {}
        }
    }
    if out.is_empty() {
        return Err("the STL file has no facets".to_string().into());
    }
    Ok(out)
}
