"""dekf's 4-DOF model against an independent NumPy implementation (tools/vehicle_reference.py,
written from the four_dof.rs module docs and shared/tires/MF_EQUATIONS.md, Jacobians by complex
step): values and every Jacobian a state EKF uses agree to 1e-9 relative; and filterpy driving
that NumPy model (the peer of python/bench/speed.py) gives dekf's state estimates.

Provenance of the tolerance: both sides are exact to rounding (dekf: dual numbers; the
reference: complex step), so they differ by rounding only, amplified by the model's
conditioning; 1e-9 relative to each quantity's scale leaves room for that and nothing else.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import dekf
from conftest import vx0_of

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import filterpy_peer  # noqa: E402
import vehicle_reference as ref  # noqa: E402

TIR = REPO / "data" / "tires" / "thesis_van_205_60R15_MF62.tir"


@pytest.fixture(scope="module")
def model() -> ref.FourDof:
    return ref.FourDof(dekf.VehicleParams().to_dict(), ref.PureTyre(str(TIR)),
                       dekf.Tire.thesis().side)


def omegas(vx: float, slip: tuple[float, float, float, float]) -> list[float]:
    # About the thesis tyre's effective rolling radius (0.340 m at the unladen static load).
    r = float(dekf.Tire.thesis().effective_rolling_radius(5400.0))
    return [vx * (1.0 + s) / r for s in slip]


# (x, u, p): straight cruise, a left turn with roll, braking in a right turn, pulling away at
# 3 m/s (below the slip regularisation's knee and the tyre's VXLOW fade), a loaded van.
LOADED = [3700.0, 1.45, 0.52, 4100.0, 1300.0]
EMPTY = [2200.0, 1.3, 0.41, 3000.0, 950.0]
POINTS = [
    ([20.0, 0.0, 0.0, 0.0, 0.0], [0.0] + omegas(20.0, (0.0, 0.0, 0.002, 0.002)), EMPTY),
    ([22.0, -0.3, 0.25, 0.03, 0.02], [0.03] + omegas(22.0, (0.001, -0.002, 0.01, 0.012)), LOADED),
    ([15.0, 0.2, -0.2, -0.02, 0.05], [-0.04] + omegas(15.0, (-0.05, -0.04, -0.06, -0.05)), LOADED),
    ([3.0, 0.05, 0.1, 0.004, -0.01], [0.2] + omegas(3.0, (0.02, 0.02, 0.08, 0.09)), EMPTY),
]
KEYS = ["f", "x_next", "dfdx", "dfdu", "F", "Gu", "h", "H", "dhdu"]


@pytest.mark.parametrize("relaxation", [False, True])
@pytest.mark.parametrize("point", range(len(POINTS)))
def test_model_and_jacobians_match(model: ref.FourDof, point: int, relaxation: bool) -> None:
    assert "front_roll_share" in dekf.VehicleParams().to_dict()  # read by the reference
    x, u, p = POINTS[point]
    dt = 0.01
    if relaxation:
        # Relaxed slips behind the kinematic ones (a steer transient).
        x = x + [0.6 * u[0] - 0.01, 0.005]
        model = ref.FourDof(dekf.VehicleParams().to_dict(), model.tyre,
                            dekf.Tire.thesis().side, relaxation=True)
    want = dekf.linearize(x, u, p, dt, slip="pure", relaxation=relaxation)
    got = model.linearize(x, u, p, dt)
    for key in KEYS:
        w, g = np.asarray(want[key]), got[key]
        assert g.shape == w.shape, key
        scale = max(float(np.max(np.abs(w))), 1e-12)
        np.testing.assert_allclose(g, w, rtol=1e-9, atol=1e-9 * scale, err_msg=key)
    # Not trivially equal: the point exercises the tyres and the roll coupling.
    assert np.max(np.abs(want["dfdx"])) > 1.0 and np.max(np.abs(want["dhdu"])) > 0.1


def test_front_roll_share_reaches_the_model() -> None:
    """A non-default roll-stiffness share set in Python is the one the Rust model uses."""
    x, u, p = POINTS[1]
    veh = dekf.VehicleParams(front_roll_share=0.62)
    ref_model = ref.FourDof(veh.to_dict(), ref.PureTyre(str(TIR)), dekf.Tire.thesis().side)
    want = dekf.linearize(x, u, p, 0.01, vehicle=veh, slip="pure", relaxation=False)
    got = ref_model.linearize(x, u, p, 0.01)
    for key in ("f", "dfdx", "h", "H"):
        scale = float(np.max(np.abs(want[key])))
        np.testing.assert_allclose(got[key], want[key], rtol=1e-9, atol=1e-9 * scale, err_msg=key)
    default = dekf.linearize(x, u, p, 0.01, slip="pure", relaxation=False)
    assert not np.allclose(want["f"], default["f"], rtol=1e-6, atol=0)


def test_reference_detects_a_wrong_constant(model: ref.FourDof) -> None:
    """The comparison can fail: a 2 % change of one fixed constant is seen."""
    x, u, p = POINTS[1]
    wrong = ref.FourDof({**dekf.VehicleParams().to_dict(), "air_density": 1.2 * 1.02,
                         "roll_damping": 8000.0 * 1.02}, model.tyre, dekf.Tire.thesis().side)
    want = dekf.linearize(x, u, p, 0.01, slip="pure", relaxation=False)
    assert not np.allclose(wrong.linearize(x, u, p, 0.01)["f"], want["f"], rtol=1e-6, atol=0)


def test_filterpy_on_the_reference_model_matches_dekf(model: ref.FourDof, dlc: dict) -> None:
    n = 400
    t, u, z = dlc["t"][:n], dlc["u"][:n], dlc["z"][:n]
    # dekf's default model (tyre relaxation on); the peer has no accelerometer bias states.
    # The plain state EKF that filterpy runs: two linearisations per step, no consider term
    # (frozen parameters taken as exact).
    # The reference tyre is pure slip, and the peer feeds the road-wheel angle and the wheel
    # speeds to the model as measured (no steering lag, no longitudinal tyre relaxation).
    settings = dekf.Settings(freeze=True, gate=float("inf"), accel_bias_std=0.0,
                             consider_params=False, linearization="separate", slip="pure",
                             longitudinal_relaxation=False)
    assert settings.relaxation
    model = ref.FourDof(dekf.VehicleParams().to_dict(), model.tyre, dekf.Tire.thesis().side,
                        relaxation=True)
    vx0 = vx0_of(dlc)
    f = dekf.DualEkf(vehicle=dekf.VehicleParams(steering_lag=0.0), settings=settings, vx0=vx0)
    out = f.run(t, u, z)
    assert out["ok"].all()
    # The peer of python/bench/speed.py: filterpy with every model value from the NumPy model.
    states, stds = filterpy_peer.state_ekf(model.linearize, settings,
                                           dekf.VehicleParams().steering_ratio, t, u, z,
                                           f.params, vx0, relaxation=True)
    np.testing.assert_allclose(states, out["state"], rtol=0.0, atol=1e-8)
    np.testing.assert_allclose(stds, out["state_std"], rtol=1e-7, atol=1e-12)
    assert np.ptp(out["state"][:, 2]) > 0.02
