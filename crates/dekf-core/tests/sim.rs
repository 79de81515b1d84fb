//! Physical checks of the truth simulator (feature `sim`).
#![cfg(feature = "sim")]
#![allow(clippy::cast_precision_loss, clippy::unwrap_used)]

mod common;
use common::{lossless, model_point, no_offsets};

use dekf_core::sim::{
    simulate, LoadCase, Maneuver, SensorSpec, SimConfig, SimError, SimRecord, SimRun,
};

fn run(m: Maneuver, load: LoadCase, f: impl FnOnce(&mut SimConfig)) -> SimRun {
    let mut cfg = SimConfig::new(m, load, 1);
    f(&mut cfg);
    simulate(&cfg).unwrap()
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

fn std(xs: &[f64]) -> f64 {
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

/// The last `secs` seconds of a run.
fn tail(run: &SimRun, secs: f64) -> Vec<&SimRecord> {
    let t_end = run.records.last().unwrap().t;
    run.records.iter().filter(|r| r.t >= t_end - secs).collect()
}

#[test]
fn steady_cornering_lateral_acceleration_and_roll_gradient() {
    // Constant speed on the 100 m circle: ay = v^2 / R (2 %), and the roll angle per unit
    // lateral acceleration is the static roll gradient ms e / (k_phi - ms g e) (3 %), where
    // e = h_sprung - h_rc is the sprung CoG above the roll axis (Gillespie 1992 ch. 7).
    for (load, speed) in
        [(LoadCase::Unladen, 10.0), (LoadCase::Unladen, 17.0), (LoadCase::Load1, 14.0)]
    {
        let r = run(Maneuver::SteadyCircle { radius: 100.0, speed, duration: 14.0 }, load, |c| {
            c.sensors = SensorSpec::ideal();
        });
        let last = tail(&r, 2.0);
        let v = mean(last.iter().map(|s| s.truth.vx.hypot(s.truth.vy)));
        let ay = mean(last.iter().map(|s| s.truth.ay));
        let roll = mean(last.iter().map(|s| s.truth.roll));
        let ay_err = (ay - v * v / 100.0) / (v * v / 100.0);
        let p = &r.truth_params;
        let veh = &r.config.vehicle;
        let ms = p.mass - veh.vehicle.unsprung_mass;
        let rw = veh.vehicle.wheel_radius;
        let e = rw + p.mass * p.hs / ms - veh.roll_centre_height;
        let k = veh.vehicle.roll_stiffness;
        let g = veh.vehicle.gravity;
        let gradient = ms * e / (k - ms * g * e);
        let grad_err = (roll / ay - gradient) / gradient;
        println!(
            "{load:?} v {v:.2}: ay {ay:.4} vs {:.4} ({:+.3} %), roll gradient {:.5} vs {gradient:.5} rad/(m/s^2) ({:+.3} %)",
            v * v / 100.0,
            100.0 * ay_err,
            roll / ay,
            100.0 * grad_err
        );
        assert!(ay_err.abs() < 0.02, "ay error {ay_err}");
        assert!(grad_err.abs() < 0.03, "roll-gradient error {grad_err}");
        // Steady state: the roll rate has died out, the lateral error is small.
        assert!(last.iter().all(|s| s.truth.roll_rate.abs() < 5e-3));
        assert!(last.iter().all(|s| s.truth.lateral_error.abs() < 0.1));
    }
}

/// The wheels roll at their tyre's effective rolling radius of their load and spin
/// (`PlantParams::effective_rolling_radius`; Pacejka 2012 A3.1, A3.6, checked in
/// `tire_reference.rs`): coasting straight without drag, rolling resistance or tyre offsets
/// (so free rolling carries no force), every wheel's `omega Re(Fz, omega)` is the ground
/// speed to 1e-6, while `omega R0` is 2.5-3.5 % above it with load 1 (the unladen radius 0.35
/// m); off, `omega R0` is the ground speed.
#[test]
fn the_wheels_roll_at_the_tyre_s_effective_rolling_radius() {
    for effective in [true, false] {
        let r = run(
            Maneuver::Coast { speed: 20.0, duration: 4.0, wheel_slip: 0.0 },
            LoadCase::Load1,
            |c| {
                lossless(c);
                c.vehicle.effective_rolling_radius = effective;
            },
        );
        let tire = &r.config.vehicle.tire;
        let r0 = r.config.vehicle.vehicle.wheel_radius;
        for s in tail(&r, 1.0) {
            let t = &s.truth;
            for i in 0..4 {
                let w = t.wheel_speeds[i];
                let re = if effective { tire.effective_rolling_radius(t.fz[i], w) } else { r0 };
                let err = (w * re - t.vx) / t.vx;
                assert!(
                    err.abs() < 1e-6,
                    "{effective} wheel {i}: omega Re {} vs vx {}",
                    w * re,
                    t.vx
                );
                let above = w * r0 / t.vx - 1.0;
                if effective {
                    assert!((0.025..0.035).contains(&above), "wheel {i}: {above}");
                }
            }
        }
    }
}

#[test]
fn coasting_never_gains_energy() {
    // Drag and rolling resistance on: kinetic energy (wheel spin included) falls monotonically.
    let r = run(
        Maneuver::Coast { speed: 25.0, duration: 10.0, wheel_slip: 0.0 },
        LoadCase::Load2,
        |c| c.sensors = SensorSpec::ideal(),
    );
    let ke: Vec<f64> = r.records.iter().map(|s| s.truth.kinetic_energy).collect();
    let worst = ke.windows(2).map(|w| (w[1] - w[0]) / w[0]).fold(f64::NEG_INFINITY, f64::max);
    println!(
        "coast with losses: KE {:.0} -> {:.0} J, largest relative step {worst:.2e}",
        ke[0],
        ke[ke.len() - 1]
    );
    assert!(worst <= 1e-12, "energy rose by {worst}");
    assert!(ke[ke.len() - 1] < 0.9 * ke[0]);

    // No drag, no rolling resistance, no tyre offsets, wheels started 2 % too fast: the tyres
    // exchange momentum between wheels and body and dissipate; energy never rises.
    let r = run(
        Maneuver::Coast { speed: 20.0, duration: 5.0, wheel_slip: 0.02 },
        LoadCase::Unladen,
        lossless,
    );
    // Kinetic energy plus the carcasses' elastic energy (which the relaxed slips store).
    let ke: Vec<f64> =
        r.records.iter().map(|s| s.truth.kinetic_energy + s.truth.tyre_energy).collect();
    let worst = ke.windows(2).map(|w| (w[1] - w[0]) / w[0]).fold(f64::NEG_INFINITY, f64::max);
    let lost = (ke[0] - ke[ke.len() - 1]) / ke[0];
    println!("lossless coast: relative loss {lost:.3e} (slip), largest relative step {worst:.2e}");
    assert!(worst <= 1e-9, "energy rose by {worst}");
    assert!(lost > 0.0 && lost < 1e-3, "{lost}");
    // Once the slip has died out the energy is constant to integration accuracy.
    let settled = &ke[ke.len() / 2..];
    let drift = (settled[0] - settled[settled.len() - 1]).abs() / settled[0];
    assert!(drift < 1e-8, "drift {drift}");
}

#[test]
fn standstill_stays_put() {
    let r = run(Maneuver::Standstill { duration: 10.0 }, LoadCase::Load1, |_| {});
    assert_eq!(r.records.len(), 1001);
    for s in &r.records {
        let t = &s.truth;
        assert!(t.vx.abs() < 1e-9 && t.vy.abs() < 1e-9 && t.yaw_rate.abs() < 1e-9, "{t:?}");
        assert!(t.x.abs() < 1e-9 && t.y.abs() < 1e-9);
        assert!(t.wheel_speeds.iter().all(|w| w.abs() < 1e-9));
        assert!(t.fz.iter().all(|f| f.is_finite() && *f > 0.0));
        assert!(s.wheel_speeds.iter().all(|w| *w == 0.0), "wheel sensors read zero at rest");
    }
}

#[test]
fn braking_to_a_stop_holds_and_never_spins_wheels_backwards() {
    let r = run(Maneuver::from_name("accel-brake").unwrap(), LoadCase::Load2, |_| {});
    let last = r.records.last().unwrap();
    assert!(last.truth.vx.abs() < 0.01, "{:?}", last.truth);
    assert!(r.records.iter().all(|s| s.truth.wheel_speeds.iter().all(|w| *w >= -1e-9)));
    let vmax = r.records.iter().map(|s| s.truth.vx).fold(0.0, f64::max);
    assert!((vmax - 80.0 / 3.6).abs() < 0.5, "{vmax}");
}

#[test]
fn a_lifted_wheel_carries_no_force_and_does_not_pull() {
    for lifted in [0, 3] {
        let r = run(
            Maneuver::Coast { speed: 20.0, duration: 4.0, wheel_slip: 0.0 },
            LoadCase::Unladen,
            |c| {
                c.sensors = SensorSpec::ideal();
                c.vehicle.rolling_resistance = 0.0;
                no_offsets(&mut c.vehicle);
                c.vehicle.lifted_wheels[lifted] = true;
            },
        );
        for s in &r.records {
            let t = &s.truth;
            assert_eq!(t.fz[lifted], 0.0);
            assert_eq!(t.tire_fx[lifted], 0.0);
            assert_eq!(t.tire_fy[lifted], 0.0);
            assert!(t.yaw_rate.abs() < 1e-3, "yaw rate {}", t.yaw_rate);
            assert!(t.y.abs() < 0.05, "drift {} m over 80 m", t.y);
        }
    }
}

#[test]
fn maneuvers_run_and_are_deterministic() {
    for name in Maneuver::NAMES {
        let mut cfg = SimConfig::new(Maneuver::from_name(name).unwrap(), LoadCase::Load2, 7);
        if name == "route" || name == "constant-radius" {
            cfg.duration = Some(40.0);
        }
        let a = simulate(&cfg).unwrap();
        assert!(a.records.len() > 500, "{name}");
        let dt = a.records[1].t - a.records[0].t;
        assert!((dt - 0.01).abs() < 1e-12);
        if name == "dlc" {
            let b = simulate(&cfg).unwrap();
            assert_eq!(a.records, b.records, "same seed, same run");
            cfg.seed = 8;
            let c = simulate(&cfg).unwrap();
            assert_ne!(a.records[100].imu, c.records[100].imu, "different seed, different noise");
            assert_eq!(
                a.records[100].truth, c.records[100].truth,
                "the plant does not depend on the seed"
            );
        }
    }
    let e = Maneuver::from_name("slalom").unwrap_err();
    assert!(matches!(e, SimError::UnknownManeuver(_)));
    assert!(e.to_string().contains("dlc"), "{e}");
}

#[test]
fn double_lane_change_stays_inside_the_cones() {
    for load in [LoadCase::Unladen, LoadCase::Load2] {
        let r = run(Maneuver::from_name("dlc").unwrap(), load, |_| {});
        let half = 0.5 * r.config.vehicle.width;
        assert_eq!(r.course.lanes.len(), 3);
        let mut worst = f64::INFINITY;
        for lane in &r.course.lanes {
            let inside: Vec<_> = r
                .records
                .iter()
                .filter(|s| s.truth.x >= lane.x_start && s.truth.x <= lane.x_end)
                .collect();
            assert!(inside.len() > 20);
            for s in inside {
                worst =
                    worst.min((s.truth.y - half - lane.y_min).min(lane.y_max - half - s.truth.y));
            }
        }
        let ay = r.records.iter().map(|s| s.truth.ay.abs()).fold(0.0, f64::max);
        let v = r.records.iter().map(|s| s.truth.vx).fold(0.0, f64::max);
        println!("DLC {load:?}: clearance of the body to the cones {worst:.3} m, max ay {ay:.2}, max vx {v:.2}");
        assert!(worst >= 0.0, "{load:?} hits a cone by {worst} m");
        assert!(ay > 2.0);
    }
}

#[test]
fn constant_radius_tracks_the_circle_and_reaches_70_kph() {
    let r = run(Maneuver::from_name("constant-radius").unwrap(), LoadCase::Load1, |_| {});
    let ev = |n: &str| r.course.events.iter().find(|(_, e)| e == n).map(|(t, _)| *t).unwrap();
    let (t0, t1) = (ev("ramp_start"), ev("ramp_end"));
    let c = r.course.circle.unwrap();
    let ramp: Vec<_> = r.records.iter().filter(|s| s.t >= t0 && s.t <= t1).collect();
    let dev = ramp
        .iter()
        .map(|s| ((s.truth.x - c.x).hypot(s.truth.y - c.y) - c.radius).abs())
        .fold(0.0, f64::max);
    let vmax = r.records.iter().map(|s| s.truth.vx.hypot(s.truth.vy)).fold(0.0, f64::max);
    // Lateral-acceleration rate over the ramp (least squares).
    let n = ramp.len() as f64;
    let (mt, ma) = (mean(ramp.iter().map(|s| s.t)), mean(ramp.iter().map(|s| s.truth.ay)));
    let slope = ramp.iter().map(|s| (s.t - mt) * (s.truth.ay - ma)).sum::<f64>()
        / ramp.iter().map(|s| (s.t - mt).powi(2)).sum::<f64>();
    println!("CR load 1: ramp {t0:.1}-{t1:.1} s ({n} samples), max deviation {dev:.3} m, max speed {:.1} km/h, ay rate {slope:.3} m/s^3", vmax * 3.6);
    assert!(dev < 0.5, "{dev}");
    assert!(vmax * 3.6 > 69.5, "{vmax}");
    assert!((0.1..=0.2).contains(&slope), "{slope}");
    assert!(r.records.last().unwrap().truth.vx.abs() < 0.05);
}

/// A turned IMU (`SensorSpec::imu_rotation`): noise-free, its six axes taken back into the
/// body's give the aligned IMU's four quantities (to rounding), and level at speed its z
/// specific force is gravity's; with noise, the other sensors' readings of a seed are those
/// of the aligned run (the turned IMU's extra axes have a stream of their own).
#[test]
fn a_turned_imu_reads_the_body_s_axes_turned() {
    use dekf_core::vehicle::ImuRotation;
    let mount = ImuRotation { roll: 0.3, pitch: -0.2, yaw: 2.0 };
    let ideal = |m: ImuRotation| {
        run(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, |c| {
            c.sensors = SensorSpec { imu_rotation: m, ..SensorSpec::ideal() };
        })
    };
    let turned = ideal(mount);
    let mut worst = 0.0_f64;
    for r in &turned.records {
        let i = &r.imu;
        let f = mount.to_body([i.ax, i.ay, i.az.unwrap()]);
        let w = mount.to_body([i.roll_rate, i.pitch_rate.unwrap(), i.yaw_rate]);
        let t = &r.truth;
        for (got, want) in [
            (f[0], t.ax_sensor),
            (f[1], t.ay_sensor),
            (w[0], t.roll_rate_sensor),
            (w[2], t.yaw_rate_sensor),
        ] {
            worst = worst.max((got - want).abs());
        }
    }
    assert!(worst < 1e-12, "{worst}");
    // Level at 80 km/h before the lane change: the body's z reads +g (specific force up).
    let first = &turned.records[10];
    let fz = mount.to_body([first.imu.ax, first.imu.ay, first.imu.az.unwrap()])[2];
    assert!((fz - 9.81).abs() < 0.05, "{fz}");
    let aligned = ideal(ImuRotation::IDENTITY);
    assert!(aligned.records.iter().all(|r| r.imu.az.is_none() && r.imu.pitch_rate.is_none()));
    let noisy = |m: ImuRotation| {
        run(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, |c| c.sensors.imu_rotation = m)
    };
    let (a, b) = (noisy(ImuRotation::IDENTITY), noisy(mount));
    for (x, y) in a.records.iter().zip(&b.records) {
        assert_eq!(x.wheel_speeds, y.wheel_speeds);
        assert_eq!(x.wheel_torques, y.wheel_torques);
    }
    let mut bad = SimConfig::new(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, 1);
    bad.sensors.imu_rotation = ImuRotation { yaw: 180.0, ..ImuRotation::IDENTITY };
    assert!(matches!(
        simulate(&bad),
        Err(SimError::InvalidConfig { name: "imu_rotation.yaw", .. })
    ));
}

#[test]
fn sensor_noise_matches_the_spec() {
    let r = run(Maneuver::Cruise { speed: 20.0, duration: 20.0 }, LoadCase::Unladen, |_| {});
    let spec = SensorSpec::default();
    let d = |f: &dyn Fn(&SimRecord) -> f64| -> Vec<f64> { r.records.iter().map(f).collect() };
    let checks = [
        ("ax", std(&d(&|s| s.imu.ax - s.truth.ax_sensor)), spec.accel_noise),
        ("ay", std(&d(&|s| s.imu.ay - s.truth.ay_sensor)), spec.accel_noise),
        ("roll rate", std(&d(&|s| s.imu.roll_rate - s.truth.roll_rate_sensor)), spec.gyro_noise),
        ("yaw rate", std(&d(&|s| s.imu.yaw_rate - s.truth.yaw_rate_sensor)), spec.gyro_noise),
        (
            "wheel fl",
            std(&d(&|s| s.wheel_speeds[0] - s.truth.wheel_speeds[0])),
            spec.wheel_speed_noise,
        ),
        (
            "wheel rr",
            std(&d(&|s| s.wheel_speeds[3] - s.truth.wheel_speeds[3])),
            spec.wheel_speed_noise,
        ),
    ];
    for (name, got, want) in checks {
        println!("{name}: noise std {got:.5} (spec {want})");
        assert!((got / want - 1.0).abs() < 0.1, "{name}: {got} vs {want}");
    }
    // The bias is constant over the run and drawn from the spec.
    let bias = mean(r.records.iter().map(|s| s.imu.yaw_rate - s.truth.yaw_rate_sensor));
    assert!((bias - r.imu_bias[3]).abs() < 3.0 * spec.gyro_noise / (r.records.len() as f64).sqrt());
    // The steering-wheel sensor quantises to 0.1 deg.
    for s in &r.records {
        let q = s.steering_wheel_angle / spec.steering_resolution;
        assert!((q - q.round()).abs() < 1e-9);
        assert!(
            (s.steering_wheel_angle - s.truth.steering_wheel_angle).abs()
                <= 0.5 * spec.steering_resolution + 1e-12
        );
    }
    // On a straight cruise the IMU's noise-free yaw rate and lateral force are ~0, and the
    // longitudinal specific force is the pitch-corrected acceleration.
    assert!(r.records.iter().all(|s| s.truth.yaw_rate.abs() < 1e-3));
}

#[test]
fn invalid_settings_are_errors_not_panics() {
    let mut cfg = SimConfig::new(Maneuver::from_name("sine").unwrap(), LoadCase::Unladen, 0);
    cfg.sim_rate_hz = 1050.0;
    assert!(matches!(simulate(&cfg), Err(SimError::InvalidConfig { name: "sim_rate_hz", .. })));
    cfg.sim_rate_hz = 1000.0;
    cfg.vehicle.pitch_stiffness = f64::NAN;
    let e = simulate(&cfg).unwrap_err();
    assert!(e.to_string().contains("pitch_stiffness"), "{e}");
}

/// The validation scoring: step count, the frozen filter's parameter error equals the initial
/// guess against the truth, and an empty run is an error that names it.
#[test]
fn validation_scoring_counts_steps_and_refuses_an_empty_run() {
    use dekf_core::filter::VehicleSettings;
    use dekf_core::sim::validation::run_case;
    use dekf_core::vehicle::FourDof;
    let mut cfg = SimConfig::new(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, 2);
    cfg.duration = Some(2.0);
    let run = simulate(&cfg).unwrap();
    let settings = VehicleSettings::<f64>::thesis_van();
    let model = FourDof::<f64>::thesis_van();
    let frozen = run_case(&run, model.clone(), &settings, false, None).unwrap();
    assert_eq!(frozen.steps, run.records.len() as u64 - 1);
    assert_eq!(frozen.failed, 0);
    let expect = 100.0 * (settings.initial.mass - run.truth_params.mass) / run.truth_params.mass;
    assert!((frozen.param_err_pct[0] - expect).abs() < 1e-12);
    assert!(frozen.rms.iter().all(|v| v.is_finite() && *v >= 0.0));
    let mut steps = 0;
    let mut count = |_: &_, _: &_, _: &_| steps += 1;
    let with = run_case(&run, model.clone(), &settings, true, Some(&mut count)).unwrap();
    assert_eq!(steps, with.steps);
    let mut empty = run.clone();
    empty.records.clear();
    let e = run_case(&empty, model, &settings, true, None).unwrap_err();
    assert!(e.to_string().contains("run.records"), "{e}");
}

/// The wheel torques of a run: with ideal sensors the measured torques are the truth's, and
/// the estimator's drive-torque balance (`FourDof::eval_driven`: a lower-fidelity model, with
/// the wheels' spin acceleration taken as `ax / r` and no slip dynamics) predicts the
/// truth's longitudinal specific force from them at the true state on the straight
/// acceleration and braking run with load 2. Reference: the simulator's own `ax_sensor`.
/// Measured when written: RMS 0.036 m/s^2 above 2 m/s (the slip forces' `ax` at the same
/// points: 0.125 m/s^2, with the model's pure slip); the bounds leave some margin.
#[test]
fn wheel_torques_predict_the_longitudinal_specific_force() {
    use dekf_core::vehicle::state::yx;
    use dekf_core::vehicle::FourDof;
    let r = run(Maneuver::from_name("accel-brake").unwrap(), LoadCase::Load2, |c| {
        c.sensors = SensorSpec::ideal();
    });
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.lateral_relaxation = false;
    let p = r.truth_params.to_array();
    let (mut sq_drive, mut sq_slip, mut n) = (0.0, 0.0, 0.0);
    for rec in &r.records {
        let t = &rec.truth;
        assert_eq!(rec.wheel_torques, t.wheel_torques);
        if t.vx < 2.0 {
            continue;
        }
        let (x, u) = model_point(t);
        let driven = model.eval_driven(&x, &u, &p, Some(&rec.wheel_torques)).y[yx::AX];
        let slip = model.eval(&x, &u, &p).y[yx::AX];
        sq_drive += (driven - t.ax_sensor).powi(2);
        sq_slip += (slip - t.ax_sensor).powi(2);
        n += 1.0;
    }
    let (rms_drive, rms_slip) = ((sq_drive / n).sqrt(), (sq_slip / n).sqrt());
    eprintln!("ax_sensor RMS: torques {rms_drive:.4}, slips {rms_slip:.4} m/s^2 ({n} samples)");
    assert!(n > 1000.0);
    assert!(rms_drive < 0.06, "torques: {rms_drive}");
    assert!(rms_drive < 0.5 * rms_slip, "torques {rms_drive} against slips {rms_slip}");
}

/// The estimator's longitudinal tyre relaxation (`FourDof::relax_longitudinal`) against the
/// simulator's (first-order relaxation per wheel with its own relaxation lengths, carcass
/// damping and wheel-spin dynamics): on the true states and wheel speeds of the straight
/// acceleration and braking run with load 1, the model's `ax` from the slips is closer to the
/// truth with the relaxation than with the kinematic slips, by more than half above 5 m/s
/// (measured: RMS error 0.027 against 0.131 m/s^2; docs/diagnosis.md section 15 has the other
/// manoeuvres').
#[test]
fn the_longitudinal_relaxation_brings_the_slip_forces_to_the_simulator_s() {
    use dekf_core::vehicle::state::ux;
    use dekf_core::vehicle::FourDof;
    let r = run(Maneuver::from_name("accel-brake").unwrap(), LoadCase::Load1, |c| {
        c.sensors = SensorSpec::ideal();
    });
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.lateral_relaxation = false;
    let p = r.truth_params.to_array();
    let (mut sq_relaxed, mut sq_kinematic, mut n) = (0.0, 0.0, 0.0);
    let mut relaxed: Option<[f64; 4]> = None;
    let mut t_prev = r.records[0].t;
    for rec in &r.records {
        let now = &rec.truth;
        let (x, u) = model_point(now);
        let kappa = model.relax_longitudinal(&x, &u, &p, relaxed.as_ref(), rec.t - t_prev);
        (relaxed, t_prev) = (Some(kappa), rec.t);
        let seen = model.input_with_slips(&x, &u, &p, &kappa);
        assert_eq!(seen[ux::STEER], u[ux::STEER]);
        if now.vx < 5.0 {
            continue;
        }
        sq_relaxed += (model.eval(&x, &seen, &p).ax - now.ax).powi(2);
        sq_kinematic += (model.eval(&x, &u, &p).ax - now.ax).powi(2);
        n += 1.0;
    }
    let (relaxed, kinematic) = ((sq_relaxed / n).sqrt(), (sq_kinematic / n).sqrt());
    eprintln!("ax RMS error above 5 m/s: relaxed {relaxed:.4}, kinematic {kinematic:.4} m/s^2 ({n} samples)");
    assert!(n > 500.0);
    assert!(relaxed < 0.5 * kinematic, "relaxed {relaxed} against kinematic {kinematic}");
}

/// The inputs' latencies (`SensorSpec::wheel_speed_latency` and the like): with ideal sensors
/// each reading is its truth the latency earlier, linear between the samples, while the IMU
/// and the truth channel are those of the same drive without latencies.
#[test]
fn input_latencies_delay_the_readings_and_nothing_else() {
    let dlc = || Maneuver::from_name("dlc").unwrap();
    let base = run(dlc(), LoadCase::Load1, |c| c.sensors = SensorSpec::ideal());
    let late = run(dlc(), LoadCase::Load1, |c| {
        c.sensors = SensorSpec::ideal();
        c.sensors.wheel_speed_latency = 0.03; // three samples at 100 Hz
        c.sensors.steering_latency = 0.015; // one and a half
        c.sensors.torque_latency = 0.02;
    });
    assert_eq!(base.records.len(), late.records.len());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
    for k in 3..base.records.len() {
        let (b, l) = (&base.records, &late.records[k]);
        assert_eq!(l.imu, b[k].imu);
        assert_eq!(l.truth.wheel_speeds, b[k].truth.wheel_speeds);
        for w in 0..4 {
            assert!(close(l.wheel_speeds[w], b[k - 3].wheel_speeds[w]), "{k} wheel {w}");
            assert!(close(l.wheel_torques[w], b[k - 2].wheel_torques[w]), "{k} torque {w}");
        }
        let mid = 0.5 * (b[k - 1].steering_wheel_angle + b[k - 2].steering_wheel_angle);
        assert!(close(l.steering_wheel_angle, mid), "{k} steering");
    }
    // Before the run has a reading that old, the first one.
    assert_eq!(late.records[0].wheel_speeds, base.records[0].wheel_speeds);
    let bad = SimConfig {
        sensors: SensorSpec { steering_latency: 0.3, ..SensorSpec::ideal() },
        ..SimConfig::new(dlc(), LoadCase::Load1, 1)
    };
    assert!(matches!(
        simulate(&bad),
        Err(SimError::InvalidConfig { name: "steering_latency", .. })
    ));
}
