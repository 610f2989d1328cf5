//! `Plant`, `Winches`, `Encoders`, `TensionSensors` and `PlantState`: the plant from Python.

use numpy::PyArray1;
use pyo3::prelude::*;

use super::args::{floats, optional_vector, parse_model, read_only_vector, shape_text, slice, vector};
use super::results::{value_getters, vector_getters};
use super::robot::PyRobot;
use super::signals::{PyCommand, PyMeasurement};
use super::{to_py_err, InvalidInputError};
use crate::cables::CableKind;
use crate::plant::{Encoders, Plant, PlantSpec, PlantState, TensionSensors, DEFAULT_PLANT_RATE};
use crate::signals::{Command, DriveMode};
use crate::winches::{Winches, DEFAULT_COULOMB_SPEED};

/// A number for every cable (`scalar`) or one per cable.
#[derive(Clone, Debug, PartialEq)]
struct PerCable {
    values: Vec<f64>,
    scalar: bool,
}

impl PerCable {
    fn parse(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<PerCable> {
        let array = floats(argument, obj)?;
        match array.shape() {
            [] => Ok(PerCable {
                values: slice(&array).to_vec(),
                scalar: true,
            }),
            [_] => Ok(PerCable {
                values: slice(&array).to_vec(),
                scalar: false,
            }),
            shape => Err(InvalidInputError::new_err(format!(
                "{argument}: expected a number or a 1-D array (one per cable), got shape {}",
                shape_text(shape)
            ))),
        }
    }

    fn scalar(value: f64) -> PerCable {
        PerCable {
            values: vec![value],
            scalar: true,
        }
    }

    fn resolve(&self, argument: &str, n: usize) -> PyResult<Vec<f64>> {
        if self.scalar {
            Ok(vec![self.values[0]; n])
        } else if self.values.len() == n {
            Ok(self.values.clone())
        } else {
            Err(InvalidInputError::new_err(format!(
                "{argument}: expected one value per cable ({n}), got {}",
                self.values.len()
            )))
        }
    }

    fn to_py(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(if self.scalar {
            self.values[0].into_pyobject(py)?.into_any().unbind()
        } else {
            read_only_vector(py, &self.values).into_any().unbind()
        })
    }

    fn text(&self) -> String {
        if self.scalar {
            format!("{:?}", self.values[0]).replace("inf", "float('inf')")
        } else {
            format!("{:?}", self.values)
        }
    }
}

/// The winches.
#[pyclass(name = "Winches", module = "cdpr", frozen)]
pub struct PyWinches {
    radius: PerCable,
    inertia: PerCable,
    viscous: PerCable,
    coulomb: PerCable,
    coulomb_speed: PerCable,
    torque_limit: PerCable,
    kp: Option<PerCable>,
    kd: Option<PerCable>,
    kv: Option<PerCable>,
}

impl PyWinches {
    /// The core winches for `n` cables, checked.
    pub(crate) fn resolve(&self, n: usize) -> PyResult<Winches> {
        let gains = |name: &str, g: &Option<PerCable>| g.as_ref().map(|g| g.resolve(name, n)).transpose();
        let w = Winches {
            radius: self.radius.resolve("winches.radius", n)?,
            inertia: self.inertia.resolve("winches.inertia", n)?,
            viscous: self.viscous.resolve("winches.viscous", n)?,
            coulomb: self.coulomb.resolve("winches.coulomb", n)?,
            coulomb_speed: self.coulomb_speed.resolve("winches.coulomb_speed", n)?,
            torque_limit: self.torque_limit.resolve("winches.torque_limit", n)?,
            kp: gains("winches.kp", &self.kp)?,
            kd: gains("winches.kd", &self.kd)?,
            kv: gains("winches.kv", &self.kv)?,
        };
        w.check(n).map_err(to_py_err)?;
        Ok(w)
    }
}

#[pymethods]
impl PyWinches {
    #[new]
    #[pyo3(signature = (radius, inertia, *, viscous=None, coulomb=None, coulomb_speed=None, torque_limit=None, kp=None, kd=None, kv=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        radius: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
        viscous: Option<&Bound<'_, PyAny>>,
        coulomb: Option<&Bound<'_, PyAny>>,
        coulomb_speed: Option<&Bound<'_, PyAny>>,
        torque_limit: Option<&Bound<'_, PyAny>>,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        kv: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyWinches> {
        let or = |name: &str, obj: Option<&Bound<'_, PyAny>>, default: f64| match obj.filter(|o| !o.is_none()) {
            Some(o) => PerCable::parse(name, o),
            None => Ok(PerCable::scalar(default)),
        };
        let gain = |name: &str, obj: Option<&Bound<'_, PyAny>>| {
            obj.filter(|o| !o.is_none())
                .map(|o| PerCable::parse(name, o))
                .transpose()
        };
        let w = PyWinches {
            radius: PerCable::parse("radius", radius)?,
            inertia: PerCable::parse("inertia", inertia)?,
            viscous: or("viscous", viscous, 0.0)?,
            coulomb: or("coulomb", coulomb, 0.0)?,
            coulomb_speed: or("coulomb_speed", coulomb_speed, DEFAULT_COULOMB_SPEED)?,
            torque_limit: or("torque_limit", torque_limit, f64::INFINITY)?,
            kp: gain("kp", kp)?,
            kd: gain("kd", kd)?,
            kv: gain("kv", kv)?,
        };
        // The ranges, on the longest per-cable list given (or one cable).
        let n = [
            &w.radius,
            &w.inertia,
            &w.viscous,
            &w.coulomb,
            &w.coulomb_speed,
            &w.torque_limit,
        ]
        .into_iter()
        .chain([&w.kp, &w.kd, &w.kv].into_iter().flatten())
        .filter(|p| !p.scalar)
        .map(|p| p.values.len())
        .max()
        .unwrap_or(1);
        w.resolve(n)?;
        Ok(w)
    }

    fn __repr__(&self) -> String {
        let mut text = format!("Winches({}, {}", self.radius.text(), self.inertia.text());
        for (name, value, default) in [
            ("viscous", &self.viscous, 0.0),
            ("coulomb", &self.coulomb, 0.0),
            ("coulomb_speed", &self.coulomb_speed, DEFAULT_COULOMB_SPEED),
            ("torque_limit", &self.torque_limit, f64::INFINITY),
        ] {
            if *value != PerCable::scalar(default) {
                text += &format!(", {name}={}", value.text());
            }
        }
        for (name, gain) in [("kp", &self.kp), ("kd", &self.kd), ("kv", &self.kv)] {
            if let Some(g) = gain {
                text += &format!(", {name}={}", g.text());
            }
        }
        text + ")"
    }
}

/// `Winches`' getters: each a float (given as one) or an (n,) array; the `gains` None when not
/// given.
macro_rules! winch_getters {
    ([$($name:ident),*], gains: [$($gain:ident),*]) => {
        #[pymethods]
        impl PyWinches {
            $(#[getter]
            fn $name(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
                self.$name.to_py(py)
            })*
            $(#[getter]
            fn $gain(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
                self.$gain.as_ref().map(|g| g.to_py(py)).transpose()
            })*
        }
    };
}

winch_getters!([radius, inertia, viscous, coulomb, coulomb_speed, torque_limit], gains: [kp, kd, kv]);

/// Encoders on the winches.
#[pyclass(name = "Encoders", module = "cdpr", frozen)]
pub struct PyEncoders {
    core: Encoders,
}

#[pymethods]
impl PyEncoders {
    #[new]
    #[pyo3(signature = (counts_per_turn, *, noise=0.0))]
    fn new(
        #[pyo3(from_py_with = super::args::float_arg::counts_per_turn)] counts_per_turn: f64,
        #[pyo3(from_py_with = super::args::float_arg::noise)] noise: f64,
    ) -> PyResult<PyEncoders> {
        let core = Encoders { counts_per_turn, noise };
        core.check().map_err(to_py_err)?;
        Ok(PyEncoders { core })
    }
    fn __repr__(&self) -> String {
        format!("Encoders({:?}, noise={:?})", self.core.counts_per_turn, self.core.noise)
    }
}

value_getters!(PyEncoders, core: [counts_per_turn: f64, noise: f64]);
value_getters!(PyEncoders, core(): [
    /// The angle quantum 2π/counts_per_turn (rad).
    quantum: f64
]);

/// Load cells on the cables.
#[pyclass(name = "TensionSensors", module = "cdpr", frozen)]
pub struct PyTensionSensors {
    core: TensionSensors,
}

#[pymethods]
impl PyTensionSensors {
    #[new]
    #[pyo3(signature = (noise=0.0))]
    fn new(#[pyo3(from_py_with = super::args::float_arg::noise)] noise: f64) -> PyResult<PyTensionSensors> {
        let core = TensionSensors { noise };
        core.check().map_err(to_py_err)?;
        Ok(PyTensionSensors { core })
    }
    fn __repr__(&self) -> String {
        format!("TensionSensors({:?})", self.core.noise)
    }
}

value_getters!(PyTensionSensors, core: [noise: f64]);

/// A snapshot of the plant's state.
#[pyclass(name = "PlantState", module = "cdpr", frozen)]
pub struct PyPlantState {
    core: PlantState,
}

value_getters!(PyPlantState, core: [time: f64]);
vector_getters!(
    PyPlantState,
    core: [pose, velocity, angles, rates, unstrained_lengths, lengths, length_rates, tensions]
);

#[pymethods]
impl PyPlantState {
    #[getter]
    fn slack<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        super::args::read_only(PyArray1::from_slice(py, &self.core.slack))
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "PlantState(time={:?}, pose={}, tensions={})",
            self.core.time,
            self.pose(py).repr()?,
            self.tensions(py).repr()?
        ))
    }
}

/// The simulated real robot.
#[pyclass(name = "Plant", module = "cdpr")]
pub struct PyPlant {
    pub(crate) core: Plant,
    robot: Py<PyRobot>,
    winches: Option<Py<PyWinches>>,
    command: Command,
}

fn delay_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    super::args::count("delay", obj)
}

fn seed_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    super::args::count("seed", obj)
}

fn plant_rate_arg(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    super::args::float("plant_rate", obj)
}

fn parse_drive(name: &str) -> PyResult<DriveMode> {
    DriveMode::from_name(name).ok_or_else(|| {
        InvalidInputError::new_err(format!(
            "drive: expected 'tension', 'torque', 'position' or 'velocity', got {:?}",
            super::args::shorten(name)
        ))
    })
}

fn parse_plant_cable(name: &str) -> PyResult<CableKind> {
    match name {
        "rigid" => Ok(CableKind::Rigid),
        "elastic" => Ok(CableKind::Elastic),
        other => Err(InvalidInputError::new_err(format!(
            "cable: expected 'rigid' or 'elastic', got {:?}",
            super::args::shorten(other)
        ))),
    }
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (robot, *, model="point", cable="rigid", winches=None, drive="tension", encoders=None, tension_sensors=None, delay=0, plant_rate=DEFAULT_PLANT_RATE, seed=0))]
    #[pyo3(
        text_signature = "(robot, *, model='point', cable='rigid', winches=None, drive='tension', encoders=None, tension_sensors=None, delay=0, plant_rate=10000.0, seed=0)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &Bound<'_, PyRobot>,
        model: &str,
        cable: &str,
        winches: Option<&Bound<'_, PyWinches>>,
        drive: &str,
        encoders: Option<&Bound<'_, PyEncoders>>,
        tension_sensors: Option<&Bound<'_, PyTensionSensors>>,
        #[pyo3(from_py_with = delay_arg)] delay: usize,
        #[pyo3(from_py_with = plant_rate_arg)] plant_rate: f64,
        #[pyo3(from_py_with = seed_arg)] seed: usize,
    ) -> PyResult<PyPlant> {
        let core_robot = std::sync::Arc::clone(&robot.get().robot);
        let n = core_robot.n_cables();
        let spec = PlantSpec {
            model: parse_model(model)?,
            cable: parse_plant_cable(cable)?,
            winches: winches.map(|w| w.get().resolve(n)).transpose()?,
            drive: parse_drive(drive)?,
            encoders: encoders.map(|e| e.get().core),
            tension_sensors: tension_sensors.map(|t| t.get().core),
            delay,
            plant_rate,
            seed: seed as u64,
        };
        let drive = spec.drive;
        let core = Plant::new(core_robot, spec).map_err(to_py_err)?;
        Ok(PyPlant {
            core,
            robot: robot.clone().unbind(),
            winches: winches.map(|w| w.clone().unbind()),
            command: Command::new(drive, n),
        })
    }

    /// Resets the plant.
    #[pyo3(signature = (pose, velocity=None, *, angles=None))]
    fn reset(
        &mut self,
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        angles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (dof, n) = (self.core.dof(), self.core.n_cables());
        let pose = slice(&vector("pose", pose, dof)?).to_vec();
        let velocity = optional_vector("velocity", velocity, dof)?.map(|v| slice(&v).to_vec());
        let angles = optional_vector("angles", angles, n)?.map(|a| slice(&a).to_vec());
        self.core
            .reset(&pose, velocity.as_deref(), angles.as_deref())
            .map_err(to_py_err)
    }

    /// Advances the plant by one period.
    fn step(
        &mut self,
        py: Python<'_>,
        command: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = super::args::float_arg::dt)] dt: f64,
    ) -> PyResult<()> {
        let n = self.core.n_cables();
        if let Ok(c) = command.cast::<PyCommand>() {
            let c = c.get().core();
            if c.n_cables() != n {
                return Err(InvalidInputError::new_err(format!(
                    "command: expected {n} values (one per cable), got {}",
                    c.n_cables()
                )));
            }
            self.command.clone_from(c);
        } else {
            let values = vector("command", command, n)?;
            self.command.mode = self.core.spec().drive;
            self.command.values.copy_from_slice(slice(&values));
            self.command.feedforward.iter_mut().for_each(|v| *v = 0.0);
        }
        let (core, command) = (&mut self.core, &self.command);
        py.detach(|| core.step(command, dt)).map_err(to_py_err)
    }

    /// What the sensors read.
    fn measure(&mut self) -> PyResult<PyMeasurement> {
        let mut m = self.core.new_measurement();
        self.core.measure(&mut m).map_err(to_py_err)?;
        Ok(PyMeasurement::from_core(&m))
    }

    /// Sets the external wrench on the platform.
    fn set_external(&mut self, wrench: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let w = optional_vector("wrench", wrench, self.core.dof())?.map(|w| slice(&w).to_vec());
        self.core.set_external(w.as_deref()).map_err(to_py_err)
    }

    #[getter]
    fn state(&self) -> PyPlantState {
        PyPlantState {
            core: self.core.state().clone(),
        }
    }
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
        self.robot.clone_ref(py)
    }
    #[getter]
    fn winches(&self, py: Python<'_>) -> Option<Py<PyWinches>> {
        self.winches.as_ref().map(|w| w.clone_ref(py))
    }
    #[getter]
    fn model(&self) -> &'static str {
        self.core.spec().model.name()
    }
    #[getter]
    fn cable(&self) -> &'static str {
        self.core.spec().cable.name()
    }
    #[getter]
    fn drive(&self) -> &'static str {
        self.core.spec().drive.name()
    }
    #[getter]
    fn plant_rate(&self) -> f64 {
        self.core.plant_rate()
    }
    #[getter]
    fn delay(&self) -> usize {
        self.core.spec().delay
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.core.spec().seed
    }
    #[getter]
    fn stable_step(&self) -> f64 {
        self.core.stable_step()
    }
    #[getter]
    fn slack_events(&self) -> u64 {
        self.core.slack_events()
    }
    #[getter]
    fn n_cables(&self) -> usize {
        self.core.n_cables()
    }
    #[getter]
    fn dof(&self) -> usize {
        self.core.dof()
    }
    fn __repr__(&self) -> String {
        let spec = self.core.spec();
        format!(
            "Plant(<{}>, model={:?}, cable={:?}, drive={:?}, delay={}, plant_rate={:?}, seed={})",
            self.core.robot().name().unwrap_or("robot"),
            spec.model.name(),
            spec.cable.name(),
            spec.drive.name(),
            spec.delay,
            spec.plant_rate,
            spec.seed
        )
    }
}
