//! Diagnostic: the estimator's 4-DOF model driven by the truth simulator's true states and
//! inputs, with the true parameters; prints how far its outputs are from the simulator's.
//!
//! `cargo run --release -p dekf-core --features sim --example model_vs_truth -- dlc load1`
//!
//! Model knobs: `SLIP`, `FRS` (the model's front roll share; the estimator estimates it: 0.55
//! is the simulator's), `RELAXMODEL` / `NORELAX` (the
//! model's lateral tyre relaxation on / off; its relaxed slips at the simulator's),
//! `NOLONRELAX` (the model's longitudinal relaxation off), `LONORACLE` (its longitudinal
//! slips the simulator's), `LAG=sigma` (the steering
//! through a lag of sigma / vx: a steering-only stand-in for tyre relaxation). Truth knobs:
//! those of `common::apply_truth_knobs` (`P_FRS`, `RELAX`, `RELAX_LAT_ONLY`, `NOLAG`,
//! `NOBIAS`). Output: `TRACE`, `TRACE2`, `TRACE3`, `AXERR` (samples with an ax error
//! over 0.3), `WIN=t0:t1` (every 0.5 s in a window), `VXMIN=v` / `VXMAX=v` (statistics over the
//! samples at or above / below `v` m/s only). docs/diagnosis.md was measured with
//! these.
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig};
use dekf_core::vehicle::FourDof;

mod common;
use common::{env_f64, env_set};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let man = args.get(1).map(String::as_str).unwrap_or("dlc");
    let load =
        LoadCase::from_name(args.get(2).map(String::as_str).unwrap_or("load1")).ok_or("load")?;
    let mut cfg = SimConfig::new(Maneuver::from_name(man)?, load, 1);
    // The model sees the true inputs (road-wheel angle, wheel speeds): sensor noise does not
    // enter.
    common::apply_truth_knobs(&mut cfg);
    let run = simulate(&cfg)?;
    let mut model = FourDof::<f64>::thesis_van();
    if let Some(v) = env_f64("FRS") {
        model.vehicle.front_roll_share = v;
    }
    // RELAXMODEL / NORELAX: the model's lateral tyre relaxation on / off (default: on).
    if env_set("RELAXMODEL") {
        model.vehicle.lateral_relaxation = true;
    }
    if env_set("NORELAX") {
        model.vehicle.lateral_relaxation = false;
    }
    // SLIP=pure|combined (default: the model's default).
    if let Some(m) =
        std::env::var("SLIP").ok().and_then(|s| dekf_core::tire::SlipMode::from_name(&s))
    {
        model.vehicle.slip_mode = m;
    }
    // RELAXEST=k: the model's lateral relaxation lengths times k.
    if let Some(k) = env_f64("RELAXEST") {
        model.tire.coeffs.lateral_stiffness /= k;
    }
    if let Some(n) = std::env::var("LTI").ok().and_then(|v| v.parse().ok()) {
        model.vehicle.load_transfer_iterations = n;
    }
    // NORREFF_EST: the model's wheels roll at its wheel radius (NORREFF: the simulator's).
    if env_set("NORREFF_EST") {
        model.vehicle.effective_rolling_radius = false;
    }
    // IMU_EST=x,y,z: the model's IMU position (IMU=x,y,z places the simulator's).
    if let Some(pos) = common::env_xyz("IMU_EST") {
        model.vehicle.imu_position = Some(pos);
    }
    let mut p = run.truth_params.to_array();
    // BSCALE=k: the model's b times k (the parameters are otherwise the truth's).
    if let Some(k) = env_f64("BSCALE") {
        p[1] *= k;
    }
    // MSCALE, HSSCALE, IZSCALE, IXSCALE: likewise for m, hs, iz, ix.
    for (i, name) in [(0, "MSCALE"), (2, "HSSCALE"), (3, "IZSCALE"), (4, "IXSCALE")] {
        if let Some(k) = env_f64(name) {
            p[i] *= k;
        }
    }
    // per quantity: sum err, sum err^2, sum truth^2, sum model * truth
    let mut acc = [[0.0f64; 4]; 7];
    let names = ["ay_sensor", "ax", "vy_dot", "r_dot", "p_dot", "fz_fl", "vx_dot"];
    let mut prev: Option<dekf_core::sim::SimRecord> = None;
    // LAG=sigma [m]: the steering angle through a first-order lag of sigma / vx (experiment).
    let lag = env_f64("LAG");
    let mut delta_f: Option<f64> = None;
    let mut n = 0.0;
    let mut relaxed: Option<[f64; 4]> = None;
    let mut own_slips: Option<(f64, f64)> = None;
    for (k, r) in run.records.iter().enumerate() {
        let t = &r.truth;
        // The relaxed slips: each axle's mean effective slip in the simulator (the left
        // wheel's ISO-W sign, as the model's `alpha`).
        let axle = |a: usize, b: usize| (t.alpha[a].tan() + t.alpha[b].tan()) / 2.0;
        let mut x = [t.vx, t.vy, t.yaw_rate, t.roll, t.roll_rate, axle(0, 1), axle(2, 3)];
        // OWNSLIPS: the axles' relaxed slips integrated by the model's own relaxation (Euler
        // at the sample interval, as the filter predicts them) instead of the simulator's.
        if env_set("OWNSLIPS") {
            if let Some(s) = own_slips {
                (x[5], x[6]) = s;
            }
        }
        let d = match (lag, delta_f) {
            (Some(sigma), Some(df)) => {
                let tau = sigma / t.vx.abs().max(1.0);
                df + 0.01 / (tau + 0.01) * (t.road_wheel_angle - df)
            }
            _ => t.road_wheel_angle,
        };
        delta_f = Some(d);
        let mut u = [d, t.wheel_speeds[0], t.wheel_speeds[1], t.wheel_speeds[2], t.wheel_speeds[3]];
        // The estimator's longitudinal tyre relaxation (FourDof::relax_longitudinal) on the true
        // states, as the filter runs it (NOLONRELAX: off, kinematic slips); LONORACLE: the
        // model's longitudinal slips set to the simulator's effective ones instead.
        let dt = prev.map_or(0.0, |pr| r.t - pr.t);
        // REFLOADS=acc: the rolling radius' reference loads from the true accelerations, as
        // the filter takes them from the measured ones (default: the first-guess loads).
        if std::env::var("REFLOADS").as_deref() == Ok("acc") {
            model.reference_loads = Some(model.loads_for_accelerations(&x, &p, t.ax, t.ay));
        }
        let kappa = if env_set("LONORACLE") {
            Some(t.kappa)
        } else if env_set("NOLONRELAX") {
            None
        } else {
            Some(model.relax_longitudinal(&x, &u, &p, relaxed.as_ref(), dt))
        };
        relaxed = kappa;
        if let Some(kappa) = kappa {
            u = model.input_with_slips(&x, &u, &p, &kappa);
        }
        let out = model.eval(&x, &u, &p);
        if let Some(nx) = run.records.get(k + 1) {
            let h = nx.t - r.t;
            own_slips = Some((x[5] + h * out.xdot[5], x[6] + h * out.xdot[6]));
        }
        if let (Some(pr), Some(nx)) = (prev, run.records.get(k + 1)) {
            // The truth's derivatives by central differences (second order, centred on `t`).
            let dt = nx.t - pr.t;
            let vyd = (nx.truth.vy - pr.truth.vy) / dt;
            let vxd = (nx.truth.vx - pr.truth.vx) / dt;
            let rd = (nx.truth.yaw_rate - pr.truth.yaw_rate) / dt;
            let pd = (nx.truth.roll_rate - pr.truth.roll_rate) / dt;
            let pairs = [
                (out.ay_sensor, t.ay_sensor),
                (out.ax_sensor, t.ax_sensor),
                (out.xdot[1], vyd),
                (out.xdot[2], rd),
                (out.xdot[4], pd),
                (out.fz[0], t.fz[0]),
                (out.xdot[0], vxd),
            ];
            // VXMIN=v: only samples at or above that speed (the parameter gate's 5 m/s, say).
            if env_f64("VXMIN").is_some_and(|v| t.vx.abs() < v)
                || env_f64("VXMAX").is_some_and(|v| t.vx.abs() >= v)
            {
                prev = Some(*r);
                continue;
            }
            for (i, (m, s)) in pairs.iter().enumerate() {
                acc[i][0] += m - s;
                acc[i][1] += (m - s).powi(2);
                acc[i][2] += s * s;
                acc[i][3] += m * s;
            }
            n += 1.0;
            let t3 = std::env::var("T3").ok().map_or((3.5, 4.6), |w| {
                let v: Vec<f64> = w.split(':').filter_map(|x| x.parse().ok()).collect();
                (v[0], v[1])
            });
            if env_set("TRACE3") && k % 20 == 0 && r.t > t3.0 && r.t < t3.1 {
                println!(
                    "t {:.2} alpha model {:+.4} {:+.4} {:+.4} {:+.4} truth {:+.4} {:+.4} {:+.4} {:+.4} | fz model {:.0} {:.0} {:.0} {:.0} truth {:.0} {:.0} {:.0} {:.0} | fy truth {:.0} {:.0} {:.0} {:.0} model_body {:.0} {:.0} {:.0} {:.0}",
                    r.t, out.alpha[0], out.alpha[1], out.alpha[2], out.alpha[3], t.alpha[0], t.alpha[1], t.alpha[2], t.alpha[3],
                    out.fz[0], out.fz[1], out.fz[2], out.fz[3], t.fz[0], t.fz[1], t.fz[2], t.fz[3],
                    t.tire_fy[0], t.tire_fy[1], t.tire_fy[2], t.tire_fy[3], out.fy_body[0], out.fy_body[1], out.fy_body[2], out.fy_body[3]
                );
            }
            if env_set("TRACE2") && k % 10 == 0 && r.t > 3.0 && r.t < 6.0 {
                println!(
                    "t {:.2} vy_dot model {:+.3} fd {:+.3} | p_dot model {:+.3} fd {:+.3} | ay_s {:+.3} {:+.3} | fy_sum/m {:+.3} truth ay {:+.3} | delta {:+.4}",
                    r.t, out.xdot[1], vyd, out.xdot[4], pd, out.ay_sensor, t.ay_sensor, out.ay, t.ay, t.road_wheel_angle
                );
            }
            // WIN=t0:t1 prints every 0.5 s in that window.
            if let Ok(w) = std::env::var("WIN") {
                let v: Vec<f64> = w.split(':').filter_map(|x| x.parse().ok()).collect();
                if v.len() == 2 && r.t >= v[0] && r.t < v[1] && k % 50 == 0 {
                    println!(
                        "WIN t {:.2} vx {:.2} delta {:+.4} | ay_s {:+.4} vs {:+.4} | vy_dot {:+.4} vs {:+.4} | r_dot {:+.4} vs {:+.4} | p_dot {:+.4} vs {:+.4} | roll {:+.4}",
                        r.t, t.vx, t.road_wheel_angle, out.ay_sensor, t.ay_sensor, out.xdot[1], vyd, out.xdot[2], rd, out.xdot[4], pd, t.roll
                    );
                }
            }
            if env_set("AXERR") && (out.ax_sensor - t.ax_sensor).abs() > 0.3 {
                println!(
                    "AXERR t {:.2} vx {:.2} ax model {:+.3} sim {:+.3} drive {:.0} brake {:.0}",
                    r.t, t.vx, out.ax_sensor, t.ax_sensor, t.drive_torque, t.brake_torque
                );
            }
            if env_set("TRACE") && k % 50 == 0 {
                println!("t {:.2} vx {:.2} ay_s model {:+.3} sim {:+.3} | ax model {:+.3} sim {:+.3} | roll {:+.4} | fz_fl {:.0} vs {:.0}",
                    r.t, t.vx, out.ay_sensor, t.ay_sensor, out.ax_sensor, t.ax_sensor, t.roll, out.fz[0], t.fz[0]);
            }
        }
        prev = Some(*r);
    }
    for i in 0..names.len() {
        println!(
            "{:10} mean err {:+.4} rms err {:.4} rms truth {:.4} slope model/truth {:.4}",
            names[i],
            acc[i][0] / n,
            (acc[i][1] / n).sqrt(),
            (acc[i][2] / n).sqrt(),
            acc[i][3] / acc[i][2]
        );
    }
    Ok(())
}
