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
    /// The torque sensor's drive gain [-] (the wheels see this times the measured torque).
    pub torque_gain_drive: f64,
    /// The brake gain [-].
    pub torque_gain_brake: f64,
    /// [-]
    pub torque_gain_drive_std: f64,
    /// [-]
    pub torque_gain_brake_std: f64,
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

/// Encodes a message as compact JSON, appending to `out`.
///
/// The output messages of `dekf replay` implement this by hand: the bytes are exactly those of
/// `serde_json::to_writer` for the same struct (fields in declaration order, floats in zmij's
/// shortest round-trip form as serde_json prints them, non-finite floats as `null`, integers by
/// itoa), without serde's per-field dispatch and key escaping. The tests below hold every
/// message type to `serde_json`'s bytes, so a field added to a struct and not here fails them.
pub trait EncodeJson {
    /// Appends the JSON text of `self` to `out`.
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()>;
}

impl EncodeJson for Value {
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        serde_json::to_writer(out, self)
    }
}

/// A float as serde_json writes it: `null` when not finite.
fn put_f64(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// A member name as [`Obj`] takes it: `"name":`.
macro_rules! key {
    ($name:literal) => {
        concat!("\"", $name, "\":")
    };
}

/// A JSON object being written: `{`, then `"key":value` pairs separated by commas, then `}`.
/// Keys are the struct's field names, plain ASCII identifiers that need no escaping.
struct Obj<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
}

impl<'a> Obj<'a> {
    fn new(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Self { out, first: true }
    }

    /// Starts a member: `k` is the quoted key with its colon, as [`key!`] writes it (one copy
    /// per member instead of three).
    fn key(&mut self, k: &str) -> &mut Vec<u8> {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.extend_from_slice(k.as_bytes());
        self.out
    }

    fn f64(&mut self, k: &str, v: f64) {
        put_f64(self.key(k), v);
    }

    fn f64s(&mut self, k: &str, v: &[f64]) {
        let out = self.key(k);
        out.push(b'[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            put_f64(out, *x);
        }
        out.push(b']');
    }

    fn u64(&mut self, k: &str, v: u64) {
        self.key(k).extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
    }

    fn u64s(&mut self, k: &str, v: &[u64]) {
        let out = self.key(k);
        out.push(b'[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.extend_from_slice(itoa::Buffer::new().format(*x).as_bytes());
        }
        out.push(b']');
    }

    fn bools(&mut self, k: &str, v: &[bool]) {
        let out = self.key(k);
        out.push(b'[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.extend_from_slice(if *x { b"true" } else { b"false" });
        }
        out.push(b']');
    }

    /// A string value through serde_json (escaping included): the values are short labels.
    fn str(&mut self, k: &str, v: &str) -> serde_json::Result<()> {
        serde_json::to_writer(self.key(k), v)
    }

    fn strs(&mut self, k: &str, v: &[&str]) -> serde_json::Result<()> {
        serde_json::to_writer(self.key(k), v)
    }

    fn stamp(&mut self, k: &str, s: Stamp) {
        let out = self.key(k);
        out.extend_from_slice(b"{\"sec\":");
        out.extend_from_slice(itoa::Buffer::new().format(s.sec).as_bytes());
        out.extend_from_slice(b",\"nsec\":");
        out.extend_from_slice(itoa::Buffer::new().format(s.nsec).as_bytes());
        out.push(b'}');
    }

    fn end(self) {
        self.out.push(b'}');
    }
}

impl EncodeJson for StateMsg {
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        let mut o = Obj::new(out);
        o.stamp(key!("timestamp"), self.timestamp);
        for (k, v) in [
            (key!("vx"), self.vx),
            (key!("vy"), self.vy),
            (key!("yaw_rate"), self.yaw_rate),
            (key!("roll"), self.roll),
            (key!("roll_rate"), self.roll_rate),
            (key!("sideslip"), self.sideslip),
            (key!("ax"), self.ax),
            (key!("ay"), self.ay),
            (key!("ay_sensor"), self.ay_sensor),
            (key!("ax_sensor"), self.ax_sensor),
            (key!("pitch"), self.pitch),
            (key!("fz_fl"), self.fz_fl),
            (key!("fz_fr"), self.fz_fr),
            (key!("fz_rl"), self.fz_rl),
            (key!("fz_rr"), self.fz_rr),
            (key!("ltr"), self.ltr),
            (key!("slip_front"), self.slip_front),
            (key!("slip_rear"), self.slip_rear),
            (key!("ax_bias"), self.ax_bias),
            (key!("ay_bias"), self.ay_bias),
            (key!("vx_std"), self.vx_std),
            (key!("vy_std"), self.vy_std),
            (key!("yaw_rate_std"), self.yaw_rate_std),
            (key!("roll_std"), self.roll_std),
            (key!("roll_rate_std"), self.roll_rate_std),
            (key!("slip_front_std"), self.slip_front_std),
            (key!("slip_rear_std"), self.slip_rear_std),
            (key!("ax_bias_std"), self.ax_bias_std),
            (key!("ay_bias_std"), self.ay_bias_std),
        ] {
            o.f64(k, v);
        }
        o.f64s(key!("covariance"), &self.covariance);
        o.end();
        Ok(())
    }
}

impl EncodeJson for ParamsMsg {
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        let mut o = Obj::new(out);
        o.stamp(key!("timestamp"), self.timestamp);
        for (k, v) in [
            (key!("mass"), self.mass),
            (key!("b"), self.b),
            (key!("hs"), self.hs),
            (key!("iz"), self.iz),
            (key!("ix"), self.ix),
            (key!("mass_std"), self.mass_std),
            (key!("b_std"), self.b_std),
            (key!("hs_std"), self.hs_std),
            (key!("iz_std"), self.iz_std),
            (key!("ix_std"), self.ix_std),
            (key!("torque_gain_drive"), self.torque_gain_drive),
            (key!("torque_gain_brake"), self.torque_gain_brake),
            (key!("torque_gain_drive_std"), self.torque_gain_drive_std),
            (key!("torque_gain_brake_std"), self.torque_gain_brake_std),
        ] {
            o.f64(k, v);
        }
        o.f64s(key!("covariance"), &self.covariance);
        o.bools(key!("updated"), &self.updated);
        o.end();
        Ok(())
    }
}

impl EncodeJson for InnovationMsg {
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        let mut o = Obj::new(out);
        o.stamp(key!("timestamp"), self.timestamp);
        o.f64s(key!("residual"), &self.residual);
        o.f64s(key!("residual_std"), &self.residual_std);
        o.f64s(key!("nis_each"), &self.nis_each);
        o.f64(key!("nis"), self.nis);
        o.u64(key!("used"), self.used as u64);
        o.strs(key!("decisions"), &self.decisions)?;
        o.end();
        Ok(())
    }
}

impl EncodeJson for StatusMsg {
    fn encode_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        let mut o = Obj::new(out);
        o.stamp(key!("timestamp"), self.timestamp);
        o.u64(key!("step"), self.step);
        o.str(key!("param_filter"), self.param_filter)?;
        o.u64s(key!("used"), &self.used);
        o.u64s(key!("missing"), &self.missing);
        o.u64s(key!("rejected"), &self.rejected);
        o.u64(key!("failed_steps"), self.failed_steps);
        o.u64(key!("state_resets"), self.state_resets);
        o.end();
        Ok(())
    }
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
                ("torque_gain_drive", num("-, the wheels see this times a measured driving torque")),
                ("torque_gain_brake", num("-, the wheels see this times a measured braking torque")),
                ("torque_gain_drive_std", num("-")),
                ("torque_gain_brake_std", num("-")),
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

    /// Floats that exercise the formatter: shortest forms, exponents, subnormals, signed
    /// zero, integers, and the non-finite values serde_json writes as `null`.
    const AWKWARD: [f64; 16] = [
        0.1,
        -0.0,
        0.0,
        3.0,
        -1.5e-7,
        1e21,
        1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1234.5678901234567,
        -9.81,
        2.0 / 3.0,
    ];

    /// A deterministic sequence of awkward and pseudo-random floats.
    fn floats(seed: u64) -> impl FnMut() -> f64 {
        let mut k = seed;
        move || {
            k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            if k % 3 == 0 {
                AWKWARD[(k >> 33) as usize % AWKWARD.len()]
            } else {
                // Random bits: every exponent, finite or not.
                f64::from_bits(k ^ (k >> 29))
            }
        }
    }

    fn same_as_serde<T: EncodeJson + Serialize>(m: &T) {
        let mut ours = b"prefix".to_vec();
        m.encode_json(&mut ours).unwrap();
        let theirs = serde_json::to_vec(m).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&ours[6..]),
            String::from_utf8_lossy(&theirs),
            "hand-written encoder differs from serde_json"
        );
    }

    #[test]
    fn output_encoders_write_serde_json_bytes() {
        let decisions = ["used", "missing", "rejected"];
        let filters = ["active", "frozen", "converged"];
        for (n, seed) in (0..300u64).enumerate() {
            let mut f = floats(seed);
            let stamp =
                Stamp { sec: (seed * 7919) as i64, nsec: (seed * 104_729 % 1_000_000_000) as u32 };
            let big = |s: u64| s.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (s % 64);
            same_as_serde(&StateMsg {
                timestamp: stamp,
                vx: f(),
                vy: f(),
                yaw_rate: f(),
                roll: f(),
                roll_rate: f(),
                sideslip: f(),
                ax: f(),
                ay: f(),
                ay_sensor: f(),
                ax_sensor: f(),
                pitch: f(),
                fz_fl: f(),
                fz_fr: f(),
                fz_rl: f(),
                fz_rr: f(),
                ltr: f(),
                slip_front: f(),
                slip_rear: f(),
                ax_bias: f(),
                ay_bias: f(),
                vx_std: f(),
                vy_std: f(),
                yaw_rate_std: f(),
                roll_std: f(),
                roll_rate_std: f(),
                slip_front_std: f(),
                slip_rear_std: f(),
                ax_bias_std: f(),
                ay_bias_std: f(),
                covariance: core::array::from_fn(|_| f()),
            });
            same_as_serde(&ParamsMsg {
                timestamp: stamp,
                mass: f(),
                b: f(),
                hs: f(),
                iz: f(),
                ix: f(),
                mass_std: f(),
                b_std: f(),
                hs_std: f(),
                iz_std: f(),
                ix_std: f(),
                torque_gain_drive: f(),
                torque_gain_brake: f(),
                torque_gain_drive_std: f(),
                torque_gain_brake_std: f(),
                covariance: core::array::from_fn(|_| f()),
                updated: core::array::from_fn(|i| (seed >> i) & 1 == 1),
            });
            same_as_serde(&InnovationMsg {
                timestamp: stamp,
                residual: core::array::from_fn(|_| f()),
                residual_std: core::array::from_fn(|_| f()),
                nis_each: core::array::from_fn(|_| f()),
                nis: f(),
                used: n % 5,
                decisions: core::array::from_fn(|i| decisions[(n + i) % 3]),
            });
            same_as_serde(&StatusMsg {
                timestamp: stamp,
                step: big(seed),
                param_filter: filters[n % 3],
                used: core::array::from_fn(|i| big(seed + i as u64)),
                missing: core::array::from_fn(|i| big(seed * 3 + i as u64)),
                rejected: core::array::from_fn(|i| big(seed * 5 + i as u64)),
                failed_steps: big(seed + 11),
                state_resets: seed,
            });
        }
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
