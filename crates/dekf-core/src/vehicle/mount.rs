//! The IMU's mounting orientation on the body.
//!
//! The estimator reads specific force and angular rates in the body's axes (ISO 8855: x
//! forward, y left, z up). An IMU bolted to the body with its own axes turned reads the same
//! vectors in its axes; [`ImuRotation`] takes them into the body's, once, where the log's
//! values become the filter's (the CLI's `boundary` module), and the truth simulator takes the
//! body's into the IMU's (`sim::sensors`). Where the IMU sits (its lever arm) is
//! [`super::VehicleParams::imu_position`]; this is how it is turned.
//!
//! A mounting error is not small for the estimator: pitched by 1 degree, the accelerometer's
//! `ax` reads `g sin(1 deg) = 0.17 m/s^2` of gravity, a constant longitudinal acceleration
//! that the drive-torque balance turns into a mass error.

use crate::error::Error;
use crate::real::Real;

/// The orientation of the IMU's axes on the body: the IMU frame is the body frame turned by
/// `yaw` about z, then `pitch` about the new y, then `roll` about the new x (intrinsic z-y'-x''
/// Tait-Bryan angles, right-handed: the sequence ISO 8855 uses for the vehicle's own yaw,
/// pitch and roll). A vector `v` read in the IMU's axes is `R v` in the body's, `R = Rz(yaw)
/// Ry(pitch) Rx(roll)` with the elementary right-handed rotations (the product is written out
/// in [`Self::matrix`] and tested against them), whose columns are the IMU's axes in body
/// coordinates. Angles in rad. Examples: an IMU facing backwards is `yaw = pi`; one mounted
/// upside down with its x forward is `roll = pi`; its x pointing left, `yaw = pi / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuRotation {
    /// Rotation about the IMU's x axis, the last of the three [rad].
    pub roll: f64,
    /// Rotation about the intermediate y axis [rad].
    pub pitch: f64,
    /// Rotation about the body's z axis, the first [rad].
    pub yaw: f64,
}

/// Entries of the rotation matrix smaller than this in magnitude are taken as zero, so that
/// quarter and half turns (`cos(pi / 2) = 6e-17` in floating point) are exact and a component
/// the rotation does not need (an axis an IMU does not log, NaN) stays out of the others.
/// A mounting angle of 1e-12 rad is far below any IMU's alignment.
const ZERO_ENTRY: f64 = 1e-12;

impl Default for ImuRotation {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl ImuRotation {
    /// The IMU's axes are the body's.
    pub const IDENTITY: Self = Self { roll: 0.0, pitch: 0.0, yaw: 0.0 };

    /// From `[roll, pitch, yaw]` [rad].
    pub fn from_array([roll, pitch, yaw]: [f64; 3]) -> Self {
        Self { roll, pitch, yaw }
    }

    /// `[roll, pitch, yaw]` [rad].
    pub fn to_array(&self) -> [f64; 3] {
        [self.roll, self.pitch, self.yaw]
    }

    /// Whether the IMU's axes are the body's (all three angles zero).
    pub fn is_identity(&self) -> bool {
        self.to_array() == [0.0; 3]
    }

    /// Checks every angle: finite and within `[-pi, pi]`.
    pub fn validate(&self) -> Result<(), Error> {
        for (name, v) in ["imu_rotation.roll", "imu_rotation.pitch", "imu_rotation.yaw"]
            .into_iter()
            .zip(self.to_array())
        {
            if !(v.is_finite() && Real::abs(v) <= core::f64::consts::PI) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v,
                    rule: "finite and within [-pi, pi] (radians, not degrees)",
                });
            }
        }
        Ok(())
    }

    /// The matrix `R = Rz(yaw) Ry(pitch) Rx(roll)` (row-major), entries below
    /// [`ZERO_ENTRY`] in magnitude set to zero.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        let (sr, cr) = Real::sin_cos(self.roll);
        let (sp, cp) = Real::sin_cos(self.pitch);
        let (sy, cy) = Real::sin_cos(self.yaw);
        let r = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        r.map(|row| row.map(|e| if Real::abs(e) < ZERO_ENTRY { 0.0 } else { e }))
    }

    /// The angles of a rotation matrix `R` (row-major, the form of [`Self::matrix`]): `pitch`
    /// in `[-pi/2, pi/2]`, `roll` and `yaw` in `[-pi, pi]`. At `pitch = +-pi/2` (the IMU's x
    /// along the body's z) roll and yaw turn about the same axis; the roll is then taken as 0.
    pub fn from_matrix(r: &[[f64; 3]; 3]) -> Self {
        let sp = (-r[2][0]).clamp(-1.0, 1.0);
        let pitch = libm::asin(sp);
        if Real::abs(sp) > 1.0 - 1e-12 {
            return Self { roll: 0.0, pitch, yaw: Real::atan2(-r[0][1], r[1][1]) };
        }
        Self { roll: Real::atan2(r[2][1], r[2][2]), pitch, yaw: Real::atan2(r[1][0], r[0][0]) }
    }

    /// A vector read in the IMU's axes, in the body's: `R v`. A zero entry of `R` does not
    /// take its component in, so a NaN (missing) component reaches only the body components
    /// that need it.
    pub fn to_body(&self, v: [f64; 3]) -> [f64; 3] {
        apply(&self.matrix(), v)
    }

    /// A vector in the body's axes, as the IMU reads it: `R^T v`.
    pub fn to_imu(&self, v: [f64; 3]) -> [f64; 3] {
        let r = self.matrix();
        let rt = core::array::from_fn(|i| core::array::from_fn(|j| r[j][i]));
        apply(&rt, v)
    }
}

/// `m v`, skipping the zero entries of `m` (so that `0 x NaN` does not make NaN; a row with
/// one entry of 1 gives its component bit for bit, `-0.0` included).
fn apply(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    m.map(|row| {
        let mut s: Option<f64> = None;
        for (e, x) in row.iter().zip(v) {
            if *e != 0.0 {
                s = Some(s.map_or(e * x, |a| a + e * x));
            }
        }
        s.unwrap_or(0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{FRAC_PI_2, PI};

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn quarter_and_half_turns_are_exact_axis_swaps() {
        // Yaw pi / 2: the IMU's x points left (the body's y), its y backwards.
        let r = ImuRotation { yaw: FRAC_PI_2, ..ImuRotation::IDENTITY };
        assert_eq!(r.to_body([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        assert_eq!(r.to_body([0.0, 1.0, 0.0]), [-1.0, 0.0, 0.0]);
        assert_eq!(r.to_body([0.0, 0.0, 1.0]), [0.0, 0.0, 1.0]);
        // Facing backwards.
        let r = ImuRotation { yaw: PI, ..ImuRotation::IDENTITY };
        assert_eq!(r.to_body([1.0, 2.0, 3.0]), [-1.0, -2.0, 3.0]);
        // Upside down: y and z turned round.
        let r = ImuRotation { roll: PI, ..ImuRotation::IDENTITY };
        assert_eq!(r.to_body([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0]);
        // Pitched nose down by a quarter turn (right-handed about y): the IMU's x points
        // down, its z forward.
        let r = ImuRotation { pitch: FRAC_PI_2, ..ImuRotation::IDENTITY };
        assert_eq!(r.to_body([1.0, 0.0, 0.0]), [0.0, 0.0, -1.0]);
        assert_eq!(r.to_body([0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]);
    }

    #[test]
    fn a_missing_component_reaches_only_what_needs_it() {
        let r = ImuRotation { yaw: PI, ..ImuRotation::IDENTITY };
        let b = r.to_body([1.0, 2.0, f64::NAN]);
        assert_eq!([b[0], b[1]], [-1.0, -2.0]);
        assert!(b[2].is_nan());
        // A small yaw mixes x and y, not z.
        let r = ImuRotation { yaw: 0.03, ..ImuRotation::IDENTITY };
        let b = r.to_body([1.0, 2.0, f64::NAN]);
        assert!(b[0].is_finite() && b[1].is_finite() && b[2].is_nan());
        let b = r.to_body([f64::NAN, 2.0, 3.0]);
        assert!(b[0].is_nan() && b[1].is_nan() && b[2] == 3.0);
    }

    #[test]
    fn the_identity_passes_every_value_through_bit_for_bit() {
        let v = [0.1234567890123, -0.0, f64::NAN];
        let b = ImuRotation::IDENTITY.to_body(v);
        assert_eq!(b[0].to_bits(), v[0].to_bits());
        assert_eq!(b[1].to_bits(), v[1].to_bits());
        assert!(b[2].is_nan());
    }

    #[test]
    fn the_matrix_is_a_rotation_and_the_two_ways_invert() {
        let r = ImuRotation { roll: 0.3, pitch: -0.7, yaw: 2.1 };
        let m = r.matrix();
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| m[k][i] * m[k][j]).sum();
                assert!((dot - f64::from(u8::from(i == j))).abs() < 1e-14, "{i} {j}: {dot}");
            }
        }
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        assert!((det - 1.0).abs() < 1e-14);
        let v = [1.5, -0.2, 9.7];
        assert!(close(r.to_body(r.to_imu(v)), v));
        assert!(close(r.to_imu(r.to_body(v)), v));
    }

    #[test]
    fn from_matrix_inverts_matrix() {
        for a in [
            [0.3, -0.7, 2.1],
            [-3.0, 1.2, -2.9],
            [0.0, 0.0, PI],
            [PI, 0.0, 0.0],
            [0.01, -0.02, 0.03],
        ] {
            let r = ImuRotation::from_array(a);
            let back = ImuRotation::from_matrix(&r.matrix());
            assert!(close(back.to_array(), a), "{a:?}: {back:?}");
        }
        // Pitched a quarter turn: the same matrix, whatever roll and yaw share it.
        let r = ImuRotation { roll: 0.4, pitch: FRAC_PI_2, yaw: 0.1 };
        let back = ImuRotation::from_matrix(&r.matrix());
        let (m, n) = (r.matrix(), back.matrix());
        assert!((0..3).all(|i| close(m[i], n[i])), "{back:?}");
    }

    #[test]
    fn the_order_is_yaw_then_pitch_then_roll() {
        // Against the three elementary rotations composed by hand.
        let (roll, pitch, yaw) = (0.4, 0.25, -1.1);
        let rot = |axis: usize, a: f64, v: [f64; 3]| -> [f64; 3] {
            let (s, c) = (a.sin(), a.cos());
            let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut o = v;
            o[i] = c * v[i] - s * v[j];
            o[j] = s * v[i] + c * v[j];
            o
        };
        let v = [0.3, -1.2, 2.0];
        let by_hand = rot(2, yaw, rot(1, pitch, rot(0, roll, v)));
        assert!(close(ImuRotation { roll, pitch, yaw }.to_body(v), by_hand));
    }

    #[test]
    fn angles_beyond_a_half_turn_or_not_finite_are_refused() {
        assert!(ImuRotation { roll: PI, pitch: -PI, yaw: 0.0 }.validate().is_ok());
        for bad in [3.2, -3.2, 90.0, f64::NAN, f64::INFINITY] {
            let e = ImuRotation { yaw: bad, ..ImuRotation::IDENTITY }.validate().unwrap_err();
            assert!(matches!(e, Error::InvalidParameter { name: "imu_rotation.yaw", .. }));
        }
    }
}
