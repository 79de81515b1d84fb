"""VehicleParams and Settings: defaults, dict and TOML round trips, every error path."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import dekf
from conftest import vx0_of

REPO = pathlib.Path(__file__).resolve().parents[2]

VEHICLE_KEYS = [
    "wheelbase", "track_front", "track_rear", "wheel_radius", "unsprung_mass",
    "roll_stiffness", "roll_damping", "steering_ratio", "pitch_stiffness", "front_roll_share",
    "wheel_inertia", "rolling_resistance", "steering_lag", "load_transfer_iterations",
    "imu_position", "imu_rotation", "mass", "b", "hs", "iz", "ix",
]


def test_vehicle_defaults_are_the_thesis_van() -> None:
    v = dekf.VehicleParams()
    assert (v.wheelbase, v.track_front, v.wheel_radius, v.steering_ratio) == (2.7, 1.54, 0.35, 21.45)
    assert (v.mass, v.b, v.hs, v.iz, v.ix) == (2200.0, 1.3, 0.41, 3000.0, 950.0)
    assert v.pitch_stiffness == 350000.0
    assert v.front_roll_share == 0.5
    assert (v.wheel_inertia, v.rolling_resistance) == (1.136, 0.010)
    assert v.steering_lag == 0.02
    assert v.load_transfer_iterations == 2
    assert list(v.to_dict()) == VEHICLE_KEYS
    assert math.isinf(dekf.VehicleParams(pitch_stiffness=math.inf).pitch_stiffness)
    assert "wheelbase=2.7" in repr(v)


def test_vehicle_dict_round_trip_and_equality() -> None:
    v = dekf.VehicleParams(mass=2500.0, wheelbase=3.0)
    d = v.to_dict()
    assert d["mass"] == 2500.0 and d["wheelbase"] == 3.0
    w = dekf.VehicleParams.from_dict(d)
    assert w == v and w != dekf.VehicleParams() and v != "x"
    w.mass = 2600.0
    assert w.mass == 2600.0 and w != v


def test_vehicle_invalid_values() -> None:
    with pytest.raises(dekf.InvalidParameterError, match="wheelbase"):
        dekf.VehicleParams(wheelbase=-1.0)
    with pytest.raises(dekf.InvalidParameterError, match="b"):
        dekf.VehicleParams(b=5.0)
    with pytest.raises(dekf.InvalidParameterError, match="mass"):
        dekf.VehicleParams(mass=100.0)
    with pytest.raises(TypeError):
        dekf.VehicleParams.from_dict({"wheelbase_mm": 2700.0})
    v = dekf.VehicleParams()
    v.roll_stiffness = math.nan
    with pytest.raises(dekf.InvalidParameterError, match="roll_stiffness"):
        v.validate()
    with pytest.raises(dekf.InvalidParameterError):
        dekf.DualEkf(vehicle=v)


def test_vehicle_load_transfer_iterations(tmp_path: pathlib.Path) -> None:
    for n in (1, 3):
        v = dekf.VehicleParams(load_transfer_iterations=n)
        assert v.load_transfer_iterations == n and v != dekf.VehicleParams()
        d = v.to_dict()
        assert d["load_transfer_iterations"] == n and type(d["load_transfer_iterations"]) is int
        assert dekf.VehicleParams.from_dict(d) == v
        assert f"load_transfer_iterations={n}," in repr(v)
        text = v.to_toml()
        assert f"load_transfer_iterations = {n}\n" in text
        p = tmp_path / f"lti{n}.toml"
        p.write_text(text)
        assert dekf.VehicleParams.from_toml(p) == v
        assert dekf.DualEkf.from_config(p, vx0=10.0).vehicle == v
        w = dekf.VehicleParams()
        w.load_transfer_iterations = n
        assert w == v
    # It reaches the model: the tyre loads of a transient point depend on it.
    x, u = [15.0, 0.5, 0.3, 0.03, 0.2], [0.04, 43.0, 43.0, 43.0, 43.0]
    fz = [dekf.linearize(x, u, vehicle=dekf.VehicleParams(load_transfer_iterations=n))["fz"]
          for n in (1, 3)]
    assert any(abs(a - b) > 1e-3 for a, b in zip(*fz))
    w = dekf.VehicleParams(load_transfer_iterations=3)
    for bad in (-1, 9, 300):
        with pytest.raises(ValueError, match="load_transfer_iterations"):
            dekf.VehicleParams(load_transfer_iterations=bad)
        with pytest.raises(ValueError, match="load_transfer_iterations"):
            w.load_transfer_iterations = bad
    assert w.load_transfer_iterations == 3
    with pytest.raises(TypeError):
        dekf.VehicleParams(load_transfer_iterations=1.5)
    bad = tmp_path / "bad.toml"
    bad.write_text(dekf.VehicleParams().to_toml().replace("load_transfer_iterations = 2",
                                                          "load_transfer_iterations = 9"))
    with pytest.raises(dekf.ConfigError, match=r"\[vehicle\] load_transfer_iterations"):
        dekf.VehicleParams.from_toml(bad)


def test_vehicle_imu_position(tmp_path: pathlib.Path) -> None:
    v = dekf.VehicleParams()
    assert v.imu_position is None and v.to_dict()["imu_position"] is None
    assert "imu_position=None," in repr(v)
    w = dekf.VehicleParams(imu_position=(-0.9, 0.25, 0.1))
    assert w.imu_position == [-0.9, 0.25, 0.1] and w != v
    assert "imu_position=[-0.9, 0.25, 0.1]," in repr(w)
    assert dekf.VehicleParams.from_dict(w.to_dict()) == w
    p = tmp_path / "imu.toml"
    p.write_text(w.to_toml())
    assert "imu_position = [-0.9, 0.25, 0.1]" in p.read_text()
    assert dekf.VehicleParams.from_toml(p) == w
    v.imu_position = [-0.9, 0.25, 0.1]
    assert v == w
    # It reaches the model's accelerometers (not the states' derivatives): an IMU ahead of
    # the CoG of a van yawing at 0.3 rad/s reads the centripetal -r^2 x along x.
    x, u = [15.0, 0.0, 0.3, 0.0, 0.0], [0.0, 43.0, 43.0, 43.0, 43.0]
    at_cog = dekf.linearize(x, u)
    ahead = dekf.linearize(x, u, vehicle=dekf.VehicleParams(imu_position=(0.5, 0.0, 0.41)))
    np.testing.assert_array_equal(ahead["f"], at_cog["f"])
    # 0.5 m ahead of the front axle is 1.8 m ahead of the empty van's CoG (b = 1.3).
    assert ahead["h"][3] - at_cog["h"][3] == pytest.approx(-(0.3**2) * 1.8, abs=0.02)
    for bad in ((-900.0, 250.0, 100.0), (math.nan, 0.0, 0.0)):
        with pytest.raises(dekf.InvalidParameterError, match="imu_position"):
            dekf.VehicleParams(imu_position=bad)
    with pytest.raises(ValueError, match="length 3"):
        dekf.VehicleParams(imu_position=(1.0, 2.0))
    p.write_text(w.to_toml().replace("[-0.9, 0.25, 0.1]", "[-900.0, 250.0, 100.0]"))
    with pytest.raises(dekf.ConfigError, match=r"\[vehicle\] imu_position"):
        dekf.VehicleParams.from_toml(p)


def test_vehicle_imu_rotation_and_a_turned_imu_s_log(tmp_path: pathlib.Path) -> None:
    """``imu_rotation`` round-trips like the other keys, is refused in degrees, and a log from
    a turned IMU read with it gives the aligned IMU's measurements (the same noise draws in
    other axes) and the same estimate; without it the estimate is off."""
    v = dekf.VehicleParams()
    assert v.imu_rotation is None and "imu_rotation=None," in repr(v)
    rot = [0.02, -0.035, 0.05]
    w = dekf.VehicleParams(imu_rotation=rot)
    assert w.imu_rotation == rot and dekf.VehicleParams.from_dict(w.to_dict()) == w
    p = tmp_path / "rot.toml"
    p.write_text(w.to_toml())
    assert "imu_rotation = [0.02, -0.035, 0.05]" in p.read_text()
    assert dekf.VehicleParams.from_toml(p) == w
    with pytest.raises(dekf.InvalidParameterError, match="radians, not degrees"):
        dekf.VehicleParams(imu_rotation=(0.0, 0.0, 180.0))
    aligned = dekf.simulate("dlc", "load1", output=tmp_path / "aligned.mcap")
    turned = dekf.simulate("dlc", "load1", output=tmp_path / "turned.mcap", imu_rotation=rot)
    # simulate's z is the turned IMU's readings taken back into the body's axes: the aligned
    # IMU's up to the few-percent share of the other axes' noise the small turn mixes in
    # (0.05 rad of the 0.03 m/s^2 accelerometer noise; gravity's 0.34 m/s^2 in ax when
    # ignored).
    np.testing.assert_allclose(turned["z"], aligned["z"], atol=0.01)
    a = dekf.read_log(tmp_path / "aligned.mcap")
    t = dekf.read_log(tmp_path / "turned.mcap", imu_rotation=rot)
    np.testing.assert_allclose(t["z"], a["z"], atol=0.01)
    np.testing.assert_allclose(t["z"], turned["z"], rtol=0, atol=1e-12)  # through the log
    ignored = dekf.read_log(tmp_path / "turned.mcap")
    assert np.abs(ignored["z"][:, 3] - a["z"][:, 3]).mean() > 0.2  # ax reads gravity's pitch
    with pytest.raises(dekf.InvalidParameterError, match="imu_rotation"):
        dekf.read_log(tmp_path / "turned.mcap", imu_rotation=(0.0, 0.0, 180.0))
    toml = tmp_path / "vehicle.toml"
    toml.write_text(w.to_toml())
    mass = lambda log, veh=None: dekf.replay(  # noqa: E731
        log, tmp_path / "o.mcap", vehicle=veh)["params"]["mass"]["value"]
    reference = mass(tmp_path / "aligned.mcap")
    assert mass(tmp_path / "turned.mcap", toml) == pytest.approx(reference, rel=0.005)
    assert abs(mass(tmp_path / "turned.mcap") / reference - 1.0) > 0.03


def test_vehicle_toml_round_trip(tmp_path: pathlib.Path) -> None:
    v = dekf.VehicleParams(mass=2400.0, steering_ratio=18.0)
    text = v.to_toml()
    assert "[vehicle]" in text and "[vehicle.empty]" in text
    p = tmp_path / "van.toml"
    p.write_text(text)
    assert dekf.VehicleParams.from_toml(p) == v
    assert dekf.VehicleParams.from_toml(str(p)) == v
    f = dekf.DualEkf.from_config(p, vx0=10.0)
    assert f.vehicle == v
    assert f.settings.initial == [2400.0, 1.3, 0.41, 3000.0, 950.0]


def test_vehicle_toml_errors(tmp_path: pathlib.Path) -> None:
    with pytest.raises(dekf.ConfigError, match="cannot read"):
        dekf.VehicleParams.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(dekf.VehicleParams().to_toml().replace("wheelbase = 2.7", "wheelbase = 2700.0"))
    with pytest.raises(dekf.ConfigError, match="check the unit"):
        dekf.VehicleParams.from_toml(bad)
    bad.write_text("[vehicle]\nwheelbase = 2.7\n")
    with pytest.raises(dekf.ConfigError, match="invalid vehicle configuration"):
        dekf.VehicleParams.from_toml(bad)
    with pytest.raises(dekf.ConfigError):
        dekf.DualEkf.from_config(bad)


def test_settings_defaults_and_kwargs() -> None:
    s = dekf.Settings()
    assert s.coupling == "parallel-axis" and s.param_jacobian == "recurrent"
    assert s.integrator == "euler" and s.slip == "combined" and s.freeze is False
    # Numbers are the core's defaults (VehicleSettings::thesis_van), which the tuning may change.
    assert s.gate > 0 and s.initial is None and s.p_min is None
    assert all(v > 0 for v in (s.yaw_rate_std, s.ay_std, s.roll_rate_std, s.ax_std))
    assert s.wheel_speed_std > 0 and s.steering_std > 0
    assert dekf.Settings(wheel_speed_std=0.0, steering_std=0.0).wheel_speed_std == 0.0
    assert len(s.qs) == 7 and len(s.state_std0) == 7
    t = dekf.Settings(coupling="independent", gate=math.inf, freeze=True, integrator="rk4",
                      slip="combined", param_jacobian="one-step", initial=[3000, 1.4, 0.6, 3500, 1300])
    assert t.coupling == "independent" and math.isinf(t.gate) and t.freeze
    assert t.initial == [3000.0, 1.4, 0.6, 3500.0, 1300.0]
    d = t.to_dict()
    assert dekf.Settings.from_dict(d) == t and t != s
    assert "independent" in repr(t)


def test_settings_errors() -> None:
    with pytest.raises(ValueError, match="coupling"):
        dekf.Settings(coupling="magic")
    with pytest.raises(ValueError, match="integrator"):
        dekf.Settings(integrator="rk45")
    with pytest.raises(ValueError, match="linearization"):
        dekf.Settings(linearization="twice")
    with pytest.raises(ValueError, match="slip"):
        dekf.Settings(slip="mixed")
    with pytest.raises(ValueError, match="param_jacobian"):
        dekf.Settings(param_jacobian="other")
    for bad in (-0.001, math.nan, math.inf):
        with pytest.raises(ValueError, match="carcass_damping_time"):
            dekf.Settings(carcass_damping_time=bad)
    with pytest.raises(TypeError, match="unexpected keyword"):
        dekf.Settings(gatee=3.0)
    with pytest.raises(ValueError, match="length 7"):
        dekf.Settings(qs=[1.0, 2.0])  # seven values needed
    with pytest.raises(dekf.InvalidParameterError, match="wheel_speed"):
        dekf.Settings(wheel_speed_std=-0.1)
    with pytest.raises(dekf.InvalidParameterError, match="pitch_stiffness"):
        dekf.VehicleParams(pitch_stiffness=0.0)
    with pytest.raises(dekf.InvalidParameterError, match="front_roll_share"):
        dekf.VehicleParams(front_roll_share=1.5)
    with pytest.raises(dekf.InvalidParameterError, match="wheel_inertia"):
        dekf.VehicleParams(wheel_inertia=-1.0)
    with pytest.raises(dekf.InvalidParameterError, match="rolling_resistance"):
        dekf.VehicleParams(rolling_resistance=-0.1)
    with pytest.raises(dekf.InvalidParameterError, match="steering_lag"):
        dekf.VehicleParams(steering_lag=-0.01)
    s = dekf.Settings()
    s.param_innovation = "nope"
    with pytest.raises(ValueError, match="param_innovation"):
        s.validate()
    with pytest.raises(ValueError, match="param_innovation"):
        dekf.DualEkf(settings=s)
    with pytest.raises(dekf.InvalidParameterError, match="gate"):
        dekf.DualEkf(settings=dekf.Settings(gate=-1.0))
    with pytest.raises(dekf.InvalidParameterError):
        dekf.DualEkf(settings=dekf.Settings(initial=[100.0, 1.3, 0.41, 3000.0, 950.0]))


def test_settings_tyre_transients(dlc: dict) -> None:
    """The longitudinal relaxation and the carcass damper (four_dof.rs module docs) are
    settings: on by default, and each changes the estimates when switched off."""
    s = dekf.Settings()
    assert s.longitudinal_relaxation and s.relaxation and s.carcass_damping_time == 0.003
    t, u, z = dlc["t"][:600], dlc["u"][:600], dlc["z"][:600]
    vx0 = vx0_of(dlc)

    def params(**kw) -> np.ndarray:  # type: ignore[no-untyped-def]
        f = dekf.DualEkf(settings=dekf.Settings(**kw), vx0=vx0)
        out = f.run(t, u, z)
        assert out["ok"].all()
        return np.asarray(f.params)

    base = params()
    assert np.all(np.isfinite(base))
    for kw in ({"longitudinal_relaxation": False}, {"carcass_damping_time": 0.0}):
        other = params(**kw)
        assert not np.allclose(other, base, rtol=1e-9, atol=0.0), kw
    d = dekf.Settings(longitudinal_relaxation=False, carcass_damping_time=0.001).to_dict()
    assert d["longitudinal_relaxation"] is False and d["carcass_damping_time"] == 0.001
    assert dekf.Settings.from_dict(d).to_dict() == d


def test_settings_effective_rolling_radius(dlc: dict, tmp_path: pathlib.Path) -> None:
    """The wheels roll at the tyre's effective rolling radius of their load (four_dof.rs,
    "Rolling radius"): a setting, on by default; off, the model rolls at wheel_radius, which
    changes the estimates; a tyre without VERTICAL_STIFFNESS needs it off. The first speed from
    the wheel speeds follows the same radius."""
    assert dekf.Settings().effective_rolling_radius
    t, u, z = dlc["t"][:600], dlc["u"][:600], dlc["z"][:600]
    on = dekf.DualEkf(vx0=vx0_of(dlc))
    assert on.run(t, u, z)["ok"].all()
    off_settings = dekf.Settings(effective_rolling_radius=False)
    vx0_off = dekf.speed_from_wheels(u[0, 1:], settings=off_settings)
    assert vx0_off == pytest.approx(np.mean(u[0, 1:]) * dekf.VehicleParams().wheel_radius, rel=1e-14)
    r_nominal = float(dekf.Tire.thesis().effective_rolling_radius(4000.0))
    assert vx0_of(dlc) == pytest.approx(np.mean(u[0, 1:]) * r_nominal, rel=1e-14)
    off = dekf.DualEkf(settings=off_settings, vx0=vx0_off)
    assert off.run(t, u, z)["ok"].all()
    assert not np.allclose(off.params, on.params, rtol=1e-6, atol=0.0)
    d = off_settings.to_dict()
    assert d["effective_rolling_radius"] is False
    assert dekf.Settings.from_dict(d) == off_settings
    # linearize follows the keyword: the slips at the two radii differ.
    x, uu = [20.0, 0.0, 0.0, 0.0, 0.0], [0.0] + [20.0 / 0.34] * 4
    assert dekf.linearize(x, uu)["f"][0] != dekf.linearize(x, uu, effective_rolling_radius=False)["f"][0]
    # A tyre without the vertical stiffness: an error naming the setting, unless it is off.
    text = (REPO / "data" / "tires" / "thesis_van_205_60R15_MF62.tir").read_text(encoding="latin-1")
    bare = tmp_path / "no_cz.tir"
    bare.write_text("\n".join(
        line for line in text.splitlines() if not line.strip().startswith("VERTICAL_STIFFNESS")))
    tire = dekf.Tire.from_tir(bare)
    with pytest.raises(ValueError, match="effective_rolling_radius"):
        dekf.DualEkf(tire=tire, vx0=20.0)
    dekf.DualEkf(tire=tire, settings=off_settings, vx0=20.0)
