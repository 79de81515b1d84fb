//! Exact Jacobians of the 4-DOF model by forward-mode automatic differentiation.
//!
//! One evaluation of [`FourDof::eval_full`] on [`Dual`] numbers seeded with the `NX` states,
//! the `NP` parameters and the `NU` inputs gives `f`, `h` and the six Jacobians `df/dx`,
//! `df/dp`, `df/du`, `dh/dx`, `dh/dp`, `dh/du` exactly (to rounding). The tests compare them
//! with central finite differences. The input Jacobians carry the noise of the measured
//! inputs (wheel speeds, steering angle) into the filter's noise covariances.
//!
//! # Mapped parameter directions
//! A filter that estimates `NPD` parameters `q` with the model's parameters `p = g(q)` needs
//! `df/dq = (df/dp) (dg/dq)`. Seeding each model parameter `p_j` with the row `j` of the map's
//! Jacobian `dg/dq` `(NP x NPD)` instead of a unit vector gives `df/dq` directly, in `NPD`
//! directions instead of `NP` (forward mode propagates any seed matrix: Griewank & Walther,
//! *Evaluating Derivatives*, 2nd ed., 2008, sec. 3.1, the tangent `x' = S` for a seed matrix
//! `S`). The coupled parameterisation (`q = [m, b, hs]`) then carries `NX + 3 + NU = 15`
//! directions instead of 17 ([`FourDof::linearize_mapped`]).

use super::four_dof::{FourDof, Outputs};
use super::state::{NP, NU, NW, NX, NY};
use crate::dual::Dual;
use crate::real::Float;
use nalgebra::{SMatrix, SVector};

/// Number of derivative directions: the states, the parameters, then the inputs.
pub const ND: usize = NX + NP + NU;

/// The model and its Jacobians at one point; the parameter Jacobians in `NPD` parameter
/// directions (the model's `NP` by default, module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization<T: Float, const NPD: usize = NP> {
    /// `f(x, u, p)` `(NX)`.
    pub f: SVector<T, NX>,
    /// `h(x, u, p)` `(NY)`.
    pub h: SVector<T, NY>,
    /// `df/dx` `(NX x NX)`.
    pub dfdx: SMatrix<T, NX, NX>,
    /// `df/dp` `(NX x NPD)`.
    pub dfdp: SMatrix<T, NX, NPD>,
    /// `dh/dx` `(NY x NX)`.
    pub dhdx: SMatrix<T, NY, NX>,
    /// `dh/dp` `(NY x NPD)`.
    pub dhdp: SMatrix<T, NY, NPD>,
    /// `df/du` `(NX x NU)`.
    pub dfdu: SMatrix<T, NX, NU>,
    /// `dh/du` `(NY x NU)`.
    pub dhdu: SMatrix<T, NY, NU>,
}

/// A dual vector's value and its `(R x NX)`, `(R x NPD)`, `(R x NU)` Jacobians.
pub type Split<T, const R: usize, const NPD: usize = NP> =
    (SVector<T, R>, SMatrix<T, R, NX>, SMatrix<T, R, NPD>, SMatrix<T, R, NU>);

/// Dual states, parameters and inputs in `ND` directions.
pub type Seeded<T, const ND_: usize = ND> =
    ([Dual<T, ND_>; NX], [Dual<T, ND_>; NP], [Dual<T, ND_>; NU]);

/// Seeds the states as directions `0..NX`, the parameters as `NX..NX+NP` and the inputs as
/// `NX+NP..ND`.
pub fn seed<T: Float>(x: &[T; NX], p: &[T; NP], u: &[T; NU]) -> Seeded<T> {
    let xd = core::array::from_fn(|i| Dual::variable(x[i], i));
    let pd = core::array::from_fn(|j| Dual::variable(p[j], NX + j));
    let ud = core::array::from_fn(|k| Dual::variable(u[k], NX + NP + k));
    (xd, pd, ud)
}

/// Seeds the states as directions `0..NX`, the parameters with the rows of `dp`
/// `(NP x NPD)` in directions `NX..NX+NPD` (module docs), the inputs as `NX+NPD..NDD`.
/// `NDD` must be `NX + NPD + NU` (checked at compile time).
pub fn seed_mapped<T: Float, const NPD: usize, const NDD: usize>(
    x: &[T; NX],
    p: &[T; NP],
    dp: &SMatrix<T, NP, NPD>,
    u: &[T; NU],
) -> Seeded<T, NDD> {
    const { assert!(NDD == NX + NPD + NU) };
    let xd = core::array::from_fn(|i| Dual::variable(x[i], i));
    let pd = core::array::from_fn(|j| {
        let mut d = Dual::constant(p[j]);
        for c in 0..NPD {
            d.eps[NX + c] = dp[(j, c)];
        }
        d
    });
    let ud = core::array::from_fn(|k| Dual::variable(u[k], NX + NPD + k));
    (xd, pd, ud)
}

/// The front axle's roll-stiffness share as the mapped evaluations see it
/// ([`FourDof::linearize_mapped_share`]): its value and its derivative with respect to the
/// `NPD` parameters of interest (zero: a fixed share).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollShareSeed<T: Float, const NPD: usize> {
    /// The share [-].
    pub value: T,
    /// `d share / d q` `(NPD)`.
    pub d: [T; NPD],
}

impl<T: Float, const NPD: usize> RollShareSeed<T, NPD> {
    /// A share that no parameter of interest moves.
    pub fn fixed(value: T) -> Self {
        Self { value, d: [T::ZERO; NPD] }
    }

    /// The share as a dual number in the directions of [`seed_mapped`] (`NDD = NX + NPD +
    /// NU`).
    pub fn seed<const NDD: usize>(&self) -> Dual<T, NDD> {
        const { assert!(NDD == NX + NPD + NU) };
        let mut s = Dual::constant(self.value);
        for c in 0..NPD {
            s.eps[NX + c] = self.d[c];
        }
        s
    }
}

/// Splits a dual vector of length `R` into its value and its Jacobians.
pub fn split<T: Float, const R: usize>(v: &[Dual<T, ND>; R]) -> Split<T, R> {
    split_mapped(v)
}

/// [`split`] for the directions of [`seed_mapped`].
pub fn split_mapped<T: Float, const R: usize, const NPD: usize, const NDD: usize>(
    v: &[Dual<T, NDD>; R],
) -> Split<T, R, NPD> {
    const { assert!(NDD == NX + NPD + NU) };
    let val = SVector::<T, R>::from_fn(|i, _| v[i].re);
    let dx = SMatrix::<T, R, NX>::from_fn(|i, j| v[i].eps[j]);
    let dp = SMatrix::<T, R, NPD>::from_fn(|i, j| v[i].eps[NX + j]);
    let du = SMatrix::<T, R, NU>::from_fn(|i, j| v[i].eps[NX + NPD + j]);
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
        self.linearize_mapped(x, u, p, &SMatrix::identity(), torque)
    }

    /// [`Self::linearize_driven`] with the parameter Jacobians in `NPD` directions: `dp`
    /// `(NP x NPD)` is the derivative of the model parameters `p` with respect to the `NPD`
    /// parameters of interest, and `dfdp`, `dhdp` are the derivatives with respect to those
    /// (module docs). The torques are data; a caller whose torques depend on its parameters
    /// chains that through [`Outputs::ax_sensor_per_torque`] (the filter's torque gains,
    /// [`crate::filter::TorqueGain`]). `NDD = NX + NPD + NU` (checked at compile time).
    pub fn linearize_mapped<const NPD: usize, const NDD: usize>(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        dp: &SMatrix<T, NP, NPD>,
        torque: Option<&[T; NW]>,
    ) -> (Linearization<T, NPD>, Outputs<Dual<T, NDD>>) {
        let share = RollShareSeed::fixed(self.vehicle.front_roll_share);
        self.linearize_mapped_share(x, u, p, dp, &share, torque)
    }

    /// [`Self::linearize_mapped`] with the front axle's roll-stiffness share as one more
    /// mapped parameter direction: its value and its derivative with respect to the `NPD`
    /// parameters of interest ([`FourDof::eval_with_share`]).
    pub fn linearize_mapped_share<const NPD: usize, const NDD: usize>(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        dp: &SMatrix<T, NP, NPD>,
        share: &RollShareSeed<T, NPD>,
        torque: Option<&[T; NW]>,
    ) -> (Linearization<T, NPD>, Outputs<Dual<T, NDD>>) {
        let (xd, pd, ud) = seed_mapped(x, p, dp, u);
        let out = self.eval_with_share(&xd, &ud, &pd, share.seed(), torque);
        let (f, dfdx, dfdp, dfdu) = split_mapped(&out.xdot);
        let (h, dhdx, dhdp, dhdu) = split_mapped(&out.y);
        (Linearization { f, h, dfdx, dfdp, dhdx, dhdp, dfdu, dhdu }, out)
    }
}
