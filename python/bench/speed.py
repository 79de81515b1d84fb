#!/usr/bin/env python3
"""Speed of the dekf Python package.

Prints, per sample:
1. ``DualEkf.run`` over N samples (default 100,000; the "route" manoeuvre of the truth
   simulator, repeated with a continuous time line) called from Python: the Dual EKF
   (parameter update on) and the state filter alone (parameters frozen);
2. the same loop timed inside Rust (``DualEkf._bench_run_rust``: the identical loop on a
   copy of the filter, timed with ``std::time::Instant``, no Python in between, no output
   arrays), and the ratio Python / Rust, i.e. the binding's overhead;
3. the peer: the same state filter (parameters frozen) stepped from Python through
   filterpy's ``ExtendedKalmanFilter`` with the model written in NumPy
   (``tools/vehicle_reference.py``: the same 4-DOF model and tyre, Jacobians by vectorised
   complex step), which is what a user who picks filterpy instead of dekf writes;
   python/tests/test_vehicle_reference.py shows that this loop gives dekf's state estimates
   (1e-8), so it is the same filter. Timed on a few hundred steps, extrapolated to N;
4. the same filterpy loop with dekf's compiled model and Jacobians (``dekf.linearize``, Rust)
   in place of the NumPy model: a lower bound, filterpy's overhead with a model as fast as
   dekf's;
5. filterpy's own floor: the same EKF steps with a free model (constant matrices, no model
   call), i.e. the Python overhead that no model speed can remove.

Every filterpy loop puts the input noise in Q and R as dekf adds it.

``--json PATH`` also writes the numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import sys
import time

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

import dekf

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import filterpy_peer  # noqa: E402
import vehicle_reference  # noqa: E402


def inputs(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    sim = dekf.simulate("route", "load1", seed=1)
    reps = -(-n // len(sim["t"]))
    u = np.tile(sim["u"], (reps, 1))[:n].copy()
    z = np.tile(sim["z"], (reps, 1))[:n].copy()
    dt = float(sim["t"][1] - sim["t"][0])
    t = np.arange(n) * dt
    vx0 = dekf.speed_from_wheels(u[0, 1:])
    return t, u, z, vx0


def best_of(k: int, fn) -> float:
    return min(fn() for _ in range(k))


def time_python_run(settings: dekf.Settings, t, u, z, vx0) -> float:
    def once() -> float:
        f = dekf.DualEkf(settings=settings, vx0=vx0)
        s = time.perf_counter()
        r = f.run(t, u, z)
        e = time.perf_counter() - s
        assert r["ok"].all()
        return e

    return best_of(3, once)


def time_rust_run(settings: dekf.Settings, t, u, z, vx0) -> float:
    f = dekf.DualEkf(settings=settings, vx0=vx0)
    return best_of(3, lambda: f._bench_run_rust(t, u, z))


def numpy_model() -> vehicle_reference.FourDof:
    tir = REPO / "data" / "tires" / "thesis_van_205_60R15_MF62.tir"
    # dekf's default model: with the tyres' lateral relaxation.
    return vehicle_reference.FourDof(dekf.VehicleParams().to_dict(),
                                     vehicle_reference.PureTyre(str(tir)),
                                     dekf.Tire.thesis().side,
                                     relaxation=dekf.Settings().relaxation)


def time_filterpy(settings: dekf.Settings, t, u, z, vx0, steps: int, linearize=None) -> float:
    """filterpy's EKF stepped from Python (tools/filterpy_peer.py); the model's values and
    Jacobians come from ``linearize(x, u, p, dt)`` (default: dekf's compiled model)."""
    p = dekf.DualEkf(settings=settings, vx0=vx0).params
    ratio = dekf.VehicleParams().steering_ratio
    start = time.perf_counter()
    filterpy_peer.state_ekf(linearize or dekf.linearize, settings, ratio, t, u, z, p, vx0,
                            steps=steps, record=False, relaxation=settings.relaxation)
    return (time.perf_counter() - start) / steps


def time_filterpy_floor(steps: int) -> float:
    """filterpy's EKF with a free model: constant F, H, Q, R and no model call."""
    nx = len(dekf.Settings().state_std0)  # dekf's state dimension
    ekf = ExtendedKalmanFilter(dim_x=nx, dim_z=4)
    ekf.x = np.zeros((nx, 1))
    ekf.P = np.eye(nx)
    ekf.R = np.eye(4) * 0.01
    f_mat = np.eye(nx)
    h_mat = np.zeros((4, nx))
    h_mat[0, 2] = h_mat[1, 1] = h_mat[2, 4] = h_mat[3, 0] = 1.0
    zero = np.zeros((4, 1))
    start = time.perf_counter()
    for _ in range(steps):
        x_next = ekf.x.copy()
        ekf.predict_x = lambda _u=0, x_next=x_next: setattr(ekf, "x", x_next)
        ekf.F = f_mat
        ekf.Q = np.eye(nx) * 1e-4
        ekf.predict()
        ekf.update(zero, lambda _x: h_mat, lambda x: h_mat @ x)
    return (time.perf_counter() - start) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--filterpy-steps", type=int, default=3000)
    ap.add_argument("--numpy-steps", type=int, default=500,
                    help="steps of the filterpy loop with the NumPy model (about 1.3 ms each)")
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args()
    n = args.samples
    t, u, z, vx0 = inputs(n)
    dual = dekf.Settings()
    frozen = dekf.Settings(freeze=True)
    res: dict = {"samples": n, "python": platform.python_version(),
                 "machine": platform.machine(), "dekf": dekf.__version__}
    for name, s in (("dual", dual), ("state_only", frozen)):
        py = time_python_run(s, t, u, z, vx0)
        rs = time_rust_run(s, t, u, z, vx0)
        res[name] = {
            "python_run_s": py, "python_run_us_per_sample": 1e6 * py / n,
            "rust_loop_s": rs, "rust_loop_us_per_sample": 1e6 * rs / n,
            "ratio_python_over_rust": py / rs,
        }
    fp = time_filterpy(frozen, t, u, z, vx0, min(args.filterpy_steps, n - 1))
    res["filterpy_state_only"] = {
        "steps_timed": min(args.filterpy_steps, n - 1),
        "us_per_step": 1e6 * fp, "extrapolated_s": fp * n,
        "ratio_filterpy_over_dekf_run": fp * n / res["state_only"]["python_run_s"],
    }
    steps_np = min(args.numpy_steps, n - 1)
    fp_np = time_filterpy(frozen, t, u, z, vx0, steps_np, numpy_model().linearize)
    res["filterpy_numpy_model"] = {
        "steps_timed": steps_np,
        "us_per_step": 1e6 * fp_np, "extrapolated_s": fp_np * n,
        "ratio_over_dekf_run": fp_np * n / res["state_only"]["python_run_s"],
    }
    floor = time_filterpy_floor(min(args.filterpy_steps, n - 1))
    res["filterpy_floor"] = {
        "us_per_step": 1e6 * floor,
        "ratio_floor_over_dekf_run": floor * n / res["state_only"]["python_run_s"],
    }
    print(f"dekf {dekf.__version__}, Python {res['python']}, {n} samples")
    for name in ("dual", "state_only"):
        r = res[name]
        print(f"DualEkf.run ({name:10s}) from Python: {r['python_run_s']:.3f} s, "
              f"{r['python_run_us_per_sample']:.2f} us/sample")
        print(f"same loop in Rust    ({name:10s}):     {r['rust_loop_s']:.3f} s, "
              f"{r['rust_loop_us_per_sample']:.2f} us/sample; "
              f"ratio Python/Rust {r['ratio_python_over_rust']:.3f}")
    f = res["filterpy_numpy_model"]
    print(f"filterpy EKF with the NumPy model, stepped from Python (state only, "
          f"{f['steps_timed']} steps): {f['us_per_step']:.1f} us/step, "
          f"{f['extrapolated_s']:.1f} s for {n} (extrapolated); "
          f"ratio over DualEkf.run {f['ratio_over_dekf_run']:.0f}x")
    f = res["filterpy_state_only"]
    print(f"filterpy EKF with dekf's compiled model (state only, {f['steps_timed']} steps): "
          f"{f['us_per_step']:.1f} us/step, {f['extrapolated_s']:.1f} s for {n} (extrapolated); "
          f"ratio filterpy/DualEkf.run {f['ratio_filterpy_over_dekf_run']:.0f}x")
    fl = res["filterpy_floor"]
    print(f"filterpy floor (same EKF, free model, no model call): {fl['us_per_step']:.1f} us/step; "
          f"ratio floor/DualEkf.run {fl['ratio_floor_over_dekf_run']:.1f}x")
    if args.json_path:
        with open(args.json_path, "w") as fh:
            json.dump(res, fh, indent=2)
            fh.write("\n")
        print(f"wrote {args.json_path}")


if __name__ == "__main__":
    main()
