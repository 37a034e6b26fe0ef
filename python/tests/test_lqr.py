"""An LQR designed in Python (python-control) on loopsim's linearisation, run as a Python
controller in the loop on both plants, against the scenario's own compiled ``lqr`` controller."""

from __future__ import annotations

from pathlib import Path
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


def test_linearize_is_the_textbook_cart_pole(lqr_scenario: loopsim.Scenario, lqr_path: Path) -> None:
    """The upright linearisation against the cart-pole's, written here from Lagrange's equations
    with the URDF's parameters (cart M on a rail with damping b, pole m with its centre of mass
    l above the hinge and inertia J about it, θ from upright tipping towards +x):
    (M+m) ẍ + m l θ̈ = u − b ẋ and m l ẍ + (J + m l²) θ̈ = m g l θ."""
    import tomllib
    import xml.etree.ElementTree as ET

    A, B = loopsim.linearize(lqr_scenario)
    assert A.shape == (4, 4) and B.shape == (4, 1)
    assert A.dtype == np.float64 and B.dtype == np.float64
    scenario = tomllib.loads(lqr_path.read_text())
    g = scenario["world"]["gravity_m_s2"]
    urdf = ET.parse(lqr_path.parent / scenario["model"]["urdf"]).getroot()
    link = {l.get("name"): l.find("inertial") for l in urdf.iter("link")}
    M = float(link["cart"].find("mass").get("value"))
    m = float(link["pole"].find("mass").get("value"))
    l = float(link["pole"].find("origin").get("xyz").split()[2])
    J = float(link["pole"].find("inertia").get("iyy"))
    joints = {j.get("name"): j for j in urdf.iter("joint")}
    b = float(joints["cart_slider"].find("dynamics").get("damping"))
    D = (M + m) * (J + m * l * l) - (m * l) ** 2
    A_ref = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [0.0, -b * (J + m * l * l) / D, -(m * l) ** 2 * g / D, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, m * l * b / D, (M + m) * m * g * l / D, 0.0],
    ])
    B_ref = np.array([[0.0], [(J + m * l * l) / D], [0.0], [-m * l / D]])
    # Exact Jacobians of the same equations: rounding only (entries up to 190 /s²).
    np.testing.assert_allclose(A, A_ref, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(B, B_ref, rtol=1e-10, atol=1e-12)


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


def test_linearize_reduces_a_floating_base(repo: Path) -> None:
    """A floating base is linearised on the reduced state (the quaternion's four entries as the
    rotation base_rx, base_ry, base_rz): the Hector quadrotor of scenarios/hector_hover.toml at
    hover, where a pitch δθ_y turns gravity into forward acceleration g δθ_y (base frame) and
    each rotor's thrust lifts by 1/m (tests/suite/multicopter.rs checks every entry)."""
    s = loopsim.Scenario.load(str(repo / "scenarios" / "hector_hover.toml"))
    x0 = np.zeros(len(s.state_names))
    x0[s.state_names.index("base_z")] = 1.0
    x0[s.state_names.index("base_qw")] = 1.0
    u0 = np.full(4, 1.477 * 9.81 / 4)
    A, B = loopsim.linearize(s, x0, u0)
    assert A.shape == (12, 12) and B.shape == (12, 4)
    # Rows and columns: base_x, y, z, rx, ry, rz, vx, vy, vz, wx, wy, wz.
    assert A[6, 4] == pytest.approx(9.81, rel=1e-12)
    assert A[7, 3] == pytest.approx(-9.81, rel=1e-12)
    np.testing.assert_allclose(B[8], np.full(4, 1 / 1.477), rtol=1e-12)
