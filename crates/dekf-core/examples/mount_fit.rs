//! How well [`MountFit`] finds a turned IMU on the truth simulator's drives.
//!
//! `cargo run --release -p dekf-core --features sim --example mount_fit -- [--seeds N]`
//! prints, per manoeuvre, load and road, the mean and worst error of the found roll, pitch
//! and yaw against the simulator's mounting [deg], the mean jackknife standard deviation
//! [deg], and the share of seeds whose error is within 2 of them. The mounting is drawn per
//! seed, each angle uniform in +-3 deg (the IMU's axes the body's: `MOUNT=zero`).

use dekf_core::sim::road::{DesignedRoad, RoadSpec};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig};
use dekf_core::vehicle::{ImuRotation, MountFit, MountFitSettings, VehicleParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let zero = std::env::var("MOUNT").is_ok_and(|v| v == "zero");
    let ideal = std::env::var("IDEAL").is_ok();
    let only = args.iter().position(|a| a == "--maneuver").and_then(|i| args.get(i + 1)).cloned();
    let vp = VehicleParams::<f64>::default();
    println!(
        "| manoeuvre | road | load | roll err mean (max) | pitch err mean (max) | yaw err mean (max) | std roll pitch yaw | in 2 std |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for name in ["dlc", "constant-radius", "accel-brake", "sine", "route"] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        for (road_name, road) in
            [("level", RoadSpec::Level), ("designed", RoadSpec::Designed(DesignedRoad::default()))]
        {
            if std::env::var("ROAD").is_ok_and(|r| r != road_name) {
                continue;
            }
            for (load_name, load) in [
                ("unladen", LoadCase::Unladen),
                ("load 1", LoadCase::Load1),
                ("load 2", LoadCase::Load2),
            ] {
                let mut err_sum = [0.0; 3];
                let mut err_max = [0.0_f64; 3];
                let mut std_sum = [0.0; 3];
                let mut inside = [0_u32; 3];
                let mut failed = Vec::new();
                for seed in 1..=seeds {
                    let mount = if zero {
                        // Not quite the identity, so that the log has all six axes.
                        ImuRotation { yaw: 1e-9, ..ImuRotation::IDENTITY }
                    } else {
                        let u = |k: u64| {
                            let x = (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k << 17))
                                .wrapping_mul(0xBF58_476D_1CE4_E5B9);
                            ((x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * 3f64.to_radians()
                        };
                        ImuRotation { roll: u(1), pitch: u(2), yaw: u(3) }
                    };
                    let mut cfg = SimConfig::new(Maneuver::from_name(name).unwrap(), load, seed);
                    if ideal {
                        cfg.sensors = dekf_core::sim::sensors::SensorSpec::ideal();
                    }
                    cfg.sensors.imu_rotation = mount;
                    cfg.road = road.clone();
                    let run = simulate(&cfg).expect("simulation");
                    let mut fit = MountFit::new(MountFitSettings::new(vp.wheel_radius)).unwrap();
                    if let Ok(path) = std::env::var("DUMP") {
                        use std::io::Write;
                        let mut f = std::io::BufWriter::new(
                            std::fs::File::create(format!(
                                "{path}-{name}-{load_name}-{road_name}.csv"
                            ))
                            .unwrap(),
                        );
                        for rec in &run.records {
                            let i = &rec.imu;
                            let t = &rec.truth;
                            writeln!(
                                f,
                                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                                rec.t,
                                i.ax,
                                i.ay,
                                i.az.unwrap_or(f64::NAN),
                                i.roll_rate,
                                i.pitch_rate.unwrap_or(f64::NAN),
                                i.yaw_rate,
                                rec.wheel_speeds[0],
                                rec.wheel_speeds[1],
                                rec.wheel_speeds[2],
                                rec.wheel_speeds[3],
                                t.pitch,
                                t.roll,
                                t.ax,
                                t.ay,
                                t.vx,
                                t.vy,
                                t.yaw_rate
                            )
                            .unwrap();
                        }
                    }
                    for rec in &run.records {
                        let i = &rec.imu;
                        let az = i.az.unwrap_or(vp.gravity);
                        let q = i.pitch_rate.unwrap_or(0.0);
                        fit.push(
                            rec.t,
                            [i.ax, i.ay, az],
                            [i.roll_rate, q, i.yaw_rate],
                            rec.wheel_speeds,
                        );
                    }
                    match fit.finish() {
                        Ok(e) => {
                            for k in 0..3 {
                                let d =
                                    (e.rotation.to_array()[k] - mount.to_array()[k]).to_degrees();
                                err_sum[k] += d;
                                err_max[k] = err_max[k].max(d.abs());
                                std_sum[k] += e.std[k].to_degrees();
                                inside[k] += u32::from(d.abs() <= 2.0 * e.std[k].to_degrees());
                            }
                        }
                        Err(e) => failed.push(format!("seed {seed}: {e}")),
                    }
                }
                let ok = seeds as f64 - failed.len() as f64;
                if ok == 0.0 {
                    println!("| {name} | {road_name} | {load_name} | no answer: {} |", failed[0]);
                    continue;
                }
                let cell = |k: usize| format!("{:+.3} ({:.3})", err_sum[k] / ok, err_max[k]);
                println!(
                    "| {name} | {road_name} | {load_name} | {} | {} | {} | {:.3} {:.3} {:.3} | {:.0}% {:.0}% {:.0}% |{}",
                    cell(0),
                    cell(1),
                    cell(2),
                    std_sum[0] / ok,
                    std_sum[1] / ok,
                    std_sum[2] / ok,
                    100.0 * f64::from(inside[0]) / ok,
                    100.0 * f64::from(inside[1]) / ok,
                    100.0 * f64::from(inside[2]) / ok,
                    if failed.is_empty() { String::new() } else { format!(" {} failed: {}", failed.len(), failed[0]) }
                );
            }
        }
    }
}
