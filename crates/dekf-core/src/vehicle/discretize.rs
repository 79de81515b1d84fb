//! Discretisation of the continuous model (thesis section 3.1.3).
//!
//! - forward Euler, the thesis' choice (eq. 3.10): `x_k = x_{k-1} + T f(x_{k-1}, u_{k-1})`;
//! - classical fourth-order Runge-Kutta, with the input held over the step (zero-order hold).
//!
//! Both are generic over [`Real`], so the discrete Jacobians `F = dx_k/dx_{k-1}` and
//! `G = dx_k/dp` come exactly from the same code on dual numbers ([`FourDof::step_linearized`]).

use super::four_dof::FourDof;
use super::jacobian::{seed_mapped, split_mapped, RollShareSeed};
use super::state::{NP, NU, NX};
use crate::real::{Float, Real};
use nalgebra::{SMatrix, SVector};

/// The integration scheme of one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Forward Euler (thesis eq. 3.10). One model evaluation per step.
    #[default]
    Euler,
    /// Classical Runge-Kutta of order 4. Four model evaluations per step.
    Rk4,
}

/// One discrete step and its exact Jacobians; `G` in `NPD` parameter directions (the
/// model's `NP` by default; [`FourDof::step_linearized_mapped`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteStep<T: Float, const NPD: usize = NP> {
    /// `x_k` `(NX)`.
    pub x: SVector<T, NX>,
    /// `F = dx_k / dx_{k-1}` `(NX x NX)`.
    pub f_x: SMatrix<T, NX, NX>,
    /// `G = dx_k / dp` `(NX x NPD)`.
    pub f_p: SMatrix<T, NX, NPD>,
    /// `dx_k / du` `(NX x NU)` (the input held over the step).
    pub f_u: SMatrix<T, NX, NU>,
}

fn axpy<S: Real>(x: &[S; NX], k: S, d: &[S; NX]) -> [S; NX] {
    let mut out = *x;
    for i in 0..NX {
        out[i] += k * d[i];
    }
    out
}

impl<T: Float> FourDof<T> {
    /// Advances the state by `dt` [s] with input `u` held constant.
    pub fn step<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[T; NU],
        p: &[S; NP],
        dt: T,
        integrator: Integrator,
    ) -> [S; NX] {
        self.step_full(x, &u.map(S::cst), p, dt, integrator)
    }

    /// [`Self::step`] with the inputs in the model's scalar (for input derivatives).
    pub fn step_full<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
        dt: T,
        integrator: Integrator,
    ) -> [S; NX] {
        self.step_share(x, u, p, S::cst(self.vehicle.front_roll_share), dt, integrator)
    }

    /// [`Self::step_full`] with the front axle's roll-stiffness share `share`
    /// ([`FourDof::eval_with_share`]).
    pub fn step_share<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
        share: S,
        dt: T,
        integrator: Integrator,
    ) -> [S; NX] {
        let h = S::cst(dt);
        let f = |x: &[S; NX]| self.eval_with_share(x, u, p, share, None).xdot;
        match integrator {
            Integrator::Euler => axpy(x, h, &f(x)),
            Integrator::Rk4 => {
                let half = S::cst(dt * T::of(0.5));
                let k1 = f(x);
                let k2 = f(&axpy(x, half, &k1));
                let k3 = f(&axpy(x, half, &k2));
                let k4 = f(&axpy(x, h, &k3));
                let mut out = *x;
                let sixth = S::cst(dt / T::of(6.0));
                for i in 0..NX {
                    out[i] += sixth * (k1[i] + S::lit(2.0) * (k2[i] + k3[i]) + k4[i]);
                }
                out
            }
        }
    }

    /// One step with its exact discrete Jacobians `F`, `G` and `dx_k/du`.
    pub fn step_linearized(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T> {
        self.step_linearized_mapped::<NP, { super::jacobian::ND }>(
            x,
            u,
            p,
            &SMatrix::identity(),
            dt,
            integrator,
        )
    }

    /// [`Self::step_linearized`] with `G` in `NPD` parameter directions: `dp` `(NP x NPD)` is
    /// the derivative of the model parameters with respect to the parameters of interest
    /// ([`super::jacobian`], mapped parameter directions). `NDD = NX + NPD + NU` (checked at
    /// compile time).
    pub fn step_linearized_mapped<const NPD: usize, const NDD: usize>(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        dp: &SMatrix<T, NP, NPD>,
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T, NPD> {
        let share = RollShareSeed::fixed(self.vehicle.front_roll_share);
        self.step_linearized_mapped_share::<NPD, NDD>(x, u, p, dp, &share, dt, integrator)
    }

    /// [`Self::step_linearized_mapped`] with the front axle's roll-stiffness share as one
    /// more mapped parameter direction ([`FourDof::linearize_mapped_share`]).
    #[allow(clippy::too_many_arguments)]
    pub fn step_linearized_mapped_share<const NPD: usize, const NDD: usize>(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        dp: &SMatrix<T, NP, NPD>,
        share: &RollShareSeed<T, NPD>,
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T, NPD> {
        let (xd, pd, ud) = seed_mapped::<T, NPD, NDD>(x, p, dp, u);
        let next = self.step_share(&xd, &ud, &pd, share.seed(), dt, integrator);
        let (x, f_x, f_p, f_u) = split_mapped(&next);
        DiscreteStep { x, f_x, f_p, f_u }
    }
}
