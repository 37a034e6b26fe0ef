"""A Gymnasium environment over one plant of a loopsim scenario.

``LoopsimEnv(scenario, plant="physics")`` steps a :class:`loopsim.Plant` (rapier3d physics or
the analytic model) with the agent's action held for one controller period:

* action: the model's inputs, ``Box(-input_limits, input_limits)`` (the URDF effort limits), or
  ``Box(-1, 1)`` scaled to them with ``normalize_action=True``;
* observation: the plant's state, ``Box(-state_bound, state_bound)`` (``[run] state_bound``);
* reward: by default ``−Σᵢ wᵢ (xᵢ / sᵢ)² · period`` with the scales ``sᵢ`` of the scenario's
  ``[expect] final_abs_max`` (what the scenario calls "settled");
* truncation at ``episode_s`` (default the scenario's ``[run] duration_s``), termination when a
  state leaves its bound or is not finite.

The environment is registered as ``"loopsim/Loopsim-v0"``:
``gymnasium.make("loopsim/Loopsim-v0", scenario="scenarios/cart_pendulum_lqr.toml")``.
Needs the ``gym`` extra: ``pip install "./python[gym]"``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from typing import Any, SupportsFloat, Union

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._loopsim import Plant, Plants, Scenario

__all__ = ["LoopsimEnv", "LoopsimVectorEnv", "ENV_ID"]

#: The id :func:`gymnasium.make` knows this environment by (and
#: :func:`gymnasium.make_vec` with ``vectorization_mode="vector_entry_point"`` its vector form).
ENV_ID = "loopsim/Loopsim-v0"

FloatArray = npt.NDArray[np.float64]
#: ``reward(x, u) -> float``: ``x`` the state after the step, ``u`` the applied input (SI units).
RewardFn = Callable[[FloatArray, FloatArray], SupportsFloat]
PerState = Union[float, Mapping[str, float]]


def _per_state(
    value: PerState | None, names: list[str], what: str, default: float
) -> FloatArray:
    """``value`` (a number for every state, or a dict by state name with ``default`` for the
    states it leaves out) as one float per state; a name the model does not have is an error."""
    if value is None:
        return np.full(len(names), default, dtype=np.float64)
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(names))
        if unknown:
            raise ValueError(
                f"{what}: unknown state name(s) {unknown}; the model's states are {names}"
            )
        return np.array([float(value.get(n, default)) for n in names], dtype=np.float64)
    return np.full(len(names), float(value), dtype=np.float64)


class LoopsimEnv(gymnasium.Env[FloatArray, FloatArray]):
    """A Gymnasium ``Env`` over one plant of a loopsim scenario.

    Args:
        scenario: a :class:`loopsim.Scenario` or the path of a scenario file.
        plant: ``"physics"`` (rapier3d) or ``"analytic"`` (the model).
        control_period_s: how long one step holds the action, s; a whole number of physics
            steps. Default: the scenario's controller period.
        episode_s: episode length, s, after which ``truncated`` is true. Default: the
            scenario's ``[run] duration_s``.
        reset_noise: half-width of the uniform noise added to the scenario's initial state at
            each reset, in the states' units: one number for every state or a dict by state
            name (others 0). Drawn from :attr:`np_random`, so ``reset(seed=...)`` is
            reproducible.
        reward_weights: weight per state name in the default reward (states left out weigh 0).
            Default: 1 for every state with a scale in ``[expect] final_abs_max``, 0 for the
            others; every state weighs 1 when the scenario has no such table.
        terminate_abs: bound on ``|x_i|`` per state name; the episode terminates when a state
            exceeds its bound. Every state is also bounded by the scenario's ``state_bound``,
            and a non-finite state terminates too.
        reward: ``reward(x, u) -> float`` replacing the default reward; ``x`` is the state after
            the step, ``u`` the applied input (SI units, saturated).
        normalize_action: ``True`` makes the action space ``Box(-1, 1)``, scaled by the input
            limits (what e.g. stable-baselines3 expects). Default ``False``: the action is the
            input in its own unit.
        render_mode: only ``None`` (no rendering; record runs with ``loopsim.run(record=...)``).

    ``info`` holds ``"t_s"`` (plant time) and ``"applied"`` (the input the plant received).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: Scenario | str | os.PathLike[str],
        plant: str = "physics",
        control_period_s: float | None = None,
        episode_s: float | None = None,
        reset_noise: PerState = 0.0,
        reward_weights: Mapping[str, float] | None = None,
        terminate_abs: Mapping[str, float] | None = None,
        reward: RewardFn | None = None,
        normalize_action: bool = False,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"LoopsimEnv has no render modes; got render_mode={render_mode!r}")
        self.render_mode = None
        if not isinstance(scenario, Scenario):
            scenario = Scenario.load(os.fspath(scenario))
        #: The scenario the environment runs.
        self.scenario: Scenario = scenario
        self._plant = Plant(scenario, kind=plant)
        names = list(scenario.state_names)
        #: The model's state names, in observation order.
        self.state_names: list[str] = names
        #: The model's input names, in action order.
        self.input_names: list[str] = list(scenario.input_names)
        dt = float(self._plant.dt_s)

        period = float(control_period_s if control_period_s is not None
                       else scenario.controller_period_s)
        steps = round(period / dt)
        if steps < 1 or not math.isclose(steps * dt, period, rel_tol=1e-6):
            raise ValueError(
                f"control_period_s = {period} s is not a whole number of physics steps "
                f"(dt_s = {dt} s)"
            )
        #: Physics steps per env step.
        self.steps_per_action: int = steps
        #: Seconds per env step (``steps_per_action · dt_s``).
        self.control_period_s: float = steps * dt
        ep = float(episode_s if episode_s is not None else scenario.duration_s)
        #: Env steps per episode (truncation after that many).
        self.max_steps: int = max(1, round(ep / self.control_period_s))

        limits = np.asarray(scenario.input_limits, dtype=np.float64).reshape(-1)
        self._limits = limits
        self._normalize = bool(normalize_action)
        if self._normalize:
            self.action_space = spaces.Box(-1.0, 1.0, shape=limits.shape, dtype=np.float64)
        else:
            self.action_space = spaces.Box(-limits, limits, dtype=np.float64)
        bound = float(scenario.state_bound)
        self._bound = bound
        self.observation_space = spaces.Box(-bound, bound, shape=(len(names),), dtype=np.float64)

        self._x0 = np.asarray(scenario.x0, dtype=np.float64).reshape(-1)
        self._noise = _per_state(reset_noise, names, "reset_noise", 0.0)
        if np.any(self._noise < 0) or not np.all(np.isfinite(self._noise)):
            raise ValueError(f"reset_noise must be finite and ≥ 0, got {reset_noise!r}")
        self._terminate = np.minimum(
            _per_state(terminate_abs, names, "terminate_abs", math.inf), bound
        )

        self._reward_fn = reward
        scale_table: Mapping[str, Any] = (
            scenario.table.get("expect", {}).get("final_abs_max", {}) or {}
        )
        scales = {n: float(v) for n, v in scale_table.items() if n in names}
        if reward_weights is not None:
            weights = _per_state(dict(reward_weights), names, "reward_weights", 0.0)
        elif scales:
            weights = np.array([1.0 if n in scales else 0.0 for n in names])
        else:
            weights = np.ones(len(names))
        #: Per-state weights ``wᵢ / sᵢ²`` of the default reward.
        self.reward_weights: FloatArray = weights / np.array(
            [scales.get(n, 1.0) ** 2 for n in names]
        )

        self._t_steps = 0

    @property
    def plant(self) -> Plant:
        """The :class:`loopsim.Plant` the environment steps."""
        return self._plant

    def _observe(self, x: FloatArray) -> FloatArray:
        """The state as an observation: a fresh array, non-finite values replaced by the bound
        (NaN by 0), clipped into the observation space."""
        obs = np.nan_to_num(np.asarray(x, dtype=np.float64), nan=0.0,
                            posinf=self._bound, neginf=-self._bound)
        return np.clip(obs, -self._bound, self._bound)

    def _info(self, applied: FloatArray) -> dict[str, Any]:
        return {"t_s": float(self._plant.t_s), "applied": applied.copy()}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[FloatArray, dict[str, Any]]:
        """Start an episode at the scenario's initial state plus uniform noise
        (``reset_noise``), drawn from :attr:`np_random` (seeded by ``seed``).

        ``options`` may hold ``"x0"``: an explicit initial state (no noise added).
        """
        super().reset(seed=seed)
        noise = self.np_random.uniform(-self._noise, self._noise)
        if options and "x0" in options:
            x0 = np.asarray(options["x0"], dtype=np.float64).reshape(-1)
        else:
            x0 = self._x0 + noise
        x = self._plant.reset(x0)
        self._t_steps = 0
        return self._observe(x), self._info(np.zeros_like(self._limits))

    def step(
        self, action: FloatArray
    ) -> tuple[FloatArray, float, bool, bool, dict[str, Any]]:
        """Hold ``action`` for one control period; returns
        ``(observation, reward, terminated, truncated, info)``."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        u = a * self._limits if self._normalize else a
        u = np.clip(u, -self._limits, self._limits)
        x = np.asarray(self._plant.step(u, steps=self.steps_per_action), dtype=np.float64)
        self._t_steps += 1
        obs = self._observe(x)
        finite = bool(np.all(np.isfinite(x)))
        terminated = (not finite) or bool(np.any(np.abs(x) > self._terminate))
        truncated = (not terminated) and self._t_steps >= self.max_steps
        if self._reward_fn is not None:
            r = float(self._reward_fn(obs.copy(), u.copy()))
        else:
            r = -float(np.dot(self.reward_weights, obs * obs)) * self.control_period_s
        return obs, r, terminated, truncated, self._info(u)

    def render(self) -> None:
        """No rendering (``render_mode`` is always ``None``)."""
        return None


class LoopsimVectorEnv(VectorEnv[FloatArray, FloatArray, FloatArray]):
    """``num_envs`` copies of :class:`LoopsimEnv` stepped together in Rust: one call per batch
    step runs every plant (``loopsim.Plants``) on all cores without the GIL, with the actions
    and observations as ``num_envs × …`` arrays.

    Takes :class:`LoopsimEnv`'s arguments (``reward`` is then called once per sub-environment).
    It gives the numbers ``num_envs`` single environments give with the same seeds (gymnasium's
    convention: ``reset(seed=s)`` seeds sub-environment ``i`` with ``s + i``): the same
    observations, terminations and truncations bit for bit, the default reward to rounding (one
    matrix product instead of a dot product per row). Autoreset follows
    ``AutoresetMode.NEXT_STEP``, as gymnasium's own vector environments: the step after a
    sub-environment ends returns its reset observation, reward 0, and ignores its action.

    ``infos`` holds ``"t_s"`` (each plant's time) and ``"applied"`` (the inputs applied).
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        scenario: Scenario | str | os.PathLike[str],
        num_envs: int,
        plant: str = "physics",
        **kwargs: Any,
    ) -> None:
        num_envs = int(num_envs)
        if num_envs < 1:
            raise ValueError(f"num_envs must be ≥ 1, got {num_envs}")
        #: One environment of the batch: its spaces, bounds, weights and noise are the batch's.
        self.template = LoopsimEnv(scenario, plant=plant, **kwargs)
        t = self.template
        self.num_envs = num_envs
        self.render_mode = None
        self.single_observation_space = t.observation_space
        self.single_action_space = t.action_space
        self.observation_space = batch_space(t.observation_space, num_envs)
        self.action_space = batch_space(t.action_space, num_envs)
        self._plants = Plants(t.scenario, num_envs, kind=plant)
        self._rngs: list[np.random.Generator] = [
            gymnasium.utils.seeding.np_random()[0] for _ in range(num_envs)
        ]
        self._t_steps = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=np.bool_)

    @property
    def plants(self) -> Plants:
        """The :class:`loopsim.Plants` the environment steps."""
        return self._plants

    def _infos(self, applied: FloatArray) -> dict[str, Any]:
        # As the single environment's plant counts its time: physics steps × dt.
        t_s = (self._t_steps * self.template.steps_per_action) * self._plants.dt_s
        return {"t_s": t_s.astype(np.float64), "applied": applied.copy()}

    def _initial(self, k: int) -> FloatArray:
        t = self.template
        return t._x0 + self._rngs[k].uniform(-t._noise, t._noise)

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[FloatArray, dict[str, Any]]:
        """Start every sub-environment's episode (``options["reset_mask"]``: only those where
        it is true). ``seed``: an int seeds sub-environment ``i`` with ``seed + i``; a list
        gives each its own. ``options["x0"]``: one initial state per sub-environment (no noise)."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed has {len(seeds)} entries; there are {n} sub-environments")
        for k, s in enumerate(seeds):
            if s is not None:
                self._rngs[k] = gymnasium.utils.seeding.np_random(s)[0]
        mask = np.ones(n, dtype=np.bool_)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=np.bool_).reshape(n)
        # Each reset sub-environment draws its noise, even under an explicit x0 (as the single
        # environment does); the others keep their generators' states.
        x0 = np.stack([self._initial(k) if mask[k] else self.template._x0 for k in range(n)])
        if options and "x0" in options:
            x0 = np.asarray(options["x0"], dtype=np.float64).reshape(n, -1)
        x = self._plants.reset(x0, mask=[bool(m) for m in mask])
        self._t_steps[mask] = 0
        self._autoreset[mask] = False
        obs = self.template._observe(x)
        return obs, self._infos(np.zeros((n, len(self.template._limits))))

    def step(
        self, actions: FloatArray
    ) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, Any]]:
        """Hold each row of ``actions`` for one control period; returns
        ``(observations, rewards, terminations, truncations, infos)``, each with one row or entry
        per sub-environment."""
        t = self.template
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        u = a * t._limits if t._normalize else a
        u = np.clip(u, -t._limits, t._limits)
        x = np.asarray(self._plants.step(u, steps=t.steps_per_action), dtype=np.float64)
        self._t_steps += 1
        obs = t._observe(x)
        finite = np.all(np.isfinite(x), axis=1)
        terminated = (~finite) | np.any(np.abs(x) > t._terminate, axis=1)
        truncated = (~terminated) & (self._t_steps >= t.max_steps)
        if t._reward_fn is not None:
            rewards = np.array(
                [float(t._reward_fn(obs[k].copy(), u[k].copy())) for k in range(self.num_envs)]
            )
        else:
            rewards = -((obs * obs) @ t.reward_weights) * t.control_period_s
        # NEXT_STEP autoreset: the sub-environments that ended at the last step start again now.
        again = self._autoreset
        if np.any(again):
            x0 = np.stack([self._initial(k) if again[k] else t._x0 for k in range(self.num_envs)])
            xr = self._plants.reset(x0, mask=[bool(m) for m in again])
            obs[again] = t._observe(xr[again])
            rewards[again] = 0.0
            terminated[again] = False
            truncated[again] = False
            self._t_steps[again] = 0
        self._autoreset = terminated | truncated
        return obs, rewards, terminated, truncated, self._infos(u)

    def render(self) -> None:
        """No rendering (``render_mode`` is always ``None``)."""
        return None


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="loopsim.gym:LoopsimEnv",
        vector_entry_point="loopsim.gym:LoopsimVectorEnv",
    )
