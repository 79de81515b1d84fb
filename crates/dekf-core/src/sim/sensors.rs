//! The sensors: an IMU at the sprung-mass CoG, four wheel-speed sensors and a steering-wheel
//! angle sensor. Deterministic for a seed ([`super::rng::Rng`]).
//!
//! # Noise figures
//! White noise per 100 Hz sample plus a constant bias drawn once per run, MEMS automotive
//! grade. The defaults are the project's figures for an ESC-class 6-axis IMU in the vehicle:
//! the datasheet noise densities of parts such as ST's ASM330LHH or Bosch's SMI230 (a few
//! mdps/sqrt(Hz) and some 60-150 ug/sqrt(Hz), i.e. ~0.001 rad/s and ~0.005-0.01 m/s^2 rms over a
//! 50 Hz bandwidth) raised to include mounting vibration and road excitation, and their
//! zero-rate / zero-g offsets after calibration:
//! - gyroscope (roll rate, yaw rate): noise 0.002 rad/s rms, bias `N(0, 0.001 rad/s)`;
//! - accelerometer (`ax`, `ay`): noise 0.03 m/s^2 rms, bias `N(0, 0.02 m/s^2)`;
//! - wheel speed: noise 0.05 rad/s rms (+ an optional part proportional to the speed), read
//!   as 0 below 0.3 rad/s (about 0.1 m/s, where active wheel-speed sensors stop reporting);
//! - steering-wheel angle: quantised to 0.1 deg (a typical 0.1 deg resolution SAS), no noise;
//! - wheel torques (drive from the engine's torque estimate through the driveline, brake from
//!   the wheel's brake pressure times its gain): a gain error per run, `N(0, 3 %)` on the
//!   drive torques and `N(0, 5 %)` on the brake torques, plus white noise 10 N m rms per
//!   wheel. The figures are the project's: an engine controller's torque estimate is
//!   typically specified within a few percent, a brake's pressure-to-torque gain varies with
//!   pad friction by more. Drawn from their own random stream, so the other sensors' noise
//!   of a seed does not depend on them.
//!
//! # What the IMU measures
//! Specific force `f = R^T (a - g)` at the IMU in body axes (`g = (0, 0, -9.81)` in
//! the yaw frame, `R` = pitch then roll): `fx = a_x cos(theta) - (a_z + g) sin(theta)`,
//! `fy = a_y cos(phi) + (a_x sin(theta) + (a_z + g) cos(theta)) sin(phi)` (roll positive right
//! side down, pitch positive nose down), and the body angular rates (ZYX Euler rates,
//! e.g. Kiencke & Nielsen 2005 sec. 7.1): `w_x = p - r sin(theta)`,
//! `w_z = r cos(theta) cos(phi) - theta' sin(phi)`. The IMU sits at the sprung CoG unless
//! [`SensorSpec::imu_position`] bolts it elsewhere on the body; there its acceleration is the
//! CoG's plus the rigid body's `w' x q + w x (w x q)` for its offset `q` from the CoG
//! ([`lever_arm_acceleration`]: the full Euler-angle rates, pitch included), and the rates
//! are the same.

use super::rng::Rng;

/// Sensor noise and resolution. SI units (angles in rad).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorSpec {
    /// Gyroscope white noise, rms per sample [rad/s]. Default 0.002.
    pub gyro_noise: f64,
    /// Standard deviation of the per-run gyroscope bias [rad/s]. Default 0.001.
    pub gyro_bias: f64,
    /// Accelerometer white noise, rms per sample [m/s^2]. Default 0.03.
    pub accel_noise: f64,
    /// Standard deviation of the per-run accelerometer bias [m/s^2]. Default 0.02.
    pub accel_bias: f64,
    /// Wheel-speed white noise, rms [rad/s]. Default 0.05.
    pub wheel_speed_noise: f64,
    /// Wheel-speed noise proportional to the speed, rms [-] (added in quadrature). Default 0.
    pub wheel_speed_noise_rel: f64,
    /// Wheel speed below which the sensor reads zero [rad/s]. Default 0.3.
    pub wheel_speed_min: f64,
    /// Steering-wheel angle resolution [rad]. Default 0.1 deg.
    pub steering_resolution: f64,
    /// Standard deviation of the per-run relative gain error of the drive torques [-].
    /// Default 0.03.
    pub drive_torque_gain: f64,
    /// Standard deviation of the per-run relative gain error of the brake torques [-].
    /// Default 0.05.
    pub brake_torque_gain: f64,
    /// Wheel-torque white noise, rms per wheel and sample [N m]. Default 10.
    pub torque_noise: f64,
    /// Where the IMU is bolted to the sprung body, `[x, y, z]` [m]: forward of the front
    /// axle, left of the centre line, above the axle plane (the estimator's
    /// `VehicleParams::imu_position`). `None` (the default): at the sprung CoG of the loaded
    /// vehicle, wherever the load puts it. Off the CoG it also reads the body's rotation
    /// about the CoG (module docs, "What the IMU measures").
    pub imu_position: Option<[f64; 3]>,
    /// How the IMU's axes are turned on the body (the estimator's `[vehicle] imu_rotation`).
    /// The identity (the default): the body's axes, and the IMU reads `ax, ay, roll_rate,
    /// yaw_rate` as before. Turned: the six axes of the body's specific force and rates are
    /// taken into the IMU's ([`crate::vehicle::ImuRotation::to_imu`]) and read with noise
    /// and bias on each of the IMU's axes, the z specific force and y rate too
    /// ([`Sensors::imu_axes`]).
    pub imu_rotation: crate::vehicle::ImuRotation,
    /// How much older than the IMU sample logged with it each wheel-speed reading is [s]
    /// (the wheel-speed signal's transport delay, e.g. over CAN). Default 0.
    pub wheel_speed_latency: f64,
    /// The same for the steering-wheel angle [s]. Default 0.
    pub steering_latency: f64,
    /// The same for the wheel torques [s]. Default 0.
    pub torque_latency: f64,
}

/// The largest input latency [`SensorSpec::validate`] accepts [s].
pub const MAX_LATENCY: f64 = 0.25;

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            gyro_noise: 0.002,
            gyro_bias: 0.001,
            accel_noise: 0.03,
            accel_bias: 0.02,
            wheel_speed_noise: 0.05,
            wheel_speed_noise_rel: 0.0,
            wheel_speed_min: 0.3,
            steering_resolution: 0.1_f64.to_radians(),
            drive_torque_gain: 0.03,
            brake_torque_gain: 0.05,
            torque_noise: 10.0,
            imu_position: None,
            imu_rotation: crate::vehicle::ImuRotation::IDENTITY,
            wheel_speed_latency: 0.0,
            steering_latency: 0.0,
            torque_latency: 0.0,
        }
    }
}

impl SensorSpec {
    /// No noise, no bias, no quantisation (for tests of the plant).
    pub fn ideal() -> Self {
        Self {
            gyro_noise: 0.0,
            gyro_bias: 0.0,
            accel_noise: 0.0,
            accel_bias: 0.0,
            wheel_speed_noise: 0.0,
            wheel_speed_noise_rel: 0.0,
            wheel_speed_min: 0.0,
            steering_resolution: 0.0,
            drive_torque_gain: 0.0,
            brake_torque_gain: 0.0,
            torque_noise: 0.0,
            imu_position: None,
            imu_rotation: crate::vehicle::ImuRotation::IDENTITY,
            wheel_speed_latency: 0.0,
            steering_latency: 0.0,
            torque_latency: 0.0,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), super::SimError> {
        let fields = [
            ("gyro_noise", self.gyro_noise),
            ("gyro_bias", self.gyro_bias),
            ("accel_noise", self.accel_noise),
            ("accel_bias", self.accel_bias),
            ("wheel_speed_noise", self.wheel_speed_noise),
            ("wheel_speed_noise_rel", self.wheel_speed_noise_rel),
            ("wheel_speed_min", self.wheel_speed_min),
            ("steering_resolution", self.steering_resolution),
            ("drive_torque_gain", self.drive_torque_gain),
            ("brake_torque_gain", self.brake_torque_gain),
            ("torque_noise", self.torque_noise),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(super::SimError::InvalidConfig {
                    name,
                    value: v,
                    rule: "finite and >= 0",
                });
            }
        }
        for (name, v) in [
            ("wheel_speed_latency", self.wheel_speed_latency),
            ("steering_latency", self.steering_latency),
            ("torque_latency", self.torque_latency),
        ] {
            if !(v.is_finite() && (0.0..=MAX_LATENCY).contains(&v)) {
                return Err(super::SimError::InvalidConfig {
                    name,
                    value: v,
                    rule: "finite, >= 0 and <= MAX_LATENCY (0.25 s)",
                });
            }
        }
        if let Err(crate::Error::InvalidParameter { name, value, rule }) =
            self.imu_rotation.validate()
        {
            return Err(super::SimError::InvalidConfig { name, value, rule });
        }
        for (name, v) in ["imu_position.x", "imu_position.y", "imu_position.z"]
            .into_iter()
            .zip(self.imu_position.iter().flatten())
        {
            if !v.is_finite() {
                return Err(super::SimError::InvalidConfig { name, value: *v, rule: "finite" });
            }
        }
        Ok(())
    }
}

/// The sensors of one run: the spec, the biases drawn for it and the noise stream.
#[derive(Clone, Debug)]
pub struct Sensors {
    spec: SensorSpec,
    rng: Rng,
    /// Biases `[ax, ay, roll_rate, yaw_rate]` of this run.
    pub bias: [f64; 4],
    /// The wheel torques' own noise stream (module docs).
    torque_rng: Rng,
    /// Relative gain errors `[drive, brake]` of this run's wheel torques.
    pub torque_gain: [f64; 2],
    /// A turned IMU's z-accelerometer and y-gyroscope: their own noise stream (so that the
    /// other sensors' noise of a seed does not depend on the mounting) and biases `[az,
    /// pitch_rate]`.
    mount_rng: Rng,
    /// Biases `[az, pitch_rate]` of this run (module docs: those of `ax` and the roll rate).
    pub mount_bias: [f64; 2],
}

/// Offset of the wheel torques' random stream from the run's seed (any odd constant: the
/// golden-ratio increment of SplitMix64).
const TORQUE_STREAM: u64 = 0x9E37_79B9_7F4A_7C15;

/// Offset of a turned IMU's z-accelerometer and y-gyroscope random stream from the run's seed.
const MOUNT_STREAM: u64 = 0xD1B5_4A32_D192_ED03;

/// Noise-free IMU quantities `[ax, ay, roll_rate, yaw_rate]` (specific force, body rates).
pub type ImuTruth = [f64; 4];

/// The six axes of an IMU: specific force `[x, y, z]` [m/s^2] and angular rate `[x, y, z]`
/// [rad/s], in its own axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuAxes {
    /// Specific force [m/s^2].
    pub accel: [f64; 3],
    /// Angular rate [rad/s].
    pub rate: [f64; 3],
}

impl ImuAxes {
    /// The four the estimator reads, `[ax, ay, roll_rate, yaw_rate]`.
    pub fn estimator_four(&self) -> ImuTruth {
        [self.accel[0], self.accel[1], self.rate[0], self.rate[2]]
    }
}

impl Sensors {
    /// Draws the run's biases from `seed`.
    pub fn new(spec: SensorSpec, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let bias = [
            spec.accel_bias * rng.normal(),
            spec.accel_bias * rng.normal(),
            spec.gyro_bias * rng.normal(),
            spec.gyro_bias * rng.normal(),
        ];
        let mut torque_rng = Rng::new(seed.wrapping_add(TORQUE_STREAM));
        let torque_gain = [
            spec.drive_torque_gain * torque_rng.normal(),
            spec.brake_torque_gain * torque_rng.normal(),
        ];
        let mut mount_rng = Rng::new(seed.wrapping_add(MOUNT_STREAM));
        let mount_bias =
            [spec.accel_bias * mount_rng.normal(), spec.gyro_bias * mount_rng.normal()];
        Self { spec, rng, bias, torque_rng, torque_gain, mount_rng, mount_bias }
    }

    /// The spec the sensors were built from.
    pub fn spec(&self) -> &SensorSpec {
        &self.spec
    }

    /// Four wheel-torque readings [N m] from the true drive and (signed) brake torques of
    /// each wheel: `(1 + e_d) T_drive + (1 + e_b) T_brake + noise`.
    pub fn wheel_torques(&mut self, drive: &[f64; 4], brake: &[f64; 4]) -> [f64; 4] {
        let [ed, eb] = self.torque_gain;
        let sd = self.spec.torque_noise;
        core::array::from_fn(|i| {
            (1.0 + ed) * drive[i] + (1.0 + eb) * brake[i] + sd * self.torque_rng.normal()
        })
    }

    /// One IMU sample from its noise-free value.
    pub fn imu(&mut self, truth: &ImuTruth) -> [f64; 4] {
        let s = &self.spec;
        let sd = [s.accel_noise, s.accel_noise, s.gyro_noise, s.gyro_noise];
        let mut out = [0.0; 4];
        for k in 0..4 {
            out[k] = truth[k] + self.bias[k] + sd[k] * self.rng.normal();
        }
        out
    }

    /// One sample of a turned IMU ([`SensorSpec::imu_rotation`]) from the body's noise-free
    /// six axes: the axes taken into the IMU's, then each read with its noise and bias (`x`,
    /// `y` specific force and `x`, `z` rate from the stream and biases of [`Self::imu`], the
    /// `z` specific force and `y` rate from their own).
    pub fn imu_axes(&mut self, body: &ImuAxes) -> ImuAxes {
        let rot = self.spec.imu_rotation;
        let (f, w) = (rot.to_imu(body.accel), rot.to_imu(body.rate));
        let [fx, fy, wx, wz] = self.imu(&[f[0], f[1], w[0], w[2]]);
        let s = &self.spec;
        let fz = f[2] + self.mount_bias[0] + s.accel_noise * self.mount_rng.normal();
        let wy = w[1] + self.mount_bias[1] + s.gyro_noise * self.mount_rng.normal();
        ImuAxes { accel: [fx, fy, fz], rate: [wx, wy, wz] }
    }

    /// Four wheel-speed readings [rad/s] from the true spin speeds.
    pub fn wheel_speeds(&mut self, truth: &[f64; 4]) -> [f64; 4] {
        let s = &self.spec;
        let mut out = [0.0; 4];
        for i in 0..4 {
            let sd = s.wheel_speed_noise.hypot(s.wheel_speed_noise_rel * truth[i]);
            let n = sd * self.rng.normal();
            out[i] = if truth[i].abs() < s.wheel_speed_min { 0.0 } else { truth[i] + n };
        }
        out
    }

    /// The steering-wheel angle reading [rad].
    pub fn steering_wheel(&self, truth: f64) -> f64 {
        let q = self.spec.steering_resolution;
        if q > 0.0 {
            (truth / q).round() * q
        } else {
            truth
        }
    }
}

/// The body's angular motion at one instant: Euler angles (ZYX: yaw, pitch, roll) and their
/// rates, and the rates' derivatives (the pitch is quasi-static: its second derivative is
/// not part of the plant and taken as zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMotion {
    /// Roll angle `phi` [rad].
    pub phi: f64,
    /// Pitch angle `theta`, positive nose down [rad].
    pub theta: f64,
    /// Roll rate `phi'` [rad/s].
    pub p: f64,
    /// Yaw rate `psi'` [rad/s].
    pub r: f64,
    /// Pitch rate `theta'` [rad/s].
    pub theta_dot: f64,
    /// Roll acceleration `phi''` [rad/s^2].
    pub p_dot: f64,
    /// Yaw acceleration `psi''` [rad/s^2].
    pub r_dot: f64,
}

/// The acceleration (yaw frame, no gravity) of the body-fixed point `rho` (body axes, from the
/// sprung CoG) minus the sprung CoG's (module docs, "What the IMU measures"): `w' x q + w x
/// (w x q)` with the offset `q = R rho` in the yaw frame (`R`: pitch then roll), the angular
/// velocity of ZYX Euler angles in the yaw frame `w = (phi' cos(theta), theta', psi' -
/// phi' sin(theta))`, and its inertial derivative `w' = d w / dt + (0, 0, psi') x w`.
pub fn lever_arm_acceleration(rho: [f64; 3], m: &BodyMotion) -> [f64; 3] {
    let (sp, cp) = m.phi.sin_cos();
    let (st, ct) = m.theta.sin_cos();
    // Roll, then pitch, from body to yaw-frame axes.
    let rolled = [rho[0], rho[1] * cp - rho[2] * sp, rho[1] * sp + rho[2] * cp];
    let q = [rolled[0] * ct + rolled[2] * st, rolled[1], -rolled[0] * st + rolled[2] * ct];
    let w = [m.p * ct, m.theta_dot, m.r - m.p * st];
    let w_rates = [
        m.p_dot * ct - m.p * st * m.theta_dot,
        0.0,
        m.r_dot - m.p_dot * st - m.p * ct * m.theta_dot,
    ];
    let w_dot = add(w_rates, cross([0.0, 0.0, m.r], w));
    add(cross(w_dot, q), cross(w, cross(w, q)))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The noise-free IMU quantities on the body's six axes from the sprung-CoG acceleration `a`
/// (yaw frame, no gravity), roll, pitch, their rates and the yaw rate (module docs): besides
/// the estimator's four ([`ImuAxes::estimator_four`]), the specific force along body z,
/// `fz = -a_y sin(phi) + (a_x sin(theta) + (a_z + g) cos(theta)) cos(phi)` (the third row of
/// `R^T (a - g)`), and the rate about body y, `w_y = theta' cos(phi) + r cos(theta) sin(phi)`
/// (the ZYX Euler rates' second row).
pub fn imu_truth_axes(
    a: [f64; 3],
    g: f64,
    phi: f64,
    theta: f64,
    p: f64,
    r: f64,
    theta_dot: f64,
) -> ImuAxes {
    let (sphi, cphi) = phi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    let az = a[2] + g;
    let fx = a[0] * cth - az * sth;
    let up = a[0] * sth + az * cth;
    let fy = a[1] * cphi + up * sphi;
    let fz = -a[1] * sphi + up * cphi;
    let wx = p - r * sth;
    let wy = theta_dot * cphi + r * cth * sphi;
    let wz = r * cth * cphi - theta_dot * sphi;
    ImuAxes { accel: [fx, fy, fz], rate: [wx, wy, wz] }
}
