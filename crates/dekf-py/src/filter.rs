//! `DualEkf` (the vehicle estimator `VehicleEstimator`) and `linearize` (the 4-DOF model's
//! one-step transition and measurement with their exact Jacobians).

use crate::arrays::{fixed, mat, out1, out2, state, view1, view2};
use crate::error::{BindError, BindResult};
use crate::params::{slip_mode, PySettings, PyVehicleParams};
use crate::sim::parse_enum;
use crate::tire::PyTire;
use dekf_cli::cli::FilterPrecision;
use dekf_cli::estimator::AnyEstimator;
use dekf_core::filter::{Decision, Freeze, VehicleReport, VehicleSettings};
use dekf_core::vehicle::state::{yx, NP, NU, NW, NX, NY};
use dekf_core::vehicle::{FourDof, Inertial, Integrator, Road};
use dekf_core::Error;
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{PyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::time::Instant;

/// Decision codes of `run()["decisions"]`.
const NO_STEP: i8 = -1;
fn code(d: Decision) -> i8 {
    match d {
        Decision::Used => 0,
        Decision::Missing => 1,
        Decision::Rejected => 2,
    }
}
fn decision_name(d: Decision) -> &'static str {
    match d {
        Decision::Used => "used",
        Decision::Missing => "missing",
        Decision::Rejected => "rejected",
    }
}
fn freeze_name(f: Freeze) -> &'static str {
    match f {
        Freeze::Active => "active",
        Freeze::ByCaller => "by-caller",
        Freeze::Converged { .. } => "converged",
    }
}

/// The core model and estimator settings of the given vehicle, tyre and settings (the slip
/// mode is a setting on the Python side, a model field in the core).
pub fn model_and_settings(
    vehicle: &PyVehicleParams,
    tire: &PyTire,
    settings: &PySettings,
) -> BindResult<(FourDof<f64>, VehicleSettings<f64>)> {
    let mut v = vehicle.core();
    v.slip_mode = slip_mode(&settings.slip)?;
    v.lateral_relaxation = settings.relaxation;
    v.longitudinal_relaxation = settings.longitudinal_relaxation;
    v.effective_rolling_radius = settings.effective_rolling_radius;
    // Checked with the other settings (`PySettings::core`, below).
    v.carcass_damping_time = settings.carcass_damping_time;
    let model = FourDof::new(v, tire.mf.clone());
    if settings.relaxation && !model.relaxes() {
        return Err(BindError::Value(
            "relaxation=True needs the tyre's LATERAL_STIFFNESS (the .tir file has none)".into(),
        ));
    }
    if settings.effective_rolling_radius && !model.rolls_at_tyre_radius() {
        return Err(BindError::Value(
            "effective_rolling_radius=True needs the tyre's VERTICAL_STIFFNESS and Q_RE0 > 0 \
             (the .tir file has none); set it False and wheel_radius to the rolling radius"
                .into(),
        ));
    }
    if settings.longitudinal_relaxation && !model.relaxes_longitudinally() {
        return Err(BindError::Value(
            "longitudinal_relaxation=True needs the tyre's LONGITUDINAL_STIFFNESS (the .tir file \
             has none)"
                .into(),
        ));
    }
    Ok((model, settings.core(vehicle)?))
}

/// The estimator of the given vehicle, tyre and settings, at speed `vx0`, in `precision`.
fn build(
    vehicle: &PyVehicleParams,
    tire: &PyTire,
    settings: &PySettings,
    vx0: f64,
    precision: FilterPrecision,
) -> BindResult<AnyEstimator> {
    let (model, s) = model_and_settings(vehicle, tire, settings)?;
    if !vx0.is_finite() {
        return Err(Error::NonFinite { what: "initial speed vx0" }.into());
    }
    let mut est = AnyEstimator::new(&model, &s, vx0, precision)?;
    if settings.freeze {
        est.freeze(true);
    }
    Ok(est)
}

/// The per-sample results of a run, row-major.
#[derive(Default)]
struct Rows {
    state: Vec<f64>,
    state_std: Vec<f64>,
    params: Vec<f64>,
    params_std: Vec<f64>,
    nis: Vec<f64>,
    nis_each: Vec<f64>,
    innovation: Vec<f64>,
    used: Vec<i64>,
    decisions: Vec<i8>,
    params_updated: Vec<bool>,
    ok: Vec<bool>,
    sideslip: Vec<f64>,
    /// Accelerometer bias estimates `(ax, ay)` and their standard deviations.
    accel_bias: Vec<f64>,
    accel_bias_std: Vec<f64>,
    /// Torque sensor gain estimates `(drive, brake)` and their standard deviations.
    torque_gain: Vec<f64>,
    torque_gain_std: Vec<f64>,
    /// Front axle's roll-stiffness share estimates and their standard deviations.
    roll_share: Vec<f64>,
    roll_share_std: Vec<f64>,
    rolling_radius_scale: Vec<f64>,
    rolling_radius_scale_std: Vec<f64>,
    /// Model outputs at the estimate (`outputs=True`).
    derived: Option<Derived>,
}

#[derive(Default)]
struct Derived {
    ax: Vec<f64>,
    ay: Vec<f64>,
    ay_sensor: Vec<f64>,
    ax_sensor: Vec<f64>,
    pitch: Vec<f64>,
    ltr: Vec<f64>,
    fz: Vec<f64>,
}

impl Rows {
    fn with_capacity(n: usize, outputs: bool) -> Self {
        let c = |k: usize| Vec::with_capacity(n * k);
        Self {
            state: c(NX),
            state_std: c(NX),
            params: c(NP),
            params_std: c(NP),
            nis: c(1),
            nis_each: c(NY),
            innovation: c(NY),
            used: Vec::with_capacity(n),
            decisions: Vec::with_capacity(n * NY),
            params_updated: Vec::with_capacity(n * NP),
            ok: Vec::with_capacity(n),
            sideslip: c(1),
            accel_bias: c(2),
            accel_bias_std: c(2),
            torque_gain: c(2),
            torque_gain_std: c(2),
            roll_share: c(1),
            roll_share_std: c(1),
            rolling_radius_scale: c(1),
            rolling_radius_scale_std: c(1),
            derived: outputs.then(|| Derived {
                ax: c(1),
                ay: c(1),
                ay_sensor: c(1),
                ax_sensor: c(1),
                pitch: c(1),
                ltr: c(1),
                fz: c(NW),
            }),
        }
    }

    /// Records the estimate after sample `u`; `rep` is `None` for a sample that only
    /// initialised the time.
    fn push(
        &mut self,
        est: &AnyEstimator,
        u: &SVector<f64, NU>,
        drive: Option<(&[f64; NW], f64)>,
        rep: Option<&Result<VehicleReport<f64>, Error>>,
    ) {
        let e = est.estimate();
        self.state.extend_from_slice(e.state.as_slice());
        self.state_std.extend_from_slice(e.state_std.as_slice());
        self.params.extend_from_slice(e.params.as_slice());
        self.params_std.extend_from_slice(e.params_std.as_slice());
        self.sideslip.push(dekf_cli::boundary::sideslip(&e.state));
        self.accel_bias.extend_from_slice(e.accel_bias.as_slice());
        self.accel_bias_std.extend_from_slice(e.accel_bias_std.as_slice());
        self.torque_gain.extend_from_slice(e.torque_gain.as_slice());
        self.torque_gain_std.extend_from_slice(e.torque_gain_std.as_slice());
        self.roll_share.push(e.roll_share);
        self.roll_share_std.push(e.roll_share_std);
        self.rolling_radius_scale.push(e.rolling_radius_scale);
        self.rolling_radius_scale_std.push(e.rolling_radius_scale_std);
        match rep {
            Some(Ok(r)) => {
                self.ok.push(true);
                self.nis.push(r.nis);
                self.nis_each.extend_from_slice(r.nis_each.as_slice());
                self.innovation.extend_from_slice(r.innovation.as_slice());
                self.used.push(i64::try_from(r.used).unwrap_or(i64::MAX));
                self.decisions.extend(r.decisions.iter().map(|d| code(*d)));
                self.params_updated.extend_from_slice(&r.params_updated);
            }
            other => {
                self.ok.push(other.is_none());
                self.nis.push(f64::NAN);
                self.nis_each.extend_from_slice(&[f64::NAN; NY]);
                self.innovation.extend_from_slice(&[f64::NAN; NY]);
                self.used.push(0);
                self.decisions.extend_from_slice(&[NO_STEP; NY]);
                self.params_updated.extend_from_slice(&[false; NP]);
            }
        }
        if let Some(d) = self.derived.as_mut() {
            // As the filter's measurement model sees them: `ax` from the wheel torques when
            // the filter used them.
            let (torque, ax) = drive.map_or((None, f64::NAN), |(t, ax)| (Some(t), ax));
            let o = est.outputs(u, torque, ax);
            d.ax.push(o.ax_drive.unwrap_or(o.ax));
            d.ay.push(o.ay);
            d.ay_sensor.push(o.ay_sensor);
            d.ax_sensor.push(o.ax_sensor);
            d.pitch.push(o.pitch);
            d.ltr.push(o.ltr);
            d.fz.extend_from_slice(&o.fz);
        }
    }
}

/// The loop of `run` (and of the Rust-side benchmark): one `VehicleEstimator::step` per
/// sample after the first one the filter sees, which only sets the time.
fn run_loop(
    est: &mut AnyEstimator,
    last_t: &mut Option<f64>,
    t: ArrayView1<'_, f64>,
    u: ArrayView2<'_, f64>,
    z: ArrayView2<'_, f64>,
    torques: Option<ArrayView2<'_, f64>>,
    road: Option<ArrayView2<'_, f64>>,
    rows: &mut Rows,
) {
    for k in 0..t.len() {
        let uk = SVector::<f64, NU>::from_fn(|i, _| u[[k, i]]);
        let zk = SVector::<f64, NY>::from_fn(|i, _| z[[k, i]]);
        let tq: Option<[f64; NW]> = torques.map(|q| core::array::from_fn(|i| q[[k, i]]));
        let tk = t[k];
        // The row's road (refused: the row fails, the filter unchanged).
        let road_err = road.and_then(|r| {
            let rk = Road { grade: r[[k, 0]], bank: r[[k, 1]], bank_rate: r[[k, 2]] };
            est.set_road(rk).err()
        });
        let rep = match *last_t {
            _ if road_err.is_some() => road_err.map(Err),
            None if tk.is_finite() => {
                *last_t = Some(tk);
                None
            }
            None => Some(Err(Error::NonFinite { what: "time t" })),
            Some(prev) => {
                let dt = tk - prev;
                let r = est.step_driven(dt, &uk, &zk, tq.as_ref());
                if dt.is_finite() && dt > 0.0 {
                    *last_t = Some(tk);
                }
                Some(r)
            }
        };
        rows.push(est, &uk, tq.as_ref().map(|q| (q, zk[yx::AX])), rep.as_ref());
    }
}

struct Inputs<'py> {
    t: numpy::PyReadonlyArray1<'py, f64>,
    u: numpy::PyReadonlyArray2<'py, f64>,
    z: numpy::PyReadonlyArray2<'py, f64>,
}

fn inputs<'py>(
    t: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
) -> BindResult<Inputs<'py>> {
    let t = view1(t, "t")?;
    let u = view2(u, "u", NU)?;
    let z = view2(z, "z", NY)?;
    let n = t.len();
    if u.shape()[0] != n || z.shape()[0] != n {
        return Err(BindError::Value(format!(
            "t, u and z must have the same number of rows; got t: {}, u: {}, z: {}",
            n,
            u.shape()[0],
            z.shape()[0]
        )));
    }
    Ok(Inputs { t, u, z })
}

fn lin_dict<'py>(
    py: Python<'py>,
    model: &FourDof<f64>,
    integ: Integrator,
    x: [f64; NX],
    u: [f64; NU],
    p: [f64; NP],
    dt: f64,
) -> BindResult<Bound<'py, PyDict>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidTimeStep { dt }.into());
    }
    if !x.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite { what: "state x" }.into());
    }
    if !u.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite { what: "input u" }.into());
    }
    model.vehicle.validate()?;
    Inertial::from_array(&p).validate(&model.vehicle)?;
    let s = model.step_linearized(&x, &u, &p, dt, integ);
    let (lin, out) = model.linearize(&x, &u, &p);
    let finite = s.x.iter().chain(s.f_x.iter()).chain(lin.h.iter()).chain(lin.dhdx.iter());
    if !finite.into_iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite { what: "model linearisation" }.into());
    }
    let d = PyDict::new(py);
    let e = |r: PyResult<()>| r.map_err(|e| BindError::Value(e.to_string()));
    e(d.set_item("x_next", out1(py, s.x.as_slice().to_vec())))?;
    e(d.set_item("F", mat(py, &s.f_x)?))?;
    e(d.set_item("G", mat(py, &s.f_p)?))?;
    e(d.set_item("Gu", mat(py, &s.f_u)?))?;
    e(d.set_item("f", out1(py, lin.f.as_slice().to_vec())))?;
    e(d.set_item("dfdx", mat(py, &lin.dfdx)?))?;
    e(d.set_item("dfdp", mat(py, &lin.dfdp)?))?;
    e(d.set_item("dfdu", mat(py, &lin.dfdu)?))?;
    e(d.set_item("h", out1(py, lin.h.as_slice().to_vec())))?;
    e(d.set_item("H", mat(py, &lin.dhdx)?))?;
    e(d.set_item("dhdp", mat(py, &lin.dhdp)?))?;
    e(d.set_item("dhdu", mat(py, &lin.dhdu)?))?;
    e(d.set_item("ax_sensor", out.ax_sensor.re))?;
    e(d.set_item("pitch", out.pitch.re))?;
    e(d.set_item("ax", out.ax.re))?;
    e(d.set_item("ay", out.ay.re))?;
    e(d.set_item("ay_sensor", out.ay_sensor.re))?;
    e(d.set_item("sideslip", out.beta.re))?;
    e(d.set_item("ltr", out.ltr.re))?;
    e(d.set_item("fz", out1(py, out.fz.iter().map(|v| v.re).collect())))?;
    e(d.set_item("kappa", out1(py, out.kappa.iter().map(|v| v.re).collect())))?;
    e(d.set_item("alpha", out1(py, out.alpha.iter().map(|v| v.re).collect())))?;
    Ok(d)
}

/// A first speed [m/s] from four wheel speeds `omega` [rad/s] (fl, fr, rl, rr): their mean
/// times the model's nominal rolling radius (the tyre's effective rolling radius at its
/// nominal load, or the vehicle's `wheel_radius` with `effective_rolling_radius=False`), as
/// `dekf replay` and `dekf.validate` start the filter.
#[pyfunction]
#[pyo3(signature = (omega, *, vehicle=None, tire=None, settings=None))]
pub fn speed_from_wheels(
    omega: [f64; 4],
    vehicle: Option<PyRef<'_, PyVehicleParams>>,
    tire: Option<PyRef<'_, PyTire>>,
    settings: Option<PyRef<'_, PySettings>>,
) -> PyResult<f64> {
    let v = vehicle.map(|v| v.clone()).unwrap_or_else(PyVehicleParams::thesis);
    let t = tire.map(|t| t.clone()).unwrap_or_else(PyTire::thesis_tire);
    let s = settings.map(|s| s.clone()).unwrap_or_else(PySettings::defaults);
    let (model, _) = model_and_settings(&v, &t, &s)?;
    Ok(omega.iter().sum::<f64>() * 0.25 * model.nominal_rolling_radius())
}

/// The model's one-step transition and measurement with their exact Jacobians at `(x, u, p)`
/// over `dt` (see the type stubs for the keys).
#[pyfunction]
#[pyo3(signature = (x, u, p=None, dt=0.01, *, vehicle=None, tire=None, slip=None, integrator="euler", relaxation=None, effective_rolling_radius=None))]
pub fn linearize<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    p: Option<&Bound<'py, PyAny>>,
    dt: f64,
    vehicle: Option<PyRef<'py, PyVehicleParams>>,
    tire: Option<PyRef<'py, PyTire>>,
    slip: Option<&str>,
    integrator: &str,
    relaxation: Option<bool>,
    effective_rolling_radius: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = vehicle.map(|v| v.clone()).unwrap_or_else(PyVehicleParams::thesis);
    let mut core = v.core();
    if let Some(name) = slip {
        core.slip_mode = slip_mode(name)?;
    }
    if let Some(on) = relaxation {
        core.lateral_relaxation = on;
    }
    if let Some(on) = effective_rolling_radius {
        core.effective_rolling_radius = on;
    }
    let mf = tire.map(|t| t.mf.clone()).unwrap_or_else(dekf_core::tire::thesis_van);
    let model = FourDof::new(core, mf);
    let p = match p {
        Some(p) => fixed::<NP>(p, "p")?,
        None => v.empty().to_array(),
    };
    let integ = crate::params::integrator(integrator)?;
    Ok(lin_dict(py, &model, integ, state(x, "x")?, fixed::<NU>(u, "u")?, p, dt)?)
}

/// The vehicle Dual EKF: state `[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]` and parameters
/// `[mass, b, hs, iz, ix]` from inputs `[steer, omega_fl, omega_fr, omega_rl, omega_rr]` and
/// measurements `[yaw_rate, ay, roll_rate, ax]`.
#[pyclass(module = "dekf._dekf", name = "DualEkf")]
#[derive(Debug)]
pub struct PyDualEkf {
    est: AnyEstimator,
    vehicle: PyVehicleParams,
    tire: PyTire,
    settings: PySettings,
    freeze_on_reset: bool,
    last_t: Option<f64>,
}

fn vec_of<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    out1(py, v.as_slice().to_vec())
}

#[pymethods]
impl PyDualEkf {
    /// A filter for `vehicle` (default: the thesis van), `tire` (default: the thesis tyre)
    /// and `settings` (default: `Settings()`), starting at speed `vx0` [m/s], computing in
    /// `precision` (`"f64"`, or `"f32"`: a microcontroller's arithmetic, as `dekf replay
    /// --filter-precision f32`; inputs and results stay float64 arrays).
    #[new]
    #[pyo3(signature = (vehicle=None, tire=None, settings=None, vx0=0.0, precision="f64"))]
    fn new(
        vehicle: Option<PyRef<'_, PyVehicleParams>>,
        tire: Option<PyRef<'_, PyTire>>,
        settings: Option<PyRef<'_, PySettings>>,
        vx0: f64,
        precision: &str,
    ) -> PyResult<Self> {
        let precision: FilterPrecision = parse_enum("precision", precision)?;
        let vehicle = vehicle.map(|v| v.clone()).unwrap_or_else(PyVehicleParams::thesis);
        let tire = tire.map(|t| t.clone()).unwrap_or_else(PyTire::thesis_tire);
        let settings = match settings {
            Some(s) => s.clone(),
            None => PySettings::default_settings(),
        };
        let est = build(&vehicle, &tire, &settings, vx0, precision)?;
        Ok(Self { est, vehicle, tire, freeze_on_reset: settings.freeze, settings, last_t: None })
    }

    /// A filter configured by a dekf vehicle configuration file (TOML), as `dekf replay
    /// --vehicle PATH` configures it.
    #[staticmethod]
    #[pyo3(signature = (path, vx0=0.0, precision="f64"))]
    fn from_config(path: PathBuf, vx0: f64, precision: &str) -> PyResult<Self> {
        let precision: FilterPrecision = parse_enum("precision", precision)?;
        let cfg = dekf_cli::config::load(Some(&path), None).map_err(BindError::Config)?;
        if !vx0.is_finite() {
            return Err(BindError::from(Error::NonFinite { what: "initial speed vx0" }).into());
        }
        let est = AnyEstimator::new(&cfg.model, &cfg.settings, vx0, precision)
            .map_err(BindError::from)?;
        let vehicle = PyVehicleParams::from_config(&cfg);
        let mut settings = PySettings::from_core(&cfg.settings, cfg.model.vehicle.slip_mode);
        settings.relaxation = cfg.model.vehicle.lateral_relaxation;
        settings.longitudinal_relaxation = cfg.model.vehicle.longitudinal_relaxation;
        settings.effective_rolling_radius = cfg.model.vehicle.effective_rolling_radius;
        settings.carcass_damping_time = cfg.model.vehicle.carcass_damping_time;
        let tire = PyTire::from_model(cfg.model.tire.clone(), cfg.tire_source.clone());
        Ok(Self { est, vehicle, tire, freeze_on_reset: false, settings, last_t: None })
    }

    /// One step over `dt` [s] to the sample with input `u` (5) and measurement `z` (4; NaN =
    /// missing), and optionally the measured wheel torques `torques` (4) [N m]. The
    /// prediction uses the previous step's input (zero-order hold; on the first step, `u`).
    /// A failed step raises and leaves the filter unchanged.
    #[pyo3(signature = (dt, u, z, torques=None, road=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        dt: f64,
        u: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        torques: Option<&Bound<'py, PyAny>>,
        road: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let u = SVector::<f64, NU>::from(fixed::<NU>(u, "u")?);
        let z = SVector::<f64, NY>::from(fixed::<NY>(z, "z")?);
        let tq = match torques {
            Some(q) => Some(fixed::<NW>(q, "torques")?),
            None => None,
        };
        if let Some(r) = road {
            let [grade, bank, bank_rate] = fixed::<3>(r, "road")?;
            self.est.set_road(Road { grade, bank, bank_rate }).map_err(BindError::from)?;
        }
        let r = self.est.step_driven(dt, &u, &z, tq.as_ref()).map_err(BindError::from)?;
        let e = self.est.estimate();
        let d = PyDict::new(py);
        d.set_item("state", vec_of(py, &e.state))?;
        d.set_item("state_std", vec_of(py, &e.state_std))?;
        d.set_item("params", vec_of(py, &e.params))?;
        d.set_item("params_std", vec_of(py, &e.params_std))?;
        d.set_item("torque_gain", vec_of(py, &e.torque_gain))?;
        d.set_item("torque_gain_std", vec_of(py, &e.torque_gain_std))?;
        d.set_item("roll_share", e.roll_share)?;
        d.set_item("roll_share_std", e.roll_share_std)?;
        d.set_item("rolling_radius_scale", e.rolling_radius_scale)?;
        d.set_item("rolling_radius_scale_std", e.rolling_radius_scale_std)?;
        d.set_item("nis", r.nis)?;
        d.set_item("nis_each", vec_of(py, &r.nis_each))?;
        d.set_item("innovation", vec_of(py, &r.innovation))?;
        d.set_item("innovation_var", vec_of(py, &r.innovation_var))?;
        d.set_item("used", r.used)?;
        let dec: Vec<&str> = r.decisions.iter().map(|d| decision_name(*d)).collect();
        d.set_item("decisions", dec)?;
        d.set_item("params_updated", out1(py, r.params_updated.to_vec()))?;
        d.set_item("freeze", freeze_name(r.freeze))?;
        Ok(d)
    }

    /// Sets the road under the vehicle for the coming steps, held until set again: grade and
    /// bank [rad] (grade positive uphill, bank positive right side down) and the bank's rate
    /// [rad/s]. `(0, 0, 0)` is the level road (the default). Raises on a road beyond 45
    /// degrees or not finite, the road kept.
    #[pyo3(signature = (grade, bank, bank_rate=0.0))]
    fn set_road(&mut self, grade: f64, bank: f64, bank_rate: f64) -> PyResult<()> {
        self.est.set_road(Road { grade, bank, bank_rate }).map_err(BindError::from)?;
        Ok(())
    }

    /// The road the coming steps take: `(grade, bank, bank_rate)`.
    #[getter]
    fn road(&self) -> (f64, f64, f64) {
        let r = self.est.road();
        (r.grade, r.bank, r.bank_rate)
    }

    /// Runs the filter over whole arrays: `t` (n,) [s], `u` (n, 5), `z` (n, 4), float64
    /// (any strides; C-contiguous or not, read in place without a copy). See the stubs for
    /// the time semantics and the returned arrays. The loop runs with the GIL released.
    #[pyo3(signature = (t, u, z, outputs=false, torques=None, road=None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        outputs: bool,
        torques: Option<&Bound<'py, PyAny>>,
        road: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let inp = inputs(t, u, z)?;
        let (tv, uv, zv) = (inp.t.as_array(), inp.u.as_array(), inp.z.as_array());
        let per_sample = |a: Option<&Bound<'py, PyAny>>, name: &str, cols: usize| {
            a.map(|q| -> PyResult<_> {
                let q = view2(q, name, cols)?;
                if q.shape()[0] != tv.len() {
                    return Err(BindError::Value(format!(
                        "{name} must have one row per sample: {} rows for {} samples",
                        q.shape()[0],
                        tv.len()
                    ))
                    .into());
                }
                Ok(q)
            })
            .transpose()
        };
        let tq = per_sample(torques, "torques", NW)?;
        let rd = per_sample(road, "road", 3)?;
        let tqv = tq.as_ref().map(|q| q.as_array());
        let rdv = rd.as_ref().map(|q| q.as_array());
        let mut rows = Rows::with_capacity(tv.len(), outputs);
        let est = &mut self.est;
        let last_t = &mut self.last_t;
        py.detach(|| run_loop(est, last_t, tv, uv, zv, tqv, rdv, &mut rows));
        let d = PyDict::new(py);
        d.set_item("state", out2(py, rows.state, NX)?)?;
        d.set_item("state_std", out2(py, rows.state_std, NX)?)?;
        d.set_item("params", out2(py, rows.params, NP)?)?;
        d.set_item("params_std", out2(py, rows.params_std, NP)?)?;
        d.set_item("nis", out1(py, rows.nis))?;
        d.set_item("nis_each", out2(py, rows.nis_each, NY)?)?;
        d.set_item("innovation", out2(py, rows.innovation, NY)?)?;
        d.set_item("used", out1(py, rows.used))?;
        d.set_item("decisions", out2(py, rows.decisions, NY)?)?;
        d.set_item("params_updated", out2(py, rows.params_updated, NP)?)?;
        d.set_item("ok", out1(py, rows.ok))?;
        d.set_item("sideslip", out1(py, rows.sideslip))?;
        d.set_item("accel_bias", out2(py, rows.accel_bias, 2)?)?;
        d.set_item("accel_bias_std", out2(py, rows.accel_bias_std, 2)?)?;
        d.set_item("torque_gain", out2(py, rows.torque_gain, 2)?)?;
        d.set_item("torque_gain_std", out2(py, rows.torque_gain_std, 2)?)?;
        d.set_item("roll_share", out1(py, rows.roll_share))?;
        d.set_item("roll_share_std", out1(py, rows.roll_share_std))?;
        d.set_item("rolling_radius_scale", out1(py, rows.rolling_radius_scale))?;
        d.set_item("rolling_radius_scale_std", out1(py, rows.rolling_radius_scale_std))?;
        if let Some(o) = rows.derived {
            d.set_item("ax", out1(py, o.ax))?;
            d.set_item("ay", out1(py, o.ay))?;
            d.set_item("ay_sensor", out1(py, o.ay_sensor))?;
            d.set_item("ax_sensor", out1(py, o.ax_sensor))?;
            d.set_item("pitch", out1(py, o.pitch))?;
            d.set_item("ltr", out1(py, o.ltr))?;
            d.set_item("fz", out2(py, o.fz, NW)?)?;
        }
        Ok(d)
    }

    /// The loop of `run` timed inside Rust on a copy of this filter (the filter itself is
    /// not changed): the wall time [s] of the loop alone, without Python in between.
    fn _bench_run_rust<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<f64> {
        let inp = inputs(t, u, z)?;
        let (tv, uv, zv) = (inp.t.as_array(), inp.u.as_array(), inp.z.as_array());
        let mut est = self.est.clone();
        let mut last_t = self.last_t;
        let secs = py.detach(|| {
            let mut rows = Rows::with_capacity(tv.len(), false);
            let start = Instant::now();
            run_loop(&mut est, &mut last_t, tv, uv, zv, None, None, &mut rows);
            let s = start.elapsed().as_secs_f64();
            drop(rows);
            s
        });
        Ok(secs)
    }

    /// The model linearised at `(x, u, p)` (default `p`: the current estimate) over `dt`,
    /// with this filter's vehicle, tyre, slip mode and integrator (as `dekf.linearize`).
    #[pyo3(signature = (x, u, p=None, dt=0.01))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        p: Option<&Bound<'py, PyAny>>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = match p {
            Some(p) => fixed::<NP>(p, "p")?,
            None => core::array::from_fn(|i| self.est.estimate().params[i]),
        };
        let integ = self.est.integrator();
        Ok(lin_dict(py, &self.est.model(), integ, state(x, "x")?, fixed::<NU>(u, "u")?, p, dt)?)
    }

    /// Freezes (`True`) or resumes (`False`) the parameter filter.
    fn freeze(&mut self, frozen: bool) {
        self.est.freeze(frozen);
    }

    /// Back to the initial state and parameters (and the settings' freeze flag); the next
    /// `run` starts a new time line.
    fn reset(&mut self) {
        self.est.reset();
        if self.freeze_on_reset {
            self.est.freeze(true);
        }
        self.last_t = None;
    }

    /// Restarts the state at speed `vx` [m/s], keeping the parameters.
    fn reset_state(&mut self, vx: f64) -> PyResult<()> {
        self.est.reset_state(vx).map_err(BindError::from)?;
        Ok(())
    }

    /// The state estimate `[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_of(py, &self.est.estimate().state)
    }

    /// The state standard deviations: of the state filter's covariance plus the parameters'
    /// share (`state_cov`).
    #[getter]
    fn state_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_of(py, &self.est.estimate().state_std)
    }

    /// The parameter estimate `[mass, b, hs, iz, ix]` (coupled: iz, ix derived).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_of(py, &self.est.estimate().params)
    }

    /// The parameter standard deviations.
    #[getter]
    fn params_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_of(py, &self.est.estimate().params_std)
    }

    /// The state covariance (7, 7), layout of `state`: the state filter's own plus the
    /// parameters' share `S P_p S^T` (`S` the state's sensitivity to the parameters).
    #[getter]
    fn state_cov<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c: SMatrix<f64, NX, NX> = self.est.state_cov();
        Ok(mat(py, &c)?)
    }

    /// The parameter covariance (5, 5) of `[mass, b, hs, iz, ix]` (coupled: propagated
    /// through the coupling's Jacobian).
    #[getter]
    fn param_cov<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c: SMatrix<f64, NP, NP> = self.est.param_cov();
        Ok(mat(py, &c)?)
    }

    /// Whether the parameter filter is frozen (by the caller or on convergence).
    #[getter]
    fn frozen(&self) -> bool {
        self.est.freeze_state() != Freeze::Active
    }

    /// `"active"`, `"by-caller"` or `"converged"`.
    #[getter]
    fn freeze_state(&self) -> &'static str {
        freeze_name(self.est.freeze_state())
    }

    /// Successful steps since construction or reset.
    #[getter]
    fn steps(&self) -> u64 {
        self.est.steps()
    }

    /// The time [s] of the last sample `run` accepted (None before the first).
    #[getter]
    fn time(&self) -> Option<f64> {
        self.last_t
    }

    /// The vehicle data (a copy).
    #[getter]
    fn vehicle(&self) -> PyVehicleParams {
        self.vehicle.clone()
    }

    /// The tyre (a copy).
    #[getter]
    fn tire(&self) -> PyTire {
        self.tire.clone()
    }

    /// The settings (a copy).
    #[getter]
    fn settings(&self) -> PySettings {
        self.settings.clone()
    }

    /// The filter's arithmetic: `"f64"` or `"f32"`.
    #[getter]
    fn precision(&self) -> &'static str {
        self.est.precision().name()
    }

    fn __repr__(&self) -> String {
        let coupling = if self.est.is_coupled() { "parallel-axis" } else { "independent" };
        format!(
            "DualEkf(coupling={coupling:?}, steps={}, freeze={:?}, precision={:?})",
            self.steps(),
            self.freeze_state(),
            self.precision()
        )
    }
}
