//! The diagnostic knobs shared by the `validate`, `model_vs_truth` and `long_log` examples (environment
//! variables, for experiments; unset in CI). docs/diagnosis.md was measured with them.

// Each example uses its own subset of the knobs.
#![allow(dead_code)]

use dekf_core::filter::VehicleSettings;
use dekf_core::sim::SimConfig;
use dekf_core::vehicle::FourDof;

/// The value of environment variable `name` as a number, if it is set and parses.
pub fn env_f64(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Whether environment variable `name` is set.
pub fn env_set(name: &str) -> bool {
    std::env::var(name).is_ok()
}

/// The truth simulator's knobs:
/// - `P_FRS`: the plant's front roll-stiffness share;
/// - `RELAX=k`: the tyre relaxation lengths times `k` (`RELAX_LAT_ONLY`: the lateral one only,
///   `RELAX_LON_ONLY`: the longitudinal one only);
/// - `NOLAG`: no steering lag and a 1 ms load-transfer lag (`NOSTEERLAG`: no steering lag);
/// - `DLCV`: the double lane change's entry speed [km/h] (default 70);
/// - `NOBIAS`: no IMU biases (`NOBIAS_ACC`: no accelerometer biases, `NOBIAS_GYRO`: no
///   gyroscope biases);
/// - `CDAMP=t`: the tyres' carcass damping time [s]; `LTLAG=t`: the load-transfer lag [s];
/// - `IDEAL`: ideal sensors (no noise, bias, quantisation or torque-gain error);
///   `NOWHEELNOISE`: noise-free wheel speeds; `NOQUANT`: no steering-angle quantisation;
/// - `NORREFF`: the wheels roll at the wheel radius (`PlantParams::effective_rolling_radius`
///   off);
/// - `IMU=x,y,z`: the IMU bolted to the body at `[x, y, z]` [m] (forward of the front axle,
///   left, above the axle plane; `SensorSpec::imu_position`) instead of at the sprung CoG.
pub fn apply_truth_knobs(cfg: &mut SimConfig) {
    let v = &mut cfg.vehicle;
    if let Some(s) = env_f64("P_FRS") {
        v.front_roll_share = s;
    }
    if let Some(k) = env_f64("RELAX") {
        // sigma = K_slip / C_carcass: scale the .tir's carcass stiffnesses (or the fallback).
        if !env_set("RELAX_LAT_ONLY") {
            v.tire.coeffs.longitudinal_stiffness /= k;
        }
        if !env_set("RELAX_LON_ONLY") {
            v.tire.coeffs.lateral_stiffness /= k;
        }
        v.relaxation_fallback = v.relaxation_fallback.map(|l| l * k);
        v.min_relaxation_length = v.min_relaxation_length.min(0.05 * k);
    }
    if env_set("NOSTEERLAG") {
        v.steering_lag = 0.0;
    }
    // ROAD=level|designed: the road's grade and bank (`sim::road`); ROAD_CROSSFALL,
    // ROAD_SUPER, ROAD_GRADE override the designed road's crossfall, maximum superelevation
    // and grade amplitude (tangents).
    if let Ok(name) = std::env::var("ROAD") {
        use dekf_core::sim::road::RoadSpec;
        let mut road = RoadSpec::from_name(&name)
            .unwrap_or_else(|| panic!("ROAD={name}: one of {}", RoadSpec::NAMES.join(", ")));
        if let RoadSpec::Designed(d) = &mut road {
            if let Some(c) = env_f64("ROAD_CROSSFALL") {
                d.crossfall = c;
            }
            if let Some(e) = env_f64("ROAD_SUPER") {
                d.max_superelevation = e;
            }
            if let Some(a) = env_f64("ROAD_GRADE") {
                d.grade_amplitude = a;
            }
        }
        cfg.road = road;
    }
    // LTLAG=t: the load-transfer lag [s] (default 0.005; > 0).
    if let Some(t) = env_f64("LTLAG") {
        v.load_transfer_lag = t;
    }
    // CDAMP=t: the carcass damping time [s] (default 0.003).
    if let Some(t) = env_f64("CDAMP") {
        v.carcass_damping_time = t;
    }
    // NORREFF: the wheels roll at the wheel radius, not the tyre's effective rolling radius.
    if env_set("NORREFF") {
        v.effective_rolling_radius = false;
    }
    if env_set("NOLAG") {
        v.steering_lag = 0.0;
        v.load_transfer_lag = 0.001; // must be > 0; 1 ms is still stable with RK4 at 1 kHz
    }
    if env_set("NOBIAS") || env_set("NOBIAS_GYRO") {
        cfg.sensors.gyro_bias = 0.0;
    }
    if env_set("NOBIAS") || env_set("NOBIAS_ACC") {
        cfg.sensors.accel_bias = 0.0;
    }
    if let (Some(v), dekf_core::sim::Maneuver::DoubleLaneChange(spec)) =
        (env_f64("DLCV"), &mut cfg.maneuver)
    {
        spec.entry_speed = v / 3.6;
    }
    // IDEAL: noise-free, unbiased, unquantised sensors; NOWHEELNOISE: the wheel speeds only;
    // NOQUANT: no steering-angle quantisation only.
    if env_set("IDEAL") {
        cfg.sensors = dekf_core::sim::SensorSpec::ideal();
    }
    if env_set("NOWHEELNOISE") {
        cfg.sensors.wheel_speed_noise = 0.0;
        cfg.sensors.wheel_speed_noise_rel = 0.0;
    }
    if env_set("NOQUANT") {
        cfg.sensors.steering_resolution = 0.0;
    }
    if env_set("NOTORQUEGAIN") {
        cfg.sensors.drive_torque_gain = 0.0;
        cfg.sensors.brake_torque_gain = 0.0;
    }
    if let Some(pos) = env_xyz("IMU") {
        cfg.sensors.imu_position = Some(pos);
    }
    // LAT_WHEELS / LAT_STEER / LAT_TORQUE=s: the inputs' latencies [s].
    if let Some(v) = env_f64("LAT_WHEELS") {
        cfg.sensors.wheel_speed_latency = v;
    }
    if let Some(v) = env_f64("LAT_STEER") {
        cfg.sensors.steering_latency = v;
    }
    if let Some(v) = env_f64("LAT_TORQUE") {
        cfg.sensors.torque_latency = v;
    }
}

/// `COMPENSATE`: each delayed input read at the sample its latency later, as `dekf replay`'s
/// `[latency]` does by shifting the messages' times (whole samples; the last samples keep
/// the last reading).
pub fn undo_latencies(run: &mut dekf_core::sim::SimRun) {
    let spec = run.config.sensors.clone();
    let rate = run.config.rate_hz;
    // Latencies are at most 0.25 s (SensorSpec::validate): a few samples.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let shift = |lat: f64| (lat * rate).round() as usize;
    let (nw, ns, nt) =
        (shift(spec.wheel_speed_latency), shift(spec.steering_latency), shift(spec.torque_latency));
    let n = run.records.len();
    for k in 0..n {
        let at = |d: usize| (k + d).min(n - 1);
        let (w, s, t) = (
            run.records[at(nw)].wheel_speeds,
            run.records[at(ns)].steering_wheel_angle,
            run.records[at(nt)].wheel_torques,
        );
        let r = &mut run.records[k];
        (r.wheel_speeds, r.steering_wheel_angle, r.wheel_torques) = (w, s, t);
    }
}

/// Environment variable `name` as a position `x,y,z` [m], if it is set and parses.
pub fn env_xyz(name: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = std::env::var(name)
        .ok()?
        .split(',')
        .map(|c| c.trim().parse().ok())
        .collect::<Option<_>>()?;
    <[f64; 3]>::try_from(v).ok()
}

/// The estimator's model with the environment's knobs.
pub fn estimator_model() -> FourDof<f64> {
    let mut model = FourDof::<f64>::thesis_van();
    if let Some(v) = env_f64("FRS") {
        model.vehicle.front_roll_share = v;
    }
    if let Some(m) =
        std::env::var("SLIP").ok().and_then(|s| dekf_core::tire::SlipMode::from_name(&s))
    {
        model.vehicle.slip_mode = m;
    }
    if env_set("RELAXMODEL") {
        model.vehicle.lateral_relaxation = true;
    }
    if env_set("NORELAX") {
        model.vehicle.lateral_relaxation = false;
    }
    if let Some(k) = env_f64("RELAXEST") {
        // The estimator's relaxation lengths times k (sigma = |K_ya| / LATERAL_STIFFNESS).
        model.tire.coeffs.lateral_stiffness /= k;
    }
    // NOLONRELAX: the estimator's longitudinal tyre relaxation off; LONRELAXEST=k: its
    // relaxation lengths times k.
    if env_set("NOLONRELAX") {
        model.vehicle.longitudinal_relaxation = false;
    }
    if let Some(k) = env_f64("LONRELAXEST") {
        model.tire.coeffs.longitudinal_stiffness /= k;
    }
    if let Some(v) = env_f64("STEERLAG") {
        model.vehicle.steering_lag = v;
    }
    // NORREFF_EST: the model's wheels roll at its wheel radius, not the tyre's effective
    // rolling radius of their load (VehicleParams::effective_rolling_radius).
    if env_set("NORREFF_EST") {
        model.vehicle.effective_rolling_radius = false;
    }
    // RWEST=k: the model's rolling radius times k (a rolling radius the estimator has wrong):
    // its wheel radius, and the tyre's free radius (Q_RE0) when it rolls at the tyre's.
    if let Some(k) = env_f64("RWEST") {
        model.vehicle.wheel_radius *= k;
        model.tire.coeffs.q_re0 *= k;
    }
    // IMU_EST=x,y,z: where the estimator's model puts the IMU (VehicleParams::imu_position).
    if let Some(pos) = env_xyz("IMU_EST") {
        model.vehicle.imu_position = Some(pos);
    }
    if let Some(k) = env_f64("DRAG") {
        model.vehicle.drag_area *= k;
    }
    if let Some(k) = env_f64("FROLL") {
        model.vehicle.rolling_resistance *= k;
    }
    if env_set("THESISFORM") {
        model.vehicle.form = dekf_core::vehicle::ModelForm::Thesis;
    }
    if let Some(n) = std::env::var("LTI").ok().and_then(|v| v.parse().ok()) {
        model.vehicle.load_transfer_iterations = n;
    }
    model
}

/// The estimator's settings (the thesis van's defaults) with the environment's knobs (listed in
/// the `validate` example's docs).
pub fn estimator_settings() -> VehicleSettings<f64> {
    let mut settings = VehicleSettings::<f64>::thesis_van();
    if let Some(v) = env_f64("AXMIN") {
        settings.excitation.ax_min = v;
    }
    if let Some(v) = env_f64("RAX") {
        settings.noise.ax = v;
    }
    if let Some(v) = env_f64("RAY") {
        settings.noise.ay = v;
    }
    if let Some(v) = env_f64("MINSPEED") {
        settings.excitation.min_speed = v;
    }
    if let Some(v) = env_f64("AYMIN") {
        settings.excitation.ay_min = v;
    }
    if let Some(v) = env_f64("QSS") {
        for q in settings.qs.iter_mut() {
            *q *= v;
        }
    }
    // PSTD0=k: the parameters' prior standard deviations times k (PSTD0_M: the mass's only);
    // PWALK0=k: their initial random walk times k.
    if let Some(k) = env_f64("PSTD0") {
        settings.param_std0 = settings.param_std0.map(|s| s * k);
    }
    if let Some(k) = env_f64("PSTD0_M") {
        settings.param_std0[0] *= k;
    }
    if let Some(k) = env_f64("PWALK0") {
        settings.param_walk0 = settings.param_walk0.map(|s| s * k);
    }
    // QSI=i:k: the state process noise's component i times k.
    if let Some((i, k)) = std::env::var("QSI").ok().and_then(|w| {
        let (i, k) = w.split_once(':')?;
        Some((i.parse::<usize>().ok()?, k.parse::<f64>().ok()?))
    }) {
        settings.qs[i] *= k;
    }
    if let Some(v) = env_f64("PRS") {
        settings.param_r_scale = v;
    }
    if let Some(v) = env_f64("KROLL") {
        settings.load_shape.k_roll_sq = v;
    }
    if let Some(v) = env_f64("KYAW") {
        settings.load_shape.k_yaw_sq = v;
    }
    if env_set("NOSHARE") {
        settings.roll_share = None;
    }
    if let Some(r) = settings.roll_share.as_mut() {
        if let Some(v) = env_f64("SHARE_STD") {
            r.std0 = v;
        }
    }
    // RRSCALE=std: the rolling-radius scale estimated with that prior std (RollingRadius);
    // RR_MINSPEED, RR_AX (the ax channel informs it too).
    if let Some(v) = env_f64("RRSCALE") {
        let mut r = dekf_core::filter::RollingRadius { std0: v, ..Default::default() };
        if let Some(m) = env_f64("RR_MINSPEED") {
            r.min_speed = m;
        }
        if env_set("RR_AX") {
            r.channels = [true; dekf_core::vehicle::state::NY];
        }
        // RR_CH=bits: which channels inform it, in the order yaw_rate, ay, roll_rate, ax.
        if let Ok(bits) = std::env::var("RR_CH") {
            for (c, b) in r.channels.iter_mut().zip(bits.chars()) {
                *c = b == '1';
            }
        }
        settings.rolling_radius = Some(r);
    }
    if let Some(f) = env_f64("WALKMIN") {
        settings.param_walk_min = settings.param_walk0.map(|w| w * f);
    }
    if env_set("ONESTEP") {
        settings.param_jacobian = dekf_core::filter::ParamJacobian::OneStep;
    }
    if env_set("ABIAS") {
        settings.accel_bias = Some(dekf_core::filter::AccelBias::default());
    }
    if env_set("NOABIAS") {
        settings.accel_bias = None;
    }
    if let Some(b) = settings.accel_bias.as_mut() {
        if let Some(v) = env_f64("ABIAS_STD0") {
            b.std0 = v;
        }
        if let Some(v) = env_f64("ABIAS_WALK") {
            b.walk = v;
        }
    }
    if env_set("NOSLIPAX") {
        settings.slip_ax_params = false;
    }
    if env_set("SLIPAX") {
        settings.slip_ax_params = true;
    }
    if env_set("NOCONSIDER") {
        settings.consider_params = false;
    }
    if env_set("NOTORQUE") {
        settings.drive_torque = None;
    }
    if let Some(d) = settings.drive_torque.as_mut() {
        if let Some(v) = env_f64("TORQUE_REL") {
            d.rel_std = v;
        }
        if let Some(v) = env_f64("TORQUE_MINSPEED") {
            d.min_speed = v;
        }
        if let Some(v) = env_f64("TORQUE_MINACC") {
            d.min_accel = v;
        }
        if env_set("TORQUE_NOBRAKE") {
            d.braking = false;
        }
        if env_set("GAIN") {
            d.gain = Some(dekf_core::filter::TorqueGain::default());
        }
        if env_set("NOGAIN") {
            d.gain = None;
        }
        if let Some(g) = d.gain.as_mut() {
            if env_set("GAIN_CONSIDER") {
                g.estimate = false;
            }
            if let Some(v) = env_f64("GAIN_STD_SCALE") {
                g.drive_std *= v;
                g.brake_std *= v;
            }
        }
    }
    if env_set("SHARED") {
        settings.linearization = dekf_core::filter::StepLinearization::Shared;
    }
    if env_set("SEPARATE") {
        settings.linearization = dekf_core::filter::StepLinearization::Separate;
    }
    if env_set("INDEP") {
        settings.coupling = dekf_core::filter::Coupling::Independent;
    }
    settings
}

/// What the estimator is told of the road: `ROADIN=truth` (a perfect map) or `ROADIN=map`
/// with `ROADIN_BANK_SCALE` (relative), `ROADIN_BANK_OFFSET` and `ROADIN_GRADE_OFFSET` [rad]
/// (default 0); unset: nothing (the level-road model).
pub fn road_knowledge() -> dekf_core::sim::validation::RoadKnowledge {
    use dekf_core::sim::validation::RoadKnowledge;
    match std::env::var("ROADIN").as_deref() {
        Ok("truth") => RoadKnowledge::Truth,
        Ok("map") => RoadKnowledge::Map {
            bank_scale: env_f64("ROADIN_BANK_SCALE").unwrap_or(0.0),
            bank_offset: env_f64("ROADIN_BANK_OFFSET").unwrap_or(0.0),
            grade_offset: env_f64("ROADIN_GRADE_OFFSET").unwrap_or(0.0),
        },
        _ => RoadKnowledge::None,
    }
}
