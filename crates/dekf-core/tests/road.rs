//! The truth simulator on graded and banked roads (`sim::road`): physical checks.
#![cfg(feature = "sim")]
#![allow(clippy::cast_precision_loss, clippy::unwrap_used)]

mod common;

use dekf_core::sim::road::{DesignedRoad, RoadProfile, RoadSpec, Surface};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SensorSpec, SimConfig, SimRun};

fn run(m: Maneuver, load: LoadCase, road: RoadSpec, f: impl FnOnce(&mut SimConfig)) -> SimRun {
    let mut cfg = SimConfig::new(m, load, 1);
    cfg.sensors = SensorSpec::ideal();
    cfg.road = road;
    f(&mut cfg);
    simulate(&cfg).unwrap()
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// A grade or bank given as a tangent (a road's "percent" / 100).
fn surface(grade: f64, bank: f64) -> Surface {
    Surface { grade: grade.atan(), bank: bank.atan() }
}

#[test]
fn gravity_in_the_road_frame() {
    let g = 9.81;
    assert_eq!(Surface::LEVEL.gravity(g), [0.0, 0.0, -g]);
    let s = surface(0.05, 0.0);
    let [gx, gy, gz] = s.gravity(g);
    // Uphill: gravity pulls backwards.
    assert!((gx + g * 0.05 / 1.0025_f64.sqrt()).abs() < 1e-12);
    assert_eq!(gy, 0.0);
    assert!((gx.hypot(gz) - g).abs() < 1e-12);
    // Right side down: gravity pulls to the right (-y).
    let [gx, gy, gz] = surface(0.0, 0.03).gravity(g);
    assert_eq!(gx, -0.0);
    assert!(gy < 0.0 && (gy.hypot(gz) - g).abs() < 1e-12);
    let [gx, gy, gz] = surface(0.04, -0.06).gravity(g);
    assert!(gx < 0.0 && gy > 0.0 && gz < 0.0);
    assert!(((gx * gx + gy * gy + gz * gz).sqrt() - g).abs() < 1e-12);
}

#[test]
fn coasting_uphill_trades_speed_for_height_without_losses() {
    // Lossless, 4 % uphill: kinetic energy (wheels and carcasses included) plus m g z stays
    // constant, z = x sin(grade) (the coast runs along the road's x), and the van slows at
    // g sin(grade) m / (m + sum I_w / R^2).
    let slope = surface(0.04, 0.0);
    let r = run(
        Maneuver::Coast { speed: 20.0, duration: 8.0, wheel_slip: 0.0 },
        LoadCase::Load1,
        RoadSpec::Uniform(slope),
        common::lossless,
    );
    let m = r.truth_params.mass;
    let g = r.config.vehicle.vehicle.gravity;
    let energy: Vec<f64> = r
        .records
        .iter()
        .map(|s| {
            s.truth.kinetic_energy + s.truth.tyre_energy + m * g * slope.grade.sin() * s.truth.x
        })
        .collect();
    let drift = energy.iter().map(|e| (e - energy[0]).abs() / energy[0]).fold(0.0, f64::max);
    let first = &r.records[100].truth;
    let last = r.records.last().unwrap();
    let decel = (first.vx - last.truth.vx) / (last.t - r.records[100].t);
    let plant = dekf_core::sim::plant::Plant::new(&r.config.vehicle, r.truth_params).unwrap();
    let rw = r.config.vehicle.vehicle.wheel_radius;
    let want = g * slope.grade.sin() * m / (m + 4.0 * plant.wheel_inertia() / (rw * rw));
    println!("uphill coast: energy drift {drift:.2e}, deceleration {decel:.4} (want {want:.4})");
    assert!(drift < 1e-4, "energy drift {drift}");
    assert!((decel - want).abs() < 0.01 * want, "deceleration {decel} against {want}");
    // The accelerometer reads the specific force: the tyres carry almost nothing, so it reads
    // about zero while the van decelerates (a level-road model would see no deceleration).
    assert!(mean(r.records.iter().map(|s| s.truth.ax_sensor.abs())) < 0.02);
    assert!(r.records.iter().all(|s| s.truth.road_grade == slope.grade));
}

#[test]
fn parked_on_a_crossfall_the_body_leans_and_the_accelerometer_reads_gravity() {
    // At rest on a 5 % crossfall (right side down): the tyres hold the van (it stays put), the
    // body rolls further right by the static roll balance `k phi = ms e g sin(phi + beta)`, and
    // the accelerometer reads `g sin(phi + beta)`.
    let bank = surface(0.0, 0.05);
    let r = run(
        Maneuver::Standstill { duration: 10.0 },
        LoadCase::Load1,
        RoadSpec::Uniform(bank),
        |_| {},
    );
    let plant = dekf_core::sim::plant::Plant::new(&r.config.vehicle, r.truth_params).unwrap();
    let v = &r.config.vehicle.vehicle;
    let (ms, e) = (plant.sprung_mass(), plant.sprung_height_above_roll_axis());
    let g = v.gravity;
    // Solve k phi = ms e g sin(phi + beta) by fixed-point iteration.
    let mut want = 0.0_f64;
    for _ in 0..50 {
        want = ms * e * g * (want + bank.bank).sin() / v.roll_stiffness;
    }
    let last = r.records.last().unwrap().truth;
    println!(
        "parked on 5 % crossfall: roll {:.5} rad (static balance {want:.5}), ay_sensor {:.4}, \
         drift {:.2e} m",
        last.roll, last.ay_sensor, last.y
    );
    assert!(want > 0.0);
    assert!((last.roll - want).abs() < 0.02 * want, "roll {} against {want}", last.roll);
    assert!((last.ay_sensor - g * (last.roll + bank.bank).sin()).abs() < 1e-3);
    // The carcasses take up the side force in the first second (a few millimetres of slide);
    // then the van is held.
    for s in &r.records {
        assert!(s.truth.y.abs() < 0.01 && s.truth.x.abs() < 1e-3, "{:?}", s.truth);
    }
    let settled = r.records.iter().find(|s| s.t >= 5.0).unwrap().truth;
    assert!((last.y - settled.y).abs() < 1e-4, "creeps: {} -> {}", settled.y, last.y);
    // More load on the low (right) side.
    assert!(last.fz[1] > last.fz[0] && last.fz[3] > last.fz[2]);
}

#[test]
fn a_banked_circle_needs_less_tyre_force() {
    // Steady on the 100 m circle (left turn) banked 6 % inside down: the tyres' lateral force
    // per unit mass is v^2 / R minus gravity's in-plane component g sin(6 %) (2 %).
    let speed = 14.0;
    let bank = surface(0.0, -0.06);
    let level = run(
        Maneuver::SteadyCircle { radius: 100.0, speed, duration: 14.0 },
        LoadCase::Unladen,
        RoadSpec::Level,
        |_| {},
    );
    let banked = run(
        Maneuver::SteadyCircle { radius: 100.0, speed, duration: 14.0 },
        LoadCase::Unladen,
        RoadSpec::Uniform(bank),
        |_| {},
    );
    let g = banked.config.vehicle.vehicle.gravity;
    let steady = |r: &SimRun| {
        let t_end = r.records.last().unwrap().t;
        let last: Vec<_> = r.records.iter().filter(|s| s.t >= t_end - 2.0).collect();
        let v = mean(last.iter().map(|s| s.truth.vx.hypot(s.truth.vy)));
        let ay = mean(last.iter().map(|s| s.truth.ay));
        (v, ay)
    };
    let (v0, ay0) = steady(&level);
    let (v, ay) = steady(&banked);
    let want = v * v / 100.0 - g * bank.bank.sin().abs();
    println!(
        "banked circle: ay {ay:.4} (want {want:.4}); level {ay0:.4} (v^2/R {:.4})",
        v0 * v0 / 100.0
    );
    assert!((ay - want).abs() < 0.02 * want, "ay {ay} against {want}");
    assert!(ay < 0.8 * ay0);
}

#[test]
fn cruising_uphill_the_accelerometer_reads_the_grade() {
    // Constant speed up a 5 % grade: the tyres push m g sin(grade) (plus the resistances), and
    // the accelerometer reads that specific force though the van does not accelerate.
    let slope = surface(0.05, 0.0);
    let r = run(
        Maneuver::Cruise { speed: 15.0, duration: 20.0 },
        LoadCase::Load2,
        RoadSpec::Uniform(slope),
        |_| {},
    );
    let g = r.config.vehicle.vehicle.gravity;
    let last: Vec<_> = r.records.iter().filter(|s| s.t >= 15.0).collect();
    let dv = last.last().unwrap().truth.vx - last[0].truth.vx;
    let ax = mean(last.iter().map(|s| s.truth.ax));
    let ax_sensor = mean(last.iter().map(|s| s.truth.ax_sensor));
    let pitch = mean(last.iter().map(|s| s.truth.pitch));
    let want = g * slope.grade.sin();
    println!(
        "uphill cruise: dv {dv:.4} m/s, ax (sum F / m) {ax:.4}, ax_sensor {ax_sensor:.4}, \
         g sin {want:.4}, pitch {pitch:.5}"
    );
    assert!(dv.abs() < 0.05, "the speed controller holds the speed");
    // At constant speed the tyres' and the drag's force per unit mass is the grade's.
    assert!((ax - want).abs() < 0.01 * want, "ax {ax}");
    // The drive force squats the body (nose up), which tilts the accelerometer back.
    assert!(pitch < 0.0);
    assert!((ax_sensor - (ax - g * pitch.sin())).abs() < 0.005, "ax_sensor {ax_sensor}");
}

#[test]
fn a_level_designed_road_is_the_level_road_bit_for_bit() {
    let flat = DesignedRoad {
        crossfall: 0.0,
        max_superelevation: 0.0,
        grade_amplitude: 0.0,
        ..DesignedRoad::default()
    };
    let a = run(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, RoadSpec::Level, |c| {
        c.sensors = SensorSpec::default();
    });
    let b =
        run(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, RoadSpec::Designed(flat), |c| {
            c.sensors = SensorSpec::default();
        });
    assert_eq!(a.records, b.records);
}

#[test]
fn the_designed_road_banks_its_curves_inward_and_rolls_its_grade() {
    let d = DesignedRoad::default();
    // Straight: the crossfall, right side down.
    let s = d.surface(0.0, 0.0);
    assert!((s.bank - 0.02_f64.atan()).abs() < 1e-15 && s.grade == 0.0);
    // A tight left curve: its inside (left) down by the full superelevation.
    assert!((d.surface(0.0, 0.02).bank + 0.06_f64.atan()).abs() < 1e-15);
    // A tight right curve: right side down.
    assert!((d.surface(0.0, -0.02).bank - 0.06_f64.atan()).abs() < 1e-15);
    // Half the full curvature: halfway between the crossfall and the superelevation.
    assert!((d.surface(0.0, 0.005).bank - (-0.02_f64).atan()).abs() < 1e-15);
    // The grade's crest a quarter wavelength in.
    assert!((d.surface(200.0, 0.0).grade - 0.05_f64.atan()).abs() < 1e-15);
    // On the route: both signs of bank, grades within the amplitude, and the truth carries them.
    let r = run(Maneuver::Route, LoadCase::Unladen, RoadSpec::Designed(d), |c| {
        c.duration = Some(120.0);
    });
    let banks: Vec<f64> = r.records.iter().map(|s| s.truth.road_bank).collect();
    let grades: Vec<f64> = r.records.iter().map(|s| s.truth.road_grade).collect();
    assert!(banks.iter().any(|b| *b < -0.05) && banks.iter().any(|b| *b > 0.05));
    assert!(grades.iter().all(|g| g.abs() <= 0.05_f64.atan() + 1e-12));
    assert!(grades.iter().any(|g| *g > 0.04) && grades.iter().any(|g| *g < -0.04));
}

#[test]
fn bad_roads_are_errors_that_name_the_setting() {
    let err = |d: DesignedRoad| {
        let mut cfg = SimConfig::new(Maneuver::from_name("dlc").unwrap(), LoadCase::Unladen, 1);
        cfg.road = RoadSpec::Designed(d);
        simulate(&cfg).unwrap_err().to_string()
    };
    let d = DesignedRoad::default();
    assert!(err(DesignedRoad { crossfall: f64::NAN, ..d }).contains("road.crossfall"));
    assert!(err(DesignedRoad { max_superelevation: 0.3, ..d }).contains("road.max_superelevation"));
    assert!(err(DesignedRoad { grade_wavelength: 0.0, ..d }).contains("road.grade_wavelength"));
    assert!(err(DesignedRoad { grade_amplitude: -0.5, ..d }).contains("road.grade_amplitude"));
    let s = Surface::LEVEL;
    assert!(RoadProfile::new(vec![(0.0, s), (0.0, s)]).is_err());
    assert!(RoadProfile::new(vec![(f64::NAN, s)]).is_err());
    assert!(RoadProfile::new(vec![(0.0, Surface { grade: 0.5, bank: 0.0 })]).is_err());
    let p = RoadProfile::new(vec![(0.0, s), (10.0, Surface { grade: 0.1, bank: -0.02 })]).unwrap();
    let (mid, d) = p.at(5.0);
    assert!((mid.grade - 0.05).abs() < 1e-15 && (mid.bank + 0.01).abs() < 1e-15);
    assert!((d[0] - 0.01).abs() < 1e-15 && (d[1] + 0.002).abs() < 1e-15);
    assert_eq!(p.at(-1.0).0, s);
    assert_eq!(p.at(20.0).1, [0.0; 2]);
}

/// The estimator's road input (`FourDof::road`, module `vehicle::road`) against the
/// simulator's road physics (a separate implementation with the plant's 14 states): on the
/// true states of the designed road's delivery route (crossfall, superelevation up to 6 % and
/// its run-offs, grades; load 1, ideal sensors), the model's `vy'` is compared with the
/// truth's (central differences of its `vy`) above 5 m/s, and its roll-rate measurement with
/// the simulator's noise-free gyroscope where the bank turns (faster than 0.005 rad/s). With
/// the true road given, the `vy'` error must fall below a fifth of the level model's and the
/// roll rate's below half. Measured when written: `vy'` RMS error 0.0372 against 0.3191
/// m/s^2 (19,250 samples), roll rate 0.00056 against 0.0627 rad/s (1,207 samples).
#[test]
fn the_road_input_brings_the_model_to_the_simulators_road() {
    use dekf_core::vehicle::state::{sx, yx};
    use dekf_core::vehicle::{FourDof, Road};
    let r = run(
        Maneuver::from_name("route").unwrap(),
        LoadCase::Load1,
        RoadSpec::Designed(DesignedRoad::default()),
        |_| {},
    );
    let mut level = FourDof::<f64>::thesis_van();
    level.vehicle.lateral_relaxation = false;
    let p = r.truth_params.to_array();
    let (mut sq, mut n, mut n_turning) = ([0.0f64; 4], 0.0, 0.0);
    for w in r.records.windows(3) {
        let (before, rec, after) = (&w[0].truth, &w[1].truth, &w[2].truth);
        if rec.vx < 5.0 {
            continue;
        }
        let vy_dot = (after.vy - before.vy) / (w[2].t - w[0].t);
        let (x, u) = common::model_point(rec);
        let mut on_road = level.clone();
        on_road.road =
            Road { grade: rec.road_grade, bank: rec.road_bank, bank_rate: rec.road_bank_rate };
        let (a, b) = (on_road.eval(&x, &u, &p), level.eval(&x, &u, &p));
        sq[0] += (a.xdot[sx::VY] - vy_dot).powi(2);
        sq[1] += (b.xdot[sx::VY] - vy_dot).powi(2);
        n += 1.0;
        if rec.road_bank_rate.abs() > 0.005 {
            sq[2] += (a.y[yx::ROLL_RATE] - rec.roll_rate_sensor).powi(2);
            sq[3] += (b.y[yx::ROLL_RATE] - rec.roll_rate_sensor).powi(2);
            n_turning += 1.0;
        }
    }
    let rms = [sq[0] / n, sq[1] / n, sq[2] / n_turning, sq[3] / n_turning].map(f64::sqrt);
    eprintln!(
        "vy' RMS: road {:.4}, level {:.4} m/s^2 ({n}); roll rate: road {:.5}, level {:.5} rad/s \
         ({n_turning})",
        rms[0], rms[1], rms[2], rms[3]
    );
    assert!(n > 10_000.0 && n_turning > 500.0, "{n} {n_turning}");
    assert!(rms[0] < 0.2 * rms[1], "vy': road {} against level {}", rms[0], rms[1]);
    assert!(rms[2] < 0.5 * rms[3], "roll rate: road {} against level {}", rms[2], rms[3]);
}
