"""Env-steps per second of loopsim's vector environment beside gymnasium's MuJoCo
``InvertedPendulum-v5`` in a ``SyncVectorEnv``, in one run (issue 32's target: ≥ 400 k on the
analytic cart and ≥ 100 k on physics at N = 256, on 2 cores).

Each variant steps N sub-environments with random actions in [−1, 1] (normalised) for STEPS batch
steps after a warm-up, REPS times interleaved; the best repeat is kept (the machine is shared).
Also the single LoopsimEnv, stepped 20 × STEPS times, for the per-step cost of one Python call.
The loopsim environments end an episode where InvertedPendulum-v5 does, at |θ| > 0.2 rad
(``terminate_abs``), so that both spend their time balancing, not lying in contact; an env step
is one 1 ms physics step in loopsim, two 20 ms steps in InvertedPendulum-v5 (its frame_skip).

    python python/bench/vector_env.py [--num 256] [--steps 200] [--reps 5]

Needs ``gymnasium[mujoco]`` for the MuJoCo row (left out, with a note, when it is missing).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import gymnasium
import numpy as np

import loopsim
from loopsim.gym import LoopsimEnv, LoopsimVectorEnv

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--num", type=int, default=256)
parser.add_argument("--steps", type=int, default=200)
parser.add_argument("--reps", type=int, default=5)
args = parser.parse_args()

ROOT = Path(__file__).resolve().parents[2]
# InvertedPendulum-v5's task: start upright with uniform noise of 0.01 on every state, end at
# |θ| > 0.2 rad.
SCENARIO = loopsim.Scenario.load(str(ROOT / "scenarios" / "cart_pendulum_lqr.toml"),
                                 overrides={"initial.theta": 0.0})
TASK = {"normalize_action": True, "terminate_abs": {"theta": 0.2}, "reset_noise": 0.01}


def rate_vector(env: gymnasium.vector.VectorEnv, steps: int) -> float:
    """Env-steps per second of `steps` batch steps of random actions."""
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    shape = env.action_space.shape
    actions = [rng.uniform(-1.0, 1.0, size=shape) for _ in range(steps)]
    for a in actions[:10]:
        env.step(a)
    t0 = time.perf_counter()
    for a in actions:
        env.step(a)
    return env.num_envs * steps / (time.perf_counter() - t0)


def rate_single(env: gymnasium.Env, steps: int) -> float:
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(steps, 1))
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


variants = {
    f"loopsim vector, analytic, N = {args.num}": lambda: rate_vector(
        LoopsimVectorEnv(SCENARIO, args.num, plant="analytic", **TASK), args.steps),
    f"loopsim vector, physics, N = {args.num}": lambda: rate_vector(
        LoopsimVectorEnv(SCENARIO, args.num, plant="physics", **TASK), args.steps),
    "loopsim single env, analytic": lambda: rate_single(
        LoopsimEnv(SCENARIO, plant="analytic", **TASK), args.steps * 20),
    "loopsim single env, physics": lambda: rate_single(
        LoopsimEnv(SCENARIO, plant="physics", **TASK), args.steps * 20),
}
try:
    import mujoco  # noqa: F401

    variants[f"MuJoCo InvertedPendulum-v5, SyncVectorEnv, N = {args.num}"] = lambda: rate_vector(
        gymnasium.make_vec("InvertedPendulum-v5", num_envs=args.num, vectorization_mode="sync"),
        args.steps)
except ImportError:
    print("(no mujoco: pip install 'gymnasium[mujoco]' for the MuJoCo row)")

best: dict[str, float] = {}
for _ in range(args.reps):
    for name, run in variants.items():
        best[name] = max(best.get(name, 0.0), run())
print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
      f"best of {args.reps}, {args.steps} batch steps")
for name, rate in best.items():
    print(f"{name:<58} {rate / 1e3:9.1f} k env-steps/s")
