//! The JSON form of the log format: message types and their JSON Schemas.
//!
//! Input channels (`json` messages, `jsonschema` schemas), ISO 8855 body axes (x forward,
//! y left, z up), SI units, angles in rad:
//! - `dekf.Imu`: `{"timestamp":{"sec":i,"nsec":i},"ax":f,"ay":f,"roll_rate":f,"yaw_rate":f}`,
//!   specific force as an accelerometer reads it; a `null` component is missing;
//! - `dekf.WheelSpeeds`: `{"timestamp":..,"fl":f,"fr":f,"rl":f,"rr":f}` [rad/s, forward > 0];
//! - `dekf.Steering`: `{"timestamp":..,"steering_wheel_angle":f}` [rad at the steering wheel,
//!   left > 0];
//! - `dekf.WheelTorques` (optional): `{"timestamp":..,"fl":f,"fr":f,"rl":f,"rr":f}` [N m, the
//!   net torque that drive and brakes put on each wheel, positive driving forward: a brake's
//!   torque opposes the wheel's rolling, so it is negative when rolling forward]; a `null`
//!   wheel makes the message unusable (skipped and counted);
//! - `dekf.Truth` (simulated logs): `{"timestamp":..,"vx","vy","yaw_rate","roll","roll_rate",
//!   "sideslip","mass","b","hs","iz","ix"}`.
//!
//! Output channels: `dekf.State`, `dekf.Params`, `dekf.Innovation`, `dekf.Status` (below).

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Schema names of the input channels.
pub const IMU_SCHEMA: &str = "dekf.Imu";
/// Wheel speeds.
pub const WHEELS_SCHEMA: &str = "dekf.WheelSpeeds";
/// Steering.
pub const STEERING_SCHEMA: &str = "dekf.Steering";
/// Wheel torques (optional input).
pub const TORQUES_SCHEMA: &str = "dekf.WheelTorques";
/// Truth.
pub const TRUTH_SCHEMA: &str = "dekf.Truth";

/// A `{sec, nsec}` timestamp.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct Stamp {
    /// Whole seconds.
    pub sec: i64,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl Stamp {
    /// From nanoseconds since the epoch of the log.
    pub fn from_nanos(ns: u64) -> Self {
        let sec = i64::try_from(ns / 1_000_000_000).unwrap_or(i64::MAX);
        let nsec = u32::try_from(ns % 1_000_000_000).unwrap_or(0);
        Self { sec, nsec }
    }
    /// To nanoseconds; `None` when negative or out of range.
    pub fn to_nanos(self) -> Option<u64> {
        if self.nsec >= 1_000_000_000 {
            return None;
        }
        let s = u64::try_from(self.sec).ok()?;
        s.checked_mul(1_000_000_000)?.checked_add(u64::from(self.nsec))
    }
}

/// `dekf.Imu`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct ImuMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Longitudinal specific force [m/s^2].
    pub ax: Option<f64>,
    /// Lateral specific force [m/s^2].
    pub ay: Option<f64>,
    /// Roll rate [rad/s].
    pub roll_rate: Option<f64>,
    /// Yaw rate [rad/s].
    pub yaw_rate: Option<f64>,
}

/// `dekf.WheelSpeeds`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct WheelSpeedsMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Front left [rad/s].
    pub fl: f64,
    /// Front right [rad/s].
    pub fr: f64,
    /// Rear left [rad/s].
    pub rl: f64,
    /// Rear right [rad/s].
    pub rr: f64,
}

/// `dekf.WheelTorques`: the net drive and brake torque on each wheel (`None`: `null`, not
/// measured).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct WheelTorquesMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Front left [N m], positive driving forward.
    pub fl: Option<f64>,
    /// Front right [N m].
    pub fr: Option<f64>,
    /// Rear left [N m].
    pub rl: Option<f64>,
    /// Rear right [N m].
    pub rr: Option<f64>,
}

/// `dekf.Steering`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct SteeringMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Steering-wheel angle [rad], left positive.
    pub steering_wheel_angle: f64,
}

/// `dekf.Truth`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct TruthMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// [m/s]
    pub vx: f64,
    /// [m/s]
    pub vy: f64,
    /// [rad/s]
    pub yaw_rate: f64,
    /// [rad]
    pub roll: f64,
    /// [rad/s]
    pub roll_rate: f64,
    /// [rad]
    pub sideslip: f64,
    /// [kg]
    pub mass: f64,
    /// [m]
    pub b: f64,
    /// [m]
    pub hs: f64,
    /// [kg m^2]
    pub iz: f64,
    /// [kg m^2]
    pub ix: f64,
}

/// `dekf.State` (see [`schema`] for units).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StateMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// [m/s]
    pub vx: f64,
    /// [m/s]
    pub vy: f64,
    /// [rad/s]
    pub yaw_rate: f64,
    /// [rad]
    pub roll: f64,
    /// [rad/s]
    pub roll_rate: f64,
    /// [rad]
    pub sideslip: f64,
    /// CoG, without gravity [m/s^2]
    pub ax: f64,
    /// CoG, without gravity [m/s^2]
    pub ay: f64,
    /// As the accelerometer reads it [m/s^2]
    pub ay_sensor: f64,
    /// Longitudinal specific force as the accelerometer reads it (pitch gravity included)
    /// [m/s^2]
    pub ax_sensor: f64,
    /// Quasi-static pitch, positive nose down [rad]
    pub pitch: f64,
    /// [N]
    pub fz_fl: f64,
    /// [N]
    pub fz_fr: f64,
    /// [N]
    pub fz_rl: f64,
    /// [N]
    pub fz_rr: f64,
    /// [-]
    pub ltr: f64,
    /// Relaxed lateral slip `tan(alpha')` of the front tyres, the left wheel's ISO-W sign [-]
    /// (constant when the model's tyre relaxation is off).
    pub slip_front: f64,
    /// The same for the rear tyres [-].
    pub slip_rear: f64,
    /// Estimated bias of the accelerometer's `ax` [m/s^2] (the reading is `ax_sensor` plus
    /// it; 0 when the biases are not estimated).
    pub ax_bias: f64,
    /// Estimated bias of the accelerometer's `ay` [m/s^2].
    pub ay_bias: f64,
    /// [m/s]
    pub vx_std: f64,
    /// [m/s]
    pub vy_std: f64,
    /// [rad/s]
    pub yaw_rate_std: f64,
    /// [rad]
    pub roll_std: f64,
    /// [rad/s]
    pub roll_rate_std: f64,
    /// [-]
    pub slip_front_std: f64,
    /// [-]
    pub slip_rear_std: f64,
    /// [m/s^2]
    pub ax_bias_std: f64,
    /// [m/s^2]
    pub ay_bias_std: f64,
    /// The rigid-body states' covariance (`vx, vy, yaw_rate, roll, roll_rate`, the channel
    /// metadata's order), 5 x 5 row-major.
    pub covariance: [f64; 25],
}

/// `dekf.Params`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ParamsMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// [kg]
    pub mass: f64,
    /// [m]
    pub b: f64,
    /// [m]
    pub hs: f64,
    /// [kg m^2]
    pub iz: f64,
    /// [kg m^2]
    pub ix: f64,
    /// [kg]
    pub mass_std: f64,
    /// [m]
    pub b_std: f64,
    /// [m]
    pub hs_std: f64,
    /// [kg m^2]
    pub iz_std: f64,
    /// [kg m^2]
    pub ix_std: f64,
    /// 5 x 5 row-major.
    pub covariance: [f64; 25],
    /// Per parameter: updated this step.
    pub updated: [bool; 5],
}

/// `dekf.Innovation`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct InnovationMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// `y - h(x-)` per measurement.
    pub residual: [f64; 4],
    /// Square root of the innovation variance.
    pub residual_std: [f64; 4],
    /// `e_i^2 / S_ii`.
    pub nis_each: [f64; 4],
    /// Joint NIS.
    pub nis: f64,
    /// Fused components.
    pub used: usize,
    /// `used` / `missing` / `rejected` per measurement.
    pub decisions: [&'static str; 4],
}

/// `dekf.Status`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StatusMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Filter steps so far.
    pub step: u64,
    /// `active` / `frozen` / `converged`.
    pub param_filter: &'static str,
    /// Fused samples per measurement.
    pub used: [u64; 4],
    /// Missing samples per measurement.
    pub missing: [u64; 4],
    /// Gated-out samples per measurement.
    pub rejected: [u64; 4],
    /// Failed filter steps.
    pub failed_steps: u64,
    /// State-filter restarts.
    pub state_resets: u64,
}

/// A JSON Schema (draft 2020-12) of an object with the given fields.
fn object(title: &str, description: &str, fields: &[(&str, Value)]) -> Value {
    let mut props = serde_json::Map::new();
    props.insert(
        "timestamp".into(),
        json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
               "required": ["sec", "nsec"]}),
    );
    for (k, v) in fields {
        props.insert((*k).into(), v.clone());
    }
    let required: Vec<&str> =
        std::iter::once("timestamp").chain(fields.iter().map(|(k, _)| *k)).collect();
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "description": description,
        "type": "object",
        "properties": props,
        "required": required,
    })
}

fn num(unit: &str) -> Value {
    json!({"type": "number", "description": unit})
}

fn num_or_null(unit: &str) -> Value {
    json!({"type": ["number", "null"], "description": unit})
}

fn array(n: usize, unit: &str) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n, "description": unit})
}

/// The schema text of a named input or output message.
pub fn schema(name: &str) -> Option<Value> {
    Some(match name {
        IMU_SCHEMA => object(
            IMU_SCHEMA,
            "IMU at the CoG, ISO 8855 body axes, specific force as read",
            &[
                ("ax", num_or_null("m/s^2")),
                ("ay", num_or_null("m/s^2")),
                ("roll_rate", num_or_null("rad/s")),
                ("yaw_rate", num_or_null("rad/s")),
            ],
        ),
        WHEELS_SCHEMA => object(
            WHEELS_SCHEMA,
            "wheel angular speeds, rad/s, positive rolling forward",
            &[("fl", num("rad/s")), ("fr", num("rad/s")), ("rl", num("rad/s")), ("rr", num("rad/s"))],
        ),
        TORQUES_SCHEMA => object(
            TORQUES_SCHEMA,
            "net drive and brake torque on each wheel, N m, positive driving forward",
            &[
                ("fl", num_or_null("N m")),
                ("fr", num_or_null("N m")),
                ("rl", num_or_null("N m")),
                ("rr", num_or_null("N m")),
            ],
        ),
        STEERING_SCHEMA => object(
            STEERING_SCHEMA,
            "steering-wheel angle, rad, positive to the left",
            &[("steering_wheel_angle", num("rad"))],
        ),
        TRUTH_SCHEMA => object(
            TRUTH_SCHEMA,
            "ground truth of a simulated log, ISO 8855, SI",
            &[
                ("vx", num("m/s")),
                ("vy", num("m/s")),
                ("yaw_rate", num("rad/s")),
                ("roll", num("rad")),
                ("roll_rate", num("rad/s")),
                ("sideslip", num("rad")),
                ("mass", num("kg")),
                ("b", num("m")),
                ("hs", num("m")),
                ("iz", num("kg m^2")),
                ("ix", num("kg m^2")),
            ],
        ),
        STATE_SCHEMA => object(
            STATE_SCHEMA,
            "dekf state estimate, ISO 8855, SI; covariance row-major in the order of the channel metadata",
            &[
                ("vx", num("m/s")),
                ("vy", num("m/s")),
                ("yaw_rate", num("rad/s")),
                ("roll", num("rad")),
                ("roll_rate", num("rad/s")),
                ("sideslip", num("rad")),
                ("ax", num("m/s^2, CoG, without gravity")),
                ("ay", num("m/s^2, CoG, without gravity")),
                ("ay_sensor", num("m/s^2, lateral specific force as the accelerometer reads it")),
                ("ax_sensor", num("m/s^2, longitudinal specific force as the accelerometer reads it")),
                ("pitch", num("rad, quasi-static pitch, positive nose down")),
                ("fz_fl", num("N")),
                ("fz_fr", num("N")),
                ("fz_rl", num("N")),
                ("fz_rr", num("N")),
                ("ltr", num("-, positive when the left wheels carry more")),
                ("slip_front", num("-, relaxed lateral slip tan(alpha') of the front tyres, left wheel's ISO-W sign")),
                ("slip_rear", num("-, relaxed lateral slip tan(alpha') of the rear tyres, left wheel's ISO-W sign")),
                ("ax_bias", num("m/s^2, estimated accelerometer bias: the ax reading is ax_sensor + ax_bias")),
                ("ay_bias", num("m/s^2, estimated accelerometer bias: the ay reading is ay_sensor + ay_bias")),
                ("vx_std", num("m/s")),
                ("vy_std", num("m/s")),
                ("yaw_rate_std", num("rad/s")),
                ("roll_std", num("rad")),
                ("roll_rate_std", num("rad/s")),
                ("slip_front_std", num("-")),
                ("slip_rear_std", num("-")),
                ("ax_bias_std", num("m/s^2")),
                ("ay_bias_std", num("m/s^2")),
                ("covariance", array(25, "5x5 row-major")),
            ],
        ),
        PARAMS_SCHEMA => object(
            PARAMS_SCHEMA,
            "dekf parameter estimate, SI; covariance row-major in the order of the channel metadata",
            &[
                ("mass", num("kg")),
                ("b", num("m, CoG behind the front axle")),
                ("hs", num("m, CoG above the axle plane")),
                ("iz", num("kg m^2, yaw inertia about the CoG")),
                ("ix", num("kg m^2, roll inertia about the CoG")),
                ("mass_std", num("kg")),
                ("b_std", num("m")),
                ("hs_std", num("m")),
                ("iz_std", num("kg m^2")),
                ("ix_std", num("kg m^2")),
                ("covariance", array(25, "5x5 row-major")),
                ("updated", json!({"type": "array", "items": {"type": "boolean"}, "description": "per parameter, updated this step"})),
            ],
        ),
        INNOVATION_SCHEMA => object(
            INNOVATION_SCHEMA,
            "dekf innovations y - h(x-) per measurement (order: channel metadata), NIS and gate decisions",
            &[
                ("residual", array(4, "yaw_rate rad/s, ay m/s^2, roll_rate rad/s, ax m/s^2")),
                ("residual_std", array(4, "sqrt of the innovation variance")),
                ("nis_each", array(4, "e_i^2 / S_ii")),
                ("nis", num("joint NIS of the fused components")),
                ("used", json!({"type": "integer"})),
                ("decisions", json!({"type": "array", "items": {"type": "string", "enum": ["used", "missing", "rejected"]}})),
            ],
        ),
        STATUS_SCHEMA => object(
            STATUS_SCHEMA,
            "dekf flags and counters",
            &[
                ("step", json!({"type": "integer"})),
                ("param_filter", json!({"type": "string", "enum": ["active", "frozen", "converged"]})),
                ("used", array(4, "fused samples per measurement")),
                ("missing", array(4, "missing samples per measurement")),
                ("rejected", array(4, "gated-out samples per measurement")),
                ("failed_steps", json!({"type": "integer"})),
                ("state_resets", json!({"type": "integer"})),
            ],
        ),
        _ => return None,
    })
}

/// Output schema names.
pub const STATE_SCHEMA: &str = "dekf.State";
/// Parameters.
pub const PARAMS_SCHEMA: &str = "dekf.Params";
/// Innovations.
pub const INNOVATION_SCHEMA: &str = "dekf.Innovation";
/// Status.
pub const STATUS_SCHEMA: &str = "dekf.Status";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_trip_and_reject_bad_values() {
        for ns in [0, 1, 999_999_999, 1_000_000_000, 1_700_000_000_123_456_789] {
            assert_eq!(Stamp::from_nanos(ns).to_nanos(), Some(ns));
        }
        assert_eq!(Stamp { sec: -1, nsec: 0 }.to_nanos(), None);
        assert_eq!(Stamp { sec: 1, nsec: 1_000_000_000 }.to_nanos(), None);
    }

    #[test]
    fn every_schema_is_an_object_schema_listing_its_fields() {
        for name in [
            IMU_SCHEMA,
            WHEELS_SCHEMA,
            STEERING_SCHEMA,
            TORQUES_SCHEMA,
            TRUTH_SCHEMA,
            STATE_SCHEMA,
            PARAMS_SCHEMA,
            INNOVATION_SCHEMA,
            STATUS_SCHEMA,
        ] {
            let s = schema(name).unwrap();
            assert_eq!(s["type"], "object");
            assert_eq!(s["title"], name);
            assert!(s["required"].as_array().unwrap().iter().any(|v| v == "timestamp"));
        }
        assert!(schema("nope").is_none());
    }

    #[test]
    fn imu_null_component_reads_as_missing() {
        let m: ImuMsg = serde_json::from_str(
            r#"{"timestamp":{"sec":1,"nsec":5},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
        )
        .unwrap();
        assert_eq!(m.ay, None);
        assert_eq!(m.ax, Some(0.1));
    }
}
