//! The 4-DOF vehicle model of thesis section 4.1 (ISO 8855 axes, SI units).
//!
//! - [`state`]: the layouts of states, inputs, parameters and measurements (one place);
//! - [`params`]: fixed vehicle data and the estimable inertial parameters;
//! - [`four_dof`]: `f(x, u, p)`, `h(x, u, p)` and the derived outputs;
//! - [`jacobian`]: exact Jacobians by forward-mode automatic differentiation;
//! - [`discretize`]: forward Euler (the thesis) and RK4, with discrete Jacobians;
//! - [`road`]: the road's grade and bank as a known input;
//! - [`mount`]: the IMU's mounting orientation (its axes turned on the body);
//! - [`mount_fit`]: that orientation found from a drive's IMU and wheel speeds;
//! - [`coupling`]: inertias from mass and CoG by the parallel-axis theorem (section 4.3.2).

pub mod coupling;
pub mod discretize;
pub mod four_dof;
pub mod jacobian;
pub mod mount;
#[cfg(feature = "std")]
pub mod mount_fit;
pub mod params;
pub mod road;
pub mod state;

pub use coupling::{coupled_inertias, estimated_inertias, Load, LoadInertia, LoadShape};
pub use discretize::{DiscreteStep, Integrator};
pub use four_dof::{FourDof, Outputs};
pub use jacobian::{Linearization, RollShareSeed};
pub use mount::ImuRotation;
#[cfg(feature = "std")]
pub use mount_fit::{MountEstimate, MountFit, MountFitError, MountFitSettings};
pub use params::{Inertial, ModelForm, VehicleParams};
pub use road::{Road, MAX_ROAD_ANGLE};
