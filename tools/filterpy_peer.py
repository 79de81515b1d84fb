"""dekf's frozen-parameter state EKF written with filterpy's ExtendedKalmanFilter: the one
copy of that loop, used by the cross-checks (python/tests) and by the benchmark
(python/bench/speed.py).

What it reproduces of dekf's Dual EKF with the parameter filter frozen
(crates/dekf-core/src/filter/dual.rs):
- zero-order hold: the prediction to sample k uses the input of the previous step, u[k-1]
  (the first step, to sample 1, has no previous input and uses u[1]); the correction uses
  h(x-, u[k]);
- Q = diag(qs) * dt + Gu Su Gu^T, P0 = diag(state_std0^2), R = diag(std^2) + diag(Hu Su Hu^T):
  the measured inputs' noise Su (wheel speeds, steering angle at the road wheel) carried
  through the input Jacobians of the step (Gu, at the prediction's linearisation point) and
  of the measurement (Hu, at the prior), computed here from the settings;
- Joseph-form update (filterpy's EKF.update is Joseph form too);
- row 0 only sets the time;
- the state is dekf's 7: the rigid-body 5 and the axles' relaxed tyre slips, whose process
  noise is zero when the model does not relax (`relaxation=False`), as in dekf.

`linearize(x, u, p, dt)` gives the model: `dekf.linearize` (the compiled model) or
`vehicle_reference.FourDof.linearize` (the NumPy model); it must return the keys
x_next, F, Gu, h, H, dhdu.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter


def state_ekf(linearize, settings, steering_ratio: float, t, u, z, p, vx0: float,
              steps: int | None = None, record: bool = True,
              relaxation: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Runs `steps` steps (default: all of t); returns the states and their standard
    deviations, (steps + 1, 7) each, row 0 the initial state. `record=False` (for timing)
    skips recording them: the rows after row 0 are then left unset. `relaxation`: whether
    the model `linearize` relaxes the tyre slips (states 5 and 6)."""
    n = len(t) - 1 if steps is None else steps
    nx = len(settings.state_std0)
    ekf = ExtendedKalmanFilter(dim_x=nx, dim_z=4)
    ekf.x = np.zeros((nx, 1))
    ekf.x[0, 0] = vx0
    ekf.P = np.diag(np.square(settings.state_std0))
    qs = np.array(settings.qs, float)
    if not relaxation:
        qs[5:] = 0.0
    r0 = np.square([settings.yaw_rate_std, settings.ay_std, settings.roll_rate_std,
                    settings.ax_std])
    su = np.square([settings.steering_std / steering_ratio] + [settings.wheel_speed_std] * 4)
    states = np.empty((n + 1, nx))
    stds = np.empty((n + 1, nx))
    states[0], stds[0] = ekf.x.ravel(), np.sqrt(np.diag(ekf.P))
    for k in range(1, n + 1):
        dt = t[k] - t[k - 1]
        lin = linearize(ekf.x.ravel(), u[k - 1] if k >= 2 else u[k], p, dt)
        x_next = lin["x_next"].reshape(nx, 1)
        ekf.predict_x = lambda _u=0, x_next=x_next: setattr(ekf, "x", x_next)
        ekf.F = lin["F"]
        ekf.Q = np.diag(qs * dt) + lin["Gu"] @ np.diag(su) @ lin["Gu"].T
        ekf.predict()
        obs = linearize(ekf.x.ravel(), u[k], p, dt)
        ekf.R = np.diag(r0 + np.square(obs["dhdu"]) @ su)
        ekf.update(z[k].reshape(4, 1), lambda _x, H=obs["H"]: H,
                   lambda _x, h=obs["h"]: h.reshape(4, 1))
        if record:
            states[k], stds[k] = ekf.x.ravel(), np.sqrt(np.diag(ekf.P))
    return states, stds
