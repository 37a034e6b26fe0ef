"""The designed closed loop against the simulated one (issue 33): poles fitted from a
small-amplitude LQR run of the cart-pendulum on each plant, against the design's
eig(Ad − Bd K) at the controller period, with K from scipy's Riccati solver and the zero-order
hold from scipy's cont2discrete (independent of loopsim's own LQR and c2d; the plant's
linearisation is loopsim's, which test_lqr.py checks against the Lagrange equations).

The controller samples x(t_k) and holds u_k = −K x_k over T, so on the linearised plant the
samples obey x_{k+1} = (Ad − Bd K) x_k exactly: a least-squares fit of that matrix from the run's
samples gives the loop's poles as the simulation realises them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.signal

import loopsim

T = 0.001  # the scenario's controller period, s
Q = np.diag([1.0, 1.0, 10.0, 1.0])  # the scenario's q_diag and r_diag
R = np.array([[1.0]])
# Every mode excited, a few mm and mrad: the nonlinearity's relative effect is ~1e-6.
SMALL = {"initial.x": 2e-3, "initial.x_dot": -1e-3, "initial.theta": 1e-3,
         "initial.theta_dot": 2e-3, "run.duration_s": 2.0}


def _design_poles(s: loopsim.Scenario) -> np.ndarray:
    """The design's closed-loop poles as continuous rates, log(eig(Ad − Bd K)) / T."""
    a, b = loopsim.linearize(s)
    x = scipy.linalg.solve_continuous_are(a, b, Q, R)
    k = np.linalg.solve(R, b.T @ x)
    ad, bd, *_ = scipy.signal.cont2discrete((a, b, np.eye(4), np.zeros((4, 1))), T, method="zoh")
    return np.sort_complex(np.log(np.linalg.eigvals(ad - bd @ k)) / T)


def _fitted_poles(states: np.ndarray, every: int) -> np.ndarray:
    """The poles of the least-squares x_{k+1} = Φ x_k over the samples at the controller period."""
    xs = states[::every]
    phi = np.linalg.lstsq(xs[:-1], xs[1:], rcond=None)[0].T
    return np.sort_complex(np.log(np.linalg.eigvals(phi)) / T)


def _relative_error(fit: np.ndarray, design: np.ndarray) -> float:
    return float(np.max(np.abs(fit - design) / np.abs(design)))


def test_the_twin_realises_the_designed_poles(lqr_path: Path) -> None:
    s = loopsim.Scenario.load(str(lqr_path), overrides={**SMALL, "run.plants": ["analytic"]})
    design = _design_poles(s)
    # The design: −10.07, −5.28 ± 0.56i, −0.077 (1/s).
    assert np.all(design.real < 0) and np.max(np.abs(design.imag)) > 0.1
    fit = _fitted_poles(loopsim.run(s)["analytic"]["X"], 1)
    # Measured 1.3e-5 (the RK4 twin at 1 ms; the fit's and the nonlinearity's share); 1e-4
    # leaves room for another BLAS kernel in the fit and the design, and fails for a loop whose
    # gain or plant is off by 0.1 %.
    assert _relative_error(fit, design) < 1e-4, (fit, design)


def test_the_physics_converges_to_the_designed_poles_at_first_order(lqr_path: Path) -> None:
    """rapier integrates at first order (semi-implicit Euler): at 1 ms the loop's complex pair is
    −5.27 ± 0.67i against the design's −5.28 ± 0.56i, 1.9 % off, and the error halves with the
    physics step (measured 1.94e-2, 1.02e-2, 5.2e-3 at 1, 0.5, 0.25 ms, the controller at 1 ms)."""
    errors = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        s = loopsim.Scenario.load(str(lqr_path), overrides={
            **SMALL, "physics.dt_s": dt, "run.plants": ["physics"]})
        fit = _fitted_poles(loopsim.run(s)["physics"]["X"], round(T / dt))
        errors.append(_relative_error(fit, _design_poles(s)))
    # Within 3 % at 1 ms (measured 1.9 %), and first order: each halving of the step divides the
    # error by 1.9–2.0 (measured 1.91, 1.95); 1.7–2.3 allows the fit's noise, not a second-order
    # or a non-converging integrator.
    assert errors[0] < 0.03, errors
    for coarse, fine in zip(errors, errors[1:]):
        assert 1.7 < coarse / fine < 2.3, errors
