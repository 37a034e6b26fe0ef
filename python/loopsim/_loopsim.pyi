"""Type stubs of ``loopsim._loopsim``, the compiled module (Rust, PyO3) that ``import loopsim``
re-exports.

Arrays are numpy ``float64`` (1-D for vectors, 2-D for matrices); times are in seconds and every
quantity is in SI units. The user page is ``docs/python.md``.
"""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, Protocol, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

_FloatArray = npt.NDArray[np.float64]
_ComplexArray = npt.NDArray[np.complex128]
_ArrayLike = npt.ArrayLike
_StrPath = Union[str, "PathLike[str]"]

#: A value an override may set: a number, a bool, a string or a (nested) list of those.
_OverrideValue = Union[float, int, bool, str, Sequence[Any]]
#: _Overrides by dotted path, the same paths as sweeps (``docs/sweeps.md``): ``"initial.theta"``,
#: ``"controller.q_diag"``, ``"urdf.link.pole.mass"``, ...
_Overrides = Mapping[str, _OverrideValue]

#: ``"physics"`` (rapier3d) or ``"analytic"`` (the model); any other name raises InputError.
_PlantKind = str

__version__: str
__all__ = [
    "Plant",
    "Scenario",
    "c2d",
    "dlqr",
    "linearize",
    "lqr",
    "lqr_lmi",
    "lyapunov_lmi",
    "run",
    "state_feedback_lmi",
    "__version__",
]

# The exceptions (LoopsimError, InputError, FileError, DesignError, RecordingError,
# DivergedError) are Python classes in ``loopsim/errors.py``, typed there; the functions below
# raise them.

# --------------------------------------------------------------------------------------------
# Scenario
# --------------------------------------------------------------------------------------------

@final
class Scenario:
    """A scenario file (TOML) with its overrides applied.

    Build one with :meth:`load` or :meth:`from_toml`; derive variants with
    :meth:`with_overrides`. A scenario is immutable.
    """

    @staticmethod
    def load(path: _StrPath, overrides: _Overrides | None = None) -> Scenario:
        """Read the scenario file at ``path`` and apply ``overrides`` (dotted path → value).

        Relative paths inside the file (the URDF) are resolved from the file's directory.

        Raises:
            InputError: the file does not parse, has unknown keys or bad values (located at
                ``path:line:column``), or an override names no scenario value.
            FileError: the file cannot be read (an ``OSError`` too).
        """

    @staticmethod
    def from_toml(
        text: str, path: _StrPath = ..., overrides: _Overrides | None = None
    ) -> Scenario:
        """Parse a scenario from TOML ``text``.

        ``path`` (default ``"scenario.toml"`` in the current directory) names the text in error
        messages and is the base of its relative paths (the URDF is looked up from ``path``'s
        directory).

        Raises:
            InputError: bad TOML, unknown keys, bad values or bad overrides.
        """

    def with_overrides(self, overrides: _Overrides) -> Scenario:
        """A new scenario: this one with ``overrides`` (dotted path → value) applied on top."""

    def validate(self) -> None:
        """Build the robot, the model and the controller's design, as ``loopsim validate`` does.

        Raises:
            InputError: a bad URDF or an impossible parameter, with the located message.
            DesignError: the controller cannot be designed (e.g. no stabilising LQR).
        """

    @property
    def name(self) -> str:
        """The scenario's ``name``."""
    @property
    def path(self) -> str:
        """The file the scenario was read from (or the ``path`` given to :meth:`from_toml`)."""
    @property
    def source(self) -> str:
        """The TOML text, overrides applied."""
    @property
    def table(self) -> dict[str, Any]:
        """The scenario as nested dicts and lists (the parsed TOML), e.g.
        ``s.table["expect"]["final_abs_max"]``."""
    @property
    def plants(self) -> list[str]:
        """The plants ``[run] plants`` names, e.g. ``["physics", "analytic"]``."""
    @property
    def dt_s(self) -> float:
        """The physics step, s (``[physics] dt_s``)."""
    @property
    def duration_s(self) -> float:
        """The run's duration, s (``[run] duration_s``)."""
    @property
    def controller_period_s(self) -> float:
        """The scenario controller's sampling period, s."""
    @property
    def state_bound(self) -> float:
        """The divergence bound on every ``|state|`` (``[run] state_bound``)."""
    @property
    def state_names(self) -> list[str]:
        """The model's state names in order, e.g. ``["x", "x_dot", "theta", "theta_dot"]``."""
    @property
    def state_units(self) -> list[str]:
        """The unit of each state, e.g. ``["m", "m/s", "rad", "rad/s"]``."""
    @property
    def input_names(self) -> list[str]:
        """The model's input names in order, e.g. ``["force"]``."""
    @property
    def input_limits(self) -> _FloatArray:
        """The inputs' bounds (the URDF's effort limits), one per input: ``|u_i| <= limit_i``."""
    @property
    def x0(self) -> _FloatArray:
        """The initial state (``[initial]``, overrides applied)."""

# --------------------------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------------------------

class _StatefulController(Protocol):
    """A controller object: ``update(t, x)`` returns the input; ``reset()`` (optional) is called
    before each plant's run; ``period_s`` (optional attribute) sets its sampling period."""

    def update(self, t: float, x: _FloatArray) -> float | Sequence[float] | _FloatArray: ...

#: ``u = f(t, x)``: ``t`` in s, ``x`` a fresh 1-D float64 array of the (sensed) state; ``u`` a
#: float (one input), a sequence or a 1-D array with one value per input.
_ControllerFn = Callable[[float, _FloatArray], Union[float, Sequence[float], _FloatArray]]

class _Diverged(TypedDict):
    """Why and when a plant's run stopped early."""

    time_s: float
    step: int
    reason: str

def run(
    scenario: Scenario,
    controller: _ControllerFn | _StatefulController | None = None,
    plants: Sequence[_PlantKind] | None = None,
    record: _StrPath | None = None,
    period_s: float | None = None,
) -> dict[str, Any]:
    """Run ``scenario`` on its plants and return the trajectories as numpy arrays.

    Args:
        scenario: the scenario to run.
        controller: ``None`` runs the scenario's own ``[controller]`` (compiled Rust). Otherwise a
            callable ``u = f(t, x)`` or an object with ``update(t, x)`` (and optional
            ``reset()``, called before each plant's run, and optional attribute ``period_s``),
            sampled every period with zero-order hold; the scenario's sensors, delays and noise
            stay in the loop. The GIL is held only during controller calls.
        plants: overrides ``[run] plants``, e.g. ``["analytic"]``. Plants run one after another
            (physics, then analytic).
        record: a path to write a rerun recording (``.rrd``) to, or ``None``.
        period_s: the Python controller's period, s; default the controller's ``period_s``
            attribute, else the scenario's controller period.

    Returns:
        A dict with

        * ``"physics"`` / ``"analytic"`` (the plants that ran): a dict of ``"t"`` (samples,),
          one array per state name and per input name (applied input, after saturation),
          ``"command.<input>"`` (before saturation), ``"signal.<name>"``, ``"sensor.<name>"``,
          ``"plant.<name>"``, ``"X"`` (samples × states), ``"U"`` (samples × inputs) and
          ``"diverged"`` (``None`` or a :class:`_Diverged` dict);
        * ``"difference"`` (when both plants ran): ``"t"`` and per state physics − analytic;
        * ``"report"``: the dict ``loopsim run --format json`` prints;
        * ``"controller"``: the controller's description.

    Raises:
        InputError: bad arguments, or a controller returning the wrong number of inputs.
        DesignError: the scenario's controller cannot be designed.
        RecordingError: the recording cannot be written.
        Exception: whatever the Python controller raised, re-raised as is.
    """

# --------------------------------------------------------------------------------------------
# Plant
# --------------------------------------------------------------------------------------------

@final
class Plant:
    """One plant of a scenario stepped by hand (what ``loopsim.gym`` is built on).

    The plant alone: no sensors, delays, noise or disturbance. Inputs are saturated at the
    URDF's effort limits.
    """

    def __new__(cls, scenario: Scenario, kind: _PlantKind = "physics") -> Plant:
        """Build the ``kind`` plant (``"physics"``: rapier3d; ``"analytic"``: the model) of
        ``scenario`` at its initial state.

        Raises:
            InputError: an unknown ``kind`` or a scenario that cannot be built.
        """

    def reset(self, x0: _ArrayLike | None = None) -> _FloatArray:
        """Rebuild the plant at state ``x0`` (default the scenario's ``x0``), time back to 0;
        returns the state."""

    def step(self, u: float | _ArrayLike, steps: int = 1) -> _FloatArray:
        """Hold input ``u`` (saturated at the effort limits) for ``steps`` physics steps of
        :attr:`dt_s`; returns the state after.

        Raises:
            InputError: ``u`` has the wrong length or is not finite.
        """

    @property
    def state(self) -> _FloatArray:
        """The current state."""
    @property
    def t_s(self) -> float:
        """Time since the last reset, s."""
    @property
    def dt_s(self) -> float:
        """The physics step, s."""
    @property
    def kind(self) -> str:
        """``"physics"`` or ``"analytic"``."""
    @property
    def state_names(self) -> list[str]:
        """The model's state names in order."""
    @property
    def input_names(self) -> list[str]:
        """The model's input names in order."""
    @property
    def input_limits(self) -> _FloatArray:
        """The inputs' bounds (URDF effort limits)."""
    @property
    def applied(self) -> _FloatArray:
        """The last applied input (after saturation)."""

@final
class Plants:
    """``num`` plants of one scenario stepped together (what ``loopsim.gym.LoopsimVectorEnv`` is
    built on): one :meth:`step` steps every plant on all cores, without the GIL.

    Each plant is exactly a :class:`Plant` of the scenario: the same numbers for the same inputs.
    """

    def __new__(cls, scenario: Scenario, num: int, kind: _PlantKind = "physics") -> Plants:
        """Build ``num`` copies of the ``kind`` plant of ``scenario`` at its initial state.

        Raises:
            InputError: ``num`` = 0, an unknown ``kind`` or a scenario that cannot be built.
        """

    def reset(self, x0: _ArrayLike, mask: list[bool] | None = None) -> _FloatArray:
        """Rebuild the plants where ``mask`` is true (all without it) at the rows of ``x0``
        (``num × states``); returns every plant's state (``num × states``).

        Raises:
            InputError: ``x0`` or ``mask`` of the wrong size.
        """

    def step(self, u: _ArrayLike, steps: int = 1) -> _FloatArray:
        """Hold each plant's row of ``u`` (``num × inputs``, saturated at the effort limits) for
        ``steps`` physics steps; returns the states after them (``num × states``).

        Raises:
            InputError: ``u`` of the wrong size.
        """

    @property
    def states(self) -> _FloatArray:
        """Every plant's state, ``num × states``."""
    @property
    def applied(self) -> _FloatArray:
        """The inputs the last step applied (after saturation), ``num × inputs``."""
    @property
    def num(self) -> int:
        """The number of plants."""
    @property
    def dt_s(self) -> float:
        """The physics step, s."""
    @property
    def kind(self) -> str:
        """``"physics"`` or ``"analytic"``."""

# --------------------------------------------------------------------------------------------
# Linearisation and synthesis
# --------------------------------------------------------------------------------------------

def linearize(
    scenario: Scenario, x0: _ArrayLike | None = None, u0: _ArrayLike | None = None
) -> tuple[_FloatArray, _FloatArray]:
    """The model's linearisation ``(A, B)`` about ``(x0, u0)`` (default zeros):
    ``dx/dt ≈ A (x − x0) + B (u − u0)``, with the model's exact Jacobians where it has them,
    else central differences."""

def lqr(
    a: _ArrayLike, b: _ArrayLike, q: _ArrayLike, r: _ArrayLike
) -> tuple[_FloatArray, _FloatArray, _ComplexArray]:
    """Continuous LQR (CARE): returns ``(K, X, poles)`` with ``u = −K x``, ``X`` the Riccati
    solution and ``poles`` the eigenvalues of ``A − B K``.

    Raises:
        DesignError: no stabilising solution.
    """

def dlqr(
    a: _ArrayLike, b: _ArrayLike, q: _ArrayLike, r: _ArrayLike
) -> tuple[_FloatArray, _FloatArray, _ComplexArray]:
    """Discrete LQR (DARE): returns ``(K, X, poles)`` with ``u[k] = −K x[k]``, ``poles`` the
    eigenvalues of ``Ad − Bd K``.

    Raises:
        DesignError: no stabilising solution.
    """

def c2d(a: _ArrayLike, b: _ArrayLike, period_s: float) -> tuple[_FloatArray, _FloatArray]:
    """Exact zero-order-hold discretisation: ``(Ad, Bd)`` over ``period_s``."""

def lqr_lmi(a: _ArrayLike, b: _ArrayLike, q: _ArrayLike, r: _ArrayLike) -> _FloatArray:
    """The LQR gain ``K`` (``u = −K x``) by the LMI route (a semidefinite program).

    Raises:
        DesignError: the LMI is infeasible or the solver failed.
    """

def lyapunov_lmi(a: _ArrayLike, discrete: bool = False) -> _FloatArray:
    """A Lyapunov certificate ``P ≻ I`` of ``A``: ``AᵀP + PA ≺ 0`` (continuous) or
    ``AᵀPA − P ≺ 0`` (``discrete=True``).

    Raises:
        DesignError: no certificate (``A`` is not stable).
    """

class _StateFeedbackDesign(TypedDict):
    """The result of :func:`state_feedback_lmi`."""

    K: _FloatArray
    """The gain, ``u = −K x``."""
    P: _FloatArray
    """The Lyapunov matrix of the closed loop."""
    gamma: float | None
    """The H∞ bound the LMI certifies (``hinf=True``), else ``None``."""
    gamma_achieved: float | None
    """The closed loop's H∞ norm measured after the design, else ``None``."""
    status: str
    """The solver's status."""

def state_feedback_lmi(
    a: _ArrayLike,
    b: _ArrayLike,
    discrete: bool = False,
    decay_rate: float | None = None,
    disk: tuple[float, float] | None = None,
    sector_deg: float | None = None,
    b1: _ArrayLike | None = None,
    c1: _ArrayLike | None = None,
    d11: _ArrayLike | None = None,
    d12: _ArrayLike | None = None,
    hinf: bool = False,
    vertices: list[tuple[_ArrayLike, _ArrayLike]] | None = None,
) -> _StateFeedbackDesign:
    """A state-feedback gain by LMIs, with pole-region and performance constraints.

    Args:
        a, b: the plant ``A``, ``B`` (the first vertex when ``vertices`` is given).
        discrete: a discrete-time plant (Schur rather than Hurwitz stability).
        decay_rate: closed-loop poles left of ``−decay_rate`` (continuous).
        disk: ``(center, radius)``: poles inside that disk.
        sector_deg: poles inside the sector of half-angle ``sector_deg`` about the negative
            real axis (damping).
        b1, c1, d11, d12: the performance channel ``z = C₁x + D₁₁w + D₁₂u`` with ``w`` entering
            through ``B₁``, for ``hinf=True``.
        hinf: minimise the H∞ norm from ``w`` to ``z``.
        vertices: further ``(A, B)`` vertices for one robust common gain.

    Raises:
        DesignError: the LMIs are infeasible.
    """
