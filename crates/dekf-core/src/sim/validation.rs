//! The validation of the estimator against the truth simulator (issue 4; the thesis'
//! chapter 6): one filter run over one simulated log, scored against the truth.
//!
//! This is the one scoring used by the validation report (`examples/validate.rs`), the CI
//! targets (`tests/validation.rs`) and the Python package (`dekf.validate`, whose figures
//! script writes its tables from it), so their numbers agree by construction.
//!
//! Conventions:
//! - the filter starts at the speed of the first record's wheels and is stepped from the
//!   second record on (the first only sets the time); input: steering-wheel angle divided by
//!   the model's steering ratio, the four wheel speeds; measurement `[yaw_rate, ay,
//!   roll_rate, ax]` from the IMU; the measured wheel torques, which the estimator uses when
//!   [`VehicleSettings::drive_torque`] is on;
//! - "without update" freezes the parameter filter at the initial guess (the thesis'
//!   "without update");
//! - RMS errors over every stepped record, in the order of [`RMS_NAMES`] (thesis Tables 6-1 /
//!   6-2): `ax`, `ay` of the CoG without gravity, roll rate, roll, yaw rate, and the sideslip,
//!   which is undefined at standstill and compared only above [`SIDESLIP_MIN_SPEED`];
//! - NEES: `e^T Ps^-1 e` of the state filter's rigid-body states ([`NV`]: `vx, vy, r, phi,
//!   p`) against the true state, averaged over the run (5 for a consistent filter);
//! - final parameter errors in % of the truth, and whether the truth lies within the final
//!   +-2 sigma bound;
//! - the road: the estimator is told nothing of it ([`RoadKnowledge::None`], the level-road
//!   model) unless [`run_case_with`] says otherwise;
//! - precision: the estimator runs in `f64` unless [`run_case_in`] is given an `f32` one (the
//!   microcontroller's); the simulator's records are then rounded to `f32` at the filter's
//!   input, as an `f32` ECU would read them, and the scoring is done in `f64`.

use super::{LoadCase, SimRecord, SimRun};
use crate::filter::{Estimate, VehicleEstimator, VehicleReport, VehicleSettings};
use crate::vehicle::state::{sx, NP, NU, NV, NX, NY};
use crate::vehicle::{FourDof, Road};
use crate::{Error, Float};
use nalgebra::{SMatrix, SVector};

/// The state quantities compared with the truth, in the order of thesis Tables 6-1 / 6-2.
pub const RMS_NAMES: [&str; 6] = ["ax", "ay", "roll_rate", "roll", "yaw_rate", "sideslip"];

/// Speed above which the sideslip is compared [m/s].
pub const SIDESLIP_MIN_SPEED: f64 = 2.0;

/// The loading cases of thesis Table 5-1, with their report names.
pub const LOADS: [(&str, LoadCase); 3] =
    [("unladen", LoadCase::Unladen), ("load 1", LoadCase::Load1), ("load 2", LoadCase::Load2)];

/// The manoeuvres of the validation (by [`super::Maneuver::from_name`]).
pub const MANEUVERS: [&str; 3] = ["dlc", "constant-radius", "route"];

/// The rolling-radius scale ([`crate::filter::RollingRadius`]) that takes the estimator
/// `model`'s rolling radius to the simulator `plant`'s, both at the estimator tyre's nominal
/// load `FNOMIN` and standstill spin.
pub fn true_radius_scale<T: Float>(plant: &super::PlantParams, model: &FourDof<T>) -> f64 {
    plant.rolling_radius(model.tire.coeffs.fnomin.as_f64(), 0.0)
        / model.nominal_rolling_radius().as_f64()
}

/// One filter run on one simulated log, scored.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// Final parameter errors [%] `[m, b, hs, iz, ix]`.
    pub param_err_pct: [f64; NP],
    /// Whether the truth is inside the final +-2 sigma bound, per parameter.
    pub inside_2sigma: [bool; NP],
    /// Final standard deviations in % of the truth.
    pub param_std_pct: [f64; NP],
    /// Final errors of the estimator's torque gains `[drive, brake]` [%] against the gains
    /// that undo the run's sensor errors, `1 / (1 + e)` ([`SimRun::torque_gain_error`]).
    pub gain_err_pct: [f64; 2],
    /// Whether each of them is inside its final +-2 sigma bound.
    pub gain_inside_2sigma: [bool; 2],
    /// Final error of the front axle's roll-stiffness share against the simulator's
    /// ([`super::PlantParams::front_roll_share`]) [-] (absolute, not %).
    pub roll_share_err: f64,
    /// Whether it is inside its final +-2 sigma bound (false when the share is not estimated
    /// and differs from the simulator's).
    pub roll_share_inside_2sigma: bool,
    /// Final error of the estimator's rolling-radius scale ([`crate::filter::RollingRadius`])
    /// against the one that takes its model's rolling radius to the simulator's, both at the
    /// tyre's nominal load [%] ([`true_radius_scale`]).
    pub radius_scale_err_pct: f64,
    /// Whether it is inside its final +-2 sigma bound (false when the scale is not estimated
    /// and the radii differ).
    pub radius_scale_inside_2sigma: bool,
    /// RMS errors in the order of [`RMS_NAMES`] (SI).
    pub rms: [f64; 6],
    /// Mean NEES of the state filter over the run.
    pub nees: f64,
    /// Steps that failed (the filter unchanged, the sample skipped).
    pub failed: u64,
    /// Steps taken.
    pub steps: u64,
}

/// What the estimator is told of the road under the simulated vehicle
/// ([`VehicleEstimator::set_road`], set at each record before its step).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum RoadKnowledge {
    /// Nothing: the level-road model (the default).
    #[default]
    None,
    /// The simulator's grade, bank and bank rate at each record: a perfect map.
    Truth,
    /// A map with errors: the true bank (and its rate) times `1 + bank_scale` plus
    /// `bank_offset` [rad], the true grade plus `grade_offset` [rad]. A design drawing's
    /// superelevation against the built road's, say.
    Map {
        /// Relative error of the bank and its rate [-].
        bank_scale: f64,
        /// Constant error of the bank [rad].
        bank_offset: f64,
        /// Constant error of the grade [rad].
        grade_offset: f64,
    },
}

impl RoadKnowledge {
    /// The road the estimator is given at a record.
    pub fn road_at(&self, rec: &SimRecord) -> Road<f64> {
        let t = &rec.truth;
        let truth = Road { grade: t.road_grade, bank: t.road_bank, bank_rate: t.road_bank_rate };
        match *self {
            RoadKnowledge::None => Road::level(),
            RoadKnowledge::Truth => truth,
            RoadKnowledge::Map { bank_scale, bank_offset, grade_offset } => Road {
                grade: truth.grade + grade_offset,
                bank: truth.bank * (1.0 + bank_scale) + bank_offset,
                bank_rate: truth.bank_rate * (1.0 + bank_scale),
            },
        }
    }
}

/// What a per-step observer sees: the record, the estimate after the step and the report (of
/// an estimator in precision `T`, `f64` by default).
pub type StepObserver<'a, T = f64> = dyn FnMut(&SimRecord, &Estimate<T>, &VehicleReport<T>) + 'a;

/// Runs the estimator (`model`, `settings`) over `run` and scores it; `update = false` freezes
/// the parameters at the initial guess. `observe` is called after every successful step.
pub fn run_case(
    run: &SimRun,
    model: FourDof<f64>,
    settings: &VehicleSettings<f64>,
    update: bool,
    observe: Option<&mut StepObserver<'_>>,
) -> Result<CaseResult, Error> {
    run_case_with(run, model, settings, update, RoadKnowledge::None, observe)
}

/// [`run_case`] with the estimator told `road` of the road.
pub fn run_case_with(
    run: &SimRun,
    model: FourDof<f64>,
    settings: &VehicleSettings<f64>,
    update: bool,
    road: RoadKnowledge,
    observe: Option<&mut StepObserver<'_>>,
) -> Result<CaseResult, Error> {
    run_case_in(run, model, settings, update, road, observe)
}

/// [`run_case_with`] for an estimator in precision `T` (module docs, "precision"): `f64` is
/// [`run_case_with`] itself, `f32` the microcontroller's estimator
/// ([`FourDof::cast`], [`VehicleSettings::cast`] take an `f64` configuration there).
pub fn run_case_in<T: Float>(
    run: &SimRun,
    model: FourDof<T>,
    settings: &VehicleSettings<T>,
    update: bool,
    road: RoadKnowledge,
    mut observe: Option<&mut StepObserver<'_, T>>,
) -> Result<CaseResult, Error> {
    let c = T::of;
    let ratio = model.vehicle.steering_ratio.as_f64();
    let r = model.nominal_rolling_radius().as_f64();
    let Some(first) = run.records.first() else {
        return Err(Error::InvalidParameter {
            name: "run.records",
            value: 0.0,
            rule: "at least one record",
        });
    };
    let vx0 = first.wheel_speeds.iter().sum::<f64>() * 0.25 * r;
    let mut f = VehicleEstimator::new(model, settings, c(vx0))?;
    if !update {
        f.freeze(true);
    }
    let mut sq = [0.0f64; 6];
    let (mut n, mut n_beta, mut nees) = (0.0f64, 0.0f64, 0.0f64);
    let (mut failed, mut steps) = (0u64, 0u64);
    let mut prev_t = first.t;
    for rec in run.records.iter().skip(1) {
        let dt = rec.t - prev_t;
        prev_t = rec.t;
        let w = rec.wheel_speeds;
        let u = SVector::<T, NU>::from(
            [rec.steering_wheel_angle / ratio, w[0], w[1], w[2], w[3]].map(c),
        );
        let i = &rec.imu;
        let z = SVector::<T, NY>::from([i.yaw_rate, i.ay, i.roll_rate, i.ax].map(c));
        let torques = rec.wheel_torques.map(c);
        if road != RoadKnowledge::None {
            f.set_road(road.road_at(rec).cast())?;
        }
        let Ok(rep) = f.step_driven(c(dt), &u, &z, Some(&torques)) else {
            failed += 1;
            continue;
        };
        steps += 1;
        let e = f.estimate();
        if let Some(obs) = observe.as_mut() {
            obs(rec, &e, &rep);
        }
        let x: [f64; NX] = core::array::from_fn(|i| e.state[i].as_f64());
        let out = f.outputs(&u, Some(&torques), c(rec.imu.ax));
        let t = &rec.truth;
        let est = [
            out.ax_drive.unwrap_or(out.ax).as_f64(),
            out.ay.as_f64(),
            x[sx::ROLL_RATE],
            x[sx::ROLL],
            x[sx::YAW_RATE],
            x[sx::VY].atan2(x[sx::VX].abs()),
        ];
        let tru = [t.ax, t.ay, t.roll_rate, t.roll, t.yaw_rate, t.sideslip];
        let n_cmp = if t.vx.abs() > SIDESLIP_MIN_SPEED { 6 } else { 5 };
        for i in 0..n_cmp {
            sq[i] += (est[i] - tru[i]).powi(2);
        }
        if n_cmp == 6 {
            n_beta += 1.0;
        }
        // NEES over the rigid-body states (the truth has no axle-level relaxed slips).
        let xt = SVector::<f64, NV>::from([t.vx, t.vy, t.yaw_rate, t.roll, t.roll_rate]);
        let err = e.state.fixed_rows::<NV>(0).map(|v| v.as_f64()) - xt;
        let full: SMatrix<f64, NX, NX> = f.state_cov().map(|v| v.as_f64());
        let pcov = full.fixed_view::<NV, NV>(0, 0).into_owned();
        if let Some(inv) = pcov.try_inverse() {
            nees += (err.transpose() * inv * err)[(0, 0)];
        }
        n += 1.0;
    }
    let e = f.estimate();
    let params = e.params.map(|v| v.as_f64());
    let params_std = e.params_std.map(|v| v.as_f64());
    let truth = run.truth_params.to_array();
    let mut param_err_pct = [0.0; NP];
    let mut inside_2sigma = [false; NP];
    let mut param_std_pct = [0.0; NP];
    for i in 0..NP {
        param_err_pct[i] = 100.0 * (params[i] - truth[i]) / truth[i];
        inside_2sigma[i] = (params[i] - truth[i]).abs() <= 2.0 * params_std[i];
        param_std_pct[i] = 100.0 * params_std[i] / truth[i];
    }
    let mut gain_err_pct = [0.0; 2];
    let mut gain_inside_2sigma = [false; 2];
    for i in 0..2 {
        let want = 1.0 / (1.0 + run.torque_gain_error[i]);
        let (gain, std) = (e.torque_gain[i].as_f64(), e.torque_gain_std[i].as_f64());
        gain_err_pct[i] = 100.0 * (gain - want) / want;
        gain_inside_2sigma[i] = (gain - want).abs() <= 2.0 * std;
    }
    let rms = core::array::from_fn(|i| (sq[i] / if i == 5 { n_beta } else { n }.max(1.0)).sqrt());
    let roll_share_err = e.roll_share.as_f64() - run.config.vehicle.front_roll_share;
    let c_true = true_radius_scale(&run.config.vehicle, f.model());
    let radius_err = e.rolling_radius_scale.as_f64() - c_true;
    Ok(CaseResult {
        param_err_pct,
        inside_2sigma,
        param_std_pct,
        gain_err_pct,
        gain_inside_2sigma,
        roll_share_err,
        roll_share_inside_2sigma: roll_share_err.abs() <= 2.0 * e.roll_share_std.as_f64(),
        radius_scale_err_pct: 100.0 * radius_err / c_true,
        radius_scale_inside_2sigma: radius_err.abs() <= 2.0 * e.rolling_radius_scale_std.as_f64(),
        rms,
        nees: nees / n.max(1.0),
        failed,
        steps,
    })
}
