//! The host side of the microcontroller check (scripts/embedded.sh):
//!
//! - `host drive OUT [MANEUVER LOAD SEED]` simulates a run with the truth simulator (default:
//!   the double lane change with load 1, seed 1) and writes it as a drive (`dekf_embedded`'s
//!   layout, f32);
//! - `host replay DRIVE` replays a drive through the f32 estimator and prints the `result`
//!   lines the firmware prints on the target.
#![allow(clippy::print_stdout)]

use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig};
use dekf_core::vehicle::FourDof;
use dekf_embedded::{header_bytes, replay, write_outcome, Drive, Record};
use std::process::ExitCode;

fn usage() -> String {
    "usage: host drive OUT [MANEUVER LOAD SEED] | host replay DRIVE".to_owned()
}

/// Simulates the run and returns the drive's bytes.
fn drive(maneuver: &str, load: &str, seed: u64) -> Result<Vec<u8>, String> {
    let load = LoadCase::from_name(load).ok_or_else(|| format!("unknown load `{load}`"))?;
    let maneuver = Maneuver::from_name(maneuver).map_err(|e| e.to_string())?;
    let run = simulate(&SimConfig::new(maneuver, load, seed)).map_err(|e| e.to_string())?;
    let model = FourDof::<f64>::thesis_van();
    let (ratio, radius) = (model.vehicle.steering_ratio, model.nominal_rolling_radius());
    let first = run.records.first().ok_or("the simulation has no records")?;
    // The same start as the validation (`dekf_core::sim::validation::run_case_with`).
    let vx0 = first.wheel_speeds.iter().sum::<f64>() * 0.25 * radius;
    let n = u32::try_from(run.records.len() - 1).map_err(|_| "too many records")?;
    #[allow(clippy::cast_possible_truncation)] // f64 -> f32 is the point: the drive is f32
    let f = |v: f64| v as f32;
    let mut out = header_bytes(n, f(vx0)).to_vec();
    for pair in run.records.windows(2) {
        let (prev, rec) = (&pair[0], &pair[1]);
        let w = rec.wheel_speeds;
        let i = &rec.imu;
        let r = Record {
            dt: f(rec.t - prev.t),
            u: [f(rec.steering_wheel_angle / ratio), f(w[0]), f(w[1]), f(w[2]), f(w[3])],
            z: [f(i.yaw_rate), f(i.ay), f(i.roll_rate), f(i.ax)],
            torque: rec.wheel_torques.map(f),
        };
        out.extend_from_slice(&r.to_bytes());
    }
    Ok(out)
}

fn run(args: &[String]) -> Result<(), String> {
    match args {
        [cmd, out, rest @ ..] if cmd == "drive" => {
            let (maneuver, load, seed) = match rest {
                [] => ("dlc", "load1", 1),
                [m, l, s] => (m.as_str(), l.as_str(), s.parse().map_err(|_| usage())?),
                _ => return Err(usage()),
            };
            let bytes = drive(maneuver, load, seed)?;
            std::fs::write(out, &bytes).map_err(|e| format!("{out}: {e}"))?;
            println!("wrote {out}: {maneuver}, {load}, seed {seed}, {} bytes", bytes.len());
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
