"""Fixtures of the loopsim Python tests: the repository root (the parent of ``python/``), and
the scenarios the tests share."""

from __future__ import annotations

from pathlib import Path

import pytest

import loopsim

#: The repository root: tests/ is python/tests/, so two parents up.
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root (holds scenarios/ and urdf/)."""
    return ROOT


@pytest.fixture(scope="session")
def lqr_path(repo: Path) -> Path:
    """The cart-pendulum LQR scenario: balance from θ0 = 0.3 rad in 5 s, Q = diag(1, 1, 10, 1),
    R = 1, on physics and the analytic model."""
    return repo / "scenarios" / "cart_pendulum_lqr.toml"


@pytest.fixture(scope="session")
def lqr_scenario(lqr_path: Path) -> loopsim.Scenario:
    """The loaded cart-pendulum LQR scenario."""
    return loopsim.Scenario.load(str(lqr_path))
