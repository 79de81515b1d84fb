//! ROS 2 `sensor_msgs/msg/Imu` and `sensor_msgs/msg/JointState` in plain CDR.
//!
//! MCAP files written by rosbag2 or Foxglove carry ROS 2 messages with message encoding
//! [`MESSAGE_ENCODING`] (`cdr`) and schemas with schema encoding [`SCHEMA_ENCODING`]
//! (`ros2msg`). The payload is OMG XCDR version 1 "plain CDR", as rmw_fastrtps writes it:
//!
//! * a 4-byte encapsulation header: `00 01 xx xx` for little-endian, `00 00 xx xx` for
//!   big-endian (the two option bytes are ignored);
//! * then the fields in declaration order, each primitive aligned to its own size (4 for
//!   `int32`/`uint32`, 8 for `float64`), counted from the first byte *after* the header;
//! * a `string` is a `uint32` length that includes the terminating NUL, the bytes, then the NUL;
//! * a sequence (`T[]`) is a `uint32` element count, then the elements; a fixed array (`T[9]`)
//!   is just the elements.
//!
//! Decoding accepts both byte orders and never panics: every malformed payload is a
//! [`CdrError`] naming the field and the byte offset (counted from the start of the payload,
//! header included). Encoding always writes little-endian.

use thiserror::Error;

/// MCAP schema name of `sensor_msgs/msg/Imu`.
pub const IMU_SCHEMA_NAME: &str = "sensor_msgs/msg/Imu";

/// MCAP schema name of `sensor_msgs/msg/JointState`.
pub const JOINT_STATE_SCHEMA_NAME: &str = "sensor_msgs/msg/JointState";

/// MCAP `message_encoding` of the payloads this module reads and writes.
pub const MESSAGE_ENCODING: &str = "cdr";

/// MCAP schema `encoding` of [`imu_schema_text`] and [`joint_state_schema_text`].
pub const SCHEMA_ENCODING: &str = "ros2msg";

/// `ros2msg` definition of `sensor_msgs/msg/Imu` with its dependencies, rosbag2-style.
const IMU_SCHEMA_TEXT: &str = r"std_msgs/Header header

geometry_msgs/Quaternion orientation
float64[9] orientation_covariance

geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance

geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

/// `ros2msg` definition of `sensor_msgs/msg/JointState` with its dependencies, rosbag2-style.
const JOINT_STATE_SCHEMA_TEXT: &str = r"std_msgs/Header header

string[] name
float64[] position
float64[] velocity
float64[] effort
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
";

/// The `ros2msg` schema text of `sensor_msgs/msg/Imu`.
///
/// The message definition comes first, then each dependency (`std_msgs/Header`,
/// `builtin_interfaces/Time`, `geometry_msgs/Quaternion`, `geometry_msgs/Vector3`) after a
/// line of 80 `=` and a line `MSG: pkg/Type`, the layout rosbag2 and Foxglove write.
pub fn imu_schema_text() -> &'static str {
    IMU_SCHEMA_TEXT
}

/// The `ros2msg` schema text of `sensor_msgs/msg/JointState`.
///
/// Same layout as [`imu_schema_text`]; the dependencies are `std_msgs/Header` and
/// `builtin_interfaces/Time`.
pub fn joint_state_schema_text() -> &'static str {
    JOINT_STATE_SCHEMA_TEXT
}

/// Why a CDR payload could not be decoded.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum CdrError {
    /// The payload ends before a field (or the encapsulation header) is complete.
    #[error(
        "CDR payload too short: field `{field}` needs {needed} bytes at offset {at}, \
         payload has {len}"
    )]
    TooShort {
        /// Bytes the field needs.
        needed: usize,
        /// Payload offset (header included) where the field starts, after alignment.
        at: usize,
        /// Length of the whole payload.
        len: usize,
        /// Field path, e.g. `linear_acceleration.y`.
        field: &'static str,
    },
    /// The encapsulation identifier (first two bytes) is not plain CDR (XCDR1).
    #[error(
        "unsupported CDR encapsulation {:#04x} {:#04x} ({}): only plain CDR \
         (0x00 0x01 little-endian, 0x00 0x00 big-endian) is supported",
        .0[0],
        .0[1],
        encapsulation_name(*.0)
    )]
    UnsupportedEncapsulation([u8; 2]),
    /// A string field is not valid UTF-8.
    #[error("CDR string field `{field}` is not valid UTF-8")]
    InvalidUtf8 {
        /// Field path, e.g. `header.frame_id`.
        field: &'static str,
    },
    /// A sequence declares more elements than the rest of the payload could hold.
    #[error(
        "CDR sequence `{field}` declares {count} elements, more than the rest of the payload \
         can hold"
    )]
    SequenceTooLong {
        /// Field path, e.g. `position`.
        field: &'static str,
        /// The declared element count.
        count: u64,
    },
    /// A string's last byte (as given by its length) is not the terminating NUL.
    #[error("CDR string field `{field}` is not NUL-terminated: byte at offset {at} is not 0")]
    MissingNul {
        /// Field path, e.g. `name`.
        field: &'static str,
        /// Payload offset of the byte that should have been the NUL.
        at: usize,
    },
}

/// Human name of an XCDR encapsulation identifier, for error messages.
fn encapsulation_name(id: [u8; 2]) -> &'static str {
    match id {
        [0x00, 0x00] => "CDR big-endian",
        [0x00, 0x01] => "CDR little-endian",
        [0x00, 0x02] => "PL_CDR big-endian",
        [0x00, 0x03] => "PL_CDR little-endian",
        [0x00, 0x06] => "PLAIN_CDR2 big-endian",
        [0x00, 0x07] => "PLAIN_CDR2 little-endian",
        [0x00, 0x08] => "D_CDR2 big-endian",
        [0x00, 0x09] => "D_CDR2 little-endian",
        [0x00, 0x0a] => "PL_CDR2 big-endian",
        [0x00, 0x0b] => "PL_CDR2 little-endian",
        _ => "unknown identifier",
    }
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch of its clock.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds to add to `sec`, normally in `0..1_000_000_000`.
    pub nanosec: u32,
}

const NANOS_PER_SEC: u64 = 1_000_000_000;

impl Time {
    /// The time in nanoseconds, or `None` if `sec` is negative.
    pub fn to_nanos(&self) -> Option<u64> {
        let sec = u64::try_from(self.sec).ok()?;
        sec.checked_mul(NANOS_PER_SEC)?.checked_add(u64::from(self.nanosec))
    }

    /// The time of `nanos` nanoseconds, or `None` if the seconds do not fit an `i32`
    /// (after the year 2038 for Unix time).
    pub fn from_nanos(nanos: u64) -> Option<Self> {
        let sec = i32::try_from(nanos / NANOS_PER_SEC).ok()?;
        let nanosec = u32::try_from(nanos % NANOS_PER_SEC).ok()?;
        Some(Self { sec, nanosec })
    }
}

/// `std_msgs/msg/Header`: when and in which frame the data was taken.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// Coordinate frame of the data, e.g. `imu_link`.
    pub frame_id: String,
}

/// `sensor_msgs/msg/Imu`.
///
/// Covariances are row-major 3×3 matrices (x, y, z); by ROS convention element 0 = -1 means
/// the quantity is not provided and all zeros means the covariance is unknown.
#[derive(Clone, Debug, PartialEq)]
pub struct Imu {
    /// Stamp and frame.
    pub header: Header,
    /// Orientation quaternion as `[x, y, z, w]`.
    pub orientation: [f64; 4],
    /// Covariance of the orientation about x, y, z (rad²).
    pub orientation_covariance: [f64; 9],
    /// Angular velocity `[x, y, z]` (rad/s).
    pub angular_velocity: [f64; 3],
    /// Covariance of the angular velocity ((rad/s)²).
    pub angular_velocity_covariance: [f64; 9],
    /// Linear acceleration `[x, y, z]` (m/s²).
    pub linear_acceleration: [f64; 3],
    /// Covariance of the linear acceleration ((m/s²)²).
    pub linear_acceleration_covariance: [f64; 9],
}

/// `sensor_msgs/msg/JointState`: `position`, `velocity` and `effort` are parallel to `name`,
/// or empty when not provided.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    /// Stamp and frame.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Joint positions (rad or m).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Joint efforts (N·m or N).
    pub effort: Vec<f64>,
}

/// The four field paths of `[f64; 3]`/`[f64; 4]` vectors, for error messages.
macro_rules! xyzw_fields {
    ($name:literal) => {
        [concat!($name, ".x"), concat!($name, ".y"), concat!($name, ".z"), concat!($name, ".w")]
    };
}

/// The nine field paths of a `float64[9]` covariance, for error messages.
macro_rules! covariance_fields {
    ($name:literal) => {
        [
            concat!($name, "[0]"),
            concat!($name, "[1]"),
            concat!($name, "[2]"),
            concat!($name, "[3]"),
            concat!($name, "[4]"),
            concat!($name, "[5]"),
            concat!($name, "[6]"),
            concat!($name, "[7]"),
            concat!($name, "[8]"),
        ]
    };
}

const ORIENTATION_FIELDS: [&str; 4] = xyzw_fields!("orientation");
const ANGULAR_VELOCITY_FIELDS: [&str; 4] = xyzw_fields!("angular_velocity");
const LINEAR_ACCELERATION_FIELDS: [&str; 4] = xyzw_fields!("linear_acceleration");
const ORIENTATION_COVARIANCE_FIELDS: [&str; 9] = covariance_fields!("orientation_covariance");
const ANGULAR_VELOCITY_COVARIANCE_FIELDS: [&str; 9] =
    covariance_fields!("angular_velocity_covariance");
const LINEAR_ACCELERATION_COVARIANCE_FIELDS: [&str; 9] =
    covariance_fields!("linear_acceleration_covariance");

impl Imu {
    /// Decodes a CDR payload (either byte order), encapsulation header included.
    pub fn decode(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = Reader::new(bytes)?;
        // Struct fields are evaluated in the order written, which is the wire order.
        Ok(Self {
            header: r.header()?,
            orientation: r.f64_array(&ORIENTATION_FIELDS)?,
            orientation_covariance: r.f64_array(&ORIENTATION_COVARIANCE_FIELDS)?,
            angular_velocity: r.f64_array(&ANGULAR_VELOCITY_FIELDS)?,
            angular_velocity_covariance: r.f64_array(&ANGULAR_VELOCITY_COVARIANCE_FIELDS)?,
            linear_acceleration: r.f64_array(&LINEAR_ACCELERATION_FIELDS)?,
            linear_acceleration_covariance: r.f64_array(&LINEAR_ACCELERATION_COVARIANCE_FIELDS)?,
        })
    }

    /// Encodes as a little-endian CDR payload, encapsulation header included.
    pub fn encode(&self) -> Vec<u8> {
        // 4 header + 8 stamp + 4 length + 7 padding at most + 37 float64.
        let mut w = Writer::with_capacity(320 + self.header.frame_id.len());
        w.header(&self.header);
        w.f64_array(&self.orientation);
        w.f64_array(&self.orientation_covariance);
        w.f64_array(&self.angular_velocity);
        w.f64_array(&self.angular_velocity_covariance);
        w.f64_array(&self.linear_acceleration);
        w.f64_array(&self.linear_acceleration_covariance);
        w.finish()
    }
}

impl JointState {
    /// Decodes a CDR payload (either byte order), encapsulation header included.
    pub fn decode(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = Reader::new(bytes)?;
        Ok(Self {
            header: r.header()?,
            name: r.string_sequence("name")?,
            position: r.f64_sequence("position")?,
            velocity: r.f64_sequence("velocity")?,
            effort: r.f64_sequence("effort")?,
        })
    }

    /// Encodes as a little-endian CDR payload, encapsulation header included.
    pub fn encode(&self) -> Vec<u8> {
        let names: usize = self.name.iter().map(|n| n.len() + 8).sum();
        let values = self.position.len() + self.velocity.len() + self.effort.len();
        let mut w = Writer::with_capacity(64 + self.header.frame_id.len() + names + 8 * values);
        w.header(&self.header);
        w.u32(cdr_count(self.name.len()).0);
        for name in self.name.iter().take(cdr_count(self.name.len()).1) {
            w.string(name);
        }
        w.f64_sequence(&self.position);
        w.f64_sequence(&self.velocity);
        w.f64_sequence(&self.effort);
        w.finish()
    }

    /// The position of `joint`, or `None` if it is not in `name` or `position` is shorter
    /// than `name` (not provided, or not parallel to it).
    pub fn position_of(&self, joint: &str) -> Option<f64> {
        self.value_of(&self.position, joint)
    }

    /// The velocity of `joint`, or `None` if it is not in `name` or `velocity` is shorter
    /// than `name` (not provided, or not parallel to it).
    pub fn velocity_of(&self, joint: &str) -> Option<f64> {
        self.value_of(&self.velocity, joint)
    }

    /// The effort of `joint` (a wheel's torque [N m]), if the message names it and carries
    /// efforts.
    pub fn effort_of(&self, joint: &str) -> Option<f64> {
        self.value_of(&self.effort, joint)
    }

    /// `values[i]` where `name[i]` is the first entry equal to `joint`.
    fn value_of(&self, values: &[f64], joint: &str) -> Option<f64> {
        if values.len() < self.name.len() {
            return None;
        }
        let index = self.name.iter().position(|n| n == joint)?;
        values.get(index).copied()
    }
}

/// Length of the encapsulation header; alignment counts from the byte after it.
const ENCAPSULATION_LEN: usize = 4;

/// Reads CDR primitives from a payload, tracking the offset and byte order.
struct Reader<'a> {
    /// The whole payload, encapsulation header included.
    payload: &'a [u8],
    /// Offset of the next unread byte in `payload`.
    pos: usize,
    big_endian: bool,
}

impl<'a> Reader<'a> {
    /// Checks the encapsulation header and positions the reader after it.
    fn new(payload: &'a [u8]) -> Result<Self, CdrError> {
        let [id0, id1, _, _, ..] = *payload else {
            return Err(CdrError::TooShort {
                needed: ENCAPSULATION_LEN,
                at: 0,
                len: payload.len(),
                field: "encapsulation header",
            });
        };
        let big_endian = match [id0, id1] {
            [0x00, 0x00] => true,
            [0x00, 0x01] => false,
            other => return Err(CdrError::UnsupportedEncapsulation(other)),
        };
        Ok(Self { payload, pos: ENCAPSULATION_LEN, big_endian })
    }

    fn too_short(&self, needed: usize, at: usize, field: &'static str) -> CdrError {
        CdrError::TooShort { needed, at, len: self.payload.len(), field }
    }

    /// The next `n` bytes, unaligned.
    fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], CdrError> {
        let at = self.pos;
        let slice = at
            .checked_add(n)
            .and_then(|end| self.payload.get(at..end))
            .ok_or_else(|| self.too_short(n, at, field))?;
        self.pos = at + n;
        Ok(slice)
    }

    /// The next `N`-byte primitive, after skipping padding to a multiple of `N` from the
    /// end of the encapsulation header.
    fn aligned<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        let body_offset = self.pos.saturating_sub(ENCAPSULATION_LEN);
        let padding = (N - body_offset % N) % N;
        let at = self.pos.saturating_add(padding);
        let bytes = self
            .payload
            .get(at..)
            .and_then(|rest| rest.first_chunk::<N>())
            .ok_or_else(|| self.too_short(N, at, field))?;
        self.pos = at + N;
        Ok(*bytes)
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        let b = self.aligned::<4>(field)?;
        Ok(if self.big_endian { u32::from_be_bytes(b) } else { u32::from_le_bytes(b) })
    }

    fn i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        let b = self.aligned::<4>(field)?;
        Ok(if self.big_endian { i32::from_be_bytes(b) } else { i32::from_le_bytes(b) })
    }

    fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        let b = self.aligned::<8>(field)?;
        Ok(if self.big_endian { f64::from_be_bytes(b) } else { f64::from_le_bytes(b) })
    }

    /// A fixed array (no count); `fields` names each element (extra names are unused).
    fn f64_array<const N: usize>(&mut self, fields: &[&'static str]) -> Result<[f64; N], CdrError> {
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = self.f64(fields.get(i).copied().unwrap_or("array element"))?;
        }
        Ok(out)
    }

    /// A string: `uint32` length including the NUL, the bytes, the NUL. Length 0 is read as
    /// the empty string.
    fn string(&mut self, field: &'static str) -> Result<String, CdrError> {
        let len = self.u32(field)?;
        if len == 0 {
            return Ok(String::new());
        }
        let at = self.pos;
        let n = usize::try_from(len).unwrap_or(usize::MAX);
        let bytes = self.bytes(n, field)?;
        let Some((0, text)) = bytes.split_last() else {
            return Err(CdrError::MissingNul { field, at: at + n - 1 });
        };
        std::str::from_utf8(text).map(str::to_owned).map_err(|_| CdrError::InvalidUtf8 { field })
    }

    /// A sequence count, refused if `count` elements of at least `min_element_size` bytes
    /// cannot fit in the rest of the payload (so a corrupt count never allocates much).
    fn sequence_count(
        &mut self,
        min_element_size: usize,
        field: &'static str,
    ) -> Result<usize, CdrError> {
        let count = self.u32(field)?;
        let remaining = self.payload.len().saturating_sub(self.pos);
        usize::try_from(count)
            .ok()
            .filter(|&c| c.checked_mul(min_element_size).is_some_and(|size| size <= remaining))
            .ok_or(CdrError::SequenceTooLong { field, count: u64::from(count) })
    }

    fn f64_sequence(&mut self, field: &'static str) -> Result<Vec<f64>, CdrError> {
        let count = self.sequence_count(8, field)?;
        (0..count).map(|_| self.f64(field)).collect()
    }

    fn string_sequence(&mut self, field: &'static str) -> Result<Vec<String>, CdrError> {
        // The smallest string is its 4-byte length alone (length 0).
        let count = self.sequence_count(4, field)?;
        (0..count).map(|_| self.string(field)).collect()
    }

    fn header(&mut self) -> Result<Header, CdrError> {
        Ok(Header {
            stamp: Time {
                sec: self.i32("header.stamp.sec")?,
                nanosec: self.u32("header.stamp.nanosec")?,
            },
            frame_id: self.string("header.frame_id")?,
        })
    }
}

/// The `uint32` count CDR writes for a collection of `len` elements, and how many elements
/// to write.
///
/// Only a collection of more than 4 Gi elements (or a 4 GiB string) is affected: it is cut to
/// what a `uint32` can describe, so the output stays well-formed instead of panicking.
fn cdr_count(len: usize) -> (u32, usize) {
    match u32::try_from(len) {
        Ok(count) => (count, len),
        Err(_) => (u32::MAX, usize::try_from(u32::MAX).unwrap_or(len)),
    }
}

/// Writes little-endian CDR, encapsulation header first.
struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn with_capacity(capacity: usize) -> Self {
        let mut buf = Vec::with_capacity(capacity);
        // CDR little-endian, no options.
        buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Self { buf }
    }

    /// Pads with zeros to a multiple of `size` from the end of the encapsulation header.
    fn align(&mut self, size: usize) {
        let body_offset = self.buf.len().saturating_sub(ENCAPSULATION_LEN);
        let padding = (size - body_offset % size) % size;
        self.buf.resize(self.buf.len() + padding, 0);
    }

    fn u32(&mut self, value: u32) {
        self.align(4);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    fn i32(&mut self, value: i32) {
        self.align(4);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    fn f64(&mut self, value: f64) {
        self.align(8);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    fn f64_array(&mut self, values: &[f64]) {
        for &v in values {
            self.f64(v);
        }
    }

    fn f64_sequence(&mut self, values: &[f64]) {
        let (count, n) = cdr_count(values.len());
        self.u32(count);
        self.f64_array(values.get(..n).unwrap_or(values));
    }

    fn string(&mut self, s: &str) {
        // The length counts the terminating NUL.
        let (len, n) = cdr_count(s.len().saturating_add(1));
        self.u32(len);
        let body = s.as_bytes();
        self.buf.extend_from_slice(body.get(..n - 1).unwrap_or(body));
        self.buf.push(0);
    }

    fn header(&mut self, header: &Header) {
        self.i32(header.stamp.sec);
        self.u32(header.stamp.nanosec);
        self.string(&header.frame_id);
    }

    fn finish(self) -> Vec<u8> {
        self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_imu(frame_id: &str) -> Imu {
        Imu {
            header: Header {
                stamp: Time { sec: 1_700_000_000, nanosec: 123_456_789 },
                frame_id: frame_id.to_owned(),
            },
            orientation: [0.1, -0.2, 0.3, 0.9],
            orientation_covariance: std::array::from_fn(|i| 1.0 + i as f64),
            angular_velocity: [0.01, -0.02, 0.03],
            angular_velocity_covariance: std::array::from_fn(|i| 10.0 + i as f64),
            linear_acceleration: [0.5, -0.25, 9.81],
            linear_acceleration_covariance: std::array::from_fn(|i| 20.0 + i as f64),
        }
    }

    fn sample_joint_state() -> JointState {
        JointState {
            header: Header { stamp: Time { sec: 42, nanosec: 7 }, frame_id: "base".to_owned() },
            name: vec!["wheel_fl".into(), "steer".into(), "".into(), "wheel_rr_joint".into()],
            position: vec![1.5, -0.25, 0.0, 3.0],
            velocity: vec![10.0, 0.5, -1.0, 2.0],
            effort: vec![],
        }
    }

    #[test]
    fn imu_round_trips_for_every_padding() {
        // frame_id lengths 0..=9 put the first float64 after 0..7 padding bytes.
        for len in 0..=9 {
            let imu = sample_imu(&"f".repeat(len));
            let bytes = imu.encode();
            assert_eq!(&bytes[..4], &[0x00, 0x01, 0x00, 0x00]);
            assert_eq!(Imu::decode(&bytes), Ok(imu), "frame_id length {len}");
        }
    }

    #[test]
    fn joint_state_round_trips() {
        let js = sample_joint_state();
        assert_eq!(JointState::decode(&js.encode()), Ok(js));

        let empty = JointState::default();
        // header (8) + frame_id length 1 + NUL (5) + pad (3) + four counts (16), + 4 header.
        assert_eq!(empty.encode().len(), 4 + 8 + 5 + 3 + 16);
        assert_eq!(JointState::decode(&empty.encode()), Ok(empty));

        let unicode = JointState {
            name: vec!["gelenk_ä".into(), "关节".into()],
            position: vec![f64::MIN_POSITIVE, f64::INFINITY],
            velocity: vec![],
            effort: vec![-0.0, 1e300],
            ..JointState::default()
        };
        assert_eq!(JointState::decode(&unicode.encode()), Ok(unicode));
    }

    /// Appends `bytes` at payload offset `at`, proving the layout offset by offset.
    fn put(buf: &mut Vec<u8>, at: usize, bytes: &[u8]) {
        assert_eq!(buf.len(), at, "hand-built payload is not at the expected offset");
        buf.extend_from_slice(bytes);
    }

    /// The Imu of `sample_imu("imu_link")`, built by hand. Offsets are payload offsets
    /// (header included); alignment counts from payload offset 4, so a float64 sits at a
    /// payload offset of the form 4 + 8k.
    fn hand_built_imu(big_endian: bool) -> Vec<u8> {
        let u32b = |v: u32| if big_endian { v.to_be_bytes() } else { v.to_le_bytes() };
        let i32b = |v: i32| if big_endian { v.to_be_bytes() } else { v.to_le_bytes() };
        let f64b = |v: f64| if big_endian { v.to_be_bytes() } else { v.to_le_bytes() };
        let mut b = Vec::new();
        put(&mut b, 0, &[0x00, if big_endian { 0x00 } else { 0x01 }, 0x00, 0x00]);
        put(&mut b, 4, &i32b(1_700_000_000)); // header.stamp.sec      (body 0)
        put(&mut b, 8, &u32b(123_456_789)); // header.stamp.nanosec  (body 4)
        put(&mut b, 12, &u32b(9)); // frame_id length: 8 chars + NUL (body 8)
        put(&mut b, 16, b"imu_link\0"); // body 12..21
        put(&mut b, 25, &[0; 3]); // padding: body 21..24, next float64 at body 24
                                  // orientation x, y, z, w: body 24..56
        for (i, v) in [0.1, -0.2, 0.3, 0.9].into_iter().enumerate() {
            put(&mut b, 28 + 8 * i, &f64b(v));
        }
        // orientation_covariance: body 56..128
        for i in 0..9 {
            put(&mut b, 60 + 8 * i, &f64b(1.0 + i as f64));
        }
        // angular_velocity: body 128..152
        for (i, v) in [0.01, -0.02, 0.03].into_iter().enumerate() {
            put(&mut b, 132 + 8 * i, &f64b(v));
        }
        // angular_velocity_covariance: body 152..224
        for i in 0..9 {
            put(&mut b, 156 + 8 * i, &f64b(10.0 + i as f64));
        }
        // linear_acceleration: body 224..248 (y at payload 236)
        for (i, v) in [0.5, -0.25, 9.81].into_iter().enumerate() {
            put(&mut b, 228 + 8 * i, &f64b(v));
        }
        // linear_acceleration_covariance: body 248..320
        for i in 0..9 {
            put(&mut b, 252 + 8 * i, &f64b(20.0 + i as f64));
        }
        assert_eq!(b.len(), 324);
        b
    }

    #[test]
    fn hand_built_little_endian_imu_decodes_field_by_field() {
        let bytes = hand_built_imu(false);
        let imu = Imu::decode(&bytes).unwrap();
        assert_eq!(imu.header.stamp, Time { sec: 1_700_000_000, nanosec: 123_456_789 });
        assert_eq!(imu.header.frame_id, "imu_link");
        assert_eq!(imu.orientation, [0.1, -0.2, 0.3, 0.9]);
        assert_eq!(imu.orientation_covariance, std::array::from_fn(|i| 1.0 + i as f64));
        assert_eq!(imu.angular_velocity, [0.01, -0.02, 0.03]);
        assert_eq!(imu.angular_velocity_covariance, std::array::from_fn(|i| 10.0 + i as f64));
        assert_eq!(imu.linear_acceleration, [0.5, -0.25, 9.81]);
        assert_eq!(imu.linear_acceleration_covariance, std::array::from_fn(|i| 20.0 + i as f64));
        // And the encoder writes exactly these bytes.
        assert_eq!(sample_imu("imu_link").encode(), bytes);
    }

    #[test]
    fn hand_built_little_endian_imu_without_padding() {
        // frame_id "imu": length 4 at body 8, "imu\0" at body 12..16, orientation at body 16
        // (payload 20) with no padding.
        let bytes = sample_imu("imu").encode();
        assert_eq!(bytes.len(), 4 + 16 + 37 * 8);
        assert_eq!(&bytes[12..20], &[4, 0, 0, 0, b'i', b'm', b'u', 0]);
        assert_eq!(&bytes[20..28], &0.1f64.to_le_bytes());
        assert_eq!(&bytes[bytes.len() - 8..], &28.0f64.to_le_bytes());
    }

    #[test]
    fn hand_built_big_endian_imu_decodes() {
        let bytes = hand_built_imu(true);
        assert_eq!(&bytes[12..16], &[0, 0, 0, 9]);
        assert_eq!(Imu::decode(&bytes), Ok(sample_imu("imu_link")));
    }

    #[test]
    fn hand_built_joint_state_aligns_each_element() {
        let mut b = Vec::new();
        put(&mut b, 0, &[0x00, 0x01, 0x00, 0x00]);
        put(&mut b, 4, &5i32.to_le_bytes()); // header.stamp.sec      (body 0)
        put(&mut b, 8, &6u32.to_le_bytes()); // header.stamp.nanosec  (body 4)
        put(&mut b, 12, &2u32.to_le_bytes()); // frame_id length      (body 8)
        put(&mut b, 16, b"j\0"); // body 12..14
        put(&mut b, 18, &[0; 2]); // padding to body 16
        put(&mut b, 20, &1u32.to_le_bytes()); // name count            (body 16)
        put(&mut b, 24, &5u32.to_le_bytes()); // name[0] length        (body 20)
        put(&mut b, 28, b"abcd\0"); // body 24..29
        put(&mut b, 33, &[0; 3]); // padding to body 32
        put(&mut b, 36, &1u32.to_le_bytes()); // position count        (body 32)
        put(&mut b, 40, &[0; 4]); // padding to body 40 for the float64
        put(&mut b, 44, &1.25f64.to_le_bytes()); // position[0]        (body 40)
        put(&mut b, 52, &0u32.to_le_bytes()); // velocity count: empty, no padding (body 48)
        put(&mut b, 56, &1u32.to_le_bytes()); // effort count          (body 52)
        put(&mut b, 60, &(-2.5f64).to_le_bytes()); // effort[0]: body 56 is aligned, no padding
        let expected = JointState {
            header: Header { stamp: Time { sec: 5, nanosec: 6 }, frame_id: "j".into() },
            name: vec!["abcd".into()],
            position: vec![1.25],
            velocity: vec![],
            effort: vec![-2.5],
        };
        assert_eq!(JointState::decode(&b), Ok(expected.clone()));
        assert_eq!(expected.encode(), b);
    }

    #[test]
    fn zero_length_string_is_empty() {
        let mut bytes = vec![0x00, 0x01, 0x00, 0x00];
        bytes.extend_from_slice(&[0; 8]); // stamp
        bytes.extend_from_slice(&0u32.to_le_bytes()); // frame_id length 0: no bytes, no NUL
        bytes.extend_from_slice(&1u32.to_le_bytes()); // name count (body 12)
        bytes.extend_from_slice(&0u32.to_le_bytes()); // name[0] length 0
        bytes.extend_from_slice(&[0; 12]); // position/velocity/effort empty
        let js = JointState::decode(&bytes).unwrap();
        assert_eq!(js.header.frame_id, "");
        assert_eq!(js.name, vec![String::new()]);
    }

    #[test]
    fn every_truncation_is_an_error() {
        let imu = hand_built_imu(false);
        for len in 0..imu.len() {
            match Imu::decode(&imu[..len]) {
                Err(CdrError::TooShort { len: l, at, needed, .. }) => {
                    assert_eq!(l, len);
                    assert!(at + needed > len, "len {len}: at {at} needed {needed}");
                }
                other => panic!("Imu truncated to {len}: {other:?}"),
            }
        }
        let js = sample_joint_state().encode();
        for len in 0..js.len() {
            match JointState::decode(&js[..len]) {
                Err(CdrError::TooShort { .. } | CdrError::SequenceTooLong { .. }) => {}
                other => panic!("JointState truncated to {len}: {other:?}"),
            }
        }
    }

    #[test]
    fn too_short_message_names_field_and_offset() {
        let bytes = hand_built_imu(false);
        let err = Imu::decode(&bytes[..240]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "CDR payload too short: field `linear_acceleration.y` needs 8 bytes at offset 236, \
             payload has 240"
        );
        let err = Imu::decode(&[0x00]).unwrap_err();
        assert_eq!(
            err,
            CdrError::TooShort { needed: 4, at: 0, len: 1, field: "encapsulation header" }
        );
    }

    #[test]
    fn xcdr2_and_parameter_list_encapsulations_are_refused() {
        let mut bytes = sample_imu("imu").encode();
        for (id, name) in [
            (0x02, "PL_CDR big-endian"),
            (0x03, "PL_CDR little-endian"),
            (0x06, "PLAIN_CDR2 big-endian"),
            (0x07, "PLAIN_CDR2 little-endian"),
            (0x08, "D_CDR2 big-endian"),
            (0x09, "D_CDR2 little-endian"),
            (0x0a, "PL_CDR2 big-endian"),
            (0x0b, "PL_CDR2 little-endian"),
        ] {
            bytes[1] = id;
            let err = Imu::decode(&bytes).unwrap_err();
            assert_eq!(err, CdrError::UnsupportedEncapsulation([0x00, id]));
            let message = err.to_string();
            assert!(message.starts_with("unsupported CDR encapsulation"), "{message}");
            assert!(message.contains(&format!("0x00 {id:#04x} ({name})")), "{message}");
            assert_eq!(JointState::decode(&bytes), Err(err));
        }
        bytes[0] = 0x12;
        bytes[1] = 0x34;
        assert_eq!(Imu::decode(&bytes), Err(CdrError::UnsupportedEncapsulation([0x12, 0x34])));
    }

    #[test]
    fn huge_sequence_counts_are_refused() {
        let bytes = JointState::default().encode();
        // Counts sit at payload 20 (name), 24, 28, 32 for frame_id "".
        for (at, field) in [(20, "name"), (24, "position"), (28, "velocity"), (32, "effort")] {
            let mut b = bytes.clone();
            b[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            assert_eq!(
                JointState::decode(&b),
                Err(CdrError::SequenceTooLong { field, count: u64::from(u32::MAX) })
            );
        }
        // A count just one element too many for the remaining bytes is refused as well.
        let mut b = JointState { position: vec![1.0], ..JointState::default() }.encode();
        b[24..28].copy_from_slice(&3u32.to_le_bytes());
        assert_eq!(
            JointState::decode(&b),
            Err(CdrError::SequenceTooLong { field: "position", count: 3 })
        );
    }

    #[test]
    fn bad_strings_are_refused() {
        let mut bytes = sample_imu("imu").encode();
        bytes[16] = 0xff; // "imu\0" at payload 16..20
        bytes[17] = 0xfe;
        let err = Imu::decode(&bytes).unwrap_err();
        assert_eq!(err, CdrError::InvalidUtf8 { field: "header.frame_id" });
        assert!(err.to_string().contains("`header.frame_id`"));

        let mut bytes = sample_imu("imu").encode();
        bytes[19] = b'!';
        assert_eq!(
            Imu::decode(&bytes),
            Err(CdrError::MissingNul { field: "header.frame_id", at: 19 })
        );

        let mut bytes = sample_imu("imu").encode();
        bytes[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(
            Imu::decode(&bytes),
            Err(CdrError::TooShort { field: "header.frame_id", at: 16, .. })
        ));
    }

    #[test]
    fn joint_lookup() {
        let js = sample_joint_state();
        assert_eq!(js.position_of("steer"), Some(-0.25));
        assert_eq!(js.velocity_of("wheel_rr_joint"), Some(2.0));
        assert_eq!(js.position_of("missing"), None);
        let short = JointState { velocity: vec![1.0], ..js.clone() };
        assert_eq!(short.velocity_of("wheel_fl"), None);
        assert_eq!(short.position_of("wheel_fl"), Some(1.5));
        let no_velocity = JointState { velocity: vec![], ..js };
        assert_eq!(no_velocity.velocity_of("steer"), None);
    }

    #[test]
    fn time_nanos() {
        let t = Time { sec: 1_700_000_000, nanosec: 5 };
        assert_eq!(t.to_nanos(), Some(1_700_000_000_000_000_005));
        assert_eq!(Time::from_nanos(1_700_000_000_000_000_005), Some(t));
        assert_eq!(Time { sec: -1, nanosec: 0 }.to_nanos(), None);
        assert_eq!(Time::from_nanos(0), Some(Time::default()));
        let max = Time { sec: i32::MAX, nanosec: 999_999_999 };
        assert_eq!(Time::from_nanos(max.to_nanos().unwrap()), Some(max));
        assert_eq!(Time::from_nanos(u64::MAX), None);
        // A denormalized nanosec still converts without overflow.
        let odd = Time { sec: i32::MAX, nanosec: u32::MAX };
        assert_eq!(odd.to_nanos(), Some(2_147_483_647 * NANOS_PER_SEC + u64::from(u32::MAX)));
    }

    #[test]
    fn schema_texts_follow_ros2msg_layout() {
        let separator = "=".repeat(80);
        for (text, first, deps) in [
            (
                imu_schema_text(),
                "std_msgs/Header header",
                &[
                    "std_msgs/Header",
                    "builtin_interfaces/Time",
                    "geometry_msgs/Quaternion",
                    "geometry_msgs/Vector3",
                ][..],
            ),
            (
                joint_state_schema_text(),
                "std_msgs/Header header",
                &["std_msgs/Header", "builtin_interfaces/Time"][..],
            ),
        ] {
            let lines: Vec<&str> = text.lines().collect();
            assert_eq!(lines[0], first);
            let msg_lines: Vec<&str> = lines
                .windows(2)
                .filter(|w| w[0].starts_with('='))
                .map(|w| {
                    assert_eq!(w[0], separator);
                    w[1].strip_prefix("MSG: ").unwrap()
                })
                .collect();
            assert_eq!(msg_lines, deps);
        }
        assert!(imu_schema_text().contains("float64[9] linear_acceleration_covariance\n"));
        assert!(joint_state_schema_text().contains("string[] name\nfloat64[] position\n"));
    }

    /// Knuth's MMIX LCG; only the high bits are used.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            self.0 >> 33
        }

        fn byte(&mut self) -> u8 {
            self.next().to_le_bytes()[0]
        }

        /// Uniform-ish in `0..n`.
        fn below(&mut self, n: usize) -> usize {
            usize::try_from(self.next() % u64::try_from(n).unwrap()).unwrap()
        }
    }

    #[test]
    fn fuzz_never_panics() {
        let mut rng = Lcg(0x5eed);
        let seeds = [sample_imu("imu_link").encode(), sample_joint_state().encode()];
        for case in 0..10_000 {
            let bytes: Vec<u8> = if case % 3 == 0 {
                // A valid payload with a few bytes changed, then maybe cut short.
                let mut b = seeds[rng.below(seeds.len())].clone();
                for _ in 0..1 + rng.below(4) {
                    let i = 4 + rng.below(b.len() - 4);
                    b[i] = rng.byte();
                }
                b.truncate(rng.below(b.len() + 1));
                b
            } else {
                // Random bytes, mostly behind a valid header so decoding gets past it.
                let len = rng.below(400);
                let mut b: Vec<u8> = (0..len).map(|_| rng.byte()).collect();
                if let (Some(id), true) = (b.get_mut(..2), rng.below(8) != 0) {
                    id.copy_from_slice(&[0x00, rng.byte() & 1]);
                }
                b
            };
            let _ = Imu::decode(&bytes);
            let _ = JointState::decode(&bytes);
        }
    }
}
