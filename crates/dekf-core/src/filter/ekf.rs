//! The extended Kalman filter: the prediction and correction primitives both halves of the
//! Dual EKF use, and a plain state EKF over an [`EkfModel`].
//!
//! Equations (thesis section 3.2.4 with erratum 1 of `NOTES.md`; Simon, *Optimal State
//! Estimation*, 2006, section 13.2):
//!
//! - prediction: `x- = f(x, u)`, `P- = F P F^T + Q`;
//! - correction: `S = H P- H^T + R`, `K = P- H^T S^-1`, `x = x- + K (y - h(x-))`,
//!   `P = (I - K H) P- (I - K H)^T + K R K^T` (Joseph form, the default: valid for any gain and
//!   keeps `P` symmetric positive semi-definite in floating point), then symmetrised.
//!
//! Measurements: `R` is diagonal. A component that is missing (NaN) or that fails the
//! chi-square gate is removed exactly (its row of `H` is zeroed, which decouples it in `S`),
//! so the others are still fused. A failed Cholesky factorisation of `S` or a non-finite result
//! is an [`Error`]; the primitives are pure functions, so the caller's filter state is untouched.

use crate::error::Error;
use crate::real::Float;
use nalgebra::{SMatrix, SVector};

/// How the corrected covariance is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CovarianceUpdate {
    /// `P = (I - K H) P- (I - K H)^T + K R K^T`: valid for any gain (so also for the partial,
    /// gated gains of the parameter filter), numerically robust. The default.
    #[default]
    Joseph,
    /// `P = (I - K H) P-`: the textbook short form (thesis eq. 3.40), cheaper, optimal gain only.
    Standard,
}

/// What happened to each measurement component in one correction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    /// Fused.
    Used,
    /// Missing (NaN) in the input: skipped.
    Missing,
    /// Failed the chi-square gate: rejected, not fused.
    Rejected,
}

/// The result of one correction, per measurement component and in total.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Correction<T: Float, const NY: usize> {
    /// Innovation `y - h(x-)` (zero where missing) `(NY)`.
    pub innovation: SVector<T, NY>,
    /// Innovation variance `S_ii = (H P- H^T + R)_ii` `(NY)`.
    pub innovation_var: SVector<T, NY>,
    /// Normalised innovation squared per component, `e_i^2 / S_ii` (zero where missing).
    pub nis_each: SVector<T, NY>,
    /// Joint NIS `e^T S^-1 e` over the fused components (chi-square with `used` degrees of
    /// freedom for a consistent filter).
    pub nis: T,
    /// Number of fused components.
    pub used: usize,
    /// Decision per component.
    pub decisions: [Decision; NY],
}

/// Measurement gating and covariance options of a correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CorrectionOptions<T> {
    /// Per-component chi-square gate on `e_i^2 / S_ii` (1 degree of freedom): a component
    /// above it is rejected. `f64::INFINITY` disables the gate. Default 25 (a 5-sigma gate;
    /// the probability that a consistent filter rejects a good sample is 5.7e-7).
    pub gate: T,
    /// Covariance form.
    pub covariance: CovarianceUpdate,
}

impl<T: Float> Default for CorrectionOptions<T> {
    fn default() -> Self {
        Self { gate: T::of(25.0), covariance: CovarianceUpdate::Joseph }
    }
}

/// Decides, per component, whether a measurement is used: present (finite) and inside the gate.
/// Returns the masked innovation, the per-component statistics and the decisions.
pub fn gate<T: Float, const NY: usize>(
    z: &SVector<T, NY>,
    y_pred: &SVector<T, NY>,
    s_diag: &SVector<T, NY>,
    gate: T,
) -> (SVector<T, NY>, SVector<T, NY>, [Decision; NY]) {
    let mut e = SVector::<T, NY>::zeros();
    let mut nis = SVector::<T, NY>::zeros();
    let mut d = [Decision::Missing; NY];
    for i in 0..NY {
        if !z[i].is_finite() {
            continue;
        }
        let ei = z[i] - y_pred[i];
        let ni = ei * ei / s_diag[i];
        nis[i] = ni;
        if ni <= gate {
            e[i] = ei;
            d[i] = Decision::Used;
        } else {
            d[i] = Decision::Rejected;
        }
    }
    (e, nis, d)
}

/// `H P H^T + R` for a diagonal `R`.
pub fn innovation_cov<T: Float, const N: usize, const NY: usize>(
    h: &SMatrix<T, NY, N>,
    p: &SMatrix<T, N, N>,
    r: &SVector<T, NY>,
) -> SMatrix<T, NY, NY> {
    let mut s = h * p * h.transpose();
    for i in 0..NY {
        s[(i, i)] += r[i];
    }
    s
}

/// Removes the components not [`Decision::Used`] from `H` and `S` exactly: zero row `i` of
/// `H`, zero row and column `i` of `S` and put `R_ii` on its diagonal. The gain column of a
/// removed component is then exactly zero.
pub fn mask<T: Float, const N: usize, const NY: usize>(
    h: &mut SMatrix<T, NY, N>,
    s: &mut SMatrix<T, NY, NY>,
    r: &SVector<T, NY>,
    decisions: &[Decision; NY],
) {
    for i in 0..NY {
        if decisions[i] != Decision::Used {
            h.row_mut(i).fill(T::ZERO);
            s.row_mut(i).fill(T::ZERO);
            s.column_mut(i).fill(T::ZERO);
            s[(i, i)] = r[i];
        }
    }
}

/// The Kalman gain `K = P H^T S^-1` `(N x NY)` and the joint NIS `e^T S^-1 e`, through a
/// Cholesky factorisation of `S`. `S` not positive definite is an error.
pub fn gain<T: Float, const N: usize, const NY: usize>(
    p: &SMatrix<T, N, N>,
    h: &SMatrix<T, NY, N>,
    s: &SMatrix<T, NY, NY>,
    e: &SVector<T, NY>,
    what: &'static str,
) -> Result<(SMatrix<T, N, NY>, T), Error> {
    if !all_finite(s) {
        return Err(Error::NonFinite { what });
    }
    let chol = s.cholesky().ok_or(Error::NotPositiveDefinite { what })?;
    // K^T = S^-1 H P (S and P symmetric).
    let kt = chol.solve(&(h * p));
    let nis = e.dot(&chol.solve(e));
    Ok((kt.transpose(), nis))
}

/// The corrected covariance for gain `K` (any gain in Joseph form), symmetrised.
pub fn corrected_cov<T: Float, const N: usize, const NY: usize>(
    p: &SMatrix<T, N, N>,
    k: &SMatrix<T, N, NY>,
    h: &SMatrix<T, NY, N>,
    r: &SVector<T, NY>,
    form: CovarianceUpdate,
) -> SMatrix<T, N, N> {
    let ikh = SMatrix::<T, N, N>::identity() - k * h;
    let out = match form {
        CovarianceUpdate::Joseph => {
            // K R K^T = (K R) K^T for the diagonal R: one product instead of NY outer ones.
            let mut kr = *k;
            for (j, mut col) in kr.column_iter_mut().enumerate() {
                col *= r[j];
            }
            ikh * p * ikh.transpose() + kr * k.transpose()
        }
        CovarianceUpdate::Standard => ikh * p,
    };
    symmetrize(&out)
}

/// `(A + A^T) / 2`.
pub fn symmetrize<T: Float, const N: usize>(a: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    (a + a.transpose()) * T::of(0.5)
}

/// Whether every entry is finite.
pub fn all_finite<T: Float, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    m.iter().all(|v| v.is_finite())
}

/// A nonlinear model for the plain EKF: discrete transition and measurement, each with its
/// Jacobian.
pub trait EkfModel<T: Float, const NX: usize, const NU: usize, const NY: usize> {
    /// `x_k = f(x_{k-1}, u, dt)` and `F = df/dx` `(NX x NX)`.
    fn transition(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
        dt: T,
    ) -> Result<(SVector<T, NX>, SMatrix<T, NX, NX>), Error>;
    /// `y = h(x, u)` and `H = dh/dx` `(NY x NX)`.
    fn measurement(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
    ) -> Result<(SVector<T, NY>, SMatrix<T, NY, NX>), Error>;
}

/// A plain extended Kalman filter over an [`EkfModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct Ekf<T: Float, const NX: usize, const NY: usize> {
    /// State estimate `(NX)`.
    pub x: SVector<T, NX>,
    /// State covariance `(NX x NX)`.
    pub p: SMatrix<T, NX, NX>,
    /// Process noise per step `(NX x NX)`.
    pub q: SMatrix<T, NX, NX>,
    /// Measurement noise variances (diagonal `R`) `(NY)`.
    pub r: SVector<T, NY>,
    /// Gating and covariance form.
    pub options: CorrectionOptions<T>,
}

impl<T: Float, const NX: usize, const NY: usize> Ekf<T, NX, NY> {
    /// Prediction: `x- = f(x, u)`, `P- = F P F^T + Q`. On error nothing changes.
    pub fn predict<M: EkfModel<T, NX, NU, NY>, const NU: usize>(
        &mut self,
        model: &M,
        u: &SVector<T, NU>,
        dt: T,
    ) -> Result<(), Error> {
        let (x, f) = model.transition(&self.x, u, dt)?;
        let p = symmetrize(&(f * self.p * f.transpose() + self.q));
        if !(all_finite(&x) && all_finite(&p)) {
            return Err(Error::NonFinite { what: "EKF prediction" });
        }
        self.x = x;
        self.p = p;
        Ok(())
    }

    /// Correction with measurement `z` (NaN components are skipped). On error nothing changes.
    pub fn correct<M: EkfModel<T, NX, NU, NY>, const NU: usize>(
        &mut self,
        model: &M,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
    ) -> Result<Correction<T, NY>, Error> {
        let (y, mut h) = model.measurement(&self.x, u)?;
        let mut s = innovation_cov(&h, &self.p, &self.r);
        let s_diag = s.diagonal();
        let (e, nis_each, decisions) = gate(z, &y, &s_diag, self.options.gate);
        mask(&mut h, &mut s, &self.r, &decisions);
        let (k, nis) = gain(&self.p, &h, &s, &e, "EKF innovation covariance S")?;
        let x = self.x + k * e;
        let p = corrected_cov(&self.p, &k, &h, &self.r, self.options.covariance);
        if !(all_finite(&x) && all_finite(&p)) {
            return Err(Error::NonFinite { what: "EKF correction" });
        }
        self.x = x;
        self.p = p;
        let used = decisions.iter().filter(|d| **d == Decision::Used).count();
        Ok(Correction { innovation: e, innovation_var: s_diag, nis_each, nis, used, decisions })
    }
}
