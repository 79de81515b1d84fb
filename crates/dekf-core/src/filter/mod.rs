//! The estimators: a generic EKF ([`ekf`]), the Dual EKF over any [`dual::DualModel`]
//! ([`dual`]), and the vehicle as a dual model with the thesis' settings ([`vehicle`]).

pub mod dual;
pub mod ekf;
pub mod joint;
pub mod vehicle;

use crate::error::Error;
use crate::real::Float;

/// Checks that every value is finite and `> 0` (`strict`) or `>= 0`; the error names `name`.
/// The one sign check of the filter settings.
pub(crate) fn check_sign<T: Float>(v: &[T], name: &'static str, strict: bool) -> Result<(), Error> {
    for x in v {
        let ok = x.is_finite() && if strict { *x > T::ZERO } else { *x >= T::ZERO };
        if !ok {
            return Err(Error::InvalidParameter {
                name,
                value: x.as_f64(),
                rule: if strict { "finite and > 0" } else { "finite and >= 0" },
            });
        }
    }
    Ok(())
}

pub use dual::{
    Convergence, Counters, Drift, DualEkf, DualModel, DualSettings, Freeze, Observation,
    ParamInnovation, ParamJacobian, StepLinearization, StepReport, Transition,
};
pub use ekf::{Correction, CorrectionOptions, CovarianceUpdate, Decision, Ekf, EkfModel};
pub use joint::{JointEkf, JointReport};
pub use vehicle::{
    AccelBias, Coupled, Coupling, DriveTorque, Estimate, Excitation, FixedParams, Independent,
    JointVehicle, RollShare, RollingRadius, SensorNoise, TorqueGain, VehicleEstimator,
    VehicleModel, VehicleReport, VehicleSettings,
};
