//! The one place where log quantities become filter quantities.
//!
//! The log format uses ISO 8855 / ROS REP-103 body axes (x forward, y left, z up), SI units,
//! angles in rad, yaw and steering positive to the left. dekf-core uses the same axes inside,
//! so the axes map one to one; what changes here is layout (the measurement order of thesis
//! eq. 5.1 and the input order of the model) and the steering-wheel angle, which becomes the
//! road-wheel angle through the steering ratio (eq. 5.2, NOTES item 17).

use dekf_core::vehicle::state::{sx, ux, yx, NU, NX, NY};
use dekf_core::vehicle::ImuRotation;
use nalgebra::SVector;

/// The measurement vector `[yaw_rate, ay, roll_rate, ax]` from an IMU sample (NaN = missing).
pub fn measurement(ax: f64, ay: f64, roll_rate: f64, yaw_rate: f64) -> SVector<f64, NY> {
    let mut z = SVector::<f64, NY>::zeros();
    z[yx::YAW_RATE] = yaw_rate;
    z[yx::AY] = ay;
    z[yx::ROLL_RATE] = roll_rate;
    z[yx::AX] = ax;
    z
}

/// The measurement from an IMU sample read in the IMU's axes, specific force `accel` and rates
/// `rate` (`[x, y, z]`, NaN = missing), taken into the body's by the IMU's mounting `mount`
/// (`[vehicle] imu_rotation`; the identity passes the four values it uses through unchanged):
/// the body's `x`, `y` specific force and `x` (roll), `z` (yaw) rates. A body component that
/// needs a missing one (a turned IMU whose log has no `az` or `pitch_rate`) is NaN: missing.
pub fn imu_measurement(accel: [f64; 3], rate: [f64; 3], mount: &ImuRotation) -> SVector<f64, NY> {
    if mount.is_identity() {
        return measurement(accel[0], accel[1], rate[0], rate[2]);
    }
    let f = mount.to_body(accel);
    let w = mount.to_body(rate);
    measurement(f[0], f[1], w[0], w[2])
}

/// Whether an IMU sample (`accel`, `rate` in its axes, NaN = missing) has the two axes a
/// JSON-form log may leave out, the z specific force and the y rate (`az`, `pitch_rate`): all
/// a turned IMU's `[vehicle] imu_rotation` can need.
pub fn has_z_accel_and_pitch_rate(accel: &[f64; 3], rate: &[f64; 3]) -> bool {
    !accel[2].is_nan() && !rate[1].is_nan()
}

/// The model input `[delta, omega_fl, omega_fr, omega_rl, omega_rr]` from the steering-wheel
/// angle [rad] and the wheel speeds `[fl, fr, rl, rr]` [rad/s].
pub fn input(steering_wheel_angle: f64, wheels: [f64; 4], steering_ratio: f64) -> SVector<f64, NU> {
    let mut u = SVector::<f64, NU>::zeros();
    u[ux::STEER] = steering_wheel_angle / steering_ratio;
    u[ux::OMEGA_FL] = wheels[0];
    u[ux::OMEGA_FR] = wheels[1];
    u[ux::OMEGA_RL] = wheels[2];
    u[ux::OMEGA_RR] = wheels[3];
    u
}

/// A first guess of the speed [m/s] from the wheel speeds (mean of the four, times the radius).
pub fn speed_from_wheels(wheels: [f64; 4], wheel_radius: f64) -> f64 {
    wheels.iter().sum::<f64>() * 0.25 * wheel_radius
}

/// Sideslip `atan2(vy, |vx|)` of a state [rad] (thesis eq. 4.13, ISO sign: positive when the
/// velocity points to the left of the heading).
pub fn sideslip(x: &SVector<f64, NX>) -> f64 {
    x[sx::VY].atan2(x[sx::VX].abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use dekf_core::vehicle::{FourDof, Inertial};

    /// Every sign, through the model: a log that says "turning left" must make the model
    /// turn left, and the model's outputs must read as the log's convention says.
    #[test]
    fn signs_of_every_channel() {
        // The instantaneous signs through the tyres: without the tyres' relaxation (with it,
        // the relaxed slips follow the steer; their sign is checked below).
        let mut model = FourDof::<f64>::thesis_van();
        model.vehicle.lateral_relaxation = false;
        let p = Inertial::<f64>::unladen().to_array();
        // The wheels at about the speed of free rolling (the tyre's effective rolling radius).
        let r = model.nominal_rolling_radius();
        let w = 20.0 / r;
        // Steering wheel positive = left: positive road-wheel angle, positive yaw acceleration.
        let u = input(21.45 * 0.02, [w; 4], 21.45);
        assert!((u[ux::STEER] - 0.02).abs() < 1e-15);
        let rigid = |v: [f64; 5]| -> [f64; NX] {
            core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0))
        };
        let x = rigid([20.0, 0.0, 0.0, 0.0, 0.0]);
        let out = model.eval(&x, &u.into(), &p);
        assert!(out.xdot[sx::YAW_RATE] > 0.0, "left steer turns left");
        assert!(out.ay > 0.0, "left turn accelerates to the left (y left)");
        // With tyre relaxation the front tyres' relaxed slip moves towards the kinematic one,
        // negative (ISO-W of the left wheel) in a left turn.
        let mut relaxed = model.clone();
        relaxed.vehicle.lateral_relaxation = true;
        let out = relaxed.eval(&x, &u.into(), &p);
        assert!(out.xdot[sx::SLIP_FRONT] < 0.0, "left steer: front slip goes negative");
        // Wheels positive rolling forward: faster wheels drive the car forward.
        let u = input(0.0, [w, w, 1.05 * w, 1.05 * w], 21.45);
        assert!(model.eval(&x, &u.into(), &p).xdot[sx::VX] > 0.0);
        // In a steady left turn the body rolls right side down (roll > 0), and the
        // accelerometer's y reads more than ay (gravity component).
        let xs = rigid([20.0, 0.0, 0.2, 0.02, 0.0]);
        let out = model.eval(&xs, &input(0.0, [w; 4], 21.45).into(), &p);
        assert!(out.ay_sensor > out.ay);
        // Measurement layout.
        let z = measurement(1.0, 2.0, 3.0, 4.0);
        assert_eq!((z[yx::AX], z[yx::AY], z[yx::ROLL_RATE], z[yx::YAW_RATE]), (1.0, 2.0, 3.0, 4.0));
        // Sideslip positive when moving to the left.
        let xb = SVector::<f64, NX>::from(rigid([20.0, 1.0, 0.0, 0.0, 0.0]));
        assert!(sideslip(&xb) > 0.0);
        assert!((speed_from_wheels([w; 4], r) - 20.0).abs() < 1e-12);
    }
    /// A turned IMU: its reading taken back into the body's axes is the body's measurement,
    /// with the signs of a backwards and an upside-down mounting spelled out.
    #[test]
    fn a_turned_imu_reads_back_into_the_body_axes() {
        use core::f64::consts::PI;
        let (f, w) = ([1.2, 3.4, 9.81], [0.05, -0.01, 0.3]);
        let body = measurement(f[0], f[1], w[0], w[2]);
        for mount in [
            ImuRotation { roll: 0.0, pitch: 0.0, yaw: PI },
            ImuRotation { roll: PI, pitch: 0.0, yaw: 0.0 },
            ImuRotation { roll: 0.02, pitch: -0.03, yaw: 0.05 },
        ] {
            let z = imu_measurement(mount.to_imu(f), mount.to_imu(w), &mount);
            assert!((z - body).amax() < 1e-12, "{mount:?}: {z} against {body}");
        }
        // Facing backwards: the IMU reads braking as accelerating, a left turn's lateral
        // force to its right, the roll rate reversed and the yaw rate as it is.
        let back = ImuRotation { yaw: PI, ..ImuRotation::IDENTITY };
        let z = imu_measurement([-1.2, -3.4, 9.81], [-0.05, 0.01, 0.3], &back);
        assert_eq!(
            (z[yx::AX], z[yx::AY], z[yx::ROLL_RATE], z[yx::YAW_RATE]),
            (1.2, 3.4, 0.05, 0.3)
        );
        // Pitched: the body's ax needs the IMU's z, which a JSON log may lack: ax missing,
        // ay (the IMU's y alone) still there.
        let pitched = ImuRotation { pitch: 0.02, ..ImuRotation::IDENTITY };
        let z = imu_measurement([1.2, 3.4, f64::NAN], [0.05, f64::NAN, 0.3], &pitched);
        assert!(z[yx::AX].is_nan() && z[yx::AY] == 3.4);
        assert!(z[yx::ROLL_RATE].is_finite() && z[yx::YAW_RATE].is_finite());
        // The identity passes the values through, the z components unread.
        let z =
            imu_measurement([1.2, 3.4, f64::NAN], [0.05, f64::NAN, 0.3], &ImuRotation::IDENTITY);
        assert_eq!(z, body);
    }
}
