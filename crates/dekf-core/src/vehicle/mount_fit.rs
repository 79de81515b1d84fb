//! The IMU's mounting orientation found from a drive ([`MountFit`]; feature `std`).
//!
//! A pitch of one degree between the IMU and the body costs the mass estimate 1.4 to 2.8 %
//! (docs/diagnosis.md section 23) and is the size of a bracket's tolerance, so it cannot be
//! left to a drawing. This module measures it from what the vehicle logs anyway: the IMU's
//! six axes and the wheel speeds (`dekf calibrate-imu` runs it on a log).
//!
//! ## The idea
//! The wheels and the gyroscope give the body's acceleration in the road's plane: the
//! longitudinal `a_x = dv/dt` from the wheel speed `v` (the mean of the middle two of the
//! four, so that one wheel spinning, locked or lifted does not move it), the lateral
//! `a_y = v r` with the yaw rate `r` the gyroscope reads about the body's z. The accelerometer
//! reads the specific force in its own axes, `f = Q (a + gravity's share + ...)`, with `Q` the
//! rotation from body to IMU axes ([`super::ImuRotation::to_imu`]). Over windows of
//! [`MountFitSettings::window`] (both sides averaged over the same span, the wheel side as
//! `(v_end - v_start) / T`, so no derivative is taken of a noisy signal), each of the IMU's
//! three axes is regressed on `[1, a_x, a_y, a_x^2, a_y^2, a_x a_y, p', q']`. The
//! coefficients of `a_x` and `a_y` are the body's x and y axes seen in the IMU's (times gains
//! near 1: the wheel radius, the body's roll and pitch under load); their directions, not
//! their lengths, give `Q`, as the rotation closest to both in the weighted least-squares
//! sense (Wahba's problem, solved with the SVD: F. L. Markley, "Attitude determination using
//! vector observations and the singular value decomposition", J. Astronaut. Sci. 36(3),
//! 1988). Since `a_y`, `p'` and `q'` are read about the body's axes, the fit runs in
//! five rounds, each in the previous round's axes (the IMU's own in the first).
//!
//! What does not enter `Q`, and why that is the point:
//! - gravity's share. Where the road climbs or leans, the accelerometer reads gravity along
//!   the body's x or y exactly as it would for a pitched or rolled IMU; the constant column
//!   takes it, so a grade or a crossfall is not mistaken for a mounting angle. The pitch comes
//!   from how the z accelerometer moves with `a_x` (a pitched IMU's z reads `sin(theta) a_x`),
//!   which a grade does not make;
//! - the body's roll and pitch under load: the rolled body reads `g phi` more lateral force
//!   (a gain on `a_y`) and `-phi a_y` on z with `phi` in proportion to `a_y`: a term in
//!   `a_y^2`, which has its own column, as have the sideslip's `v_y r` on x and the dynamic
//!   pitch's share (`a_x^2`, `a_x a_y`);
//! - the IMU's place: a point off the roll or pitch axis reads their angular acceleration
//!   times its lever arm, which the body's roll and pitch accelerations `p'`, `q'` (the
//!   gyroscope's change over the window) take;
//! - the IMU's biases (the constant column);
//! - windows the model does not describe (a wheel off the ground, the roll of a hard
//!   manoeuvre with a load high up): from the second round on, a window whose residual on
//!   any axis exceeds four robust standard deviations is left out.
//!
//! Limits, measured on the truth simulator (docs/diagnosis.md section 24): the pitch needs
//! braking and accelerating, the roll cornering, the yaw either; a lone lane change or sine
//! shows no pitch, and the fit says so with a large standard deviation. The roll is measured
//! against the plane the van corners in: on a banked circle it takes the bank. The filter's
//! lateral accelerometer bias state takes a roll error of that size (a 1 degree roll costs the
//! mass 0 to 0.4 %, section 23).
//!
//! ## Uncertainty
//! The angles' standard deviations are the larger of two. The regression's own: the
//! coefficients' covariance (the residuals' covariance between the IMU's axes times
//! `(X^T X)^-1`) gives each axis direction's covariance normal to it, and Wahba's Fisher
//! information (M. D. Shuster and S. D. Oh, "Three-axis attitude determination from vector
//! observations", J. Guid. Control 4(1), 1981) maps them to the angles; an angle only the
//! prior holds (the roll of a drive that never corners) has a large one. And the
//! delete-one-block jackknife over up to [`JACKKNIFE_BLOCKS`] contiguous blocks of windows
//! (B. Efron and C. Stein, "The jackknife estimate of variance", Ann. Statist. 9(3), 1981;
//! blocks for dependent data: H. R. Kuensch, Ann. Statist. 17(3), 1989), which counts the
//! correlation of neighbouring windows and what the regressors do not model.
//!
//! Also reported, as checks: the attitude that gravity's share implies at zero acceleration
//! and at standstill, in the found axes (the road's mean grade and bank along the log, plus
//! the IMU's biases over `g`).

use super::ImuRotation;
use crate::real::{wrap_angle as wrap, Real};
use core::f64::consts::PI;
use core::fmt;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::vec::Vec;

/// Accelerometer regressors: `[1, a_x, a_y, a_x^2, a_y^2, a_x a_y, p', q']`.
const NA: usize = 8;
/// Column of `a_x` and of `a_y` in the accelerometer's regressors.
const COL_AX: usize = 1;
const COL_AY: usize = 2;
/// Blocks of the jackknife (fewer when the log has fewer windows).
pub const JACKKNIFE_BLOCKS: usize = 10;
/// Fewest windows [`MountFit::finish`] works with.
pub const MIN_WINDOWS: usize = 50;
/// Most windows kept (about 11 h at the default window); later ones are counted, not used.
pub const MAX_WINDOWS: usize = 200_000;
/// Largest specific force a sample may read [m/s^2] (100 g; automotive IMUs read +-16 g).
pub const MAX_ACCEL: f64 = 1000.0;
/// Largest angular rate [rad/s] (5700 deg/s).
pub const MAX_RATE: f64 = 100.0;
/// Largest wheel speed [rad/s] (350 m/s on a 0.35 m wheel).
pub const MAX_WHEEL_SPEED: f64 = 1000.0;
/// A window whose speed stays below this is standstill [m/s].
const STANDSTILL_SPEED: f64 = 0.1;
/// Weight of the prior (the IMU's axes are the body's) in Wahba's problem, as one vector
/// known to 0.5 rad: it only chooses the rotation about an axis the data leave free.
const PRIOR_WEIGHT: f64 = 1.0 / (0.5 * 0.5);
/// Most iterations of an SVD (nalgebra's default is no limit): a 3x3 or 8x8 converges in
/// a few dozen.
const SVD_ITERATIONS: usize = 10_000;
/// Relative singular value below which a direction of the scaled normal equations is dropped.
const RANK_TOLERANCE: f64 = 1e-9;
/// Rounds of the fit: the lateral acceleration and the body rates use the previous round's
/// axes; the outlier gate starts in the second.
const ROUNDS: usize = 5;
/// A window whose residual on an axis exceeds this many robust standard deviations (1.4826
/// median absolute deviations) is left out of the next round.
const OUTLIER_SIGMAS: f64 = 4.0;

/// What [`MountFit`] needs of the vehicle, and its window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountFitSettings {
    /// Wheel radius [m] (a scale on both accelerations: it does not change the directions).
    pub wheel_radius: f64,
    /// Averaging window [s]. Default 0.2: manoeuvres are below 2 Hz, and the wheel speeds'
    /// noise over the window's span stays a few hundredths of m/s^2.
    pub window: f64,
    /// A gap between samples longer than this starts a new window [s]. Default 0.1.
    pub max_gap: f64,
}

impl MountFitSettings {
    /// The settings for a vehicle's wheel radius, the window's defaults.
    pub fn new(wheel_radius: f64) -> Self {
        Self { wheel_radius, window: 0.2, max_gap: 0.1 }
    }

    fn validate(&self) -> Result<(), MountFitError> {
        for (name, v) in [
            ("wheel_radius", self.wheel_radius),
            ("window", self.window),
            ("max_gap", self.max_gap),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(MountFitError::InvalidSetting { name, value: v });
            }
        }
        Ok(())
    }
}

/// Why [`MountFit`] has no answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MountFitError {
    /// A setting is not finite and positive.
    InvalidSetting {
        /// Its name in [`MountFitSettings`].
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Too few complete windows.
    TooShort {
        /// Windows seen.
        windows: usize,
        /// Windows needed ([`MIN_WINDOWS`]).
        needed: usize,
    },
    /// Neither body axis shows well enough: the drive hardly accelerates or corners, or the
    /// accelerometer follows the wheels' accelerations too loosely (a lone manoeuvre of a
    /// few seconds with large roll motions).
    NoExcitation {
        /// Standard deviation of the windows' `a_x` [m/s^2].
        ax_std: f64,
        /// Standard deviation of the windows' `a_y` [m/s^2].
        ay_std: f64,
    },
}

impl fmt::Display for MountFitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MountFitError::InvalidSetting { name, value } => {
                write!(f, "invalid setting `{name}` = {value}: must be finite and > 0")
            }
            MountFitError::TooShort { windows, needed } => write!(
                f,
                "too little data: {windows} complete windows of IMU and wheel-speed samples, \
                 {needed} needed"
            ),
            MountFitError::NoExcitation { ax_std, ay_std } => write!(
                f,
                "the body's axes do not show clearly enough in this drive (the wheels' a_x \
                 varies by {ax_std:.3}, a_y by {ay_std:.3} m/s^2 rms, and the accelerometer \
                 follows them too loosely): a few minutes of ordinary driving with braking, \
                 accelerating and cornering are needed"
            ),
        }
    }
}

impl std::error::Error for MountFitError {}

/// The found mounting and its checks. Angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountEstimate {
    /// The IMU's orientation on the body (`[vehicle] imu_rotation`).
    pub rotation: ImuRotation,
    /// Standard deviations of `[roll, pitch, yaw]` [rad]: the larger of the jackknife's and
    /// the regression's own (module docs, "Uncertainty"); infinite when a block left out
    /// leaves too little to fit.
    pub std: [f64; 3],
    /// Windows used.
    pub windows: usize,
    /// Windows left out by the outlier gate.
    pub outliers: usize,
    /// Windows after [`MAX_WINDOWS`], not used.
    pub beyond_capacity: usize,
    /// The used windows' total span [s].
    pub duration: f64,
    /// Of it, at standstill [s].
    pub standstill: f64,
    /// Standard deviations of the windows' `a_x` and `a_y` [m/s^2] (how much the drive
    /// accelerated and cornered).
    pub excitation: [f64; 2],
    /// The attitude gravity's share implies at zero acceleration, in the found body axes:
    /// `[grade, bank]` (uphill, right side down positive) [rad]; the road's mean along the
    /// log plus the accelerometer's biases over `g`.
    pub zero_acceleration_attitude: [f64; 2],
    /// The same at standstill, `None` when the van never stands.
    pub standstill_attitude: Option<[f64; 2]>,
}

/// One window's means over its span (trapezoid rule).
#[derive(Clone, Copy, Debug)]
struct Window {
    /// Specific force, IMU axes.
    f: Vector3<f64>,
    /// Speed times angular rate, IMU axes: `a_y = (v w) . z` for the body's z in them.
    vw: Vector3<f64>,
    /// The change of the angular rate over the span, over the span.
    dw: Vector3<f64>,
    /// The wheels' longitudinal acceleration.
    ax: f64,
    span: f64,
    still: bool,
}

/// The running window: integrals over its span.
#[derive(Clone, Copy, Debug)]
struct Running {
    t0: f64,
    v0: f64,
    w0: Vector3<f64>,
    t: f64,
    v: f64,
    f: Vector3<f64>,
    w: Vector3<f64>,
    int_f: Vector3<f64>,
    int_vw: Vector3<f64>,
    max_speed: f64,
}

/// The mounting fit over a drive: [`Self::push`] every IMU sample with the wheel speeds of its
/// time, then [`Self::finish`]. Keeps one small record per window (about 150 bytes per
/// [`MountFitSettings::window`], 2.7 MB an hour at the default), up to [`MAX_WINDOWS`].
#[derive(Clone, Debug)]
pub struct MountFit {
    settings: MountFitSettings,
    running: Option<Running>,
    windows: Vec<Window>,
    beyond_capacity: usize,
    skipped: u64,
}

impl MountFit {
    /// An empty fit.
    pub fn new(settings: MountFitSettings) -> Result<Self, MountFitError> {
        settings.validate()?;
        Ok(Self { settings, running: None, windows: Vec::new(), beyond_capacity: 0, skipped: 0 })
    }

    /// Complete windows so far.
    pub fn windows(&self) -> usize {
        self.windows.len() + self.beyond_capacity
    }

    /// Samples not used: a value not finite or beyond any sensor's range ([`MAX_ACCEL`],
    /// [`MAX_RATE`], [`MAX_WHEEL_SPEED`]); the running window is dropped with them.
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// One IMU sample at time `t` [s] in the IMU's axes, specific force `accel` [m/s^2] and
    /// rates `rate` [rad/s] (all six axes), with the wheel speeds `wheels` (fl, fr, rl, rr
    /// [rad/s]) held at that time. A sample with a value not finite or beyond any sensor's
    /// range is skipped and ends the running window; so does a gap over [`MountFitSettings::max_gap`] or time not
    /// increasing (the window restarts at the sample).
    pub fn push(&mut self, t: f64, accel: [f64; 3], rate: [f64; 3], wheels: [f64; 4]) {
        let within = |v: &[f64], max: f64| v.iter().all(|x| x.is_finite() && Real::abs(*x) <= max);
        let usable = t.is_finite()
            && within(&accel, MAX_ACCEL)
            && within(&rate, MAX_RATE)
            && within(&wheels, MAX_WHEEL_SPEED);
        if !usable {
            self.skipped += 1;
            self.running = None;
            return;
        }
        let s = &self.settings;
        let v = s.wheel_radius * trimmed_mean(wheels);
        let f = Vector3::from(accel);
        let w = Vector3::from(rate);
        let start = Running {
            t0: t,
            v0: v,
            w0: w,
            t,
            v,
            f,
            w,
            int_f: Vector3::zeros(),
            int_vw: Vector3::zeros(),
            max_speed: v.abs(),
        };
        let Some(mut run) = self.running else {
            self.running = Some(start);
            return;
        };
        let dt = t - run.t;
        if !(dt > 0.0 && dt <= s.max_gap) {
            self.running = Some(start);
            return;
        }
        let h = 0.5 * dt;
        run.int_f += (run.f + f) * h;
        run.int_vw += (run.w * run.v + w * v) * h;
        run.max_speed = run.max_speed.max(v.abs());
        (run.t, run.v, run.f, run.w) = (t, v, f, w);
        let span = t - run.t0;
        if span >= s.window * (1.0 - 1e-9) {
            self.close(&run, span);
            // The next window starts where this one ends.
            self.running = Some(start);
        } else {
            self.running = Some(run);
        }
    }

    fn close(&mut self, run: &Running, span: f64) {
        if self.windows.len() >= MAX_WINDOWS {
            self.beyond_capacity += 1;
            return;
        }
        self.windows.push(Window {
            f: run.int_f / span,
            vw: run.int_vw / span,
            dw: (run.w - run.w0) / span,
            ax: (run.v - run.v0) / span,
            span,
            still: run.max_speed < STANDSTILL_SPEED,
        });
    }

    /// The mounting from the windows so far.
    pub fn finish(&self) -> Result<MountEstimate, MountFitError> {
        let all = &self.windows;
        if all.len() < MIN_WINDOWS {
            return Err(MountFitError::TooShort { windows: all.len(), needed: MIN_WINDOWS });
        }
        let keep = vec![true; all.len()];
        let fit = solve(all, &keep).ok_or_else(|| no_excitation(all))?;
        let angles = fit.rotation.to_array();
        // The delete-one-block jackknife over contiguous blocks.
        let k = JACKKNIFE_BLOCKS.min(all.len() / 10);
        let mut sq = [0.0_f64; 3];
        let mut all_fit = k >= 2;
        for b in 0..k {
            let (lo, hi) = (b * all.len() / k, (b + 1) * all.len() / k);
            let mut rest = keep.clone();
            rest[lo..hi].iter_mut().for_each(|x| *x = false);
            match solve(all, &rest) {
                Some(f) => {
                    let a = f.rotation.to_array();
                    for i in 0..3 {
                        let d = wrap(a[i] - angles[i]);
                        sq[i] += d * d;
                    }
                }
                None => all_fit = false,
            }
        }
        let kf = k as f64;
        // The larger of the jackknife's and the regression's own: the jackknife counts what
        // the regressors miss, the formal one an angle only the prior holds.
        let std: [f64; 3] = if all_fit {
            core::array::from_fn(|i| Real::sqrt((kf - 1.0) / kf * sq[i]).max(fit.formal[i]))
        } else {
            [f64::INFINITY; 3]
        };
        let body = |v: Vector3<f64>| Vector3::from(fit.rotation.to_body(v.into()));
        let attitude = |f: Vector3<f64>| {
            let b = body(f);
            [Real::atan2(b[0], b[2]), Real::atan2(b[1], b[2])]
        };
        let still: Vec<&Window> = all.iter().filter(|w| w.still).collect();
        let standstill_attitude = (!still.is_empty()).then(|| {
            attitude(still.iter().map(|w| w.f).sum::<Vector3<f64>>() / still.len() as f64)
        });
        let used = fit.used.iter().filter(|u| **u).count();
        Ok(MountEstimate {
            rotation: fit.rotation,
            std,
            windows: used,
            outliers: all.len() - used,
            beyond_capacity: self.beyond_capacity,
            duration: all.iter().zip(&fit.used).filter(|(_, u)| **u).map(|(w, _)| w.span).sum(),
            standstill: still.iter().map(|w| w.span).sum(),
            excitation: fit.excitation,
            zero_acceleration_attitude: attitude(fit.intercept),
            standstill_attitude,
        })
    }
}

/// The mean of the middle two of four wheel speeds: one wheel spinning, locked or lifted
/// does not move it.
fn trimmed_mean(w: [f64; 4]) -> f64 {
    let mut s = w;
    s.sort_by(f64::total_cmp);
    0.5 * (s[1] + s[2])
}

fn no_excitation(all: &[Window]) -> MountFitError {
    let std = |x: &dyn Fn(&Window) -> f64| {
        let n = all.len() as f64;
        let m = all.iter().map(x).sum::<f64>() / n;
        Real::sqrt(all.iter().map(|w| (x(w) - m) * (x(w) - m)).sum::<f64>() / n)
    };
    // The lateral acceleration as the IMU's own z axis sees it.
    MountFitError::NoExcitation { ax_std: std(&|w| w.ax), ay_std: std(&|w| w.vw[2]) }
}

/// One fit: the rotation, the specific force at zero acceleration, the windows used.
struct Fit {
    rotation: ImuRotation,
    intercept: Vector3<f64>,
    used: Vec<bool>,
    excitation: [f64; 2],
    /// Standard deviations of `[roll, pitch, yaw]` from the regression's own statistics.
    formal: [f64; 3],
}

/// A body axis seen in the IMU's axes: the unit direction `u` of its acceleration's
/// coefficients, the covariance of that direction (in the plane normal to it) and the
/// scalar weight of Wahba's problem, the inverse of its mean variance per direction.
struct SeenAxis {
    u: Vector3<f64>,
    cov: Matrix3<f64>,
    weight: f64,
}

/// The body axis of regressor `col`: its coefficients `c` over the IMU's axes, whose error
/// has covariance `pinv[col, col] cov`; the direction's error is the part normal to `c`,
/// over `|c|`. `None` when the data do not move the column.
fn seen_axis(
    b: &SMatrix<f64, NA, 3>,
    cov: &Matrix3<f64>,
    pinv: &SMatrix<f64, NA, NA>,
    col: usize,
) -> Option<SeenAxis> {
    let c = Vector3::new(b[(col, 0)], b[(col, 1)], b[(col, 2)]);
    let len2 = c.norm_squared();
    let k = pinv[(col, col)];
    if !(len2 > 0.0 && len2.is_finite() && k > 0.0 && k.is_finite()) {
        return None;
    }
    let u = c / Real::sqrt(len2);
    let normal = Matrix3::identity() - u * u.transpose();
    let dcov = normal * cov * normal * (k / len2);
    let mean_var = 0.5 * dcov.trace();
    (mean_var.is_finite() && mean_var >= 0.0).then(|| SeenAxis {
        u,
        cov: dcov,
        weight: 1.0 / mean_var.max(1e-300),
    })
}

/// The standard deviations of `[roll, pitch, yaw]` of the mounting `q^T` from the seen axes'
/// covariances (the body x and y axes' directions; the Fisher information of a small
/// rotation `d` of the body's axes, `u_k -> u_k + Q [e_k]x d`, plus the prior's) and the two
/// axes' misfit about z, mapped to the angles by their derivatives.
fn formal_std(q: &Matrix3<f64>, seen: [&Option<SeenAxis>; 2]) -> [f64; 3] {
    let mut info = Matrix3::<f64>::identity() * PRIOR_WEIGHT;
    for (k, a) in seen.iter().enumerate() {
        let Some(a) = a else { continue };
        let jac = q * Vector3::ith(k, 1.0).cross_matrix();
        // The pseudo-inverse of a covariance whose null direction is u.
        let c = a.cov.trace().max(1e-300);
        let Some(inv) = (a.cov + a.u * a.u.transpose() * c).try_inverse() else { continue };
        let w = inv - a.u * a.u.transpose() / c;
        info += jac.transpose() * w * jac;
    }
    let Some(mut cov) = info.try_inverse() else { return [f64::INFINITY; 3] };
    // The one redundancy: both axes give the yaw (about the body's z), and measured body
    // axes are perpendicular. An angle between them off 90 deg by `d` is a misfit the
    // noise does not explain (the road's bank moving with `a_x`, say); its half is taken
    // as a standard deviation of the rotation about z, so that 2 sigma spans it.
    if let (Some(x), Some(y)) = seen.map(Option::as_ref).into() {
        let d = libm::asin(x.u.dot(&y.u).clamp(-1.0, 1.0));
        cov[(2, 2)] += 0.25 * d * d;
    }
    // The angles' derivatives with respect to d, by central differences.
    let m = q.transpose();
    let h = 1e-6;
    let mut j = Matrix3::<f64>::zeros();
    for i in 0..3 {
        let rot = |s: f64| {
            let d = Vector3::ith(i, s * h);
            let mp = nalgebra::Rotation3::new(d).into_inner() * m;
            // Column-major array of the transpose: the rows of mp.
            ImuRotation::from_matrix(&mp.transpose().into()).to_array()
        };
        let (a, b) = (rot(1.0), rot(-1.0));
        for r in 0..3 {
            j[(r, i)] = wrap(a[r] - b[r]) / (2.0 * h);
        }
    }
    let ce = j * cov * j.transpose();
    [0, 1, 2].map(|i| Real::sqrt(ce[(i, i)].max(0.0)))
}

/// The accelerometer's regressors of a window for body axes `q` (columns: the body's axes in
/// the IMU's).
fn regressors(w: &Window, q: &Matrix3<f64>) -> SVector<f64, NA> {
    let ay = w.vw.dot(&q.column(2));
    let (p_dot, q_dot) = (w.dw.dot(&q.column(0)), w.dw.dot(&q.column(1)));
    let ax = w.ax;
    SVector::from([1.0, ax, ay, ax * ax, ay * ay, ax * ay, p_dot, q_dot])
}

/// Least squares of the normal equations `xtx b = xty` with the columns scaled to unit
/// diagonal and directions of relative singular value below [`RANK_TOLERANCE`] dropped (the
/// pseudo-inverse; a column that is zero, such as the centred constant, drops out). Returns
/// the coefficients (a row per regressor, a column per IMU axis), the residuals' covariance
/// between the IMU's axes (`n` degrees of freedom less the rank) and `(X^T X)^+`.
fn least_squares(
    n: f64,
    xtx: &SMatrix<f64, NA, NA>,
    xty: &SMatrix<f64, NA, 3>,
    yty: &Matrix3<f64>,
) -> Option<(SMatrix<f64, NA, 3>, Matrix3<f64>, SMatrix<f64, NA, NA>)> {
    let d = SVector::<f64, NA>::from_fn(|i, _| {
        let a = xtx[(i, i)];
        if a > 0.0 && a.is_finite() {
            1.0 / Real::sqrt(a)
        } else {
            0.0
        }
    });
    let dm = SMatrix::<f64, NA, NA>::from_diagonal(&d);
    let a = dm * xtx * dm;
    if !(a.iter().all(|v| v.is_finite()) && xty.iter().all(|v| v.is_finite())) {
        return None;
    }
    let svd = a.try_svd(true, true, f64::EPSILON, SVD_ITERATIONS)?;
    let (u, vt) = (svd.u?, svd.v_t?);
    let smax = svd.singular_values.iter().fold(0.0_f64, |m, &l| m.max(l));
    if !(smax > 0.0 && smax.is_finite()) {
        return None;
    }
    let mut rank = 0_u32;
    let inv = SVector::<f64, NA>::from_fn(|i, _| {
        let l = svd.singular_values[i];
        if l > RANK_TOLERANCE * smax {
            rank += 1;
            1.0 / l
        } else {
            0.0
        }
    });
    let ainv = vt.transpose() * SMatrix::from_diagonal(&inv) * u.transpose();
    let pinv = dm * ainv * dm;
    let b = pinv * xty;
    let dof = n - f64::from(rank);
    if dof < 1.0 {
        return None;
    }
    let res = (yty - xty.transpose() * b) / dof;
    Some((b, 0.5 * (res + res.transpose()), pinv))
}

/// Per window the centred regressors and specific force, then the means taken out.
type Design = (Vec<(SVector<f64, NA>, Vector3<f64>)>, SVector<f64, NA>, Vector3<f64>);

/// The accelerometer's regression data for body axes `q`: each window's regressors and
/// specific force less their means over the windows `keep` selects (the regression with a
/// constant, whose coefficient is the gravity share at zero acceleration), and those means.
fn design(all: &[Window], keep: &[bool], q: &Matrix3<f64>) -> Design {
    let xs: Vec<SVector<f64, NA>> = all.iter().map(|w| regressors(w, q)).collect();
    let (mut mean_x, mut mean_f, mut n) = (SVector::<f64, NA>::zeros(), Vector3::zeros(), 0.0);
    for ((x, w), _) in xs.iter().zip(all).zip(keep).filter(|(_, k)| **k) {
        mean_x += x;
        mean_f += w.f;
        n += 1.0;
    }
    let n = f64::max(n, 1.0);
    let (mean_x, mean_f) = (mean_x / n, mean_f / n);
    let data = xs.iter().zip(all).map(|(x, w)| (x - mean_x, w.f - mean_f)).collect();
    (data, mean_x, mean_f)
}

/// The rotation from the windows `keep` selects; `None` when neither body axis shows (or
/// the specific force never leaves zero: no gravity, no accelerometer).
fn solve(all: &[Window], keep: &[bool]) -> Option<Fit> {
    // The first round's body axes: z along the mean specific force (gravity's, up to the
    // road's mean grade and bank), x and y the IMU's turned the shortest way onto it. The
    // lateral acceleration `a_y = v r` takes the sign of `r` from the body's z: from the
    // IMU's own z, an IMU mounted upside down would read as one that is not, with its y
    // reversed too; gravity tells up from down.
    let mean_f: Vector3<f64> = all.iter().zip(keep).filter(|(_, k)| **k).map(|(w, _)| w.f).sum();
    let up = mean_f.try_normalize(1e-9)?;
    let mut q = nalgebra::Rotation3::rotation_between(&Vector3::z(), &up)
        .unwrap_or_else(|| nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), PI))
        .into_inner();
    let mut used = keep.to_vec();
    let mut last = None;
    for round in 0..ROUNDS {
        let (data, mean_x, mean_f) = design(all, &used, &q);
        let mut n = 0.0;
        let mut xtx = SMatrix::<f64, NA, NA>::zeros();
        let mut xty = SMatrix::<f64, NA, 3>::zeros();
        let mut yty = Matrix3::zeros();
        for ((x, f), _) in data.iter().zip(&used).filter(|(_, u)| **u) {
            n += 1.0;
            xtx += x * x.transpose();
            xty += x * f.transpose();
            yty += f * f.transpose();
        }
        // The means took a degree of freedom.
        let (b, cov, pinv) = least_squares(n - 1.0, &xtx, &xty, &yty)?;
        let (ex, ey) = (seen_axis(&b, &cov, &pinv, COL_AX), seen_axis(&b, &cov, &pinv, COL_AY));
        let strong =
            |a: &Option<SeenAxis>| a.as_ref().is_some_and(|a| a.weight > 100.0 * PRIOR_WEIGHT);
        if !strong(&ex) && !strong(&ey) {
            return None;
        }
        // Wahba: maximise sum w_k u_k . (Q e_k) + the prior's share; B = sum w_k u_k e_k^T.
        let mut bm = Matrix3::<f64>::identity() * PRIOR_WEIGHT;
        for (a, k) in [(&ex, 0), (&ey, 1)] {
            if let Some(a) = a {
                bm += a.u * Vector3::ith(k, 1.0).transpose() * a.weight;
            }
        }
        if !bm.iter().all(|v| v.is_finite()) {
            return None;
        }
        let svd = bm.try_svd(true, true, f64::EPSILON, SVD_ITERATIONS)?;
        let (u, vt) = (svd.u?, svd.v_t?);
        let sign = (u.determinant() * vt.determinant()).signum();
        q = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, sign)) * vt;
        // The outlier gate for the next round: residuals against this round's fit.
        if round + 1 < ROUNDS {
            let res: Vec<Vector3<f64>> = data.iter().map(|(x, f)| f - b.transpose() * x).collect();
            let scale = [0, 1, 2].map(|i| {
                let mut a: Vec<f64> = res
                    .iter()
                    .zip(keep)
                    .filter(|(_, k)| **k)
                    .map(|(r, _)| Real::abs(r[i]))
                    .collect();
                1.4826 * median(&mut a)
            });
            if round >= 1 {
                for ((u, k), r) in used.iter_mut().zip(keep).zip(&res) {
                    *u = *k && (0..3).all(|i| Real::abs(r[i]) <= OUTLIER_SIGMAS * scale[i]);
                }
            }
        }
        last = Some((b, mean_x, mean_f, xtx, n, ex, ey));
    }
    let (b, mean_x, mean_f, xtx, n, ex, ey) = last?;
    // The mounting's matrix is `Q^T`, row-major; nalgebra's array form is column-major.
    let rotation = ImuRotation::from_matrix(&q.into());
    // The specific force at zero acceleration, from the overall means.
    let intercept = mean_f - b.transpose() * mean_x;
    // How much the drive accelerated and cornered.
    let excitation = [COL_AX, COL_AY].map(|c| Real::sqrt(xtx[(c, c)] / n.max(1.0)));
    let formal = formal_std(&q, [&ex, &ey]);
    Some(Fit { rotation, intercept, used, excitation, formal })
}

/// The median of `a` (reordered); 0 when empty.
fn median(a: &mut [f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    let m = a.len() / 2;
    if a.len() % 2 == 1 {
        a[m]
    } else {
        0.5 * (a[m - 1] + a[m])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic drive: speed and yaw-rate profiles in the body's axes, the IMU's readings
    /// made from them through `mount`, with a constant road grade and bank (gravity's share)
    /// and a rolled body in proportion to `a_y`.
    fn drive(mount: ImuRotation, grade: f64, bank: f64, noise: bool) -> MountFit {
        let mut fit = MountFit::new(MountFitSettings::new(0.35)).unwrap();
        let g = 9.81;
        let dt = 0.01;
        let mut state = 12345_u64;
        let mut rand = move || {
            // xorshift, uniform in [-1, 1): test noise only.
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for k in 0..12_000 {
            let t = f64::from(k) * dt;
            // Speed 15 +- 5 m/s at 0.07 Hz, yaw rate 0.25 rad/s at 0.11 Hz.
            let wv = 2.0 * PI * 0.07;
            let v = 15.0 + 5.0 * (wv * t).sin();
            let ax = 5.0 * wv * (wv * t).cos();
            let r = 0.25 * (2.0 * PI * 0.11 * t).sin();
            let ay = v * r;
            let phi = 0.006 * ay; // body roll under a_y
                                  // Specific force in the body's axes: the road's plane accelerations, gravity's
                                  // share of the road's grade and bank, the rolled body.
            let fb = [ax + g * grade.sin(), ay * phi.cos() + g * (bank + phi).sin(), g - ay * phi];
            let wb = [0.0, r * phi, r];
            let n = if noise { 0.03 } else { 0.0 };
            let nw = if noise { 0.002 } else { 0.0 };
            let fi = mount.to_imu(fb).map(|c| c + n * rand());
            let wi = mount.to_imu(wb).map(|c| c + nw * rand());
            let half = r * 1.54 / 2.0;
            let wn = if noise { 0.05 } else { 0.0 };
            let wheels = [v - half, v + half, v - half, v + half].map(|x| x / 0.35 + wn * rand());
            fit.push(t, fi, wi, wheels);
        }
        fit
    }

    fn deg(a: f64) -> f64 {
        a.to_degrees()
    }

    #[test]
    fn a_turned_imu_is_found_and_a_grade_or_bank_is_not_taken_for_it() {
        let mount = ImuRotation { roll: 0.02, pitch: -0.03, yaw: 0.05 };
        for (grade, bank) in [(0.0, 0.0), (0.05, 0.0), (0.0, 0.03)] {
            let e = drive(mount, grade, bank, false).finish().unwrap();
            let err = [0, 1, 2].map(|i| e.rotation.to_array()[i] - mount.to_array()[i]);
            // Noise-free: what is left is the regressors' approximation of the rolled body.
            assert!(err.iter().all(|d| d.abs() < 2e-4), "grade {grade} bank {bank}: {err:?}");
            // Gravity's share is the road's attitude, measured in the found body axes.
            let [g, b] = e.zero_acceleration_attitude;
            assert!((g - grade).abs() < 2e-3 && (b - bank).abs() < 2e-3, "{g} {b}");
        }
    }

    #[test]
    fn with_noise_the_error_is_within_its_bound_however_the_imu_is_turned() {
        use core::f64::consts::FRAC_PI_2;
        for mount in [
            ImuRotation { roll: 0.01, pitch: 0.02, yaw: -0.04 },
            // Facing backwards, upside down, on its side with x to the left.
            ImuRotation { roll: 0.0, pitch: 0.01, yaw: PI - 0.02 },
            ImuRotation { roll: PI - 0.015, pitch: -0.01, yaw: 0.03 },
            ImuRotation { roll: FRAC_PI_2 + 0.01, pitch: 0.02, yaw: FRAC_PI_2 - 0.03 },
        ] {
            let e = drive(mount, 0.02, -0.01, true).finish().unwrap();
            for i in 0..3 {
                let d = wrap(e.rotation.to_array()[i] - mount.to_array()[i]);
                assert!(e.std[i].is_finite() && e.std[i] < 0.002, "std {:?}", e.std);
                assert!(
                    d.abs() < 4.0 * e.std[i] + 1e-4,
                    "{i}: {} deg, std {}",
                    deg(d),
                    deg(e.std[i])
                );
            }
        }
    }

    #[test]
    fn too_short_or_straight_at_constant_speed_is_an_error_not_an_answer() {
        let s = MountFitSettings::new(0.35);
        let mut fit = MountFit::new(s).unwrap();
        for k in 0..100 {
            fit.push(f64::from(k) * 0.01, [0.0, 0.0, 9.81], [0.0; 3], [40.0; 4]);
        }
        assert!(matches!(fit.finish(), Err(MountFitError::TooShort { .. })));
        for k in 100..5000 {
            fit.push(f64::from(k) * 0.01, [0.0, 0.0, 9.81], [0.0; 3], [40.0; 4]);
        }
        let e = fit.finish().unwrap_err();
        assert!(matches!(e, MountFitError::NoExcitation { .. }), "{e}");
        assert!(MountFit::new(MountFitSettings { window: 0.0, ..s }).is_err());
    }

    #[test]
    fn non_finite_samples_and_gaps_are_skipped_and_memory_stays_fixed() {
        let mount = ImuRotation { roll: 0.0, pitch: 0.02, yaw: 0.0 };
        let mut fit = drive(mount, 0.0, 0.0, false);
        let before = fit.finish().unwrap();
        fit.push(f64::NAN, [0.0; 3], [0.0; 3], [0.0; 4]);
        fit.push(121.0, [f64::NAN, 0.0, 9.81], [0.0; 3], [0.0; 4]);
        // A finite value beyond any sensor's range (its square would overflow the sums).
        fit.push(122.0, [1e300, 0.0, 9.81], [0.0; 3], [40.0; 4]);
        fit.push(123.0, [0.0, 0.0, 9.81], [0.0; 3], [f64::MAX; 4]);
        assert_eq!(fit.skipped(), 4);
        // A sample back in time only restarts the window.
        fit.push(50.0, [0.0, 0.0, 9.81], [0.0; 3], [0.0; 4]);
        assert_eq!(fit.finish().unwrap().windows, before.windows);
        // 12,000 samples at 0.2 s windows.
        assert_eq!(before.windows + before.outliers, 600 - 1);
    }
}
