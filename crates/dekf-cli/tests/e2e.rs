//! End-to-end tests of the built `dekf` binary: logs are written in the test (both forms),
//! the binary replays them, and the outputs are read back. Every bad input of the CLI issue
//! has a test that builds the bad file here.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::cast_precision_loss)]

use dekf_cli::cli::CompressionArg;
use dekf_cli::log::json::{
    self as schema, ImuMsg, RoadMsg, Stamp, SteeringMsg, WheelSpeedsMsg, WheelTorquesMsg,
};
use dekf_cli::log::ros2;
use dekf_cli::log::write::McapOut;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dekf() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dekf"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dekf-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("run dekf")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A steady, straight JSON-form log: `n` samples at 100 Hz, 20 m/s, with hooks to break it.
struct JsonLog {
    imu: bool,
    wheels: bool,
    steering: bool,
    imu_schema: &'static str,
    /// Per sample: time offset [ns] to add (to make time go backwards, or a gap).
    time_offset: Box<dyn Fn(usize) -> i64>,
}

impl Default for JsonLog {
    fn default() -> Self {
        Self {
            imu: true,
            wheels: true,
            steering: true,
            imu_schema: schema::IMU_SCHEMA,
            time_offset: Box::new(|_| 0),
        }
    }
}

impl JsonLog {
    fn write(&self, path: &Path, n: usize) {
        self.write_with(path, n, CompressionArg::Zstd);
    }

    fn write_with(&self, path: &Path, n: usize, compression: CompressionArg) {
        let mut out = McapOut::create_with(path, compression).unwrap();
        let sch = |s: &str| schema::schema(s).unwrap_or(serde_json::json!({}));
        let imu = out
            .json_channel("/imu", self.imu_schema, &sch(schema::IMU_SCHEMA), BTreeMap::new())
            .unwrap();
        let wh = out
            .json_channel(
                "/wheel_speeds",
                schema::WHEELS_SCHEMA,
                &sch(schema::WHEELS_SCHEMA),
                BTreeMap::new(),
            )
            .unwrap();
        let st = out
            .json_channel(
                "/steering",
                schema::STEERING_SCHEMA,
                &sch(schema::STEERING_SCHEMA),
                BTreeMap::new(),
            )
            .unwrap();
        let w = 20.0 / 0.35;
        for k in 0..n {
            let t = (1_000_000_000 + 10_000_000 * k as i64 + (self.time_offset)(k)) as u64;
            let ts = Stamp::from_nanos(t);
            if self.wheels {
                out.write_json(
                    wh,
                    t,
                    &WheelSpeedsMsg { timestamp: ts, fl: w, fr: w, rl: w, rr: w },
                )
                .unwrap();
            }
            if self.steering {
                out.write_json(st, t, &SteeringMsg { timestamp: ts, steering_wheel_angle: 0.0 })
                    .unwrap();
            }
            if self.imu {
                out.write_json(
                    imu,
                    t,
                    &ImuMsg {
                        timestamp: ts,
                        ax: Some(0.0),
                        ay: Some(0.0),
                        roll_rate: Some(0.0),
                        yaw_rate: Some(0.0),
                        az: None,
                        pitch_rate: None,
                    },
                )
                .unwrap();
            }
        }
        out.commit().unwrap();
    }
}

/// A steady, straight JSON-form log of 100 samples at 100 Hz and 20 m/s (IMU, wheel speeds,
/// steering) with one more channel `topic` of schema `name`, whose message of sample `k` at
/// time `t` (stamp `ts`) `extra(out, channel, t, ts, k)` writes.
fn straight_log_with(
    path: &Path,
    topic: &str,
    name: &str,
    mut extra: impl FnMut(&mut McapOut, u16, u64, Stamp, u64),
) {
    let mut out = McapOut::create(path).unwrap();
    let sch = |s: &str| schema::schema(s).unwrap_or(serde_json::json!({}));
    let ch = |out: &mut McapOut, topic: &str, name: &str| {
        out.json_channel(topic, name, &sch(name), BTreeMap::new()).unwrap()
    };
    let imu = ch(&mut out, "/imu", schema::IMU_SCHEMA);
    let wh = ch(&mut out, "/wheel_speeds", schema::WHEELS_SCHEMA);
    let st = ch(&mut out, "/steering", schema::STEERING_SCHEMA);
    let more = ch(&mut out, topic, name);
    let w = 20.0 / 0.35;
    for k in 0..100u64 {
        let t = 1_000_000_000 + 10_000_000 * k;
        let ts = Stamp::from_nanos(t);
        out.write_json(wh, t, &WheelSpeedsMsg { timestamp: ts, fl: w, fr: w, rl: w, rr: w })
            .unwrap();
        out.write_json(st, t, &SteeringMsg { timestamp: ts, steering_wheel_angle: 0.0 }).unwrap();
        extra(&mut out, more, t, ts, k);
        let imu_msg = ImuMsg {
            timestamp: ts,
            ax: Some(0.0),
            ay: Some(0.0),
            roll_rate: Some(0.0),
            yaw_rate: Some(0.0),
            az: None,
            pitch_rate: None,
        };
        out.write_json(imu, t, &imu_msg).unwrap();
    }
    out.commit().unwrap();
}

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Reads an MCAP back: topics -> message count, and checks every JSON message parses.
fn read_back(path: &Path) -> BTreeMap<String, usize> {
    let data = std::fs::read(path).unwrap();
    let mut counts = BTreeMap::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        if m.channel.message_encoding == "json" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            assert!(v.get("timestamp").is_some(), "{}", m.channel.topic);
        }
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
    }
    counts
}

/// Replays `log` into `dir` under `name` with the extra arguments `extra`, which must succeed;
/// returns the summary (`--summary-json`) and the run's output.
fn replay_summary(
    dir: &Path,
    log: &Path,
    name: &str,
    extra: &[&str],
) -> (serde_json::Value, Output) {
    let js = dir.join(format!("{name}.json"));
    let o = run(dekf()
        .arg("replay")
        .arg(log)
        .arg("-o")
        .arg(dir.join(format!("{name}.out.mcap")))
        .arg("--summary-json")
        .arg(&js)
        .args(extra));
    assert!(o.status.success(), "{}", stderr(&o));
    (summary(&js), o)
}

/// Replays `log` into `dir` under `name` (with the vehicle file `vehicle`, if any) and returns
/// the summary's final value of parameter `param`.
fn replayed_param(dir: &Path, log: &Path, vehicle: Option<&Path>, name: &str, param: &str) -> f64 {
    let js = dir.join(format!("{name}.json"));
    let mut cmd = dekf();
    cmd.arg("replay").arg(log).arg("-o").arg(dir.join(format!("{name}.out.mcap")));
    if let Some(v) = vehicle {
        cmd.arg("--vehicle").arg(v);
    }
    let o = run(cmd.arg("--summary-json").arg(&js));
    assert!(o.status.success(), "{}", stderr(&o));
    summary(&js)["params"][param]["value"].as_f64().unwrap()
}

/// Replays `log` with the vehicle file `vehicle` into `out`, which must be refused (exit 1)
/// without leaving `out`; returns the error text.
fn refused_replay(log: &Path, vehicle: &Path, out: &Path) -> String {
    let o = run(dekf().arg("replay").arg(log).arg("--vehicle").arg(vehicle).arg("-o").arg(out));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.exists());
    stderr(&o)
}

/// `DIR/NAME.toml`: the printed default configuration `defaults` with `line` added to its
/// `[vehicle]` section.
fn vehicle_file_with(dir: &Path, defaults: &str, line: &str, name: &str) -> PathBuf {
    let toml = dir.join(format!("{name}.toml"));
    std::fs::write(&toml, defaults.replacen("[vehicle]\n", &format!("[vehicle]\n{line}\n"), 1))
        .unwrap();
    toml
}

fn no_leftovers(dir: &Path, except: &[&str]) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(except.contains(&name.as_str()), "unexpected file left behind: {name}");
    }
}

#[test]
fn simulate_then_replay_json_and_ros2_forms() {
    let d = tmpdir("sim");
    for form in ["json", "ros2"] {
        let log = d.join(format!("dlc-{form}.mcap"));
        let o = run(dekf()
            .args([
                "simulate",
                "--maneuver",
                "dlc",
                "--load",
                "load2",
                "--seed",
                "3",
                "--format",
                form,
                "-o",
            ])
            .arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        let o = run(dekf().arg("info").arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stdout(&o).contains("all inputs present; truth channel present"), "{}", stdout(&o));
        let out = d.join(format!("dlc-{form}.out.mcap"));
        let js = d.join(format!("dlc-{form}.json"));
        let csv = d.join(format!("dlc-{form}.csv"));
        let o = run(dekf()
            .arg("replay")
            .arg(&log)
            .arg("-o")
            .arg(&out)
            .arg("--summary-json")
            .arg(&js)
            .arg("--csv")
            .arg(&csv));
        assert!(o.status.success(), "{}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains("against the truth channel"), "{text}");
        let s = summary(&js);
        assert!(s["steps"].as_u64().unwrap() > 1000);
        for p in ["mass", "b", "hs", "iz", "ix"] {
            assert!(s["params"][p]["value"].as_f64().unwrap().is_finite());
            assert!(s["params"][p]["std"].as_f64().unwrap() > 0.0);
        }
        assert!(s["rms_vs_truth"]["yaw_rate"].as_f64().unwrap() < 0.05, "{}", s["rms_vs_truth"]);
        let counts = read_back(&out);
        for t in
            ["/dekf/state", "/dekf/params", "/dekf/innovation", "/dekf/status", "/imu", "/truth"]
        {
            assert!(counts.get(t).copied().unwrap_or(0) > 1000, "{t}: {counts:?}");
        }
        let lines = std::fs::read_to_string(&csv).unwrap().lines().count();
        assert_eq!(lines as u64, s["steps"].as_u64().unwrap() + 1);
    }
    // Both forms carry the same data: the same estimates.
    let a = summary(&d.join("dlc-json.json"));
    let b = summary(&d.join("dlc-ros2.json"));
    for p in ["mass", "b", "hs"] {
        let (x, y) =
            (a["params"][p]["value"].as_f64().unwrap(), b["params"][p]["value"].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{p}: json {x} ros2 {y}");
    }
}

/// A log whose IMU sits off the CoG (`dekf simulate --imu-position`), replayed with the
/// position in the vehicle file (`[vehicle] imu_position`) and without it: with it the mass
/// lands close to the truth, without it far off (measured, DLC with load 1, seed 2: -1.7 %
/// against -26 %); a position in millimetres is refused with the key named.
#[test]
fn an_imu_off_the_cog_is_read_where_the_vehicle_file_puts_it() {
    let d = tmpdir("imu-position");
    let log = d.join("dlc.mcap");
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "load1", "--seed", "2"])
        .args(["--imu-position", "-0.9,0.25,0.1", "-o"])
        .arg(&log));
    assert!(o.status.success(), "{}", stderr(&o));
    let defaults = stdout(&run(dekf().arg("config")));
    assert!(defaults.contains("# imu_position = ["), "{defaults}");
    let with = |line: &str, name: &str| vehicle_file_with(&d, &defaults, line, name);
    let mass_error = |toml: Option<&Path>, name: &str| {
        replayed_param(&d, &log, toml, name, "mass") / 3700.0 - 1.0
    };
    let placed = with("imu_position = [-0.9, 0.25, 0.1]", "placed");
    let (configured, ignored) = (mass_error(Some(&placed), "placed"), mass_error(None, "ignored"));
    eprintln!("mass error: IMU position configured {configured:+.4}, ignored {ignored:+.4}");
    assert!(configured.abs() < 0.03, "configured {configured}");
    assert!(ignored.abs() > 0.1, "ignored {ignored}");
    let mm = with("imu_position = [-900.0, 250.0, 100.0]", "mm");
    let e = refused_replay(&log, &mm, &d.join("mm.out.mcap"));
    assert!(e.contains("[vehicle] imu_position"), "{e}");
}

/// A log from an IMU whose axes are turned on the body (`dekf simulate --imu-rotation`), in
/// both forms: replayed with the rotation in the vehicle file (`[vehicle] imu_rotation`) the
/// estimates are those of the aligned IMU's log (the same noise, read in other axes), without
/// it they are off (measured, DLC with load 1, seed 1, mounted 1.1 deg rolled, 2 deg pitched
/// nose up and 2.9 deg yawed: mass -0.0 % from the aligned log's against -4.5 % off; facing
/// backwards: the filter reads the roll rate reversed and the mass is 15 % off). An angle in
/// degrees is refused with the key named.
#[test]
fn a_turned_imu_is_read_in_the_axes_the_vehicle_file_gives() {
    let d = tmpdir("imu-rotation");
    let defaults = stdout(&run(dekf().arg("config")));
    assert!(defaults.contains("# imu_rotation = ["), "{defaults}");
    let with = |line: &str, name: &str| vehicle_file_with(&d, &defaults, line, name);
    let simulate = |name: &str, rotation: Option<&str>, format: &str| {
        let log = d.join(format!("{name}.mcap"));
        let mut c = dekf();
        c.args(["simulate", "--maneuver", "dlc", "--load", "load1", "--format", format]);
        if let Some(r) = rotation {
            c.arg(format!("--imu-rotation={r}"));
        }
        let o = run(c.arg("-o").arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        log
    };
    for format in ["json", "ros2"] {
        let aligned = simulate(&format!("aligned-{format}"), None, format);
        let reference = replayed_param(&d, &aligned, None, "aligned", "mass");
        for (name, rot) in [("misaligned", "0.02,-0.035,0.05"), ("backwards", "0,0,3.14159265")] {
            let log = simulate(&format!("{name}-{format}"), Some(rot), format);
            if format == "json" {
                // `dekf info` says whether the IMU's messages carry all six axes.
                let axes = |log: &Path| stdout(&run(dekf().arg("info").arg(log)));
                assert!(axes(&log).contains("IMU axes: all six in every sample"));
                assert!(axes(&aligned).contains("(no az, pitch_rate"), "{}", axes(&aligned));
            }
            let toml = with(&format!("imu_rotation = [{rot}]"), name);
            let configured = replayed_param(&d, &log, Some(&toml), name, "mass") / reference - 1.0;
            let ignored = replayed_param(&d, &log, None, name, "mass") / reference - 1.0;
            eprintln!(
                "{format} {name}: mass against the aligned IMU's {reference:.1} kg: rotation \
                 configured {configured:+.4}, ignored {ignored:+.4}"
            );
            assert!(configured.abs() < 0.01, "{format} {name}: configured {configured}");
            assert!(ignored.abs() > 0.03, "{format} {name}: ignored {ignored}");
        }
    }
    // A JSON-form log without az and pitch_rate, read as from a pitched IMU: the body's ax
    // needs the IMU's z, so it is missing at every sample, and the replay says why.
    let pitched = with("imu_rotation = [0.0, 0.02, 0.0]", "pitched");
    let js = d.join("pitched.json");
    let o = run(dekf()
        .arg("replay")
        .arg(d.join("aligned-json.mcap"))
        .arg("--vehicle")
        .arg(&pitched)
        .arg("-o")
        .arg(d.join("pitched.out.mcap"))
        .arg("--summary-json")
        .arg(&js)
        .arg("--quiet"));
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("lack the z specific force or the y rate (az, pitch_rate)"), "{e}");
    let s = summary(&js);
    assert_eq!(s["rejected"]["missing_ax"], s["steps"], "{s}");
    assert_eq!(s["rejected"]["missing_ay"], 0, "{s}");
    let degrees = with("imu_rotation = [0.0, 0.0, 180.0]", "degrees");
    let log = d.join("aligned-json.mcap");
    let e = refused_replay(&log, &degrees, &d.join("degrees.out.mcap"));
    assert!(e.contains("[vehicle] imu_rotation") && e.contains("radians, not degrees"), "{e}");
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "load1", "--imu-rotation=0,0,180"])
        .arg("-o")
        .arg(d.join("never.mcap")));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!d.join("never.mcap").exists());
}

/// `dekf calibrate-imu` on a route from an IMU turned by a bracket's degree or two, in both
/// forms: the angles it finds (and writes with `--json`) are the simulator's to a tenth of a
/// degree in pitch, and the replay with the line it prints weighs the van as the replay with
/// the true mounting does. A log whose IMU has four axes, a missing file, or an output over
/// the input are refused without output; a lone lane change says the pitch is not determined.
#[test]
fn calibrate_imu_finds_a_turned_imu_and_says_what_a_log_cannot_show() {
    let d = tmpdir("calibrate-imu");
    let defaults = stdout(&run(dekf().arg("config")));
    let truth = [0.0175, -0.026, 0.044];
    let rot = format!("--imu-rotation={},{},{}", truth[0], truth[1], truth[2]);
    for format in ["json", "ros2"] {
        let log = d.join(format!("route-{format}.mcap"));
        let o = run(dekf()
            .args(["simulate", "--maneuver", "route", "--load", "load2", "--seed", "3"])
            .args(["--format", format, &rot, "-o"])
            .arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        let js = d.join(format!("cal-{format}.json"));
        let o = run(dekf().arg("calibrate-imu").arg(&log).arg("--json").arg(&js));
        assert!(o.status.success(), "{}", stderr(&o));
        let report = stdout(&o);
        let c = summary(&js);
        let found: Vec<f64> = ["roll", "pitch", "yaw"]
            .iter()
            .map(|k| c["imu_rotation"][k]["value"].as_f64().unwrap())
            .collect();
        let err: Vec<f64> = found.iter().zip(truth).map(|(f, t)| (f - t).to_degrees()).collect();
        eprintln!("{format}: found {found:?}, errors {err:?} deg\n{report}");
        assert!(err[1].abs() < 0.15 && err[0].abs() < 0.5 && err[2].abs() < 0.5, "{err:?}");
        for k in ["roll", "pitch", "yaw"] {
            assert_eq!(c["imu_rotation"][k]["determined"], true, "{c}");
        }
        // The printed line is the JSON's suggestion, and a vehicle file with it replays the
        // log as one with the true mounting does (and unlike one without).
        let line = report.lines().find(|l| l.starts_with("imu_rotation = [")).unwrap();
        let line = line.split('#').next().unwrap().trim();
        let suggested: Vec<f64> =
            c["suggested"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(suggested.iter().zip(&found).all(|(s, f)| (s - f).abs() < 1e-12));
        let found_toml = vehicle_file_with(&d, &defaults, line, &format!("found-{format}"));
        let true_toml = vehicle_file_with(
            &d,
            &defaults,
            &format!("imu_rotation = [{}, {}, {}]", truth[0], truth[1], truth[2]),
            &format!("true-{format}"),
        );
        let mass = |toml: Option<&Path>, name: &str| {
            replayed_param(&d, &log, toml, &format!("{name}-{format}"), "mass")
        };
        let (m_found, m_true, m_ignored) = (
            mass(Some(&found_toml), "found"),
            mass(Some(&true_toml), "true"),
            mass(None, "ignored"),
        );
        eprintln!("{format}: mass {m_found:.1} kg found, {m_true:.1} true, {m_ignored:.1} ignored");
        assert!((m_found / m_true - 1.0).abs() < 0.003, "{m_found} against {m_true}");
        assert!((m_ignored / m_true - 1.0).abs() > 0.01, "{m_ignored} against {m_true}");
        // `dekf replay --calibrate-imu` does both in one run: the same angles (the printed
        // line rounds them to 1e-6 rad), the same mass, the calibration in the summary.
        let (s, o) = replay_summary(&d, &log, &format!("auto-{format}"), &["--calibrate-imu"]);
        assert!(stdout(&o).contains("IMU mounting found from the log (--calibrate-imu)"));
        let m_auto = s["params"]["mass"]["value"].as_f64().unwrap();
        assert!((m_auto / m_found - 1.0).abs() < 1e-4, "{m_auto} against {m_found}");
        assert_eq!(s["imu_calibration"]["suggested"], c["suggested"], "{s}");
    }
    // A lane change alone: the pitch is not determined, and the suggestion keeps the
    // configured (here the default, zero) pitch.
    let dlc = d.join("dlc.mcap");
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "unladen", &rot, "-o"])
        .arg(&dlc));
    assert!(o.status.success(), "{}", stderr(&o));
    let js = d.join("dlc.json");
    let o = run(dekf().arg("calibrate-imu").arg(&dlc).arg("--json").arg(&js));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("NOT determined by this log (braking and accelerating show it)"));
    let c = summary(&js);
    assert_eq!(c["imu_rotation"]["pitch"]["determined"], false, "{c}");
    assert_eq!(c["suggested"][1], 0.0, "{c}");
    // Refusals: four axes (the default simulated log), a missing log, the input as output.
    let four = d.join("four.mcap");
    let o =
        run(dekf().args(["simulate", "--maneuver", "route", "--load", "load2", "-o"]).arg(&four));
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.join("four.json");
    let o = run(dekf().arg("calibrate-imu").arg(&four).arg("--json").arg(&out));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no z specific force or y rate (az, pitch_rate)"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let out = d.join("four.out.mcap");
    let o = run(dekf().arg("replay").arg(&four).arg("--calibrate-imu").arg("-o").arg(&out));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--calibrate-imu: "), "{}", stderr(&o));
    assert!(!out.exists());
    let o = run(dekf().arg("calibrate-imu").arg(d.join("absent.mcap")));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("absent.mcap"), "{}", stderr(&o));
    let before = std::fs::read(&dlc).unwrap();
    let o = run(dekf().arg("calibrate-imu").arg(&dlc).arg("--json").arg(&dlc));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("would overwrite the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&dlc).unwrap(), before);
}

/// A turned IMU shows at standstill: gravity alone then reads `ax = -g sin(pitch)`. On the
/// accelerate-and-brake run with load 1 (4 s at standstill), an IMU pitched 1 deg nose down
/// and not configured gets a warning naming about that pitch (measured +1.26 deg: the
/// accelerometer's bias of this seed, -0.044 m/s^2, is in the mean); aligned, or configured,
/// no warning; the summary carries the means.
#[test]
fn a_turned_imu_is_named_at_standstill() {
    let d = tmpdir("standstill");
    let defaults = stdout(&run(dekf().arg("config")));
    let replay = |log: &Path, vehicle: Option<&Path>, name: &str| {
        let js = d.join(format!("{name}.json"));
        let mut c = dekf();
        c.arg("replay").arg(log).arg("-o").arg(d.join(format!("{name}.out.mcap")));
        if let Some(v) = vehicle {
            c.arg("--vehicle").arg(v);
        }
        let o = run(c.arg("--summary-json").arg(&js).arg("--quiet"));
        assert!(o.status.success(), "{}", stderr(&o));
        (stderr(&o), summary(&js))
    };
    let mut logs = Vec::new();
    for (name, rot) in [("aligned", None), ("pitched", Some("0,0.01745,0"))] {
        let log = d.join(format!("{name}.mcap"));
        let mut c = dekf();
        c.args(["simulate", "--maneuver", "accel-brake", "--load", "load1"]);
        if let Some(r) = rot {
            c.arg(format!("--imu-rotation={r}"));
        }
        assert!(run(c.arg("-o").arg(&log)).status.success());
        logs.push(log);
    }
    let (e, s) = replay(&logs[0], None, "aligned");
    assert!(!e.contains("standing still"), "{e}");
    assert!(s["standstill"]["samples"].as_u64().unwrap() >= 200, "{s}");
    assert!(s["standstill"]["mean_ax"].as_f64().unwrap().abs() < 0.1, "{s}");
    let (e, s) = replay(&logs[1], None, "pitched");
    assert!(e.contains("standing still") && e.contains("pitch +0.02"), "{e}");
    assert!((s["standstill"]["mean_ax"].as_f64().unwrap() + 0.17).abs() < 0.06, "{s}");
    let toml = vehicle_file_with(&d, &defaults, "imu_rotation = [0.0, 0.01745, 0.0]", "v");
    let (e, _) = replay(&logs[1], Some(&toml), "configured");
    assert!(!e.contains("standing still"), "{e}");
    // `dekf info` measures the same in the IMU's own axes, before any replay.
    let info = |log: &Path| stdout(&run(dekf().arg("info").arg(log)));
    let (aligned, pitched) = (info(&logs[0]), info(&logs[1]));
    assert!(aligned.contains("standstill: ") && !aligned.contains("standing still"), "{aligned}");
    assert!(pitched.contains("warning: standing still") && pitched.contains("pitch +0.02"));
}

/// A log whose wheel speeds, steering angle and wheel torques are 30 ms older than the IMU
/// samples logged with them (`dekf simulate --latency-*`), replayed with `[latency]` and
/// without: with it `b` lands close to the truth, without it the late steering reads as a
/// CoG further forward (measured, DLC with load 1, seed 2: `b` -0.19 % against -3.02 %). A
/// ROS 2 log's `/joint_states` carries the wheels and the steering in one message, so their
/// latencies must be equal; a latency in milliseconds is refused ("check the unit").
#[test]
fn input_latencies_are_undone_where_the_vehicle_file_gives_them() {
    let d = tmpdir("latency");
    let sim = |form: &str, lat: [&str; 3]| {
        let log = d.join(format!("dlc-{form}.mcap"));
        let o = run(dekf()
            .args(["simulate", "--maneuver", "dlc", "--load", "load1", "--seed", "2"])
            .args(["--latency-wheels", lat[0], "--latency-steering", lat[1]])
            .args(["--latency-torques", lat[2], "--format", form, "-o"])
            .arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        log
    };
    let defaults = stdout(&run(dekf().arg("config")));
    assert!(defaults.contains("# [latency]"), "{defaults}");
    let toml = |name: &str, section: &str| {
        let p = d.join(format!("{name}.toml"));
        std::fs::write(&p, format!("{defaults}\n[latency]\n{section}\n")).unwrap();
        p
    };
    let b_error = |log: &Path, vehicle: Option<&Path>, name: &str| {
        replayed_param(&d, log, vehicle, name, "b") / 1.381 - 1.0
    };
    let json = sim("json", ["0.03", "0.03", "0.03"]);
    let given = toml("given", "wheels = 0.03\nsteering = 0.03\ntorques = 0.03");
    let (undone, ignored) =
        (b_error(&json, Some(&given), "given"), b_error(&json, None, "ignored"));
    eprintln!("b error: latencies undone {undone:+.4}, ignored {ignored:+.4}");
    assert!(undone.abs() < 0.01, "undone {undone}");
    assert!(ignored < -0.02, "ignored {ignored}");
    // One JointState message, two latencies: refused, naming the topic; nothing written.
    let ros = sim("ros2", ["0.03", "0.02", "0.0"]);
    let split = toml("split", "wheels = 0.03\nsteering = 0.02");
    let e = refused_replay(&ros, &split, &d.join("split.out.mcap"));
    assert!(e.contains("/joint_states") && e.contains("[latency] must be equal"), "{e}");
    let ms = toml("ms", "wheels = 30.0");
    let e = refused_replay(&json, &ms, &d.join("ms.out.mcap"));
    assert!(e.contains("[latency] wheels = 30"), "{e}");
}

#[test]
fn default_output_next_to_the_input_and_outputs_only() {
    let d = tmpdir("default-out");
    let log = d.join("run.mcap");
    JsonLog::default().write(&log, 300);
    let o = run(dekf().arg("--quiet").arg("replay").arg(&log).arg("--outputs-only"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).is_empty(), "--quiet prints nothing: {}", stdout(&o));
    let out = d.join("run.dekf.mcap");
    let counts = read_back(&out);
    assert!(!counts.contains_key("/imu"), "{counts:?}");
    assert_eq!(counts["/dekf/state"], 299);
    no_leftovers(&d, &["run.mcap", "run.dekf.mcap"]);
}

#[test]
fn freeze_params_holds_the_initial_guess() {
    let d = tmpdir("freeze");
    let log = d.join("dlc.mcap");
    assert!(run(dekf().args(["simulate", "--maneuver", "dlc", "--load", "load1", "-o"]).arg(&log))
        .status
        .success());
    let js = d.join("s.json");
    let o = run(dekf()
        .arg("replay")
        .arg(&log)
        .arg("--freeze-params")
        .arg("--summary-json")
        .arg(&js)
        .arg("-q"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&js);
    assert_eq!(s["params"]["mass"]["value"].as_f64().unwrap(), 2200.0);
    assert_eq!(s["params"]["b"]["value"].as_f64().unwrap(), 1.3);
}

#[test]
fn not_an_mcap_file_is_an_error_and_leaves_no_output() {
    let d = tmpdir("notmcap");
    let log = d.join("bad.mcap");
    std::fs::write(&log, b"this is not an MCAP file at all").unwrap();
    let o = run(dekf().arg("replay").arg(&log));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("bad.mcap") && e.contains("not a readable MCAP file"), "{e}");
    no_leftovers(&d, &["bad.mcap"]);
}

#[test]
fn no_output_overwrites_the_input_or_another_output() {
    let d = tmpdir("clobber");
    let log = d.join("in.mcap");
    JsonLog::default().write(&log, 50);
    let before = std::fs::read(&log).unwrap();
    let spelled = d.join("sub").join("..").join("in.mcap");
    std::fs::create_dir(d.join("sub")).unwrap();
    let link = d.join("link.mcap");
    std::os::unix::fs::symlink(&log, &link).unwrap();
    let out = d.join("out.mcap");
    for (what, extra, expect) in [
        ("-o, spelled otherwise", vec![spelled.as_os_str()], "the output (-o) would overwrite"),
        ("-o, a link to it", vec![link.as_os_str()], "the output (-o) would overwrite"),
        ("--csv", vec![out.as_os_str(), "--csv".as_ref(), log.as_os_str()], "(--csv) would"),
        (
            "--summary-json",
            vec![out.as_os_str(), "--summary-json".as_ref(), spelled.as_os_str()],
            "(--summary-json) would",
        ),
        (
            "--csv onto -o",
            vec![out.as_os_str(), "--csv".as_ref(), out.as_os_str()],
            "-o and --csv name the same file",
        ),
    ] {
        // `extra`: the -o path, then any more arguments.
        let o = run(dekf().arg("replay").arg(&log).arg("--quiet").arg("-o").args(extra));
        assert_eq!(o.status.code(), Some(1), "{what}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{what}: {}", stderr(&o));
        assert_eq!(std::fs::read(&log).unwrap(), before, "{what}: the input changed");
        no_leftovers(&d, &["in.mcap", "link.mcap", "sub"]);
    }
}

#[test]
fn a_missing_file_and_usage_errors_have_their_exit_codes() {
    let o = run(dekf().args(["replay", "/nonexistent/x.mcap"]));
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent/x.mcap"));
    let o = run(dekf().args(["replay"]));
    assert_eq!(o.status.code(), Some(2));
    let o = run(dekf().args(["frobnicate"]));
    assert_eq!(o.status.code(), Some(2));
    let o = run(dekf().args(["simulate", "--maneuver", "dlc", "--load", "load9", "-o", "x.mcap"]));
    assert_eq!(o.status.code(), Some(2));
    let o = run(dekf().arg("--help"));
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn a_truncated_file_is_read_up_to_the_damage_with_a_warning() {
    let d = tmpdir("trunc");
    let log = d.join("full.mcap");
    // Long enough for several chunks, so that a cut in the middle leaves whole chunks before it.
    JsonLog::default().write(&log, 20_000);
    let bytes = std::fs::read(&log).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let js = d.join("s.json");
    let o = run(dekf()
        .arg("replay")
        .arg(&cut)
        .arg("-o")
        .arg(d.join("out.mcap"))
        .arg("--summary-json")
        .arg(&js));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning") && stderr(&o).contains("reading stopped"),
        "{}",
        stderr(&o)
    );
    let steps = summary(&js)["steps"].as_u64().unwrap();
    assert!(steps > 100 && steps < 19_999, "{steps}");
    read_back(&d.join("out.mcap"));
}

/// The file-level records of an MCAP file: `(offset of the opcode, opcode, length)`.
fn mcap_records(bytes: &[u8]) -> Vec<(usize, u8, u64)> {
    let mut out = Vec::new();
    let mut at = 8; // the magic
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
        out.push((at, bytes[at], len));
        at += 9 + usize::try_from(len).unwrap();
    }
    out
}

/// Replays `log` and checks the outcome of a corrupt file: read up to the damage with a
/// warning (exit 0, an output), or refused (exit 1, no output); never a panic, an abort (a
/// failed allocation of a corrupt length) or a hang.
fn replays_up_to_the_damage_or_refuses(log: &Path, what: &str) {
    let out = log.with_extension("out.mcap");
    let o = run(dekf().arg("replay").arg(log).arg("-o").arg(&out).arg("--quiet"));
    let e = stderr(&o);
    assert!(!e.contains("panicked") && !e.contains("memory allocation"), "{what}: {e}");
    match o.status.code() {
        Some(0) => {
            assert!(e.contains("reading stopped") || e.is_empty(), "{what}: {e}");
            read_back(&out);
            std::fs::remove_file(&out).unwrap();
        }
        Some(1) => {
            assert!(e.contains(&*log.file_name().unwrap().to_string_lossy()), "{what}: {e}");
            assert!(!out.exists(), "{what}: output left behind");
        }
        c => panic!("{what}: exit {c:?} (a signal: an abort), stderr: {e}"),
    }
}

#[test]
fn corrupt_lengths_and_shifted_bytes_are_read_up_to_the_damage_never_allocated() {
    let d = tmpdir("corrupt");
    // Both a compressed log (lengths at file level and in the chunk headers) and an
    // uncompressed one (the records inside the chunks in the clear).
    for (name, compression) in [("zstd", CompressionArg::Zstd), ("plain", CompressionArg::None)] {
        let log = d.join(format!("{name}.mcap"));
        JsonLog::default().write_with(&log, 3000, compression);
        let bytes = std::fs::read(&log).unwrap();
        let records = mcap_records(&bytes);
        assert!(records.iter().filter(|r| r.1 == 0x06).count() >= 2, "{name}: one chunk");
        let bad = d.join(format!("{name}-bad.mcap"));
        let mut cases: Vec<(String, Vec<u8>)> = Vec::new();
        // A record's length far beyond the file, and just beyond its end.
        for (k, &(at, op, _)) in records.iter().enumerate().take(12) {
            for len in [u64::MAX / 3, bytes.len() as u64] {
                let mut b = bytes.clone();
                b[at + 1..at + 9].copy_from_slice(&len.to_le_bytes());
                cases.push((format!("{name}: record {k} (opcode {op:#04x}) length {len}"), b));
            }
        }
        // Each chunk header's uncompressed size, and (uncompressed log) the first record
        // inside each chunk.
        for &(at, _, _) in records.iter().filter(|r| r.1 == 0x06).take(3) {
            let mut b = bytes.clone();
            b[at + 25..at + 33].copy_from_slice(&(u64::MAX / 5).to_le_bytes());
            cases.push((format!("{name}: chunk at {at}, uncompressed size"), b));
            if compression == CompressionArg::None {
                let clen = u32::from_le_bytes(bytes[at + 37..at + 41].try_into().unwrap());
                let first = at + 41 + usize::try_from(clen).unwrap() + 8;
                let mut b = bytes.clone();
                b[first + 1..first + 9].copy_from_slice(&(u64::MAX / 7).to_le_bytes());
                cases.push((format!("{name}: chunk at {at}, its first record's length"), b));
            }
        }
        // Bytes repeated in place (records shifted: lengths read from the middle of data),
        // at offsets of a fixed pseudo-random sequence.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for k in 0..12 {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let at = 8 + usize::try_from(state >> 33).unwrap() % (bytes.len() - 8);
            let n = 1 + usize::try_from((state >> 20) % 97).unwrap();
            let mut b = bytes.clone();
            let copy = b[at..(at + n).min(bytes.len())].to_vec();
            b.splice(at..at, copy);
            cases.push((format!("{name}: {n} bytes repeated at {at} (case {k})"), b));
        }
        for (what, b) in &cases {
            std::fs::write(&bad, b).unwrap();
            replays_up_to_the_damage_or_refuses(&bad, what);
        }
    }
    no_leftovers(&d, &["zstd.mcap", "plain.mcap", "zstd-bad.mcap", "plain-bad.mcap"]);
}

#[test]
fn a_required_topic_missing_is_named() {
    let d = tmpdir("missing");
    let log = d.join("nosteer.mcap");
    JsonLog { steering: false, ..Default::default() }.write(&log, 100);
    let o = run(dekf().arg("replay").arg(&log));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("required topic missing") && e.contains("steering"), "{e}");
    no_leftovers(&d, &["nosteer.mcap"]);
    let log = d.join("noimu.mcap");
    JsonLog { imu: false, ..Default::default() }.write(&log, 100);
    let e = stderr(&run(dekf().arg("replay").arg(&log)));
    assert!(e.contains("no IMU messages on /imu"), "{e}");
    // Remapped topics are honoured: the IMU is looked for where the flag says.
    let log = d.join("ok.mcap");
    JsonLog::default().write(&log, 100);
    let e = stderr(&run(dekf().arg("replay").arg(&log).args(["--topic-imu", "/imu2"])));
    assert!(e.contains("no IMU messages on /imu2"), "{e}");
}

#[test]
fn an_unknown_schema_on_a_mapped_topic_is_named() {
    let d = tmpdir("schema");
    let log = d.join("s.mcap");
    JsonLog { imu_schema: "acme.Accel", ..Default::default() }.write(&log, 50);
    let o = run(dekf().arg("replay").arg(&log));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("/imu") && e.contains("acme.Accel") && e.contains("expected"), "{e}");
}

/// A ROS 2 form log with hooks on the IMU payload and the joint names.
fn ros_log(
    path: &Path,
    n: usize,
    imu_payload: &dyn Fn(usize, Vec<u8>) -> Vec<u8>,
    joints: &[&str],
    nan_at: Option<usize>,
) {
    let mut out = McapOut::create(path).unwrap();
    let imu = out
        .raw_channel(
            "/imu",
            ros2::IMU_SCHEMA_NAME,
            "ros2msg",
            ros2::imu_schema_text().as_bytes(),
            "cdr",
        )
        .unwrap();
    let js = out
        .raw_channel(
            "/joint_states",
            ros2::JOINT_STATE_SCHEMA_NAME,
            "ros2msg",
            ros2::joint_state_schema_text().as_bytes(),
            "cdr",
        )
        .unwrap();
    let w = 20.0 / 0.35;
    for k in 0..n {
        let t = 1_000_000_000 + 10_000_000 * k as u64;
        let header = ros2::Header {
            stamp: ros2::Time::from_nanos(t).unwrap(),
            frame_id: "base_link".into(),
        };
        let nan = nan_at == Some(k);
        let m = ros2::Imu {
            header: header.clone(),
            orientation: [0.0, 0.0, 0.0, 1.0],
            orientation_covariance: [0.0; 9],
            angular_velocity: [0.0, 0.0, 0.0],
            angular_velocity_covariance: [0.0; 9],
            linear_acceleration: [0.0, if nan { f64::NAN } else { 0.0 }, 0.0],
            linear_acceleration_covariance: [0.0; 9],
        };
        let name: Vec<String> = joints.iter().map(|s| s.to_string()).collect();
        let mut velocity = vec![w; joints.len()];
        if nan && !velocity.is_empty() {
            velocity[0] = f64::NAN;
        }
        let j = ros2::JointState {
            header,
            position: vec![0.0; joints.len()],
            velocity,
            name,
            effort: vec![],
        };
        out.write(js, t, &j.encode()).unwrap();
        out.write(imu, t, &imu_payload(k, m.encode())).unwrap();
    }
    out.commit().unwrap();
}

const JOINTS: [&str; 5] = ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr", "steering_wheel"];

#[test]
fn cdr_payload_too_short_and_xcdr2_are_refused_with_the_message_index() {
    let d = tmpdir("cdr");
    let log = d.join("short.mcap");
    ros_log(
        &log,
        50,
        &|k, mut p| {
            if k == 20 {
                p.truncate(100);
            }
            p
        },
        &JOINTS,
        None,
    );
    let o = run(dekf().arg("replay").arg(&log));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("/imu") && e.contains("message #41") && e.contains("too short"), "{e}");
    no_leftovers(&d, &["short.mcap"]);
    let log = d.join("xcdr2.mcap");
    ros_log(
        &log,
        50,
        &|_, mut p| {
            p[1] = 0x07;
            p
        },
        &JOINTS,
        None,
    );
    let e = stderr(&run(dekf().arg("replay").arg(&log)));
    assert!(e.contains("unsupported encapsulation") || e.contains("encapsulation"), "{e}");
}

#[test]
fn a_joint_state_without_the_named_joints_is_refused() {
    let d = tmpdir("joints");
    let log = d.join("arm.mcap");
    ros_log(&log, 20, &|_, p| p, &["shoulder", "elbow"], None);
    let o = run(dekf().arg("replay").arg(&log));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("without the named joints") && e.contains("shoulder"), "{e}");
}

#[test]
fn nan_values_are_skipped_and_counted() {
    let d = tmpdir("nan");
    let log = d.join("nan.mcap");
    ros_log(&log, 200, &|_, p| p, &JOINTS, Some(100));
    let js = d.join("s.json");
    let o = run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&js);
    assert_eq!(s["topics"]["/imu"]["non_finite"], 1, "{}", s["topics"]);
    assert_eq!(s["topics"]["/joint_states"]["non_finite"], 1, "{}", s["topics"]);
    assert_eq!(s["rejected"]["missing_ay"], 1, "{}", s["rejected"]);
    assert_eq!(s["steps"], 199);
}

#[test]
fn time_going_backwards_and_gaps_are_counted() {
    let d = tmpdir("time");
    // Sample 150 is stamped 2 s in the past: beyond the reorder window, skipped as backwards.
    let log = d.join("back.mcap");
    JsonLog {
        time_offset: Box::new(|k| if k == 150 { -2_000_000_000 } else { 0 }),
        ..Default::default()
    }
    .write(&log, 300);
    let js = d.join("b.json");
    assert!(run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"))
        .status
        .success());
    let s = summary(&js);
    assert!(s["topics"]["/imu"]["time_backwards"].as_u64().unwrap() >= 1, "{}", s["topics"]);
    // Within the reorder window (25 ms early, between samples 147 and 148) the sample is put
    // back in order: nothing lost.
    let log = d.join("jitter.mcap");
    JsonLog {
        time_offset: Box::new(|k| if k == 150 { -25_000_000 } else { 0 }),
        ..Default::default()
    }
    .write(&log, 300);
    let js = d.join("j.json");
    assert!(run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"))
        .status
        .success());
    assert_eq!(summary(&js)["topics"]["/imu"]["time_backwards"], 0);
    // A 3 s gap restarts the state filter.
    let log = d.join("gap.mcap");
    JsonLog {
        time_offset: Box::new(|k| if k >= 150 { 3_000_000_000 } else { 0 }),
        ..Default::default()
    }
    .write(&log, 300);
    let js = d.join("g.json");
    assert!(run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"))
        .status
        .success());
    assert_eq!(summary(&js)["rejected"]["state_resets"], 1);
}

#[test]
fn bad_vehicle_configurations_are_refused() {
    let d = tmpdir("toml");
    let log = d.join("ok.mcap");
    JsonLog::default().write(&log, 50);
    let o = run(dekf().arg("config"));
    assert!(o.status.success());
    let default = stdout(&o);
    for (what, from, to, expect) in [
        ("missing key", "roll_damping = 8000.0", "", "roll_damping"),
        ("wrong unit", "wheelbase = 2.7", "wheelbase = 2700.0", "check the unit"),
        ("negative mass", "mass = 2200.0", "mass = -2200.0", "mass"),
        ("b outside the wheelbase", "b = 1.3", "b = 2.9", "inside the wheelbase"),
    ] {
        let p = d.join("v.toml");
        std::fs::write(&p, default.replacen(from, to, 1)).unwrap();
        let o = run(dekf().arg("replay").arg(&log).arg("--vehicle").arg(&p));
        assert_eq!(o.status.code(), Some(1), "{what}");
        let e = stderr(&o);
        assert!(e.contains("v.toml") && e.contains(expect), "{what}: {e}");
    }
    // The printed default itself is accepted.
    let p = d.join("default.toml");
    std::fs::write(&p, &default).unwrap();
    let o = run(dekf().arg("replay").arg(&log).arg("--vehicle").arg(&p).arg("-q"));
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_broken_tire_file_is_refused_with_its_line() {
    let d = tmpdir("tir");
    let log = d.join("ok.mcap");
    JsonLog::default().write(&log, 50);
    let tir = d.join("bad.tir");
    std::fs::write(&tir, "[VERTICAL]\nFNOMIN = 4000\n[DIMENSION]\nUNLOADED_RADIUS = abc\n")
        .unwrap();
    let o = run(dekf().arg("replay").arg(&log).arg("--tire").arg(&tir));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("bad.tir") && e.contains("UNLOADED_RADIUS"), "{e}");
}

/// `[filter] rolling_radius_scale`: a simulated double lane change (unladen, seed 1) replayed
/// with the bundled thesis `.tir` whose `Q_RE0` is 1 % larger than the simulator's tyre (the
/// estimator's wheels would roll 1 % larger than the van's). Off (the default), the summary's
/// scale is 1 with standard deviation 0; on, it ends within half a percent of `1 / 1.01` with
/// its standard deviation below the prior's 0.02, and every `/dekf/params` message carries
/// it. Measured when written: 0.9907 +- 0.0113 (truth 0.9901).
#[test]
fn the_rolling_radius_scale_is_estimated_when_the_vehicle_file_asks() {
    let d = tmpdir("rolling-radius");
    let log = d.join("dlc.mcap");
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "unladen", "--seed", "1", "-o"])
        .arg(&log));
    assert!(o.status.success(), "{}", stderr(&o));
    let bundled =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/tires/thesis_van_205_60R15_MF62.tir");
    let text = std::fs::read_to_string(bundled).unwrap();
    let line = text.lines().find(|l| l.starts_with("Q_RE0")).unwrap();
    let tir = d.join("large.tir");
    std::fs::write(&tir, text.replacen(line, &format!("Q_RE0 = {}", 0.9974 * 1.01), 1)).unwrap();
    let defaults = stdout(&run(dekf().arg("config")));
    let key = "rolling_radius_scale = false";
    assert!(defaults.contains(key), "{defaults}");
    let on = d.join("on.toml");
    std::fs::write(&on, defaults.replacen(key, "rolling_radius_scale = true", 1)).unwrap();
    let scale = |vehicle: Option<&Path>, name: &str| {
        let js = d.join(format!("{name}.json"));
        let out = d.join(format!("{name}.out.mcap"));
        let mut cmd = dekf();
        cmd.arg("replay").arg(&log).arg("--tire").arg(&tir).arg("-o").arg(&out);
        if let Some(v) = vehicle {
            cmd.arg("--vehicle").arg(v);
        }
        let o = run(cmd.arg("--summary-json").arg(&js));
        assert!(o.status.success(), "{}", stderr(&o));
        let data = std::fs::read(&out).unwrap();
        for m in mcap::MessageStream::new(&data).unwrap() {
            let m = m.unwrap();
            if m.channel.topic == "/dekf/params" {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                assert!(v["rolling_radius_scale"].is_f64(), "{v}");
            }
        }
        let s = &summary(&js)["rolling_radius_scale"];
        (s["value"].as_f64().unwrap(), s["std"].as_f64().unwrap())
    };
    assert_eq!(scale(None, "off"), (1.0, 0.0));
    let (c, sd) = scale(Some(&on), "on");
    eprintln!("rolling-radius scale {c:.4} +- {sd:.4} (truth {:.4})", 1.0 / 1.01);
    assert!((c - 1.0 / 1.01).abs() < 0.005 && sd < 0.02, "{c} +- {sd}");
}

/// The wheel torques (optional input): `dekf simulate` writes them (`/wheel_torques` in JSON,
/// the wheel joints' efforts in ROS 2) unless `--no-torques`; `dekf info` finds them; the
/// replay uses them (the same estimates from both forms), and on the straight acceleration
/// and braking run with load 2 (2700 kg, from the empty van's 2200 kg) they weigh the van
/// better than the slips alone (docs/diagnosis.md section 8). Measured when written (seed 4):
/// mass error +5.6 % with the torques (their simulated gain errors, 3 % drive and 5 % brake
/// standard deviation, are a mass error of the same size), -9.2 % without.
#[test]
fn wheel_torques_are_read_from_both_forms_and_weigh_the_van() {
    let d = tmpdir("torques");
    let mut err = BTreeMap::new();
    for (name, extra) in [
        ("json", &["--format", "json"][..]),
        ("ros2", &["--format", "ros2"][..]),
        ("none", &["--no-torques"][..]),
    ] {
        let log = d.join(format!("ab-{name}.mcap"));
        let o = run(dekf()
            .args(["simulate", "--maneuver", "accel-brake", "--load", "load2", "--seed", "4"])
            .args(extra)
            .arg("-o")
            .arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        let o = run(dekf().arg("info").arg(&log));
        let present = stdout(&o).contains("wheel torques (optional): present");
        assert_eq!(present, name != "none", "{}", stdout(&o));
        let js = d.join(format!("ab-{name}.json"));
        let o = run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"));
        assert!(o.status.success(), "{}", stderr(&o));
        let s = summary(&js);
        let with = s["steps_with_torques"].as_u64().unwrap();
        if name == "none" {
            assert_eq!(with, 0);
        } else {
            assert!(with > 2000, "{with} of {}", s["steps"]);
        }
        err.insert(name, s["param_error_pct"]["mass"].as_f64().unwrap());
        // The remapped topic: nothing on it, so no torques.
        if name == "json" {
            let js2 = d.join("ab-json-remapped.json");
            let o = run(dekf()
                .arg("replay")
                .arg(&log)
                .args(["--topic-torques", "/nothing", "-q", "-o"])
                .arg(d.join("remapped.mcap"))
                .arg("--summary-json")
                .arg(&js2));
            assert!(o.status.success(), "{}", stderr(&o));
            assert_eq!(summary(&js2)["steps_with_torques"], 0);
        }
    }
    assert!((err["json"] - err["ros2"]).abs() < 1e-9, "{err:?}");
    assert!(err["json"].abs() < 8.0, "with torques: {err:?}");
    assert!(err["none"].abs() > 1.3 * err["json"].abs(), "{err:?}");
}

/// A non-finite wheel torque is skipped and counted, and the step goes on without torques.
#[test]
fn a_non_finite_wheel_torque_is_skipped_and_counted() {
    let d = tmpdir("torque-nan");
    let log = d.join("t.mcap");
    straight_log_with(&log, "/wheel_torques", schema::TORQUES_SCHEMA, |out, ch, t, ts, k| {
        // JSON has no NaN: a logger writes null for a value it does not have.
        let rl = if k == 50 { None } else { Some(100.0) };
        let msg =
            WheelTorquesMsg { timestamp: ts, fl: Some(0.0), fr: Some(0.0), rl, rr: Some(100.0) };
        out.write_json(ch, t, &msg).unwrap();
    });
    let js = d.join("s.json");
    let o = run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js).arg("-q"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&js);
    assert_eq!(s["topics"]["/wheel_torques"]["non_finite"], 1, "{}", s["topics"]);
    assert_eq!(s["steps"], 99);
    // The sample with the bad torque has none fresh (the previous one is cleared).
    assert_eq!(s["steps_with_torques"], 98, "{}", s["steps_with_torques"]);
}

/// `dekf replay LOG | head`: a closed standard output ends the command quietly (exit 0),
/// not with a panic.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let d = tmpdir("pipe");
    let log = d.join("log.mcap");
    JsonLog::default().write(&log, 300);
    for args in [vec!["replay", "-o"], vec!["info"]] {
        let mut cmd = dekf();
        cmd.args(&args);
        if args[0] == "replay" {
            cmd.arg(d.join("out.mcap"));
        }
        let mut child = cmd
            .arg(&log)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.status.success(), "{args:?}: {err}");
    }
}

/// `--compression zstd|lz4|none`: the same messages in each, read back by the mcap crate.
#[test]
fn every_output_compression_reads_back_with_the_same_messages() {
    let d = tmpdir("compression");
    let log = d.join("log.mcap");
    JsonLog::default().write(&log, 300);
    let mut sizes = BTreeMap::new();
    let mut counts = Vec::new();
    for c in ["zstd", "lz4", "none"] {
        let out = d.join(format!("out-{c}.mcap"));
        let o =
            run(dekf().arg("replay").arg(&log).args(["-q", "--compression", c, "-o"]).arg(&out));
        assert!(o.status.success(), "{c}: {}", stderr(&o));
        counts.push(read_back(&out));
        sizes.insert(c, std::fs::metadata(&out).unwrap().len());
    }
    assert!(counts.windows(2).all(|w| w[0] == w[1]), "{counts:?}");
    assert!(sizes["zstd"] < sizes["lz4"] && sizes["lz4"] < sizes["none"], "{sizes:?}");
    let o = run(dekf().arg("replay").arg(&log).args(["--compression", "gzip"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// The output channels' floats: compact by default (8 significant digits, relative error
/// <= 5e-8), the f64 round-trip form with `--full-precision`; the same messages either way, the
/// choice recorded in the `dekf.config` metadata, and the copied input channels byte for byte.
#[test]
fn compact_floats_by_default_and_full_precision_on_request() {
    let d = tmpdir("precision");
    let log = d.join("log.mcap");
    JsonLog::default().write(&log, 300);
    let mut outputs = Vec::new();
    for extra in [&[][..], &["--full-precision"][..]] {
        let out = d.join(format!("out{}.mcap", extra.len()));
        let o = run(dekf().arg("replay").arg(&log).arg("-q").args(extra).arg("-o").arg(&out));
        assert!(o.status.success(), "{}", stderr(&o));
        outputs.push(std::fs::read(&out).unwrap());
    }
    let meta = |data: &[u8]| -> String {
        let summary = mcap::Summary::read(data).unwrap().unwrap();
        let idx = summary.metadata_indexes.iter().find(|m| m.name == "dekf.config").unwrap();
        let m = mcap::read::metadata(data, idx).unwrap();
        m.metadata["float_precision"].clone()
    };
    assert!(meta(&outputs[0]).starts_with("compact: "), "{}", meta(&outputs[0]));
    assert!(meta(&outputs[1]).starts_with("full: "), "{}", meta(&outputs[1]));
    let messages = |data: &[u8]| -> Vec<(String, u64, Vec<u8>)> {
        mcap::MessageStream::new(data)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.channel.topic.clone(), m.log_time, m.data.into_owned())
            })
            .collect()
    };
    let (compact, full) = (messages(&outputs[0]), messages(&outputs[1]));
    assert_eq!(compact.len(), full.len());
    fn close(c: &serde_json::Value, f: &serde_json::Value, n: &mut usize) {
        match (c, f) {
            (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
                assert_eq!(a.len(), b.len());
                for (k, v) in b {
                    close(&a[k], v, n);
                }
            }
            (serde_json::Value::Array(a), serde_json::Value::Array(b)) => {
                assert_eq!(a.len(), b.len());
                a.iter().zip(b).for_each(|(x, y)| close(x, y, n));
            }
            (serde_json::Value::Number(a), serde_json::Value::Number(b)) if b.is_f64() => {
                let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
                assert!((a - b).abs() <= 5.0001e-8 * b.abs(), "{a:e} for {b:e}");
                *n += 1;
            }
            _ => assert_eq!(c, f),
        }
    }
    let (mut floats, mut shorter) = (0, 0);
    for ((tc, lc, dc), (tf, lf, df)) in compact.iter().zip(&full) {
        assert_eq!((tc, lc), (tf, lf));
        if tc.starts_with("/dekf/") {
            let c: serde_json::Value = serde_json::from_slice(dc).unwrap();
            let f: serde_json::Value = serde_json::from_slice(df).unwrap();
            close(&c, &f, &mut floats);
            shorter += usize::from(dc.len() < df.len());
        } else {
            assert_eq!(dc, df, "{tc}: copied input changed");
        }
    }
    assert!(floats > 10_000 && shorter > 100, "{floats} floats, {shorter} shorter messages");
}

/// `dekf simulate --road designed`: the same manoeuvre on a banked and graded road. The
/// `dekf.simulation` metadata names the road, the IMU reads the road's gravity (a 2 % crossfall and 6 %
/// superelevation move the lateral specific force), the log replays, and an unknown road is a
/// usage error.
#[test]
fn simulate_on_a_designed_road() {
    let d = tmpdir("road");
    let sim = |road: &str| {
        let log = d.join(format!("route-{road}.mcap"));
        let o = run(dekf()
            .args(["simulate", "--maneuver", "sine", "--load", "load1", "--road", road, "-o"])
            .arg(&log));
        assert!(o.status.success(), "{}", stderr(&o));
        let data = std::fs::read(&log).unwrap();
        let summary = mcap::Summary::read(&data).unwrap().unwrap();
        let idx = summary.metadata_indexes.iter().find(|m| m.name == "dekf.simulation").unwrap();
        let meta = mcap::read::metadata(&data, idx).unwrap().metadata;
        let mut ay = Vec::new();
        for m in mcap::MessageStream::new(&data).unwrap() {
            let m = m.unwrap();
            if m.channel.topic == "/imu" {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                ay.push(v["ay"].as_f64().unwrap());
            }
        }
        (log, meta["road"].clone(), ay)
    };
    let (_, level_name, level) = sim("level");
    let (log, name, designed) = sim("designed");
    assert_eq!(level_name, "Level");
    assert!(name.starts_with("Designed") && name.contains("crossfall: 0.02"), "{name}");
    assert_eq!(level.len(), designed.len());
    let mean_diff =
        designed.iter().zip(&level).map(|(a, b)| a - b).sum::<f64>() / level.len() as f64;
    // The sine steer starts straight: the crossfall's g sin(2 %) = 0.196 m/s^2 at least there.
    assert!(designed[50] - level[50] > 0.15, "{} vs {}", designed[50], level[50]);
    assert!(mean_diff.abs() > 0.05, "{mean_diff}");
    // The designed road's log carries it on /road, one message per sample, and the replay's
    // model takes it at every step; `--no-road` takes the level road; `info` names it.
    let counts = read_back(&log);
    assert_eq!(counts["/road"], counts["/imu"]);
    assert!(!read_back(&d.join("route-level.mcap")).contains_key("/road"));
    let replay = |name: &str, extra: &[&str]| {
        let (s, o) = replay_summary(&d, &log, name, extra);
        (s, stdout(&o))
    };
    let (s, text) = replay("known", &[]);
    assert!(s["steps"].as_u64().unwrap() > 1000);
    assert_eq!(s["steps_with_road"], s["steps"]);
    assert_eq!(s["topics"]["/road"]["used"], s["topics"]["/road"]["messages"]);
    assert!(text.contains("road (grade, bank): taken at"), "{text}");
    let (s, _) = replay("level", &["--no-road", "--quiet"]);
    assert_eq!(s["steps_with_road"], 0);
    assert!(s["topics"].get("/road").is_none(), "{}", s["topics"]);
    let o = run(dekf().arg("info").arg(&log));
    assert!(stdout(&o).contains("road (dekf.Road)"), "{}", stdout(&o));
    let o = run(dekf()
        .args(["simulate", "--maneuver", "sine", "--load", "load1", "--road", "designed"])
        .arg("--no-road-channel")
        .arg("-o")
        .arg(d.join("no-map.mcap")));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!read_back(&d.join("no-map.mcap")).contains_key("/road"));
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "load1", "--road", "hilly", "-o"])
        .arg(d.join("bad.mcap")));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!d.join("bad.mcap").exists());
}

/// Road messages (`dekf.Road`) that are not a road are skipped and counted: a `null` angle
/// as non-finite, a bank beyond 45 degrees as out of range (and in the summary's `rejected`);
/// the road held before is used meanwhile. A road topic under another schema is refused,
/// naming the topic and the schema expected.
#[test]
fn bad_road_messages_are_skipped_and_counted_and_a_wrong_schema_is_named() {
    let d = tmpdir("road-bad");
    let write = |path: &Path, road_schema: &str| {
        straight_log_with(path, "/road", road_schema, |out, ch, t, ts, k| {
            let bank = match k {
                30 => None,
                60 => Some(1.2),
                _ => Some(0.02),
            };
            let msg = RoadMsg { timestamp: ts, grade: Some(0.01), bank, bank_rate: None };
            out.write_json(ch, t, &msg).unwrap();
        });
    };
    let log = d.join("r.mcap");
    write(&log, schema::ROAD_SCHEMA);
    let js = d.join("s.json");
    let o = run(dekf().arg("replay").arg(&log).arg("--summary-json").arg(&js));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&js);
    let road = &s["topics"]["/road"];
    assert_eq!((road["non_finite"].as_u64(), road["out_of_range"].as_u64()), (Some(1), Some(1)));
    assert_eq!(road["used"], 98);
    assert_eq!(s["rejected"]["road_out_of_range"], 1);
    // The held road bridges the two bad messages: every step takes one.
    assert_eq!(s["steps"], 99);
    assert_eq!(s["steps_with_road"], 99);
    assert!(stdout(&o).contains("road: 1 messages skipped"), "{}", stdout(&o));
    // The road topic from the vehicle file (`[topics] road`, commented in `dekf config`):
    // a log whose road is elsewhere is read there, and not at all on /road.
    let moved = d.join("moved.mcap");
    straight_log_with(&moved, "/map/road", schema::ROAD_SCHEMA, |out, ch, t, ts, _| {
        let msg = RoadMsg { timestamp: ts, grade: Some(0.0), bank: Some(0.02), bank_rate: None };
        out.write_json(ch, t, &msg).unwrap();
    });
    let defaults = stdout(&run(dekf().arg("config")));
    assert!(defaults.contains("# road = \"/road\""), "{defaults}");
    let toml = d.join("v.toml");
    std::fs::write(&toml, defaults.replace("# road = \"/road\"", "road = \"/map/road\"")).unwrap();
    let toml_arg = toml.to_str().unwrap();
    let (with_file, _) = replay_summary(&d, &moved, "moved", &["-q", "--vehicle", toml_arg]);
    let (without, _) = replay_summary(&d, &moved, "moved-default", &["-q"]);
    assert_eq!(with_file["steps_with_road"], 99);
    assert_eq!(without["steps_with_road"], 0);
    let bad = d.join("wrong.mcap");
    write(&bad, schema::IMU_SCHEMA);
    let out = d.join("wrong.out.mcap");
    let o = run(dekf().arg("replay").arg(&bad).arg("-o").arg(&out));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("/road") && e.contains("dekf.Road"), "{e}");
    assert!(!out.exists());
}

/// A replay without a road whose roll-rate innovations look like a banked road's warns
/// (`BANK_WARNING_ROLL_RATE_NIS`): the designed road's 6 % banked circle without its `/road`
/// channel (measured when written: roll-rate mean NIS 0.77, load 1), but neither the same log
/// with the channel (0.13) nor the level road's (0.13).
#[test]
fn a_banked_road_without_its_road_channel_is_warned_about() {
    let d = tmpdir("bank-warning");
    let replay = |name: &str, sim_args: &[&str]| {
        let log = d.join(format!("{name}.mcap"));
        let o = run(dekf()
            .args(["simulate", "--maneuver", "constant-radius", "--load", "load1", "-q", "-o"])
            .arg(&log)
            .args(sim_args));
        assert!(o.status.success(), "{}", stderr(&o));
        let (s, o) = replay_summary(&d, &log, name, &[]);
        let warned = s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("roll-rate innovations are large"));
        assert_eq!(warned, stderr(&o).contains("roll-rate innovations are large"));
        (warned, s["nis"]["mean_each"][2].as_f64().unwrap())
    };
    let (blind, nis_blind) = replay("blind", &["--road", "designed", "--no-road-channel"]);
    let (known, nis_known) = replay("known", &["--road", "designed"]);
    let (level, nis_level) = replay("level", &[]);
    assert!(blind && !known && !level, "NIS {nis_blind} / {nis_known} / {nis_level}");
}

/// `--filter-precision f32`: the estimator in a microcontroller's arithmetic. A simulated
/// lane change with load 1 replays with the same steps and inputs, estimates within a few
/// parts per million of f64's (and not equal to them: another computation), the mass within
/// the DLC target of the truth; the summary, its printout and the output's metadata name the
/// arithmetic; an unknown precision is a usage error (exit 2).
#[test]
fn the_filter_runs_in_f32_on_request() {
    let d = tmpdir("f32");
    let log = d.join("dlc.mcap");
    let o = run(dekf()
        .args(["simulate", "--maneuver", "dlc", "--load", "load1", "--seed", "1", "-o"])
        .arg(&log));
    assert!(o.status.success(), "{}", stderr(&o));
    let (s64, o64) = replay_summary(&d, &log, "f64", &[]);
    let (s32, o32) = replay_summary(&d, &log, "f32", &["--filter-precision", "f32"]);
    assert_eq!(
        (s64["filter_precision"].as_str(), s32["filter_precision"].as_str()),
        (Some("f64"), Some("f32"))
    );
    assert!(!stdout(&o64).contains("filter arithmetic"), "{}", stdout(&o64));
    assert!(stdout(&o32).contains("filter arithmetic: f32"), "{}", stdout(&o32));
    assert_eq!(s32["steps"], s64["steps"]);
    assert_eq!(s32["rejected"], s64["rejected"]);
    let mut differ = 0;
    for p in ["mass", "b", "hs", "iz", "ix"] {
        let a = s64["params"][p]["value"].as_f64().unwrap();
        let b = s32["params"][p]["value"].as_f64().unwrap();
        assert!((a - b).abs() <= 1e-4 * a.abs(), "{p}: f64 {a} f32 {b}");
        differ += usize::from(a != b);
    }
    assert!(differ > 0, "the f32 replay gave the f64 numbers");
    let mass_err = s32["param_error_pct"]["mass"].as_f64().unwrap();
    assert!(mass_err.abs() < 3.0, "f32 mass error {mass_err} %");
    let data = std::fs::read(d.join("f32.out.mcap")).unwrap();
    let summary = mcap::Summary::read(&data).unwrap().unwrap();
    let index = summary.metadata_indexes.iter().find(|m| m.name == "dekf.config").unwrap();
    let meta = mcap::read::metadata(&data, index).unwrap();
    assert_eq!(meta.metadata.get("filter_precision").map(String::as_str), Some("f32"));
    let o = run(dekf().arg("replay").arg(&log).args(["--filter-precision", "f16"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
