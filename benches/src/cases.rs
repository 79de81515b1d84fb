//! The benchmarked operations, each a value that performs one unit of work per
//! [`Case::run_one`] on the next sample of the drive. The criterion suites and the callgrind
//! driver run exactly these, so their numbers describe the same code.

use crate::drive::{Cycle, Drive, Sample};
use crate::peers::{NaiveEkf, TkVehicle};
use dekf_core::filter::{
    CorrectionOptions, Coupling, Ekf, FixedParams, StepLinearization, VehicleEstimator,
    VehicleSettings,
};
use dekf_core::tire::{SlipMode, TireInput};
use dekf_core::vehicle::state::{sx, NU, NX, NY};
use dekf_core::vehicle::Integrator;
use dekf_core::Float;
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

/// One unit of benchmarked work.
pub trait Case {
    /// Performs it on the next sample (cycling through the drive).
    fn run_one(&mut self);
    /// Steps that failed so far (filters; zero for the model cases).
    fn failures(&self) -> u64 {
        0
    }
}

/// What the model cases compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelOp {
    /// `FourDof::eval` in plain floats: `f`, `h` and the outputs.
    Eval,
    /// `FourDof::linearize`: `f`, `h` and the six Jacobians (one 15-direction dual pass).
    Linearize,
    /// `FourDof::step_linearized` (Euler): `x_k`, `F`, `G`.
    StepLinearized,
}

/// The model on the drive's true states and parameters.
#[derive(Debug)]
pub struct ModelCase<T: Float> {
    drive: Drive<T>,
    op: ModelOp,
    cycle: Cycle,
}

impl<T: Float> ModelCase<T> {
    /// The model operation `op` over `drive`.
    pub fn new(drive: Drive<T>, op: ModelOp) -> Self {
        let cycle = Cycle::new(drive.samples.len());
        Self { drive, op, cycle }
    }
}

impl<T: Float> Case for ModelCase<T> {
    #[inline]
    fn run_one(&mut self) {
        let (i, _) = self.cycle.next_index();
        let d = &self.drive;
        let s = black_box(&d.samples[i]);
        match self.op {
            ModelOp::Eval => {
                black_box(d.model.eval(&s.x, &s.u, &d.p_true));
            }
            ModelOp::Linearize => {
                black_box(d.model.linearize(&s.x, &s.u, &d.p_true));
            }
            ModelOp::StepLinearized => {
                black_box(d.model.step_linearized(&s.x, &s.u, &d.p_true, d.dt, Integrator::Euler));
            }
        }
    }
}

/// One tyre evaluation of the thesis tyre at the drive's operating points.
#[derive(Debug)]
pub struct TireCase<T: Float> {
    tire: dekf_core::tire::MagicFormula<T>,
    inputs: Vec<TireInput<T>>,
    mode: SlipMode,
    cycle: Cycle,
}

impl<T: Float> TireCase<T> {
    /// The tyre in `mode` over the wheels of `drive`.
    pub fn new(drive: &Drive<T>, mode: SlipMode) -> Self {
        let inputs = drive.tire_inputs();
        let cycle = Cycle::new(inputs.len());
        Self { tire: dekf_core::tire::thesis_van(), inputs, mode, cycle }
    }
}

impl<T: Float> Case for TireCase<T> {
    #[inline]
    fn run_one(&mut self) {
        let (i, _) = self.cycle.next_index();
        black_box(self.tire.eval(black_box(&self.inputs[i]), self.mode));
    }
}

/// Which estimator a [`FilterCase`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    /// dekf's Dual EKF, parallel-axis coupled parameters `[m, b, hs]`, parameter filter on.
    DualCoupled,
    /// dekf's Dual EKF, coupled, with one model linearisation per step
    /// ([`dekf_core::filter::StepLinearization::Shared`]).
    DualCoupledShared,
    /// dekf's Dual EKF, five independent parameters, parameter filter on.
    DualIndependent,
    /// dekf's Dual EKF as [`Self::DualCoupled`] on the model the filterpy peer's NumPy model
    /// implements (`tools/vehicle_reference.py`: pure slip, no steering lag, no longitudinal
    /// tyre relaxation), so that the filterpy ratio compares the same model (the default model
    /// has combined slip since session 9, which costs about 40 % more per evaluation).
    DualCoupledPure,
    /// dekf's `VehicleEstimator` (coupled) with `freeze(true)`: the state filter alone.
    EstimatorFrozen,
    /// dekf's plain `filter::Ekf` over `filter::FixedParams`.
    Ekf,
    /// typed-kalman's EKF, straightforward traits (Jacobian and value evaluated separately).
    TypedKalman,
    /// typed-kalman's EKF, the dual evaluation's value reused (same model work as dekf).
    TypedKalmanReuse,
    /// The plain nalgebra EKF.
    Naive,
}

/// typed-kalman's filter, the model, `Q` `(NX x NX)` and `R` `(NY x NY)`.
type TkParts<T> =
    (typed_kalman::Ekf<NX, T>, FixedParams<T>, SMatrix<T, NX, NX>, SMatrix<T, NY, NY>);

enum Filter<T: Float> {
    Estimator(Box<VehicleEstimator<T>>),
    Ekf(Box<(Ekf<T, NX, NY>, FixedParams<T>)>),
    Tk(Box<TkParts<T>>),
    Naive(Box<NaiveEkf<T>>),
}

/// One filter step (predict and correct) per call, on the drive's inputs and measurements.
/// At the end of the drive the filter starts over (reset to its initial state).
pub struct FilterCase<T: Float> {
    drive: Drive<T>,
    kind: FilterKind,
    filter: Filter<T>,
    cycle: Cycle,
    u_prev: [T; NU],
    failures: u64,
}

impl<T: Float> core::fmt::Debug for FilterCase<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("FilterCase").field("kind", &self.kind).finish_non_exhaustive()
    }
}

fn diag<T: Float, const N: usize>(v: &[T; N]) -> SMatrix<T, N, N> {
    SMatrix::from_diagonal(&SVector::from_column_slice(v))
}

impl<T: Float> FilterCase<T> {
    /// The filter `kind` over `drive`, with dekf's thesis-van settings (the same `P0`, `Q`
    /// and `R` for every peer).
    pub fn new(drive: Drive<T>, kind: FilterKind) -> Result<Self, dekf_core::Error> {
        let mut settings = VehicleSettings::<T>::thesis_van();
        if kind == FilterKind::DualIndependent {
            settings.coupling = Coupling::Independent;
        }
        // Each kind names its linearisation (the default is shared since session 7).
        settings.linearization = if kind == FilterKind::DualCoupledShared {
            StepLinearization::Shared
        } else {
            StepLinearization::Separate
        };
        let first = drive.samples.first().copied().unwrap_or(Sample {
            x: [T::ZERO; NX],
            u: [T::ZERO; NU],
            z: [T::ZERO; NY],
        });
        let vx0 = first.x[sx::VX];
        let mut x0 = SVector::<T, NX>::zeros();
        x0[sx::VX] = vx0;
        let p0 = diag(&core::array::from_fn(|i| settings.state_std0[i] * settings.state_std0[i]));
        let q = diag(&core::array::from_fn(|i| settings.qs[i] * drive.dt));
        let r = settings.noise.r();
        let fixed = FixedParams {
            model: drive.model.clone(),
            integrator: Integrator::Euler,
            p: drive.p_initial,
        };
        let filter = match kind {
            FilterKind::DualCoupled
            | FilterKind::DualCoupledShared
            | FilterKind::DualIndependent
            | FilterKind::DualCoupledPure
            | FilterKind::EstimatorFrozen => {
                let mut model = drive.model.clone();
                if kind == FilterKind::DualCoupledPure {
                    model.vehicle.slip_mode = SlipMode::Pure;
                    model.vehicle.steering_lag = T::ZERO;
                    model.vehicle.longitudinal_relaxation = false;
                }
                let mut e = VehicleEstimator::new(model, &settings, vx0)?;
                if kind == FilterKind::EstimatorFrozen {
                    e.freeze(true);
                }
                Filter::Estimator(Box::new(e))
            }
            FilterKind::Ekf => Filter::Ekf(Box::new((
                Ekf { x: x0, p: p0, q, r, options: CorrectionOptions::default() },
                fixed,
            ))),
            FilterKind::TypedKalman | FilterKind::TypedKalmanReuse => Filter::Tk(Box::new((
                typed_kalman::Ekf::new(x0, p0),
                fixed,
                q,
                SMatrix::from_diagonal(&r),
            ))),
            FilterKind::Naive => Filter::Naive(Box::new(NaiveEkf {
                model: drive.model.clone(),
                params: drive.p_initial,
                x: x0,
                P: p0,
                Q: q,
                R: SMatrix::from_diagonal(&r),
            })),
        };
        let cycle = Cycle::new(drive.samples.len());
        Ok(Self { drive, kind, filter, cycle, u_prev: first.u, failures: 0 })
    }

    fn restart(&mut self) {
        let first = self.drive.samples[0];
        self.u_prev = first.u;
        let mut x0 = SVector::<T, NX>::zeros();
        x0[sx::VX] = first.x[sx::VX];
        let s = VehicleSettings::<T>::thesis_van();
        let p0 = diag(&core::array::from_fn(|i| s.state_std0[i] * s.state_std0[i]));
        match &mut self.filter {
            Filter::Estimator(e) => {
                e.reset();
                if self.kind == FilterKind::EstimatorFrozen {
                    e.freeze(true);
                }
            }
            Filter::Ekf(b) => {
                b.0.x = x0;
                b.0.p = p0;
            }
            Filter::Tk(b) => b.0 = typed_kalman::Ekf::new(x0, p0),
            Filter::Naive(n) => {
                n.x = x0;
                n.P = p0;
            }
        }
    }

    /// The current state estimate `(NX)`.
    pub fn state(&self) -> SVector<T, NX> {
        match &self.filter {
            Filter::Estimator(e) => e.estimate().state,
            Filter::Ekf(b) => b.0.x,
            Filter::Tk(b) => *b.0.state(),
            Filter::Naive(n) => n.x,
        }
    }
}

impl<T: Float> Case for FilterCase<T> {
    #[inline]
    fn run_one(&mut self) {
        let (i, wrapped) = self.cycle.next_index();
        if wrapped {
            self.restart();
        }
        let s = *black_box(&self.drive.samples[i]);
        let dt = self.drive.dt;
        let (u, z) = (s.u_vec(), s.z_vec());
        let ok = match &mut self.filter {
            Filter::Estimator(e) => black_box(e.step(dt, &u, &z)).is_ok(),
            Filter::Ekf(b) => {
                let (ekf, model) = &mut **b;
                let up = SVector::from_column_slice(&self.u_prev);
                ekf.predict(model, &up, dt).is_ok() && ekf.correct(model, &u, &z).is_ok()
            }
            Filter::Tk(b) => {
                let (ekf, model, q, r) = &mut **b;
                let reuse = self.kind == FilterKind::TypedKalmanReuse;
                ekf.predict(&TkVehicle::new(model, self.u_prev, reuse), q, dt);
                black_box(ekf.update(&TkVehicle::new(model, s.u, reuse), &z, r)).is_ok()
            }
            Filter::Naive(n) => n.step(dt, &self.u_prev, &s.u, &z),
        };
        if !ok {
            self.failures += 1;
        }
        self.u_prev = s.u;
        black_box(&self.filter);
    }

    fn failures(&self) -> u64 {
        self.failures
    }
}
