//! # dekf-core
//!
//! Real-time estimation of vehicle state and inertial parameters with a Dual Extended Kalman
//! Filter, after *Real-time State Estimation and Parameter Identification of Load-carrying
//! Vehicles Using a Dual Kalman Filter* (National Taiwan University, 2024; "the thesis").
//!
//! - [`tire`]: Pacejka Magic Formula (MF 5.2 / PAC2002, MF 6.1 / 6.2), pure and combined slip,
//!   and a `.tir` reader (feature `std`);
//! - [`vehicle`]: the 4-DOF vehicle model (`vx, vy, yaw_rate, roll, roll_rate`), its outputs,
//!   measurement function and exact Jacobians, the parallel-axis parameter coupling and the
//!   discretisations;
//! - [`filter`]: the generic EKF, the Dual EKF (const-generic dimensions) and the vehicle
//!   estimator with the thesis' settings;
//! - [`real`], [`dual`]: the scalar abstraction (`f32`, `f64`, forward-mode dual numbers) the
//!   models are written against.
//!
//! ## Conventions
//! - SI units everywhere (m, s, kg, N, rad). Non-SI units appear only at the boundaries of the
//!   programs that use this crate, with the unit in the name.
//! - Vehicle axes: ISO 8855 (x forward, y left, z up; yaw and roll rates positive by the
//!   right-hand rule, steer angle positive to the left). The thesis writes its equations in
//!   SAE J670 (y right, z down); each equation in [`vehicle`] says how it was carried over.
//!   This is also the convention of the `dekf` log format and of the `.tir` tyre data (ISO-W),
//!   so the only frame change is the rotation of each wheel's velocity into its own frame, in
//!   [`vehicle::four_dof`].
//!
//! ## Features
//! - `std` (default): the `.tir` reader and `std::error::Error`. Without it the crate is
//!   `no_std` and allocation-free; `nostd-check/` proves it in CI, and `embedded/` runs the
//!   `f32` estimator on a Cortex-M4F under QEMU, bit for bit the host's.
//!
//! ## Precision
//! Everything is generic over [`Float`] (`f32`, `f64`). A configuration built in `f64` (a
//! TOML file, say) goes to an `f32` estimator with `cast`, once:
//!
//! ```
//! use dekf_core::filter::{VehicleEstimator, VehicleSettings};
//! use dekf_core::vehicle::FourDof;
//! use nalgebra::SVector;
//!
//! let model = FourDof::<f64>::thesis_van().cast::<f32>();
//! let settings = VehicleSettings::<f64>::thesis_van().cast::<f32>();
//! let mut est = VehicleEstimator::new(model, &settings, 20.0_f32)?;
//! let w = 20.0 / est.model().nominal_rolling_radius();
//! let u = SVector::from([0.0_f32, w, w, w, w]);
//! est.step(0.01, &u, &SVector::from([0.0_f32; 4]))?;
//! assert_eq!(est.steps(), 1);
//! # Ok::<(), dekf_core::Error>(())
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod dual;
pub mod error;
pub mod filter;
pub mod real;
/// The truth simulator: plant, driver, ISO manoeuvres and sensors (feature `sim`).
#[cfg(feature = "sim")]
pub mod sim;
pub mod tire;
pub mod vehicle;

pub use error::Error;
pub use real::{Float, Real};
