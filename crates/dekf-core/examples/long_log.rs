//! A long log from one simulated run: the run's samples driven `--passes` times through one
//! filter (time shifted by the run's span plus one second per pass, the filter's state
//! restarted at each pass's first sample as a replay restarts it after a gap), printing the
//! parameters after each pass. It measures how the estimate behaves as the data grow, which
//! a single run cannot show (docs/diagnosis.md, sections 11-12).
//!
//! `cargo run --release -p dekf-core --features sim --example long_log -- [--maneuver route]
//! [--load load1] [--seed 7] [--passes 17] [--joint]`
//!
//! `--joint` runs the joint (augmented-state) EKF over the same model and settings
//! ([`dekf_core::filter::JointEkf`]) next to the dual EKF. The settings take the `validate`
//! example's environment knobs (`GAIN`, `NOTORQUE`, `TORQUE_MINACC`, ...), the simulator
//! those of `common::apply_truth_knobs`.
#![allow(clippy::cast_precision_loss)]

use dekf_core::filter::{Decision, JointVehicle, VehicleEstimator};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig, SimRecord};
use dekf_core::vehicle::state::{yx, NU, NY};
use nalgebra::SVector;

mod common;

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(String::as_str)
}

/// The filter's input and measurement of a record (`ratio`: the steering ratio).
fn io(rec: &SimRecord, ratio: f64) -> (SVector<f64, NU>, SVector<f64, NY>) {
    let w = rec.wheel_speeds;
    (
        SVector::from([rec.steering_wheel_angle / ratio, w[0], w[1], w[2], w[3]]),
        SVector::from([rec.imu.yaw_rate, rec.imu.ay, rec.imu.roll_rate, rec.imu.ax]),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let maneuver = Maneuver::from_name(arg(&args, "--maneuver").unwrap_or("route"))?;
    let load_name = arg(&args, "--load").unwrap_or("load1");
    let load = LoadCase::from_name(load_name).ok_or("--load: unladen, load1 or load2")?;
    let seed: u64 = arg(&args, "--seed").map_or(Ok(7), str::parse)?;
    let passes: u32 = arg(&args, "--passes").map_or(Ok(17), str::parse)?;
    let joint = args.iter().any(|a| a == "--joint");
    // `NAN_CH=i,j`: measurement channels (yaw_rate, ay, roll_rate, ax) withheld as missing.
    let withheld: Vec<usize> = std::env::var("NAN_CH")
        .map(|v| v.split(',').filter_map(|c| c.trim().parse().ok()).collect())
        .unwrap_or_default();

    let mut cfg = SimConfig::new(maneuver.clone(), load, seed);
    common::apply_truth_knobs(&mut cfg);
    let run = simulate(&cfg)?;
    let model = common::estimator_model();
    let settings = common::estimator_settings();
    let ratio = model.vehicle.steering_ratio;
    let r = model.vehicle.wheel_radius;
    let first = run.records.first().ok_or("empty run")?;
    let vx0 = first.wheel_speeds.iter().sum::<f64>() * 0.25 * r;
    let mut dual = VehicleEstimator::new(model, &settings, vx0)?;
    let mut joint_f: Option<JointVehicle<f64>> = if joint { Some(dual.joint()?) } else { None };
    let tp = run.truth_params;
    let e = run.torque_gain_error;
    // The gains that undo the sensor's error: it reads (1 + e) T of a true T.
    let g_true = [1.0 / (1.0 + e[0]), 1.0 / (1.0 + e[1])];
    println!(
        "# {} {} seed {seed}: truth mass {:.1} kg, b {:.4} m, hs {:.4} m; gains that undo the sensor {:.4} / {:.4}",
        maneuver.name(),
        load_name,
        tp.mass,
        tp.b,
        tp.hs,
        g_true[0],
        g_true[1]
    );
    println!(
        "| pass | filter | mass % | mass std % | b % | hs % | g_drive (std) | g_brake (std) | ax innovation drive / brake / other [m/s^2] | b_ax [m/s^2] | failed |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let pct = |v: f64, t: f64| 100.0 * (v - t) / t;
    for pass in 1..=passes {
        let (mut fail_d, mut fail_j) = (0u64, 0u64);
        // Mean `ax` innovation of the dual filter where a wheel drives / brakes by more than
        // 50 N m, and elsewhere: [sum, count] each.
        let mut inn = [[0.0f64; 2]; 3];
        // A new pass starts after a gap: the state restarts at the wheel speeds, the
        // parameters carry on (the replay's `max_gap` behaviour).
        dual.reset_state(vx0)?;
        if let Some(j) = joint_f.as_mut() {
            j.reset_vehicle_state(vx0)?;
        }
        let mut prev_t = first.t;
        for rec in run.records.iter().skip(1) {
            let dt = rec.t - prev_t;
            prev_t = rec.t;
            let (u, mut z) = io(rec, ratio);
            for &c in &withheld {
                z[c] = f64::NAN;
            }
            match dual.step_driven(dt, &u, &z, Some(&rec.wheel_torques)) {
                Ok(rep) if rep.decisions[yx::AX] == Decision::Used => {
                    let t = rec.wheel_torques;
                    let k = if t.iter().any(|v| *v > 50.0) {
                        0
                    } else if t.iter().any(|v| *v < -50.0) {
                        1
                    } else {
                        2
                    };
                    inn[k][0] += rep.innovation[yx::AX];
                    inn[k][1] += 1.0;
                }
                Ok(_) => {}
                Err(_) => fail_d += 1,
            }
            if let Some(j) = joint_f.as_mut() {
                if j.step_driven(dt, &u, &z, Some(&rec.wheel_torques)).is_err() {
                    fail_j += 1;
                }
            }
        }
        let est = dual.estimate();
        println!(
            "| {pass} | dual | {:+.2} | {:.2} | {:+.2} | {:+.2} | {:.4} ({:.4}) | {:.4} ({:.4}) | {:+.4} / {:+.4} / {:+.4} | {:+.4} | {fail_d} |",
            pct(est.params[0], tp.mass),
            100.0 * est.params_std[0] / tp.mass,
            pct(est.params[1], tp.b),
            pct(est.params[2], tp.hs),
            est.torque_gain[0],
            est.torque_gain_std[0],
            est.torque_gain[1],
            est.torque_gain_std[1],
            inn[0][0] / inn[0][1].max(1.0),
            inn[1][0] / inn[1][1].max(1.0),
            inn[2][0] / inn[2][1].max(1.0),
            est.accel_bias[0],
        );
        if let Some(j) = joint_f.as_ref() {
            let (p5, g) = j.params5();
            let sd = j.param_cov()[(0, 0)].max(0.0).sqrt();
            println!(
                "| {pass} | joint | {:+.2} | {:.2} | {:+.2} | {:+.2} | {:.4} | {:.4} | | | {fail_j} |",
                pct(p5[0], tp.mass),
                100.0 * sd / tp.mass,
                pct(p5[1], tp.b),
                pct(p5[2], tp.hs),
                g[0],
                g[1],
            );
        }
    }
    Ok(())
}
