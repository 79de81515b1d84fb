//! The host side of the microcontroller check (scripts/embedded.sh):
//!
//! - `host drive LOG OUT` reads a dekf log's inputs as `dekf replay` takes them (its reader,
//!   topics and sample-and-hold, `dekf_cli`) and writes them as a drive (`dekf_embedded`'s
//!   layout, f32): the bundled sample log, in the check;
//! - `host replay DRIVE` replays a drive through the f32 estimator and prints the `result`
//!   lines the firmware prints on the target;
//! - `host cli LOG` replays the log with `dekf replay --filter-precision f32` (the library
//!   call) and prints its final parameters as `cli` lines with their f32 bits, which must be
//!   the firmware's.
#![allow(clippy::print_stdout)]

use dekf_cli::boundary;
use dekf_cli::cli::{CompressionArg, FilterPrecision, ReplayArgs, TimeSource};
use dekf_cli::log::read::{InputHold, InputReader, Payload, Topics, DEFAULT_ROAD};
use dekf_core::vehicle::state::NW;
use dekf_core::vehicle::ImuRotation;
use dekf_embedded::{header_bytes, replay, write_outcome, Drive, Record, PARAM_NAMES};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn usage() -> String {
    "usage: host drive LOG OUT | host replay DRIVE | host cli LOG".to_owned()
}

#[allow(clippy::cast_possible_truncation)] // f64 -> f32 is the point: the drive is f32
fn f(v: f64) -> f32 {
    v as f32
}

/// The drive of `log`: each IMU sample the replay would filter, with the inputs it would
/// hold then. The replay's first sample with inputs only starts the filter (the drive's
/// `vx0`); stale torques are NaN, which the estimator takes as no torques, as the replay's
/// `None`. A log the replay would treat specially (a non-finite IMU value, time going
/// backwards, a gap that restarts the filter, a road channel) is refused: the drive has no
/// place for it.
fn drive(log: &Path) -> Result<Vec<u8>, String> {
    let cfg = dekf_cli::config::load(None, None).map_err(|e| format!("{e:#}"))?;
    let topics = Topics::new(None, None, None, None)
        .with_torques(None)
        .with_road(Some(DEFAULT_ROAD.into()))
        .with_latency(cfg.latency);
    let name = log.display();
    let mut reader =
        InputReader::open(log, topics, TimeSource::Log).map_err(|e| format!("{e:#}"))?;
    let mut inputs = InputHold::default();
    let (ratio, radius) = (cfg.model.vehicle.steering_ratio, cfg.model.nominal_rolling_radius());
    let (mut vx0, mut last) = (None, None::<u64>);
    let mut records = Vec::new();
    while let Some(ev) = reader.next_event().map_err(|e| format!("{e:#}"))? {
        let t = ev.time_ns;
        match ev.payload {
            Payload::Inputs { wheels, steering, torques } => {
                inputs.take_inputs(t, wheels, steering, torques);
            }
            Payload::Road { .. } => return Err(format!("{name}: a road channel: not supported")),
            Payload::Imu { accel, rate } => {
                // The thesis van's configuration: the IMU in the body's axes.
                let z = boundary::imu_measurement(accel, rate, &ImuRotation::IDENTITY);
                if z.iter().any(|v| !v.is_finite()) {
                    return Err(format!("{name}: a non-finite IMU value at {t} ns"));
                }
                let Some((swa, wheels)) = inputs.at(t) else { continue };
                let Some(prev) = last else {
                    vx0 = Some(boundary::speed_from_wheels(wheels, radius));
                    last = Some(t);
                    continue;
                };
                if t <= prev {
                    return Err(format!("{name}: IMU time going backwards at {t} ns"));
                }
                let dt = (t - prev) as f64 * 1e-9;
                if dt > cfg.max_gap {
                    return Err(format!("{name}: a gap of {dt} s at {t} ns"));
                }
                last = Some(t);
                let u = boundary::input(swa, wheels, ratio);
                let torque = inputs.torques_at(t).unwrap_or([f64::NAN; NW]);
                records.push(Record {
                    dt: f(dt),
                    u: core::array::from_fn(|i| f(u[i])),
                    z: core::array::from_fn(|i| f(z[i])),
                    torque: torque.map(f),
                });
            }
            Payload::Truth(_) | Payload::Other => {}
        }
    }
    let vx0 = vx0.ok_or_else(|| format!("{name}: no IMU sample with inputs"))?;
    let n = u32::try_from(records.len()).map_err(|_| format!("{name}: too many samples"))?;
    let mut out = header_bytes(n, f(vx0)).to_vec();
    for r in &records {
        out.extend_from_slice(&r.to_bytes());
    }
    Ok(out)
}

/// `dekf replay LOG --filter-precision f32`'s final parameters, as `cli` lines.
fn cli(log: &Path) -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("dekf-embedded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let args = ReplayArgs {
        log: log.to_path_buf(),
        output: Some(dir.join("out.mcap")),
        vehicle: None,
        tire: None,
        csv: None,
        summary_json: None,
        freeze_params: false,
        outputs_only: true,
        time_source: TimeSource::Log,
        topic_imu: None,
        topic_wheels: None,
        topic_steering: None,
        topic_truth: None,
        topic_torques: None,
        topic_road: None,
        no_road: true,
        compression: CompressionArg::None,
        filter_precision: FilterPrecision::F32,
        calibrate_imu: false,
    };
    let s = dekf_cli::commands::replay::run(&args, true);
    let _ = std::fs::remove_dir_all(&dir);
    let s = s.map_err(|e| format!("{e:#}"))?;
    let mut text = format!("cli steps {}\n", s.steps);
    for name in PARAM_NAMES {
        let v = s.params.get(name).ok_or_else(|| format!("no {name} in the summary"))?.value;
        // The f32 estimator's value read out in f64: exact, so its f32 bits are the value's.
        text += &format!("cli {name} bits {:08x}\n", f(v).to_bits());
    }
    Ok(text)
}

fn run(args: &[String]) -> Result<(), String> {
    match args {
        [cmd, log, out] if cmd == "drive" => {
            let bytes = drive(Path::new(log))?;
            std::fs::write(out, &bytes).map_err(|e| format!("{out}: {e}"))?;
            println!("wrote {out} from {log}: {} bytes", bytes.len());
            Ok(())
        }
        [cmd, path] if cmd == "replay" => {
            let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
            let drive = Drive::parse(&bytes).map_err(|e| format!("{path}: {e}"))?;
            let outcome = replay(&drive).map_err(|e| format!("{path}: {e}"))?;
            let mut text = String::new();
            write_outcome(&outcome, &mut text).map_err(|e| e.to_string())?;
            print!("{text}");
            Ok(())
        }
        [cmd, log] if cmd == "cli" => {
            print!("{}", cli(&PathBuf::from(log))?);
            Ok(())
        }
        _ => Err(usage()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
