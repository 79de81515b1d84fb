//! The road under the vehicle as a known input: grade, bank and the bank's rate.
//!
//! The 4-DOF model of thesis section 4.1 assumes a level road. On a banked road (a drainage
//! crossfall of 2 %, superelevation of up to 6-8 % in curves) the tyres hold the vehicle
//! against gravity's pull down the slope and the accelerometer reads that force: a level-road
//! model reads it as roll and takes the CoG height to its bound (docs/diagnosis.md section 21).
//! Where the road is known (a map's grade and superelevation, a surveyed test track), the
//! estimator takes it as an input ([`crate::filter::VehicleEstimator::set_road`]) and the
//! model gains gravity's components in the road plane.
//!
//! # Conventions
//! ISO 8855 like the model: the road surface is the yaw frame's x-y plane, rotated from the
//! level by the `grade` `theta_r` about the vehicle's lateral axis (positive uphill, nose up)
//! and then by the `bank` `beta` about its longitudinal axis (positive right side down, like
//! the body's roll). The angles are the road's along the vehicle's heading. Gravity in the
//! road frame, exact for that rotation (Kiencke & Nielsen 2005 sec. 7.1, the rotation of the
//! body's pitch and roll):
//! `g_road = (-g sin(theta_r), -g sin(beta) cos(theta_r), -g cos(beta) cos(theta_r))`.
//! The bank rate `beta'` [rad/s] is the road surface turning about the vehicle's x axis as it
//! drives through a superelevation run-off (`d beta / ds * vx`): the roll-rate gyroscope reads
//! it on top of the body's roll rate relative to the road.
//!
//! # What the model does with it ([`super::FourDof::eval`], module docs "Road")
//! - `vx' += g_x`, `vy' += g_y`: gravity's in-plane pull (the tyres' forces, and with them
//!   the accelerometer's specific force, are what holds the vehicle against it);
//! - the normal component `g_n = -g_z` replaces `g` wherever the model weighs the vehicle on
//!   the road: the static loads, gravity's roll moment of the rolled body, the quasi-static
//!   pitch's and the accelerometer's vertical reading;
//! - the wheels' spin inertia is accelerated by the vehicle's acceleration along the road,
//!   `ax + g_x`, in the wheel torques' balance;
//! - the roll-rate measurement adds the bank rate.
//!
//! The roll and yaw equations need no other term: the body's roll about the axle plane
//! follows the tyre forces, and gravity's in-plane moment on the rolled body `m hs cos(phi)
//! g_y` cancels against the lateral equation's share of it exactly (the coupled form's
//! `[m, -c1; -c1, i_roll] [a_y; p'] = [F_lat + m g_y; M_roll - c1 g_y]` has `a_y` shifted by
//! `g_y` and `p'` unchanged). The road's own rotation rates enter only the gyroscope, as in the
//! truth simulator ([`crate::sim`], module `road`): their effect on the equations of motion
//! (the centripetal term of a crest) is of second order.

use crate::error::Error;
use crate::real::{Float, Real};

/// The largest grade or bank [rad] the model takes: 45 degrees, beyond any road or banked
/// test track's (public roads reach 35 %, 19 degrees; the steepest banked ovals 31-43 degrees).
pub const MAX_ROAD_ANGLE: f64 = core::f64::consts::FRAC_PI_4;

/// The road under the vehicle: grade and bank [rad] and the bank's rate [rad/s] (module docs
/// for the signs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Road<T> {
    /// Grade `theta_r` [rad], positive uphill (nose up).
    pub grade: T,
    /// Bank (crossfall, superelevation) `beta` [rad], positive right side down.
    pub bank: T,
    /// The bank's rate `beta'` [rad/s]: the road turning about the vehicle's x axis.
    pub bank_rate: T,
}

crate::real::impl_cast!(Road {
    floats: [grade, bank, bank_rate],
    arrays: [],
    copied: [],
    nested: [],
    optional: [],
});

impl<T: Float> Road<T> {
    /// The level road: the model's equations are then the level-road ones, operation for
    /// operation.
    pub fn level() -> Self {
        Self { grade: T::ZERO, bank: T::ZERO, bank_rate: T::ZERO }
    }

    /// Whether every field is exactly zero.
    pub fn is_level(&self) -> bool {
        self.grade == T::ZERO && self.bank == T::ZERO && self.bank_rate == T::ZERO
    }

    /// Gravity in the road frame `[g_x, g_y, g_z]` [m/s^2] for the gravity `g` (module docs);
    /// `g_z` is negative (down).
    pub fn gravity(&self, g: T) -> [T; 3] {
        let (st, ct) = Real::sin_cos(self.grade);
        let (sb, cb) = Real::sin_cos(self.bank);
        [-g * st, -g * sb * ct, -g * cb * ct]
    }

    /// Checks the road: finite, grade and bank within [`MAX_ROAD_ANGLE`].
    pub fn validate(&self) -> Result<(), Error> {
        for (name, v, angle) in [
            ("road.grade", self.grade, true),
            ("road.bank", self.bank, true),
            ("road.bank_rate", self.bank_rate, false),
        ] {
            if !v.as_f64().is_finite() {
                return Err(Error::InvalidParameter { name, value: v.as_f64(), rule: "finite" });
            }
            if angle && v.as_f64().abs() > MAX_ROAD_ANGLE {
                return Err(Error::InvalidParameter {
                    name,
                    value: v.as_f64(),
                    rule: "at most pi/4 rad (45 degrees) in magnitude",
                });
            }
        }
        Ok(())
    }
}
