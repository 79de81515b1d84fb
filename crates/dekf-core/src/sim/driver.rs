//! The driver: path following and speed control.
//!
//! - Lateral: a preview controller (Rajamani 2012 sec. 3.x, "look-ahead" lateral control; the
//!   gains of a linearised pure pursuit, Coulter 1992, CMU-RI-TR-92-01):
//!   `delta = atan(l kappa_ff) + K_us v^2 kappa_ff - 2 l e_p / L^2 - K_r (r - v kappa) - I`,
//!   with the path curvature `kappa_ff` read `T_ff v` ahead (compensating the steering, tyre
//!   and yaw lags), the understeer feed-forward of Gillespie 1992 ch. 6 (`delta = l / R +
//!   K ay`, `K_us` from the tyre's cornering stiffness at static load), the lateral error
//!   predicted a preview distance `L = max(L_min, v T_p)` ahead,
//!   `e_p = e_y + L sin(psi + w beta - psi_path)`, a yaw-rate feedback `K_r` and an integral
//!   `I` of the lateral error that removes what the feed-forward misses in steady cornering.
//!   Or an open-loop steering-wheel programme (the sine manoeuvre), or none. The steering
//!   wheel moves at most [`DriverParams::max_steering_rate`].
//! - Longitudinal: a speed programme (ramps, holds, a constant lateral-acceleration-rate ramp)
//!   and a PI speed controller with feed-forward of the reference acceleration, drag and rolling
//!   resistance; a positive force command becomes drive torque, a negative one brake torque.
//!   At a standstill target the driver holds the car on the brake.

use super::path::{wrap, Path};
use super::plant::{ix, Controls, Plant, State};

/// Driver tuning. Every field SI.
#[derive(Clone, Debug, PartialEq)]
pub struct DriverParams {
    /// Preview time `T_p` of the lateral-error prediction [s]. Default 0.3.
    pub preview_time: f64,
    /// How far ahead (in time) the feed-forward reads the path curvature [s]. Default 0.3.
    pub feedforward_advance: f64,
    /// Shortest preview distance [m]. Default 4.
    pub preview_min: f64,
    /// Weight of the sideslip in the course angle of the error prediction [-] (1: course
    /// angle, 0: heading). Default 0.5: the full course angle couples the loop to the body roll
    /// (the base moves sideways as the body rolls) and destabilises the loaded van at 70 km/h.
    pub sideslip_in_course: f64,
    /// Gain of the yaw-rate feedback towards the path's yaw rate `v kappa` [rad / (rad/s)].
    /// Default 0.1.
    pub yaw_rate_gain: f64,
    /// Integral gain on the lateral error [rad / (m s)]. Default 0.02.
    pub lateral_ki: f64,
    /// Bound of the integral steering correction [rad]. Default 0.03.
    pub lateral_i_max: f64,
    /// Proportional gain of the speed controller [1/s]. Default 1.5.
    pub speed_kp: f64,
    /// Integral gain of the speed controller [1/s^2]. Default 0.3.
    pub speed_ki: f64,
    /// Brake torque holding the car at a standstill target [N m]. Default 6 000.
    pub hold_brake_torque: f64,
    /// Largest steering-wheel rate [rad/s]. Default 12 (about 700 deg/s).
    pub max_steering_rate: f64,
}

impl Default for DriverParams {
    fn default() -> Self {
        Self {
            preview_time: 0.3,
            feedforward_advance: 0.3,
            yaw_rate_gain: 0.1,
            sideslip_in_course: 0.5,
            preview_min: 4.0,
            lateral_ki: 0.02,
            lateral_i_max: 0.03,
            speed_kp: 1.5,
            speed_ki: 0.3,
            hold_brake_torque: 6_000.0,
            max_steering_rate: 12.0,
        }
    }
}

/// One phase of a speed programme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Move the reference speed to `to` [m/s] at `rate` [m/s^2] (> 0, either direction).
    Ramp {
        /// Target speed [m/s].
        to: f64,
        /// Rate of change [m/s^2], positive.
        rate: f64,
    },
    /// Keep the reference speed until the vehicle has travelled to arc length `s` [m].
    HoldUntil {
        /// Arc length along the path [m].
        s: f64,
    },
    /// Keep the reference speed for `duration` [s].
    HoldFor {
        /// Duration [s].
        duration: f64,
    },
    /// On a circle of `radius` [m]: raise the speed so that `v^2 / R` grows at `rate`
    /// [m/s^3], up to `to` [m/s] (ISO 4138 continuous speed increase).
    LatAccelRamp {
        /// Circle radius [m].
        radius: f64,
        /// Lateral-acceleration rate [m/s^3].
        rate: f64,
        /// Final speed [m/s].
        to: f64,
    },
    /// Records a named event at the current time (no duration).
    Mark(&'static str),
}

/// How the steering is produced.
#[derive(Clone, Debug, PartialEq)]
pub enum SteeringMode {
    /// Follow the reference path.
    Path,
    /// Steering wheel fixed straight ahead.
    Zero,
    /// An open-loop steering-wheel sine `A sin(2 pi f (t - t0))` for `t0 <= t < t0 + n / f`,
    /// zero otherwise.
    Sine {
        /// Amplitude (steering wheel) [rad].
        amplitude: f64,
        /// Frequency [Hz].
        frequency: f64,
        /// Start time [s].
        start: f64,
        /// Number of periods.
        periods: f64,
    },
}

/// The driver's memory.
#[derive(Clone, Debug)]
pub struct Driver {
    params: DriverParams,
    steering: SteeringMode,
    program: Option<Vec<Phase>>,
    phase: usize,
    phase_t0: f64,
    phase_v0: f64,
    v_ref: f64,
    a_ref: f64,
    speed_i: f64,
    lat_i: f64,
    hint: usize,
    sw: f64,
    k_us: f64,
    /// Events recorded by [`Phase::Mark`]: `(t, name)`.
    pub events: Vec<(f64, &'static str)>,
    /// Arc length of the vehicle's projection on the path [m].
    pub s: f64,
    /// Lateral offset of the vehicle (plan CoG) from the path, positive left [m].
    pub lateral_error: f64,
}

/// What the driver does in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverOutput {
    /// The actuator commands.
    pub controls: Controls,
    /// Steering-wheel angle [rad].
    pub steering_wheel: f64,
    /// Reference speed [m/s].
    pub v_ref: f64,
}

impl Driver {
    /// A driver for a steering mode and an optional speed programme (`None`: no torque),
    /// starting at reference speed `v0`.
    pub fn new(
        params: DriverParams,
        steering: SteeringMode,
        program: Option<Vec<Phase>>,
        v0: f64,
        plant: &Plant,
    ) -> Self {
        Self {
            params,
            steering,
            program,
            phase: 0,
            phase_t0: 0.0,
            phase_v0: v0,
            v_ref: v0,
            a_ref: 0.0,
            speed_i: 0.0,
            lat_i: 0.0,
            hint: 0,
            sw: 0.0,
            k_us: understeer_gradient(plant),
            events: Vec::new(),
            s: 0.0,
            lateral_error: 0.0,
        }
    }

    /// Whether the speed programme has run to its end (never, without a programme).
    pub fn done(&self) -> bool {
        self.program.as_ref().is_some_and(|p| self.phase >= p.len())
    }

    /// Advances the speed programme to time `t` at arc length `s`, time step `dt`.
    fn advance_program(&mut self, t: f64, s: f64, dt: f64) {
        let Some(prog) = self.program.as_ref() else { return };
        self.a_ref = 0.0;
        // A bounded number of instantaneous transitions per step.
        for _ in 0..16 {
            let Some(&ph) = prog.get(self.phase) else { return };
            let finished = match ph {
                Phase::Ramp { to, rate } => {
                    let dv = to - self.v_ref;
                    let step = rate.abs() * dt;
                    if dv.abs() <= step {
                        self.v_ref = to;
                        true
                    } else {
                        self.v_ref += step * dv.signum();
                        self.a_ref = rate.abs() * dv.signum();
                        false
                    }
                }
                Phase::HoldUntil { s: s_end } => s >= s_end,
                Phase::HoldFor { duration } => t - self.phase_t0 >= duration,
                Phase::LatAccelRamp { radius, rate, to } => {
                    let v = (self.phase_v0 * self.phase_v0 + radius * rate * (t - self.phase_t0))
                        .max(0.0)
                        .sqrt();
                    if v >= to {
                        self.v_ref = to;
                        true
                    } else {
                        self.v_ref = v;
                        self.a_ref = radius * rate / (2.0 * v.max(0.1));
                        false
                    }
                }
                Phase::Mark(name) => {
                    self.events.push((t, name));
                    true
                }
            };
            if !finished {
                return;
            }
            self.phase += 1;
            self.phase_t0 = t;
            self.phase_v0 = self.v_ref;
        }
    }

    /// The driver's commands at time `t` for the plant state `x` (sim step `dt`).
    pub fn control(
        &mut self,
        t: f64,
        x: &State,
        plant: &Plant,
        path: &Path,
        dt: f64,
    ) -> DriverOutput {
        let p = &plant.params;
        let v = &p.vehicle;
        let (px, py, psi) = (x[ix::X], x[ix::Y], x[ix::PSI]);
        let speed = x[ix::VX];
        let proj = path.project(px, py, self.hint);
        self.hint = proj.index;
        self.s = proj.s;
        self.lateral_error = proj.lateral;
        self.advance_program(t, proj.s, dt);

        // Steering.
        let sw_max = v.steering_ratio * p.max_road_wheel_angle;
        let sw_cmd = match self.steering {
            SteeringMode::Zero => 0.0,
            SteeringMode::Sine { amplitude, frequency, start, periods } => {
                let tau = t - start;
                if tau >= 0.0 && tau * frequency < periods {
                    amplitude * (2.0 * core::f64::consts::PI * frequency * tau).sin()
                } else {
                    0.0
                }
            }
            SteeringMode::Path => {
                // Feed-forward: the steady-state steer for the path curvature a little ahead
                // (compensating the steering, tyre and yaw lags), kinematic plus understeer.
                let vabs = speed.abs();
                let k_ff = path.at(proj.s + self.params.feedforward_advance * vabs).kappa;
                let ff = (v.wheelbase * k_ff).atan() + self.k_us * speed * speed * k_ff;
                // Feedback on the lateral error predicted a preview distance ahead along the
                // course angle (heading plus sideslip), with the pure-pursuit gain 2 l / L^2.
                let look = self.params.preview_min.max(self.params.preview_time * vabs);
                let course = psi + self.params.sideslip_in_course * x[ix::VY].atan2(vabs.max(0.5));
                let e_pred = proj.lateral + look * wrap(course - proj.psi).sin();
                let fb = -2.0 * v.wheelbase * e_pred / (look * look);
                if vabs > 1.0 {
                    self.lat_i = (self.lat_i + self.params.lateral_ki * proj.lateral * dt)
                        .clamp(-self.params.lateral_i_max, self.params.lateral_i_max);
                }
                // Yaw-rate feedback towards the path's yaw rate: damps the yaw/roll response.
                let yaw = -self.params.yaw_rate_gain * (x[ix::R] - vabs * proj.kappa);
                v.steering_ratio * (ff + fb + yaw - self.lat_i)
            }
        }
        .clamp(-sw_max, sw_max);
        let max_step = self.params.max_steering_rate * dt;
        self.sw += (sw_cmd - self.sw).clamp(-max_step, max_step);

        // Speed.
        let (mut drive, mut brake) = (0.0, 0.0);
        if self.program.is_some() {
            let m = plant.inertial.mass;
            let g = v.gravity;
            let rw = v.wheel_radius;
            if self.v_ref <= 0.0 && speed < 0.5 {
                brake = self.params.hold_brake_torque;
                self.speed_i = 0.0;
            } else {
                let err = self.v_ref - speed;
                let f_ff = m * self.a_ref
                    + 0.5 * p.air_density * p.drag_area * speed * speed.abs()
                    + p.rolling_resistance * m * g;
                let f =
                    f_ff + m * (self.params.speed_kp * err + self.params.speed_ki * self.speed_i);
                let torque = f * rw;
                // Anti-windup: integrate only while the actuator is not saturated.
                let saturated = torque > p.max_drive_torque || -torque > p.max_brake_torque;
                if !saturated {
                    self.speed_i = (self.speed_i + err * dt).clamp(-3.0, 3.0);
                }
                if torque >= 0.0 {
                    drive = torque;
                } else {
                    brake = -torque;
                }
            }
        }
        DriverOutput {
            controls: Controls {
                steer: self.sw / v.steering_ratio,
                drive,
                brake,
                ..Default::default()
            },
            steering_wheel: self.sw,
            v_ref: self.v_ref,
        }
    }
}

/// The understeer gradient `K = m c / (l C_f) - m b / (l C_r)` [rad per m/s^2] (Gillespie
/// 1992 ch. 6, in SI with axle cornering stiffnesses `C = 2 K_ya(Fz_static)`), the driver's
/// knowledge of the vehicle's steady-state steering.
fn understeer_gradient(plant: &Plant) -> f64 {
    let p = &plant.params;
    let v = &p.vehicle;
    let m = plant.inertial.mass;
    let l = v.wheelbase;
    let b = plant.inertial.b;
    let c = l - b;
    let g = v.gravity;
    let tire = &p.tire;
    let cs = |fz: f64| {
        // Finite-difference cornering stiffness of the actual tyre at a small slip angle.
        let a = 0.005;
        let f = |ta: f64| {
            tire.eval(
                &crate::tire::TireInput { kappa: 0.0, tan_alpha: ta, gamma: 0.0, fz, vcx: 20.0 },
                crate::tire::SlipMode::Combined,
            )
            .fy
        };
        ((f(a) - f(-a)) / (2.0 * a)).abs()
    };
    let cf = 2.0 * cs(0.5 * m * g * c / l);
    let cr = 2.0 * cs(0.5 * m * g * b / l);
    if cf > 0.0 && cr > 0.0 {
        m * c / (l * cf) - m * b / (l * cr)
    } else {
        0.0
    }
}
