//! The layouts of the state, input, parameter and measurement vectors: the one place that
//! defines them. Every other module indexes through these constants.
//!
//! All quantities in ISO 8855 vehicle axes (x forward, y left, z up), SI units.

/// Number of states `NX`: the rigid-body states of the 4-DOF model ([`NV`]) and the relaxed
/// lateral slips of the two axles' tyres.
pub const NX: usize = 7;
/// Number of rigid-body states `NV` (thesis Table 4-1: `vx, vy, r, phi, p`), the first `NV`
/// entries of the state. Their truth is what the validation scores (RMS errors, NEES).
pub const NV: usize = 5;
/// Number of inputs `NU`.
pub const NU: usize = 5;
/// Number of estimable inertial parameters `NP`.
pub const NP: usize = 5;
/// Number of measurements `NY` (eq. 5.1).
pub const NY: usize = 4;
/// Number of wheels.
pub const NW: usize = 4;

/// State indices (thesis Table 4-1).
pub mod sx {
    /// Longitudinal velocity of the CoG in body axes `vx` [m/s].
    pub const VX: usize = 0;
    /// Lateral velocity of the CoG in body axes `vy` [m/s], positive to the left.
    pub const VY: usize = 1;
    /// Yaw rate `r` [rad/s], positive turning left.
    pub const YAW_RATE: usize = 2;
    /// Roll angle `phi` [rad], positive right side down.
    pub const ROLL: usize = 3;
    /// Roll rate `p` [rad/s].
    pub const ROLL_RATE: usize = 4;
    /// Relaxed lateral slip `tan(alpha')` of the front tyres [-] (first-order tyre relaxation,
    /// Pacejka 2012 sec. 7.2; the axle's mean over its two wheels, in the left wheel's ISO-W
    /// sign: negative in a left turn). See [`crate::vehicle::four_dof`].
    pub const SLIP_FRONT: usize = 5;
    /// Relaxed lateral slip `tan(alpha')` of the rear tyres [-].
    pub const SLIP_REAR: usize = 6;
    /// Names in index order (for logs and reports).
    pub const NAMES: [&str; super::NX] =
        ["vx", "vy", "yaw_rate", "roll", "roll_rate", "slip_front", "slip_rear"];
}

/// Input indices (thesis 5.3.2).
pub mod ux {
    /// Road-wheel steer angle `delta` [rad], positive to the left (front wheels, both equal).
    pub const STEER: usize = 0;
    /// Angular speed of the front-left wheel [rad/s], positive rolling forward.
    pub const OMEGA_FL: usize = 1;
    /// Angular speed of the front-right wheel [rad/s].
    pub const OMEGA_FR: usize = 2;
    /// Angular speed of the rear-left wheel [rad/s].
    pub const OMEGA_RL: usize = 3;
    /// Angular speed of the rear-right wheel [rad/s].
    pub const OMEGA_RR: usize = 4;
    /// The wheel speeds' indices in wheel order ([`super::wheel`]).
    pub const OMEGA: [usize; super::NW] = [OMEGA_FL, OMEGA_FR, OMEGA_RL, OMEGA_RR];
    /// Names in index order.
    pub const NAMES: [&str; super::NU] = ["steer", "omega_fl", "omega_fr", "omega_rl", "omega_rr"];
}

/// Parameter indices (thesis Table 4-1, in the order of the log format).
pub mod px {
    /// Total mass `m` [kg].
    pub const MASS: usize = 0;
    /// Distance from the front axle to the CoG `b` [m].
    pub const B: usize = 1;
    /// CoG height above the axle plane `hs` [m].
    pub const HS: usize = 2;
    /// Yaw moment of inertia about the CoG `iz` [kg m^2].
    pub const IZ: usize = 3;
    /// Roll moment of inertia about the CoG `ix` [kg m^2].
    pub const IX: usize = 4;
    /// Names in index order.
    pub const NAMES: [&str; super::NP] = ["mass", "b", "hs", "iz", "ix"];
}

/// Measurement indices (eq. 5.1 order: an IMU at the CoG).
pub mod yx {
    /// Yaw rate [rad/s].
    pub const YAW_RATE: usize = 0;
    /// Lateral specific force `ay_sensor` [m/s^2], as the body-fixed accelerometer reads it.
    pub const AY: usize = 1;
    /// Roll rate [rad/s].
    pub const ROLL_RATE: usize = 2;
    /// Longitudinal acceleration `ax` [m/s^2].
    pub const AX: usize = 3;
    /// Names in index order.
    pub const NAMES: [&str; super::NY] = ["yaw_rate", "ay", "roll_rate", "ax"];
}

/// Wheel indices, in the order of the input vector's wheel speeds.
pub mod wheel {
    /// Front left.
    pub const FL: usize = 0;
    /// Front right.
    pub const FR: usize = 1;
    /// Rear left.
    pub const RL: usize = 2;
    /// Rear right.
    pub const RR: usize = 3;
    /// Names in index order.
    pub const NAMES: [&str; super::NW] = ["fl", "fr", "rl", "rr"];
}
