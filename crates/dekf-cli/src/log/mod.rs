//! The log format: the contract other tools rely on (`README.md`, "Log format").
//!
//! - [`json`]: the JSON form's message types and JSON Schemas (inputs and outputs);
//! - [`ros2`]: the ROS 2 form (CDR `sensor_msgs/msg/Imu`, `sensor_msgs/msg/JointState`);
//! - [`read`]: the streaming reader (topics to roles, decoding, time order);
//! - [`decode`]: the fast path of the JSON input messages' decoding;
//! - [`write`]: atomic MCAP, CSV and JSON outputs.

pub mod decode;
pub mod json;
pub mod read;
pub mod ros2;
pub mod write;
