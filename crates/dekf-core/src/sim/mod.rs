//! The truth simulator (feature `sim`): a higher-fidelity vehicle than the estimator's 4-DOF
//! model, a driver, the thesis' test manoeuvres and noisy sensors, producing the logs the
//! estimator is graded against.
//!
//! - [`plant`]: the vehicle: body (longitudinal, lateral, yaw, sprung-mass roll about a roll
//!   axis, quasi-static pitch), four wheel-spin degrees of freedom with an open rear
//!   differential and locking brakes, combined-slip Magic Formula tyres with first-order
//!   relaxation, Ackermann steering with lag, drag and rolling resistance; RK4 at 1 kHz;
//! - [`driver`]: pure-pursuit path following and PI speed control;
//! - [`maneuvers`]: ISO 3888-1 double lane change, ISO 4138 constant radius, accel-brake,
//!   steering sine, a delivery route, and diagnostic manoeuvres;
//! - [`sensors`]: IMU at the sprung CoG (specific force with the gravity components of roll
//!   and pitch, body rates), wheel-speed and steering-wheel angle sensors;
//! - [`path`], [`rng`]: reference paths and the seeded noise source.
//!
//! The simulator shares only the tyre model ([`crate::tire`]) and the parameter types with the
//! estimator; it never calls the estimator's vehicle model. Axes ISO 8855, SI units.
//!
//! ```
//! use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig};
//! let mut cfg = SimConfig::new(Maneuver::from_name("dlc")?, LoadCase::Load1, 42);
//! cfg.duration = Some(1.0); // a short excerpt
//! let run = simulate(&cfg)?;
//! assert_eq!(run.records.len(), 101);
//! # Ok::<(), dekf_core::sim::SimError>(())
//! ```

pub mod driver;
pub mod maneuvers;
pub mod path;
pub mod plant;
pub mod rng;
pub mod road;
pub mod sensors;
pub mod validation;

use core::fmt;

use crate::vehicle::{Inertial, Load};

pub use driver::DriverParams;
pub use maneuvers::{
    AccelBrakeSpec, Circle, ConstantRadiusSpec, Course, DlcSpec, Lane, Maneuver, SineSpec,
};
pub use plant::PlantParams;
pub use sensors::SensorSpec;

/// What went wrong in a simulation. No function of the simulator panics on data.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// `Maneuver::from_name` got a name it does not know.
    UnknownManeuver(String),
    /// A setting is outside its range.
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// Its value (SI).
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The vehicle or inertial data failed their checks.
    Vehicle(crate::Error),
    /// The integration produced a non-finite value or left the modelled range.
    Diverged {
        /// Simulation time [s].
        t: f64,
        /// What happened.
        what: &'static str,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::UnknownManeuver(name) => write!(
                f,
                "unknown manoeuvre `{name}`: expected one of {}",
                Maneuver::NAMES.join(", ")
            ),
            SimError::InvalidConfig { name, value, rule } => {
                write!(f, "invalid simulator setting `{name}` = {value}: must be {rule}")
            }
            SimError::Vehicle(e) => write!(f, "invalid vehicle data: {e}"),
            SimError::Diverged { t, what } => {
                write!(f, "simulation stopped at t = {t:.3} s: {what}")
            }
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Vehicle(e) => Some(e),
            _ => None,
        }
    }
}

/// The load carried by the van (thesis Table 5-1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadCase {
    /// The empty van: 2200 kg.
    Unladen,
    /// +1500 kg ([`Load::load1`]): 3700 kg.
    Load1,
    /// +500 kg ([`Load::load2`]): 2700 kg.
    Load2,
    /// Any load added to the empty van.
    Custom(Load<f64>),
}

impl LoadCase {
    /// The truth inertial parameters: the empty vehicle plus the load by the parallel-axis
    /// theorem ([`Load::apply`]).
    pub fn inertial(&self, empty: &Inertial<f64>) -> Inertial<f64> {
        match self {
            LoadCase::Unladen => *empty,
            LoadCase::Load1 => Load::load1().apply(empty),
            LoadCase::Load2 => Load::load2().apply(empty),
            LoadCase::Custom(l) => l.apply(empty),
        }
    }

    /// The load of a name: `"unladen"`, `"load1"`, `"load2"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "unladen" => Some(Self::Unladen),
            "load1" => Some(Self::Load1),
            "load2" => Some(Self::Load2),
            _ => None,
        }
    }
}

/// Settings of one simulation run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// The manoeuvre.
    pub maneuver: Maneuver,
    /// The load.
    pub load: LoadCase,
    /// Seed of the sensor noise (the plant and driver are deterministic without it).
    pub seed: u64,
    /// Output (sensor) rate [Hz]. Default 100.
    pub rate_hz: f64,
    /// Integration rate [Hz], an integer multiple of `rate_hz`. Default 1000.
    pub sim_rate_hz: f64,
    /// Sensor noise and resolution.
    pub sensors: SensorSpec,
    /// The vehicle.
    pub vehicle: PlantParams,
    /// The driver.
    pub driver: DriverParams,
    /// The road's grade and bank along the path ([`road`]). Default level.
    pub road: road::RoadSpec,
    /// Stop after this simulated time [s] (`None`: when the manoeuvre ends).
    pub duration: Option<f64>,
}

impl SimConfig {
    /// Default rates, sensors, vehicle and driver for a manoeuvre, load and seed.
    pub fn new(maneuver: Maneuver, load: LoadCase, seed: u64) -> Self {
        Self {
            maneuver,
            load,
            seed,
            rate_hz: 100.0,
            sim_rate_hz: 1000.0,
            sensors: SensorSpec::default(),
            vehicle: PlantParams::default(),
            driver: DriverParams::default(),
            road: road::RoadSpec::Level,
            duration: None,
        }
    }
}

/// IMU sample: specific force and angular rates where the IMU sits, in its axes: the body's
/// (ISO 8855) unless [`sensors::SensorSpec::imu_rotation`] turns them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuSample {
    /// Specific force along x (longitudinal) [m/s^2].
    pub ax: f64,
    /// Specific force along y (lateral) [m/s^2].
    pub ay: f64,
    /// Rate about x (roll) [rad/s].
    pub roll_rate: f64,
    /// Rate about z (yaw) [rad/s].
    pub yaw_rate: f64,
    /// Specific force along z [m/s^2]: read by a turned IMU only (`None` in the body's axes,
    /// where the estimator does not need it).
    pub az: Option<f64>,
    /// Rate about y (pitch) [rad/s]: likewise.
    pub pitch_rate: Option<f64>,
}

/// The true state and outputs at a sample. ISO 8855 yaw-frame quantities unless stated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TruthSample {
    /// Longitudinal velocity of the (plan) CoG [m/s].
    pub vx: f64,
    /// Lateral velocity of the (plan) CoG [m/s].
    pub vy: f64,
    /// Yaw rate `psi'` [rad/s].
    pub yaw_rate: f64,
    /// Roll angle of the sprung body, positive right side down [rad].
    pub roll: f64,
    /// Roll rate `phi'` [rad/s].
    pub roll_rate: f64,
    /// Pitch angle, positive nose down [rad].
    pub pitch: f64,
    /// Vehicle sideslip `atan2(vy, max(|vx|, 0.5 m/s))` [rad] (regularised at standstill).
    pub sideslip: f64,
    /// Total-CoG longitudinal acceleration, no gravity, `(sum F) / m` [m/s^2].
    pub ax: f64,
    /// Total-CoG lateral acceleration, no gravity, `(sum F) / m` [m/s^2].
    pub ay: f64,
    /// Noise-free longitudinal specific force of the IMU [m/s^2]. This and the next three in
    /// the body's axes, whatever the IMU's mounting ([`sensors::SensorSpec::imu_rotation`]).
    pub ax_sensor: f64,
    /// Noise-free lateral specific force of the IMU (roll and pitch gravity included) [m/s^2].
    pub ay_sensor: f64,
    /// Noise-free IMU roll rate (body axes) [rad/s].
    pub roll_rate_sensor: f64,
    /// Noise-free IMU yaw rate (body axes) [rad/s].
    pub yaw_rate_sensor: f64,
    /// Vertical tyre loads [N], fl fr rl rr.
    pub fz: [f64; 4],
    /// Lateral load-transfer ratio `(Fz_left - Fz_right) / sum Fz` [-].
    pub ltr: f64,
    /// Mean of the two front road-wheel angles [rad].
    pub road_wheel_angle: f64,
    /// Steering-wheel angle before quantisation [rad].
    pub steering_wheel_angle: f64,
    /// Wheel spin speeds [rad/s], fl fr rl rr.
    pub wheel_speeds: [f64; 4],
    /// Tyre longitudinal forces, wheel axes [N].
    pub tire_fx: [f64; 4],
    /// Tyre lateral forces, wheel axes [N].
    pub tire_fy: [f64; 4],
    /// Effective longitudinal slips [-].
    pub kappa: [f64; 4],
    /// Effective slip angles [rad].
    pub alpha: [f64; 4],
    /// Global position x of the plan CoG [m].
    pub x: f64,
    /// Global position y of the plan CoG [m].
    pub y: f64,
    /// Yaw angle [rad].
    pub yaw: f64,
    /// Arc length of the CoG's projection on the reference path [m].
    pub path_s: f64,
    /// The road's grade there, positive uphill [rad] ([`road`]).
    pub road_grade: f64,
    /// The road's bank there, positive right side down [rad] ([`road`]).
    pub road_bank: f64,
    /// The bank's rate as the vehicle drives through it, `d bank / ds * vx` [rad/s]: what
    /// the roll-rate gyroscope reads on top of the body's roll rate ([`road`]).
    pub road_bank_rate: f64,
    /// Lateral offset from the reference path, positive left [m].
    pub lateral_error: f64,
    /// Reference speed of the driver [m/s].
    pub v_ref: f64,
    /// Applied total drive torque [N m].
    pub drive_torque: f64,
    /// Net torque on each wheel from the drive and the brakes [N m], fl fr rl rr, positive
    /// driving forward (the brake's part opposes the wheel's spin; zero for a wheel held at
    /// rest). What [`SimRecord::wheel_torques`] measures.
    pub wheel_torques: [f64; 4],
    /// Commanded total brake torque [N m].
    pub brake_torque: f64,
    /// Kinetic energy including wheel spin [J].
    pub kinetic_energy: f64,
    /// Elastic energy of the tyre carcasses (relaxed slips) [J].
    pub tyre_energy: f64,
}

/// One output sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimRecord {
    /// Time [s].
    pub t: f64,
    /// Steering-wheel angle as the sensor reads it (quantised) [rad].
    pub steering_wheel_angle: f64,
    /// Measured wheel speeds [rad/s], fl fr rl rr.
    pub wheel_speeds: [f64; 4],
    /// Measured IMU sample.
    pub imu: ImuSample,
    /// Measured net wheel torques [N m], fl fr rl rr, positive driving forward
    /// ([`sensors::Sensors::wheel_torques`]).
    pub wheel_torques: [f64; 4],
    /// The truth.
    pub truth: TruthSample,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimRun {
    /// The samples at `rate_hz`, from `t = 0`.
    pub records: Vec<SimRecord>,
    /// The truth inertial parameters (Table 5-1 for the named loads).
    pub truth_params: Inertial<f64>,
    /// The configuration that produced the run.
    pub config: SimConfig,
    /// Reference path, cone lanes, circle and programme events.
    pub course: Course,
    /// The IMU biases drawn for the run `[ax, ay, roll_rate, yaw_rate]`.
    pub imu_bias: [f64; 4],
    /// The torque sensor's relative gain errors drawn for the run `[drive, brake]`: it reads
    /// `(1 + e) T` of a true torque `T`.
    pub torque_gain_error: [f64; 2],
}

/// Runs one simulation.
pub fn simulate(cfg: &SimConfig) -> Result<SimRun, SimError> {
    let rate = cfg.rate_hz;
    let sim_rate = cfg.sim_rate_hz;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(SimError::InvalidConfig {
            name: "rate_hz",
            value: rate,
            rule: "finite and > 0",
        });
    }
    if !(sim_rate.is_finite() && sim_rate >= rate && sim_rate <= 100_000.0) {
        return Err(SimError::InvalidConfig {
            name: "sim_rate_hz",
            value: sim_rate,
            rule: ">= rate_hz and <= 100 kHz",
        });
    }
    let ratio = sim_rate / rate;
    if (ratio - ratio.round()).abs() > 1e-9 * ratio {
        return Err(SimError::InvalidConfig {
            name: "sim_rate_hz",
            value: sim_rate,
            rule: "an integer multiple of rate_hz",
        });
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let every = ratio.round() as u64;
    if let Some(d) = cfg.duration {
        if !(d.is_finite() && d >= 0.0) {
            return Err(SimError::InvalidConfig {
                name: "duration",
                value: d,
                rule: "finite and >= 0",
            });
        }
    }
    cfg.sensors.validate()?;
    let truth_params = cfg.load.inertial(&cfg.vehicle.empty);
    let plant = plant::Plant::new(&cfg.vehicle, truth_params)?;
    let scenario = cfg.maneuver.scenario(cfg.vehicle.width)?;
    let road = cfg.road.profile(scenario.road_centre.as_ref().unwrap_or(&scenario.path))?;
    let mut driver_params = cfg.driver.clone();
    if let Some(w) = scenario.sideslip_in_course {
        driver_params.sideslip_in_course = w;
    }
    let mut driver = driver::Driver::new(
        driver_params,
        scenario.steering.clone(),
        scenario.program.clone(),
        scenario.v0,
        &plant,
    );
    let mut sensors = sensors::Sensors::new(cfg.sensors.clone(), cfg.seed);
    let start = scenario.path.points.first().copied();
    let (x0, y0, psi0) = start.map_or((0.0, 0.0, 0.0), |p| (p.x, p.y, p.psi));
    let mut x = plant.initial_state(x0, y0, psi0, scenario.v0);
    for i in 0..4 {
        x[plant::ix::OMEGA + i] =
            plant.free_rolling_spin(i, scenario.v0 * (1.0 + scenario.wheel_slip));
    }
    let t_end = cfg.duration.map_or(scenario.t_max, |d| d.min(scenario.t_max));
    let h = 1.0 / sim_rate;
    let g = cfg.vehicle.vehicle.gravity;
    let mut records = Vec::new();
    // The true inputs at the sample times, as long back as the longest latency needs.
    let spec = &cfg.sensors;
    let longest = spec.wheel_speed_latency.max(spec.steering_latency).max(spec.torque_latency);
    let mut history = InputHistory::new(longest);
    let mut k: u64 = 0;
    loop {
        #[allow(clippy::cast_precision_loss)]
        let t = k as f64 * h;
        let out = driver.control(t, &x, &plant, &scenario.path, h);
        let mut u = out.controls;
        let surface = road.at(driver.s);
        u.road = surface.0;
        if k % every == 0 {
            let dirs = plant.brake_directions(&x, &u);
            let (xdot, aux) = plant.eval(&x, &u, &dirs);
            let mut omega = [0.0; 4];
            omega.copy_from_slice(&x[plant::ix::OMEGA..plant::ix::OMEGA + 4]);
            let now = TrueInputs {
                omega,
                steering_wheel: out.steering_wheel,
                drive: aux.drive_wheel,
                brake: aux.brake_wheel,
            };
            let read = history.push_and_read(t, now, spec);
            let inputs = (&now, &read);
            let rec =
                sample(t, &x, &xdot, &aux, &out, &driver, &plant, &mut sensors, g, surface, inputs);
            if !finite_record(&rec) {
                return Err(SimError::Diverged { t, what: "non-finite output" });
            }
            records.push(rec);
        }
        if t >= t_end - 0.5 * h || driver.done() {
            break;
        }
        x = plant.step_rk4(&x, &u, h);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t, what: "non-finite state" });
        }
        if x[plant::ix::PHI].abs() > 0.5 {
            return Err(SimError::Diverged {
                t,
                what: "roll angle beyond 0.5 rad (roll-over is not modelled)",
            });
        }
        if scenario.steering == driver::SteeringMode::Path && driver.lateral_error.abs() > 5.0 {
            return Err(SimError::Diverged {
                t,
                what: "the vehicle left the reference path by more than 5 m (lost control)",
            });
        }
        k += 1;
    }
    let course = Course {
        path: scenario.path.points,
        lanes: scenario.lanes,
        circle: scenario.circle,
        events: driver.events.iter().map(|&(t, n)| (t, n.to_string())).collect(),
    };
    Ok(SimRun {
        records,
        truth_params,
        config: cfg.clone(),
        course,
        imu_bias: sensors.bias,
        torque_gain_error: sensors.torque_gain,
    })
}

/// The true values behind the measured inputs at one sample.
#[derive(Clone, Copy, Debug)]
struct TrueInputs {
    omega: [f64; 4],
    steering_wheel: f64,
    drive: [f64; 4],
    brake: [f64; 4],
}

/// The true inputs at the past sample times, for the sensors' latencies
/// ([`SensorSpec::wheel_speed_latency`] and the like).
struct InputHistory {
    /// `(t, inputs)`, oldest first, reaching back at least `span` before the newest.
    samples: std::collections::VecDeque<(f64, TrueInputs)>,
    span: f64,
}

impl InputHistory {
    fn new(span: f64) -> Self {
        Self { samples: std::collections::VecDeque::new(), span }
    }

    /// Adds the truth `newest` at `t` and returns what the sensors read at `t`: each
    /// channel's truth at `t` minus its latency, linear between the samples (the first
    /// sample before the run's start).
    fn push_and_read(&mut self, t: f64, newest: TrueInputs, spec: &SensorSpec) -> TrueInputs {
        self.samples.push_back((t, newest));
        // Keep one sample older than `t - span`, the interpolation's left end.
        while self.samples.len() > 2 && self.samples[1].0 < t - self.span {
            self.samples.pop_front();
        }
        let at = |latency: f64| -> (TrueInputs, TrueInputs, f64) {
            if latency == 0.0 {
                return (newest, newest, 0.0);
            }
            let when = t - latency;
            let i = self.samples.iter().rposition(|(ts, _)| *ts <= when);
            match i {
                None => (self.samples[0].1, self.samples[0].1, 0.0),
                Some(i) if i + 1 == self.samples.len() => (newest, newest, 0.0),
                Some(i) => {
                    let (t0, a) = self.samples[i];
                    let (t1, b) = self.samples[i + 1];
                    (a, b, (when - t0) / (t1 - t0))
                }
            }
        };
        let mix = |a: f64, b: f64, w: f64| a + (b - a) * w;
        let mix4 = |a: [f64; 4], b: [f64; 4], w: f64| core::array::from_fn(|k| mix(a[k], b[k], w));
        let (wa, wb, ww) = at(spec.wheel_speed_latency);
        let (sa, sb, sw) = at(spec.steering_latency);
        let (ta, tb, tw) = at(spec.torque_latency);
        TrueInputs {
            omega: mix4(wa.omega, wb.omega, ww),
            steering_wheel: mix(sa.steering_wheel, sb.steering_wheel, sw),
            drive: mix4(ta.drive, tb.drive, tw),
            brake: mix4(ta.brake, tb.brake, tw),
        }
    }
}

fn finite_record(r: &SimRecord) -> bool {
    let t = &r.truth;
    let scalars = [
        r.steering_wheel_angle,
        r.imu.ax,
        r.imu.ay,
        r.imu.roll_rate,
        r.imu.yaw_rate,
        t.vx,
        t.vy,
        t.yaw_rate,
        t.roll,
        t.roll_rate,
        t.pitch,
        t.sideslip,
        t.ax,
        t.ay,
        t.ay_sensor,
        t.ltr,
        t.road_wheel_angle,
    ];
    scalars
        .iter()
        .chain(r.wheel_speeds.iter())
        .chain(r.wheel_torques.iter())
        .chain(t.fz.iter())
        .all(|v| v.is_finite())
}

/// One output sample at `t`: the IMU from the state, the inputs' sensors reading `read` (the
/// truth their latencies earlier), the truth channel `now`.
#[allow(clippy::too_many_arguments)]
fn sample(
    t: f64,
    x: &plant::State,
    xdot: &plant::State,
    aux: &plant::Aux,
    out: &driver::DriverOutput,
    driver: &driver::Driver,
    plant: &plant::Plant,
    sensors: &mut sensors::Sensors,
    g: f64,
    (surface, slope): (road::Surface, [f64; 2]),
    (now, read): (&TrueInputs, &TrueInputs),
) -> SimRecord {
    use plant::ix;
    let phi = x[ix::PHI];
    let mut a_imu = aux.a_sprung;
    if let Some(pos) = sensors.spec().imu_position {
        let cog = plant.sprung_cog();
        let rho = [pos[0] - cog[0], pos[1] - cog[1], pos[2] - cog[2]];
        let motion = sensors::BodyMotion {
            phi,
            theta: aux.pitch,
            p: x[ix::P],
            r: x[ix::R],
            theta_dot: aux.pitch_rate,
            p_dot: xdot[ix::P],
            r_dot: xdot[ix::R],
        };
        let d = sensors::lever_arm_acceleration(rho, &motion);
        for (a, d) in a_imu.iter_mut().zip(d) {
            *a += d;
        }
    }
    // On a graded or banked road (module `road`): the specific force against the road frame's
    // gravity, and the rates of the surface turning under the vehicle (`d/ds` times the
    // speed along the path; the grade's is nose up, the pitch's nose down).
    let (g_n, p_total, pitch_rate_total) = if surface.is_level() && slope == [0.0; 2] {
        (g, x[ix::P], aux.pitch_rate)
    } else {
        let [g_x, g_y, g_z] = surface.gravity(g);
        a_imu[0] -= g_x;
        a_imu[1] -= g_y;
        let v = x[ix::VX];
        (-g_z, x[ix::P] + slope[1] * v, aux.pitch_rate - slope[0] * v)
    };
    let body =
        sensors::imu_truth_axes(a_imu, g_n, phi, aux.pitch, p_total, x[ix::R], pitch_rate_total);
    let imu_t = body.estimator_four();
    let imu = if sensors.spec().imu_rotation.is_identity() {
        let [ax, ay, roll_rate, yaw_rate] = sensors.imu(&imu_t);
        ImuSample { ax, ay, roll_rate, yaw_rate, az: None, pitch_rate: None }
    } else {
        let sensors::ImuAxes { accel: [ax, ay, az], rate: [roll_rate, pitch_rate, yaw_rate] } =
            sensors.imu_axes(&body);
        ImuSample { ax, ay, roll_rate, yaw_rate, az: Some(az), pitch_rate: Some(pitch_rate) }
    };
    let ws = sensors.wheel_speeds(&read.omega);
    let fz = aux.fz;
    let total = fz.iter().sum::<f64>();
    let ltr = if total > 0.0 { ((fz[0] + fz[2]) - (fz[1] + fz[3])) / total } else { 0.0 };
    let truth = TruthSample {
        vx: x[ix::VX],
        vy: x[ix::VY],
        yaw_rate: x[ix::R],
        roll: phi,
        roll_rate: x[ix::P],
        pitch: aux.pitch,
        sideslip: x[ix::VY].atan2(x[ix::VX].abs().max(0.5)),
        ax: aux.ax,
        ay: aux.ay,
        ax_sensor: imu_t[0],
        ay_sensor: imu_t[1],
        roll_rate_sensor: imu_t[2],
        yaw_rate_sensor: imu_t[3],
        fz,
        ltr,
        road_wheel_angle: 0.5 * (aux.delta_front[0] + aux.delta_front[1]),
        steering_wheel_angle: out.steering_wheel,
        wheel_speeds: now.omega,
        tire_fx: aux.fx_wheel,
        tire_fy: aux.fy_wheel,
        kappa: aux.kappa,
        alpha: aux.alpha,
        x: x[ix::X],
        y: x[ix::Y],
        yaw: x[ix::PSI],
        path_s: driver.s,
        road_grade: surface.grade,
        road_bank: surface.bank,
        road_bank_rate: slope[1] * x[ix::VX],
        lateral_error: driver.lateral_error,
        v_ref: out.v_ref,
        drive_torque: aux.drive,
        wheel_torques: core::array::from_fn(|i| aux.drive_wheel[i] + aux.brake_wheel[i]),
        brake_torque: out.controls.brake.min(plant.params.max_brake_torque),
        kinetic_energy: plant.kinetic_energy(x),
        tyre_energy: plant.tyre_energy(x, &aux.fz),
    };
    SimRecord {
        t,
        steering_wheel_angle: sensors.steering_wheel(read.steering_wheel),
        wheel_speeds: ws,
        imu,
        wheel_torques: sensors.wheel_torques(&read.drive, &read.brake),
        truth,
    }
}
