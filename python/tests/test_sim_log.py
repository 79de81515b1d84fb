"""simulate, read_log and replay (the CLI library underneath), and their error paths."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

import dekf
from conftest import vx0_of


def test_simulate_arrays(dlc: dict) -> None:
    n = len(dlc["t"])
    assert n > 500
    np.testing.assert_allclose(np.diff(dlc["t"]), 0.01, atol=1e-12)
    for k, shape in [("wheel_speeds", (n, 4)), ("imu", (n, 4)), ("z", (n, 4)), ("u", (n, 5)),
                     ("truth_state", (n, 5)), ("truth_fz", (n, 4)), ("truth_sideslip", (n,)),
                     ("truth_ay", (n,)), ("truth_ax", (n,)), ("steering_wheel_angle", (n,))]:
        assert dlc[k].shape == shape and dlc[k].dtype == np.float64, k
    # u = [steering-wheel angle / ratio, measured wheel speeds] (dekf_cli::boundary).
    np.testing.assert_allclose(dlc["u"][:, 0], dlc["steering_wheel_angle"] / dlc["steering_ratio"])
    np.testing.assert_array_equal(dlc["u"][:, 1:], dlc["wheel_speeds"])
    np.testing.assert_array_equal(dlc["imu"], dlc["z"])
    # Measurement order [yaw_rate, ay, roll_rate, ax]: the noisy yaw rate follows the truth.
    assert np.sqrt(np.mean((dlc["z"][:, 0] - dlc["truth_state"][:, 2]) ** 2)) < 0.01
    tp = dlc["truth_params"]
    assert tp["mass"] == 3700.0 and set(tp) == {"mass", "b", "hs", "iz", "ix"}
    assert dlc["maneuver"] == "dlc" and dlc["load"] == "load1" and dlc["rate"] == 100.0
    # Deterministic per seed; the noise differs between seeds.
    again = dekf.simulate("dlc", "load1", seed=3)
    np.testing.assert_array_equal(again["z"], dlc["z"])
    other = dekf.simulate("dlc", "load1", seed=4)
    assert not np.array_equal(other["z"], dlc["z"])
    s50 = dekf.simulate("dlc", "unladen", rate=50.0)
    np.testing.assert_allclose(np.diff(s50["t"]), 0.02, atol=1e-12)
    assert s50["truth_params"]["mass"] == 2200.0


def test_simulate_errors() -> None:
    with pytest.raises(ValueError, match="maneuver \"slalom\".*dlc"):
        dekf.simulate("slalom", "load1")
    with pytest.raises(ValueError, match="load"):
        dekf.simulate("dlc", "load3")
    with pytest.raises(ValueError, match="rate"):
        dekf.simulate("dlc", "load1", rate=0.0)
    with pytest.raises(ValueError, match="format"):
        dekf.simulate("dlc", "load1", output="x.mcap", format="bag")
    with pytest.raises(dekf.LogError):
        dekf.simulate("dlc", "load1", output="/nonexistent-dir/x.mcap")


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, dict]:
    p = tmp_path_factory.mktemp("logs") / "dlc.mcap"
    sim = dekf.simulate("dlc", "load2", seed=2, output=p)
    assert p.exists()
    return p, sim


@pytest.mark.parametrize("fmt", ["json", "ros2"])
def test_read_log_matches_simulation(fmt: str, tmp_path: pathlib.Path) -> None:
    p = tmp_path / f"s_{fmt}.mcap"
    sim = dekf.simulate("sine", "unladen", seed=1, output=p, format=fmt)
    r = dekf.read_log(p)
    n = len(sim["t"])
    assert r["t"].shape == (n,) and r["t_ns"].dtype == np.uint64
    np.testing.assert_allclose(r["t"], sim["t"] - sim["t"][0], atol=1e-9)
    np.testing.assert_allclose(r["imu"], sim["imu"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r["z"], r["imu"])
    # The held inputs at each IMU time, as the replay sees them: messages of one time stamp
    # are delivered inputs first, so the IMU sample k is paired with the wheel speeds and
    # steering sampled with it.
    assert r["valid"].all()
    np.testing.assert_allclose(r["wheel_speeds"], sim["wheel_speeds"], atol=1e-12)
    np.testing.assert_allclose(r["steering_wheel_angle"], sim["steering_wheel_angle"], atol=1e-12)
    np.testing.assert_allclose(r["u"], sim["u"], atol=1e-12)
    assert r["warnings"] == []
    tr = r["truth"]
    assert tr is not None and tr["vx"].shape == (n,)
    np.testing.assert_allclose(tr["vx"], sim["truth_state"][:, 0], atol=1e-9)
    np.testing.assert_allclose(tr["t"], r["t"], atol=1e-9)
    r2 = dekf.read_log(p, steering_ratio=10.0)
    np.testing.assert_allclose(r2["u"][:, 0], r2["steering_wheel_angle"] / 10.0)


def test_read_log_undoes_input_latencies(tmp_path: pathlib.Path) -> None:
    # Wheel speeds logged 30 ms (three samples) after their measurement: read with
    # latency={"wheels": 0.03}, each IMU sample is paired with the wheel speeds measured with
    # it (the last three samples keep the last reading), as `dekf replay`'s [latency] does.
    p = tmp_path / "late.mcap"
    sim = dekf.simulate("accel-brake", "load1", seed=1, output=p, latency_wheels=0.03)
    plain, undone = dekf.read_log(p), dekf.read_log(p, latency={"wheels": 0.03})
    np.testing.assert_allclose(plain["wheel_speeds"], sim["wheel_speeds"], atol=1e-12)
    np.testing.assert_allclose(undone["wheel_speeds"][:-3], sim["wheel_speeds"][3:], atol=1e-12)
    np.testing.assert_allclose(undone["imu"], plain["imu"], atol=0)
    with pytest.raises(ValueError, match="latency key"):
        dekf.read_log(p, latency={"wheel": 0.03})
    with pytest.raises(ValueError, match=r"\[latency\] steering"):
        dekf.read_log(p, latency={"steering": 30.0})


def test_read_log_errors(log: tuple[pathlib.Path, dict], tmp_path: pathlib.Path) -> None:
    p, _ = log
    with pytest.raises(dekf.LogError, match="cannot open"):
        dekf.read_log(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all" * 10)
    with pytest.raises(dekf.LogError):
        dekf.read_log(junk)
    with pytest.raises(dekf.LogError, match="no IMU"):
        dekf.read_log(p, topic_imu="/nothing")
    with pytest.raises(ValueError, match="time_source"):
        dekf.read_log(p, time_source="wall")
    with pytest.raises(ValueError, match="steering_ratio"):
        dekf.read_log(p, steering_ratio=0.0)
    r = dekf.read_log(p, time_source="header", topic_truth="/none")
    assert r["truth"] is None and len(r["t"]) > 0


def test_replay_summary(log: tuple[pathlib.Path, dict], tmp_path: pathlib.Path) -> None:
    p, sim = log
    out = tmp_path / "out.mcap"
    sj = tmp_path / "summary.json"
    csv = tmp_path / "est.csv"
    s = dekf.replay(p, out, summary_json=sj, csv=csv)
    assert out.exists() and sj.exists() and csv.exists()
    assert set(s["params"]) == {"mass", "b", "hs", "iz", "ix"}
    assert json.loads(sj.read_text())["steps"] == s["steps"]
    assert "rms_vs_truth" in s and "param_error_pct" in s
    # The replay and DualEkf.run over the valid rows of read_log agree (same filter, same
    # samples, same first sample only initialising).
    r = dekf.read_log(p)
    v = r["valid"]
    vx0 = dekf.speed_from_wheels(r["u"][v][0, 1:])
    est = dekf.DualEkf(vx0=vx0).run(r["t"][v], r["u"][v], r["z"][v])
    assert s["steps"] == int(v.sum()) - 1
    for i, name in enumerate(dekf.PARAM_NAMES):
        assert s["params"][name]["value"] == pytest.approx(est["params"][-1, i], rel=1e-12)
        assert s["params"][name]["std"] == pytest.approx(est["params_std"][-1, i], rel=1e-9)
    # The roll-stiffness share, estimated by default, in the summary and in /dekf/params.
    assert s["roll_share"]["value"] == pytest.approx(est["roll_share"][-1], rel=1e-12)
    assert s["roll_share"]["std"] == pytest.approx(est["roll_share_std"][-1], rel=1e-9)
    assert 0.0 < s["roll_share"]["std"] < dekf.Settings().roll_share_std
    frozen = dekf.replay(p, tmp_path / "frozen.mcap", freeze_params=True, outputs_only=True)
    assert frozen["params"]["mass"]["value"] == 2200.0
    # The output is a readable MCAP with the dekf channels (read with the `mcap` package).
    from mcap.reader import make_reader

    with open(out, "rb") as fh:
        summary = make_reader(fh).get_summary()
        assert summary is not None
        topics = {c.topic for c in summary.channels.values()}
    assert {"/dekf/state", "/dekf/params", "/imu"} <= topics
    # Every dekf message decodes as JSON and carries the fields its JSON Schema lists.
    seen: dict[str, int] = {}
    with open(out, "rb") as fh:
        for schema, channel, message in make_reader(fh).iter_messages():
            if not channel.topic.startswith("/dekf/"):
                continue
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            spec = json.loads(schema.data)
            body = json.loads(message.data)
            assert set(spec["required"]) <= set(body), (channel.topic, spec["required"])
            assert body["timestamp"]["sec"] * 10**9 + body["timestamp"]["nsec"] == message.log_time
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
    n_steps = s["steps"]
    assert seen == {t: n_steps for t in ("/dekf/state", "/dekf/params", "/dekf/innovation",
                                         "/dekf/status")}
    with open(out, "rb") as fh:
        meta = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}
    assert "dekf.config" in meta and "dekf_version" in meta["dekf.config"]


def test_replay_in_f32(log: tuple[pathlib.Path, dict], tmp_path: pathlib.Path) -> None:
    """``filter_precision="f32"``: the microcontroller's arithmetic. The same steps, estimates
    a few parts per million from f64's (not equal: it is another computation), recorded in the
    summary and in the output's ``dekf.config`` metadata."""
    p, _ = log
    s64 = dekf.replay(p, tmp_path / "f64.mcap", outputs_only=True)
    out = tmp_path / "f32.mcap"
    s32 = dekf.replay(p, out, outputs_only=True, filter_precision="f32")
    assert (s64["filter_precision"], s32["filter_precision"]) == ("f64", "f32")
    assert s32["steps"] == s64["steps"] and s32["rejected"] == s64["rejected"]
    differ = 0
    for name in dekf.PARAM_NAMES:
        a, b = s64["params"][name]["value"], s32["params"][name]["value"]
        assert b == pytest.approx(a, rel=1e-4), name
        differ += a != b
    assert differ > 0, "the f32 replay gave the f64 numbers: it did not run in f32"
    from mcap.reader import make_reader

    with open(out, "rb") as fh:
        meta = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}
    assert meta["dekf.config"]["filter_precision"] == "f32"
    with pytest.raises(ValueError, match="filter_precision"):
        dekf.replay(p, tmp_path / "o.mcap", filter_precision="f16")
    # DualEkf(precision="f32") over read_log's rows is the same computation, bit for bit.
    r = dekf.read_log(p)
    v = r["valid"]
    vx0 = dekf.speed_from_wheels(r["u"][v][0, 1:])
    f = dekf.DualEkf(vx0=vx0, precision="f32")
    assert f.precision == "f32" and 'precision="f32"' in repr(f)
    est = f.run(r["t"][v], r["u"][v], r["z"][v], torques=r["wheel_torques"][v])
    for i, name in enumerate(dekf.PARAM_NAMES):
        assert est["params"][-1, i] == s32["params"][name]["value"], name
    with pytest.raises(ValueError, match="precision"):
        dekf.DualEkf(precision="f16")


def test_replay_errors(log: tuple[pathlib.Path, dict], tmp_path: pathlib.Path) -> None:
    p, _ = log
    with pytest.raises(dekf.LogError, match="cannot open"):
        dekf.replay(tmp_path / "missing.mcap", tmp_path / "o.mcap")
    with pytest.raises(dekf.LogError, match="overwrite"):
        dekf.replay(p, p)
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\n")
    with pytest.raises(dekf.ConfigError):
        dekf.replay(p, tmp_path / "o.mcap", vehicle=bad)
    with pytest.raises(dekf.ConfigError):
        dekf.replay(p, tmp_path / "o.mcap", tire=tmp_path / "missing.tir")
    with pytest.raises(ValueError, match="time_source"):
        dekf.replay(p, tmp_path / "o.mcap", time_source="x")
    good = tmp_path / "van.toml"
    good.write_text(dekf.VehicleParams().to_toml())
    s = dekf.replay(p, tmp_path / "o2.mcap", vehicle=good)
    assert s["steps"] > 0


@pytest.mark.parametrize("fmt", ["json", "ros2"])
def test_wheel_torques_round_trip_and_weigh_the_van(fmt: str, tmp_path: pathlib.Path) -> None:
    """The wheel torques: simulate returns the measured ones (n, 4), a log carries them in both
    forms (read_log gives them back as the replay holds them), and DualEkf.run(torques=)
    uses them: on the straight acceleration and braking run with load 2 the longitudinal
    channel then weighs the van, which the slips alone do not (docs/diagnosis.md sections 8,
    10). Measured when written (seed 4): mass error +5.6 % with the torques (the run's
    simulated torque gain errors), -9.2 % without."""
    p = tmp_path / f"ab_{fmt}.mcap"
    sim = dekf.simulate("accel-brake", "load2", seed=4, output=p, format=fmt)
    n = len(sim["t"])
    assert sim["wheel_torques"].shape == (n, 4) and sim["truth_wheel_torques"].shape == (n, 4)
    # Rear-wheel drive: the front wheels carry only brake torque, negative rolling forward.
    assert sim["truth_wheel_torques"][:, 2:].max() > 500.0
    assert sim["truth_wheel_torques"][:, :2].min() < -500.0
    r = dekf.read_log(p)
    np.testing.assert_allclose(r["wheel_torques"], sim["wheel_torques"], rtol=0, atol=1e-9)
    none = tmp_path / f"ab_{fmt}_none.mcap"
    dekf.simulate("accel-brake", "load2", seed=4, output=none, format=fmt, torques=False)
    assert np.isnan(dekf.read_log(none)["wheel_torques"]).all()
    truth = sim["truth_params"]["mass"]
    errs = {}
    for name, torques in [("with", sim["wheel_torques"]), ("without", None)]:
        f = dekf.DualEkf(vx0=vx0_of(sim))
        out = f.run(sim["t"], sim["u"], sim["z"], torques=torques)
        errs[name] = 100.0 * (out["params"][-1, 0] - truth) / truth
    assert abs(errs["with"]) < 8.0, errs
    assert abs(errs["without"]) > 1.3 * abs(errs["with"]), errs
    with pytest.raises(ValueError, match="torques"):
        dekf.DualEkf().run(sim["t"], sim["u"], sim["z"], torques=sim["wheel_torques"][:10])


def test_torque_gains_are_parameters_with_honest_uncertainty() -> None:
    """The torque sensor's gains (drive, brake; ``Settings.torque_gain``, on by default) are the
    last two parameters of the filter:
    ``run`` returns them (n, 2) with their standard deviations, starting at 1 with the
    settings' prior; estimated (the default) the data shrink their uncertainty; only
    considered (``torque_gain_estimate = False``) they stay at 1 with the prior std. On this
    straight run only the brake gain relative to the drive gain is seen (the longitudinal
    channel sees ``g T / m``), so the brake gain's std shrinks and the drive gain's does not
    grow. Either
    way the mass keeps their uncertainty, so its 2-sigma bound holds the truth despite the
    simulated gain errors (``simulate()["torque_gain_error"]``)."""
    sim = dekf.simulate("accel-brake", "load2", seed=4)
    err = sim["torque_gain_error"]
    assert err.shape == (2,) and np.all(np.abs(err) > 1e-4) and np.all(np.abs(err) < 0.2)
    truth = sim["truth_params"]["mass"]
    s = dekf.Settings()
    assert s.torque_gain and s.torque_gain_std == [0.03, 0.05] and s.torque_gain_estimate
    assert not s.slip_ax_params
    # Off: the gains stay at 1 and carry no uncertainty.
    s.torque_gain = False
    off = dekf.DualEkf(settings=s, vx0=vx0_of(sim)).run(sim["t"], sim["u"], sim["z"],
                                                       torques=sim["wheel_torques"])
    np.testing.assert_array_equal(off["torque_gain"][-1], [1.0, 1.0])
    np.testing.assert_array_equal(off["torque_gain_std"][-1], [0.0, 0.0])
    out = {}
    for estimate in (True, False):
        s = dekf.Settings(torque_gain=True, torque_gain_estimate=estimate)
        f = dekf.DualEkf(settings=s, vx0=vx0_of(sim))
        r = f.run(sim["t"], sim["u"], sim["z"], torques=sim["wheel_torques"])
        assert r["torque_gain"].shape == (len(sim["t"]), 2)
        np.testing.assert_array_equal(r["torque_gain"][0], [1.0, 1.0])
        np.testing.assert_allclose(r["torque_gain_std"][0], [0.03, 0.05], rtol=1e-12)
        m, sd = r["params"][-1, 0], r["params_std"][-1, 0]
        assert abs(m - truth) <= 2.0 * sd, (estimate, m, sd, truth)
        out[estimate] = r
    sd = out[True]["torque_gain_std"][-1]
    assert sd[0] <= 0.03 and sd[1] < 0.95 * 0.05, sd
    np.testing.assert_array_equal(out[False]["torque_gain"][-1], [1.0, 1.0])
    np.testing.assert_allclose(out[False]["torque_gain_std"][-1], [0.03, 0.05], rtol=1e-12)
    with pytest.raises(ValueError, match="torque_gain_std"):
        dekf.DualEkf(settings=dekf.Settings(torque_gain=True, torque_gain_std=[0.0, 0.05]))


def test_rolling_radius_scale_is_estimated_when_asked() -> None:
    """The rolling-radius scale (``Settings.rolling_radius_scale``, off by default, prior std
    ``rolling_radius_scale_std`` 0.02): on the simulated double lane change, unladen, with
    every wheel speed 1 % low (tyres rolling 1 % larger than the estimator's), estimated it
    ends within half a percent of 1.01 with its 2-sigma bound holding it, and the final speed
    is closer to the truth than with the scale off, which reports exactly 1 with std 0."""
    sim = dekf.simulate("dlc", "unladen", seed=1)
    u = sim["u"].copy()
    u[:, 1:] /= 1.01
    s = dekf.Settings()
    assert not s.rolling_radius_scale and s.rolling_radius_scale_std == 0.02

    def run(settings: dekf.Settings) -> dict:
        return dekf.DualEkf(settings=settings, vx0=vx0_of(sim)).run(
            sim["t"], u, sim["z"], torques=sim["wheel_torques"])

    off = run(s)
    np.testing.assert_array_equal(off["rolling_radius_scale"], 1.0)
    np.testing.assert_array_equal(off["rolling_radius_scale_std"], 0.0)
    s.rolling_radius_scale = True
    on = run(s)
    c, sd = on["rolling_radius_scale"][-1], on["rolling_radius_scale_std"][-1]
    assert abs(c - 1.01) < 0.005 and abs(c - 1.01) <= 2.0 * sd and sd < 0.02, (c, sd)
    vx = sim["truth_state"][-1, 0]
    assert abs(on["state"][-1, 0] - vx) < abs(off["state"][-1, 0] - vx)
    with pytest.raises(ValueError, match="rolling_radius_scale_std"):
        dekf.DualEkf(settings=dekf.Settings(rolling_radius_scale_std=0.0))


def test_roll_stiffness_share_is_estimated_with_honest_uncertainty() -> None:
    """The front axle's roll-stiffness share (``Settings.roll_share``, on by default) starts at
    ``VehicleParams.front_roll_share`` (0.5) with ``Settings.roll_share_std`` (0.05); the
    simulator's van has 0.55. On the double lane change with load 1 (large lateral load
    transfer) the data move it toward the truth, its standard deviation shrinks, and the
    truth lies inside its final 2-sigma bound. Off, it stays at the model's value with
    standard deviation 0."""
    sim = dekf.simulate("dlc", "load1", seed=2)
    truth = sim["front_roll_share"]
    assert truth == 0.55
    s = dekf.Settings()
    assert s.roll_share and s.roll_share_std == 0.05
    assert dekf.VehicleParams().front_roll_share == 0.5
    r = dekf.DualEkf(vx0=vx0_of(sim)).run(sim["t"], sim["u"], sim["z"],
                                          torques=sim["wheel_torques"])
    assert r["roll_share"].shape == (len(sim["t"]),)
    assert r["roll_share"][0] == pytest.approx(0.5, abs=1e-3)
    k, sd = r["roll_share"][-1], r["roll_share_std"][-1]
    assert abs(k - truth) < abs(0.5 - truth) / 2, k
    assert sd < 0.5 * 0.05 and abs(k - truth) <= 2.0 * sd, (k, sd)
    s.roll_share = False
    off = dekf.DualEkf(settings=s, vx0=vx0_of(sim)).run(sim["t"], sim["u"], sim["z"],
                                                       torques=sim["wheel_torques"])
    np.testing.assert_array_equal(off["roll_share"], 0.5)
    np.testing.assert_array_equal(off["roll_share_std"], 0.0)
    with pytest.raises(ValueError, match="roll_share_std"):
        dekf.DualEkf(settings=dekf.Settings(roll_share_std=0.0))


def test_simulate_on_a_designed_road() -> None:
    """``road="designed"``: the truth carries the road's grade and bank (both signs of bank,
    grades up to 5 %), the accelerometer reads the crossfall's gravity on the straight start,
    the level road is all zeros, and an unknown road is refused."""
    level = dekf.simulate("sine", "load1", seed=2)
    road = dekf.simulate("sine", "load1", seed=2, road="designed")
    assert level["truth_road"].shape == (len(level["t"]), 2)
    assert not level["truth_road"].any()
    grade, bank = road["truth_road"][:, 0], road["truth_road"][:, 1]
    assert np.abs(grade).max() <= np.arctan(0.05) + 1e-12 and np.abs(grade).max() > 0.01
    # Straight at first: the 2 % crossfall, right side down.
    assert bank[0] == pytest.approx(np.arctan(0.02), rel=1e-12)
    # The specific force holds the van against the crossfall, once the tyres have taken up the
    # side force (a second from the start, which has none): g sin(bank + roll), the body
    # leaning further by its roll gradient (by about 0.7 of the bank with load 1).
    diff = road["truth_ay_sensor"][100:150] - level["truth_ay_sensor"][100:150]
    tilt = bank[100:150] + road["truth_state"][100:150, 3] - level["truth_state"][100:150, 3]
    assert np.all(diff > 0.15)
    np.testing.assert_allclose(diff, 9.81 * np.sin(tilt), atol=0.03)
    with pytest.raises(ValueError, match="road"):
        dekf.simulate("dlc", "load1", road="hilly")


def test_the_road_known_keeps_hs_on_a_banked_circle(tmp_path: pathlib.Path) -> None:
    """The designed road's 100 m circle is superelevated 6 %: the level model reads the bank
    as roll and takes ``hs`` far off; given the road (``run(road=...)`` from the simulated
    map, or a log's ``/road`` channel through ``read_log`` and ``replay``) it keeps ``hs``
    within a few percent. Measured when written (load 1, seed 1): ``hs`` -25 % without the
    road, +2 % with it; the log round trip gives the same road and the replay takes it at
    every step."""
    log = tmp_path / "banked.mcap"
    sim = dekf.simulate("constant-radius", "load1", seed=1, road="designed", output=log)
    road = np.column_stack([sim["truth_road"], sim["truth_road_rate"]])
    assert np.abs(road[:, 1]).max() == pytest.approx(np.arctan(0.06), rel=1e-9)
    hs = sim["truth_params"]["hs"]

    def hs_error(**kw: object) -> float:
        f = dekf.DualEkf(vx0=vx0_of(sim))
        out = f.run(sim["t"], sim["u"], sim["z"], torques=sim["wheel_torques"], **kw)
        assert out["ok"].all()
        return float(out["params"][-1, 2] / hs - 1.0)

    blind, known = hs_error(), hs_error(road=road)
    assert abs(known) < 0.06 and abs(blind) > 0.15, (known, blind)
    # The log carries the road on /road; read_log holds it at the IMU samples as the replay.
    got = dekf.read_log(log)
    np.testing.assert_allclose(got["road"], road, rtol=0, atol=1e-12)
    s = dekf.replay(log, tmp_path / "out.mcap")
    assert s["steps_with_road"] == s["steps"] > 0
    assert abs(s["param_error_pct"]["hs"]) < 6.0
    level = dekf.replay(log, tmp_path / "level.mcap", no_road=True)
    assert level["steps_with_road"] == 0 and abs(level["param_error_pct"]["hs"]) > 15.0
    # A road the model cannot take fails its step, the filter unchanged.
    f = dekf.DualEkf(vx0=vx0_of(sim))
    bad = road[:3].copy()
    bad[2, 1] = 1.0
    out = f.run(sim["t"][:3], sim["u"][:3], sim["z"][:3], road=bad)
    assert list(out["ok"]) == [True, True, False]
    with pytest.raises(dekf.InvalidParameterError, match="road.bank"):
        f.set_road(0.0, float("nan"))
    f.set_road(0.01, -0.02, 0.003)
    assert f.road == (0.01, -0.02, 0.003)


def test_calibrate_imu_finds_a_turned_imu(tmp_path: pathlib.Path) -> None:
    """``calibrate_imu`` on a route from an IMU turned a degree or two (its log with all six
    axes): the angles are the simulator's, the pitch to a tenth of a degree, each determined,
    and ``suggested`` is what to configure; the default four-axis log is refused with the
    reason, and a bad vehicle file is a ConfigError."""
    truth = [0.0175, -0.026, 0.044]
    p = tmp_path / "route.mcap"
    dekf.simulate("route", "load2", seed=3, output=p, imu_rotation=truth)
    c = dekf.calibrate_imu(p)
    found = [c["imu_rotation"][k]["value"] for k in ("roll", "pitch", "yaw")]
    err = np.degrees(np.subtract(found, truth))
    assert abs(err[1]) < 0.15 and abs(err[0]) < 0.5 and abs(err[2]) < 0.5, err
    for k in ("roll", "pitch", "yaw"):
        a = c["imu_rotation"][k]
        assert a["determined"] and 0.0 < a["std"] < np.radians(1.0), a
    np.testing.assert_array_equal(c["suggested"], found)
    assert c["windows"] > 500 and c["configured"] == [0.0, 0.0, 0.0]
    # The found mounting read back: the body's ax and ay from the turned IMU's log are the
    # truth simulator's body-axes readings to the misalignment left (a tenth of a degree).
    r = dekf.read_log(p, imu_rotation=c["suggested"])
    sim_ay = dekf.simulate("route", "load2", seed=3)["imu"][:, 1]
    assert np.nanmax(np.abs(r["z"][:, 1] - sim_ay)) < 0.05
    # The replay that calibrates first uses the suggested angles and reports them.
    s = dekf.replay(p, tmp_path / "auto.mcap", outputs_only=True, calibrate_imu=True)
    assert s["imu_calibration"]["suggested"] == c["suggested"]
    plain = dekf.replay(p, tmp_path / "plain.mcap", outputs_only=True)
    assert "imu_calibration" not in plain
    assert s["params"]["mass"]["value"] != plain["params"]["mass"]["value"]
    four = tmp_path / "four.mcap"
    dekf.simulate("dlc", "load2", seed=3, output=four)
    with pytest.raises(dekf.LogError, match="az, pitch_rate"):
        dekf.calibrate_imu(four)
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nwheelbase = -1\n")
    with pytest.raises(dekf.ConfigError):
        dekf.calibrate_imu(p, vehicle=bad)
