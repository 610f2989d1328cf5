//! Robot files: one description, one schema, in TOML or JSON (conventions, "Robot files").
//!
//! [`RobotFile`] is the file's content, key for key. Reading goes file → [`RobotFile`] →
//! [`RobotSpec`] → [`Robot::new`], so a file's values are checked by the same rules as every
//! other robot; writing goes [`Robot::description`] → [`RobotFile`] in its canonical form (every
//! per-cable value as a list, the inertia as a 3 × 3 matrix), and reading that back gives the
//! same robot, bit for bit.
//!
//! Keys (SI units, radians):
//! - `format` (required): the schema version, the integer [`FORMAT`].
//! - `motion` (required): `"2T"`, `"1R2T"`, `"3T"`, `"1R3T"` or `"3R3T"`.
//! - `frame_anchors`, `platform_anchors` (required): one point per cable, 2 numbers each for
//!   the planar motions, 3 for the spatial ones.
//! - `frame_pulleys`, `platform_pulleys`: tables with `kind` (`"fixed"` or `"swivel"`), `radius`,
//!   and `sense` (fixed: `"cw"` or `"ccw"`) or `axis` (swivel: 3 numbers); fixed platform
//!   pulleys may have `end_angle` (default −π/2). Each is one value for all cables or a list of
//!   one per cable. Default: none.
//! - `mass` (default 1), `inertia` (3 × 3 about the centre of mass, platform frame; for planar
//!   motions also a number, I_zz; default 0), `centre_of_mass` (2 or 3 numbers, platform frame;
//!   default 0), `gravity` (default 9.81).
//! - `tension_limits`: `[t_min, t_max]`, each a number or a list of one per cable; default
//!   `[0, inf]`. An unbounded t_max is `inf` in TOML and `null` in JSON (JSON has no infinity;
//!   the writer emits `null`); the string `"inf"` is also read, in both formats.
//! - `winch_radius` (default: none), `home` (dof numbers; default: none), `name` (a string).
//! - `cables`: a table with `axial_stiffness` (EA, newtons; `inf` for inextensible) and
//!   `linear_mass` (ρ, kg/m; default 0), each a number or a list of one per cable. Default:
//!   none (rigid, massless cables). `diameter` (m, default 0; interference only), `layer`
//!   (m, default 0; planar robots only: the z at which the cable runs, for the cable–cable
//!   check, so that crossed cables in different layers pass each other) and `damping`
//!   (η, N·s, default 0; the elastic plant's), too.
//! - `platform_body`: a table, `kind = "box"` with `size` and `centre` (and `rotation`), or
//!   `kind = "convex_hull"` with `points` (platform frame). Default: none.
//!
//! An unknown key is an error. Errors are [`CdprError::File`], naming the field by a dotted
//! path with indices, e.g. `frame_pulleys.radius[3]: must be finite and > 0, got -0.01`.

use std::fmt;
use std::marker::PhantomData;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::de::{self, Deserializer, IntoDeserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::error::{CdprError, Result};
use crate::model::Sense;
use crate::model::{FramePulleys, Motion, PlatformPulleys, Robot, RobotSpec};

pub use crate::model::FORMAT;

/// A robot file's content. Optional keys are `None` when absent and then take the defaults of
/// [`RobotSpec::point`] ([`RobotSpec::MASS`], [`RobotSpec::INERTIA`], [`RobotSpec::GRAVITY`], tension limits (0, inf), no pulleys,
/// no winch radius, no home).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    pub format: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub motion: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_of_mass: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension_limits: Option<TensionLimits>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winch_radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<Vec<f64>>,
    pub frame_anchors: Vec<Vec<f64>>,
    pub platform_anchors: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_pulleys: Option<PulleyTable>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_pulleys: Option<PulleyTable>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cables: Option<CablesTable>,
    /// The platform body: `kind = "box"` (size, centre, rotation) or `"convex_hull"` (points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_body: Option<crate::interference::files::ShapeTable>,
}

/// Cable properties: EA (N; `inf`, `null` in JSON, for inextensible) and ρ (kg/m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CablesTable {
    /// Default inf (inextensible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_stiffness: Option<PerCable<Limit>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_mass: Option<PerCable<f64>>,
    /// Cable diameter (m, default 0), for the interference checks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<PerCable<f64>>,
    /// Out-of-plane layer of a planar robot's cable (m, default 0), for the cable–cable check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layer: Option<PerCable<f64>>,
    /// Cable damping η (N·s, default 0), for the elastic plant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<PerCable<f64>>,
}

/// A pulley set: `kind` with `radius` and `sense` (fixed) or `axis` (swivel).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulleyTable {
    pub kind: PulleyKind,
    pub radius: PerCable<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sense: Option<PerCable<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vectors>,
    /// Fixed platform pulleys only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_angle: Option<PerCable<f64>>,
}

/// A pulley table's `kind`: "fixed" or "swivel".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PulleyKind {
    Fixed,
    Swivel,
}

/// One value for every cable, or a list of one per cable.
#[derive(Clone, Debug, PartialEq)]
pub enum PerCable<T> {
    All(T),
    Each(Vec<T>),
}

/// One vector for every cable, or a list of one per cable.
#[derive(Clone, Debug, PartialEq)]
pub enum Vectors {
    All(Vec<f64>),
    Each(Vec<Vec<f64>>),
}

/// A 3 × 3 inertia, or (planar motions) the number I_zz.
#[derive(Clone, Debug, PartialEq)]
pub enum Inertia {
    Scalar(f64),
    Matrix(Vec<Vec<f64>>),
}

/// `[t_min, t_max]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TensionLimits {
    pub min: PerCable<Limit>,
    pub max: PerCable<Limit>,
}

/// A tension limit: a number, or +inf written as `inf` (TOML), `null` (JSON) or `"inf"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit(pub f64);

// ---------------------------------------------------------------------------------------------
// Serialisation of the flexible values

impl<T: Serialize> Serialize for PerCable<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            PerCable::All(value) => value.serialize(serializer),
            PerCable::Each(values) => values.serialize(serializer),
        }
    }
}

impl Serialize for Vectors {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Vectors::All(value) => value.serialize(serializer),
            Vectors::Each(values) => values.serialize(serializer),
        }
    }
}

impl Serialize for Inertia {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Inertia::Scalar(value) => value.serialize(serializer),
            Inertia::Matrix(rows) => rows.serialize(serializer),
        }
    }
}

impl Serialize for TensionLimits {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        (&self.min, &self.max).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TensionLimits {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct LimitsVisitor;
        impl<'de> Visitor<'de> for LimitsVisitor {
            type Value = TensionLimits;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list [t_min, t_max]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<TensionLimits, A::Error> {
                let min = seq.next_element()?;
                let max = seq.next_element()?;
                let mut count = usize::from(min.is_some()) + usize::from(max.is_some());
                while seq.next_element::<de::IgnoredAny>()?.is_some() {
                    count += 1;
                }
                match (min, max) {
                    (Some(min), Some(max)) if count == 2 => Ok(TensionLimits { min, max }),
                    _ => Err(de::Error::custom(format!(
                        "wrong shape: expected [t_min, t_max], got {count} entries"
                    ))),
                }
            }
        }
        deserializer.deserialize_seq(LimitsVisitor)
    }
}

/// TOML writes inf as `inf`; serde_json writes every non-finite number as `null`.
impl Serialize for Limit {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_f64(self.0)
    }
}

impl<'de> Deserialize<'de> for Limit {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct LimitVisitor;
        impl<'de> Visitor<'de> for LimitVisitor {
            type Value = Limit;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, inf, 'inf' or null (no limit)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Limit, E> {
                Ok(Limit(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Limit, E> {
                Ok(Limit(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Limit, E> {
                Ok(Limit(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Limit, E> {
                match v {
                    "inf" | "+inf" => Ok(Limit(f64::INFINITY)),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_unit<E: de::Error>(self) -> std::result::Result<Limit, E> {
                Ok(Limit(f64::INFINITY))
            }
            fn visit_none<E: de::Error>(self) -> std::result::Result<Limit, E> {
                Ok(Limit(f64::INFINITY))
            }
        }
        deserializer.deserialize_any(LimitVisitor)
    }
}

/// Forwards a non-list value to T (so a number, a string or null reaches T's own visitor),
/// and a list to a list of T.
impl<'de, T: Deserialize<'de>> Deserialize<'de> for PerCable<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct PerCableVisitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for PerCableVisitor<T> {
            type Value = PerCable<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("one value for all cables or a list of one per cable")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerCable::All)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerCable::All)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerCable::All)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerCable::All)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerCable::All)
            }
            fn visit_unit<E: de::Error>(self) -> std::result::Result<Self::Value, E> {
                T::deserialize(().into_deserializer()).map(PerCable::All)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Self::Value, A::Error> {
                let mut values = Vec::new();
                while let Some(value) = seq.next_element()? {
                    values.push(value);
                }
                Ok(PerCable::Each(values))
            }
        }
        deserializer.deserialize_any(PerCableVisitor(PhantomData))
    }
}

/// A list element that is a number or a list of numbers.
enum NumberOrList {
    Number(f64),
    List(Vec<f64>),
}

impl<'de> Deserialize<'de> for NumberOrList {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct ElementVisitor;
        impl<'de> Visitor<'de> for ElementVisitor {
            type Value = NumberOrList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a list of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<NumberOrList, E> {
                Ok(NumberOrList::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<NumberOrList, E> {
                Ok(NumberOrList::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<NumberOrList, E> {
                Ok(NumberOrList::Number(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<NumberOrList, A::Error> {
                let mut values = Vec::new();
                while let Some(value) = seq.next_element()? {
                    values.push(value);
                }
                Ok(NumberOrList::List(values))
            }
        }
        deserializer.deserialize_any(ElementVisitor)
    }
}

/// Splits a list of numbers-or-lists into one vector or a list of vectors.
fn numbers_or_lists<E: de::Error>(elements: Vec<NumberOrList>) -> std::result::Result<Lists, E> {
    let numbers = elements.iter().all(|e| matches!(e, NumberOrList::Number(_)));
    let lists = elements.iter().all(|e| matches!(e, NumberOrList::List(_)));
    if numbers {
        Ok(Lists::Flat(
            elements
                .into_iter()
                .map(|e| match e {
                    NumberOrList::Number(v) => v,
                    NumberOrList::List(_) => unreachable!(),
                })
                .collect(),
        ))
    } else if lists {
        Ok(Lists::Nested(
            elements
                .into_iter()
                .map(|e| match e {
                    NumberOrList::List(v) => v,
                    NumberOrList::Number(_) => unreachable!(),
                })
                .collect(),
        ))
    } else {
        Err(E::custom("wrong type: a mix of numbers and lists"))
    }
}

enum Lists {
    Flat(Vec<f64>),
    Nested(Vec<Vec<f64>>),
}

impl<'de> Deserialize<'de> for Vectors {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        match numbers_or_lists(Vec::<NumberOrList>::deserialize(deserializer)?)? {
            Lists::Flat(v) => Ok(Vectors::All(v)),
            Lists::Nested(v) => Ok(Vectors::Each(v)),
        }
    }
}

impl<'de> Deserialize<'de> for Inertia {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct InertiaVisitor;
        impl<'de> Visitor<'de> for InertiaVisitor {
            type Value = Inertia;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a 3×3 matrix (3 rows of 3 numbers) or, for planar motions, the number I_zz")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Inertia, E> {
                Ok(Inertia::Scalar(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Inertia, E> {
                Ok(Inertia::Scalar(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Inertia, E> {
                Ok(Inertia::Scalar(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Inertia, A::Error> {
                let mut rows = Vec::new();
                while let Some(row) = seq.next_element()? {
                    rows.push(row);
                }
                Ok(Inertia::Matrix(rows))
            }
        }
        deserializer.deserialize_any(InertiaVisitor)
    }
}

// ---------------------------------------------------------------------------------------------
// RobotFile → RobotSpec

fn file_error(field: impl Into<String>, reason: impl Into<String>) -> CdprError {
    CdprError::File {
        file: None,
        field: field.into(),
        reason: reason.into(),
    }
}

/// Robot::new's errors, with their argument (and entry) as the field.
fn from_robot_error(error: CdprError) -> CdprError {
    match error {
        CdprError::InvalidArgument { argument, reason } => file_error(argument, reason),
        CdprError::WrongLength {
            argument,
            expected,
            got,
        } => file_error(argument, format!("expected length {expected}, got {got}")),
        CdprError::NonFinite { argument } => file_error(argument, "contains NaN or inf"),
        CdprError::InvalidEntry {
            argument,
            index,
            reason,
        } => file_error(format!("{argument}[{index}]"), reason),
        error @ CdprError::File { .. } => error,
        other => file_error("", other.to_string()),
    }
}

/// The per-cable fields that the file gives as one value for every cable.
fn scalar_fields(file: &RobotFile) -> Vec<&'static str> {
    let mut out = Vec::new();
    for (name, table) in [
        ("frame_pulleys.radius", &file.frame_pulleys),
        ("platform_pulleys.radius", &file.platform_pulleys),
    ] {
        if matches!(
            table,
            Some(PulleyTable {
                radius: PerCable::All(_),
                ..
            })
        ) {
            out.push(name);
        }
    }
    if matches!(
        file.platform_pulleys,
        Some(PulleyTable {
            end_angle: Some(PerCable::All(_)),
            ..
        })
    ) {
        out.push("platform_pulleys.end_angle");
    }
    out
}

/// `field[i]` becomes `field` when the file gave `field` as one value for every cable, so
/// the error names what the file holds.
fn without_scalar_index(error: CdprError, scalars: &[&str]) -> CdprError {
    match error {
        CdprError::File { file, field, reason } => {
            let field = match field.split_once('[') {
                Some((name, rest)) if scalars.contains(&name) && rest.ends_with(']') => name.to_string(),
                _ => field,
            };
            CdprError::File { file, field, reason }
        }
        other => other,
    }
}

fn shape(field: &str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(file_error(
            field,
            format!("expected {expected} numbers, got {}", values.len()),
        ))
    }
}

fn point(field: &str, values: &[f64], dim: usize) -> Result<Vector3<f64>> {
    shape(field, values, dim)?;
    let mut v = Vector3::zeros();
    v.as_mut_slice()[..dim].copy_from_slice(values);
    Ok(v)
}

fn points(field: &str, values: &[Vec<f64>], dim: usize) -> Result<Vec<Vector3<f64>>> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| point(&format!("{field}[{i}]"), v, dim))
        .collect()
}

impl<T: Clone> PerCable<T> {
    fn expand(&self, n: usize) -> Vec<T> {
        match self {
            PerCable::All(value) => vec![value.clone(); n],
            PerCable::Each(values) => values.clone(),
        }
    }
}

fn senses(field: &str, senses: &PerCable<String>, n: usize) -> Result<Vec<Sense>> {
    let parse = |field: String, s: &str| {
        Sense::from_name(s).ok_or_else(|| file_error(field, format!("expected 'cw' or 'ccw', got '{s}'")))
    };
    match senses {
        PerCable::All(s) => Ok(vec![parse(field.to_string(), s)?; n]),
        PerCable::Each(list) => list
            .iter()
            .enumerate()
            .map(|(i, s)| parse(format!("{field}[{i}]"), s))
            .collect(),
    }
}

fn axes(field: &str, axis: &Vectors, n: usize) -> Result<Vec<Vector3<f64>>> {
    match axis {
        Vectors::All(v) => Ok(vec![point(field, v, 3)?; n]),
        Vectors::Each(list) => points(field, list, 3),
    }
}

/// The keys of a pulley table that its kind (and place) does not have.
fn check_pulley_keys(prefix: &str, table: &PulleyTable, platform: bool) -> Result<()> {
    let fixed = table.kind == PulleyKind::Fixed;
    let unknown = |key: &str, why: &str| file_error(format!("{prefix}.{key}"), format!("unknown key: {why}"));
    let missing = |key: &str, why: &str| file_error(format!("{prefix}.{key}"), format!("missing key: {why}"));
    if fixed && table.axis.is_some() {
        return Err(unknown("axis", "fixed pulleys have a sense, not an axis"));
    }
    if !fixed && table.sense.is_some() {
        return Err(unknown("sense", "swivel pulleys have an axis, not a sense"));
    }
    if table.end_angle.is_some() && !(fixed && platform) {
        return Err(unknown("end_angle", "only fixed platform pulleys have an end_angle"));
    }
    if fixed && table.sense.is_none() {
        return Err(missing("sense", "fixed pulleys need a sense, 'cw' or 'ccw'"));
    }
    if !fixed && table.axis.is_none() {
        return Err(missing("axis", "swivel pulleys need an axis"));
    }
    Ok(())
}

fn frame_pulleys(table: &PulleyTable, n: usize) -> Result<FramePulleys> {
    const P: &str = "frame_pulleys";
    check_pulley_keys(P, table, false)?;
    let radius = table.radius.expand(n);
    Ok(match table.kind {
        PulleyKind::Fixed => FramePulleys::Fixed {
            radius,
            sense: senses("frame_pulleys.sense", table.sense.as_ref().expect("checked"), n)?,
        },
        PulleyKind::Swivel => FramePulleys::Swivel {
            radius,
            axis: axes("frame_pulleys.axis", table.axis.as_ref().expect("checked"), n)?,
        },
    })
}

fn platform_pulleys(table: &PulleyTable, n: usize) -> Result<PlatformPulleys> {
    const P: &str = "platform_pulleys";
    check_pulley_keys(P, table, true)?;
    let radius = table.radius.expand(n);
    Ok(match table.kind {
        PulleyKind::Fixed => PlatformPulleys::Fixed {
            radius,
            sense: senses("platform_pulleys.sense", table.sense.as_ref().expect("checked"), n)?,
            end_angle: table
                .end_angle
                .as_ref()
                .map_or_else(|| vec![-std::f64::consts::FRAC_PI_2; n], |a| a.expand(n)),
        },
        PulleyKind::Swivel => PlatformPulleys::Swivel {
            radius,
            axis: axes("platform_pulleys.axis", table.axis.as_ref().expect("checked"), n)?,
        },
    })
}

fn inertia(value: &Inertia, motion: Motion) -> Result<Matrix3<f64>> {
    match value {
        Inertia::Scalar(izz) if motion.is_planar() => Ok(Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, *izz))),
        Inertia::Scalar(_) => Err(file_error(
            "inertia",
            format!(
                "expected a 3×3 matrix (a number, I_zz, is for planar motions only; motion is '{}')",
                motion.name()
            ),
        )),
        Inertia::Matrix(rows) => {
            if rows.len() != 3 {
                return Err(file_error("inertia", format!("expected 3 rows, got {}", rows.len())));
            }
            let mut m = Matrix3::zeros();
            for (r, row) in rows.iter().enumerate() {
                shape(&format!("inertia[{r}]"), row, 3)?;
                for (c, &v) in row.iter().enumerate() {
                    m[(r, c)] = v;
                }
            }
            Ok(m)
        }
    }
}

impl RobotFile {
    /// The robot specification, before [`Robot::new`]'s checks of the values.
    pub fn to_spec(&self) -> Result<RobotSpec> {
        if self.format != FORMAT {
            return Err(file_error(
                "format",
                format!(
                    "unsupported schema version {}: this library reads format {FORMAT}",
                    self.format
                ),
            ));
        }
        let motion = Motion::from_name(&self.motion).ok_or_else(|| {
            let names: Vec<String> = Motion::ALL.iter().map(|m| format!("'{}'", m.name())).collect();
            file_error(
                "motion",
                format!("expected one of {}, got '{}'", names.join(", "), self.motion),
            )
        })?;
        let dim = motion.position_dim();
        let frame_anchors = points("frame_anchors", &self.frame_anchors, dim)?;
        let platform_anchors = points("platform_anchors", &self.platform_anchors, dim)?;
        let n = frame_anchors.len();
        let mut spec = RobotSpec::point(motion, frame_anchors, platform_anchors);
        spec.name = self.name.clone();
        if let Some(table) = &self.frame_pulleys {
            spec.frame_pulleys = Some(frame_pulleys(table, n)?);
        }
        if let Some(table) = &self.platform_pulleys {
            spec.platform_pulleys = Some(platform_pulleys(table, n)?);
        }
        if let Some(mass) = self.mass {
            spec.mass = mass;
        }
        if let Some(value) = &self.inertia {
            spec.inertia = inertia(value, motion)?;
        }
        if let Some(c) = &self.centre_of_mass {
            spec.centre_of_mass = point("centre_of_mass", c, dim)?;
        }
        if let Some(g) = self.gravity {
            spec.gravity = g;
        }
        if let Some(limits) = &self.tension_limits {
            spec.t_min = limits.min.expand(n).into_iter().map(|l| l.0).collect();
            spec.t_max = limits.max.expand(n).into_iter().map(|l| l.0).collect();
        }
        spec.winch_radius = self.winch_radius;
        spec.home = self.home.clone();
        if let Some(table) = &self.cables {
            let per_cable = |field: &str, len: usize| {
                if len == n {
                    Ok(())
                } else {
                    Err(file_error(
                        field,
                        format!("expected {n} values (one per cable), got {len}"),
                    ))
                }
            };
            let axial_stiffness: Vec<f64> = table.axial_stiffness.as_ref().map_or_else(
                || vec![f64::INFINITY; n],
                |ea| ea.expand(n).into_iter().map(|l| l.0).collect(),
            );
            per_cable("cables.axial_stiffness", axial_stiffness.len())?;
            let linear_mass = table.linear_mass.as_ref().map_or_else(|| vec![0.0; n], |m| m.expand(n));
            per_cable("cables.linear_mass", linear_mass.len())?;
            let diameter = table.diameter.as_ref().map_or_else(|| vec![0.0; n], |d| d.expand(n));
            per_cable("cables.diameter", diameter.len())?;
            let layer = table.layer.as_ref().map_or_else(|| vec![0.0; n], |z| z.expand(n));
            per_cable("cables.layer", layer.len())?;
            let damping = table.damping.as_ref().map_or_else(|| vec![0.0; n], |d| d.expand(n));
            per_cable("cables.damping", damping.len())?;
            spec.cables = Some(crate::cable_properties::Cables {
                axial_stiffness,
                linear_mass,
                diameter,
                layer,
                damping,
            });
        }
        if let Some(table) = &self.platform_body {
            spec.platform_body = Some(table.to_kind("platform_body", dim, None)?);
        }
        Ok(spec)
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing errors

/// Turns a deserialisation error (message and path) into the field and the reason.
fn data_error(path: &serde_path_to_error::Path, message: &str) -> CdprError {
    let parent = path.to_string();
    let parent = if parent == "." { String::new() } else { parent };
    let join = |key: &str| {
        if parent.is_empty() {
            key.to_string()
        } else {
            format!("{parent}.{key}")
        }
    };
    let quoted = |prefix: &str| {
        message
            .strip_prefix(prefix)
            .and_then(|rest| rest.split('`').next())
            .map(str::to_string)
    };
    if let Some(key) = quoted("missing field `") {
        return file_error(join(&key), "missing key");
    }
    if let Some(key) = quoted("unknown field `") {
        // The path already ends at the unknown key.
        let at_key = parent == key || parent.ends_with(&format!(".{key}"));
        return file_error(if at_key { parent.clone() } else { join(&key) }, "unknown key");
    }
    let reason = if message.starts_with("invalid type") || message.starts_with("invalid value") {
        format!("wrong type: {}", single_quoted(message))
    } else {
        message.to_string()
    };
    file_error(parent, reason)
}

/// serde's message with the string value it names in single quotes, as every other message
/// quotes (serde writes `string "x"`).
fn single_quoted(message: &str) -> String {
    for prefix in ["invalid type: string \"", "invalid value: string \""] {
        if let Some(rest) = message.strip_prefix(prefix) {
            if let Some(end) = rest.rfind("\", expected") {
                let head = &prefix[..prefix.len() - 1];
                return format!("{head}'{}'{}", &rest[..end], &rest[end + 1..]);
            }
        }
    }
    message.to_string()
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn parse_toml(text: &str) -> Result<RobotFile> {
    let syntax = |e: toml::de::Error| {
        let position = e.span().map_or(String::new(), |span| {
            let (line, column) = line_column(text, span.start);
            format!(" at line {line}, column {column}")
        });
        file_error("", format!("TOML syntax error{position}: {}", e.message().trim()))
    };
    let deserializer = toml::Deserializer::parse(text).map_err(syntax)?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| data_error(e.path(), e.inner().message().trim()))
}

fn parse_json(text: &str) -> Result<RobotFile> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let strip = |e: &serde_json::Error| {
        let message = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        message.strip_suffix(&suffix).unwrap_or(&message).to_string()
    };
    let syntax = |e: &serde_json::Error| {
        file_error(
            "",
            format!(
                "JSON syntax error at line {}, column {}: {}",
                e.line(),
                e.column(),
                strip(e)
            ),
        )
    };
    let file: RobotFile = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        if e.inner().is_data() {
            data_error(e.path(), &strip(e.inner()))
        } else {
            syntax(e.inner())
        }
    })?;
    deserializer.end().map_err(|e| syntax(&e))?;
    Ok(file)
}

fn with_file(error: CdprError, path: &Path) -> CdprError {
    match error {
        CdprError::File { field, reason, .. } => CdprError::File {
            file: Some(path.display().to_string()),
            field,
            reason,
        },
        other => other,
    }
}

#[derive(Clone, Copy)]
enum Format {
    Toml,
    Json,
}

/// The format of a robot file, by its extension in any case (`.toml`, `.TOML`, `.Json`).
fn format_of(path: &Path) -> Result<Format> {
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("toml") => Ok(Format::Toml),
        Some("json") => Ok(Format::Json),
        _ => Err(CdprError::File {
            file: Some(path.display().to_string()),
            field: String::new(),
            reason: "unknown file type: expected a .toml or .json extension".to_string(),
        }),
    }
}

// ---------------------------------------------------------------------------------------------
// Robot ↔ RobotFile

fn list(v: &Vector3<f64>, dim: usize) -> Vec<f64> {
    v.as_slice()[..dim].to_vec()
}

fn sense_names(senses: &[Sense]) -> PerCable<String> {
    PerCable::Each(senses.iter().map(|s| s.name().to_string()).collect())
}

fn axis_lists(axes: &[Vector3<f64>]) -> Vectors {
    Vectors::Each(axes.iter().map(|a| list(a, 3)).collect())
}

/// Puts every innermost JSON list (numbers and literals only: no list, object or string
/// inside) on one line. Strings are skipped, so only layout changes.
fn collapse_number_lists(pretty: &str) -> String {
    let bytes = pretty.as_bytes();
    let mut out = String::with_capacity(pretty.len());
    let (mut i, mut copied) = (0, 0);
    let mut in_string = false;
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            match b {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
        } else if b == b'"' {
            in_string = true;
        } else if b == b'[' {
            let end = bytes[i + 1..]
                .iter()
                .position(|c| matches!(c, b'[' | b'{' | b'"' | b']'))
                .map(|k| i + 1 + k);
            if let Some(end) = end.filter(|&end| bytes[end] == b']') {
                out.push_str(&pretty[copied..=i]);
                let items: Vec<&str> = pretty[i + 1..end].split(',').map(str::trim).collect();
                out.push_str(&items.join(", "));
                copied = end;
                i = end;
                continue;
            }
        }
        i += 1;
    }
    out.push_str(&pretty[copied..]);
    out
}

impl Robot {
    /// The robot from a description: [`RobotFile::to_spec`], then [`Robot::new`]. Errors are
    /// [`CdprError::File`] (without a file name).
    pub fn from_description(file: RobotFile) -> Result<Robot> {
        let scalars = scalar_fields(&file);
        Robot::new(file.to_spec()?).map_err(|e| without_scalar_index(from_robot_error(e), &scalars))
    }

    /// The canonical description: every key written, per-cable values as lists, the inertia as
    /// a 3 × 3 matrix; `name`, `winch_radius`, `home` and the pulleys only when present.
    pub fn description(&self) -> RobotFile {
        let spec = self.spec();
        let dim = spec.motion.position_dim();
        let points = |v: &[Vector3<f64>]| v.iter().map(|p| list(p, dim)).collect();
        let frame_pulleys = spec.frame_pulleys.as_ref().map(|p| match p {
            FramePulleys::Fixed { radius, sense } => PulleyTable {
                kind: PulleyKind::Fixed,
                radius: PerCable::Each(radius.clone()),
                sense: Some(sense_names(sense)),
                axis: None,
                end_angle: None,
            },
            FramePulleys::Swivel { radius, axis } => PulleyTable {
                kind: PulleyKind::Swivel,
                radius: PerCable::Each(radius.clone()),
                sense: None,
                axis: Some(axis_lists(axis)),
                end_angle: None,
            },
        });
        let platform_pulleys = spec.platform_pulleys.as_ref().map(|p| match p {
            PlatformPulleys::Fixed {
                radius,
                sense,
                end_angle,
            } => PulleyTable {
                kind: PulleyKind::Fixed,
                radius: PerCable::Each(radius.clone()),
                sense: Some(sense_names(sense)),
                axis: None,
                end_angle: Some(PerCable::Each(end_angle.clone())),
            },
            PlatformPulleys::Swivel { radius, axis } => PulleyTable {
                kind: PulleyKind::Swivel,
                radius: PerCable::Each(radius.clone()),
                sense: None,
                axis: Some(axis_lists(axis)),
                end_angle: None,
            },
        });
        let limits = |v: &[f64]| PerCable::Each(v.iter().map(|&t| Limit(t)).collect());
        RobotFile {
            format: FORMAT,
            name: spec.name.clone(),
            motion: spec.motion.name().to_string(),
            mass: Some(spec.mass),
            inertia: Some(Inertia::Matrix(
                (0..3).map(|r| (0..3).map(|c| spec.inertia[(r, c)]).collect()).collect(),
            )),
            centre_of_mass: Some(list(&spec.centre_of_mass, dim)),
            gravity: Some(spec.gravity),
            tension_limits: Some(TensionLimits {
                min: limits(&spec.t_min),
                max: limits(&spec.t_max),
            }),
            winch_radius: spec.winch_radius,
            home: spec.home.clone(),
            frame_anchors: points(&spec.frame_anchors),
            platform_anchors: points(&spec.platform_anchors),
            frame_pulleys,
            platform_pulleys,
            cables: spec.cables.as_ref().map(|c| CablesTable {
                axial_stiffness: Some(PerCable::Each(c.axial_stiffness.iter().map(|&v| Limit(v)).collect())),
                linear_mass: Some(PerCable::Each(c.linear_mass.clone())),
                diameter: c
                    .diameter
                    .iter()
                    .any(|&d| d != 0.0)
                    .then(|| PerCable::Each(c.diameter.clone())),
                layer: c
                    .layer
                    .iter()
                    .any(|&z| z != 0.0)
                    .then(|| PerCable::Each(c.layer.clone())),
                damping: c
                    .damping
                    .iter()
                    .any(|&d| d != 0.0)
                    .then(|| PerCable::Each(c.damping.clone())),
            }),
            platform_body: spec
                .platform_body
                .as_ref()
                .map(|b| crate::interference::files::ShapeTable::from_kind(b, dim)),
        }
    }

    /// Reads a robot from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Robot> {
        Robot::from_description(parse_toml(text)?)
    }

    /// Reads a robot from JSON text (the TOML schema; an unbounded t_max is `null` or `"inf"`).
    pub fn from_json_str(text: &str) -> Result<Robot> {
        Robot::from_description(parse_json(text)?)
    }

    /// The canonical description as TOML: one key a line, a list of vectors one vector a line.
    pub fn to_toml_string(&self) -> String {
        let compact = toml::to_string(&self.description()).expect("a robot description serialises to TOML");
        let mut text = String::with_capacity(compact.len() + 256);
        for line in compact.lines() {
            match line.split_once(" = [[") {
                // The schema's nested lists hold only numbers, so "], [" separates rows.
                Some((key, rest))
                    if rest.ends_with("]]") && key.bytes().all(|c| c.is_ascii_alphanumeric() || c == b'_') =>
                {
                    text.push_str(key);
                    text.push_str(" = [\n");
                    for row in rest[..rest.len() - 2].split("], [") {
                        text.push_str("    [");
                        text.push_str(row);
                        text.push_str("],\n");
                    }
                    text.push_str("]\n");
                }
                _ => {
                    text.push_str(line);
                    text.push('\n');
                }
            }
        }
        text
    }

    /// The canonical description as JSON (an unbounded t_max is `null`), a list of numbers on
    /// one line.
    pub fn to_json_string(&self) -> String {
        let pretty = serde_json::to_string_pretty(&self.description()).expect("a robot description serialises to JSON");
        let mut text = collapse_number_lists(&pretty);
        text.push('\n');
        text
    }

    /// Reads a robot file, TOML or JSON by its extension (`.toml`, `.json`; others are an error).
    /// Errors name the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let format = format_of(path)?;
        let text = std::fs::read_to_string(path).map_err(|e| CdprError::File {
            file: Some(path.display().to_string()),
            field: String::new(),
            reason: format!("cannot read: {e}"),
        })?;
        match format {
            Format::Toml => Robot::from_toml_str(&text),
            Format::Json => Robot::from_json_str(&text),
        }
        .map_err(|e| with_file(e, path))
    }

    /// [`Robot::from_file`] for the `text` already read from `path` (its extension gives the format).
    pub fn from_file_text(path: impl AsRef<Path>, text: &str) -> Result<Robot> {
        let path = path.as_ref();
        match format_of(path)? {
            Format::Toml => Robot::from_toml_str(text),
            Format::Json => Robot::from_json_str(text),
        }
        .map_err(|e| with_file(e, path))
    }

    /// The text that [`Robot::to_file`] writes to `path` (TOML or JSON by its extension).
    pub fn to_file_text(&self, path: impl AsRef<Path>) -> Result<String> {
        Ok(match format_of(path.as_ref())? {
            Format::Toml => self.to_toml_string(),
            Format::Json => self.to_json_string(),
        })
    }

    /// Writes the canonical description, TOML or JSON by the extension of `path`.
    pub fn to_file(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = match format_of(path)? {
            Format::Toml => self.to_toml_string(),
            Format::Json => self.to_json_string(),
        };
        std::fs::write(path, text).map_err(|e| CdprError::File {
            file: Some(path.display().to_string()),
            field: String::new(),
            reason: format!("cannot write: {e}"),
        })
    }
}

#[cfg(test)]
mod tests;
