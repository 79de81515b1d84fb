//! The diagnostic knobs shared by the `validate` and `model_vs_truth` examples (environment
//! variables, for experiments; unset in CI). docs/diagnosis.md was measured with them.

use dekf_core::sim::SimConfig;

/// The value of environment variable `name` as a number, if it is set and parses.
pub fn env_f64(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Whether environment variable `name` is set.
pub fn env_set(name: &str) -> bool {
    std::env::var(name).is_ok()
}

/// The truth simulator's knobs:
/// - `P_FRS`: the plant's front roll-stiffness share;
/// - `RELAX=k`: the tyre relaxation lengths times `k` (`RELAX_LAT_ONLY`: the lateral one only);
/// - `NOLAG`: no steering lag and a 1 ms load-transfer lag;
/// - `NOBIAS`: no IMU biases (`NOBIAS_ACC`: no accelerometer biases, `NOBIAS_GYRO`: no
///   gyroscope biases).
pub fn apply_truth_knobs(cfg: &mut SimConfig) {
    let v = &mut cfg.vehicle;
    if let Some(s) = env_f64("P_FRS") {
        v.front_roll_share = s;
    }
    if let Some(k) = env_f64("RELAX") {
        // sigma = K_slip / C_carcass: scale the .tir's carcass stiffnesses (or the fallback).
        if !env_set("RELAX_LAT_ONLY") {
            v.tire.coeffs.longitudinal_stiffness /= k;
        }
        v.tire.coeffs.lateral_stiffness /= k;
        v.relaxation_fallback = v.relaxation_fallback.map(|l| l * k);
        v.min_relaxation_length = v.min_relaxation_length.min(0.05 * k);
    }
    if env_set("NOLAG") {
        v.steering_lag = 0.0;
        v.load_transfer_lag = 0.001; // must be > 0; 1 ms is still stable with RK4 at 1 kHz
    }
    if env_set("NOBIAS") || env_set("NOBIAS_GYRO") {
        cfg.sensors.gyro_bias = 0.0;
    }
    if env_set("NOBIAS") || env_set("NOBIAS_ACC") {
        cfg.sensors.accel_bias = 0.0;
    }
    if env_set("NOTORQUEGAIN") {
        cfg.sensors.drive_torque_gain = 0.0;
        cfg.sensors.brake_torque_gain = 0.0;
    }
}
