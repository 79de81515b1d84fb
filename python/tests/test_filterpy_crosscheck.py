"""Cross-check against filterpy: the 4-DOF state EKF (parameters frozen, gate disabled)
driven step by step with filterpy's ExtendedKalmanFilter and dekf's model and Jacobians
(`dekf.linearize`) gives the same state estimates as `DualEkf.run` to 1e-9.

What dekf's Dual EKF does with the parameter filter frozen (crates/dekf-core/src/filter/dual.rs):
- zero-order hold: the prediction to sample k uses the input of the previous step, u[k-1]
  (the first step, to sample 1, has no previous input and uses u[1]); the correction uses
  h(x-, u[k]);
- Q = diag(qs) * dt + Gu Su Gu^T, P0 = diag(state_std0^2), R = diag(std^2) + diag(Hu Su Hu^T):
  the measured inputs' noise Su (wheel speeds, steering angle at the road wheel) carried
  through the input Jacobians of the step (Gu, at the prediction's linearisation point) and
  of the measurement (Hu, at the prior), computed here from the settings;
- Joseph-form update (filterpy's EKF.update is Joseph form too);
- row 0 of `run` only sets the time.
"""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import ExtendedKalmanFilter

import dekf
from conftest import vx0_of


class ModelEKF(ExtendedKalmanFilter):
    """filterpy's EKF whose prediction of the mean is dekf's discrete model step."""

    def __init__(self) -> None:
        super().__init__(dim_x=5, dim_z=4)
        self.x_next: np.ndarray | None = None

    def predict_x(self, u: object = 0) -> None:
        assert self.x_next is not None
        self.x = self.x_next.reshape(5, 1)


@pytest.mark.parametrize("maneuver", ["dlc", "constant-radius"])
def test_state_ekf_matches_filterpy(maneuver: str, dlc: dict) -> None:
    sim = dlc if maneuver == "dlc" else dekf.simulate(maneuver, "load2", seed=5)
    n = min(len(sim["t"]), 3000)
    t, u, z = sim["t"][:n], sim["u"][:n], sim["z"][:n]
    settings = dekf.Settings(freeze=True, gate=float("inf"))
    vx0 = vx0_of(sim)
    f = dekf.DualEkf(settings=settings, vx0=vx0)
    p = f.params
    out = f.run(t, u, z)
    assert out["ok"].all() and (out["used"][1:] == 4).all()

    ekf = ModelEKF()
    ekf.x = np.array([[vx0, 0.0, 0.0, 0.0, 0.0]]).T
    ekf.P = np.diag(np.square(settings.state_std0))
    qs = np.asarray(settings.qs)
    r0 = np.square([settings.yaw_rate_std, settings.ay_std, settings.roll_rate_std,
                    settings.ax_std])
    steer_std = settings.steering_std / dekf.VehicleParams().steering_ratio
    su = np.square([steer_std] + [settings.wheel_speed_std] * 4)
    assert su[0] > 0 and su[1] > 0
    states = [ekf.x.ravel().copy()]
    for k in range(1, n):
        dt = t[k] - t[k - 1]
        u_hold = u[k - 1] if k >= 2 else u[k]
        lin = dekf.linearize(ekf.x.ravel(), u_hold, p, dt)
        ekf.x_next = lin["x_next"]
        ekf.F = lin["F"]
        gu = lin["Gu"]
        ekf.Q = np.diag(qs * dt) + gu @ np.diag(su) @ gu.T
        ekf.predict()
        uk = u[k]
        hu = dekf.linearize(ekf.x.ravel(), uk, p, dt)["dhdu"]
        ekf.R = np.diag(r0 + np.square(hu) @ su)

        def hjac(x: np.ndarray, uk: np.ndarray = uk) -> np.ndarray:
            return dekf.linearize(x.ravel(), uk, p, dt)["H"]

        def hx(x: np.ndarray, uk: np.ndarray = uk) -> np.ndarray:
            return dekf.linearize(x.ravel(), uk, p, dt)["h"].reshape(4, 1)

        ekf.update(z[k].reshape(4, 1), hjac, hx)
        states.append(ekf.x.ravel().copy())
        np.testing.assert_allclose(np.sqrt(np.diag(ekf.P)), out["state_std"][k],
                                   rtol=1e-7, atol=1e-12)
    states_fp = np.array(states)
    np.testing.assert_allclose(states_fp, out["state"], rtol=0.0, atol=1e-9)
    # Not a trivial agreement: the filter moved the state a lot.
    assert np.ptp(out["state"][:, 2]) > 0.02
