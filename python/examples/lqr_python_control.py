"""An LQR designed with python-control balancing the rapier cart-pendulum.

loopsim linearises the model about upright, python-control solves the Riccati equation, and the
gain runs as a Python controller in the loop on the physics plant and on the analytic model.

    python python/examples/lqr_python_control.py
"""

from pathlib import Path

import control
import numpy as np

import loopsim

ROOT = Path(__file__).resolve().parents[2]
s = loopsim.Scenario.load(str(ROOT / "scenarios" / "cart_pendulum_lqr.toml"))

A, B = loopsim.linearize(s)  # about x = 0 (upright), u = 0
K, _, poles = control.lqr(A, B, np.diag([1.0, 1.0, 10.0, 1.0]), np.eye(1))
K = np.asarray(K)
print("K =", np.array2string(K[0], precision=4))
print("closed-loop poles:", np.array2string(np.sort_complex(poles), precision=3))


def controller(t: float, x: np.ndarray) -> np.ndarray:
    """u = −K x, sampled every 1 ms (the scenario's period) with zero-order hold."""
    return -K @ x


r = loopsim.run(s, controller=controller)  # both plants: rapier physics, then the model
for plant in ("physics", "analytic"):
    p = r[plant]
    final = ", ".join(f"{n} = {p[n][-1]:+.2e}" for n in s.state_names)
    print(f"{plant:>9} at t = {p['t'][-1]:.3f} s: {final}; peak |force| = "
          f"{np.max(np.abs(p['force'])):.2f} N")
d = r["difference"]
for n in s.state_names:
    print(f"max |physics - analytic| {n:>9}: {np.max(np.abs(d[n])):.3e}")
