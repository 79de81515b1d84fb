//! `VehicleParams` (fixed vehicle data and the empty vehicle, the CLI TOML's `[vehicle]`) and
//! `Settings` (the estimator's `VehicleSettings`).

use crate::error::{BindError, BindResult};
use dekf_cli::config::{ConfigFile, InertialSection, VehicleSection, LOAD_TRANSFER_ITERATIONS_MAX};
use dekf_core::filter::{
    Coupling, ParamInnovation, ParamJacobian, StepLinearization, VehicleSettings,
};
use dekf_core::tire::SlipMode;
use dekf_core::vehicle::state::{NP, NX};
use dekf_core::vehicle::{Inertial, Integrator};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::path::PathBuf;

/// Fixed vehicle data and the empty vehicle, SI units, with the names of the `[vehicle]` and
/// `[vehicle.empty]` keys of the dekf vehicle configuration (TOML). Defaults: the thesis van.
#[pyclass(module = "dekf._dekf", name = "VehicleParams", from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyVehicleParams {
    /// Wheelbase [m].
    #[pyo3(get, set)]
    pub wheelbase: f64,
    /// Front track [m].
    #[pyo3(get, set)]
    pub track_front: f64,
    /// Rear track [m].
    #[pyo3(get, set)]
    pub track_rear: f64,
    /// Wheel radius [m] (also the height of the axle plane).
    #[pyo3(get, set)]
    pub wheel_radius: f64,
    /// Unsprung mass [kg].
    #[pyo3(get, set)]
    pub unsprung_mass: f64,
    /// Total roll stiffness [N m/rad].
    #[pyo3(get, set)]
    pub roll_stiffness: f64,
    /// Total roll damping [N m s/rad].
    #[pyo3(get, set)]
    pub roll_damping: f64,
    /// Steering ratio (steering-wheel angle / road-wheel angle) [-].
    #[pyo3(get, set)]
    pub steering_ratio: f64,
    /// Pitch stiffness about the axle plane [N m/rad] (`float("inf")`: no pitch).
    #[pyo3(get, set)]
    pub pitch_stiffness: f64,
    /// Front axle's share of the roll stiffness and roll damping [-], in [0, 1].
    #[pyo3(get, set)]
    pub front_roll_share: f64,
    /// Spin inertia of each wheel about its axle [kg m^2] (used with the wheel torques).
    #[pyo3(get, set)]
    pub wheel_inertia: f64,
    /// Rolling resistance coefficient at rest [-] (used with the wheel torques).
    #[pyo3(get, set)]
    pub rolling_resistance: f64,
    /// Time constant of the steering system [s]: the road wheels follow the steering-wheel
    /// angle over the ratio through a first-order lag (0: none).
    #[pyo3(get, set)]
    pub steering_lag: f64,
    /// Fixed-point iterations of the load-transfer loop, 0 to 8 (Python: the property of the
    /// same name, whose setter checks the range).
    pub load_transfer_iterations: u8,
    /// Where the IMU is bolted to the body, `[x, y, z]` [m]: forward of the front axle
    /// (negative: behind), left of the centre line, above the axle plane; `None`: at the CoG
    /// wherever the load puts it (the `[vehicle]` key `imu_position`).
    #[pyo3(get, set)]
    pub imu_position: Option<[f64; 3]>,
    /// How the IMU's axes are turned on the body, `[roll, pitch, yaw]` [rad] (yaw about z
    /// first, then pitch about the new y, then roll about the new x); `None`: the body's axes
    /// (the `[vehicle]` key `imu_rotation`). The replay and `read_log` take the IMU's samples
    /// into the body's axes with it; the model reads body axes.
    #[pyo3(get, set)]
    pub imu_rotation: Option<[f64; 3]>,
    /// Empty-vehicle mass [kg].
    #[pyo3(get, set)]
    pub mass: f64,
    /// Empty-vehicle CoG behind the front axle [m].
    #[pyo3(get, set)]
    pub b: f64,
    /// Empty-vehicle CoG above the axle plane [m].
    #[pyo3(get, set)]
    pub hs: f64,
    /// Empty-vehicle yaw inertia about the CoG [kg m^2].
    #[pyo3(get, set)]
    pub iz: f64,
    /// Empty-vehicle roll inertia about the CoG [kg m^2].
    #[pyo3(get, set)]
    pub ix: f64,
}

const VEHICLE_KEYS: [&str; 21] = [
    "wheelbase",
    "track_front",
    "track_rear",
    "wheel_radius",
    "unsprung_mass",
    "roll_stiffness",
    "roll_damping",
    "steering_ratio",
    "pitch_stiffness",
    "front_roll_share",
    "wheel_inertia",
    "rolling_resistance",
    "steering_lag",
    "load_transfer_iterations",
    "imu_position",
    "imu_rotation",
    "mass",
    "b",
    "hs",
    "iz",
    "ix",
];

impl PyVehicleParams {
    fn from_section(v: &VehicleSection) -> Self {
        // The section's optional keys with the core's defaults filled in.
        let core = v.vehicle_params();
        Self {
            wheelbase: v.wheelbase,
            track_front: v.track_front,
            track_rear: v.track_rear,
            wheel_radius: v.wheel_radius,
            unsprung_mass: v.unsprung_mass,
            roll_stiffness: v.roll_stiffness,
            roll_damping: v.roll_damping,
            steering_ratio: v.steering_ratio,
            pitch_stiffness: core.pitch_stiffness,
            front_roll_share: core.front_roll_share,
            wheel_inertia: core.wheel_inertia,
            rolling_resistance: core.rolling_resistance,
            steering_lag: core.steering_lag,
            load_transfer_iterations: core.load_transfer_iterations,
            imu_position: v.imu_position,
            imu_rotation: v.imu_rotation,
            mass: v.empty.mass,
            b: v.empty.b,
            hs: v.empty.hs,
            iz: v.empty.iz,
            ix: v.empty.ix,
        }
    }

    fn section(&self) -> VehicleSection {
        VehicleSection {
            wheelbase: self.wheelbase,
            track_front: self.track_front,
            track_rear: self.track_rear,
            wheel_radius: self.wheel_radius,
            unsprung_mass: self.unsprung_mass,
            roll_stiffness: self.roll_stiffness,
            roll_damping: self.roll_damping,
            steering_ratio: self.steering_ratio,
            pitch_stiffness: Some(self.pitch_stiffness),
            front_roll_share: Some(self.front_roll_share),
            wheel_inertia: Some(self.wheel_inertia),
            rolling_resistance: Some(self.rolling_resistance),
            steering_lag: Some(self.steering_lag),
            load_transfer_iterations: Some(i64::from(self.load_transfer_iterations)),
            imu_position: self.imu_position,
            imu_rotation: self.imu_rotation,
            empty: InertialSection {
                mass: self.mass,
                b: self.b,
                hs: self.hs,
                iz: self.iz,
                ix: self.ix,
            },
        }
    }

    /// The `[vehicle]` section of a loaded configuration.
    pub fn from_config(cfg: &dekf_cli::config::Config) -> Self {
        Self::from_section(&cfg.file.vehicle)
    }

    /// The thesis van.
    pub fn thesis() -> Self {
        Self::from_section(&ConfigFile::default_van().vehicle)
    }

    /// The core's fixed data (estimator-only fields at their defaults), mapped as
    /// `dekf replay --vehicle` maps the TOML section.
    pub fn core(&self) -> dekf_core::vehicle::VehicleParams<f64> {
        self.section().vehicle_params()
    }

    /// The empty vehicle.
    pub fn empty(&self) -> Inertial<f64> {
        Inertial { mass: self.mass, b: self.b, hs: self.hs, iz: self.iz, ix: self.ix }
    }

    /// The core's physical checks.
    pub fn check(&self) -> BindResult<()> {
        let v = self.core();
        v.validate()?;
        self.empty().validate(&v)?;
        if let Some(a) = self.imu_rotation {
            dekf_core::vehicle::ImuRotation::from_array(a).validate()?;
        }
        Ok(())
    }

    fn values(&self) -> [Value; 21] {
        let r = Value::Real;
        [
            r(self.wheelbase),
            r(self.track_front),
            r(self.track_rear),
            r(self.wheel_radius),
            r(self.unsprung_mass),
            r(self.roll_stiffness),
            r(self.roll_damping),
            r(self.steering_ratio),
            r(self.pitch_stiffness),
            r(self.front_roll_share),
            r(self.wheel_inertia),
            r(self.rolling_resistance),
            r(self.steering_lag),
            Value::Count(self.load_transfer_iterations),
            Value::Position(self.imu_position),
            Value::Position(self.imu_rotation),
            r(self.mass),
            r(self.b),
            r(self.hs),
            r(self.iz),
            r(self.ix),
        ]
    }
}

/// A field of [`PyVehicleParams`]: the vehicle data are floats, the iteration count an int,
/// the IMU position three floats or None.
#[derive(Clone, Copy, Debug)]
enum Value {
    Real(f64),
    Count(u8),
    Position(Option<[f64; 3]>),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Count(n) => write!(f, "{n}"),
            Value::Position(None) => write!(f, "None"),
            Value::Position(Some(p)) => write!(f, "{p:?}"),
        }
    }
}

/// `load_transfer_iterations` checked: an integer from 0 to 8 (ValueError otherwise).
fn check_load_transfer_iterations(n: i64) -> BindResult<u8> {
    let max = LOAD_TRANSFER_ITERATIONS_MAX;
    u8::try_from(n).ok().filter(|n| *n <= max).ok_or_else(|| {
        BindError::Value(format!(
            "load_transfer_iterations = {n}: must be an integer from 0 to {max}"
        ))
    })
}

#[pymethods]
impl PyVehicleParams {
    /// Every argument defaults to the thesis van (`None`: the default).
    #[new]
    #[pyo3(signature = (*, wheelbase=None, track_front=None, track_rear=None, wheel_radius=None,
        unsprung_mass=None, roll_stiffness=None, roll_damping=None, steering_ratio=None,
        pitch_stiffness=None, front_roll_share=None, wheel_inertia=None, rolling_resistance=None,
        steering_lag=None, load_transfer_iterations=None, imu_position=None, imu_rotation=None,
        mass=None, b=None, hs=None, iz=None, ix=None))]
    fn new(
        wheelbase: Option<f64>,
        track_front: Option<f64>,
        track_rear: Option<f64>,
        wheel_radius: Option<f64>,
        unsprung_mass: Option<f64>,
        roll_stiffness: Option<f64>,
        roll_damping: Option<f64>,
        steering_ratio: Option<f64>,
        pitch_stiffness: Option<f64>,
        front_roll_share: Option<f64>,
        wheel_inertia: Option<f64>,
        rolling_resistance: Option<f64>,
        steering_lag: Option<f64>,
        load_transfer_iterations: Option<i64>,
        imu_position: Option<[f64; 3]>,
        imu_rotation: Option<[f64; 3]>,
        mass: Option<f64>,
        b: Option<f64>,
        hs: Option<f64>,
        iz: Option<f64>,
        ix: Option<f64>,
    ) -> PyResult<Self> {
        let d = Self::thesis();
        let p = Self {
            wheelbase: wheelbase.unwrap_or(d.wheelbase),
            track_front: track_front.unwrap_or(d.track_front),
            track_rear: track_rear.unwrap_or(d.track_rear),
            wheel_radius: wheel_radius.unwrap_or(d.wheel_radius),
            unsprung_mass: unsprung_mass.unwrap_or(d.unsprung_mass),
            roll_stiffness: roll_stiffness.unwrap_or(d.roll_stiffness),
            roll_damping: roll_damping.unwrap_or(d.roll_damping),
            steering_ratio: steering_ratio.unwrap_or(d.steering_ratio),
            pitch_stiffness: pitch_stiffness.unwrap_or(d.pitch_stiffness),
            front_roll_share: front_roll_share.unwrap_or(d.front_roll_share),
            wheel_inertia: wheel_inertia.unwrap_or(d.wheel_inertia),
            rolling_resistance: rolling_resistance.unwrap_or(d.rolling_resistance),
            steering_lag: steering_lag.unwrap_or(d.steering_lag),
            load_transfer_iterations: match load_transfer_iterations {
                None => d.load_transfer_iterations,
                Some(n) => check_load_transfer_iterations(n)?,
            },
            imu_position,
            imu_rotation,
            mass: mass.unwrap_or(d.mass),
            b: b.unwrap_or(d.b),
            hs: hs.unwrap_or(d.hs),
            iz: iz.unwrap_or(d.iz),
            ix: ix.unwrap_or(d.ix),
        };
        p.check()?;
        Ok(p)
    }

    /// The fields as a dict (SI).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in VEHICLE_KEYS.iter().zip(self.values()) {
            match v {
                Value::Real(x) => d.set_item(k, x)?,
                Value::Count(n) => d.set_item(k, n)?,
                Value::Position(p) => d.set_item(k, p)?,
            }
        }
        Ok(d)
    }

    /// From a dict with (a subset of) the keys of `to_dict()`; unknown keys are a TypeError.
    #[classmethod]
    fn from_dict<'py>(
        cls: &Bound<'py, PyType>,
        d: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyAny>> {
        cls.call((), Some(d))
    }

    /// Reads the `[vehicle]` section of a dekf vehicle configuration file (TOML, as
    /// `dekf config` prints it), checked as `dekf replay --vehicle` checks it.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let cfg = dekf_cli::config::load(Some(&path), None).map_err(BindError::Config)?;
        Ok(Self::from_section(&cfg.file.vehicle))
    }

    /// A vehicle configuration (TOML) with this `[vehicle]` section, readable by
    /// `from_toml` and by `dekf replay --vehicle`.
    fn to_toml(&self) -> PyResult<String> {
        let file = ConfigFile {
            vehicle: self.section(),
            initial: None,
            tire: None,
            filter: None,
            topics: None,
            latency: None,
        };
        toml::to_string(&file)
            .map_err(|e| BindError::Config(anyhow::anyhow!("cannot write TOML: {e}")).into())
    }

    /// Fixed-point iterations of the load-transfer loop `Fz(ax, ay)`, 0 to 8 (0: the
    /// kinematic guess only; default 2): more give more accurate tyre loads in fast
    /// transients, each costs one more evaluation of the four tyres' forces. Setting a value
    /// outside 0..=8 raises ValueError.
    #[getter(load_transfer_iterations)]
    fn get_load_transfer_iterations(&self) -> u8 {
        self.load_transfer_iterations
    }

    #[setter(load_transfer_iterations)]
    fn set_load_transfer_iterations(&mut self, n: i64) -> PyResult<()> {
        self.load_transfer_iterations = check_load_transfer_iterations(n)?;
        Ok(())
    }

    /// Raises InvalidParameterError when a value is outside its physical range.
    fn validate(&self) -> PyResult<()> {
        Ok(self.check()?)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<PyRef<'_, Self>>().map(|o| *o == *self).unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let parts: Vec<String> =
            VEHICLE_KEYS.iter().zip(self.values()).map(|(k, v)| format!("{k}={v}")).collect();
        format!("VehicleParams({})", parts.join(", "))
    }
}

/// Estimator settings (`VehicleSettings`), SI units. Defaults: the thesis van's.
#[pyclass(module = "dekf._dekf", name = "Settings", from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct PySettings {
    /// `"parallel-axis"` (estimate mass, b, hs; derive iz, ix) or `"independent"`.
    #[pyo3(get, set)]
    pub coupling: String,
    /// Yaw-rate measurement standard deviation [rad/s].
    #[pyo3(get, set)]
    pub yaw_rate_std: f64,
    /// Lateral specific-force standard deviation [m/s^2].
    #[pyo3(get, set)]
    pub ay_std: f64,
    /// Roll-rate standard deviation [rad/s].
    #[pyo3(get, set)]
    pub roll_rate_std: f64,
    /// Longitudinal acceleration standard deviation [m/s^2].
    #[pyo3(get, set)]
    pub ax_std: f64,
    /// Wheel-speed sensor noise [rad/s], carried into R and Q by the model (0: off).
    #[pyo3(get, set)]
    pub wheel_speed_std: f64,
    /// Steering-wheel angle sensor noise [rad at the steering wheel] (0: off).
    #[pyo3(get, set)]
    pub steering_std: f64,
    /// Per-component chi-square gate (`float("inf")` disables it).
    #[pyo3(get, set)]
    pub gate: f64,
    /// Consecutive rejections after which a component is fused regardless (0: no limit).
    #[pyo3(get, set)]
    pub gate_max_consecutive: u32,
    /// `"recurrent"` or `"one-step"`.
    #[pyo3(get, set)]
    pub param_jacobian: String,
    /// `"with-state-covariance"` or `"measurement-noise"`.
    #[pyo3(get, set)]
    pub param_innovation: String,
    /// Scale of R in the parameter filter.
    #[pyo3(get, set)]
    pub param_r_scale: f64,
    /// Start with the parameter filter frozen (the state filter alone).
    #[pyo3(get, set)]
    pub freeze: bool,
    /// Automatic freeze: relative standard deviations `[mass, b, hs, iz, ix]`, or None.
    #[pyo3(get, set)]
    pub freeze_rel_std: Option<[f64; NP]>,
    /// Steps the automatic-freeze criterion must hold.
    #[pyo3(get, set)]
    pub freeze_hold_steps: u32,
    /// Prior standard deviation of each accelerometer bias `(ax, ay)` [m/s^2]; 0: the biases
    /// are not estimated.
    #[pyo3(get, set)]
    pub accel_bias_std: f64,
    /// Random walk of each accelerometer bias [m/s^2 per sqrt(s)].
    #[pyo3(get, set)]
    pub accel_bias_walk: f64,
    /// Whether `run(torques=)` / `step(torques=)` use the wheel torques for the `ax`
    /// measurement (the core's `DriveTorque`, its defaults).
    #[pyo3(get, set)]
    pub drive_torque: bool,
    /// Whether the state filter considers the parameters' uncertainty (the core's
    /// `consider_params`).
    #[pyo3(get, set)]
    pub consider_params: bool,
    /// Whether the `ax` channel informs the parameters also when the tyres' slip forces give
    /// it (no usable torques; the core's `slip_ax_params`).
    #[pyo3(get, set)]
    pub slip_ax_params: bool,
    /// Whether the filter estimates the front axle's roll-stiffness share, starting from
    /// `VehicleParams.front_roll_share` (the core's `roll_share`; on by default).
    #[pyo3(get, set)]
    pub roll_share: bool,
    /// Prior standard deviation of the roll-stiffness share [-], > 0; used with `roll_share`.
    #[pyo3(get, set)]
    pub roll_share_std: f64,
    /// Whether the filter estimates a scale on the wheels' rolling radius (the core's
    /// `rolling_radius`; off by default): for tyres whose radius is not their `.tir`'s.
    #[pyo3(get, set)]
    pub rolling_radius_scale: bool,
    /// Prior standard deviation of the rolling-radius scale [-], > 0; used with
    /// `rolling_radius_scale`.
    #[pyo3(get, set)]
    pub rolling_radius_scale_std: f64,
    /// Whether the torque sensor's gains are parameters of the filter (the core's
    /// `DriveTorque::gain`; on by default).
    #[pyo3(get, set)]
    pub torque_gain: bool,
    /// Prior standard deviations of the torque sensor's gains `[drive, brake]` [-] (the
    /// core's `TorqueGain`), each > 0; used with `torque_gain`.
    #[pyo3(get, set)]
    pub torque_gain_std: [f64; 2],
    /// Whether the parameter filter estimates the torque gains (False: it only carries their
    /// uncertainty).
    #[pyo3(get, set)]
    pub torque_gain_estimate: bool,
    /// `"euler"` or `"rk4"`.
    #[pyo3(get, set)]
    pub integrator: String,
    /// Model linearisations per step: `"separate"` (two, the textbook EKF) or `"shared"` (one;
    /// its drift also serves the next prediction, to first order in the correction).
    #[pyo3(get, set)]
    pub linearization: String,
    /// Tyre slip in the estimator's model: `"pure"` or `"combined"`.
    #[pyo3(get, set)]
    pub slip: String,
    /// Lateral tyre relaxation in the estimator's model (needs the tyre's
    /// `LATERAL_STIFFNESS`).
    #[pyo3(get, set)]
    pub relaxation: bool,
    /// Longitudinal tyre relaxation in the estimator (needs the tyre's
    /// `LONGITUDINAL_STIFFNESS`).
    #[pyo3(get, set)]
    pub longitudinal_relaxation: bool,
    /// The tyres' carcass damping time [s] in the lateral relaxation (0: none).
    #[pyo3(get, set)]
    pub carcass_damping_time: f64,
    /// The wheels roll at the tyre's effective rolling radius of their load and speed (needs
    /// the tyre's `VERTICAL_STIFFNESS`); False: at the vehicle's `wheel_radius`.
    #[pyo3(get, set)]
    pub effective_rolling_radius: bool,
    /// Initial parameter guess `[mass, b, hs, iz, ix]`; None: the empty vehicle.
    #[pyo3(get, set)]
    pub initial: Option<[f64; NP]>,
    /// State process noise spectral densities `[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]`
    /// (units^2/s): `Q = diag(qs) dt`.
    #[pyo3(get, set)]
    pub qs: [f64; NX],
    /// Initial state standard deviations: `P0 = diag(state_std0^2)`.
    #[pyo3(get, set)]
    pub state_std0: [f64; NX],
    /// Initial parameter standard deviations `[mass, b, hs, iz, ix]`.
    #[pyo3(get, set)]
    pub param_std0: [f64; NP],
    /// Initial parameter random-walk standard deviations per step.
    #[pyo3(get, set)]
    pub param_walk0: [f64; NP],
    /// Decay of the random-walk variance per step (eq. 4.62), in (0, 1].
    #[pyo3(get, set)]
    pub param_lambda: f64,
    /// Floors of the parameter standard deviations.
    #[pyo3(get, set)]
    pub param_std_min: [f64; NP],
    /// Lower parameter bounds; None: derived from the empty vehicle.
    #[pyo3(get, set)]
    pub p_min: Option<[f64; NP]>,
    /// Upper parameter bounds; None: derived from the empty vehicle.
    #[pyo3(get, set)]
    pub p_max: Option<[f64; NP]>,
}

const SETTINGS_KEYS: [&str; 43] = [
    "coupling",
    "yaw_rate_std",
    "ay_std",
    "roll_rate_std",
    "ax_std",
    "wheel_speed_std",
    "steering_std",
    "gate",
    "gate_max_consecutive",
    "param_jacobian",
    "param_innovation",
    "param_r_scale",
    "freeze",
    "freeze_rel_std",
    "freeze_hold_steps",
    "accel_bias_std",
    "accel_bias_walk",
    "drive_torque",
    "consider_params",
    "slip_ax_params",
    "roll_share",
    "roll_share_std",
    "rolling_radius_scale",
    "rolling_radius_scale_std",
    "torque_gain",
    "torque_gain_std",
    "torque_gain_estimate",
    "integrator",
    "linearization",
    "slip",
    "relaxation",
    "longitudinal_relaxation",
    "carcass_damping_time",
    "effective_rolling_radius",
    "initial",
    "qs",
    "state_std0",
    "param_std0",
    "param_walk0",
    "param_lambda",
    "param_std_min",
    "p_min",
    "p_max",
];

fn choice<T: Copy>(name: &str, v: &str, options: &[(&str, T)]) -> BindResult<T> {
    options.iter().find(|(n, _)| *n == v).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<String> = options.iter().map(|(n, _)| format!("{n:?}")).collect();
        BindError::Value(format!("{name} = {v:?}: must be one of {}", names.join(", ")))
    })
}

/// Parses an integrator name.
pub fn integrator(v: &str) -> BindResult<Integrator> {
    choice("integrator", v, &[("euler", Integrator::Euler), ("rk4", Integrator::Rk4)])
}

/// Parses a step-linearisation name ([`StepLinearization::name`]).
pub fn linearization(v: &str) -> BindResult<StepLinearization> {
    let options = StepLinearization::ALL.map(|m| (m.name(), m));
    choice("linearization", v, &options)
}

/// Parses a slip mode name ([`SlipMode::name`]).
pub fn slip_mode(v: &str) -> BindResult<SlipMode> {
    let options = SlipMode::ALL.map(|m| (m.name(), m));
    choice("slip", v, &options)
}

impl PySettings {
    /// The defaults (thesis van).
    pub fn default_settings() -> Self {
        Self::defaults()
    }

    /// The settings of a core `VehicleSettings` and slip mode (bounds and initial guess
    /// explicit).
    pub fn from_core(s: &VehicleSettings<f64>, slip: SlipMode) -> Self {
        Self {
            coupling: match s.coupling {
                Coupling::ParallelAxis => "parallel-axis",
                Coupling::Independent => "independent",
            }
            .into(),
            yaw_rate_std: s.noise.yaw_rate,
            ay_std: s.noise.ay,
            roll_rate_std: s.noise.roll_rate,
            ax_std: s.noise.ax,
            wheel_speed_std: s.noise.wheel_speed,
            steering_std: s.noise.steering_wheel,
            gate: s.gate,
            gate_max_consecutive: s.gate_max_consecutive,
            param_jacobian: match s.param_jacobian {
                ParamJacobian::Recurrent => "recurrent",
                ParamJacobian::OneStep => "one-step",
            }
            .into(),
            param_innovation: match s.param_innovation {
                ParamInnovation::WithStateCovariance => "with-state-covariance",
                ParamInnovation::MeasurementNoise => "measurement-noise",
            }
            .into(),
            param_r_scale: s.param_r_scale,
            freeze: false,
            freeze_rel_std: s.freeze_rel_std,
            freeze_hold_steps: s.freeze_hold_steps,
            accel_bias_std: s.accel_bias.map_or(0.0, |b| b.std0),
            accel_bias_walk: s.accel_bias.unwrap_or_default().walk,
            drive_torque: s.drive_torque.is_some(),
            consider_params: s.consider_params,
            slip_ax_params: s.slip_ax_params,
            roll_share: s.roll_share.is_some(),
            roll_share_std: s.roll_share.unwrap_or_default().std0,
            rolling_radius_scale: s.rolling_radius.is_some(),
            rolling_radius_scale_std: s.rolling_radius.unwrap_or_default().std0,
            torque_gain: s.drive_torque.is_some_and(|d| d.gain.is_some()),
            torque_gain_std: {
                let g = s.drive_torque.and_then(|d| d.gain).unwrap_or_default();
                [g.drive_std, g.brake_std]
            },
            torque_gain_estimate: s.drive_torque.and_then(|d| d.gain).unwrap_or_default().estimate,
            integrator: match s.integrator {
                Integrator::Euler => "euler",
                Integrator::Rk4 => "rk4",
            }
            .into(),
            linearization: s.linearization.name().into(),
            slip: slip.name().into(),
            relaxation: dekf_core::vehicle::VehicleParams::<f64>::default().lateral_relaxation,
            longitudinal_relaxation: dekf_core::vehicle::VehicleParams::<f64>::default()
                .longitudinal_relaxation,
            carcass_damping_time: dekf_core::vehicle::VehicleParams::<f64>::default()
                .carcass_damping_time,
            effective_rolling_radius: dekf_core::vehicle::VehicleParams::<f64>::default()
                .effective_rolling_radius,
            initial: Some(s.initial.to_array()),
            qs: s.qs,
            state_std0: s.state_std0,
            param_std0: s.param_std0,
            param_walk0: s.param_walk0,
            param_lambda: s.lambda,
            param_std_min: s.param_std_min,
            p_min: Some(s.p_min),
            p_max: Some(s.p_max),
        }
    }

    /// The defaults of `Settings()` (the bounds and the initial guess from the vehicle).
    pub fn defaults() -> Self {
        let slip = dekf_core::vehicle::VehicleParams::<f64>::default().slip_mode;
        // The bounds and the initial guess follow the vehicle (None: from its empty vehicle).
        Self {
            initial: None,
            p_min: None,
            p_max: None,
            ..Self::from_core(&VehicleSettings::thesis_van(), slip)
        }
    }

    /// The core settings for a vehicle. Checks the names of every choice.
    pub fn core(&self, vehicle: &PyVehicleParams) -> BindResult<VehicleSettings<f64>> {
        let mut s = VehicleSettings::new(vehicle.wheelbase, vehicle.empty());
        s.coupling = choice(
            "coupling",
            &self.coupling,
            &[("parallel-axis", Coupling::ParallelAxis), ("independent", Coupling::Independent)],
        )?;
        s.param_jacobian = choice(
            "param_jacobian",
            &self.param_jacobian,
            &[("recurrent", ParamJacobian::Recurrent), ("one-step", ParamJacobian::OneStep)],
        )?;
        s.param_innovation = choice(
            "param_innovation",
            &self.param_innovation,
            &[
                ("with-state-covariance", ParamInnovation::WithStateCovariance),
                ("measurement-noise", ParamInnovation::MeasurementNoise),
            ],
        )?;
        s.integrator = integrator(&self.integrator)?;
        s.linearization = linearization(&self.linearization)?;
        slip_mode(&self.slip)?;
        s.noise.yaw_rate = self.yaw_rate_std;
        s.noise.ay = self.ay_std;
        s.noise.roll_rate = self.roll_rate_std;
        s.noise.ax = self.ax_std;
        s.noise.wheel_speed = self.wheel_speed_std;
        s.noise.steering_wheel = self.steering_std;
        s.noise.validate()?;
        s.gate = self.gate;
        s.gate_max_consecutive = self.gate_max_consecutive;
        s.param_r_scale = self.param_r_scale;
        s.freeze_rel_std = self.freeze_rel_std;
        s.freeze_hold_steps = self.freeze_hold_steps;
        for (name, v) in [
            ("accel_bias_std", self.accel_bias_std),
            ("accel_bias_walk", self.accel_bias_walk),
            ("carcass_damping_time", self.carcass_damping_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(BindError::Value(format!("{name} = {v}: must be finite and >= 0")));
            }
        }
        for v in self.torque_gain_std {
            if !(v.is_finite() && v > 0.0) {
                return Err(BindError::Value(format!(
                    "torque_gain_std = {:?}: each must be finite and > 0",
                    self.torque_gain_std
                )));
            }
        }
        s.drive_torque = if self.drive_torque {
            let mut d = s.drive_torque.unwrap_or_default();
            d.gain = self.torque_gain.then_some(dekf_core::filter::TorqueGain {
                drive_std: self.torque_gain_std[0],
                brake_std: self.torque_gain_std[1],
                estimate: self.torque_gain_estimate,
            });
            Some(d)
        } else {
            None
        };
        s.consider_params = self.consider_params;
        s.slip_ax_params = self.slip_ax_params;
        // A prior standard deviation, checked even when its estimation is off.
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(BindError::Value(format!("{name} = {v}: must be finite and > 0")))
            }
        };
        let share_std = positive("roll_share_std", self.roll_share_std)?;
        s.roll_share = self.roll_share.then_some(dekf_core::filter::RollShare {
            std0: share_std,
            ..dekf_core::filter::RollShare::default()
        });
        let radius_std = positive("rolling_radius_scale_std", self.rolling_radius_scale_std)?;
        s.rolling_radius = self.rolling_radius_scale.then_some(dekf_core::filter::RollingRadius {
            std0: radius_std,
            ..dekf_core::filter::RollingRadius::default()
        });
        s.accel_bias = (self.accel_bias_std > 0.0).then_some(dekf_core::filter::AccelBias {
            std0: self.accel_bias_std,
            walk: self.accel_bias_walk,
        });
        if let Some(i) = self.initial {
            s.initial = Inertial::from_array(&i);
        }
        s.qs = self.qs;
        s.state_std0 = self.state_std0;
        s.param_std0 = self.param_std0;
        s.param_walk0 = self.param_walk0;
        s.lambda = self.param_lambda;
        s.param_std_min = self.param_std_min;
        if let Some(p) = self.p_min {
            s.p_min = p;
        }
        if let Some(p) = self.p_max {
            s.p_max = p;
        }
        Ok(s)
    }

    fn get(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let o = match key {
            "coupling" => self.coupling.clone().into_pyobject(py)?.into_any(),
            "yaw_rate_std" => self.yaw_rate_std.into_pyobject(py)?.into_any(),
            "ay_std" => self.ay_std.into_pyobject(py)?.into_any(),
            "roll_rate_std" => self.roll_rate_std.into_pyobject(py)?.into_any(),
            "ax_std" => self.ax_std.into_pyobject(py)?.into_any(),
            "wheel_speed_std" => self.wheel_speed_std.into_pyobject(py)?.into_any(),
            "steering_std" => self.steering_std.into_pyobject(py)?.into_any(),
            "gate" => self.gate.into_pyobject(py)?.into_any(),
            "gate_max_consecutive" => self.gate_max_consecutive.into_pyobject(py)?.into_any(),
            "param_jacobian" => self.param_jacobian.clone().into_pyobject(py)?.into_any(),
            "param_innovation" => self.param_innovation.clone().into_pyobject(py)?.into_any(),
            "param_r_scale" => self.param_r_scale.into_pyobject(py)?.into_any(),
            "freeze" => self.freeze.into_pyobject(py)?.to_owned().into_any(),
            "freeze_rel_std" => self.freeze_rel_std.into_pyobject(py)?.into_any(),
            "freeze_hold_steps" => self.freeze_hold_steps.into_pyobject(py)?.into_any(),
            "accel_bias_std" => self.accel_bias_std.into_pyobject(py)?.into_any(),
            "accel_bias_walk" => self.accel_bias_walk.into_pyobject(py)?.into_any(),
            "drive_torque" => self.drive_torque.into_pyobject(py)?.to_owned().into_any(),
            "consider_params" => self.consider_params.into_pyobject(py)?.to_owned().into_any(),
            "slip_ax_params" => self.slip_ax_params.into_pyobject(py)?.to_owned().into_any(),
            "roll_share" => self.roll_share.into_pyobject(py)?.to_owned().into_any(),
            "roll_share_std" => self.roll_share_std.into_pyobject(py)?.into_any(),
            "rolling_radius_scale" => {
                self.rolling_radius_scale.into_pyobject(py)?.to_owned().into_any()
            }
            "rolling_radius_scale_std" => {
                self.rolling_radius_scale_std.into_pyobject(py)?.into_any()
            }
            "torque_gain" => self.torque_gain.into_pyobject(py)?.to_owned().into_any(),
            "torque_gain_std" => self.torque_gain_std.into_pyobject(py)?.into_any(),
            "torque_gain_estimate" => {
                self.torque_gain_estimate.into_pyobject(py)?.to_owned().into_any()
            }
            "integrator" => self.integrator.clone().into_pyobject(py)?.into_any(),
            "linearization" => self.linearization.clone().into_pyobject(py)?.into_any(),
            "slip" => self.slip.clone().into_pyobject(py)?.into_any(),
            "relaxation" => self.relaxation.into_pyobject(py)?.to_owned().into_any(),
            "longitudinal_relaxation" => {
                self.longitudinal_relaxation.into_pyobject(py)?.to_owned().into_any()
            }
            "carcass_damping_time" => self.carcass_damping_time.into_pyobject(py)?.into_any(),
            "effective_rolling_radius" => {
                self.effective_rolling_radius.into_pyobject(py)?.to_owned().into_any()
            }
            "initial" => self.initial.into_pyobject(py)?.into_any(),
            "qs" => self.qs.into_pyobject(py)?.into_any(),
            "state_std0" => self.state_std0.into_pyobject(py)?.into_any(),
            "param_std0" => self.param_std0.into_pyobject(py)?.into_any(),
            "param_walk0" => self.param_walk0.into_pyobject(py)?.into_any(),
            "param_lambda" => self.param_lambda.into_pyobject(py)?.into_any(),
            "param_std_min" => self.param_std_min.into_pyobject(py)?.into_any(),
            "p_min" => self.p_min.into_pyobject(py)?.into_any(),
            "p_max" => self.p_max.into_pyobject(py)?.into_any(),
            _ => return Err(BindError::Value(format!("unknown setting {key:?}")).into()),
        };
        Ok(o.unbind())
    }
}

#[pymethods]
impl PySettings {
    /// Keyword arguments: any field (see the attributes); the others keep their defaults.
    /// Unknown keywords are a TypeError, invalid choices a ValueError.
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Py<Self>> {
        let obj = Py::new(py, Self::defaults())?;
        if let Some(kw) = kwargs {
            let b = obj.bind(py);
            for (k, v) in kw.iter() {
                let key: String = k.extract()?;
                if !SETTINGS_KEYS.contains(&key.as_str()) {
                    return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                        "Settings() got an unexpected keyword argument {key:?}; known: {}",
                        SETTINGS_KEYS.join(", ")
                    )));
                }
                b.setattr(key.as_str(), v)?;
            }
            b.borrow().core(&PyVehicleParams::thesis())?;
        }
        Ok(obj)
    }

    /// The settings as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for k in SETTINGS_KEYS {
            d.set_item(k, self.get(py, k)?)?;
        }
        Ok(d)
    }

    /// From a dict with (a subset of) the keys of `to_dict()`.
    #[classmethod]
    fn from_dict<'py>(
        cls: &Bound<'py, PyType>,
        d: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyAny>> {
        cls.call((), Some(d))
    }

    /// Checks every choice (ValueError) against the thesis van.
    fn validate(&self) -> PyResult<()> {
        self.core(&PyVehicleParams::thesis())?;
        Ok(())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<PyRef<'_, Self>>().map(|o| *o == *self).unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        format!(
            "Settings(coupling={:?}, param_jacobian={:?}, integrator={:?}, slip={:?}, \
             gate={}, freeze={}, ...)",
            self.coupling,
            self.param_jacobian,
            self.integrator,
            self.slip,
            self.gate,
            if self.freeze { "True" } else { "False" }
        )
    }
}
