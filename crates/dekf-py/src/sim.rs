//! `simulate`: the truth simulator (`dekf_core::sim`), as `dekf simulate` configures it.

use crate::arrays::{out1, out2};
use crate::error::{BindError, BindResult};
use clap::ValueEnum;
use dekf_cli::cli::{FormatArg, LoadArg, ManeuverArg, RoadArg};
use dekf_cli::commands::simulate::{load_case, maneuver_name, write_log};
use dekf_core::sim::{Maneuver, SimConfig, SimRun};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A CLI value name (`dlc`, `load1`, `json`, ...) of a clap value enum.
pub fn parse_enum<T: ValueEnum>(what: &str, name: &str) -> BindResult<T> {
    T::from_str(name, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| format!("{:?}", p.get_name())))
            .collect();
        BindError::Value(format!("{what} {name:?}: must be one of {}", names.join(", ")))
    })
}

/// Where the simulated sensors sit and how late the inputs are (`dekf simulate
/// --imu-position`, `--latency-*`).
#[derive(Clone, Copy, Debug, Default)]
struct Placement {
    imu_position: Option<[f64; 3]>,
    /// How the IMU's axes are turned (`dekf simulate --imu-rotation`).
    imu_rotation: dekf_core::vehicle::ImuRotation,
    /// Wheel speeds, steering, torques [s].
    latency: [f64; 3],
    /// The road (`dekf simulate --road`).
    road: RoadArg,
}

fn run_sim(
    maneuver: ManeuverArg,
    load: LoadArg,
    seed: u64,
    rate: f64,
    place: Placement,
) -> BindResult<SimRun> {
    // The same configuration as `dekf simulate` (dekf_cli::commands::simulate::run_sim),
    // built here to keep the simulator's typed errors.
    if !(rate.is_finite() && rate > 0.0 && rate <= 1000.0) {
        return Err(BindError::Value(format!("rate = {rate}: must be in (0, 1000] Hz")));
    }
    let m = Maneuver::from_name(maneuver_name(maneuver))?;
    let mut cfg = SimConfig::new(m, load_case(load), seed);
    cfg.rate_hz = rate;
    cfg.sim_rate_hz = (1000.0 / rate).ceil() * rate;
    cfg.sensors.imu_position = place.imu_position;
    cfg.sensors.imu_rotation = place.imu_rotation;
    let [w, s, t] = place.latency;
    (cfg.sensors.wheel_speed_latency, cfg.sensors.steering_latency) = (w, s);
    cfg.sensors.torque_latency = t;
    cfg.road = place.road.spec();
    Ok(dekf_core::sim::simulate(&cfg)?)
}

/// Runs the truth simulator: manoeuvre `"dlc"`, `"constant-radius"`, `"accel-brake"`,
/// `"sine"` or `"route"`, load `"unladen"`, `"load1"` or `"load2"`. With `output`, also
/// writes the log (MCAP, `format` `"json"` or `"ros2"`) as `dekf simulate` does.
/// `imu_position` `[x, y, z]` [m] bolts the IMU to the body there (forward of the front axle,
/// left, above the axle plane; `dekf simulate --imu-position`) instead of at the sprung CoG;
/// `latency_wheels`, `latency_steering`, `latency_torques` [s] make those readings that much
/// older than the IMU sample they come with (`dekf simulate --latency-*`; 0 to 0.25).
/// `road` `"level"` (default) or `"designed"` (`dekf simulate --road`: crossfall,
/// superelevation, grades); `truth_road (n, 2)` is the road's `[grade, bank]` [rad] under the
/// van (grade positive uphill, bank positive right side down). `imu_rotation` `[roll, pitch,
/// yaw]` [rad] turns the IMU's axes on the body (`dekf simulate --imu-rotation`): the log then
/// carries its readings in its own axes, and `z` is them taken back into the body's.
#[pyfunction]
#[pyo3(signature = (maneuver, load, seed=1, rate=100.0, output=None, format="json", torques=true,
    *, imu_position=None, latency_wheels=0.0, latency_steering=0.0, latency_torques=0.0,
    road="level", road_channel=true, imu_rotation=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    maneuver: &str,
    load: &str,
    seed: u64,
    rate: f64,
    output: Option<PathBuf>,
    format: &str,
    torques: bool,
    imu_position: Option<[f64; 3]>,
    latency_wheels: f64,
    latency_steering: f64,
    latency_torques: f64,
    road: &str,
    road_channel: bool,
    imu_rotation: Option<[f64; 3]>,
) -> PyResult<Bound<'py, PyDict>> {
    let m: ManeuverArg = parse_enum("maneuver", maneuver)?;
    let mount = imu_rotation.map_or(
        dekf_core::vehicle::ImuRotation::IDENTITY,
        dekf_core::vehicle::ImuRotation::from_array,
    );
    let road: RoadArg = parse_enum("road", road)?;
    let l: LoadArg = parse_enum("load", load)?;
    let f: FormatArg = parse_enum("format", format)?;
    let run = py.detach(|| -> BindResult<SimRun> {
        let place = Placement {
            imu_position,
            imu_rotation: mount,
            latency: [latency_wheels, latency_steering, latency_torques],
            road,
        };
        let run = run_sim(m, l, seed, rate, place)?;
        if let Some(p) = &output {
            let label = format!("{maneuver} {load} seed {seed} (dekf Python package)");
            write_log(&run, f, p, &label, torques, road_channel).map_err(BindError::Log)?;
        }
        Ok(run)
    })?;
    let ratio = run.config.vehicle.vehicle.steering_ratio;
    let n = run.records.len();
    let mut t = Vec::with_capacity(n);
    let mut swa = Vec::with_capacity(n);
    let mut ws = Vec::with_capacity(n * 4);
    let mut imu = Vec::with_capacity(n * 4);
    let mut u = Vec::with_capacity(n * 5);
    let mut ts = Vec::with_capacity(n * 5);
    let f1 = |_: ()| Vec::<f64>::with_capacity(n);
    let (mut beta, mut ay, mut ax, mut ays, mut axs, mut ltr, mut rwa, mut pitch) =
        (f1(()), f1(()), f1(()), f1(()), f1(()), f1(()), f1(()), f1(()));
    let (mut px, mut py_, mut yaw, mut vref) = (f1(()), f1(()), f1(()), f1(()));
    let mut troad = Vec::with_capacity(n * 2);
    let mut troad_rate = Vec::with_capacity(n);
    let mut fz = Vec::with_capacity(n * 4);
    let mut tws = Vec::with_capacity(n * 4);
    let mut wt = Vec::with_capacity(n * 4);
    let mut twt = Vec::with_capacity(n * 4);
    let mut tfy = Vec::with_capacity(n * 4);
    let mut talpha = Vec::with_capacity(n * 4);
    let mut tkappa = Vec::with_capacity(n * 4);
    for r in &run.records {
        t.push(r.t);
        swa.push(r.steering_wheel_angle);
        ws.extend_from_slice(&r.wheel_speeds);
        let i = &r.imu;
        let nan = f64::NAN;
        let z = dekf_cli::boundary::imu_measurement(
            [i.ax, i.ay, i.az.unwrap_or(nan)],
            [i.roll_rate, i.pitch_rate.unwrap_or(nan), i.yaw_rate],
            &mount,
        );
        imu.extend_from_slice(z.as_slice());
        let ui = dekf_cli::boundary::input(r.steering_wheel_angle, r.wheel_speeds, ratio);
        u.extend_from_slice(ui.as_slice());
        let tr = &r.truth;
        ts.extend_from_slice(&[tr.vx, tr.vy, tr.yaw_rate, tr.roll, tr.roll_rate]);
        beta.push(tr.sideslip);
        ay.push(tr.ay);
        ax.push(tr.ax);
        ays.push(tr.ay_sensor);
        axs.push(tr.ax_sensor);
        ltr.push(tr.ltr);
        rwa.push(tr.road_wheel_angle);
        pitch.push(tr.pitch);
        px.push(tr.x);
        py_.push(tr.y);
        yaw.push(tr.yaw);
        vref.push(tr.v_ref);
        troad.extend_from_slice(&[tr.road_grade, tr.road_bank]);
        troad_rate.push(tr.road_bank_rate);
        fz.extend_from_slice(&tr.fz);
        tws.extend_from_slice(&tr.wheel_speeds);
        wt.extend_from_slice(&r.wheel_torques);
        twt.extend_from_slice(&tr.wheel_torques);
        tfy.extend_from_slice(&tr.tire_fy);
        talpha.extend_from_slice(&tr.alpha);
        tkappa.extend_from_slice(&tr.kappa);
    }
    let d = PyDict::new(py);
    d.set_item("t", out1(py, t))?;
    d.set_item("steering_wheel_angle", out1(py, swa))?;
    d.set_item("wheel_speeds", out2(py, ws, 4)?)?;
    d.set_item("wheel_torques", out2(py, wt, 4)?)?;
    d.set_item("imu", out2(py, imu.clone(), 4)?)?;
    d.set_item("z", out2(py, imu, 4)?)?;
    d.set_item("u", out2(py, u, 5)?)?;
    d.set_item("truth_state", out2(py, ts, 5)?)?;
    d.set_item("truth_sideslip", out1(py, beta))?;
    d.set_item("truth_ax", out1(py, ax))?;
    d.set_item("truth_ay", out1(py, ay))?;
    d.set_item("truth_ax_sensor", out1(py, axs))?;
    d.set_item("truth_ay_sensor", out1(py, ays))?;
    d.set_item("truth_ltr", out1(py, ltr))?;
    d.set_item("truth_road_wheel_angle", out1(py, rwa))?;
    d.set_item("truth_pitch", out1(py, pitch))?;
    d.set_item("truth_x", out1(py, px))?;
    d.set_item("truth_y", out1(py, py_))?;
    d.set_item("truth_yaw", out1(py, yaw))?;
    d.set_item("truth_v_ref", out1(py, vref))?;
    d.set_item("truth_road", out2(py, troad, 2)?)?;
    d.set_item("truth_road_rate", out1(py, troad_rate))?;
    d.set_item("truth_fz", out2(py, fz, 4)?)?;
    d.set_item("truth_wheel_speeds", out2(py, tws, 4)?)?;
    d.set_item("truth_wheel_torques", out2(py, twt, 4)?)?;
    d.set_item("truth_tire_fy", out2(py, tfy, 4)?)?;
    d.set_item("truth_alpha", out2(py, talpha, 4)?)?;
    d.set_item("truth_kappa", out2(py, tkappa, 4)?)?;
    let p = run.truth_params;
    let tp = PyDict::new(py);
    tp.set_item("mass", p.mass)?;
    tp.set_item("b", p.b)?;
    tp.set_item("hs", p.hs)?;
    tp.set_item("iz", p.iz)?;
    tp.set_item("ix", p.ix)?;
    d.set_item("truth_params", tp)?;
    let b = run.imu_bias;
    d.set_item("imu_bias", out1(py, vec![b[3], b[1], b[2], b[0]]))?;
    // The torque sensor reads `(1 + e) T`: the relative errors `[drive, brake]`.
    d.set_item("torque_gain_error", out1(py, run.torque_gain_error.to_vec()))?;
    // The plant's front share of the roll stiffness (the estimator starts from its own).
    d.set_item("front_roll_share", run.config.vehicle.front_roll_share)?;
    d.set_item("steering_ratio", ratio)?;
    d.set_item("maneuver", maneuver)?;
    d.set_item("load", load)?;
    d.set_item("seed", seed)?;
    d.set_item("rate", run.config.rate_hz)?;
    Ok(d)
}

/// One scored filter run as a dict (`dekf_core::sim::validation::CaseResult`).
fn case_dict<'py>(
    py: Python<'py>,
    r: &dekf_core::sim::validation::CaseResult,
) -> PyResult<Bound<'py, PyDict>> {
    use dekf_core::sim::validation::RMS_NAMES;
    let d = PyDict::new(py);
    d.set_item("param_err_pct", out1(py, r.param_err_pct.to_vec()))?;
    d.set_item("param_std_pct", out1(py, r.param_std_pct.to_vec()))?;
    d.set_item("inside_2sigma", r.inside_2sigma.to_vec())?;
    d.set_item("gain_err_pct", out1(py, r.gain_err_pct.to_vec()))?;
    d.set_item("gain_inside_2sigma", r.gain_inside_2sigma.to_vec())?;
    let rms = PyDict::new(py);
    for (k, v) in RMS_NAMES.iter().zip(r.rms) {
        rms.set_item(k, v)?;
    }
    d.set_item("rms", rms)?;
    d.set_item("nees", r.nees)?;
    d.set_item("failed", r.failed)?;
    d.set_item("steps", r.steps)?;
    Ok(d)
}

/// The validation of one case, scored exactly as the Rust validation
/// (`dekf_core::sim::validation::run_case`, used by `examples/validate.rs` and the CI
/// targets): simulates `maneuver` with `load` and noise `seed`, runs the estimator
/// (`vehicle`, `tire`, `settings`: defaults as `DualEkf`) with and without the parameter
/// update. Returns `{"with": case, "without": case}`, each with `param_err_pct` (5,),
/// `param_std_pct` (5,), `inside_2sigma` (5 bools), `gain_err_pct` (2,: the torque gains
/// `[drive, brake]` against the ones that undo the simulated sensor's errors),
/// `gain_inside_2sigma` (2 bools), `rms` (dict: ax, ay, roll_rate, roll, yaw_rate, sideslip;
/// SI), `nees`, `failed`, `steps`. `imu_position` places the simulated IMU as in
/// [`simulate`]; the estimator reads it where `vehicle.imu_position` says (give both the same
/// position, or leave one out to see what ignoring it costs). `road` drives on that road as
/// [`simulate`]; `road_known = True` gives the estimator the simulated road at every sample
/// (`RoadKnowledge::Truth`, a perfect map), else it takes the road as level.
#[pyfunction]
#[pyo3(signature = (maneuver, load, seed=1, *, vehicle=None, tire=None, settings=None,
    imu_position=None, road="level", road_known=false))]
#[allow(clippy::too_many_arguments)]
pub fn validate<'py>(
    py: Python<'py>,
    maneuver: &str,
    load: &str,
    seed: u64,
    vehicle: Option<PyRef<'py, crate::params::PyVehicleParams>>,
    tire: Option<PyRef<'py, crate::tire::PyTire>>,
    settings: Option<PyRef<'py, crate::params::PySettings>>,
    imu_position: Option<[f64; 3]>,
    road: &str,
    road_known: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use dekf_core::sim::validation::{run_case_with, RoadKnowledge};
    let m: ManeuverArg = parse_enum("maneuver", maneuver)?;
    let road: RoadArg = parse_enum("road", road)?;
    let known = if road_known { RoadKnowledge::Truth } else { RoadKnowledge::None };
    let l: LoadArg = parse_enum("load", load)?;
    let vehicle = vehicle.map(|v| v.clone()).unwrap_or_else(crate::params::PyVehicleParams::thesis);
    let tire = tire.map(|t| t.clone()).unwrap_or_else(crate::tire::PyTire::thesis_tire);
    let settings =
        settings.map(|s| s.clone()).unwrap_or_else(crate::params::PySettings::default_settings);
    let (model, core_settings) = crate::filter::model_and_settings(&vehicle, &tire, &settings)?;
    let (with, without) = py.detach(|| -> BindResult<_> {
        let place = Placement { imu_position, road, ..Placement::default() };
        let run = run_sim(m, l, seed, 100.0, place)?;
        let with = run_case_with(&run, model.clone(), &core_settings, true, known, None)?;
        let without = run_case_with(&run, model, &core_settings, false, known, None)?;
        Ok((with, without))
    })?;
    let d = PyDict::new(py);
    d.set_item("with", case_dict(py, &with)?)?;
    d.set_item("without", case_dict(py, &without)?)?;
    Ok(d)
}
