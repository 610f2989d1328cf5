//! Interference: cable–cable, cable–platform body, cable–obstacle and body–obstacle checks
//! on the free spans of the inverse kinematics (conventions.md, "Interference").
//!
//! [`Interference`] is immutable (the robot's cable diameters and body, the obstacles, the
//! margin); [`InterferenceData`] is its preallocated scratch. Per-pose calls allocate nothing.

pub mod continuous;
pub mod files;
mod mesh;
mod pairs;
pub mod segment;
mod solid;

use parry3d_f64::math::Pose as ParryPose;
use parry3d_f64::query;
use parry3d_f64::shape::Segment;
use rayon::prelude::*;

use crate::data::Data;
use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::Pose;
use crate::shapes::{glam, glam_rotation};
pub use crate::shapes::{Body, Mesh, Obstacle, ShapeKind};
pub use continuous::{PathContact, CONTACT_TOLERANCE, MAX_STEPS_PER_INTERVAL};
use pairs::SpanBlocks;
use segment::Span;

/// End points closer than this are shared: the pair is not checked (conventions.md).
pub const SHARED_END: f64 = 1e-9;
/// Pairs closer than this (squared, m²) get the exact shared-end test: a pair that shares an end
/// point is at most [`SHARED_END`] apart, and no rounding of a squared distance reaches 1e-12.
const SHARED_GATE: f64 = 1e-12;
/// A check interferes when its distance − allowed distance is at most this (m): contact counts
/// (conventions.md).
pub const CONTACT: f64 = 1e-9;
/// A span runs inside the platform body when over more than this length (m).
pub const INSIDE_LENGTH: f64 = 1e-9;

/// What one check computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Everything: distances, the lists of contacts and the clearance.
    Full,
    /// Only the clearance (and `free`).
    Clearance,
    /// Only `free`: stops at the first interference (the clearance is then an upper bound).
    Free,
}

/// Outcome of one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// No check interferes: every clearance term is > [`CONTACT`].
    pub free: bool,
    /// The smallest (distance − allowed distance) over all checks (m); inf when nothing is
    /// checked. Cable–platform: −(length inside the body) when it is over 1e-9 m, else no term.
    pub clearance: f64,
}

/// The immutable checker: per-cable diameters, the platform body, obstacles and the margin.
#[derive(Clone, Debug)]
pub struct Interference {
    n: usize,
    radii: Vec<f64>,
    /// Per cable, its layer as a shift along z of its span in the cable–cable check (all
    /// zero for a robot without layers).
    layers: Vec<nalgebra::Vector3<f64>>,
    margin: f64,
    body: Option<Body>,
    obstacles: Vec<Obstacle>,
    check_cables: bool,
    /// Every cable has the same radius: one allowed distance for every pair.
    uniform_radii: bool,
}

/// Whether two spans share an end point (closer than [`SHARED_END`]).
#[inline]
fn shares_end(u: &Span, v: &Span) -> bool {
    let shared = SHARED_END * SHARED_END;
    let (ue, ve) = (u.end(), v.end());
    (u.p - v.p).norm_squared() <= shared
        || (ue - ve).norm_squared() <= shared
        || (u.p - ve).norm_squared() <= shared
        || (ue - v.p).norm_squared() <= shared
}

impl std::fmt::Debug for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Body({} vertices, {} planes)",
            self.vertices.len(),
            self.planes.len()
        )
    }
}

/// Preallocated scratch and the detailed results of the last [`Detail::Full`] check.
#[derive(Clone, Debug)]
pub struct InterferenceData {
    n: usize,
    m: usize,
    /// The pose being checked, its frame and platform exit points, and its spans.
    pose: Pose,
    frame_exits: Vec<nalgebra::Vector3<f64>>,
    platform_exits: Vec<nalgebra::Vector3<f64>>,
    spans: Vec<Span>,
    /// The spans in blocks and their pair table.
    blocks: SpanBlocks,
    /// n × n row-major span–span distances (inf on the diagonal and for pairs not checked).
    pub distances: Vec<f64>,
    /// Interfering pairs (i < j).
    pub cable_pairs: Vec<[usize; 2]>,
    /// Pairs not checked because their spans share an end point (i < j).
    pub unchecked: Vec<[usize; 2]>,
    /// Cables through the platform body.
    pub platform: Vec<usize>,
    /// (cable, obstacle) pairs in contact.
    pub obstacles: Vec<[usize; 2]>,
    /// Obstacles that the platform body overlaps.
    pub body_obstacles: Vec<usize>,
    /// Scratch of the cable–mesh checks (mesh.rs): spans, their search order, their terms.
    mesh_spans: Vec<mesh::SpanQuery>,
    mesh_order: Vec<(f64, usize)>,
    mesh_terms: Vec<f64>,
}

impl Interference {
    /// A checker for `robot` (its cable diameters and platform body) with `obstacles` and
    /// `margin` (m, ≥ 0).
    pub fn new(robot: &Robot, obstacles: Vec<Obstacle>, margin: f64) -> Result<Interference> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(CdprError::invalid(
                "margin",
                format!("must be finite and ≥ 0, got {margin}"),
            ));
        }
        let n = robot.n_cables();
        let (radii, layers) = match &robot.spec().cables {
            Some(c) => (
                c.diameter.iter().map(|d| 0.5 * d).collect(),
                c.layer.iter().map(|&z| nalgebra::Vector3::new(0.0, 0.0, z)).collect(),
            ),
            None => (vec![0.0; n], vec![nalgebra::Vector3::zeros(); n]),
        };
        let body = robot.platform_body().cloned();
        let uniform_radii = radii.iter().all(|r| *r == radii[0]);
        Ok(Interference {
            n,
            uniform_radii,
            radii,
            layers,
            margin,
            body,
            obstacles,
            check_cables: true,
        })
    }

    /// The same checker without the cable–cable checks (obstacles and body only), or with them.
    pub fn with_cable_pairs(mut self, check: bool) -> Interference {
        self.check_cables = check;
        self
    }

    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
    pub fn margin(&self) -> f64 {
        self.margin
    }
    pub fn body(&self) -> Option<&Body> {
        self.body.as_ref()
    }

    /// Scratch for this checker.
    pub fn data(&self) -> InterferenceData {
        let n = self.n;
        let m = self.obstacles.len();
        InterferenceData {
            n,
            m,
            pose: Pose::from_full(&[0.0; 6]),
            frame_exits: vec![nalgebra::Vector3::zeros(); n],
            platform_exits: vec![nalgebra::Vector3::zeros(); n],
            spans: vec![Span::default(); n],
            blocks: SpanBlocks::new(n),
            distances: vec![f64::INFINITY; n * n],
            cable_pairs: Vec::with_capacity(n * n.saturating_sub(1) / 2),
            unchecked: Vec::with_capacity(n * n.saturating_sub(1) / 2),
            platform: Vec::with_capacity(n),
            obstacles: Vec::with_capacity(n * m),
            body_obstacles: Vec::with_capacity(m),
            mesh_spans: vec![mesh::SpanQuery::default(); n],
            mesh_order: vec![(0.0, 0); n],
            mesh_terms: vec![f64::INFINITY; n],
        }
    }

    fn check_sizes(&self, robot: &Robot, scratch: &InterferenceData) -> Result<()> {
        if robot.n_cables() != self.n {
            return Err(CdprError::WrongLength {
                argument: "robot",
                expected: self.n,
                got: robot.n_cables(),
            });
        }
        if scratch.n != self.n || scratch.m != self.obstacles.len() {
            return Err(CdprError::WrongLength {
                argument: "scratch",
                expected: self.n,
                got: scratch.n,
            });
        }
        Ok(())
    }

    /// The checks at `q` (`model`). The point model's spans need no inverse kinematics: they
    /// are computed directly, with the IK's errors; the pulley model runs the IK in `data`.
    /// `data` does not keep the inverse kinematics of `q`.
    pub fn check_mut(
        &self,
        robot: &Robot,
        q: &[f64],
        model: CableModel,
        detail: Detail,
        data: &mut Data,
        scratch: &mut InterferenceData,
    ) -> Result<Summary> {
        self.check_sizes(robot, scratch)?;
        self.load_mut(robot, q, model, data, scratch)?;
        self.check_loaded(detail, scratch)
    }

    /// The exit points of `q` (`model`) into `scratch`.
    fn load_mut(
        &self,
        robot: &Robot,
        q: &[f64],
        model: CableModel,
        data: &mut Data,
        scratch: &mut InterferenceData,
    ) -> Result<()> {
        if !robot.is_point_geometry(model) {
            robot.inverse_kinematics_mut(q, model, data)?;
            scratch.load(data);
            return Ok(());
        }
        let pose = Pose::from_coordinates(robot.motion(), q)?;
        for i in 0..self.n {
            let (a, e, length) = robot.point_cable(&pose, i)?;
            if !(length.is_finite() && e.iter().all(|x| x.is_finite())) {
                return Err(CdprError::NonFiniteGeometry { cable: i });
            }
            scratch.frame_exits[i] = a;
            scratch.platform_exits[i] = e;
        }
        scratch.pose = pose;
        Ok(())
    }

    /// The checks on the spans already in `data` (its frame and platform exit points).
    pub fn check_spans(&self, data: &Data, detail: Detail, scratch: &mut InterferenceData) -> Result<Summary> {
        if data.n != self.n || scratch.n != self.n || scratch.m != self.obstacles.len() {
            return Err(CdprError::WrongLength {
                argument: "data",
                expected: self.n,
                got: data.n,
            });
        }
        scratch.load(data);
        self.check_loaded(detail, scratch)
    }

    /// The checks on the exit points in `scratch`.
    fn check_loaded(&self, detail: Detail, scratch: &mut InterferenceData) -> Result<Summary> {
        let full = detail == Detail::Full;
        let stop = detail == Detail::Free;
        let n = self.n;
        let mut clearance = f64::INFINITY;
        if full {
            scratch.distances.fill(f64::INFINITY);
            scratch.cable_pairs.clear();
            scratch.unchecked.clear();
            scratch.platform.clear();
            scratch.obstacles.clear();
            scratch.body_obstacles.clear();
        }
        // Cable–cable, each span in its cable's layer.
        for ((span, layer), (p, q)) in scratch
            .spans
            .iter_mut()
            .zip(&self.layers)
            .zip(scratch.frame_exits.iter().zip(&scratch.platform_exits))
        {
            *span = Span::new(&(p + layer), &(q + layer));
        }
        if self.check_cables {
            let spans = &scratch.spans;
            let blocks = &mut scratch.blocks;
            blocks.load(spans);
            // With one allowed distance for every pair (equal diameters), compare squared
            // distances and take one sqrt, of the smallest; else a sqrt a pair.
            let mut least = f64::INFINITY;
            let allowed_uniform = 2.0 * self.radii.first().copied().unwrap_or(0.0) + self.margin;
            let contact_uniform = (allowed_uniform + CONTACT) * (allowed_uniform + CONTACT);
            for (i, u) in spans.iter().enumerate() {
                let row_least = blocks.fill_row(i, spans);
                // The common case as a whole row: equal diameters, no pair near enough to
                // share an end point.
                if !full && self.uniform_radii && row_least > SHARED_GATE {
                    least = least.min(row_least);
                    if stop && row_least <= contact_uniform {
                        return Ok(Summary {
                            free: false,
                            clearance: least.sqrt() - allowed_uniform,
                        });
                    }
                    continue;
                }
                for (j, v) in spans.iter().enumerate().skip(i + 1) {
                    let d2 = blocks.get(i, j);
                    // Spans that share an end point are at most SHARED_END apart; the gate is
                    // far above any rounding of d2, the exact test decides.
                    if d2 <= SHARED_GATE && shares_end(u, v) {
                        if full {
                            scratch.unchecked.push([i, j]);
                        }
                        continue;
                    }
                    let allowed = self.radii[i] + self.radii[j] + self.margin;
                    if full {
                        let d = d2.sqrt();
                        scratch.distances[i * n + j] = d;
                        scratch.distances[j * n + i] = d;
                        clearance = clearance.min(d - allowed);
                        if d - allowed <= CONTACT {
                            scratch.cable_pairs.push([i, j]);
                        }
                    } else if self.uniform_radii {
                        least = least.min(d2);
                        if stop && d2 <= (allowed + CONTACT) * (allowed + CONTACT) {
                            return Ok(Summary {
                                free: false,
                                clearance: least.sqrt() - allowed,
                            });
                        }
                    } else {
                        let term = d2.sqrt() - allowed;
                        clearance = clearance.min(term);
                        if stop && term <= CONTACT {
                            return Ok(Summary { free: false, clearance });
                        }
                    }
                }
            }
            if least < f64::INFINITY {
                clearance = clearance.min(least.sqrt() - allowed_uniform);
            }
        }
        let (a, b) = (&scratch.frame_exits, &scratch.platform_exits);
        let pose = &scratch.pose;
        // Cable–platform body (Cyrus–Beck in the platform frame).
        if let Some(body) = &self.body {
            let rt = pose.rotation.transpose();
            for i in 0..n {
                let la = rt * (a[i] - pose.position);
                let lb = rt * (b[i] - pose.position);
                let inside = body.inside_length(&la, &lb);
                if inside > INSIDE_LENGTH {
                    clearance = clearance.min(-inside);
                    if full {
                        scratch.platform.push(i);
                    } else if stop {
                        return Ok(Summary { free: false, clearance });
                    }
                }
            }
        }
        // Cable–obstacle and body–obstacle (parry).
        if !self.obstacles.is_empty() {
            let identity = ParryPose::IDENTITY;
            for (k, obstacle) in self.obstacles.iter().enumerate() {
                if let ShapeKind::Mesh(mesh) = obstacle.kind() {
                    // Only terms that could lower the clearance (or interfere) are exact.
                    clearance = mesh::span_terms(
                        &mesh.tree,
                        a,
                        b,
                        &self.radii,
                        self.margin,
                        clearance,
                        &mut scratch.mesh_spans,
                        &mut scratch.mesh_order,
                        &mut scratch.mesh_terms,
                    );
                    if mesh.is_closed() {
                        // A closed mesh is a solid: a span inside it interferes, even one that
                        // never comes near the surface.
                        for i in 0..n {
                            let inside = solid::inside_length(obstacle, &a[i], &b[i]);
                            if inside > 0.0 {
                                let term = -inside - (self.radii[i] + self.margin);
                                scratch.mesh_terms[i] = scratch.mesh_terms[i].min(term);
                                clearance = clearance.min(term);
                            }
                        }
                    }
                    for (i, &term) in scratch.mesh_terms.iter().enumerate() {
                        if term <= CONTACT {
                            if full {
                                scratch.obstacles.push([i, k]);
                            } else if stop {
                                return Ok(Summary { free: false, clearance });
                            }
                        }
                    }
                } else {
                    for i in 0..n {
                        let segment = Segment::new(glam(&a[i]), glam(&b[i]));
                        let d = query::distance(&identity, &segment, &obstacle.pose, &*obstacle.shape)
                            .map_err(|_| CdprError::invalid("obstacles", "parry cannot measure this shape"))?
                            .distance;
                        let allowed = self.radii[i] + self.margin;
                        // A span that meets the solid: −(length inside) − allowed.
                        let term = if d <= 0.0 {
                            -solid::inside_length(obstacle, &a[i], &b[i]) - allowed
                        } else {
                            d - allowed
                        };
                        clearance = clearance.min(term);
                        if term <= CONTACT {
                            if full {
                                scratch.obstacles.push([i, k]);
                            } else if stop {
                                return Ok(Summary { free: false, clearance });
                            }
                        }
                    }
                }
                if let Some(body) = &self.body {
                    let term = body_obstacle(body, pose, obstacle)?;
                    clearance = clearance.min(term);
                    if term <= CONTACT {
                        if full {
                            scratch.body_obstacles.push(k);
                        } else if stop {
                            return Ok(Summary { free: false, clearance });
                        }
                    }
                }
            }
        }
        Ok(Summary {
            free: clearance > CONTACT,
            clearance,
        })
    }

    /// Per pose of a (N, dof) row-major batch: the summary, in parallel (rayon). A pose where
    /// the cable geometry is undefined gives `free = false` and a NaN clearance.
    pub fn check_batch(&self, robot: &Robot, poses: &[f64], model: CableModel, detail: Detail) -> Result<Vec<Summary>> {
        let undefined = Summary {
            free: false,
            clearance: f64::NAN,
        };
        let mut out = vec![undefined; poses.len() / robot.dof().max(1)];
        self.check_batch_into(robot, poses, model, detail, &mut out, |s| s)?;
        Ok(out)
    }

    /// [`check_batch`](Self::check_batch) into `out` (one entry a pose), each summary mapped
    /// by `map`: no summary vector for a caller that wants one field.
    pub fn check_batch_into<T: Send>(
        &self,
        robot: &Robot,
        poses: &[f64],
        model: CableModel,
        detail: Detail,
        out: &mut [T],
        map: impl Fn(Summary) -> T + Sync,
    ) -> Result<()> {
        let dof = robot.dof();
        if dof == 0 || !poses.len().is_multiple_of(dof) {
            return Err(CdprError::invalid(
                "poses",
                format!("expected rows of {dof} coordinates"),
            ));
        }
        if out.len() != poses.len() / dof {
            return Err(CdprError::WrongLength {
                argument: "out",
                expected: poses.len() / dof,
                got: out.len(),
            });
        }
        if robot.n_cables() != self.n {
            return Err(CdprError::WrongLength {
                argument: "robot",
                expected: self.n,
                got: robot.n_cables(),
            });
        }
        let detail = if detail == Detail::Full {
            Detail::Clearance
        } else {
            detail
        };
        poses
            .par_chunks(dof)
            .zip(out.par_iter_mut())
            .with_min_len(256)
            .try_for_each_init(
                || (robot.data(), self.data()),
                |(data, scratch), (q, slot)| {
                    let summary = match self.load_mut(robot, q, model, data, scratch) {
                        Ok(()) => self.check_loaded(detail, scratch)?,
                        Err(
                            CdprError::Pulley { .. }
                            | CdprError::ZeroLengthCable { .. }
                            | CdprError::NonFiniteGeometry { .. },
                        ) => Summary {
                            free: false,
                            clearance: f64::NAN,
                        },
                        Err(e) => return Err(e),
                    };
                    *slot = map(summary);
                    Ok(())
                },
            )
    }
}

/// Body–obstacle: their distance, or, when they overlap, minus the deepest body vertex inside
/// the obstacle (at least f64::EPSILON: overlap is interference however shallow).
fn body_obstacle(body: &Body, pose: &Pose, obstacle: &Obstacle) -> Result<f64> {
    let body_pose = ParryPose::from_parts(glam(&pose.position), glam_rotation(&pose.rotation));
    let d = query::distance(&body_pose, &*body.shape, &obstacle.pose, &*obstacle.shape)
        .map_err(|_| CdprError::invalid("obstacles", "parry cannot measure this shape"))?
        .distance;
    if d > 0.0 {
        return Ok(d);
    }
    let overlap = query::intersection_test(&body_pose, &*body.shape, &obstacle.pose, &*obstacle.shape)
        .map(|r| r.intersecting)
        .unwrap_or(true);
    if !overlap {
        return Ok(0.0);
    }
    let mut depth = f64::EPSILON;
    for v in &body.vertices {
        let world = glam(&(pose.position + pose.rotation * v));
        let projection = obstacle.shape.project_point(&obstacle.pose, world, false);
        if projection.is_inside {
            depth = depth.max((projection.point - world).length());
        }
    }
    Ok(-depth)
}

impl InterferenceData {
    /// The exit points and pose of the inverse kinematics in `data`.
    fn load(&mut self, data: &Data) {
        self.pose = data.pose;
        self.frame_exits.copy_from_slice(&data.frame_exits);
        self.platform_exits.copy_from_slice(&data.platform_exits);
    }
}

#[cfg(test)]
mod tests;
