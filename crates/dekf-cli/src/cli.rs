//! The command line: clap types only. Raw flags are turned into checked options by the
//! commands (`commands::*`), and `main` alone decides exit codes.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// dekf: vehicle state, mass, CoG and inertia estimation from IMU, steering and wheel speeds
/// with a Dual Extended Kalman Filter.
#[derive(Debug, Parser)]
#[command(name = "dekf", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Print only errors (no summary, no progress bar).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Replay an MCAP log through the filter and write the estimates.
    Replay(ReplayCommand),
    /// Run the truth simulator and write an MCAP log (with a truth channel).
    Simulate(SimulateArgs),
    /// Print the default vehicle configuration (TOML, a comment on every key).
    Config,
    /// Say which input channels a log has, their rates and time span, and what is missing.
    Info(InfoArgs),
    /// Find the IMU's mounting orientation on the body from a drive (six-axis IMU and wheel
    /// speeds), for `[vehicle] imu_rotation`.
    CalibrateImu(CalibrateImuArgs),
}

/// Which timestamp orders and spaces the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum TimeSource {
    /// The MCAP message `log_time`.
    #[default]
    Log,
    /// The message's own header stamp (ROS `header.stamp`, JSON `timestamp`).
    Header,
}

/// `dekf replay` on the command line: [`ReplayArgs`] (what library callers such as the Python
/// binding build too) and the output options of the command line only.
#[derive(Debug, Args)]
pub struct ReplayCommand {
    /// The replay's arguments.
    #[command(flatten)]
    pub args: ReplayArgs,
    /// Write every float of the output channels in the shortest form that parses back to the
    /// same f64. Without it (the default) floats in f32's normal range (1.2e-38 to 3.4e38) are
    /// rounded to 8 significant digits: relative error <= 5e-8, far below the uncertainty of
    /// any estimate, for about 27 % fewer output bytes and 12 % less CPU; others keep the f64
    /// form, non-finite ones are null. The output's dekf.config metadata records which
    /// (float_precision). The summary (--summary-json) and --csv are not affected; copied
    /// input channels are copied byte for byte.
    #[arg(long = "full-precision")]
    pub full_precision: bool,
}

/// `dekf replay`'s arguments.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The input log.
    pub log: PathBuf,
    /// The output MCAP (default: LOG.dekf.mcap next to the input).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Vehicle configuration (TOML; `dekf config` prints the default).
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Tyre property file (.tir); overrides the configuration's `[tire] tir`.
    #[arg(long)]
    pub tire: Option<PathBuf>,
    /// Also write the estimates as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the run's summary as JSON.
    #[arg(long = "summary-json")]
    pub summary_json: Option<PathBuf>,
    /// Hold the parameters at the initial guess: the state filter alone (the thesis' "without
    /// update" baseline).
    #[arg(long = "freeze-params")]
    pub freeze_params: bool,
    /// Write only the dekf output channels, not a copy of the input channels.
    #[arg(long = "outputs-only")]
    pub outputs_only: bool,
    /// Timestamp used for ordering and time steps.
    #[arg(long = "time-source", value_enum, default_value_t = TimeSource::Log)]
    pub time_source: TimeSource,
    /// IMU topic (default /imu).
    #[arg(long = "topic-imu")]
    pub topic_imu: Option<String>,
    /// Wheel-speed topic (default /wheel_speeds for the JSON form, /joint_states for ROS 2).
    #[arg(long = "topic-wheels")]
    pub topic_wheels: Option<String>,
    /// Steering topic (default /steering for the JSON form, /joint_states for ROS 2).
    #[arg(long = "topic-steering")]
    pub topic_steering: Option<String>,
    /// Truth topic of simulated logs (default /truth).
    #[arg(long = "topic-truth")]
    pub topic_truth: Option<String>,
    /// Wheel-torque topic, optional input (default /wheel_torques for the JSON form, the wheel
    /// joints' effort on /joint_states for ROS 2).
    #[arg(long = "topic-torques")]
    pub topic_torques: Option<String>,
    /// Road topic, optional input (default /road): the road's grade, bank and bank rate
    /// (`dekf.Road`) from a map or a surveyed track; without it the model takes the road as
    /// level, and a banked road biases `hs` and `ix` (README, "Limitations").
    #[arg(long = "topic-road")]
    pub topic_road: Option<String>,
    /// Do not read the road topic: the level-road model whatever the log has.
    #[arg(long = "no-road")]
    pub no_road: bool,
    /// Find the IMU's mounting orientation from the log first (a pass of `dekf
    /// calibrate-imu`; the IMU must log all six axes) and replay with it: the angles the log
    /// determines replace `[vehicle] imu_rotation`'s. The summary carries the calibration.
    #[arg(long = "calibrate-imu")]
    pub calibrate_imu: bool,
    /// Chunk compression of the output MCAP (zstd is a third of a replay's CPU time; for a
    /// fleet's logs lz4 or none trade disk for speed).
    #[arg(long, value_enum, default_value_t = CompressionArg::Zstd)]
    pub compression: CompressionArg,
    /// The estimator's arithmetic: f64, or f32 to see what an ECU with a single-precision FPU
    /// would estimate from this log (the same bits as dekf-core built for a Cortex-M4F).
    /// Inputs and outputs stay f64 at the boundary.
    #[arg(long = "filter-precision", value_enum, default_value_t = FilterPrecision::F64)]
    pub filter_precision: FilterPrecision,
}

/// Maneuvers of the truth simulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ManeuverArg {
    /// ISO 3888-1 double lane change at about 80 km/h.
    Dlc,
    /// ISO 4138 constant radius 100 m, 15 -> 70 km/h, then braking to a stop.
    ConstantRadius,
    /// Straight acceleration and braking.
    AccelBrake,
    /// Steering-wheel sine at about 60 km/h.
    Sine,
    /// A few minutes of mixed "delivery route" driving.
    Route,
}

/// Loading cases of thesis Table 5-1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LoadArg {
    /// The empty van (2200 kg).
    Unladen,
    /// +1500 kg (3700 kg).
    Load1,
    /// +500 kg (2700 kg).
    Load2,
}

/// The road of a simulated log (`dekf_core::sim::road`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum RoadArg {
    /// Level everywhere (the estimator's assumption).
    #[default]
    Level,
    /// A rural road's geometry: 2 % crossfall on the straights (right side down), up to 6 %
    /// superelevation in the curves (inside down), and grades rolling +-5 % over 800 m.
    Designed,
}

impl RoadArg {
    /// The simulator's road of this choice (the designed road with its defaults).
    pub fn spec(self) -> dekf_core::sim::road::RoadSpec {
        use dekf_core::sim::road::{DesignedRoad, RoadSpec};
        match self {
            RoadArg::Level => RoadSpec::Level,
            RoadArg::Designed => RoadSpec::Designed(DesignedRoad::default()),
        }
    }
}

/// The estimator's floating-point arithmetic in `dekf replay`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum FilterPrecision {
    /// f64 (the default).
    #[default]
    F64,
    /// f32: a microcontroller's single-precision FPU, bit for bit (README, "On a
    /// microcontroller"). The configuration is read in f64 and rounded once.
    F32,
}

impl FilterPrecision {
    /// The name in the output's metadata and the summary: `f64` or `f32`.
    pub fn name(self) -> &'static str {
        match self {
            FilterPrecision::F64 => "f64",
            FilterPrecision::F32 => "f32",
        }
    }
}

/// Chunk compression of the replay's output MCAP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum CompressionArg {
    /// zstd level 1 (the default: the smallest files).
    #[default]
    Zstd,
    /// lz4: about 9 % fewer instructions per replay, about 1.9x the bytes.
    Lz4,
    /// None: about 31 % fewer instructions, about 3.7x the bytes.
    None,
}

/// Message encoding of a written log.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum FormatArg {
    /// `json` messages with `jsonschema` schemas (`dekf.Imu`, ...).
    #[default]
    Json,
    /// ROS 2: `cdr` messages with `ros2msg` schemas (`sensor_msgs/msg/Imu`, `JointState`).
    Ros2,
}

/// `dekf simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The maneuver.
    #[arg(long, value_enum)]
    pub maneuver: ManeuverArg,
    /// The loading case.
    #[arg(long, value_enum)]
    pub load: LoadArg,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output sample rate [Hz].
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Message format.
    #[arg(long, value_enum, default_value_t = FormatArg::Json)]
    pub format: FormatArg,
    /// Write no wheel torques (a vehicle without torque signals): no /wheel_torques channel
    /// in the JSON form, no joint efforts in the ROS 2 form.
    #[arg(long = "no-torques")]
    pub no_torques: bool,
    /// Where the simulated IMU is bolted to the body, `X,Y,Z` [m]: forward of the front axle
    /// (negative: behind), left of the centre line, above the axle plane (default: at the
    /// sprung CoG of the loaded van). Replay such a log with `imu_position = [X, Y, Z]` in the
    /// `[vehicle]` section of the configuration.
    #[arg(long = "imu-position", value_name = "X,Y,Z", value_parser = parse_xyz, allow_hyphen_values = true)]
    pub imu_position: Option<[f64; 3]>,
    /// How the simulated IMU's axes are turned on the body, `ROLL,PITCH,YAW` [rad] (yaw about
    /// z first, then pitch about the new y, then roll about the new x; default: the body's
    /// axes). The log then carries the IMU's readings in its own axes, `az` and `pitch_rate`
    /// too. Replay such a log with `imu_rotation = [ROLL, PITCH, YAW]` in the `[vehicle]`
    /// section of the configuration.
    #[arg(long = "imu-rotation", value_name = "ROLL,PITCH,YAW", value_parser = parse_angles, allow_hyphen_values = true)]
    pub imu_rotation: Option<[f64; 3]>,
    /// How much older than the IMU sample logged with it each wheel-speed reading is [s]
    /// (a transport delay; default 0). Replay such a log with `[latency] wheels = S`.
    #[arg(long = "latency-wheels", value_name = "S", default_value_t = 0.0)]
    pub latency_wheels: f64,
    /// The same for the steering-wheel angle [s] (`[latency] steering`).
    #[arg(long = "latency-steering", value_name = "S", default_value_t = 0.0)]
    pub latency_steering: f64,
    /// The same for the wheel torques [s] (`[latency] torques`).
    #[arg(long = "latency-torques", value_name = "S", default_value_t = 0.0)]
    pub latency_torques: f64,
    /// The road's grade and bank along the path. Off the level, the log carries them on
    /// `/road` (`dekf.Road`: what a map would give; the replay's model takes them) unless
    /// `--no-road-channel`; the `dekf.simulation` metadata names the road.
    #[arg(long, value_enum, default_value_t = RoadArg::Level)]
    pub road: RoadArg,
    /// Write no `/road` channel (a vehicle without a map of the road's grade and bank).
    #[arg(long = "no-road-channel")]
    pub no_road_channel: bool,
    /// The output MCAP.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// `X,Y,Z` as three finite numbers.
fn parse_xyz(s: &str) -> Result<[f64; 3], String> {
    parse_three(s, "X,Y,Z in metres")
}

fn parse_angles(s: &str) -> Result<[f64; 3], String> {
    let a = parse_three(s, "ROLL,PITCH,YAW in radians")?;
    dekf_core::vehicle::ImuRotation::from_array(a).validate().map_err(|e| format!("{s:?}: {e}"))?;
    Ok(a)
}

/// Three finite comma-separated numbers, `what` naming them in the error.
fn parse_three(s: &str, what: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("{s:?}: expected three finite numbers {what}"))?;
    <[f64; 3]>::try_from(nums)
        .map_err(|_| format!("{s:?}: expected three numbers {what}, got {}", parts.len()))
}

/// `dekf info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The log.
    pub log: PathBuf,
    /// IMU topic (default /imu).
    #[arg(long = "topic-imu")]
    pub topic_imu: Option<String>,
    /// Wheel-speed topic.
    #[arg(long = "topic-wheels")]
    pub topic_wheels: Option<String>,
    /// Steering topic.
    #[arg(long = "topic-steering")]
    pub topic_steering: Option<String>,
    /// Truth topic.
    #[arg(long = "topic-truth")]
    pub topic_truth: Option<String>,
    /// Wheel-torque topic (optional input).
    #[arg(long = "topic-torques")]
    pub topic_torques: Option<String>,
    /// Road topic (optional input, default /road).
    #[arg(long = "topic-road")]
    pub topic_road: Option<String>,
}

/// `dekf calibrate-imu`.
#[derive(Debug, Args)]
pub struct CalibrateImuArgs {
    /// The log: a drive with braking, accelerating and cornering (a few minutes of ordinary
    /// driving), its IMU with all six axes (`az` and `pitch_rate` too).
    pub log: PathBuf,
    /// Vehicle configuration (TOML): the wheel radius, rear track, topics and latencies, and
    /// the `imu_rotation` to compare with.
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Also write the result as JSON (angles in rad).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Timestamp used for ordering and time steps.
    #[arg(long = "time-source", value_enum, default_value_t = TimeSource::Log)]
    pub time_source: TimeSource,
    /// IMU topic (default /imu).
    #[arg(long = "topic-imu")]
    pub topic_imu: Option<String>,
    /// Wheel-speed topic (default /wheel_speeds for the JSON form, /joint_states for ROS 2).
    #[arg(long = "topic-wheels")]
    pub topic_wheels: Option<String>,
    /// Steering topic (read only where it shares the wheels' topic).
    #[arg(long = "topic-steering")]
    pub topic_steering: Option<String>,
}
