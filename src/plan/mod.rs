//! Time-optimal trajectories along a path within the tension limits (TOPP-RA with the exact
//! tension projection).
//!
//! A path q(s), s ∈ [0, 1] ([`SplinePath`]) is re-timed: s(t) with u = s̈ and x = ṡ². At each of
//! the N grid points s_i (uniform), the cable wrench W(q)·t = M(q)·q̈ + C(q, q̇) + g − w_ext with
//! q̇ = q′·ṡ, q̈ = q′·u + q″·x is affine in (u, x), and t must lie in the tension box: the feasible
//! (u, x) form the polygon P(s) of [`projection`], computed exactly. Velocity, acceleration and
//! cable-speed limits add half-planes. The discretisation: s̈ = u_i is constant on each interval,
//! so x_{i+1} = x_i + 2Δ_i·u_i, and the state must be feasible at both ends of the interval and
//! at its midpoint (TOPP-RA's interpolation scheme plus the midpoint); [`passes`] computes the
//! controllable sets and the greedy forward profile, time-optimal on that discretisation.
//! Between grid points, [`Plan::sample`] verifies every output sample with the exact tension
//! distribution and tightens the grid points around one that fails.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod passes;
pub mod path;
pub mod projection;
pub mod sample;

use std::fmt;

use crate::data::Data;
use crate::error::CdprError;
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::{angular_velocity_map, expand_coordinates};
use crate::tensions::{distribute, Method};

pub use path::SplinePath;
pub use sample::PlannedSamples;

use passes::Polygons;
use projection::{Line, Polygon, Projector, Source, Violated, BIG};

/// Largest grid (points).
pub const MAX_GRID: usize = 1_000_000;
/// The tension box is shrunk by this fraction of t_max − t_min (or of max(1, |t_min|) for an
/// infinite t_max) on each side, so that rounding never puts a planned tension outside it.
pub const TENSION_MARGIN: f64 = 1e-10;
/// Refinement rounds of [`Plan::sample`] and tightening rounds of the tension-rate limit.
pub const MAX_ROUNDS: usize = 40;

/// Options of [`plan`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    pub model: CableModel,
    /// Number of grid points, 2 ..= [`MAX_GRID`].
    pub grid: usize,
    /// |q̇_j| ≤ v_j (dof).
    pub velocity_limits: Option<Vec<f64>>,
    /// |q̈_j| ≤ a_j (dof).
    pub acceleration_limits: Option<Vec<f64>>,
    /// |l̇_i| ≤ v_i (n), m/s.
    pub cable_speed_limits: Option<Vec<f64>>,
    /// |t_i(s_{k+1}) − t_i(s_k)| / (t_{k+1} − t_k) ≤ r_i between grid points (n), N/s.
    pub tension_rate_limits: Option<Vec<f64>>,
    /// External wrench on the platform (dof, motion rows).
    pub external: Option<Vec<f64>>,
    /// ṡ at s = 0 and s = 1.
    pub start_speed: f64,
    pub end_speed: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            model: CableModel::Point,
            grid: 1000,
            velocity_limits: None,
            acceleration_limits: None,
            cable_speed_limits: None,
            tension_rate_limits: None,
            external: None,
            start_speed: 0.0,
            end_speed: 0.0,
        }
    }
}

/// Why a plan has no answer.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    /// Invalid input, or the cable geometry is undefined on the path.
    Core(CdprError),
    /// No speed carries out the path at s (pose q); `binding` names the constraint.
    Infeasible {
        s: f64,
        pose: Vec<f64>,
        binding: String,
        reason: &'static str,
    },
    /// The start or end speed is outside the speeds that work, [lo, hi] (ṡ).
    Speed { end: bool, given: f64, lo: f64, hi: f64 },
    /// Nothing bounds ṡ (infinite tension limits and no velocity limit).
    Unbounded { s: f64 },
    /// Refinement or tightening did not settle within [`MAX_ROUNDS`].
    NotConverged { what: &'static str, rounds: usize },
}

impl From<CdprError> for PlanError {
    fn from(e: CdprError) -> Self {
        PlanError::Core(e)
    }
}

fn numbers(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
    format!("[{}]", parts.join(", "))
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::Core(e) => write!(f, "{e}"),
            PlanError::Infeasible {
                s,
                pose,
                binding,
                reason,
            } => write!(
                f,
                "no speed carries out the path at s = {s:.6} (pose {}): {reason}; binding: {binding}",
                numbers(pose)
            ),
            PlanError::Speed { end, given, lo, hi } => {
                let name = if *end { "end_speed" } else { "start_speed" };
                if lo > hi {
                    write!(f, "{name}: {given} is not feasible and no {name} is")
                } else {
                    write!(
                        f,
                        "{name}: ṡ = {given} is outside the controllable set; the {name}s that work are {lo} ..= {hi} (the largest that works is {hi})"
                    )
                }
            }
            PlanError::Unbounded { s } => write!(
                f,
                "nothing bounds the path speed at s = {s:.6}: give finite tension limits or velocity_limits"
            ),
            PlanError::NotConverged { what, rounds } => {
                write!(f, "{what} did not settle within {rounds} rounds")
            }
        }
    }
}

impl std::error::Error for PlanError {}

/// A time-optimal trajectory: the grid, ṡ at each grid point, s̈ on each interval.
#[derive(Clone, Debug)]
pub struct Plan {
    pub path: SplinePath,
    pub options: PlanOptions,
    /// s_i (N).
    pub grid: Vec<f64>,
    /// ṡ at s_i (N).
    pub speed: Vec<f64>,
    /// s̈ on [s_i, s_{i+1}] (N − 1).
    pub acceleration: Vec<f64>,
    /// Time at s_i (N); the last is the duration.
    pub times: Vec<f64>,
    /// The controllable sets [lo, hi] of ṡ² at each grid point.
    pub controllable: Vec<(f64, f64)>,
    /// The velocity limit curve: the largest ṡ at each grid point that its own constraints allow
    /// (infinite where nothing bounds it).
    pub speed_limit: Vec<f64>,
    /// Upper limits of ṡ² from the tension-rate tightening (N; infinite where none).
    pub caps: Vec<f64>,
    /// The tightening of each grid point: the fraction of each tension range (and of each
    /// velocity, acceleration and cable-speed limit) kept free (N).
    pub margins: Vec<f64>,
}

impl Plan {
    /// Total time.
    pub fn duration(&self) -> f64 {
        *self.times.last().unwrap_or(&0.0)
    }
}

fn check_limits(name: &'static str, values: &Option<Vec<f64>>, len: usize) -> Result<(), PlanError> {
    if let Some(v) = values {
        if v.len() != len {
            return Err(CdprError::WrongLength {
                argument: name,
                expected: len,
                got: v.len(),
            }
            .into());
        }
        if let Some(i) = v.iter().position(|x| !(*x > 0.0) || x.is_nan()) {
            return Err(CdprError::entry(name, i, format!("limits must be > 0, got {}", v[i])).into());
        }
    }
    Ok(())
}

/// Checks the options against the robot.
pub fn validate(robot: &Robot, options: &PlanOptions) -> Result<(), PlanError> {
    let (dof, n) = (robot.dof(), robot.n_cables());
    if options.grid < 2 || options.grid > MAX_GRID {
        return Err(
            CdprError::invalid("grid", format!("must be 2 ..= {MAX_GRID} points, got {}", options.grid)).into(),
        );
    }
    check_limits("velocity_limits", &options.velocity_limits, dof)?;
    check_limits("acceleration_limits", &options.acceleration_limits, dof)?;
    check_limits("cable_speed_limits", &options.cable_speed_limits, n)?;
    check_limits("tension_rate_limits", &options.tension_rate_limits, n)?;
    if let Some(e) = &options.external {
        crate::error::check_vector("wrench", e, dof)?;
    }
    for (name, v) in [("start_speed", options.start_speed), ("end_speed", options.end_speed)] {
        if !v.is_finite() || v < 0.0 {
            return Err(CdprError::invalid(name, format!("must be finite and ≥ 0, got {v}")).into());
        }
    }
    let subsets = Projector::subsets(n, dof);
    if subsets > projection::MAX_SUBSETS {
        return Err(CdprError::invalid(
            "robot",
            format!(
                "the exact projection enumerates C({n}, {}) = {subsets} cable subsets per grid point; at most {} are supported",
                n - dof + 1,
                projection::MAX_SUBSETS
            ),
        )
        .into());
    }
    Ok(())
}

/// The twist rows (ṗ; ω) of the motion for coordinate rates `rates` at pose `q`.
pub(crate) fn twist(robot: &Robot, q: &[f64], rates: &[f64], out: &mut [f64]) {
    let motion = robot.motion();
    let full_q = expand_coordinates(motion, q);
    let full_r = expand_coordinates(motion, rates);
    let angles = nalgebra::Vector3::new(full_q[3], full_q[4], full_q[5]);
    let omega = angular_velocity_map(&angles) * nalgebra::Vector3::new(full_r[3], full_r[4], full_r[5]);
    let full = [full_r[0], full_r[1], full_r[2], omega.x, omega.y, omega.z];
    for (slot, &index) in out.iter_mut().zip(motion.coordinates()) {
        *slot = full[index];
    }
}

/// Cable speeds l̇ = −Wᵀ·(ṗ; ω) from the structure matrix in `data` (filled at q).
pub(crate) fn cable_rates(robot: &Robot, data: &Data, q: &[f64], rates: &[f64], out: &mut [f64]) {
    let mut tw = [0.0; 6];
    let dof = robot.dof();
    twist(robot, q, rates, &mut tw[..dof]);
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = -(0..dof).map(|r| data.structure[(r, i)] * tw[r]).sum::<f64>();
    }
}

/// Per-thread scratch of the constraint builder.
pub(crate) struct Scratch {
    pub data: Data,
    pub projector: Projector,
    pub polygon: Polygon,
    pub t_min: Vec<f64>,
    pub t_max: Vec<f64>,
    /// The tension box after [`TENSION_MARGIN`], and the width that tightening scales.
    base_min: Vec<f64>,
    base_max: Vec<f64>,
    pub range: Vec<f64>,
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub ddq: Vec<f64>,
    pub lprime: Vec<f64>,
    /// The ids of the last polygon's edges.
    hint: Vec<u32>,
}

impl Scratch {
    pub fn new(robot: &Robot) -> Scratch {
        let (dof, n) = (robot.dof(), robot.n_cables());
        let (mut t_min, mut t_max) = (robot.tension_min().to_vec(), robot.tension_max().to_vec());
        let mut range = vec![0.0; n];
        for ((lo, hi), r) in t_min.iter_mut().zip(t_max.iter_mut()).zip(range.iter_mut()) {
            *r = if hi.is_finite() { *hi - *lo } else { lo.abs().max(1.0) };
            *lo += TENSION_MARGIN * *r;
            if hi.is_finite() {
                *hi -= TENSION_MARGIN * *r;
            }
        }
        Scratch {
            data: robot.data(),
            projector: Projector::new(n, dof),
            polygon: Polygon::default(),
            base_min: t_min.clone(),
            base_max: t_max.clone(),
            t_min,
            t_max,
            range,
            q: vec![0.0; dof],
            dq: vec![0.0; dof],
            ddq: vec![0.0; dof],
            lprime: vec![0.0; n],
            hint: Vec::with_capacity(4 * n + 16),
        }
    }
}

fn binding_name(robot: &Robot, source: Source) -> String {
    match source {
        Source::Tension(i) => format!(
            "cable {i} (tension limits {} ..= {} N)",
            robot.tension_min()[i],
            robot.tension_max()[i]
        ),
        Source::Range => "the structure matrix is rank deficient: no tensions balance the wrench".to_string(),
        Source::Velocity(j) => format!("velocity limit of coordinate {j}"),
        Source::Acceleration(j) => format!("acceleration limit of coordinate {j}"),
        Source::CableSpeed(i) => format!("cable {i} (cable speed limit)"),
        Source::Cap => "a speed cap from the tension-rate limit".to_string(),
        Source::Box => "the speed bound".to_string(),
    }
}

/// The polygon of the grid point at `s` into `scratch.polygon` (`cap`: ṡ² ≤ cap; `margin`: the
/// tightening, a fraction of each tension range and of each limit). Err: the polygon is empty
/// (the source of the emptying half-plane) or the geometry fails.
#[allow(clippy::too_many_arguments)]
pub(crate) fn point_polygon(
    robot: &Robot,
    path: &SplinePath,
    options: &PlanOptions,
    s: f64,
    cap: f64,
    margin: f64,
    sc: &mut Scratch,
) -> Result<Result<(), Source>, CdprError> {
    let dof = robot.dof();
    for i in 0..robot.n_cables() {
        sc.t_min[i] = sc.base_min[i] + margin * sc.range[i];
        sc.t_max[i] = sc.base_max[i] - margin * sc.range[i];
    }
    let keep = 1.0 - margin;
    path.evaluate(s, &mut sc.q, &mut sc.dq, &mut sc.ddq);
    robot.structure_matrix_mut(&sc.q, options.model, &mut sc.data)?;
    let ext = options.external.as_deref();
    let zeros = [0.0; 6];
    let (mut a, mut b, mut c) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    robot.required_wrench_mut(&sc.q, &zeros[..dof], &zeros[..dof], ext, &mut c[..dof])?;
    robot.required_wrench_mut(&sc.q, &zeros[..dof], &sc.dq, ext, &mut a[..dof])?;
    robot.required_wrench_mut(&sc.q, &sc.dq, &sc.ddq, ext, &mut b[..dof])?;
    for r in 0..dof {
        a[r] -= c[r];
        b[r] -= c[r];
    }
    if let Err(source) = sc.projector.tension_lines(
        &sc.data.structure,
        &a[..dof],
        &b[..dof],
        &c[..dof],
        &sc.t_min,
        &sc.t_max,
    ) {
        return Ok(Err(source));
    }
    let lines = &mut sc.projector.lines;
    let mut push = |line: Result<Option<Line>, Violated>, source: Source| -> Result<(), Source> {
        match line {
            Ok(Some(l)) => {
                lines.push(l);
                Ok(())
            }
            Ok(None) => Ok(()),
            Err(Violated) => Err(source),
        }
    };
    if let Some(v) = &options.velocity_limits {
        for j in 0..dof {
            let cap_j = (keep * v[j] / sc.dq[j].abs()).powi(2);
            if let Err(e) = push(Line::new(0.0, 1.0, cap_j, Source::Velocity(j)), Source::Velocity(j)) {
                return Ok(Err(e));
            }
        }
    }
    if let Some(acc) = &options.acceleration_limits {
        for j in 0..dof {
            for sign in [1.0, -1.0] {
                let line = Line::new(
                    sign * sc.dq[j],
                    sign * sc.ddq[j],
                    keep * acc[j],
                    Source::Acceleration(j),
                );
                if let Err(e) = push(line, Source::Acceleration(j)) {
                    return Ok(Err(e));
                }
            }
        }
    }
    if let Some(v) = &options.cable_speed_limits {
        cable_rates(robot, &sc.data, &sc.q, &sc.dq, &mut sc.lprime);
        for (i, lp) in sc.lprime.iter().enumerate() {
            let cap_i = (keep * v[i] / lp.abs()).powi(2);
            if let Err(e) = push(Line::new(0.0, 1.0, cap_i, Source::CableSpeed(i)), Source::CableSpeed(i)) {
                return Ok(Err(e));
            }
        }
    }
    if cap.is_finite() {
        if let Err(e) = push(Line::new(0.0, 1.0, cap, Source::Cap), Source::Cap) {
            return Ok(Err(e));
        }
    }
    for (k, line) in sc.projector.lines.iter_mut().enumerate() {
        line.id = k as u32;
    }
    // The previous point's edges first: neighbouring points share most of their edges.
    if let Err(source) = sc.polygon.clip_all(&sc.projector.lines, &sc.hint) {
        return Ok(Err(source));
    }
    sc.hint.clear();
    sc.hint
        .extend(sc.polygon.lines.iter().map(|l| l.id).filter(|&id| id != u32::MAX));
    Ok(Ok(()))
}

/// Builds the polygon of every interval: (u_i, x_i) such that the constant s̈ = u_i keeps the
/// state feasible at s_i, at the midpoint and at s_{i+1} (x is linear in s on the interval:
/// x(s_i + θΔ) = x_i + 2θΔ·u_i, so each of P(s) is a half-plane set in (u_i, x_i)). The last
/// entry is the last grid point's own polygon.
#[allow(clippy::too_many_arguments)]
fn build(
    robot: &Robot,
    path: &SplinePath,
    options: &PlanOptions,
    grid: &[f64],
    caps: &[f64],
    margins: &[f64],
    sc: &mut Scratch,
) -> Result<Polygons, PlanError> {
    let count = grid.len();
    let mut polygons = Polygons {
        lines: Vec::with_capacity(count * 24),
        vertices: Vec::with_capacity(count * 24),
        offsets: Vec::with_capacity(count + 1),
    };
    polygons.offsets.push(0);
    // The polygon of the interval's first point (lines and vertices), and the lines of its
    // midpoint and end.
    let mut current = Polygon::default();
    let mut shifted: Vec<(f64, Vec<Line>)> = vec![(0.5, Vec::new()), (1.0, Vec::new())];
    let mut interval = Polygon::default();
    let point = |s: f64, cap: f64, margin: f64, sc: &mut Scratch, out: &mut Vec<Line>| -> Result<(), PlanError> {
        match point_polygon(robot, path, options, s, cap, margin, sc)? {
            Ok(()) => {
                out.clear();
                out.extend_from_slice(&sc.polygon.lines);
                Ok(())
            }
            Err(source) => Err(PlanError::Infeasible {
                s,
                pose: sc.q.clone(),
                binding: binding_name(robot, source),
                reason: "the limits leave no (s̈, ṡ²) at this point",
            }),
        }
    };
    point(grid[0], caps[0], margins[0], sc, &mut shifted[1].1)?;
    current.copy_from(&sc.polygon.lines, &sc.polygon.vertices);
    for i in 0..count - 1 {
        let delta = grid[i + 1] - grid[i];
        let margin_mid = margins[i].max(margins[i + 1]);
        point(
            grid[i] + 0.5 * delta,
            caps[i].min(caps[i + 1]),
            margin_mid,
            sc,
            &mut shifted[0].1,
        )?;
        point(grid[i + 1], caps[i + 1], margins[i + 1], sc, &mut shifted[1].1)?;
        interval.copy_from(&current.lines, &current.vertices);
        current.copy_from(&sc.polygon.lines, &sc.polygon.vertices);
        for (theta, lines) in &shifted {
            for l in lines {
                let moved = match Line::new(l.a + 2.0 * theta * delta * l.b, l.b, l.c, l.source) {
                    Ok(Some(m)) => m,
                    Ok(None) => continue,
                    Err(Violated) => {
                        return Err(PlanError::Infeasible {
                            s: grid[i],
                            pose: sc.q.clone(),
                            binding: binding_name(robot, l.source),
                            reason: "no constant s̈ keeps the interval from this point feasible",
                        })
                    }
                };
                if !interval.clip(&moved) {
                    let (mut q, mut a, mut b) =
                        (vec![0.0; robot.dof()], vec![0.0; robot.dof()], vec![0.0; robot.dof()]);
                    path.evaluate(grid[i], &mut q, &mut a, &mut b);
                    return Err(PlanError::Infeasible {
                        s: grid[i],
                        pose: q,
                        binding: binding_name(robot, l.source),
                        reason: "no constant s̈ keeps the interval from this point feasible",
                    });
                }
            }
        }
        polygons.lines.extend_from_slice(&interval.lines);
        polygons.vertices.extend_from_slice(&interval.vertices);
        polygons.offsets.push(polygons.lines.len());
    }
    polygons.lines.extend_from_slice(&current.lines);
    polygons.vertices.extend_from_slice(&current.vertices);
    polygons.offsets.push(polygons.lines.len());
    Ok(polygons)
}

/// The binding constraint of a failed backward step at grid point i: a tension line through
/// the polygon's vertex nearest to the strip, if any.
fn backward_binding(robot: &Robot, polygons: &Polygons, grid: &[f64], sets_next: (f64, f64), i: usize) -> String {
    let delta = grid[i + 1] - grid[i];
    let v = passes::nearest_vertex(polygons, i, delta, sets_next.0, sets_next.1);
    let lines = polygons.lines(i);
    let k = lines.len();
    let candidates = [lines[v], lines[(v + 1) % k]];
    let source = candidates
        .iter()
        .map(|l| l.source)
        .find(|s| !matches!(s, Source::Box))
        .unwrap_or(Source::Box);
    binding_name(robot, source)
}

/// Plans the time-optimal re-timing of `path` for `robot` (see the module documentation).
pub fn plan(robot: &Robot, path: SplinePath, options: &PlanOptions) -> Result<Plan, PlanError> {
    validate(robot, options)?;
    if path.dof() != robot.dof() {
        return Err(CdprError::invalid(
            "path",
            format!(
                "expected (K, {}) waypoints for motion {}, got dof {}",
                robot.dof(),
                robot.motion().name(),
                path.dof()
            ),
        )
        .into());
    }
    let count = options.grid;
    let grid: Vec<f64> = (0..count)
        .map(|i| {
            if i + 1 == count {
                1.0
            } else {
                i as f64 / (count - 1) as f64
            }
        })
        .collect();
    let margins = vec![0.0; grid.len()];
    plan_on_grid(robot, path, options, grid, margins)
}

/// [`plan`] on a given grid (strictly increasing, from 0 to 1) with a tightening margin per
/// grid point (a fraction of each tension range and limit; 0 for none).
pub fn plan_on_grid(
    robot: &Robot,
    path: SplinePath,
    options: &PlanOptions,
    grid: Vec<f64>,
    margins: Vec<f64>,
) -> Result<Plan, PlanError> {
    let mut sc = Scratch::new(robot);
    let mut caps = vec![f64::INFINITY; grid.len()];
    for _ in 0..MAX_ROUNDS {
        let polygons = build(robot, &path, options, &grid, &caps, &margins, &mut sc)?;
        let plan = solve(robot, &path, options, &grid, &polygons, &mut sc.polygon)?;
        let mut plan = Plan {
            path: path.clone(),
            options: options.clone(),
            caps: caps.clone(),
            margins: margins.clone(),
            ..plan
        };
        match &options.tension_rate_limits {
            None => return Ok(plan),
            Some(limits) => {
                if !tighten_rates(robot, &mut plan, limits, &mut caps, &mut sc)? {
                    return Ok(plan);
                }
            }
        }
    }
    Err(PlanError::NotConverged {
        what: "the tension-rate tightening",
        rounds: MAX_ROUNDS,
    })
}

/// The passes on built polygons, with the start and end speed diagnosis.
fn solve(
    robot: &Robot,
    path: &SplinePath,
    options: &PlanOptions,
    grid: &[f64],
    polygons: &Polygons,
    scratch: &mut Polygon,
) -> Result<Plan, PlanError> {
    let count = grid.len();
    let (x_start, x_end) = (options.start_speed.powi(2), options.end_speed.powi(2));
    let last = polygons.x_range(count - 1);
    let end_tol = 1e-12 * (1.0 + last.1.abs().min(BIG));
    let pose_at = |s: f64| {
        let dof = path.dof();
        let (mut q, mut a, mut b) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        path.evaluate(s, &mut q, &mut a, &mut b);
        q
    };
    // The free-end sets decide whether the path itself is feasible, and the speed ranges.
    let free = passes::backward(polygons, grid, (last.0.max(0.0), last.1), scratch);
    let free = match free {
        Ok(sets) => sets,
        Err(i) => {
            return Err(PlanError::Infeasible {
                s: grid[i],
                pose: pose_at(grid[i]),
                binding: {
                    let next = passes::backward(polygons, &grid[i + 1..], (last.0.max(0.0), last.1), scratch)
                        .map(|s| s[0])
                        .unwrap_or((0.0, 0.0));
                    backward_binding(robot, polygons, grid, next, i)
                },
                reason: "no speed at this point reaches the rest of the path within the limits",
            })
        }
    };
    let root = |x: f64| x.max(0.0).sqrt();
    let inside = |x: f64, set: (f64, f64)| x <= set.1 * (1.0 + 1e-12) + 1e-300 && x >= set.0 * (1.0 - 1e-12);
    let end_range = || {
        let (fast, _) = passes::forward(polygons, grid, &free, x_start, true);
        let (slow, _) = passes::forward(polygons, grid, &free, x_start, false);
        (root(slow[count - 1]), root(fast[count - 1]))
    };
    let start_error = |set: (f64, f64)| PlanError::Speed {
        end: false,
        given: options.start_speed,
        lo: root(set.0),
        hi: root(set.1),
    };
    let end_feasible = x_end <= last.1 + end_tol && x_end >= last.0 - end_tol;
    let fixed_end = x_end.clamp(last.0.max(0.0), last.1.max(0.0));
    let fixed = if end_feasible {
        passes::backward(polygons, grid, (fixed_end, fixed_end), scratch).ok()
    } else {
        None
    };
    let sets = match fixed {
        Some(sets) if inside(x_start, sets[0]) => sets,
        Some(sets) => return Err(start_error(sets[0])),
        None if !inside(x_start, free[0]) => return Err(start_error(free[0])),
        None => {
            let (lo, hi) = end_range();
            return Err(PlanError::Speed {
                end: true,
                given: options.end_speed,
                lo,
                hi,
            });
        }
    };
    let (x, u) = passes::forward(polygons, grid, &sets, x_start, true);
    if let Some(i) = x.iter().position(|&v| v > 1e-3 * BIG) {
        return Err(PlanError::Unbounded { s: grid[i] });
    }
    let speed: Vec<f64> = x.iter().map(|&v| v.max(0.0).sqrt()).collect();
    let mut times = vec![0.0; count];
    for i in 0..count - 1 {
        let sum = speed[i] + speed[i + 1];
        if !(sum > 0.0) {
            return Err(PlanError::Infeasible {
                s: grid[i],
                pose: pose_at(grid[i]),
                binding: "the speed is zero on both ends of the interval".to_string(),
                reason: "the path cannot be started (ṡ stays 0)",
            });
        }
        times[i + 1] = times[i] + 2.0 * (grid[i + 1] - grid[i]) / sum;
    }
    if !times[count - 1].is_finite() {
        return Err(PlanError::Infeasible {
            s: 0.0,
            pose: pose_at(0.0),
            binding: "the speed underflows".to_string(),
            reason: "the duration is not finite",
        });
    }
    Ok(Plan {
        path: path.clone(),
        options: options.clone(),
        grid: grid.to_vec(),
        speed,
        acceleration: u,
        times,
        controllable: sets,
        speed_limit: (0..count)
            .map(|i| {
                let hi = polygons.x_range(i).1;
                if hi >= 0.5 * BIG {
                    f64::INFINITY
                } else {
                    hi.max(0.0).sqrt()
                }
            })
            .collect(),
        caps: Vec::new(),
        margins: Vec::new(),
    })
}

/// The tension-rate check on the grid (exact distribution at each grid point); lowers the caps
/// where a rate is exceeded. Returns whether it changed anything.
fn tighten_rates(
    robot: &Robot,
    plan: &mut Plan,
    limits: &[f64],
    caps: &mut [f64],
    sc: &mut Scratch,
) -> Result<bool, PlanError> {
    let (dof, n) = (robot.dof(), robot.n_cables());
    let count = plan.grid.len();
    let mut tensions = vec![0.0; count * n];
    let (mut v, mut a, mut w) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    for i in 0..count {
        let u = plan.acceleration[i.min(count - 2)];
        plan.path.evaluate(plan.grid[i], &mut sc.q, &mut sc.dq, &mut sc.ddq);
        let sd = plan.speed[i];
        for j in 0..dof {
            v[j] = sc.dq[j] * sd;
            a[j] = sc.dq[j] * u + sc.ddq[j] * sd * sd;
        }
        robot.required_wrench_mut(
            &sc.q,
            &v[..dof],
            &a[..dof],
            plan.options.external.as_deref(),
            &mut w[..dof],
        )?;
        robot.structure_matrix_mut(&sc.q, plan.options.model, &mut sc.data)?;
        let Data {
            structure,
            tension_workspace,
            ..
        } = &mut sc.data;
        distribute(
            structure,
            &w[..dof],
            robot.tension_min(),
            robot.tension_max(),
            Method::Exact,
            None,
            tension_workspace,
            &mut tensions[i * n..(i + 1) * n],
        )
        .map_err(CdprError::from)?;
    }
    let mut changed = false;
    for i in 0..count - 1 {
        let dt = plan.times[i + 1] - plan.times[i];
        let worst = (0..n)
            .map(|k| (tensions[(i + 1) * n + k] - tensions[i * n + k]).abs() / dt / limits[k])
            .fold(0.0, f64::max);
        if worst > 1.0 {
            changed = true;
            // ṡ² lower by at most 100× per round, so a large excess cannot cap a point to 0.
            let factor = (0.98 / (worst * worst)).max(1e-2);
            for p in [i, i + 1] {
                let x = plan.speed[p] * plan.speed[p];
                caps[p] = caps[p].min(x * factor);
            }
        }
    }
    Ok(changed)
}
