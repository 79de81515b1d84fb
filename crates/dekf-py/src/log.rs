//! `read_log` (the input channels of a log, via `dekf_cli::log::read::InputReader`),
//! `replay` (`dekf_cli::commands::replay::run`) and `calibrate_imu`
//! (`dekf_cli::commands::calibrate::calibrate`).

use crate::arrays::{out1, out2};
use crate::error::{BindError, BindResult};
use crate::sim::parse_enum;
use dekf_cli::cli::{CalibrateImuArgs, ReplayArgs, TimeSource};
use dekf_cli::log::read::{InputHold, InputReader, Payload, Topics, DEFAULT_ROAD};
use dekf_core::vehicle::ImuRotation;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Default)]
struct LogArrays {
    t_ns: Vec<u64>,
    z: Vec<f64>,
    swa: Vec<f64>,
    wheels: Vec<f64>,
    torques: Vec<f64>,
    road: Vec<f64>,
    valid: Vec<bool>,
    truth_ns: Vec<u64>,
    truth: BTreeMap<String, Vec<f64>>,
    warnings: Vec<String>,
}

fn read(
    path: &Path,
    topics: Topics,
    ts: TimeSource,
    imu_rotation: ImuRotation,
) -> BindResult<LogArrays> {
    let mut r = InputReader::open(path, topics, ts).map_err(BindError::Log)?;
    let mut a = LogArrays::default();
    let mut inputs = InputHold::default();
    while let Some(ev) = r.next_event().map_err(BindError::Log)? {
        match ev.payload {
            // The replay's sample-and-hold: a non-finite input message is skipped.
            Payload::Inputs { wheels, steering, torques } => {
                inputs.take_inputs(ev.time_ns, wheels, steering, torques);
            }
            Payload::Road { grade, bank, bank_rate } => {
                // As the replay: a rejected message is skipped, the held road kept.
                let _ = inputs.update_road(ev.time_ns, grade, bank, bank_rate);
            }
            Payload::Imu { accel, rate } => {
                let t = ev.time_ns;
                a.t_ns.push(t);
                let z = dekf_cli::boundary::imu_measurement(accel, rate, &imu_rotation);
                a.z.extend(z.iter().map(|v| if v.is_finite() { *v } else { f64::NAN }));
                a.swa.push(inputs.steering().unwrap_or(f64::NAN));
                a.wheels.extend_from_slice(&inputs.wheels().unwrap_or([f64::NAN; 4]));
                a.torques.extend_from_slice(&inputs.torques_at(t).unwrap_or([f64::NAN; 4]));
                let road = inputs.road_at(t).map(|r| [r.grade, r.bank, r.bank_rate]);
                a.road.extend_from_slice(&road.unwrap_or([f64::NAN; 3]));
                a.valid.push(inputs.at(t).is_some());
            }
            Payload::Truth(m) => {
                a.truth_ns.push(ev.time_ns);
                if let Ok(serde_json::Value::Object(map)) = serde_json::to_value(&m) {
                    for (k, v) in map {
                        if let Some(x) = v.as_f64() {
                            a.truth.entry(k).or_default().push(x);
                        }
                    }
                }
            }
            Payload::Other => {}
        }
    }
    a.warnings = r.warnings.clone();
    if a.t_ns.is_empty() {
        return Err(BindError::Log(anyhow::anyhow!(
            "{}: no IMU messages on the IMU topic",
            path.display()
        )));
    }
    Ok(a)
}

/// Reads the input channels of a dekf log: one row per IMU sample (in time order) with the
/// wheel speeds and steering-wheel angle held at that time, as the replay sees them.
/// `latency`: the channels' transport delays [s] by the keys of the configuration's
/// `[latency]` section (`imu`, `wheels`, `steering`, `torques`), undone as the replay does.
/// `imu_rotation`: the IMU's mounting `[roll, pitch, yaw]` [rad] (the configuration's
/// `[vehicle] imu_rotation`), by which the rows' measurements are taken into the body's axes.
#[pyfunction]
#[pyo3(signature = (path, *, topic_imu=None, topic_wheels=None, topic_steering=None,
    topic_truth=None, time_source="log", steering_ratio=None, topic_torques=None, latency=None,
    topic_road=None, imu_rotation=None))]
#[allow(clippy::too_many_arguments)]
pub fn read_log<'py>(
    py: Python<'py>,
    path: PathBuf,
    topic_imu: Option<String>,
    topic_wheels: Option<String>,
    topic_steering: Option<String>,
    topic_truth: Option<String>,
    time_source: &str,
    steering_ratio: Option<f64>,
    topic_torques: Option<String>,
    latency: Option<BTreeMap<String, f64>>,
    topic_road: Option<String>,
    imu_rotation: Option<[f64; 3]>,
) -> PyResult<Bound<'py, PyDict>> {
    let ts: TimeSource = parse_enum("time_source", time_source)?;
    let mount = imu_rotation.map_or(ImuRotation::IDENTITY, ImuRotation::from_array);
    mount.validate().map_err(BindError::Core)?;
    let ratio = steering_ratio
        .unwrap_or(dekf_core::vehicle::VehicleParams::<f64>::default().steering_ratio);
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(BindError::Value(format!("steering_ratio = {ratio}: must be > 0")).into());
    }
    let mut section = dekf_cli::config::LatencySection::default();
    for (k, v) in latency.unwrap_or_default() {
        let slot = match k.as_str() {
            "imu" => &mut section.imu,
            "wheels" => &mut section.wheels,
            "steering" => &mut section.steering,
            "torques" => &mut section.torques,
            _ => {
                let keys = "\"imu\", \"wheels\", \"steering\", \"torques\"";
                let e = format!("latency key {k:?}: must be one of {keys}");
                return Err(BindError::Value(e).into());
            }
        };
        *slot = Some(v);
    }
    let lat = section.checked().map_err(|e| BindError::Value(format!("{e}")))?;
    let topics = Topics::new(topic_imu, topic_wheels, topic_steering, topic_truth)
        .with_torques(topic_torques)
        .with_road(Some(topic_road.unwrap_or_else(|| DEFAULT_ROAD.into())))
        .with_latency(lat);
    let a = py.detach(|| read(&path, topics, ts, mount))?;
    let t0 = a.t_ns[0];
    let rel = |ns: &[u64]| -> Vec<f64> {
        ns.iter().map(|&t| (i128::from(t) - i128::from(t0)) as f64 * 1e-9).collect()
    };
    let n = a.t_ns.len();
    let mut u = Vec::with_capacity(n * 5);
    for k in 0..n {
        let mut w = [0.0; 4];
        w.copy_from_slice(&a.wheels[4 * k..4 * k + 4]);
        u.extend_from_slice(dekf_cli::boundary::input(a.swa[k], w, ratio).as_slice());
    }
    let d = PyDict::new(py);
    d.set_item("t", out1(py, rel(&a.t_ns)))?;
    d.set_item("t_ns", out1(py, a.t_ns.clone()))?;
    d.set_item("t0_ns", t0)?;
    d.set_item("imu", out2(py, a.z.clone(), 4)?)?;
    d.set_item("z", out2(py, a.z, 4)?)?;
    d.set_item("steering_wheel_angle", out1(py, a.swa))?;
    d.set_item("wheel_speeds", out2(py, a.wheels, 4)?)?;
    d.set_item("wheel_torques", out2(py, a.torques, 4)?)?;
    d.set_item("road", out2(py, a.road, 3)?)?;
    d.set_item("u", out2(py, u, 5)?)?;
    d.set_item("valid", out1(py, a.valid))?;
    d.set_item("warnings", a.warnings)?;
    if !a.truth_ns.is_empty() {
        let tr = PyDict::new(py);
        tr.set_item("t", out1(py, rel(&a.truth_ns)))?;
        tr.set_item("t_ns", out1(py, a.truth_ns))?;
        for (k, v) in a.truth {
            tr.set_item(k, out1(py, v))?;
        }
        d.set_item("truth", tr)?;
    } else {
        d.set_item("truth", py.None())?;
    }
    Ok(d)
}

/// Replays a log through the filter exactly as `dekf replay` does (quietly) and returns its
/// summary (the `--summary-json` document) as a dict.
#[pyfunction]
#[pyo3(signature = (path, output=None, *, freeze_params=false, vehicle=None, tire=None,
    csv=None, summary_json=None, outputs_only=false, time_source="log", topic_imu=None,
    topic_wheels=None, topic_steering=None, topic_truth=None, topic_torques=None,
    compression="zstd", topic_road=None, no_road=false, filter_precision="f64",
    calibrate_imu=false))]
pub fn replay<'py>(
    py: Python<'py>,
    path: PathBuf,
    output: Option<PathBuf>,
    freeze_params: bool,
    vehicle: Option<PathBuf>,
    tire: Option<PathBuf>,
    csv: Option<PathBuf>,
    summary_json: Option<PathBuf>,
    outputs_only: bool,
    time_source: &str,
    topic_imu: Option<String>,
    topic_wheels: Option<String>,
    topic_steering: Option<String>,
    topic_truth: Option<String>,
    topic_torques: Option<String>,
    compression: &str,
    topic_road: Option<String>,
    no_road: bool,
    filter_precision: &str,
    calibrate_imu: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let ts: TimeSource = parse_enum("time_source", time_source)?;
    let compression = parse_enum("compression", compression)?;
    let filter_precision = parse_enum("filter_precision", filter_precision)?;
    let args = ReplayArgs {
        log: path,
        output,
        vehicle,
        tire,
        csv,
        summary_json,
        freeze_params,
        outputs_only,
        time_source: ts,
        topic_imu,
        topic_wheels,
        topic_steering,
        topic_truth,
        topic_torques,
        topic_road,
        no_road,
        compression,
        filter_precision,
        calibrate_imu,
    };
    let text = py.detach(|| -> BindResult<String> {
        // The configuration first, so that its errors are ConfigError, not LogError.
        dekf_cli::config::load(args.vehicle.as_deref(), args.tire.as_deref())
            .map_err(BindError::Config)?;
        let summary = dekf_cli::commands::replay::run(&args, true).map_err(BindError::Log)?;
        serde_json::to_string(&summary)
            .map_err(|e| BindError::Log(anyhow::anyhow!("cannot encode the summary: {e}")))
    })?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Finds the IMU's mounting orientation from a drive as `dekf calibrate-imu` does and returns
/// its result (the `--json` document) as a dict: `imu_rotation` (`roll`, `pitch`, `yaw`, each
/// `value` and `std` [rad] and `determined`), `suggested` (the `[vehicle] imu_rotation` to
/// configure), the windows used and the checks.
#[pyfunction]
#[pyo3(signature = (path, *, vehicle=None, time_source="log", topic_imu=None,
    topic_wheels=None, topic_steering=None))]
pub fn calibrate_imu<'py>(
    py: Python<'py>,
    path: PathBuf,
    vehicle: Option<PathBuf>,
    time_source: &str,
    topic_imu: Option<String>,
    topic_wheels: Option<String>,
    topic_steering: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let time_source: TimeSource = parse_enum("time_source", time_source)?;
    let args = CalibrateImuArgs {
        log: path,
        vehicle,
        json: None,
        time_source,
        topic_imu,
        topic_wheels,
        topic_steering,
    };
    let text = py.detach(|| -> BindResult<String> {
        // The configuration first, so that its errors are ConfigError, not LogError.
        let cfg =
            dekf_cli::config::load(args.vehicle.as_deref(), None).map_err(BindError::Config)?;
        let (cal, _) =
            dekf_cli::commands::calibrate::calibrate(&args, &cfg).map_err(BindError::Log)?;
        serde_json::to_string(&cal)
            .map_err(|e| BindError::Log(anyhow::anyhow!("cannot encode the result: {e}")))
    })?;
    py.import("json")?.call_method1("loads", (text,))
}
