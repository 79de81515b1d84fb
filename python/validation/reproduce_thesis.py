#!/usr/bin/env python3
"""Reproduces the thesis' experiments on dekf's truth simulator with the installed package.

For the double lane change (ISO 3888-1) and the constant-radius test (ISO 4138), for the
unladen van, load 1 and load 2 (thesis Table 5-1), runs the Dual EKF with the parameter
update ("with") and with the parameter filter frozen at the empty-vehicle guess ("without"),
then writes into OUT (default docs/figures/):

- ``params_<maneuver>.png``: the parameter estimates with +-2 sigma bands for the three loads
  against the truth;
- ``states_<maneuver>_<load>.png``: ax, ay, yaw rate, roll rate, roll and sideslip estimates
  with and without the update against the truth;
- ``results.md``: RMS errors in the layout of thesis Tables 6-1 / 6-2 (rows ax, ay, roll
  rate, roll, yaw rate, sideslip; columns DLC without / with, CR without / with), one table
  per load, and the final parameter errors in %.

The tables come from ``dekf.validate``, the Rust validation's own scoring
(``dekf_core::sim::validation::run_case``, also behind ``examples/validate.rs`` and the CI
targets), so they are the Rust validation's numbers for this seed; the figures plot
``DualEkf.run`` over the same simulated arrays, which ``python/tests/test_validate.py`` shows
to give the same estimates.

The estimator's tuning may change; the script reports what the package computes.
Usage: python python/validation/reproduce_thesis.py [--out DIR] [--seed N]
"""

from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np

import dekf

MANEUVERS = [("dlc", "DLC"), ("constant-radius", "CR")]
LOADS = ["unladen", "load1", "load2"]
ROWS = [  # (label, unit, scale, estimate key, truth key)
    ("ax", "m/s^2", 1.0, "ax", "truth_ax"),
    ("ay", "m/s^2", 1.0, "ay", "truth_ay"),
    ("roll rate", "deg/s", np.degrees(1.0), "roll_rate", "roll_rate"),
    ("roll", "deg", np.degrees(1.0), "roll", "roll"),
    ("yaw rate", "deg/s", np.degrees(1.0), "yaw_rate", "yaw_rate"),
    ("sideslip", "deg", np.degrees(1.0), "sideslip", "truth_sideslip"),
]
STATE_INDEX = {"yaw_rate": 2, "roll": 3, "roll_rate": 4}
PARAM_UNITS = ["kg", "m", "m", "kg m^2", "kg m^2"]


def series(run: dict, sim: dict, key: str, truth_key: str) -> tuple[np.ndarray, np.ndarray]:
    if key in STATE_INDEX:
        i = STATE_INDEX[key]
        return run["state"][:, i], sim["truth_state"][:, i]
    return run[key], sim[truth_key]


def run_case(maneuver: str, load: str, seed: int) -> dict:
    sim = dekf.simulate(maneuver, load, seed=seed)
    vx0 = dekf.speed_from_wheels(sim["u"][0, 1:])
    out = {"sim": sim, "scores": dekf.validate(maneuver, load, seed=seed)}
    for tag, freeze in (("without", True), ("with", False)):
        f = dekf.DualEkf(settings=dekf.Settings(freeze=freeze), vx0=vx0)
        # With the simulated log's wheel torques, as the validation feeds them.
        out[tag] = f.run(sim["t"], sim["u"], sim["z"], outputs=True, torques=sim["wheel_torques"])
    return out


def plot_params(plt, results: dict, maneuver: str, title: str, path: pathlib.Path) -> None:
    fig, axes = plt.subplots(len(dekf.PARAM_NAMES), 1, figsize=(9, 12), sharex=True)
    colors = {"unladen": "tab:blue", "load1": "tab:red", "load2": "tab:green"}
    for load in LOADS:
        r = results[(maneuver, load)]
        sim, est = r["sim"], r["with"]
        t = sim["t"]
        for i, name in enumerate(dekf.PARAM_NAMES):
            ax = axes[i]
            m, s = est["params"][:, i], est["params_std"][:, i]
            ax.plot(t, m, color=colors[load], label=f"{load} estimate")
            # Every parameter is positive: the band is clipped at 0 (at the empty-van prior
            # the inertias' 2-sigma band, a Gaussian summary of a skewed spread, reaches below).
            ax.fill_between(t, np.maximum(m - 2 * s, 0.0), m + 2 * s, color=colors[load],
                            alpha=0.15)
            ax.axhline(sim["truth_params"][name], color=colors[load], ls="--", lw=1)
            ax.set_ylabel(f"{name} [{PARAM_UNITS[i]}]")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"{title}: parameter estimates (+-2 sigma), truth dashed")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_states(plt, r: dict, title: str, path: pathlib.Path) -> None:
    sim = r["sim"]
    t = sim["t"]
    fig, axes = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    for ax, (label, unit, scale, key, tkey) in zip(axes.ravel(), ROWS):
        est_without, truth = series(r["without"], sim, key, tkey)
        est_with, _ = series(r["with"], sim, key, tkey)
        ax.plot(t, truth * scale, "k", lw=1.5, label="truth")
        ax.plot(t, est_without * scale, "tab:orange", lw=1, label="without update")
        ax.plot(t, est_with * scale, "tab:blue", lw=1, ls="--", label="with update")
        ax.set_ylabel(f"{label} [{unit}]")
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def tables(results: dict, seed: int) -> str:
    lines = ["# dekf: thesis experiments on the truth simulator", ""]
    lines.append(f"dekf {dekf.__version__}; generated by python/validation/reproduce_thesis.py "
                 f"(noise seed {seed}).")
    lines.append("Scores from `dekf.validate` (the Rust validation's scoring): RMS over every "
                 "filter step, the sideslip above 2 m/s. Estimates from the Dual EKF with the "
                 "parameter update (\"with\") and with the parameter filter frozen at the "
                 "empty van (\"without\").")
    keys = {"ax": "ax", "ay": "ay", "roll rate": "roll_rate", "roll": "roll",
            "yaw rate": "yaw_rate", "sideslip": "sideslip"}
    for n, load in enumerate(LOADS, start=1):
        lines += ["", f"## Table {n}: RMS errors, {load}", ""]
        head = "| RMS error | " + " | ".join(
            f"{short} {tag}" for _, short in MANEUVERS for tag in ("without", "with")) + " |"
        lines += [head, "|" + " --- |" * 5]
        for label, unit, scale, _, _ in ROWS:
            cells = []
            for m, _ in MANEUVERS:
                scores = results[(m, load)]["scores"]
                for tag in ("without", "with"):
                    cells.append(f"{scores[tag]['rms'][keys[label]] * scale:.4f}")
            lines.append(f"| {label} [{unit}] | " + " | ".join(cells) + " |")
    lines += ["", "## Final parameter errors [%] (with update; +-2 sigma contains the truth: *)",
              ""]
    lines += ["| manoeuvre | load | " + " | ".join(dekf.PARAM_NAMES) + " |",
              "|" + " --- |" * (2 + len(dekf.PARAM_NAMES))]
    for m, short in MANEUVERS:
        for load in LOADS:
            w = results[(m, load)]["scores"]["with"]
            cells = [f"{e:+.2f}{'*' if inside else ''}"
                     for e, inside in zip(w["param_err_pct"], w["inside_2sigma"])]
            lines.append(f"| {short} | {load} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("docs/figures"))
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = {(m, load): run_case(m, load, args.seed) for m, _ in MANEUVERS for load in LOADS}
    for m, short in MANEUVERS:
        plot_params(plt, results, m, short, args.out / f"params_{m}.png")
        for load in LOADS:
            plot_states(plt, results[(m, load)], f"{short}, {load}: estimates vs truth",
                        args.out / f"states_{m}_{load}.png")
    text = tables(results, args.seed)
    (args.out / "results.md").write_text(text)
    print(text)
    print(f"wrote {args.out}/ in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
