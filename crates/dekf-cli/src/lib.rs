//! The `dekf` command as a library: the log format (reader, writer, JSON and ROS 2 forms),
//! the vehicle configuration file, and the `replay`, `simulate` and `info` commands. The
//! binary (`main.rs`) only parses arguments and decides exit codes; the Python bindings reuse
//! this library, so the log format is implemented once.

pub mod boundary;
pub mod cli;
pub mod commands;
pub mod config;
pub mod estimator;
pub mod log;
