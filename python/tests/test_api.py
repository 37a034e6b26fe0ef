"""The scenario, run, Plant and synthesis API of the loopsim package."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.signal

import loopsim

Q = np.diag([1.0, 1.0, 10.0, 1.0])
R = np.array([[1.0]])


def test_scenario_attributes(lqr_scenario: loopsim.Scenario) -> None:
    s = lqr_scenario
    assert s.name == "cart_pendulum_lqr"
    assert s.state_names == ["x", "x_dot", "theta", "theta_dot"]
    assert s.input_names == ["force"]
    np.testing.assert_array_equal(s.input_limits, [100.0])  # the URDF's effort limit
    np.testing.assert_array_equal(s.x0, [0.0, 0.0, 0.3, 0.0])
    assert s.dt_s == 0.001 and s.controller_period_s == 0.001 and s.duration_s == 5.0
    assert s.plants == ["physics", "analytic"]
    assert s.table["expect"]["final_abs_max"]["theta"] == 1.0e-3
    assert "[controller]" in s.source


def test_overrides_change_the_run(lqr_path: Path, lqr_scenario: loopsim.Scenario) -> None:
    s = loopsim.Scenario.load(str(lqr_path), overrides={"initial.theta": 0.1})
    assert s.x0[2] == 0.1
    assert s.with_overrides({"initial.theta": 0.2}).x0[2] == 0.2
    a = loopsim.run(s, plants=["analytic"])["analytic"]
    b = loopsim.run(lqr_scenario, plants=["analytic"])["analytic"]
    assert a["theta"][0] == 0.1 and b["theta"][0] == 0.3
    # The peak force is the first sample's u = −K x0, so it scales with θ0 exactly: a third
    # (measured 0.3333333333333333; 1e-12 allows the rounding of K·x0).
    ratio = np.max(np.abs(a["force"])) / np.max(np.abs(b["force"]))
    assert ratio == pytest.approx(1 / 3, rel=1e-12)
    # Overrides go into the source too.
    assert "0.1" in s.source


def _cli(repo: Path) -> Path:
    """The loopsim CLI of this checkout (built by `cargo test --release`, which CI runs first;
    built here otherwise)."""
    exe = repo / "target" / "release" / "loopsim"
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "--bin", "loopsim"], cwd=repo, check=True)
    return exe


def test_record_writes_rrd(lqr_scenario: loopsim.Scenario, tmp_path: Path, repo: Path) -> None:
    """The recording holds the run's series: `loopsim inspect` reads it back and recomputes the
    samples, each state's final value and the peak input from its series, which equal what
    `run` returned (the recording keeps float64: exactly)."""
    out = tmp_path / "run.rrd"
    r = loopsim.run(lqr_scenario, plants=["analytic"], record=str(out))["analytic"]
    assert out.read_bytes()[:4] == b"RRF2"
    shown = subprocess.run([str(_cli(repo)), "inspect", str(out), "--format", "json"],
                           capture_output=True, text=True, check=True)
    report = json.loads(shown.stdout)
    (plant,) = report["plants"]
    assert plant["plant"] == "analytic" and not plant["diverged"]
    assert plant["samples"] == len(r["t"]) and report["timeline"]["end_s"] == r["t"][-1]
    finals = {s["name"]: s["final"] for s in plant["states"]}
    assert finals == {n: r[n][-1] for n in ("x", "x_dot", "theta", "theta_dot")}
    (force,) = plant["inputs"]
    assert force["peak_abs"] == np.max(np.abs(r["force"]))


def test_plants_analytic_only(lqr_scenario: loopsim.Scenario) -> None:
    r = loopsim.run(lqr_scenario, plants=["analytic"])
    assert "analytic" in r and "physics" not in r and "difference" not in r
    a = r["analytic"]
    n = len(a["t"])
    assert n in (5000, 5001)  # every physics step, first and last kept
    assert a["X"].shape == (n, 4) and a["U"].shape == (n, 1)
    for i, name in enumerate(["x", "x_dot", "theta", "theta_dot"]):
        np.testing.assert_array_equal(a["X"][:, i], a[name])
    np.testing.assert_array_equal(a["U"][:, 0], a["force"])
    # Peak 22.6 N, far from the 100 N limit: the command is applied as it is.
    np.testing.assert_array_equal(a["command.force"], a["force"])
    assert a["diverged"] is None
    assert isinstance(r["controller"], str) and r["controller"]
    assert isinstance(r["report"], dict)


def test_difference_is_physics_minus_analytic(lqr_scenario: loopsim.Scenario) -> None:
    r = loopsim.run(lqr_scenario)
    d, p, a = r["difference"], r["physics"], r["analytic"]
    np.testing.assert_array_equal(d["t"], p["t"])
    for name in lqr_scenario.state_names:
        # Computed from the same f64 samples: exact.
        np.testing.assert_array_equal(d[name], p[name] - a[name])
    # The two plants agree to the scenario's [expect] max_diff (θ 2e-4 rad, x 5e-4 m; the
    # scenario measured 1.11e-4 rad and 2.69e-4 m).
    assert 1e-6 < np.max(np.abs(d["theta"])) < 2e-4
    assert np.max(np.abs(d["x"])) < 5e-4


@pytest.mark.parametrize("kind", ["analytic", "physics"])
def test_plant_step_matches_constant_controller(repo: Path, kind: str) -> None:
    """Stepping a Plant by hand with u held reproduces a run of the constant controller."""
    s = loopsim.Scenario.load(
        str(repo / "scenarios" / "cart_pendulum_release.toml"),
        overrides={"controller.u": [2.0], "run.duration_s": 1.0},
    )
    r = loopsim.run(s, plants=[kind])[kind]
    p = loopsim.Plant(s, kind=kind)
    x = p.reset()
    np.testing.assert_array_equal(x, s.x0)
    assert p.t_s == 0.0 and p.kind == kind and p.dt_s == 0.001
    states = [x]
    for _ in range(len(r["t"]) - 1):
        states.append(p.step(2.0))
    X = np.array(states)
    np.testing.assert_array_equal(p.applied, [2.0])
    assert p.t_s == pytest.approx(r["t"][-1], abs=1e-12)
    # Same plant, same input, same steps: bit for bit (measured 0.0 on both plants).
    np.testing.assert_array_equal(X, r["X"])
    # Saturation at the 100 N effort limit.
    p.reset()
    p.step(500.0, steps=3)
    np.testing.assert_array_equal(p.applied, [100.0])
    assert p.t_s == pytest.approx(0.003, abs=1e-15)


def test_c2d_and_dlqr(lqr_scenario: loopsim.Scenario) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    T = 0.01
    Ad, Bd = loopsim.c2d(A, B, T)
    Ad_ref, Bd_ref, *_ = scipy.signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), T, "zoh")
    # Exact ZOH by the matrix exponential both ways: measured max |ΔAd| 2.2e-16, |ΔBd| 6.9e-18.
    np.testing.assert_allclose(Ad, Ad_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(Bd, Bd_ref, rtol=0, atol=1e-12)
    K, X, poles = loopsim.dlqr(Ad, Bd, Q, R)
    K_ref, X_ref, _ = control.dlqr(Ad, Bd, Q, R)
    # Two DARE solvers: measured max |ΔK| / max |K| = 6.3e-14.
    assert np.max(np.abs(K - K_ref)) <= 1e-8 * np.max(np.abs(K_ref))
    assert np.all(np.abs(poles) < 1)


def test_lqr_lmi_close_to_lqr(lqr_scenario: loopsim.Scenario) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    K, _, _ = loopsim.lqr(A, B, Q, R)
    K_lmi = loopsim.lqr_lmi(A, B, Q, R)
    # An interior-point SDP's answer, not a Riccati solve: measured max |ΔK| / max |K| =
    # 5.3e-8; 1e-6 is the solver's tolerance territory with a factor ~20 of margin.
    assert np.max(np.abs(K_lmi - K)) <= 1e-6 * np.max(np.abs(K))


def test_lyapunov_lmi_certificate(lqr_scenario: loopsim.Scenario) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    K, _, _ = loopsim.lqr(A, B, Q, R)
    Acl = A - B @ K
    P = loopsim.lyapunov_lmi(Acl)
    assert np.allclose(P, P.T)
    # P ≻ I and AᵀP + PA ≺ 0, checked with numpy's eigenvalues. Measured: min eig(P) =
    # 1 − 3.2e-10 (the SDP meets P ⪰ I to its tolerance, hence 1e-9), max eig(AᵀP + PA) =
    # −1.0e-6 (a thin margin: the LMI only asks for ≺ 0).
    assert np.min(np.linalg.eigvalsh((P + P.T) / 2)) > 1.0 - 1e-9
    lyap = Acl.T @ P + P @ Acl
    assert np.max(np.linalg.eigvalsh((lyap + lyap.T) / 2)) < 0
    # The open loop (upright, unstable) has no certificate.
    with pytest.raises(loopsim.DesignError):
        loopsim.lyapunov_lmi(A)
    # Discrete: the ZOH closed loop over 1 ms is Schur; AᵀPA − P ≺ 0.
    Ad, Bd = loopsim.c2d(A, B, 0.001)
    Kd, _, _ = loopsim.dlqr(Ad, Bd, Q, R)
    Acd = Ad - Bd @ Kd
    Pd = loopsim.lyapunov_lmi(Acd, discrete=True)
    ld = Acd.T @ Pd @ Acd - Pd
    assert np.max(np.linalg.eigvalsh((ld + ld.T) / 2)) < 0


def test_state_feedback_lmi_decay_rate(lqr_scenario: loopsim.Scenario) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    rate = 2.0
    d = loopsim.state_feedback_lmi(A, B, decay_rate=rate)
    K = d["K"]
    assert K.shape == (1, 4) and isinstance(d["status"], str)
    poles = np.linalg.eigvals(A - B @ K)
    # Every closed-loop pole left of −rate (measured rightmost real part −2.0016; the solver
    # reports status "AlmostSolved").
    assert np.max(poles.real) < -rate
