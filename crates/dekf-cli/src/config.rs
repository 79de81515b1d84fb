//! The vehicle configuration file (TOML, SI units): parsing, checking, and the commented
//! default that `dekf config` prints.
//!
//! A user file must give every key of `[vehicle]` and `[vehicle.empty]`; the other sections
//! are optional. Unknown keys are errors (a misspelt or unit-suffixed key such as
//! `wheelbase_mm` is caught), and every value is checked against a plausible SI range, so a
//! value given in the wrong unit (a wheelbase of 2700, in mm) is refused with a hint.

use crate::log::read::{Latency, REORDER_WINDOW_NS};
use anyhow::{bail, Context, Result};
use dekf_core::filter::{
    AccelBias, Coupling, DriveTorque, RollShare, RollingRadius, StepLinearization, TorqueGain,
    VehicleSettings,
};
use dekf_core::tire::{MagicFormula, SlipMode};
use dekf_core::vehicle::params::MAX_IMU_OFFSET;
use dekf_core::vehicle::state::px;
use dekf_core::vehicle::{FourDof, ImuRotation, Inertial, VehicleParams};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// Fixed vehicle data.
    pub vehicle: VehicleSection,
    /// First guess of the estimated parameters (default: the empty vehicle).
    pub initial: Option<InertialSection>,
    /// Tyre.
    pub tire: Option<TireSection>,
    /// Filter tuning.
    pub filter: Option<FilterSection>,
    /// Input topics.
    pub topics: Option<TopicsSection>,
    /// Input latencies.
    pub latency: Option<LatencySection>,
}

/// `[vehicle]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Wheelbase [m].
    pub wheelbase: f64,
    /// Front track [m].
    pub track_front: f64,
    /// Rear track [m].
    pub track_rear: f64,
    /// Wheel radius [m].
    pub wheel_radius: f64,
    /// Unsprung mass [kg].
    pub unsprung_mass: f64,
    /// Roll stiffness [N m/rad].
    pub roll_stiffness: f64,
    /// Roll damping [N m s/rad].
    pub roll_damping: f64,
    /// Steering ratio [-].
    pub steering_ratio: f64,
    /// Pitch stiffness about the axle plane [N m/rad] (optional; default: the core's,
    /// 350 000; `inf`: no pitch). The accelerometer's `ax` reads the gravity component of
    /// the pitch the longitudinal forces cause.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_stiffness: Option<f64>,
    /// Front axle's share of the roll stiffness and roll damping [-] (optional; default: the
    /// core's, 0.5). It splits the lateral load transfer between the axles, which through the
    /// tyres' load sensitivity sets the balance of front and rear side force (docs/diagnosis.md:
    /// 0.5 against 0.55 moves the yaw acceleration by 0.07 rad/s^2 with a 1500 kg load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_roll_share: Option<f64>,
    /// Spin inertia of one wheel [kg m^2] (optional; default: the core's, 1.136): used with
    /// the wheel torques ([`VehicleParams::wheel_inertia`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_inertia: Option<f64>,
    /// Rolling-resistance coefficient at zero speed [-] (optional; default: the core's,
    /// 0.010): used with the wheel torques ([`VehicleParams::rolling_resistance`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_resistance: Option<f64>,
    /// Time constant of the steering system [s] (optional; default: the core's, 0.02; 0: no
    /// lag): the road wheels follow the steering-wheel angle over the ratio through a
    /// first-order lag ([`VehicleParams::steering_lag`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_lag: Option<f64>,
    /// Fixed-point iterations of the load-transfer loop (optional; default: the core's, 2;
    /// an integer from 0 to [`LOAD_TRANSFER_ITERATIONS_MAX`]): more give more accurate tyre
    /// loads in fast transients, each costs one more evaluation of the four tyres' forces
    /// ([`VehicleParams::load_transfer_iterations`]).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "load_transfer_iterations_integer"
    )]
    pub load_transfer_iterations: Option<i64>,
    /// Where the IMU is bolted to the body, `[x, y, z]` [m]: forward of the front axle
    /// (negative: behind), left of the centre line, above the axle plane (optional; default:
    /// at the CoG, wherever the load puts it; [`VehicleParams::imu_position`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_position: Option<[f64; 3]>,
    /// How the IMU's axes are turned on the body, `[roll, pitch, yaw]` [rad] (optional;
    /// default: the body's axes; [`ImuRotation`]): the replay takes each IMU sample into the
    /// body's axes with it ([`crate::boundary::imu_measurement`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_rotation: Option<[f64; 3]>,
    /// The empty vehicle.
    pub empty: InertialSection,
}

/// The largest `[vehicle] load_transfer_iterations` accepted.
pub const LOAD_TRANSFER_ITERATIONS_MAX: u8 = 8;

/// `[vehicle] load_transfer_iterations` as read: an integer, anything else (`1.5`, `"2"`) an
/// error naming the key. The range is checked in [`ConfigFile::build`].
fn load_transfer_iterations_integer<'de, D>(d: D) -> std::result::Result<Option<i64>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    match toml::Value::deserialize(d)? {
        toml::Value::Integer(n) => Ok(Some(n)),
        other => Err(serde::de::Error::custom(format!(
            "[vehicle] load_transfer_iterations = {other}: must be an integer from 0 to \
             {LOAD_TRANSFER_ITERATIONS_MAX}"
        ))),
    }
}

/// Mass, CoG and inertias.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InertialSection {
    /// Mass [kg].
    pub mass: f64,
    /// CoG behind the front axle [m].
    pub b: f64,
    /// CoG above the axle plane [m].
    pub hs: f64,
    /// Yaw inertia about the CoG [kg m^2].
    pub iz: f64,
    /// Roll inertia about the CoG [kg m^2].
    pub ix: f64,
}

/// `[tire]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TireSection {
    /// Path of a `.tir` file, relative to the configuration file.
    pub tir: Option<String>,
    /// Slip in the estimator's tyre ([`SlipMode::name`]; default: the core's).
    pub slip: Option<String>,
    /// Lateral tyre relaxation in the estimator's model
    /// ([`VehicleParams::lateral_relaxation`]; default: the core's). Needs the `.tir`'s
    /// `LATERAL_STIFFNESS`.
    pub relaxation: Option<bool>,
    /// Longitudinal tyre relaxation in the estimator
    /// ([`VehicleParams::longitudinal_relaxation`]; default: the core's). Needs the `.tir`'s
    /// `LONGITUDINAL_STIFFNESS`.
    pub longitudinal_relaxation: Option<bool>,
    /// The tyres' carcass damping time [s] ([`VehicleParams::carcass_damping_time`]; default:
    /// the core's).
    pub carcass_damping_time: Option<f64>,
    /// The wheels roll at the tyre's effective rolling radius of their load and speed
    /// ([`VehicleParams::effective_rolling_radius`]; default: the core's). Needs the `.tir`'s
    /// `VERTICAL_STIFFNESS` (and a positive `Q_RE0`); off, at `[vehicle] wheel_radius`.
    pub effective_rolling_radius: Option<bool>,
}

/// `[filter]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FilterSection {
    /// `"parallel-axis"` (default: estimate m, b, hs; derive iz, ix) or `"independent"`.
    pub coupling: Option<String>,
    /// Yaw-rate measurement standard deviation [rad/s].
    pub yaw_rate_std: Option<f64>,
    /// Lateral specific-force standard deviation [m/s^2].
    pub ay_std: Option<f64>,
    /// Roll-rate standard deviation [rad/s].
    pub roll_rate_std: Option<f64>,
    /// Longitudinal acceleration standard deviation [m/s^2].
    pub ax_std: Option<f64>,
    /// Wheel-speed sensor noise [rad/s] (0: not modelled). The filter maps it into its
    /// measurement and process noise through the model's input Jacobians.
    pub wheel_speed_std: Option<f64>,
    /// Steering-wheel angle sensor noise [rad at the steering wheel] (0: not modelled).
    pub steering_std: Option<f64>,
    /// A gap between IMU samples longer than this restarts the state filter [s].
    pub max_gap: Option<f64>,
    /// Model linearisations per step ([`StepLinearization::name`]; default: the core's).
    pub linearization: Option<String>,
    /// Prior standard deviation of each accelerometer bias [m/s^2] (0: the biases are not
    /// estimated; default: the core's [`AccelBias`]).
    pub accel_bias_std: Option<f64>,
    /// Random walk of each accelerometer bias [m/s^2 per sqrt(s)] (default: the core's).
    pub accel_bias_walk: Option<f64>,
    /// Whether the `ax` measurement uses the log's wheel torques when it has them
    /// ([`DriveTorque`]; default true).
    pub drive_torque: Option<bool>,
    /// Standard deviation of each wheel torque [N m] (default: the core's).
    pub torque_std: Option<f64>,
    /// Standard deviation of each wheel torque relative to its value [-] (default: the
    /// core's).
    pub torque_rel_std: Option<f64>,
    /// Measured `|ax|` below which the torques are not used [m/s^2] (default: the core's).
    pub torque_min_accel: Option<f64>,
    /// Whether the torque sensor's gains are parameters of the filter ([`TorqueGain`];
    /// default false, the core's).
    pub torque_gain: Option<bool>,
    /// Prior standard deviation of the drive torque's gain [-] (with `torque_gain`; default:
    /// the core's).
    pub torque_gain_std_drive: Option<f64>,
    /// Prior standard deviation of the brake torque's gain [-] (default: the core's).
    pub torque_gain_std_brake: Option<f64>,
    /// Whether the parameter filter estimates the torque gains (false: it only considers
    /// their uncertainty; default: the core's).
    pub torque_gain_estimate: Option<bool>,
    /// Whether the state filter considers the parameters' uncertainty
    /// ([`VehicleSettings::consider_params`]; default: the core's).
    pub consider_params: Option<bool>,
    /// Whether the slip forces' `ax` informs the parameters
    /// ([`VehicleSettings::slip_ax_params`]; default: the core's).
    pub slip_ax_params: Option<bool>,
    /// Whether the filter estimates the front axle's roll-stiffness share, starting from
    /// `[vehicle] front_roll_share` ([`VehicleSettings::roll_share`]; default: the core's,
    /// true).
    pub roll_share: Option<bool>,
    /// Prior standard deviation of the roll-stiffness share [-] (with `roll_share`; default:
    /// the core's, 0.05).
    pub roll_share_std: Option<f64>,
    /// Whether the filter estimates a scale on the wheels' rolling radius
    /// ([`VehicleSettings::rolling_radius`]; default: the core's, false).
    pub rolling_radius_scale: Option<bool>,
    /// Prior standard deviation of the rolling-radius scale [-] (with `rolling_radius_scale`;
    /// default: the core's, 0.02).
    pub rolling_radius_scale_std: Option<f64>,
}

/// `[topics]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TopicsSection {
    /// IMU topic.
    pub imu: Option<String>,
    /// Wheel-speed topic.
    pub wheels: Option<String>,
    /// Steering topic.
    pub steering: Option<String>,
    /// Wheel-torque topic.
    pub torques: Option<String>,
    /// Road topic (`dekf.Road`).
    pub road: Option<String>,
    /// Truth topic.
    pub truth: Option<String>,
}

/// `[latency]`: how long after its measurement each input channel's messages were logged
/// [s] (transport delays, e.g. over CAN); the replay fuses each message at its time minus
/// this. Default 0 each.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct LatencySection {
    /// The IMU's [s].
    pub imu: Option<f64>,
    /// The wheel speeds' [s].
    pub wheels: Option<f64>,
    /// The steering-wheel angle's [s].
    pub steering: Option<f64>,
    /// The wheel torques' [s].
    pub torques: Option<f64>,
}

impl LatencySection {
    /// The latencies in nanoseconds, each checked to lie in `[0, MAX_LATENCY]` (an error names
    /// the key).
    pub fn checked(&self) -> Result<Latency> {
        let seconds = |key: &str, v: Option<f64>| -> Result<u64> {
            let v = v.unwrap_or(0.0);
            check_range("latency", key, v, 0.0, MAX_LATENCY, "s")?;
            // In range: at most 0.25 s, far inside u64 nanoseconds.
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            Ok((v * 1e9).round() as u64)
        };
        Ok(Latency {
            imu: seconds("imu", self.imu)?,
            wheels: seconds("wheels", self.wheels)?,
            steering: seconds("steering", self.steering)?,
            torques: seconds("torques", self.torques)?,
        })
    }
}

/// The largest latency a configuration may give [s]: half the replay's reorder window, so a
/// shifted message still meets its neighbours in time order.
pub const MAX_LATENCY: f64 = REORDER_WINDOW_NS as f64 * 1e-9 / 2.0;

/// The checked configuration, ready for the filter.
#[derive(Clone, Debug)]
pub struct Config {
    /// The model (vehicle data and tyre).
    pub model: FourDof<f64>,
    /// The estimator settings.
    pub settings: VehicleSettings<f64>,
    /// Where the tyre came from (`built-in thesis tyre` or a path).
    pub tire_source: String,
    /// Gap that restarts the state filter [s].
    pub max_gap: f64,
    /// Topic overrides from the file.
    pub topics: TopicsSection,
    /// The inputs' latencies.
    pub latency: Latency,
    /// The IMU's mounting orientation (`[vehicle] imu_rotation`; the identity by default).
    pub imu_rotation: ImuRotation,
    /// The file as read (for the output's `dekf.config` metadata).
    pub file: ConfigFile,
}

/// Plausible SI ranges: outside them a value is refused (usually a unit mistake).
fn check_range(section: &str, key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if !v.is_finite() || v < lo || v > hi {
        bail!(
            "[{section}] {key} = {v}: must be between {lo} and {hi} {unit} (SI units; check the unit)"
        );
    }
    Ok(())
}

/// The smallest standard deviation a `[filter]` key takes (SI units): the filter squares it,
/// and below about 1e-19 the square is no longer a normal `f32`.
const MIN_STD: f64 = 1e-6;

fn check_inertial(section: &str, i: &InertialSection, wheelbase: f64) -> Result<()> {
    check_range(section, "mass", i.mass, 300.0, 40_000.0, "kg")?;
    if !(i.b > 0.0 && i.b < wheelbase) {
        bail!(
            "[{section}] b = {}: the CoG must lie inside the wheelbase (0 < b < {wheelbase} m)",
            i.b
        );
    }
    check_range(section, "hs", i.hs, 0.01, 3.0, "m")?;
    check_range(section, "iz", i.iz, 50.0, 500_000.0, "kg m^2")?;
    check_range(section, "ix", i.ix, 10.0, 200_000.0, "kg m^2")
}

impl VehicleSection {
    /// The core's fixed vehicle data of this section: the section's keys, the core's defaults
    /// for the rest (an absent `pitch_stiffness` or `front_roll_share` included). Not
    /// range-checked: see [`ConfigFile::build`].
    pub fn vehicle_params(&self) -> VehicleParams<f64> {
        let defaults = VehicleParams::<f64>::default();
        VehicleParams {
            wheelbase: self.wheelbase,
            track_front: self.track_front,
            track_rear: self.track_rear,
            wheel_radius: self.wheel_radius,
            unsprung_mass: self.unsprung_mass,
            roll_stiffness: self.roll_stiffness,
            roll_damping: self.roll_damping,
            steering_ratio: self.steering_ratio,
            pitch_stiffness: self.pitch_stiffness.unwrap_or(defaults.pitch_stiffness),
            front_roll_share: self.front_roll_share.unwrap_or(defaults.front_roll_share),
            wheel_inertia: self.wheel_inertia.unwrap_or(defaults.wheel_inertia),
            rolling_resistance: self.rolling_resistance.unwrap_or(defaults.rolling_resistance),
            steering_lag: self.steering_lag.unwrap_or(defaults.steering_lag),
            // Out of range (refused by `build`) it saturates at 0 or 255.
            load_transfer_iterations: self
                .load_transfer_iterations
                .map_or(defaults.load_transfer_iterations, |n| {
                    u8::try_from(n).unwrap_or(if n < 0 { 0 } else { u8::MAX })
                }),
            imu_position: self.imu_position,
            ..defaults
        }
    }
}

impl ConfigFile {
    /// The thesis van.
    pub fn default_van() -> Self {
        let v = VehicleParams::<f64>::default();
        let e = Inertial::<f64>::unladen();
        let sect = InertialSection { mass: e.mass, b: e.b, hs: e.hs, iz: e.iz, ix: e.ix };
        ConfigFile {
            vehicle: VehicleSection {
                wheelbase: v.wheelbase,
                track_front: v.track_front,
                track_rear: v.track_rear,
                wheel_radius: v.wheel_radius,
                unsprung_mass: v.unsprung_mass,
                roll_stiffness: v.roll_stiffness,
                roll_damping: v.roll_damping,
                steering_ratio: v.steering_ratio,
                pitch_stiffness: Some(v.pitch_stiffness),
                front_roll_share: Some(v.front_roll_share),
                wheel_inertia: Some(v.wheel_inertia),
                rolling_resistance: Some(v.rolling_resistance),
                steering_lag: Some(v.steering_lag),
                load_transfer_iterations: Some(i64::from(v.load_transfer_iterations)),
                imu_position: v.imu_position,
                imu_rotation: None,
                empty: sect,
            },
            initial: Some(sect),
            tire: None,
            filter: None,
            topics: None,
            latency: None,
        }
    }

    /// Parses TOML text; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        toml::from_str(text).with_context(|| format!("{origin}: invalid vehicle configuration"))
    }

    /// Checks ranges and builds the model and settings. `base_dir` resolves a relative `.tir`
    /// path; `tire_override` (the `--tire` flag) wins over the file's.
    pub fn build(&self, base_dir: &Path, tire_override: Option<&Path>) -> Result<Config> {
        let v = &self.vehicle;
        check_range("vehicle", "wheelbase", v.wheelbase, 1.0, 10.0, "m")?;
        check_range("vehicle", "track_front", v.track_front, 0.8, 3.5, "m")?;
        check_range("vehicle", "track_rear", v.track_rear, 0.8, 3.5, "m")?;
        check_range("vehicle", "wheel_radius", v.wheel_radius, 0.15, 1.0, "m")?;
        check_range("vehicle", "unsprung_mass", v.unsprung_mass, 0.0, 5_000.0, "kg")?;
        check_range("vehicle", "roll_stiffness", v.roll_stiffness, 1e3, 1e7, "N m/rad")?;
        check_range("vehicle", "roll_damping", v.roll_damping, 0.0, 1e6, "N m s/rad")?;
        check_range("vehicle", "steering_ratio", v.steering_ratio, 1.0, 50.0, "")?;
        if let Some(k) = v.pitch_stiffness {
            if k != f64::INFINITY {
                check_range("vehicle", "pitch_stiffness", k, 1e4, 1e8, "N m/rad (or inf)")?;
            }
        }
        if let Some(s) = v.front_roll_share {
            check_range("vehicle", "front_roll_share", s, 0.0, 1.0, "")?;
        }
        if let Some(i) = v.wheel_inertia {
            check_range("vehicle", "wheel_inertia", i, 0.0, 100.0, "kg m^2")?;
        }
        if let Some(f) = v.rolling_resistance {
            check_range("vehicle", "rolling_resistance", f, 0.0, 0.1, "")?;
        }
        if let Some(t) = v.steering_lag {
            check_range("vehicle", "steering_lag", t, 0.0, 0.5, "s")?;
        }
        if let Some(n) = v.load_transfer_iterations {
            let max = LOAD_TRANSFER_ITERATIONS_MAX;
            if !(0..=i64::from(max)).contains(&n) {
                bail!(
                    "[vehicle] load_transfer_iterations = {n}: must be an integer from 0 to {max}"
                );
            }
        }
        if let Some(pos) = v.imu_position {
            let max = MAX_IMU_OFFSET;
            for (axis, c) in ["x", "y", "z"].into_iter().zip(pos) {
                if !(c.is_finite() && c.abs() <= max) {
                    bail!(
                        "[vehicle] imu_position = {pos:?}: {axis} = {c} must be finite and within \
                         {max} m of the front axle's centre (metres, not millimetres)"
                    );
                }
            }
        }
        let imu_rotation = v.imu_rotation.map_or(ImuRotation::IDENTITY, ImuRotation::from_array);
        imu_rotation.validate().map_err(|e| {
            anyhow::anyhow!("[vehicle] imu_rotation = {:?}: {e}", imu_rotation.to_array())
        })?;
        check_inertial("vehicle.empty", &v.empty, v.wheelbase)?;
        let initial = self.initial.unwrap_or(v.empty);
        check_inertial("initial", &initial, v.wheelbase)?;
        if v.empty.mass <= v.unsprung_mass {
            bail!(
                "[vehicle.empty] mass = {} must exceed unsprung_mass = {}",
                v.empty.mass,
                v.unsprung_mass
            );
        }

        let tire_sect = self.tire.clone().unwrap_or_default();
        let (tire, tire_source): (MagicFormula<f64>, String) = match (tire_override, &tire_sect.tir)
        {
            (Some(p), _) => (read_tire(p)?, p.display().to_string()),
            (None, Some(rel)) => {
                let p = base_dir.join(rel);
                (read_tire(&p)?, p.display().to_string())
            }
            (None, None) => (dekf_core::tire::thesis_van(), "built-in thesis tyre".to_string()),
        };
        let slip_mode = match tire_sect.slip.as_deref() {
            None => VehicleParams::<f64>::default().slip_mode,
            Some(name) => named("[tire] slip", name, &SlipMode::ALL, SlipMode::name)?,
        };
        let lateral_relaxation =
            tire_sect.relaxation.unwrap_or(VehicleParams::<f64>::default().lateral_relaxation);
        if lateral_relaxation && !(tire.coeffs.lateral_stiffness > 0.0) {
            bail!(
                "[tire] relaxation = true: the tyre ({tire_source}) has no LATERAL_STIFFNESS, \
                 which sets the relaxation length; set relaxation = false or use a .tir with it"
            );
        }
        let longitudinal_relaxation = tire_sect
            .longitudinal_relaxation
            .unwrap_or(VehicleParams::<f64>::default().longitudinal_relaxation);
        if longitudinal_relaxation && !(tire.coeffs.longitudinal_stiffness > 0.0) {
            bail!(
                "[tire] longitudinal_relaxation = true: the tyre ({tire_source}) has no \
                 LONGITUDINAL_STIFFNESS, which sets the relaxation length; set \
                 longitudinal_relaxation = false or use a .tir with it"
            );
        }
        let carcass_damping_time = tire_sect
            .carcass_damping_time
            .unwrap_or(VehicleParams::<f64>::default().carcass_damping_time);
        if !(carcass_damping_time.is_finite() && carcass_damping_time >= 0.0) {
            bail!(
                "[tire] carcass_damping_time = {carcass_damping_time}: must be finite and >= 0 (s)"
            );
        }
        let effective_rolling_radius = tire_sect
            .effective_rolling_radius
            .unwrap_or(VehicleParams::<f64>::default().effective_rolling_radius);
        if effective_rolling_radius && !tire.has_effective_rolling_radius() {
            bail!(
                "[tire] effective_rolling_radius = true: the tyre ({tire_source}) has no \
                 effective rolling radius (VERTICAL_STIFFNESS and Q_RE0 > 0 needed); set \
                 effective_rolling_radius = false and wheel_radius to the measured rolling radius"
            );
        }
        let vehicle = VehicleParams {
            slip_mode,
            lateral_relaxation,
            longitudinal_relaxation,
            carcass_damping_time,
            effective_rolling_radius,
            ..v.vehicle_params()
        };
        vehicle.validate().map_err(|e| anyhow::anyhow!("[vehicle] {e}"))?;
        let to_inertial =
            |i: &InertialSection| Inertial { mass: i.mass, b: i.b, hs: i.hs, iz: i.iz, ix: i.ix };
        let mut settings = VehicleSettings::new(v.wheelbase, to_inertial(&v.empty));
        settings.initial = to_inertial(&initial);
        let f = self.filter.clone().unwrap_or_default();
        settings.coupling = match f.coupling.as_deref() {
            None | Some("parallel-axis") => Coupling::ParallelAxis,
            Some("independent") => Coupling::Independent,
            Some(other) => {
                bail!("[filter] coupling = {other:?}: must be \"parallel-axis\" or \"independent\"")
            }
        };
        if let Some(name) = f.linearization.as_deref() {
            settings.linearization = named(
                "[filter] linearization",
                name,
                &StepLinearization::ALL,
                StepLinearization::name,
            )?;
        }
        let std_or = |name: &str, v: Option<f64>, default: f64, hi: f64| -> Result<f64> {
            match v {
                None => Ok(default),
                Some(x) => {
                    // Squared in the filter: a smaller one would underflow (f32 too).
                    if !(x >= MIN_STD && x <= hi) {
                        bail!(
                            "[filter] {name} = {x:?}: must be >= {MIN_STD:?} and <= {hi} (SI units)"
                        );
                    }
                    Ok(x)
                }
            }
        };
        settings.noise.yaw_rate =
            std_or("yaw_rate_std", f.yaw_rate_std, settings.noise.yaw_rate, 1.0)?;
        settings.noise.ay = std_or("ay_std", f.ay_std, settings.noise.ay, 10.0)?;
        settings.noise.roll_rate =
            std_or("roll_rate_std", f.roll_rate_std, settings.noise.roll_rate, 1.0)?;
        settings.noise.ax = std_or("ax_std", f.ax_std, settings.noise.ax, 10.0)?;
        let zero_or_std = |name: &str, v: Option<f64>, default: f64, hi: f64| -> Result<f64> {
            match v {
                Some(0.0) => Ok(0.0),
                _ => std_or(name, v, default, hi),
            }
        };
        settings.noise.wheel_speed =
            zero_or_std("wheel_speed_std", f.wheel_speed_std, settings.noise.wheel_speed, 10.0)?;
        settings.noise.steering_wheel =
            zero_or_std("steering_std", f.steering_std, settings.noise.steering_wheel, 0.5)?;
        let bias = settings.accel_bias.unwrap_or_default();
        let std0 = zero_or_std("accel_bias_std", f.accel_bias_std, bias.std0, 1.0)?;
        let walk = zero_or_std("accel_bias_walk", f.accel_bias_walk, bias.walk, 0.1)?;
        settings.accel_bias = (std0 > 0.0).then_some(AccelBias { std0, walk });
        if let Some(c) = f.consider_params {
            settings.consider_params = c;
        }
        if let Some(c) = f.slip_ax_params {
            settings.slip_ax_params = c;
        }
        let share = RollShare::default();
        // Checked even when off, so that a bad value is never silently kept.
        let share_std = std_or("roll_share_std", f.roll_share_std, share.std0, 0.5)?;
        settings.roll_share = f
            .roll_share
            .unwrap_or(settings.roll_share.is_some())
            .then_some(RollShare { std0: share_std, ..share });
        if let Some(r) = &settings.roll_share {
            if !(vehicle.front_roll_share >= r.min && vehicle.front_roll_share <= r.max) {
                bail!(
                    "[vehicle] front_roll_share = {}: with [filter] roll_share = true it must lie \
                     within the estimate's bounds [{}, {}]",
                    vehicle.front_roll_share,
                    r.min,
                    r.max
                );
            }
        }
        let radius = RollingRadius::default();
        // Checked even when off, so that a bad value is never silently kept.
        let radius_std =
            std_or("rolling_radius_scale_std", f.rolling_radius_scale_std, radius.std0, 0.05)?;
        settings.rolling_radius = f
            .rolling_radius_scale
            .unwrap_or(settings.rolling_radius.is_some())
            .then_some(RollingRadius { std0: radius_std, ..radius });
        let torque = DriveTorque::default();
        settings.drive_torque = if f.drive_torque.unwrap_or(true) {
            Some(DriveTorque {
                std: zero_or_std("torque_std", f.torque_std, torque.std, 1e4)?,
                rel_std: zero_or_std("torque_rel_std", f.torque_rel_std, torque.rel_std, 1.0)?,
                min_accel: zero_or_std(
                    "torque_min_accel",
                    f.torque_min_accel,
                    torque.min_accel,
                    20.0,
                )?,
                gain: {
                    let g = TorqueGain::default();
                    // Checked even when off, so that a bad value is never silently kept.
                    let drive_std =
                        std_or("torque_gain_std_drive", f.torque_gain_std_drive, g.drive_std, 0.5)?;
                    let brake_std =
                        std_or("torque_gain_std_brake", f.torque_gain_std_brake, g.brake_std, 0.5)?;
                    let estimate = f.torque_gain_estimate.unwrap_or(g.estimate);
                    f.torque_gain.unwrap_or(torque.gain.is_some()).then_some(TorqueGain {
                        drive_std,
                        brake_std,
                        estimate,
                    })
                },
                ..torque
            })
        } else {
            None
        };
        let max_gap = std_or("max_gap", f.max_gap, 0.5, 60.0)?;
        let latency = self.latency.unwrap_or_default().checked()?;
        // The first guess inside the filter's own bounds (`VehicleSettings::p_min`, `p_max`,
        // set from the empty vehicle and the wheelbase), named here rather than when the
        // filter starts at the log's first IMU sample.
        let guess = settings.initial.to_array();
        for (k, name) in px::NAMES.iter().enumerate() {
            let (v, lo, hi) = (guess[k], settings.p_min[k], settings.p_max[k]);
            if !(lo..=hi).contains(&v) {
                bail!(
                    "[initial] {name} = {v:?}: outside the filter's bounds {lo} to {hi} (SI units; \
                     from [vehicle.empty] and the wheelbase)"
                );
            }
        }
        Ok(Config {
            model: FourDof::new(vehicle, tire),
            settings,
            tire_source,
            max_gap,
            topics: self.topics.clone().unwrap_or_default(),
            latency,
            imu_rotation,
            file: self.clone(),
        })
    }
}

fn read_tire(path: &Path) -> Result<MagicFormula<f64>> {
    dekf_core::tire::read_tir(path).map_err(|e| anyhow::anyhow!("{e}"))
}

/// Reads and checks a configuration file, or the default when `path` is `None`.
pub fn load(path: Option<&Path>, tire_override: Option<&Path>) -> Result<Config> {
    match path {
        None => ConfigFile::default_van().build(Path::new("."), tire_override),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("{}: cannot read vehicle configuration", p.display()))?;
            let file = ConfigFile::parse(&text, &p.display().to_string())?;
            let base = p.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
            file.build(&base, tire_override).with_context(|| format!("{}", p.display()))
        }
    }
}

/// The choice of `all` whose `name_of` is `name`; the error names the key and the choices.
fn named<T: Copy>(key: &str, name: &str, all: &[T], name_of: fn(T) -> &'static str) -> Result<T> {
    match all.iter().copied().find(|c| name_of(*c) == name) {
        Some(c) => Ok(c),
        None => {
            let names: Vec<String> = all.iter().map(|c| format!("{:?}", name_of(*c))).collect();
            bail!("{key} = {name:?}: must be one of {}", names.join(", "))
        }
    }
}

/// The commented default configuration (`dekf config`).
pub fn default_toml() -> String {
    let d = ConfigFile::default_van();
    let v = &d.vehicle;
    let e = &v.empty;
    let core = VehicleParams::<f64>::default();
    let noise = dekf_core::filter::SensorNoise::<f64>::default();
    let bias = VehicleSettings::<f64>::thesis_van().accel_bias.unwrap_or_default();
    format!(
        r#"# dekf vehicle configuration. SI units throughout. Defaults: the thesis van
# (thesis Appendix B and Table 5-1). Every key of [vehicle] and [vehicle.empty] is required,
# except pitch_stiffness, front_roll_share, wheel_inertia, rolling_resistance, steering_lag and
# load_transfer_iterations.

[vehicle]
wheelbase = {wb:?}          # m, front to rear axle
track_front = {tf:?}        # m
track_rear = {tr:?}         # m
wheel_radius = {r:?}        # m, height of the axle plane; the rolling radius when [tire] effective_rolling_radius = false
unsprung_mass = {mu:?}      # kg; the sprung mass is mass - unsprung_mass
roll_stiffness = {k:?}   # N m/rad, total
roll_damping = {c:?}      # N m s/rad, total
steering_ratio = {sr:?}     # steering-wheel angle / road-wheel angle
pitch_stiffness = {kt:?} # N m/rad, about the axle plane (optional; inf: no pitch)
front_roll_share = {frs:?}   # front axle's share of roll stiffness and damping (optional; the filter's start when [filter] roll_share)
steering_lag = {sl:?}      # s, time constant of the steering system: road wheels lag the steering wheel (optional; 0: none)
load_transfer_iterations = {lti} # fixed-point iterations of the load-transfer loop (optional; more: more accurate loads in fast transients, each costs one more tyre evaluation)
wheel_inertia = {iw:?}     # kg m^2, spin inertia of one wheel (optional; used with the wheel torques)
rolling_resistance = {fr:?}  # rolling-resistance coefficient at zero speed, doubling at 44.7 m/s (optional; used with the wheel torques)
# imu_position = [-0.9, 0.0, 0.1] # m, where the IMU is bolted to the body: forward of the front axle (negative: behind), left of the centre line, above the axle plane (optional; default: at the CoG wherever the load puts it)
# imu_rotation = [0.0, 0.0, 3.14159265] # rad, how the IMU's axes are turned on the body: [roll, pitch, yaw], yaw about z first, then pitch about the new y, then roll about the new x (optional; default: the body's axes; this example: facing backwards). A turned IMU's log needs az and pitch_rate where the turn mixes them in

[vehicle.empty]            # the empty vehicle: reference for the parallel-axis coupling
mass = {m:?}               # kg
b = {b:?}                     # m, CoG behind the front axle
hs = {hs:?}                   # m, CoG above the axle plane
iz = {iz:?}                 # kg m^2, yaw inertia about the CoG
ix = {ix:?}                  # kg m^2, roll inertia about the CoG

[initial]                  # first guess of the estimated parameters (default: the empty vehicle)
mass = {m:?}
b = {b:?}
hs = {hs:?}
iz = {iz:?}
ix = {ix:?}

[tire]
# tir = "path/to/tyre.tir" # optional, relative to this file; default: the built-in thesis tyre
slip = "{slip}"          # "combined" (default) or "pure" (the thesis)
relaxation = {relax}          # lateral tyre relaxation, length |K_ya(Fz)| / LATERAL_STIFFNESS of the .tir
longitudinal_relaxation = {lrelax} # longitudinal tyre relaxation, length |K_xk(Fz)| / LONGITUDINAL_STIFFNESS
carcass_damping_time = {cdt:?} # s, the carcass damper in the lateral relaxation (not in .tir files); 0: none
effective_rolling_radius = {rreff} # wheels roll at the .tir's MF 6.2 effective rolling radius of their load and speed (Q_RE0, Q_V1, BREFF, DREFF, FREFF, VERTICAL_STIFFNESS); false: at wheel_radius (then the measured rolling radius)

[filter]
coupling = "parallel-axis" # "parallel-axis": estimate mass, b, hs and derive iz, ix; or "independent"
yaw_rate_std = {nyr:?}       # rad/s, measurement standard deviation fused by the filter
ay_std = {nay:?}              # m/s^2
roll_rate_std = {nrr:?}      # rad/s
ax_std = {nax:?}              # m/s^2
wheel_speed_std = {ws:?}     # rad/s, wheel-speed sensor noise, carried into R and Q by the model (0: off)
steering_std = {ss:?} # rad at the steering wheel (0.1 deg quantisation / sqrt(12); 0: off)
max_gap = 0.5              # s, a longer gap between IMU samples restarts the state filter
accel_bias_std = {abs:?}      # m/s^2, prior std of each accelerometer bias (ax, ay), estimated as a random walk (0: not estimated)
accel_bias_walk = {abw:?}   # m/s^2 per sqrt(s), the biases' random walk
linearization = "{lin}"    # "shared": one model linearisation per step (its f also serves the next prediction); "separate": two (textbook EKF)
drive_torque = true        # the ax measurement from the log's wheel torques, when it has them (/wheel_torques or the wheel joints' effort)
torque_std = {tqs:?}          # N m, noise of each wheel torque
torque_rel_std = {tqr:?}      # white relative noise of each wheel torque (the constant gain error is the torque_gain_* parameters)
torque_min_accel = {tqa:?}    # m/s^2, measured |ax| below which the torques are not used (cruising, their gain error would read as mass)
torque_gain = {tg}         # the torque sensor's drive and brake gains as filter parameters: the torques then weigh g / m, and the mass's bound covers the sensor's gain error (docs/diagnosis.md sections 11-12)
torque_gain_std_drive = {tgd:?} # with torque_gain: prior std of the drive torques' gain (a constant error per run)
torque_gain_std_brake = {tgb:?} # with torque_gain: prior std of the brake torques' gain
torque_gain_estimate = {tge}  # with torque_gain: the parameter filter estimates the two gains (false: it only carries their uncertainty)
consider_params = {cons}     # the state filter counts the parameters' uncertainty in its measurement noise (Schmidt consider filter)
roll_share = {rsh}          # estimate the front axle's roll-stiffness share, from [vehicle] front_roll_share (docs/diagnosis.md section 13)
roll_share_std = {rss:?}      # with roll_share: its prior standard deviation
rolling_radius_scale = {rrs}  # estimate a scale on the tyres' rolling radius (worn or soft tyres against their .tir), learnt in cornering; costs some information when the radius is right (docs/diagnosis.md section 20)
rolling_radius_scale_std = {rrd:?} # with rolling_radius_scale: its prior standard deviation
slip_ax_params = {sax}      # the ax channel informs the parameters also when the tyres' slip forces give it (no usable torques): they see the mass only through the slip stiffness' load sensitivity (docs/diagnosis.md section 12)

[topics]                   # input topics (the --topic-* flags win)
imu = "/imu"
# wheels = "/wheel_speeds" # default: /wheel_speeds (JSON form) or /joint_states (ROS 2 form)
# steering = "/steering"   # default: /steering (JSON form) or /joint_states (ROS 2 form)
# torques = "/wheel_torques" # optional; default: /wheel_torques (JSON form) or the wheel joints' effort on /joint_states (ROS 2 form)
# road = "/road"            # optional; the road's grade, bank and bank rate (dekf.Road) from a map; absent: a level road
truth = "/truth"

# [latency]                # optional: how long after its measurement each input was logged (transport delays, e.g. CAN); each message is fused at its time minus this
# imu = 0.0                # s (default 0 each, at most {maxlat})
# wheels = 0.03            # s; the inputs of one JointState topic must share theirs
# steering = 0.03          # s
# torques = 0.03           # s
"#,
        maxlat = MAX_LATENCY,
        wb = v.wheelbase,
        tf = v.track_front,
        tr = v.track_rear,
        r = v.wheel_radius,
        mu = v.unsprung_mass,
        k = v.roll_stiffness,
        c = v.roll_damping,
        sr = v.steering_ratio,
        kt = core.pitch_stiffness,
        frs = core.front_roll_share,
        sl = core.steering_lag,
        lti = core.load_transfer_iterations,
        rsh = VehicleSettings::<f64>::thesis_van().roll_share.is_some(),
        rss = RollShare::<f64>::default().std0,
        rrs = VehicleSettings::<f64>::thesis_van().rolling_radius.is_some(),
        rrd = RollingRadius::<f64>::default().std0,
        iw = core.wheel_inertia,
        fr = core.rolling_resistance,
        tqs = DriveTorque::<f64>::default().std,
        tqr = DriveTorque::<f64>::default().rel_std,
        tqa = DriveTorque::<f64>::default().min_accel,
        tg = DriveTorque::<f64>::default().gain.is_some(),
        tgd = TorqueGain::<f64>::default().drive_std,
        tgb = TorqueGain::<f64>::default().brake_std,
        tge = TorqueGain::<f64>::default().estimate,
        cons = VehicleSettings::<f64>::thesis_van().consider_params,
        sax = VehicleSettings::<f64>::thesis_van().slip_ax_params,
        slip = core.slip_mode.name(),
        relax = core.lateral_relaxation,
        lrelax = core.longitudinal_relaxation,
        rreff = core.effective_rolling_radius,
        cdt = core.carcass_damping_time,
        nyr = noise.yaw_rate,
        nay = noise.ay,
        nrr = noise.roll_rate,
        nax = noise.ax,
        ws = noise.wheel_speed,
        ss = noise.steering_wheel,
        lin = VehicleSettings::<f64>::thesis_van().linearization.name(),
        abs = bias.std0,
        abw = bias.walk,
        m = e.mass,
        b = e.b,
        hs = e.hs,
        iz = e.iz,
        ix = e.ix,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_default_parses_back_to_the_defaults() {
        let f = ConfigFile::parse(&default_toml(), "default").unwrap();
        assert_eq!(f.vehicle, ConfigFile::default_van().vehicle);
        let c = f.build(Path::new("."), None).unwrap();
        assert_eq!(c.model.vehicle.wheelbase, 2.7);
        // The printed file is the core's defaults, every field (one source of truth).
        assert_eq!(c.model.vehicle, VehicleParams::<f64>::default());
        assert_eq!(c.settings, VehicleSettings::<f64>::thesis_van());
        // A file without the optional keys gives the same.
        let bare = ConfigFile::default_van();
        let b = ConfigFile {
            vehicle: VehicleSection {
                pitch_stiffness: None,
                front_roll_share: None,
                wheel_inertia: None,
                rolling_resistance: None,
                steering_lag: None,
                load_transfer_iterations: None,
                ..bare.vehicle
            },
            ..bare
        };
        let cb = b.build(Path::new("."), None).unwrap();
        assert_eq!((cb.model.vehicle, cb.settings), (c.model.vehicle.clone(), c.settings.clone()));
        assert_eq!(c.settings.initial.mass, 2200.0);
        assert_eq!(c.max_gap, 0.5);
        assert_eq!(c.topics.imu.as_deref(), Some("/imu"));
    }

    #[test]
    fn front_roll_share_key() {
        let c = ConfigFile::parse(&with("front_roll_share = 0.5", "front_roll_share = 0.55"), "v")
            .unwrap()
            .build(Path::new("."), None)
            .unwrap();
        assert_eq!(c.model.vehicle.front_roll_share, 0.55);
        for bad in ["front_roll_share = 1.2", "front_roll_share = -0.1", "front_roll_share = nan"] {
            let e = build_err(&with("front_roll_share = 0.5", bad));
            assert!(
                e.contains("[vehicle] front_roll_share") && e.contains("between 0 and 1"),
                "{e}"
            );
        }
    }

    #[test]
    fn rolling_radius_scale_keys() {
        let build = |text: &str| ConfigFile::parse(text, "v").unwrap().build(Path::new("."), None);
        // Off by default, as in the core; the printed default names both keys.
        assert_eq!(build(&default_toml()).unwrap().settings.rolling_radius, None);
        let on = with("rolling_radius_scale = false", "rolling_radius_scale = true");
        assert_eq!(build(&on).unwrap().settings.rolling_radius, Some(RollingRadius::default()));
        let key = format!("rolling_radius_scale_std = {:?}", RollingRadius::<f64>::default().std0);
        let c = build(
            &with(&key, "rolling_radius_scale_std = 0.01")
                .replace("rolling_radius_scale = false", "rolling_radius_scale = true"),
        )
        .unwrap();
        assert_eq!(c.settings.rolling_radius.unwrap().std0, 0.01);
        // A bad prior is refused even with the scale off.
        for bad in [
            "rolling_radius_scale_std = 0.0",
            "rolling_radius_scale_std = 0.2",
            "rolling_radius_scale_std = nan",
        ] {
            let e = build_err(&with(&key, bad));
            assert!(e.contains("[filter] rolling_radius_scale_std"), "{e}");
        }
        let e = build_err(&with("rolling_radius_scale = false", "rolling_radius_scale = 1"));
        assert!(e.contains("rolling_radius_scale"), "{e}");
    }

    #[test]
    fn roll_share_and_steering_lag_keys() {
        let build = |text: &str| ConfigFile::parse(text, "v").unwrap().build(Path::new("."), None);
        let core = VehicleSettings::<f64>::thesis_van().roll_share.unwrap();
        let c = build(&default_toml()).unwrap();
        assert_eq!(c.settings.roll_share, Some(core));
        assert_eq!(c.model.vehicle.steering_lag, VehicleParams::<f64>::default().steering_lag);
        let c = build(&with("roll_share = true", "roll_share = false")).unwrap();
        assert_eq!(c.settings.roll_share, None);
        let key = format!("roll_share_std = {:?}", core.std0);
        let c = build(&with(&key, "roll_share_std = 0.1")).unwrap();
        assert_eq!(c.settings.roll_share.unwrap().std0, 0.1);
        for bad in ["roll_share_std = 0.0", "roll_share_std = 0.9", "roll_share_std = nan"] {
            let e = build_err(&with(&key, bad));
            assert!(e.contains("[filter] roll_share_std"), "{e}");
        }
        // The filter starts at the vehicle's share, which must lie within its bounds.
        let e = build_err(&with("front_roll_share = 0.5", "front_roll_share = 0.95"));
        assert!(e.contains("front_roll_share") && e.contains("roll_share"), "{e}");
        let off = with("roll_share = true", "roll_share = false");
        assert!(build(&off.replace("front_roll_share = 0.5", "front_roll_share = 0.95")).is_ok());
        let lag = format!("steering_lag = {:?}", VehicleParams::<f64>::default().steering_lag);
        assert_eq!(
            build(&with(&lag, "steering_lag = 0.0")).unwrap().model.vehicle.steering_lag,
            0.0
        );
        for bad in ["steering_lag = -0.01", "steering_lag = 2.0"] {
            let e = build_err(&with(&lag, bad));
            assert!(e.contains("[vehicle] steering_lag"), "{e}");
        }
    }

    #[test]
    fn load_transfer_iterations_key() {
        let build = |text: &str| ConfigFile::parse(text, "v").unwrap().build(Path::new("."), None);
        let default = VehicleParams::<f64>::default().load_transfer_iterations;
        let c = build(&default_toml()).unwrap();
        assert_eq!(c.model.vehicle.load_transfer_iterations, default);
        let key = format!("load_transfer_iterations = {default}");
        let absent = build(&with(&key, "")).unwrap();
        assert_eq!(absent.model.vehicle.load_transfer_iterations, default);
        for n in [0, 3, LOAD_TRANSFER_ITERATIONS_MAX] {
            let c = build(&with(&key, &format!("load_transfer_iterations = {n}"))).unwrap();
            assert_eq!(c.model.vehicle.load_transfer_iterations, n);
            assert_eq!(c.file.vehicle.load_transfer_iterations, Some(i64::from(n)));
        }
        for bad in [
            "load_transfer_iterations = -1",
            "load_transfer_iterations = 9",
            "load_transfer_iterations = 256",
            "load_transfer_iterations = 1.5",
            "load_transfer_iterations = 2.0",
            "load_transfer_iterations = \"2\"",
        ] {
            let e = build_err(&with(&key, bad));
            assert!(
                e.contains("[vehicle] load_transfer_iterations") && e.contains("from 0 to 8"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn pitch_stiffness_and_input_noise_keys() {
        let c =
            ConfigFile::parse(&with("pitch_stiffness = 350000.0", "pitch_stiffness = inf"), "v")
                .unwrap()
                .build(Path::new("."), None)
                .unwrap();
        assert_eq!(c.model.vehicle.pitch_stiffness, f64::INFINITY);
        let e = build_err(&with("pitch_stiffness = 350000.0", "pitch_stiffness = 350.0"));
        assert!(e.contains("pitch_stiffness"), "{e}");
        let c = ConfigFile::parse(&with("wheel_speed_std = 0.05", "wheel_speed_std = 0.0"), "v")
            .unwrap()
            .build(Path::new("."), None)
            .unwrap();
        assert_eq!(c.settings.noise.wheel_speed, 0.0);
        let e = build_err(&with("wheel_speed_std = 0.05", "wheel_speed_std = -1.0"));
        assert!(e.contains("wheel_speed_std"), "{e}");
    }

    fn with(replace: &str, by: &str) -> String {
        let t = default_toml();
        assert!(t.contains(replace), "{replace}");
        t.replacen(replace, by, 1)
    }

    fn build_err(text: &str) -> String {
        match ConfigFile::parse(text, "v.toml").and_then(|f| f.build(Path::new("."), None)) {
            Ok(_) => panic!("accepted"),
            Err(e) => format!("{e:#}"),
        }
    }

    /// The default with `replace` replaced by `by` in the `[initial]` section.
    fn with_initial(replace: &str, by: &str) -> String {
        let t = default_toml();
        let (head, tail) = t.split_at(t.find("[initial]").unwrap());
        assert!(tail.contains(replace), "{replace}");
        format!("{head}{}", tail.replacen(replace, by, 1))
    }

    #[test]
    fn a_first_guess_outside_the_filter_bounds_is_named() {
        // Inside the wheelbase (0 < b < 2.7 m) but outside the filter's 0.1 to 0.9 of it.
        let e = build_err(&with_initial("b = 1.3", "b = 0.2"));
        assert!(e.contains("[initial] b = 0.2: outside the filter's bounds 0.27"), "{e}");
        // A plausible mass (300 to 40000 kg), but more than 4 times the empty van's.
        let e = build_err(&with_initial("mass = 2200.0", "mass = 30000.0"));
        assert!(e.contains("[initial] mass = 30000.0: outside") && e.contains("8800"), "{e}");
        // The bounds themselves are accepted.
        let ok = with_initial("mass = 2200.0", "mass = 8800.0");
        ConfigFile::parse(&ok, "v").unwrap().build(Path::new("."), None).unwrap();
    }

    #[test]
    fn a_standard_deviation_whose_square_underflows_is_refused() {
        let e = build_err(&with("ax_std = ", "ax_std = 1e-300 #"));
        assert!(e.contains("[filter] ax_std = 1e-300: must be >= 1e-6"), "{e}");
        let ok = with("ax_std = ", "ax_std = 1e-6 #");
        ConfigFile::parse(&ok, "v").unwrap().build(Path::new("."), None).unwrap();
    }

    #[test]
    fn missing_key_is_named() {
        let e = build_err(&with("roll_damping = 8000.0", ""));
        assert!(e.contains("v.toml") && e.contains("roll_damping"), "{e}");
    }

    #[test]
    fn wrong_unit_and_impossible_values_are_refused() {
        let e = build_err(&with("wheelbase = 2.7", "wheelbase = 2700.0"));
        assert!(e.contains("wheelbase") && e.contains("check the unit"), "{e}");
        let e = build_err(&with("wheelbase = 2.7", "wheelbase_mm = 2700.0"));
        assert!(e.contains("wheelbase_mm"), "{e}");
        let e = build_err(&with("mass = 2200.0", "mass = -5.0"));
        assert!(e.contains("mass"), "{e}");
        let e = build_err(&with("b = 1.3", "b = 3.1"));
        assert!(e.contains("inside the wheelbase"), "{e}");
        let e = build_err(&with("wheelbase = 2.7", "wheelbase = \"2.7 m\""));
        assert!(e.contains("wheelbase"), "{e}");
        let e = build_err(&with("coupling = \"parallel-axis\"", "coupling = \"magic\""));
        assert!(e.contains("coupling"), "{e}");
    }

    #[test]
    fn linearization_key() {
        let default = VehicleSettings::<f64>::thesis_van().linearization.name();
        for l in StepLinearization::ALL {
            let text = with(
                &format!("linearization = \"{default}\""),
                &format!("linearization = \"{}\"", l.name()),
            );
            let c = ConfigFile::parse(&text, "v").unwrap().build(Path::new("."), None).unwrap();
            assert_eq!(c.settings.linearization, l);
        }
        let e = build_err(&with(
            &format!("linearization = \"{default}\""),
            "linearization = \"twice\"",
        ));
        assert!(e.contains("[filter] linearization") && e.contains("\"shared\""), "{e}");
    }

    #[test]
    fn relaxation_key() {
        let default = VehicleParams::<f64>::default().lateral_relaxation;
        for on in [false, true] {
            let text = with(&format!("relaxation = {default}"), &format!("relaxation = {on}"));
            let c = ConfigFile::parse(&text, "v").unwrap().build(Path::new("."), None).unwrap();
            assert_eq!(c.model.vehicle.lateral_relaxation, on);
            assert_eq!(c.model.relaxes(), on);
        }
        let e = build_err(&with(&format!("relaxation = {default}"), "relaxation = \"yes\""));
        assert!(e.contains("relaxation"), "{e}");
    }

    /// A fresh temporary directory (`dekf-<tag>-<pid>`) holding the thesis `.tir` without the
    /// line of `key`, as `name`.
    fn thesis_tir_without(key: &str, tag: &str, name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dekf-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tir = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/tires/thesis_van_205_60R15_MF62.tir"
        ))
        .unwrap();
        let stripped: String = tir
            .lines()
            .filter(|l| !l.trim_start().starts_with(key))
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(dir.join(name), stripped).unwrap();
        dir
    }

    #[test]
    fn relaxation_without_lateral_stiffness_is_an_error_naming_the_tyre() {
        let dir = thesis_tir_without("LATERAL_STIFFNESS", "relax", "no_cy.tir");
        let default = VehicleParams::<f64>::default().lateral_relaxation;
        let text = with("# tir = \"path/to/tyre.tir\"", "tir = \"no_cy.tir\"")
            .replace(&format!("relaxation = {default}"), "relaxation = true");
        let e = ConfigFile::parse(&text, "v").unwrap().build(&dir, None).unwrap_err().to_string();
        assert!(e.contains("LATERAL_STIFFNESS") && e.contains("no_cy.tir"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn carcass_damping_key() {
        let default = VehicleParams::<f64>::default().carcass_damping_time;
        let key = format!("carcass_damping_time = {default:?}");
        let c = ConfigFile::parse(&with(&key, "carcass_damping_time = 0.0"), "v").unwrap();
        assert_eq!(c.build(Path::new("."), None).unwrap().model.vehicle.carcass_damping_time, 0.0);
        for bad in ["-0.001", "nan", "inf"] {
            let e = build_err(&with(&key, &format!("carcass_damping_time = {bad}")));
            assert!(e.contains("[tire] carcass_damping_time"), "{bad}: {e}");
        }
    }

    /// A `[tire]` switch `name` (default `default`) that needs the `.tir` key `tir_key`: both
    /// values reach the model (`set` reads the switch back, `acts` whether it acts), a value of
    /// the wrong type `bad` is an error naming the switch, and on with a tyre without the key
    /// is an error naming the key and the file (`file`, in a directory tagged `tag`) while off
    /// builds. Returns the configuration built with it off.
    fn check_tyre_switch(
        (name, default, bad): (&str, bool, &str),
        (tir_key, tag, file): (&str, &str, &str),
        set: fn(&Config) -> bool,
        acts: fn(&Config) -> bool,
    ) -> Config {
        let key = format!("{name} = {default}");
        for on in [false, true] {
            let text = with(&key, &format!("{name} = {on}"));
            let c = ConfigFile::parse(&text, "v").unwrap().build(Path::new("."), None).unwrap();
            assert_eq!(set(&c), on);
            assert_eq!(acts(&c), on);
        }
        let e = build_err(&with(&key, &format!("{name} = {bad}")));
        assert!(e.contains(name), "{e}");
        let dir = thesis_tir_without(tir_key, tag, file);
        let text = with("# tir = \"path/to/tyre.tir\"", &format!("tir = \"{file}\""))
            .replace(&key, &format!("{name} = true"));
        let e = ConfigFile::parse(&text, "v").unwrap().build(&dir, None).unwrap_err().to_string();
        assert!(e.contains(tir_key) && e.contains(file), "{e}");
        let off = text.replace(&format!("{name} = true"), &format!("{name} = false"));
        let c = ConfigFile::parse(&off, "v").unwrap().build(&dir, None).unwrap();
        assert!(!acts(&c));
        std::fs::remove_dir_all(&dir).unwrap();
        c
    }

    #[test]
    fn longitudinal_relaxation_key_and_its_tyre_data() {
        let default = VehicleParams::<f64>::default().longitudinal_relaxation;
        check_tyre_switch(
            ("longitudinal_relaxation", default, "1"),
            ("LONGITUDINAL_STIFFNESS", "lrelax", "no_cx.tir"),
            |c| c.model.vehicle.longitudinal_relaxation,
            |c| c.model.relaxes_longitudinally(),
        );
    }

    #[test]
    fn effective_rolling_radius_key_and_its_tyre_data() {
        let default = VehicleParams::<f64>::default().effective_rolling_radius;
        assert!(default);
        let off = check_tyre_switch(
            ("effective_rolling_radius", default, "\"yes\""),
            ("VERTICAL_STIFFNESS", "rreff", "no_cz.tir"),
            |c| c.model.vehicle.effective_rolling_radius,
            |c| c.model.rolls_at_tyre_radius(),
        );
        assert_eq!(off.model.nominal_rolling_radius(), off.model.vehicle.wheel_radius);
    }

    #[test]
    fn wheel_torque_and_consider_keys() {
        let core = VehicleSettings::<f64>::thesis_van();
        let c = ConfigFile::parse(&default_toml(), "v").unwrap().build(Path::new("."), None);
        let c = c.unwrap();
        assert_eq!(c.settings.drive_torque, core.drive_torque);
        assert_eq!(c.settings.consider_params, core.consider_params);
        let build = |t: &str| ConfigFile::parse(t, "v").unwrap().build(Path::new("."), None);
        let off = with("drive_torque = true", "drive_torque = false");
        assert_eq!(build(&off).unwrap().settings.drive_torque, None);
        let off = with("consider_params = true", "consider_params = false");
        assert!(!build(&off).unwrap().settings.consider_params);
        assert_eq!(c.settings.slip_ax_params, core.slip_ax_params);
        let key = format!("slip_ax_params = {}", core.slip_ax_params);
        let flipped = format!("slip_ax_params = {}", !core.slip_ax_params);
        assert_eq!(
            build(&with(&key, &flipped)).unwrap().settings.slip_ax_params,
            !core.slip_ax_params
        );
        let d = core.drive_torque.unwrap();
        let key = format!("torque_rel_std = {:?}", d.rel_std);
        let t = build(&with(&key, "torque_rel_std = 0.1")).unwrap().settings.drive_torque;
        assert_eq!(t.unwrap().rel_std, 0.1);
        for bad in ["torque_rel_std = -0.1", "torque_rel_std = 2.0", "torque_rel_std = nan"] {
            let e = build_err(&with(&key, bad));
            assert!(e.contains("[filter] torque_rel_std"), "{e}");
        }
        let g = TorqueGain::<f64>::default();
        assert_eq!(d.gain, Some(g));
        let on = default_toml();
        assert_eq!(build(&on).unwrap().settings.drive_torque.unwrap().gain, Some(g));
        let off = with("torque_gain = true", "torque_gain = false");
        assert_eq!(build(&off).unwrap().settings.drive_torque.unwrap().gain, None);
        let key = format!("torque_gain_std_brake = {:?}", g.brake_std);
        // Off, the std keys are checked but do not switch the gains on.
        let t = build(&off.replace(&key, "torque_gain_std_brake = 0.08"));
        assert_eq!(t.unwrap().settings.drive_torque.unwrap().gain, None);
        let t = build(&with(&key, "torque_gain_std_brake = 0.08")).unwrap().settings.drive_torque;
        assert_eq!(t.unwrap().gain, Some(TorqueGain { brake_std: 0.08, ..g }));
        for bad in ["torque_gain_std_brake = 0.0", "torque_gain_std_brake = 0.9"] {
            let e = build_err(&with(&key, bad));
            assert!(e.contains("[filter] torque_gain_std_brake"), "{e}");
        }
        let key = format!("torque_gain_estimate = {}", g.estimate);
        let t = build(&on.replace(&key, "torque_gain_estimate = false")).unwrap();
        assert!(!t.settings.drive_torque.unwrap().gain.unwrap().estimate);
        let v = VehicleParams::<f64>::default();
        let key = format!("rolling_resistance = {:?}", v.rolling_resistance);
        let e = build_err(&with(&key, "rolling_resistance = 0.5"));
        assert!(e.contains("rolling_resistance"), "{e}");
        let key = format!("wheel_inertia = {:?}", v.wheel_inertia);
        let c = build(&with(&key, "wheel_inertia = 2.0")).unwrap();
        assert_eq!(c.model.vehicle.wheel_inertia, 2.0);
        let e = build_err(&with(&key, "wheel_inertia = -1.0"));
        assert!(e.contains("wheel_inertia"), "{e}");
    }

    #[test]
    fn accel_bias_keys() {
        let d = VehicleSettings::<f64>::thesis_van().accel_bias.unwrap();
        let c = ConfigFile::parse(&default_toml(), "v").unwrap().build(Path::new("."), None);
        assert_eq!(c.unwrap().settings.accel_bias, Some(d));
        let key = format!("accel_bias_std = {:?}", d.std0);
        let off = with(&key, "accel_bias_std = 0.0");
        let c = ConfigFile::parse(&off, "v").unwrap().build(Path::new("."), None).unwrap();
        assert_eq!(c.settings.accel_bias, None);
        let other = with(&key, "accel_bias_std = 0.05");
        let c = ConfigFile::parse(&other, "v").unwrap().build(Path::new("."), None).unwrap();
        assert_eq!(c.settings.accel_bias.unwrap().std0, 0.05);
        for bad in ["accel_bias_std = -0.1", "accel_bias_std = 5.0", "accel_bias_std = nan"] {
            let e = build_err(&with(&key, bad));
            assert!(e.contains("[filter] accel_bias_std"), "{e}");
        }
    }

    #[test]
    fn a_missing_tire_file_is_an_error_naming_it() {
        let e = build_err(&with("# tir = \"path/to/tyre.tir\"", "tir = \"nope.tir\""));
        assert!(e.contains("nope.tir"), "{e}");
    }
}
