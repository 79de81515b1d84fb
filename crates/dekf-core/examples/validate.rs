//! The validation report against the truth simulator (the thesis' experiments, chapter 6).
//!
//! {double lane change, constant radius, mixed route} x {unladen, load 1, load 2}, each with
//! and without the parameter update, on the higher-fidelity truth simulator (`sim` feature):
//! final parameter errors (mean and worst over the seeds), state RMS errors (layout of thesis
//! Tables 6-1 / 6-2), the state filter's mean NEES, and the fraction of seeded runs whose
//! parameter truth lies inside the final 2-sigma bound; the torque gains' and the
//! roll-stiffness share's errors (the share's absolute, against the simulator's 0.55) and
//! bounds. The scoring is
//! [`dekf_core::sim::validation::run_case`], shared with `tests/validation.rs` (the CI
//! targets) and the Python package.
//!
//! `cargo run --release -p dekf-core --features sim --example validate -- [--seeds N]
//! [--maneuver dlc|constant-radius|route|accel-brake|sine]`
//!
//! Diagnostic knobs (environment, for experiments; unset in CI): the model `SLIP=pure|combined`,
//! `FRS` (front roll share), `RELAXMODEL` / `NORELAX` (lateral tyre relaxation on / off), `THESISFORM`, `DRAG` / `FROLL` (scale the drag area / rolling resistance), `STEERLAG` (the steering lag [s]), `RELAXEST=k` (the model's relaxation lengths times k), `NOLONRELAX` / `LONRELAXEST=k` (the longitudinal relaxation off / its lengths times k); the settings `AXMIN`, `AYMIN`, `RAX`, `RAY`, `QSS`
//! (scales `qs`), `PRS` (param_r_scale), `MINSPEED` (excitation), `INDEP`, `ABIAS` / `NOABIAS` (accelerometer bias states on / off), `ABIAS_STD0`, `ABIAS_WALK`, `NOCONSIDER` (the state filter takes the parameters as exact), `NOTORQUE` (wheel torques not used), `TORQUE_REL`, `TORQUE_MINSPEED`, `TORQUE_MINACC`, `GAIN` / `NOGAIN` (the torque gains as parameters, `TorqueGain`, on / off), `SLIPAX` / `NOSLIPAX` (the slips' `ax` informs the parameters or not, `slip_ax_params`), `NOSHARE` (the roll-stiffness share held at the model's, `roll_share = None`), `SHARE_STD` (its prior std), `GAIN_CONSIDER` (with `GAIN`: considered, not estimated), `GAIN_STD_SCALE` (with `GAIN`: scales their prior std; 1e-4: as good as known), `SHARED` / `SEPARATE` (one / two
//! linearisations per step), `ONESTEP` (the thesis' one-step
//! parameter Jacobian), `WALKMIN=f` (random-walk floor, f x param_walk0), `PSTD0=k` / `PSTD0_M=k` (the parameters' /
//! the mass's prior std times k), `PWALK0=k` (their random walk times k), `QSI=i:k` (the state
//! process noise's component i times k), `INIT_TRUTH` (start from the true parameters), `IMU_EST=x,y,z` (the model's IMU position),
//! `RWEST=k` (the model's rolling radius times k), `RRSCALE=std` (the rolling-radius scale
//! estimated with that prior std; `RR_MINSPEED`, `RR_AX` / `RR_CH=bits` its channels, yaw_rate
//! ay roll_rate ax; adds its columns to the tables); the
//! simulator's knobs of `common::apply_truth_knobs` (`P_FRS`, `RELAX`, `RELAX_LAT_ONLY`,
//! `NOLAG`, `NOBIAS`, `NOTORQUEGAIN`, `CDAMP`, `IDEAL`, `NOWHEELNOISE`, `NOQUANT`, `IMU`,
//! `ROAD=level|designed` with `ROAD_CROSSFALL`, `ROAD_SUPER`, `ROAD_GRADE`); what the estimator
//! is told of the road, `ROADIN=truth|map` with `ROADIN_BANK_SCALE`, `ROADIN_BANK_OFFSET`,
//! `ROADIN_GRADE_OFFSET` (`common::road_knowledge`; unset: the level road);
//! output `PERSEED` (each seed's errors), `TRACE` (every 2 s), `UPDTRACE=t0:t1` (each mass
//! update in the window). `PRECISION=f32` runs the estimator in f32 (the microcontroller's),
//! its model and settings configured in f64 with every knob above and then cast
//! (`FourDof::cast`, `VehicleSettings::cast`); the per-step printers are f64 only.
#![allow(clippy::cast_precision_loss)]

use dekf_core::filter::{Estimate, VehicleReport, VehicleSettings};
use dekf_core::sim::validation::{
    run_case_in, run_case_with, CaseResult, LOADS, MANEUVERS, RMS_NAMES,
};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig, SimRecord, SimRun};
use dekf_core::vehicle::state::NP;

mod common;
use common::env_set;

/// Simulates a maneuver (sensor noise from `seed`).
fn sim(maneuver: &str, load: LoadCase, seed: u64) -> Result<SimRun, Box<dyn std::error::Error>> {
    let mut cfg = SimConfig::new(Maneuver::from_name(maneuver)?, load, seed);
    common::apply_truth_knobs(&mut cfg);
    let mut run = simulate(&cfg)?;
    if env_set("COMPENSATE") {
        common::undo_latencies(&mut run);
    }
    Ok(run)
}

/// The TRACE / UPDTRACE printer.
fn tracer() -> impl FnMut(&SimRecord, &Estimate<f64>, &VehicleReport<f64>) {
    let trace = env_set("TRACE");
    let window = std::env::var("UPDTRACE").ok().map(|w| {
        let mut it = w.split(':').map(|v| v.parse::<f64>().ok());
        (it.next().flatten().unwrap_or(0.0), it.next().flatten().unwrap_or(10.0))
    });
    let mut k = 0u64;
    move |rec, e, rep| {
        k += 1;
        if rec.truth.vx > 2.0 {
            NLL.with(|c| {
                let (mut sum, mut n) = c.get();
                for i in 0..rep.innovation.len() {
                    if rep.decisions[i] == dekf_core::filter::Decision::Used {
                        sum += 0.5
                            * (rep.nis_each[i]
                                + (2.0 * std::f64::consts::PI * rep.innovation_var[i]).ln());
                    }
                }
                n += 1.0;
                c.set((sum, n));
            });
        }
        let t = &rec.truth;
        if trace && k % 200 == 0 {
            eprintln!(
                "t {:6.1} vx {:5.2}/{:5.2} r {:+.3}/{:+.3} mass {:.0} b {:.3} hs {:.3} c_w {:.4} +- {:.4}",
                rec.t,
                e.state[0],
                t.vx,
                e.state[2],
                t.yaw_rate,
                e.params[0],
                e.params[1],
                e.params[2],
                e.rolling_radius_scale,
                e.rolling_radius_scale_std
            );
        }
        if let Some((t0, t1)) = window {
            if rec.t >= t0 && rec.t < t1 && rep.params_updated[0] {
                eprintln!(
                    "UPD t {:.2} vx {:.2} z_ax {:+.3} e_ax {:+.3} z_ay {:+.3} e_ay {:+.3} mass {:.0} sd {:.0} hs {:.3} nis {:.2}",
                    rec.t, e.state[0], rec.imu.ax, rep.innovation[3], rec.imu.ay, rep.innovation[1],
                    e.params[0], e.params_std[0], e.params[2], rep.nis
                );
            }
        }
    }
}

thread_local! {
    /// `NLL`: the innovations' Gaussian negative log-likelihood summed over the used channels
    /// (sum, steps) of the current run, above 2 m/s.
    static NLL: std::cell::Cell<(f64, f64)> = const { std::cell::Cell::new((0.0, 0.0)) };
}

/// `PRECISION`: whether the estimator runs in f32 (`f32`) or f64 (`f64` or unset).
fn in_f32() -> Result<bool, String> {
    match std::env::var("PRECISION").as_deref() {
        Err(_) | Ok("f64") => Ok(false),
        Ok("f32") => Ok(true),
        Ok(other) => Err(format!("PRECISION must be f32 or f64, not `{other}`")),
    }
}

fn run_one(
    run: &SimRun,
    settings: &VehicleSettings<f64>,
    update: bool,
    f32: bool,
) -> Result<CaseResult, Box<dyn std::error::Error>> {
    let mut obs = tracer();
    NLL.with(|c| c.set((0.0, 0.0)));
    // INIT_TRUTH: the filter starts from the true parameters (a fixed-point test).
    let mut settings = settings.clone();
    if env_set("INIT_TRUTH") {
        settings.initial = run.truth_params;
    }
    let road = common::road_knowledge();
    let model = common::estimator_model();
    let r = if f32 {
        run_case_in(run, model.cast::<f32>(), &settings.cast(), update, road, None)?
    } else {
        run_case_with(run, model, &settings, update, road, Some(&mut obs))?
    };
    if update && env_set("NLL") {
        let (sum, n) = NLL.with(std::cell::Cell::get);
        eprintln!(
            "NLL {:.5} over {n} steps; b {:+.2} % mass {:+.2} %",
            sum / n.max(1.0),
            r.param_err_pct[1],
            r.param_err_pct[0]
        );
    }
    Ok(r)
}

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
    let settings = common::estimator_settings();
    let f32 = in_f32()?;
    let precision = if f32 { ", estimator in f32" } else { "" };
    println!("# dekf validation against the truth simulator ({seeds} noise seeds{precision})\n");
    // `--maneuver` also takes the simulator's other manoeuvres (accel-brake, sine).
    let list: Vec<&str> = only.map_or_else(|| MANEUVERS.to_vec(), |o| vec![o]);
    // With the rolling-radius scale estimated (RRSCALE), two more columns: its error against
    // the one that takes the model's radius to the simulator's, and its bound.
    let radius = settings.rolling_radius.is_some();
    let (radius_head, radius_rule) =
        if radius { (" c_w error % | c_w in 2 sigma |", "---|---|") } else { ("", "") };
    for man in &list {
        println!("## {man}\n");
        println!(
            "| load | update | m % | b % | hs % | iz % | ix % | {} | NEES | in 2 sigma | g_drive % | g_brake % | gains in 2 sigma | k_f error | k_f in 2 sigma |{radius_head}",
            RMS_NAMES.join(" | ")
        );
        println!(
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|{radius_rule}"
        );
        for (lname, load) in LOADS {
            for update in [false, true] {
                let mut err_sum = [0.0; NP];
                let mut err_max = [0.0f64; NP];
                let mut rms = [0.0; 6];
                let mut nees = 0.0;
                let mut inside = [0u32; NP];
                let mut gain_sum = [0.0; 2];
                let mut gain_max = [0.0f64; 2];
                let mut gain_inside = [0u32; 2];
                let (mut share_sum, mut share_max, mut share_inside) = (0.0, 0.0f64, 0u32);
                let (mut c_sum, mut c_max, mut c_inside) = (0.0, 0.0f64, 0u32);
                for seed in 1..=seeds {
                    let run = sim(man, load, seed)?;
                    let r = run_one(&run, &settings, update, f32)?;
                    if update && env_set("PERSEED") {
                        eprintln!(
                            "SEED {man} {lname} {seed}: {:+.2?} std {:.2?} gains {:+.2?} share {:+.3}{} radius {:+.2} %{}",
                            r.param_err_pct,
                            r.param_std_pct,
                            r.gain_err_pct,
                            r.roll_share_err,
                            if r.roll_share_inside_2sigma { "" } else { " (outside 2 sigma)" },
                            r.radius_scale_err_pct,
                            if r.radius_scale_inside_2sigma { "" } else { " (outside 2 sigma)" },
                        );
                    }
                    for i in 0..NP {
                        err_sum[i] += r.param_err_pct[i];
                        err_max[i] = err_max[i].max(r.param_err_pct[i].abs());
                        inside[i] += u32::from(r.inside_2sigma[i]);
                    }
                    for i in 0..2 {
                        gain_sum[i] += r.gain_err_pct[i];
                        gain_max[i] = gain_max[i].max(r.gain_err_pct[i].abs());
                        gain_inside[i] += u32::from(r.gain_inside_2sigma[i]);
                    }
                    for i in 0..6 {
                        rms[i] += r.rms[i] / seeds as f64;
                    }
                    share_sum += r.roll_share_err;
                    share_max = share_max.max(r.roll_share_err.abs());
                    share_inside += u32::from(r.roll_share_inside_2sigma);
                    c_sum += r.radius_scale_err_pct;
                    c_max = c_max.max(r.radius_scale_err_pct.abs());
                    c_inside += u32::from(r.radius_scale_inside_2sigma);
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
                let gains_modelled = settings.drive_torque.is_some_and(|d| d.gain.is_some());
                let (ge, gc) = if update && gains_modelled {
                    let ge: Vec<String> = (0..2)
                        .map(|i| {
                            format!("{:+.1} (max {:.1})", gain_sum[i] / seeds as f64, gain_max[i])
                        })
                        .collect();
                    let gc: Vec<String> = (0..2)
                        .map(|i| {
                            format!("{:.0}%", 100.0 * f64::from(gain_inside[i]) / seeds as f64)
                        })
                        .collect();
                    (ge.join(" | "), gc.join(" "))
                } else {
                    ("- | -".into(), "-".into())
                };
                let (ke, kc) = if update && settings.roll_share.is_some() {
                    (
                        format!("{:+.3} (max {:.3})", share_sum / seeds as f64, share_max),
                        format!("{:.0}%", 100.0 * f64::from(share_inside) / seeds as f64),
                    )
                } else {
                    ("-".into(), "-".into())
                };
                let radius_cols = match (radius, update) {
                    (false, _) => String::new(),
                    (true, false) => " - | - |".into(),
                    (true, true) => format!(
                        " {:+.2} (max {:.2}) | {:.0}% |",
                        c_sum / seeds as f64,
                        c_max,
                        100.0 * f64::from(c_inside) / seeds as f64
                    ),
                };
                println!(
                    "| {lname} | {} | {} | {} | {nees:.1} | {} | {ge} | {gc} | {ke} | {kc} |{radius_cols}",
                    if update { "with" } else { "without" },
                    pe.join(" | "),
                    rm.join(" | "),
                    if update { cov.join(" ") } else { "-".into() }
                );
            }
        }
        println!();
    }
    Ok(())
}
