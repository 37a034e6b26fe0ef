"""The designed closed loop against the simulated one (issue 33): poles fitted from a
small-amplitude LQR run of the cart-pendulum on each plant, against the design's
eig(Ad − Bd K) at the controller period, with K from scipy's Riccati solver and the zero-order
hold from scipy's cont2discrete (independent of loopsim's own LQR and c2d; the plant's
linearisation is loopsim's, which test_lqr.py checks against the Lagrange equations).

The controller samples x(t_k) and holds u_k = −K x_k over T, so on the linearised plant the
samples obey x_{k+1} = (Ad − Bd K) x_k exactly: a least-squares fit of that matrix from the run's
samples gives the loop's poles as the simulation realises them.

The same design's delay margin, read off its loop frequency response, is where the simulated loop
loses stability: measured 108.11 samples (108.1 ms at 1 ms); the twin's small start decays by
0.86 over 6 s with 108 samples of actuator delay and grows by 1.29 with 109."""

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


def _delay_margin_samples(ad: np.ndarray, bd: np.ndarray, k: np.ndarray) -> float:
    """The loop's delay margin in controller samples from its frequency response, broken at the
    plant input: L(e^{jωT}) = K (e^{jωT} I − Ad)⁻¹ Bd on a fine grid up to Nyquist; at each gain
    crossover |L| = 1 (refined by bisection), the extra delay d = (π + ∠L) / (ωT) (mod 2π/(ωT))
    that turns L onto −1; the margin is the smallest over the crossovers (Franklin, Powell and
    Workman, Digital Control of Dynamic Systems, 3rd ed., 1998, §7.4)."""
    n = ad.shape[0]

    def loop(w: float) -> complex:
        z = np.exp(1j * w * T)
        return complex((k @ np.linalg.solve(z * np.eye(n) - ad, bd))[0, 0])

    grid = np.geomspace(1e-3, np.pi / T * 0.999, 20000)
    gain = np.array([abs(loop(w)) for w in grid]) - 1.0
    margins = []
    for i in np.nonzero(np.sign(gain[:-1]) != np.sign(gain[1:]))[0]:
        lo, hi = grid[i], grid[i + 1]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if np.sign(abs(loop(mid)) - 1.0) == np.sign(gain[i]):
                lo = mid
            else:
                hi = mid
        w = 0.5 * (lo + hi)
        phase_margin = np.mod(np.pi + np.angle(loop(w)), 2 * np.pi)
        margins.append(phase_margin / (w * T))
    assert margins, "no gain crossover"
    return min(margins)


def test_the_twin_loses_stability_at_the_delay_the_phase_margin_predicts(lqr_path: Path) -> None:
    """The LQR loop's delay margin read off L(e^{jωT}) (scipy's design, loopsim's linearisation)
    against the run: with [loop] actuator_delay_samples just below the margin the twin's small
    start decays, just above it grows. The prediction itself is checked first against the
    eigenvalues of the loop with d delay states (Ad − Bd K with u_{k} = −K x_{k−d})."""
    s0 = loopsim.Scenario.load(str(lqr_path), overrides={**SMALL, "run.plants": ["analytic"]})
    a, b = loopsim.linearize(s0)
    x = scipy.linalg.solve_continuous_are(a, b, Q, R)
    k = np.linalg.solve(R, b.T @ x)
    ad, bd, *_ = scipy.signal.cont2discrete((a, b, np.eye(4), np.zeros((4, 1))), T, method="zoh")
    margin = _delay_margin_samples(ad, bd, k)
    below, above = int(np.floor(margin)), int(np.ceil(margin))
    assert below >= 1 and above > below, margin

    def spectral_radius(d: int) -> float:
        # State (x_k, u_{k−1}, …, u_{k−d}): the plant gets u_{k−d}, the controller makes −K x_k.
        n, m = 4, 1
        big = np.zeros((n + d * m, n + d * m))
        big[:n, :n] = ad
        big[:n, n + (d - 1) * m:] = bd
        big[n:n + m, :n] = -k
        for i in range(1, d):
            big[n + i * m:n + (i + 1) * m, n + (i - 1) * m:n + i * m] = np.eye(m)
        return float(np.max(np.abs(np.linalg.eigvals(big))))

    assert spectral_radius(below) < 1.0 < spectral_radius(above), (margin, below, above)

    def growth(d: int) -> float:
        s = loopsim.Scenario.load(str(lqr_path), overrides={
            **SMALL, "run.plants": ["analytic"], "run.duration_s": 6.0,
            "loop.actuator_delay_samples": d})
        theta = np.abs(loopsim.run(s)["analytic"]["X"][:, 2])
        # The last second's peak against the first second's.
        n = len(theta)
        return float(theta[-n // 6:].max() / theta[: n // 6].max())

    g_below, g_above = growth(below), growth(above)
    print(f"delay margin {margin:.2f} samples ({margin * T * 1e3:.1f} ms): "
          f"growth {g_below:.3g} at {below}, {g_above:.3g} at {above}")
    # Measured 0.858 and 1.29: one sample either side of the margin already decides it.
    assert g_below < 1.0 < g_above, (margin, g_below, g_above)
