//! `dekf replay`: stream a log through the Dual EKF and write the estimates.
//!
//! # Synchronisation (documented behaviour)
//! - Each IMU sample is one filter step; the latest wheel speeds and steering-wheel angle are
//!   the input (sample and hold, [`InputHold`]). IMU samples before the first wheel and
//!   steering samples, or whose inputs are older than
//!   [`crate::log::read::MAX_INPUT_AGE_NS`], are skipped and counted.
//! - Time going backwards or standing still (a step `dt <= 0`) skips the sample (counted).
//! - A gap longer than `max_gap` (configuration, default 0.5 s) restarts the state filter at
//!   the wheel-speed speed and keeps the parameters (counted as a reset).
//! - NaN or infinite IMU components are missing (the others are fused; counted per channel);
//!   a wheel or steering message with a non-finite value is skipped (counted), the previous
//!   input stays.
//! - A filter step that fails numerically leaves the filter unchanged (counted, warned).

use crate::boundary;
use crate::cli::FilterPrecision;
use crate::cli::{CalibrateImuArgs, ReplayArgs, ReplayCommand};
use crate::commands::calibrate::{self, Calibration};
use crate::config::{self, Config};
use crate::estimator::AnyEstimator;
use crate::log::json::{self as schema, Precision, Stamp};
use crate::log::read::{
    Event, InputHold, InputReader, Payload, RoadRejected, ThreadedReader, Topics, DEFAULT_ROAD,
};
use crate::log::write::{write_json, AtomicFile, McapOut, ThreadedMcapOut};
use anyhow::{Context, Result};
use dekf_core::filter::{Decision, Freeze, VehicleReport};
use dekf_core::vehicle::state::{px, sx, yx, NP, NV, NY};
use dekf_core::vehicle::{ImuRotation, Road};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::SVector;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Reporting threshold of "converged": the relative standard deviation below which a
/// parameter counts as converged in the summary `[mass, b, hs, iz, ix]`.
pub const CONVERGED_REL_STD: [f64; NP] = [0.02, 0.02, 0.05, 0.05, 0.05];

/// Counters per input topic.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TopicCounts {
    /// Messages seen.
    pub messages: u64,
    /// Used as filter input or measurement.
    pub used: u64,
    /// Skipped: non-finite values.
    pub non_finite: u64,
    /// Skipped: time going backwards or repeated.
    pub time_backwards: u64,
    /// IMU only: skipped because the inputs were missing or stale.
    pub waiting_for_inputs: u64,
    /// Road only: skipped because the grade or bank is beyond what the model takes
    /// (`dekf_core::vehicle::MAX_ROAD_ANGLE`, 45 degrees).
    pub out_of_range: u64,
}

/// Errors against the truth channel. Truth and estimate of one sample time meet in either
/// order: each side keeps its latest sample, and a pair within 1 ms is counted once. The
/// sideslip, undefined at standstill, is compared only while the true speed exceeds
/// [`SIDESLIP_MIN_SPEED`].
#[derive(Default)]
struct TruthAcc {
    n: u64,
    n_beta: u64,
    sq: [f64; 6],
    last: Option<schema::TruthMsg>,
    last_estimate: Option<(u64, [f64; 6])>,
    last_matched: Option<u64>,
}

impl TruthAcc {
    fn try_match(&mut self) {
        let (Some(tr), Some((te, est))) = (&self.last, self.last_estimate) else { return };
        let Some(tt) = tr.timestamp.to_nanos() else { return };
        if te.abs_diff(tt) > 1_000_000 || self.last_matched == Some(te) {
            return;
        }
        let tru = [tr.vx, tr.vy, tr.yaw_rate, tr.roll, tr.roll_rate, tr.sideslip];
        for i in 0..5 {
            self.sq[i] += (est[i] - tru[i]).powi(2);
        }
        if tr.vx.abs() > SIDESLIP_MIN_SPEED {
            self.sq[5] += (est[5] - tru[5]).powi(2);
            self.n_beta += 1;
        }
        self.n += 1;
        self.last_matched = Some(te);
    }
}

/// Speed above which the sideslip is compared with the truth [m/s].
pub const SIDESLIP_MIN_SPEED: f64 = 2.0;

const TRUTH_STATES: [&str; 6] = ["vx", "vy", "yaw_rate", "roll", "roll_rate", "sideslip"];

/// The result of a replay (also the `--summary-json` document).
#[derive(Debug, Serialize)]
pub struct Summary {
    /// Filter steps.
    pub steps: u64,
    /// The estimator's arithmetic, `f64` or `f32` (`--filter-precision`).
    pub filter_precision: &'static str,
    /// Filter steps that had fresh wheel torques (the filter uses them for `ax` when
    /// `[filter] drive_torque` is on and the van moves and accelerates enough).
    pub steps_with_torques: u64,
    /// Filter steps whose model took the road (grade, bank) from the road topic; the others
    /// took a level road.
    pub steps_with_road: u64,
    /// Span of the filtered IMU samples [s].
    pub duration_s: f64,
    /// Final parameters: value and standard deviation, SI.
    pub params: BTreeMap<String, ParamSummary>,
    /// Final torque sensor gains `drive`, `brake` [-]: value and standard deviation (the
    /// wheels see the gain times the measured torque; 1 with its prior standard deviation when
    /// the log had no usable torques, 1 with standard deviation 0 when `[filter] torque_gain`
    /// is off).
    pub torque_gains: BTreeMap<String, GainSummary>,
    /// Final front axle's share of the roll stiffness and damping [-]: value and standard
    /// deviation (the configuration's value with standard deviation 0 when `[filter]
    /// roll_share` is off).
    pub roll_share: GainSummary,
    /// Final rolling-radius scale [-]: the wheels roll at this times the tyre's radius (1 with
    /// standard deviation 0 when `[filter] rolling_radius_scale` is off).
    pub rolling_radius_scale: GainSummary,
    /// Rejections and skips.
    pub rejected: BTreeMap<String, u64>,
    /// Per-topic counts.
    pub topics: BTreeMap<String, TopicCounts>,
    /// NIS statistics.
    pub nis: NisSummary,
    /// RMS errors of the states against the truth channel, and final parameter errors [%]
    /// (only when the log has truth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_vs_truth: Option<BTreeMap<String, f64>>,
    /// Final parameter errors against truth [%] (only with truth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub param_error_pct: Option<BTreeMap<String, f64>>,
    /// What the accelerometer read while the van stood still ([`Standstill`]; absent when it
    /// never did).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub standstill: Option<Standstill>,
    /// The IMU's mounting found from the log before the replay (`--calibrate-imu`: the
    /// `dekf calibrate-imu --json` document; the replay used its `suggested` rotation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub imu_calibration: Option<Calibration>,
    /// Warnings.
    pub warnings: Vec<String>,
    /// Wall-clock time of the replay [s].
    pub wall_s: f64,
}

/// The accelerometer's mean reading in the body's axes while the van stood still: every wheel
/// below [`STILL_WHEEL_SPEED`], the roll and yaw rates below [`STILL_RATE`], on a level road
/// (no road, or a level one, held). There it reads gravity alone, `(0, 0, g)` plus its bias
/// (0.02 m/s^2 by the default prior): a mean `ax` or `ay` above [`STILL_WARNING_ACCEL`] is an
/// IMU turned on the body (`[vehicle] imu_rotation`) or a van parked on a slope.
#[derive(Clone, Debug, Serialize)]
pub struct Standstill {
    /// IMU samples at standstill.
    pub samples: u64,
    /// Mean longitudinal specific force [m/s^2].
    pub mean_ax: f64,
    /// Mean lateral specific force [m/s^2].
    pub mean_ay: f64,
}

/// The standstill statistics of a log ([`Standstill`]): the replay's, and `dekf info`'s on
/// the IMU's own axes.
#[derive(Clone, Copy, Debug, Default)]
pub struct StandstillMeter {
    samples: u64,
    sum_ax: f64,
    sum_ay: f64,
}

impl StandstillMeter {
    /// Counts an IMU sample at `time_ns` (its measurement `z` in the body's axes) when the
    /// van stands on a level road, by the wheel speeds and road `inputs` holds then (none
    /// held: not counted).
    pub fn note(&mut self, inputs: &InputHold, time_ns: u64, z: &SVector<f64, NY>) {
        let Some((_, wheels)) = inputs.at(time_ns) else { return };
        let level = inputs.road_at(time_ns).is_none_or(|r| r.is_level());
        let still = wheels.iter().all(|w| w.abs() < STILL_WHEEL_SPEED)
            && z[yx::ROLL_RATE].abs() < STILL_RATE
            && z[yx::YAW_RATE].abs() < STILL_RATE;
        if level && still && z[yx::AX].is_finite() && z[yx::AY].is_finite() {
            self.samples += 1;
            self.sum_ax += z[yx::AX];
            self.sum_ay += z[yx::AY];
        }
    }

    /// The means, when the van stood still at all.
    #[allow(clippy::cast_precision_loss)]
    pub fn result(&self) -> Option<Standstill> {
        let n = self.samples;
        (n > 0).then(|| Standstill {
            samples: n,
            mean_ax: self.sum_ax / n as f64,
            mean_ay: self.sum_ay / n as f64,
        })
    }
}

/// Wheel speed below which a wheel stands [rad/s]: the simulator's and a typical active
/// sensor's lowest reading (0.1 m/s).
pub const STILL_WHEEL_SPEED: f64 = 0.3;
/// Roll and yaw rate below which the van stands [rad/s] (ten times the gyroscope's noise).
pub const STILL_RATE: f64 = 0.02;
/// Standstill samples before [`standstill_warning`] speaks (2 s at 100 Hz).
const STILL_WARNING_MIN_SAMPLES: u64 = 200;
/// The mean standstill `ax` or `ay` above which the replay warns [m/s^2]: `g sin(0.6 deg)`,
/// five times the accelerometer bias prior. An IMU pitched 1 deg reads 0.17 (docs/diagnosis.md
/// section 23: 2 % of mass on the double lane change if ignored).
pub const STILL_WARNING_ACCEL: f64 = 0.1;

/// A warning when the accelerometer read more than [`STILL_WARNING_ACCEL`] along x or y at
/// standstill, with the IMU angles that would explain it: an IMU pitched by `theta` (nose
/// down positive) reads `ax = -g sin(theta)` at rest, one rolled by `phi` reads `ay = g
/// sin(phi)`.
pub fn standstill_warning(s: &Standstill, g: f64) -> Option<String> {
    let (ax, ay) = (s.mean_ax, s.mean_ay);
    (s.samples >= STILL_WARNING_MIN_SAMPLES
        && (ax.abs() > STILL_WARNING_ACCEL || ay.abs() > STILL_WARNING_ACCEL))
        .then(|| {
            let pitch = (-ax / g).clamp(-1.0, 1.0).asin();
            let roll = (ay / g).clamp(-1.0, 1.0).asin();
            format!(
                "standing still ({} IMU samples) the accelerometer read ax {ax:+.3}, ay \
                 {ay:+.3} m/s^2 on average (gravity alone reads 0 there): the IMU's axes are \
                 turned on the body by about pitch {pitch:+.4} rad ({:+.2} deg), roll {roll:+.4} \
                 rad ({:+.2} deg) more than [vehicle] imu_rotation says, or the van stood on a \
                 {:.1} % slope; an IMU pitched 1 deg and ignored costs about 2 % of mass \
                 (docs/diagnosis.md section 23); `dekf calibrate-imu` finds the mounting from \
                 a drive whose IMU logs all six axes",
                s.samples,
                pitch.to_degrees(),
                roll.to_degrees(),
                100.0 * (ax.abs().max(ay.abs()) / g).clamp(-1.0, 1.0).asin().tan()
            )
        })
}

/// One parameter in the summary.
#[derive(Debug, Serialize)]
pub struct ParamSummary {
    /// Final value (SI).
    pub value: f64,
    /// Final standard deviation (SI).
    pub std: f64,
    /// Log time [s from the first sample] at which the relative standard deviation first fell
    /// below [`CONVERGED_REL_STD`], if it did.
    pub converged_at_s: Option<f64>,
}

/// One torque gain (or the roll-stiffness share) in the summary.
#[derive(Debug, Serialize)]
pub struct GainSummary {
    /// Final value [-].
    pub value: f64,
    /// Final standard deviation [-].
    pub std: f64,
}

/// NIS statistics of the state filter.
#[derive(Debug, Serialize, Default)]
pub struct NisSummary {
    /// Mean joint NIS per step.
    pub mean: f64,
    /// Mean number of fused components per step (the NIS's expected value when consistent).
    pub mean_dof: f64,
    /// Mean NIS per measurement component `[yaw_rate, ay, roll_rate, ax]` (expected 1).
    pub mean_each: [f64; NY],
}

/// The output messages of one filter step (encoded as the inner message).
enum OutMsg {
    State(schema::StateMsg),
    Params(schema::ParamsMsg),
    Innovation(schema::InnovationMsg),
    Status(schema::StatusMsg),
}

impl schema::EncodeJson for OutMsg {
    fn encode_json(&self, out: &mut Vec<u8>, p: Precision) -> serde_json::Result<()> {
        match self {
            OutMsg::State(m) => m.encode_json(out, p),
            OutMsg::Params(m) => m.encode_json(out, p),
            OutMsg::Innovation(m) => m.encode_json(out, p),
            OutMsg::Status(m) => m.encode_json(out, p),
        }
    }
}

struct OutChannels {
    state: u16,
    params: u16,
    innovation: u16,
    status: u16,
}

fn order_meta(order: &str) -> BTreeMap<String, String> {
    BTreeMap::from([("covariance_order".to_string(), order.to_string())])
}

fn default_output(log: &Path) -> PathBuf {
    let stem = log.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    log.with_file_name(format!("{stem}.dekf.mcap"))
}

fn decision_str(d: Decision) -> &'static str {
    match d {
        Decision::Used => "used",
        Decision::Missing => "missing",
        Decision::Rejected => "rejected",
    }
}

/// Runs the replay, the output's floats in the compact form ([`Precision::Compact`]). Prints
/// the summary unless `quiet`.
pub fn run(args: &ReplayArgs, quiet: bool) -> Result<Summary> {
    run_with(args, Precision::Compact, quiet)
}

/// Runs the replay as the command line asks (`--full-precision`).
pub fn run_command(cmd: &ReplayCommand, quiet: bool) -> Result<Summary> {
    let precision = if cmd.full_precision { Precision::Full } else { Precision::Compact };
    run_with(&cmd.args, precision, quiet)
}

/// `path` as the file system names it: canonical when it exists, else its canonical directory
/// and its file name (the path itself when the directory does not exist either: creating the
/// file then fails and says so).
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    match (dir.canonicalize(), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => path.to_path_buf(),
    }
}

/// Refuses outputs (`(flag, path)`) that would overwrite the input log or one another,
/// however the paths are spelled (`./`, `..`, symbolic links): the rename into place would
/// replace the recording.
pub fn check_outputs(log: &Path, outputs: &[(&str, &Path)]) -> Result<()> {
    let input = resolved(log);
    let seen: Vec<PathBuf> = outputs.iter().map(|(_, p)| resolved(p)).collect();
    for (k, ((flag, p), r)) in outputs.iter().zip(&seen).enumerate() {
        if *r == input {
            anyhow::bail!("{}: the output ({flag}) would overwrite the input", p.display());
        }
        if let Some(j) = seen[..k].iter().position(|q| q == r) {
            anyhow::bail!("{}: {} and {flag} name the same file", p.display(), outputs[j].0);
        }
    }
    Ok(())
}

/// Runs the replay, the output channels' floats written as `precision` says.
pub fn run_with(args: &ReplayArgs, precision: Precision, quiet: bool) -> Result<Summary> {
    let started = Instant::now();
    let mut cfg = config::load(args.vehicle.as_deref(), args.tire.as_deref())?;
    let topics = Topics::new(
        args.topic_imu.clone().or(cfg.topics.imu.clone()),
        args.topic_wheels.clone().or(cfg.topics.wheels.clone()),
        args.topic_steering.clone().or(cfg.topics.steering.clone()),
        args.topic_truth.clone().or(cfg.topics.truth.clone()),
    )
    .with_torques(args.topic_torques.clone().or(cfg.topics.torques.clone()))
    .with_road(road_topic(&cfg, args))
    .with_latency(cfg.latency);
    let out_path = args.output.clone().unwrap_or_else(|| default_output(&args.log));
    let mut outputs = vec![("-o", out_path.as_path())];
    outputs.extend(args.csv.as_deref().map(|p| ("--csv", p)));
    outputs.extend(args.summary_json.as_deref().map(|p| ("--summary-json", p)));
    check_outputs(&args.log, &outputs)?;
    // `--calibrate-imu`: a first pass over the log finds the IMU's mounting; the angles it
    // determines replace the configured ones.
    let imu_calibration = if args.calibrate_imu {
        let cal_args = CalibrateImuArgs {
            log: args.log.clone(),
            vehicle: args.vehicle.clone(),
            json: None,
            time_source: args.time_source,
            topic_imu: args.topic_imu.clone(),
            topic_wheels: args.topic_wheels.clone(),
            topic_steering: args.topic_steering.clone(),
        };
        let (cal, _) = calibrate::calibrate(&cal_args, &cfg).context("--calibrate-imu")?;
        cfg.imu_rotation = ImuRotation::from_array(cal.suggested);
        Some(cal)
    } else {
        None
    };
    let reader = InputReader::open(&args.log, topics.clone(), args.time_source)?;
    let mut out = McapOut::create_with(&out_path, args.compression)?;
    out.set_precision(precision);
    let ch = OutChannels {
        state: out.json_channel(
            "/dekf/state",
            schema::STATE_SCHEMA,
            &schema::schema(schema::STATE_SCHEMA).unwrap_or_default(),
            order_meta(&sx::NAMES[..NV].join(",")),
        )?,
        params: out.json_channel(
            "/dekf/params",
            schema::PARAMS_SCHEMA,
            &schema::schema(schema::PARAMS_SCHEMA).unwrap_or_default(),
            order_meta(&px::NAMES.join(",")),
        )?,
        innovation: out.json_channel(
            "/dekf/innovation",
            schema::INNOVATION_SCHEMA,
            &schema::schema(schema::INNOVATION_SCHEMA).unwrap_or_default(),
            BTreeMap::from([("measurement_order".to_string(), yx::NAMES.join(","))]),
        )?,
        status: out.json_channel(
            "/dekf/status",
            schema::STATUS_SCHEMA,
            &schema::schema(schema::STATUS_SCHEMA).unwrap_or_default(),
            BTreeMap::new(),
        )?,
    };
    let mut meta = config_metadata(&cfg, args);
    meta.insert("float_precision".into(), precision.describe().into());
    out.metadata("dekf.config", meta)?;
    // From here on the output is encoded and written on its own thread, and the input read and
    // decoded on another: this thread runs the filter.
    let mut out = ThreadedMcapOut::spawn(out)?;
    let mut reader = ThreadedReader::spawn(reader)?;
    let mut csv = match &args.csv {
        Some(p) => {
            let mut f = AtomicFile::create(p)?;
            writeln!(f.w, "{}", csv_header())?;
            Some(f)
        }
        None => None,
    };

    let bar = if quiet || !std::io::stdout().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(reader.file_size);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {bytes}/{total_bytes} {binary_bytes_per_sec} ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };

    let mut st = ReplayState::new(cfg, args.freeze_params, args.filter_precision);
    let mut n_batches = 0u64;
    let mut batch = Vec::new();
    while let Some(events) = reader.next_batch(batch)? {
        n_batches += 1;
        if n_batches % 16 == 0 {
            bar.set_position(reader.bytes_read.load(std::sync::atomic::Ordering::Relaxed));
        }
        for ev in &events {
            if !args.outputs_only {
                out.copy(&ev.raw)?;
            }
            st.handle(ev, &mut out, &ch, csv.as_mut())?;
        }
        batch = events;
    }
    bar.finish_and_clear();
    let mut summary = st.summary(reader.warnings(), started.elapsed().as_secs_f64());
    summary.imu_calibration = imu_calibration;
    if st.est.is_none() {
        anyhow::bail!(
            "{}: no filter step: {}",
            args.log.display(),
            missing_inputs_message(&st, &topics)
        );
    }
    summary.warnings.extend(st.warnings.iter().cloned());
    summary.warnings.extend(bank_warning(&summary));
    let g = st.cfg.model.normal_gravity();
    summary.warnings.extend(summary.standstill.as_ref().and_then(|s| standstill_warning(s, g)));
    if st.imu_axes_missing > 0 {
        summary.warnings.push(format!(
            "{} of the {} IMU samples on {} lack the z specific force or the y rate (az, \
             pitch_rate) that [vehicle] imu_rotation = {:?} needs: the body axes it mixes them \
             into were missing there",
            st.imu_axes_missing,
            st.imu_seen,
            topics.imu,
            st.cfg.imu_rotation.to_array()
        ));
    }
    out.commit()?;
    if let Some(f) = csv {
        f.commit()?;
    }
    if let Some(p) = &args.summary_json {
        write_json(p, &summary)?;
    }
    if !quiet {
        print_summary(&summary, &out_path)?;
    }
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    Ok(summary)
}

/// The roll-rate channel's mean NIS above which a replay without a road warns that the road
/// may be banked. Measured on the truth simulator's logs (one seed each, every manoeuvre and
/// load, and seeds 1-6 of the double lane change and the route with load 1): on a level road
/// 0.12-0.23 (the highest the double lane change with load 1); on the
/// designed road without its road, 0.41-0.77 on the 6 % banked circle and 0.94-1.51 on the
/// route, where `hs` ends 13-88 % off (docs/validation.md, "Roads with grade and bank"), and
/// 0.12-0.30 on the straight roads with only their crossfall; given the road, 0.12-0.13. The
/// roll-rate gyroscope reads the road turning under the van, which a level-road model cannot
/// follow.
pub const BANK_WARNING_ROLL_RATE_NIS: f64 = 0.35;

/// Steps (at 100 Hz, 10 s) before [`bank_warning`] speaks.
const BANK_WARNING_MIN_STEPS: u64 = 1000;

/// A warning when the replay took no road and the roll-rate innovations are as large as a
/// banked road makes them ([`BANK_WARNING_ROLL_RATE_NIS`]).
fn bank_warning(s: &Summary) -> Option<String> {
    let nis = s.nis.mean_each[yx::ROLL_RATE];
    (s.steps_with_road == 0
        && s.steps >= BANK_WARNING_MIN_STEPS
        && nis > BANK_WARNING_ROLL_RATE_NIS)
        .then(|| {
            format!(
                "the roll-rate innovations are large (mean NIS {nis:.2}; 0.12-0.23 on a level \
                 road, 0.4-1.5 on banked roads in the simulator): a banked road (superelevated \
                 curves) without its /road channel, or a roll model off ([vehicle] \
                 roll_stiffness, roll_damping, imu_position); hs and ix are then not to be \
                 trusted (README, \"Roads with grade and bank\")"
            )
        })
}

fn missing_inputs_message(st: &ReplayState, topics: &Topics) -> String {
    let mut missing = Vec::new();
    if st.imu_seen == 0 {
        missing.push(format!("no IMU messages on {}", topics.imu));
    }
    if st.inputs.wheels().is_none() {
        missing.push(format!(
            "no wheel speeds on {}",
            topics.wheels.clone().unwrap_or_else(|| "/wheel_speeds or /joint_states".into())
        ));
    }
    if st.inputs.steering().is_none() {
        missing.push(format!(
            "no steering on {}",
            topics.steering.clone().unwrap_or_else(|| "/steering or /joint_states".into())
        ));
    }
    if missing.is_empty() {
        "the inputs never lined up with the IMU samples".into()
    } else {
        format!("required topic missing: {}", missing.join("; "))
    }
}

/// The road topic of a replay: `--topic-road`, else `[topics] road`, else `/road`; `None`
/// with `--no-road`.
fn road_topic(cfg: &Config, args: &ReplayArgs) -> Option<String> {
    (!args.no_road).then(|| {
        args.topic_road.clone().or(cfg.topics.road.clone()).unwrap_or_else(|| DEFAULT_ROAD.into())
    })
}

fn config_metadata(cfg: &Config, args: &ReplayArgs) -> BTreeMap<String, String> {
    let s = &cfg.settings;
    BTreeMap::from([
        ("dekf_version".into(), env!("CARGO_PKG_VERSION").into()),
        ("vehicle_toml".into(), toml::to_string(&cfg.file).unwrap_or_default()),
        ("tire".into(), cfg.tire_source.clone()),
        ("coupling".into(), format!("{:?}", s.coupling)),
        ("param_jacobian".into(), format!("{:?}", s.param_jacobian)),
        ("linearization".into(), s.linearization.name().into()),
        ("filter_precision".into(), args.filter_precision.name().into()),
        (
            "accel_bias".into(),
            match &s.accel_bias {
                Some(b) => format!("std0={} walk={}", b.std0, b.walk),
                None => "not estimated".into(),
            },
        ),
        (
            "model".into(),
            format!(
                "slip={} lateral_relaxation={} longitudinal_relaxation={} \
                 effective_rolling_radius={} front_roll_share={}",
                cfg.model.vehicle.slip_mode.name(),
                cfg.model.relaxes(),
                cfg.model.relaxes_longitudinally(),
                cfg.model.rolls_at_tyre_radius(),
                cfg.model.vehicle.front_roll_share
            ),
        ),
        (
            "rolling_radius_scale".into(),
            match &s.rolling_radius {
                Some(r) => format!("estimated, std0={}", r.std0),
                None => "1, not estimated".into(),
            },
        ),
        ("freeze_params".into(), args.freeze_params.to_string()),
        (
            "imu_rotation".into(),
            format!(
                "{:?} rad (roll, pitch, yaw), {}",
                cfg.imu_rotation.to_array(),
                if args.calibrate_imu {
                    "found from this log (--calibrate-imu)"
                } else {
                    "as configured ([vehicle] imu_rotation)"
                }
            ),
        ),
        (
            "road".into(),
            match road_topic(cfg, args) {
                Some(t) => format!("from {t} when present, else level"),
                None => "level (--no-road)".into(),
            },
        ),
        ("time_source".into(), format!("{:?}", args.time_source)),
        (
            "measurement_std".into(),
            format!(
                "yaw_rate={} ay={} roll_rate={} ax={}",
                s.noise.yaw_rate, s.noise.ay, s.noise.roll_rate, s.noise.ax
            ),
        ),
        ("units".into(), "SI; ISO 8855 body axes (x forward, y left, z up)".into()),
    ])
}

struct ReplayState {
    cfg: Config,
    freeze: bool,
    precision: FilterPrecision,
    est: Option<AnyEstimator>,
    inputs: InputHold,
    last_imu: Option<u64>,
    first_imu: Option<u64>,
    imu_seen: u64,
    /// IMU samples that lacked the z specific force or y rate (`az`, `pitch_rate`) that a
    /// turned IMU's `[vehicle] imu_rotation` needed for a body axis.
    imu_axes_missing: u64,
    /// The standstill statistics ([`Standstill`]).
    still: StandstillMeter,
    torque_steps: u64,
    road_steps: u64,
    /// Per input topic: its counts and the time of its latest message. A handful of topics,
    /// found by a linear search: no allocation per message.
    topics: Vec<TopicState>,
    resets: u64,
    failed: u64,
    warnings: Vec<String>,
    nis_sum: f64,
    dof_sum: f64,
    nis_each_sum: [f64; NY],
    converged_at: [Option<f64>; NP],
    truth: TruthAcc,
}

/// The counts of one input topic and the time of its latest message.
struct TopicState {
    name: String,
    counts: TopicCounts,
    last_time: Option<u64>,
}

/// The index of `name` in `topics`, added on first sight.
fn topic_index(topics: &mut Vec<TopicState>, name: &str) -> usize {
    match topics.iter().position(|t| t.name == name) {
        Some(i) => i,
        None => {
            topics.push(TopicState {
                name: name.to_string(),
                counts: TopicCounts::default(),
                last_time: None,
            });
            topics.len() - 1
        }
    }
}

impl ReplayState {
    fn new(cfg: Config, freeze: bool, precision: FilterPrecision) -> Self {
        Self {
            cfg,
            freeze,
            precision,
            est: None,
            inputs: InputHold::default(),
            last_imu: None,
            first_imu: None,
            imu_seen: 0,
            imu_axes_missing: 0,
            still: StandstillMeter::default(),
            torque_steps: 0,
            road_steps: 0,
            topics: Vec::new(),
            resets: 0,
            failed: 0,
            warnings: Vec::new(),
            nis_sum: 0.0,
            dof_sum: 0.0,
            nis_each_sum: [0.0; NY],
            converged_at: [None; NP],
            truth: TruthAcc::default(),
        }
    }

    fn handle(
        &mut self,
        ev: &Event,
        out: &mut ThreadedMcapOut<OutMsg>,
        ch: &OutChannels,
        csv: Option<&mut AtomicFile>,
    ) -> Result<()> {
        if matches!(ev.payload, Payload::Other) {
            return Ok(());
        }
        let i = self.topic(&ev.topic);
        let ts = &mut self.topics[i];
        ts.counts.messages += 1;
        // Per-topic time order (the reorder window already sorted what it could).
        if let Some(prev) = ts.last_time {
            if ev.time_ns <= prev && !matches!(ev.payload, Payload::Imu { .. }) {
                ts.counts.time_backwards += 1;
                return Ok(());
            }
        }
        ts.last_time = Some(ev.time_ns);
        match &ev.payload {
            Payload::Inputs { wheels, steering, torques } => {
                let (used, skipped) =
                    self.inputs.take_inputs(ev.time_ns, *wheels, *steering, *torques);
                let counts = &mut self.topics[i].counts;
                counts.non_finite += skipped;
                if used {
                    counts.used += 1;
                }
            }
            Payload::Road { grade, bank, bank_rate } => {
                let r = self.inputs.update_road(ev.time_ns, *grade, *bank, *bank_rate);
                let counts = &mut self.topics[i].counts;
                match r {
                    Ok(()) => counts.used += 1,
                    Err(RoadRejected::NonFinite) => counts.non_finite += 1,
                    Err(RoadRejected::OutOfRange) => counts.out_of_range += 1,
                }
            }
            Payload::Truth(t) => {
                self.truth.last = Some(t.clone());
                self.truth.try_match();
                self.topics[i].counts.used += 1;
            }
            Payload::Imu { accel, rate } => {
                self.imu_seen += 1;
                // In the body's axes: the four values the filter uses (a component of the
                // IMU's that none of them needs is not looked at).
                let z = boundary::imu_measurement(*accel, *rate, &self.cfg.imu_rotation);
                if z.iter().any(|v| !v.is_finite()) {
                    self.topics[i].counts.non_finite += 1;
                    if !self.cfg.imu_rotation.is_identity()
                        && !boundary::has_z_accel_and_pitch_rate(accel, rate)
                    {
                        self.imu_axes_missing += 1;
                    }
                }
                let z = z.map(|v| if v.is_finite() { v } else { f64::NAN });
                self.still.note(&self.inputs, ev.time_ns, &z);
                self.imu_step(ev.time_ns, ev.index, &ev.topic, &z, out, ch, csv)?;
            }
            Payload::Other => {}
        }
        Ok(())
    }

    fn topic(&mut self, topic: &str) -> usize {
        topic_index(&mut self.topics, topic)
    }

    fn counts(&mut self, topic: &str) -> &mut TopicCounts {
        let i = self.topic(topic);
        &mut self.topics[i].counts
    }

    fn imu_step(
        &mut self,
        t: u64,
        index: u64,
        topic: &str,
        z: &SVector<f64, NY>,
        out: &mut ThreadedMcapOut<OutMsg>,
        ch: &OutChannels,
        csv: Option<&mut AtomicFile>,
    ) -> Result<()> {
        let Some((swa, wheels)) = self.inputs.at(t) else {
            self.counts(topic).waiting_for_inputs += 1;
            return Ok(());
        };
        let r = self.cfg.model.nominal_rolling_radius();
        let vx0 = boundary::speed_from_wheels(wheels, r);
        let u = boundary::input(swa, wheels, self.cfg.model.vehicle.steering_ratio);
        let Some(prev) = self.last_imu else {
            let mut est =
                AnyEstimator::new(&self.cfg.model, &self.cfg.settings, vx0, self.precision)
                    .context("cannot start the filter")?;
            if self.freeze {
                est.freeze(true);
            }
            self.est = Some(est);
            self.last_imu = Some(t);
            self.first_imu = Some(t);
            self.counts(topic).used += 1;
            return Ok(());
        };
        if t <= prev {
            self.counts(topic).time_backwards += 1;
            return Ok(());
        }
        let dt = (t - prev) as f64 * 1e-9;
        self.last_imu = Some(t);
        let Some(est) = self.est.as_mut() else { return Ok(()) };
        if dt > self.cfg.max_gap {
            // The wheels' speed at the estimated rolling radius (the scale is 1 unless
            // `[filter] rolling_radius_scale`).
            let vx = vx0 * est.estimate().rolling_radius_scale;
            est.reset_state(vx).context("cannot restart the state filter")?;
            self.resets += 1;
            return Ok(());
        }
        let torque = self.inputs.torques_at(t);
        // The road the model takes over this step: the held one, else level (checked when
        // it was taken, so this cannot fail).
        let road = self.inputs.road_at(t);
        est.set_road(road.unwrap_or_else(Road::level)).context("cannot take the road")?;
        let rep = match est.step_driven(dt, &u, z, torque.as_ref()) {
            Ok(r) => r,
            Err(e) => {
                self.failed += 1;
                if self.failed <= 5 {
                    self.warnings.push(format!(
                        "{topic}, message #{index} at {:.3} s: filter step failed ({e}); state kept",
                        t as f64 * 1e-9
                    ));
                }
                return Ok(());
            }
        };
        let i = topic_index(&mut self.topics, topic);
        self.topics[i].counts.used += 1;
        if torque.is_some() {
            self.torque_steps += 1;
        }
        if road.is_some() {
            self.road_steps += 1;
        }
        let e = est.estimate();
        let t0 = self.first_imu.unwrap_or(t);
        let t_rel = (t - t0) as f64 * 1e-9;
        for i in 0..NP {
            if self.converged_at[i].is_none()
                && e.params_std[i] <= CONVERGED_REL_STD[i] * e.params[i].abs()
            {
                self.converged_at[i] = Some(t_rel);
            }
        }
        self.nis_sum += rep.nis;
        self.dof_sum += rep.used as f64;
        for i in 0..NY {
            self.nis_each_sum[i] += rep.nis_each[i];
        }
        let est_x = [
            e.state[sx::VX],
            e.state[sx::VY],
            e.state[sx::YAW_RATE],
            e.state[sx::ROLL],
            e.state[sx::ROLL_RATE],
            boundary::sideslip(&e.state),
        ];
        self.truth.last_estimate = Some((t, est_x));
        self.truth.try_match();
        // The derived quantities as the filter's measurement model sees them: `ax` from the
        // wheel torques when the filter used them this step (`VehicleEstimator::outputs`).
        let derived = est.outputs(&u, torque.as_ref(), z[yx::AX]);
        let stamp = Stamp::from_nanos(t);
        let ps = est.param_cov();
        let xs = est.state_cov().fixed_view::<NV, NV>(0, 0).into_owned();
        let flat = |m: &nalgebra::SMatrix<f64, 5, 5>| -> [f64; 25] {
            core::array::from_fn(|k| m[(k / 5, k % 5)])
        };
        out.write_json(
            ch.state,
            t,
            OutMsg::State(schema::StateMsg {
                timestamp: stamp,
                vx: e.state[sx::VX],
                vy: e.state[sx::VY],
                yaw_rate: e.state[sx::YAW_RATE],
                roll: e.state[sx::ROLL],
                roll_rate: e.state[sx::ROLL_RATE],
                sideslip: boundary::sideslip(&e.state),
                ax: derived.ax_drive.unwrap_or(derived.ax),
                ay: derived.ay,
                ay_sensor: derived.ay_sensor,
                ax_sensor: derived.ax_sensor,
                pitch: derived.pitch,
                fz_fl: derived.fz[0],
                fz_fr: derived.fz[1],
                fz_rl: derived.fz[2],
                fz_rr: derived.fz[3],
                ltr: derived.ltr,
                slip_front: e.state[sx::SLIP_FRONT],
                slip_rear: e.state[sx::SLIP_REAR],
                ax_bias: e.accel_bias[0],
                ay_bias: e.accel_bias[1],
                vx_std: e.state_std[sx::VX],
                vy_std: e.state_std[sx::VY],
                yaw_rate_std: e.state_std[sx::YAW_RATE],
                roll_std: e.state_std[sx::ROLL],
                roll_rate_std: e.state_std[sx::ROLL_RATE],
                slip_front_std: e.state_std[sx::SLIP_FRONT],
                slip_rear_std: e.state_std[sx::SLIP_REAR],
                ax_bias_std: e.accel_bias_std[0],
                ay_bias_std: e.accel_bias_std[1],
                covariance: flat(&xs),
            }),
        )?;
        out.write_json(
            ch.params,
            t,
            OutMsg::Params(schema::ParamsMsg {
                timestamp: stamp,
                mass: e.params[px::MASS],
                b: e.params[px::B],
                hs: e.params[px::HS],
                iz: e.params[px::IZ],
                ix: e.params[px::IX],
                mass_std: e.params_std[px::MASS],
                b_std: e.params_std[px::B],
                hs_std: e.params_std[px::HS],
                iz_std: e.params_std[px::IZ],
                ix_std: e.params_std[px::IX],
                torque_gain_drive: e.torque_gain[0],
                torque_gain_brake: e.torque_gain[1],
                torque_gain_drive_std: e.torque_gain_std[0],
                torque_gain_brake_std: e.torque_gain_std[1],
                front_roll_share: e.roll_share,
                front_roll_share_std: e.roll_share_std,
                rolling_radius_scale: e.rolling_radius_scale,
                rolling_radius_scale_std: e.rolling_radius_scale_std,
                covariance: flat(&ps),
                updated: rep.params_updated,
            }),
        )?;
        out.write_json(
            ch.innovation,
            t,
            OutMsg::Innovation(schema::InnovationMsg {
                timestamp: stamp,
                residual: core::array::from_fn(|i| rep.innovation[i]),
                residual_std: core::array::from_fn(|i| rep.innovation_var[i].max(0.0).sqrt()),
                nis_each: core::array::from_fn(|i| rep.nis_each[i]),
                nis: rep.nis,
                used: rep.used,
                decisions: core::array::from_fn(|i| decision_str(rep.decisions[i])),
            }),
        )?;
        let counts = est.measurement_counts();
        out.write_json(
            ch.status,
            t,
            OutMsg::Status(schema::StatusMsg {
                timestamp: stamp,
                step: est.steps(),
                param_filter: freeze_str(rep.freeze),
                used: core::array::from_fn(|i| counts[i].0),
                missing: core::array::from_fn(|i| counts[i].1),
                rejected: core::array::from_fn(|i| counts[i].2),
                failed_steps: self.failed,
                state_resets: self.resets,
                road_steps: self.road_steps,
            }),
        )?;
        if let Some(f) = csv {
            write_csv_row(f, t_rel, &e, &rep)?;
        }
        Ok(())
    }

    fn summary(&self, reader_warnings: &[String], wall_s: f64) -> Summary {
        let mut params = BTreeMap::new();
        let mut torque_gains = BTreeMap::new();
        let mut roll_share = GainSummary { value: f64::NAN, std: 0.0 };
        let mut rolling_radius_scale = GainSummary { value: f64::NAN, std: 0.0 };
        let mut param_error_pct = None;
        let mut steps = 0;
        let mut rejected = BTreeMap::new();
        if let Some(est) = &self.est {
            let e = est.estimate();
            steps = est.steps();
            for i in 0..NP {
                params.insert(
                    px::NAMES[i].to_string(),
                    ParamSummary {
                        value: e.params[i],
                        std: e.params_std[i],
                        converged_at_s: self.converged_at[i],
                    },
                );
            }
            for (i, name) in ["drive", "brake"].into_iter().enumerate() {
                let g = GainSummary { value: e.torque_gain[i], std: e.torque_gain_std[i] };
                torque_gains.insert(name.to_string(), g);
            }
            roll_share = GainSummary { value: e.roll_share, std: e.roll_share_std };
            rolling_radius_scale =
                GainSummary { value: e.rolling_radius_scale, std: e.rolling_radius_scale_std };
            for (i, c) in est.measurement_counts().iter().enumerate() {
                rejected.insert(format!("gate_{}", yx::NAMES[i]), c.2);
                rejected.insert(format!("missing_{}", yx::NAMES[i]), c.1);
            }
            if let Some(t) = &self.truth.last {
                let truth = [t.mass, t.b, t.hs, t.iz, t.ix];
                param_error_pct = Some(
                    (0..NP)
                        .map(|i| {
                            (px::NAMES[i].to_string(), 100.0 * (e.params[i] - truth[i]) / truth[i])
                        })
                        .collect(),
                );
            }
        }
        rejected.insert("failed_steps".into(), self.failed);
        rejected.insert("state_resets".into(), self.resets);
        let road_range: u64 = self.topics.iter().map(|t| t.counts.out_of_range).sum();
        if road_range > 0 {
            rejected.insert("road_out_of_range".into(), road_range);
        }
        let n = steps.max(1) as f64;
        let rms_vs_truth = (self.truth.n > 0).then(|| {
            (0..6)
                .map(|i| {
                    (TRUTH_STATES[i].to_string(), (self.truth.sq[i] / self.truth.n as f64).sqrt())
                })
                .collect()
        });
        let duration_s = match (self.first_imu, self.last_imu) {
            (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
            _ => 0.0,
        };
        Summary {
            steps,
            filter_precision: self.precision.name(),
            steps_with_torques: self.torque_steps,
            steps_with_road: self.road_steps,
            duration_s,
            params,
            torque_gains,
            roll_share,
            rolling_radius_scale,
            rejected,
            topics: self.topics.iter().map(|t| (t.name.clone(), t.counts.clone())).collect(),
            nis: NisSummary {
                mean: self.nis_sum / n,
                mean_dof: self.dof_sum / n,
                mean_each: core::array::from_fn(|i| self.nis_each_sum[i] / n),
            },
            rms_vs_truth,
            param_error_pct,
            standstill: self.still.result(),
            imu_calibration: None,
            warnings: reader_warnings.to_vec(),
            wall_s,
        }
    }
}

fn freeze_str(f: Freeze) -> &'static str {
    match f {
        Freeze::Active => "active",
        Freeze::ByCaller => "frozen",
        Freeze::Converged { .. } => "converged",
    }
}

fn csv_header() -> String {
    let mut cols = vec!["t".to_string()];
    cols.extend(sx::NAMES.iter().map(|s| s.to_string()));
    cols.extend(sx::NAMES.iter().map(|s| format!("{s}_std")));
    cols.extend(px::NAMES.iter().map(|s| s.to_string()));
    cols.extend(px::NAMES.iter().map(|s| format!("{s}_std")));
    cols.push("nis".into());
    cols.push("used".into());
    cols.join(",")
}

fn write_csv_row(
    f: &mut AtomicFile,
    t: f64,
    e: &dekf_core::filter::Estimate<f64>,
    rep: &VehicleReport<f64>,
) -> Result<()> {
    let mut row = vec![format!("{t:.6}")];
    row.extend(e.state.iter().map(|v| format!("{v:.9e}")));
    row.extend(e.state_std.iter().map(|v| format!("{v:.6e}")));
    row.extend(e.params.iter().map(|v| format!("{v:.9e}")));
    row.extend(e.params_std.iter().map(|v| format!("{v:.6e}")));
    row.push(format!("{:.6e}", rep.nis));
    row.push(rep.used.to_string());
    writeln!(f.w, "{}", row.join(","))?;
    Ok(())
}

/// Prints the readable summary; the text is written in one piece, so that a closed pipe
/// (`dekf replay ... | head`) is an I/O error for `main` to take, not a panic.
fn print_summary(s: &Summary, out: &Path) -> std::io::Result<()> {
    let mut o = String::new();
    macro_rules! say {
        ($($a:tt)*) => {{
            use std::fmt::Write as _;
            // Writing to a String cannot fail.
            let _ = writeln!(o, $($a)*);
        }};
    }
    let units = ["kg", "m", "m", "kg m^2", "kg m^2"];
    say!(
        "dekf replay: {} steps over {:.1} s of log in {:.2} s ({:.0} steps/s)",
        s.steps,
        s.duration_s,
        s.wall_s,
        s.steps as f64 / s.wall_s.max(1e-9)
    );
    say!("output: {}", out.display());
    if s.filter_precision != FilterPrecision::F64.name() {
        say!("filter arithmetic: {} (--filter-precision)", s.filter_precision);
    }
    if s.steps_with_torques > 0 {
        say!("wheel torques: fresh at {} of the {} steps", s.steps_with_torques, s.steps);
    }
    if s.steps_with_road > 0 {
        say!("road (grade, bank): taken at {} of the {} steps", s.steps_with_road, s.steps);
    }
    if let Some(n) = s.rejected.get("road_out_of_range") {
        say!("road: {n} messages skipped, grade or bank beyond 45 degrees");
    }
    if let Some(c) = &s.imu_calibration {
        let a = &c.imu_rotation;
        let show = |x: &calibrate::Angle| {
            format!(
                "{:+.3} deg{}",
                x.value.to_degrees(),
                if x.determined { "" } else { " (not determined: configured value kept)" }
            )
        };
        say!(
            "IMU mounting found from the log (--calibrate-imu): roll {}, pitch {}, yaw {}",
            show(&a.roll),
            show(&a.pitch),
            show(&a.yaw)
        );
    }
    say!();
    say!("{:<6} {:>12} {:>12} {:<8} {:>14}", "param", "value", "+-2 sigma", "unit", "converged at");
    for (i, name) in px::NAMES.iter().enumerate() {
        if let Some(p) = s.params.get(*name) {
            let conv = p.converged_at_s.map(|t| format!("{t:.2} s")).unwrap_or_else(|| "-".into());
            say!(
                "{:<6} {:>12.4} {:>12.4} {:<8} {:>14}",
                name,
                p.value,
                2.0 * p.std,
                units[i],
                conv
            );
        }
    }
    if s.roll_share.std > 0.0 {
        say!(
            "front roll-stiffness share: {:.3} +- {:.3} (2 sigma)",
            s.roll_share.value,
            2.0 * s.roll_share.std
        );
    }
    if s.rolling_radius_scale.std > 0.0 {
        say!(
            "rolling-radius scale: {:.4} +- {:.4} (2 sigma)",
            s.rolling_radius_scale.value,
            2.0 * s.rolling_radius_scale.std
        );
    }
    if s.steps_with_torques > 0 {
        // Only when the gains are modelled ([filter] torque_gain): otherwise 1 with std 0.
        if let (Some(d), Some(b)) =
            (s.torque_gains.get("drive").filter(|g| g.std > 0.0), s.torque_gains.get("brake"))
        {
            say!(
                "torque gains: drive {:.4} +- {:.4}, brake {:.4} +- {:.4} (2 sigma)",
                d.value,
                2.0 * d.std,
                b.value,
                2.0 * b.std
            );
        }
    }
    say!();
    say!(
        "{:<16} {:>9} {:>9} {:>11} {:>10} {:>9}",
        "topic",
        "messages",
        "used",
        "non-finite",
        "backwards",
        "waiting"
    );
    for (t, c) in &s.topics {
        say!(
            "{:<16} {:>9} {:>9} {:>11} {:>10} {:>9}",
            t,
            c.messages,
            c.used,
            c.non_finite,
            c.time_backwards,
            c.waiting_for_inputs
        );
    }
    let r = &s.rejected;
    say!(
        "gate rejections: yaw_rate {} ay {} roll_rate {} ax {}; failed steps {}; state resets {}",
        r.get("gate_yaw_rate").unwrap_or(&0),
        r.get("gate_ay").unwrap_or(&0),
        r.get("gate_roll_rate").unwrap_or(&0),
        r.get("gate_ax").unwrap_or(&0),
        r.get("failed_steps").unwrap_or(&0),
        r.get("state_resets").unwrap_or(&0)
    );
    say!(
        "NIS: mean {:.2} (expected {:.2}); per channel yaw_rate {:.2} ay {:.2} roll_rate {:.2} ax {:.2} (expected 1)",
        s.nis.mean, s.nis.mean_dof, s.nis.mean_each[0], s.nis.mean_each[1], s.nis.mean_each[2], s.nis.mean_each[3]
    );
    if let (Some(rms), Some(pe)) = (&s.rms_vs_truth, &s.param_error_pct) {
        say!();
        say!("against the truth channel:");
        let line: Vec<String> = TRUTH_STATES
            .iter()
            .map(|k| format!("{k} {:.4}", rms.get(*k).unwrap_or(&f64::NAN)))
            .collect();
        say!("  state RMS error: {}", line.join(", "));
        let line: Vec<String> = px::NAMES
            .iter()
            .map(|k| format!("{k} {:+.2} %", pe.get(*k).unwrap_or(&f64::NAN)))
            .collect();
        say!("  final parameter error: {}", line.join(", "));
    }
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(o.as_bytes())?;
    stdout.flush()
}
