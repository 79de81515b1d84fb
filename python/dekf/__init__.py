"""dekf: Dual Extended Kalman Filter estimating vehicle states and mass, CoG and inertia.

A thin Python layer over the Rust crates ``dekf-core`` and ``dekf-cli``. Conventions: SI units,
ISO 8855 vehicle axes (x forward, y left, z up).

Vector layouts (``crates/dekf-core/src/vehicle/state.rs``):

- state ``[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]`` (the last two: the axles'
  relaxed tyre slips; ``linearize`` also takes the first five)
- input ``[steer (road-wheel angle, rad), omega_fl, omega_fr, omega_rl, omega_rr]``
- measurement ``[yaw_rate, ay, roll_rate, ax]``
- parameters ``[mass, b, hs, iz, ix]``
"""

from __future__ import annotations

from . import _dekf
from ._dekf import (
    ConfigError,
    DekfError,
    DualEkf,
    InvalidParameterError,
    LogError,
    NumericalError,
    Settings,
    SimulationError,
    Tire,
    TireFileError,
    VehicleParams,
    calibrate_imu,
    linearize,
    read_log,
    replay,
    simulate,
    speed_from_wheels,
    validate,
)

__version__: str = _dekf.__version__

STATE_NAMES = ("vx", "vy", "yaw_rate", "roll", "roll_rate")
INPUT_NAMES = ("steer", "omega_fl", "omega_fr", "omega_rl", "omega_rr")
MEASUREMENT_NAMES = ("yaw_rate", "ay", "roll_rate", "ax")
PARAM_NAMES = ("mass", "b", "hs", "iz", "ix")

__all__ = [
    "ConfigError",
    "DekfError",
    "DualEkf",
    "INPUT_NAMES",
    "InvalidParameterError",
    "LogError",
    "MEASUREMENT_NAMES",
    "NumericalError",
    "PARAM_NAMES",
    "STATE_NAMES",
    "Settings",
    "SimulationError",
    "Tire",
    "TireFileError",
    "VehicleParams",
    "calibrate_imu",
    "linearize",
    "read_log",
    "replay",
    "simulate",
    "speed_from_wheels",
    "validate",
]
