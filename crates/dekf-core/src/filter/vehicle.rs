//! The vehicle as a [`DualModel`]: the 4-DOF model with the thesis' settings.
//!
//! Two parameterisations of the parameter filter (thesis section 4.3.2), selected by type:
//! - [`Independent`]: all five parameters `[m, b, hs, iz, ix]` are estimated (`NP = 5`);
//! - [`Coupled`]: `[m, b, hs]` are estimated (`NP = 3`) and `iz`, `ix` follow from them by the
//!   parallel-axis coupling ([`crate::vehicle::coupling`]), with its exact Jacobian.
//!
//! Both append the front axle's share of the roll stiffness `k_f` ([`RollShare`]), the
//! torque sensor's two gains `[g_drive, g_brake]` ([`TorqueGain`]) and the rolling-radius
//! scale `c_w` ([`RollingRadius`]), so the filter's parameter vectors are `[m, b, hs, k_f,
//! g_drive, g_brake, c_w]` and `[m, b, hs, iz, ix, k_f, g_drive, g_brake, c_w]`.
//!
//! [`VehicleEstimator`] wraps either behind one API that always reports five parameters
//! (and the gains apart).

use super::dual::{
    Convergence, Drift, DualEkf, DualModel, DualSettings, Freeze, Observation, ParamInnovation,
    ParamJacobian, StepLinearization, StepReport, Transition,
};
use super::ekf::{CovarianceUpdate, EkfModel};
use super::joint::{JointEkf, JointReport};
use crate::dual::Dual;
use crate::error::Error;
use crate::real::{impl_cast, Float, Real};
use crate::vehicle::coupling::{estimated_inertias, LoadShape};
use crate::vehicle::state::{px, sx, ux, yx, NP, NU, NW, NX, NY};
use crate::vehicle::{
    DiscreteStep, FourDof, Inertial, Integrator, Linearization, Outputs, Road, RollShareSeed,
};
use nalgebra::{SMatrix, SVector};

/// Speed, in units of [`crate::vehicle::VehicleParams::low_speed`], below which the vehicle
/// model returns no drift for [`StepLinearization::Shared`] (every step there linearises
/// twice). Measured on the truth simulator's constant-radius run, which brakes to a stop (3
/// seeds, RMS error of `ax` without the parameter update): separate 0.2642 m/s^2, shared
/// without this limit 0.3017, with it at 1.5 / 2 / 3 v0: 0.2649 / 0.2645 / 0.2643.
pub const SHARED_MIN_SPEED: f64 = 3.0;

/// Number of accelerometer bias states `[b_ax, b_ay]` appended to the vehicle state in the
/// filter ([`AccelBias`]).
pub const NB: usize = 2;
/// The filter's state dimension: the vehicle state `[vx, vy, r, phi, p, s_f, s_r]` (layout
/// [`crate::vehicle::state::sx`]), then the accelerometer biases `[b_ax, b_ay]`.
pub const NXA: usize = NX + NB;
/// Index of the `ax` accelerometer bias in the filter state.
pub const BIAS_AX: usize = NX;
/// Index of the `ay` accelerometer bias in the filter state.
pub const BIAS_AY: usize = NX + 1;

/// Number of torque sensor gains `[g_drive, g_brake]` ([`TorqueGain`]), the last parameters
/// of either parameterisation.
pub const NG: usize = 2;

/// Model parameters `[m, b, hs]` estimated by the coupled parameterisation.
pub const NM_COUPLED: usize = 3;

/// Number of roll-stiffness share parameters (the front axle's share `k_f`, [`RollShare`]):
/// the last parameter before the gains in either parameterisation.
pub const NS: usize = 1;

/// Number of rolling-radius scale parameters (`c_w`, [`RollingRadius`]): the last parameter
/// of either parameterisation.
pub const NR: usize = 1;

/// Number of parameters of the coupled parameterisation `[m, b, hs, k_f, g_drive, g_brake,
/// c_w]`.
pub const NP_COUPLED: usize = NM_COUPLED + NS + NG + NR;

/// Number of parameters of the independent parameterisation `[m, b, hs, iz, ix, k_f,
/// g_drive, g_brake, c_w]`.
pub const NP_INDEPENDENT: usize = NP + NS + NG + NR;

/// Derivative directions of the coupled parameterisation's model evaluations: the states,
/// `[m, b, hs, k_f]` and the inputs ([`crate::vehicle::FourDof::linearize_mapped_share`]).
/// The gains are not among them: only the torques see them, and their columns are chained in
/// afterwards ([`widen_lin`]).
pub const ND_COUPLED: usize = NX + NM_COUPLED + NS + NU;

/// Derivative directions of the independent parameterisation's model evaluations: the
/// states, `[m, b, hs, iz, ix, k_f]` and the inputs.
pub const ND_INDEPENDENT: usize = NX + NP + NS + NU;

/// Index of the roll-stiffness share in a parameter vector of `npf` parameters.
pub const fn roll_share_index(npf: usize) -> usize {
    npf - NR - NG - NS
}

/// Index of the drive gain in a parameter vector of `npf` parameters.
const fn gain_drive(npf: usize) -> usize {
    npf - NR - NG
}

/// Index of the brake gain in a parameter vector of `npf` parameters.
const fn gain_brake(npf: usize) -> usize {
    npf - NR - 1
}

/// Index of the rolling-radius scale in a parameter vector of `npf` parameters.
pub const fn radius_scale_index(npf: usize) -> usize {
    npf - 1
}

/// How the parameter filter's parameters map onto the model's five. The last [`NG`] of the
/// `NPF` are the torque sensor's gains, which only the wheel torques see; the one before them
/// ([`roll_share_index`]) is the front axle's roll-stiffness share, which the model takes
/// apart from its five ([`FourDof::eval_with_share`]).
pub trait ParamMap<T: Float, const NPF: usize>: Clone {
    /// The model parameters `[m, b, hs, iz, ix]` and their Jacobian `(5 x NPF)` (zero in the
    /// share's and the gains' columns).
    fn to_model(&self, p: &SVector<T, NPF>) -> ([T; NP], SMatrix<T, NP, NPF>);

    /// [`FourDof::linearize_mapped_share`] at the filter's parameters `p` with the wheel
    /// torques the model sees and their derivative with respect to `p` (`torque`,
    /// [`TorqueGain::apply`]), its parameter Jacobians with respect to `p` `(. x NPF)`: the
    /// model evaluated on `NX + (NPF - NG) + NU` directions, the model parameters seeded with
    /// the rows of the map's Jacobian ([`crate::vehicle::jacobian`], mapped parameter
    /// directions) and the share with its own, and the gains' columns chained in through the
    /// torques ([`widen_lin`]).
    fn linearize(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NPF>,
        torque: Option<(&[T; NW], &SMatrix<T, NW, NPF>)>,
    ) -> Linearization<T, NPF>;

    /// [`FourDof::step_linearized_mapped_share`] at the filter's parameters `p`, `G` with
    /// respect to them `(NX x NPF)`, as [`Self::linearize`]; the transition does not depend on
    /// the gains (their columns are zero, and are not carried through the evaluation).
    fn step_linearized(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NPF>,
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T, NPF>;
}

/// All five parameters estimated independently.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Independent;

/// The model evaluations' parameter directions of the independent parameterisation: the five
/// model parameters and the share.
const NMS_INDEPENDENT: usize = NP + NS;

impl Independent {
    /// The five model parameters of `p`, their seed `(5 x 6)` and the share's.
    #[allow(clippy::type_complexity)]
    fn seeds<T: Float>(
        p: &SVector<T, NP_INDEPENDENT>,
    ) -> ([T; NP], SMatrix<T, NP, NMS_INDEPENDENT>, RollShareSeed<T, NMS_INDEPENDENT>) {
        let mut share = RollShareSeed::fixed(p[roll_share_index(NP_INDEPENDENT)]);
        share.d[NP] = T::ONE;
        (
            core::array::from_fn(|i| p[i]),
            SMatrix::from_fn(|i, j| if i == j { T::ONE } else { T::ZERO }),
            share,
        )
    }
}

impl<T: Float> ParamMap<T, NP_INDEPENDENT> for Independent {
    fn to_model(
        &self,
        p: &SVector<T, NP_INDEPENDENT>,
    ) -> ([T; NP], SMatrix<T, NP, NP_INDEPENDENT>) {
        (
            core::array::from_fn(|i| p[i]),
            SMatrix::from_fn(|i, j| if i == j { T::ONE } else { T::ZERO }),
        )
    }

    fn linearize(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NP_INDEPENDENT>,
        torque: Option<(&[T; NW], &SMatrix<T, NW, NP_INDEPENDENT>)>,
    ) -> Linearization<T, NP_INDEPENDENT> {
        let (p5, dp, share) = Self::seeds(p);
        let (lin, out) = model.linearize_mapped_share::<NMS_INDEPENDENT, ND_INDEPENDENT>(
            x,
            u,
            &p5,
            &dp,
            &share,
            torque.map(|t| t.0),
        );
        widen_lin(lin, &out, torque.map(|t| t.1))
    }

    fn step_linearized(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NP_INDEPENDENT>,
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T, NP_INDEPENDENT> {
        let (p5, dp, share) = Self::seeds(p);
        pad_gains(model.step_linearized_mapped_share::<NMS_INDEPENDENT, ND_INDEPENDENT>(
            x, u, &p5, &dp, &share, dt, integrator,
        ))
    }
}

/// A linearisation in the model evaluation's `NM` parameter directions (the model
/// parameters and the share) widened to the filter's `NPF = NM + NG + NR` parameters: the
/// gains' columns of `df/dp` are zero (the transition does not see the torques), the
/// rolling-radius scale's are filled in by [`VehicleModel`] (through the inputs), and `dh/dp` gains the torques' dependence on the filter's
/// parameters `dt` `(NW x NPF)` by the chain rule, `d y_ax / dp += sum_i (d ax_sensor / d T_i)
/// (d T_i / dp)` ([`crate::vehicle::Outputs::ax_sensor_per_torque`]; the torques enter no
/// other output).
fn widen_lin<T: Float, const NM: usize, const NPF: usize, const NDD: usize>(
    lin: Linearization<T, NM>,
    out: &Outputs<Dual<T, NDD>>,
    dt: Option<&SMatrix<T, NW, NPF>>,
) -> Linearization<T, NPF> {
    const { assert!(NPF == NM + NG + NR) };
    let mut dhdp = pad_cols::<T, NY, NM, NPF>(&lin.dhdp);
    if let (Some(dt), Some(per)) = (dt, &out.ax_sensor_per_torque) {
        for j in 0..NPF {
            let mut d = T::ZERO;
            for w in 0..NW {
                d += per[w].re * dt[(w, j)];
            }
            dhdp[(yx::AX, j)] += d;
        }
    }
    Linearization {
        f: lin.f,
        h: lin.h,
        dfdx: lin.dfdx,
        dfdp: pad_cols(&lin.dfdp),
        dhdx: lin.dhdx,
        dhdp,
        dfdu: lin.dfdu,
        dhdu: lin.dhdu,
    }
}

/// A matrix of `NM` parameter columns with zero columns for the torque gains appended
/// and the rolling-radius scale (`NPF = NM + NG + NR`).
fn pad_cols<T: Float, const R: usize, const NM: usize, const NPF: usize>(
    m: &SMatrix<T, R, NM>,
) -> SMatrix<T, R, NPF> {
    const { assert!(NPF == NM + NG + NR) };
    pad_zero_cols(m)
}

/// A matrix of `NM` columns with `NPF - NM` zero columns appended.
fn pad_zero_cols<T: Float, const R: usize, const NM: usize, const NPF: usize>(
    m: &SMatrix<T, R, NM>,
) -> SMatrix<T, R, NPF> {
    const { assert!(NPF >= NM) };
    SMatrix::from_fn(|i, j| if j < NM { m[(i, j)] } else { T::ZERO })
}

/// A discrete step in the model parameters' `NM` directions with zero columns for the
/// torque gains and the rolling-radius scale appended (`NPF = NM + NG + NR`).
fn pad_gains<T: Float, const NM: usize, const NPF: usize>(
    s: DiscreteStep<T, NM>,
) -> DiscreteStep<T, NPF> {
    const { assert!(NPF == NM + NG + NR) };
    DiscreteStep { x: s.x, f_x: s.f_x, f_p: pad_cols(&s.f_p), f_u: s.f_u }
}

/// The model evaluations' parameter directions of the coupled parameterisation: `[m, b, hs]`
/// and the share.
const NMS_COUPLED: usize = NM_COUPLED + NS;

/// `[m, b, hs]` estimated; `iz`, `ix` from the parallel-axis coupling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupled<T> {
    /// The empty vehicle (reference of the coupling).
    pub empty: Inertial<T>,
    /// The load's assumed shape.
    pub shape: LoadShape<T>,
}

impl<T: Float> Coupled<T> {
    /// The five model parameters of `p`, their seed `(5 x 4)` (the coupling's Jacobian in
    /// `[m, b, hs]`, zero in the share's column) and the share's.
    #[allow(clippy::type_complexity)]
    fn seeds(
        &self,
        p: &SVector<T, NP_COUPLED>,
    ) -> ([T; NP], SMatrix<T, NP, NMS_COUPLED>, RollShareSeed<T, NMS_COUPLED>) {
        let (p5, j3) = self.model_of_three(p[0], p[1], p[2]);
        let mut share = RollShareSeed::fixed(p[roll_share_index(NP_COUPLED)]);
        share.d[NM_COUPLED] = T::ONE;
        (p5, pad_zero_cols(&j3), share)
    }

    /// The model parameters of `[m, b, hs]` and their Jacobian `(5 x 3)`.
    fn model_of_three(&self, m: T, b: T, hs: T) -> ([T; NP], SMatrix<T, NP, NM_COUPLED>) {
        let m = Dual::<T, NM_COUPLED>::variable(m, 0);
        let b = Dual::variable(b, 1);
        let hs = Dual::variable(hs, 2);
        let (iz, ix) = estimated_inertias(&self.empty, &self.shape, m, b, hs);
        let mut out = [T::ZERO; NP];
        let mut j = SMatrix::<T, NP, NM_COUPLED>::zeros();
        for (row, d) in [(px::MASS, m), (px::B, b), (px::HS, hs), (px::IZ, iz), (px::IX, ix)] {
            out[row] = d.re;
            for c in 0..NM_COUPLED {
                j[(row, c)] = d.eps[c];
            }
        }
        (out, j)
    }
}

impl<T: Float> Coupled<T> {
    /// The five parameters `[m, b, hs, iz, ix]` of the filter's `p` and their covariance for
    /// the filter's covariance `c`: the coupling's inertias by the unscented transform of `[m, b, hs]`
    /// (Julier & Uhlmann 2004, the symmetric set with `n + kappa = 3`, which matches a
    /// Gaussian's fourth moment along each axis), plus the load shape's own variance
    /// ([`LoadShape::own_inertia_var`]). The coupling is quadratic in the CoG offsets
    /// (`iz = iz_e + w (b_e - b)^2 + ...`), so at the empty vehicle its Jacobian is zero and a
    /// first-order propagation would report `iz`, `ix` as exactly known; the sigma points see
    /// the curvature. Falls back to the first-order propagation if the `[m, b, hs]` block is
    /// not positive definite.
    pub fn params5_and_cov(
        &self,
        p: &SVector<T, NP_COUPLED>,
        c: &SMatrix<T, NP_COUPLED, NP_COUPLED>,
    ) -> ([T; NP], SMatrix<T, NP, NP>) {
        let (p5, j) = self.to_model(p);
        let mut cov = j * c * j.transpose();
        let c3 = c.fixed_view::<NM_COUPLED, NM_COUPLED>(0, 0).into_owned();
        if let Some(chol) = c3.cholesky() {
            let l = chol.l() * Real::sqrt(T::of(3.0));
            let mean = SVector::<T, NM_COUPLED>::from([p[0], p[1], p[2]]);
            let w = T::ONE / T::of(6.0);
            let mut pts = [[T::ZERO; NP]; 2 * NM_COUPLED];
            for (k, pt) in pts.iter_mut().enumerate() {
                let sign = if k % 2 == 0 { T::ONE } else { -T::ONE };
                let q = mean + l.column(k / 2) * sign;
                let (iz, ix) = estimated_inertias(&self.empty, &self.shape, q[0], q[1], q[2]);
                *pt = [q[0], q[1], q[2], iz, ix];
            }
            let mut avg = [T::ZERO; NP];
            for pt in &pts {
                for i in 0..NP {
                    avg[i] += pt[i] * w;
                }
            }
            let mut ut = SMatrix::<T, NP, NP>::zeros();
            for pt in &pts {
                for a in 0..NP {
                    for b in 0..NP {
                        ut[(a, b)] += (pt[a] - avg[a]) * (pt[b] - avg[b]) * w;
                    }
                }
            }
            // `[m, b, hs]` map to themselves: their block stays the filter's exactly.
            for a in px::IZ..=px::IX {
                for b in 0..NP {
                    cov[(a, b)] = ut[(a, b)];
                    cov[(b, a)] = ut[(b, a)];
                }
            }
        }
        let (vz, vx) = self.shape.own_inertia_var(p5[px::MASS], self.empty.mass);
        cov[(px::IZ, px::IZ)] += vz;
        cov[(px::IX, px::IX)] += vx;
        (p5, cov)
    }
}

impl<T: Float> ParamMap<T, NP_COUPLED> for Coupled<T> {
    fn to_model(&self, p: &SVector<T, NP_COUPLED>) -> ([T; NP], SMatrix<T, NP, NP_COUPLED>) {
        let (out, j3) = self.model_of_three(p[0], p[1], p[2]);
        (out, pad_zero_cols(&j3))
    }

    fn linearize(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NP_COUPLED>,
        torque: Option<(&[T; NW], &SMatrix<T, NW, NP_COUPLED>)>,
    ) -> Linearization<T, NP_COUPLED> {
        let (p5, dp, share) = self.seeds(p);
        let (lin, out) = model.linearize_mapped_share::<NMS_COUPLED, ND_COUPLED>(
            x,
            u,
            &p5,
            &dp,
            &share,
            torque.map(|t| t.0),
        );
        widen_lin(lin, &out, torque.map(|t| t.1))
    }

    fn step_linearized(
        &self,
        model: &FourDof<T>,
        x: &[T; NX],
        u: &[T; NU],
        p: &SVector<T, NP_COUPLED>,
        dt: T,
        integrator: Integrator,
    ) -> DiscreteStep<T, NP_COUPLED> {
        let (p5, dp, share) = self.seeds(p);
        pad_gains(model.step_linearized_mapped_share::<NMS_COUPLED, ND_COUPLED>(
            x, u, &p5, &dp, &share, dt, integrator,
        ))
    }
}

/// Thresholds of the excitation gate: which parameters a step may update.
///
/// A parameter is only updated when the vehicle moves faster than `min_speed` and the
/// predicted motion excites it (values of the noise-free model prediction, so noise does not
/// open the gate):
/// - mass: `|ay| >= ay_min` or `|ax| >= ax_min` (force = mass x acceleration, either way;
///   see [`Excitation::ax_min`]);
/// - `b`, `hs`, `ix`: `|ay| >= ay_min` (cornering: yaw balance and roll moment);
/// - `iz`: `|yaw acceleration| >= yaw_acc_min` (yaw transients).
///
/// Straight cruising therefore leaves the parameters alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excitation<T> {
    /// Minimum speed [m/s]. Default 5.
    pub min_speed: T,
    /// Minimum longitudinal acceleration for the mass [m/s^2]. Default 0.5. Measured on the
    /// truth simulator (20 seeds, before the model had pitch and the filter input noise):
    /// infinity (mass from cornering only) improved the DLC with load 2 (worst mass error
    /// 5.5 % -> 2.8 %) but worsened the constant-radius and route runs (route unladen: `hs`
    /// +21 % -> +48 %). With pitch and input noise (10 seeds), infinity changes the DLC's worst
    /// mass errors from 5.5 / 2.1 / 4.5 % to 5.3 / 1.6 / 2.9 % (unladen / load 1 / load 2),
    /// and takes the route's mass from -17 / -13 % to -5 % (loads 1, 2; 3 seeds), but the
    /// unladen route diverges without it (`hs` +80 %, `ix` up to +2200 %): kept at 0.5 until
    /// the route's cornering bias is understood (issue 4's notes).
    pub ax_min: T,
    /// Minimum lateral acceleration [m/s^2]. Default 1.0.
    pub ay_min: T,
    /// Minimum yaw acceleration for `iz` [rad/s^2]. Default 0.1.
    pub yaw_acc_min: T,
}

impl_cast!(Excitation {
    floats: [min_speed, ax_min, ay_min, yaw_acc_min],
    arrays: [],
    copied: [],
    nested: [],
    optional: [],
});

impl<T: Float> Default for Excitation<T> {
    fn default() -> Self {
        Self {
            min_speed: T::of(5.0),
            ax_min: T::of(0.5),
            ay_min: T::of(1.0),
            yaw_acc_min: T::of(0.1),
        }
    }
}

impl<T: Float> Excitation<T> {
    /// The gate for the five model parameters.
    pub fn gate5(
        &self,
        x_prev: &SVector<T, NX>,
        x_pred: &SVector<T, NX>,
        y_pred: &SVector<T, NY>,
        dt: T,
    ) -> [bool; NP] {
        if !(Real::abs(x_pred[sx::VX]) >= self.min_speed) {
            return [false; NP];
        }
        let ax = Real::abs(y_pred[yx::AX]);
        let ay = Real::abs(y_pred[yx::AY]);
        let yaw_acc = Real::abs((x_pred[sx::YAW_RATE] - x_prev[sx::YAW_RATE]) / dt);
        let lat = ay >= self.ay_min;
        let mut g = [false; NP];
        g[px::MASS] = lat || ax >= self.ax_min;
        g[px::B] = lat;
        g[px::HS] = lat;
        g[px::IZ] = yaw_acc >= self.yaw_acc_min;
        g[px::IX] = lat;
        g
    }
}

/// The 4-DOF vehicle as a [`DualModel`] with parameter map `C`.
///
/// # Input noise
/// The inputs are measurements too: `u = u_true + w_u` with `w_u ~ N(0, Su)`,
/// `Su = diag(input_var)`. To first order, `x_k = f(x, u) = f(x, u_true) + Gu w_u` with
/// `Gu = dx_k/du` (exact, from the dual evaluation), so the step's process noise grows by
/// `Gu Su Gu^T` ([`Transition::q_input`]); likewise `h(x, u) = h(x, u_true) + Hu w_u` adds
/// `Hu Su Hu^T` to the measurement noise, of which the filter keeps the diagonal
/// ([`Observation::r_input`]; `R` stays diagonal, so the per-channel gate and the masking of
/// missing channels keep working). Neglected: the off-diagonal terms (the shared wheel speeds
/// correlate the `ax` and `ay` channels slightly), and the correlation between this step's
/// measurement noise and the next step's process noise (the prediction holds the same `u`).
#[derive(Clone, Debug)]
pub struct VehicleModel<T: Float, C> {
    /// The 4-DOF model.
    pub model: FourDof<T>,
    /// Discretisation.
    pub integrator: Integrator,
    /// Parameter map.
    pub map: C,
    /// Excitation gate.
    pub excitation: Excitation<T>,
    /// Noise variances of the measured inputs `u` (layout [`crate::vehicle::state::ux`]),
    /// mapped into the process and measurement noise through `df/du` and `dh/du`
    /// ([`SensorNoise::input_var`]).
    pub input_var: SVector<T, NU>,
    /// The measured wheel torques of the coming step [N m] (layout [`crate::vehicle::state::wheel`]),
    /// set by [`VehicleEstimator::step_driven`] for one step; `None`: the slip forces give `ax`.
    pub drive: Option<[T; NW]>,
    /// The torques' noise ([`DriveTorque`]); `None`: torques are never used.
    pub drive_noise: Option<DriveTorque<T>>,
    /// Whether the accelerometer bias states enter the measurement (`y_ax += b_ax`,
    /// `y_ay += b_ay`); without, they are decoupled from everything and stay at their initial
    /// value, and the filter is the vehicle-state filter.
    pub accel_bias: bool,
    /// Whether the slip forces' `ax` informs the parameters ([`VehicleSettings::slip_ax_params`]).
    pub slip_ax_params: bool,
    /// Whether the front axle's roll-stiffness share is estimated
    /// ([`VehicleSettings::roll_share`]); otherwise its derivatives are zero, so nothing
    /// learns it or considers its uncertainty, and it stays at its initial value.
    pub roll_share: bool,
    /// The rolling-radius scale's estimation ([`VehicleSettings::rolling_radius`]); `None`:
    /// its derivatives are zero and it stays at 1.
    pub rolling_radius: Option<RollingRadius<T>>,
    /// The road-wheel angle after the steering system's lag
    /// ([`crate::vehicle::VehicleParams::steering_lag`]) at the last successful step [rad];
    /// `None` before the first (the lag then starts settled at the measured angle).
    pub steer_lagged: Option<T>,
    /// The measured road-wheel angle (before the lag) at the last successful step [rad]: the
    /// lag takes the input as linear between samples ([`VehicleModel::lagged_steer`]).
    pub steer_measured: Option<T>,
    /// The wheels' relaxed longitudinal slips at the last successful step, at its estimate
    /// [-] (layout [`crate::vehicle::state::wheel`]; [`FourDof::relax_longitudinal`]); `None`
    /// before the first (the relaxation then starts settled at the kinematic slips) and when
    /// the relaxation is off.
    pub kappa_relaxed: Option<[T; NW]>,
}

impl<T: Float, C> VehicleModel<T, C> {
    /// Restarts the steering lag and the longitudinal tyre relaxation: both start settled at
    /// the next step's measured input; the rolling radius' reference loads are taken anew.
    pub fn restart_lags(&mut self) {
        self.steer_lagged = None;
        self.steer_measured = None;
        self.kappa_relaxed = None;
        self.model.reference_loads = None;
    }

    /// The road-wheel angle the model sees for the measured `steer` [rad] after a step of
    /// `dt` [s]: the first-order lag with time constant `tau` =
    /// [`crate::vehicle::VehicleParams::steering_lag`] discretised exactly for an input linear
    /// between the last measured angle `s_{k-1}` and this one (first-order hold),
    /// `d_k = s_k + (d_{k-1} - s_{k-1}) e - (s_k - s_{k-1}) (tau / dt) (1 - e)`,
    /// `e = exp(-dt / tau)`; the angle itself with no lag or no previous step. Since session 11:
    /// the newest sample held over the step (zero-order hold, `d_{k-1} + (1 - e) (s_k -
    /// d_{k-1})`) leads a ramp by half a sample; 20 seeds, DLC mass -0.1 (2.2) / -0.9 (1.3) /
    /// -1.9 (2.9) % against -0.2 (2.2) / -1.2 (1.6) / -2.0 (3.0) %, the constant radius and the
    /// route unchanged, every update-not-worse target as before (docs/diagnosis.md section 15;
    /// in session 9, before the load-transfer and relaxation fixes, this form made the load 2
    /// yaw rate worse with the update).
    pub fn lagged_steer(&self, steer: T, dt: T) -> T {
        let tau = self.model.vehicle.steering_lag;
        match (self.steer_lagged, self.steer_measured) {
            (Some(prev), Some(measured)) if tau > T::ZERO && dt > T::ZERO => {
                let e = Real::exp(-dt / tau);
                steer + (prev - measured) * e - (steer - measured) * (tau / dt) * (T::ONE - e)
            }
            _ => steer,
        }
    }
}

impl<T: Float, C> VehicleModel<T, C> {
    /// `Gu Su Gu^T`: the input noise's share of the process noise of one step.
    fn input_process_noise(&self, f_u: &SMatrix<T, NX, NU>) -> SMatrix<T, NX, NX> {
        let mut g = *f_u;
        for (j, mut col) in g.column_iter_mut().enumerate() {
            col *= Real::sqrt(self.input_var[j]);
        }
        g * g.transpose()
    }

    /// The diagonal of `Hu Su Hu^T`: the input noise's share of each measurement's variance,
    /// with the wheel torques' share of `ax` ([`DriveTorque`]) when they are used; `m` is the
    /// model's mass [kg].
    fn input_measurement_noise(&self, h_u: &SMatrix<T, NY, NU>, m: T) -> SVector<T, NY> {
        let mut r = SVector::from_fn(|i, _| {
            let mut v = T::ZERO;
            for j in 0..NU {
                v += h_u[(i, j)] * h_u[(i, j)] * self.input_var[j];
            }
            v
        });
        if let (Some(t), Some(n)) = (&self.drive, &self.drive_noise) {
            let veh = &self.model.vehicle;
            let rw = self.model.nominal_rolling_radius();
            let scale = rw * (m + T::of(NW as f64) * veh.wheel_inertia / (rw * rw));
            let mut var = T::ZERO;
            for ti in t {
                var += n.std * n.std + (n.rel_std * *ti) * (n.rel_std * *ti);
            }
            r[yx::AX] += var / (scale * scale);
        }
        r
    }

    /// The step's wheel torques, when the measurement is to use them.
    fn torque(&self) -> Option<&[T; NW]> {
        if self.drive_noise.is_some() {
            self.drive.as_ref()
        } else {
            None
        }
    }

    /// The step's wheel torques as the wheels see them at the filter's parameters `p` (the
    /// torque sensor's gains applied, [`TorqueGain::apply`]), with their derivative.
    fn gained_torque<const NPF: usize>(
        &self,
        p: &SVector<T, NPF>,
    ) -> Option<([T; NW], SMatrix<T, NW, NPF>)> {
        let modelled = self.drive_noise.is_some_and(|n| n.gain.is_some());
        self.torque().map(|t| {
            let (seen, d) = TorqueGain::apply(t, p);
            // Not modelled: the gains stay at 1 and nothing depends on them.
            (seen, if modelled { d } else { SMatrix::zeros() })
        })
    }

    /// The map's linearisation at the filter state `x` with this step's torques as the
    /// wheels see them ([`Self::gained_torque`]): `f`, `h` and every Jacobian from one
    /// evaluation.
    fn linearize_gained<const NPF: usize>(
        &self,
        x: &SVector<T, NXA>,
        u: &SVector<T, NU>,
        p: &SVector<T, NPF>,
    ) -> Linearization<T, NPF>
    where
        C: ParamMap<T, NPF>,
    {
        let t = self.gained_torque(p);
        let mut lin = self.map.linearize(
            &self.model,
            &vehicle_state(x),
            &arr(u),
            p,
            t.as_ref().map(|(t, d)| (t, d)),
        );
        if !self.roll_share {
            lin.dfdp.column_mut(roll_share_index(NPF)).fill(T::ZERO);
            lin.dhdp.column_mut(roll_share_index(NPF)).fill(T::ZERO);
        }
        if self.rolling_radius.is_some() {
            let k = radius_scale_index(NPF);
            lin.dfdp.set_column(k, &wheel_scale_column(&lin.dfdu, u, p[k]));
            lin.dhdp.set_column(k, &wheel_scale_column(&lin.dhdu, u, p[k]));
        }
        lin
    }

    /// Whether this step's torques can inform the drive and the brake gain: they are used
    /// ([`VehicleEstimator::step_driven`]), the gains are estimated ([`TorqueGain::estimate`]),
    /// the van is faster than the excitation's `min_speed`, and a wheel drives (brakes) by
    /// more than the torques' noise [`DriveTorque::std`].
    fn gains_excited(&self, vx: T) -> [bool; NG] {
        match (self.torque(), &self.drive_noise) {
            (Some(t), Some(n))
                if n.gain.is_some_and(|g| g.estimate)
                    && Real::abs(vx) >= self.excitation.min_speed =>
            {
                [t.iter().any(|v| *v > n.std), t.iter().any(|v| *v < -n.std)]
            }
            _ => [false; NG],
        }
    }

    /// The observation of a linearisation at the filter state `x` (parameter Jacobians in
    /// the filter's parameters): the model's `h` plus the accelerometer biases.
    fn observation_of<const NPF: usize>(
        &self,
        x: &SVector<T, NXA>,
        lin: &Linearization<T, NPF>,
        mass: T,
    ) -> Result<Observation<T, NXA, NY, NPF>, Error> {
        check(&lin.h, "measurement prediction")?;
        check(&lin.dhdx, "measurement Jacobian")?;
        let h_p = lin.dhdp;
        check(&h_p, "measurement parameter Jacobian")?;
        let r_input = self.input_measurement_noise(&lin.dhdu, mass);
        check(&r_input, "measurement input Jacobian")?;
        let mut y = lin.h;
        let mut h_x = SMatrix::<T, NY, NXA>::zeros();
        h_x.fixed_view_mut::<NY, NX>(0, 0).copy_from(&lin.dhdx);
        if self.accel_bias {
            y[yx::AX] += x[BIAS_AX];
            y[yx::AY] += x[BIAS_AY];
            h_x[(yx::AX, BIAS_AX)] = T::ONE;
            h_x[(yx::AY, BIAS_AY)] = T::ONE;
        }
        let mut informs_params = [true; NY];
        informs_params[yx::AX] = self.slip_ax_params || self.torque().is_some();
        Ok(Observation { y, h_x, h_p, r_input, informs_params })
    }

    /// Checks the state side of an evaluation (the discrete step or the drift: value `x`,
    /// `d/dx`, `d/dp` in the filter's parameters, `d/du`) and maps `d/du` into the input
    /// noise `Gu Su Gu^T`. `what` names the value and its Jacobian in errors.
    #[allow(clippy::type_complexity)]
    fn state_side<const NPF: usize>(
        &self,
        (x, f_x, f_p, f_u): (
            &SVector<T, NX>,
            &SMatrix<T, NX, NX>,
            &SMatrix<T, NX, NPF>,
            &SMatrix<T, NX, NU>,
        ),
        what: [&'static str; 2],
    ) -> Result<SMatrix<T, NX, NX>, Error> {
        check(x, what[0])?;
        check(f_x, what[1])?;
        check(f_p, "model parameter Jacobian")?;
        let q_input = self.input_process_noise(f_u);
        check(&q_input, "model input Jacobian")?;
        Ok(q_input)
    }
}

/// The coupled vehicle as a joint (augmented-state) EKF over `[x, m, b, hs, k_f, g_drive,
/// g_brake]` ([`JointEkf`]): the reference for the dual filter's approximations, built by
/// [`VehicleEstimator::joint`].
pub type JointVehicle<T> =
    JointEkf<T, VehicleModel<T, Coupled<T>>, NXA, NU, NY, NP_COUPLED, { NXA + NP_COUPLED }>;

impl<T: Float> JointVehicle<T> {
    /// One step with the measured wheel torques, used as [`VehicleEstimator::step_driven`]
    /// uses them.
    pub fn step_driven(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
        torque: Option<&[T; NW]>,
    ) -> Result<JointReport<T, NY, NP_COUPLED>, Error> {
        let drive = usable_drive(
            torque,
            self.model().drive_noise.as_ref(),
            self.state()[sx::VX],
            z[yx::AX],
        );
        let estimate = |f: &Self| (vehicle_state(f.state()), f.params5().0);
        let inputs = (drive, z[yx::AX], z[yx::AY]);
        let scale = self.params()[radius_scale_index(NP_COUPLED)];
        step_through_model(self, JointEkf::model_mut, estimate, inputs, scale, dt, u, |f, u| {
            f.step(dt, u, z)
        })
    }

    /// Restarts the state at speed `vx` [m/s], keeping the accelerometer biases' values and
    /// the parameters (as [`VehicleEstimator::reset_state`]).
    pub fn reset_vehicle_state(&mut self, vx: T) -> Result<(), Error> {
        self.reset_state(restart_state(vx, self.state()))?;
        self.model_mut().restart_lags();
        Ok(())
    }

    /// The five model parameters `[m, b, hs, iz, ix]` of the estimate (the coupling's
    /// inertias) and the torque gains.
    pub fn params5(&self) -> ([T; NP], [T; NG]) {
        let p = self.params();
        let (five, _) = self.model().map.to_model(p);
        (five, [p[gain_drive(NP_COUPLED)], p[gain_brake(NP_COUPLED)]])
    }
}

/// The wheel torques the estimator uses: given, finite, [`VehicleSettings::drive_torque`] on
/// and the estimated speed `vx` [m/s] at least its minimum ([`VehicleEstimator::step_driven`]).
fn usable_drive<T: Float>(
    torque: Option<&[T; NW]>,
    noise: Option<&DriveTorque<T>>,
    vx: T,
    ax: T,
) -> Option<[T; NW]> {
    match (torque, noise) {
        (Some(t), Some(n))
            if Real::abs(vx) >= n.min_speed
                && Real::abs(ax) >= n.min_accel
                && t.iter().all(|v| v.is_finite())
                && (n.braking || t.iter().all(|v| *v >= -n.std)) =>
        {
            Some(*t)
        }
        _ => None,
    }
}

/// One step of `f` with the wheel torques `drive` handed to its model for this step only,
/// and the measured inputs through the steering lag and the longitudinal tyre relaxation
/// ([`step_through_model`]).
fn step_with_drive<T: Float, C: ParamMap<T, NPF>, const NPF: usize>(
    f: &mut DualEkf<T, VehicleModel<T, C>, NXA, NU, NY, NPF>,
    drive: Option<[T; NW]>,
    dt: T,
    u: &SVector<T, NU>,
    z: &SVector<T, NY>,
) -> Result<StepReport<T, NY, NPF>, Error> {
    let estimate = |f: &DualEkf<T, VehicleModel<T, C>, NXA, NU, NY, NPF>| {
        (vehicle_state(f.state()), f.model().map.to_model(f.params()).0)
    };
    let inputs = (drive, z[yx::AX], z[yx::AY]);
    let scale = f.params()[radius_scale_index(NPF)];
    step_through_model(f, DualEkf::model_mut, estimate, inputs, scale, dt, u, |f, u| {
        f.step(dt, u, z)
    })
}

/// The one way a filter over a [`VehicleModel`] (dual or joint) takes a step: `model` is its
/// model accessor, `estimate` its vehicle state and model parameters, `step` its step with the
/// input the model is to see. The model gets the wheel torques `drive` for this step only, the
/// measured steer angle through the steering lag ([`VehicleModel::lagged_steer`]), and the
/// wheel speeds that give the wheels' relaxed longitudinal slips ([`FourDof::relax_longitudinal`])
/// predicted from the last estimate, carried to this step by the measured longitudinal
/// acceleration `ax` [m/s^2] (`vx' = ax + vy r`; NaN: not carried). When the wheels roll at
/// the tyre's rolling radius, the model's reference loads ([`FourDof::reference_loads`]) are
/// taken at the last estimate from the measured `ax` and `ay` (the specific force less the
/// roll's gravity share; the first-guess loads when either is missing). The measured wheel
/// speeds are taken times the rolling-radius scale `wheel_scale` ([`RollingRadius`]; 1 when it
/// is not estimated) before all of this. After a successful step the relaxed slips are taken
/// at the new estimate; the lags' states advance only then.
#[allow(clippy::too_many_arguments)]
fn step_through_model<F, T: Float, C, R>(
    f: &mut F,
    model: fn(&mut F) -> &mut VehicleModel<T, C>,
    estimate: fn(&F) -> ([T; NX], [T; NP]),
    (drive, ax, ay): (Option<[T; NW]>, T, T),
    wheel_scale: T,
    dt: T,
    u: &SVector<T, NU>,
    step: impl FnOnce(&mut F, &SVector<T, NU>) -> Result<R, Error>,
) -> Result<R, Error> {
    let rolls = model(f).model.rolls_at_tyre_radius();
    // The estimate (and the parameter map's evaluation) only where the relaxation or the
    // reference loads need it.
    let at_estimate = (rolls || model(f).kappa_relaxed.is_some()).then(|| estimate(f));
    let before = model(f).kappa_relaxed.zip(at_estimate);
    let m = model(f);
    let reference_before = m.model.reference_loads;
    if let Some((x, p)) = at_estimate.filter(|_| rolls) {
        m.model.reference_loads = (ax.is_finite() && ay.is_finite()).then(|| {
            let ay_cog = ay - m.model.normal_gravity() * Real::sin(x[sx::ROLL]);
            m.model.loads_for_accelerations(&x, &p, ax, ay_cog)
        });
    }
    let mut u = arr(u);
    scale_wheel_speeds(&mut u, wheel_scale);
    let measured = u[ux::STEER];
    u[ux::STEER] = m.lagged_steer(measured, dt);
    let seen = match before {
        Some((prev, (x, p))) => {
            let mut at = x;
            if ax.is_finite() {
                at[sx::VX] += (ax + x[sx::VY] * x[sx::YAW_RATE]) * dt;
            }
            m.model.relaxed_input(&at, &u, &p, Some(&prev), dt)
        }
        None => u,
    };
    m.drive = drive;
    let r = step(f, &SVector::from(seen));
    model(f).drive = None;
    if r.is_err() {
        model(f).model.reference_loads = reference_before;
    }
    if r.is_ok() {
        let after = model(f).model.relaxes_longitudinally().then(|| estimate(f));
        let m = model(f);
        m.steer_lagged = Some(u[ux::STEER]);
        m.steer_measured = Some(measured);
        m.kappa_relaxed = after
            .map(|(x, p)| m.model.relax_longitudinal(&x, &u, &p, m.kappa_relaxed.as_ref(), dt));
    }
    r
}

fn check<T: Float, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    what: &'static str,
) -> Result<(), Error> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

/// The wheel speeds of the input `u` as the model sees them with the rolling-radius scale `c`
/// ([`RollingRadius`]): times `c`.
fn scale_wheel_speeds<T: Float>(u: &mut [T; NU], c: T) {
    for w in ux::OMEGA {
        u[w] *= c;
    }
}

/// The derivative with respect to the rolling-radius scale `c` of a function of the inputs
/// `u` that the scale enters as `u_w = c omega_w` (the wheel speeds the model sees, already
/// scaled): `sum_w (d/du_w) u_w / c`, from the input Jacobian `d_u` `(R x NU)`. The wheel
/// speeds the longitudinal relaxation hands the model are taken as scaled with it (its lag,
/// `sigma_k / v`, is short against the scale's time).
fn wheel_scale_column<T: Float, const R: usize>(
    d_u: &SMatrix<T, R, NU>,
    u: &SVector<T, NU>,
    c: T,
) -> SVector<T, R> {
    let mut col = SVector::<T, R>::zeros();
    for w in ux::OMEGA {
        col += d_u.column(w) * (u[w] / c);
    }
    col
}

/// The vehicle part of the filter state.
fn vehicle_state<T: Float>(x: &SVector<T, NXA>) -> [T; NX] {
    core::array::from_fn(|i| x[i])
}

/// The filter state a restart begins from: moving straight at `vx` [m/s], the accelerometer
/// biases of `old` kept (they do not change over a gap in the data).
fn restart_state<T: Float>(vx: T, old: &SVector<T, NXA>) -> SVector<T, NXA> {
    let mut x = SVector::<T, NXA>::zeros();
    x[sx::VX] = vx;
    x[BIAS_AX] = old[BIAS_AX];
    x[BIAS_AY] = old[BIAS_AY];
    x
}

/// A vehicle-state vector `(NX)` and a bias block (`NB`) as one filter vector.
fn pad_vec<T: Float>(v: &SVector<T, NX>, bias: [T; NB]) -> SVector<T, NXA> {
    SVector::from_fn(|i, _| if i < NX { v[i] } else { bias[i - NX] })
}

/// A vehicle-state matrix `(NX x NX)` with the bias block `d I` (`NB x NB`), as one filter
/// matrix (no cross terms: the biases do not move with the vehicle).
fn pad_mat<T: Float>(m: &SMatrix<T, NX, NX>, d: T) -> SMatrix<T, NXA, NXA> {
    let mut out = SMatrix::<T, NXA, NXA>::zeros();
    out.fixed_view_mut::<NX, NX>(0, 0).copy_from(m);
    for i in NX..NXA {
        out[(i, i)] = d;
    }
    out
}

/// A vehicle-state row block `(NX x C)` padded with zero bias rows.
fn pad_rows<T: Float, const C: usize>(m: &SMatrix<T, NX, C>) -> SMatrix<T, NXA, C> {
    let mut out = SMatrix::<T, NXA, C>::zeros();
    out.fixed_view_mut::<NX, C>(0, 0).copy_from(m);
    out
}

fn arr<T: Float, const N: usize>(v: &SVector<T, N>) -> [T; N] {
    let mut a = [T::ZERO; N];
    a.copy_from_slice(v.as_slice());
    a
}

impl<T: Float, C: ParamMap<T, NPF>, const NPF: usize> DualModel<T, NXA, NU, NY, NPF>
    for VehicleModel<T, C>
{
    fn transition(
        &self,
        x: &SVector<T, NXA>,
        u: &SVector<T, NU>,
        p: &SVector<T, NPF>,
        dt: T,
    ) -> Result<Transition<T, NXA, NPF>, Error> {
        let mut s = self.map.step_linearized(
            &self.model,
            &vehicle_state(x),
            &arr(u),
            p,
            dt,
            self.integrator,
        );
        if !self.roll_share {
            s.f_p.column_mut(roll_share_index(NPF)).fill(T::ZERO);
        }
        if self.rolling_radius.is_some() {
            let k = radius_scale_index(NPF);
            s.f_p.set_column(k, &wheel_scale_column(&s.f_u, u, p[k]));
        }
        let q_input = self.state_side(
            (&s.x, &s.f_x, &s.f_p, &s.f_u),
            ["model transition", "model transition Jacobian"],
        )?;
        // The biases are constant over the step (their random walk is in `qs`).
        Ok(Transition {
            x: pad_vec(&s.x, [x[BIAS_AX], x[BIAS_AY]]),
            f_x: pad_mat(&s.f_x, T::ONE),
            f_p: pad_rows(&s.f_p),
            q_input: pad_mat(&q_input, T::ZERO),
        })
    }

    fn observation(
        &self,
        x: &SVector<T, NXA>,
        u: &SVector<T, NU>,
        p: &SVector<T, NPF>,
    ) -> Result<Observation<T, NXA, NY, NPF>, Error> {
        let lin = self.linearize_gained(x, u, p);
        // Both parameterisations list the mass first (`px::MASS`).
        self.observation_of(x, &lin, p[px::MASS])
    }

    fn observation_and_drift(
        &self,
        x: &SVector<T, NXA>,
        u: &SVector<T, NU>,
        p: &SVector<T, NPF>,
    ) -> Result<(Observation<T, NXA, NY, NPF>, Option<Drift<T, NXA, NPF>>), Error> {
        // One evaluation gives f, h and all their Jacobians (`FourDof::linearize`).
        let lin = self.linearize_gained(x, u, p);
        let obs = self.observation_of(x, &lin, p[px::MASS])?;
        // Below a few times the slip regularisation's speed the slips are strongly curved in
        // vx (`kappa = (omega r - Vcx) / D`), and the first-order drift would be off: the next
        // prediction linearises afresh (SHARED_MIN_SPEED).
        let slow = Real::abs(x[sx::VX]) < self.model.vehicle.low_speed * T::of(SHARED_MIN_SPEED);
        if self.integrator != Integrator::Euler || slow {
            return Ok((obs, None));
        }
        // Euler: dx_k/du = dt df/du, so Gu Su Gu^T = dt^2 (df/du) Su (df/du)^T: the drift
        // keeps (df/du) Su (df/du)^T and `Drift::euler` scales it.
        let q_input = self.state_side(
            (&lin.f, &lin.dfdx, &lin.dfdp, &lin.dfdu),
            ["model drift", "model drift Jacobian"],
        )?;
        let drift = Drift {
            x0: *x,
            p0: *p,
            f0: pad_vec(&lin.f, [T::ZERO; NB]),
            f_x: pad_mat(&lin.dfdx, T::ZERO),
            f_p: pad_rows(&lin.dfdp),
            q_input: pad_mat(&q_input, T::ZERO),
        };
        Ok((obs, Some(drift)))
    }

    fn excitation(
        &self,
        x_prev: &SVector<T, NXA>,
        x_pred: &SVector<T, NXA>,
        y_pred: &SVector<T, NY>,
        dt: T,
    ) -> [bool; NPF] {
        // Both parameterisations list their model parameters in the order of `px`: the
        // coupled `[m, b, hs]` take their own gates (`iz`, `ix` follow them); then the share,
        // which cornering excites (the lateral load transfer), as `b`; the gains come last.
        let (a, b) = (SVector::from(vehicle_state(x_prev)), SVector::from(vehicle_state(x_pred)));
        let g5 = self.excitation.gate5(&a, &b, y_pred, dt);
        let gains = self.gains_excited(x_pred[sx::VX]);
        let k = roll_share_index(NPF);
        // The radius scale: cornering, as `b`, above its own minimum speed.
        let radius = self
            .rolling_radius
            .is_some_and(|r| g5[px::B] && Real::abs(x_pred[sx::VX]) >= r.min_speed);
        core::array::from_fn(|i| match i {
            _ if i < k => g5[i],
            _ if i == k => self.roll_share && g5[px::B],
            _ if i == radius_scale_index(NPF) => radius,
            _ => gains[i - k - NS],
        })
    }

    fn param_channels(&self) -> [[bool; NY]; NPF] {
        let mut m = [[true; NY]; NPF];
        if let Some(r) = &self.rolling_radius {
            m[radius_scale_index(NPF)] = r.channels;
        }
        m
    }

    fn considered(&self) -> [bool; NPF] {
        let mut c = [true; NPF];
        c[radius_scale_index(NPF)] = false;
        c
    }
}

/// The state-only view (parameters fixed at `p`): a plain [`EkfModel`], e.g. for comparing with
/// other EKF implementations.
#[derive(Clone, Debug)]
pub struct FixedParams<T: Float> {
    /// The model.
    pub model: FourDof<T>,
    /// Discretisation.
    pub integrator: Integrator,
    /// The fixed parameters `[m, b, hs, iz, ix]`.
    pub p: [T; NP],
}

impl<T: Float> EkfModel<T, NX, NU, NY> for FixedParams<T> {
    fn transition(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
        dt: T,
    ) -> Result<(SVector<T, NX>, SMatrix<T, NX, NX>), Error> {
        let s = self.model.step_linearized(&arr(x), &arr(u), &self.p, dt, self.integrator);
        check(&s.x, "model transition")?;
        check(&s.f_x, "model transition Jacobian")?;
        Ok((s.x, s.f_x))
    }

    fn measurement(
        &self,
        x: &SVector<T, NX>,
        u: &SVector<T, NU>,
    ) -> Result<(SVector<T, NY>, SMatrix<T, NY, NX>), Error> {
        let (lin, _) = self.model.linearize(&arr(x), &arr(u), &self.p);
        check(&lin.h, "measurement prediction")?;
        check(&lin.dhdx, "measurement Jacobian")?;
        Ok((lin.h, lin.dhdx))
    }
}

/// Measurement noise from the IMU specification (eq. 5.1): standard deviations of each
/// channel as fused by the filter, i.e. sensor noise at the sample rate plus an allowance for
/// what the 4-DOF model does not describe (pitch, road, suspension kinematics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise<T> {
    /// Yaw-rate standard deviation [rad/s]. Default 0.005.
    pub yaw_rate: T,
    /// Lateral specific-force standard deviation [m/s^2]. Default 0.05 (sensor noise 0.03 and
    /// bias 0.02 of a MEMS IMU; measured on the truth simulator's DLC in session 1, before
    /// pitch and input noise: 0.15 left the unladen mass at -10 %, 0.05 at +2.6 %).
    pub ay: T,
    /// Roll-rate standard deviation [rad/s]. Default 0.005.
    pub roll_rate: T,
    /// Longitudinal acceleration standard deviation [m/s^2]. Default 0.15.
    pub ax: T,
    /// Wheel-speed sensor noise, standard deviation [rad/s]. Default 0.05 (an active
    /// wheel-speed sensor with a 48-tooth tone wheel at 100 Hz; the truth simulator's figure).
    /// The model's `ax` comes from the tyres' slip, `(omega r - Vcx) / Vcx`, so this noise is
    /// amplified at low speed: 0.05 rad/s is a slip noise of 0.0035 at 5 m/s, about
    /// 0.3 m/s^2 of predicted `ax`. The filter adds it to `R` and `Q` through `dh/du` and
    /// `df/du` at every step. 0 switches it off.
    pub wheel_speed: T,
    /// Steering-wheel angle sensor noise, standard deviation at the steering wheel [rad].
    /// Default 0.1 deg / sqrt(12) (the quantisation of a 0.1 deg sensor). Divided by the
    /// steering ratio for the road-wheel angle. 0 switches it off.
    pub steering_wheel: T,
}

impl_cast!(SensorNoise {
    floats: [yaw_rate, ay, roll_rate, ax, wheel_speed, steering_wheel],
    arrays: [],
    copied: [],
    nested: [],
    optional: [],
});

impl<T: Float> Default for SensorNoise<T> {
    fn default() -> Self {
        Self {
            yaw_rate: T::of(0.005),
            ay: T::of(0.05),
            roll_rate: T::of(0.005),
            ax: T::of(0.15),
            wheel_speed: T::of(0.05),
            steering_wheel: T::of(0.1_f64.to_radians() / 12.0_f64.sqrt()),
        }
    }
}

impl<T: Float> SensorNoise<T> {
    /// The diagonal of `R` in the measurement order of eq. 5.1.
    pub fn r(&self) -> SVector<T, NY> {
        let mut r = SVector::<T, NY>::zeros();
        r[yx::YAW_RATE] = self.yaw_rate * self.yaw_rate;
        r[yx::AY] = self.ay * self.ay;
        r[yx::ROLL_RATE] = self.roll_rate * self.roll_rate;
        r[yx::AX] = self.ax * self.ax;
        r
    }

    /// The noise variances of the inputs `[steer (road wheel), omega_fl, .., omega_rr]` for a
    /// steering ratio `ratio`.
    pub fn input_var(&self, ratio: T) -> SVector<T, NU> {
        let sd = self.steering_wheel / ratio;
        let w = self.wheel_speed * self.wheel_speed;
        SVector::<T, NU>::from([sd * sd, w, w, w, w])
    }

    /// Checks that every standard deviation is finite, the sensors' `> 0`, the inputs' `>= 0`.
    pub fn validate(&self) -> Result<(), Error> {
        for (name, v, strict) in [
            ("noise.yaw_rate", self.yaw_rate, true),
            ("noise.ay", self.ay, true),
            ("noise.roll_rate", self.roll_rate, true),
            ("noise.ax", self.ax, true),
            ("noise.wheel_speed", self.wheel_speed, false),
            ("noise.steering_wheel", self.steering_wheel, false),
        ] {
            super::check_sign(&[v], name, strict)?;
        }
        Ok(())
    }
}

/// Which parameterisation the vehicle estimator uses (thesis section 4.3.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Coupling {
    /// Estimate `m, b, hs`; derive `iz, ix` by the parallel-axis theorem.
    #[default]
    ParallelAxis,
    /// Estimate all five independently.
    Independent,
}

/// Estimation of the accelerometer biases `[b_ax, b_ay]` (a constant per run, for a MEMS IMU
/// about 0.02 m/s^2): two random-walk states of the state filter that the measurement adds,
/// `y_ax = ax_sensor + b_ax`, `y_ay = ay_sensor + b_ay`. A constant bias is a correlated
/// error that the white measurement noise `R` cannot describe; unestimated, the parameter
/// filter absorbs it (on the truth simulator's DLC with load 2 it is the worst mass error:
/// 4.5 %, 2.1 % without accelerometer biases; `docs/diagnosis.md` section 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelBias<T> {
    /// Prior standard deviation of each bias [m/s^2] (the IMU's bias specification).
    pub std0: T,
    /// Random-walk spectral density of each bias, standard deviation per sqrt(s)
    /// [m/s^2 / sqrt(s)] (bias instability; `qs = walk^2`).
    pub walk: T,
}

impl_cast!(AccelBias { floats: [std0, walk], arrays: [], copied: [], nested: [], optional: [] });

/// Use of measured wheel torques ([`VehicleEstimator::step_driven`]): the `ax` measurement is
/// predicted from the torques' longitudinal balance instead of the tyres' slip forces
/// (module docs of [`crate::vehicle::four_dof`], "Drive torque"), which makes the
/// longitudinal channel see the mass. The torques' error adds to the `ax` channel's variance,
/// `sum_i (std^2 + (rel_std T_i)^2) / (r (m + 4 I_w / r^2))^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveTorque<T> {
    /// Standard deviation of each wheel's torque, absolute part [N m]. Default 20.
    pub std: T,
    /// Standard deviation of each wheel's torque relative to its value [-] (the engine
    /// torque map's and the brake gain's uncertainty). Default 0.05.
    pub rel_std: T,
    /// Speed below which the torques are not used [m/s] (a wheel held by its brake at rest
    /// transmits less than the brake torque). Default 2.
    pub min_speed: T,
    /// Measured longitudinal acceleration `|ax|` below which the torques are not used
    /// [m/s^2]. When the van cruises, the torques balance the rolling resistance and the
    /// drag, and a torque gain error of a few percent would read as a mass error many times
    /// larger (through `f_r m g`); accelerating or braking, the torques' work is mostly
    /// inertia and their gain error is a mass error of the same size. Default 0.5.
    pub min_accel: T,
    /// Whether braking steps use the torques (a wheel torque below `-std`): a brake's torque
    /// comes from its pressure times a gain that varies with pad friction, a less certain
    /// figure than the engine's or motor's torque.
    pub braking: bool,
    /// The torque sensor's gains as parameters ([`TorqueGain`], on by default); `None`: not
    /// modelled, the gains stay at 1 and the torque error is the white `std` and `rel_std`
    /// only, which a constant gain error of the sensor is not (the mass's 2-sigma bound then
    /// held the truth on 25 % of the simulated routes, 20 seeds). With the gains free, the
    /// torques weigh `g / m`, and the mass comes from the lateral and roll channels: the slip
    /// forces' `ax` must then not inform the parameters ([`VehicleSettings::slip_ax_params`]),
    /// or long logs drift (docs/diagnosis.md sections 11-12).
    pub gain: Option<TorqueGain<T>>,
}

impl_cast!(DriveTorque {
    floats: [std, rel_std, min_speed, min_accel],
    arrays: [],
    copied: [braking],
    nested: [],
    optional: [gain],
});

impl<T: Float> Default for DriveTorque<T> {
    fn default() -> Self {
        Self {
            std: T::of(20.0),
            rel_std: T::of(0.05),
            min_speed: T::of(2.0),
            min_accel: T::of(0.5),
            braking: true,
            gain: Some(TorqueGain::default()),
        }
    }
}

/// The torque sensor's gains `[g_drive, g_brake]`: the wheels see `g_drive T_i` of a driving
/// torque (`T_i >= 0`) and `g_brake T_i` of a braking one, `T_i` as measured. They are the
/// last two parameters of the parameter filter, starting at 1 with these standard
/// deviations and no random walk.
///
/// A torque signal's error is mostly a gain that holds over a run (an engine torque map's
/// error, a brake's pad friction), not white noise. Accelerating or braking, the torques
/// show the filter `g T / m`: a gain error of 3 % reads as a mass error of 3 %, and taken as
/// white noise it is averaged away, so that the mass's standard deviation shrinks far below
/// it while its error does not (docs/diagnosis.md section 11). As parameters, the mass
/// keeps the gains' uncertainty in its covariance. Estimated (`estimate`), the lateral
/// channel, which sees the mass without the torques, can also learn them; otherwise they are
/// only considered (a Schmidt consider parameter: their gain rows are zero, their
/// covariance with the mass is kept exactly by the Joseph form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueGain<T> {
    /// Standard deviation of the drive torque's gain [-]. Default 0.03 (an engine or motor
    /// torque signal; the truth simulator's torque sensor uses the same figure).
    pub drive_std: T,
    /// Standard deviation of the brake torque's gain [-]. Default 0.05 (brake pressure times
    /// a gain that varies with pad friction; the truth simulator's figure).
    pub brake_std: T,
    /// Whether the parameter filter updates the gains (otherwise they stay at 1 and only
    /// their uncertainty is carried). Default true.
    pub estimate: bool,
}

impl_cast!(TorqueGain {
    floats: [drive_std, brake_std],
    arrays: [],
    copied: [estimate],
    nested: [],
    optional: [],
});

impl<T: Float> Default for TorqueGain<T> {
    fn default() -> Self {
        Self { drive_std: T::of(0.03), brake_std: T::of(0.05), estimate: true }
    }
}

impl<T: Float> TorqueGain<T> {
    /// The torques the wheels see, `g T_i` with the gains of the filter's parameters `p`
    /// (before the radius scale: drive for `T_i >= 0`, brake below), and their derivative
    /// with respect to `p` `(NW x NPF)`: `T_i` in the column of the wheel's gain.
    pub fn apply<const NPF: usize>(
        t: &[T; NW],
        p: &SVector<T, NPF>,
    ) -> ([T; NW], SMatrix<T, NW, NPF>) {
        let mut d = SMatrix::<T, NW, NPF>::zeros();
        for i in 0..NW {
            let col = if t[i] >= T::ZERO { gain_drive(NPF) } else { gain_brake(NPF) };
            d[(i, col)] = t[i];
        }
        (Self::seen(t, [p[gain_drive(NPF)], p[gain_brake(NPF)]]), d)
    }

    /// The torques the wheels see with the gains `[g_drive, g_brake]`.
    fn seen(t: &[T; NW], [drive, brake]: [T; NG]) -> [T; NW] {
        t.map(|ti| if ti >= T::ZERO { drive * ti } else { brake * ti })
    }
}

impl<T: Float> Default for AccelBias<T> {
    fn default() -> Self {
        Self { std0: T::of(0.02), walk: T::of(0.0005) }
    }
}

/// Estimation of the front axle's share of the roll stiffness and damping `k_f`
/// ([`crate::vehicle::VehicleParams::front_roll_share`], coupled form): a parameter of the
/// parameter filter, between the model parameters and the torque gains, starting at the
/// model's value with the standard deviation `std0`, without random walk (the anti-roll bars
/// do not change with the load), bounded to `[min, max]` and updated when cornering (the gate
/// of `b`).
///
/// The share splits the lateral load transfer between the axles and so, through the tyres'
/// load sensitivity, sets the yaw balance, as `b` does: a wrong share held fixed biases `b`
/// with the 2-sigma bound not holding it (the truth simulator's share is 0.55 against the
/// default model's 0.5: route with load 1, `b` -3.4 %, coverage 0 % of 20 seeds; held at the
/// truth, -0.3 %; docs/diagnosis.md section 12). The innovations see the share where the load
/// transfer is large: on the route with load 1 the Gaussian log-likelihood of the innovations
/// is highest at the truth's 0.55 (3 seeds, 0.45-0.65, `b` re-estimated at each; section 13),
/// unladen it is nearly flat, and `b`'s uncertainty then honestly includes the share's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollShare<T> {
    /// Prior standard deviation [-]. Default 0.05 (a vehicle's roll-stiffness distribution
    /// from its anti-roll bars and springs, known to a few percent; the filter's start, the
    /// model's 0.5, is one standard deviation from the simulator's 0.55).
    pub std0: T,
    /// Lower bound [-]. Default 0.1 (physical bounds: a share near 0 or 1 leaves one axle
    /// without roll stiffness).
    pub min: T,
    /// Upper bound [-]. Default 0.9.
    pub max: T,
}

impl_cast!(RollShare {
    floats: [std0, min, max],
    arrays: [],
    copied: [],
    nested: [],
    optional: []
});

impl<T: Float> Default for RollShare<T> {
    fn default() -> Self {
        Self { std0: T::of(0.05), min: T::of(0.1), max: T::of(0.9) }
    }
}

impl<T: Float> RollShare<T> {
    /// Checks `std0 > 0`, `0 <= min < max <= 1` and that `value` (the model's share, where
    /// the filter starts) lies within the bounds.
    pub fn validate(&self, value: T) -> Result<(), Error> {
        super::check_sign(&[self.std0], "roll_share.std0", true)?;
        let bad = |name, v: T, rule| Err(Error::InvalidParameter { name, value: v.as_f64(), rule });
        if !(self.min >= T::ZERO && self.min < self.max) {
            return bad("roll_share.min", self.min, "in [0, max)");
        }
        if !(self.max <= T::ONE) {
            return bad("roll_share.max", self.max, "in (min, 1]");
        }
        if !(value >= self.min && value <= self.max) {
            return bad("front_roll_share", value, "within [roll_share.min, roll_share.max]");
        }
        Ok(())
    }
}

/// Estimation of a scale `c_w` on the wheels' rolling radius: the model's wheels roll at `c_w`
/// times the tyre's radius (the `.tir`'s effective rolling radius, or the fixed
/// [`crate::vehicle::VehicleParams::wheel_radius`]), which the model takes as the measured wheel
/// speeds times `c_w` (the lever arm of the wheel torques stays the tyre's: a radius error of
/// a percent is a torque error of a percent, which the torque gains hold). A parameter of the
/// parameter filter, the last one, starting at 1 with the standard deviation `std0`, without
/// random walk, bounded to `[min, max]`.
///
/// A real tyre's rolling radius is off its `.tir` by 1-2 % with tread wear and inflation
/// pressure. Unmodelled, that puts `vx` off by as much with a standard deviation that claims
/// a tenth of it, and `b` 2-4 % off with no bound holding (docs/diagnosis.md sections 18-19).
/// What separates a radius error from a speed error is the lateral kinematics (`ay` against
/// `vx r` in turns of either sign); the longitudinal balance pins `vx` to the wheel speeds so
/// hard that any percent-level error of the slip-force model would read as a radius error.
/// So the scale learns only from the channels in `channels` (default `ay`, yaw rate, roll
/// rate: not `ax`), only when cornering (the gate of `b`) above `min_speed`, and the state
/// filter does not consider its uncertainty (its direct effect on `ax`, through the slips, is
/// cancelled by the state's own sensitivity to it, which the consider term does not see);
/// instead the reported state covariance carries it ([`VehicleEstimator::state_cov`]).
///
/// Off by default ([`VehicleSettings::rolling_radius`]): the validation's tyre is the `.tir`'s
/// exactly, and there an uncertain radius only costs information. Measured on the truth
/// simulator (20 seeds, docs/validation.md "Tyre radius off the `.tir`"), route, `b` mean %
/// unladen / load 1 / load 2 and the state NEES:
/// - radius right: held -0.9 / -0.8 / -0.8, NEES 0.8-1.3; estimated -1.2 / -0.9 / -1.1, NEES
///   0.8-1.3;
/// - the model's tyre 1 % large: held -4.0 / -2.1 / -3.3, NEES about 145, `b`'s bound holding
///   in 0-5 % of the seeds; estimated -1.7 / -1.1 / -1.4, NEES 0.9-1.5, every bound holding,
///   the scale within 0.7 %;
/// - 2 % large: held -7.3 / -3.4 / -5.9, NEES about 570; estimated -2.2 / -1.3 / -1.8.
///
/// After one double lane change with the radius right (20 seeds) the mass's worst seed is 4.1 /
/// 1.6 / 3.5 % against 1.8 / 1.4 / 2.9 % held, most of it from the scale's uncertainty alone
/// (never updated: 3.9 / 1.7 / 3.5 %): a lane change does not separate a 2 % radius from the
/// mass. On logs of a real vehicle, whose tyres are rarely within 1 % of their `.tir`, turn it
/// on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingRadius<T> {
    /// Prior standard deviation [-]. Default 0.02.
    pub std0: T,
    /// Lower bound [-]. Default 0.9.
    pub min: T,
    /// Upper bound [-]. Default 1.1.
    pub max: T,
    /// Speed below which the scale is not updated [m/s]. Default 5 (below a few m/s the
    /// regularised slips turn any speed error into slip).
    pub min_speed: T,
    /// Which measurement channels may update the scale (layout [`yx`]). Default all but `ax`.
    pub channels: [bool; NY],
}

impl_cast!(RollingRadius {
    floats: [std0, min, max, min_speed],
    arrays: [],
    copied: [channels],
    nested: [],
    optional: [],
});

impl<T: Float> Default for RollingRadius<T> {
    fn default() -> Self {
        let mut channels = [true; NY];
        channels[yx::AX] = false;
        Self {
            std0: T::of(0.02),
            min: T::of(0.9),
            max: T::of(1.1),
            min_speed: T::of(5.0),
            channels,
        }
    }
}

impl<T: Float> RollingRadius<T> {
    /// Checks `std0 > 0`, `0 < min < 1 < max` and `min_speed >= 0`.
    pub fn validate(&self) -> Result<(), Error> {
        super::check_sign(&[self.std0], "rolling_radius.std0", true)?;
        super::check_sign(&[self.min_speed], "rolling_radius.min_speed", false)?;
        let bad = |name, v: T, rule| Err(Error::InvalidParameter { name, value: v.as_f64(), rule });
        if !(self.min > T::ZERO && self.min < T::ONE) {
            return bad("rolling_radius.min", self.min, "in (0, 1)");
        }
        if !(self.max > T::ONE && self.max.is_finite()) {
            return bad("rolling_radius.max", self.max, "finite and > 1");
        }
        Ok(())
    }
}

/// Settings of the vehicle estimator, SI units, in the order of the log format's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSettings<T: Float> {
    /// Initial parameter guess (default: the empty vehicle, Table 5-1 unladen).
    pub initial: Inertial<T>,
    /// The empty vehicle: reference of the coupling.
    pub empty: Inertial<T>,
    /// Assumed load shape for the coupling.
    pub load_shape: LoadShape<T>,
    /// Parameterisation.
    pub coupling: Coupling,
    /// Initial parameter standard deviations `[m, b, hs, iz, ix]` (SI).
    /// Default `[1000 kg, 0.15 m, 0.2 m, 800 kg m^2, 400 kg m^2]`: a van may carry up to ~1.6 t
    /// (measured on the 4-DOF smoke data: 600 kg leaves load 1 at -2.3 % after one DLC,
    /// 1000 kg at 0.0 %; 1500 kg lets the unladen estimate overshoot).
    pub param_std0: [T; NP],
    /// Initial parameter random-walk standard deviation per step `[m, b, hs, iz, ix]`.
    /// Default `[10 kg, 2e-4 m, 3e-4 m, 2 kg m^2, 1 kg m^2]` (mass: 2 kg left load 1 at -1.8 %
    /// on average after one DLC of the smoke data, 10 kg at -0.6 %).
    pub param_walk0: [T; NP],
    /// Floor of the decayed random-walk standard deviation per step `[m, b, hs, iz, ix]`
    /// (`Qp` never decays below its square). Default zero (the thesis' eq. 4.62: the walk
    /// decays away).
    pub param_walk_min: [T; NP],
    /// Decay of the random-walk variance per step (eq. 4.62). Default 0.999 (time constant
    /// 10 s at 100 Hz).
    pub lambda: T,
    /// Floors of the parameter standard deviations `[m, b, hs, iz, ix]`.
    /// Default `[5 kg, 0.003 m, 0.005 m, 20 kg m^2, 10 kg m^2]`.
    pub param_std_min: [T; NP],
    /// Physical lower bounds `[m, b, hs, iz, ix]`. Default: `m >= 0.9 m_empty` (a vehicle is
    /// not much lighter than empty: fuel, driver), `b >= 0.1 l`, `hs >= 0.05 m`,
    /// `iz >= 0.5 iz_empty`, `ix >= 0.5 ix_empty`.
    pub p_min: [T; NP],
    /// Physical upper bounds. Default `[4 m_empty, 0.9 l, 2.5 m, 5 iz_empty, 5 ix_empty]`.
    pub p_max: [T; NP],
    /// State process noise spectral densities `[vx, vy, r, phi, p, s_f, s_r]` per second.
    /// Default `[0.015, 0.0015, 0.0003, 3e-6, 0.0006, 1e-5, 1e-5]` (units^2/s). Larger values
    /// let the state filter follow the accelerometer noise, which biases the parameters (see
    /// [`VehicleSettings::param_r_scale`]). The relaxed slips' entries are not used (zero)
    /// when the model's relaxation is off ([`FourDof::relaxes`]): the states are then constant.
    pub qs: [T; NX],
    /// Initial state standard deviations. Default `[1 m/s, 0.3 m/s, 0.05 rad/s, 0.02 rad,
    /// 0.05 rad/s, 0.01, 0.01]`.
    pub state_std0: [T; NX],
    /// Measurement noise.
    pub noise: SensorNoise<T>,
    /// Per-component chi-square gate. Default 25 (5 sigma).
    pub gate: T,
    /// Consecutive rejections after which a component is fused regardless. Default 10
    /// (0.1 s at 100 Hz).
    pub gate_max_consecutive: u32,
    /// Parameter Jacobian form.
    pub param_jacobian: ParamJacobian,
    /// Innovation covariance of the parameter filter.
    pub param_innovation: ParamInnovation,
    /// Scale of `R` in the parameter filter. Default 16.
    ///
    /// The recurrent parameter Jacobian neglects the Kalman gain's own dependence on the
    /// parameters (as Wan & Nelson do); Ljung (1979, IEEE TAC 24(1)) showed this biases EKF
    /// parameter estimates, the more so the higher the state filter's gain. Measured on the
    /// 4-DOF smoke data (one DLC, 12 seeds x 3 loads, `R` at the true sensor noise): scale 1
    /// gives a worst mass error of 3.8 %, scale 4 gives 1.7 %. On the truth simulator's DLC
    /// (5 seeds x 3 loads), whose model error is larger: scale 4 gives worst errors of
    /// 3.2 % (mass), 1.3 % (`b`), 3.3 % (`hs`) and 2-sigma coverage down to 0 % (`ix`, load
    /// 1); scale 16 gives 2.7 %, 1.3 %, 2.5 % and 100 % coverage everywhere (the parameter
    /// covariance then also holds the model error).
    pub param_r_scale: T,
    /// Automatic freeze: relative standard deviation below which each parameter counts as
    /// converged, `None` to never freeze by itself. Default `None`.
    pub freeze_rel_std: Option<[T; NP]>,
    /// Steps the convergence criterion must hold before freezing. Default 200 (2 s at 100 Hz).
    pub freeze_hold_steps: u32,
    /// Excitation gate.
    pub excitation: Excitation<T>,
    /// Discretisation. Default forward Euler (the thesis).
    pub integrator: Integrator,
    /// Model linearisations per step ([`StepLinearization`]). Default: shared (one; since
    /// session 7). Measured on the truth simulator (20 seeds x DLC, constant radius, route x
    /// 3 loads, with the torque gains): every mean and worst parameter error within 0.1 % of
    /// the separate filter's, every state RMS error within 0.0001 of it, the 2-sigma coverage
    /// equal but for single seeds (route load 1 mass 85 against 90 %, constant radius load 1
    /// `iz` 10 against 15 %), at 0.63 of the separate step's instructions
    /// (docs/diagnosis.md section 11).
    pub linearization: StepLinearization,
    /// Accelerometer bias estimation; `None`: not estimated (the biases are held at zero).
    /// Default on ([`AccelBias::default`]). Measured on the truth simulator's double lane
    /// change, 20 seeds, together with the model's tyre relaxation
    /// ([`crate::vehicle::VehicleParams::lateral_relaxation`], also on by default): worst mass
    /// error 6.1 / 2.3 / 1.8 % (unladen / load 1 / load 2) against 5.5 / 2.1 / 4.5 % with
    /// neither, every parameter's 2-sigma bound holding in 100 % of the runs (was 85 % for
    /// `ix` with load 1), the state filter's NEES 1.5 / 53 / 6.6 (was 8.0 / 170 / 28), the
    /// sideslip RMS error 0.0003 / 0.0038 / 0.0008 rad (was 0.0007 / 0.0056 / 0.0014).
    /// Unladen the mean mass error moved from -0.8 to -3.3 % (docs/diagnosis.md section 9).
    pub accel_bias: Option<AccelBias<T>>,
    /// Use of the wheel torques given to [`VehicleEstimator::step_driven`]; `None`: ignored
    /// (the slip forces give `ax` always). Default on ([`DriveTorque::default`]).
    pub drive_torque: Option<DriveTorque<T>>,
    /// The state filter considers the parameters' uncertainty ([`DualSettings::consider_params`]).
    pub consider_params: bool,
    /// Whether the `ax` channel informs the parameters when the tyres' slip forces give it
    /// (no wheel torques this step). The slip forces see the mass only through the part of
    /// the longitudinal slip stiffness not proportional to the load (`1 - e_x` = -0.16 to
    /// +0.16 for the thesis tyre, docs/diagnosis.md section 8), so their mass information is
    /// mostly model error; `false` (the default) leaves that channel to the state filter
    /// ([`crate::filter::Observation::informs_params`]). With the torque gains free it is
    /// what made long logs drift: the route with load 1 driven 17 times ended at +7.9 % mass
    /// with it and -1.1 % without (docs/diagnosis.md section 12).
    pub slip_ax_params: bool,
    /// Estimation of the front axle's roll-stiffness share ([`RollShare`]); `None`: held at
    /// the model's [`crate::vehicle::VehicleParams::front_roll_share`]. Default on.
    pub roll_share: Option<RollShare<T>>,
    /// Estimation of a scale on the wheels' rolling radius ([`RollingRadius`]); `None`: held
    /// at 1. Default off.
    pub rolling_radius: Option<RollingRadius<T>>,
}

// Configured in one precision, run in another: an `f64` configuration (a TOML file, say) for
// an `f32` estimator on a microcontroller.
impl_cast!(VehicleSettings {
    floats: [lambda, gate, param_r_scale],
    arrays: [param_std0, param_walk0, param_walk_min, param_std_min, p_min, p_max, qs, state_std0],
    copied: [
        coupling,
        gate_max_consecutive,
        param_jacobian,
        param_innovation,
        freeze_hold_steps,
        integrator,
        linearization,
        consider_params,
        slip_ax_params,
    ],
    nested: [initial, empty, load_shape, noise, excitation],
    optional: [accel_bias, drive_torque, roll_share, rolling_radius],
    optional_arrays: [freeze_rel_std],
});

impl<T: Float> VehicleSettings<T> {
    /// Defaults for a vehicle of wheelbase `wheelbase` [m] whose empty-vehicle parameters are
    /// `empty` (also the initial guess).
    pub fn new(wheelbase: T, empty: Inertial<T>) -> Self {
        let f = T::of;
        Self {
            initial: empty,
            empty,
            load_shape: LoadShape::default(),
            coupling: Coupling::default(),
            param_std0: [f(1000.0), f(0.15), f(0.2), f(800.0), f(400.0)],
            param_walk0: [f(10.0), f(2e-4), f(3e-4), f(2.0), f(1.0)],
            param_walk_min: [T::ZERO; NP],
            lambda: f(0.999),
            param_std_min: [f(5.0), f(0.003), f(0.005), f(20.0), f(10.0)],
            p_min: [
                empty.mass * f(0.9),
                wheelbase * f(0.1),
                f(0.05),
                empty.iz * f(0.5),
                empty.ix * f(0.5),
            ],
            p_max: [
                empty.mass * f(4.0),
                wheelbase * f(0.9),
                f(2.5),
                empty.iz * f(5.0),
                empty.ix * f(5.0),
            ],
            qs: [f(0.015), f(0.0015), f(0.0003), f(3e-6), f(0.0006), f(1e-5), f(1e-5)],
            state_std0: [f(1.0), f(0.3), f(0.05), f(0.02), f(0.05), f(0.01), f(0.01)],
            noise: SensorNoise::default(),
            gate: f(25.0),
            gate_max_consecutive: 10,
            param_jacobian: ParamJacobian::default(),
            param_innovation: ParamInnovation::default(),
            param_r_scale: f(16.0),
            freeze_rel_std: None,
            freeze_hold_steps: 200,
            excitation: Excitation::default(),
            integrator: Integrator::Euler,
            linearization: StepLinearization::Shared,
            accel_bias: Some(AccelBias::default()),
            drive_torque: Some(DriveTorque::default()),
            consider_params: true,
            slip_ax_params: false,
            roll_share: Some(RollShare::default()),
            rolling_radius: None,
        }
    }

    /// The thesis van's defaults (wheelbase 2.7 m, empty vehicle of Table 5-1).
    pub fn thesis_van() -> Self {
        Self::new(T::of(2.7), Inertial::unladen())
    }

    /// The torque sensor's gains' settings (the default ones when the torques are off: the
    /// gains then never move).
    fn torque_gain(&self) -> TorqueGain<T> {
        self.drive_torque.and_then(|d| d.gain).unwrap_or_default()
    }

    /// The roll-stiffness share's settings (the default ones when it is not estimated: it
    /// then never moves).
    fn roll_share_settings(&self) -> RollShare<T> {
        self.roll_share.unwrap_or_default()
    }

    /// The filter's settings for the model parameters `idx` (`NPF - NS - NG` of them), the
    /// roll-stiffness share and the torque gains after them; `relaxes`: whether the model's
    /// relaxed slips move (otherwise their process noise is zero).
    fn dual_settings<const NPF: usize>(
        &self,
        idx: &[usize],
        relaxes: bool,
    ) -> DualSettings<T, NXA, NY, NPF> {
        debug_assert_eq!(idx.len() + NS + NG + NR, NPF);
        let g = self.torque_gain();
        let sh = self.roll_share_settings();
        let rr = self.rolling_radius.unwrap_or_default();
        // The prior variances of the share, the gains and the radius scale.
        let extra_var = [
            sh.std0 * sh.std0,
            g.drive_std * g.drive_std,
            g.brake_std * g.brake_std,
            rr.std0 * rr.std0,
        ];
        // A model parameter's entry of `a`, squared or not, or the share's and the gains'
        // `extra`.
        let pick_or = |a: &[T; NP], sq: bool, extra: [T; NS + NG + NR]| {
            SVector::<T, NPF>::from_fn(|i, _| match idx.get(i) {
                Some(&k) if sq => a[k] * a[k],
                Some(&k) => a[k],
                None => extra[i - idx.len()],
            })
        };
        let pick = |a: &[T; NP], sq: bool| pick_or(a, sq, [T::ZERO; NS + NG + NR]);
        let big = SVector::<T, NPF>::from_fn(|i, _| match idx.get(i) {
            Some(&k) => {
                let w = self.p_max[k] - self.p_min[k];
                w * w
            }
            // Never less certain than the prior.
            None => extra_var[i - idx.len()],
        });
        let half = T::of(0.5);
        let extra_min = [sh.min, T::ONE - half, T::ONE - half, rr.min];
        let extra_max = [sh.max, T::ONE + half, T::ONE + half, rr.max];
        DualSettings {
            // Without bias estimation the bias states are decoupled (no measurement sees
            // them, no noise moves them): any positive prior variance leaves them at zero.
            // Likewise the relaxed slips without relaxation.
            ps0: SVector::from_fn(|i, _| match (i < NX, &self.accel_bias) {
                (true, _) => self.state_std0[i] * self.state_std0[i],
                (false, Some(b)) => b.std0 * b.std0,
                (false, None) => T::ONE,
            }),
            qs: SVector::from_fn(|i, _| match (i < NX, &self.accel_bias) {
                (true, _) if (i == sx::SLIP_FRONT || i == sx::SLIP_REAR) && !relaxes => T::ZERO,
                (true, _) => self.qs[i],
                (false, Some(b)) => b.walk * b.walk,
                (false, None) => T::ZERO,
            }),
            r: self.noise.r(),
            pp0: pick_or(&self.param_std0, true, extra_var),
            // The share, the gains and the radius hold over a run: no random walk.
            qp0: pick(&self.param_walk0, true),
            lambda: self.lambda,
            qp_min: pick(&self.param_walk_min, true),
            p_min: pick_or(&self.p_min, false, extra_min),
            p_max: pick_or(&self.p_max, false, extra_max),
            var_min: pick(&self.param_std_min, true),
            var_max: big,
            gate: self.gate,
            gate_max_consecutive: self.gate_max_consecutive,
            covariance: CovarianceUpdate::Joseph,
            param_jacobian: self.param_jacobian,
            param_innovation: self.param_innovation,
            consider_params: self.consider_params,
            param_r_scale: self.param_r_scale,
            convergence: self.freeze_rel_std.map(|rel| Convergence {
                // The share, the gains and the radius do not hold the freeze back (a relative standard
                // deviation of 1 always holds).
                rel_std: pick_or(&rel, false, [T::ONE; NS + NG + NR]),
                abs_std: SVector::zeros(),
                hold_steps: self.freeze_hold_steps,
            }),
            linearization: self.linearization,
        }
    }
}

/// The state and parameter estimate after a step, SI, in the log format's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<T: Float> {
    /// State `[vx, vy, yaw_rate, roll, roll_rate]`.
    pub state: SVector<T, NX>,
    /// State standard deviations.
    pub state_std: SVector<T, NX>,
    /// Parameters `[mass, b, hs, iz, ix]` (with the coupling: `iz`, `ix` derived).
    pub params: SVector<T, NP>,
    /// Parameter standard deviations (derived ones propagated through the coupling).
    pub params_std: SVector<T, NP>,
    /// Accelerometer biases `[b_ax, b_ay]` [m/s^2] (zero when not estimated).
    pub accel_bias: SVector<T, NB>,
    /// Their standard deviations (zero when not estimated).
    pub accel_bias_std: SVector<T, NB>,
    /// The torque sensor's gains `[g_drive, g_brake]` [-] ([`TorqueGain`]; 1 when not
    /// modelled).
    pub torque_gain: SVector<T, NG>,
    /// Their standard deviations (0 when not modelled).
    pub torque_gain_std: SVector<T, NG>,
    /// The front axle's roll-stiffness share [-] ([`RollShare`]; the model's value when not
    /// estimated).
    pub roll_share: T,
    /// Its standard deviation (0 when not estimated).
    pub roll_share_std: T,
    /// The rolling-radius scale [-] ([`RollingRadius`]; 1 when not estimated).
    pub rolling_radius_scale: T,
    /// Its standard deviation (0 when not estimated).
    pub rolling_radius_scale_std: T,
}

// An `f32` estimator's estimate, read out in `f64` (the CLI's `--filter-precision f32`).
impl_cast!(Estimate {
    floats: [roll_share, roll_share_std, rolling_radius_scale, rolling_radius_scale_std],
    arrays: [
        state,
        state_std,
        params,
        params_std,
        accel_bias,
        accel_bias_std,
        torque_gain,
        torque_gain_std,
    ],
    copied: [],
    nested: [],
    optional: [],
});

/// The vehicle Dual EKF in either parameterisation.
#[derive(Clone, Debug)]
pub enum VehicleEstimator<T: Float> {
    /// `[m, b, hs]` estimated, inertias coupled.
    Coupled(DualEkf<T, VehicleModel<T, Coupled<T>>, NXA, NU, NY, NP_COUPLED>),
    /// All five estimated.
    Independent(DualEkf<T, VehicleModel<T, Independent>, NXA, NU, NY, NP_INDEPENDENT>),
}

/// The step report in five-parameter form (`params_updated`: the estimated model
/// parameters; the share and the gains are not reported).
pub type VehicleReport<T> = StepReport<T, NY, NP>;

fn widen<T: Float, const NPF: usize>(r: &StepReport<T, NY, NPF>) -> VehicleReport<T> {
    let mut u = [false; NP];
    let k = roll_share_index(NPF);
    u[..k].copy_from_slice(&r.params_updated[..k]);
    StepReport {
        innovation: r.innovation,
        innovation_var: r.innovation_var,
        nis_each: r.nis_each,
        nis: r.nis,
        used: r.used,
        decisions: r.decisions,
        params_updated: u,
        freeze: r.freeze,
    }
}

impl<T: Float> VehicleEstimator<T> {
    /// A vehicle estimator for `model` with `settings`, starting at speed `vx0` [m/s].
    pub fn new(model: FourDof<T>, settings: &VehicleSettings<T>, vx0: T) -> Result<Self, Error> {
        model.vehicle.validate()?;
        settings.initial.validate(&model.vehicle)?;
        settings.empty.validate(&model.vehicle)?;
        let mut x0 = SVector::<T, NXA>::zeros();
        x0[sx::VX] = vx0;
        settings.noise.validate()?;
        if let Some(b) = &settings.accel_bias {
            super::check_sign(&[b.std0], "accel_bias.std0", true)?;
            super::check_sign(&[b.walk], "accel_bias.walk", false)?;
        }
        let accel_bias = settings.accel_bias.is_some();
        if let Some(d) = &settings.drive_torque {
            super::check_sign(&[d.std, d.rel_std, d.min_speed], "drive_torque", false)?;
            if let Some(g) = &d.gain {
                super::check_sign(&[g.drive_std, g.brake_std], "drive_torque.gain", true)?;
            }
        }
        let drive_noise = settings.drive_torque;
        let share0 = model.vehicle.front_roll_share;
        if let Some(r) = &settings.roll_share {
            r.validate(share0)?;
        }
        let roll_share = settings.roll_share.is_some();
        if let Some(r) = &settings.rolling_radius {
            r.validate()?;
        }
        let rolling_radius = settings.rolling_radius;
        // Standard deviations are squared into variances below: a negative one must not pass.
        for (name, a) in [
            ("param_std0", &settings.param_std0),
            ("param_walk0", &settings.param_walk0),
            ("param_walk_min", &settings.param_walk_min),
            ("param_std_min", &settings.param_std_min),
        ] {
            super::check_sign(a, name, false)?;
        }
        let integrator = settings.integrator;
        let excitation = settings.excitation;
        let input_var = settings.noise.input_var(model.vehicle.steering_ratio);
        let relaxes = model.relaxes();
        Ok(match settings.coupling {
            Coupling::ParallelAxis => {
                let map = Coupled { empty: settings.empty, shape: settings.load_shape };
                let m = VehicleModel {
                    model,
                    integrator,
                    map,
                    excitation,
                    input_var,
                    accel_bias,
                    drive: None,
                    drive_noise,
                    slip_ax_params: settings.slip_ax_params,
                    roll_share,
                    rolling_radius,
                    steer_lagged: None,
                    steer_measured: None,
                    kappa_relaxed: None,
                };
                let s = settings.dual_settings(&[px::MASS, px::B, px::HS], relaxes);
                let i = &settings.initial;
                let p0 = SVector::<T, NP_COUPLED>::from([
                    i.mass,
                    i.b,
                    i.hs,
                    share0,
                    T::ONE,
                    T::ONE,
                    T::ONE,
                ]);
                VehicleEstimator::Coupled(DualEkf::new(m, s, x0, p0)?)
            }
            Coupling::Independent => {
                let m = VehicleModel {
                    model,
                    integrator,
                    map: Independent,
                    excitation,
                    input_var,
                    accel_bias,
                    drive: None,
                    drive_noise,
                    slip_ax_params: settings.slip_ax_params,
                    roll_share,
                    rolling_radius,
                    steer_lagged: None,
                    steer_measured: None,
                    kappa_relaxed: None,
                };
                let s = settings.dual_settings(&[px::MASS, px::B, px::HS, px::IZ, px::IX], relaxes);
                let a = settings.initial.to_array();
                let p0 = SVector::<T, NP_INDEPENDENT>::from_fn(|i, _| match i {
                    _ if i < NP => a[i],
                    _ if i == roll_share_index(NP_INDEPENDENT) => share0,
                    _ => T::ONE,
                });
                VehicleEstimator::Independent(DualEkf::new(m, s, x0, p0)?)
            }
        })
    }

    /// One step: `dt` [s], input `[steer (road wheel, rad), omega_fl, omega_fr, omega_rl,
    /// omega_rr (rad/s)]`, measurement `[yaw_rate, ay, roll_rate, ax]` (NaN = missing).
    pub fn step(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
    ) -> Result<VehicleReport<T>, Error> {
        self.step_driven(dt, u, z, None)
    }

    /// [`Self::step`] with the measured wheel torques of this step `torque` [N m] (layout
    /// [`crate::vehicle::state::wheel`], drive minus brake as it acts on each wheel, positive
    /// driving forward; `None`: not measured): the `ax` measurement is predicted from them
    /// ([`DriveTorque`]) when [`VehicleSettings::drive_torque`] is on, every torque is finite
    /// and the estimated speed is at least [`DriveTorque::min_speed`].
    pub fn step_driven(
        &mut self,
        dt: T,
        u: &SVector<T, NU>,
        z: &SVector<T, NY>,
        torque: Option<&[T; NW]>,
    ) -> Result<VehicleReport<T>, Error> {
        let vx = self.filter_state().0[sx::VX];
        let drive = usable_drive(torque, self.drive_noise().as_ref(), vx, z[yx::AX]);
        match self {
            VehicleEstimator::Coupled(f) => step_with_drive(f, drive, dt, u, z).map(|r| widen(&r)),
            VehicleEstimator::Independent(f) => {
                step_with_drive(f, drive, dt, u, z).map(|r| widen(&r))
            }
        }
    }

    /// The joint (augmented-state) EKF at this filter's current estimate, with the same
    /// model and settings ([`JointEkf::from_dual`]). Only the coupled parameterisation.
    pub fn joint(&self) -> Result<JointVehicle<T>, Error> {
        match self {
            VehicleEstimator::Coupled(f) => JointEkf::from_dual(f),
            VehicleEstimator::Independent(_) => Err(Error::InvalidParameter {
                name: "coupling",
                value: f64::NAN,
                rule: "the joint EKF is built for the coupled parameterisation",
            }),
        }
    }

    /// The wheel torques' settings ([`VehicleSettings::drive_torque`]).
    fn drive_noise(&self) -> Option<DriveTorque<T>> {
        match self {
            VehicleEstimator::Coupled(f) => f.model().drive_noise,
            VehicleEstimator::Independent(f) => f.model().drive_noise,
        }
    }

    /// The model's outputs (derived quantities: `ax`, `ay`, loads, LTR, ...) at the current
    /// estimate with input `u`, and the wheel torques `torque` as [`Self::step_driven`] would
    /// use them at the current speed with the measured longitudinal acceleration `ax_measured`
    /// [m/s^2] (NaN: not measured, the torques are not used). The steer angle is the last
    /// step's after the steering lag (`u`'s before the first step), and the wheels' slips the
    /// last step's relaxed ones ([`Self::kappa_relaxed`]): called after a step with that
    /// step's `u`, the outputs are those of the step's model at the new estimate.
    pub fn outputs(
        &self,
        u: &SVector<T, NU>,
        torque: Option<&[T; NW]>,
        ax_measured: T,
    ) -> Outputs<T> {
        let (x, _) = self.filter_state();
        let drive = usable_drive(torque, self.drive_noise().as_ref(), x[sx::VX], ax_measured);
        let g = self.gains().0;
        let seen = drive.map(|t| TorqueGain::seen(&t, [g[0], g[1]]));
        let share = self.roll_share().0;
        let mut u = arr(u);
        scale_wheel_speeds(&mut u, self.rolling_radius_scale().0);
        u[ux::STEER] = self.steer_lagged().unwrap_or(u[ux::STEER]);
        let (x, p) = (vehicle_state(x), self.params5());
        if let Some(kappa) = self.kappa_relaxed() {
            u = self.model().input_with_slips(&x, &u, &p, &kappa);
        }
        self.model().eval_with_share(&x, &u, &p, share, seen.as_ref())
    }

    /// The wheels' relaxed longitudinal slips at the last step, at its estimate [-] (layout
    /// [`crate::vehicle::state::wheel`], [`FourDof::relax_longitudinal`]; `None` before the
    /// first and when the relaxation is off).
    pub fn kappa_relaxed(&self) -> Option<[T; NW]> {
        match self {
            VehicleEstimator::Coupled(f) => f.model().kappa_relaxed,
            VehicleEstimator::Independent(f) => f.model().kappa_relaxed,
        }
    }

    /// The road-wheel angle after the steering lag at the last step [rad]
    /// ([`crate::vehicle::VehicleParams::steering_lag`]; `None` before the first).
    pub fn steer_lagged(&self) -> Option<T> {
        match self {
            VehicleEstimator::Coupled(f) => f.model().steer_lagged,
            VehicleEstimator::Independent(f) => f.model().steer_lagged,
        }
    }

    /// The filter's parameter at `index(NPF)` (e.g. [`roll_share_index`]) and its variance.
    fn param_and_var(&self, index: fn(usize) -> usize) -> (T, T) {
        fn at<T: Float, const NPF: usize>(
            p: &SVector<T, NPF>,
            c: &SMatrix<T, NPF, NPF>,
            index: fn(usize) -> usize,
        ) -> (T, T) {
            let k = index(NPF);
            (p[k], c[(k, k)])
        }
        match self {
            VehicleEstimator::Coupled(f) => at(f.params(), f.param_cov(), index),
            VehicleEstimator::Independent(f) => at(f.params(), f.param_cov(), index),
        }
    }

    /// The front axle's roll-stiffness share and its variance.
    fn roll_share(&self) -> (T, T) {
        self.param_and_var(roll_share_index)
    }

    /// The rolling-radius scale and its variance ([`RollingRadius`]).
    fn rolling_radius_scale(&self) -> (T, T) {
        self.param_and_var(radius_scale_index)
    }

    /// Whether the rolling-radius scale is estimated ([`VehicleSettings::rolling_radius`]).
    pub fn rolling_radius_estimated(&self) -> bool {
        match self {
            VehicleEstimator::Coupled(f) => f.model().rolling_radius.is_some(),
            VehicleEstimator::Independent(f) => f.model().rolling_radius.is_some(),
        }
    }

    /// Whether the roll-stiffness share is estimated ([`VehicleSettings::roll_share`]).
    pub fn roll_share_estimated(&self) -> bool {
        match self {
            VehicleEstimator::Coupled(f) => f.model().roll_share,
            VehicleEstimator::Independent(f) => f.model().roll_share,
        }
    }

    /// The torque sensor's gains `[g_drive, g_brake]` and their covariance.
    fn gains(&self) -> (SVector<T, NG>, SMatrix<T, NG, NG>) {
        fn tail<T: Float, const NPF: usize>(
            p: &SVector<T, NPF>,
            c: &SMatrix<T, NPF, NPF>,
        ) -> (SVector<T, NG>, SMatrix<T, NG, NG>) {
            let k = gain_drive(NPF);
            (p.fixed_rows::<NG>(k).into_owned(), c.fixed_view::<NG, NG>(k, k).into_owned())
        }
        match self {
            VehicleEstimator::Coupled(f) => tail(f.params(), f.param_cov()),
            VehicleEstimator::Independent(f) => tail(f.params(), f.param_cov()),
        }
    }

    /// The current estimate in five-parameter form.
    pub fn estimate(&self) -> Estimate<T> {
        let sd = |v: T| Real::sqrt(v.max(T::ZERO));
        let (params, cov) = self.params_and_cov();
        let (x, _) = self.filter_state();
        let ps = self.reported_state_cov();
        let on = self.accel_bias_estimated();
        let (gain, gain_cov) = self.gains();
        let (share, share_var) = self.roll_share();
        let (scale, scale_var) = self.rolling_radius_scale();
        Estimate {
            state: SVector::from(vehicle_state(x)),
            state_std: SVector::from_fn(|i, _| sd(ps[(i, i)])),
            params,
            params_std: cov.diagonal().map(sd),
            accel_bias: SVector::from_fn(|i, _| if on { x[NX + i] } else { T::ZERO }),
            accel_bias_std: SVector::from_fn(
                |i, _| if on { sd(ps[(NX + i, NX + i)]) } else { T::ZERO },
            ),
            torque_gain: gain,
            // Not modelled: exactly 1, no uncertainty carried.
            torque_gain_std: if self.drive_noise().is_some_and(|d| d.gain.is_some()) {
                gain_cov.diagonal().map(sd)
            } else {
                SVector::zeros()
            },
            roll_share: share,
            roll_share_std: if self.roll_share_estimated() { sd(share_var) } else { T::ZERO },
            rolling_radius_scale: scale,
            rolling_radius_scale_std: if self.rolling_radius_estimated() {
                sd(scale_var)
            } else {
                T::ZERO
            },
        }
    }

    /// The covariance of the vehicle state (layout [`sx`]) `(NX x NX)`: the state filter's plus
    /// the parameters' share ([`Self::reported_state_cov`]).
    pub fn state_cov(&self) -> SMatrix<T, NX, NX> {
        self.reported_state_cov().fixed_view::<NX, NX>(0, 0).into_owned()
    }

    /// The filter state's covariance `(NXA x NXA)` as reported: the state filter's own `P_s`
    /// plus the parameters' share `S P_p S^T`, with `S = dx/dp` the recurrent sensitivity of
    /// the state estimate to the parameters ([`DualEkf::sensitivity`]) and `P_p` the parameter
    /// filter's covariance (first order: the state's error from a parameter error `dp` is `S
    /// dp`, taken as independent of the state filter's own error).
    ///
    /// The state filter treats the parameters as known (its consider term only widens the
    /// measurement noise), so `P_s` alone is overconfident while the parameters are uncertain:
    /// over 20 seeds the mean NEES of the double lane change with load 1 was 14.3 with `P_s`
    /// and is 3.2 with the share (docs/diagnosis.md, section 20). The rolling-radius scale,
    /// which the state filter does not consider at all, is one of these parameters: `vx` moves
    /// with it, `dvx/dc_w ~ vx`. The state filter's gains use `P_s` alone; this is only what
    /// the estimate reports. Parameters frozen by the caller ([`Self::freeze`], the CLI's
    /// `--freeze-params`, the thesis' "without update") are taken as known: the state filter's
    /// covariance alone, as a plain state EKF would report it. Frozen on convergence
    /// ([`Freeze::Converged`]) they keep their share.
    fn reported_state_cov(&self) -> SMatrix<T, NXA, NXA> {
        fn with<T: Float, M: DualModel<T, NXA, NU, NY, NPF>, const NPF: usize>(
            f: &DualEkf<T, M, NXA, NU, NY, NPF>,
        ) -> SMatrix<T, NXA, NXA> {
            if f.freeze_state() == Freeze::ByCaller {
                return *f.state_cov();
            }
            let s = f.sensitivity();
            let share = s * f.param_cov() * s.transpose();
            // Symmetric by construction up to rounding; keep it exactly so.
            *f.state_cov() + (share + share.transpose()) * T::of(0.5)
        }
        match self {
            VehicleEstimator::Coupled(f) => with(f),
            VehicleEstimator::Independent(f) => with(f),
        }
    }

    /// The filter's whole state, vehicle and biases (`NXA`), and its covariance.
    fn filter_state(&self) -> (&SVector<T, NXA>, &SMatrix<T, NXA, NXA>) {
        match self {
            VehicleEstimator::Coupled(f) => (f.state(), f.state_cov()),
            VehicleEstimator::Independent(f) => (f.state(), f.state_cov()),
        }
    }

    /// The covariance of the five parameters `[m, b, hs, iz, ix]` `(NP x NP)` (coupled: the
    /// inertias' by the unscented transform of the coupling, plus the variance of the load's
    /// own inertias from its unknown shape; [`Coupled::params5_and_cov`]).
    pub fn param_cov(&self) -> SMatrix<T, NP, NP> {
        self.params_and_cov().1
    }

    /// The five parameters and their covariance, from one evaluation of the parameter map.
    /// The five model parameters `[m, b, hs, iz, ix]` (without their covariance).
    fn params5(&self) -> [T; NP] {
        match self {
            VehicleEstimator::Coupled(f) => f.model().map.to_model(f.params()).0,
            VehicleEstimator::Independent(f) => f.model().map.to_model(f.params()).0,
        }
    }

    fn params_and_cov(&self) -> (SVector<T, NP>, SMatrix<T, NP, NP>) {
        match self {
            VehicleEstimator::Coupled(f) => {
                let (p5, cov) = f.model().map.params5_and_cov(f.params(), f.param_cov());
                (SVector::from(p5), cov)
            }
            VehicleEstimator::Independent(f) => (
                f.params().fixed_rows::<NP>(0).into_owned(),
                f.param_cov().fixed_view::<NP, NP>(0, 0).into_owned(),
            ),
        }
    }

    /// Whether the accelerometer biases are estimated ([`VehicleSettings::accel_bias`]).
    pub fn accel_bias_estimated(&self) -> bool {
        match self {
            VehicleEstimator::Coupled(f) => f.model().accel_bias,
            VehicleEstimator::Independent(f) => f.model().accel_bias,
        }
    }

    /// Freezes or resumes the parameter filter.
    pub fn freeze(&mut self, frozen: bool) {
        match self {
            VehicleEstimator::Coupled(f) => f.freeze(frozen),
            VehicleEstimator::Independent(f) => f.freeze(frozen),
        }
    }

    /// Back to the initial state and parameters.
    pub fn reset(&mut self) {
        match self {
            VehicleEstimator::Coupled(f) => {
                f.reset();
                f.model_mut().restart_lags();
            }
            VehicleEstimator::Independent(f) => {
                f.reset();
                f.model_mut().restart_lags();
            }
        }
    }

    /// Restarts the state at speed `vx` keeping the parameters and the bias estimates (e.g.
    /// after a gap in the data); the covariance restarts from its initial value.
    pub fn reset_state(&mut self, vx: T) -> Result<(), Error> {
        let x = restart_state(vx, self.filter_state().0);
        // The steering lag restarts settled at the next measured angle.
        match self {
            VehicleEstimator::Coupled(f) => {
                f.reset_state(x)?;
                f.model_mut().restart_lags();
            }
            VehicleEstimator::Independent(f) => {
                f.reset_state(x)?;
                f.model_mut().restart_lags();
            }
        }
        Ok(())
    }

    /// The parameter filter's state.
    pub fn freeze_state(&self) -> Freeze {
        match self {
            VehicleEstimator::Coupled(f) => f.freeze_state(),
            VehicleEstimator::Independent(f) => f.freeze_state(),
        }
    }

    /// The model (and fixed vehicle data).
    pub fn model(&self) -> &FourDof<T> {
        match self {
            VehicleEstimator::Coupled(f) => &f.model().model,
            VehicleEstimator::Independent(f) => &f.model().model,
        }
    }

    /// Sets the road under the vehicle for the coming steps, held until set again: its grade
    /// and bank pull the vehicle and its bank rate turns the roll-rate gyroscope (module
    /// [`crate::vehicle::road`]). [`Road::level`] (the default) is the level-road model,
    /// operation for operation. A road outside [`Road::validate`]'s range is refused and the
    /// road kept.
    pub fn set_road(&mut self, road: Road<T>) -> Result<(), Error> {
        road.validate()?;
        match self {
            VehicleEstimator::Coupled(f) => f.model_mut().model.road = road,
            VehicleEstimator::Independent(f) => f.model_mut().model.road = road,
        }
        Ok(())
    }

    /// The road the coming steps take ([`Self::set_road`]).
    pub fn road(&self) -> Road<T> {
        self.model().road
    }

    /// Successful steps so far.
    pub fn steps(&self) -> u64 {
        match self {
            VehicleEstimator::Coupled(f) => f.counters().steps,
            VehicleEstimator::Independent(f) => f.counters().steps,
        }
    }

    /// Per measurement component: (used, missing, rejected) counts.
    pub fn measurement_counts(&self) -> [(u64, u64, u64); NY] {
        let c = match self {
            VehicleEstimator::Coupled(f) => {
                (f.counters().used, f.counters().missing, f.counters().rejected)
            }
            VehicleEstimator::Independent(f) => {
                (f.counters().used, f.counters().missing, f.counters().rejected)
            }
        };
        core::array::from_fn(|i| (c.0[i], c.1[i], c.2[i]))
    }

    /// Road-wheel steer angle from a steering-wheel angle (eq. 5.2, NOTES item 17) [rad].
    pub fn road_wheel_angle(&self, steering_wheel: T) -> T {
        steering_wheel / self.model().vehicle.steering_ratio
    }
}
