//! Streaming reader of input logs: topics mapped to roles, payloads decoded by their schema
//! (JSON form or ROS 2 form), messages delivered in time order.
//!
//! Memory is bounded: the file is read incrementally (memory scales with the largest chunk,
//! and a corrupt length field cannot make the reader allocate more than the file holds or
//! [`MAX_RECORD_BYTES`]), and messages pass through a reorder window of
//! [`REORDER_WINDOW_NS`] so that a file whose order differs slightly from time order is still
//! delivered in time order. Anything later than the window is delivered late and the replay
//! counts it as time going backwards. Messages of the same time are delivered inputs first
//! (wheel speeds, steering), then the IMU, then the rest, whatever their order in the file, so
//! an IMU sample is always paired with the inputs sampled with it.
//!
//! A truncated or corrupt file is read up to the damage: the readable messages are used and a
//! warning says where reading stopped. A file with no readable message is an error.

use super::decode;
use super::json::{
    ImuMsg, RoadMsg, Stamp, SteeringMsg, TruthMsg, WheelSpeedsMsg, WheelTorquesMsg, IMU_SCHEMA,
    ROAD_SCHEMA, STEERING_SCHEMA, TORQUES_SCHEMA, TRUTH_SCHEMA, WHEELS_SCHEMA,
};
use super::ros2::{Imu, JointState, IMU_SCHEMA_NAME, JOINT_STATE_SCHEMA_NAME};
use crate::cli::TimeSource;
use anyhow::{anyhow, bail, Result};
use dekf_core::vehicle::Road;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

/// Reorder window [ns].
pub const REORDER_WINDOW_NS: u64 = 500_000_000;

/// Joint names of the ROS 2 form.
pub const WHEEL_JOINTS: [&str; 4] = ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"];
/// Steering joint of the ROS 2 form.
pub const STEERING_JOINT: &str = "steering_wheel";

/// Default topics.
pub const DEFAULT_IMU: &str = "/imu";
/// JSON-form wheel speeds.
pub const DEFAULT_WHEELS_JSON: &str = "/wheel_speeds";
/// JSON-form steering.
pub const DEFAULT_STEERING_JSON: &str = "/steering";
/// JSON-form wheel torques (optional input; in the ROS 2 form the wheel joints' `effort`).
pub const DEFAULT_TORQUES_JSON: &str = "/wheel_torques";
/// ROS 2 form: wheels and steering.
pub const DEFAULT_JOINTS_ROS: &str = "/joint_states";
/// Truth.
pub const DEFAULT_TRUTH: &str = "/truth";
/// The road's grade and bank (optional input, `dekf.Road` in either form of log).
pub const DEFAULT_ROAD: &str = "/road";

/// Which topics carry which input. `None` for wheels or steering means "the default of
/// whichever form the log uses" (`/wheel_speeds` or `/steering` in JSON, `/joint_states` in
/// ROS 2).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topics {
    /// IMU topic.
    pub imu: String,
    /// Wheel-speed topic, if given.
    pub wheels: Option<String>,
    /// Steering topic, if given.
    pub steering: Option<String>,
    /// Wheel-torque topic, if given (`None`: `/wheel_torques` in JSON, the wheel joints'
    /// efforts on `/joint_states` in ROS 2).
    pub torques: Option<String>,
    /// Truth topic.
    pub truth: String,
    /// Road topic (`dekf.Road`); `None`: the road is not read (the level-road model).
    pub road: Option<String>,
    /// The inputs' latencies.
    pub latency: Latency,
}

/// How long after its measurement each input channel's messages were logged [ns]: the reader
/// delivers each at its time (`--time-source`) minus its latency, so that the filter fuses
/// the inputs at the instants they were measured. A `JointState` topic carries one instant:
/// the inputs it is mapped to must share their latency.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Latency {
    /// The IMU's [ns].
    pub imu: u64,
    /// The wheel speeds' [ns].
    pub wheels: u64,
    /// The steering-wheel angle's [ns].
    pub steering: u64,
    /// The wheel torques' [ns].
    pub torques: u64,
}

impl Topics {
    /// The topics given (`None`: the defaults: `/imu`, `/truth`, and for wheels and steering
    /// whichever form the log uses).
    pub fn new(
        imu: Option<String>,
        wheels: Option<String>,
        steering: Option<String>,
        truth: Option<String>,
    ) -> Self {
        Self {
            imu: imu.unwrap_or_else(|| DEFAULT_IMU.into()),
            wheels,
            steering,
            torques: None,
            truth: truth.unwrap_or_else(|| DEFAULT_TRUTH.into()),
            road: Some(DEFAULT_ROAD.into()),
            latency: Latency::default(),
        }
    }

    /// The same topics with the inputs' latencies `latency`.
    pub fn with_latency(mut self, latency: Latency) -> Self {
        self.latency = latency;
        self
    }

    /// The same topics with the wheel torques on `torques` (`None`: the defaults).
    pub fn with_torques(mut self, torques: Option<String>) -> Self {
        self.torques = torques;
        self
    }

    /// The same topics with the road on `road` (`None`: not read).
    pub fn with_road(mut self, road: Option<String>) -> Self {
        self.road = road;
        self
    }

    fn is_wheels(&self, topic: &str) -> bool {
        match &self.wheels {
            Some(t) => t == topic,
            None => topic == DEFAULT_WHEELS_JSON || topic == DEFAULT_JOINTS_ROS,
        }
    }
    fn is_steering(&self, topic: &str) -> bool {
        match &self.steering {
            Some(t) => t == topic,
            None => topic == DEFAULT_STEERING_JSON || topic == DEFAULT_JOINTS_ROS,
        }
    }
    fn is_torques(&self, topic: &str) -> bool {
        match &self.torques {
            Some(t) => t == topic,
            None => topic == DEFAULT_TORQUES_JSON || topic == DEFAULT_JOINTS_ROS,
        }
    }
}

/// Wheel torques older than this at an IMU sample are not used [ns]: they change within a
/// fraction of a second (a gear shift, a brake application), and a held value would
/// mispredict the acceleration.
pub const MAX_TORQUE_AGE_NS: u64 = 50_000_000;

/// Inputs older than this at an IMU sample are stale [ns].
pub const MAX_INPUT_AGE_NS: u64 = 250_000_000;

/// A road older than this at an IMU sample is not used [ns]: the level road is taken until
/// the next one. Two missed messages of a 1 Hz map feed (a map's road changes over tens of
/// metres: 50 m at 90 km/h); a map-matching that stops publishing has lost the vehicle. A
/// feed that publishes only on change must repeat its road at least this often.
pub const MAX_ROAD_AGE_NS: u64 = 2_000_000_000;

/// Why a road message was not taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadRejected {
    /// A NaN, infinite or missing angle or rate.
    NonFinite,
    /// A grade or bank beyond [`dekf_core::vehicle::MAX_ROAD_ANGLE`].
    OutOfRange,
}

/// The sample-and-hold of the filter inputs: the latest finite wheel speeds and
/// steering-wheel angle, and whether they are fresh at an IMU sample. The one rule the replay
/// and the Python `read_log` share.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputHold {
    wheels: Option<(u64, [f64; 4])>,
    steering: Option<(u64, f64)>,
    torques: Option<(u64, [f64; 4])>,
    road: Option<(u64, Road<f64>)>,
}

impl InputHold {
    /// Takes an input message at `time_ns`: finite values replace the held ones, non-finite
    /// ones are skipped. Returns (whether anything was taken, how many values were skipped).
    pub fn update(
        &mut self,
        time_ns: u64,
        wheels: Option<[f64; 4]>,
        steering: Option<f64>,
    ) -> (bool, u64) {
        let (mut used, mut skipped) = (false, 0);
        if let Some(w) = wheels {
            if w.iter().all(|v| v.is_finite()) {
                self.wheels = Some((time_ns, w));
                used = true;
            } else {
                skipped += 1;
            }
        }
        if let Some(s) = steering {
            if s.is_finite() {
                self.steering = Some((time_ns, s));
                used = true;
            } else {
                skipped += 1;
            }
        }
        (used, skipped)
    }

    /// Takes a wheel-torque message at `time_ns`: finite values replace the held ones, a
    /// message with a non-finite value is skipped (returns false) and clears them.
    pub fn update_torques(&mut self, time_ns: u64, torques: [f64; 4]) -> bool {
        let ok = torques.iter().all(|v| v.is_finite());
        self.torques = ok.then_some((time_ns, torques));
        ok
    }

    /// Takes a [`Payload::Inputs`] message at `time_ns`: [`Self::update`] and, when it has
    /// torques, [`Self::update_torques`]. Returns (whether anything was taken, how many values
    /// or messages were skipped), as the replay counts them.
    pub fn take_inputs(
        &mut self,
        time_ns: u64,
        wheels: Option<[f64; 4]>,
        steering: Option<f64>,
        torques: Option<[f64; 4]>,
    ) -> (bool, u64) {
        let (mut used, mut skipped) = self.update(time_ns, wheels, steering);
        if let Some(t) = torques {
            if self.update_torques(time_ns, t) {
                used = true;
            } else {
                skipped += 1;
            }
        }
        (used, skipped)
    }

    /// The held wheel torques at `time_ns`, if not older than [`MAX_TORQUE_AGE_NS`].
    pub fn torques_at(&self, time_ns: u64) -> Option<[f64; 4]> {
        let (t, v) = self.torques?;
        (time_ns.saturating_sub(t) <= MAX_TORQUE_AGE_NS).then_some(v)
    }

    /// Takes a road message at `time_ns`: grade and bank [rad] and the bank's rate [rad/s]
    /// (`None`: the banks' difference quotient since the held road, if that is at most
    /// [`MAX_ROAD_AGE_NS`] older, else 0). A rejected message leaves the held road.
    pub fn update_road(
        &mut self,
        time_ns: u64,
        grade: Option<f64>,
        bank: Option<f64>,
        bank_rate: Option<f64>,
    ) -> Result<(), RoadRejected> {
        let (Some(grade), Some(bank)) = (grade, bank) else {
            return Err(RoadRejected::NonFinite);
        };
        let bank_rate = bank_rate.unwrap_or_else(|| match self.road {
            Some((t, r)) if time_ns > t && time_ns - t <= MAX_ROAD_AGE_NS => {
                (bank - r.bank) / ((time_ns - t) as f64 * 1e-9)
            }
            _ => 0.0,
        });
        let road = Road { grade, bank, bank_rate };
        if [grade, bank, bank_rate].iter().any(|v| !v.is_finite()) {
            return Err(RoadRejected::NonFinite);
        }
        road.validate().map_err(|_| RoadRejected::OutOfRange)?;
        self.road = Some((time_ns, road));
        Ok(())
    }

    /// The held road at `time_ns`, if not older than [`MAX_ROAD_AGE_NS`].
    pub fn road_at(&self, time_ns: u64) -> Option<Road<f64>> {
        let (t, r) = self.road?;
        (time_ns.saturating_sub(t) <= MAX_ROAD_AGE_NS).then_some(r)
    }

    /// The held `(steering_wheel_angle, wheel_speeds)` at `time_ns`, if both exist and
    /// neither is older than [`MAX_INPUT_AGE_NS`].
    pub fn at(&self, time_ns: u64) -> Option<(f64, [f64; 4])> {
        let (ts, s) = self.steering?;
        let w = self.wheels_at(time_ns)?;
        (time_ns.saturating_sub(ts) <= MAX_INPUT_AGE_NS).then_some((s, w))
    }

    /// The held wheel speeds at `time_ns`, if not older than [`MAX_INPUT_AGE_NS`].
    pub fn wheels_at(&self, time_ns: u64) -> Option<[f64; 4]> {
        let (t, w) = self.wheels?;
        (time_ns.saturating_sub(t) <= MAX_INPUT_AGE_NS).then_some(w)
    }

    /// The latest wheel speeds, fresh or not.
    pub fn wheels(&self) -> Option<[f64; 4]> {
        self.wheels.map(|w| w.1)
    }

    /// The latest steering-wheel angle, fresh or not.
    pub fn steering(&self) -> Option<f64> {
        self.steering.map(|s| s.1)
    }
}

/// The role of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `dekf.Imu` (JSON).
    ImuJson,
    /// `sensor_msgs/msg/Imu` (CDR).
    ImuRos,
    /// `dekf.WheelSpeeds`.
    WheelsJson,
    /// `dekf.Steering`.
    SteeringJson,
    /// `dekf.WheelTorques`.
    TorquesJson,
    /// `sensor_msgs/msg/JointState` carrying the wheels and/or the steering (and the wheel
    /// torques as the wheel joints' efforts).
    Joints {
        /// The topic is mapped to the wheels.
        wheels: bool,
        /// The topic is mapped to the steering.
        steering: bool,
        /// The topic is mapped to the wheel torques.
        torques: bool,
    },
    /// `dekf.Road`.
    RoadJson,
    /// `dekf.Truth`.
    Truth,
    /// Not an input: copied through only.
    Other,
}

/// A decoded payload, SI, ISO 8855.
#[derive(Clone, Debug, PartialEq)]
pub enum Payload {
    /// IMU sample in the IMU's axes (the body's unless `[vehicle] imu_rotation` turns them;
    /// [`crate::boundary::imu_measurement`] takes it into the body's); NaN components are
    /// missing (a JSON-form message's `az` and `pitch_rate` when it has none).
    Imu {
        /// Specific force `[x, y, z]` [m/s^2].
        accel: [f64; 3],
        /// Angular rate `[x, y, z]` (roll, pitch, yaw) [rad/s].
        rate: [f64; 3],
    },
    /// Wheel speeds fl, fr, rl, rr [rad/s], the steering-wheel angle [rad] and/or the wheel
    /// torques [N m].
    Inputs {
        /// Wheel speeds, if the message has them.
        wheels: Option<[f64; 4]>,
        /// Steering-wheel angle, if the message has it.
        steering: Option<f64>,
        /// Net wheel torques fl, fr, rl, rr [N m], if the message has them.
        torques: Option<[f64; 4]>,
    },
    /// The road under the vehicle (`None`: `null` or absent).
    Road {
        /// Grade [rad], positive uphill.
        grade: Option<f64>,
        /// Bank [rad], positive right side down.
        bank: Option<f64>,
        /// The bank's rate [rad/s].
        bank_rate: Option<f64>,
    },
    /// Truth sample.
    Truth(TruthMsg),
    /// Not an input.
    Other,
}

/// One message.
#[derive(Debug)]
pub struct Event {
    /// Position in the file (0-based), for error messages.
    pub index: u64,
    /// The time chosen by `--time-source` [ns].
    pub time_ns: u64,
    /// Channel topic.
    pub topic: String,
    /// Decoded content.
    pub payload: Payload,
    /// The raw message (for copying through).
    pub raw: mcap::Message<'static>,
}

/// Counts the bytes read, for the progress bar.
struct Counting<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

/// The largest MCAP record the reader accepts [bytes]: a record, a chunk's uncompressed
/// content or a record inside it (`mcap`'s `record_length_limit`). A corrupt length above it
/// is an error, not an allocation of that size.
pub const MAX_RECORD_BYTES: usize = 1 << 30;

/// MCAP messages in file order, pulled from `source` as `mcap::io::MessageReader` pulls them,
/// but with the reader's buffers bounded by what a corrupt length field can claim: each read
/// asks for no more than the file still holds (`remaining`), so a length beyond the file's
/// end meets the end of the file (an error) instead of a buffer of that length, and records
/// are limited to [`MAX_RECORD_BYTES`].
struct Messages<R> {
    source: R,
    reader: mcap::sans_io::MessageReader,
    /// Bytes of the file not yet read.
    remaining: u64,
    done: bool,
}

impl<R: Read> Messages<R> {
    /// Messages of `source`, which holds `readable` bytes (`u64::MAX`: unknown).
    fn new(source: R, readable: u64) -> Self {
        let options = mcap::sans_io::LinearReaderOptions::default()
            .with_record_length_limit(MAX_RECORD_BYTES);
        Self {
            source,
            reader: mcap::sans_io::MessageReader::new_with_options(options),
            remaining: readable,
            done: false,
        }
    }

    fn get_channel(&self, id: u16) -> Option<Arc<mcap::Channel<'static>>> {
        self.reader.get_channel(id)
    }
}

impl<R: Read> Iterator for Messages<R> {
    type Item = mcap::McapResult<mcap::Message<'static>>;

    fn next(&mut self) -> Option<Self::Item> {
        use mcap::sans_io::MessageReadEvent;
        if self.done {
            return None;
        }
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(MessageReadEvent::ReadRequest(need)) => {
                    // Zero bytes (nothing left) tells the reader the file has ended.
                    let want = need.min(usize::try_from(self.remaining).unwrap_or(usize::MAX));
                    let read = loop {
                        match self.source.read(self.reader.insert(want)) {
                            Ok(n) => break n,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => {
                                self.done = true;
                                return Some(Err(e.into()));
                            }
                        }
                    };
                    self.remaining = self.remaining.saturating_sub(read as u64);
                    self.reader.notify_read(read);
                }
                Ok(MessageReadEvent::Message(m)) => return Some(Ok(m)),
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            }
        }
        self.done = true;
        None
    }
}

/// The reader.
pub struct InputReader {
    path: PathBuf,
    inner: Messages<Counting<BufReader<File>>>,
    topics: Topics,
    time_source: TimeSource,
    /// Per channel id: its role, found on first sight (a handful of ids: a table, no hashing
    /// per message).
    roles: Vec<Option<Role>>,
    /// `(time, rank, index, slot)`: time order, inputs before the IMU at equal times; `slot`
    /// is the event's place in `slots` (the index alone orders equal keys).
    heap: BinaryHeap<Reverse<(u64, u8, u64, usize)>>,
    /// The events in the reorder window, and the free places among them.
    slots: Vec<Option<Event>>,
    free: Vec<usize>,
    newest: u64,
    index: u64,
    done: bool,
    /// Warnings (truncation).
    pub warnings: Vec<String>,
    /// Bytes read so far.
    pub bytes_read: Arc<AtomicU64>,
    /// File size [bytes].
    pub file_size: u64,
}

impl std::fmt::Debug for InputReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InputReader").field("path", &self.path).field("index", &self.index).finish()
    }
}

fn fmt_time(ns: u64) -> String {
    format!("{:.3} s", ns as f64 * 1e-9)
}

impl InputReader {
    /// Opens a log. Errors when the file cannot be opened.
    pub fn open(path: &Path, topics: Topics, time_source: TimeSource) -> Result<Self> {
        let file = File::open(path).map_err(|e| anyhow!("{}: cannot open: {e}", path.display()))?;
        let meta = file.metadata().ok();
        let file_size = meta.as_ref().map_or(0, |m| m.len());
        // A pipe or a device has no known length: its reads are not bounded by one.
        let readable = meta.filter(|m| m.is_file()).map_or(u64::MAX, |m| m.len());
        let count = Arc::new(AtomicU64::new(0));
        let src = Counting { inner: BufReader::with_capacity(1 << 16, file), count: count.clone() };
        Ok(Self {
            path: path.to_path_buf(),
            inner: Messages::new(src, readable),
            topics,
            time_source,
            roles: Vec::new(),
            heap: BinaryHeap::new(),
            slots: Vec::new(),
            free: Vec::new(),
            newest: 0,
            index: 0,
            done: false,
            warnings: Vec::new(),
            bytes_read: count,
            file_size,
        })
    }

    fn role_of(&self, ch: &mcap::Channel<'_>) -> Result<Role> {
        let topic = ch.topic.as_str();
        let (schema, schema_enc) =
            ch.schema.as_ref().map(|s| (s.name.as_str(), s.encoding.as_str())).unwrap_or(("", ""));
        let enc = ch.message_encoding.as_str();
        let json = enc == "json";
        let cdr = enc == "cdr";
        let unknown = |expected: &str| {
            anyhow!(
                "{}: topic {topic}: unknown schema `{schema}` (schema encoding `{schema_enc}`, \
                 message encoding `{enc}`); expected {expected}",
                self.path.display()
            )
        };
        if topic == self.topics.imu {
            return match (schema, json, cdr) {
                (IMU_SCHEMA, true, _) => Ok(Role::ImuJson),
                (IMU_SCHEMA_NAME, _, true) => Ok(Role::ImuRos),
                _ => Err(unknown("dekf.Imu (json) or sensor_msgs/msg/Imu (cdr)")),
            };
        }
        if topic == self.topics.truth {
            return match (schema, json) {
                (TRUTH_SCHEMA, true) => Ok(Role::Truth),
                _ => Err(unknown("dekf.Truth (json)")),
            };
        }
        if self.topics.road.as_deref() == Some(topic) {
            return match (schema, json) {
                (ROAD_SCHEMA, true) => Ok(Role::RoadJson),
                _ => Err(unknown("dekf.Road (json)")),
            };
        }
        let w = self.topics.is_wheels(topic);
        let s = self.topics.is_steering(topic);
        let t = self.topics.is_torques(topic);
        if w || s || t {
            return match (schema, json, cdr) {
                (WHEELS_SCHEMA, true, _) if w => Ok(Role::WheelsJson),
                (STEERING_SCHEMA, true, _) if s => Ok(Role::SteeringJson),
                (TORQUES_SCHEMA, true, _) if t => Ok(Role::TorquesJson),
                (JOINT_STATE_SCHEMA_NAME, _, true) => {
                    let lat = &self.topics.latency;
                    let mapped: Vec<(&str, u64)> = [
                        (w, "wheels", lat.wheels),
                        (s, "steering", lat.steering),
                        (t, "torques", lat.torques),
                    ]
                    .into_iter()
                    .filter_map(|(on, k, v)| on.then_some((k, v)))
                    .collect();
                    if mapped.iter().any(|(_, v)| *v != mapped[0].1) {
                        let list: Vec<String> = mapped
                            .iter()
                            .map(|(k, v)| format!("{k} = {:.3} s", *v as f64 * 1e-9))
                            .collect();
                        bail!(
                            "{}: topic {topic} (sensor_msgs/msg/JointState) carries {} in one \
                             message, measured at one instant: their [latency] must be equal \
                             ({})",
                            self.path.display(),
                            mapped.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(" and "),
                            list.join(", ")
                        );
                    }
                    Ok(Role::Joints { wheels: w, steering: s, torques: t })
                }
                _ => Err(unknown(
                    "dekf.WheelSpeeds / dekf.Steering / dekf.WheelTorques (json) or \
                     sensor_msgs/msg/JointState (cdr)",
                )),
            };
        }
        Ok(Role::Other)
    }

    /// The latency of a channel of role `role` [ns] (`role_of` checked that a `JointState`'s
    /// mapped inputs share theirs).
    fn latency_of(&self, role: Role) -> u64 {
        let lat = &self.topics.latency;
        match role {
            Role::ImuJson | Role::ImuRos => lat.imu,
            Role::WheelsJson => lat.wheels,
            Role::SteeringJson => lat.steering,
            Role::TorquesJson => lat.torques,
            Role::Joints { wheels, steering, .. } => {
                if wheels {
                    lat.wheels
                } else if steering {
                    lat.steering
                } else {
                    lat.torques
                }
            }
            Role::RoadJson | Role::Truth | Role::Other => 0,
        }
    }

    /// Decodes a payload: the JSON messages through [`decode`]'s fast path, serde_json for
    /// whatever it does not take (and for the error messages).
    fn decode(
        &self,
        role: Role,
        msg: &mcap::Message<'static>,
        index: u64,
    ) -> Result<(Payload, Option<u64>)> {
        let ctx = |what: String| {
            anyhow!(
                "{}: topic {}, message #{index} at {}: {what}",
                self.path.display(),
                msg.channel.topic,
                fmt_time(msg.log_time)
            )
        };
        let stamp = |s: Stamp| s.to_nanos();
        let nan = f64::NAN;
        Ok(match role {
            Role::ImuJson => {
                let m: ImuMsg = match decode::imu(&msg.data) {
                    Some(m) => m,
                    None => serde_json::from_slice(&msg.data)
                        .map_err(|e| ctx(format!("bad dekf.Imu JSON: {e}")))?,
                };
                (
                    Payload::Imu {
                        accel: [m.ax, m.ay, m.az].map(|v| v.unwrap_or(nan)),
                        rate: [m.roll_rate, m.pitch_rate, m.yaw_rate].map(|v| v.unwrap_or(nan)),
                    },
                    stamp(m.timestamp),
                )
            }
            Role::ImuRos => {
                let m = Imu::decode(&msg.data).map_err(|e| ctx(format!("{e}")))?;
                (
                    Payload::Imu { accel: m.linear_acceleration, rate: m.angular_velocity },
                    m.header.stamp.to_nanos(),
                )
            }
            Role::WheelsJson => {
                let m: WheelSpeedsMsg = match decode::wheels(&msg.data) {
                    Some(m) => m,
                    None => serde_json::from_slice(&msg.data)
                        .map_err(|e| ctx(format!("bad dekf.WheelSpeeds JSON: {e}")))?,
                };
                (
                    Payload::Inputs {
                        wheels: Some([m.fl, m.fr, m.rl, m.rr]),
                        steering: None,
                        torques: None,
                    },
                    stamp(m.timestamp),
                )
            }
            Role::SteeringJson => {
                let m: SteeringMsg = match decode::steering(&msg.data) {
                    Some(m) => m,
                    None => serde_json::from_slice(&msg.data)
                        .map_err(|e| ctx(format!("bad dekf.Steering JSON: {e}")))?,
                };
                (
                    Payload::Inputs {
                        wheels: None,
                        steering: Some(m.steering_wheel_angle),
                        torques: None,
                    },
                    stamp(m.timestamp),
                )
            }
            Role::TorquesJson => {
                let m: WheelTorquesMsg = match decode::torques(&msg.data) {
                    Some(m) => m,
                    None => serde_json::from_slice(&msg.data)
                        .map_err(|e| ctx(format!("bad dekf.WheelTorques JSON: {e}")))?,
                };
                (
                    Payload::Inputs {
                        wheels: None,
                        steering: None,
                        torques: Some([m.fl, m.fr, m.rl, m.rr].map(|v| v.unwrap_or(f64::NAN))),
                    },
                    stamp(m.timestamp),
                )
            }
            Role::Joints { wheels, steering, torques } => {
                let m = JointState::decode(&msg.data).map_err(|e| ctx(format!("{e}")))?;
                // All four wheel joints' values, or none.
                let four = |value: &dyn Fn(&str) -> Option<f64>| -> Option<[f64; 4]> {
                    let v: [Option<f64>; 4] = core::array::from_fn(|i| value(WHEEL_JOINTS[i]));
                    match v {
                        [Some(a), Some(b), Some(c), Some(d)] => Some([a, b, c, d]),
                        _ => None,
                    }
                };
                let w = if wheels { four(&|j| m.velocity_of(j)) } else { None };
                let s = if steering { m.position_of(STEERING_JOINT) } else { None };
                // The efforts are optional: a JointState without them is not an error.
                let t = if torques { four(&|j| m.effort_of(j)) } else { None };
                if w.is_none() && s.is_none() && t.is_none() {
                    return Err(ctx(format!(
                        "JointState without the named joints: need velocity of {} or position of {}; \
                         the message names {:?}",
                        WHEEL_JOINTS.join(", "),
                        STEERING_JOINT,
                        m.name
                    )));
                }
                (Payload::Inputs { wheels: w, steering: s, torques: t }, m.header.stamp.to_nanos())
            }
            Role::RoadJson => {
                let m: RoadMsg = serde_json::from_slice(&msg.data)
                    .map_err(|e| ctx(format!("bad dekf.Road JSON: {e}")))?;
                let t = stamp(m.timestamp);
                (Payload::Road { grade: m.grade, bank: m.bank, bank_rate: m.bank_rate }, t)
            }
            Role::Truth => {
                let m: TruthMsg = match decode::truth(&msg.data) {
                    Some(m) => m,
                    None => serde_json::from_slice(&msg.data)
                        .map_err(|e| ctx(format!("bad dekf.Truth JSON: {e}")))?,
                };
                let t = stamp(m.timestamp);
                (Payload::Truth(m), t)
            }
            Role::Other => (Payload::Other, None),
        })
    }

    /// Reads one message from the file into the reorder window. `Ok(false)` at the end.
    fn pull(&mut self) -> Result<bool> {
        if self.done {
            return Ok(false);
        }
        let msg = match self.inner.next() {
            None => {
                self.done = true;
                return Ok(false);
            }
            Some(Err(e)) => {
                self.done = true;
                if self.index == 0 {
                    bail!("{}: not a readable MCAP file: {e}", self.path.display());
                }
                self.warnings.push(format!(
                    "{}: reading stopped after message #{}: {e}; the {} readable messages were used",
                    self.path.display(),
                    self.index - 1,
                    self.index
                ));
                return Ok(false);
            }
            Some(Ok(m)) => m,
        };
        let index = self.index;
        self.index += 1;
        let id = usize::from(msg.channel.id);
        let role = match self.roles.get(id) {
            Some(Some(r)) => *r,
            _ => {
                let r = self.role_of(&msg.channel)?;
                if self.roles.len() <= id {
                    self.roles.resize(id + 1, None);
                }
                self.roles[id] = Some(r);
                r
            }
        };
        let (payload, header) = self.decode(role, &msg, index)?;
        let stamp_ns = match self.time_source {
            TimeSource::Log => msg.log_time,
            TimeSource::Header => match (role, header) {
                (Role::Other, _) => msg.log_time,
                (_, Some(t)) => t,
                (_, None) => bail!(
                    "{}: topic {}, message #{index}: header stamp is negative or invalid \
                     (--time-source header)",
                    self.path.display(),
                    msg.channel.topic
                ),
            },
        };
        let time_ns = stamp_ns.saturating_sub(self.latency_of(role));
        self.newest = self.newest.max(time_ns);
        let topic = msg.channel.topic.clone();
        let rank = match payload {
            Payload::Inputs { .. } | Payload::Road { .. } => 0,
            Payload::Imu { .. } => 1,
            Payload::Truth(_) => 2,
            Payload::Other => 3,
        };
        let event = Event { index, time_ns, topic, payload, raw: msg };
        let slot = match self.free.pop() {
            Some(i) => {
                self.slots[i] = Some(event);
                i
            }
            None => {
                self.slots.push(Some(event));
                self.slots.len() - 1
            }
        };
        self.heap.push(Reverse((time_ns, rank, index, slot)));
        Ok(true)
    }

    /// The next event in time order, `None` at the end.
    pub fn next_event(&mut self) -> Result<Option<Event>> {
        loop {
            if let Some(Reverse((t, ..))) = self.heap.peek() {
                if self.done || t.saturating_add(REORDER_WINDOW_NS) < self.newest {
                    let Some(Reverse((.., slot))) = self.heap.pop() else { continue };
                    self.free.push(slot);
                    return Ok(self.slots[slot].take());
                }
            } else if self.done {
                return Ok(None);
            }
            if !self.pull()? && self.heap.is_empty() {
                return Ok(None);
            }
        }
    }

    /// Roles found so far, by topic.
    pub fn roles(&self) -> Vec<(String, Role)> {
        let mut v: Vec<(String, Role)> = (0..=u16::MAX)
            .zip(&self.roles)
            .filter_map(|(id, r)| Some((self.inner.get_channel(id)?.topic.clone(), (*r)?)))
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }
}

/// Events per hand-over from the reader thread: enough to make the channel's cost negligible
/// against decoding them.
const READ_BATCH: usize = 256;

/// Batches in flight from the reader thread: bounds the memory between the threads (a few
/// hundred kB).
const READ_QUEUE: usize = 4;

/// What the reader thread sends: a batch of events, or the error that ended the stream.
type ReadItem = Result<Vec<Event>>;

/// An [`InputReader`] on its own thread: reading, chunk decompression, payload decoding and the
/// reorder window run there, so a replay's filter has its thread to itself. Events come in
/// batches, in exactly the order [`InputReader::next_event`] gives them; the first error ends
/// the stream and is returned by [`Self::next_batch`] as it would have been by `next_event`.
///
/// The caller hands each batch back with the next call: its events are dropped on the reader
/// thread that allocated them (glibc's malloc serialises frees of another thread's memory on an
/// arena lock, see `log::write`).
pub struct ThreadedReader {
    rx: Receiver<ReadItem>,
    back: SyncSender<Vec<Event>>,
    handle: Option<JoinHandle<Vec<String>>>,
    warnings: Vec<String>,
    /// Bytes read so far (shared with the reader thread).
    pub bytes_read: Arc<AtomicU64>,
    /// File size [bytes].
    pub file_size: u64,
}

impl std::fmt::Debug for ThreadedReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ThreadedReader").field("file_size", &self.file_size).finish()
    }
}

impl ThreadedReader {
    /// Moves `reader` to a reader thread, which starts reading at once.
    pub fn spawn(reader: InputReader) -> Result<Self> {
        let (tx, rx) = sync_channel::<ReadItem>(READ_QUEUE);
        // Room for every batch in flight, so that handing one back never blocks or drops.
        let (back, back_rx) = sync_channel::<Vec<Event>>(READ_QUEUE + 2);
        let bytes_read = reader.bytes_read.clone();
        let file_size = reader.file_size;
        let handle = std::thread::Builder::new()
            .name("dekf-reader".into())
            .spawn(move || {
                let mut reader = reader;
                loop {
                    let mut batch =
                        back_rx.try_recv().unwrap_or_else(|_| Vec::with_capacity(READ_BATCH));
                    batch.clear();
                    let mut error = None;
                    while batch.len() < READ_BATCH {
                        match reader.next_event() {
                            Ok(Some(ev)) => batch.push(ev),
                            Ok(None) => break,
                            Err(e) => {
                                error = Some(e);
                                break;
                            }
                        }
                    }
                    let last = batch.len() < READ_BATCH;
                    // A failed send: the receiving side is gone (it stopped on an error).
                    if !batch.is_empty() && tx.send(Ok(batch)).is_err() {
                        break;
                    }
                    if let Some(e) = error {
                        let _ = tx.send(Err(e));
                        break;
                    }
                    if last {
                        break;
                    }
                }
                reader.warnings
            })
            .map_err(|e| anyhow!("cannot start the input reader thread: {e}"))?;
        Ok(Self { rx, back, handle: Some(handle), warnings: Vec::new(), bytes_read, file_size })
    }

    /// The next batch of events (never empty), `None` at the end. `done` is the previous batch,
    /// handed back to be dropped on the reader thread (pass an empty `Vec` the first time).
    pub fn next_batch(&mut self, done: Vec<Event>) -> Result<Option<Vec<Event>>> {
        if done.capacity() > 0 {
            // Full only if the thread has ended: then the batch is dropped here.
            let _ = self.back.try_send(done);
        }
        match self.rx.recv() {
            Ok(Ok(batch)) => Ok(Some(batch)),
            Ok(Err(e)) => Err(e),
            Err(_) => {
                // The thread ended after its last batch: take its warnings.
                if let Some(h) = self.handle.take() {
                    self.warnings =
                        h.join().map_err(|_| anyhow!("the input reader thread panicked"))?;
                }
                Ok(None)
            }
        }
    }

    /// Warnings (truncation), complete once [`Self::next_batch`] has returned `None`.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The road's hold: a missing rate is the banks' difference quotient since the held road
    /// (0 without one or after [`MAX_ROAD_AGE_NS`]); a null angle or one beyond 45 degrees is
    /// refused with the held road kept; the road goes stale after [`MAX_ROAD_AGE_NS`].
    #[test]
    fn road_hold_derives_the_bank_rate_and_refuses_what_is_not_a_road() {
        let mut h = InputHold::default();
        assert_eq!(h.road_at(0), None);
        assert_eq!(h.update_road(0, Some(0.01), Some(0.02), None), Ok(()));
        assert_eq!(h.road_at(0), Some(Road { grade: 0.01, bank: 0.02, bank_rate: 0.0 }));
        // 0.1 s later the bank is 0.005 larger: 0.05 rad/s.
        assert_eq!(h.update_road(100_000_000, Some(0.01), Some(0.025), None), Ok(()));
        let r = h.road_at(100_000_000).unwrap();
        assert!((r.bank_rate - 0.05).abs() < 1e-12, "{r:?}");
        // A given rate is taken as it is.
        assert_eq!(h.update_road(200_000_000, Some(0.0), Some(0.03), Some(-0.01)), Ok(()));
        assert_eq!(h.road_at(200_000_000).unwrap().bank_rate, -0.01);
        let held = h.road_at(200_000_000);
        assert_eq!(h.update_road(300_000_000, None, Some(0.0), None), Err(RoadRejected::NonFinite));
        assert_eq!(
            h.update_road(300_000_000, Some(0.0), Some(f64::NAN), None),
            Err(RoadRejected::NonFinite)
        );
        assert_eq!(
            h.update_road(300_000_000, Some(0.9), Some(0.0), None),
            Err(RoadRejected::OutOfRange)
        );
        assert_eq!(h.road_at(300_000_000), held);
        // Stale after a second; after a longer gap the rate starts from 0 again.
        assert_eq!(h.road_at(200_000_000 + MAX_ROAD_AGE_NS + 1), None);
        let later = 200_000_000 + MAX_ROAD_AGE_NS + 1;
        assert_eq!(h.update_road(later, Some(0.0), Some(0.06), None), Ok(()));
        assert_eq!(h.road_at(later).unwrap().bank_rate, 0.0);
    }

    #[test]
    fn input_hold_takes_a_message_with_its_torques_as_the_replay_counts_it() {
        let mut h = InputHold::default();
        let q = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(h.take_inputs(0, Some([1.0; 4]), Some(0.1), Some(q)), (true, 0));
        assert_eq!((h.at(0), h.torques_at(0)), (Some((0.1, [1.0; 4])), Some(q)));
        // Only torques, finite: taken.
        assert_eq!(h.take_inputs(10, None, None, Some(q)), (true, 0));
        // Non-finite torques: skipped and cleared; the wheels' NaN skipped too.
        let bad = [f64::NAN, 0.0, 0.0, 0.0];
        assert_eq!(h.take_inputs(20, Some(bad), None, Some(bad)), (false, 2));
        assert_eq!((h.wheels(), h.torques_at(20)), (Some([1.0; 4]), None));
        // Without torques: as `update`.
        assert_eq!(h.take_inputs(30, None, Some(0.2), None), (true, 0));
    }

    #[test]
    fn input_hold_skips_non_finite_values_and_goes_stale() {
        let mut h = InputHold::default();
        assert_eq!(h.at(0), None);
        assert_eq!(h.update(0, Some([1.0; 4]), None), (true, 0));
        assert_eq!(h.at(0), None, "no steering yet");
        assert_eq!(h.update(10, None, Some(0.1)), (true, 0));
        assert_eq!(h.at(10), Some((0.1, [1.0; 4])));
        // A NaN wheel message is skipped; the previous wheel speeds stay.
        assert_eq!(h.update(20, Some([f64::NAN, 1.0, 1.0, 1.0]), Some(f64::INFINITY)), (false, 2));
        assert_eq!(h.wheels(), Some([1.0; 4]));
        assert_eq!(h.steering(), Some(0.1));
        // Exactly MAX_INPUT_AGE_NS old is still fresh; one nanosecond more is stale.
        assert!(h.at(MAX_INPUT_AGE_NS).is_some());
        assert_eq!(h.at(MAX_INPUT_AGE_NS + 1), None);
        assert_eq!(h.wheels(), Some([1.0; 4]), "stale values are still reported");
    }

    /// A JSON-form log in memory: IMU, wheel and steering messages at 100 Hz, the wheels
    /// written 5 ms late (so that the reorder window has work), `n` IMU samples.
    fn small_log(path: &Path, n: u64) {
        let mut w =
            mcap::Writer::new(std::io::BufWriter::new(File::create(path).unwrap())).unwrap();
        let ch = |w: &mut mcap::Writer<_>, topic: &str, schema: &str| {
            let sid = w.add_schema(schema, "jsonschema", b"{}").unwrap();
            w.add_channel(sid, topic, "json", &Default::default()).unwrap()
        };
        let imu = ch(&mut w, DEFAULT_IMU, IMU_SCHEMA);
        let wheels = ch(&mut w, DEFAULT_WHEELS_JSON, WHEELS_SCHEMA);
        let steer = ch(&mut w, DEFAULT_STEERING_JSON, STEERING_SCHEMA);
        for i in 0..n {
            let t = 1_000_000_000 + i * 10_000_000;
            let ts = format!(
                r#""timestamp":{{"sec":{},"nsec":{}}}"#,
                t / 1_000_000_000,
                t % 1_000_000_000
            );
            let put = |w: &mut mcap::Writer<_>, ch: u16, log_time: u64, body: String| {
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: u32::try_from(i).unwrap(),
                    log_time,
                    publish_time: log_time,
                };
                w.write_to_known_channel(&h, body.as_bytes()).unwrap();
            };
            put(
                &mut w,
                steer,
                t,
                format!(r#"{{{ts},"steering_wheel_angle":{}}}"#, i as f64 * 1e-3),
            );
            put(
                &mut w,
                imu,
                t,
                format!(r#"{{{ts},"ax":0.1,"ay":{},"roll_rate":0.0,"yaw_rate":0.2}}"#, i),
            );
            if i > 0 {
                let tp = t - 10_000_000;
                put(
                    &mut w,
                    wheels,
                    tp + 5_000_000,
                    format!(
                        r#"{{"timestamp":{{"sec":{},"nsec":{}}},"fl":1.0,"fr":1.0,"rl":1.0,"rr":{}}}"#,
                        tp / 1_000_000_000,
                        tp % 1_000_000_000,
                        i
                    ),
                );
            }
        }
        w.finish().unwrap();
    }

    /// An event's index, time, topic and payload (as text: a JSON IMU's missing `az` is NaN,
    /// which `==` would call unequal to itself).
    fn summary_of(e: &Event) -> (u64, u64, String, String) {
        (e.index, e.time_ns, e.topic.clone(), format!("{:?}", e.payload))
    }

    #[test]
    fn threaded_reader_gives_the_events_of_the_reader_in_order() {
        let dir = std::env::temp_dir().join(format!("dekf-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("small.mcap");
        // Several batches and a partial last one.
        small_log(&path, READ_BATCH as u64 + 77);
        let topics = || Topics::new(None, None, None, None);
        let mut plain = InputReader::open(&path, topics(), TimeSource::Header).unwrap();
        let mut want = Vec::new();
        while let Some(e) = plain.next_event().unwrap() {
            want.push(summary_of(&e));
        }
        let r = InputReader::open(&path, topics(), TimeSource::Header).unwrap();
        let mut t = ThreadedReader::spawn(r).unwrap();
        let mut got = Vec::new();
        let mut batch = Vec::new();
        while let Some(b) = t.next_batch(batch).unwrap() {
            assert!(!b.is_empty());
            got.extend(b.iter().map(summary_of));
            batch = b;
        }
        assert_eq!(got, want);
        assert!(t.warnings().is_empty());
        // A damaged file: the same error as the plain reader's.
        std::fs::write(&path, b"not an mcap file").unwrap();
        let plain_err = InputReader::open(&path, topics(), TimeSource::Log)
            .unwrap()
            .next_event()
            .unwrap_err()
            .to_string();
        let mut t =
            ThreadedReader::spawn(InputReader::open(&path, topics(), TimeSource::Log).unwrap())
                .unwrap();
        assert_eq!(t.next_batch(Vec::new()).unwrap_err().to_string(), plain_err);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn topics_defaults() {
        let t = Topics::new(None, None, Some("/s".into()), None);
        assert_eq!((t.imu.as_str(), t.truth.as_str()), (DEFAULT_IMU, DEFAULT_TRUTH));
        assert!(t.is_wheels(DEFAULT_WHEELS_JSON) && t.is_wheels(DEFAULT_JOINTS_ROS));
        assert!(t.is_steering("/s") && !t.is_steering(DEFAULT_STEERING_JSON));
    }
}
