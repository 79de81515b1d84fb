//! `dekf info`: which input channels a log has, their rates and time span, what is missing.

use crate::boundary;
use crate::cli::{InfoArgs, TimeSource};
use crate::commands::replay::{standstill_warning, StandstillMeter};
use crate::log::read::{InputHold, InputReader, Payload, Role, Topics, DEFAULT_ROAD};
use anyhow::Result;
use dekf_core::vehicle::{ImuRotation, VehicleParams};
use std::collections::BTreeMap;

#[derive(Default)]
struct Stats {
    n: u64,
    first: Option<u64>,
    last: u64,
    wheels: u64,
    steering: u64,
    torques: u64,
    /// IMU samples with all six axes (the z specific force and y rate too: what a turned
    /// IMU's `[vehicle] imu_rotation` may need).
    six_axes: u64,
}

/// `dekf info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    let topics = Topics::new(
        args.topic_imu.clone(),
        args.topic_wheels.clone(),
        args.topic_steering.clone(),
        args.topic_truth.clone(),
    )
    .with_torques(args.topic_torques.clone())
    .with_road(Some(args.topic_road.clone().unwrap_or_else(|| DEFAULT_ROAD.into())));
    let mut reader = InputReader::open(&args.log, topics, TimeSource::Log)?;
    let mut stats: BTreeMap<String, Stats> = BTreeMap::new();
    // The accelerometer at standstill, in the IMU's own axes (no vehicle file here), as the
    // replay measures it: the inputs held as the replay holds them.
    let mut inputs = InputHold::default();
    let mut still = StandstillMeter::default();
    while let Some(ev) = reader.next_event()? {
        let s = stats.entry(ev.topic.clone()).or_default();
        s.n += 1;
        s.first.get_or_insert(ev.time_ns);
        s.last = s.last.max(ev.time_ns);
        match &ev.payload {
            Payload::Inputs { wheels, steering, torques } => {
                s.wheels += u64::from(wheels.is_some());
                s.steering += u64::from(steering.is_some());
                s.torques += u64::from(torques.is_some());
                inputs.take_inputs(ev.time_ns, *wheels, *steering, *torques);
            }
            Payload::Road { grade, bank, bank_rate } => {
                let _ = inputs.update_road(ev.time_ns, *grade, *bank, *bank_rate);
            }
            Payload::Imu { accel, rate } => {
                s.six_axes += u64::from(boundary::has_z_accel_and_pitch_rate(accel, rate));
                let z = boundary::imu_measurement(*accel, *rate, &ImuRotation::IDENTITY);
                still.note(&inputs, ev.time_ns, &z);
            }
            _ => {}
        }
    }
    let roles: BTreeMap<String, Role> = reader.roles().into_iter().collect();
    // The report is written in one piece at the end, so that a closed pipe is an I/O error
    // for `main` to take, not a panic.
    let mut o = String::new();
    macro_rules! say {
        ($($a:tt)*) => {{
            use std::fmt::Write as _;
            // Writing to a String cannot fail.
            let _ = writeln!(o, $($a)*);
        }};
    }
    say!("{}", args.log.display());
    // `(topic, role, messages, rate, start, span)`, printed once the columns' widths are known.
    let mut rows: Vec<(String, String, u64, f64, f64, f64)> = Vec::new();
    let (mut imu, mut wheels, mut steering, mut truth) = (false, false, false, false);
    let (mut torques, mut road) = (false, false);
    let mut imu_axes = (0_u64, 0_u64);
    for (topic, s) in &stats {
        let role = roles.get(topic).copied().unwrap_or(Role::Other);
        if matches!(role, Role::ImuJson | Role::ImuRos) {
            imu = true;
            imu_axes = (imu_axes.0 + s.six_axes, imu_axes.1 + s.n);
        }
        let name = match role {
            Role::ImuJson => "IMU (dekf.Imu)".to_string(),
            Role::ImuRos => "IMU (sensor_msgs/Imu)".to_string(),
            Role::WheelsJson => {
                wheels = true;
                "wheel speeds".to_string()
            }
            Role::SteeringJson => {
                steering = true;
                "steering".to_string()
            }
            Role::TorquesJson => {
                torques = true;
                "wheel torques".to_string()
            }
            Role::Joints { .. } => {
                wheels |= s.wheels > 0;
                steering |= s.steering > 0;
                torques |= s.torques > 0;
                if s.torques > 0 {
                    format!(
                        "joints (wheels {}, steering {}, torques {})",
                        s.wheels, s.steering, s.torques
                    )
                } else {
                    format!("joints (wheels {}, steering {})", s.wheels, s.steering)
                }
            }
            Role::RoadJson => {
                road = true;
                "road (dekf.Road)".to_string()
            }
            Role::Truth => {
                truth = true;
                "truth".to_string()
            }
            Role::Other => "not an input".to_string(),
        };
        let first = s.first.unwrap_or(0);
        let span = (s.last - first) as f64 * 1e-9;
        let rate = if span > 0.0 { (s.n.saturating_sub(1)) as f64 / span } else { 0.0 };
        rows.push((topic.clone(), name, s.n, rate, first as f64 * 1e-9, span));
    }
    let tw = rows.iter().map(|r| r.0.chars().count()).chain([20]).max().unwrap_or(20);
    let rw = rows.iter().map(|r| r.1.chars().count()).chain([28]).max().unwrap_or(28);
    say!(
        "{:<tw$} {:<rw$} {:>9} {:>9} {:>10} {:>10}",
        "topic",
        "role",
        "messages",
        "rate Hz",
        "start s",
        "span s"
    );
    for (topic, name, n, rate, start, span) in &rows {
        say!("{topic:<tw$} {name:<rw$} {n:>9} {rate:>9.1} {start:>10.3} {span:>10.3}");
    }
    for w in &reader.warnings {
        say!("warning: {w}");
    }
    let mut missing = Vec::new();
    if !imu {
        missing.push("IMU");
    }
    if !wheels {
        missing.push("wheel speeds");
    }
    if !steering {
        missing.push("steering");
    }
    if missing.is_empty() {
        say!("all inputs present{}", if truth { "; truth channel present" } else { "" });
    } else {
        say!("missing: {}", missing.join(", "));
    }
    say!(
        "wheel torques (optional): {}",
        if torques { "present (the ax measurement uses them)" } else { "absent" }
    );
    if imu {
        let (six, n) = imu_axes;
        say!(
            "IMU axes: {}",
            if six == n {
                "all six in every sample (a turned IMU's [vehicle] imu_rotation can be applied; \
                 `dekf calibrate-imu` finds it from a drive)"
                    .to_string()
            } else if six == 0 {
                "x, y specific force and x, z rates (no az, pitch_rate: an imu_rotation that \
                 mixes them in leaves those body axes missing)"
                    .to_string()
            } else {
                format!("all six in {six} of {n} samples")
            }
        );
    }
    if let Some(st) = still.result() {
        say!(
            "standstill: {} IMU samples, the accelerometer's mean ax {:+.3}, ay {:+.3} m/s^2 \
             (the IMU's own axes; gravity alone reads 0)",
            st.samples,
            st.mean_ax,
            st.mean_ay
        );
        if let Some(w) = standstill_warning(&st, VehicleParams::<f64>::default().gravity) {
            say!("warning: {w}");
        }
    }
    say!(
        "road grade and bank (optional): {}",
        if road { "present (the model takes the road)" } else { "absent (a level road)" }
    );
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(o.as_bytes())?;
    stdout.flush()?;
    Ok(())
}
