"""Random search over the LQR weights of the cart-pendulum scenario.

Each candidate is the scenario with overrides (`controller.q_diag`, `controller.r_diag`, the
same dotted paths as sweep axes), run with its compiled LQR on the analytic model; the score is
the integral of θ² + 0.1 x² plus a small price on the force. Runs go through a thread pool:
with a Rust controller `loopsim.run` needs no GIL. The best candidate is then checked on the
rapier physics plant.

    python python/examples/random_search_sweep.py
"""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

import loopsim

ROOT = Path(__file__).resolve().parents[2]
base = loopsim.Scenario.load(str(ROOT / "scenarios" / "cart_pendulum_lqr.toml"))
rng = np.random.default_rng(7)
CANDIDATES = 40


def score(run: dict) -> tuple[float, float, float]:
    """(cost, settling time of θ into 0.01 rad, peak |force|) of one plant's run."""
    t, theta, x, u = run["t"], run["theta"], run["x"], run["force"]
    if run["diverged"] is not None:
        return float("inf"), float("inf"), float("inf")
    dt = np.diff(t, prepend=t[0])
    cost = float(np.sum((theta**2 + 0.1 * x**2 + 1e-4 * u**2) * dt))
    outside = np.nonzero(np.abs(theta) > 0.01)[0]
    settle = float(t[outside[-1] + 1]) if len(outside) else 0.0
    return cost, settle, float(np.max(np.abs(u)))


def evaluate(q: list[float]) -> tuple[float, float, float]:
    s = base.with_overrides({"controller.q_diag": q})
    return score(loopsim.run(s, plants=["analytic"])["analytic"])


# log-uniform weights on x, ẋ, θ, θ̇ over three decades (R stays 1).
qs = [list(10.0 ** rng.uniform([-1, -1, 0, -1], [2, 2, 3, 2])) for _ in range(CANDIDATES)]
with ThreadPoolExecutor(max_workers=2) as pool:
    results = list(pool.map(evaluate, qs))

reference = evaluate([1.0, 1.0, 10.0, 1.0])
order = np.argsort([r[0] for r in results])
print(f"scenario's Q = diag(1, 1, 10, 1): cost {reference[0]:.4f}, settles in "
      f"{reference[1]:.2f} s, peak {reference[2]:.1f} N")
for i in order[:3]:
    c, st, pk = results[i]
    print(f"Q = diag({', '.join(f'{v:.3g}' for v in qs[i])}): cost {c:.4f}, settles in "
          f"{st:.2f} s, peak {pk:.1f} N")

best = base.with_overrides({"controller.q_diag": qs[order[0]]})
r = loopsim.run(best)
c, st, pk = score(r["physics"])
print(f"best on physics: cost {c:.4f}, settles in {st:.2f} s, peak {pk:.1f} N; "
      f"max |physics - analytic| theta = {np.max(np.abs(r['difference']['theta'])):.2e} rad")
