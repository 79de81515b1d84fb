//! Shared test helpers: a reproducible noise source, data from the 4-DOF model itself
//! (the estimator's own model: only for smoke tests; the validation uses the truth simulator),
//! and the simulator's true samples as the model's state and input ([`model_point`]).
#![allow(dead_code, clippy::cast_possible_truncation, clippy::cast_precision_loss)]

use dekf_core::vehicle::state::{sx, ux, NP, NU, NX, NY};
use dekf_core::vehicle::{FourDof, Inertial, Integrator};

/// SplitMix64 with Box-Muller normals: reproducible, no dependencies.
pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
    }
}

/// One sample of a run: time step, input, noisy measurement, true state.
pub struct Sample {
    pub dt: f64,
    pub u: [f64; NU],
    pub z: [f64; NY],
    pub x: [f64; NX],
}

/// Measurement noise of the generated data (standard deviations, eq. 5.1 order): the MEMS
/// IMU figures of the truth simulator's `SensorSpec` (gyro 0.002 rad/s, accelerometer
/// 0.03 m/s^2).
pub const NOISE: [f64; NY] = [0.002, 0.03, 0.002, 0.03];

/// An open-loop double lane change on the 4-DOF model: two full sine periods of road-wheel
/// steer of opposite sign at `v` [m/s], RK4 at 1 ms, sampled at 100 Hz, Gaussian noise.
pub fn dlc_4dof(truth: &Inertial<f64>, v: f64, amp: f64, seed: u64) -> Vec<Sample> {
    dlc_4dof_noise(truth, v, amp, seed, 1.0)
}

/// The estimator's model for the data of [`dlc_4dof`]: the thesis van without the steering
/// lag and the longitudinal tyre relaxation, which those data do not have (they are the
/// model's own, driven by the road-wheel angle and the wheel speeds directly).
pub fn smoke_model() -> FourDof<f64> {
    let mut m = FourDof::<f64>::thesis_van();
    m.vehicle.steering_lag = 0.0;
    m.vehicle.longitudinal_relaxation = false;
    m
}

/// As [`dlc_4dof`] with the measurement noise scaled by `noise_scale`.
pub fn dlc_4dof_noise(
    truth: &Inertial<f64>,
    v: f64,
    amp: f64,
    seed: u64,
    noise_scale: f64,
) -> Vec<Sample> {
    let model = FourDof::<f64>::thesis_van();
    let p: [f64; NP] = truth.to_array();
    let mut rng = Rng(seed);
    let mut x = [0.0; NX];
    x[sx::VX] = v;
    let (t_end, dt_sim, every) = (10.0, 1e-3, 10);
    let n = (t_end / dt_sim) as usize;
    let mut out = Vec::with_capacity(n / every);
    for k in 0..n {
        let t = k as f64 * dt_sim;
        let steer = if (1.0..3.0).contains(&t) {
            amp * (core::f64::consts::PI * (t - 1.0)).sin()
        } else if (4.0..6.0).contains(&t) {
            -amp * (core::f64::consts::PI * (t - 4.0)).sin()
        } else {
            0.0
        };
        // Rear-wheel drive holding the speed: slip proportional to the speed error.
        let s = (0.02 * (v - x[sx::VX])).clamp(-0.05, 0.05);
        let w = free_rolling_spins(&model, truth, x[sx::VX]);
        let mut u = [0.0; NU];
        u[ux::STEER] = steer;
        u[ux::OMEGA_FL] = w[0];
        u[ux::OMEGA_FR] = w[1];
        u[ux::OMEGA_RL] = w[2] * (1.0 + s);
        u[ux::OMEGA_RR] = w[3] * (1.0 + s);
        if k % every == 0 {
            let y = model.eval(&x, &u, &p).y;
            let mut z = [0.0; NY];
            for i in 0..NY {
                z[i] = y[i] + noise_scale * NOISE[i] * rng.normal();
            }
            out.push(Sample { dt: dt_sim * every as f64, u, z, x });
        }
        x = model.step(&x, &u, &p, dt_sim, Integrator::Rk4);
    }
    out
}

/// The wheel spins [rad/s] of free rolling straight ahead at `vx` [m/s] under the static
/// loads of `truth`, at `model`'s rolling radius (`FourDof::free_rolling_spin`).
pub fn free_rolling_spins(model: &FourDof<f64>, truth: &Inertial<f64>, vx: f64) -> [f64; 4] {
    let v = &model.vehicle;
    let l = v.wheelbase;
    let front = truth.mass * v.gravity * (l - truth.b) / (2.0 * l);
    let rear = truth.mass * v.gravity * truth.b / (2.0 * l);
    core::array::from_fn(|i| model.free_rolling_spin(if i < 2 { front } else { rear }, vx))
}

/// The estimator's state and input at a true sample of the simulator: the rigid-body states
/// (the relaxed lateral slips at 0) and the road-wheel angle with the wheel speeds.
#[cfg(feature = "sim")]
pub fn model_point(t: &dekf_core::sim::TruthSample) -> ([f64; NX], [f64; NU]) {
    let mut x = [0.0; NX];
    (x[sx::VX], x[sx::VY], x[sx::YAW_RATE]) = (t.vx, t.vy, t.yaw_rate);
    (x[sx::ROLL], x[sx::ROLL_RATE]) = (t.roll, t.roll_rate);
    let w = t.wheel_speeds;
    (x, [t.road_wheel_angle, w[0], w[1], w[2], w[3]])
}

/// Zeroes the Magic Formula's zero-slip offsets (ply-steer/conicity-like shifts), so that a
/// free-rolling straight-running tyre carries exactly no force.
#[cfg(feature = "sim")]
#[allow(clippy::unwrap_used)]
pub fn no_offsets(p: &mut dekf_core::sim::PlantParams) {
    for key in [
        "PHX1", "PHX2", "PVX1", "PVX2", "PHY1", "PHY2", "PVY1", "PVY2", "QDZ6", "QDZ7", "QHZ1",
        "QHZ2", "RHX1", "RHY1", "RHY2", "RVY1", "RVY2",
    ] {
        *p.tire.coeffs.get_mut(key).unwrap() = 0.0;
    }
}

/// A lossless coast's configuration: ideal sensors, no drag, no rolling resistance, no tyre
/// offsets ([`no_offsets`]).
#[cfg(feature = "sim")]
pub fn lossless(c: &mut dekf_core::sim::SimConfig) {
    c.sensors = dekf_core::sim::SensorSpec::ideal();
    c.vehicle.drag_area = 0.0;
    c.vehicle.rolling_resistance = 0.0;
    no_offsets(&mut c.vehicle);
}
