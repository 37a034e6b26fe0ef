"""Every bundled scenario whose controller is an `lqr`: the same law written in Python — its gain
from loopsim's linearisation and Riccati solvers, as the compiled design does it — gives the
compiled controller's trajectories on every plant the scenario runs. This covers the robots
(cart, double cart, acrobot, Furuta, two-wheel), sampled designs (ZOH at 10 ms and 100 ms),
sensors with a Kalman filter and seeded noise, and pushes, not only the cart of test_lqr.py."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import loopsim

ROOT = Path(__file__).resolve().parents[2]


def lqr_scenarios() -> list[Path]:
    """The bundled scenarios with `[controller] kind = "lqr"`, no disturbance observer (which
    wraps the scenario's controller, so a Python law would replace both) and no floating base
    (whose LQR acts on the reduced state about its trim, u = u₀ − K (x ⊖ x₀): the law below is
    u = −K (x − x_op); tests/suite/multicopter.rs checks that one)."""
    found = []
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        table = loopsim.Scenario.load(str(path)).table
        floating = table["model"].get("base") == "floating"
        if table["controller"]["kind"] == "lqr" and "disturbance_observer" not in table and not floating:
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


def nalgebra_order_law(K: np.ndarray, x_op: np.ndarray):
    """u = 0 − K (x − x_op) in plain Python floats, each sum in the order of the compiled law
    (src/control/state_feedback.rs: nalgebra's gemv goes column by column, acc_i = K_i0 e_0, then
    acc_i = K_ij e_j + acc_i for j = 1, 2, …; then u = u₀ − acc with u₀ = 0). Every rounding is
    then the compiled one, whatever BLAS kernel numpy would pick: the Python path can be held to
    bit identity on every plant, contact-rich physics included."""
    rows, op = K.tolist(), x_op.tolist()

    def law(t: float, x: np.ndarray) -> list[float]:
        e = [xi - oi for xi, oi in zip(x.tolist(), op)]
        u = []
        for row in rows:
            acc = row[0] * e[0]
            for k_ij, e_j in zip(row[1:], e[1:]):
                acc = k_ij * e_j + acc
            u.append(0.0 - acc)
        return u

    return law


def one_ulp(law, direction: float):
    """The law with each output moved by one unit in the last place towards `direction`
    (±inf): the size of the difference between two BLAS kernels' dot products."""
    return lambda t, x: [math.nextafter(u, direction) for u in law(t, x)]


def has_contact(s: loopsim.Scenario, plant: str) -> bool:
    """Whether this plant simulates contact: the physics of a scenario with a floor (the
    two-wheel pendulum's wheels roll on it). Everything else is smooth: the analytic plants and
    the contact-free multibody physics."""
    return plant == "physics" and "floor_friction" in s.table.get("world", {})


def max_abs_diff(a: dict, b: dict) -> float:
    assert a["X"].shape == b["X"].shape
    return float(np.max(np.abs(a["X"] - b["X"])))


def test_the_bundled_lqr_scenarios_are_found() -> None:
    # Every bundled LQR scenario when this was written: a missing one means the glob or the
    # filter broke, a new one belongs in this list (and so in the test below).
    assert sorted(p.stem for p in lqr_scenarios()) == [
        "acrobot_lqr",
        "cart_pendulum_lqr",
        "cart_pendulum_lqr_sampled",
        "cart_pendulum_push",
        "double_cart_pendulum_lqr",
        "furuta_lqr",
        "two_wheel_lqr",
        "two_wheel_lqr_kalman",
        "two_wheel_push",
    ]


@pytest.mark.parametrize("path", lqr_scenarios(), ids=lambda p: p.stem)
def test_python_lqr_gives_the_compiled_trajectories(path: Path) -> None:
    """The law summed in the compiled order gives the compiled run bit for bit, on every plant;
    with numpy's `-K @ e` (whose rounding follows numpy's BLAS kernel) a smooth plant stays within
    1e-12 and a contact-rich one within the spread that one ulp of input makes."""
    s = loopsim.Scenario.load(str(path))
    K, x_op = designed_gain(s)
    built_in = loopsim.run(s)
    same_order = nalgebra_order_law(K, x_op)
    python = loopsim.run(s, controller=same_order)
    with_numpy = loopsim.run(s, controller=lambda t, x: -K @ (x - x_op))
    for plant in s.plants:
        a, b, c = built_in[plant], python[plant], with_numpy[plant]
        assert a["diverged"] is None and b["diverged"] is None, plant
        np.testing.assert_array_equal(a["t"], b["t"])
        np.testing.assert_array_equal(a["X"], b["X"], err_msg=plant)
        np.testing.assert_array_equal(a["U"], b["U"], err_msg=plant)
        assert c["diverged"] is None, plant
        np.testing.assert_array_equal(a["t"], c["t"])
        if not has_contact(s, plant):
            # A smooth plant carries an ulp of input as a few ulps of state. Measured here: one
            # ulp up or down on every output moves the state by at most 4.2e-13 (acrobot, the
            # most sensitive), an ulp of random sign per sample by at most 3.3e-13; the
            # issue's 1e-12 holds a numpy kernel that rounds every sample differently.
            assert max_abs_diff(a, c) <= 1e-12, plant
        else:
            # Rolling contact amplifies an ulp (docs/validation.md, "One ulp of input"): the
            # numpy run is bounded by what one ulp, up or down on every output, does to the
            # compiled-order run, measured here and now (two_wheel_lqr 1.7e-6 m,
            # two_wheel_lqr_kalman 6.7e-5, two_wheel_push 1.5e-2). Measured against that
            # spread: an ulp of random sign per sample 0.2×–3.0× (4 seeds × 3 scenarios);
            # numpy's AVX-512 kernel (issue 34's machine) 0.12×, 0.99×, 0.51×. 20× leaves
            # room for kernels not seen here.
            spread = max(
                max_abs_diff(a, loopsim.run(s, controller=one_ulp(same_order, d))[plant])
                for d in (math.inf, -math.inf)
            )
            assert spread > 0.0, f"{plant}: one ulp changed nothing"
            assert max_abs_diff(a, c) <= 20.0 * spread, (plant, spread)
