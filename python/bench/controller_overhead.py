"""The overhead of a Python controller in the loop at 1 kHz on the analytic plant.

The cart-pendulum LQR scenario on the analytic model for 20 s (20 000 controller samples),
timed with the scenario's compiled `lqr` controller and with the same law u = −K x written in
Python, as numpy (`-K @ x`) and in plain floats, and with a Python function that returns 0.0
(the binding's own cost per call: a fresh array for x in, a float out; the pole then falls, which
costs the analytic plant the same per step). Each variant runs REPS times, interleaved; the
minimum is kept. Overhead per call = (T_python − T_rust) / calls.

    python python/bench/controller_overhead.py [--reps 7] [--duration 20]
"""

import argparse
import time
from pathlib import Path

import numpy as np

import loopsim

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--reps", type=int, default=7)
parser.add_argument("--duration", type=float, default=20.0)
args = parser.parse_args()

ROOT = Path(__file__).resolve().parents[2]
s = loopsim.Scenario.load(
    str(ROOT / "scenarios" / "cart_pendulum_lqr.toml"),
    overrides={"run.duration_s": args.duration, "run.plants": ["analytic"]},
)
A, B = loopsim.linearize(s)
K, _, _ = loopsim.lqr(A, B, np.diag([1.0, 1.0, 10.0, 1.0]), np.eye(1))
k0, k1, k2, k3 = (float(v) for v in K[0])
calls = round(s.duration_s / s.controller_period_s)


def numpy_law(t: float, x: np.ndarray) -> np.ndarray:
    return -K @ x


def float_law(t: float, x: np.ndarray) -> float:
    x0, x1, x2, x3 = x.tolist()
    return -(k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3)


def no_op(t: float, x: np.ndarray) -> float:
    return 0.0


variants = {"rust lqr": None, "python numpy": numpy_law, "python floats": float_law,
            "python no-op": no_op}
best = {name: float("inf") for name in variants}
finals = {}
for _ in range(args.reps):
    for name, ctl in variants.items():
        t0 = time.perf_counter()
        r = loopsim.run(s, controller=ctl, plants=["analytic"])
        best[name] = min(best[name], time.perf_counter() - t0)
        finals[name] = r["analytic"]["X"][-1]

rust = best["rust lqr"]
print(f"{calls} controller samples ({args.duration:g} s at 1 kHz), analytic plant, "
      f"min of {args.reps} interleaved runs")
for name, t in best.items():
    line = f"{name:>14}: {t * 1e3:8.2f} ms  {t / calls * 1e6:6.2f} µs/sample"
    if name == "python no-op":
        line += f"  overhead {(t - rust) / calls * 1e6:6.2f} µs/call, ×{t / rust:.2f}"
    elif name != "rust lqr":
        line += (f"  overhead {(t - rust) / calls * 1e6:6.2f} µs/call, ×{t / rust:.2f}; "
                 f"final state differs from Rust by "
                 f"{np.max(np.abs(finals[name] - finals['rust lqr'])):.1e}")
    print(line)
