//! The TOML schema of shapes: a robot file's `platform_body` and obstacle files
//! (`[[obstacles]]` tables with `kind = "box" | "sphere" | "cylinder" | "mesh"`).

use std::path::Path;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::shapes::{Mesh, Obstacle, ShapeKind};
use crate::error::{CdprError, Result};
use crate::pose::Pose;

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
                        Mesh::from_stl(&path).map_err(|e| field_error(format!("{prefix}.file"), e.to_string()))?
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
    /// The schema version, optional; when given it must be the robot file's [`FORMAT`](crate::description::FORMAT).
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
    if let Some(format) = file.format.filter(|&f| f != crate::description::FORMAT) {
        return Err(field_error(
            "format".to_string(),
            format!(
                "unsupported schema version {format}: this library reads format {}",
                crate::description::FORMAT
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
