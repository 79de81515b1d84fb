//! dekf on a microcontroller: one replay of a recorded drive through the f32 vehicle
//! estimator, written once and run both on a Cortex-M4F (`src/bin/firmware.rs`, under QEMU)
//! and on the host (`src/bin/host.rs`), so that `scripts/embedded.sh` can check the two give
//! the same estimates bit for bit.
//!
//! The drive is a byte string (little endian): the header [`MAGIC`], the record count `n`
//! (`u32`), the floats per record [`RECORD_FLOATS`] (`u32`) and the initial speed `vx0` [m/s]
//! (`f32`); then `n` records of `f32`: the step `dt` [s], the input
//! `u = [steer, omega_fl, omega_fr, omega_rl, omega_rr]` [rad, rad/s], the measurement
//! `z = [yaw_rate, ay, roll_rate, ax]` [rad/s, m/s^2] and the wheel torques [N m] (layouts of
//! `dekf_core::vehicle::state`). The host writes it from a dekf log (the bundled sample).
//!
//! The estimator is the thesis van's ([`FourDof::thesis_van`],
//! [`VehicleSettings::thesis_van`]: coupled parameters, the torques' `ax`, the default
//! settings), started from the empty van.
#![no_std]

use core::fmt;
use dekf_core::filter::{VehicleEstimator, VehicleSettings};
use dekf_core::vehicle::state::{NP, NU, NW, NX, NY};
use dekf_core::vehicle::FourDof;
use nalgebra::SVector;

/// The drive's first eight bytes.
pub const MAGIC: &[u8; 8] = b"DEKFDRV1";
/// Bytes of the header: magic, count, width, `vx0`.
pub const HEADER_BYTES: usize = 8 + 4 + 4 + 4;
/// Floats per record: `dt`, `u`, `z`, the torques.
pub const RECORD_FLOATS: usize = 1 + NU + NY + NW;
/// Bytes per record.
pub const RECORD_BYTES: usize = 4 * RECORD_FLOATS;

/// One step of the drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Time since the previous record [s].
    pub dt: f32,
    /// Input `[steer, omega_fl, omega_fr, omega_rl, omega_rr]` [rad, rad/s].
    pub u: [f32; NU],
    /// Measurement `[yaw_rate, ay, roll_rate, ax]` [rad/s, m/s^2].
    pub z: [f32; NY],
    /// Wheel torques, drive minus brake [N m].
    pub torque: [f32; NW],
}

impl Record {
    /// The record's bytes (little endian, the layout of the module docs).
    pub fn to_bytes(&self) -> [u8; RECORD_BYTES] {
        let mut out = [0u8; RECORD_BYTES];
        let floats = core::iter::once(self.dt).chain(self.u).chain(self.z).chain(self.torque);
        for (chunk, v) in out.chunks_exact_mut(4).zip(floats) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn from_bytes(b: &[u8]) -> Self {
        let f = |i: usize| {
            let mut w = [0u8; 4];
            w.copy_from_slice(&b[4 * i..4 * i + 4]);
            f32::from_le_bytes(w)
        };
        Record {
            dt: f(0),
            u: core::array::from_fn(|i| f(1 + i)),
            z: core::array::from_fn(|i| f(1 + NU + i)),
            torque: core::array::from_fn(|i| f(1 + NU + NY + i)),
        }
    }
}

/// The header's bytes for `n` records starting at speed `vx0` [m/s].
pub fn header_bytes(n: u32, vx0: f32) -> [u8; HEADER_BYTES] {
    let mut out = [0u8; HEADER_BYTES];
    out[..8].copy_from_slice(MAGIC);
    out[8..12].copy_from_slice(&n.to_le_bytes());
    // RECORD_FLOATS is 14: the cast cannot truncate.
    out[12..16].copy_from_slice(&(RECORD_FLOATS as u32).to_le_bytes());
    out[16..20].copy_from_slice(&vx0.to_le_bytes());
    out
}

/// What is wrong with a drive's bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveError {
    /// Shorter than the header, or the magic is not [`MAGIC`].
    NotADrive,
    /// The header's floats per record is not [`RECORD_FLOATS`].
    Width(u32),
    /// The byte count does not match the header's record count.
    Length { records: u32, bytes: usize },
}

impl fmt::Display for DriveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriveError::NotADrive => write!(f, "not a dekf drive (no `DEKFDRV1` header)"),
            DriveError::Width(w) => {
                write!(f, "drive records of {w} floats, expected {RECORD_FLOATS}")
            }
            DriveError::Length { records, bytes } => write!(
                f,
                "drive of {bytes} bytes does not hold the {records} records of its header"
            ),
        }
    }
}

/// A parsed drive: its records, read on demand from the bytes.
#[derive(Clone, Copy, Debug)]
pub struct Drive<'a> {
    body: &'a [u8],
    /// The initial speed [m/s].
    pub vx0: f32,
}

impl<'a> Drive<'a> {
    /// Checks the header and the length.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, DriveError> {
        if bytes.len() < HEADER_BYTES || &bytes[..8] != MAGIC {
            return Err(DriveError::NotADrive);
        }
        let word = |i: usize| [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]];
        let records = u32::from_le_bytes(word(8));
        let width = u32::from_le_bytes(word(12));
        if width as usize != RECORD_FLOATS {
            return Err(DriveError::Width(width));
        }
        let body = &bytes[HEADER_BYTES..];
        if (records as usize).checked_mul(RECORD_BYTES) != Some(body.len()) {
            return Err(DriveError::Length { records, bytes: bytes.len() });
        }
        Ok(Drive { body, vx0: f32::from_le_bytes(word(16)) })
    }

    /// The number of records.
    pub fn len(&self) -> usize {
        self.body.len() / RECORD_BYTES
    }

    /// Whether the drive has no records.
    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }

    /// The records in order.
    pub fn records(&self) -> impl Iterator<Item = Record> + 'a {
        self.body.chunks_exact(RECORD_BYTES).map(Record::from_bytes)
    }
}

/// FNV-1a, 64 bits (Fowler, Noll, Vo): a fingerprint of every step's estimate.
#[derive(Clone, Copy, Debug)]
struct Fnv(u64);

impl Fnv {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }
}

/// The outcome of one replay: the final estimate and a fingerprint of all of them.
#[derive(Clone, Copy, Debug)]
pub struct Outcome {
    /// Steps the filter took.
    pub steps: u32,
    /// Steps the filter refused (numerical failure: its state left as it was).
    pub failed: u32,
    /// FNV-1a over the bits of every step's state, parameters and their standard deviations,
    /// and a marker for each refused step.
    pub fingerprint: u64,
    /// Final state `[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]`.
    pub state: [f32; NX],
    /// Final parameters `[mass, b, hs, iz, ix]` [kg, m, m, kg m^2, kg m^2].
    pub params: [f32; NP],
    /// Their standard deviations.
    pub params_std: [f32; NP],
}

/// Replays `drive` through the thesis van's estimator (module docs).
pub fn replay(drive: &Drive<'_>) -> Result<Outcome, dekf_core::Error> {
    let settings = VehicleSettings::<f32>::thesis_van();
    let mut est = VehicleEstimator::new(FourDof::thesis_van(), &settings, drive.vx0)?;
    let mut fp = Fnv(Fnv::OFFSET);
    let (mut steps, mut failed) = (0u32, 0u32);
    for r in drive.records() {
        let (u, z) = (SVector::from(r.u), SVector::from(r.z));
        if est.step_driven(r.dt, &u, &z, Some(&r.torque)).is_err() {
            failed += 1;
            fp.word(u32::MAX);
            continue;
        }
        steps += 1;
        let e = est.estimate();
        let values = e.state.iter().chain(e.state_std.iter());
        for v in values.chain(e.params.iter()).chain(e.params_std.iter()) {
            fp.word(v.to_bits());
        }
    }
    let e = est.estimate();
    Ok(Outcome {
        steps,
        failed,
        fingerprint: fp.0,
        state: core::array::from_fn(|i| e.state[i]),
        params: core::array::from_fn(|i| e.params[i]),
        params_std: core::array::from_fn(|i| e.params_std[i]),
    })
}

/// The parameters' names, in the order of [`Outcome::params`].
pub const PARAM_NAMES: [&str; NP] = ["mass", "b", "hs", "iz", "ix"];

/// Writes the outcome as `result ...` lines, each value in decimal and as its bits: the
/// lines the host and the target must print alike.
pub fn write_outcome(o: &Outcome, w: &mut dyn fmt::Write) -> fmt::Result {
    writeln!(w, "result steps {} failed {}", o.steps, o.failed)?;
    writeln!(w, "result fingerprint {:016x}", o.fingerprint)?;
    for (i, name) in PARAM_NAMES.iter().enumerate() {
        let (v, s) = (o.params[i], o.params_std[i]);
        writeln!(w, "result {name} {v:.6e} (std {s:.3e}) bits {:08x}", v.to_bits())?;
    }
    for (i, v) in o.state.iter().enumerate() {
        writeln!(w, "result state[{i}] {v:.6e} bits {:08x}", v.to_bits())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    fn record(k: f32) -> Record {
        Record {
            dt: 0.01,
            u: [0.01 * k, 50.0, 50.5, 49.5, 50.0],
            z: [0.1, 1.5 * k, -0.02, -0.3],
            torque: [10.0, -10.0, 250.0, 251.0],
        }
    }

    fn drive_bytes(n: u32) -> Vec<u8> {
        let mut b = header_bytes(n, 17.5).to_vec();
        for k in 0..n {
            // k < 10: exact in f32.
            #[allow(clippy::cast_precision_loss)]
            b.extend_from_slice(&record(k as f32).to_bytes());
        }
        b
    }

    #[test]
    fn a_drive_reads_back_what_was_written() {
        let bytes = drive_bytes(3);
        let d = Drive::parse(&bytes).unwrap();
        assert_eq!((d.len(), d.vx0), (3, 17.5));
        let read: Vec<Record> = d.records().collect();
        assert_eq!(read, [record(0.0), record(1.0), record(2.0)]);
    }

    #[test]
    fn bad_drives_are_errors_that_say_what_is_wrong() {
        assert_eq!(Drive::parse(b"DEKF").unwrap_err(), DriveError::NotADrive);
        let mut bytes = drive_bytes(2);
        bytes[0] = b'X';
        assert_eq!(Drive::parse(&bytes).unwrap_err(), DriveError::NotADrive);
        let mut bytes = drive_bytes(2);
        bytes[12] = 13;
        assert_eq!(Drive::parse(&bytes).unwrap_err(), DriveError::Width(13));
        let mut bytes = drive_bytes(2);
        bytes.pop();
        let e = Drive::parse(&bytes).unwrap_err();
        assert_eq!(e, DriveError::Length { records: 2, bytes: bytes.len() });
        assert!(std::format!("{e}").contains("does not hold the 2 records"), "{e}");
    }

    #[test]
    fn the_replay_fingerprint_sees_every_step() {
        // A short straight drive: a change in one step's measurement changes the fingerprint
        // but not the step count.
        let straight = |ay_at_5: f32| {
            let mut b = header_bytes(10, 20.0).to_vec();
            for k in 0..10 {
                let w = 20.0 / 0.35;
                let ay = if k == 5 { ay_at_5 } else { 0.0 };
                let r = Record {
                    dt: 0.01,
                    u: [0.0, w, w, w, w],
                    z: [0.0, ay, 0.0, 0.0],
                    torque: [0.0; NW],
                };
                b.extend_from_slice(&r.to_bytes());
            }
            b
        };
        let (a, b) = (straight(0.0), straight(0.5));
        let oa = replay(&Drive::parse(&a).unwrap()).unwrap();
        let ob = replay(&Drive::parse(&b).unwrap()).unwrap();
        assert_eq!((oa.steps, oa.failed), (10, 0));
        assert_eq!((ob.steps, ob.failed), (10, 0));
        assert_ne!(oa.fingerprint, ob.fingerprint);
        let mut text = std::string::String::new();
        write_outcome(&oa, &mut text).unwrap();
        assert!(text.starts_with("result steps 10 failed 0\n"), "{text}");
    }
}
