//! The truth vehicle: a 4-wheel, 15-state-plus plant with more physics than the estimator's
//! 4-DOF model (which this module does not use: only the Magic Formula tyre is shared).
//!
//! # Bodies and coordinates
//! ISO 8855 axes (x forward, y left, z up), SI. The vehicle is a non-rolling base (the
//! unsprung mass `mu`, lumped at the wheel-centre height `R`, plan position at the total CoG)
//! carrying the sprung mass `ms = m - mu`, which rolls about a roll axis parallel to x at
//! `h_rc` above the ground (default `R`: the axle plane, as the thesis' `hs` is measured from).
//! `vx, vy` are the velocity of the base's reference point `O` (the plan position of the total
//! CoG) in the yaw frame, `r` the yaw rate, `phi` the roll angle (rotation about +x, right side
//! down), `p = phi'`.
//!
//! The inertial data are the truth [`Inertial`] of the loaded vehicle: `m`, `b` (front axle to
//! total CoG), `hs` (total CoG above the axle plane, so `h = hs + R` above the ground), `iz`
//! (yaw inertia about the total CoG), `ix` (taken as the rolling body's own roll inertia about
//! its CoG). The sprung CoG follows from the total one with the unsprung mass at height `R`:
//! `m h = ms h_s + mu R`, so `h_s = R + m hs / ms`, and it sits `e = h_s - h_rc` above the
//! roll axis (with `h_rc = R`, `ms e = m hs`).
//!
//! # Equations of motion (Newton-Euler in the yaw frame)
//! The sprung CoG relative to `O` is `rho = (0, -e sin(phi), h_rc + e cos(phi))`. The
//! acceleration of a point fixed in a frame rotating at `r` about z (Meriam & Kraige, or
//! Kiencke & Nielsen 2005 sec. 7.1; the same construction as Segel's 1956 roll model and
//! Rajamani 2012 sec. 2.x) is `a = a_O + rho'' + 2 w x rho' + w' x rho + w x (w x rho)`, which
//! gives, with `y_s = -e sin(phi)`:
//!
//! - `a_sx = vx' - vy r - 2 r y_s' - r' y_s`,
//! - `a_sy = vy' + vx r + y_s'' - r^2 y_s`, `y_s'' = -e cos(phi) p' + e sin(phi) p^2`,
//! - `a_sz = z_s'' = -e (sin(phi) p' + cos(phi) p^2)`.
//!
//! Newton for the whole vehicle (`mu` moves with `O`), Euler for yaw about `O` and for the
//! sprung body's roll about the (moving) roll axis (`M_A = dH_G/dt + rho x ms a_s`):
//!
//! - `m (vx' - vy r) + ms (2 r e cos(phi) p + r' e sin(phi)) = sum Fx - F_drag`
//! - `m (vy' + vx r) - ms e cos(phi) p' + ms e sin(phi) (p^2 + r^2) = sum Fy`
//!   (the brief's `m (vy' + vx r) - ms h p' = sum Fy` to first order);
//! - `iz r' + ms e sin(phi) a_sx = sum (x_i Fy_i - y_i Fx_i + Mz_i)`;
//! - `(ix + ms e^2) p' - ms e cos(phi) (vy' + vx r)
//!    = ms g e sin(phi) - k_phi phi - c_phi p + ms e^2 r^2 sin(phi) cos(phi)`.
//!
//! The accelerations `(vx', vy', r', p')` are coupled through a symmetric mass matrix that
//! splits into two 2 x 2 blocks (x-yaw, y-roll), solved exactly each evaluation. Neglected: the
//! sprung body's products of inertia and gyroscopic terms (`(Iz - Iy) r^2 sin(phi) cos(phi)`),
//! the wheels' gyroscopic moments, suspension kinematics (camber, roll steer), heave, and the
//! dynamic pitch mode. The kinetic energy these equations conserve (used by the tests) is
//! [`Plant::kinetic_energy`].
//!
//! # Vertical loads (Gillespie 1992 ch. 2 and 7; Milliken & Milliken 1995 ch. 18)
//! - static: `Fz = m g c / (2 l)` front, `m g b / (2 l)` rear;
//! - longitudinal transfer from the pitch moment balance about the CoG with the tyre forces at
//!   the ground and drag at the CoG height: `dFz_rear = -dFz_front = h sum Fx_tyre / l`;
//! - lateral transfer per axle `a` from the moment balance of the axle about its ground line:
//!   `dFz_a t_a = k_phi,a phi + c_phi,a p + h_rc (Fy_a - mu_a ay) + R mu_a ay` (elastic part
//!   through the springs and dampers, geometric part through the roll centre, unsprung part),
//!   the left wheel losing `dFz_a` and the right gaining it. Summed over both axles this is the
//!   whole-vehicle balance `m ay h + ms g e sin(phi)` in steady state.
//!
//! The tyre forces in these formulas pass through a first-order lag of
//! [`PlantParams::load_transfer_lag`] (5 ms): it stands in for the tyre and suspension vertical
//! compliance and breaks the algebraic loop `Fz -> F_tyre -> Fz` without iteration.
//! Quasi-static pitch, positive nose down: `theta = -hs sum Fx_tyre / (k_theta - m g hs)`,
//! pitch axis in the axle plane (no anti-dive/anti-squat geometry). A load that would become
//! negative is clamped to zero: the wheel lifts (roll-over itself is not modelled).
//!
//! # Road
//! On a graded or banked road ([`Controls::road`], [`super::road`]) the yaw frame is the road
//! surface's and gravity has the components `(g_x, g_y, g_z)` of
//! [`super::road::Surface::gravity`] in it: `m g_x` and `m g_y` join the right-hand sides of
//! the x and y equations, the sprung mass' `g_x` at its lateral offset `y_s` adds `-y_s ms
//! g_x` to the yaw moment about `O`, the roll moment of gravity about the roll axis is `ms e
//! (-g_z sin(phi) - g_y cos(phi))` (`ms g e sin(phi)` on the level), and the static loads
//! carry `-g_z` instead of `g`. The load transfers keep their form: they are written with the
//! tyre forces, which on a slope include the forces that hold the vehicle against gravity.
//! `phi` and the pitch are relative to the road. `Aux::ax`, `Aux::ay` stay `(sum F) / m`, the
//! specific force of the tyre and drag forces, which is what the estimator's model predicts.
//! A level road skips these terms (bit-identical to the level equations).
//!
//! # Wheels, tyres, steering, resistances
//! - wheel spin: `I_w omega' = T_drive - T_brake - Fx Re - T_rr` (Pacejka 2012 sec. 7.x; Rajamani
//!   2012 sec. 13.x wheel dynamics), `I_w = IYY + allowance`; rear-wheel drive through an open
//!   differential (equal torque to both rear wheels); brake torque split front/rear. A braked
//!   wheel that would pass through zero speed is stopped and held (Coulomb friction with
//!   stiction: it stays locked while the other torques are below the brake torque).
//! - rolling radius ([`PlantParams::effective_rolling_radius`], default on): each wheel rolls
//!   at its tyre's MF 6.2 effective rolling radius `Re(Fz, omega)` (Pacejka 2012 A3.1, A3.6;
//!   [`crate::tire::MagicFormula::effective_rolling_radius`]) at its present load and spin:
//!   the slip velocity is `Vsx = Vcx - Re omega`. The thesis tyre rolls at 0.3399 m at the
//!   unladen van's static load, 2.9 % below its unloaded radius, 0.3384 m at 9 kN, and 0.12 %
//!   larger at 60 rad/s. The same `Re` is the lever arm of `Fx` (and of the rolling
//!   resistance) in the wheel's spin balance, so that a tyre's power loss `Fx Vsx` has the
//!   sign of its slip work (with the loaded radius `R0 - Fz/Cz` as the arm a driven wheel
//!   would return more power than its axle gives). Off: `R` for both, as before session 13.
//! - tyres: the combined-slip Magic Formula ([`crate::tire`]), right-hand wheels mirrored
//!   (`tan(alpha)`, `Fy`, `Mz` flipped), fed with relaxed slips (first-order relaxation in the
//!   slip-velocity form of Pacejka 2012 ch. 7:
//!   `sigma_k dk'/dt + |Vcx| k' = -Vsx`, `sigma_a d(tan a')/dt + |Vcx| tan a' = Vcy`), which is
//!   well posed at standstill: with `Vcx = 0` the relaxed slip integrates the slip velocity,
//!   i.e. the carcass acts as a spring of stiffness `K_slip / sigma` (Pacejka 2012 sec. 7.2).
//!   Relaxation lengths `sigma = K_slip(Fz) / C_carcass` (Pacejka 2012 sec. 7.2, `sigma_a =
//!   C_Fa / c_y`) from the `.tir` `LONGITUDINAL_STIFFNESS`, `LATERAL_STIFFNESS`.
//!   Below [`PlantParams::low_speed_damping_speed`] a slip-velocity damping term is added to
//!   the relaxed slip, as MF-Tyre's low-speed damping (Pacejka 2012 sec. 8.x, `KVLOW`-type):
//!   `k_eff = k' - tau_d w(V) Vsx / sigma_k`, with `w = (1 + cos(pi V / V_d)) / 2`: a viscous
//!   carcass damper `c = C_carcass tau_d` that makes standstill asymptotically stable.
//! - steering: bicycle road-wheel angle `delta0 = steering-wheel angle / 21.45` (thesis eq.
//!   5.2) through an optional first-order lag, then Ackermann geometry (Gillespie 1992 ch. 6,
//!   `cot(delta_o) - cot(delta_i) = t / l`): `tan(delta_L) = l tan(delta0) / (l - A t/2
//!   tan(delta0))`, `tan(delta_R) = l tan(delta0) / (l + A t/2 tan(delta0))`, `A` the
//!   Ackermann fraction.
//! - aerodynamic drag `F = rho CdA vx |vx| / 2` at the CoG height (Gillespie 1992 ch. 4);
//!   rolling resistance as a wheel torque `T_rr = f_r Fz R tanh(omega R / 0.1 m/s)` with
//!   `f_r = f_r0 (1 + V / 44.7 m/s)` (Gillespie 1992 ch. 4: `f_r = 0.01 (1 + V/100)`, V in
//!   mph); the `tanh` keeps it dissipative and smooth through zero speed.

use super::road::Surface;
use crate::tire::{MagicFormula, MfVersion, SlipMode, TireInput, TireSide};
use crate::vehicle::state::wheel;
use crate::vehicle::{Inertial, VehicleParams};

use super::SimError;

/// Index of each entry of the plant state vector (one layout, used everywhere in `sim`).
pub mod ix {
    /// Global x position of `O` [m].
    pub const X: usize = 0;
    /// Global y position of `O` [m].
    pub const Y: usize = 1;
    /// Yaw angle `psi` [rad].
    pub const PSI: usize = 2;
    /// Longitudinal velocity of `O` in the yaw frame [m/s].
    pub const VX: usize = 3;
    /// Lateral velocity of `O` in the yaw frame [m/s].
    pub const VY: usize = 4;
    /// Yaw rate [rad/s].
    pub const R: usize = 5;
    /// Roll angle, positive right side down [rad].
    pub const PHI: usize = 6;
    /// Roll rate [rad/s].
    pub const P: usize = 7;
    /// Wheel spin speeds `omega` [rad/s], fl fr rl rr (4 entries).
    pub const OMEGA: usize = 8;
    /// Relaxed longitudinal slips `kappa'` [-] (4 entries).
    pub const KAPPA: usize = 12;
    /// Relaxed lateral slips `tan(alpha')` [-], ISO-W sign of the vehicle side (4 entries).
    pub const TAN_ALPHA: usize = 16;
    /// Bicycle road-wheel angle after the steering lag [rad].
    pub const DELTA: usize = 20;
    /// Lagged sum of the tyre longitudinal forces in body axes [N] (load transfer).
    pub const FX_LT: usize = 21;
    /// Lagged front-axle lateral force in body axes [N].
    pub const FYF_LT: usize = 22;
    /// Lagged rear-axle lateral force in body axes [N].
    pub const FYR_LT: usize = 23;
    /// Number of states.
    pub const N: usize = 24;
}

/// The plant state vector, layout [`ix`].
pub type State = [f64; ix::N];

/// Data of the truth vehicle beyond its inertial parameters. Every field SI.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantParams {
    /// Geometry, suspension roll stiffness/damping, unsprung mass, steering ratio, gravity:
    /// thesis Appendix B via [`VehicleParams::default`] (wheelbase 2.7 m, tracks 1.54 m, wheel
    /// radius 0.35 m, unsprung 150 kg, 58 000 N m/rad, 8 000 N m s/rad, ratio 21.45, g 9.81).
    /// The estimator-only fields (`low_speed`, `load_transfer_iterations`, `slip_mode`) are
    /// ignored, and so are those the plant has its own of (`front_roll_share`,
    /// `pitch_stiffness`, `steering_lag`, ...).
    pub vehicle: VehicleParams<f64>,
    /// The empty vehicle (Table 5-1 "unladen"); loads are added to it by [`super::LoadCase`].
    pub empty: Inertial<f64>,
    /// The tyre, the same on all four wheels: [`crate::tire::thesis_van`] by default.
    pub tire: MagicFormula<f64>,
    /// Roll-centre height above the ground [m]. Default 0.35 (the axle plane).
    pub roll_centre_height: f64,
    /// Front share of the roll stiffness and of the roll damping [-]. Default 0.55.
    pub front_roll_share: f64,
    /// Pitch stiffness of the suspension about the axle plane [N m/rad]. Default 350 000:
    /// `2 k_w (b^2 + c^2)` with the wheel rate `k_w = 2 k_phi / t^2 = 48.9 kN/m` that the roll
    /// stiffness implies without anti-roll bars; pitch gradient 0.15 deg/(m/s^2) unladen,
    /// 0.42 deg/(m/s^2) with load 1.
    pub pitch_stiffness: f64,
    /// Rim, hub, brake disc and half-shaft inertia added to the tyre's `IYY` (0.736) [kg m^2].
    /// Default 0.4 (a 15" steel rim ~0.25, a ventilated disc ~0.08, hub and shaft ~0.07), so
    /// `I_w = 1.136 kg m^2`. Engine and gearbox inertia are not reflected to the wheels.
    pub wheel_inertia_allowance: f64,
    /// Front share of the brake torque [-]. Default 0.65.
    pub brake_front_share: f64,
    /// Air density [kg/m^3]. Default 1.2.
    pub air_density: f64,
    /// Drag area `Cd A` [m^2]. Default 1.0 (a van: Cd ~0.35, A ~2.9 m^2). 0 switches drag off.
    pub drag_area: f64,
    /// Rolling-resistance coefficient at zero speed `f_r0` [-]. Default 0.010 (Gillespie 1992
    /// ch. 4). 0 switches rolling resistance off.
    pub rolling_resistance: f64,
    /// Speed at which rolling resistance has doubled [m/s]. Default 44.7 (100 mph).
    pub rolling_resistance_speed: f64,
    /// Relaxation lengths `(sigma_kappa, sigma_alpha)` used when the `.tir` carcass stiffness is
    /// absent (zero) [m]. Default (0.3, 0.5).
    pub relaxation_fallback: [f64; 2],
    /// Lower bound of the relaxation lengths (at small loads) [m]. Default 0.05.
    pub min_relaxation_length: f64,
    /// Low-speed carcass damping time `tau_d` [s]: the damper is `C_carcass tau_d` (~8 kN s/m
    /// longitudinally). Default 0.02.
    pub low_speed_damping_time: f64,
    /// Speed below which the low-speed damping fades in [m/s]. Default 2.0.
    pub low_speed_damping_speed: f64,
    /// Carcass damping time at every speed `tau_c` [s], added to the low-speed one. Default
    /// 0.003: it damps the in-plane wheel-tyre mode (wheel inertia against the carcass
    /// stiffness `K_slip / sigma`, ~32 Hz for the thesis tyre at `FNOMIN`) to a damping ratio of
    /// about 0.3, where the relaxation term alone gives `zeta = V / (2 sigma omega_n)`, 0.04 at
    /// 4 m/s. Without it a drive-torque step rings at 32 Hz, aliased in 100 Hz wheel speeds.
    /// (The `.tir`'s MF-Swift `DAMP_LONG` = 0.049 is the belt mode's, a different mode.)
    pub carcass_damping_time: f64,
    /// Time constant of the tyre forces feeding the load transfer [s]. Default 0.005.
    pub load_transfer_lag: f64,
    /// Time constant of the steering system, steering wheel to road wheels [s]; 0 = none.
    /// Default 0.02 (the estimator's [`VehicleParams::steering_lag`]: vehicle data).
    pub steering_lag: f64,
    /// Ackermann fraction [-]: 1 full Ackermann, 0 parallel steer. Default 1.
    pub ackermann: f64,
    /// Largest bicycle road-wheel angle [rad]. Default 0.6 (34 deg).
    pub max_road_wheel_angle: f64,
    /// Overall vehicle width [m] (the ISO 3888-1 lane widths). Default 2.0.
    pub width: f64,
    /// Largest total drive torque at the rear wheels [N m]. Default 3 000.
    pub max_drive_torque: f64,
    /// Largest drive power at the wheels [W]. Default 120 000.
    pub max_drive_power: f64,
    /// Largest total brake torque [N m]. Default 16 000.
    pub max_brake_torque: f64,
    /// The wheels roll at the tyre's effective rolling radius of their load and speed
    /// (module docs, "rolling radius"; needs the `.tir`'s `VERTICAL_STIFFNESS`, else the
    /// wheel radius `R`). Default true. False: at the wheel radius `R` (the vehicle's
    /// `wheel_radius`), the simulator before session 13.
    pub effective_rolling_radius: bool,
    /// Test hook: a wheel marked here carries no load (lifted; its share of the weight is
    /// not redistributed), fl fr rl rr.
    pub lifted_wheels: [bool; 4],
}

impl Default for PlantParams {
    fn default() -> Self {
        Self {
            vehicle: VehicleParams::default(),
            empty: Inertial::unladen(),
            tire: crate::tire::thesis_van(),
            roll_centre_height: 0.35,
            front_roll_share: 0.55,
            pitch_stiffness: 350_000.0,
            wheel_inertia_allowance: 0.4,
            brake_front_share: 0.65,
            air_density: 1.2,
            drag_area: 1.0,
            rolling_resistance: 0.010,
            rolling_resistance_speed: 44.7,
            relaxation_fallback: [0.3, 0.5],
            min_relaxation_length: 0.05,
            low_speed_damping_time: 0.02,
            low_speed_damping_speed: 2.0,
            carcass_damping_time: 0.003,
            load_transfer_lag: 0.005,
            steering_lag: VehicleParams::<f64>::default().steering_lag,
            ackermann: 1.0,
            max_road_wheel_angle: 0.6,
            width: 2.0,
            max_drive_torque: 3_000.0,
            max_drive_power: 120_000.0,
            max_brake_torque: 16_000.0,
            effective_rolling_radius: true,
            lifted_wheels: [false; 4],
        }
    }
}

fn check(name: &'static str, v: f64, ok: bool, rule: &'static str) -> Result<(), SimError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::InvalidConfig { name, value: v, rule })
    }
}

impl PlantParams {
    /// Whether the wheels roll at the tyre's effective rolling radius
    /// ([`PlantParams::effective_rolling_radius`] on and the tyre has one).
    pub fn rolls_at_tyre_radius(&self) -> bool {
        self.effective_rolling_radius && self.tire.has_effective_rolling_radius()
    }

    /// The rolling radius of a wheel at load `fz` [N] and spin `omega` [rad/s] (module docs,
    /// "rolling radius"): the tyre's effective rolling radius, or the wheel radius `R` when
    /// the wheels do not roll at it ([`Self::rolls_at_tyre_radius`]).
    pub fn rolling_radius(&self, fz: f64, omega: f64) -> f64 {
        if self.rolls_at_tyre_radius() {
            self.tire.effective_rolling_radius(fz, omega)
        } else {
            self.vehicle.wheel_radius
        }
    }

    /// Checks every field for physical sense.
    pub fn validate(&self) -> Result<(), SimError> {
        self.vehicle.validate().map_err(SimError::Vehicle)?;
        self.empty.validate(&self.vehicle).map_err(SimError::Vehicle)?;
        let r = self.vehicle.wheel_radius;
        check(
            "roll_centre_height",
            self.roll_centre_height,
            self.roll_centre_height >= 0.0,
            ">= 0",
        )?;
        let s = self.front_roll_share;
        check("front_roll_share", s, (0.0..=1.0).contains(&s), "in [0, 1]")?;
        check("pitch_stiffness", self.pitch_stiffness, self.pitch_stiffness > 0.0, "> 0")?;
        let a = self.wheel_inertia_allowance;
        check("wheel_inertia_allowance", a, a >= 0.0, ">= 0")?;
        let iw = self.tire.coeffs.iyy + a;
        check("wheel inertia (IYY + allowance)", iw, iw > 0.01, "> 0.01 kg m^2")?;
        let s = self.brake_front_share;
        check("brake_front_share", s, (0.0..=1.0).contains(&s), "in [0, 1]")?;
        check("air_density", self.air_density, self.air_density >= 0.0, ">= 0")?;
        check("drag_area", self.drag_area, self.drag_area >= 0.0, ">= 0")?;
        let f = self.rolling_resistance;
        check("rolling_resistance", f, (0.0..0.2).contains(&f), "in [0, 0.2)")?;
        let v = self.rolling_resistance_speed;
        check("rolling_resistance_speed", v, v > 0.0, "> 0")?;
        for &l in &self.relaxation_fallback {
            check("relaxation_fallback", l, l > 0.0, "> 0")?;
        }
        let l = self.min_relaxation_length;
        check("min_relaxation_length", l, l > 0.0, "> 0")?;
        let t = self.low_speed_damping_time;
        check("low_speed_damping_time", t, t >= 0.0, ">= 0")?;
        let v = self.low_speed_damping_speed;
        check("low_speed_damping_speed", v, v > 0.0, "> 0")?;
        let tc = self.carcass_damping_time;
        check("carcass_damping_time", tc, tc >= 0.0, ">= 0")?;
        let t = self.load_transfer_lag;
        check("load_transfer_lag", t, t > 0.0, "> 0")?;
        check("steering_lag", self.steering_lag, self.steering_lag >= 0.0, ">= 0")?;
        check("ackermann", self.ackermann, (0.0..=1.0).contains(&self.ackermann), "in [0, 1]")?;
        let d = self.max_road_wheel_angle;
        check("max_road_wheel_angle", d, d > 0.0 && d < 1.0, "in (0, 1) rad")?;
        check("width", self.width, self.width > 0.0, "> 0")?;
        check("max_drive_torque", self.max_drive_torque, self.max_drive_torque >= 0.0, ">= 0")?;
        check("max_drive_power", self.max_drive_power, self.max_drive_power > 0.0, "> 0")?;
        check("max_brake_torque", self.max_brake_torque, self.max_brake_torque >= 0.0, ">= 0")?;
        check("wheel_radius vs roll centre", r, r > 0.0, "> 0")?;
        Ok(())
    }
}

/// The inputs of one time step (zero-order hold over the step): the actuator commands and
/// the road under the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls {
    /// Bicycle road-wheel angle command = steering-wheel angle / ratio [rad], positive left.
    pub steer: f64,
    /// Requested total drive torque at the rear axle [N m], >= 0 (limited by the plant).
    pub drive: f64,
    /// Requested total brake torque [N m], >= 0.
    pub brake: f64,
    /// The road's grade and bank under the vehicle ([`super::road`]; default level).
    pub road: Surface,
}

/// Everything one evaluation of the plant computes besides the state derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Aux {
    /// Vertical loads [N], fl fr rl rr.
    pub fz: [f64; 4],
    /// Tyre longitudinal forces in the wheel frames [N].
    pub fx_wheel: [f64; 4],
    /// Tyre lateral forces in the wheel frames [N].
    pub fy_wheel: [f64; 4],
    /// Tyre forces in body axes [N].
    pub fx_body: [f64; 4],
    /// Tyre forces in body axes [N].
    pub fy_body: [f64; 4],
    /// Effective longitudinal slip fed to the tyre [-].
    pub kappa: [f64; 4],
    /// Effective slip angle fed to the tyre (vehicle-side sign) [rad].
    pub alpha: [f64; 4],
    /// Road-wheel angles of the front wheels (left, right) [rad].
    pub delta_front: [f64; 2],
    /// Total-CoG acceleration in the yaw frame, no gravity: `(sum F) / m` [m/s^2].
    pub ax: f64,
    /// Total-CoG acceleration in the yaw frame, no gravity [m/s^2].
    pub ay: f64,
    /// Sprung-CoG acceleration in the yaw frame `(a_sx, a_sy, a_sz)` [m/s^2].
    pub a_sprung: [f64; 3],
    /// Pitch angle, positive nose down [rad].
    pub pitch: f64,
    /// Pitch rate [rad/s].
    pub pitch_rate: f64,
    /// Drive torque actually applied (after the engine limits), total [N m].
    pub drive: f64,
    /// Drive torque on each wheel [N m], fl fr rl rr (the open differential's halves).
    pub drive_wheel: [f64; 4],
    /// Brake torque on each wheel as it acts on the wheel's spin, signed [N m]: minus the
    /// brake torque times the friction direction (zero for a wheel held at rest, where the
    /// brake transmits only what the other torques need).
    pub brake_wheel: [f64; 4],
}

/// The truth vehicle with its derived constants.
#[derive(Clone, Debug)]
pub struct Plant {
    /// The data it was built from.
    pub params: PlantParams,
    /// The truth inertial parameters of the loaded vehicle.
    pub inertial: Inertial<f64>,
    m: f64,
    b: f64,
    c: f64,
    l: f64,
    /// Total CoG height above the ground.
    h: f64,
    ms: f64,
    /// Sprung CoG above the roll axis.
    e: f64,
    /// Roll inertia of the sprung body about its CoG.
    ix_s: f64,
    iz: f64,
    iw: f64,
    mu_axle: [f64; 2],
    xs: [f64; 4],
    ys: [f64; 4],
    mirrored: [bool; 4],
}

impl Plant {
    /// Builds the plant for the given loaded-vehicle inertial parameters.
    pub fn new(params: &PlantParams, inertial: Inertial<f64>) -> Result<Self, SimError> {
        params.validate()?;
        inertial.validate(&params.vehicle).map_err(SimError::Vehicle)?;
        let v = &params.vehicle;
        let m = inertial.mass;
        let l = v.wheelbase;
        let b = inertial.b;
        let c = l - b;
        let r = v.wheel_radius;
        let h = inertial.hs + r;
        let mu = v.unsprung_mass;
        let ms = m - mu;
        // m h = ms h_s + mu R  =>  h_s = R + m hs / ms.
        let h_s = r + m * inertial.hs / ms;
        let e = h_s - params.roll_centre_height;
        if !(e > 0.0) {
            return Err(SimError::InvalidConfig {
                name: "roll_centre_height",
                value: params.roll_centre_height,
                rule: "below the sprung-mass CoG",
            });
        }
        let iw = params.tire.coeffs.iyy + params.wheel_inertia_allowance;
        // The unsprung mass per axle, consistent with its plan CoG at the total CoG.
        let mu_axle = [mu * c / l, mu * b / l];
        let (tf, tr) = (v.track_front, v.track_rear);
        let mirror_right = params.tire.side == TireSide::Left;
        let mirrored = [!mirror_right, mirror_right, !mirror_right, mirror_right];
        Ok(Self {
            params: params.clone(),
            inertial,
            m,
            b,
            c,
            l,
            h,
            ms,
            e,
            ix_s: inertial.ix,
            iz: inertial.iz,
            iw,
            mu_axle,
            xs: [b, b, -c, -c],
            ys: [0.5 * tf, -0.5 * tf, 0.5 * tr, -0.5 * tr],
            mirrored,
        })
    }

    /// Wheel spin inertia `I_w` [kg m^2].
    pub fn wheel_inertia(&self) -> f64 {
        self.iw
    }

    /// Height of the sprung CoG above the roll axis `e` [m].
    pub fn sprung_height_above_roll_axis(&self) -> f64 {
        self.e
    }

    /// The sprung CoG at rest in vehicle axes [m]: `[x, y, z]` forward of the front axle,
    /// left of the centre line, above the axle plane (the reference of
    /// [`super::SensorSpec::imu_position`]).
    pub fn sprung_cog(&self) -> [f64; 3] {
        let rw = self.params.vehicle.wheel_radius;
        [-self.b, 0.0, self.params.roll_centre_height + self.e - rw]
    }

    /// Sprung mass `ms` [kg].
    pub fn sprung_mass(&self) -> f64 {
        self.ms
    }

    /// A state at rest or rolling freely straight ahead at speed `v` at pose `(x, y, psi)`:
    /// zero slips, static loads, wheels at the spin of free rolling ([`Self::free_rolling_spin`]).
    pub fn initial_state(&self, x: f64, y: f64, psi: f64, v: f64) -> State {
        let mut s = [0.0; ix::N];
        s[ix::X] = x;
        s[ix::Y] = y;
        s[ix::PSI] = psi;
        s[ix::VX] = v;
        for i in 0..4 {
            s[ix::OMEGA + i] = self.free_rolling_spin(i, v);
        }
        s
    }

    /// The static load of wheel `i` (layout [`wheel`]) [N].
    pub fn static_load(&self, i: usize) -> f64 {
        let (m, g, l) = (self.m, self.params.vehicle.gravity, self.l);
        let front = i == wheel::FL || i == wheel::FR;
        0.5 * m * g * if front { self.c } else { self.b } / l
    }

    /// The rolling radius of a wheel at load `fz` [N] and spin `omega` [rad/s]
    /// ([`PlantParams::rolling_radius`]).
    pub fn rolling_radius(&self, fz: f64, omega: f64) -> f64 {
        self.params.rolling_radius(fz, omega)
    }

    /// The spin [rad/s] at which wheel `i` rolls freely at ground speed `v` [m/s] under its
    /// static load: `omega Re(Fz, omega) = v` ([`MagicFormula::free_rolling_spin`]), or `v /
    /// R` at the wheel radius ([`Self::rolling_radius`]).
    pub fn free_rolling_spin(&self, i: usize, v: f64) -> f64 {
        if self.params.rolls_at_tyre_radius() {
            self.params.tire.free_rolling_spin(self.static_load(i), v)
        } else {
            v / self.params.vehicle.wheel_radius
        }
    }

    /// Relaxation lengths `(sigma_kappa, sigma_alpha)` at load `fz` [m]: `K_slip / C_carcass`
    /// with the slip stiffnesses of Pacejka 2012 (4.E15) and (4.E25) at zero camber.
    fn relaxation_lengths(&self, fz: f64) -> (f64, f64) {
        let c = &self.params.tire.coeffs;
        let p = &self.params;
        let fz0 = c.fnomin * c.lfzo;
        let dfz = (fz - fz0) / fz0;
        let mf6 = self.params.tire.version == MfVersion::Mf6x;
        let dpi = if mf6 && c.nompres > 0.0 { (c.inflpres - c.nompres) / c.nompres } else { 0.0 };
        let pres_k = if mf6 { 1.0 + c.ppx1 * dpi + c.ppx2 * dpi * dpi } else { 1.0 };
        // (4.E15) Kxk = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz) (1 + ppx1 dpi + ppx2 dpi^2) lKx
        let kxk = (fz * (c.pkx1 + c.pkx2 * dfz) * (c.pkx3 * dfz).exp() * pres_k * c.lkx).abs();
        // (4.E25) Kya at gamma = 0: MF 6.x with PKY4, MF 5.2 with sin(2 atan(..)).
        let kya = if mf6 {
            c.pky1
                * fz0
                * (1.0 + c.ppy1 * dpi)
                * (c.pky4 * (fz / (fz0 * c.pky2 * (1.0 + c.ppy2 * dpi))).atan()).sin()
                * c.lky
        } else {
            c.pky1 * fz0 * (2.0 * (fz / (c.pky2 * fz0)).atan()).sin() * c.lky
        }
        .abs();
        let lo = p.min_relaxation_length;
        let sk = if c.longitudinal_stiffness > 0.0 {
            kxk / c.longitudinal_stiffness
        } else {
            p.relaxation_fallback[0]
        };
        let sa = if c.lateral_stiffness > 0.0 {
            kya / c.lateral_stiffness
        } else {
            p.relaxation_fallback[1]
        };
        (if sk.is_finite() { sk.max(lo) } else { lo }, if sa.is_finite() { sa.max(lo) } else { lo })
    }

    /// Front road-wheel angles (left, right) from the bicycle angle `delta0` (Ackermann).
    pub fn front_wheel_angles(&self, delta0: f64) -> [f64; 2] {
        let p = &self.params;
        let d = delta0.clamp(-p.max_road_wheel_angle, p.max_road_wheel_angle);
        let t = d.tan();
        let a = p.ackermann * 0.5 * p.vehicle.track_front;
        let l = self.l;
        // Gillespie 1992 ch. 6: the wheels steer about a common centre on the rear-axle line.
        [(l * t / (l - a * t)).atan(), (l * t / (l + a * t)).atan()]
    }

    /// The effective bicycle angle for the state and command (no lag: the command itself).
    fn delta0(&self, x: &State, u: &Controls) -> f64 {
        if self.params.steering_lag > 0.0 {
            x[ix::DELTA]
        } else {
            u.steer
        }
    }

    /// The state derivative and the auxiliary outputs. `brake_dir[i]`, from
    /// [`Plant::brake_directions`]: the sign of wheel `i`'s speed at the start of the step
    /// (the brake torque opposes it for the whole step), or 0 when the wheel is held at zero
    /// speed by its brake.
    pub fn eval(&self, x: &State, u: &Controls, brake_dir: &[f64; 4]) -> (State, Aux) {
        let p = &self.params;
        let v = &p.vehicle;
        let (m, l, g, rw) = (self.m, self.l, v.gravity, v.wheel_radius);
        let (vx, vy, r) = (x[ix::VX], x[ix::VY], x[ix::R]);
        let (phi, pr) = (x[ix::PHI], x[ix::P]);
        let (sphi, cphi) = phi.sin_cos();
        let mut dx = [0.0; ix::N];
        let mut aux = Aux::default();

        // Steering (first-order lag, then Ackermann).
        let delta0 = self.delta0(x, u);
        if p.steering_lag > 0.0 {
            let cmd = u.steer.clamp(-p.max_road_wheel_angle, p.max_road_wheel_angle);
            dx[ix::DELTA] = (cmd - x[ix::DELTA]) / p.steering_lag;
        }
        let df = self.front_wheel_angles(delta0);
        aux.delta_front = df;
        let deltas = [df[0], df[1], 0.0, 0.0];

        // Vertical loads from the lagged tyre forces (module docs).
        let (fx_lt, fyf_lt, fyr_lt) = (x[ix::FX_LT], x[ix::FYF_LT], x[ix::FYR_LT]);
        let ay_lt = (fyf_lt + fyr_lt) / m;
        let (mut front_static, mut rear_static) =
            (self.static_load(wheel::FL), self.static_load(wheel::RL));
        // The road (module docs, "Road"): gravity's in-plane components `g_x`, `g_y` and its
        // normal one, which carries the static loads.
        let slope = (!u.road.is_level()).then(|| u.road.gravity(g));
        if let Some([_, _, g_z]) = slope {
            front_static *= -g_z / g;
            rear_static *= -g_z / g;
        }
        let long = 0.5 * self.h * fx_lt / l;
        let kf = p.front_roll_share;
        let shares = [kf, 1.0 - kf];
        let tracks = [v.track_front, v.track_rear];
        let fy_axle = [fyf_lt, fyr_lt];
        let hrc = p.roll_centre_height;
        let mut dfz_lat = [0.0; 2];
        for a in 0..2 {
            let spring = shares[a] * (v.roll_stiffness * phi + v.roll_damping * pr);
            let geometric = hrc * (fy_axle[a] - self.mu_axle[a] * ay_lt);
            let unsprung = rw * self.mu_axle[a] * ay_lt;
            dfz_lat[a] = (spring + geometric + unsprung) / tracks[a];
        }
        let mut fz = [
            front_static - long - dfz_lat[0],
            front_static - long + dfz_lat[0],
            rear_static + long - dfz_lat[1],
            rear_static + long + dfz_lat[1],
        ];
        for i in 0..4 {
            if p.lifted_wheels[i] || !(fz[i] > 0.0) {
                fz[i] = 0.0;
            }
        }
        aux.fz = fz;

        // Tyres: relaxed slips, forces in wheel and body axes.
        let v_d = p.low_speed_damping_speed;
        let mut fx_sum = 0.0;
        let mut fy_sum = 0.0;
        let mut mz_sum = 0.0;
        let mut fx_w = [0.0; 4];
        let mut re_w = [rw; 4];
        for i in 0..4 {
            let vxb = vx - r * self.ys[i];
            let vyb = vy + r * self.xs[i];
            let (sd, cd) = deltas[i].sin_cos();
            let vcx = vxb * cd + vyb * sd;
            let vcy = vyb * cd - vxb * sd;
            let omega = x[ix::OMEGA + i];
            let re = self.rolling_radius(fz[i], omega);
            re_w[i] = re;
            let vsx = vcx - omega * re;
            let (sk, sa) = self.relaxation_lengths(fz[i].max(1.0));
            let kap = x[ix::KAPPA + i];
            let tal = x[ix::TAN_ALPHA + i];
            // Pacejka 2012 ch. 7: sigma k' + |Vcx| k = -Vsx, sigma a' + |Vcx| a = Vcy.
            let mut dk = (-vsx - vcx.abs() * kap) / sk;
            let mut da = (vcy - vcx.abs() * tal) / sa;
            // The relaxed slips stay within +-SLIP_MAX, beyond the force peaks (kappa ~0.12,
            // alpha ~0.18 rad for the thesis tyre): a sliding tyre's carcass deflection does not
            // grow without bound. Without the limit the slip-state form stores a locked wheel's
            // kappa = -1 as a wound-up spring that, at standstill, no speed can relax.
            const SLIP_MAX: f64 = 0.3;
            if (kap >= SLIP_MAX && dk > 0.0) || (kap <= -SLIP_MAX && dk < 0.0) {
                dk = 0.0;
            }
            if (tal >= SLIP_MAX && da > 0.0) || (tal <= -SLIP_MAX && da < 0.0) {
                da = 0.0;
            }
            dx[ix::KAPPA + i] = dk;
            dx[ix::TAN_ALPHA + i] = da;
            // Low-speed carcass damping (MF-Tyre style), faded in below v_d.
            let speed = vcx.abs();
            let w = if speed < v_d {
                0.5 * (1.0 + (core::f64::consts::PI * speed / v_d).cos())
            } else {
                0.0
            };
            // Carcass damper on the deflection rate (Kelvin-Voigt): the relaxed slip's own
            // rate `dk`, `da`, which vanishes in steady state. At standstill it equals the
            // slip-velocity form `-Vsx / sigma_k`, `Vcy / sigma_a` of MF-Tyre's low-speed
            // damping.
            let td = p.low_speed_damping_time * w + p.carcass_damping_time;
            let k_eff = kap + td * dk;
            let a_eff = tal + td * da;
            aux.kappa[i] = k_eff;
            aux.alpha[i] = a_eff.atan();
            let sign = if self.mirrored[i] { -1.0 } else { 1.0 };
            let f = p.tire.eval(
                &TireInput { kappa: k_eff, tan_alpha: sign * a_eff, gamma: 0.0, fz: fz[i], vcx },
                SlipMode::Combined,
            );
            let (fxw, fyw, mzw) = (f.fx, sign * f.fy, sign * f.mz);
            fx_w[i] = fxw;
            aux.fx_wheel[i] = fxw;
            aux.fy_wheel[i] = fyw;
            let fxb = fxw * cd - fyw * sd;
            let fyb = fxw * sd + fyw * cd;
            aux.fx_body[i] = fxb;
            aux.fy_body[i] = fyb;
            fx_sum += fxb;
            fy_sum += fyb;
            mz_sum += self.xs[i] * fyb - self.ys[i] * fxb + mzw;
        }

        // Wheel spin with drive (open differential), brakes (with stiction) and rolling
        // resistance.
        let omega_rear = 0.5 * (x[ix::OMEGA + wheel::RL] + x[ix::OMEGA + wheel::RR]);
        let drive_limit = p.max_drive_torque.min(p.max_drive_power / omega_rear.abs().max(1.0));
        let drive = u.drive.clamp(0.0, drive_limit);
        aux.drive = drive;
        let brake = u.brake.clamp(0.0, p.max_brake_torque);
        let bf = p.brake_front_share;
        let brakes = [
            0.5 * bf * brake,
            0.5 * bf * brake,
            0.5 * (1.0 - bf) * brake,
            0.5 * (1.0 - bf) * brake,
        ];
        let drives = [0.0, 0.0, 0.5 * drive, 0.5 * drive];
        let speed = vx.hypot(vy);
        let fr = p.rolling_resistance * (1.0 + speed / p.rolling_resistance_speed);
        aux.drive_wheel = drives;
        for i in 0..4 {
            aux.brake_wheel[i] = -brakes[i] * brake_dir[i];
            let omega = x[ix::OMEGA + i];
            let re = re_w[i];
            let t_rr = fr * fz[i] * re * (omega * re / 0.1).tanh();
            let t_free = drives[i] - fx_w[i] * re - t_rr;
            let tb = brakes[i];
            // Coulomb friction with stiction. The friction direction is frozen over a step (a
            // sign switch inside a Runge-Kutta step would make the stages inconsistent); the
            // step then ends at zero speed if the wheel would pass through it.
            let t_net = if tb <= 0.0 {
                t_free
            } else if brake_dir[i] == 0.0 {
                // Held at zero speed until the other torques exceed the brake torque.
                if t_free.abs() <= tb {
                    0.0
                } else {
                    t_free - tb * t_free.signum()
                }
            } else {
                t_free - tb * brake_dir[i]
            };
            dx[ix::OMEGA + i] = t_net / self.iw;
        }

        // Body: the two 2 x 2 blocks of the mass matrix (module docs).
        let f_drag = 0.5 * p.air_density * p.drag_area * vx * vx.abs();
        let (ms, e) = (self.ms, self.e);
        let es = e * sphi;
        let ec = e * cphi;
        // x-yaw block: [m, ms es; ms es, iz + ms es^2] [vx'; r'] = [rx; rz]
        let mut rx = fx_sum - f_drag + m * vy * r - 2.0 * ms * r * ec * pr;
        let mut rz = mz_sum - ms * es * (-vy * r + 2.0 * r * ec * pr);
        if let Some([g_x, _, _]) = slope {
            // Gravity along the road on both masses, and its yaw moment about `O` on the
            // sprung mass at `y_s = -e sin(phi)`: `-y_s ms g_x`.
            rx += m * g_x;
            rz += ms * es * g_x;
        }
        let (a11, a12, a22) = (m, ms * es, self.iz + ms * es * es);
        let det1 = a11 * a22 - a12 * a12;
        let vx_dot = (rx * a22 - a12 * rz) / det1;
        let r_dot = (a11 * rz - a12 * rx) / det1;
        // y-roll block: [m, -ms ec; -ms ec, ix + ms e^2] [vy'; p'] = [ry; rp]
        let mut ry = fy_sum - m * vx * r - ms * es * (pr * pr + r * r);
        // Gravity's roll moment about the roll axis: `ms e (-g_z sin(phi) - g_y cos(phi))`,
        // `ms g e sin(phi)` on the level.
        let gravity_roll = match slope {
            None => ms * g * es,
            Some([_, g_y, g_z]) => ms * (-g_z * es - g_y * ec),
        };
        let rp = gravity_roll - v.roll_stiffness * phi - v.roll_damping * pr
            + ms * e * es * cphi * r * r
            + ms * ec * vx * r;
        if let Some([_, g_y, _]) = slope {
            ry += m * g_y;
        }
        let (b11, b12, b22) = (m, -ms * ec, self.ix_s + ms * e * e);
        let det2 = b11 * b22 - b12 * b12;
        let vy_dot = (ry * b22 - b12 * rp) / det2;
        let p_dot = (b11 * rp - b12 * ry) / det2;

        let (spsi, cpsi) = x[ix::PSI].sin_cos();
        dx[ix::X] = vx * cpsi - vy * spsi;
        dx[ix::Y] = vx * spsi + vy * cpsi;
        dx[ix::PSI] = r;
        dx[ix::VX] = vx_dot;
        dx[ix::VY] = vy_dot;
        dx[ix::R] = r_dot;
        dx[ix::PHI] = pr;
        dx[ix::P] = p_dot;
        let tau = p.load_transfer_lag;
        dx[ix::FX_LT] = (fx_sum - fx_lt) / tau;
        dx[ix::FYF_LT] = (aux.fy_body[0] + aux.fy_body[1] - fyf_lt) / tau;
        dx[ix::FYR_LT] = (aux.fy_body[2] + aux.fy_body[3] - fyr_lt) / tau;

        // Outputs.
        aux.ax = (fx_sum - f_drag) / m;
        aux.ay = fy_sum / m;
        let ys_d = -ec * pr;
        let ys_dd = -ec * p_dot + es * pr * pr;
        let y_s = -es;
        aux.a_sprung = [
            vx_dot - vy * r - 2.0 * r * ys_d - r_dot * y_s,
            vy_dot + vx * r + ys_dd - r * r * y_s,
            -(es * p_dot + ec * pr * pr),
        ];
        let hs = self.inertial.hs;
        let k_theta = p.pitch_stiffness - m * g * hs;
        aux.pitch = -hs * fx_lt / k_theta;
        aux.pitch_rate = -hs * dx[ix::FX_LT] / k_theta;
        (dx, aux)
    }

    /// The brake state of each wheel at the start of a step: the sign of its speed (the brake
    /// torque opposes it), or 0 when it is braked at zero speed (held by stiction) or not
    /// braked at all.
    pub fn brake_directions(&self, x: &State, u: &Controls) -> [f64; 4] {
        let mut d = [0.0; 4];
        if u.brake > 0.0 {
            for i in 0..4 {
                let w = x[ix::OMEGA + i];
                d[i] = if w > 0.0 {
                    1.0
                } else if w < 0.0 {
                    -1.0
                } else {
                    0.0
                };
            }
        }
        d
    }

    /// One classical Runge-Kutta step of length `h` with the controls held, followed by the
    /// brake-lock event: a braked wheel whose speed changed sign is stopped at zero.
    pub fn step_rk4(&self, x: &State, u: &Controls, h: f64) -> State {
        let lk = self.brake_directions(x, u);
        let add = |a: &State, k: &State, s: f64| -> State {
            let mut out = *a;
            for j in 0..ix::N {
                out[j] += s * k[j];
            }
            out
        };
        let (k1, _) = self.eval(x, u, &lk);
        let (k2, _) = self.eval(&add(x, &k1, 0.5 * h), u, &lk);
        let (k3, _) = self.eval(&add(x, &k2, 0.5 * h), u, &lk);
        let (k4, _) = self.eval(&add(x, &k3, h), u, &lk);
        let mut out = *x;
        for j in 0..ix::N {
            out[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        if u.brake > 0.0 {
            for i in 0..4 {
                // A braked wheel does not pass through zero speed: it stops and is held.
                if x[ix::OMEGA + i] * out[ix::OMEGA + i] < 0.0 {
                    out[ix::OMEGA + i] = 0.0;
                }
            }
        }
        if self.params.steering_lag <= 0.0 {
            out[ix::DELTA] =
                u.steer.clamp(-self.params.max_road_wheel_angle, self.params.max_road_wheel_angle);
        }
        out
    }

    /// Kinetic energy of the vehicle, wheel spin included [J]:
    /// `mu |v_O|^2 / 2 + ms |v_s|^2 / 2 + iz r^2 / 2 + ix p^2 / 2 + sum I_w omega^2 / 2`,
    /// with the sprung-CoG velocity `v_s = (vx - r y_s, vy + y_s', z_s')`.
    pub fn kinetic_energy(&self, x: &State) -> f64 {
        let (vx, vy, r) = (x[ix::VX], x[ix::VY], x[ix::R]);
        let (phi, pr) = (x[ix::PHI], x[ix::P]);
        let (sphi, cphi) = phi.sin_cos();
        let y_s = -self.e * sphi;
        let ys_d = -self.e * cphi * pr;
        let zs_d = -self.e * sphi * pr;
        let mu = self.m - self.ms;
        let vs2 = (vx - r * y_s).powi(2) + (vy + ys_d).powi(2) + zs_d * zs_d;
        let mut ke = 0.5 * mu * (vx * vx + vy * vy)
            + 0.5 * self.ms * vs2
            + 0.5 * self.iz * r * r
            + 0.5 * self.ix_s * pr * pr;
        for i in 0..4 {
            ke += 0.5 * self.iw * x[ix::OMEGA + i].powi(2);
        }
        ke
    }

    /// Elastic energy stored in the tyre carcasses by the relaxed slips [J]:
    /// `sum C_x u^2 / 2 + C_y v^2 / 2` with the deflections `u = sigma_k kappa'`,
    /// `v = sigma_a tan(alpha')` (exact for the linear range of the tyre). With it,
    /// `kinetic_energy + tyre_energy` cannot rise without a power source: the relaxation
    /// equations dissipate `C |Vcx| u^2 / sigma`.
    pub fn tyre_energy(&self, x: &State, fz: &[f64; 4]) -> f64 {
        let c = &self.params.tire.coeffs;
        let mut e = 0.0;
        for i in 0..4 {
            let (sk, sa) = self.relaxation_lengths(fz[i].max(1.0));
            let u = sk * x[ix::KAPPA + i];
            let v = sa * x[ix::TAN_ALPHA + i];
            e += 0.5 * (c.longitudinal_stiffness * u * u + c.lateral_stiffness * v * v);
        }
        e
    }

    /// The static roll gradient `ms e / (k_phi - ms g e)` [rad per m/s^2] (Gillespie 1992
    /// ch. 7, roll gradient with the roll axis `e` below the sprung CoG).
    pub fn static_roll_gradient(&self) -> f64 {
        let v = &self.params.vehicle;
        self.ms * self.e / (v.roll_stiffness - self.ms * v.gravity * self.e)
    }
}
