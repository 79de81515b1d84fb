//! The vehicle estimator in the arithmetic of `--filter-precision`, with an `f64` interface.
//!
//! The configuration (model and settings, read from TOML in `f64`) is cast once to the
//! estimator's precision ([`FourDof::cast`], [`VehicleSettings::cast`]); each step's inputs
//! are rounded to it at the call and every result leaves it as `f64` (exact from `f32`). In
//! `f32` the estimator does what dekf-core built for an `f32` target does, bit for bit
//! (`scripts/embedded.sh` checks that on a Cortex-M4F).

use crate::cli::FilterPrecision;
use dekf_core::filter::{Estimate, Freeze, VehicleEstimator, VehicleReport, VehicleSettings};
use dekf_core::vehicle::state::{NP, NU, NW, NX, NY};
use dekf_core::vehicle::{FourDof, Integrator, Outputs, Road};
use dekf_core::{Error, Float};
use nalgebra::{SMatrix, SVector};

/// A [`VehicleEstimator`] in `f64` or `f32`.
// One per replay: the f32 variant's unused half (about 3.6 kB) costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum AnyEstimator {
    /// In `f64`.
    F64(VehicleEstimator<f64>),
    /// In `f32`.
    F32(VehicleEstimator<f32>),
}

/// Runs `$body` with `$e` bound to the estimator of either precision.
macro_rules! each {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            AnyEstimator::F64($e) => $body,
            AnyEstimator::F32($e) => $body,
        }
    };
}

impl AnyEstimator {
    /// [`VehicleEstimator::new`] in `precision`.
    pub fn new(
        model: &FourDof<f64>,
        settings: &VehicleSettings<f64>,
        vx0: f64,
        precision: FilterPrecision,
    ) -> Result<Self, Error> {
        Ok(match precision {
            FilterPrecision::F64 => {
                AnyEstimator::F64(VehicleEstimator::new(model.clone(), settings, vx0)?)
            }
            FilterPrecision::F32 => {
                AnyEstimator::F32(VehicleEstimator::new(model.cast(), &settings.cast(), to32(vx0))?)
            }
        })
    }

    /// The estimator's precision.
    pub fn precision(&self) -> FilterPrecision {
        match self {
            AnyEstimator::F64(_) => FilterPrecision::F64,
            AnyEstimator::F32(_) => FilterPrecision::F32,
        }
    }

    /// [`VehicleEstimator::freeze`].
    pub fn freeze(&mut self, frozen: bool) {
        each!(self, e => e.freeze(frozen));
    }

    /// [`VehicleEstimator::freeze_state`].
    pub fn freeze_state(&self) -> Freeze {
        each!(self, e => e.freeze_state())
    }

    /// [`VehicleEstimator::reset_state`].
    pub fn reset_state(&mut self, vx: f64) -> Result<(), Error> {
        match self {
            AnyEstimator::F64(e) => e.reset_state(vx),
            AnyEstimator::F32(e) => e.reset_state(to32(vx)),
        }
    }

    /// [`VehicleEstimator::set_road`].
    pub fn set_road(&mut self, road: Road<f64>) -> Result<(), Error> {
        match self {
            AnyEstimator::F64(e) => e.set_road(road),
            AnyEstimator::F32(e) => e.set_road(road.cast()),
        }
    }

    /// [`VehicleEstimator::step_driven`].
    pub fn step_driven(
        &mut self,
        dt: f64,
        u: &SVector<f64, NU>,
        z: &SVector<f64, NY>,
        torque: Option<&[f64; NW]>,
    ) -> Result<VehicleReport<f64>, Error> {
        match self {
            AnyEstimator::F64(e) => e.step_driven(dt, u, z, torque),
            AnyEstimator::F32(e) => {
                let torque = torque.map(|t| t.map(to32));
                let r = e.step_driven(to32(dt), &u.map(to32), &z.map(to32), torque.as_ref())?;
                Ok(r.cast())
            }
        }
    }

    /// [`VehicleEstimator::estimate`].
    pub fn estimate(&self) -> Estimate<f64> {
        each!(self, e => e.estimate().cast())
    }

    /// [`VehicleEstimator::outputs`].
    pub fn outputs(
        &self,
        u: &SVector<f64, NU>,
        torque: Option<&[f64; NW]>,
        ax_measured: f64,
    ) -> Outputs<f64> {
        match self {
            AnyEstimator::F64(e) => e.outputs(u, torque, ax_measured),
            AnyEstimator::F32(e) => {
                let torque = torque.map(|t| t.map(to32));
                e.outputs(&u.map(to32), torque.as_ref(), to32(ax_measured)).cast()
            }
        }
    }

    /// [`VehicleEstimator::param_cov`].
    pub fn param_cov(&self) -> SMatrix<f64, NP, NP> {
        each!(self, e => e.param_cov().map(Float::as_f64))
    }

    /// [`VehicleEstimator::state_cov`].
    pub fn state_cov(&self) -> SMatrix<f64, NX, NX> {
        each!(self, e => e.state_cov().map(Float::as_f64))
    }

    /// [`VehicleEstimator::reset`].
    pub fn reset(&mut self) {
        each!(self, e => e.reset());
    }

    /// [`VehicleEstimator::road`].
    pub fn road(&self) -> Road<f64> {
        each!(self, e => e.road().cast())
    }

    /// The model the estimator runs, in `f64` (for an `f32` estimator its rounded values).
    pub fn model(&self) -> FourDof<f64> {
        each!(self, e => e.model().cast())
    }

    /// The integrator of its discrete transition.
    pub fn integrator(&self) -> Integrator {
        each!(self, e => match e {
            VehicleEstimator::Coupled(f) => f.model().integrator,
            VehicleEstimator::Independent(f) => f.model().integrator,
        })
    }

    /// Whether `iz` and `ix` are coupled to `m, b, hs` by the parallel-axis theorem
    /// ([`VehicleEstimator::Coupled`]) rather than estimated on their own.
    pub fn is_coupled(&self) -> bool {
        each!(self, e => matches!(e, VehicleEstimator::Coupled(_)))
    }

    /// [`VehicleEstimator::steps`].
    pub fn steps(&self) -> u64 {
        each!(self, e => e.steps())
    }

    /// [`VehicleEstimator::measurement_counts`].
    pub fn measurement_counts(&self) -> [(u64, u64, u64); NY] {
        each!(self, e => e.measurement_counts())
    }
}

/// `f64 -> f32`, to nearest: the boundary of the `f32` estimator.
#[allow(clippy::cast_possible_truncation)]
fn to32(v: f64) -> f32 {
    v as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair() -> (AnyEstimator, AnyEstimator) {
        let model = FourDof::<f64>::thesis_van();
        let settings = VehicleSettings::<f64>::thesis_van();
        let a = AnyEstimator::new(&model, &settings, 20.0, FilterPrecision::F64).unwrap();
        let b = AnyEstimator::new(&model, &settings, 20.0, FilterPrecision::F32).unwrap();
        (a, b)
    }

    #[test]
    fn the_f32_estimator_is_dekf_core_in_f32_and_close_to_f64() {
        let (mut a, mut b) = pair();
        assert_eq!((a.precision(), b.precision()), (FilterPrecision::F64, FilterPrecision::F32));
        let mut direct = VehicleEstimator::<f32>::new(
            FourDof::thesis_van(),
            &VehicleSettings::thesis_van(),
            20.0,
        )
        .unwrap();
        let w = 20.0 / 0.3405;
        let u = SVector::<f64, NU>::from([0.02, w, w, w, w]);
        let z = SVector::<f64, NY>::from([0.1, 1.9, 0.003, 0.05]);
        let torque = [0.0, 0.0, 120.0, 120.0];
        for _ in 0..200 {
            a.step_driven(0.01, &u, &z, Some(&torque)).unwrap();
            b.step_driven(0.01, &u, &z, Some(&torque)).unwrap();
            direct.step_driven(0.01, &u.map(to32), &z.map(to32), Some(&torque.map(to32))).unwrap();
        }
        let (ea, eb, ed) = (a.estimate(), b.estimate(), direct.estimate());
        // The f32 path is the f32 estimator, read out exactly.
        assert_eq!(eb.params, ed.params.map(f64::from));
        assert_eq!(eb.state, ed.state.map(f64::from));
        // ... and it is close to f64.
        for i in 0..NP {
            let rel = (eb.params[i] - ea.params[i]).abs() / ea.params[i];
            assert!(rel < 1e-4, "param {i}: f32 {} against f64 {}", eb.params[i], ea.params[i]);
        }
        let (oa, ob) = (a.outputs(&u, Some(&torque), 0.05), b.outputs(&u, Some(&torque), 0.05));
        assert!((oa.ltr - ob.ltr).abs() < 1e-4, "{} {}", oa.ltr, ob.ltr);
        assert_eq!(a.steps(), b.steps());
        assert!((a.state_cov() - b.state_cov()).norm() < 1e-4 * a.state_cov().norm());
    }

    #[test]
    fn a_refused_f32_step_is_an_error_and_keeps_the_state() {
        let (_, mut b) = pair();
        let before = b.estimate();
        let w = 20.0 / 0.3405;
        let u = SVector::<f64, NU>::from([0.0, w, w, w, w]);
        // Finite in f64, infinite once rounded to f32: refused at the f32 boundary.
        let z = SVector::<f64, NY>::from([0.0, 1e39, 0.0, 0.0]);
        assert!(b.step_driven(0.01, &u, &z, None).is_err());
        assert_eq!(b.estimate(), before);
    }
}
