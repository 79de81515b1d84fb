//! The validation against the truth simulator (the thesis' experiments, chapter 6).
//!
//! {double lane change, constant radius, mixed route} x {unladen, load 1, load 2}, each with
//! and without the parameter update, on the higher-fidelity truth simulator (`sim` feature):
//! final parameter errors, state RMS errors (layout of thesis Tables 6-1 / 6-2), the state
//! filter's mean NEES, and the fraction of seeded runs whose parameter truth lies inside the
//! final 2-sigma bound.
//!
//! `cargo run --release -p dekf-core --features sim --example validate -- [--seeds N]`
//!
//! The functions here are also used by `tests/validation.rs` (the CI assertions).
#![allow(dead_code, clippy::cast_precision_loss)]

use dekf_core::filter::{VehicleEstimator, VehicleSettings};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig, SimRun};
use dekf_core::vehicle::state::{px, sx, NP, NX};
use dekf_core::vehicle::FourDof;
use nalgebra::{SMatrix, SVector};

/// The state quantities compared with the truth, in the order of thesis Tables 6-1 / 6-2.
pub const RMS_NAMES: [&str; 6] = ["ax", "ay", "roll_rate", "roll", "yaw_rate", "sideslip"];

/// One filter run on one simulated log.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// Final parameter errors [%] `[m, b, hs, iz, ix]`.
    pub param_err_pct: [f64; NP],
    /// Whether the truth is inside the final +-2 sigma bound, per parameter.
    pub inside_2sigma: [bool; NP],
    /// Final relative standard deviations [%].
    pub param_std_pct: [f64; NP],
    /// RMS errors in the order of [`RMS_NAMES`] (SI).
    pub rms: [f64; 6],
    /// Mean NEES of the state filter over the run (5 for a consistent filter).
    pub nees: f64,
    /// Steps that failed (filter unchanged).
    pub failed: u64,
}

/// Simulates a maneuver (sensor noise from `seed`).
pub fn sim(
    maneuver: &str,
    load: LoadCase,
    seed: u64,
) -> Result<SimRun, Box<dyn std::error::Error>> {
    let mut cfg = SimConfig::new(Maneuver::from_name(maneuver)?, load, seed);
    // Diagnostics: NOBIAS=1 removes the IMU's per-run biases (white noise stays).
    if std::env::var("NOBIAS").is_ok() {
        cfg.sensors.gyro_bias = 0.0;
        cfg.sensors.accel_bias = 0.0;
    }
    Ok(simulate(&cfg)?)
}

/// Runs the filter over a simulated log; `update = false` freezes the parameters at the
/// initial guess (the thesis' "without update").
pub fn run_filter(
    run: &SimRun,
    settings: &VehicleSettings<f64>,
    update: bool,
) -> Result<CaseResult, Box<dyn std::error::Error>> {
    let mut model = FourDof::<f64>::thesis_van();
    if let Some(v) = std::env::var("FRS").ok().and_then(|v| v.parse::<f64>().ok()) {
        model.vehicle.front_roll_share = v;
    }
    // SLIP=pure|combined (default: the model's default).
    if let Some(m) =
        std::env::var("SLIP").ok().and_then(|s| dekf_core::tire::SlipMode::from_name(&s))
    {
        model.vehicle.slip_mode = m;
    }
    if std::env::var("THESISFORM").is_ok() {
        model.vehicle.form = dekf_core::vehicle::ModelForm::Thesis;
    }
    let ratio = model.vehicle.steering_ratio;
    let first = run.records.first().ok_or("empty run")?;
    let r = model.vehicle.wheel_radius;
    let vx0 = first.wheel_speeds.iter().sum::<f64>() * 0.25 * r;
    let mut f = VehicleEstimator::new(model, settings, vx0)?;
    if !update {
        f.freeze(true);
    }
    let mut sq = [0.0f64; 6];
    let mut n = 0.0f64;
    let mut nees = 0.0f64;
    let mut n_beta = 0.0f64;
    let mut failed = 0;
    let mut prev_t = first.t;
    for (k, rec) in run.records.iter().enumerate().skip(1) {
        let dt = rec.t - prev_t;
        prev_t = rec.t;
        let w = rec.wheel_speeds;
        let u = SVector::<f64, 5>::from([rec.steering_wheel_angle / ratio, w[0], w[1], w[2], w[3]]);
        let z =
            SVector::<f64, 4>::from([rec.imu.yaw_rate, rec.imu.ay, rec.imu.roll_rate, rec.imu.ax]);
        let rep = match f.step(dt, &u, &z) {
            Ok(r) => r,
            Err(_) => {
                failed += 1;
                continue;
            }
        };
        // UPDTRACE=t0:t1 lists the mass updates in that window (default 0:10 s).
        if let Ok(w) = std::env::var("UPDTRACE") {
            let mut it = w.split(':').map(|v| v.parse::<f64>().ok());
            let t0 = it.next().flatten().unwrap_or(0.0);
            let t1 = it.next().flatten().unwrap_or(10.0);
            if rec.t >= t0 && rec.t < t1 && rep.params_updated[0] {
                let e = f.estimate();
                eprintln!(
                    "UPD t {:.2} vx {:.2} z_ax {:+.3} e_ax {:+.3} z_ay {:+.3} e_ay {:+.3} mass {:.0} sd {:.0} hs {:.3} nis {:.2}",
                    rec.t, e.state[0], z[3], rep.innovation[3], z[1], rep.innovation[1], e.params[0], e.params_std[0], e.params[2], rep.nis
                );
            }
        }
        let e = f.estimate();
        let x: [f64; NX] = core::array::from_fn(|i| e.state[i]);
        let p: [f64; NP] = core::array::from_fn(|i| e.params[i]);
        let uu: [f64; 5] = core::array::from_fn(|i| u[i]);
        let out = f.model().eval(&x, &uu, &p);
        let t = &rec.truth;
        let est = [
            out.ax,
            out.ay,
            x[sx::ROLL_RATE],
            x[sx::ROLL],
            x[sx::YAW_RATE],
            x[sx::VY].atan2(x[sx::VX].abs()),
        ];
        let tru = [t.ax, t.ay, t.roll_rate, t.roll, t.yaw_rate, t.sideslip];
        if std::env::var("AXTRACE").is_ok() && (est[0] - tru[0]).abs() > 0.5 {
            eprintln!("AX t {:6.2} vx {:5.2} ax est {:+.2} truth {:+.2} drive {:.0} brake {:.0} kappa_rl {:+.4} w_rl {:.2}", rec.t, t.vx, est[0], tru[0], t.drive_torque, t.brake_torque, t.kappa[2], rec.wheel_speeds[2]);
        }
        if std::env::var("TRACE").is_ok() && k % 200 == 0 {
            eprintln!(
                "t {:6.1} vx {:5.2}/{:5.2} ax {:+.2}/{:+.2} ay {:+.2}/{:+.2} beta {:+.3}/{:+.3} mass {:.0} hs {:.3}",
                rec.t, x[sx::VX], t.vx, est[0], tru[0], est[1], tru[1], est[5], tru[5], p[0], p[2]
            );
        }
        // Sideslip is undefined at standstill: compared only above 2 m/s.
        let n_cmp = if t.vx.abs() > 2.0 { 6 } else { 5 };
        for i in 0..n_cmp {
            sq[i] += (est[i] - tru[i]).powi(2);
        }
        if n_cmp == 6 {
            n_beta += 1.0;
        }
        let xt = SVector::<f64, NX>::from([t.vx, t.vy, t.yaw_rate, t.roll, t.roll_rate]);
        let err = e.state - xt;
        let pcov: SMatrix<f64, NX, NX> = match &f {
            VehicleEstimator::Coupled(g) => *g.state_cov(),
            VehicleEstimator::Independent(g) => *g.state_cov(),
        };
        if let Some(inv) = pcov.try_inverse() {
            nees += (err.transpose() * inv * err)[(0, 0)];
        }
        n += 1.0;
    }
    let e = f.estimate();
    let truth = run.truth_params.to_array();
    let mut param_err_pct = [0.0; NP];
    let mut inside = [false; NP];
    let mut std_pct = [0.0; NP];
    for i in 0..NP {
        param_err_pct[i] = 100.0 * (e.params[i] - truth[i]) / truth[i];
        inside[i] = (e.params[i] - truth[i]).abs() <= 2.0 * e.params_std[i];
        std_pct[i] = 100.0 * e.params_std[i] / truth[i];
    }
    let rms = core::array::from_fn(|i| (sq[i] / if i == 5 { n_beta } else { n }.max(1.0)).sqrt());
    Ok(CaseResult {
        param_err_pct,
        inside_2sigma: inside,
        param_std_pct: std_pct,
        rms,
        nees: nees / n.max(1.0),
        failed,
    })
}

/// The loading cases.
pub fn loads() -> [(&'static str, LoadCase); 3] {
    [("unladen", LoadCase::Unladen), ("load 1", LoadCase::Load1), ("load 2", LoadCase::Load2)]
}

/// The maneuvers of the validation.
pub const MANEUVERS: [&str; 3] = ["dlc", "constant-radius", "route"];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let only: Option<&str> = args
        .iter()
        .position(|a| a == "--maneuver")
        .and_then(|i| args.get(i + 1))
        .map(String::as_str);
    let mut settings = VehicleSettings::<f64>::thesis_van();
    if let Some(v) = std::env::var("AXMIN").ok().and_then(|v| v.parse::<f64>().ok()) {
        settings.excitation.ax_min = v;
    }
    if let Some(v) = std::env::var("RAX").ok().and_then(|v| v.parse::<f64>().ok()) {
        settings.noise.ax = v;
    }
    if let Some(v) = std::env::var("RAY").ok().and_then(|v| v.parse::<f64>().ok()) {
        settings.noise.ay = v;
    }
    if let Some(v) = std::env::var("AYMIN").ok().and_then(|v| v.parse::<f64>().ok()) {
        settings.excitation.ay_min = v;
    }
    if let Some(v) = std::env::var("QSS").ok().and_then(|v| v.parse::<f64>().ok()) {
        for q in settings.qs.iter_mut() {
            *q *= v;
        }
    }
    if let Some(v) = std::env::var("PRS").ok().and_then(|v| v.parse::<f64>().ok()) {
        settings.param_r_scale = v;
    }
    if std::env::var("INDEP").is_ok() {
        settings.coupling = dekf_core::filter::Coupling::Independent;
    }
    println!("# dekf validation against the truth simulator ({seeds} noise seeds)\n");
    for man in MANEUVERS.iter().filter(|m| only.is_none_or(|o| o == **m)) {
        println!("## {man}\n");
        println!(
            "| load | update | m % | b % | hs % | iz % | ix % | {} | NEES | in 2 sigma |",
            RMS_NAMES.join(" | ")
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for (lname, load) in loads() {
            for update in [false, true] {
                let mut err_sum = [0.0; NP];
                let mut err_max = [0.0f64; NP];
                let mut rms = [0.0; 6];
                let mut nees = 0.0;
                let mut inside = [0u32; NP];
                for seed in 1..=seeds {
                    let run = sim(man, load, seed)?;
                    let r = run_filter(&run, &settings, update)?;
                    if update && std::env::var("PERSEED").is_ok() {
                        eprintln!(
                            "SEED {man} {lname} {seed}: {:+.2?} std {:.2?}",
                            r.param_err_pct, r.param_std_pct
                        );
                    }
                    for i in 0..NP {
                        err_sum[i] += r.param_err_pct[i];
                        err_max[i] = err_max[i].max(r.param_err_pct[i].abs());
                        inside[i] += u32::from(r.inside_2sigma[i]);
                    }
                    for i in 0..6 {
                        rms[i] += r.rms[i] / seeds as f64;
                    }
                    nees += r.nees / seeds as f64;
                }
                let pe: Vec<String> = (0..NP)
                    .map(|i| {
                        if update {
                            format!("{:+.1} (max {:.1})", err_sum[i] / seeds as f64, err_max[i])
                        } else {
                            "-".into()
                        }
                    })
                    .collect();
                let rm: Vec<String> = rms.iter().map(|v| format!("{v:.4}")).collect();
                let cov: Vec<String> = (0..NP)
                    .map(|i| format!("{:.0}%", 100.0 * f64::from(inside[i]) / seeds as f64))
                    .collect();
                println!(
                    "| {lname} | {} | {} | {} | {nees:.1} | {} |",
                    if update { "with" } else { "without" },
                    pe.join(" | "),
                    rm.join(" | "),
                    if update { cov.join(" ") } else { "-".into() }
                );
            }
        }
        println!();
    }
    let _ = px::MASS;
    Ok(())
}
