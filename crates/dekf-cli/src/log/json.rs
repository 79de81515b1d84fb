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
//! - `dekf.Road` (optional): `{"timestamp":..,"grade":f,"bank":f,"bank_rate":f}`, the road
//!   under the vehicle along its heading [rad, rad, rad/s]: grade positive uphill, bank
//!   positive right side down (as the body's roll), `bank_rate` the bank's rate as the vehicle
//!   drives through it (`null` or absent: from the banks of successive messages); from a
//!   map or a surveyed track (`dekf_core::vehicle::road`). A `null` angle makes the message
//!   unusable (skipped and counted);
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
/// The road's grade and bank (optional input).
pub const ROAD_SCHEMA: &str = "dekf.Road";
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
    /// Specific force along the IMU's z axis [m/s^2] (optional: needed only when `[vehicle]
    /// imu_rotation` turns the IMU's axes away from the body's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub az: Option<f64>,
    /// Rate about the IMU's y axis [rad/s] (optional, likewise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_rate: Option<f64>,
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

/// `dekf.Road`: the road under the vehicle (module docs for the signs; `None`: `null` or
/// absent).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct RoadMsg {
    /// Sample time.
    pub timestamp: Stamp,
    /// Grade [rad], positive uphill.
    pub grade: Option<f64>,
    /// Bank [rad], positive right side down.
    pub bank: Option<f64>,
    /// The bank's rate [rad/s]; `None`: from successive messages' banks.
    #[serde(default)]
    pub bank_rate: Option<f64>,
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
    /// The front axle's share of the roll stiffness and damping [-] (estimated unless
    /// `[filter] roll_share = false`; then the configuration's value).
    pub front_roll_share: f64,
    /// [-] (0 when not estimated).
    pub front_roll_share_std: f64,
    /// The wheels' rolling-radius scale [-]: they roll at this times the tyre's radius
    /// (estimated when `[filter] rolling_radius_scale = true`; else 1).
    pub rolling_radius_scale: f64,
    /// [-] (0 when not estimated).
    pub rolling_radius_scale_std: f64,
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
    /// Filter steps so far whose model took the road from the road topic (`dekf.Road`);
    /// the others took a level road.
    pub road_steps: u64,
}

/// How the output encoders write floats.
///
/// - [`Precision::Compact`] (the default of `dekf replay`): a finite float whose magnitude is in
///   f32's normal range (`1.1754944e-38 ..= 3.4028235e38`) is written rounded to 8 significant
///   decimal digits, trailing zeros dropped (`0.1`, `2200.0`, `-0.0012345678`,
///   `1.2345679e-7`): relative error at most 5e-8 (half a unit in the 8th digit), the same order
///   as f32's rounding and far below the uncertainty of any estimate the replay writes. About
///   half the characters of the f64 form per float; measured on the one-hour simulated log
///   (`benches`): output 397.7 MB -> 289.8 MB, and 11.6 % fewer instructions for a whole replay
///   (callgrind, 120 s log: the writer thread's zstd has less to compress). Zero is `0.0` /
///   `-0.0`; a float outside that range keeps the f64 form below; non-finite is `null`.
///   (The shortest decimal that round-trips through f32, zmij's f32 form, was measured and not
///   taken: that decimal and the f32 are each up to half an f32 ulp away, so its error reaches
///   2^-23 = 1.2e-7, and 4.6 % of random values exceed 6e-8.)
/// - [`Precision::Full`] (`dekf replay --full-precision`): every finite float in zmij's shortest
///   f64 round-trip form, exactly as serde_json writes it (parses back to the same f64).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// 8 significant digits in f32's normal range (relative error <= 5e-8), f64 form outside.
    #[default]
    Compact,
    /// The f64 shortest round-trip form (serde_json's bytes).
    Full,
}

impl Precision {
    /// The largest relative error of a written finite float.
    pub fn max_rel_error(self) -> f64 {
        match self {
            Precision::Compact => COMPACT_MAX_REL_ERROR,
            Precision::Full => 0.0,
        }
    }

    /// A one-line description for the output's metadata.
    pub fn describe(self) -> &'static str {
        match self {
            Precision::Compact => {
                "compact: floats in f32's normal range rounded to 8 significant digits \
                 (relative error <= 5e-8), others in the shortest f64 round-trip form"
            }
            Precision::Full => "full: every float in the shortest f64 round-trip form",
        }
    }
}

/// The bound of [`Precision::Compact`]: half a unit in the 8th significant digit, plus the
/// scaling's own rounding (a few f64 ulps).
pub const COMPACT_MAX_REL_ERROR: f64 = 5e-8 + 1e-15;

/// Encodes a message as compact JSON, appending to `out`.
///
/// The output messages of `dekf replay` implement this by hand. With [`Precision::Full`] the
/// bytes are exactly those of `serde_json::to_writer` for the same struct (fields in declaration
/// order, floats in zmij's shortest round-trip form as serde_json prints them, non-finite floats
/// as `null`, integers by itoa), without serde's per-field dispatch and key escaping. The tests
/// below hold every message type to `serde_json`'s bytes, so a field added to a struct and not
/// here fails them. With [`Precision::Compact`] the same text except the floats (see
/// [`Precision`]).
pub trait EncodeJson {
    /// Appends the JSON text of `self` to `out`, its floats written as `precision` says.
    fn encode_json(&self, out: &mut Vec<u8>, precision: Precision) -> serde_json::Result<()>;
}

impl EncodeJson for Value {
    /// Through serde_json: the floats are always in the full form.
    fn encode_json(&self, out: &mut Vec<u8>, _precision: Precision) -> serde_json::Result<()> {
        serde_json::to_writer(out, self)
    }
}

/// A float as serde_json writes it: `null` when not finite.
fn put_f64_full(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// A float in `precision`'s form. The full form's zmij call is inlined into the caller, as in
/// serde_json; the compact form is one call.
#[inline(always)]
fn put_f64(out: &mut Vec<u8>, v: f64, precision: Precision) {
    match precision {
        Precision::Full => put_f64_full(out, v),
        Precision::Compact => put_f64_compact(out, v),
    }
}

/// `10^k` for `k` in `POW10_MIN..=POW10_MAX`, each the f64 nearest to it: the scales of
/// [`put_f64_compact`], whose `7 - e` spans this range for f32's normal magnitudes.
const POW10_MIN: i32 = -32;
const POW10_MAX: i32 = 46;
#[rustfmt::skip]
static POW10: [f64; (POW10_MAX - POW10_MIN + 1) as usize] = [
    1e-32, 1e-31, 1e-30, 1e-29, 1e-28, 1e-27, 1e-26, 1e-25, 1e-24, 1e-23, 1e-22, 1e-21, 1e-20,
    1e-19, 1e-18, 1e-17, 1e-16, 1e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6,
    1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26,
    1e27, 1e28, 1e29, 1e30, 1e31, 1e32, 1e33, 1e34, 1e35, 1e36, 1e37, 1e38, 1e39, 1e40, 1e41,
    1e42, 1e43, 1e44, 1e45, 1e46,
];

/// `a * 10^k`, `k` in the table's range.
#[inline]
fn scaled(a: f64, k: i32) -> f64 {
    a * POW10[(k - POW10_MIN) as usize]
}

/// The two-digit strings `00` to `99`.
static PAIRS: &[u8; 200] = b"\
    0001020304050607080910111213141516171819\
    2021222324252627282930313233343536373839\
    4041424344454647484950515253545556575859\
    6061626364656667686970717273747576777879\
    8081828384858687888990919293949596979899";

/// [`Precision::Compact`]'s form of `v`: with `|v|` in f32's normal range, rounded to 8
/// significant digits, trailing zeros dropped, as a plain decimal for decimal exponents -3 to 7
/// (`0.0012345678`, `2200.0`, `12345678.0`), `d.ddde[-]x` otherwise (`1.2345678e-4`, `1e8`,
/// `3.4028235e38`; below 1e-3 it is the shorter form): a JSON number either way. Zero is `0.0`
/// or `-0.0`, other values the full form.
#[inline(never)]
// The casts: `m + 0.5` is in [1e7, 1e8] (clamped as well), the exponent's magnitude below 100.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn put_f64_compact(out: &mut Vec<u8>, v: f64) {
    let a = v.abs();
    if a == 0.0 {
        // zmij's bytes, without its call (zeros are common in the covariances); one fixed-size
        // copy, then cut (a copy of either length is a memcpy call).
        let start = out.len();
        let neg = v.is_sign_negative();
        out.extend_from_slice(if neg { b"-0.0" } else { b"0.00" });
        out.truncate(start + 3 + usize::from(neg));
        return;
    }
    if !(f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX)).contains(&a) {
        return put_f64_full(out, v);
    }
    // The decimal exponent of the leading digit: floor(e2 log10 2) is it or one less.
    let e2 = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut e = (e2 * 1233) >> 12;
    let mut m = scaled(a, 7 - e);
    if m >= 99_999_999.5 {
        e += 1;
        m = scaled(a, 7 - e);
    }
    // In [1e7, 1e8): 8 digits (the clamp takes a scale's last-bit error at a power of ten).
    // (`m + 0.5` truncated: f64::round is a libm call without SSE4.1.)
    let d = ((m + 0.5) as u32).clamp(10_000_000, 99_999_999);
    // The 8 digits as one little-endian word, in a register: pairs from the table.
    let (hi, lo) = ((d / 10_000) as usize, (d % 10_000) as usize);
    let pair = |p: usize| u64::from(u16::from_le_bytes([PAIRS[2 * p], PAIRS[2 * p + 1]]));
    let word = pair(hi / 100) | pair(hi % 100) << 16 | pair(lo / 100) << 32 | pair(lo % 100) << 48;
    let digits = word.to_le_bytes();
    // Significant digits: 8 less the trailing zeros (the leading digit is not 0).
    let n = 8 - ((word ^ 0x3030_3030_3030_3030).leading_zeros() / 8) as usize;
    // The text is written straight into `out`, 32 bytes made room for and cut to length after,
    // with fixed-size stores only: a variable-length copy is a memcpy call, and a stack buffer
    // written piecewise and then copied whole stalls on store forwarding.
    let start = out.len();
    out.extend_from_slice(&[b'0'; 32]);
    let buf = &mut out[start..];
    let mut len = 0;
    if v < 0.0 {
        buf[0] = b'-';
        len = 1;
    }
    if (-3..0).contains(&e) {
        // 0.[00]ddddd
        buf[len + 1] = b'.';
        len += 1 + (-e) as usize;
        buf[len..len + 8].copy_from_slice(&digits);
        len += n;
    } else if (0..8).contains(&e) {
        let int = (e + 1) as usize;
        buf[len..len + 8].copy_from_slice(&digits);
        if n <= int {
            // ddd[000].0: the digits past n are zeros.
            len += int;
            buf[len..len + 2].copy_from_slice(b".0");
            len += 2;
        } else {
            // dd.ddd: the fraction digits one place to the right, for the point (`int` is 1 to
            // 7 here; the zero bytes shifted in lie past the end).
            buf[len + int + 1..len + int + 9].copy_from_slice(&(word >> (8 * int)).to_le_bytes());
            buf[len + int] = b'.';
            len += n + 1;
        }
    } else {
        // d[.ddd]e[-]x
        buf[len + 1..len + 9].copy_from_slice(&digits);
        buf[len] = digits[0];
        buf[len + 1] = b'.';
        len += if n > 1 { n + 1 } else { 1 };
        buf[len] = b'e';
        len += 1;
        buf[len] = b'-';
        len += usize::from(e < 0);
        let x = e.unsigned_abs() as usize;
        if x >= 10 {
            buf[len..len + 2].copy_from_slice(&PAIRS[2 * x..2 * x + 2]);
            len += 2;
        } else {
            buf[len] = b'0' + x as u8;
            len += 1;
        }
    }
    out.truncate(start + len);
}

/// A member name as [`Obj`] takes it: `"name":`.
macro_rules! key {
    ($name:literal) => {
        concat!("\"", $name, "\":")
    };
}

/// `o.f64(key!("f"), self.f)` for each field `f`: one call per member with its key a
/// constant (copied inline; a loop over the keys copies them with memcpy calls).
macro_rules! scalars {
    ($o:ident, $s:ident, $($f:ident),* $(,)?) => {
        $( $o.f64(concat!("\"", stringify!($f), "\":"), $s.$f); )*
    };
}

/// A JSON object being written: `{`, then `"key":value` pairs separated by commas, then `}`.
/// Keys are the struct's field names, plain ASCII identifiers that need no escaping.
struct Obj<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
    precision: Precision,
}

impl<'a> Obj<'a> {
    fn new(out: &'a mut Vec<u8>, precision: Precision) -> Self {
        out.push(b'{');
        Self { out, first: true, precision }
    }

    /// Starts a member: `k` is the quoted key with its colon, as [`key!`] writes it (one copy
    /// per member instead of three).
    #[inline(always)]
    fn key(&mut self, k: &str) -> &mut Vec<u8> {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.extend_from_slice(k.as_bytes());
        self.out
    }

    #[inline(always)]
    fn f64(&mut self, k: &str, v: f64) {
        let p = self.precision;
        put_f64(self.key(k), v, p);
    }

    fn f64s(&mut self, k: &str, v: &[f64]) {
        let p = self.precision;
        let out = self.key(k);
        out.push(b'[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            put_f64(out, *x, p);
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
    fn encode_json(&self, out: &mut Vec<u8>, precision: Precision) -> serde_json::Result<()> {
        let mut o = Obj::new(out, precision);
        o.stamp(key!("timestamp"), self.timestamp);
        scalars!(
            o,
            self,
            vx,
            vy,
            yaw_rate,
            roll,
            roll_rate,
            sideslip,
            ax,
            ay,
            ay_sensor,
            ax_sensor,
            pitch,
            fz_fl,
            fz_fr,
            fz_rl,
            fz_rr,
            ltr,
            slip_front,
            slip_rear,
            ax_bias,
            ay_bias,
            vx_std,
            vy_std,
            yaw_rate_std,
            roll_std,
            roll_rate_std,
            slip_front_std,
            slip_rear_std,
            ax_bias_std,
            ay_bias_std
        );
        o.f64s(key!("covariance"), &self.covariance);
        o.end();
        Ok(())
    }
}

impl EncodeJson for ParamsMsg {
    fn encode_json(&self, out: &mut Vec<u8>, precision: Precision) -> serde_json::Result<()> {
        let mut o = Obj::new(out, precision);
        o.stamp(key!("timestamp"), self.timestamp);
        scalars!(
            o,
            self,
            mass,
            b,
            hs,
            iz,
            ix,
            mass_std,
            b_std,
            hs_std,
            iz_std,
            ix_std,
            torque_gain_drive,
            torque_gain_brake,
            torque_gain_drive_std,
            torque_gain_brake_std,
            front_roll_share,
            front_roll_share_std,
            rolling_radius_scale,
            rolling_radius_scale_std
        );
        o.f64s(key!("covariance"), &self.covariance);
        o.bools(key!("updated"), &self.updated);
        o.end();
        Ok(())
    }
}

impl EncodeJson for InnovationMsg {
    fn encode_json(&self, out: &mut Vec<u8>, precision: Precision) -> serde_json::Result<()> {
        let mut o = Obj::new(out, precision);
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
    fn encode_json(&self, out: &mut Vec<u8>, precision: Precision) -> serde_json::Result<()> {
        let mut o = Obj::new(out, precision);
        o.stamp(key!("timestamp"), self.timestamp);
        o.u64(key!("step"), self.step);
        o.str(key!("param_filter"), self.param_filter)?;
        o.u64s(key!("used"), &self.used);
        o.u64s(key!("missing"), &self.missing);
        o.u64s(key!("rejected"), &self.rejected);
        o.u64(key!("failed_steps"), self.failed_steps);
        o.u64(key!("state_resets"), self.state_resets);
        o.u64(key!("road_steps"), self.road_steps);
        o.end();
        Ok(())
    }
}

/// A JSON Schema (draft 2020-12) of an object with the given fields.
fn object(title: &str, description: &str, fields: &[(&str, Value)]) -> Value {
    object_with_optional(title, description, fields, &[])
}

/// [`object`] with the `optional` fields listed but not required.
fn object_with_optional(
    title: &str,
    description: &str,
    fields: &[(&str, Value)],
    optional: &[(&str, Value)],
) -> Value {
    let mut props = serde_json::Map::new();
    props.insert(
        "timestamp".into(),
        json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
               "required": ["sec", "nsec"]}),
    );
    for (k, v) in fields.iter().chain(optional) {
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
        IMU_SCHEMA => object_with_optional(
            IMU_SCHEMA,
            "IMU at the CoG (or at [vehicle] imu_position), in its own axes: ISO 8855 body axes \
             unless [vehicle] imu_rotation turns them; specific force as read",
            &[
                ("ax", num_or_null("m/s^2")),
                ("ay", num_or_null("m/s^2")),
                ("roll_rate", num_or_null("rad/s")),
                ("yaw_rate", num_or_null("rad/s")),
            ],
            &[("az", num_or_null("m/s^2")), ("pitch_rate", num_or_null("rad/s"))],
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
        ROAD_SCHEMA => object_with_optional(
            ROAD_SCHEMA,
            "the road under the vehicle along its heading (a map's or a surveyed track's): grade \
             positive uphill, bank positive right side down; bank_rate null or absent: from \
             successive messages",
            &[("grade", num_or_null("rad")), ("bank", num_or_null("rad"))],
            &[("bank_rate", num_or_null("rad/s"))],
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
                ("covariance", array(25, "5x5 row-major; the state filter's covariance plus the parameters' share S Pp S^T (not with --freeze-params), as the *_std")),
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
                ("front_roll_share", num("-, front axle's share of the roll stiffness and damping")),
                ("front_roll_share_std", num("-, 0 when not estimated")),
                ("rolling_radius_scale", num("-, the wheels roll at this times the tyre's rolling radius")),
                ("rolling_radius_scale_std", num("-, 0 when not estimated")),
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
                ("road_steps", json!({"type": "integer", "description": "steps whose model took the road from the road topic (dekf.Road); the others a level road"})),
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
            ROAD_SCHEMA,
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
        compact_matches_serde(m);
        let mut ours = b"prefix".to_vec();
        m.encode_json(&mut ours, Precision::Full).unwrap();
        let theirs = serde_json::to_vec(m).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&ours[6..]),
            String::from_utf8_lossy(&theirs),
            "hand-written encoder differs from serde_json"
        );
    }

    /// The compact form of `m`: valid JSON with serde_json's structure, every number within
    /// [`COMPACT_MAX_REL_ERROR`] of serde_json's (the same text outside f32's normal range),
    /// `null` where serde_json writes `null`.
    fn compact_matches_serde<T: EncodeJson + Serialize>(m: &T) {
        let mut ours = b"prefix".to_vec();
        m.encode_json(&mut ours, Precision::Compact).unwrap();
        let text = std::str::from_utf8(&ours[6..]).unwrap();
        let got: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"));
        let want = serde_json::to_value(m).unwrap();
        fn same(got: &Value, want: &Value, path: &str) {
            match (got, want) {
                (Value::Object(g), Value::Object(w)) => {
                    assert_eq!(
                        g.keys().collect::<Vec<_>>(),
                        w.keys().collect::<Vec<_>>(),
                        "{path}"
                    );
                    for (k, v) in w {
                        same(&g[k], v, &format!("{path}.{k}"));
                    }
                }
                (Value::Array(g), Value::Array(w)) => {
                    assert_eq!(g.len(), w.len(), "{path}");
                    for (i, (a, b)) in g.iter().zip(w).enumerate() {
                        same(a, b, &format!("{path}[{i}]"));
                    }
                }
                (Value::Number(g), Value::Number(w)) if w.is_f64() => {
                    let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
                    assert!(
                        (g - w).abs() <= COMPACT_MAX_REL_ERROR * w.abs(),
                        "{path}: {g:e} for {w:e}"
                    );
                }
                _ => assert_eq!(got, want, "{path}"),
            }
        }
        same(&got, &want, "");
    }

    fn compact(v: f64) -> String {
        let mut out = Vec::new();
        put_f64(&mut out, v, Precision::Compact);
        String::from_utf8(out).unwrap()
    }

    fn full(v: f64) -> String {
        let mut out = Vec::new();
        put_f64(&mut out, v, Precision::Full);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn compact_floats_parse_back_within_the_bound() {
        // Hand-picked forms.
        for (v, want) in [
            (0.1, "0.1"),
            (-0.0, "-0.0"),
            (0.0, "0.0"),
            (3.0, "3.0"),
            (2200.0, "2200.0"),
            (-9.81, "-9.81"),
            (2.0 / 3.0, "0.66666667"),
            (0.1 + 0.2, "0.3"),
            (1234.5678901234567, "1234.5679"),
            (12345678.9, "12345679.0"),
            (99999999.0, "99999999.0"),
            (99999999.7, "1e8"),
            (123456789.0, "1.2345679e8"),
            (1e21, "1e21"),
            (0.000123, "1.23e-4"),
            (0.00012345678, "1.2345678e-4"),
            (-0.0012345678, "-0.0012345678"),
            (0.001, "0.001"),
            (0.0001, "1e-4"),
            (1.5e-5, "1.5e-5"),
            (1e7, "10000000.0"),
            (1.5e-6, "1.5e-6"),
            (-1.5e-7, "-1.5e-7"),
            (9.999999951, "10.0"),
            (f64::from(f32::MAX), "3.4028235e38"),
            (f64::from(f32::MIN_POSITIVE), "1.1754944e-38"),
        ] {
            assert_eq!(compact(v), want, "{v:e}");
        }
        // Outside f32's normal range: the f64 form; not finite: null.
        for v in [1e-300, 5e-324, 1e-39, -1e39, f64::MAX, f64::MIN_POSITIVE, 3.5e38] {
            assert_eq!(compact(v), full(v), "{v:e}");
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(compact(v), "null");
        }
        // Every decimal exponent of f32's range, random mantissas, both signs; and the
        // neighbours of the powers of ten, where the digit count changes.
        let mut k = 7u64;
        let mut values = Vec::new();
        for _ in 0..400_000 {
            k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let m = 1.0 + (k >> 11) as f64 / (1u64 << 53) as f64;
            let e = ((k >> 3) % 256) as i32 - 126;
            let s = if k & 4 == 0 { 1.0 } else { -1.0 };
            values.push(s * m * 2f64.powi(e));
        }
        for e in -37..=38 {
            let p: f64 = format!("1e{e}").parse().unwrap();
            for x in [p, p * (1.0 + 4e-8), p * (1.0 - 4e-8), p * (1.0 - 6e-8), p * (1.0 + 6e-8)] {
                values.extend([
                    x,
                    f64::from_bits(x.to_bits() + 1),
                    f64::from_bits(x.to_bits() - 1),
                ]);
            }
        }
        let mut total = (0, 0);
        for v in values {
            let text = compact(v);
            let back: f64 = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
            if (f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX)).contains(&v.abs()) {
                assert!((back - v).abs() <= COMPACT_MAX_REL_ERROR * v.abs(), "{v:e}: {text}");
                // At most 8 significant digits.
                let mantissa = text.split('e').next().unwrap();
                let sig = mantissa.trim_start_matches(['-', '0', '.']).replace('.', "");
                assert!(sig.trim_end_matches('0').len() <= 8, "{v:e}: {text}");
                total.0 += text.len();
                total.1 += full(v).len();
            } else {
                assert_eq!(text, full(v), "{v:e}");
            }
        }
        // About half the bytes of the f64 form.
        assert!(total.0 * 10 < total.1 * 6, "{total:?}");
    }

    /// Full precision: serde_json's bytes; compact: the same JSON within the bound.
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
                front_roll_share: f(),
                front_roll_share_std: f(),
                rolling_radius_scale: f(),
                rolling_radius_scale_std: f(),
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
                road_steps: big(seed + 13),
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
