//! The estimators: the EKF against the closed-form Kalman filter, covariance invariants over
//! long runs (f64 and f32), atomic failure, gating, missing data, freezing, the non-vehicle
//! example, and the Dual EKF smoke test on data of the 4-DOF model itself.
#![allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] fns

mod common;
#[path = "../examples/mass_spring.rs"]
mod mass_spring;

use common::Rng;
use dekf_core::filter::ekf::CorrectionOptions;
use dekf_core::filter::vehicle::NXA;
use dekf_core::filter::{
    Convergence, Coupling, CovarianceUpdate, Decision, DualEkf, DualModel, DualSettings, Ekf,
    EkfModel, Freeze, JointEkf, Observation, ParamInnovation, ParamJacobian, RollingRadius,
    StepLinearization, Transition, VehicleEstimator, VehicleSettings,
};
use dekf_core::vehicle::state::{px, sx, ux, yx, NU, NX};
use dekf_core::vehicle::{FourDof, Inertial, Load};
use dekf_core::{Error, Float};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

/// `x_k = A x + B u`, `y = C x`: a linear model for both filter interfaces. The parameter
/// (`NP = 1`) does not enter. `fail` makes every call return NaN (for the atomicity test).
#[derive(Clone, Debug)]
struct Linear<T: Float, const N: usize, const M: usize> {
    a: SMatrix<T, N, N>,
    b: SMatrix<T, N, 1>,
    c: SMatrix<T, M, N>,
    fail: bool,
    /// Process and measurement noise the model reports per step (`Transition::q_input`,
    /// `Observation::r_input`).
    q_input: SMatrix<T, N, N>,
    r_input: SVector<T, M>,
    /// `dh/dp` the model reports (the parameter does not enter `h` itself unless `p_enters`;
    /// for the consider test, where only the reported sensitivity matters).
    h_p: SMatrix<T, M, 1>,
    /// `df/dp` the model reports (zero unless set).
    f_p: SMatrix<T, N, 1>,
    /// Whether the parameter enters the model: `x_k = A x + B u + f_p p`, `y = C x + h_p p`.
    p_enters: bool,
    /// `Observation::informs_params`.
    informs_params: [bool; M],
}

impl<T: Float, const N: usize, const M: usize> EkfModel<T, N, 1, M> for Linear<T, N, M> {
    fn transition(
        &self,
        x: &SVector<T, N>,
        u: &SVector<T, 1>,
        _dt: T,
    ) -> Result<(SVector<T, N>, SMatrix<T, N, N>), Error> {
        Ok((self.a * x + self.b * u, self.a))
    }
    fn measurement(
        &self,
        x: &SVector<T, N>,
        _u: &SVector<T, 1>,
    ) -> Result<(SVector<T, M>, SMatrix<T, M, N>), Error> {
        Ok((self.c * x, self.c))
    }
}

impl<T: Float, const N: usize, const M: usize> DualModel<T, N, 1, M, 1> for Linear<T, N, M> {
    fn transition(
        &self,
        x: &SVector<T, N>,
        u: &SVector<T, 1>,
        p: &SVector<T, 1>,
        _dt: T,
    ) -> Result<Transition<T, N, 1>, Error> {
        let mut next = self.a * x + self.b * u;
        if self.p_enters {
            next += self.f_p * p;
        }
        if self.fail {
            next[0] = T::of(f64::NAN);
        }
        Ok(Transition { x: next, f_x: self.a, f_p: self.f_p, q_input: self.q_input })
    }
    fn observation(
        &self,
        x: &SVector<T, N>,
        _u: &SVector<T, 1>,
        p: &SVector<T, 1>,
    ) -> Result<Observation<T, N, M, 1>, Error> {
        let mut y = self.c * x;
        if self.p_enters {
            y += self.h_p * p;
        }
        Ok(Observation {
            y,
            h_x: self.c,
            h_p: self.h_p,
            r_input: self.r_input,
            informs_params: self.informs_params,
        })
    }
}

fn linear3() -> Linear<f64, 3, 2> {
    Linear {
        a: SMatrix::<f64, 3, 3>::new(1.0, 0.01, 0.0, -0.02, 0.99, 0.01, 0.0, 0.0, 0.995),
        b: SMatrix::<f64, 3, 1>::new(0.0, 0.01, 0.005),
        c: SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        fail: false,
        q_input: SMatrix::zeros(),
        r_input: SVector::zeros(),
        h_p: SMatrix::zeros(),
        f_p: SMatrix::zeros(),
        p_enters: false,
        informs_params: [true; 2],
    }
}

fn linear_settings(r: [f64; 2]) -> DualSettings<f64, 3, 2, 1> {
    DualSettings {
        ps0: SVector::from([1.0, 0.5, 0.2]),
        qs: SVector::from([1e-4, 2e-4, 1e-4]),
        r: SVector::from(r),
        pp0: SVector::from([1.0]),
        qp0: SVector::from([0.0]),
        lambda: 1.0,
        qp_min: SVector::zeros(),
        p_min: SVector::from([-10.0]),
        p_max: SVector::from([10.0]),
        var_min: SVector::zeros(),
        var_max: SVector::from([100.0]),
        gate: f64::INFINITY,
        gate_max_consecutive: 0,
        covariance: CovarianceUpdate::Joseph,
        param_jacobian: ParamJacobian::Recurrent,
        param_innovation: ParamInnovation::WithStateCovariance,
        param_r_scale: 1.0,
        consider_params: false,
        convergence: None,
        linearization: StepLinearization::Separate,
    }
}

/// The textbook Kalman filter, written out with an explicit inverse.
struct ClosedForm {
    x: SVector<f64, 3>,
    p: SMatrix<f64, 3, 3>,
}
impl ClosedForm {
    /// Prediction with the previous input `u` (zero-order hold), correction with `z`.
    fn step(
        &mut self,
        m: &Linear<f64, 3, 2>,
        q: &SMatrix<f64, 3, 3>,
        r: &SMatrix<f64, 2, 2>,
        u: f64,
        z: &SVector<f64, 2>,
    ) {
        let xp = m.a * self.x + m.b * u;
        let pp = m.a * self.p * m.a.transpose() + q;
        let s = m.c * pp * m.c.transpose() + r;
        let k = pp * m.c.transpose() * s.try_inverse().unwrap();
        self.x = xp + k * (z - m.c * xp);
        self.p = (SMatrix::<f64, 3, 3>::identity() - k * m.c) * pp;
    }
}

#[test]
fn ekf_and_frozen_dual_ekf_on_a_linear_system_equal_the_closed_form_kalman_filter() {
    let m = linear3();
    let dt = 0.01;
    let s = linear_settings([0.04, 0.01]);
    let q = SMatrix::<f64, 3, 3>::from_diagonal(&(s.qs * dt));
    let r = SMatrix::<f64, 2, 2>::from_diagonal(&s.r);
    let mut cf = ClosedForm { x: SVector::zeros(), p: SMatrix::from_diagonal(&s.ps0) };
    let mut ekf = Ekf {
        x: SVector::<f64, 3>::zeros(),
        p: SMatrix::from_diagonal(&s.ps0),
        q,
        r: s.r,
        options: CorrectionOptions { gate: f64::INFINITY, covariance: CovarianceUpdate::Joseph },
    };
    let mut dual = DualEkf::new(m.clone(), s, SVector::zeros(), SVector::from([0.0])).unwrap();
    dual.freeze(true);
    let mut rng = Rng(11);
    let mut truth = SVector::<f64, 3>::from([1.0, 0.0, -0.5]);
    let mut u_prev = 0.0;
    for k in 0..2000 {
        // u_k is the input sampled with z_k; the prediction to step k holds u_{k-1}.
        let u = (0.01 * f64::from(k)).sin();
        truth = m.a * truth + m.b * u_prev;
        let z = m.c * truth + SVector::from([0.2 * rng.normal(), 0.1 * rng.normal()]);
        cf.step(&m, &q, &r, u_prev, &z);
        ekf.predict(&m, &SVector::from([u_prev]), dt).unwrap();
        ekf.correct(&m, &SVector::from([u]), &z).unwrap();
        dual.step(dt, &SVector::from([u]), &z).unwrap();
        u_prev = u;
        let tol = 1e-12;
        assert!((ekf.x - cf.x).abs().max() < tol, "step {k}: EKF state");
        assert!((ekf.p - cf.p).abs().max() < tol, "step {k}: EKF covariance");
        assert!((dual.state() - cf.x).abs().max() < tol, "step {k}: dual state");
        assert!((dual.state_cov() - cf.p).abs().max() < tol, "step {k}: dual covariance");
    }
}

/// The joint EKF ([`JointEkf`]) on a linear system whose parameter enters both the
/// transition and the measurement (`x_k = A x + B u + f_p p`, `y = C x + h_p p`) is the
/// textbook Kalman filter on the augmented state `[x, p]` (`F = [[A, f_p], [0, 1]]`,
/// `H = [C, h_p]`), written out here with an explicit inverse. Tolerance 1e-10 over 2000 steps
/// (the same arithmetic in another order); the parameter (true value 0.7, prior 0) must end
/// within 0.05 of the truth, so the test also fails if the filter does not learn it.
#[test]
fn the_joint_ekf_on_a_linear_system_equals_the_augmented_kalman_filter() {
    let m = Linear {
        f_p: SMatrix::<f64, 3, 1>::new(0.0, 0.002, 0.0),
        h_p: SMatrix::<f64, 2, 1>::new(0.0, 0.5),
        p_enters: true,
        ..linear3()
    };
    let dt = 0.01;
    let s = linear_settings([0.04, 0.01]);
    let dual = DualEkf::new(m.clone(), s.clone(), SVector::zeros(), SVector::from([0.0])).unwrap();
    let mut joint = JointEkf::<f64, _, 3, 1, 2, 1, 4>::from_dual(&dual).unwrap();
    let mut fa = SMatrix::<f64, 4, 4>::identity();
    fa.fixed_view_mut::<3, 3>(0, 0).copy_from(&m.a);
    fa.fixed_view_mut::<3, 1>(0, 3).copy_from(&m.f_p);
    let mut ha = SMatrix::<f64, 2, 4>::zeros();
    ha.fixed_view_mut::<2, 3>(0, 0).copy_from(&m.c);
    ha.fixed_view_mut::<2, 1>(0, 3).copy_from(&m.h_p);
    let mut ba = SMatrix::<f64, 4, 1>::zeros();
    ba.fixed_view_mut::<3, 1>(0, 0).copy_from(&m.b);
    let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([
        s.qs[0] * dt,
        s.qs[1] * dt,
        s.qs[2] * dt,
        0.0,
    ]));
    let r = SMatrix::<f64, 2, 2>::from_diagonal(&s.r);
    let mut xa = SVector::<f64, 4>::zeros();
    let mut pa = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([
        s.ps0[0], s.ps0[1], s.ps0[2], s.pp0[0],
    ]));
    let mut rng = Rng(5);
    let p_true = 0.7;
    let mut truth = SVector::<f64, 3>::from([1.0, 0.0, -0.5]);
    let mut u_prev = 0.0;
    for k in 0..2000 {
        let u = (0.01 * f64::from(k)).sin();
        truth = m.a * truth + m.b * u_prev + m.f_p * p_true;
        let z =
            m.c * truth + m.h_p * p_true + SVector::from([0.2 * rng.normal(), 0.1 * rng.normal()]);
        let xp = fa * xa + ba * u_prev;
        let pp = fa * pa * fa.transpose() + q;
        let sm = ha * pp * ha.transpose() + r;
        let kk = pp * ha.transpose() * sm.try_inverse().unwrap();
        xa = xp + kk * (z - ha * xp);
        pa = (SMatrix::<f64, 4, 4>::identity() - kk * ha) * pp;
        joint.step(dt, &SVector::from([u]), &z).unwrap();
        u_prev = u;
        let tol = 1e-10;
        assert!((joint.state() - xa.fixed_rows::<3>(0)).abs().max() < tol, "step {k}: state");
        assert!((joint.params()[0] - xa[3]).abs() < tol, "step {k}: parameter");
        assert!((joint.cov() - pa).abs().max() < tol, "step {k}: covariance");
    }
    assert!((joint.params()[0] - p_true).abs() < 0.05, "p {}", joint.params()[0]);
    assert_eq!(joint.steps(), 2000);
    // Every channel withheld from the parameters (`Observation::informs_params`): the
    // parameter keeps its prior value and variance while the state is still corrected.
    let withheld = Linear { informs_params: [false, false], ..m.clone() };
    let dual = DualEkf::new(withheld, s.clone(), SVector::zeros(), SVector::from([0.0])).unwrap();
    let mut joint = JointEkf::<f64, _, 3, 1, 2, 1, 4>::from_dual(&dual).unwrap();
    let z = SVector::from([1.0, -0.5]);
    for _ in 0..100 {
        joint.step(dt, &SVector::from([0.0]), &z).unwrap();
    }
    assert_eq!(joint.params()[0], 0.0);
    assert_eq!(joint.param_cov()[(0, 0)], s.pp0[0]);
    assert!(joint.state()[0] > 0.5, "the state must follow z: {}", joint.state());
}

/// `Observation::informs_params`: a channel withheld from the parameter filter still
/// corrects the state exactly as before (the parameter does not enter this model, so the
/// state filter cannot tell), and the parameter filter learns nothing from it: with both
/// channels withheld the parameter and its variance stay at their priors, while with both
/// informing (the model reports `dh/dp` on the first channel) the parameter moves.
#[test]
fn a_channel_withheld_from_the_parameters_still_corrects_the_state() {
    let base = Linear { h_p: SMatrix::<f64, 2, 1>::new(0.8, 0.0), ..linear3() };
    let run = |informs: [bool; 2]| {
        let m = Linear { informs_params: informs, ..base.clone() };
        let s = linear_settings([0.04, 0.01]);
        let mut f = DualEkf::new(m.clone(), s, SVector::zeros(), SVector::from([0.0])).unwrap();
        let mut rng = Rng(3);
        let mut truth = SVector::<f64, 3>::from([1.0, 0.0, -0.5]);
        for k in 0..500 {
            let u = (0.01 * f64::from(k)).sin();
            truth = m.a * truth + m.b * u;
            let z = m.c * truth + SVector::from([0.3 + 0.2 * rng.normal(), 0.1 * rng.normal()]);
            f.step(0.01, &SVector::from([u]), &z).unwrap();
        }
        (*f.state(), f.params()[0], f.param_cov()[(0, 0)])
    };
    let (x_all, p_all, _) = run([true, true]);
    let (x_none, p_none, var_none) = run([false, false]);
    assert_eq!(x_all, x_none, "the state filter must not depend on informs_params");
    assert!(p_all.abs() > 0.01, "informing, the parameter must move (p {p_all})");
    assert_eq!(p_none, 0.0);
    assert_eq!(var_none, 1.0);
}

/// The consider option (`DualSettings::consider_params`): the state filter is the textbook
/// Kalman filter with the measurement noise `R + diag(H_p P_p H_p^T)`. Reference: the closed
/// form with that `R` (parameters frozen, so `P_p` stays at its prior variance 0.25 and the
/// parameters' share is `0.8^2 * 0.25 = 0.16` on the first channel, 0 on the second).
/// Tolerance 1e-12 (the same arithmetic in another order). Off, the share is not added.
#[test]
fn the_consider_option_adds_the_parameters_share_to_the_state_filters_noise() {
    let mut m = linear3();
    m.h_p = SMatrix::<f64, 2, 1>::new(0.8, 0.0);
    let dt = 0.01;
    let mut s = linear_settings([0.04, 0.01]);
    s.pp0 = SVector::from([0.25]);
    s.consider_params = true;
    let q = SMatrix::<f64, 3, 3>::from_diagonal(&(s.qs * dt));
    let share = SVector::from([0.16, 0.0]);
    let r_on = SMatrix::<f64, 2, 2>::from_diagonal(&(s.r + share));
    let mut cf = ClosedForm { x: SVector::zeros(), p: SMatrix::from_diagonal(&s.ps0) };
    let mut on =
        DualEkf::new(m.clone(), s.clone(), SVector::zeros(), SVector::from([0.0])).unwrap();
    on.freeze(true);
    let mut off_s = s.clone();
    off_s.consider_params = false;
    let mut off = DualEkf::new(m.clone(), off_s, SVector::zeros(), SVector::from([0.0])).unwrap();
    off.freeze(true);
    let mut rng = Rng(12);
    let mut truth = SVector::<f64, 3>::from([1.0, 0.0, -0.5]);
    let mut u_prev = 0.0;
    for k in 0..500 {
        let u = (0.01 * f64::from(k)).sin();
        truth = m.a * truth + m.b * u_prev;
        let z = m.c * truth + SVector::from([0.2 * rng.normal(), 0.1 * rng.normal()]);
        cf.step(&m, &q, &r_on, u_prev, &z);
        let rep = on.step(dt, &SVector::from([u]), &z).unwrap();
        let rep_off = off.step(dt, &SVector::from([u]), &z).unwrap();
        u_prev = u;
        assert!((on.state() - cf.x).abs().max() < 1e-12, "step {k}: state");
        assert!((on.state_cov() - cf.p).abs().max() < 1e-12, "step {k}: covariance");
        if k == 0 {
            // Same prior: the innovation variances differ by exactly the share.
            let d = rep.innovation_var - rep_off.innovation_var;
            assert!((d - share).abs().max() < 1e-12, "{d:?}");
        }
    }
    assert!((on.state() - off.state()).abs().max() > 1e-6);
}

/// Smallest eigenvalue of a symmetric matrix, relative to its trace.
fn min_eig_rel<T: Float>(p: &SMatrix<T, 3, 3>) -> f64 {
    let p64 = p.map(|v| v.as_f64());
    let e = p64.symmetric_eigenvalues();
    e.min() / p64.trace().max(1e-300)
}

fn asym<T: Float, const N: usize>(p: &SMatrix<T, N, N>) -> f64 {
    let p64 = p.map(|v| v.as_f64());
    (p64 - p64.transpose()).abs().max() / p64.abs().max().max(1e-300)
}

/// A million steps of the Dual EKF (the mass-spring example's structure, in `T`): both
/// covariances stay symmetric and positive semi-definite.
fn long_run_invariants<T: Float>(tol_eig: f64) {
    let m = Linear::<T, 3, 2> {
        a: linear3().a.map(T::of),
        b: linear3().b.map(T::of),
        c: linear3().c.map(T::of),
        fail: false,
        q_input: SMatrix::zeros(),
        r_input: SVector::zeros(),
        h_p: SMatrix::zeros(),
        f_p: SMatrix::zeros(),
        p_enters: false,
        informs_params: [true; 2],
    };
    let s64 = linear_settings([0.04, 0.01]);
    let s = DualSettings::<T, 3, 2, 1> {
        ps0: s64.ps0.map(T::of),
        qs: s64.qs.map(T::of),
        r: s64.r.map(T::of),
        pp0: s64.pp0.map(T::of),
        qp0: SVector::from([T::of(1e-6)]),
        lambda: T::of(0.9999),
        qp_min: SVector::from([T::of(1e-9)]),
        p_min: s64.p_min.map(T::of),
        p_max: s64.p_max.map(T::of),
        var_min: SVector::from([T::of(1e-8)]),
        var_max: s64.var_max.map(T::of),
        gate: T::of(25.0),
        gate_max_consecutive: 0,
        covariance: CovarianceUpdate::Joseph,
        param_jacobian: ParamJacobian::Recurrent,
        param_innovation: ParamInnovation::WithStateCovariance,
        param_r_scale: T::ONE,
        consider_params: false,
        convergence: None,
        linearization: StepLinearization::Separate,
    };
    let mut f = DualEkf::new(m.clone(), s, SVector::zeros(), SVector::from([T::ZERO])).unwrap();
    let mut rng = Rng(5);
    let mut truth = SVector::<f64, 3>::zeros();
    let (a, b, c) = (linear3().a, linear3().b, linear3().c);
    for k in 0..1_000_000u32 {
        let u = (1e-3 * f64::from(k)).sin() + 0.3 * rng.normal();
        truth = a * truth + b * u;
        let z = c * truth + SVector::from([0.2 * rng.normal(), 0.1 * rng.normal()]);
        f.step(T::of(0.01), &SVector::from([T::of(u)]), &z.map(T::of)).unwrap();
        if k % 10_000 == 0 || k == 999_999 {
            assert!(asym(f.state_cov()) < 1e-12, "state covariance asymmetric at {k}");
            assert!(asym(f.param_cov()) < 1e-12, "parameter covariance asymmetric at {k}");
            assert!(min_eig_rel(f.state_cov()) >= -tol_eig, "state covariance not PSD at {k}");
            assert!(f.param_cov()[(0, 0)] >= T::ZERO);
        }
    }
    assert_eq!(f.counters().steps, 1_000_000);
}

#[test]
fn covariance_stays_symmetric_psd_over_a_million_steps_f64() {
    long_run_invariants::<f64>(1e-12);
}

#[test]
fn covariance_stays_symmetric_psd_over_a_million_steps_f32() {
    long_run_invariants::<f32>(1e-5);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Random stable-ish linear systems and noise levels: the covariance stays symmetric PSD
    /// and the state finite, for both covariance forms.
    #[test]
    fn covariance_invariants_on_random_systems(
        a in proptest::collection::vec(-0.2f64..0.2, 9),
        r0 in 1e-6f64..10.0,
        r1 in 1e-6f64..10.0,
        q in 1e-8f64..1.0,
        joseph in proptest::bool::ANY,
        seed in 0u64..1000,
    ) {
        let mut m = linear3();
        for i in 0..3 {
            for j in 0..3 {
                m.a[(i, j)] = if i == j { 0.9 + a[3 * i + j] * 0.5 } else { a[3 * i + j] };
            }
        }
        let mut s = linear_settings([r0, r1]);
        s.qs = SVector::from([q, q, q]);
        s.gate = 25.0;
        s.covariance = if joseph { CovarianceUpdate::Joseph } else { CovarianceUpdate::Standard };
        let mut f = DualEkf::new(m.clone(), s, SVector::zeros(), SVector::from([0.0])).unwrap();
        let mut rng = Rng(seed);
        for _ in 0..2000 {
            let z = SVector::from([rng.normal(), rng.normal()]);
            f.step(0.01, &SVector::from([rng.normal()]), &z).unwrap();
            prop_assert!(asym(f.state_cov()) < 1e-12);
            prop_assert!(min_eig_rel(f.state_cov()) >= -1e-10);
            prop_assert!(f.state().iter().all(|v| v.is_finite()));
        }
    }
}

/// Everything observable about a filter, for the "unchanged" comparisons.
type Snapshot = (
    SVector<f64, 3>,
    SMatrix<f64, 3, 3>,
    SVector<f64, 1>,
    SMatrix<f64, 1, 1>,
    SVector<f64, 1>,
    Freeze,
    u64,
);

fn snapshot<M: DualModel<f64, 3, 1, 2, 1>>(f: &DualEkf<f64, M, 3, 1, 2, 1>) -> Snapshot {
    (
        *f.state(),
        *f.state_cov(),
        *f.params(),
        *f.param_cov(),
        *f.param_noise(),
        f.freeze_state(),
        f.counters().steps,
    )
}

#[test]
fn a_failed_step_leaves_the_filter_exactly_as_it_was() {
    let mut f = DualEkf::new(
        linear3(),
        linear_settings([0.04, 0.01]),
        SVector::zeros(),
        SVector::from([0.0]),
    )
    .unwrap();
    for k in 0..50 {
        f.step(0.01, &SVector::from([1.0]), &SVector::from([0.01 * f64::from(k), 0.0])).unwrap();
    }
    let before = snapshot(&f);
    let u = SVector::from([1.0]);
    let z = SVector::from([0.5, 0.0]);
    // Bad time steps, non-finite inputs, an infinite measurement.
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(f.step(dt, &u, &z), Err(Error::InvalidTimeStep { .. })));
    }
    assert!(matches!(f.step(0.01, &SVector::from([f64::NAN]), &z), Err(Error::NonFinite { .. })));
    assert!(f.step(0.01, &u, &SVector::from([f64::INFINITY, 0.0])).is_err());
    assert_eq!(snapshot(&f), before);
    // A model that produces NaN mid-step.
    let mut bad = f.clone();
    let mut failing = linear3();
    failing.fail = true;
    let mut g = DualEkf::new(
        failing,
        linear_settings([0.04, 0.01]),
        SVector::zeros(),
        SVector::from([0.0]),
    )
    .unwrap();
    let g_before = snapshot(&g);
    assert!(matches!(g.step(0.01, &u, &z), Err(Error::NonFinite { .. })));
    assert_eq!(snapshot(&g), g_before);
    assert_eq!(g.counters().failed_steps, 1);
    // The filter still works afterwards, from the same state.
    bad.step(0.01, &u, &z).unwrap();
    f.step(0.01, &u, &z).unwrap();
    assert_eq!(snapshot(&f), snapshot(&bad));
}

/// The noise a model reports per step (`Transition::q_input`, `Observation::r_input`, e.g. the
/// input noise of the vehicle model) acts exactly as the same noise put in the settings:
/// identical states, covariances, innovation variances and parameter updates.
#[test]
fn model_reported_noise_equals_the_same_noise_in_the_settings() {
    let dt = 0.01;
    let q_extra = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([3e-6, 1e-6, 2e-6]));
    let r_extra = SVector::from([0.02, 0.005]);
    let mut with_model = linear3();
    with_model.q_input = q_extra;
    with_model.r_input = r_extra;
    let s_model = linear_settings([0.04, 0.01]);
    let mut s_settings = linear_settings([0.06, 0.015]);
    s_settings.qs = s_model.qs + q_extra.diagonal() / dt;
    let x0 = SVector::zeros();
    let mut a = DualEkf::new(with_model, s_model, x0, SVector::from([0.0])).unwrap();
    let mut b = DualEkf::new(linear3(), s_settings, x0, SVector::from([0.0])).unwrap();
    let mut rng = Rng(5);
    for k in 0..300 {
        let u = SVector::from([(f64::from(k) * 0.05).sin()]);
        let z = SVector::from([rng.normal() * 0.2, rng.normal() * 0.1]);
        let ra = a.step(dt, &u, &z).unwrap();
        let rb = b.step(dt, &u, &z).unwrap();
        assert!((ra.innovation_var - rb.innovation_var).abs().max() < 1e-15);
        assert!((a.state() - b.state()).abs().max() < 1e-13, "step {k}");
        assert!((a.state_cov() - b.state_cov()).abs().max() < 1e-15, "step {k}");
    }
    assert!((a.params() - b.params()).abs().max() < 1e-13);
    // And the noise is really there: without it the filter differs.
    let mut c =
        DualEkf::new(linear3(), linear_settings([0.04, 0.01]), x0, SVector::from([0.0])).unwrap();
    let rc = c.step(dt, &SVector::from([0.0]), &SVector::from([0.1, 0.1])).unwrap();
    let mut a2 = DualEkf::new(
        Linear { q_input: q_extra, r_input: r_extra, ..linear3() },
        linear_settings([0.04, 0.01]),
        x0,
        SVector::from([0.0]),
    )
    .unwrap();
    let ra2 = a2.step(dt, &SVector::from([0.0]), &SVector::from([0.1, 0.1])).unwrap();
    // First step: S = A P0 A^T + Q + q_extra + R + r_extra, in the observed components.
    let expect = rc.innovation_var + r_extra + SVector::from([q_extra[(0, 0)], q_extra[(2, 2)]]);
    assert!((ra2.innovation_var - expect).abs().max() < 1e-15);
}

/// Three states held, one parameter, two channels `y_i = gain x_i + param_gain p`, with the
/// parameter roles of [`DualModel::param_channels`] and [`DualModel::considered`].
#[derive(Clone, Debug)]
struct Held {
    gain: f64,
    param_gain: f64,
    channels: [bool; 2],
    considered: bool,
}
impl DualModel<f64, 3, 1, 2, 1> for Held {
    fn transition(
        &self,
        x: &SVector<f64, 3>,
        _u: &SVector<f64, 1>,
        _p: &SVector<f64, 1>,
        _dt: f64,
    ) -> Result<Transition<f64, 3, 1>, Error> {
        Ok(Transition::new(*x, SMatrix::identity(), SMatrix::zeros()))
    }
    fn observation(
        &self,
        x: &SVector<f64, 3>,
        _u: &SVector<f64, 1>,
        p: &SVector<f64, 1>,
    ) -> Result<Observation<f64, 3, 2, 1>, Error> {
        let h = SMatrix::<f64, 2, 3>::new(self.gain, 0.0, 0.0, 0.0, self.gain, 0.0);
        let y = h * x + SVector::from([p[0], p[0]]) * self.param_gain;
        let h_p = SMatrix::from([[self.param_gain, self.param_gain]]);
        Ok(Observation::new(y, h, h_p))
    }
    fn param_channels(&self) -> [[bool; 2]; 1] {
        [self.channels]
    }
    fn considered(&self) -> [bool; 1] {
        [self.considered]
    }
}

#[test]
fn innovation_covariance_not_positive_definite_is_an_error_and_changes_nothing() {
    // An observation Jacobian of 1e200 overflows S to infinity: Cholesky fails.
    let huge = Held { gain: 1e200, param_gain: 0.0, channels: [true; 2], considered: true };
    let mut f =
        DualEkf::new(huge, linear_settings([0.04, 0.01]), SVector::zeros(), SVector::from([0.0]))
            .unwrap();
    let before = snapshot(&f);
    let r = f.step(0.01, &SVector::from([0.0]), &SVector::from([1.0, 1.0]));
    assert!(
        matches!(r, Err(Error::NotPositiveDefinite { .. }) | Err(Error::NonFinite { .. })),
        "{r:?}"
    );
    assert_eq!(snapshot(&f), before);
}

/// `DualModel::param_channels`: a channel masked for a parameter does not move it (a
/// disagreement only on that channel leaves the parameter exactly where it was, while the
/// unmasked filter takes part of it), and the parameter's variance still falls and stays
/// positive (the Joseph form of the masked gain). `DualModel::considered`: a parameter the
/// state filter does not consider leaves the state update as with `consider_params` off.
#[test]
fn parameter_channels_and_considered_parameters() {
    let filter = |channels, considered, consider_params| {
        let mut s = linear_settings([0.04, 0.01]);
        s.consider_params = consider_params;
        let m = Held { gain: 1.0, param_gain: 1.0, channels, considered };
        DualEkf::new(m, s, SVector::zeros(), SVector::from([0.0])).unwrap()
    };
    // Channel 0 agrees with the start, channel 1 does not.
    let z = SVector::from([0.0, 1.0]);
    let mut masked = filter([true, false], true, false);
    let mut open = filter([true, true], true, false);
    for f in [&mut masked, &mut open] {
        f.step(0.01, &SVector::from([0.0]), &z).unwrap();
    }
    assert_eq!(masked.params()[0], 0.0, "channel 1 moved the parameter");
    assert!(open.params()[0] > 0.01, "{}", open.params()[0]);
    let v = masked.param_cov()[(0, 0)];
    assert!(v > 0.0 && v < 1.0, "{v}");
    // Considered or not.
    let step = |mut f: DualEkf<f64, Held, 3, 1, 2, 1>| {
        f.step(0.01, &SVector::from([0.0]), &z).unwrap();
        (*f.state(), *f.state_cov())
    };
    let (not_considered, exact) =
        (step(filter([true, true], false, true)), step(filter([true, true], true, false)));
    assert_eq!(not_considered, exact);
    let considered = step(filter([true, true], true, true));
    assert!(considered.0[1] < exact.0[1], "considered: the state takes less of channel 1");
}

#[test]
fn gate_rejects_an_injected_outlier_and_accepts_normal_data() {
    let m = linear3();
    let mut s = linear_settings([0.04, 0.01]);
    s.gate = 25.0;
    let mut f = DualEkf::new(m.clone(), s, SVector::zeros(), SVector::from([0.0])).unwrap();
    let mut rng = Rng(3);
    let mut truth = SVector::<f64, 3>::zeros();
    for k in 0..20_000 {
        let u = (0.003 * f64::from(k)).sin();
        truth = m.a * truth
            + m.b * u
            + SVector::from([0.001 * rng.normal(), 0.0014 * rng.normal(), 0.001 * rng.normal()]);
        let mut z = m.c * truth + SVector::from([0.2 * rng.normal(), 0.1 * rng.normal()]);
        let outlier = k == 15_000;
        if outlier {
            z[1] += 5.0; // 50 sigma
        }
        let rep = f.step(0.01, &SVector::from([u]), &z).unwrap();
        if outlier {
            assert_eq!(rep.decisions, [Decision::Used, Decision::Rejected]);
            assert!(rep.nis_each[1] > 25.0);
            assert_eq!(rep.used, 1);
        }
    }
    // Consistent data: only the injected outlier was rejected (P(reject) = 5.7e-7 per sample).
    assert_eq!(f.counters().rejected, [0, 1]);
    assert_eq!(f.counters().used, [20_000, 19_999]);
}

#[test]
fn a_missing_component_is_skipped_and_the_others_are_fused_exactly() {
    // With component 1 missing, the update equals a filter that only measures component 0.
    let m = linear3();
    let s = linear_settings([0.04, 0.01]);
    let mut f = DualEkf::new(m.clone(), s.clone(), SVector::zeros(), SVector::from([0.0])).unwrap();
    f.freeze(true);
    let m1 = Linear::<f64, 3, 1> {
        a: m.a,
        b: m.b,
        c: m.c.fixed_rows::<1>(0).into_owned(),
        fail: false,
        q_input: SMatrix::zeros(),
        r_input: SVector::zeros(),
        h_p: SMatrix::zeros(),
        f_p: SMatrix::zeros(),
        p_enters: false,
        informs_params: [true; 1],
    };
    let mut s1 = DualSettings::<f64, 3, 1, 1> {
        ps0: s.ps0,
        qs: s.qs,
        r: SVector::from([s.r[0]]),
        pp0: s.pp0,
        qp0: s.qp0,
        lambda: s.lambda,
        qp_min: s.qp_min,
        p_min: s.p_min,
        p_max: s.p_max,
        var_min: s.var_min,
        var_max: s.var_max,
        gate: s.gate,
        gate_max_consecutive: s.gate_max_consecutive,
        covariance: s.covariance,
        param_jacobian: s.param_jacobian,
        param_innovation: s.param_innovation,
        param_r_scale: s.param_r_scale,
        consider_params: false,
        convergence: None,
        linearization: StepLinearization::Separate,
    };
    s1.gate = f64::INFINITY;
    let mut g = DualEkf::new(m1, s1, SVector::zeros(), SVector::from([0.0])).unwrap();
    g.freeze(true);
    for k in 0..100 {
        let z0 = (0.1 * f64::from(k)).cos();
        let rep = f.step(0.01, &SVector::from([1.0]), &SVector::from([z0, f64::NAN])).unwrap();
        assert_eq!(rep.decisions, [Decision::Used, Decision::Missing]);
        g.step(0.01, &SVector::from([1.0]), &SVector::from([z0])).unwrap();
        assert!((f.state() - g.state()).abs().max() < 1e-14);
        assert!((f.state_cov() - g.state_cov()).abs().max() < 1e-14);
    }
    assert_eq!(f.counters().missing, [0, 100]);
    // All components missing: a pure prediction (holding the previous input, 1.0).
    let x_before = *f.state();
    let rep = f.step(0.01, &SVector::from([0.0]), &SVector::from([f64::NAN, f64::NAN])).unwrap();
    assert_eq!(rep.used, 0);
    assert!((f.state() - (m.a * x_before + m.b * 1.0)).abs().max() < 1e-15);
}

#[test]
fn the_non_vehicle_example_recovers_its_stiffness_within_one_percent() {
    for seed in [1, 2, 3] {
        let data = mass_spring::simulate(4.0, 0.01, seed);
        let (k, sd) = mass_spring::estimate(&data, 2.0).unwrap();
        assert!((k - 4.0).abs() / 4.0 < 0.01, "seed {seed}: k = {k}");
        assert!(sd < 0.04, "seed {seed}: std {sd}");
    }
}

#[test]
fn convergence_freezes_the_parameter_filter_and_the_state_filter_goes_on() {
    let data = mass_spring::simulate(4.0, 0.01, 9);
    let mut s = mass_spring::settings();
    s.convergence = Some(Convergence {
        rel_std: SVector::from([0.005]),
        abs_std: SVector::zeros(),
        hold_steps: 100,
    });
    let model = mass_spring::MassSpring { mass: 1.0, damping: 0.4 };
    let mut f = DualEkf::new(model, s, SVector::zeros(), SVector::from([2.0])).unwrap();
    let mut frozen_at = None;
    for (i, &(dt, force, pos)) in data.iter().enumerate() {
        let p_before = f.params()[0];
        let rep = f.step(dt, &SVector::from([force]), &SVector::from([pos])).unwrap();
        if let Freeze::Converged { at_step } = rep.freeze {
            if frozen_at.is_none() {
                frozen_at = Some(at_step);
            } else {
                // Frozen: the parameter does not move, the state keeps being corrected.
                assert_eq!(f.params()[0], p_before, "step {i}");
                assert!(!rep.params_updated[0]);
                assert_eq!(rep.used, 1);
            }
        }
    }
    let at = frozen_at.expect("the stiffness converged");
    assert!(f.counters().converged_at[0].unwrap() <= at);
    assert!((f.params()[0] - 4.0).abs() / 4.0 < 0.02);
}

fn vehicle_run(
    truth: &Inertial<f64>,
    coupling: Coupling,
    jac: ParamJacobian,
    seed: u64,
) -> (VehicleEstimator<f64>, Vec<common::Sample>) {
    // Road-wheel steer amplitude 0.045 rad: peak lateral acceleration about 4 m/s^2, a
    // double lane change at 80 km/h.
    let data = common::dlc_4dof(truth, 80.0 / 3.6, 0.045, seed);
    let mut s = VehicleSettings::thesis_van();
    // The smoke data's sensor noise is known: use it as R.
    s.noise.yaw_rate = common::NOISE[yx::YAW_RATE];
    s.noise.ay = common::NOISE[yx::AY];
    s.noise.roll_rate = common::NOISE[yx::ROLL_RATE];
    s.noise.ax = common::NOISE[yx::AX];
    s.coupling = coupling;
    s.param_jacobian = jac;
    // The smoke data are the estimator's own model: no parameter-induced model error for the
    // consider term to guard against, only its cost in state gain (measured with it: worst
    // mass error -2.84 %, load 2 seed 8; without: all within 2 %). The truth simulator's
    // validation runs the default, where it helps (docs/diagnosis.md section 10).
    s.consider_params = false;
    let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
    for d in &data {
        f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
    }
    (f, data)
}

/// Smoke test on data of the estimator's own model (not the validation: that uses the truth
/// simulator). Mass within 2 % after one double lane change, every loading case, 3 seeds.
#[test]
fn dual_ekf_recovers_mass_within_two_percent_on_4dof_dlc_data() {
    let empty = Inertial::<f64>::unladen();
    for (name, truth) in [
        ("unladen", empty),
        ("load 1", Load::load1().apply(&empty)),
        ("load 2", Load::load2().apply(&empty)),
    ] {
        for seed in [7, 8, 9] {
            let (f, data) =
                vehicle_run(&truth, Coupling::ParallelAxis, ParamJacobian::Recurrent, seed);
            let e = f.estimate();
            let err = (e.params[px::MASS] - truth.mass) / truth.mass;
            assert!(err.abs() < 0.02, "{name} seed {seed}: mass error {:.2} %", 100.0 * err);
            // The state estimate follows the truth.
            let last = data.last().unwrap();
            assert!((e.state[sx::VY] - last.x[sx::VY]).abs() < 0.1);
            assert!(e.params_std[px::MASS] > 0.0);
        }
    }
}

/// The rolling-radius scale ([`dekf_core::filter::RollingRadius`]) on the 4-DOF smoke data
/// (the model's own, unladen, six double lane changes) with every wheel speed 1.5 % low, as
/// from tyres that roll 1.5 % larger than the model's. Estimated, the scale moves at least 40 %
/// of the way to 1.015 (lane changes are a poor source: the lateral channels see it only
/// through `vx` in the transients; the truth simulator's route, in `tests/validation.rs`, learns
/// it within a few tenths of a percent) with its 2-sigma bound holding the truth, and the final
/// speed is closer than with the scale held at 1; on the data as they are it stays within its
/// bound of 1. The reported state covariance carries the scale's uncertainty (`vx`'s standard
/// deviation grows with it).
#[test]
fn the_rolling_radius_scale_is_learnt_in_cornering() {
    let truth = Inertial::<f64>::unladen();
    // Six double lane changes back to back (each starts and ends straight at 80 km/h).
    let data: Vec<_> =
        (1..=6).flat_map(|seed| common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, seed)).collect();
    let run = |scale: f64, estimate: bool| {
        let s = VehicleSettings {
            rolling_radius: estimate.then(RollingRadius::default),
            ..VehicleSettings::thesis_van()
        };
        let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
        for d in &data {
            let mut u = d.u;
            for w in ux::OMEGA {
                u[w] /= scale;
            }
            f.step(d.dt, &SVector::from(u), &SVector::from(d.z)).unwrap();
        }
        let e = f.estimate();
        let vx_err = (e.state[sx::VX] - data.last().unwrap().x[sx::VX]).abs();
        (e, vx_err)
    };
    let (held, held_vx) = run(1.015, false);
    let (learnt, learnt_vx) = run(1.015, true);
    let (right, _) = run(1.0, true);
    let (c, sd) = (learnt.rolling_radius_scale, learnt.rolling_radius_scale_std);
    eprintln!(
        "scale {c:.4} +- {sd:.4} (right radius {:.4} +- {:.4}); final vx error {held_vx:.3} \
         held, {learnt_vx:.3} learnt; vx std {:.3} held, {:.3} learnt",
        right.rolling_radius_scale,
        right.rolling_radius_scale_std,
        held.state_std[sx::VX],
        learnt.state_std[sx::VX],
    );
    assert_eq!((held.rolling_radius_scale, held.rolling_radius_scale_std), (1.0, 0.0));
    assert!((c - 1.0) / 0.015 > 0.4, "scale {c}");
    assert!((c - 1.015).abs() <= 2.0 * sd && sd < 0.01, "scale {c} +- {sd}");
    let (cr, sdr) = (right.rolling_radius_scale, right.rolling_radius_scale_std);
    assert!((cr - 1.0).abs() <= 2.0 * sdr, "right radius: scale {cr} +- {sdr}");
    assert!(learnt_vx < held_vx);
    assert!(learnt.state_std[sx::VX] > 2.0 * held.state_std[sx::VX]);
}

#[test]
fn straight_cruise_does_not_move_the_parameters() {
    // No steer: the excitation gate stays closed for b, hs, iz, ix, and the mass only moves
    // while the speed controller accelerates (it does not here: constant speed).
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.0, 5);
    let s = VehicleSettings::thesis_van();
    let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
    let p0 = f.estimate().params;
    for (k, d) in data.iter().enumerate() {
        let rep = f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        // The first prediction, at the true speed with the empty van's rolling radii against
        // the wheel speeds of load 1's heavier (smaller) ones, sees about 0.7 m/s^2 of slip
        // acceleration and opens the mass gate once; the state update takes it into `vx`
        // (+0.3 %), and with no parameter sensitivity yet the mass does not move.
        let want = [k == 0, false, false, false, false];
        assert_eq!(rep.params_updated, want, "step {k}");
    }
    assert_eq!(f.estimate().params, p0);
}

#[test]
fn freeze_by_caller_holds_parameters_while_the_state_is_tracked() {
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 6);
    let s = VehicleSettings::thesis_van();
    let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
    f.freeze(true);
    let p0 = f.estimate().params;
    let mut err2 = 0.0;
    for d in &data {
        f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        err2 += (f.estimate().state[sx::YAW_RATE] - d.x[sx::YAW_RATE]).powi(2);
    }
    assert_eq!(f.estimate().params, p0);
    let rms = (err2 / data.len() as f64).sqrt();
    assert!(rms < 0.02, "yaw-rate RMS {rms}");
    assert_eq!(f.freeze_state(), Freeze::ByCaller);
}

#[test]
fn coupled_inertias_carry_propagated_uncertainty() {
    let truth = Load::<f64>::load2().apply(&Inertial::unladen());
    let (f, _) = vehicle_run(&truth, Coupling::ParallelAxis, ParamJacobian::Recurrent, 7);
    let e = f.estimate();
    assert!(e.params_std[px::IZ] > 0.0 && e.params_std[px::IX] > 0.0);
    let (iz, ix) = dekf_core::vehicle::estimated_inertias(
        &Inertial::unladen(),
        &Default::default(),
        e.params[px::MASS],
        e.params[px::B],
        e.params[px::HS],
    );
    assert!((iz - e.params[px::IZ]).abs() < 1e-9 && (ix - e.params[px::IX]).abs() < 1e-9);
    // The inertias' variance against a Monte-Carlo propagation of the estimated `[m, b, hs]`
    // covariance through the coupling (200k Gaussian samples), plus the load shape's variance
    // (load 2's 500 kg, std 0.15 and 0.04 m^2 of the radii of gyration squared).
    // The run's estimate is not one where the sigma points must beat the first-order
    // propagation: since the wheels roll at their load's radius (session 13) it ends where
    // `iz`'s variance is 11 669 against Monte Carlo's 10 857 (+7.5 %), the first order's
    // +5.0 % (the symmetric set misses the curvature's cross terms in the Cholesky axes).
    // That claim is checked where the coupling curves, below.
    let cov = f.param_cov();
    check_inertia_cov(&e.params, &cov, 0.25, false);
    // At the empty van the coupling's Jacobian in `b`, `hs` is zero (the inertias are
    // quadratic in the CoG offsets): a first-order propagation would call `iz`, `ix` exact.
    let s = VehicleSettings::<f64>::thesis_van();
    let f0 = VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0).unwrap();
    let e0 = f0.estimate();
    assert!(e0.params_std[px::IZ] > 0.1 * e0.params[px::IZ], "{:?}", e0.params_std);
    assert!(e0.params_std[px::IX] > 0.05 * e0.params[px::IX], "{:?}", e0.params_std);
}

/// The `iz`, `ix` rows of `cov` (the estimator's five-parameter covariance) against a
/// Monte-Carlo propagation of its `[m, b, hs]` block through the coupling (200k Gaussian
/// samples), plus the load shape's variance: variances within `rel`, cross covariances with
/// `m`, `b`, `hs` within `rel` of the larger scale, and, if `beats_first_order`, each
/// variance no further from Monte Carlo than the first-order propagation through the
/// coupling's Jacobian (central differences), give or take 1 %.
fn check_inertia_cov(
    p: &SVector<f64, 5>,
    cov: &SMatrix<f64, 5, 5>,
    rel: f64,
    beats_first_order: bool,
) {
    let c3 = cov.fixed_view::<3, 3>(0, 0).into_owned();
    let l = c3.cholesky().unwrap().l();
    let mean = SVector::<f64, 3>::from([p[px::MASS], p[px::B], p[px::HS]]);
    let inertias = |q: &SVector<f64, 3>| {
        dekf_core::vehicle::estimated_inertias(
            &Inertial::unladen(),
            &Default::default(),
            q[0],
            q[1],
            q[2],
        )
    };
    let mut rng = Rng(17);
    let n = 200_000;
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let z = SVector::<f64, 3>::from([rng.normal(), rng.normal(), rng.normal()]);
        let q = mean + l * z;
        let (iz, ix) = inertias(&q);
        samples.push([q[0], q[1], q[2], iz, ix]);
    }
    let avg: [f64; 5] =
        core::array::from_fn(|i| samples.iter().map(|s| s[i]).sum::<f64>() / n as f64);
    let mc = |a: usize, b: usize| {
        samples.iter().map(|s| (s[a] - avg[a]) * (s[b] - avg[b])).sum::<f64>() / n as f64
    };
    // First order: J C J^T with the coupling's Jacobian.
    let mut jac = SMatrix::<f64, 2, 3>::zeros();
    for c in 0..3 {
        let h = 1e-6 * mean[c].abs();
        let (mut up, mut dn) = (mean, mean);
        up[c] += h;
        dn[c] -= h;
        let (a, b) = (inertias(&up), inertias(&dn));
        jac[(0, c)] = (a.0 - b.0) / (2.0 * h);
        jac[(1, c)] = (a.1 - b.1) / (2.0 * h);
    }
    let lin = jac * c3 * jac.transpose();
    let ml = (p[px::MASS] - Inertial::<f64>::unladen().mass).max(0.0);
    for (row, (k, shape_std)) in [(px::IZ, 0.15), (px::IX, 0.04)].into_iter().enumerate() {
        let shape = (ml * shape_std).powi(2);
        let var = mc(k, k) + shape;
        let got = cov[(k, k)];
        assert!((got - var).abs() <= rel * var, "{k}: variance {got} against Monte Carlo {var}");
        let first = lin[(row, row)] + shape;
        assert!(
            !beats_first_order || (got - var).abs() <= (first - var).abs() + 0.01 * var,
            "{k}: {got}, first order {first}, MC {var}"
        );
        for j in 0..3 {
            let scale = (cov[(k, k)] * cov[(j, j)]).sqrt();
            let (g, m) = (cov[(k, j)], mc(k, j));
            assert!((g - m).abs() <= rel * scale, "cov({k}, {j}) {g} against Monte Carlo {m}");
        }
    }
}

/// The coupled inertias' covariance against Monte Carlo at operating points where the
/// coupling curves: an 800 kg load uncertain by 150 kg, and load 1 (tolerance 25 %: the
/// sigma points match the Gaussian's moments of the quadratic in the CoG offsets, not the
/// heavier tail of the `1 / (m - m_e)` weight when the load mass is uncertain by tens of %).
#[test]
fn coupled_inertia_covariance_matches_monte_carlo_where_the_coupling_curves() {
    use dekf_core::filter::Coupled;
    use dekf_core::vehicle::LoadShape;
    let map = Coupled { empty: Inertial::unladen(), shape: LoadShape::default() };
    for (m, b, hs, sd) in
        [(3000.0, 1.35, 0.5, [150.0, 0.08, 0.05]), (3700.0, 1.4, 0.65, [150.0, 0.05, 0.04])]
    {
        // `[m, b, hs, k_f, g_drive, g_brake, c_w]`.
        let p = SVector::<f64, 7>::from([m, b, hs, 0.5, 1.0, 1.0, 1.0]);
        let mut c = SMatrix::<f64, 7, 7>::zeros();
        for i in 0..3 {
            c[(i, i)] = sd[i] * sd[i];
        }
        c[(0, 2)] = -0.3 * sd[0] * sd[2];
        c[(2, 0)] = c[(0, 2)];
        c[(3, 3)] = 0.05f64.powi(2);
        c[(4, 4)] = 0.03f64.powi(2);
        c[(5, 5)] = 0.05f64.powi(2);
        c[(6, 6)] = 0.02f64.powi(2);
        let (p5, cov) = map.params5_and_cov(&p, &c);
        check_inertia_cov(&SVector::from(p5), &cov, 0.25, true);
        // `[m, b, hs]` keep the filter's covariance exactly.
        assert_eq!(cov.fixed_view::<3, 3>(0, 0), c.fixed_view::<3, 3>(0, 0));
    }
}

#[test]
fn vehicle_estimator_rejects_impossible_settings() {
    let mut s = VehicleSettings::<f64>::thesis_van();
    s.initial.b = 3.0;
    assert!(matches!(
        VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0),
        Err(Error::InvalidParameter { name: "b", .. })
    ));
    let mut s = VehicleSettings::<f64>::thesis_van();
    s.lambda = 1.5;
    assert!(VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0).is_err());
    let mut s = VehicleSettings::<f64>::thesis_van();
    s.noise.ay = 0.0;
    assert!(VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0).is_err());
    for (bad, name) in [
        (RollingRadius { std0: 0.0, ..Default::default() }, "rolling_radius.std0"),
        (RollingRadius { min: 1.0, ..Default::default() }, "rolling_radius.min"),
        (RollingRadius { max: 0.99, ..Default::default() }, "rolling_radius.max"),
        (RollingRadius { min_speed: -1.0, ..Default::default() }, "rolling_radius.min_speed"),
    ] {
        let s = VehicleSettings { rolling_radius: Some(bad), ..VehicleSettings::thesis_van() };
        let r = VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0);
        assert!(
            matches!(r, Err(Error::InvalidParameter { name: n, .. }) if n == name),
            "{name}: {:?}",
            r.err()
        );
    }
}

#[test]
fn a_persistent_disagreement_is_fused_after_the_consecutive_limit() {
    let m = linear3();
    let mut s = linear_settings([0.04, 0.01]);
    s.gate = 25.0;
    s.gate_max_consecutive = 10;
    let mut f = DualEkf::new(m, s, SVector::zeros(), SVector::from([0.0])).unwrap();
    // Component 1 jumps by 30 sigma and stays there.
    let mut decisions = Vec::new();
    for _ in 0..40 {
        let rep = f.step(0.01, &SVector::from([0.0]), &SVector::from([0.0, 3.0])).unwrap();
        decisions.push(rep.decisions[1]);
    }
    assert!(decisions[..10].iter().all(|d| *d == Decision::Rejected), "{decisions:?}");
    assert_eq!(decisions[10], Decision::Used, "forced after 10 rejections");
    assert_eq!(f.counters().forced[1], f.counters().forced[1].max(1));
    // Once the state has followed, the data passes the gate on its own.
    assert_eq!(*decisions.last().unwrap(), Decision::Used);
    assert!((f.state()[2] - 3.0).abs() < 0.5, "the state followed: {}", f.state()[2]);
}

/// The vehicle model's input-noise terms against an independent computation: the measurement
/// and state Jacobians with respect to the inputs by central differences of the plain model,
/// then `r_input_i = sum_j (dh_i/du_j)^2 var_j` and `q_input = Gu Su Gu^T`. Also the physics:
/// the wheel-speed noise's share of the `ax` variance falls with speed (slip = speed
/// difference / speed), by about the square of the speed ratio.
#[test]
fn vehicle_input_noise_matches_finite_differences_and_falls_with_speed() {
    use dekf_core::filter::{Independent, SensorNoise, VehicleModel};
    use dekf_core::vehicle::Integrator;
    let noise = SensorNoise::<f64>::default();
    let mut model = FourDof::<f64>::thesis_van();
    // With relaxation, so that the relaxed slips carry input noise too.
    model.vehicle.lateral_relaxation = true;
    let ratio = model.vehicle.steering_ratio;
    let vm = VehicleModel {
        input_var: noise.input_var(ratio),
        accel_bias: false,
        ..vehicle_model(&model, Independent)
    };
    let p = Inertial::<f64>::unladen().to_array();
    // The filter's parameters: the five, the roll-stiffness share (the model's), then the
    // torque gains (unused here) and the rolling-radius scale.
    let share = model.vehicle.front_roll_share;
    let pf = SVector::<f64, 9>::from_fn(|i, _| match i {
        5 => share,
        _ => p.get(i).copied().unwrap_or(1.0),
    });
    let dt = 0.01;
    let mut r_ax = Vec::new();
    for vx in [5.0, 20.0] {
        let x = [vx, 0.1, 0.05, 0.01, 0.0, -0.01, 0.005];
        let w = vx / 0.35;
        let u = [0.02, w, w * 1.001, w * 1.01, w * 1.012];
        let xa = SVector::<f64, NXA>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
        let obs = vm.observation(&xa, &SVector::from(u), &pf).unwrap();
        let tr = vm.transition(&xa, &SVector::from(u), &pf, dt).unwrap();
        let tr_q = tr.q_input.fixed_view::<NX, NX>(0, 0).into_owned();
        let var = noise.input_var(ratio);
        let mut r_fd = [0.0; 4];
        let mut gu = SMatrix::<f64, NX, NU>::zeros();
        for j in 0..5 {
            let h = 1e-6 * u[j].abs().max(1e-2);
            let (mut up, mut dn) = (u, u);
            up[j] += h;
            dn[j] -= h;
            let (yp, yd) = (model.eval(&x, &up, &p).y, model.eval(&x, &dn, &p).y);
            for i in 0..4 {
                let d = (yp[i] - yd[i]) / (2.0 * h);
                r_fd[i] += d * d * var[j];
            }
            let (sp, sd) = (
                model.step(&x, &up, &p, dt, Integrator::Euler),
                model.step(&x, &dn, &p, dt, Integrator::Euler),
            );
            for i in 0..NX {
                gu[(i, j)] = (sp[i] - sd[i]) / (2.0 * h);
            }
        }
        for i in 0..4 {
            let tol = 1e-5 * r_fd[i].abs() + 1e-18;
            assert!(
                (obs.r_input[i] - r_fd[i]).abs() <= tol,
                "r_input[{i}] {} vs {}",
                obs.r_input[i],
                r_fd[i]
            );
        }
        let q_fd = gu * SMatrix::<f64, NU, NU>::from_diagonal(&var) * gu.transpose();
        let scale = q_fd.abs().max();
        assert!((tr_q - q_fd).abs().max() <= 1e-5 * scale, "{} vs {}", tr.q_input, q_fd);
        // The bias states take no input noise.
        assert!(tr.q_input.fixed_rows::<2>(NX).iter().all(|v| *v == 0.0));
        r_ax.push(obs.r_input[yx::AX]);
    }
    // At 5 m/s the wheel-speed noise dominates the accelerometer's own 0.15 m/s^2.
    assert!(r_ax[0].sqrt() > 0.15, "sd of predicted ax at 5 m/s: {}", r_ax[0].sqrt());
    let ratio_5_20 = r_ax[0] / r_ax[1];
    assert!((8.0..32.0).contains(&ratio_5_20), "variance ratio 5 vs 20 m/s: {ratio_5_20}");
}

/// The coupled parameterisation's parameter Jacobians (the model evaluated with its parameters
/// seeded by the coupling's Jacobian and the roll-stiffness share seeded as a direction of its
/// own, `FourDof::linearize_mapped_share`) match central finite differences of the transition
/// and the observation in `[m, b, hs, k_f, g_drive, g_brake, c_w]`, with and without wheel
/// torques (two wheels driving, two braking, so that both gains act), and without torques equal
/// the five-parameter Jacobians times the coupling's Jacobian to rounding (the share's and the
/// rolling-radius scale's columns apart). With the share or the scale not estimated their
/// columns are zero. The scale enters through the wheel speeds the model sees (`u_w = c_w
/// omega_w`, scaled before the model): its columns against differences of those speeds.
#[test]
fn coupled_parameter_jacobians_match_finite_differences() {
    use dekf_core::filter::vehicle::ParamMap;
    use dekf_core::filter::{Coupled, DriveTorque, TorqueGain, VehicleModel};
    use dekf_core::vehicle::{Integrator, LoadShape};
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.lateral_relaxation = true;
    let map = Coupled { empty: Inertial::unladen(), shape: LoadShape::default() };
    let mut vm = VehicleModel {
        // The gains as parameters (the default), so that their columns are not zero.
        drive_noise: Some(DriveTorque {
            gain: Some(TorqueGain::default()),
            ..DriveTorque::default()
        }),
        rolling_radius: Some(RollingRadius::default()),
        ..vehicle_model(&model, map)
    };
    let p = SVector::<f64, 7>::from([3200.0, 1.5, 0.8, 0.57, 1.04, 0.93, 1.013]);
    // The five-parameter reference model at the filter's share.
    let mut model_k = model.clone();
    model_k.vehicle.front_roll_share = p[3];
    let dt = 0.01;
    let cases = [
        (8.0, 0.05_f64, None),
        (25.0, -0.02, None),
        (25.0, -0.02, Some([310.0, 290.0, -450.0, -420.0])),
    ];
    for (vx, steer, torque) in cases {
        vm.drive = torque;
        let x = [vx, 0.1, 0.05 * steer.signum(), 0.01, 0.02, -0.01, 0.005];
        let w = vx / 0.35;
        let u = SVector::from([steer, w, w * 1.001, w * 1.01, w * 1.012]);
        let xa = SVector::<f64, NXA>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.03));
        let tr = vm.transition(&xa, &u, &p, dt).unwrap();
        let obs = vm.observation(&xa, &u, &p).unwrap();
        // Column `c` of `f_p` and `h_p` against central differences `dx`, `dy` (relative 1e-6
        // plus the absolute tolerances `abs` of the state and the measurement).
        let check_column =
            |c: usize, dx: &SVector<f64, NXA>, dy: &SVector<f64, 4>, abs: [f64; 2]| {
                for i in 0..NXA {
                    let (a, b) = (tr.f_p[(i, c)], dx[i]);
                    assert!((a - b).abs() <= 1e-6 * b.abs() + abs[0], "dx{i}/dp{c}: {a} vs {b}");
                }
                for i in 0..4 {
                    let (a, b) = (obs.h_p[(i, c)], dy[i]);
                    assert!((a - b).abs() <= 1e-6 * b.abs() + abs[1], "dy{i}/dp{c}: {a} vs {b}");
                }
            };
        // Against the five-parameter Jacobians mapped by the coupling's Jacobian.
        let (p5, j) = map.to_model(&p);
        let ua: [f64; NU] = u.into();
        let s5 = model_k.step_linearized(&x, &ua, &p5, dt, Integrator::Euler);
        let mut tr_p = tr.f_p.fixed_rows::<NX>(0).into_owned();
        let mut gp = s5.f_p * j;
        // The share's column is not the coupling's (compared with differences below).
        assert!(tr_p.column(3).abs().max() > 0.0, "the share moves the transition: {tr_p}");
        tr_p.column_mut(3).fill(0.0);
        gp.column_mut(3).fill(0.0);
        tr_p.column_mut(6).fill(0.0);
        assert!((tr_p - gp).abs().max() <= 1e-12 * gp.abs().max(), "{tr_p} vs {gp}");
        if torque.is_none() {
            let (lin5, _) = model_k.linearize(&x, &ua, &p5);
            let mut hp = lin5.dhdp * j;
            let mut obs_hp = obs.h_p;
            obs_hp.column_mut(3).fill(0.0);
            obs_hp.column_mut(6).fill(0.0);
            hp.column_mut(3).fill(0.0);
            assert!((obs_hp - hp).abs().max() <= 1e-12 * hp.abs().max(), "{obs_hp} vs {hp}");
            // Without torques the gains are invisible.
            assert!(obs.h_p.fixed_columns::<2>(4).iter().all(|v| *v == 0.0));
        } else {
            // The torques' `ax` grows with both gains.
            assert!(obs.h_p[(yx::AX, 4)] > 0.1 && obs.h_p[(yx::AX, 5)] < -0.1, "{}", obs.h_p);
            // With the gains off nothing depends on them.
            let mut off = vm.clone();
            off.drive_noise = Some(DriveTorque { gain: None, ..DriveTorque::default() });
            let o = off.observation(&xa, &u, &p).unwrap();
            assert!(o.h_p.fixed_columns::<2>(4).iter().all(|v| *v == 0.0), "{}", o.h_p);
        }
        assert!(tr.f_p.fixed_rows::<2>(NX).iter().all(|v| *v == 0.0));
        // The transition does not see the gains.
        assert!(tr.f_p.fixed_columns::<2>(4).iter().all(|v| *v == 0.0));
        // With the share not estimated its columns are zero.
        let fixed = VehicleModel { roll_share: false, ..vm.clone() };
        let (o, t) =
            (fixed.observation(&xa, &u, &p).unwrap(), fixed.transition(&xa, &u, &p, dt).unwrap());
        assert!(o.h_p.column(3).iter().chain(t.f_p.column(3).iter()).all(|v| *v == 0.0));
        // Against central finite differences.
        for c in 0..6 {
            // The share moves the states by little: a larger step keeps the difference above
            // the rounding of `vx` (its curvature is small). The others at 1e-5 relative:
            // `d vx / d hs` is 2e-4, and at 1e-6 the rounding of `vx` (20 m/s, 4e-15) over
            // the step is 1e-8 of it, beyond the tolerance.
            let h = if c == 3 { 1e-4 } else { 1e-5 * p[c].abs() };
            let (mut up, mut dn) = (p, p);
            up[c] += h;
            dn[c] -= h;
            let dx = (vm.transition(&xa, &u, &up, dt).unwrap().x
                - vm.transition(&xa, &u, &dn, dt).unwrap().x)
                / (2.0 * h);
            let dy = (vm.observation(&xa, &u, &up).unwrap().y
                - vm.observation(&xa, &u, &dn).unwrap().y)
                / (2.0 * h);
            check_column(c, &dx, &dy, [1e-10, 1e-9]);
        }
        // The rolling-radius scale: `d/dc = (g(u (1 + h)) - g(u (1 - h))) / (2 c h)` with the
        // wheel speeds scaled.
        let k = 6;
        let h = 1e-6;
        let scaled = |s: f64| {
            let mut v = u;
            for w in ux::OMEGA {
                v[w] *= s;
            }
            v
        };
        let (up, dn) = (scaled(1.0 + h), scaled(1.0 - h));
        let dx = (vm.transition(&xa, &up, &p, dt).unwrap().x
            - vm.transition(&xa, &dn, &p, dt).unwrap().x)
            / (2.0 * h * p[k]);
        let dy = (vm.observation(&xa, &up, &p).unwrap().y
            - vm.observation(&xa, &dn, &p).unwrap().y)
            / (2.0 * h * p[k]);
        assert!(tr.f_p[(sx::VX, k)].abs() > 1.0, "the scale moves vx: {}", tr.f_p);
        check_column(k, &dx, &dy, [1e-8, 1e-7]);
        // Not estimated: its columns are zero.
        let fixed = VehicleModel { rolling_radius: None, ..vm.clone() };
        let (o, t) =
            (fixed.observation(&xa, &u, &p).unwrap(), fixed.transition(&xa, &u, &p, dt).unwrap());
        assert!(o.h_p.column(k).iter().chain(t.f_p.column(k).iter()).all(|v| *v == 0.0));
    }
}

/// `VehicleSettings::param_walk_min` reaches the parameter filter: the random walk decays to
/// its floor and stays there; without a floor it decays as eq. 4.62 says.
#[test]
fn the_random_walk_decays_to_its_floor() {
    let run = |floor: f64| {
        let mut s = VehicleSettings::<f64>::thesis_van();
        s.lambda = 0.9;
        s.param_walk_min = s.param_walk0.map(|w| w * floor);
        let mut f = VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0).unwrap();
        let w = 20.0 / FourDof::<f64>::thesis_van().nominal_rolling_radius();
        let u = SVector::from([0.0, w, w, w, w]);
        for _ in 0..200 {
            f.step(0.01, &u, &SVector::from([0.0, 0.0, 0.0, 0.0])).unwrap();
        }
        let VehicleEstimator::Coupled(d) = &f else { panic!("the default is the coupled form") };
        (s.param_walk0, *d.param_noise())
    };
    let (w0, q) = run(0.5);
    for i in 0..3 {
        let want = (0.5 * w0[i]).powi(2);
        assert!((q[i] - want).abs() <= 1e-12 * want, "{i}: {} vs {want}", q[i]);
    }
    let (w0, q) = run(0.0);
    assert!(q[px::MASS] < 1e-6 * w0[px::MASS].powi(2), "{}", q[px::MASS]);
}

#[test]
fn negative_parameter_standard_deviations_are_refused() {
    for field in 0..4 {
        let mut s = VehicleSettings::<f64>::thesis_van();
        let (name, a) = match field {
            0 => ("param_std0", &mut s.param_std0),
            1 => ("param_walk0", &mut s.param_walk0),
            2 => ("param_walk_min", &mut s.param_walk_min),
            _ => ("param_std_min", &mut s.param_std_min),
        };
        a[px::HS] = -1e-3;
        match VehicleEstimator::new(FourDof::thesis_van(), &s, 20.0) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// The shared linearisation's transition (`Drift::euler`) is the Euler step to first order in
/// the distance from the linearisation point: halving the distance quarters the error of the
/// predicted state, and the Jacobians equal the exact ones at the point.
#[test]
fn the_drift_transition_is_the_euler_step_to_first_order() {
    use dekf_core::filter::Independent;
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.lateral_relaxation = true;
    let vm = vehicle_model(&model, Independent);
    let p5 = Load::<f64>::load1().apply(&Inertial::unladen()).to_array();
    // The five, the roll-stiffness share, the torque gains, the rolling-radius scale.
    let p0 = SVector::<f64, 9>::from_fn(|i, _| match i {
        5 => 0.52,
        _ => p5.get(i).copied().unwrap_or(1.0),
    });
    let x0 = SVector::from([20.0, 0.3, 0.25, 0.03, 0.05, -0.01, 0.004, 0.02, -0.01]);
    let w = 20.0 / 0.35;
    let u = SVector::from([0.04, w * 1.01, w * 0.99, w * 1.02, w * 0.995]);
    let dt = 0.01;
    let (obs, drift) = vm.observation_and_drift(&x0, &u, &p0).unwrap();
    let drift = drift.expect("an Euler vehicle model returns its drift");
    // Same observation as the separate path.
    assert_eq!(obs, vm.observation(&x0, &u, &p0).unwrap());
    // At the point itself the transition is the exact one, Jacobians and input noise included.
    let exact = vm.transition(&x0, &u, &p0, dt).unwrap();
    let at = drift.euler(&x0, &p0, dt);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
    assert!(at.x.iter().zip(exact.x.iter()).all(|(a, b)| close(*a, *b)), "{} {}", at.x, exact.x);
    assert!(at.f_x.iter().zip(exact.f_x.iter()).all(|(a, b)| close(*a, *b)));
    assert!(at.f_p.iter().zip(exact.f_p.iter()).all(|(a, b)| close(*a, *b)));
    let qs = exact.q_input.abs().max();
    assert!((at.q_input - exact.q_input).abs().max() <= 1e-12 * qs);
    // Away from it: second-order error in the state and parameter offsets.
    let dx = SVector::from([0.2, 0.05, 0.02, 0.004, 0.02, 0.003, -0.002, 0.01, 0.01]);
    let dp = SVector::from([150.0, 0.03, 0.04, 60.0, 40.0, 0.02, 0.0, 0.0, 0.0]);
    let err = |k: f64| {
        let (x, p) = (x0 + dx * k, p0 + dp * k);
        let a = drift.euler(&x, &p, dt).x;
        let b = vm.transition(&x, &u, &p, dt).unwrap().x;
        (a - b).abs().max()
    };
    let (e1, e2, e4) = (err(1.0), err(0.5), err(0.25));
    assert!(e1 > 0.0 && e1 < 1e-2, "error at the full offset {e1}");
    for (big, small) in [(e1, e2), (e2, e4)] {
        let order = (big / small).log2();
        assert!((1.7..2.3).contains(&order), "convergence order {order} ({big} -> {small})");
    }
}

/// One linearisation per step (`StepLinearization::Shared`) gives the separate filter's
/// estimates to well within their uncertainty on the 4-DOF DLC data, for both
/// parameterisations; a failed shared step leaves the filter as it was.
#[test]
fn the_shared_linearisation_follows_the_separate_filter() {
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 3);
    for coupling in [Coupling::ParallelAxis, Coupling::Independent] {
        let run = |lin| {
            let mut s = VehicleSettings::thesis_van();
            s.coupling = coupling;
            s.linearization = lin;
            // The property is the linearisation's; the consider term scales both filters'
            // gains alike but amplifies their small differences (measured with it: 0.19
            // standard deviations at worst).
            s.consider_params = false;
            let mut f =
                VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
            let mut states = Vec::new();
            for d in &data {
                f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
                states.push(f.estimate());
            }
            (f, states)
        };
        let (_, sep) = run(StepLinearization::Separate);
        let (mut shared, sh) = run(StepLinearization::Shared);
        let mut worst = 0.0_f64;
        for (a, b) in sep.iter().zip(sh.iter()) {
            for i in 0..5 {
                worst = worst.max((a.state[i] - b.state[i]).abs() / a.state_std[i]);
            }
        }
        // Measured: 0.09 standard deviations at worst (vy, mid-manoeuvre).
        assert!(worst < 0.15, "{coupling:?}: state difference {worst} standard deviations");
        let (a, b) = (sep.last().unwrap(), sh.last().unwrap());
        for i in 0..5 {
            let rel = (a.params[i] - b.params[i]).abs() / a.params[i];
            let in_std = (a.params[i] - b.params[i]).abs() / a.params_std[i];
            let srel = (a.params_std[i] - b.params_std[i]).abs() / a.params_std[i];
            // Measured: at most 0.04 % (0.005 standard deviations) and 0.6 % of the std.
            assert!(rel < 0.002 && in_std < 0.02, "{coupling:?}: parameter {i}: {rel} / {in_std}");
            assert!(srel < 0.02, "{coupling:?}: std {i} differs by {:.3} %", 100.0 * srel);
        }
        // Atomic failure: an impossible step changes nothing, and the next good step gives
        // what it would have given.
        let mut copy = shared.clone();
        let d = &data[10];
        let bad = SVector::from([f64::NAN, 0.0, 0.0, 0.0, 0.0]);
        assert!(shared.step(d.dt, &bad, &SVector::from(d.z)).is_err());
        let r1 = shared.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        let r2 = copy.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        assert_eq!(r1, r2);
        assert_eq!(shared.estimate(), copy.estimate());
    }
}

/// The wheel torques ([`VehicleEstimator::step_driven`]) change the step only when they are
/// to be used: settings on, every torque finite, the speed at least `min_speed` and the
/// measured `|ax|` at least `min_accel`. Otherwise the step is [`VehicleEstimator::step`]'s,
/// bit for bit. When used, the `ax` innovation is the measurement minus the torques' `ax`.
#[test]
fn wheel_torques_are_used_only_when_usable() {
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 3);
    let torque = [0.0, 0.0, 700.0, 700.0];
    let run = |s: &VehicleSettings<f64>, t: Option<[f64; 4]>| {
        let mut f = VehicleEstimator::new(common::smoke_model(), s, data[0].x[sx::VX]).unwrap();
        let mut last = None;
        for d in data.iter().take(200) {
            let (u, z) = (SVector::from(d.u), SVector::from(d.z));
            last = Some(f.step_driven(d.dt, &u, &z, t.as_ref()).unwrap());
        }
        (f.estimate(), last.unwrap())
    };
    let mut s = VehicleSettings::thesis_van();
    let plain = run(&s, None);
    // The smoke data cruise: |ax| stays below the default 0.5 m/s^2, the torques are unused.
    assert_eq!(run(&s, Some(torque)), plain);
    assert_eq!(run(&s, Some([f64::NAN, 0.0, 700.0, 700.0])), plain);
    let mut off = s.clone();
    off.drive_torque = None;
    let (mut e_off, rep_off) = run(&off, Some(torque));
    // Without torques the gains are not modelled: reported as exactly 1 with no uncertainty.
    assert_eq!(e_off.torque_gain_std, SVector::<f64, 2>::zeros());
    e_off.torque_gain_std = plain.0.torque_gain_std;
    assert_eq!((e_off, rep_off), plain);
    let d = s.drive_torque.as_mut().unwrap();
    d.min_accel = 0.0;
    let mut slow = s.clone();
    slow.drive_torque.as_mut().unwrap().min_speed = 100.0;
    assert_eq!(run(&slow, Some(torque)), plain);
    // Used: 1400 N m at the rear wheels is about 1.8 m/s^2 for the initial 2200 kg, which the
    // cruise does not show: the `ax` innovations are negative and the mass goes up.
    let (e, rep) = run(&s, Some(torque));
    assert!(rep.innovation[yx::AX] < -0.05, "ax innovation {}", rep.innovation[yx::AX]);
    assert!(e.params[px::MASS] > plain.0.params[px::MASS] + 100.0, "{:?}", e.params);
}

/// `VehicleSettings::slip_ax_params`: the vehicle model withholds the `ax` channel from the
/// parameter filter exactly when the slip forces give it and the setting is off; with the
/// torques in use the channel always informs the parameters, and the other channels always
/// do. On the smoke data (no torques) the setting changes the parameters, not the way the
/// state filter fuses the first step.
#[test]
fn the_slip_forces_ax_informs_the_parameters_only_when_asked() {
    use dekf_core::filter::{DriveTorque, Independent, VehicleModel};
    let model = FourDof::<f64>::thesis_van();
    let vm = |slip_ax_params: bool, drive: Option<[f64; 4]>| VehicleModel {
        slip_ax_params,
        drive,
        drive_noise: Some(DriveTorque::default()),
        ..vehicle_model(&model, Independent)
    };
    let p = Inertial::<f64>::unladen().to_array();
    // The five, the roll-stiffness share, the gains, the rolling-radius scale.
    let pf = SVector::<f64, 9>::from_fn(|i, _| match i {
        5 => 0.5,
        _ => p.get(i).copied().unwrap_or(1.0),
    });
    let x = SVector::<f64, NXA>::from_fn(|i, _| if i == sx::VX { 20.0 } else { 0.0 });
    let w = 20.0 / 0.35;
    let u = SVector::from([0.01, w, w, w * 1.002, w * 1.002]);
    for (slip, drive, ax) in [
        (true, None, true),
        (false, None, false),
        (false, Some([0.0, 0.0, 300.0, 300.0]), true),
        (true, Some([0.0, 0.0, 300.0, 300.0]), true),
    ] {
        let obs = vm(slip, drive).observation(&x, &u, &pf).unwrap();
        let mut want = [true; 4];
        want[yx::AX] = ax;
        assert_eq!(obs.informs_params, want, "slip_ax_params {slip}, torques {drive:?}");
    }
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 3);
    let run = |slip_ax_params: bool, steps: usize| {
        let s = VehicleSettings { slip_ax_params, ..VehicleSettings::thesis_van() };
        let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
        for d in data.iter().take(steps) {
            f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        }
        f.estimate()
    };
    // The first step: the smoke data start straight, but the empty van's rolling radii
    // against load 1's wheel speeds predict a slip acceleration that opens the mass gate
    // (`straight_cruise_does_not_move_the_parameters`). Only with the setting does that `ax`
    // move the mass; nothing else differs.
    let (first_with, first_without) = (run(true, 1), run(false, 1));
    let p0 = VehicleEstimator::new(common::smoke_model(), &VehicleSettings::thesis_van(), 20.0)
        .unwrap()
        .estimate()
        .params;
    assert_eq!(first_without.params, p0);
    assert_ne!(first_with.params[px::MASS], p0[px::MASS]);
    assert_eq!(first_with.state, first_without.state);
    let (with, without) = (run(true, 2000), run(false, 2000));
    assert_ne!(with.params, without.params, "the setting must change the parameter update");
}

/// The vehicle as a dual model with parameter map `map`, as the estimator builds it from the
/// thesis van's settings: Euler, the default excitation gate and input noise, the bias
/// states in the measurement, no torques. Tests change what they exercise.
fn vehicle_model<C>(model: &FourDof<f64>, map: C) -> dekf_core::filter::VehicleModel<f64, C> {
    dekf_core::filter::VehicleModel {
        model: model.clone(),
        integrator: dekf_core::vehicle::Integrator::Euler,
        map,
        excitation: dekf_core::filter::Excitation::default(),
        input_var: dekf_core::filter::SensorNoise::<f64>::default()
            .input_var(model.vehicle.steering_ratio),
        accel_bias: true,
        slip_ax_params: true,
        drive: None,
        drive_noise: None,
        roll_share: true,
        rolling_radius: None,
        steer_lagged: None,
        steer_measured: None,
        kappa_relaxed: None,
    }
}

/// The steering lag (`VehicleParams::steering_lag`): the first step takes the measured angle,
/// a step in the measured angle between two samples is followed exactly as the lag's response
/// to a ramp over that interval and then `exp(-t / tau)` (the discretisation for an input
/// linear between samples), a failed step leaves the lag's state as it was, and a reset or a
/// restart settles it at the next measured angle. With no lag the model sees the measured
/// angle.
#[test]
fn the_steering_lag_follows_a_step_exactly_and_only_on_successful_steps() {
    let model = FourDof::<f64>::thesis_van();
    let tau = model.vehicle.steering_lag;
    assert!(tau > 0.0);
    let s = VehicleSettings::<f64>::thesis_van();
    let mut f = VehicleEstimator::new(model.clone(), &s, 20.0).unwrap();
    let w = 20.0 / model.nominal_rolling_radius();
    let z = SVector::from([0.0, 0.0, 0.0, 0.0]);
    let (dt, d0, d1) = (0.01, 0.002, 0.012);
    assert_eq!(f.steer_lagged(), None);
    f.step(dt, &SVector::from([d0, w, w, w, w]), &z).unwrap();
    assert_eq!(f.steer_lagged(), Some(d0));
    let u1 = SVector::from([d1, w, w, w, w]);
    // The ramp from d0 to d1 over the first interval leaves `(d1 - d0) (tau / dt) (1 - e)` of
    // the step to go (`e = exp(-dt / tau)`), which then decays as `e` per step.
    let e = (-dt / tau).exp();
    for k in 1..=5 {
        f.step(dt, &u1, &z).unwrap();
        let want = d1 - (d1 - d0) * (tau / dt) * (1.0 - e) * e.powi(k - 1);
        let got = f.steer_lagged().unwrap();
        assert!((got - want).abs() <= 1e-15, "step {k}: {got} vs {want}");
    }
    let before = f.steer_lagged();
    assert!(f.step(f64::NAN, &u1, &z).is_err());
    assert_eq!(f.steer_lagged(), before, "a failed step does not move the lag");
    // The outputs are the model's at the last step's lagged angle, whatever `u`'s angle.
    let other = SVector::from([-0.03, w, w, w, w]);
    assert_eq!(f.outputs(&u1, None, f64::NAN), f.outputs(&other, None, f64::NAN));
    let mut restarted = f.clone();
    restarted.reset_state(20.0).unwrap();
    assert_eq!(restarted.steer_lagged(), None);
    assert_ne!(restarted.outputs(&u1, None, 0.0).ay, restarted.outputs(&other, None, 0.0).ay);
    f.reset();
    assert_eq!(f.steer_lagged(), None);
    // No lag: the measured angle.
    let mut m0 = model;
    m0.vehicle.steering_lag = 0.0;
    let mut g = VehicleEstimator::new(m0, &s, 20.0).unwrap();
    g.step(dt, &SVector::from([d0, w, w, w, w]), &z).unwrap();
    g.step(dt, &u1, &z).unwrap();
    assert_eq!(g.steer_lagged(), Some(d1));
}

/// The longitudinal tyre relaxation in the filter (`FourDof::relax_longitudinal`): the first
/// step starts settled at the kinematic slips, a step in the wheel speeds is followed at the
/// model's rate, a failed step leaves the relaxed slips as they were, the outputs see them, and
/// a reset or a restart settles them again. Off, the filter holds none.
#[test]
fn the_longitudinal_relaxation_advances_only_on_successful_steps() {
    use dekf_core::vehicle::state::ux;
    // At the wheel radius, so that the outputs' slips are the relaxed ones (the tyre's
    // rolling radius of each load adds to them: `vehicle_model.rs`).
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.effective_rolling_radius = false;
    assert!(model.relaxes_longitudinally());
    let s = VehicleSettings::<f64>::thesis_van();
    let vx = 20.0;
    let mut f = VehicleEstimator::new(model.clone(), &s, vx).unwrap();
    // Free rolling at the empty van's static loads (each wheel at its own rolling radius).
    let w = common::free_rolling_spins(&model, &Inertial::unladen(), vx);
    let z = SVector::from([0.0, 0.0, 0.0, 0.0]);
    let dt = 0.01;
    let u0 = SVector::from([0.0, w[0], w[1], w[2], w[3]]);
    assert_eq!(f.kappa_relaxed(), None);
    f.step(dt, &u0, &z).unwrap();
    let settled = f.kappa_relaxed().unwrap();
    assert_eq!(settled, f.outputs(&u0, None, f64::NAN).kappa, "the first step starts settled");
    // The rear wheels spin up by 2 %: their relaxed slips follow by 1 - exp(-dt D / sigma) of
    // the 0.02 (the rate at 20 m/s is about 80 1/s).
    let mut u1 = u0;
    u1[ux::OMEGA_RL] *= 1.02;
    u1[ux::OMEGA_RR] *= 1.02;
    let vx_before = f.estimate().state[sx::VX];
    f.step(dt, &u1, &z).unwrap();
    let one = f.kappa_relaxed().unwrap();
    let mut rear_moved = f64::INFINITY;
    for i in [2, 3] {
        let moved = one[i] - settled[i];
        assert!(moved > 0.005 && moved < 0.017, "wheel {i} moved {moved}");
        rear_moved = rear_moved.min(moved);
    }
    // The front wheels' speeds did not change; their slips move only with the estimate's
    // `vx`, which the faster rear wheels raise: down, by a fraction of the rears' move.
    let vx_rise = f.estimate().state[sx::VX] - vx_before;
    assert!(vx_rise > 0.0, "{vx_rise}");
    for i in [0, 1] {
        let moved = one[i] - settled[i];
        assert!(moved < 0.0 && -moved < 0.2 * rear_moved, "front wheel {i} moved {moved}");
    }
    let before = f.kappa_relaxed();
    assert!(f.step(f64::NAN, &u1, &z).is_err());
    assert_eq!(f.kappa_relaxed(), before, "a failed step does not move the relaxation");
    // The outputs see the relaxed slips, not the kinematic ones of the measured speeds.
    let out = f.outputs(&u1, None, f64::NAN).kappa;
    for i in 0..4 {
        assert!((out[i] - one[i]).abs() < 1e-12, "output slip {i}: {} vs {}", out[i], one[i]);
    }
    let mut restarted = f.clone();
    restarted.reset_state(vx).unwrap();
    assert_eq!(restarted.kappa_relaxed(), None);
    f.reset();
    assert_eq!(f.kappa_relaxed(), None);
    // Off: nothing is held, and the outputs are the kinematic slips of the measured speeds.
    let mut off = model;
    off.vehicle.longitudinal_relaxation = false;
    let mut g = VehicleEstimator::new(off, &s, vx).unwrap();
    g.step(dt, &u0, &z).unwrap();
    g.step(dt, &u1, &z).unwrap();
    assert_eq!(g.kappa_relaxed(), None);
    let kin = g.outputs(&u1, None, f64::NAN).kappa;
    // About the 2 % of the wheel speeds (the filter has moved its speed a little since).
    assert!(kin[2] > 0.015 && kin[2] < 0.021, "kinematic rear slip {}", kin[2]);
}

/// `VehicleEstimator::set_road`: the level road is the default model bit for bit; a road that
/// is not one (NaN, steeper than 45 degrees) is refused, naming the field, and the road kept;
/// a road given moves the estimate (the model's road terms, checked in `vehicle_model.rs`).
#[test]
fn the_road_is_set_checked_and_held() {
    use dekf_core::vehicle::Road;
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 3);
    let s = VehicleSettings::thesis_van();
    let run = |road: Option<Road<f64>>| {
        let mut f = VehicleEstimator::new(common::smoke_model(), &s, data[0].x[sx::VX]).unwrap();
        if let Some(r) = road {
            f.set_road(r).unwrap();
        }
        for d in &data {
            f.step(d.dt, &SVector::from(d.u), &SVector::from(d.z)).unwrap();
        }
        f
    };
    let plain = run(None);
    assert_eq!(plain.road(), Road::level());
    assert_eq!(run(Some(Road::level())).estimate(), plain.estimate());
    let bank = Road { grade: 0.0, bank: 0.03, bank_rate: 0.0 };
    let mut f = run(Some(bank));
    assert_ne!(f.estimate().state, plain.estimate().state);
    for bad in [Road { bank: f64::NAN, ..bank }, Road { grade: 1.0, ..bank }] {
        let e = f.set_road(bad).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
        assert_eq!(f.road(), bank);
    }
}

/// Settings with every optional part switched on and no default left in a float, so that
/// a field the cast forgot or mixed up shows.
fn settings_with_everything_on() -> VehicleSettings<f64> {
    let mut s = VehicleSettings::<f64>::thesis_van();
    s.freeze_rel_std = Some([0.011, 0.012, 0.013, 0.014, 0.015]);
    s.rolling_radius = Some(RollingRadius::default());
    s.lambda = 0.9987;
    s.gate = 23.7;
    s.qs[3] = 3.3e-6;
    s.noise.ay = 0.0712;
    s.load_shape.k_roll_sq = 0.1234;
    if let Some(d) = s.drive_torque.as_mut() {
        d.rel_std = 0.0321;
    }
    s
}

#[test]
fn a_cast_to_the_same_precision_changes_nothing() {
    let s = settings_with_everything_on();
    assert_eq!(s.cast::<f64>(), s);
    let mut model = FourDof::<f64>::thesis_van();
    model.reference_loads = Some([4100.0, 4200.0, 4300.0, 4400.0]);
    model.road = dekf_core::vehicle::Road { grade: 0.03, bank: -0.02, bank_rate: 0.001 };
    assert_eq!(model.cast::<f64>(), model);
    // f32 -> f64 -> f32 is exact too.
    let s32 = s.cast::<f32>();
    assert_eq!(s32.cast::<f64>().cast::<f32>(), s32);
}

#[test]
fn a_cast_to_f32_rounds_every_value_to_nearest() {
    let s = settings_with_everything_on();
    let s32 = s.cast::<f32>();
    #[allow(clippy::cast_possible_truncation)]
    let r = |v: f64| v as f32;
    assert_eq!(s32.lambda, r(0.9987));
    assert_eq!(s32.gate, r(23.7));
    assert_eq!(s32.qs.map(f64::from), s.qs.map(|v| f64::from(r(v))));
    assert_eq!(s32.noise.ay, r(0.0712));
    assert_eq!(s32.load_shape.k_roll_sq, r(0.1234));
    assert_eq!(s32.drive_torque.map(|d| d.rel_std), Some(r(0.0321)));
    assert_eq!(s32.freeze_rel_std.map(|a| a[4]), Some(r(0.015)));
    assert_eq!(s32.empty.mass, 2200.0);
    assert_eq!((s32.coupling, s32.linearization), (s.coupling, s.linearization));
    let m32 = FourDof::<f64>::thesis_van().cast::<f32>();
    let d32 = FourDof::<f32>::thesis_van();
    assert_eq!(m32.vehicle.steering_ratio, d32.vehicle.steering_ratio);
    assert_eq!(m32.tire.coeffs.fnomin, d32.tire.coeffs.fnomin);
}

#[test]
fn an_f32_estimator_configured_in_f64_is_the_f32_default() {
    // The thesis van's f64 defaults cast to f32 are the f32 defaults: the same estimator.
    let cast = VehicleEstimator::new(
        FourDof::<f64>::thesis_van().cast::<f32>(),
        &VehicleSettings::<f64>::thesis_van().cast::<f32>(),
        20.0,
    )
    .unwrap();
    let direct = VehicleEstimator::new(
        FourDof::<f32>::thesis_van(),
        &VehicleSettings::<f32>::thesis_van(),
        20.0,
    )
    .unwrap();
    let (mut a, mut b) = (cast, direct);
    let w = 20.0 / 0.3405;
    let u = SVector::<f32, NU>::from([0.02, w, w, w, w]);
    let z = SVector::<f32, 4>::from([0.1, 1.9, 0.0, 0.05]);
    for _ in 0..50 {
        a.step(0.01, &u, &z).unwrap();
        b.step(0.01, &u, &z).unwrap();
    }
    let (ea, eb) = (a.estimate(), b.estimate());
    assert_eq!(ea.state, eb.state);
    assert_eq!(ea.params, eb.params);
    assert_eq!(ea.params_std, eb.params_std);
}
