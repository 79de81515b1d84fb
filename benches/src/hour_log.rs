//! A long log for the end-to-end replay benchmark.
//!
//! The truth simulator's longest manoeuvre is the delivery route (about 3.5 minutes). The
//! one-hour log repeats that run with shifted timestamps until the requested length, with a
//! 1 s gap between repetitions (longer than the replay's default `max_gap` of 0.5 s, so each
//! repetition restarts the state filter as a new trip would, and keeps the parameters). It is
//! written by `dekf_cli`'s own log writer, so it is the dekf JSON log format exactly.

use anyhow::{anyhow, Result};
use dekf_cli::cli::FormatArg;
use dekf_cli::commands::simulate::write_log;
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig, SimRun};
use std::path::Path;

/// Gap between two repetitions [s].
pub const GAP_S: f64 = 1.0;

/// Repeats `run` with shifted timestamps until it spans at least `seconds`.
pub fn repeat(run: &SimRun, seconds: f64) -> SimRun {
    let span = run.records.last().map_or(0.0, |r| r.t) + GAP_S;
    let mut out = run.clone();
    out.records.clear();
    let mut offset = 0.0;
    while offset < seconds && span > GAP_S {
        for r in &run.records {
            let mut r = *r;
            r.t += offset;
            if r.t > seconds {
                break;
            }
            out.records.push(r);
        }
        offset += span;
    }
    out
}

/// Simulates the route (load 1, seed 7) and writes `seconds` of it to `path` in the JSON form.
/// Returns the number of IMU samples written.
pub fn write_hour_log(path: &Path, seconds: f64) -> Result<usize> {
    let maneuver = Maneuver::from_name("route").map_err(|e| anyhow!("{e}"))?;
    let run = simulate(&SimConfig::new(maneuver, LoadCase::Load1, 7))
        .map_err(|e| anyhow!("simulation failed: {e}"))?;
    let long = repeat(&run, seconds);
    let label = format!(
        "dekf benchmark log: the route manoeuvre (load 1, seed 7) repeated to {seconds} s with a \
         {GAP_S} s gap between repetitions"
    );
    write_log(&long, FormatArg::Json, path, &label, true, true)?;
    Ok(long.records.len())
}
