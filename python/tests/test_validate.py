"""``dekf.validate``: the Rust validation's scoring, and the same numbers from ``DualEkf.run``.

The figures of ``python/validation/reproduce_thesis.py`` come from ``DualEkf.run`` over
``dekf.simulate`` arrays; its tables from ``dekf.validate``. These tests show that both give
the Rust validation's numbers (``dekf_core::sim::validation::run_case``, used by
``examples/validate.rs`` and the CI targets).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dekf
from conftest import vx0_of


def test_validate_equals_a_python_run_of_the_same_case(dlc: dict) -> None:
    v = dekf.validate("dlc", "load1", seed=3)  # the `dlc` fixture's case
    assert set(v) == {"with", "without"}
    f = dekf.DualEkf(vx0=vx0_of(dlc))
    # The simulated log's wheel torques, as the validation feeds them.
    out = f.run(dlc["t"], dlc["u"], dlc["z"], torques=dlc["wheel_torques"])
    truth = np.array([dlc["truth_params"][k] for k in dekf.PARAM_NAMES])
    final = out["params"][-1]
    np.testing.assert_allclose(v["with"]["param_err_pct"], 100 * (final - truth) / truth,
                               rtol=0, atol=1e-9)
    sd = out["params_std"][-1]
    assert v["with"]["inside_2sigma"] == [bool(x) for x in np.abs(final - truth) <= 2 * sd]
    np.testing.assert_allclose(v["with"]["param_std_pct"], 100 * sd / truth, rtol=0, atol=1e-9)
    # The yaw-rate RMS over the stepped rows (row 0 only sets the time).
    yaw = out["state"][1:, 2] - dlc["truth_state"][1:, 2]
    assert v["with"]["rms"]["yaw_rate"] == pytest.approx(np.sqrt(np.mean(yaw**2)), rel=1e-9)
    assert v["with"]["steps"] == len(dlc["t"]) - 1 and v["with"]["failed"] == 0
    # Without update the parameters stay at the empty van: load 1 is 68 % heavier.
    assert v["without"]["param_err_pct"][0] == pytest.approx(100 * (2200 / 3700 - 1), abs=1e-9)
    assert set(v["with"]["rms"]) == {"ax", "ay", "roll_rate", "roll", "yaw_rate", "sideslip"}
    assert v["with"]["nees"] > 0


def test_validate_with_the_imu_off_the_cog() -> None:
    # The simulated IMU bolted under the cab floor; the estimator told where it is, or not
    # (measured, DLC with load 1, seed 1: mass -1.6 % against -26 %).
    pos = (-0.9, 0.25, 0.1)
    placed = dekf.validate("dlc", "load1", seed=1, imu_position=pos,
                           vehicle=dekf.VehicleParams(imu_position=pos))
    ignored = dekf.validate("dlc", "load1", seed=1, imu_position=pos)
    m_placed, m_ignored = placed["with"]["param_err_pct"][0], ignored["with"]["param_err_pct"][0]
    assert abs(m_placed) < 3.0, m_placed
    assert abs(m_ignored) > 10.0, m_ignored
    sim = dekf.simulate("dlc", "load1", seed=1, imu_position=pos)
    at_cog = dekf.simulate("dlc", "load1", seed=1)
    # The same drive (the IMU does not steer it), read at another place.
    np.testing.assert_array_equal(sim["truth_state"], at_cog["truth_state"])
    assert np.max(np.abs(sim["z"][:, 1] - at_cog["z"][:, 1])) > 0.3
    with pytest.raises(dekf.InvalidParameterError, match="imu_position"):
        dekf.simulate("dlc", "load1", imu_position=(math.inf, 0.0, 0.0))


def test_validate_on_a_designed_road_with_and_without_the_road() -> None:
    # The 6 % superelevated circle, load 2 (docs/validation.md: hs -41 % unknown, +1.5 %
    # known over 20 seeds); the same run scored as a Python run given the simulated road.
    blind = dekf.validate("constant-radius", "load2", seed=2, road="designed")
    known = dekf.validate("constant-radius", "load2", seed=2, road="designed", road_known=True)
    hs_blind, hs_known = blind["with"]["param_err_pct"][2], known["with"]["param_err_pct"][2]
    assert abs(hs_known) < 8.0 and hs_blind < -20.0, (hs_known, hs_blind)
    sim = dekf.simulate("constant-radius", "load2", seed=2, road="designed")
    road = np.column_stack([sim["truth_road"], sim["truth_road_rate"]])
    out = dekf.DualEkf(vx0=vx0_of(sim)).run(sim["t"], sim["u"], sim["z"],
                                            torques=sim["wheel_torques"], road=road)
    truth = np.array([sim["truth_params"][k] for k in dekf.PARAM_NAMES])
    np.testing.assert_allclose(known["with"]["param_err_pct"],
                               100 * (out["params"][-1] - truth) / truth, rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="road"):
        dekf.validate("dlc", "load1", road="hilly")


def test_simulate_input_latencies() -> None:
    # Wheel speeds 30 ms (three samples) older than the IMU sample they come with; the IMU
    # and the truth are those of the same drive.
    base = dekf.simulate("accel-brake", "load1", seed=1)
    late = dekf.simulate("accel-brake", "load1", seed=1, latency_wheels=0.03)
    np.testing.assert_array_equal(late["z"], base["z"])
    np.testing.assert_array_equal(late["truth_state"], base["truth_state"])
    true_w, read = late["truth_wheel_speeds"], late["u"][:, 1:]
    # Readings = the truth three samples earlier plus the sensor's noise (0.05 rad/s rms),
    # far from the truth of their own sample while the van accelerates and brakes.
    assert np.abs(read[3:] - true_w[:-3]).mean() < 0.06
    assert np.abs(read[3:] - true_w[3:]).mean() > 2 * np.abs(read[3:] - true_w[:-3]).mean()
    with pytest.raises(dekf.InvalidParameterError, match="steering_latency"):
        dekf.simulate("dlc", "load1", latency_steering=0.3)


def test_validate_errors() -> None:
    with pytest.raises(ValueError, match="maneuver"):
        dekf.validate("slalom", "load1")
    with pytest.raises(ValueError, match="load"):
        dekf.validate("dlc", "load9")
    with pytest.raises(ValueError, match="slip"):
        dekf.validate("dlc", "load1", settings=dekf.Settings(slip="mixed"))
