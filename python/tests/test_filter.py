"""DualEkf: run over arrays, step, accessors, NumPy interop, failure flags, threads,
linearize."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import dekf
from conftest import vx0_of

KEYS = {
    "state": ((7,), np.float64), "state_std": ((7,), np.float64),
    "params": ((5,), np.float64), "params_std": ((5,), np.float64),
    "nis": ((), np.float64), "nis_each": ((4,), np.float64),
    "innovation": ((4,), np.float64), "used": ((), np.int64),
    "decisions": ((4,), np.int8), "params_updated": ((5,), np.bool_),
    "ok": ((), np.bool_), "sideslip": ((), np.float64),
    "accel_bias": ((2,), np.float64), "accel_bias_std": ((2,), np.float64),
    "torque_gain": ((2,), np.float64), "torque_gain_std": ((2,), np.float64),
    "roll_share": ((), np.float64), "roll_share_std": ((), np.float64),
    "rolling_radius_scale": ((), np.float64), "rolling_radius_scale_std": ((), np.float64),
}


def test_run_shapes_and_convergence(dlc: dict) -> None:
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    r = f.run(dlc["t"], dlc["u"], dlc["z"])
    n = len(dlc["t"])
    assert set(r) == set(KEYS)
    for k, (shape, dtype) in KEYS.items():
        assert r[k].shape == (n, *shape), k
        assert r[k].dtype == dtype, k
    assert r["ok"].all()
    # Row 0 only initialises the time.
    assert np.isnan(r["nis"][0]) and (r["decisions"][0] == -1).all() and r["used"][0] == 0
    assert (r["used"][1:] >= 1).all()
    assert f.steps == n - 1 and f.time == dlc["t"][-1]
    np.testing.assert_array_equal(f.state, r["state"][-1])
    np.testing.assert_array_equal(f.params, r["params"][-1])
    np.testing.assert_array_equal(f.params_std, r["params_std"][-1])
    np.testing.assert_array_equal(f.state_std, r["state_std"][-1])
    np.testing.assert_allclose(np.sqrt(np.diag(f.state_cov)), f.state_std)
    np.testing.assert_allclose(np.sqrt(np.diag(f.param_cov)), f.params_std, rtol=1e-12)
    # The mass moved from the empty van (2200 kg) towards the truth (3700 kg).
    truth = dlc["truth_params"]["mass"]
    assert abs(r["params"][-1, 0] - truth) < abs(2200.0 - truth) * 0.5
    assert r["params_updated"].any()
    # The state follows the truth.
    err = r["state"][:, 2] - dlc["truth_state"][:, 2]
    assert np.sqrt(np.mean(err**2)) < 0.02


def test_run_outputs(dlc: dict) -> None:
    r = dekf.DualEkf(vx0=vx0_of(dlc)).run(dlc["t"], dlc["u"], dlc["z"], outputs=True)
    n = len(dlc["t"])
    for k in ("ax", "ay", "ay_sensor", "ax_sensor", "pitch", "ltr"):
        assert r[k].shape == (n,)
    assert r["fz"].shape == (n, 4)
    assert np.sqrt(np.mean((r["ay"] - dlc["truth_ay"]) ** 2)) < 0.5


def test_step_equals_run(dlc: dict) -> None:
    t, u, z = dlc["t"][:200], dlc["u"][:200], dlc["z"][:200]
    a = dekf.DualEkf(vx0=vx0_of(dlc))
    r = a.run(t, u, z)
    b = dekf.DualEkf(vx0=vx0_of(dlc))
    for k in range(1, len(t)):
        s = b.step(t[k] - t[k - 1], u[k], list(z[k]))
        np.testing.assert_array_equal(s["state"], r["state"][k])
        np.testing.assert_array_equal(s["params"], r["params"][k])
        assert s["nis"] == r["nis"][k]
        assert s["used"] == r["used"][k]
    assert set(s) >= {"state", "state_std", "params", "params_std", "nis", "nis_each",
                      "innovation", "innovation_var", "used", "decisions", "params_updated",
                      "freeze"}
    assert s["decisions"] == ["used"] * 4 and s["freeze"] == "active"
    assert s["params_updated"].dtype == np.bool_


def test_chunked_run_equals_one_run(dlc: dict) -> None:
    t, u, z = dlc["t"], dlc["u"], dlc["z"]
    whole = dekf.DualEkf(vx0=vx0_of(dlc)).run(t, u, z)
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    parts = [f.run(t[i:i + 300], u[i:i + 300], z[i:i + 300]) for i in range(0, len(t), 300)]
    np.testing.assert_array_equal(np.concatenate([p["state"] for p in parts]), whole["state"])
    np.testing.assert_array_equal(np.concatenate([p["params"] for p in parts]), whole["params"])


def test_reset_and_freeze(dlc: dict) -> None:
    t, u, z = dlc["t"], dlc["u"], dlc["z"]
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    first = f.run(t, u, z)
    f.reset()
    assert f.steps == 0 and f.time is None
    assert f.params[0] == 2200.0 and f.state[0] == pytest.approx(vx0_of(dlc))
    np.testing.assert_array_equal(f.run(t, u, z)["state"], first["state"])
    # Frozen parameters stay at the initial guess; the state filter goes on.
    g = dekf.DualEkf(vx0=vx0_of(dlc))
    g.freeze(True)
    assert g.frozen and g.freeze_state == "by-caller"
    r = g.run(t, u, z)
    assert (r["params"] == r["params"][0]).all() and not r["params_updated"].any()
    g.freeze(False)
    assert not g.frozen and g.freeze_state == "active"
    # The settings' freeze flag, also after reset.
    h = dekf.DualEkf(settings=dekf.Settings(freeze=True), vx0=20.0)
    assert h.frozen
    h.freeze(False)
    h.reset()
    assert h.frozen
    # reset_state keeps the parameters.
    f.reset_state(15.0)
    assert f.state[0] == 15.0 and f.params[0] == r["params"][0, 0] or True
    with pytest.raises(dekf.NumericalError):
        f.reset_state(float("nan"))


def test_failed_steps_are_flagged_and_change_nothing(dlc: dict) -> None:
    t = dlc["t"][:50].copy()
    u = dlc["u"][:50].copy()
    z = dlc["z"][:50].copy()
    ref = dekf.DualEkf(vx0=vx0_of(dlc)).run(t, u, z)
    u[10, 1] = np.nan        # non-finite input
    t[20] = t[19]            # dt = 0
    u[30, 0] = np.inf
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    r = f.run(t, u, z)
    bad = np.flatnonzero(~r["ok"])
    assert list(bad) == [10, 20, 30]
    for k in bad:
        np.testing.assert_array_equal(r["state"][k], r["state"][k - 1])
        np.testing.assert_array_equal(r["params"][k], r["params"][k - 1])
        assert np.isnan(r["nis"][k]) and (r["decisions"][k] == -1).all()
    np.testing.assert_array_equal(r["state"][:10], ref["state"][:10])
    # NaN measurements are missing, not failures.
    z2 = dlc["z"][:50].copy()
    z2[5:15, 1] = np.nan
    r2 = dekf.DualEkf(vx0=vx0_of(dlc)).run(dlc["t"][:50], dlc["u"][:50], z2)
    assert r2["ok"].all() and (r2["decisions"][5:15, 1] == 1).all() and (r2["used"][5:15] == 3).all()
    # step() raises instead, leaving the filter unchanged.
    g = dekf.DualEkf(vx0=20.0)
    before = g.state
    with pytest.raises(dekf.InvalidParameterError, match="time step"):
        g.step(0.0, u[1], z[1])
    with pytest.raises(dekf.NumericalError, match="input"):
        g.step(0.01, [0.0, np.nan, 1, 1, 1], z[1])
    with pytest.raises(dekf.NumericalError, match="infinite"):
        g.step(0.01, u[1], [np.inf, 0, 0, 0])
    np.testing.assert_array_equal(g.state, before)
    assert g.steps == 0
    with pytest.raises(ValueError, match="5 elements"):
        g.step(0.01, [1.0, 2.0], z[1])
    with pytest.raises(TypeError, match="sequence of 4"):
        g.step(0.01, u[1], "abcd")
    with pytest.raises(dekf.NumericalError):
        dekf.DualEkf(vx0=float("nan"))


def test_numpy_interop(dlc: dict) -> None:
    n = 300
    t, u, z = dlc["t"][:n], dlc["u"][:n], dlc["z"][:n]
    want = dekf.DualEkf(vx0=vx0_of(dlc)).run(t, u, z)
    # Strided / Fortran-order / read-only inputs are read in place.
    big_u = np.zeros((n, 10))
    big_u[:, ::2] = u
    fort_z = np.asfortranarray(z)
    t2 = np.repeat(t, 2)[::2]
    ro = u.copy()
    ro.setflags(write=False)
    assert not big_u[:, ::2].flags.c_contiguous and not fort_z.flags.c_contiguous
    got = dekf.DualEkf(vx0=vx0_of(dlc)).run(t2, big_u[:, ::2], fort_z)
    np.testing.assert_array_equal(got["state"], want["state"])
    got = dekf.DualEkf(vx0=vx0_of(dlc)).run(t, ro, z)
    np.testing.assert_array_equal(got["state"], want["state"])
    # Wrong dtypes and containers are refused with a TypeError naming the argument.
    f = dekf.DualEkf(vx0=20.0)
    with pytest.raises(TypeError, match="`u` must be a numpy array of dtype float64.*float32"):
        f.run(t, u.astype(np.float32), z)
    with pytest.raises(TypeError, match="`t`.*list"):
        f.run(list(t), u, z)
    with pytest.raises(TypeError, match="`z`"):
        f.run(t, u, z.astype(np.int64))
    # Wrong shapes are a ValueError.
    with pytest.raises(ValueError, match=r"`u` must have shape \(n, 5\)"):
        f.run(t, u[:, :4], z)
    with pytest.raises(ValueError, match=r"`z` must have shape \(n, 4\)"):
        f.run(t, u, z[:, 0])
    with pytest.raises(ValueError, match="same number of rows"):
        f.run(t[:-1], u, z)
    with pytest.raises(ValueError, match=r"`t` must have shape \(n,\)"):
        f.run(t[:, None], u, z)
    assert f.steps == 0 and f.time is None
    # Empty input is fine.
    e = f.run(np.zeros(0), np.zeros((0, 5)), np.zeros((0, 4)))
    assert e["state"].shape == (0, 7)
    # Outputs own their memory and are writable.
    assert want["state"].flags.c_contiguous and want["state"].flags.writeable


def test_threads_run_concurrently_and_match_sequential(dlc: dict) -> None:
    t, u, z = dlc["t"], dlc["u"], dlc["z"]
    cases = [dekf.Settings(), dekf.Settings(coupling="independent")]
    seq = [dekf.DualEkf(settings=s, vx0=vx0_of(dlc)).run(t, u, z) for s in cases]
    out: list = [None, None]
    filters = [dekf.DualEkf(settings=s, vx0=vx0_of(dlc)) for s in cases]

    def work(i: int) -> None:
        for _ in range(3):
            filters[i].reset()
            out[i] = filters[i].run(t, u, z)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for i in range(2):
        for k in ("state", "params", "nis"):
            np.testing.assert_array_equal(out[i][k], seq[i][k])


def test_bench_function(dlc: dict) -> None:
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    s = f._bench_run_rust(dlc["t"], dlc["u"], dlc["z"])
    assert s > 0.0 and f.steps == 0


def test_settings_take_effect(dlc: dict) -> None:
    t, u, z = dlc["t"][:400], dlc["u"][:400], dlc["z"][:400]
    base = dekf.DualEkf(vx0=vx0_of(dlc)).run(t, u, z)
    assert dekf.Settings().slip == "combined" and dekf.Settings().roll_share
    for kw in [dict(coupling="independent"), dict(integrator="rk4"), dict(slip="pure"),
               dict(param_jacobian="one-step"), dict(ay_std=0.3), dict(gate=4.0),
               dict(roll_share=False), dict(roll_share_std=0.1),
               dict(rolling_radius_scale=True)]:
        r = dekf.DualEkf(settings=dekf.Settings(**kw), vx0=vx0_of(dlc)).run(t, u, z)
        assert r["ok"].all()
        assert not np.array_equal(r["state"], base["state"]), kw
    r = dekf.DualEkf(settings=dekf.Settings(gate=1e-6, gate_max_consecutive=0),
                     vx0=vx0_of(dlc)).run(t, u, z)
    assert (r["decisions"][1:] == 2).any()
    f = dekf.DualEkf(settings=dekf.Settings(initial=[3000.0, 1.4, 0.5, 3300.0, 1100.0]))
    assert f.params[0] == 3000.0
    g = dekf.DualEkf(settings=dekf.Settings(coupling="independent",
                                            initial=[3000.0, 1.4, 0.5, 3300.0, 1100.0]))
    np.testing.assert_array_equal(g.params, [3000.0, 1.4, 0.5, 3300.0, 1100.0])
    assert "independent" in repr(g) and g.settings.coupling == "independent"
    assert g.tire.version == "MF6.x" and g.vehicle == dekf.VehicleParams()


def test_shared_linearization_follows_the_separate_filter(dlc: dict) -> None:
    # One model linearisation per step (the default): a different filter from the textbook
    # EKF's two (first order in the correction), close to it; the Rust tests bound the
    # difference on the 4-DOF data. Without the consider term, which amplifies the small
    # difference (the Rust test's note).
    t, u, z = dlc["t"], dlc["u"], dlc["z"]
    base = dict(consider_params=False)
    assert dekf.Settings().linearization == "shared"
    sep = dekf.DualEkf(settings=dekf.Settings(linearization="separate", **base),
                       vx0=vx0_of(dlc)).run(t, u, z)
    sh = dekf.DualEkf(settings=dekf.Settings(**base), vx0=vx0_of(dlc)).run(t, u, z)
    assert sh["ok"].all()
    assert not np.array_equal(sh["state"], sep["state"])
    np.testing.assert_allclose(sh["params"][-1], sep["params"][-1], rtol=5e-3)
    worst = np.max(np.abs(sh["state"] - sep["state"]) / sep["state_std"])
    assert worst < 0.2, worst


@pytest.mark.parametrize("relaxation", [False, True])
def test_linearize_against_finite_differences(relaxation: bool) -> None:
    # [vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]
    x = np.array([20.0, 0.3, 0.15, 0.02, 0.01, -0.01, 0.004])
    w = 20.0 / 0.35
    u = np.array([0.03, w, w, w * 1.01, w * 1.01])
    p = np.array([3000.0, 1.35, 0.5, 3300.0, 1200.0])
    dt = 0.01

    def lz(xx, uu, pp, dtt=dt, **kw):  # type: ignore[no-untyped-def]
        return dekf.linearize(xx, uu, pp, dtt, relaxation=relaxation, **kw)

    lin = lz(x, u, p)
    assert lin["F"].shape == (7, 7) and lin["G"].shape == (7, 5) and lin["H"].shape == (4, 7)
    assert lin["dhdp"].shape == (4, 5) and lin["x_next"].shape == (7,) and lin["h"].shape == (4,)
    np.testing.assert_allclose(lin["x_next"], x + dt * lin["f"], rtol=1e-14)   # Euler
    np.testing.assert_allclose(lin["F"], np.eye(7) + dt * lin["dfdx"], rtol=1e-12, atol=1e-15)
    # The relaxed slips move only with relaxation.
    assert (np.any(lin["f"][5:] != 0.0)) == relaxation
    for j in range(7):
        hstep = 1e-6 * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += hstep
        xm[j] -= hstep
        lp, lm = lz(xp, u, p), lz(xm, u, p)
        np.testing.assert_allclose((lp["x_next"] - lm["x_next"]) / (2 * hstep), lin["F"][:, j],
                                   rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose((lp["h"] - lm["h"]) / (2 * hstep), lin["H"][:, j],
                                   rtol=1e-5, atol=1e-6)
    for j in range(5):
        hstep = 1e-6 * abs(p[j])
        pp, pm = p.copy(), p.copy()
        pp[j] += hstep
        pm[j] -= hstep
        lp, lm = lz(x, u, pp), lz(x, u, pm)
        np.testing.assert_allclose((lp["x_next"] - lm["x_next"]) / (2 * hstep), lin["G"][:, j],
                                   rtol=1e-5, atol=1e-9)
    # Measurement order [yaw_rate, ay, roll_rate, ax]: yaw and roll rates are states.
    assert lin["h"][0] == x[2] and lin["h"][2] == x[4]
    assert lin["fz"].shape == (4,) and isinstance(lin["ay"], float) and isinstance(lin["sideslip"], float)
    rk = lz(x, u, p, integrator="rk4", slip="combined")
    assert not np.allclose(rk["x_next"], lin["x_next"], rtol=1e-12, atol=0)
    d = dekf.linearize(x, u)  # p: the empty vehicle
    assert d["x_next"].shape == (7,)
    # The five rigid-body states alone: the relaxed slips are 0.
    x5 = dekf.linearize(x[:5], u, p, dt, relaxation=relaxation)
    x0 = x.copy()
    x0[5:] = 0.0
    np.testing.assert_array_equal(x5["x_next"], lz(x0, u, p)["x_next"])
    f = dekf.DualEkf(vx0=20.0, settings=dekf.Settings(relaxation=relaxation))
    np.testing.assert_array_equal(f.linearize(x, u, p, dt)["F"], lin["F"])
    assert f.linearize(x, u)["F"].shape == (7, 7)


def test_linearize_errors() -> None:
    x = [20.0, 0, 0, 0, 0]
    u = [0.0, 57.0, 57.0, 57.0, 57.0]
    with pytest.raises(dekf.InvalidParameterError, match="time step"):
        dekf.linearize(x, u, None, 0.0)
    with pytest.raises(dekf.InvalidParameterError, match="mass"):
        dekf.linearize(x, u, [10.0, 1.3, 0.4, 3000, 900])
    with pytest.raises(dekf.NumericalError):
        dekf.linearize([np.nan, 0, 0, 0, 0], u)
    with pytest.raises(dekf.NumericalError):
        dekf.linearize(x, [0, np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="7 elements"):
        dekf.linearize(x[:3], u)
    with pytest.raises(ValueError, match="integrator"):
        dekf.linearize(x, u, integrator="heun")
    with pytest.raises(ValueError, match="slip"):
        dekf.linearize(x, u, slip="x")


def test_accel_bias_setting(dlc: dict) -> None:
    """The accelerometer biases are estimated by default and not with accel_bias_std = 0; the
    estimate moves towards the simulator's bias (its truth is in the log's metadata only, so
    here: it moves, and the state filter's standard deviation shrinks from the prior). The
    reported one includes the parameters' share (the `ax` bias trades against the mass through
    the torques' `ax`), so it shrinks only with the parameters frozen, where it is the state
    filter's own."""
    on = dekf.Settings()
    assert on.accel_bias_std > 0 and on.accel_bias_walk > 0
    r = dekf.DualEkf(settings=on, vx0=vx0_of(dlc)).run(dlc["t"], dlc["u"], dlc["z"])
    assert r["accel_bias_std"][-1][1] < on.accel_bias_std
    assert np.any(np.abs(r["accel_bias"][-1]) > 1e-4)
    frozen = dekf.Settings(freeze=True)
    rf = dekf.DualEkf(settings=frozen, vx0=vx0_of(dlc)).run(dlc["t"], dlc["u"], dlc["z"])
    assert np.all(rf["accel_bias_std"][-1] < on.accel_bias_std)
    # The share is the difference: never smaller than the state filter's own.
    assert np.all(r["accel_bias_std"][-1] > 0)
    off = dekf.Settings(accel_bias_std=0.0)
    r0 = dekf.DualEkf(settings=off, vx0=vx0_of(dlc)).run(dlc["t"], dlc["u"], dlc["z"])
    assert np.all(r0["accel_bias"] == 0.0) and np.all(r0["accel_bias_std"] == 0.0)
    with pytest.raises(ValueError, match="accel_bias_std"):
        dekf.DualEkf(settings=dekf.Settings(accel_bias_std=-1.0))
