//! Vehicle data: the fixed parameters of the 4-DOF model and the estimable inertial ones.
//!
//! Defaults are the thesis van (thesis Appendix B and Table 5-1, as listed in
//! `shared/thesis/NOTES.md`). Every field is SI.

use super::state::{px, NP};
use crate::error::Error;
use crate::real::Float;
use crate::tire::SlipMode;

/// Which form of the 4-DOF equations the model uses (see [`super::four_dof`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ModelForm {
    /// The thesis' equations 4.1-4.23 with the errata of `NOTES.md` fixed: lateral and roll
    /// motion uncoupled, quasi-static lateral load transfer split by the static axle loads,
    /// the accelerometer at the total CoG.
    Thesis,
    /// dekf's form: the sprung body's roll acceleration coupled into the lateral equation,
    /// lateral load transfer per axle through the roll stiffness and damping (elastic, with
    /// [`VehicleParams::front_roll_share`]) and the roll centre in the axle plane (geometric),
    /// and the accelerometer at the sprung CoG. The default.
    #[default]
    Coupled,
}

/// The fixed (not estimated) vehicle data of the 4-DOF model.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams<T> {
    /// Wheelbase `l = b + c` [m]. Default 2.7.
    pub wheelbase: T,
    /// Front track width `tf` [m]. Default 1.54.
    pub track_front: T,
    /// Rear track width `tr` [m]. Default 1.54.
    pub track_rear: T,
    /// Wheel radius `r` [m]: the height of the axle plane (the reference of `hs`) and, with
    /// [`Self::effective_rolling_radius`] off or a tyre without the data, the radius the
    /// wheels roll at (then the measured effective rolling radius, not the unloaded one).
    /// Default 0.35.
    pub wheel_radius: T,
    /// Unsprung mass; the sprung mass is `ms = m - unsprung_mass` [kg]. Default 150.
    pub unsprung_mass: T,
    /// Total roll stiffness `k_phi` [N m/rad]. Default 58 000.
    pub roll_stiffness: T,
    /// Total roll damping `c_phi` [N m s/rad]. Default 8 000.
    pub roll_damping: T,
    /// Steering ratio: steering-wheel angle / road-wheel angle [-]. Default 21.45 (eq. 5.2).
    pub steering_ratio: T,
    /// Time constant of the steering system [s]: the road wheels follow the steering-wheel
    /// angle over the ratio through a first-order lag (the power steering's and the linkage's
    /// compliance; not in the thesis, which takes the road-wheel angle as the steering-wheel
    /// angle over the ratio at once). 0: no lag. Default 0.02, the truth simulator's figure,
    /// vehicle data like the roll stiffness. The estimator applies it to the measured angle
    /// before the model sees it ([`crate::filter::VehicleEstimator::step_driven`]). Measured
    /// on the simulator's double lane change with load 1 (3 seeds, combined slip, the roll
    /// share estimated): without it the mass ends at -4.4 %, `ix` +7.1 %, with it -3.6 %,
    /// +6.3 %; with the lag removed from the simulator instead, -2.0 % and +5.0 %
    /// (docs/diagnosis.md section 13).
    pub steering_lag: T,
    /// Gravitational acceleration `g` [m/s^2]. Default 9.81.
    pub gravity: T,
    /// Low-speed regularisation speed `v0` [m/s]: slip denominators are
    /// `(Vcx^4 + v0^4)^(1/4)` instead of `|Vcx|` (see [`super::four_dof`]). Default 1.0.
    pub low_speed: T,
    /// Fixed-point iterations of the load-transfer loop `Fz(ax, ay)` (0: kinematic guess only).
    /// Default 2 (since session 10; 1 before). Each iteration adds one evaluation of the
    /// four tyres' forces. The kinematic guess `ay = vx r` is far off in a fast lane change
    /// (the lateral velocity's own rate is as large as `ay`), and one iteration left the
    /// geometric load transfer a pass behind: against the truth simulator's double lane
    /// change with load 1 (true states and parameters, `examples/model_vs_truth.rs`), the
    /// roll acceleration's RMS error is 0.102 / 0.033 / 0.008 rad/s^2 with 1 / 2 / 3
    /// iterations (RMS 0.93), a front load's 131 / 41 / 26 N, and the estimator's mass error
    /// on that manoeuvre -3.5 / -1.0 / -1.3 % (3 seeds; docs/diagnosis.md section 14).
    pub load_transfer_iterations: u8,
    /// Pure or combined slip in the tyre. Default combined (since session 9; the thesis uses
    /// pure slip). With the roll-stiffness share estimated
    /// ([`crate::filter::VehicleSettings::roll_share`]) the trade described below is gone:
    /// on the simulator's route with load 1 (3 seeds) pure slip ends at mass -4.3 %, `ix`
    /// +10.6 %, combined slip at +0.9 %, +3.4 %, `b` -0.7 %, every bound holding
    /// (docs/diagnosis.md section 13). History, with the share fixed at 0.5: measured on the
    /// truth simulator (which uses combined slip), 4 seeds, with pitch and the input noise
    /// in the filter: after the double lane change the worst mass error is 3.2 / 1.9 / 2.4 %
    /// (unladen / load 1 / load 2) with pure slip and 4.2 / 1.7 / 1.3 % with combined slip,
    /// the worst `b` 1.0 / 1.3 / 0.3 % against 0.7 / 5.7 / 0.7 %; constant radius: mass
    /// -5.3 / -15.7 / -4.7 % against +12.6 / -7.9 / +10.7 % on average. Combined slip is the
    /// better force model at the true state (the model's `ax` on the DLC with load 1: 0.04
    /// against 0.41 m/s^2 RMS), but the estimates come out worse with it. The reason
    /// (docs/diagnosis.md): while [`Self::front_roll_share`] is wrong (0.5 here, 0.55 in the
    /// simulator), combined slip alone makes the yaw balance worse (DLC, load 1: `r'` RMS
    /// error 0.216 against 0.145 rad/s^2; with both corrected 0.045). The DLC's remaining error
    /// was then the tyres' lateral relaxation, now [`Self::lateral_relaxation`]. With it and
    /// the accelerometer bias states (20 DLC seeds), combined slip gives worst mass errors of
    /// 3.0 / 1.1 / 1.5 % against pure slip's 6.1 / 2.3 / 1.8 %, but `b` -5.2 % with load 1 and
    /// its 2-sigma bound holding in none of the runs (docs/diagnosis.md section 9): pure slip
    /// was the default until session 9.
    pub slip_mode: SlipMode,
    /// The form of the equations. Default [`ModelForm::Coupled`].
    pub form: ModelForm,
    /// Front axle's share of the roll stiffness and damping [-] (coupled form). Default 0.5.
    /// Vehicle data (the anti-roll bars) that a user may know only roughly: through the
    /// tyres' load sensitivity it sets the yaw balance (docs/diagnosis.md: 0.5 against the
    /// truth's 0.55 biases the yaw acceleration by about 0.07 rad/s^2 with a 1500 kg load).
    /// The estimator starts from it and estimates it ([`crate::filter::RollShare`]).
    pub front_roll_share: T,
    /// Aerodynamic drag area `Cd A` [m^2], drag `0.5 rho Cd A vx |vx|` on the body (coupled
    /// form; the thesis model has none). Default 1.0 (a van: `Cd` ~0.35, `A` ~2.9 m^2).
    pub drag_area: T,
    /// Air density `rho` [kg/m^3]. Default 1.2.
    pub air_density: T,
    /// Pitch stiffness of the suspension about the axle plane `k_theta` [N m/rad] (coupled
    /// form): the body pitches quasi-statically under the longitudinal tyre forces, and the
    /// accelerometer's `ax` reads the gravity component of that pitch. Default 350 000 (a pitch
    /// gradient of 0.15 deg per m/s^2 for the unladen van: `2 k_w (b^2 + c^2)` with the wheel
    /// rate `k_w = 2 k_phi / t^2` that the roll stiffness implies). Infinity: no pitch.
    pub pitch_stiffness: T,
    /// Ackermann fraction of the steering linkage [-] (coupled form): 1 full Ackermann (the
    /// front wheels steer about a common centre on the rear-axle line), 0 parallel steer (the
    /// thesis). Default 1. In a tight turn the difference matters: at a 25 m radius the inner
    /// wheel steers 0.0067 rad more than the outer, a third of the slip angle at 2 m/s^2.
    pub ackermann: T,
    /// Lateral tyre relaxation (coupled form): the slip angle each axle's tyres see lags the
    /// kinematic one by the relaxation length `sigma = |K_ya(Fz)| / C_y` (the states
    /// [`super::state::sx::SLIP_FRONT`], [`super::state::sx::SLIP_REAR`]; module docs of
    /// [`super::four_dof`]). Needs the `.tir`'s `LATERAL_STIFFNESS` `C_y`: without it (0) the
    /// relaxation is off whatever this says. Off, the two states are constant and unused.
    /// Default on: on the truth simulator (first-order relaxation per wheel) it halves the
    /// model's error at the true states on the double lane change with load 1 (RMS error of
    /// the roll acceleration 0.21 -> 0.10 rad/s^2, of `vy'` 0.26 -> 0.13 m/s^2, with combined
    /// slip and the simulator's roll share), and with the accelerometer bias states it is
    /// the default estimator's configuration (measurements at
    /// [`crate::filter::VehicleSettings::accel_bias`]).
    pub lateral_relaxation: bool,
    /// Longitudinal tyre relaxation (coupled form, estimator side): the longitudinal slip each
    /// wheel's tyre sees lags the kinematic one from the measured wheel speed by the relaxation
    /// length `sigma_k = |K_xk(Fz)| / C_x` ([`super::FourDof::relax_longitudinal`]). Needs the
    /// `.tir`'s `LONGITUDINAL_STIFFNESS` `C_x`: without it (0) the relaxation is off whatever
    /// this says. Default on: on the truth simulator it cuts the model's error at the true
    /// states on the route with load 1 above 5 m/s (RMS error of `ax` 0.229 -> 0.028 m/s^2, of
    /// the yaw acceleration 0.0139 -> 0.0083 rad/s^2; docs/diagnosis.md section 15).
    pub longitudinal_relaxation: bool,
    /// The wheels roll at the tyre's MF 6.2 effective rolling radius `Re(Fz, omega)` of their
    /// load and spin (coupled form; [`crate::tire::MagicFormula::effective_rolling_radius`],
    /// module docs of [`super::four_dof`], "Rolling radius") instead of [`Self::wheel_radius`].
    /// Needs the `.tir`'s `VERTICAL_STIFFNESS`: without it the wheel radius whatever this
    /// says. Default on (since session 13): the thesis tyre rolls at 0.3399 m at the unladen
    /// van's static load, 2.9 % below its unloaded 0.35 m, and the load moves it by 0.3 %
    /// per 3 kN; a rolling radius 0.5 % off raises the double lane change's NEES about
    /// fiftyfold (docs/diagnosis.md sections 18, 19).
    pub effective_rolling_radius: bool,
    /// Carcass damping time of the tyres `tau_c` [s] (with the relaxations): the carcass is a
    /// spring with a damper in parallel (Kelvin-Voigt), so a tyre's force follows its
    /// deflection `s` plus `tau_c s'`, which takes `tau_c D / sigma` of each relaxation's lag
    /// off the slip the tyre sees (module docs of [`super::four_dof`]). Default 0.003: tyre
    /// data the `.tir` format does not carry (MF-Swift's `DAMP_*` are the belt modes'); the
    /// truth simulator's default, set from the in-plane wheel-tyre mode's damping
    /// (`sim::PlantParams::carcass_damping_time`). 0: none.
    pub carcass_damping_time: T,
    /// Spin inertia of one wheel `I_w` about its axle [kg m^2]: tyre, rim, hub, brake disc and
    /// half shaft. Used only with the drive-torque input (module docs of [`super::four_dof`],
    /// "Drive torque"), where the four wheels' spin adds `4 I_w / r^2` to the mass that the
    /// torques accelerate. Default 1.136 (the thesis tyre's `IYY` 0.736 plus 0.4 for the rest).
    pub wheel_inertia: T,
    /// Rolling-resistance coefficient at zero speed `f_r0` [-] (drive-torque input only):
    /// rolling resistance `f_r Fz` on each wheel with `f_r = f_r0 (1 + |vx| / v_r)` (Gillespie
    /// 1992 ch. 4, the `f_r = 0.01 (1 + V / 100 mph)` law). Default 0.010 (car tyres on
    /// asphalt, Gillespie 1992 ch. 4).
    pub rolling_resistance: T,
    /// Speed `v_r` at which rolling resistance has doubled [m/s]. Default 44.7 (100 mph).
    pub rolling_resistance_speed: T,
    /// Where the IMU sits on the sprung body, `[x, y, z]` [m]: `x` forward of the front axle
    /// (negative: behind it), `y` left of the centre line, `z` above the axle plane (vehicle
    /// axes of ISO 8855, fixed to the body; the same reference as `b` and `hs`). `None` (the
    /// default): at the sprung CoG wherever the load puts it, as the thesis assumes. A real
    /// IMU is bolted to the body, and a load moves the CoG away from it (load 1 of Table 5-1
    /// moves it 0.08 m back and 0.24 m up): its accelerometers then also read the body's
    /// rotation about the CoG (module docs of [`super::four_dof`], "IMU position").
    pub imu_position: Option<[T; 3]>,
}

/// The largest IMU coordinate [`VehicleParams::validate`] accepts [m]: any van fits inside,
/// and a position given in millimetres does not.
pub const MAX_IMU_OFFSET: f64 = 10.0;

impl<T: Float> Default for VehicleParams<T> {
    fn default() -> Self {
        Self {
            wheelbase: T::of(2.7),
            track_front: T::of(1.54),
            track_rear: T::of(1.54),
            wheel_radius: T::of(0.35),
            unsprung_mass: T::of(150.0),
            roll_stiffness: T::of(58_000.0),
            roll_damping: T::of(8_000.0),
            steering_ratio: T::of(21.45),
            steering_lag: T::of(0.02),
            gravity: T::of(9.81),
            low_speed: T::of(1.0),
            load_transfer_iterations: 2,
            slip_mode: SlipMode::Combined,
            form: ModelForm::Coupled,
            front_roll_share: T::of(0.5),
            drag_area: T::of(1.0),
            air_density: T::of(1.2),
            pitch_stiffness: T::of(350_000.0),
            ackermann: T::ONE,
            lateral_relaxation: true,
            longitudinal_relaxation: true,
            effective_rolling_radius: true,
            carcass_damping_time: T::of(0.003),
            wheel_inertia: T::of(1.136),
            rolling_resistance: T::of(0.010),
            rolling_resistance_speed: T::of(44.7),
            imu_position: None,
        }
    }
}

fn positive(name: &'static str, v: f64) -> Result<(), Error> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name, value: v, rule: "finite and > 0" })
    }
}

impl<T: Float> VehicleParams<T> {
    /// Checks every field for physical sense.
    pub fn validate(&self) -> Result<(), Error> {
        positive("wheelbase", self.wheelbase.as_f64())?;
        positive("track_front", self.track_front.as_f64())?;
        positive("track_rear", self.track_rear.as_f64())?;
        positive("wheel_radius", self.wheel_radius.as_f64())?;
        positive("roll_stiffness", self.roll_stiffness.as_f64())?;
        positive("steering_ratio", self.steering_ratio.as_f64())?;
        positive("gravity", self.gravity.as_f64())?;
        positive("low_speed", self.low_speed.as_f64())?;
        positive("rolling_resistance_speed", self.rolling_resistance_speed.as_f64())?;
        let mu = self.unsprung_mass.as_f64();
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "unsprung_mass",
                value: mu,
                rule: "finite and >= 0",
            });
        }
        for (name, v) in [
            ("front_roll_share", self.front_roll_share.as_f64()),
            ("ackermann", self.ackermann.as_f64()),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::InvalidParameter { name, value: v, rule: "in [0, 1]" });
            }
        }
        for (name, v) in [
            ("drag_area", self.drag_area.as_f64()),
            ("air_density", self.air_density.as_f64()),
            ("wheel_inertia", self.wheel_inertia.as_f64()),
            ("rolling_resistance", self.rolling_resistance.as_f64()),
            ("steering_lag", self.steering_lag.as_f64()),
            ("carcass_damping_time", self.carcass_damping_time.as_f64()),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidParameter { name, value: v, rule: "finite and >= 0" });
            }
        }
        let kt = self.pitch_stiffness.as_f64();
        if kt.is_nan() || kt <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "pitch_stiffness",
                value: kt,
                rule: "> 0 (infinity: no pitch)",
            });
        }
        let cd = self.roll_damping.as_f64();
        if !(cd.is_finite() && cd >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "roll_damping",
                value: cd,
                rule: "finite and >= 0",
            });
        }
        if let Some(pos) = &self.imu_position {
            for (name, v) in
                ["imu_position.x", "imu_position.y", "imu_position.z"].into_iter().zip(pos)
            {
                let v = v.as_f64();
                if !(v.is_finite() && v.abs() <= MAX_IMU_OFFSET) {
                    return Err(Error::InvalidParameter {
                        name,
                        value: v,
                        rule: "finite and |v| <= MAX_IMU_OFFSET (10 m: metres, not millimetres)",
                    });
                }
            }
        }
        Ok(())
    }

    /// The same data in another scalar type.
    pub fn cast<U: Float>(&self) -> VehicleParams<U> {
        VehicleParams {
            wheelbase: U::of(self.wheelbase.as_f64()),
            track_front: U::of(self.track_front.as_f64()),
            track_rear: U::of(self.track_rear.as_f64()),
            wheel_radius: U::of(self.wheel_radius.as_f64()),
            unsprung_mass: U::of(self.unsprung_mass.as_f64()),
            roll_stiffness: U::of(self.roll_stiffness.as_f64()),
            roll_damping: U::of(self.roll_damping.as_f64()),
            steering_ratio: U::of(self.steering_ratio.as_f64()),
            steering_lag: U::of(self.steering_lag.as_f64()),
            gravity: U::of(self.gravity.as_f64()),
            low_speed: U::of(self.low_speed.as_f64()),
            load_transfer_iterations: self.load_transfer_iterations,
            slip_mode: self.slip_mode,
            form: self.form,
            front_roll_share: U::of(self.front_roll_share.as_f64()),
            pitch_stiffness: U::of(self.pitch_stiffness.as_f64()),
            ackermann: U::of(self.ackermann.as_f64()),
            drag_area: U::of(self.drag_area.as_f64()),
            air_density: U::of(self.air_density.as_f64()),
            lateral_relaxation: self.lateral_relaxation,
            longitudinal_relaxation: self.longitudinal_relaxation,
            effective_rolling_radius: self.effective_rolling_radius,
            carcass_damping_time: U::of(self.carcass_damping_time.as_f64()),
            wheel_inertia: U::of(self.wheel_inertia.as_f64()),
            rolling_resistance: U::of(self.rolling_resistance.as_f64()),
            rolling_resistance_speed: U::of(self.rolling_resistance_speed.as_f64()),
            imu_position: self.imu_position.map(|p| p.map(|v| U::of(v.as_f64()))),
        }
    }
}

/// The estimable inertial parameters (thesis Table 4-1), SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial<T> {
    /// Total mass `m` [kg].
    pub mass: T,
    /// Distance from the front axle to the CoG `b` [m]; `c = l - b`.
    pub b: T,
    /// CoG height above the axle plane `hs` [m]; the CoG is `h = hs + r` above the ground.
    pub hs: T,
    /// Yaw moment of inertia about the CoG `iz` [kg m^2].
    pub iz: T,
    /// Roll moment of inertia about the CoG `ix` [kg m^2].
    pub ix: T,
}

crate::real::impl_cast!(Inertial {
    floats: [mass, b, hs, iz, ix],
    arrays: [],
    copied: [],
    nested: [],
    optional: [],
});

impl<T: Float> Inertial<T> {
    /// The thesis' unladen van (Table 5-1).
    pub fn unladen() -> Self {
        Self {
            mass: T::of(2200.0),
            b: T::of(1.30),
            hs: T::of(0.41),
            iz: T::of(3000.0),
            ix: T::of(950.0),
        }
    }

    /// As a parameter vector, in the order of [`px`].
    pub fn to_array(&self) -> [T; NP] {
        let mut p = [T::ZERO; NP];
        p[px::MASS] = self.mass;
        p[px::B] = self.b;
        p[px::HS] = self.hs;
        p[px::IZ] = self.iz;
        p[px::IX] = self.ix;
        p
    }

    /// From a parameter vector in the order of [`px`].
    pub fn from_array(p: &[T; NP]) -> Self {
        Self { mass: p[px::MASS], b: p[px::B], hs: p[px::HS], iz: p[px::IZ], ix: p[px::IX] }
    }

    /// Checks physical sense against the fixed data: `m > unsprung mass`, `0 < b < l`,
    /// `hs > 0`, `iz > 0`, `ix > 0`, all finite.
    pub fn validate(&self, vehicle: &VehicleParams<T>) -> Result<(), Error> {
        let m = self.mass.as_f64();
        let mu = vehicle.unsprung_mass.as_f64();
        if !(m.is_finite() && m > mu) {
            return Err(Error::InvalidParameter {
                name: "mass",
                value: m,
                rule: "finite and greater than the unsprung mass",
            });
        }
        let b = self.b.as_f64();
        let l = vehicle.wheelbase.as_f64();
        if !(b.is_finite() && b > 0.0 && b < l) {
            return Err(Error::InvalidParameter {
                name: "b",
                value: b,
                rule: "inside the wheelbase (0 < b < l)",
            });
        }
        positive("hs", self.hs.as_f64())?;
        positive("iz", self.iz.as_f64())?;
        positive("ix", self.ix.as_f64())
    }
}
