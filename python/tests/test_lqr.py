"""An LQR designed in Python (python-control) on loopsim's linearisation, run as a Python
controller in the loop on both plants, against the scenario's own compiled ``lqr`` controller."""

from __future__ import annotations

from typing import Any

import control
import numpy as np
import pytest

import loopsim

# The scenario's weights (scenarios/cart_pendulum_lqr.toml [controller]).
Q = np.diag([1.0, 1.0, 10.0, 1.0])
R = np.array([[1.0]])
PLANTS = ("physics", "analytic")


@pytest.fixture(scope="module")
def gain(lqr_scenario: loopsim.Scenario) -> np.ndarray:
    """K of python-control's CARE on loopsim's (A, B) about upright."""
    A, B = loopsim.linearize(lqr_scenario)
    K, _, _ = control.lqr(A, B, Q, R)
    return np.asarray(K, dtype=np.float64)


@pytest.fixture(scope="module")
def builtin(lqr_scenario: loopsim.Scenario) -> dict[str, Any]:
    """The scenario run with its own compiled lqr controller."""
    return loopsim.run(lqr_scenario)


def max_abs_diff(a: dict[str, Any], b: dict[str, Any]) -> float:
    """Largest |a − b| over every state and every sample of one plant's result."""
    assert a["X"].shape == b["X"].shape
    np.testing.assert_array_equal(a["t"], b["t"])
    return float(np.max(np.abs(a["X"] - b["X"])))


def test_linearize_shapes(lqr_scenario: loopsim.Scenario) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    assert A.shape == (4, 4) and B.shape == (4, 1)
    assert A.dtype == np.float64 and B.dtype == np.float64
    # Upright is unstable: one open-loop eigenvalue in the right half plane.
    assert np.max(np.linalg.eigvals(A).real) > 1.0


def test_python_control_gain_equals_loopsim_lqr(
    lqr_scenario: loopsim.Scenario, gain: np.ndarray
) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    K, X, poles = loopsim.lqr(A, B, Q, R)
    assert K.shape == (1, 4)
    # Two CARE solvers (python-control's, loopsim's own) on the same (A, B, Q, R): measured
    # max |ΔK| / max |K| = 3.0e-15; 1e-9 relative leaves room for other BLAS/LAPACK builds while
    # any real difference (a wrong sign or weight) would be O(1).
    assert np.max(np.abs(K - gain)) <= 1e-9 * np.max(np.abs(gain))
    # The poles it reports are those of A − B K (measured relative difference 7.8e-14), stable.
    np.testing.assert_allclose(
        np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(A - B @ K)), rtol=1e-9
    )
    assert np.all(poles.real < 0)
    # X solves the CARE: AᵀX + XA − XBR⁻¹BᵀX + Q = 0 (residual / max |X| measured 1.8e-15).
    res = A.T @ X + X @ A - X @ B @ np.linalg.solve(R, B.T) @ X + Q
    assert np.max(np.abs(res)) < 1e-8 * np.max(np.abs(X))


@pytest.mark.parametrize("plant", PLANTS)
def test_python_lqr_balances_and_matches_builtin(
    lqr_scenario: loopsim.Scenario, gain: np.ndarray, builtin: dict[str, Any], plant: str
) -> None:
    K = gain

    def controller(t: float, x: np.ndarray) -> np.ndarray:
        return -K @ x

    r = loopsim.run(lqr_scenario, controller=controller, plants=[plant])
    p = r[plant]
    assert p["diverged"] is None
    # Balanced from 0.3 rad: final |θ| measured 1.385e-4 rad (physics) and 1.384e-4 rad
    # (analytic) at 5 s; 1e-3 rad is the scenario's own [expect] final_abs_max.
    assert abs(p["theta"][-1]) < 1e-3
    assert abs(p["theta"][0] - 0.3) < 1e-12
    # Same gain (to 3e-15 relative, above) and the same arithmetic u = −K x on the same
    # samples: the trajectories agree to rounding. Measured max |Δx| over all states and 5001
    # samples: 5.1e-15 (physics), 6.0e-15 (analytic); the issue asks for 1e-9.
    assert max_abs_diff(p, builtin[plant]) <= 1e-9
    # No saturation at 100 N: measured peak 22.64 N on both plants (the scenario's 22.64 N).
    assert 22.0 < np.max(np.abs(p["force"])) < 23.0


class StatefulLqr:
    """The object form: ``reset()`` before each plant, ``update(t, x)`` at every sample."""

    def __init__(self, K: np.ndarray) -> None:
        self.K = K
        self.resets = 0
        self.calls = 0
        self.last_t = -1.0

    def reset(self) -> None:
        self.resets += 1
        self.calls = 0
        self.last_t = -1.0

    def update(self, t: float, x: np.ndarray) -> list[float]:
        assert t > self.last_t, "samples come in time order"
        self.last_t = t
        self.calls += 1
        return [float(-(self.K @ x)[0])]


def test_stateful_controller_reset_and_update(
    lqr_scenario: loopsim.Scenario, gain: np.ndarray, builtin: dict[str, Any]
) -> None:
    c = StatefulLqr(gain)
    r = loopsim.run(lqr_scenario, controller=c)
    # reset() once before each of the two plants' runs.
    assert c.resets == 2
    # 5 s at 1 ms: 5000 samples of the last plant (t = 0 ... 4.999 s; calls reset with it).
    assert c.calls == 5000
    for plant in PLANTS:
        assert r[plant]["diverged"] is None
        # As for the callable above (measured ≤ 6.0e-15).
        assert max_abs_diff(r[plant], builtin[plant]) <= 1e-9


def test_period_attribute_is_used(lqr_scenario: loopsim.Scenario, gain: np.ndarray) -> None:
    """A controller's ``period_s`` attribute sets its sampling: 10 ms gives 500 calls in 5 s."""
    c = StatefulLqr(gain)
    c.period_s = 0.01  # type: ignore[attr-defined]
    r = loopsim.run(lqr_scenario, controller=c, plants=["analytic"])
    assert c.calls == 500
    # Zero-order hold: the applied force is piecewise constant over 10 physics steps.
    f = r["analytic"]["force"]
    assert len(np.unique(f[:100])) <= 11
