//! The manoeuvres: reference path, speed programme and steering mode of each test.
//!
//! - [`Maneuver::DoubleLaneChange`]: ISO 3888-1:2018 severe lane change. Sections of 15, 30,
//!   25, 25, 15, 15 m; lane widths `1.1 w + 0.25` (section 1), `1.2 w + 0.25` (section 3) and
//!   `1.3 w + 0.25` (sections 5-6) for the vehicle width `w`; lateral offset 3.5 m. The offset
//!   is taken between the right-hand cone lines of lanes 1 and 3, lanes 1 and 5 sharing their
//!   right-hand line (this module's reading of the standard's figure). The reference is the
//!   smoothest path (minimum summed squared second difference of the knots, 2.5 m apart,
//!   natural cubic spline) that keeps the vehicle body, `w / 2` either side of the path plus a
//!   tracking margin, inside the lanes; straight run-in and run-out; speed held at the entry
//!   speed (default 80 km/h) by the speed controller.
//! - [`Maneuver::ConstantRadius`]: ISO 4138:2012 steady-state circular driving, constant
//!   radius method with continuous speed increase (thesis 5.3.3): from standstill to 15 km/h on
//!   a straight, onto a 100 m circle (left turn) through a 10 m clothoid, then the speed rises
//!   so that the lateral acceleration grows at 0.15 m/s^2 per s (ISO 4138: at most 0.2,
//!   thesis: 0.1-0.2), up to 70 km/h, 2 s at that speed, then braking at 2 m/s^2 to a stop.
//! - [`Maneuver::AccelBrake`]: straight; 0 -> 80 km/h at 1.5 m/s^2, 5 s cruise, braking at
//!   5 m/s^2 to a stop.
//! - [`Maneuver::Sine`]: open-loop steering-wheel sine (0.5 Hz, 60 deg, 3 periods) at
//!   60 km/h, speed held.
//! - [`Maneuver::Route`]: a 2.8 km mixed "delivery route" of about 3.5 min: urban and
//!   suburban corners of radius 30-200 m both ways, an overtaking manoeuvre (two 3.5 m lane
//!   changes over 110 m at 70 km/h), cruising 50-90 km/h, braking for corners, a delivery stop and restart, a final
//!   stop.
//! - Diagnostic manoeuvres for tests: [`Maneuver::SteadyCircle`], [`Maneuver::Cruise`],
//!   [`Maneuver::Coast`] (no torque, no steering), [`Maneuver::Standstill`].

use super::driver::{Phase, SteeringMode};
use super::path::{smoothest_in_corridor, Path, PathPoint, Segment};
use super::SimError;

const KPH: f64 = 1.0 / 3.6;
/// Path sampling step [m].
const DS: f64 = 0.25;

/// ISO 3888-1 double lane change settings.
#[derive(Clone, Debug, PartialEq)]
pub struct DlcSpec {
    /// Entry speed, held through the course [m/s]. Default 70 km/h: the fastest at which
    /// the thesis van stays controllable with load 1 (roll gradient 4 deg/(m/s^2)); at
    /// 80 km/h the loaded van spins out, and even unladen it clips the lanes by ~0.1 m.
    pub entry_speed: f64,
    /// Straight run-in before the first cone [m]. Default 60.
    pub run_in: f64,
    /// Straight run-out after the last cone [m]. Default 80.
    pub run_out: f64,
    /// Clearance kept between the body's side and the cone lines by the reference path [m].
    /// Default 0.08.
    pub margin: f64,
}

impl Default for DlcSpec {
    fn default() -> Self {
        Self { entry_speed: 70.0 * KPH, run_in: 60.0, run_out: 80.0, margin: 0.08 }
    }
}

/// ISO 4138 constant-radius settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantRadiusSpec {
    /// Circle radius [m]. Default 100.
    pub radius: f64,
    /// Initial speed on the circle [m/s]. Default 15 km/h.
    pub initial_speed: f64,
    /// Final speed [m/s]. Default 70 km/h.
    pub final_speed: f64,
    /// Rate of increase of the lateral acceleration [m/s^3]. Default 0.15.
    pub lateral_accel_rate: f64,
    /// Braking deceleration at the end [m/s^2]. Default 2.
    pub brake_decel: f64,
}

impl Default for ConstantRadiusSpec {
    fn default() -> Self {
        Self {
            radius: 100.0,
            initial_speed: 15.0 * KPH,
            final_speed: 70.0 * KPH,
            lateral_accel_rate: 0.15,
            brake_decel: 2.0,
        }
    }
}

/// Straight acceleration and braking settings.
#[derive(Clone, Debug, PartialEq)]
pub struct AccelBrakeSpec {
    /// Cruise speed [m/s]. Default 80 km/h.
    pub speed: f64,
    /// Acceleration [m/s^2]. Default 1.5.
    pub accel: f64,
    /// Cruise duration [s]. Default 5.
    pub cruise: f64,
    /// Braking deceleration [m/s^2]. Default 5.
    pub decel: f64,
}

impl Default for AccelBrakeSpec {
    fn default() -> Self {
        Self { speed: 80.0 * KPH, accel: 1.5, cruise: 5.0, decel: 5.0 }
    }
}

/// Open-loop steering-wheel sine settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SineSpec {
    /// Speed [m/s]. Default 60 km/h.
    pub speed: f64,
    /// Steering-wheel amplitude [rad]. Default 60 deg.
    pub amplitude: f64,
    /// Frequency [Hz]. Default 0.5.
    pub frequency: f64,
    /// Number of periods. Default 3.
    pub periods: f64,
}

impl Default for SineSpec {
    fn default() -> Self {
        Self { speed: 60.0 * KPH, amplitude: 60.0_f64.to_radians(), frequency: 0.5, periods: 3.0 }
    }
}

/// A test manoeuvre.
#[derive(Clone, Debug, PartialEq)]
pub enum Maneuver {
    /// ISO 3888-1 double lane change (`"dlc"`).
    DoubleLaneChange(DlcSpec),
    /// ISO 4138 constant radius with continuous speed increase (`"constant-radius"`).
    ConstantRadius(ConstantRadiusSpec),
    /// Straight acceleration, cruise and braking to a stop (`"accel-brake"`).
    AccelBrake(AccelBrakeSpec),
    /// Open-loop steering-wheel sine (`"sine"`).
    Sine(SineSpec),
    /// A mixed delivery route of about 3.5 minutes (`"route"`).
    Route,
    /// Constant speed on a circle from the start (diagnostic).
    SteadyCircle {
        /// Radius [m], positive turning left.
        radius: f64,
        /// Speed [m/s].
        speed: f64,
        /// Duration [s].
        duration: f64,
    },
    /// Constant speed on a straight (diagnostic; sensor statistics).
    Cruise {
        /// Speed [m/s].
        speed: f64,
        /// Duration [s].
        duration: f64,
    },
    /// Rolling without drive, brake or steering from an initial speed (diagnostic).
    Coast {
        /// Initial speed [m/s].
        speed: f64,
        /// Duration [s].
        duration: f64,
        /// Initial wheel-speed excess `omega R / v - 1` [-] (0: free rolling).
        wheel_slip: f64,
    },
    /// At rest, no torque, no steering (diagnostic).
    Standstill {
        /// Duration [s].
        duration: f64,
    },
}

/// A lane of cones: the vehicle must stay within `y_min..y_max` for `x_start..x_end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lane {
    /// Start of the lane along x [m].
    pub x_start: f64,
    /// End of the lane along x [m].
    pub x_end: f64,
    /// Right-hand cone line [m].
    pub y_min: f64,
    /// Left-hand cone line [m].
    pub y_max: f64,
}

/// A circle of the course (constant-radius tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre x [m].
    pub x: f64,
    /// Centre y [m].
    pub y: f64,
    /// Radius [m].
    pub radius: f64,
}

/// The geometry and events of a run, for plots and checks.
#[derive(Clone, Debug, PartialEq)]
pub struct Course {
    /// The reference path (sampled every 0.25 m).
    pub path: Vec<PathPoint>,
    /// The cone lanes (double lane change), global coordinates.
    pub lanes: Vec<Lane>,
    /// The circle (constant radius and steady circle).
    pub circle: Option<Circle>,
    /// Named events of the speed programme `(t, name)`, e.g. `"ramp_start"`.
    pub events: Vec<(f64, String)>,
}

/// Everything the simulator needs to run a manoeuvre.
#[derive(Clone, Debug)]
pub(crate) struct Scenario {
    pub path: Path,
    pub lanes: Vec<Lane>,
    pub circle: Option<Circle>,
    pub steering: SteeringMode,
    pub program: Option<Vec<Phase>>,
    pub v0: f64,
    pub wheel_slip: f64,
    pub t_max: f64,
    /// Overrides [`super::DriverParams::sideslip_in_course`] (the DLC: 1, tighter tracking).
    pub sideslip_in_course: Option<f64>,
    /// The road's centre line along the path's arc length, where the road does not follow
    /// the path ([`super::road::DesignedRoad`] banks the road's curves, not the vehicle's
    /// lane changes): the route's with its lane changes straight, the DLC's test pad
    /// straight; `None`: the path is the road.
    pub road_centre: Option<Path>,
}

impl Maneuver {
    /// The names [`Maneuver::from_name`] accepts.
    pub const NAMES: [&'static str; 5] = ["dlc", "constant-radius", "accel-brake", "sine", "route"];

    /// The manoeuvre of a name, with its default settings.
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        match name {
            "dlc" => Ok(Self::DoubleLaneChange(DlcSpec::default())),
            "constant-radius" => Ok(Self::ConstantRadius(ConstantRadiusSpec::default())),
            "accel-brake" => Ok(Self::AccelBrake(AccelBrakeSpec::default())),
            "sine" => Ok(Self::Sine(SineSpec::default())),
            "route" => Ok(Self::Route),
            _ => Err(SimError::UnknownManeuver(name.to_string())),
        }
    }

    /// The name of the manoeuvre (`"steady-circle"`, `"cruise"`, `"coast"`, `"standstill"` for
    /// the diagnostic ones).
    pub fn name(&self) -> &'static str {
        match self {
            Self::DoubleLaneChange(_) => "dlc",
            Self::ConstantRadius(_) => "constant-radius",
            Self::AccelBrake(_) => "accel-brake",
            Self::Sine(_) => "sine",
            Self::Route => "route",
            Self::SteadyCircle { .. } => "steady-circle",
            Self::Cruise { .. } => "cruise",
            Self::Coast { .. } => "coast",
            Self::Standstill { .. } => "standstill",
        }
    }

    /// Builds the path, programme and steering mode for a vehicle of width `width` [m].
    pub(crate) fn scenario(&self, width: f64) -> Result<Scenario, SimError> {
        let pos = |name: &'static str, v: f64| -> Result<f64, SimError> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(SimError::InvalidConfig { name, value: v, rule: "finite and > 0" })
            }
        };
        let nonneg = |name: &'static str, v: f64| -> Result<f64, SimError> {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(SimError::InvalidConfig { name, value: v, rule: "finite and >= 0" })
            }
        };
        let straight =
            |len: f64| Path::from_segments((0.0, 0.0, 0.0), &[Segment::Straight(len)], DS);
        let base = |path: Path, steering, program, v0, t_max| Scenario {
            path,
            lanes: Vec::new(),
            circle: None,
            steering,
            program,
            v0,
            wheel_slip: 0.0,
            t_max,
            sideslip_in_course: None,
            road_centre: None,
        };
        Ok(match self {
            Self::DoubleLaneChange(spec) => dlc(spec, width)?,
            Self::ConstantRadius(spec) => constant_radius(spec)?,
            Self::AccelBrake(spec) => {
                let v = pos("accel-brake speed", spec.speed)?;
                let a = pos("accel-brake accel", spec.accel)?;
                let d = pos("accel-brake decel", spec.decel)?;
                let cruise = nonneg("accel-brake cruise", spec.cruise)?;
                let len = v * v / (2.0 * a) + v * cruise + v * v / (2.0 * d) + 200.0;
                let program = vec![
                    Phase::HoldFor { duration: 1.0 },
                    Phase::Mark("accel"),
                    Phase::Ramp { to: v, rate: a },
                    Phase::Mark("cruise"),
                    Phase::HoldFor { duration: cruise },
                    Phase::Mark("brake"),
                    Phase::Ramp { to: 0.0, rate: d },
                    Phase::HoldFor { duration: 3.0 },
                ];
                base(straight(len), SteeringMode::Path, Some(program), 0.0, 200.0 + len / v * 3.0)
            }
            Self::Sine(spec) => {
                let v = pos("sine speed", spec.speed)?;
                let f = pos("sine frequency", spec.frequency)?;
                let n = pos("sine periods", spec.periods)?;
                let amp = nonneg("sine amplitude", spec.amplitude)?;
                let start = 2.0;
                let total = start + n / f + 4.0;
                let program = vec![
                    Phase::HoldFor { duration: start },
                    Phase::Mark("sine_start"),
                    Phase::HoldFor { duration: n / f },
                    Phase::Mark("sine_end"),
                    Phase::HoldFor { duration: total - start - n / f },
                ];
                let steering =
                    SteeringMode::Sine { amplitude: amp, frequency: f, start, periods: n };
                base(straight(v * total + 200.0), steering, Some(program), v, total + 5.0)
            }
            Self::Route => route()?,
            Self::SteadyCircle { radius, speed, duration } => {
                let v = nonneg("steady-circle speed", *speed)?;
                let t = pos("steady-circle duration", *duration)?;
                if !(radius.is_finite() && radius.abs() > 1.0) {
                    return Err(SimError::InvalidConfig {
                        name: "steady-circle radius",
                        value: *radius,
                        rule: "finite, |R| > 1 m",
                    });
                }
                let angle = (v * t + 100.0) / radius.abs();
                let path = Path::from_segments(
                    (0.0, 0.0, 0.0),
                    &[Segment::Arc { radius: *radius, angle, transition: 0.0 }],
                    DS,
                );
                let mut s = base(
                    path,
                    SteeringMode::Path,
                    Some(vec![Phase::HoldFor { duration: t }]),
                    v,
                    t + 1.0,
                );
                s.circle = Some(Circle { x: 0.0, y: *radius, radius: radius.abs() });
                s
            }
            Self::Cruise { speed, duration } => {
                let v = nonneg("cruise speed", *speed)?;
                let t = pos("cruise duration", *duration)?;
                base(
                    straight(v * t + 100.0),
                    SteeringMode::Path,
                    Some(vec![Phase::HoldFor { duration: t }]),
                    v,
                    t + 1.0,
                )
            }
            Self::Coast { speed, duration, wheel_slip } => {
                let v = nonneg("coast speed", *speed)?;
                let t = pos("coast duration", *duration)?;
                if !(wheel_slip.is_finite() && wheel_slip.abs() < 0.5) {
                    return Err(SimError::InvalidConfig {
                        name: "coast wheel_slip",
                        value: *wheel_slip,
                        rule: "finite, |slip| < 0.5",
                    });
                }
                let mut s = base(straight(v * t + 100.0), SteeringMode::Zero, None, v, t);
                s.wheel_slip = *wheel_slip;
                s
            }
            Self::Standstill { duration } => {
                let t = pos("standstill duration", *duration)?;
                base(straight(10.0), SteeringMode::Zero, None, 0.0, t)
            }
        })
    }
}

/// The first path sample at or beyond `x` (paths along +x).
fn s_at_x(path: &Path, x: f64) -> f64 {
    path.points.iter().find(|p| p.x >= x).map_or_else(|| path.length(), |p| p.s)
}

fn dlc(spec: &DlcSpec, w: f64) -> Result<Scenario, SimError> {
    let v = spec.entry_speed;
    if !(v.is_finite() && v > 0.0) {
        return Err(SimError::InvalidConfig {
            name: "dlc entry_speed",
            value: v,
            rule: "finite and > 0",
        });
    }
    let hx = 2.5;
    // Lengths rounded to the knot spacing so that lane ends fall on knots.
    let run_in = (spec.run_in.max(20.0) / hx).ceil() * hx;
    let run_out = (spec.run_out.max(20.0) / hx).ceil() * hx;
    // ISO 3888-1 cone lanes; lane 1 centred on y = 0.
    let (w1, w3, w5) = (1.1 * w + 0.25, 1.2 * w + 0.25, 1.3 * w + 0.25);
    let y1 = -0.5 * w1;
    let lanes = vec![
        Lane { x_start: 0.0, x_end: 15.0, y_min: y1, y_max: y1 + w1 },
        Lane { x_start: 45.0, x_end: 70.0, y_min: y1 + 3.5, y_max: y1 + 3.5 + w3 },
        Lane { x_start: 95.0, x_end: 125.0, y_min: y1, y_max: y1 + w5 },
    ];
    let half = 0.5 * w + spec.margin.max(0.0);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = ((run_in + 125.0 + run_out) / hx).round() as usize + 1;
    let x0 = -run_in;
    let mut lo = vec![-50.0; n];
    let mut hi = vec![50.0; n];
    let y_end = lanes[2].y_min + 0.5 * w5;
    for k in 0..n {
        #[allow(clippy::cast_precision_loss)]
        let x = x0 + hx * k as f64;
        if x <= -20.0 {
            lo[k] = 0.0;
            hi[k] = 0.0;
        }
        if x >= 125.0 + 20.0 {
            lo[k] = y_end;
            hi[k] = y_end;
        }
        for lane in &lanes {
            if x >= lane.x_start - 1e-9 && x <= lane.x_end + 1e-9 {
                lo[k] = lane.y_min + half;
                hi[k] = lane.y_max - half;
            }
        }
        if lo[k] > hi[k] {
            return Err(SimError::InvalidConfig {
                name: "width",
                value: w,
                rule: "narrow enough for the ISO 3888-1 lanes with the margin",
            });
        }
    }
    let ys = smoothest_in_corridor(&lo, &hi, 30_000);
    let path = Path::from_profile(x0, hx, &ys, DS);
    let s_start = s_at_x(&path, 0.0);
    let s_end = s_at_x(&path, 125.0);
    let program = vec![
        Phase::HoldUntil { s: s_start },
        Phase::Mark("track_start"),
        Phase::HoldUntil { s: s_end },
        Phase::Mark("track_end"),
        Phase::HoldUntil { s: path.length() - 10.0 },
    ];
    let t_max = 3.0 * path.length() / v + 10.0;
    // The ISO 3888-1 track is laid out on a straight road (or a test pad).
    let pad = Path::from_segments((0.0, 0.0, 0.0), &[Segment::Straight(path.length())], DS);
    Ok(Scenario {
        path,
        lanes,
        circle: None,
        steering: SteeringMode::Path,
        program: Some(program),
        v0: v,
        wheel_slip: 0.0,
        t_max,
        sideslip_in_course: Some(1.0),
        road_centre: Some(pad),
    })
}

fn constant_radius(spec: &ConstantRadiusSpec) -> Result<Scenario, SimError> {
    let fields = [
        ("constant-radius radius", spec.radius),
        ("constant-radius initial_speed", spec.initial_speed),
        ("constant-radius final_speed", spec.final_speed),
        ("constant-radius lateral_accel_rate", spec.lateral_accel_rate),
        ("constant-radius brake_decel", spec.brake_decel),
    ];
    for (name, v) in fields {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::InvalidConfig { name, value: v, rule: "finite and > 0" });
        }
    }
    let r = spec.radius;
    let straight = 40.0;
    let transition = 10.0;
    let ramp_t = (spec.final_speed.powi(2) - spec.initial_speed.powi(2)).max(0.0)
        / (r * spec.lateral_accel_rate);
    let on_circle =
        40.0 + spec.final_speed * (ramp_t + 4.0) + spec.final_speed.powi(2) / spec.brake_decel;
    let angle = on_circle / r + 0.5;
    let path = Path::from_segments(
        (0.0, 0.0, 0.0),
        &[Segment::Straight(straight), Segment::Arc { radius: r, angle, transition }],
        DS,
    );
    // The centre from a point well inside the arc.
    let mid = path.at(straight + transition + 0.5 * (angle * r));
    let circle = Circle { x: mid.x - r * mid.psi.sin(), y: mid.y + r * mid.psi.cos(), radius: r };
    let program = vec![
        Phase::HoldFor { duration: 1.0 },
        Phase::Ramp { to: spec.initial_speed, rate: 1.0 },
        Phase::HoldUntil { s: straight + transition + 30.0 },
        Phase::HoldFor { duration: 3.0 },
        Phase::Mark("ramp_start"),
        Phase::LatAccelRamp { radius: r, rate: spec.lateral_accel_rate, to: spec.final_speed },
        Phase::Mark("ramp_end"),
        Phase::HoldFor { duration: 2.0 },
        Phase::Mark("brake"),
        Phase::Ramp { to: 0.0, rate: spec.brake_decel },
        Phase::HoldFor { duration: 3.0 },
    ];
    Ok(Scenario {
        path,
        lanes: Vec::new(),
        circle: Some(circle),
        steering: SteeringMode::Path,
        program: Some(program),
        v0: 0.0,
        wheel_slip: 0.0,
        t_max: 2.0 * ramp_t + 120.0,
        sideslip_in_course: None,
        road_centre: None,
    })
}

/// One leg of the route: a segment driven at a speed, optionally ending in a stop.
struct Leg {
    seg: Segment,
    kph: f64,
    /// Stop at the end of the leg for this long [s].
    stop: Option<f64>,
}

fn route() -> Result<Scenario, SimError> {
    use core::f64::consts::PI;
    let deg = PI / 180.0;
    let arc = |radius: f64, angle_deg: f64, transition: f64| Segment::Arc {
        radius,
        angle: angle_deg * deg,
        transition,
    };
    let leg = |seg, kph| Leg { seg, kph, stop: None };
    let legs = [
        leg(Segment::Straight(120.0), 50.0),
        leg(arc(-30.0, 90.0, 10.0), 25.0),
        leg(Segment::Straight(250.0), 60.0),
        leg(arc(100.0, 60.0, 20.0), 55.0),
        leg(Segment::Straight(200.0), 70.0),
        leg(Segment::LaneChange { offset: 3.5, length: 110.0 }, 70.0),
        leg(Segment::Straight(150.0), 80.0),
        leg(Segment::LaneChange { offset: -3.5, length: 110.0 }, 70.0),
        leg(Segment::Straight(200.0), 90.0),
        leg(arc(-200.0, 45.0, 30.0), 85.0),
        Leg { seg: Segment::Straight(300.0), kph: 70.0, stop: Some(6.0) },
        leg(Segment::Straight(80.0), 40.0),
        leg(arc(40.0, 90.0, 12.0), 30.0),
        leg(Segment::Straight(150.0), 50.0),
        leg(arc(-60.0, 120.0, 15.0), 35.0),
        leg(Segment::Straight(250.0), 70.0),
        leg(arc(150.0, 70.0, 25.0), 70.0),
        Leg { seg: Segment::Straight(200.0), kph: 60.0, stop: Some(3.0) },
    ];
    let segs: Vec<Segment> = legs.iter().map(|l| l.seg).collect();
    let path = Path::from_segments((0.0, 0.0, 0.0), &segs, DS);
    // The road: the same legs with the lane changes straight (the same arc length).
    let road_segs: Vec<Segment> = segs
        .iter()
        .map(|s| match *s {
            Segment::LaneChange { length, .. } => Segment::Straight(length),
            other => other,
        })
        .collect();
    let road_centre = Path::from_segments((0.0, 0.0, 0.0), &road_segs, DS);
    // Arc length at the end of each leg.
    let single =
        |s: &Segment| Path::from_segments((0.0, 0.0, 0.0), core::slice::from_ref(s), DS).length();
    let mut ends = Vec::with_capacity(legs.len());
    let mut acc = 0.0;
    for l in &legs {
        acc += single(&l.seg);
        ends.push(acc);
    }
    let (a_acc, a_dec) = (1.2, 2.0);
    let margin_t = 1.0;
    let mut program = vec![Phase::HoldFor { duration: 1.0 }, Phase::Mark("start")];
    let mut v_cur = 0.0;
    for (k, l) in legs.iter().enumerate() {
        let v = l.kph * KPH;
        if v > v_cur {
            program.push(Phase::Ramp { to: v, rate: a_acc });
        }
        v_cur = v;
        let v_next =
            if l.stop.is_some() { 0.0 } else { legs.get(k + 1).map_or(0.0, |n| n.kph * KPH) };
        if v_next < v_cur {
            let d = (v_cur * v_cur - v_next * v_next) / (2.0 * a_dec) + v_cur * margin_t;
            program.push(Phase::HoldUntil { s: ends[k] - d });
            program.push(Phase::Ramp { to: v_next, rate: a_dec });
            v_cur = v_next;
        } else {
            program.push(Phase::HoldUntil { s: ends[k] });
        }
        if let Some(hold) = l.stop {
            program.push(Phase::Mark("stop"));
            program.push(Phase::HoldFor { duration: hold });
            program.push(Phase::Mark("restart"));
        }
    }
    let t_max = 3.0 * path.length() / (10.0 * KPH) + 60.0;
    Ok(Scenario {
        path,
        lanes: Vec::new(),
        circle: None,
        steering: SteeringMode::Path,
        program: Some(program),
        v0: 0.0,
        wheel_slip: 0.0,
        t_max: t_max.min(900.0),
        sideslip_in_course: None,
        road_centre: Some(road_centre),
    })
}
