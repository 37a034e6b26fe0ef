"""Every bundled scenario whose controller is an `lqr`: the same law written in Python — its gain
from loopsim's linearisation and Riccati solvers, as the compiled design does it — gives the
compiled controller's trajectories on every plant the scenario runs. This covers the robots
(cart, double cart, acrobot, Furuta, two-wheel), sampled designs (ZOH at 10 ms and 100 ms),
sensors with a Kalman filter and seeded noise, and pushes, not only the cart of test_lqr.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import loopsim

ROOT = Path(__file__).resolve().parents[2]


def lqr_scenarios() -> list[Path]:
    """The bundled scenarios with `[controller] kind = "lqr"` and no disturbance observer (which
    wraps the scenario's controller, so a Python law would replace both)."""
    found = []
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        table = loopsim.Scenario.load(str(path)).table
        if table["controller"]["kind"] == "lqr" and "disturbance_observer" not in table:
            found.append(path)
    return found


def designed_gain(s: loopsim.Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(K, x_op) of the scenario's `[controller]` table, computed in Python through loopsim's
    functions the way src/control/lqr.rs does."""
    c = s.table["controller"]
    names = s.state_names
    op = c.get("operating_point", {})
    x_op = np.array([float(op.get(n, 0.0)) for n in names])
    A, B = loopsim.linearize(s, x_op, np.zeros(len(s.input_names)))
    Q, R = np.diag(c["q_diag"]), np.diag(c["r_diag"])
    design = c.get("design", "continuous")
    T = s.controller_period_s
    if design == "continuous":
        K, _, _ = loopsim.lqr(A, B, Q, R)
    elif design == "discrete_zoh":
        K, _, _ = loopsim.dlqr(*loopsim.c2d(A, B, T), Q, R)
    else:  # discrete_euler: (I + T A, T B)
        K, _, _ = loopsim.dlqr(np.eye(len(names)) + T * A, T * B, Q, R)
    return K, x_op


def test_the_bundled_lqr_scenarios_are_found() -> None:
    # Ten when this was written (README's robots); fewer would mean the glob broke.
    assert len(lqr_scenarios()) >= 8


@pytest.mark.parametrize("path", lqr_scenarios(), ids=lambda p: p.stem)
def test_python_lqr_gives_the_compiled_trajectories(path: Path) -> None:
    s = loopsim.Scenario.load(str(path))
    K, x_op = designed_gain(s)
    built_in = loopsim.run(s)
    python = loopsim.run(s, controller=lambda t, x: -K @ (x - x_op))
    for plant in s.plants:
        a, b = built_in[plant], python[plant]
        assert (a["diverged"] is None) == (b["diverged"] is None), plant
        np.testing.assert_array_equal(a["t"], b["t"])
        # The same gain and the same products on the same samples: measured max |Δ| = 0 on
        # every scenario and plant here; the bound 1e-9 allows numpy to sum a dot
        # product in another order than nalgebra on another machine.
        assert np.max(np.abs(a["X"] - b["X"])) <= 1e-9, plant
        assert np.max(np.abs(a["U"] - b["U"])) <= 1e-9, plant
