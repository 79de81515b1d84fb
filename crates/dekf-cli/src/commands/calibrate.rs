//! `dekf calibrate-imu`: the IMU's mounting orientation found from a drive
//! ([`dekf_core::vehicle::MountFit`]), for `[vehicle] imu_rotation`.

use crate::boundary;
use crate::cli::CalibrateImuArgs;
use crate::config::{self, Config};
use crate::log::read::{InputHold, InputReader, Payload, Topics, MAX_INPUT_AGE_NS};
use crate::log::write::write_json;
use anyhow::{bail, Context, Result};
use dekf_core::real::wrap_angle;
use dekf_core::vehicle::{ImuRotation, MountEstimate, MountFit, MountFitSettings};
use dekf_core::Real;
use serde::Serialize;
use std::io::Write;

/// An angle (roll, pitch, yaw) is called determined when its standard deviation is at most
/// this [rad]: a 2-sigma bound that costs the mass about 1 % if ignored (docs/diagnosis.md
/// section 23: a pitch 1.4-2.8 % per degree, a roll of 1 deg 0-0.4 %, a yaw of 2 deg about
/// 0.9 % on the route): 0.25, 0.5 and 1 deg.
pub const DETERMINED_STD: [f64; 3] = [
    0.5 * std::f64::consts::PI / 180.0,
    0.25 * std::f64::consts::PI / 180.0,
    1.0 * std::f64::consts::PI / 180.0,
];

/// What the command found, as `--json` writes it. Angles in rad.
#[derive(Debug, Serialize)]
pub struct Calibration {
    /// `[roll, pitch, yaw]` of the IMU on the body, each with its standard deviation.
    pub imu_rotation: Angles,
    /// The rotation to configure: the found angle where it is determined or lies more than
    /// 2 of its standard deviations from the configured one (`[vehicle] imu_rotation`, the
    /// identity by default: the log rules that out), the configured one elsewhere
    /// ([`suggest`]).
    pub suggested: [f64; 3],
    /// The configured `[vehicle] imu_rotation`.
    pub configured: [f64; 3],
    /// IMU samples read.
    pub imu_samples: u64,
    /// Of them used: with all six axes, fresh wheel speeds and every value finite and in
    /// range.
    pub samples_used: u64,
    /// Windows of the fit.
    pub windows: usize,
    /// Windows left out as outliers.
    pub outliers: usize,
    /// Span of the windows used [s].
    pub duration_s: f64,
    /// Of the span, at standstill [s].
    pub standstill_s: f64,
    /// Standard deviations of the wheels' `a_x` and `a_y` over the windows [m/s^2].
    pub excitation: [f64; 2],
    /// The attitude gravity's share implies at zero acceleration, `[grade, bank]` [rad].
    pub zero_acceleration_attitude: [f64; 2],
    /// The same at standstill.
    pub standstill_attitude: Option<[f64; 2]>,
}

/// The three angles with their standard deviations.
#[derive(Debug, Serialize)]
pub struct Angles {
    /// About the IMU's x axis.
    pub roll: Angle,
    /// About the intermediate y axis.
    pub pitch: Angle,
    /// About the body's z axis.
    pub yaw: Angle,
}

/// One angle.
#[derive(Debug, Serialize)]
pub struct Angle {
    /// The estimate [rad].
    pub value: f64,
    /// Its standard deviation [rad]; `null` when a part of the log left out leaves too little
    /// to fit (JSON has no infinity).
    pub std: Option<f64>,
    /// Whether `std` is at most the angle's [`DETERMINED_STD`].
    pub determined: bool,
}

/// IMU samples the fit could not use, by reason.
#[derive(Clone, Copy, Debug, Default)]
pub struct Unused {
    /// Without `az` or `pitch_rate`.
    pub four_axes: u64,
    /// Without wheel speeds at most [`MAX_INPUT_AGE_NS`] older.
    pub no_wheels: u64,
    /// With a value not finite or beyond any sensor's range.
    pub not_finite: u64,
}

/// `dekf calibrate-imu`.
pub fn run(args: &CalibrateImuArgs, quiet: bool) -> Result<()> {
    if let Some(p) = &args.json {
        crate::commands::replay::check_outputs(&args.log, &[("--json", p.as_path())])?;
    }
    let cfg = config::load(args.vehicle.as_deref(), None)?;
    let (cal, unused) = calibrate(args, &cfg)?;
    if let Some(p) = &args.json {
        write_json(p, &cal)?;
    }
    if !quiet {
        let mut out = std::io::stdout().lock();
        out.write_all(report(&cal, unused).as_bytes())?;
        out.flush()?;
    }
    Ok(())
}

/// Reads the log and fits the mounting with the vehicle configuration `cfg` (its wheel
/// radius, topics, latencies and configured `imu_rotation`; `args.vehicle` is where it came
/// from): what `dekf calibrate-imu` prints and the Python binding's `calibrate_imu` returns.
/// `args.json` is not written here.
pub fn calibrate(args: &CalibrateImuArgs, cfg: &Config) -> Result<(Calibration, Unused)> {
    let topics = Topics::new(
        args.topic_imu.clone().or(cfg.topics.imu.clone()),
        args.topic_wheels.clone().or(cfg.topics.wheels.clone()),
        args.topic_steering.clone().or(cfg.topics.steering.clone()),
        None,
    )
    .with_road(None)
    .with_latency(cfg.latency);
    let settings = MountFitSettings::new(cfg.model.vehicle.wheel_radius);
    let mut fit = MountFit::new(settings).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut reader = InputReader::open(&args.log, topics, args.time_source)?;
    let mut inputs = InputHold::default();
    let mut unused = Unused::default();
    let (mut imu_samples, mut used) = (0_u64, 0_u64);
    // Time from the first IMU sample, in integer nanoseconds first: epoch seconds as an f64
    // keep only about 0.2 us, a part in 10^5 of a sample's step.
    let mut t0: Option<u64> = None;
    while let Some(ev) = reader.next_event()? {
        match &ev.payload {
            Payload::Inputs { wheels, steering, torques } => {
                inputs.take_inputs(ev.time_ns, *wheels, *steering, *torques);
            }
            Payload::Imu { accel, rate } => {
                imu_samples += 1;
                if !boundary::has_z_accel_and_pitch_rate(accel, rate) {
                    unused.four_axes += 1;
                    continue;
                }
                let Some(wheels) = inputs.wheels_at(ev.time_ns) else {
                    unused.no_wheels += 1;
                    continue;
                };
                used += 1;
                let t0 = *t0.get_or_insert(ev.time_ns);
                let t = (i128::from(ev.time_ns) - i128::from(t0)) as f64 * 1e-9;
                fit.push(t, *accel, *rate, wheels);
            }
            _ => {}
        }
    }
    unused.not_finite = fit.skipped();
    let log = args.log.display();
    if imu_samples == 0 {
        bail!("{log}: no IMU messages (topic and schema: `dekf info {log}`)");
    }
    if unused.four_axes == imu_samples {
        bail!(
            "{log}: the IMU messages carry no z specific force or y rate (az, pitch_rate): a \
             mounting orientation cannot be found from the other four axes alone"
        );
    }
    if used == 0 {
        bail!(
            "{log}: no IMU sample has wheel speeds at most {} s older (wheel-speed topic?)",
            MAX_INPUT_AGE_NS as f64 / 1e9
        );
    }
    let est = fit.finish().with_context(|| format!("{log}: no mounting found"))?;
    Ok((calibration(&est, cfg.imu_rotation, imu_samples, used - unused.not_finite), unused))
}

/// The command's result from the fit's, against the configured mounting.
pub fn calibration(
    est: &MountEstimate,
    configured: ImuRotation,
    imu_samples: u64,
    samples_used: u64,
) -> Calibration {
    let found = est.rotation.to_array();
    let angle = |i: usize| Angle {
        value: found[i],
        std: est.std[i].is_finite().then_some(est.std[i]),
        determined: est.std[i] <= DETERMINED_STD[i],
    };
    let configured = configured.to_array();
    let suggested = core::array::from_fn(|i| suggest(i, found[i], est.std[i], configured[i]));
    Calibration {
        imu_rotation: Angles { roll: angle(0), pitch: angle(1), yaw: angle(2) },
        suggested,
        configured,
        imu_samples,
        samples_used,
        windows: est.windows,
        outliers: est.outliers,
        duration_s: est.duration,
        standstill_s: est.standstill,
        excitation: est.excitation,
        zero_acceleration_attitude: est.zero_acceleration_attitude,
        standstill_attitude: est.standstill_attitude,
    }
}

/// The angle `i` (roll, pitch, yaw) to configure: the found one where it is determined
/// ([`DETERMINED_STD`]) or more than 2 standard deviations from the configured one (whose
/// error would then be the larger), the configured one elsewhere (the log cannot tell).
pub fn suggest(i: usize, found: f64, std: f64, configured: f64) -> f64 {
    let off = Real::abs(wrap_angle(found - configured));
    if std <= DETERMINED_STD[i] || off > 2.0 * std {
        found
    } else {
        configured
    }
}

/// The readable report.
fn report(c: &Calibration, unused: Unused) -> String {
    let Unused { four_axes, no_wheels, not_finite } = unused;
    let mut o = String::new();
    macro_rules! say {
        ($($a:tt)*) => {{
            use std::fmt::Write as _;
            // Writing to a String cannot fail.
            let _ = writeln!(o, $($a)*);
        }};
    }
    let deg = f64::to_degrees;
    say!(
        "dekf calibrate-imu: {} windows over {:.1} s of driving ({:.1} s at standstill), {} \
         left out as outliers; a_x varies by {:.2}, a_y by {:.2} m/s^2 rms",
        c.windows,
        c.duration_s - c.standstill_s,
        c.standstill_s,
        c.outliers,
        c.excitation[0],
        c.excitation[1]
    );
    if four_axes + no_wheels + not_finite > 0 {
        say!(
            "IMU samples: {} read, {} used ({four_axes} without az or pitch_rate, {no_wheels} \
             without fresh wheel speeds, {not_finite} with a value not finite or out of range)",
            c.imu_samples,
            c.samples_used
        );
    }
    say!();
    say!("the IMU's axes on the body (z-y'-x'' angles, as [vehicle] imu_rotation):");
    let why = [
        "cornering shows it",
        "braking and accelerating show it",
        "cornering, braking and accelerating show it",
    ];
    for (i, (name, a)) in [
        ("roll", &c.imu_rotation.roll),
        ("pitch", &c.imu_rotation.pitch),
        ("yaw", &c.imu_rotation.yaw),
    ]
    .into_iter()
    .enumerate()
    {
        let std = a.std.map_or("inf".to_string(), |s| format!("{:.3}", deg(s)));
        let verdict = if a.determined {
            "determined".to_string()
        } else {
            format!("NOT determined by this log ({})", why[i])
        };
        say!(
            "  {name:<5} {:+9.6} rad  {:+7.3} deg  +- {std} deg (1 sigma)  {verdict}",
            a.value,
            deg(a.value)
        );
    }
    let [r, p, y] = c.configured;
    if c.configured != [0.0; 3] {
        say!("configured: [{r:.6}, {p:.6}, {y:.6}] rad");
    }
    say!();
    let [r, p, y] = c.suggested;
    say!("[vehicle]");
    say!(
        "imu_rotation = [{r:.6}, {p:.6}, {y:.6}]   # roll, pitch, yaw [rad]{}",
        if c.imu_rotation.roll.determined
            && c.imu_rotation.pitch.determined
            && c.imu_rotation.yaw.determined
        {
            ""
        } else {
            "; an angle not determined keeps its configured value unless the log rules that \
             out (2 sigma)"
        }
    );
    say!();
    say!("checks, in the found body axes:");
    let [g, b] = c.zero_acceleration_attitude;
    say!(
        "  gravity at zero acceleration: grade {:+.2} deg, bank {:+.2} deg (the road's mean along \
         the log, plus the accelerometer's biases)",
        deg(g),
        deg(b)
    );
    if let Some([g, b]) = c.standstill_attitude {
        say!("  gravity at standstill: grade {:+.2} deg, bank {:+.2} deg", deg(g), deg(b));
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_angle_is_taken_where_determined_or_where_the_log_rules_the_configured_one_out() {
        let deg = f64::to_radians;
        // Pitch (threshold 0.25 deg): determined.
        assert_eq!(suggest(1, deg(1.0), deg(0.1), 0.0), deg(1.0));
        // Not determined, and the configured 0 within 2 sigma: kept.
        assert_eq!(suggest(1, deg(1.0), deg(0.6), 0.0), 0.0);
        // Not determined, but 0 is 2.5 sigma away: the found one.
        assert_eq!(suggest(1, deg(1.5), deg(0.6), 0.0), deg(1.5));
        // Infinite standard deviation: always the configured one.
        assert_eq!(suggest(2, 3.0, f64::INFINITY, 0.1), 0.1);
        // Across +-pi: 179 deg against a configured -179 deg is 2 deg off, not 358.
        assert_eq!(suggest(2, deg(179.0), deg(1.5), deg(-179.0)), deg(-179.0));
    }
}
