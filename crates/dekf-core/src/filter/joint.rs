//! The joint (augmented-state) EKF over a [`DualModel`]: one filter over `[x, p]`, the
//! reference against which the dual filter's approximations are measured.
//!
//! The dual EKF ([`super::DualEkf`]) runs two filters on one innovation and keeps no
//! state-parameter cross covariance; the recurrent sensitivity `dx/dp` (Wan & Nelson 2001)
//! stands in for it. The joint EKF keeps the whole covariance of the augmented state
//! `xa = [x, p]` (`NA = NX + NP`; Ljung 1979 analyses both): with
//! `F = [[df/dx, df/dp], [0, I]]`, `H = [dh/dx, dh/dp]` and `Q = diag(qs dt + Gu Su Gu^T,
//! qp)`, one step is the textbook EKF (thesis eq. 3.37-3.41 on `xa`).
//!
//! Shared with the dual filter, so that a difference between the two is the filters', not
//! their settings': the model and its Jacobians, the settings' `qs`, `r`, the parameters'
//! random walk `qp` (decaying by `lambda` to `qp_min`), bounds and variance floors, the
//! per-channel gate with `gate_max_consecutive`, the excitation gate (a parameter that is
//! not excited keeps its value: its rows of the gain are zero, the Joseph form keeps the
//! covariance exact for that gain) and the channels withheld from the parameters
//! (`Observation::informs_params`: their columns of the parameters' gain rows are zero).
//! Not shared: the consider term and `param_r_scale` (the
//! joint filter carries the parameters' uncertainty in its covariance), the convergence
//! freeze, and the shared linearisation (the joint filter linearises twice per step).
//!
//! Its cost is an `NA x NA` covariance algebra per step (`14 x 14` for the coupled vehicle
//! against `9 x 9` and `5 x 5`): a reference for validation, not the production filter.

use nalgebra::{SMatrix, SVector};

use super::dual::{check_step_inputs, force_after_rejections, DualEkf, DualModel, DualSettings};
use super::ekf::{
    all_finite, corrected_cov, gain, gate, innovation_cov, mask, symmetrize, CovarianceUpdate,
    Decision,
};
use crate::error::Error;
use crate::real::Float;

/// The joint EKF: augmented state `[x (NX), p (NP)]` of dimension `NA = NX + NP`.
#[derive(Clone, Debug)]
pub struct JointEkf<
    T: Float,
    M,
    const NX: usize,
    const NU: usize,
    const NY: usize,
    const NP: usize,
    const NA: usize,
> {
    model: M,
    settings: DualSettings<T, NX, NY, NP>,
    x: SVector<T, NX>,
    p: SVector<T, NP>,
    /// Covariance of `[x, p]` `(NA x NA)`.
    cov: SMatrix<T, NA, NA>,
    qp: SVector<T, NP>,
    u_prev: Option<SVector<T, NU>>,
    rejected_run: [u32; NY],
    steps: u64,
}

/// One joint step's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointReport<T: Float, const NY: usize, const NP: usize> {
    /// Innovation `z - h(x-, u, p-)` (zero where not used).
    pub innovation: SVector<T, NY>,
    /// Per-channel decision.
    pub decisions: [Decision; NY],
    /// Which parameters the step could update (the excitation gate).
    pub updated: [bool; NP],
}

impl<T, M, const NX: usize, const NU: usize, const NY: usize, const NP: usize, const NA: usize>
    JointEkf<T, M, NX, NU, NY, NP, NA>
where
    T: Float,
    M: DualModel<T, NX, NU, NY, NP> + Clone,
{
    /// The joint filter at a dual filter's current estimate: its model, settings, state,
    /// parameters and (block-diagonal) covariance. Errors unless `NA = NX + NP`.
    pub fn from_dual(dual: &DualEkf<T, M, NX, NU, NY, NP>) -> Result<Self, Error> {
        if NA != NX + NP {
            return Err(Error::InvalidParameter {
                name: "JointEkf NA",
                value: NA as f64,
                rule: "NA = NX + NP",
            });
        }
        let mut cov = SMatrix::<T, NA, NA>::zeros();
        cov.fixed_view_mut::<NX, NX>(0, 0).copy_from(dual.state_cov());
        cov.fixed_view_mut::<NP, NP>(NX, NX).copy_from(dual.param_cov());
        Ok(Self {
            model: dual.model().clone(),
            settings: dual.settings().clone(),
            x: *dual.state(),
            p: *dual.params(),
            cov,
            qp: *dual.param_noise(),
            u_prev: None,
            rejected_run: [0; NY],
            steps: 0,
        })
    }

    /// One step of length `dt` with input `u` and measurement `z` (NaN: missing; the same
    /// checks of the data as the dual filter's). On error nothing changes.
    #[allow(non_snake_case)]
    pub fn step(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
    ) -> Result<JointReport<T, NY, NP>, Error> {
        check_step_inputs(dt, u, z)?;
        let s = &self.settings;
        // Prediction of [x, p] (eq. 3.37-3.38 on the augmented state).
        let u_hold = self.u_prev.as_ref().unwrap_or(u);
        let tr = self.model.transition(&self.x, u_hold, &self.p, dt)?;
        let mut F = SMatrix::<T, NA, NA>::identity();
        F.fixed_view_mut::<NX, NX>(0, 0).copy_from(&tr.f_x);
        F.fixed_view_mut::<NX, NP>(0, NX).copy_from(&tr.f_p);
        let mut P = F * self.cov * F.transpose();
        {
            let mut pxx = P.fixed_view_mut::<NX, NX>(0, 0);
            pxx += tr.q_input;
        }
        for i in 0..NX {
            P[(i, i)] += s.qs[i] * dt;
        }
        let mut qp_next = self.qp;
        for i in 0..NP {
            P[(NX + i, NX + i)] += self.qp[i];
            qp_next[i] = (self.qp[i] * s.lambda).max(s.qp_min[i]);
        }
        let P = symmetrize(&P);
        let x_pred = tr.x;
        if !(all_finite(&x_pred) && all_finite(&P)) {
            return Err(Error::NonFinite { what: "joint prediction" });
        }

        // Correction (eq. 3.39-3.41 on the augmented state).
        let obs = self.model.observation(&x_pred, u, &self.p)?;
        let r = s.r + obs.r_input;
        let mut H = SMatrix::<T, NY, NA>::zeros();
        H.fixed_view_mut::<NY, NX>(0, 0).copy_from(&obs.h_x);
        H.fixed_view_mut::<NY, NP>(0, NX).copy_from(&obs.h_p);
        let mut S = innovation_cov(&H, &P, &r);
        let (mut e, _, mut decisions) = gate(z, &obs.y, &S.diagonal(), s.gate);
        let mut rejected_run = self.rejected_run;
        force_after_rejections(
            &mut decisions,
            &mut e,
            z,
            &obs.y,
            &mut rejected_run,
            s.gate_max_consecutive,
        );
        mask(&mut H, &mut S, &r, &decisions);
        let (mut K, _) = gain(&P, &H, &S, &e, "joint innovation covariance")?;
        let excited = self.model.excitation(&self.x, &x_pred, &obs.y, dt);
        for (j, ex) in excited.iter().enumerate() {
            if !ex {
                K.row_mut(NX + j).fill(T::ZERO);
            }
        }
        // A channel withheld from the parameters (`Observation::informs_params`) moves the
        // state only: its column of the parameters' gain rows is zero.
        for (i, informs) in obs.informs_params.iter().enumerate() {
            if !informs {
                K.fixed_view_mut::<NP, 1>(NX, i).fill(T::ZERO);
            }
        }
        let dxa = K * e;
        let mut cov = corrected_cov(&P, &K, &H, &r, CovarianceUpdate::Joseph);
        let x_new = x_pred + dxa.fixed_rows::<NX>(0);
        let mut p_new = self.p + dxa.fixed_rows::<NP>(NX);
        for i in 0..NP {
            p_new[i] = p_new[i].max(s.p_min[i]).min(s.p_max[i]);
            let k = NX + i;
            if cov[(k, k)] < s.var_min[i] {
                cov[(k, k)] = s.var_min[i];
            }
        }
        if !(all_finite(&x_new) && all_finite(&p_new) && all_finite(&cov)) {
            return Err(Error::NonFinite { what: "joint correction" });
        }
        self.x = x_new;
        self.p = p_new;
        self.cov = cov;
        self.qp = qp_next;
        self.u_prev = Some(*u);
        self.rejected_run = rejected_run;
        self.steps += 1;
        Ok(JointReport { innovation: e, decisions, updated: excited })
    }

    /// Restarts the state at `x` with covariance `ps0` and no correlation with the
    /// parameters, keeping the parameters and their covariance (as
    /// [`DualEkf::reset_state`]).
    pub fn reset_state(&mut self, x: SVector<T, NX>) -> Result<(), Error> {
        if !all_finite(&x) {
            return Err(Error::NonFinite { what: "state" });
        }
        let pp = self.param_cov();
        self.cov = SMatrix::zeros();
        for i in 0..NX {
            self.cov[(i, i)] = self.settings.ps0[i];
        }
        self.cov.fixed_view_mut::<NP, NP>(NX, NX).copy_from(&pp);
        self.x = x;
        self.u_prev = None;
        self.rejected_run = [0; NY];
        Ok(())
    }

    /// The state estimate `(NX)`.
    pub fn state(&self) -> &SVector<T, NX> {
        &self.x
    }
    /// The parameter estimate `(NP)`.
    pub fn params(&self) -> &SVector<T, NP> {
        &self.p
    }
    /// The covariance of `[x, p]` `(NA x NA)`.
    pub fn cov(&self) -> &SMatrix<T, NA, NA> {
        &self.cov
    }
    /// The parameters' covariance block `(NP x NP)`.
    pub fn param_cov(&self) -> SMatrix<T, NP, NP> {
        self.cov.fixed_view::<NP, NP>(NX, NX).into_owned()
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }
    /// The model, mutable (data of the coming step, as [`DualEkf::model_mut`]).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
}
