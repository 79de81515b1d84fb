//! Exact Jacobians of the 4-DOF model by forward-mode automatic differentiation.
//!
//! One evaluation of [`FourDof::eval_full`] on [`Dual`] numbers seeded with the `NX` states,
//! the `NP` parameters and the `NU` inputs gives `f`, `h` and the six Jacobians `df/dx`,
//! `df/dp`, `df/du`, `dh/dx`, `dh/dp`, `dh/du` exactly (to rounding). The tests compare them
//! with central finite differences. The input Jacobians carry the noise of the measured
//! inputs (wheel speeds, steering angle) into the filter's noise covariances.

use super::four_dof::{FourDof, Outputs};
use super::state::{NP, NU, NW, NX, NY};
use crate::dual::Dual;
use crate::real::Float;
use nalgebra::{SMatrix, SVector};

/// Number of derivative directions: the states, the parameters, then the inputs.
pub const ND: usize = NX + NP + NU;

/// The model and its Jacobians at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization<T: Float> {
    /// `f(x, u, p)` `(NX)`.
    pub f: SVector<T, NX>,
    /// `h(x, u, p)` `(NY)`.
    pub h: SVector<T, NY>,
    /// `df/dx` `(NX x NX)`.
    pub dfdx: SMatrix<T, NX, NX>,
    /// `df/dp` `(NX x NP)`.
    pub dfdp: SMatrix<T, NX, NP>,
    /// `dh/dx` `(NY x NX)`.
    pub dhdx: SMatrix<T, NY, NX>,
    /// `dh/dp` `(NY x NP)`.
    pub dhdp: SMatrix<T, NY, NP>,
    /// `df/du` `(NX x NU)`.
    pub dfdu: SMatrix<T, NX, NU>,
    /// `dh/du` `(NY x NU)`.
    pub dhdu: SMatrix<T, NY, NU>,
}

/// A dual vector's value and its `(R x NX)`, `(R x NP)`, `(R x NU)` Jacobians.
pub type Split<T, const R: usize> =
    (SVector<T, R>, SMatrix<T, R, NX>, SMatrix<T, R, NP>, SMatrix<T, R, NU>);

/// Dual states, parameters and inputs.
pub type Seeded<T> = ([Dual<T, ND>; NX], [Dual<T, ND>; NP], [Dual<T, ND>; NU]);

/// Seeds the states as directions `0..NX`, the parameters as `NX..NX+NP` and the inputs as
/// `NX+NP..ND`.
pub fn seed<T: Float>(x: &[T; NX], p: &[T; NP], u: &[T; NU]) -> Seeded<T> {
    let xd = core::array::from_fn(|i| Dual::variable(x[i], i));
    let pd = core::array::from_fn(|j| Dual::variable(p[j], NX + j));
    let ud = core::array::from_fn(|k| Dual::variable(u[k], NX + NP + k));
    (xd, pd, ud)
}

/// Splits a dual vector of length `R` into its value and its Jacobians.
pub fn split<T: Float, const R: usize>(v: &[Dual<T, ND>; R]) -> Split<T, R> {
    let val = SVector::<T, R>::from_fn(|i, _| v[i].re);
    let dx = SMatrix::<T, R, NX>::from_fn(|i, j| v[i].eps[j]);
    let dp = SMatrix::<T, R, NP>::from_fn(|i, j| v[i].eps[NX + j]);
    let du = SMatrix::<T, R, NU>::from_fn(|i, j| v[i].eps[NX + NP + j]);
    (val, dx, dp, du)
}

impl<T: Float> FourDof<T> {
    /// The model, the measurement and their exact Jacobians at `(x, u, p)`.
    /// Also returns the full dual outputs (derived quantities with their gradients).
    pub fn linearize(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
    ) -> (Linearization<T>, Outputs<Dual<T, ND>>) {
        self.linearize_driven(x, u, p, None)
    }

    /// [`Self::linearize`] with the measured wheel torques ([`FourDof::eval_driven`]).
    pub fn linearize_driven(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        torque: Option<&[T; NW]>,
    ) -> (Linearization<T>, Outputs<Dual<T, ND>>) {
        let (xd, pd, ud) = seed(x, p, u);
        let out = self.eval_driven(&xd, &ud, &pd, torque);
        let (f, dfdx, dfdp, dfdu) = split(&out.xdot);
        let (h, dhdx, dhdp, dhdu) = split(&out.y);
        (Linearization { f, h, dfdx, dfdp, dhdx, dhdp, dfdu, dhdu }, out)
    }
}
