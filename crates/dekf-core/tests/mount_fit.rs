//! The IMU's mounting found from a drive ([`dekf_core::vehicle::MountFit`]) on the truth
//! simulator's logs: a turned IMU read in its own axes, with the simulator's sensor noise and
//! biases, the body's roll and pitch under load and the tyres' slip (nothing of the fit's
//! regression model). The limits are the measured errors over 10 seeds (docs/diagnosis.md
//! section 24) with a margin; every error must also lie within 3 of the fit's own standard
//! deviations, so that an angle the log does not show is reported as such.
#![cfg(feature = "sim")]
#![allow(clippy::unwrap_used)]

use dekf_core::sim::road::{DesignedRoad, RoadSpec};
use dekf_core::sim::{simulate, LoadCase, Maneuver, SimConfig};
use dekf_core::vehicle::{ImuRotation, MountEstimate, MountFit, MountFitSettings, VehicleParams};

/// A bracket's misalignment of a degree or two on every axis.
const MOUNT: ImuRotation = ImuRotation { roll: 0.0175, pitch: -0.026, yaw: 0.044 };

fn fit(maneuver: &str, load: LoadCase, seed: u64, road: RoadSpec) -> MountEstimate {
    let mut cfg = SimConfig::new(Maneuver::from_name(maneuver).unwrap(), load, seed);
    cfg.sensors.imu_rotation = MOUNT;
    cfg.road = road;
    let run = simulate(&cfg).unwrap();
    let mut fit =
        MountFit::new(MountFitSettings::new(VehicleParams::<f64>::default().wheel_radius)).unwrap();
    for rec in &run.records {
        let i = &rec.imu;
        // The simulator logs all six axes of a turned IMU.
        let (az, q) = (i.az.unwrap(), i.pitch_rate.unwrap());
        fit.push(rec.t, [i.ax, i.ay, az], [i.roll_rate, q, i.yaw_rate], rec.wheel_speeds);
    }
    fit.finish().unwrap()
}

/// The errors `[roll, pitch, yaw]` [deg], each checked against 3 of its standard deviations.
fn errors(what: &str, e: &MountEstimate) -> [f64; 3] {
    let err: [f64; 3] =
        core::array::from_fn(|i| (e.rotation.to_array()[i] - MOUNT.to_array()[i]).to_degrees());
    let std = e.std.map(f64::to_degrees);
    for i in 0..3 {
        assert!(err[i].abs() <= 3.0 * std[i], "{what}: errors {err:?} deg against std {std:?}");
    }
    err
}

#[test]
fn a_route_shows_the_pitch_to_a_tenth_of_a_degree_at_every_load() {
    for (name, load) in
        [("unladen", LoadCase::Unladen), ("load 1", LoadCase::Load1), ("load 2", LoadCase::Load2)]
    {
        let e = fit("route", load, 1, RoadSpec::Level);
        let [roll, pitch, yaw] = errors(name, &e);
        // Measured over 10 seeds: pitch within 0.02 / 0.09 / 0.02 deg, roll 0.05 / 0.2 / 0.06,
        // yaw 0.13 / 0.34 / 0.18.
        assert!(pitch.abs() < 0.15, "{name}: pitch off by {pitch} deg");
        assert!(roll.abs() < 0.4 && yaw.abs() < 0.5, "{name}: roll {roll}, yaw {yaw} deg");
        // The pitch is known to better than the 0.25 deg `dekf calibrate-imu` calls
        // determined.
        assert!(e.std[1].to_degrees() < 0.25, "{name}: pitch std {:?}", e.std);
        // A level road: gravity at zero acceleration is level in the found axes, to the
        // accelerometer's bias (0.02 m/s^2, 0.1 deg) and the fit.
        let [grade, bank] = e.zero_acceleration_attitude.map(f64::to_degrees);
        assert!(grade.abs() < 0.5 && bank.abs() < 0.5, "{name}: grade {grade}, bank {bank}");
    }
}

#[test]
fn a_graded_and_banked_road_is_not_taken_for_a_turned_imu() {
    // Grades rolling +-5 % (2.9 deg), a 2 % crossfall, up to 6 % in the curves.
    let e = fit("route", LoadCase::Load2, 2, RoadSpec::Designed(DesignedRoad::default()));
    // The curves' superelevation, which the van brakes into, moves gravity's share along y
    // with a_x: the yaw's standard deviation counts the two axes' misfit it makes.
    let [roll, pitch, yaw] = errors("designed road", &e);
    // Measured over 10 seeds: pitch within 0.13 deg, roll 0.38, yaw 0.67.
    assert!(pitch.abs() < 0.2, "pitch off by {pitch} deg");
    assert!(roll.abs() < 0.5 && yaw.abs() < 1.0, "roll {roll}, yaw {yaw} deg");
    // The crossfall (right side down) shows as gravity's bank, not as the IMU's roll.
    let bank = e.zero_acceleration_attitude[1].to_degrees();
    assert!(bank > 0.5, "bank {bank} deg");
}

#[test]
fn a_lane_change_alone_does_not_claim_a_pitch_it_cannot_see() {
    // The double lane change corners hard and hardly brakes: the roll and yaw show, the
    // pitch does not (it needs braking or accelerating), and the fit says so.
    for (name, load) in [("unladen", LoadCase::Unladen), ("load 2", LoadCase::Load2)] {
        let e = fit("dlc", load, 1, RoadSpec::Level);
        let [roll, _, yaw] = errors(name, &e);
        assert!(e.std[1].to_degrees() > 0.25, "{name}: pitch std {:?} deg", e.std);
        assert!(roll.abs() < 1.5 && yaw.abs() < 1.0, "{name}: roll {roll}, yaw {yaw} deg");
    }
}
