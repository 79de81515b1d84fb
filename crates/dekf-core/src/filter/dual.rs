//! The Dual Extended Kalman Filter (Wan & Nelson, "Dual extended Kalman filter methods", in
//! *Kalman Filtering and Neural Networks*, Haykin ed., 2001, ch. 5; thesis section 3.3).
//!
//! Two EKFs share one measurement stream: a parameter filter (random walk) and a state filter.
//! Each step runs, in the thesis' order (eq. 3.35-3.44, with errata 1-6 of `NOTES.md`):
//!
//! 1. parameter prediction: `p- = p`, `Pp- = Pp + Qp`, then `Qp <- lambda Qp` (eq. 4.62);
//! 2. state prediction: `x- = f(x, u, p-)`, `Ps- = F Ps F^T + Qs` (erratum 2);
//! 3. state correction: `Ks = Ps- Hs^T (Hs Ps- Hs^T + R)^-1`, `x = x- + Ks e` with the
//!    innovation `e = y - h(x-, p-)` (erratum 1, 5);
//! 4. parameter correction with the same innovation (erratum 6): `Hp = dh(x-(p), p)/dp`,
//!    `Kp = Pp- Hp^T (Hp Pp- Hp^T + R)^-1`, `p = p- + Kp e`.
//!
//! `Hp` is the total derivative of the predicted measurement with respect to the parameters,
//! `Hp = Hs dx-/dp + dh/dp`. The direct term `dh/dp` is kept (the thesis' eq. 3.47 drops it,
//! but `ay = sum Fy / m` depends on the mass directly). Two forms of `dx-/dp`
//! ([`ParamJacobian`]):
//! - one-step (thesis eq. 3.47): `dx-/dp = df/dp` at the previous estimate;
//! - recurrent (Wan & Nelson eq. 5.40-5.42): the sensitivity of the state estimate to the
//!   parameters is carried through the state filter,
//!   `dx-_k/dp = F dx_{k-1}/dp + df/dp`, `dx_k/dp = (I - Ks Hs) dx-_k/dp - Ks dh/dp`
//!   (the gain's own dependence on `p` neglected, as Wan & Nelson do).
//!
//! Step 2 linearises the model at the previous estimate and step 3 at the prediction, as
//! the textbook EKF does. [`StepLinearization::Shared`] linearises once per step instead:
//! step 3's evaluation at the prediction also gives the drift there, and the next step 2
//! starts from it to first order in the correction ([`Drift`]).
//!
//! Production safeguards, each documented at its setting in [`DualSettings`]: Joseph-form
//! covariance updates and symmetrisation; per-component chi-square gating (shared by both
//! filters); missing (NaN) components skipped; parameter bounds and variance floors and
//! ceilings; an excitation gate per parameter ([`DualModel::excitation`]) applied by zeroing
//! that parameter's gain row (the Joseph form keeps the covariance exact for such a gain);
//! freezing by the caller or automatically on convergence ([`Convergence`]).
//!
//! Failure is atomic: every quantity of a step is computed into locals and committed only
//! when all of them are finite and every factorisation succeeded. An `Err` leaves the filter
//! exactly as it was. `step` allocates nothing (all matrices are stack-allocated).

use super::ekf::{
    all_finite, corrected_cov, gain, gate, innovation_cov, mask, symmetrize, CovarianceUpdate,
    Decision,
};
use crate::error::Error;
use crate::real::{Float, Real};
use nalgebra::{SMatrix, SVector};

/// One discrete transition of a [`DualModel`] with its Jacobians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<T: Float, const NX: usize, const NP: usize> {
    /// `x_k = f(x_{k-1}, u, p)` `(NX)`.
    pub x: SVector<T, NX>,
    /// `F = df/dx` `(NX x NX)`.
    pub f_x: SMatrix<T, NX, NX>,
    /// `df/dp` `(NX x NP)`.
    pub f_p: SMatrix<T, NX, NP>,
    /// Process noise of this step in addition to the settings' `qs dt` `(NX x NX)`, e.g. the
    /// noise of measured inputs mapped through `df/du`: `Gu Su Gu^T`. Zero if none.
    pub q_input: SMatrix<T, NX, NX>,
}

impl<T: Float, const NX: usize, const NP: usize> Transition<T, NX, NP> {
    /// A transition without additional process noise.
    pub fn new(x: SVector<T, NX>, f_x: SMatrix<T, NX, NX>, f_p: SMatrix<T, NX, NP>) -> Self {
        Self { x, f_x, f_p, q_input: SMatrix::zeros() }
    }
}

/// A measurement prediction of a [`DualModel`] with its Jacobians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation<T: Float, const NX: usize, const NY: usize, const NP: usize> {
    /// `y = h(x, u, p)` `(NY)`.
    pub y: SVector<T, NY>,
    /// `Hs = dh/dx` `(NY x NX)`.
    pub h_x: SMatrix<T, NY, NX>,
    /// `dh/dp` `(NY x NP)` (direct dependence).
    pub h_p: SMatrix<T, NY, NP>,
    /// Measurement noise variances of this step in addition to the settings' `r` `(NY)`, e.g.
    /// the noise of measured inputs mapped through `dh/du` (the diagonal of `Hu Su Hu^T`).
    /// Zero if none.
    pub r_input: SVector<T, NY>,
    /// Which channels may update the parameters (the state filter fuses every channel it
    /// gates in). A channel whose parameter information is known to be dominated by model
    /// error is withheld from the parameter filter this way; its `h_p` still enters the
    /// recurrent sensitivity, since the state update it makes does depend on the parameters.
    pub informs_params: [bool; NY],
}

impl<T: Float, const NX: usize, const NY: usize, const NP: usize> Observation<T, NX, NY, NP> {
    /// An observation without additional measurement noise, every channel informing the
    /// parameters.
    pub fn new(y: SVector<T, NY>, h_x: SMatrix<T, NY, NX>, h_p: SMatrix<T, NY, NP>) -> Self {
        Self { y, h_x, h_p, r_input: SVector::zeros(), informs_params: [true; NY] }
    }
}

/// A first-order model of a continuous-time drift `dx/dt = f(x, u, p)` about the point
/// `(x0, u, p0)`, for the shared linearisation ([`StepLinearization::Shared`]):
/// `f(x, u, p) ~ f0 + A (x - x0) + B (p - p0)`.
///
/// The next step's prediction holds the same input `u` (zero-order hold), so only the
/// state and the parameters move away from the point, by the correction of the step that
/// evaluated it. [`Drift::euler`] discretises it by forward Euler (thesis eq. 3.10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drift<T: Float, const NX: usize, const NP: usize> {
    /// The state of the point `(NX)`.
    pub x0: SVector<T, NX>,
    /// The parameters of the point `(NP)`.
    pub p0: SVector<T, NP>,
    /// `f0 = f(x0, u, p0)` `(NX)`.
    pub f0: SVector<T, NX>,
    /// `A = df/dx` at the point `(NX x NX)`.
    pub f_x: SMatrix<T, NX, NX>,
    /// `B = df/dp` at the point `(NX x NP)`.
    pub f_p: SMatrix<T, NX, NP>,
    /// The input noise's share of the process noise per squared second, `Bu Su Bu^T` with
    /// `Bu = df/du` `(NX x NX)`: one Euler step of length `dt` adds `dt^2` times it (zero if
    /// none).
    pub q_input: SMatrix<T, NX, NX>,
}

impl<T: Float, const NX: usize, const NP: usize> Drift<T, NX, NP> {
    /// The forward-Euler transition over `dt` from `(x, p)`: `x_k = x + dt f~(x, p)` with the
    /// first-order drift `f~`, `F = I + dt A`, `dx_k/dp = dt B`, input noise `dt^2 Bu Su Bu^T`.
    pub fn euler(&self, x: &SVector<T, NX>, p: &SVector<T, NP>, dt: T) -> Transition<T, NX, NP> {
        let f = self.f0 + self.f_x * (x - self.x0) + self.f_p * (p - self.p0);
        Transition {
            x: x + f * dt,
            f_x: SMatrix::identity() + self.f_x * dt,
            f_p: self.f_p * dt,
            q_input: self.q_input * (dt * dt),
        }
    }
}

/// How many times a step linearises the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StepLinearization {
    /// Twice, as the textbook EKF does: the prediction at the previous estimate
    /// (`f`, `F` at `x_{k-1}`), the correction at the prediction (`h`, `H` at `x-_k`).
    #[default]
    Separate,
    /// Once: the correction's evaluation at `x-_k` also returns the drift there
    /// ([`DualModel::observation_and_drift`]), and the next prediction starts from it to first
    /// order in the correction, `f(x_k) ~ f(x-_k) + A (x_k - x-_k) + B (p_k - p-_k)`, with
    /// `F` at `x-_k`. The error is second order in the correction `Ks e` (its size is the
    /// state's uncertainty, not its motion). Falls back to [`DualModel::transition`] on the
    /// first step, after a reset, and for models that return no drift. For models that are
    /// costly to evaluate against the covariance algebra it halves the cost of a step.
    Shared,
}

impl StepLinearization {
    /// Every variant.
    pub const ALL: [StepLinearization; 2] =
        [StepLinearization::Separate, StepLinearization::Shared];

    /// The name used in configuration files and the Python package.
    pub fn name(self) -> &'static str {
        match self {
            StepLinearization::Separate => "separate",
            StepLinearization::Shared => "shared",
        }
    }

    /// The variant of a [`StepLinearization::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// A system for dual estimation: state `x` `(NX)`, input `u` `(NU)`, measurement `y` `(NY)`,
/// unknown constant parameters `p` `(NP)`.
pub trait DualModel<T: Float, const NX: usize, const NU: usize, const NY: usize, const NP: usize> {
    /// One step of length `dt` [s] and its Jacobians.
    fn transition(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
        p: &SVector<T, NP>,
        dt: T,
    ) -> Result<Transition<T, NX, NP>, Error>;

    /// The measurement prediction and its Jacobians.
    fn observation(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
        p: &SVector<T, NP>,
    ) -> Result<Observation<T, NX, NY, NP>, Error>;

    /// The measurement prediction and, from the same evaluation, the drift at the same point
    /// for the next step's prediction ([`StepLinearization::Shared`]). The default returns no
    /// drift (every step then calls [`Self::transition`]); a continuous-time model discretised
    /// by forward Euler returns it when `f` and `h` come from one evaluation.
    #[allow(clippy::type_complexity)]
    fn observation_and_drift(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
        p: &SVector<T, NP>,
    ) -> Result<(Observation<T, NX, NY, NP>, Option<Drift<T, NX, NP>>), Error> {
        Ok((self.observation(x, u, p)?, None))
    }

    /// Which parameters the data of this step can inform (the excitation gate). `x_prev` is
    /// the previous estimate, `x_pred` the prediction, `y_pred` the predicted measurement.
    /// Default: all of them.
    fn excitation(
        &self,
        _x_prev: &SVector<T, NX>,
        _x_pred: &SVector<T, NX>,
        _y_pred: &SVector<T, NY>,
        _dt: T,
    ) -> [bool; NP] {
        [true; NP]
    }

    /// Which channels may update each parameter (`[parameter][channel]`), beyond
    /// [`Observation::informs_params`]: a `false` entry zeroes that element of the parameter
    /// gain (the Joseph form keeps the covariance exact for such a gain). For a parameter that
    /// one channel would learn from its own model error. Default: every channel.
    fn param_channels(&self) -> [[bool; NY]; NP] {
        [[true; NY]; NP]
    }

    /// Which parameters' uncertainty the state filter considers
    /// ([`DualSettings::consider_params`]). Default: all of them.
    fn considered(&self) -> [bool; NP] {
        [true; NP]
    }
}

/// The checks of one step's data, shared by the dual and the joint filter: `dt` finite and
/// positive, every input finite, and no measurement infinite (NaN means missing).
pub(crate) fn check_step_inputs<T: Float, const NU: usize, const NY: usize>(
    dt: T,
    u: &SVector<T, NU>,
    z: &SVector<T, NY>,
) -> Result<(), Error> {
    if !(dt.is_finite() && dt > T::ZERO) {
        return Err(Error::InvalidTimeStep { dt: dt.as_f64() });
    }
    if !all_finite(u) {
        return Err(Error::NonFinite { what: "input u" });
    }
    if z.iter().any(|v| !v.is_finite() && !Float::is_nan(*v)) {
        return Err(Error::NonFinite { what: "measurement z (infinite)" });
    }
    Ok(())
}

/// The gate's consecutive-rejection limit ([`DualSettings::gate_max_consecutive`]), shared by
/// the dual and the joint filter: a channel rejected `max` times in a row (`rejected_run`,
/// updated here) is fused anyway, with its innovation `z - y` put into `e`. Returns which
/// channels were forced this step. `max = 0`: no limit.
pub(crate) fn force_after_rejections<T: Float, const NY: usize>(
    decisions: &mut [Decision; NY],
    e: &mut SVector<T, NY>,
    z: &SVector<T, NY>,
    y: &SVector<T, NY>,
    rejected_run: &mut [u32; NY],
    max: u32,
) -> [bool; NY] {
    let mut forced = [false; NY];
    for i in 0..NY {
        match decisions[i] {
            Decision::Rejected => {
                if max > 0 && rejected_run[i] >= max {
                    decisions[i] = Decision::Used;
                    e[i] = z[i] - y[i];
                    forced[i] = true;
                    rejected_run[i] = 0;
                } else {
                    rejected_run[i] = rejected_run[i].saturating_add(1);
                }
            }
            Decision::Used => rejected_run[i] = 0,
            Decision::Missing => {}
        }
    }
    forced
}

/// Which derivative of the predicted state with respect to the parameters the parameter
/// filter uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ParamJacobian {
    /// `dx-/dp = df/dp` (thesis eq. 3.47).
    OneStep,
    /// Wan & Nelson's recurrent derivative through the state filter.
    #[default]
    Recurrent,
}

/// The covariance of the innovation as the parameter filter sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ParamInnovation {
    /// `Hp Pp- Hp^T + R`: the thesis' choice (`sigma_p = sigma_s`, section 5.3.2). It treats the
    /// state estimate as exact, which makes the parameter filter overconfident whenever the
    /// state uncertainty `Hs Ps- Hs^T` is not small against `R`.
    MeasurementNoise,
    /// `Hp Pp- Hp^T + Hs Ps- Hs^T + R`: the innovation's full covariance (state and
    /// measurement uncertainty).
    #[default]
    WithStateCovariance,
}

/// The automatic freeze of the parameter filter (the thesis' partial switch-off, Fig. 5-2).
///
/// Criterion: every parameter's standard deviation is below `rel_std` times its value (or
/// below `abs_std` where that is larger), continuously for `hold_steps` parameter updates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence<T: Float, const NP: usize> {
    /// Relative standard deviation threshold per parameter [-].
    pub rel_std: SVector<T, NP>,
    /// Absolute standard deviation threshold per parameter (parameter units).
    pub abs_std: SVector<T, NP>,
    /// Consecutive steps the criterion must hold.
    pub hold_steps: u32,
}

/// Settings of the Dual EKF (dimension-generic). Units are those of the state, parameter and
/// measurement vectors of the model; [`crate::filter::vehicle`] builds them for the vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct DualSettings<T: Float, const NX: usize, const NY: usize, const NP: usize> {
    /// Initial state covariance (diagonal) `(NX)`.
    pub ps0: SVector<T, NX>,
    /// State process noise spectral density (diagonal), per second: `Qs = qs dt` `(NX)`.
    pub qs: SVector<T, NX>,
    /// Measurement noise variances (diagonal `R`, eq. 5.1) `(NY)`, shared by both filters.
    pub r: SVector<T, NY>,
    /// Initial parameter covariance `Pp0` (diagonal) `(NP)` (NOTES.md item 4).
    pub pp0: SVector<T, NP>,
    /// Initial parameter random-walk noise per step `Qp0` (diagonal) `(NP)`.
    pub qp0: SVector<T, NP>,
    /// Decay of `Qp` per step, `Qp(k+1) = lambda Qp(k)` (eq. 4.62). In `(0, 1]`.
    pub lambda: T,
    /// Floor of the decayed `Qp` (diagonal), so the filter can still track slow changes.
    pub qp_min: SVector<T, NP>,
    /// Lower bound of each parameter (physical range).
    pub p_min: SVector<T, NP>,
    /// Upper bound of each parameter.
    pub p_max: SVector<T, NP>,
    /// Floor of each parameter variance (keeps the filter from becoming overconfident).
    pub var_min: SVector<T, NP>,
    /// Ceiling of each parameter variance (keeps a poorly excited parameter bounded).
    pub var_max: SVector<T, NP>,
    /// Per-component chi-square gate (1 degree of freedom), shared by both filters.
    pub gate: T,
    /// A component rejected this many consecutive steps is fused on the next one regardless
    /// of the gate (0: no limit). A gate rejects isolated outliers; a persistent disagreement
    /// is the model or the state being off, and locking the data out would let the filter
    /// diverge. Such forced fusions are counted in [`Counters::forced`].
    pub gate_max_consecutive: u32,
    /// Covariance update form of both filters.
    pub covariance: CovarianceUpdate,
    /// Parameter Jacobian form.
    pub param_jacobian: ParamJacobian,
    /// Innovation covariance of the parameter filter.
    pub param_innovation: ParamInnovation,
    /// Scale of `R` in the parameter filter (`>= 1`; 1 = the thesis' `sigma_p = sigma_s`).
    pub param_r_scale: T,
    /// Whether the state filter considers the parameters' uncertainty: its measurement noise
    /// gains the diagonal of `H_p P_p H_p^T` (a Schmidt "consider" filter, Schmidt 1966;
    /// Simon 2006 sec. 7.6, here without the state-parameter cross covariance). Without it
    /// the state filter treats the parameters as exact, and an innovation that a parameter
    /// error causes goes into the states (a bias state absorbs it in full); with it the state
    /// filter's gain on such a channel falls while the parameter is uncertain and the
    /// parameter filter takes the innovation. The parameter filter's own innovation
    /// covariance is unchanged.
    pub consider_params: bool,
    /// Automatic freeze on convergence (`None`: never freeze by itself).
    pub convergence: Option<Convergence<T, NP>>,
    /// Model linearisations per step.
    pub linearization: StepLinearization,
}

impl<T: Float, const NX: usize, const NY: usize, const NP: usize> DualSettings<T, NX, NY, NP> {
    /// Checks shapes of the ranges, positivity of variances and `0 < lambda <= 1`.
    pub fn validate(&self) -> Result<(), Error> {
        let pos = super::check_sign::<T>;
        pos(self.ps0.as_slice(), "ps0", true)?;
        pos(self.qs.as_slice(), "qs", false)?;
        pos(self.r.as_slice(), "r", true)?;
        pos(self.pp0.as_slice(), "pp0", true)?;
        pos(self.qp0.as_slice(), "qp0", false)?;
        pos(self.qp_min.as_slice(), "qp_min", false)?;
        pos(self.var_min.as_slice(), "var_min", false)?;
        pos(self.var_max.as_slice(), "var_max", true)?;
        if !(self.lambda > T::ZERO && self.lambda <= T::ONE) {
            return Err(Error::InvalidParameter {
                name: "lambda",
                value: self.lambda.as_f64(),
                rule: "in (0, 1]",
            });
        }
        if !(self.param_r_scale > T::ZERO && self.param_r_scale.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "param_r_scale",
                value: self.param_r_scale.as_f64(),
                rule: "finite and > 0",
            });
        }
        if !(self.gate > T::ZERO) {
            return Err(Error::InvalidParameter {
                name: "gate",
                value: self.gate.as_f64(),
                rule: "> 0",
            });
        }
        for i in 0..NP {
            if !(self.p_min[i] < self.p_max[i]) {
                return Err(Error::InvalidParameter {
                    name: "p_min/p_max",
                    value: self.p_min[i].as_f64(),
                    rule: "p_min < p_max",
                });
            }
            if !(self.var_min[i] <= self.var_max[i]) {
                return Err(Error::InvalidParameter {
                    name: "var_min/var_max",
                    value: self.var_min[i].as_f64(),
                    rule: "var_min <= var_max",
                });
            }
        }
        Ok(())
    }
}

/// Why the parameter filter is not updating.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Freeze {
    /// Running.
    Active,
    /// Frozen by the caller ([`DualEkf::freeze`]).
    ByCaller,
    /// Frozen by itself on convergence ([`Convergence`]) at the given step.
    Converged {
        /// Step count at which it froze.
        at_step: u64,
    },
}

/// Counters since construction or [`DualEkf::reset`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counters<const NY: usize, const NP: usize> {
    /// Successful steps.
    pub steps: u64,
    /// Steps that returned an error (the filter was left unchanged).
    pub failed_steps: u64,
    /// Per measurement component: fused.
    pub used: [u64; NY],
    /// Per measurement component: missing (NaN) and skipped.
    pub missing: [u64; NY],
    /// Per measurement component: rejected by the gate.
    pub rejected: [u64; NY],
    /// Per measurement component: fused past the gate after
    /// [`DualSettings::gate_max_consecutive`] rejections (also counted in `used`).
    pub forced: [u64; NY],
    /// Per parameter: steps in which it was updated.
    pub param_updates: [u64; NP],
    /// Per parameter: the first step at which its convergence criterion held (if ever).
    pub converged_at: [Option<u64>; NP],
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport<T: Float, const NY: usize, const NP: usize> {
    /// Innovation `y - h(x-, p-)` (zero where not fused) `(NY)`.
    pub innovation: SVector<T, NY>,
    /// Innovation variance of the state filter, `S_ii` `(NY)`.
    pub innovation_var: SVector<T, NY>,
    /// Per-component NIS `e_i^2 / S_ii`.
    pub nis_each: SVector<T, NY>,
    /// Joint NIS of the state filter over the fused components.
    pub nis: T,
    /// Number of fused components.
    pub used: usize,
    /// Decision per measurement component.
    pub decisions: [Decision; NY],
    /// Which parameters were updated this step.
    pub params_updated: [bool; NP],
    /// The parameter filter's state after the step.
    pub freeze: Freeze,
}

impl<T: Float, const NY: usize, const NP: usize> StepReport<T, NY, NP> {
    /// The same report in another float type (`f64 -> f32` rounds to nearest).
    pub fn cast<U: Float>(&self) -> StepReport<U, NY, NP> {
        let c = |v: T| U::of(v.as_f64());
        StepReport {
            innovation: self.innovation.map(c),
            innovation_var: self.innovation_var.map(c),
            nis_each: self.nis_each.map(c),
            nis: c(self.nis),
            used: self.used,
            decisions: self.decisions,
            params_updated: self.params_updated,
            freeze: self.freeze,
        }
    }
}

/// The Dual EKF over a [`DualModel`].
#[derive(Clone, Debug)]
pub struct DualEkf<T: Float, M, const NX: usize, const NU: usize, const NY: usize, const NP: usize>
{
    model: M,
    settings: DualSettings<T, NX, NY, NP>,
    x0: SVector<T, NX>,
    p0: SVector<T, NP>,
    x: SVector<T, NX>,
    ps: SMatrix<T, NX, NX>,
    p: SVector<T, NP>,
    pp: SMatrix<T, NP, NP>,
    qp: SVector<T, NP>,
    /// `dx/dp` of the current state estimate (recurrent Jacobian) `(NX x NP)`.
    sens: SMatrix<T, NX, NP>,
    /// The input of the previous step: the prediction holds it over the step (zero-order
    /// hold, `x_k = f(x_{k-1}, u_{k-1})`, thesis eq. 3.10 / erratum 2).
    u_prev: Option<SVector<T, NU>>,
    freeze: Freeze,
    converged_run: u32,
    counters: Counters<NY, NP>,
    /// Consecutive gate rejections per measurement component.
    rejected_run: [u32; NY],
    /// The drift at the last prediction ([`StepLinearization::Shared`]); `None` before the first
    /// step and after a reset.
    drift: Option<Drift<T, NX, NP>>,
}

impl<T, M, const NX: usize, const NU: usize, const NY: usize, const NP: usize>
    DualEkf<T, M, NX, NU, NY, NP>
where
    T: Float,
    M: DualModel<T, NX, NU, NY, NP>,
{
    /// A filter at initial state `x0` and parameter guess `p0`. Errors on invalid settings or
    /// a guess outside the parameter bounds.
    pub fn new(
        model: M,
        settings: DualSettings<T, NX, NY, NP>,
        x0: SVector<T, NX>,
        p0: SVector<T, NP>,
    ) -> Result<Self, Error> {
        settings.validate()?;
        if !all_finite(&x0) {
            return Err(Error::NonFinite { what: "initial state" });
        }
        for i in 0..NP {
            if !(p0[i] >= settings.p_min[i] && p0[i] <= settings.p_max[i]) {
                return Err(Error::InvalidParameter {
                    name: "initial parameter",
                    value: p0[i].as_f64(),
                    rule: "inside [p_min, p_max]",
                });
            }
        }
        let mut f = Self {
            model,
            settings,
            x0,
            p0,
            x: x0,
            ps: SMatrix::zeros(),
            p: p0,
            pp: SMatrix::zeros(),
            qp: SVector::zeros(),
            sens: SMatrix::zeros(),
            u_prev: None,
            freeze: Freeze::Active,
            converged_run: 0,
            counters: Counters {
                steps: 0,
                failed_steps: 0,
                used: [0; NY],
                missing: [0; NY],
                rejected: [0; NY],
                forced: [0; NY],
                param_updates: [0; NP],
                converged_at: [None; NP],
            },
            rejected_run: [0; NY],
            drift: None,
        };
        f.reset();
        Ok(f)
    }

    /// Back to the initial state, parameters and covariances; counters cleared.
    pub fn reset(&mut self) {
        self.x = self.x0;
        self.p = self.p0;
        self.ps = SMatrix::from_diagonal(&self.settings.ps0);
        self.pp = SMatrix::from_diagonal(&self.settings.pp0);
        self.qp = self.settings.qp0;
        self.sens = SMatrix::zeros();
        self.u_prev = None;
        self.freeze = Freeze::Active;
        self.converged_run = 0;
        self.counters = Counters {
            steps: 0,
            failed_steps: 0,
            used: [0; NY],
            missing: [0; NY],
            rejected: [0; NY],
            forced: [0; NY],
            param_updates: [0; NP],
            converged_at: [None; NP],
        };
        self.rejected_run = [0; NY];
        self.drift = None;
    }

    /// Restarts the state at `x` with covariance `ps0`, keeping the parameters and their
    /// covariance (e.g. after a gap in the data).
    pub fn reset_state(&mut self, x: SVector<T, NX>) -> Result<(), Error> {
        if !all_finite(&x) {
            return Err(Error::NonFinite { what: "state" });
        }
        self.x = x;
        self.ps = SMatrix::from_diagonal(&self.settings.ps0);
        self.sens = SMatrix::zeros();
        self.u_prev = None;
        self.drift = None;
        Ok(())
    }

    /// Freezes (`true`) or resumes (`false`) the parameter filter; the state filter goes on.
    pub fn freeze(&mut self, frozen: bool) {
        self.freeze = if frozen { Freeze::ByCaller } else { Freeze::Active };
        self.converged_run = 0;
    }

    /// One filter step over `dt` [s] to the sample with input `u` and measurement `z` (a NaN
    /// component is missing). The prediction over the step uses the previous sample's input
    /// (zero-order hold; on the first step, `u`), the correction `h(x-, u)`. Returns what the
    /// step did; on `Err` the filter is exactly as before.
    #[allow(non_snake_case)]
    pub fn step(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
    ) -> Result<StepReport<T, NY, NP>, Error> {
        let r = self.try_step(dt, u, z);
        if r.is_err() {
            self.counters.failed_steps += 1;
        }
        r
    }

    #[allow(non_snake_case)]
    fn try_step(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
    ) -> Result<StepReport<T, NY, NP>, Error> {
        check_step_inputs(dt, u, z)?;
        let s = &self.settings;
        let param_active = self.freeze == Freeze::Active;

        // 1. Parameter prediction (eq. 3.35-3.36, 4.62).
        let p_pred = self.p;
        let mut Pp_pred = self.pp;
        let mut qp_next = self.qp;
        if param_active {
            for i in 0..NP {
                Pp_pred[(i, i)] += self.qp[i];
                qp_next[i] = (self.qp[i] * s.lambda).max(s.qp_min[i]);
            }
        }

        // 2. State prediction (eq. 3.37-3.38).
        let u_hold = self.u_prev.as_ref().unwrap_or(u);
        let shared = s.linearization == StepLinearization::Shared;
        let tr = match (&self.drift, shared) {
            // The drift was evaluated at the last prediction with the input held now.
            (Some(d), true) => d.euler(&self.x, &p_pred, dt),
            _ => self.model.transition(&self.x, u_hold, &p_pred, dt)?,
        };
        let F = tr.f_x;
        let mut Ps_pred = F * self.ps * F.transpose() + tr.q_input;
        for i in 0..NX {
            Ps_pred[(i, i)] += s.qs[i] * dt;
        }
        let Ps_pred = symmetrize(&Ps_pred);
        let x_pred = tr.x;
        if !(all_finite(&x_pred) && all_finite(&Ps_pred)) {
            return Err(Error::NonFinite { what: "state prediction" });
        }

        // 3. State correction (eq. 3.39-3.41).
        let (obs, drift) = if shared {
            self.model.observation_and_drift(&x_pred, u, &p_pred)?
        } else {
            (self.model.observation(&x_pred, u, &p_pred)?, None)
        };
        // The measurement noise of this step: the sensors' and the inputs' share.
        let r = s.r + obs.r_input;
        if !(all_finite(&r) && r.iter().all(|v| *v > T::ZERO)) {
            return Err(Error::NonFinite { what: "measurement noise r + r_input" });
        }
        // The parameters' share of each innovation's variance, `(H_p P_p H_p^T)_ii`.
        let mut h_considered = obs.h_p;
        for (j, c) in self.model.considered().into_iter().enumerate() {
            if !c {
                h_considered.column_mut(j).fill(T::ZERO);
            }
        }
        let param_share = (h_considered * Pp_pred * h_considered.transpose()).diagonal();
        if !all_finite(&param_share) {
            return Err(Error::NonFinite { what: "parameter share of the innovation variance" });
        }
        // The state filter's measurement noise (`DualSettings::consider_params`).
        let r_state = if s.consider_params { r + param_share } else { r };
        let mut Hs = obs.h_x;
        let mut S = innovation_cov(&Hs, &Ps_pred, &r_state);
        let s_diag = S.diagonal();
        // The gate tests each innovation against its whole predicted variance: the state
        // filter's `S_ii` plus, while the parameter filter runs, the parameters' share
        // `(H_p P_p H_p^T)_ii` (the state filter's `S` treats the parameters as known). A
        // channel that the parameters move strongly (`ax` with the wheel torques, whose
        // prediction scales with 1 / m) would otherwise be rejected as an outlier exactly
        // when the parameters are furthest off, and the parameters would learn only at the
        // forced fusions of `gate_max_consecutive`.
        let s_gate = if param_active && !s.consider_params { s_diag + param_share } else { s_diag };
        let (mut e, _, mut decisions) = gate(z, &obs.y, &s_gate, s.gate);
        // Reported per-component NIS: against the state filter's own `S_ii`.
        let nis_each = SVector::<T, NY>::from_fn(|i, _| {
            if z[i].is_finite() {
                let ei = z[i] - obs.y[i];
                ei * ei / s_diag[i]
            } else {
                T::ZERO
            }
        });
        let mut rejected_run = self.rejected_run;
        let forced = force_after_rejections(
            &mut decisions,
            &mut e,
            z,
            &obs.y,
            &mut rejected_run,
            s.gate_max_consecutive,
        );
        mask(&mut Hs, &mut S, &r_state, &decisions);
        let (Ks, nis) = gain(&Ps_pred, &Hs, &S, &e, "state innovation covariance S")?;
        let x_new = x_pred + Ks * e;
        let Ps_new = corrected_cov(&Ps_pred, &Ks, &Hs, &r_state, s.covariance);
        if !(all_finite(&x_new) && all_finite(&Ps_new)) {
            return Err(Error::NonFinite { what: "state correction" });
        }

        // 4. Parameter correction (eq. 3.42-3.44), same innovation.
        let mut hp_direct = obs.h_p;
        for i in 0..NY {
            if decisions[i] != Decision::Used {
                hp_direct.row_mut(i).fill(T::ZERO);
            }
        }
        let sens_pred = match s.param_jacobian {
            ParamJacobian::OneStep => tr.f_p,
            ParamJacobian::Recurrent => F * self.sens + tr.f_p,
        };
        let mut p_new = p_pred;
        let mut Pp_new = Pp_pred;
        let mut updated = [false; NP];
        // The channels the parameter filter fuses: those the state filter used that may
        // inform the parameters (`Observation::informs_params`).
        let mut param_decisions = decisions;
        for (d, informs) in param_decisions.iter_mut().zip(obs.informs_params) {
            if !informs {
                *d = Decision::Missing;
            }
        }
        let any_used = param_decisions.contains(&Decision::Used);
        if param_active && any_used {
            let excited = self.model.excitation(&self.x, &x_pred, &obs.y, dt);
            if excited.iter().any(|b| *b) {
                let Hp = Hs * sens_pred + hp_direct;
                let rp = r * s.param_r_scale;
                let mut Sp = match s.param_innovation {
                    ParamInnovation::MeasurementNoise => innovation_cov(&Hp, &Pp_pred, &rp),
                    // S (masked) holds Hs Ps- Hs^T + r_state: its noise is replaced by rp.
                    ParamInnovation::WithStateCovariance => {
                        let mut sp = Hp * Pp_pred * Hp.transpose() + S;
                        for i in 0..NY {
                            sp[(i, i)] += rp[i] - r_state[i];
                        }
                        sp
                    }
                };
                let mut Hp_m = Hp;
                mask(&mut Hp_m, &mut Sp, &rp, &param_decisions);
                let (mut Kp, _) =
                    gain(&Pp_pred, &Hp_m, &Sp, &e, "parameter innovation covariance")?;
                let channels = self.model.param_channels();
                for j in 0..NP {
                    if !excited[j] {
                        Kp.row_mut(j).fill(T::ZERO);
                    }
                    for i in 0..NY {
                        if !channels[j][i] {
                            Kp[(j, i)] = T::ZERO;
                        }
                    }
                }
                p_new = p_pred + Kp * e;
                // The Joseph form is exact for the gated (suboptimal) gain.
                Pp_new = corrected_cov(&Pp_pred, &Kp, &Hp_m, &rp, CovarianceUpdate::Joseph);
                updated = excited;
            }
        }
        // Bounds, variance floors and ceilings.
        for i in 0..NP {
            p_new[i] = p_new[i].max(s.p_min[i]).min(s.p_max[i]);
            let v = Pp_new[(i, i)];
            if v < s.var_min[i] {
                Pp_new[(i, i)] = s.var_min[i];
            } else if v > s.var_max[i] {
                // Congruence with diag(1, .., c, .., 1): stays positive semi-definite.
                let c = Real::sqrt(s.var_max[i] / v);
                for j in 0..NP {
                    Pp_new[(i, j)] *= c;
                    Pp_new[(j, i)] *= c;
                }
            }
        }
        // Recurrent sensitivity of the corrected state (Wan & Nelson): (I - Ks Hs) dx-/dp - Ks dh/dp.
        let sens_new = (SMatrix::<T, NX, NX>::identity() - Ks * Hs) * sens_pred - Ks * hp_direct;
        if !(all_finite(&p_new) && all_finite(&Pp_new) && all_finite(&sens_new)) {
            return Err(Error::NonFinite { what: "parameter correction" });
        }

        // Convergence (partial switch-off).
        let mut freeze = self.freeze;
        let mut run = self.converged_run;
        let mut converged_at = self.counters.converged_at;
        let step_no = self.counters.steps + 1;
        if let (Some(c), true) = (&s.convergence, param_active) {
            let mut all = true;
            for i in 0..NP {
                let sd = Real::sqrt(Pp_new[(i, i)]);
                let ok = sd <= (c.rel_std[i] * Real::abs(p_new[i])).max(c.abs_std[i]);
                if ok && converged_at[i].is_none() {
                    converged_at[i] = Some(step_no);
                }
                all &= ok;
            }
            run = if all { run.saturating_add(1) } else { 0 };
            if run >= c.hold_steps {
                freeze = Freeze::Converged { at_step: step_no };
            }
        }

        // Commit.
        self.x = x_new;
        self.ps = Ps_new;
        self.p = p_new;
        self.pp = Pp_new;
        self.qp = qp_next;
        self.sens = sens_new;
        self.u_prev = Some(*u);
        self.drift = drift;
        self.freeze = freeze;
        self.converged_run = run;
        self.rejected_run = rejected_run;
        let c = &mut self.counters;
        c.steps = step_no;
        c.converged_at = converged_at;
        for i in 0..NY {
            if forced[i] {
                c.forced[i] += 1;
            }
            match decisions[i] {
                Decision::Used => c.used[i] += 1,
                Decision::Missing => c.missing[i] += 1,
                Decision::Rejected => c.rejected[i] += 1,
            }
        }
        for j in 0..NP {
            if updated[j] {
                c.param_updates[j] += 1;
            }
        }
        let used = decisions.iter().filter(|d| **d == Decision::Used).count();
        Ok(StepReport {
            innovation: e,
            innovation_var: s_diag,
            nis_each,
            nis,
            used,
            decisions,
            params_updated: updated,
            freeze,
        })
    }

    /// The state estimate `(NX)`.
    pub fn state(&self) -> &SVector<T, NX> {
        &self.x
    }
    /// The state covariance `(NX x NX)`.
    pub fn state_cov(&self) -> &SMatrix<T, NX, NX> {
        &self.ps
    }
    /// The sensitivity of the state estimate to the parameters `dx/dp` `(NX x NP)`, as the
    /// step carries it ([`ParamJacobian`]; zero after a reset).
    pub fn sensitivity(&self) -> &SMatrix<T, NX, NP> {
        &self.sens
    }
    /// The parameter estimate `(NP)`.
    pub fn params(&self) -> &SVector<T, NP> {
        &self.p
    }
    /// The parameter covariance `(NP x NP)`.
    pub fn param_cov(&self) -> &SMatrix<T, NP, NP> {
        &self.pp
    }
    /// The current (decayed) parameter random-walk noise `(NP)`.
    pub fn param_noise(&self) -> &SVector<T, NP> {
        &self.qp
    }
    /// The parameter filter's state.
    pub fn freeze_state(&self) -> Freeze {
        self.freeze
    }
    /// Counters since construction or reset.
    pub fn counters(&self) -> &Counters<NY, NP> {
        &self.counters
    }
    /// The settings.
    pub fn settings(&self) -> &DualSettings<T, NX, NY, NP> {
        &self.settings
    }
    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }
    /// The model, mutable: for a model that carries data of the coming step (the vehicle
    /// estimator's wheel torques, [`super::VehicleEstimator::step_driven`]).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
}
