//! How well [`MountFit`] finds a turned IMU on the truth simulator's drives.
//!
//! `cargo run --release -p dekf-core --features sim --example mount_fit -- [--seeds N]
//! [--maneuver NAME]` prints, per manoeuvre, road and load, the mean and worst error of the
//! found roll, pitch and yaw against the simulator's mounting [deg], the mean standard
//! deviation the fit gives [deg], and the share of seeds whose error is within 2 of them.
//! The mounting is drawn per seed, each angle uniform in +-3 deg. `ROAD=level|designed`
//! keeps one road; `SENSORS=ideal` takes the sensors' noise and biases away.
#![allow(clippy::print_stdout)]

use dekf_core::sim::road::{DesignedRoad, RoadSpec};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SensorSpec, SimConfig};
use dekf_core::vehicle::{ImuRotation, MountFit, MountFitSettings, VehicleParams};

/// Uniform in `[-3, 3]` deg, from the seed and the angle's index (a hash: no shared stream).
fn angle(seed: u64, k: u64) -> f64 {
    let x =
        (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k << 17)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    #[allow(clippy::cast_precision_loss)]
    let u = (x >> 11) as f64 / (1u64 << 53) as f64;
    (u * 2.0 - 1.0) * 3f64.to_radians()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1));
    let seeds: u64 = flag("--seeds").map_or(Ok(10), |s| s.parse())?;
    let only = flag("--maneuver").cloned();
    let road_only = std::env::var("ROAD").ok();
    let ideal = std::env::var("SENSORS").is_ok_and(|v| v == "ideal");
    let vp = VehicleParams::<f64>::default();
    println!(
        "| manoeuvre | road | load | roll error mean (max) | pitch error mean (max) | yaw error mean (max) | std roll pitch yaw | within 2 std |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let roads =
        [("level", RoadSpec::Level), ("designed", RoadSpec::Designed(DesignedRoad::default()))];
    let loads =
        [("unladen", LoadCase::Unladen), ("load 1", LoadCase::Load1), ("load 2", LoadCase::Load2)];
    for name in ["dlc", "constant-radius", "accel-brake", "sine", "route"] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        for (road_name, road) in &roads {
            if road_only.as_deref().is_some_and(|r| r != *road_name) {
                continue;
            }
            for (load_name, load) in &loads {
                let (mut sum, mut max, mut std_sum) = ([0.0; 3], [0.0_f64; 3], [0.0; 3]);
                let mut inside = [0_u32; 3];
                let mut failed = Vec::new();
                let mut ok = 0_u32;
                for seed in 1..=seeds {
                    let mount = ImuRotation {
                        roll: angle(seed, 1),
                        pitch: angle(seed, 2),
                        yaw: angle(seed, 3),
                    };
                    let mut cfg = SimConfig::new(Maneuver::from_name(name)?, *load, seed);
                    if ideal {
                        cfg.sensors = SensorSpec::ideal();
                    }
                    cfg.sensors.imu_rotation = mount;
                    cfg.road = road.clone();
                    let run = simulate(&cfg)?;
                    let mut fit = MountFit::new(MountFitSettings::new(vp.wheel_radius))?;
                    for rec in &run.records {
                        let i = &rec.imu;
                        let (az, q) = (i.az.unwrap_or(f64::NAN), i.pitch_rate.unwrap_or(f64::NAN));
                        fit.push(
                            rec.t,
                            [i.ax, i.ay, az],
                            [i.roll_rate, q, i.yaw_rate],
                            rec.wheel_speeds,
                        );
                    }
                    match fit.finish() {
                        Ok(e) => {
                            ok += 1;
                            for k in 0..3 {
                                let d =
                                    (e.rotation.to_array()[k] - mount.to_array()[k]).to_degrees();
                                sum[k] += d;
                                max[k] = max[k].max(d.abs());
                                std_sum[k] += e.std[k].to_degrees();
                                inside[k] += u32::from(d.abs() <= 2.0 * e.std[k].to_degrees());
                            }
                        }
                        Err(e) => failed.push(format!("seed {seed}: {e}")),
                    }
                }
                if ok == 0 {
                    println!("| {name} | {road_name} | {load_name} | no answer: {} |", failed[0]);
                    continue;
                }
                let n = f64::from(ok);
                let cell = |k: usize| format!("{:+.3} ({:.3})", sum[k] / n, max[k]);
                let share = |k: usize| 100.0 * f64::from(inside[k]) / n;
                println!(
                    "| {name} | {road_name} | {load_name} | {} | {} | {} | {:.3} {:.3} {:.3} | {:.0}% {:.0}% {:.0}% |{}",
                    cell(0),
                    cell(1),
                    cell(2),
                    std_sum[0] / n,
                    std_sum[1] / n,
                    std_sum[2] / n,
                    share(0),
                    share(1),
                    share(2),
                    if failed.is_empty() {
                        String::new()
                    } else {
                        format!(" no answer in {} seeds: {}", failed.len(), failed[0])
                    }
                );
            }
        }
    }
    Ok(())
}
