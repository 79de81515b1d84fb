//! The 4-DOF vehicle model: longitudinal, lateral, yaw and roll (thesis section 4.1).
//!
//! States `x = [vx, vy, r, phi, p, s_f, s_r]` (the relaxed slips `s` below), inputs `u = [delta, omega_fl, omega_fr, omega_rl,
//! omega_rr]`, parameters `p = [m, b, hs, iz, ix]` (layouts in [`super::state`]).
//!
//! # From the thesis' SAE axes to ISO 8855
//! The thesis writes eq. 4.1-4.23 in SAE J670 (y right, z down). This module uses ISO 8855
//! (y left, z up): `vy`, the yaw rate, `ay`, the steer angle and every lateral force change
//! sign, the roll angle keeps its sign (same x axis), and each equation is re-derived below in
//! ISO form with the errata of `NOTES.md` fixed:
//!
//! - wheel velocities (replacing 4.9-4.12, 4.15-4.18; NOTES item 10): the velocity of wheel
//!   centre `i` at `(x_i, y_i)` is `(vx - r y_i, vy + r x_i)` in body axes, rotated by `-delta`
//!   into the front wheels' own axes. Wheel positions: front `x = b`, rear `x = -c = b - l`,
//!   left `y = +t/2`, right `y = -t/2`.
//! - slips (4.14 and Pacejka 4.E1-4.E3): `kappa = (omega r - Vcx) / D`, `tan(alpha) = Vcy / D`
//!   with `D = (Vcx^4 + v0^4)^(1/4)` (low-speed method, below). A left turn gives the front
//!   wheels `Vcy < 0`, `alpha < 0`, and so `Fy > 0` (to the left) with the ISO-W tyre data.
//! - steering: the thesis' parallel steer (both front wheels at `delta`), or, in the coupled
//!   form, Ackermann geometry ([`VehicleParams::ackermann`]);
//! - wheel forces to body axes (4.1, NOTES item 7): `Fx_b = Fx cos(delta) - Fy sin(delta)`,
//!   `Fy_b = Fx sin(delta) + Fy cos(delta)` at the front; the rear wheels are not steered.
//! - accelerations (4.1-4.2): `ax = sum Fx_b / m`, `ay = sum Fy_b / m`;
//!   velocities (4.3-4.4): `vx' = ax + vy r`, `vy' = ay - vx r`.
//! - yaw (4.5-4.6): `iz r' = sum (x_i Fy_b,i - y_i Fx_b,i) + sum Mz_i`.
//! - roll (4.7-4.8, NOTES item 8): `phi' = p`, and
//!   `(ix + ms hs^2) p' = ms hs ay + ms g hs phi - k_phi phi - c_phi p`. In ISO axes the
//!   thesis' sign of `ms hs ay` is right: turning left (`ay > 0`) rolls the body to the right
//!   (`phi > 0`). The thesis divides by `Ix`; the body rolls about the roll axis (taken in the
//!   axle plane, as eq. 4.8's moment arm `hs` implies), so the inertia is the parallel-axis
//!   `ix + ms hs^2` and `ix` keeps its meaning, the roll inertia about the CoG (Table 5-1).
//! - vertical loads (4.19-4.22, NOTES item 11): the load transfer acts through the total CoG
//!   height `h = hs + r` (the axle plane is `r` above the road):
//!   `Fz_f{l,r} = m g c / (2 l) - m ax h / (2 l) -+ m ay h c / (l tf)`,
//!   `Fz_r{l,r} = m g b / (2 l) + m ax h / (2 l) -+ m ay h b / (l tr)`
//!   (left wheels lose load when `ay > 0`). The accelerations depend on the tyre forces and
//!   these on the loads: the algebraic loop is solved by fixed-point iteration from the
//!   kinematic guess `ax = 0`, `ay = vx r`, [`VehicleParams::load_transfer_iterations`] times
//!   (default 2: the guess is far off in a fast transient, where one iteration left the
//!   geometric transfer a pass behind). Only the last pass evaluates the aligning torques
//!   ([`crate::tire::MagicFormula::eval_forces`]).
//! - roll-yaw coupling (coupled form; not in the thesis): the rolled body's CoG sits
//!   `e sin(phi)` to the side of the base's reference point, so the base's yaw and
//!   longitudinal accelerations are those of a two-body system. With the sprung mass `ms`
//!   and its CoG `e` above the roll axis (`ms e = m hs`), the x-yaw block of the equations of
//!   motion (the truth simulator's, [`crate::sim`]) `[m, ms e sin(phi); ms e sin(phi), iz +
//!   ms e^2 sin^2(phi)] [vx'; r'] = [...]` reduces, to first order in the unsprung mass
//!   fraction `(m - ms) / m`, to `iz r' = sum M - m hs sin(phi) ax` and `vx' = ax + vy r -
//!   hs (sin(phi) r' + 2 cos(phi) r p)`, with `ax` the slip forces' acceleration. In the
//!   double lane change with load 1 (roll up to 0.29 rad) the first term is 4 % of the yaw
//!   moment: without it the model's yaw acceleration on the true states is 6.7 % short
//!   (regression slope 0.934, 0.976 with it), and its `vx'` 43 % (slope 0.57, 0.955 with the
//!   second); `examples/model_vs_truth.rs`, docs/diagnosis.md section 14. The thesis form keeps
//!   eq. 4.3 and 4.5.
//! - outputs: sideslip `beta = atan2(vy, |vx|)` (4.13), `LTR = (Fz_left - Fz_right) /
//!   sum Fz` (4.23, positive when the left wheels carry more), and the accelerometer's lateral
//!   specific force `ay_sensor = ay cos(phi) + g sin(phi)` (the sensor rolls with the body).
//!
//! # Pitch (coupled form; not in the thesis)
//! The body pitches quasi-statically about the axle plane under the tyres' longitudinal
//! forces: `theta = -hs sum Fx / (k_theta - m g hs)` (positive nose down; moment balance of
//! the body about the pitch axis with the CoG `hs` above it, Gillespie 1992 ch. 2), with
//! `k_theta` = [`VehicleParams::pitch_stiffness`]. The accelerometer rolls and pitches with
//! the body, so it reads `ax_sensor = ax cos(theta) - (g + a_z) sin(theta)` and
//! `ay_sensor = a_y cos(phi) + (ax sin(theta) + (g + a_z) cos(theta)) sin(phi)` (specific
//! force in body axes, pitch then roll). Without this term a pitch gradient of
//! 0.15 deg/(m/s^2) makes `ax_sensor` 2.6 % larger than `ax` whenever the van accelerates or
//! brakes, which the longitudinal balance `m ax = sum Fx` turns into a 2.6 % mass bias.
//!
//! # IMU position ([`VehicleParams::imu_position`]; not in the thesis)
//! The thesis puts the IMU at the CoG. A production IMU is bolted to the body (in the airbag
//! or brake controller), and a load moves the CoG away from it. At the IMU's offset `rho` from
//! the sprung CoG (body axes: `(x_imu + b, y_imu, z_imu - e)` in the coupled form, with the
//! estimated `b` and `e = m hs / ms`; `z_imu - hs` in the thesis form) the body's rotation adds
//! the rigid-body terms `w' x q + w x (w x q)` to the CoG's acceleration, with `q` the offset
//! rolled into the yaw frame, `w = (p, 0, r)` and `w' = (p', r p, r')`
//! ([`imu_offset_acceleration`]): `q_x = rho_x`, `q_y = rho_y cos(phi) - rho_z sin(phi)`,
//! `q_z = rho_y sin(phi) + rho_z cos(phi)`,
//! `da_x = 2 r p q_z - r^2 q_x - r' q_y`, `da_y = r' q_x - p' q_z - (r^2 + p^2) q_y`,
//! `da_z = p' q_y - p^2 q_z`. The sensor then reads the sum through the pitch and roll as
//! above; the rates are the same everywhere on the body. With the IMU 0.5 m ahead of the CoG,
//! a yaw acceleration of 1 rad/s^2 in a lane change reads as 0.5 m/s^2 of lateral
//! acceleration: ten times the accelerometer's noise. Because `rho` moves with the estimated
//! `b` and `hs`, the terms also carry information on them.
//!
//! # Lateral tyre relaxation (coupled form, [`VehicleParams::lateral_relaxation`]; not in the thesis)
//! A tyre builds its side force over a rolling distance, the relaxation length
//! `sigma = |K_ya(Fz)| / C_y` (Pacejka 2012 sec. 7.2: cornering stiffness over the carcass'
//! lateral stiffness, the `.tir`'s `LATERAL_STIFFNESS`; about 0.38 m for the thesis tyre, a
//! time constant of 17 ms at 80 km/h). Each axle has one relaxed slip state `s_a`, the first-
//! order lag of its wheels' mean kinematic slip `tan(alpha_a)` in the slip-velocity form of
//! Pacejka 2012 eq. 7.10 with the regularised speed `D` of the slips:
//! `s_a' = D_a (tan(alpha_a) - s_a) / sigma_a`, `sigma_a` at the axle's static load
//! `m g c / (2 l)` (front) or `m g b / (2 l)` (rear). Each wheel's tyre then sees its own
//! kinematic slip shifted by the axle's lag, `tan(alpha_i) + (s_a - tan(alpha_a)) (1 - tau_c
//! D_a / sigma_a)`, so the left-right differences (track, Ackermann) stay kinematic. The
//! factor is the carcass damper ([`VehicleParams::carcass_damping_time`] `tau_c`, 3 ms): the
//! carcass is a spring and a damper in parallel (Kelvin-Voigt), so the tyre transmits its
//! deflection `s_a` plus `tau_c s_a'` (as the truth simulator's carcass), which at 70 km/h
//! passes 15 % of a step in slip at once; none of the lag
//! once `tau_c D / sigma` reaches 1. On the double lane change with load 2, with the model's
//! own relaxed slips (not the simulator's) on the true states, it takes the `ay_sensor` RMS
//! error from 0.0139 to 0.0038 m/s^2 (docs/diagnosis.md section 15). In steady state `s_a =
//! tan(alpha_a)` and the model is the one without relaxation (`sigma` is bounded below by
//! [`MIN_RELAXATION_LENGTH`]). The rate `D / sigma` is about
//! 60 1/s at 80 km/h: forward Euler is stable for `dt D / sigma < 2`, at 100 Hz up to about
//! 270 km/h, at 50 Hz up to about 135 km/h. Off, `s_a' = 0` and the slips are kinematic.
//!
//! # Longitudinal tyre relaxation (coupled form, [`VehicleParams::longitudinal_relaxation`]; not in the thesis)
//! The longitudinal slip a tyre transmits lags the kinematic one of the measured wheel speed
//! the same way: `kappa' = D (kappa - kappa') / sigma_k` (Pacejka 2012 eq. 7.10 in the
//! slip-velocity form, the regularised `D` of the slips) with `sigma_k = |K_xk(Fz)| / C_x`
//! (Pacejka 2012 sec. 7.2: slip stiffness 4.E15 over the carcass' longitudinal stiffness, the
//! `.tir`'s `LONGITUDINAL_STIFFNESS`; for the thesis tyre about 0.32 m at the unladen van's
//! static loads and 0.55 m with load 1, time constants of 17 and 28 ms at 70 km/h), at each
//! axle's static load. It acts per wheel and is
//! not a filter state: the filter carries each wheel's relaxed slip from step to step as
//! data, exactly discretised for a kinematic slip held over the step,
//! `kappa'_k = kappa_k + (kappa'_{k-1} - kappa_k) exp(-dt D / sigma_k)`, with `kappa_k` at the
//! new estimate ([`FourDof::relax_longitudinal`]), and hands the model the wheel speeds whose
//! kinematic slips are the relaxed ones ([`FourDof::input_with_slips`]): the model's slips then
//! keep the kinematic slips' derivatives with respect to the state, and their values are the
//! relaxed ones. Why: a wheel's spin inertia and its carcass spring form an oscillatory mode
//! (about `sqrt(C_x r^2 / I_w)`, 30 Hz for the thesis van) that the wheel speeds show and the
//! transmitted force smooths; on the
//! truth simulator's route with load 1 above 5 m/s, on the true states, the model's `ax` RMS
//! error is 0.229 m/s^2 with kinematic slips and 0.028 with the relaxation, the yaw
//! acceleration's 0.0139 and 0.0083 rad/s^2 (docs/diagnosis.md section 15). Four more states
//! would have given the filter the relaxed slips' correlation with `vx` and exact Jacobians
//! through the lag, at the cost of a 13-state covariance. Below [`LONGITUDINAL_RELAXATION_FADE`]
//! the lag fades out (smoothstep in `|vx|`): at walking speed the estimate's `vx` error is a
//! large slip (`D` is about 1 m/s), and a lag of it, which no correction reaches, pulled the
//! estimated speed away when the van started from rest.
//!
//! # Rolling radius (coupled form, [`VehicleParams::effective_rolling_radius`]; not in the thesis)
//! A wheel's longitudinal slip is `kappa = (Re omega - Vcx) / D` with `Re` its tyre's MF 6.2
//! effective rolling radius at its load and spin (Pacejka 2012 A3.1, A3.6;
//! [`crate::tire::MagicFormula::effective_rolling_radius`]): the thesis tyre's is 2.9 % below
//! its unloaded radius and shrinks with the load (0.3399 m at 5.4 kN, 0.3384 m at 9 kN; a
//! 2.5 kN lateral transfer moves a wheel's `Re` by 0.3 %, which is 0.003 of slip, a few
//! hundred newtons). The kinematic slips (and the longitudinal relaxation's) are taken at
//! reference radii `R_ref`, each wheel's `Re` at the load-transfer loop's first-guess loads
//! (no longitudinal force, the lateral forces of `ay = vx r`, the vehicle's roll share), and
//! each pass of the loop adds `omega (Re(Fz) - R_ref) / D` at the pass' loads: the
//! relaxation then follows the lateral load transfer's share of the radius as the truth
//! simulator's relaxed slip does (there the whole `Vsx = Vcx - Re omega` relaxes), and only
//! the small remainder (longitudinal transfer, `ay` against `vx r`) acts at once. With the
//! correction unrelaxed instead (`R_ref` one constant radius), the model on the simulator's
//! double lane change with load 2 (true states) had a yaw-acceleration RMS error of 0.0122
//! rad/s^2 (slope 0.967) against 0.0039 (1.002) with `R_ref`, 0.0023 with both at the wheel
//! radius (docs/diagnosis.md section 19). The drive torques act at `Re` too (their lever arm),
//! as in the truth simulator. Off: `Re = R_ref =` [`VehicleParams::wheel_radius`].
//! [`FourDof::nominal_rolling_radius`] (the tyre's at `FNOMIN`) reads a first speed from the
//! wheel speeds.
//!
//! # Drive torque (optional input; not in the thesis)
//! The slip forces scale with the loads, and the loads with the mass: with the thesis tyre's
//! nearly constant slip stiffness per unit load, the model's `ax = sum Fx / m` from the wheel
//! slips hardly depends on the mass, so the longitudinal channel cannot weigh the van
//! (docs/diagnosis.md section 8). A production vehicle also knows the torque at its wheels
//! (engine torque through the driveline, brake pressure times the brake gain). Given the net
//! torque `T_i` of each wheel ([`FourDof::eval_driven`]), the measurement's `ax` comes from
//! the longitudinal balance, independent of the tyre model's longitudinal force:
//! wheel spin `I_w omega_i' = T_i - r Fx_i - r f_r Fz_i` (Pacejka 2012 sec. 7.2.3, with the
//! rolling resistance as a moment `f_r Fz r`) with `omega_i' = ax / r` (rolling at constant
//! slip), and the body `m ax = sum_i [Fx_i cos(delta_i) - Fy_i sin(delta_i)] - drag`, give
//! `ax = (sum_i [cos(delta_i) (T_i / r - f_r Fz_i) - sin(delta_i) Fy_i] - drag) /
//! (m + sum_i cos(delta_i) I_w / r^2)`,
//! with the lateral tyre forces `Fy_i` and loads `Fz_i` of the model, `I_w`
//! = [`VehicleParams::wheel_inertia`] and `f_r = f_r0 (1 + |vx| / v_r)`
//! ([`VehicleParams::rolling_resistance`]). The accelerometer reads it with the pitch of its
//! own force sum `m ax + drag`. Only the measurement uses it: the state's `vx'` keeps the
//! slip forces, which the wheel speeds tie to the state. A road grade does not enter: the
//! accelerometer reads specific force, the torques' balance holds without gravity. A wheel
//! held by its brake at rest transmits less than the brake torque: the estimator uses the
//! torques only above a speed ([`crate::filter::DriveTorque::min_speed`]).
//!
//! # Road (optional input; not in the thesis)
//! On a road with grade and bank ([`FourDof::road`], [`super::road`] for the conventions and
//! the derivation) gravity in the road frame is `(g_x, g_y, -g_n)`: `vx' += g_x`, `vy' +=
//! g_y`; `g_n` replaces `g` in the static loads, the rolled body's gravity moment, the pitch
//! and the accelerometer's vertical reading; the wheel torques' balance spins the wheels up
//! with `ax + g_x`; the roll-rate measurement adds the road's bank rate. `ax`, `ay` remain the
//! tyre forces' accelerations (the specific force the accelerometer reads; the acceleration
//! along the road is `ax + g_x`). On the level road (the default) none of these terms is
//! evaluated.
//!
//! # Low speed and standstill
//! The thesis notes slip is undefined at `v = 0`. Slip denominators are regularised,
//! `D = (Vcx^4 + v0^4)^(1/4)` with `v0` = [`VehicleParams::low_speed`] (1 m/s): smooth, so
//! the Jacobians exist everywhere, within 1.5 % of `|Vcx|` at 2 m/s and 0.04 % at 5 m/s (the
//! quadratic form `sqrt(Vcx^2 + v0^2)` used before is 1.8 % off at 5 m/s, which biased the
//! longitudinal force, and with it the mass, when the van pulls away), and at rest (all
//! velocities and wheel speeds zero) every slip and force is exactly zero. The regularisation
//! also bounds the tyre's lateral stiffness per unit speed, which keeps forward-Euler at
//! 100 Hz stable down to standstill. Reverse driving is not modelled beyond forces that
//! oppose the slip.
//!
//! # Tyre side
//! The `.tir` data are fitted for one side ([`TireSide`]). A wheel on the other side is
//! mirrored (`alpha`, `gamma`, `Fy`, `Mz` change sign), so the fit's asymmetric shifts do not
//! pull the vehicle. Camber is zero (the model has no suspension kinematics).

use super::params::{ModelForm, VehicleParams};
use super::road::Road;
use super::state::{px, sx, ux, wheel, NP, NU, NW, NX, NY};
use crate::real::{Float, Real};
use crate::tire::{MagicFormula, TireInput, TireSide};

/// Lower bound of the tyres' lateral relaxation length [m] (module docs).
pub const MIN_RELAXATION_LENGTH: f64 = 0.05;

/// The acceleration of a point fixed to the rolled body relative to the body's CoG, in the yaw
/// frame (module docs, "IMU position"): `rho` the point from the CoG in body axes [m], `(sin,
/// cos)` of the roll angle, roll rate `p` and acceleration `p_dot`, yaw rate `r` and
/// acceleration `r_dot`. The rotated offset `q = R_x(phi) rho`, the angular velocity `w = (p,
/// 0, r)` and its inertial derivative `(p_dot, r p, r_dot)` (the roll axis turns with the yaw
/// frame) give the rigid body's `w' x q + w x (w x q)`, expanded. Checked against finite
/// differences of a body point's position in `tests/imu_position.rs`.
pub fn imu_offset_acceleration<S: Real>(
    rho: [S; 3],
    (sp, cp): (S, S),
    p: S,
    p_dot: S,
    r: S,
    r_dot: S,
) -> [S; 3] {
    let qx = rho[0];
    let qy = rho[1] * cp - rho[2] * sp;
    let qz = rho[1] * sp + rho[2] * cp;
    let rp = r * p;
    [
        rp * qz * S::lit(2.0) - r.sq() * qx - r_dot * qy,
        r_dot * qx - p_dot * qz - (r.sq() + p.sq()) * qy,
        p_dot * qy - p.sq() * qz,
    ]
}

/// A relaxation length `sigma` [m] bounded below by [`MIN_RELAXATION_LENGTH`]: the floor (the
/// simulator's) keeps a lag finite for a tyre whose slip stiffness vanishes.
fn floored_relaxation_length<S: Real>(sigma: S) -> S {
    let floor = <S::Prim as Float>::of(MIN_RELAXATION_LENGTH);
    if sigma.val() < floor {
        S::cst(floor)
    } else {
        sigma
    }
}

/// The speeds [m/s] between which the estimator's longitudinal tyre relaxation fades in
/// (module docs, "Longitudinal tyre relaxation"): kinematic slips below the first.
pub const LONGITUDINAL_RELAXATION_FADE: [f64; 2] = [2.0, 5.0];

/// The 4-DOF vehicle model: fixed vehicle data and one tyre model for all four wheels.
#[derive(Clone, Debug, PartialEq)]
pub struct FourDof<T> {
    /// Fixed vehicle data.
    pub vehicle: VehicleParams<T>,
    /// The tyre (the same coefficients on every wheel; mirrored on the other side).
    pub tire: MagicFormula<T>,
    /// The wheel loads [N] (layout [`wheel`]) the reference radii of the slips are taken at
    /// (module docs, "Rolling radius"), data that the estimator sets each step from the
    /// measured accelerations ([`Self::loads_for_accelerations`]); `None` (the default): the
    /// load-transfer loop's first-guess loads at the evaluation's own state.
    pub reference_loads: Option<[T; NW]>,
    /// The road under the vehicle (module docs, "Road"; [`Road`]), data that the estimator
    /// sets from a known road ([`crate::filter::VehicleEstimator::set_road`]); level by
    /// default.
    pub road: Road<T>,
}

// The model in another precision: an `f64` configuration for an `f32` estimator.
crate::real::impl_cast!(FourDof {
    floats: [],
    arrays: [],
    copied: [],
    nested: [vehicle, tire, road],
    optional: [],
    optional_arrays: [reference_loads],
});

/// Everything one model evaluation computes, in ISO 8855 body axes, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs<S> {
    /// The state derivative `dx/dt = f(x, u, p)`, layout [`sx`].
    pub xdot: [S; NX],
    /// The measurement `y = h(x, u, p)`, layout [`super::state::yx`] (eq. 5.1 order).
    pub y: [S; NY],
    /// Longitudinal acceleration of the CoG (no gravity) [m/s^2].
    pub ax: S,
    /// Lateral acceleration of the CoG (no gravity) [m/s^2].
    pub ay: S,
    /// Lateral specific force as the body-fixed accelerometer reads it [m/s^2].
    pub ay_sensor: S,
    /// Longitudinal specific force as the body-fixed accelerometer reads it [m/s^2] (with the
    /// gravity component of pitch; equal to `ax` in the thesis form): the measurement
    /// `y[AX]`, from [`Self::ax_drive`] when the wheel torques are given.
    pub ax_sensor: S,
    /// Longitudinal acceleration of the CoG from the measured wheel torques [m/s^2]
    /// ([`FourDof::eval_driven`]; `None` without them). [`Self::ax`] is the tyres' slip forces'.
    pub ax_drive: Option<S>,
    /// The torques' measurement's sensitivity to each wheel's torque, `d ax_sensor / d T_i`
    /// [m/s^2 per N m] (`None` without torques): a filter whose torques depend on parameters
    /// (the torque sensor's gains, [`crate::filter::TorqueGain`]) chains their derivative
    /// through it instead of carrying more derivative directions through the whole
    /// evaluation (the torques enter nothing else).
    pub ax_sensor_per_torque: Option<[S; NW]>,
    /// Quasi-static pitch angle, positive nose down [rad] (zero in the thesis form).
    pub pitch: S,
    /// Vehicle sideslip angle `beta` [rad].
    pub beta: S,
    /// Lateral load transfer ratio [-], positive when the left wheels carry more.
    pub ltr: S,
    /// Vertical tyre loads [N], layout [`wheel`].
    pub fz: [S; NW],
    /// Longitudinal slips `kappa` [-] the tyres see: at each wheel's rolling radius of its
    /// load (module docs, "Rolling radius") and, in the filter, relaxed.
    pub kappa: [S; NW],
    /// Slip angles `alpha` [rad] the tyres see (ISO-W sign: negative for the front wheels in a
    /// left turn): relaxed when [`VehicleParams::lateral_relaxation`] is on.
    pub alpha: [S; NW],
    /// Tyre longitudinal forces in body axes [N].
    pub fx_body: [S; NW],
    /// Tyre lateral forces in body axes [N].
    pub fy_body: [S; NW],
    /// Tyre aligning moments [N m] (about the vertical axis, positive to the left).
    pub mz: [S; NW],
}

crate::real::impl_cast!(Outputs {
    floats: [ax, ay, ay_sensor, ax_sensor, pitch, beta, ltr],
    arrays: [xdot, y, fz, kappa, alpha, fx_body, fy_body, mz],
    copied: [],
    nested: [],
    optional: [],
    optional_arrays: [ax_sensor_per_torque],
    optional_floats: [ax_drive],
});

/// The wheels' positions, steer angles and kinematic slips at one point (they do not depend
/// on the loads), layout [`wheel`].
struct Kinematics<S: Real> {
    /// Wheel positions `x_i` (forward of the CoG) [m].
    xs: [S; NW],
    /// Wheel positions `y_i` (left of the CoG) [m].
    ys: [S; NW],
    /// Steer angle of each wheel as `(sin, cos)`; `None`: not steered.
    steer_sc: [Option<(S, S)>; NW],
    /// Longitudinal slips `kappa = (omega R_ref - Vcx) / D`.
    kappa: [S; NW],
    /// Lateral slips `tan(alpha) = Vcy / D`.
    tan_alpha: [S; NW],
    /// Wheel-centre speeds along each wheel's heading `Vcx` [m/s].
    vcx: [S; NW],
    /// The reference radii `R_ref` of `kappa` [m] (module docs, "Rolling radius").
    radius: [S; NW],
    /// The regularised slip denominators `D` [m/s].
    den: [S; NW],
}

/// Forces of the four tyres for given loads.
/// The load-transfer loop's loads as a function of its unknowns ([`FourDof::load_transfer`]).
struct LoadTransfer<S> {
    /// The static loads of a front and a rear wheel [N].
    statics: [S; 2],
    /// Each wheel's longitudinal transfer per newton of total longitudinal force [-].
    long_per_fx: S,
    /// The front and rear lateral transfers without lateral forces (the springs' and
    /// dampers') [N].
    lateral0: [S; 2],
    /// The front and rear lateral transfers per newton of lateral force [-]: of the axle's own
    /// (coupled form) or of the total (thesis form, `summed`).
    per_fy: [S; 2],
    summed: bool,
}

impl<S: Real> LoadTransfer<S> {
    /// The loads [N] (layout [`wheel`]) for the force sums `fx` (total longitudinal) and
    /// `fy_front`, `fy_rear` (each axle's lateral) [N].
    fn at(&self, fx: S, fy_front: S, fy_rear: S) -> [S; NW] {
        let long = fx * self.long_per_fx;
        let (fy_f, fy_r) = if self.summed {
            let fy = fy_front + fy_rear;
            (fy, fy)
        } else {
            (fy_front, fy_rear)
        };
        let lat_f = self.lateral0[0] + fy_f * self.per_fy[0];
        let lat_r = self.lateral0[1] + fy_r * self.per_fy[1];
        let [front, rear] = self.statics;
        [front - long - lat_f, front - long + lat_f, rear + long - lat_r, rear + long + lat_r]
    }
}

struct TyreSet<S> {
    /// The longitudinal slips the tyres saw (module docs, "Rolling radius").
    kappa: [S; NW],
    fx_body: [S; NW],
    fy_body: [S; NW],
    mz: [S; NW],
}

impl<T: Float> FourDof<T> {
    /// The thesis van with the thesis tyre.
    pub fn thesis_van() -> Self {
        Self::new(VehicleParams::default(), crate::tire::thesis_van())
    }

    /// The model of `vehicle` on `tire` (no reference loads).
    pub fn new(vehicle: VehicleParams<T>, tire: MagicFormula<T>) -> Self {
        Self { vehicle, tire, reference_loads: None, road: Road::level() }
    }

    /// The wheel loads [N] at state `x` and parameters `p` for the CoG accelerations `ax`,
    /// `ay` [m/s^2] (no gravity): the load-transfer loop's loads for the force sums `m ax`
    /// and the lateral force `m ay` split by the static axle loads, with the vehicle's roll
    /// share. The estimator's [`Self::reference_loads`] from the measured accelerations.
    pub fn loads_for_accelerations(&self, x: &[T; NX], p: &[T; NP], ax: T, ay: T) -> [T; NW] {
        let m = p[px::MASS];
        let transfer = self.load_transfer(x, p, self.vehicle.front_roll_share);
        self.loads_split(&transfer, p, m * ax, m * ay)
    }

    /// Whether the tyres' lateral relaxation is on: the coupled form with
    /// [`VehicleParams::lateral_relaxation`] and a `.tir` `LATERAL_STIFFNESS` (module docs).
    /// Otherwise the relaxed-slip states [`sx::SLIP_FRONT`], [`sx::SLIP_REAR`] are constant.
    pub fn relaxes(&self) -> bool {
        self.vehicle.form == ModelForm::Coupled
            && self.vehicle.lateral_relaxation
            && self.tire.coeffs.lateral_stiffness > T::ZERO
    }

    /// Whether the tyres' longitudinal relaxation is on: the coupled form with
    /// [`VehicleParams::longitudinal_relaxation`] and a `.tir` `LONGITUDINAL_STIFFNESS`
    /// (module docs, "Longitudinal tyre relaxation").
    pub fn relaxes_longitudinally(&self) -> bool {
        self.vehicle.form == ModelForm::Coupled
            && self.vehicle.longitudinal_relaxation
            && self.tire.coeffs.longitudinal_stiffness > T::ZERO
    }

    /// Whether the wheels roll at the tyre's effective rolling radius of their load and spin:
    /// the coupled form with [`VehicleParams::effective_rolling_radius`] and a tyre that
    /// defines one (module docs, "Rolling radius").
    pub fn rolls_at_tyre_radius(&self) -> bool {
        self.vehicle.form == ModelForm::Coupled
            && self.vehicle.effective_rolling_radius
            && self.tire.has_effective_rolling_radius()
    }

    /// The radius [m] to read a speed from wheel speeds with before the loads are known (the
    /// filter's first `vx`, its torque noise scale): the tyre's effective rolling radius at
    /// its nominal load `FNOMIN` at rest when [`Self::rolls_at_tyre_radius`] (0.3405 m for the
    /// thesis tyre), else [`VehicleParams::wheel_radius`].
    pub fn nominal_rolling_radius(&self) -> T {
        if self.rolls_at_tyre_radius() {
            self.tire.effective_rolling_radius(self.tire.coeffs.fnomin, T::ZERO)
        } else {
            self.vehicle.wheel_radius
        }
    }

    /// The spin [rad/s] at which a wheel under load `fz` [N] rolls freely at ground speed `v`
    /// [m/s] in this model: at the tyre's effective rolling radius
    /// ([`crate::tire::MagicFormula::free_rolling_spin`]) when [`Self::rolls_at_tyre_radius`],
    /// else `v /` [`VehicleParams::wheel_radius`].
    pub fn free_rolling_spin(&self, fz: T, v: T) -> T {
        if self.rolls_at_tyre_radius() {
            self.tire.free_rolling_spin(fz, v)
        } else {
            v / self.vehicle.wheel_radius
        }
    }

    /// Gravity's components in the road plane `[g_x, g_y]` [m/s^2] on [`Self::road`] (module
    /// docs, "Road"); `None` on the level road, whose equations then take no road term.
    fn road_pull(&self) -> Option<[T; 2]> {
        if self.road.is_level() {
            return None;
        }
        let [gx, gy, _] = self.road.gravity(self.vehicle.gravity);
        Some([gx, gy])
    }

    /// Gravity's component normal to the road `g_n = -g_z` [m/s^2] on [`Self::road`] (module
    /// docs, "Road"): [`VehicleParams::gravity`] itself on the level road.
    pub fn normal_gravity(&self) -> T {
        if self.road.grade == T::ZERO && self.road.bank == T::ZERO {
            self.vehicle.gravity
        } else {
            -self.road.gravity(self.vehicle.gravity)[2]
        }
    }

    /// The load-transfer loop's loads at `(x, p)` with the front axle's roll share `share`,
    /// as a function of its unknowns (module docs, "Vertical loads"): what does not depend on
    /// them, computed once.
    fn load_transfer<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        p: &[S; NP],
        share: S,
    ) -> LoadTransfer<S> {
        let v = &self.vehicle;
        let (m, b) = (p[px::MASS], p[px::B]);
        let l = v.wheelbase;
        let c = S::cst(l) - b;
        let h = p[px::HS] + S::cst(v.wheel_radius);
        let half_mg_per_l = m.scale(T::of(0.5) * self.normal_gravity() / l);
        let (tf, tr) = (v.track_front, v.track_rear);
        let (lateral0, per_fy) = match v.form {
            // Eq. 4.19-4.22: m ay h split by the static axle loads.
            ModelForm::Thesis => {
                let hl = h.scale(T::ONE / l);
                ([S::zero(); 2], [hl * c.scale(T::ONE / tf), hl * b.scale(T::ONE / tr)])
            }
            // Per axle: elastic part through the springs and dampers (roll stiffness share),
            // geometric part through the roll centre in the axle plane.
            ModelForm::Coupled => {
                let elastic =
                    x[sx::ROLL].scale(v.roll_stiffness) + x[sx::ROLL_RATE].scale(v.roll_damping);
                let rw = v.wheel_radius;
                (
                    [
                        (elastic * share).scale(T::ONE / tf),
                        (elastic * (S::one() - share)).scale(T::ONE / tr),
                    ],
                    [S::cst(rw / tf), S::cst(rw / tr)],
                )
            }
        };
        LoadTransfer {
            statics: [half_mg_per_l * c, half_mg_per_l * b],
            // Longitudinal transfer through the total CoG height h (NOTES item 11).
            long_per_fx: h.scale(T::of(0.5) / l),
            lateral0,
            per_fy,
            summed: v.form == ModelForm::Thesis,
        }
    }

    /// The loads of `transfer` for the total longitudinal force `fx` and the total lateral
    /// force `fy` [N], split between the axles by the static axle loads.
    fn loads_split<S: Real<Prim = T>>(
        &self,
        transfer: &LoadTransfer<S>,
        p: &[S; NP],
        fx: S,
        fy: S,
    ) -> [S; NW] {
        let b = p[px::B];
        let inv_l = T::ONE / self.vehicle.wheelbase;
        let c = S::cst(self.vehicle.wheelbase) - b;
        transfer.at(fx, (fy * c).scale(inv_l), (fy * b).scale(inv_l))
    }

    /// The load-transfer loop's kinematic first guess [N] of `transfer` at `(x, p)`: no
    /// longitudinal force, the lateral force of a steady turn (`ay = vx r`).
    fn first_guess_loads<S: Real<Prim = T>>(
        &self,
        transfer: &LoadTransfer<S>,
        x: &[S; NX],
        p: &[S; NP],
    ) -> [S; NW] {
        let may = p[px::MASS] * x[sx::VX] * x[sx::YAW_RATE];
        self.loads_split(transfer, p, S::zero(), may)
    }

    /// Longitudinal tyre relaxation over one step of `dt` [s] (module docs, "Longitudinal tyre
    /// relaxation"): the wheels' relaxed slips at `(x, u, p)` given `prev`, theirs one step
    /// earlier (`None`: settled), `kappa' = kappa + (prev - kappa) exp(-dt D / sigma_k) w(vx)`
    /// with the kinematic slips `kappa` and denominators `D` at `(x, u, p)`, and the fade-in
    /// `w` ([`LONGITUDINAL_RELAXATION_FADE`]). Off ([`Self::relaxes_longitudinally`]), for a
    /// `dt` that is not positive, or without `prev`: the kinematic slips. The model sees them
    /// through [`Self::input_with_slips`].
    pub fn relax_longitudinal(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        prev: Option<&[T; NW]>,
        dt: T,
    ) -> [T; NW] {
        self.relaxed_slips(&self.kinematics(x, u, p), x, p, prev, dt)
    }

    /// The input `u` with each wheel speed replaced by the one whose kinematic slip at
    /// `(x, p)` is `kappa` [-]: `omega + (kappa - kappa_kin) D / r`, the wheel speeds the tyres
    /// "see" with the relaxed slips of [`Self::relax_longitudinal`]. Evaluated near `x`, the
    /// model then sees those slips, with the kinematic slips' derivatives. Off
    /// ([`Self::relaxes_longitudinally`]): `u` itself. (The carcass damper,
    /// [`VehicleParams::carcass_damping_time`], acts on the lateral relaxation only: applied
    /// here, `kappa_kin + (kappa - kappa_kin) (1 - tau_c D / sigma_k)`, it took the model's
    /// `ax` error on the simulator's true states from 0.028 to 0.047 m/s^2, route with load 1,
    /// docs/diagnosis.md section 15.)
    pub fn input_with_slips(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        kappa: &[T; NW],
    ) -> [T; NU] {
        if !self.relaxes_longitudinally() {
            return *u;
        }
        self.seen_input(&self.kinematics(x, u, p), u, kappa)
    }

    /// [`Self::input_with_slips`] of [`Self::relax_longitudinal`]'s slips at the same point,
    /// with one evaluation of the kinematics.
    pub fn relaxed_input(
        &self,
        x: &[T; NX],
        u: &[T; NU],
        p: &[T; NP],
        prev: Option<&[T; NW]>,
        dt: T,
    ) -> [T; NU] {
        if !self.relaxes_longitudinally() {
            return *u;
        }
        let kin = self.kinematics(x, u, p);
        let kappa = self.relaxed_slips(&kin, x, p, prev, dt);
        self.seen_input(&kin, u, &kappa)
    }

    /// The longitudinal relaxation lengths `|K_xk(Fz)| / C_x` of the front and rear tyres at
    /// their static loads [m] (module docs), bounded below by [`MIN_RELAXATION_LENGTH`].
    fn longitudinal_relaxation_lengths(&self, p: &[T; NP]) -> [T; 2] {
        let (b, v) = (p[px::B], &self.vehicle);
        let l = v.wheelbase;
        let mg = p[px::MASS] * self.normal_gravity();
        let c_x = self.tire.coeffs.longitudinal_stiffness;
        let sigma =
            |fz: T| floored_relaxation_length(Real::abs(self.tire.slip_stiffness(fz)) / c_x);
        [sigma(mg * (l - b) / (l + l)), sigma(mg * b / (l + l))]
    }

    fn relaxed_slips(
        &self,
        kin: &Kinematics<T>,
        x: &[T; NX],
        p: &[T; NP],
        prev: Option<&[T; NW]>,
        dt: T,
    ) -> [T; NW] {
        let prev = match prev {
            Some(prev) if self.relaxes_longitudinally() && dt > T::ZERO => prev,
            _ => return kin.kappa,
        };
        let [sigma_front, sigma_rear] = self.longitudinal_relaxation_lengths(p);
        // Faded out at low speed (module docs): 0 below the first speed, 1 above the second.
        let [lo, hi] = LONGITUDINAL_RELAXATION_FADE.map(T::of);
        let speed = Real::abs(x[sx::VX]);
        let fade = if speed <= lo {
            T::ZERO
        } else if speed >= hi {
            T::ONE
        } else {
            let t = (speed - lo) / (hi - lo);
            t * t * (T::of(3.0) - t - t)
        };
        let mut relaxed = kin.kappa;
        for i in 0..NW {
            let s = if i == wheel::FL || i == wheel::FR { sigma_front } else { sigma_rear };
            let decay = Real::exp(-dt * kin.den[i] / s) * fade;
            relaxed[i] = kin.kappa[i] + (prev[i] - kin.kappa[i]) * decay;
        }
        relaxed
    }

    fn seen_input(&self, kin: &Kinematics<T>, u: &[T; NU], kappa: &[T; NW]) -> [T; NU] {
        let mut seen = *u;
        for i in 0..NW {
            let shift = (kappa[i] - kin.kappa[i]) * kin.den[i];
            seen[ux::OMEGA[i]] += shift / kin.radius[i];
        }
        seen
    }

    /// The wheels' geometry and kinematic slips at `(x, u)` with the CoG `b` behind the front
    /// axle (module docs: wheel velocities, slips, steering).
    fn kinematics<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
    ) -> Kinematics<S> {
        let v = &self.vehicle;
        let b = p[px::B];
        let k = |c: T| S::cst(c);
        let half = T::of(0.5);
        let (vx, vy, r) = (x[sx::VX], x[sx::VY], x[sx::YAW_RATE]);
        let l = k(v.wheelbase);
        let c = l - b;
        // Wheel positions (x_i, y_i) and steer angles, layout `wheel`.
        let xs = [b, b, -c, -c];
        let ys = [
            k(v.track_front * half),
            k(-v.track_front * half),
            k(v.track_rear * half),
            k(-v.track_rear * half),
        ];
        let delta = u[ux::STEER];
        // Steer angle of each wheel (the rear wheels are not steered): `Some((sin, cos))`.
        let steer_sc = match v.form {
            ModelForm::Thesis => {
                let sc = delta.sin_cos();
                [Some(sc), Some(sc), None, None]
            }
            ModelForm::Coupled => {
                // Ackermann geometry (Gillespie 1992 ch. 6): `tan(delta_L) = l tan(delta) /
                // (l - A t/2 tan(delta))`, `tan(delta_R) = l tan(delta) / (l + A t/2
                // tan(delta))`, `delta` the bicycle (mean) angle, `A` the Ackermann fraction.
                // The angles' sine and cosine from their tangent `z`: `(z, 1) / sqrt(1 + z^2)`.
                let tan = delta.tan();
                let lt = l * tan;
                let at = tan.scale(v.ackermann * v.track_front * half);
                let angle = |den: S| -> (S, S) {
                    let z = lt / den;
                    let inv = S::one() / (S::one() + z.sq()).sqrt();
                    (z * inv, inv)
                };
                [Some(angle(l - at)), Some(angle(l + at)), None, None]
            }
        };
        let omegas = ux::OMEGA.map(|j| u[j]);
        // The reference radii (module docs, "Rolling radius"): each wheel's rolling radius at
        // the reference loads, or at the load-transfer loop's first-guess loads with the
        // vehicle's roll share.
        let radius: [S; NW] = if self.rolls_at_tyre_radius() {
            let fz = match &self.reference_loads {
                Some(fz) => fz.map(S::cst),
                None => {
                    let transfer = self.load_transfer(x, p, S::cst(v.front_roll_share));
                    self.first_guess_loads(&transfer, x, p)
                }
            };
            core::array::from_fn(|i| self.tire.effective_rolling_radius(fz[i], omegas[i]))
        } else {
            [S::cst(v.wheel_radius); NW]
        };
        let v0_4 = k(v.low_speed * v.low_speed * v.low_speed * v.low_speed);

        // Slips in each wheel's own axes (they do not depend on the loads).
        let mut kappa = [S::zero(); NW];
        let mut tan_alpha = [S::zero(); NW];
        let mut vcx = [S::zero(); NW];
        // The regularised slip denominators `D`.
        let mut den = [S::zero(); NW];
        for i in 0..NW {
            let vxb = vx - r * ys[i];
            let vyb = vy + r * xs[i];
            let (vxw, vyw) = match steer_sc[i] {
                Some((s, co)) => (vxb * co + vyb * s, vyb * co - vxb * s),
                None => (vxb, vyb),
            };
            den[i] = (vxw.sq().sq() + v0_4).sqrt().sqrt();
            let inv_d = S::one() / den[i];
            kappa[i] = (omegas[i] * radius[i] - vxw) * inv_d;
            tan_alpha[i] = vyw * inv_d;
            vcx[i] = vxw;
        }

        Kinematics { xs, ys, steer_sc, kappa, tan_alpha, vcx, den, radius }
    }

    /// Evaluates the model at `(x, u, p)`. Generic over the state and parameter scalar, so
    /// the same code gives values (`S = T`) and exact Jacobians (`S = Dual<T, N>`).
    ///
    /// The result is finite for finite inputs and parameters that pass
    /// [`super::params::Inertial::validate`]; callers check with [`Real::is_finite_all`].
    pub fn eval<S: Real<Prim = T>>(&self, x: &[S; NX], u: &[T; NU], p: &[S; NP]) -> Outputs<S> {
        self.eval_full(x, &u.map(S::cst), p)
    }

    /// [`Self::eval`] with the inputs in the same scalar as the states and parameters, so that
    /// dual numbers also give the derivatives with respect to the inputs (the input noise's
    /// share of the filter's noise, [`super::jacobian`]).
    pub fn eval_full<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
    ) -> Outputs<S> {
        self.eval_driven(x, u, p, None)
    }

    /// [`Self::eval_full`] with the measured wheel torques `torque` [N m] (layout [`wheel`];
    /// drive minus brake as it acts on each wheel, positive driving forward): the measurement's
    /// `ax` then comes from the torques' longitudinal balance (module docs, "Drive torque").
    /// `None` is [`Self::eval_full`]. The torques are data, not differentiated; a caller whose
    /// torques depend on its parameters chains that through [`Outputs::ax_sensor_per_torque`].
    pub fn eval_driven<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
        torque: Option<&[T; NW]>,
    ) -> Outputs<S> {
        self.eval_with_share(x, u, p, S::cst(self.vehicle.front_roll_share), torque)
    }

    /// [`Self::eval_driven`] with the front axle's share of the roll stiffness `share` [-]
    /// given instead of [`VehicleParams::front_roll_share`], in the model's scalar, so that a
    /// filter that estimates it gets its derivatives too
    /// ([`crate::filter::RollShare`]). It enters only the coupled form's lateral load
    /// transfer (module docs, "vertical loads").
    pub fn eval_with_share<S: Real<Prim = T>>(
        &self,
        x: &[S; NX],
        u: &[S; NU],
        p: &[S; NP],
        share: S,
        torque: Option<&[T; NW]>,
    ) -> Outputs<S> {
        let v = &self.vehicle;
        let k = |c: T| S::cst(c);
        let half = T::of(0.5);

        let (vx, vy, r) = (x[sx::VX], x[sx::VY], x[sx::YAW_RATE]);
        let (phi, roll_rate) = (x[sx::ROLL], x[sx::ROLL_RATE]);
        let (m, b, hs, iz, ix) = (p[px::MASS], p[px::B], p[px::HS], p[px::IZ], p[px::IX]);
        let l = k(v.wheelbase);
        let c = l - b;
        // On a road that is not level, the normal component of gravity (module docs, "Road").
        let g = k(self.normal_gravity());
        let pull = self.road_pull();

        let Kinematics { xs, ys, steer_sc, kappa, mut tan_alpha, vcx, den, radius } =
            self.kinematics(x, u, p);
        // Rolling radius (module docs): each pass' slips add `omega (Re(Fz) - R_ref) / D`.
        let rolls = self.rolls_at_tyre_radius();
        let omegas = ux::OMEGA.map(|j| u[j]);
        let spin_per_den: [S; NW] =
            core::array::from_fn(|i| if rolls { omegas[i] / den[i] } else { S::zero() });
        let rolling_radius = |fz: S, i: usize| -> S {
            if rolls {
                self.tire.effective_rolling_radius(fz, omegas[i])
            } else {
                radius[i]
            }
        };

        let front_static = m * g * c / (l + l);
        let rear_static = m * g * b / (l + l);
        // Lateral relaxation per axle (module docs): the lag states' derivatives, and each
        // wheel's slip shifted by its axle's lag.
        let mut slip_dot = [S::zero(); 2];
        // The share `1 - tau_c rate` of a relaxation's lag (rate `D / sigma`) the tyre sees
        // through its carcass damper, none once the damper would cancel it.
        let damped = |rate: S| {
            let lead = rate.scale(v.carcass_damping_time);
            if lead.val() < T::ONE {
                S::one() - lead
            } else {
                S::zero()
            }
        };
        if self.relaxes() {
            let c_y = self.tire.coeffs.lateral_stiffness;
            let axles = [
                (wheel::FL, wheel::FR, sx::SLIP_FRONT, front_static),
                (wheel::RL, wheel::RR, sx::SLIP_REAR, rear_static),
            ];
            for (a, (il, ir, state, fz_static)) in axles.into_iter().enumerate() {
                let kinematic = (tan_alpha[il] + tan_alpha[ir]) * k(half);
                let d = (den[il] + den[ir]) * k(half);
                // The thesis tyre's sigma is 0.38 m.
                let sigma = floored_relaxation_length(
                    self.tire.cornering_stiffness(fz_static).abs() / k(c_y),
                );
                let lag = x[state] - kinematic;
                slip_dot[a] = -(d * lag) / sigma;
                // The carcass damper (module docs): the tyre sees `s + tau_c s'`.
                let seen = lag * damped(d / sigma);
                tan_alpha[il] += seen;
                tan_alpha[ir] += seen;
            }
        }

        let mirror = |i: usize| match self.tire.side {
            TireSide::Left => i == wheel::FR || i == wheel::RR,
            TireSide::Right => i == wheel::FL || i == wheel::RL,
        };
        // The tyres at loads `fz`; with the aligning torques only for the last pass (`mz`), the
        // load-transfer passes need only the forces.
        let tyres = |fz: &[S; NW], mz: bool| -> TyreSet<S> {
            let z = [S::zero(); NW];
            let mut set = TyreSet { kappa: z, fx_body: z, fy_body: z, mz: z };
            for i in 0..NW {
                let sign = if mirror(i) { -S::one() } else { S::one() };
                let kappa = if rolls {
                    kappa[i] + spin_per_den[i] * (rolling_radius(fz[i], i) - radius[i])
                } else {
                    kappa[i]
                };
                set.kappa[i] = kappa;
                let inp = TireInput {
                    kappa,
                    tan_alpha: tan_alpha[i] * sign,
                    gamma: S::zero(),
                    fz: fz[i],
                    vcx: vcx[i],
                };
                let f = if mz {
                    self.tire.eval(&inp, v.slip_mode)
                } else {
                    self.tire.eval_forces(&inp, v.slip_mode)
                };
                let fy = f.fy * sign;
                (set.fx_body[i], set.fy_body[i]) = match steer_sc[i] {
                    Some((s, co)) => (f.fx * co - fy * s, f.fx * s + fy * co),
                    None => (f.fx, fy),
                };
                if mz {
                    set.mz[i] = f.mz * sign;
                }
            }
            set
        };
        // Force sums: total Fx, Fy, and the lateral force of each axle.
        let sums = |set: &TyreSet<S>| {
            let mut fx = S::zero();
            let mut fy = S::zero();
            for i in 0..NW {
                fx += set.fx_body[i];
                fy += set.fy_body[i];
            }
            let fy_front = set.fy_body[wheel::FL] + set.fy_body[wheel::FR];
            let fy_rear = set.fy_body[wheel::RL] + set.fy_body[wheel::RR];
            (fx, fy, fy_front, fy_rear)
        };

        let ms = m - k(v.unsprung_mass);
        let transfer = self.load_transfer(x, p, share);
        let loads = |fx: S, fy_front: S, fy_rear: S| transfer.at(fx, fy_front, fy_rear);
        let mut fz = self.first_guess_loads(&transfer, x, p);
        let passes = v.load_transfer_iterations;
        let mut set = tyres(&fz, passes == 0);
        for pass in 1..=passes {
            let (fx, _, fy_f, fy_r) = sums(&set);
            fz = loads(fx, fy_f, fy_r);
            set = tyres(&fz, pass == passes);
        }
        let (fx_sum, fy_sum, _, _) = sums(&set);
        let drag = match v.form {
            ModelForm::Thesis => S::zero(),
            ModelForm::Coupled => (vx * vx.abs()).scale(T::of(0.5) * v.air_density * v.drag_area),
        };
        let ax = (fx_sum - drag) / m;
        let ay = fy_sum / m;
        // Drive torque (module docs): `m ax = sum_i [cos(delta_i) (T_i / r_i - f_r Fz_i -
        // I_w omega_i' / r_i) - sin(delta_i) Fy_i] - drag` with `omega_i' = ax / r_i`, `r_i`
        // the wheel's rolling radius (module docs, "Rolling radius").
        let ax_drive = torque.map(|t| {
            let inv_r: [S; NW] = core::array::from_fn(|i| S::one() / rolling_radius(fz[i], i));
            let f_r = (S::one() + vx.abs().scale(T::ONE / v.rolling_resistance_speed))
                .scale(v.rolling_resistance);
            let mut force = S::zero();
            let mut spin_mass = S::zero();
            for i in 0..NW {
                let along = inv_r[i].scale(t[i]) - f_r * fz[i];
                let spin = inv_r[i].sq().scale(v.wheel_inertia);
                match steer_sc[i] {
                    Some((s, co)) => {
                        // The wheel-frame side force from the body-frame pair.
                        let fy = set.fy_body[i] * co - set.fx_body[i] * s;
                        force += along * co - fy * s;
                        spin_mass += spin * co;
                    }
                    None => {
                        force += along;
                        spin_mass += spin;
                    }
                }
            }
            // `d ax / d T_i = cos(delta_i) / (r_i (m + spin_mass))`.
            let per = core::array::from_fn::<S, NW, _>(|i| {
                let co = steer_sc[i].map_or(S::one(), |(_, co)| co);
                co * inv_r[i] / (m + spin_mass)
            });
            // On a grade the wheels spin up with the acceleration along the road, `ax + g_x`
            // (module docs, "Road").
            let spin_pull = match pull {
                Some([gx, _]) => spin_mass.scale(gx),
                None => S::zero(),
            };
            ((force - drag - spin_pull) / (m + spin_mass), per)
        });
        let (ax_drive, ax_per_torque) = match ax_drive {
            Some((a, per)) => (Some(a), Some(per)),
            None => (None, None),
        };

        let mut yaw_moment = S::zero();
        for i in 0..NW {
            yaw_moment += xs[i] * set.fy_body[i] - ys[i] * set.fx_body[i] + set.mz[i];
        }

        let mut xdot = [S::zero(); NX];
        xdot[sx::VX] = ax + vy * r;
        xdot[sx::YAW_RATE] = yaw_moment / iz;
        xdot[sx::ROLL] = roll_rate;
        xdot[sx::SLIP_FRONT] = slip_dot[0];
        xdot[sx::SLIP_REAR] = slip_dot[1];
        // `d ax_sensor / d ax_drive` comes with the sensor reading (1 in the thesis form).
        let (ay_sensor, ax_sensor, pitch, sensor_per_ax) = match v.form {
            ModelForm::Thesis => {
                // Eq. 4.8 (ISO form): roll about the axle plane, sprung mass at hs.
                let roll_moment = ms * hs * ay + (ms * g * hs - k(v.roll_stiffness)) * phi
                    - roll_rate.scale(v.roll_damping);
                xdot[sx::VY] = ay - vx * r;
                let p_dot = roll_moment / (ix + ms * hs.sq());
                xdot[sx::ROLL_RATE] = p_dot;
                let ax_cog = ax_drive.unwrap_or(ax);
                match &v.imu_position {
                    None => (ay * phi.cos() + g * phi.sin(), ax_cog, S::zero(), S::one()),
                    // The IMU off the CoG (module docs, "IMU position"): the CoG at `hs`.
                    Some(pos) => {
                        let (sp, cp) = phi.sin_cos();
                        let rho = [k(pos[0]) + b, k(pos[1]), k(pos[2]) - hs];
                        let d = imu_offset_acceleration(
                            rho,
                            (sp, cp),
                            roll_rate,
                            p_dot,
                            r,
                            xdot[sx::YAW_RATE],
                        );
                        ((ay + d[1]) * cp + (g + d[2]) * sp, ax_cog + d[0], S::zero(), S::one())
                    }
                }
            }
            ModelForm::Coupled => {
                // The sprung body rolls about the axle plane with its CoG e above it; with the
                // unsprung mass at the axle height, ms e = m hs (hs: total CoG).
                let e = m * hs / ms;
                let (sp, cp) = phi.sin_cos();
                // Yaw and longitudinal motion of the base with the rolled body (module docs,
                // "Roll-yaw coupling"): the sprung CoG sits `e sin(phi)` to the side.
                let r_dot = (yaw_moment - m * hs * sp * ax) / iz;
                xdot[sx::YAW_RATE] = r_dot;
                xdot[sx::VX] =
                    ax + vy * r - hs * (sp * r_dot + (r * roll_rate * cp).scale(T::of(2.0)));
                let c1 = m * hs * cp;
                let i_roll = ix + ms * e.sq();
                let f_lat = fy_sum - m * hs * sp * (roll_rate.sq() + r.sq());
                let m_roll =
                    m * g * hs * sp - phi.scale(v.roll_stiffness) - roll_rate.scale(v.roll_damping);
                let det = m * i_roll - c1.sq();
                let a_y = (i_roll * f_lat + c1 * m_roll) / det;
                let p_dot = (c1 * f_lat + m * m_roll) / det;
                xdot[sx::VY] = a_y - vx * r;
                xdot[sx::ROLL_RATE] = p_dot;
                // Quasi-static pitch (module docs) under the tyres' longitudinal force sum
                // `fx` (body axes); an infinite stiffness gives exactly zero.
                let pitch_of = |fx: S| {
                    if v.pitch_stiffness.is_finite() {
                        -(hs * fx) / (k(v.pitch_stiffness) - m * g * hs)
                    } else {
                        S::zero()
                    }
                };
                let theta = pitch_of(fx_sum);
                let (st, ct) = theta.sin_cos();
                // Acceleration of the sprung CoG (yaw frame, no gravity).
                let mut a_s = [
                    ax,
                    a_y - e * cp * p_dot + e * sp * (roll_rate.sq() + r.sq()),
                    -e * (sp * p_dot + cp * roll_rate.sq()),
                ];
                // The IMU's, when it is not at the CoG (module docs, "IMU position").
                let mut a_imu_x = None;
                if let Some(pos) = &v.imu_position {
                    let rho = [k(pos[0]) + b, k(pos[1]), k(pos[2]) - e];
                    let d = imu_offset_acceleration(rho, (sp, cp), roll_rate, p_dot, r, r_dot);
                    a_imu_x = Some(d[0]);
                    for (a, d) in a_s.iter_mut().zip(d) {
                        *a += d;
                    }
                }
                let [ax_s, a_sy, a_sz] = a_s;
                // Specific force at the IMU in the pitched and rolled body frame.
                let vert = (g + a_sz) * ct + ax_s * st;
                let (ax_sensor, sensor_per_ax) = match ax_drive {
                    // The torques' `ax` with the pitch of its own force sum `m ax + drag`;
                    // `d/da (a cos(th) - (g + a_sz) sin(th))` with `d th / d a` = m times the
                    // pitch per unit force.
                    Some(a) => {
                        let (st, ct) = pitch_of(m * a + drag).sin_cos();
                        let th_a = pitch_of(m);
                        let a = a_imu_x.map_or(a, |d| a + d);
                        (a * ct - (g + a_sz) * st, ct - (a * st + (g + a_sz) * ct) * th_a)
                    }
                    None => (ax_s * ct - (g + a_sz) * st, S::one()),
                };
                (a_sy * cp + vert * sp, ax_sensor, theta, sensor_per_ax)
            }
        };
        // Gravity's pull in the road plane (module docs, "Road"); the accelerations above are
        // the tyres' (specific force), the state's are along the road.
        if let Some([gx, gy]) = pull {
            xdot[sx::VX] += S::cst(gx);
            xdot[sx::VY] += S::cst(gy);
        }
        let mut y = [S::zero(); NY];
        y[super::state::yx::YAW_RATE] = r;
        y[super::state::yx::AY] = ay_sensor;
        // The gyroscope turns with the road (module docs, "Road").
        y[super::state::yx::ROLL_RATE] = if self.road.bank_rate == T::ZERO {
            roll_rate
        } else {
            roll_rate + S::cst(self.road.bank_rate)
        };
        y[super::state::yx::AX] = ax_sensor;

        let fz_left = fz[wheel::FL] + fz[wheel::RL];
        let fz_right = fz[wheel::FR] + fz[wheel::RR];
        let mut alpha = [S::zero(); NW];
        for i in 0..NW {
            alpha[i] = tan_alpha[i].atan();
        }
        Outputs {
            xdot,
            y,
            ax,
            ay,
            ay_sensor,
            ax_sensor,
            ax_drive,
            ax_sensor_per_torque: ax_per_torque.map(|per| per.map(|d| d * sensor_per_ax)),
            pitch,
            beta: vy.atan2(vx.abs()),
            ltr: (fz_left - fz_right) / (fz_left + fz_right),
            fz,
            kappa: set.kappa,
            alpha,
            fx_body: set.fx_body,
            fy_body: set.fy_body,
            mz: set.mz,
        }
    }
}
