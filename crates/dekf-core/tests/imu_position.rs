//! The IMU off the CoG: the rigid-body acceleration of a body-fixed point, in the estimator's
//! model (`vehicle::four_dof::imu_offset_acceleration`, roll and yaw) and in the truth
//! simulator (`sim::sensors::lever_arm_acceleration`, roll, pitch and yaw), each against
//! second differences of the point's position in the ground frame under a prescribed motion;
//! and the model against the simulator on a simulated drive with the IMU off the CoG.
#![cfg(feature = "sim")]
#![allow(clippy::unwrap_used, clippy::cast_precision_loss)]

mod common;
use common::model_point;

use dekf_core::sim::sensors::{lever_arm_acceleration, BodyMotion};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SensorSpec, SimConfig};
use dekf_core::vehicle::four_dof::imu_offset_acceleration;
use dekf_core::vehicle::state::{sx, yx};
use dekf_core::vehicle::FourDof;

type V3 = [f64; 3];

fn rot_x(a: f64, v: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}

fn rot_y(a: f64, v: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]]
}

fn rot_z(a: f64, v: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
}

/// The acceleration of the body point `rho` (body axes, from the CoG, which stays at the
/// origin) in the yaw frame at `t = 0`, by second central differences of its ground-frame
/// position `R_z(psi) R_y(theta) R_x(phi) rho` (ZYX Euler angles; ISO 8855: roll positive
/// right side down, pitch positive nose down) under angles quadratic in time.
fn by_differences(rho: V3, m: &BodyMotion) -> V3 {
    let at = |t: f64| {
        let psi = 0.3 + m.r * t + 0.5 * m.r_dot * t * t;
        let theta = m.theta + m.theta_dot * t;
        let phi = m.phi + m.p * t + 0.5 * m.p_dot * t * t;
        rot_z(psi, rot_y(theta, rot_x(phi, rho)))
    };
    let h = 1e-4;
    let (a, b, c) = (at(h), at(0.0), at(-h));
    let g: V3 = core::array::from_fn(|i| (a[i] - 2.0 * b[i] + c[i]) / (h * h));
    // Into the yaw frame at t = 0.
    rot_z(-0.3, g)
}

fn motions() -> Vec<(V3, BodyMotion)> {
    let mut out = Vec::new();
    for (k, rho) in [[0.5, 0.2, -0.6], [-1.2, -0.4, 0.3], [0.0, 0.0, 1.0]].into_iter().enumerate() {
        let s = k as f64;
        out.push((
            rho,
            BodyMotion {
                phi: 0.08 - 0.05 * s,
                theta: 0.0,
                p: 0.3 - 0.2 * s,
                r: 0.5 + 0.1 * s,
                theta_dot: 0.0,
                p_dot: -1.5 + s,
                r_dot: 0.8 - 0.6 * s,
            },
        ));
    }
    out
}

fn assert_close(what: &str, got: V3, want: V3) {
    for i in 0..3 {
        assert!(
            (got[i] - want[i]).abs() <= 1e-6,
            "{what}[{i}]: {} vs {} (differences)",
            got[i],
            want[i]
        );
    }
}

#[test]
fn the_model_s_lever_arm_matches_differences_of_a_body_point() {
    for (rho, m) in motions() {
        let got = imu_offset_acceleration(rho, m.phi.sin_cos(), m.p, m.p_dot, m.r, m.r_dot);
        assert_close("model", got, by_differences(rho, &m));
    }
}

#[test]
fn the_simulator_s_lever_arm_matches_differences_of_a_body_point_with_pitch() {
    for (rho, mut m) in motions() {
        assert_close(
            "simulator, no pitch",
            lever_arm_acceleration(rho, &m),
            by_differences(rho, &m),
        );
        (m.theta, m.theta_dot) = (0.02, -0.15);
        assert_close("simulator", lever_arm_acceleration(rho, &m), by_differences(rho, &m));
    }
}

/// An IMU off the CoG on the truth simulator (its own kinematics: pitch, Euler rates), read
/// by the estimator's model on the true states (with its own relaxed slips): with the
/// position configured the model's `ay` reading is more than ten times closer to the
/// simulator's than a model that ignores the position, and its error exceeds the one with
/// the IMU at the CoG by what the model's yaw and roll accelerations miss times the lever arm.
/// Measured, double lane change with load 1 above 5 m/s, RMS error of `ay_sensor` [m/s^2]:
/// at the CoG 0.025, off it and configured 0.056, ignored 0.746; of `ax_sensor` 0.030,
/// 0.031, 0.172.
#[test]
fn the_model_reads_the_simulator_s_imu_off_the_cog() {
    // Under the cab floor: 0.9 m behind the front axle, 0.25 m left, 0.1 m above the axle
    // plane; with load 1 the CoG is 1.38 m back and 0.68 m (sprung) up.
    let imu = [-0.9, 0.25, 0.1];
    let run_with = |pos: Option<V3>| {
        let mut cfg = SimConfig::new(Maneuver::from_name("dlc").unwrap(), LoadCase::Load1, 1);
        cfg.sensors = SensorSpec::ideal();
        cfg.sensors.imu_position = pos;
        simulate(&cfg).unwrap()
    };
    let rms = |run: &dekf_core::sim::SimRun, model: &FourDof<f64>| {
        let p = run.truth_params.to_array();
        let (mut sy, mut sx_, mut n) = (0.0, 0.0, 0.0);
        // The model's own relaxed slips, integrated along the run (Euler, as the filter).
        let mut slips = [0.0; 2];
        let mut t_prev = run.records[0].t;
        for rec in &run.records {
            let t = &rec.truth;
            let (mut x, u) = model_point(t);
            (x[sx::SLIP_FRONT], x[sx::SLIP_REAR]) = (slips[0], slips[1]);
            let out = model.eval(&x, &u, &p);
            let dt = rec.t - t_prev;
            t_prev = rec.t;
            slips[0] += dt * out.xdot[sx::SLIP_FRONT];
            slips[1] += dt * out.xdot[sx::SLIP_REAR];
            if t.vx < 5.0 {
                continue;
            }
            sy += (out.y[yx::AY] - t.ay_sensor).powi(2);
            sx_ += (out.y[yx::AX] - t.ax_sensor).powi(2);
            n += 1.0;
        }
        ((sy / n).sqrt(), (sx_ / n).sqrt())
    };
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.front_roll_share = 0.55; // the simulator's
    let at_cog = rms(&run_with(None), &model);
    let off = run_with(Some(imu));
    let ignored = rms(&off, &model);
    model.vehicle.imu_position = Some(imu);
    let configured = rms(&off, &model);
    eprintln!("ay_sensor / ax_sensor RMS error [m/s^2]: IMU at the CoG {at_cog:.4?}, off it and configured {configured:.4?}, ignored {ignored:.4?}");
    assert!(configured.0 < 0.1 * ignored.0, "configured {configured:?}, ignored {ignored:?}");
    assert!(configured.0 < at_cog.0 + 0.05, "configured {configured:?}, at the CoG {at_cog:?}");
    assert!(configured.1 < 0.25 * ignored.1, "configured {configured:?}, ignored {ignored:?}");
    assert!(configured.1 < 1.1 * at_cog.1, "configured {configured:?}, at the CoG {at_cog:?}");
}
