"""Cross-check against filterpy: the 4-DOF state EKF (parameters frozen, gate disabled)
driven step by step with filterpy's ExtendedKalmanFilter and dekf's model and Jacobians
(`dekf.linearize`) gives the same state estimates as `DualEkf.run` to 1e-9.

The filterpy loop, and what of dekf's Dual EKF it reproduces (zero-order hold, the input noise
in Q and R, Joseph form), is tools/filterpy_peer.py.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import dekf
from conftest import vx0_of

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
import filterpy_peer  # noqa: E402


@pytest.mark.parametrize("maneuver,relaxation",
                         [("dlc", False), ("constant-radius", False), ("dlc", True)])
def test_state_ekf_matches_filterpy(maneuver: str, relaxation: bool, dlc: dict) -> None:
    sim = dlc if maneuver == "dlc" else dekf.simulate(maneuver, "load2", seed=5)
    n = min(len(sim["t"]), 3000)
    t, u, z = sim["t"][:n], sim["u"][:n], sim["z"][:n]
    # The peer is the textbook vehicle-state EKF: two linearisations per step, no accelerometer
    # bias states, no consider term (the frozen parameters taken as exact), and the measured
    # wheel speeds fed to the model as they are (no longitudinal tyre relaxation, which dekf
    # applies to the inputs between steps).
    settings = dekf.Settings(freeze=True, gate=float("inf"), relaxation=relaxation,
                             accel_bias_std=0.0, consider_params=False, linearization="separate",
                             longitudinal_relaxation=False)
    vx0 = vx0_of(sim)
    # The peer feeds the road-wheel angle to the model as measured (no steering lag).
    f = dekf.DualEkf(vehicle=dekf.VehicleParams(steering_lag=0.0), settings=settings, vx0=vx0)
    out = f.run(t, u, z)
    assert out["ok"].all() and (out["used"][1:] == 4).all()
    # The input noise is on, so Q and R carry the input Jacobians' terms.
    assert settings.steering_std > 0 and settings.wheel_speed_std > 0

    def lin(x, u, p, dt):  # type: ignore[no-untyped-def]
        return dekf.linearize(x, u, p, dt, relaxation=relaxation)

    states, stds = filterpy_peer.state_ekf(lin, settings, dekf.VehicleParams().steering_ratio,
                                           t, u, z, f.params, vx0, relaxation=relaxation)
    np.testing.assert_allclose(stds[1:], out["state_std"][1:], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(states, out["state"], rtol=0.0, atol=1e-9)
    # Not a trivial agreement: the filter moved the state a lot.
    assert np.ptp(out["state"][:, 2]) > 0.02
    # With relaxation the relaxed slips move too; without, they stay at 0.
    assert (np.ptp(out["state"][:, 5]) > 1e-3) == relaxation
