"""Type stubs of the extension module ``dekf._dekf`` (checked with ``mypy.stubtest``)."""

from __future__ import annotations

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_Bool = npt.NDArray[np.bool_]
_ArrayLike = npt.ArrayLike
_Path = Union[str, PathLike[str]]

__all__ = [
    "__version__",
    "ConfigError",
    "DekfError",
    "DualEkf",
    "InvalidParameterError",
    "LogError",
    "NumericalError",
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

__version__: str

class DekfError(Exception): ...
class InvalidParameterError(DekfError): ...
class NumericalError(DekfError): ...
class TireFileError(DekfError): ...
class ConfigError(DekfError): ...
class LogError(DekfError): ...
class SimulationError(DekfError): ...

@final
class VehicleParams:
    """Fixed vehicle data and the empty vehicle (SI), named as the CLI TOML's keys."""

    wheelbase: float
    track_front: float
    track_rear: float
    wheel_radius: float
    unsprung_mass: float
    roll_stiffness: float
    roll_damping: float
    steering_ratio: float
    pitch_stiffness: float
    front_roll_share: float
    wheel_inertia: float
    rolling_resistance: float
    steering_lag: float
    load_transfer_iterations: int
    imu_position: Optional[List[float]]
    imu_rotation: Optional[List[float]]
    mass: float
    b: float
    hs: float
    iz: float
    ix: float
    def __new__(
        cls,
        *,
        wheelbase: Optional[float] = None,
        track_front: Optional[float] = None,
        track_rear: Optional[float] = None,
        wheel_radius: Optional[float] = None,
        unsprung_mass: Optional[float] = None,
        roll_stiffness: Optional[float] = None,
        roll_damping: Optional[float] = None,
        steering_ratio: Optional[float] = None,
        pitch_stiffness: Optional[float] = None,
        front_roll_share: Optional[float] = None,
        wheel_inertia: Optional[float] = None,
        rolling_resistance: Optional[float] = None,
        steering_lag: Optional[float] = None,
        load_transfer_iterations: Optional[int] = None,
        imu_position: Optional[Sequence[float]] = None,
        imu_rotation: Optional[Sequence[float]] = None,
        mass: Optional[float] = None,
        b: Optional[float] = None,
        hs: Optional[float] = None,
        iz: Optional[float] = None,
        ix: Optional[float] = None,
    ) -> VehicleParams: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> VehicleParams: ...
    @staticmethod
    def from_toml(path: _Path) -> VehicleParams: ...
    def to_toml(self) -> str: ...
    def validate(self) -> None: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Settings:
    """Estimator settings (``VehicleSettings``); keyword arguments set any attribute."""

    coupling: str
    yaw_rate_std: float
    ay_std: float
    roll_rate_std: float
    ax_std: float
    wheel_speed_std: float
    steering_std: float
    gate: float
    gate_max_consecutive: int
    param_jacobian: str
    param_innovation: str
    param_r_scale: float
    freeze: bool
    freeze_rel_std: Optional[list[float]]
    freeze_hold_steps: int
    accel_bias_std: float
    accel_bias_walk: float
    drive_torque: bool
    consider_params: bool
    slip_ax_params: bool
    roll_share: bool
    roll_share_std: float
    rolling_radius_scale: bool
    rolling_radius_scale_std: float
    torque_gain: bool
    torque_gain_std: list[float]
    torque_gain_estimate: bool
    integrator: str
    linearization: str
    slip: str
    relaxation: bool
    longitudinal_relaxation: bool
    carcass_damping_time: float
    effective_rolling_radius: bool
    initial: Optional[list[float]]
    qs: list[float]
    state_std0: list[float]
    param_std0: list[float]
    param_walk0: list[float]
    param_lambda: float
    param_std_min: list[float]
    p_min: Optional[list[float]]
    p_max: Optional[list[float]]
    def __new__(cls, **kwargs: Any) -> Settings: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Settings: ...
    def validate(self) -> None: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Tire:
    """A Magic Formula tyre in its ISO-W axes (alpha in rad, loads in N)."""

    @staticmethod
    def from_tir(path: _Path) -> Tire: ...
    @staticmethod
    def thesis() -> Tire: ...
    def fx(
        self,
        kappa: _ArrayLike,
        alpha: _ArrayLike,
        fz: _ArrayLike,
        gamma: _ArrayLike = 0.0,
        combined: bool = True,
        vcx: _ArrayLike = 20.0,
    ) -> _F64: ...
    def fy(
        self,
        kappa: _ArrayLike,
        alpha: _ArrayLike,
        fz: _ArrayLike,
        gamma: _ArrayLike = 0.0,
        combined: bool = True,
        vcx: _ArrayLike = 20.0,
    ) -> _F64: ...
    def mz(
        self,
        kappa: _ArrayLike,
        alpha: _ArrayLike,
        fz: _ArrayLike,
        gamma: _ArrayLike = 0.0,
        combined: bool = True,
        vcx: _ArrayLike = 20.0,
    ) -> _F64: ...
    def effective_rolling_radius(self, fz: _ArrayLike, omega: _ArrayLike = 0.0) -> _F64:
        """MF 6.2 effective rolling radius [m] at load ``fz`` [N] and spin ``omega`` [rad/s]
        (Pacejka 2012 A3.1, A3.6). ValueError when the tyre has none."""
    def coefficient(self, name: str) -> float: ...
    @property
    def version(self) -> str: ...
    @property
    def side(self) -> str: ...
    @property
    def source(self) -> str: ...

@final
class DualEkf:
    """The vehicle Dual EKF (``VehicleEstimator``).

    ``run(t, u, z)``: time semantics. The first sample the filter ever sees (after
    construction or ``reset()``) only sets the time: its row reports the initial estimate
    (``nis`` NaN, ``decisions`` -1, ``ok`` True). Every later sample ``k`` is one
    ``VehicleEstimator::step`` with ``dt = t[k] - t_prev``, ``u[k]`` and ``z[k]``; the
    prediction to sample ``k`` holds the input of the previous step (zero-order hold; the
    first step has no previous input and uses its own). ``t_prev`` is the last sample with a
    finite, increasing time, also across ``run`` calls, so chunked runs equal one run. A
    failed step (non-positive or non-finite dt, non-finite input, numerical failure) leaves
    the filter unchanged and is flagged ``ok = False``.

    Returned arrays: ``state (n,7)``, ``state_std (n,7)`` (``vx, vy, yaw_rate, roll,
    roll_rate, slip_front, slip_rear``; the state filter's covariance plus the parameters'
    share ``S P_p S^T``), ``params (n,5)``,
    ``params_std (n,5)``, ``nis (n,)``, ``nis_each (n,4)``, ``innovation (n,4)``,
    ``used (n,)`` int64, ``decisions (n,4)`` int8 (0 used, 1 missing, 2 rejected, -1 no
    step), ``params_updated (n,5)`` bool, ``ok (n,)`` bool, ``sideslip (n,)``,
    ``accel_bias (n,2)`` and ``accel_bias_std (n,2)`` (the accelerometer's ``ax``, ``ay``
    biases, 0 when not estimated: ``Settings.accel_bias_std = 0``), ``torque_gain (n,2)``
    and ``torque_gain_std (n,2)`` (the torque sensor's drive and brake gains),
    ``roll_share (n,)`` and ``roll_share_std (n,)`` (the front axle's share of the roll
    stiffness, estimated from ``VehicleParams.front_roll_share`` unless
    ``Settings.roll_share = False``, then with std 0), ``rolling_radius_scale (n,)`` and
    ``rolling_radius_scale_std (n,)`` (the wheels roll at this times the tyre's radius:
    estimated with ``Settings.rolling_radius_scale = True``, else 1 with std 0); with
    ``outputs=True`` also ``ax``, ``ay``, ``ay_sensor``, ``ax_sensor``, ``pitch``,
    ``ltr (n,)`` and ``fz (n,4)`` of the model at the estimate.

    ``torques (n,4)`` (optional; ``step``: ``(4,)``): the measured net wheel torques [N m],
    fl fr rl rr, positive driving forward (``simulate()["wheel_torques"]``,
    ``read_log()["wheel_torques"]``). The ``ax`` measurement is then predicted from their
    longitudinal balance whenever they are finite, the van moves and ``|ax|`` is large
    enough (the Rust ``DriveTorque``), which lets the longitudinal channel weigh the van.

    ``road (n,3)`` (optional; ``step``: ``(3,)``): the road under the vehicle, ``[grade,
    bank, bank_rate]`` [rad, rad, rad/s], grade positive uphill, bank positive right side
    down, the bank's rate as the vehicle drives through it (``read_log()["road"]``, or
    ``simulate()["truth_road"]`` with ``["truth_road_rate"]``). Each row is set before its
    step (``set_road``) and held after the call; a row beyond 45 degrees or not finite fails
    its step (``ok = False``, the filter unchanged). Without it the road set before is kept
    (level by default). On a banked road a level model reads the bank as roll and takes
    ``hs`` and ``ix`` far off (docs/validation.md, "Roads with grade and bank").

    ``precision``: the filter's arithmetic, ``"f64"`` (default) or ``"f32"``, a
    microcontroller's single-precision FPU (the configuration cast once, each sample rounded
    at the filter, the results read out exactly into the float64 arrays): the computation of
    ``replay(filter_precision="f32")`` and of dekf-core on a Cortex-M4F, bit for bit.
    """

    def __new__(
        cls,
        vehicle: Optional[VehicleParams] = None,
        tire: Optional[Tire] = None,
        settings: Optional[Settings] = None,
        vx0: float = 0.0,
        precision: str = "f64",
    ) -> DualEkf: ...
    @staticmethod
    def from_config(path: _Path, vx0: float = 0.0, precision: str = "f64") -> DualEkf: ...
    def step(
        self,
        dt: float,
        u: _ArrayLike,
        z: _ArrayLike,
        torques: Optional[_ArrayLike] = None,
        road: Optional[_ArrayLike] = None,
    ) -> Dict[str, Any]: ...
    def run(
        self,
        t: _F64,
        u: _F64,
        z: _F64,
        outputs: bool = False,
        torques: Optional[_F64] = None,
        road: Optional[_F64] = None,
    ) -> Dict[str, npt.NDArray[Any]]: ...
    def set_road(self, grade: float, bank: float, bank_rate: float = 0.0) -> None:
        """The road for the coming steps [rad, rad, rad/s], held until set again;
        InvalidParameterError beyond 45 degrees or not finite (the road kept)."""
    def _bench_run_rust(self, t: _F64, u: _F64, z: _F64) -> float: ...
    def linearize(
        self,
        x: Sequence[float],
        u: Sequence[float],
        p: Optional[Sequence[float]] = None,
        dt: float = 0.01,
    ) -> Dict[str, Any]: ...
    def freeze(self, frozen: bool) -> None: ...
    def reset(self) -> None: ...
    def reset_state(self, vx: float) -> None: ...
    @property
    def state(self) -> _F64: ...
    @property
    def state_std(self) -> _F64: ...
    @property
    def params(self) -> _F64: ...
    @property
    def params_std(self) -> _F64: ...
    @property
    def state_cov(self) -> _F64: ...
    @property
    def param_cov(self) -> _F64: ...
    @property
    def frozen(self) -> bool: ...
    @property
    def freeze_state(self) -> str: ...
    @property
    def steps(self) -> int: ...
    @property
    def road(self) -> Tuple[float, float, float]: ...
    @property
    def precision(self) -> str: ...
    @property
    def time(self) -> Optional[float]: ...
    @property
    def vehicle(self) -> VehicleParams: ...
    @property
    def tire(self) -> Tire: ...
    @property
    def settings(self) -> Settings: ...

def speed_from_wheels(
    omega: Sequence[float],
    *,
    vehicle: Optional[VehicleParams] = None,
    tire: Optional[Tire] = None,
    settings: Optional[Settings] = None,
) -> float:
    """A first speed [m/s] from the four wheel speeds [rad/s]: their mean times the model's
    nominal rolling radius, as ``dekf replay`` and ``dekf.validate`` start the filter."""

def linearize(
    x: Sequence[float],
    u: Sequence[float],
    p: Optional[Sequence[float]] = None,
    dt: float = 0.01,
    *,
    vehicle: Optional[VehicleParams] = None,
    tire: Optional[Tire] = None,
    slip: Optional[str] = None,
    integrator: str = "euler",
    relaxation: Optional[bool] = None,
    effective_rolling_radius: Optional[bool] = None,
) -> Dict[str, Any]:
    """One model step and its Jacobians (``slip``, ``relaxation`` (the tyres' lateral
    relaxation), ``effective_rolling_radius`` (the wheels roll at the tyre's effective rolling
    radius of their load and speed, else at ``wheel_radius``): None is the model's default).

    ``x``: the 7 states ``[vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear]`` (the
    relaxed lateral slips of the axles' tyres), or the first 5 (the slips then 0).
    Keys: ``x_next`` (7,), ``F`` = dx_next/dx (7,7), ``G`` = dx_next/dp (7,5), ``Gu`` =
    dx_next/du (7,5) (discrete); ``f`` = dx/dt (7,), ``dfdx``, ``dfdp``, ``dfdu``
    (continuous); ``h`` (4,), ``H`` = dh/dx (4,7), ``dhdp`` (4,5), ``dhdu`` (4,5); outputs
    ``ax``, ``ay``, ``ay_sensor``, ``ax_sensor``, ``pitch``, ``sideslip``, ``ltr`` (float)
    and ``fz``, ``kappa``, ``alpha`` (4,).
    """

def simulate(
    maneuver: str,
    load: str,
    seed: int = 1,
    rate: float = 100.0,
    output: Optional[_Path] = None,
    format: str = "json",
    torques: bool = True,
    *,
    imu_position: Optional[Sequence[float]] = None,
    latency_wheels: float = 0.0,
    latency_steering: float = 0.0,
    latency_torques: float = 0.0,
    road: str = "level",
    road_channel: bool = True,
    imu_rotation: Optional[Sequence[float]] = None,
) -> Dict[str, Any]: ...
def validate(
    maneuver: str,
    load: str,
    seed: int = 1,
    *,
    vehicle: Optional[VehicleParams] = None,
    tire: Optional[Tire] = None,
    settings: Optional[Settings] = None,
    imu_position: Optional[Sequence[float]] = None,
    road: str = "level",
    road_known: bool = False,
) -> Dict[str, Dict[str, Any]]:
    """One validation case scored as the Rust validation does (``with`` / ``without`` update).

    ``road``: the simulator's road (``"level"`` or ``"designed"``, as ``simulate``);
    ``road_known``: the estimator is given it at every sample (a perfect map), else it takes
    the road as level.

    Each of ``with`` and ``without``: ``param_err_pct`` (5,), ``param_std_pct`` (5,),
    ``inside_2sigma`` (list of 5 bools), ``rms`` (dict ax, ay, roll_rate, roll, yaw_rate,
    sideslip), ``nees``, ``failed``, ``steps``.
    """

def read_log(
    path: _Path,
    *,
    topic_imu: Optional[str] = None,
    topic_wheels: Optional[str] = None,
    topic_steering: Optional[str] = None,
    topic_truth: Optional[str] = None,
    time_source: str = "log",
    steering_ratio: Optional[float] = None,
    topic_torques: Optional[str] = None,
    latency: Optional[Dict[str, float]] = None,
    topic_road: Optional[str] = None,
    imu_rotation: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """The log's input channels, one row per IMU sample, as the replay sees them.

    ``z`` is in the body's axes: a turned IMU's samples are taken into them with
    ``imu_rotation`` ``[roll, pitch, yaw]`` [rad], the vehicle file's ``[vehicle]
    imu_rotation`` (``VehicleParams.from_toml(path).imu_rotation``), which ``DualEkf`` (it
    reads body axes) does not apply itself."""
def replay(
    path: _Path,
    output: Optional[_Path] = None,
    *,
    freeze_params: bool = False,
    vehicle: Optional[_Path] = None,
    tire: Optional[_Path] = None,
    csv: Optional[_Path] = None,
    summary_json: Optional[_Path] = None,
    outputs_only: bool = False,
    time_source: str = "log",
    topic_imu: Optional[str] = None,
    topic_wheels: Optional[str] = None,
    topic_steering: Optional[str] = None,
    topic_truth: Optional[str] = None,
    topic_torques: Optional[str] = None,
    compression: str = "zstd",
    topic_road: Optional[str] = None,
    no_road: bool = False,
    filter_precision: str = "f64",
    calibrate_imu: bool = False,
) -> Dict[str, Any]: ...
def calibrate_imu(
    path: _Path,
    *,
    vehicle: Optional[_Path] = None,
    time_source: str = "log",
    topic_imu: Optional[str] = None,
    topic_wheels: Optional[str] = None,
    topic_steering: Optional[str] = None,
) -> Dict[str, Any]:
    """The IMU's mounting orientation found from a drive, as ``dekf calibrate-imu`` finds it
    (its ``--json`` document): ``imu_rotation`` with ``roll``, ``pitch``, ``yaw`` (each
    ``value`` and ``std`` [rad], ``determined``), ``suggested`` (the ``[vehicle]
    imu_rotation`` to configure: the found angles where determined), ``windows``,
    ``outliers``, ``duration_s``, ``excitation`` and the gravity checks. The log's IMU must
    carry all six axes (``az``, ``pitch_rate``)."""
