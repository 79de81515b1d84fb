//! `dekf simulate`: run the truth simulator and write a log in the dekf format.
//!
//! JSON form: `/imu` (`dekf.Imu`), `/wheel_speeds`, `/steering`, `/wheel_torques` (unless
//! `--no-torques`), `/truth`. ROS 2 form: `/imu` (`sensor_msgs/msg/Imu`, CDR),
//! `/joint_states` (`sensor_msgs/msg/JointState` with `wheel_fl`..`wheel_rr` velocities and
//! efforts, the wheel torques, and the `steering_wheel` position), and `/truth` in JSON
//! (the truth channel has no ROS form). Every message's log time, publish time and stamp are
//! the sample time. On a road that is not level (`--road designed`) either form also has
//! `/road` (`dekf.Road`, JSON: the grade, bank and bank rate under the vehicle, what a map
//! would give) unless `--no-road-channel`.

use crate::cli::{FormatArg, LoadArg, ManeuverArg, SimulateArgs};
use crate::log::json::{
    self as schema, ImuMsg, RoadMsg, Stamp, SteeringMsg, TruthMsg, WheelSpeedsMsg, WheelTorquesMsg,
};
use crate::log::read::{
    DEFAULT_IMU, DEFAULT_JOINTS_ROS, DEFAULT_ROAD, DEFAULT_STEERING_JSON, DEFAULT_TORQUES_JSON,
    DEFAULT_TRUTH, DEFAULT_WHEELS_JSON, STEERING_JOINT, WHEEL_JOINTS,
};
use crate::log::ros2;
use crate::log::write::McapOut;
use anyhow::{anyhow, Result};
use dekf_core::sim::road::RoadSpec;
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig, SimRun};
use std::collections::BTreeMap;
use std::path::Path;

/// The maneuver's simulator name.
pub fn maneuver_name(m: ManeuverArg) -> &'static str {
    match m {
        ManeuverArg::Dlc => "dlc",
        ManeuverArg::ConstantRadius => "constant-radius",
        ManeuverArg::AccelBrake => "accel-brake",
        ManeuverArg::Sine => "sine",
        ManeuverArg::Route => "route",
    }
}

/// The load case.
pub fn load_case(l: LoadArg) -> LoadCase {
    match l {
        LoadArg::Unladen => LoadCase::Unladen,
        LoadArg::Load1 => LoadCase::Load1,
        LoadArg::Load2 => LoadCase::Load2,
    }
}

/// Runs the simulation of the arguments.
pub fn run_sim(args: &SimulateArgs) -> Result<SimRun> {
    let maneuver = Maneuver::from_name(maneuver_name(args.maneuver)).map_err(|e| anyhow!("{e}"))?;
    let mut cfg = SimConfig::new(maneuver, load_case(args.load), args.seed);
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 1000.0) {
        anyhow::bail!("--rate {}: must be in (0, 1000] Hz", args.rate);
    }
    cfg.rate_hz = args.rate;
    cfg.sim_rate_hz = (1000.0 / args.rate).ceil() * args.rate;
    cfg.sensors.imu_position = args.imu_position;
    if let Some(a) = args.imu_rotation {
        cfg.sensors.imu_rotation = dekf_core::vehicle::ImuRotation::from_array(a);
    }
    cfg.sensors.wheel_speed_latency = args.latency_wheels;
    cfg.sensors.steering_latency = args.latency_steering;
    cfg.sensors.torque_latency = args.latency_torques;
    cfg.road = args.road.spec();
    simulate(&cfg).map_err(|e| anyhow!("simulation failed: {e}"))
}

#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn ns(t: f64) -> u64 {
    // Sample times are non-negative and far below 2^64 ns (584 years); `as` saturates.
    (t * 1e9).round().max(0.0) as u64
}

/// Writes a simulated run as a log; `torques`: with the measured wheel torques
/// (`/wheel_torques` in the JSON form, the wheel joints' efforts in the ROS 2 form); `road`:
/// with the road's grade, bank and bank rate on `/road` (`dekf.Road`, in either form) when
/// the run's road is not level.
pub fn write_log(
    run: &SimRun,
    format: FormatArg,
    path: &Path,
    label: &str,
    torques: bool,
    road: bool,
) -> Result<()> {
    let mut out = McapOut::create(path)?;
    // A JSON channel on `topic` with the schema named `name` (and its JSON Schema).
    let json = |out: &mut McapOut, topic: &str, name: &str| {
        out.json_channel(topic, name, &schema::schema(name).unwrap_or_default(), BTreeMap::new())
    };
    let truth_ch = json(&mut out, DEFAULT_TRUTH, schema::TRUTH_SCHEMA)?;
    let road_ch = if road && run.config.road != RoadSpec::Level {
        Some(json(&mut out, DEFAULT_ROAD, schema::ROAD_SCHEMA)?)
    } else {
        None
    };
    enum Chans {
        Json { imu: u16, wheels: u16, steering: u16, torques: Option<u16> },
        Ros { imu: u16, joints: u16 },
    }
    let chans = match format {
        FormatArg::Json => Chans::Json {
            imu: json(&mut out, DEFAULT_IMU, schema::IMU_SCHEMA)?,
            wheels: json(&mut out, DEFAULT_WHEELS_JSON, schema::WHEELS_SCHEMA)?,
            steering: json(&mut out, DEFAULT_STEERING_JSON, schema::STEERING_SCHEMA)?,
            torques: if torques {
                Some(json(&mut out, DEFAULT_TORQUES_JSON, schema::TORQUES_SCHEMA)?)
            } else {
                None
            },
        },
        FormatArg::Ros2 => Chans::Ros {
            imu: out.raw_channel(
                DEFAULT_IMU,
                ros2::IMU_SCHEMA_NAME,
                ros2::SCHEMA_ENCODING,
                ros2::imu_schema_text().as_bytes(),
                ros2::MESSAGE_ENCODING,
            )?,
            joints: out.raw_channel(
                DEFAULT_JOINTS_ROS,
                ros2::JOINT_STATE_SCHEMA_NAME,
                ros2::SCHEMA_ENCODING,
                ros2::joint_state_schema_text().as_bytes(),
                ros2::MESSAGE_ENCODING,
            )?,
        },
    };
    let p = run.truth_params;
    let cfg = &run.config;
    out.metadata(
        "dekf.simulation",
        BTreeMap::from([
            ("dekf_version".into(), env!("CARGO_PKG_VERSION").into()),
            ("description".into(), label.to_string()),
            ("maneuver".into(), cfg.maneuver.name().into()),
            ("load".into(), format!("{:?}", cfg.load)),
            ("seed".into(), cfg.seed.to_string()),
            ("rate_hz".into(), cfg.rate_hz.to_string()),
            (
                "truth_params".into(),
                format!("mass={} b={} hs={} iz={} ix={}", p.mass, p.b, p.hs, p.iz, p.ix),
            ),
            ("imu_bias".into(), format!("{:?}", run.imu_bias)),
            // Where the IMU sat and how late the inputs were: what a replay's `[vehicle]
            // imu_position` and `[latency]` should say.
            (
                "imu_position".into(),
                cfg.sensors.imu_position.map_or("at the sprung CoG".into(), |p| format!("{p:?}")),
            ),
            // And how it was turned (`[vehicle] imu_rotation`).
            (
                "imu_rotation".into(),
                if cfg.sensors.imu_rotation.is_identity() {
                    "the body's axes".into()
                } else {
                    format!("{:?}", cfg.sensors.imu_rotation.to_array())
                },
            ),
            (
                "latency_s".into(),
                format!(
                    "wheels={} steering={} torques={}",
                    cfg.sensors.wheel_speed_latency,
                    cfg.sensors.steering_latency,
                    cfg.sensors.torque_latency
                ),
            ),
            ("road".into(), format!("{:?}", cfg.road)),
            ("units".into(), "SI; ISO 8855 body axes (x forward, y left, z up)".into()),
        ]),
    )?;
    for r in &run.records {
        let t = ns(r.t);
        let stamp = Stamp::from_nanos(t);
        match &chans {
            Chans::Json { imu, wheels, steering, torques } => {
                out.write_json(
                    *imu,
                    t,
                    &ImuMsg {
                        timestamp: stamp,
                        ax: Some(r.imu.ax),
                        ay: Some(r.imu.ay),
                        roll_rate: Some(r.imu.roll_rate),
                        yaw_rate: Some(r.imu.yaw_rate),
                        az: r.imu.az,
                        pitch_rate: r.imu.pitch_rate,
                    },
                )?;
                let w = r.wheel_speeds;
                out.write_json(
                    *wheels,
                    t,
                    &WheelSpeedsMsg { timestamp: stamp, fl: w[0], fr: w[1], rl: w[2], rr: w[3] },
                )?;
                out.write_json(
                    *steering,
                    t,
                    &SteeringMsg { timestamp: stamp, steering_wheel_angle: r.steering_wheel_angle },
                )?;
                if let Some(ch) = torques {
                    let q = r.wheel_torques;
                    out.write_json(
                        *ch,
                        t,
                        &WheelTorquesMsg {
                            timestamp: stamp,
                            fl: Some(q[0]),
                            fr: Some(q[1]),
                            rl: Some(q[2]),
                            rr: Some(q[3]),
                        },
                    )?;
                }
            }
            Chans::Ros { imu, joints } => {
                let header = ros2::Header {
                    stamp: ros2::Time::from_nanos(t)
                        .ok_or_else(|| anyhow!("time {t} ns out of range"))?,
                    frame_id: "base_link".into(),
                };
                let mut cov = [0.0; 9];
                cov[0] = -1.0; // orientation not provided (REP 145)
                let msg = ros2::Imu {
                    header: header.clone(),
                    orientation: [0.0, 0.0, 0.0, 1.0],
                    orientation_covariance: cov,
                    // The IMU's y rate and z specific force: a turned IMU's, else not
                    // simulated (0; the estimator does not read them in the body's axes).
                    angular_velocity: [
                        r.imu.roll_rate,
                        r.imu.pitch_rate.unwrap_or(0.0),
                        r.imu.yaw_rate,
                    ],
                    angular_velocity_covariance: [0.0; 9],
                    linear_acceleration: [r.imu.ax, r.imu.ay, r.imu.az.unwrap_or(0.0)],
                    linear_acceleration_covariance: [0.0; 9],
                };
                out.write(*imu, t, &msg.encode())?;
                let mut name: Vec<String> = WHEEL_JOINTS.iter().map(|s| s.to_string()).collect();
                name.push(STEERING_JOINT.into());
                let mut velocity = r.wheel_speeds.to_vec();
                velocity.push(0.0);
                let mut position = vec![0.0; 4];
                position.push(r.steering_wheel_angle);
                let effort = if torques {
                    let mut e = r.wheel_torques.to_vec();
                    e.push(0.0);
                    e
                } else {
                    vec![]
                };
                let js = ros2::JointState { header, name, position, velocity, effort };
                out.write(*joints, t, &js.encode())?;
            }
        }
        let tr = &r.truth;
        if let Some(ch) = road_ch {
            let msg = RoadMsg {
                timestamp: stamp,
                grade: Some(tr.road_grade),
                bank: Some(tr.road_bank),
                bank_rate: Some(tr.road_bank_rate),
            };
            out.write_json(ch, t, &msg)?;
        }
        out.write_json(
            truth_ch,
            t,
            &TruthMsg {
                timestamp: stamp,
                vx: tr.vx,
                vy: tr.vy,
                yaw_rate: tr.yaw_rate,
                roll: tr.roll,
                roll_rate: tr.roll_rate,
                sideslip: tr.sideslip,
                mass: p.mass,
                b: p.b,
                hs: p.hs,
                iz: p.iz,
                ix: p.ix,
            },
        )?;
    }
    out.commit()
}

/// `dekf simulate`.
pub fn run(args: &SimulateArgs, quiet: bool) -> Result<()> {
    let sim = run_sim(args)?;
    let label = format!(
        "simulated with the dekf truth simulator: maneuver {}, load {:?}, seed {}",
        maneuver_name(args.maneuver),
        args.load,
        args.seed
    );
    write_log(&sim, args.format, &args.output, &label, !args.no_torques, !args.no_road_channel)?;
    if !quiet {
        let p = sim.truth_params;
        // One write: a closed pipe is an I/O error for `main`, not a panic.
        use std::io::Write as _;
        writeln!(
            std::io::stdout().lock(),
            "wrote {} ({} samples, {:.1} s, {:?} form{}); truth: mass {:.1} kg, b {:.3} m, hs {:.3} m, iz {:.1}, ix {:.1} kg m^2",
            args.output.display(),
            sim.records.len(),
            sim.records.last().map(|r| r.t).unwrap_or(0.0),
            args.format,
            if args.no_torques { ", no wheel torques" } else { "" },
            p.mass,
            p.b,
            p.hs,
            p.iz,
            p.ix
        )?;
    }
    Ok(())
}
