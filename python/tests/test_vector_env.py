"""loopsim.gym.LoopsimVectorEnv: N plants of one scenario stepped together in Rust, against N
single environments with the same seeds, and the vector API's contract (shapes, dtypes,
spaces, seeding, NEXT_STEP autoreset)."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import loopsim
from loopsim.gym import ENV_ID, LoopsimEnv, LoopsimVectorEnv

PLANTS = ("physics", "analytic")
NOISE = {"theta": 0.05, "x": 0.1, "theta_dot": 0.1}


def _single_runs(scenario: loopsim.Scenario, plant: str, actions: np.ndarray, seed: int,
                 **kwargs: object) -> dict[str, np.ndarray]:
    """What N single environments give for the same per-step actions, seeded s + i, with
    NEXT_STEP autoreset done by hand (gymnasium's SyncVectorEnv's rule)."""
    steps, n, _ = actions.shape
    envs = [LoopsimEnv(scenario, plant=plant, **kwargs) for _ in range(n)]
    obs = np.stack([env.reset(seed=seed + i)[0] for i, env in enumerate(envs)])
    out = {"obs": [obs], "rew": [], "term": [], "trunc": []}
    ended = np.zeros(n, dtype=bool)
    for k in range(steps):
        o, r, te, tr = np.zeros_like(obs), np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
        for i, env in enumerate(envs):
            if ended[i]:
                o[i], _ = env.reset()
            else:
                o[i], r[i], te[i], tr[i], _ = env.step(actions[k, i])
        ended = te | tr
        for key, v in zip(("obs", "rew", "term", "trunc"), (o, r, te, tr)):
            out[key].append(v)
    return {key: np.stack(v) for key, v in out.items()}


def _vector_runs(env: LoopsimVectorEnv, actions: np.ndarray, seed: int) -> dict[str, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    out = {"obs": [obs], "rew": [], "term": [], "trunc": []}
    for a in actions:
        o, r, te, tr, _ = env.step(a)
        for key, v in zip(("obs", "rew", "term", "trunc"), (o, r, te, tr)):
            out[key].append(v)
    return {key: np.stack(v) for key, v in out.items()}


@pytest.mark.parametrize("plant", PLANTS)
def test_same_numbers_as_single_envs_through_autoresets(
    lqr_scenario: loopsim.Scenario, plant: str
) -> None:
    """Random actions over 0.12 s episodes of 30 ms (4 steps), 5 sub-environments, 11 steps: each
    episode truncates at step 4 and restarts at step 5, twice; a tight |θ| bound terminates some
    earlier. Observations, terminations and truncations are the single environments' bit for
    bit; rewards to rounding (a matrix product instead of per-row dot products)."""
    kwargs = dict(episode_s=0.12, control_period_s=0.03, reset_noise=NOISE,
                  terminate_abs={"theta": 0.32}, normalize_action=True)
    n, steps, seed = 5, 11, 7
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1.0, 1.0, size=(steps, n, 1))
    single = _single_runs(lqr_scenario, plant, actions, seed, **kwargs)
    vec = _vector_runs(LoopsimVectorEnv(lqr_scenario, n, plant=plant, **kwargs), actions, seed)
    np.testing.assert_array_equal(vec["obs"], single["obs"])
    np.testing.assert_array_equal(vec["term"], single["term"])
    np.testing.assert_array_equal(vec["trunc"], single["trunc"])
    # Rounding of a 4-term sum of magnitude ~1e-2: 1e-15 absolute measured; 1e-12 leaves room
    # for another BLAS kernel's order.
    np.testing.assert_allclose(vec["rew"], single["rew"], rtol=1e-12, atol=1e-15)
    # The schedule exercised what it says: truncations at step 4 and 9 (index 3, 8) of episodes
    # that did not terminate, resets the step after, and at least one early termination.
    assert single["trunc"].sum() >= 5 and single["term"].any(), (single["trunc"], single["term"])
    ended = single["term"] | single["trunc"]
    assert np.all(single["rew"][1:][ended[:-1]] == 0.0)


def test_vector_api_contract(lqr_scenario: loopsim.Scenario) -> None:
    """What gymnasium's vector API promises, checked as its env checker checks a single env:
    batched spaces, observations inside them with the right dtype and shape, seeding that
    reproduces, and the autoreset mode declared."""
    n = 4
    env = LoopsimVectorEnv(lqr_scenario, n, plant="analytic", reset_noise=NOISE,
                           normalize_action=True)
    assert env.num_envs == n
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert env.single_observation_space.shape == (4,)
    assert env.observation_space.shape == (n, 4)
    assert env.action_space.shape == (n, 1)
    assert env.observation_space.dtype == np.float64
    obs, infos = env.reset(seed=11)
    assert obs.shape == (n, 4) and obs.dtype == np.float64
    assert env.observation_space.contains(obs)
    assert infos["t_s"].shape == (n,) and infos["applied"].shape == (n, 1)
    # Different seeds per sub-environment: their initial states differ.
    assert len({tuple(row) for row in obs}) == n
    again, _ = env.reset(seed=11)
    np.testing.assert_array_equal(again, obs)
    env.action_space.seed(0)
    o, r, te, tr, infos = env.step(env.action_space.sample())
    assert o.shape == (n, 4) and r.shape == (n,) and r.dtype == np.float64
    assert te.dtype == np.bool_ and tr.dtype == np.bool_ and te.shape == tr.shape == (n,)
    assert env.observation_space.contains(o)
    np.testing.assert_allclose(infos["t_s"], env.template.control_period_s, rtol=1e-12)
    with pytest.raises(loopsim.InputError, match="expected 4 × 1"):
        env.step(np.zeros((n, 2)))
    with pytest.raises(ValueError, match="num_envs must be"):
        LoopsimVectorEnv(lqr_scenario, 0)


def test_reset_mask_restarts_only_those(lqr_scenario: loopsim.Scenario) -> None:
    env = LoopsimVectorEnv(lqr_scenario, 3, plant="analytic", reset_noise=NOISE)
    env.reset(seed=1)
    for _ in range(5):
        x, *_ = env.step(np.zeros((3, 1)))
    mask = np.array([False, True, False])
    y, infos = env.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(y[~mask], x[~mask])
    assert not np.array_equal(y[1], x[1])
    assert infos["t_s"][1] == 0.0 and infos["t_s"][0] > 0.0


def test_make_vec_builds_it(lqr_path: Path) -> None:
    env = gymnasium.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point",
                             scenario=str(lqr_path), plant="analytic")
    assert isinstance(env.unwrapped, LoopsimVectorEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 4)
    env.close()


def test_plants_match_single_plants(lqr_scenario: loopsim.Scenario) -> None:
    """loopsim.Plants is N loopsim.Plant: the same states for the same inputs, on both plants."""
    for kind in PLANTS:
        batch = loopsim.Plants(lqr_scenario, 3, kind=kind)
        singles = [loopsim.Plant(lqr_scenario, kind=kind) for _ in range(3)]
        u = np.array([[5.0], [-20.0], [250.0]])  # the last saturates at 100 N
        xb = batch.step(u, steps=40)
        for i, p in enumerate(singles):
            np.testing.assert_array_equal(xb[i], p.step(u[i], steps=40))
        np.testing.assert_array_equal(batch.applied[:, 0], [5.0, -20.0, 100.0])
