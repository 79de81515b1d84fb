"""Shared fixtures: simulated runs of the truth simulator (cached per test session)."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import dekf

REPO = pathlib.Path(__file__).resolve().parents[2]
TIRES = REPO / "data" / "tires"


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def dlc() -> dict:
    """A double lane change with load 1 (3700 kg)."""
    return dekf.simulate("dlc", "load1", seed=3)


def vx0_of(sim: dict) -> float:
    """The initial speed from the wheel speeds (as the replay starts the filter)."""
    return dekf.speed_from_wheels(sim["u"][0, 1:])
