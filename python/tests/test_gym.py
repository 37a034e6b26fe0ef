"""loopsim.gym: the Gymnasium environment over one plant of a scenario."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import loopsim
from loopsim.gym import ENV_ID, LoopsimEnv

PLANTS = ("physics", "analytic")


@pytest.mark.parametrize("plant", PLANTS)
def test_check_env_passes_without_warnings(lqr_scenario: loopsim.Scenario, plant: str) -> None:
    env = LoopsimEnv(lqr_scenario, plant=plant, normalize_action=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # skip_render_check: the env has no render modes, and an env built directly (not by
        # gymnasium.make) has no spec to build the others from (test below covers that path).
        check_env(env, skip_render_check=True)


@pytest.mark.parametrize("plant", PLANTS)
def test_check_env_physical_action_units(lqr_scenario: loopsim.Scenario, plant: str) -> None:
    """The default action space is the force in N, Box(−100, 100): check_env passes; its one
    warning is the advice to normalise the action space (what normalize_action=True does)."""
    env = LoopsimEnv(lqr_scenario, plant=plant)
    assert env.action_space.low[0] == -100.0 and env.action_space.high[0] == 100.0
    assert env.observation_space.shape == (4,)
    assert env.observation_space.high[0] == lqr_scenario.state_bound
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    messages = [str(w.message) for w in caught]
    assert all("normalized" in m for m in messages), messages
    assert len(messages) == 1


def test_check_env_through_gymnasium_make(lqr_path: Path) -> None:
    env = gymnasium.make(ENV_ID, scenario=str(lqr_path), plant="analytic", normalize_action=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("plant", PLANTS)
def test_same_seed_same_episode(lqr_scenario: loopsim.Scenario, plant: str) -> None:
    def episode(seed: int) -> tuple[np.ndarray, np.ndarray]:
        env = LoopsimEnv(lqr_scenario, plant=plant, episode_s=0.2,
                         reset_noise={"theta": 0.05, "x": 0.1})
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        observations, rewards = [obs], []
        while True:
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            observations.append(obs)
            rewards.append(r)
            if term or trunc:
                break
        return np.array(observations), np.array(rewards)

    o1, r1 = episode(7)
    o2, r2 = episode(7)
    o3, _ = episode(8)
    # Bit for bit: the same seed draws the same initial state and actions, and the plants are
    # deterministic.
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert len(r1) == 200  # 0.2 s of 1 ms steps
    # Another seed starts elsewhere: θ0 = 0.3 + U(−0.05, 0.05), x0 = U(−0.1, 0.1).
    assert o1[0, 2] != o3[0, 2] and abs(o1[0, 2] - 0.3) <= 0.05 and abs(o1[0, 0]) <= 0.1


@pytest.mark.parametrize("plant", PLANTS)
def test_lqr_policy_survives_to_truncation(lqr_scenario: loopsim.Scenario, plant: str) -> None:
    A, B = loopsim.linearize(lqr_scenario)
    K, _, _ = loopsim.lqr(A, B, np.diag([1.0, 1.0, 10.0, 1.0]), np.eye(1))
    # Terminate when the pole falls past 0.5 rad (it starts at 0.3).
    env = LoopsimEnv(lqr_scenario, plant=plant, terminate_abs={"theta": 0.5})
    obs, _ = env.reset(seed=0)
    total, n = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(-K @ obs)
        total += r
        n += 1
        if term or trunc:
            break
    assert trunc and not term
    assert n == 5000  # the scenario's 5 s at its 1 ms controller period
    assert abs(obs[2]) < 1e-3  # balanced: the scenario's final_abs_max on θ
    # Default reward: −(θ / 1e-3)² · 1 ms summed (θ is the only state in [expect]
    # final_abs_max). Measured −10478.6 (physics) and −10478.7 (analytic): most of it is the
    # first second, the fall from θ = 0.3 rad ((0.3 / 1e-3)² · 1 ms = 90 per step at the start).
    assert -11_000 < total < -10_000
    assert env.reward_weights[2] == pytest.approx(1e6)
    assert np.all(env.reward_weights[[0, 1, 3]] == 0)
    # A passive policy on the same env falls over and terminates.
    env.reset(seed=0)
    for _ in range(5000):
        _, _, term, trunc, _ = env.step(np.zeros(1))
        if term or trunc:
            break
    assert term and not trunc


def test_reward_options(lqr_scenario: loopsim.Scenario) -> None:
    env = LoopsimEnv(lqr_scenario, plant="analytic", reward_weights={"x": 2.0, "theta": 1.0})
    obs, _ = env.reset(seed=0)
    obs, r, *_ = env.step(np.zeros(1))
    # Weights over the scales of [expect] final_abs_max (θ: 1e-3 rad; x has none: scale 1).
    assert r == pytest.approx(-(2.0 * obs[0] ** 2 + obs[2] ** 2 / 1e-6) * 1e-3, rel=1e-12)
    env2 = LoopsimEnv(lqr_scenario, plant="analytic",
                      reward=lambda x, u: -abs(x[2]) - 0.01 * abs(u[0]))
    env2.reset(seed=0)
    obs, r, *_ = env2.step(np.array([5.0]))
    assert r == pytest.approx(-abs(obs[2]) - 0.05, rel=1e-12)
    with pytest.raises(ValueError, match="theta_dot"):
        LoopsimEnv(lqr_scenario, plant="analytic", terminate_abs={"thetaa": 1.0})


@pytest.mark.parametrize("plant", PLANTS)
def test_control_period_holds_action(lqr_scenario: loopsim.Scenario, plant: str) -> None:
    env = LoopsimEnv(lqr_scenario, plant=plant, control_period_s=0.01, episode_s=1.0)
    assert env.steps_per_action == 10 and env.max_steps == 100
    env.reset(seed=0)
    obs, _, _, _, info = env.step(np.array([20.0]))
    assert info["t_s"] == pytest.approx(0.01, abs=1e-12)
    # The action is held over all ten physics steps: the same as ten steps of an env that acts
    # every physics step with the same action (the same plant, so the same bits), and not as
    # one step of it followed by nine of nothing.
    fine = LoopsimEnv(lqr_scenario, plant=plant, episode_s=1.0)
    fine.reset(seed=0)
    for _ in range(10):
        held, *_ = fine.step(np.array([20.0]))
    np.testing.assert_array_equal(obs, held)
    once = LoopsimEnv(lqr_scenario, plant=plant, episode_s=1.0)
    once.reset(seed=0)
    once.step(np.array([20.0]))
    for _ in range(9):
        short, *_ = once.step(np.array([0.0]))
    # 20 N on 1.43 kg for 9 ms more moves the cart's velocity by about 0.1 m/s.
    assert abs(obs[1] - short[1]) > 0.05
    with pytest.raises(ValueError, match="whole number"):
        LoopsimEnv(lqr_scenario, plant="analytic", control_period_s=0.0015)


@pytest.mark.parametrize("plant", PLANTS)
def test_state_bound_terminates_and_clips(lqr_path: Path, plant: str) -> None:
    """Leaving [run] state_bound terminates; the observation is clipped into the space."""
    s = loopsim.Scenario.load(str(lqr_path), overrides={"run.state_bound": 1.0})
    env = LoopsimEnv(s, plant=plant)
    env.reset(seed=0)
    for n in range(1, 100):
        obs, _, term, trunc, _ = env.step(np.array([100.0]))
        if term or trunc:
            break
    # Full force throws the pole back: θ̇ passes −1 rad/s at the 6th step on both plants
    # (measured −1.184 rad/s analytic, −1.183 physics), while ẋ is 0.42 m/s and θ 0.296 rad.
    assert term and not trunc and n == 6
    assert obs in env.observation_space
    assert obs[3] == -1.0
