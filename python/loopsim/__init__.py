"""loopsim: URDF robots in rapier3d beside their analytic models, controllers in the loop.

The Python package of the loopsim sandbox (docs/python.md). A scenario file describes the robot,
the plants, the initial state and the loop; :func:`run` runs it with the scenario's own compiled
controller or with a Python one, and returns numpy arrays::

    import loopsim
    s = loopsim.Scenario.load("scenarios/cart_pendulum_lqr.toml", overrides={"initial.theta": 0.2})
    A, B = loopsim.linearize(s)
    K, X, poles = loopsim.lqr(A, B, Q, R)
    r = loopsim.run(s, controller=lambda t, x: -K @ x)
    r["physics"]["theta"], r["difference"]["theta"]
"""

from . import errors
from ._loopsim import (
    Plant,
    Plants,
    Scenario,
    __version__,
    c2d,
    dlqr,
    linearize,
    lqr,
    lqr_lmi,
    lyapunov_lmi,
    run,
    state_feedback_lmi,
)
from .errors import (
    DesignError,
    DivergedError,
    FileError,
    InputError,
    LoopsimError,
    RecordingError,
)

__all__ = [
    "Plant",
    "Plants",
    "Scenario",
    "__version__",
    "c2d",
    "dlqr",
    "errors",
    "linearize",
    "lqr",
    "lqr_lmi",
    "lyapunov_lmi",
    "run",
    "state_feedback_lmi",
    "DesignError",
    "DivergedError",
    "FileError",
    "InputError",
    "LoopsimError",
    "RecordingError",
]
