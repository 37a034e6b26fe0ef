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

from ._loopsim import Plant, Scenario

__all__ = ["LoopsimEnv", "ENV_ID"]

#: The id :func:`gymnasium.make` knows this environment by.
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


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="loopsim.gym:LoopsimEnv")
