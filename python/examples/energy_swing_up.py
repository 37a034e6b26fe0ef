"""An energy-based swing-up (Åström–Furuta) of the cart-pendulum, written in Python, caught by
an LQR near upright, on the rapier physics plant and the analytic model.

The pole's energy relative to upright is E = ½ I θ̇² + m g l (cos θ − 1) (0 upright at rest,
−2 m g l hanging). With the cart's acceleration a, dE/dt = −m l cos θ θ̇ a, so the swing
commands a = sat(k E sign(θ̇ cos θ)) (plus a weak PD keeping the cart near 0) and turns it into
a force through the model's equations. Within 0.3 rad of upright an LQR takes over for good.

    python python/examples/energy_swing_up.py
"""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import loopsim

ROOT = Path(__file__).resolve().parents[2]
s = loopsim.Scenario.load(
    str(ROOT / "scenarios" / "cart_pendulum_lqr.toml"),
    overrides={"initial.theta": math.pi, "run.duration_s": 10.0},  # hanging straight down
)


def urdf_parameters(scenario: loopsim.Scenario) -> tuple[float, float, float, float, float]:
    """Cart mass M, pole mass m with its centre of mass l above the hinge, the pole's inertia J
    about its centre of mass, and the cart's viscous friction b, read from the scenario's URDF
    (the file both plants are built from)."""
    urdf = Path(scenario.path).parent / scenario.table["model"]["urdf"]
    robot = ET.parse(urdf).getroot()
    link = {e.get("name"): e.find("inertial") for e in robot.iter("link")}
    joint = {e.get("name"): e for e in robot.iter("joint")}
    mass = lambda name: float(link[name].find("mass").get("value"))  # noqa: E731
    com_z = float(link["pole"].find("origin").get("xyz").split()[2])
    iyy = float(link["pole"].find("inertia").get("iyy"))
    damping = float(joint["cart_slider"].find("dynamics").get("damping"))
    return mass("cart"), mass("pole"), com_z, iyy, damping


M, m, l, J, b = urdf_parameters(s)
g = s.table["world"]["gravity_m_s2"]
I = m * l * l + J  # the pole's inertia about the hinge
A, B = loopsim.linearize(s)  # about upright
K, _, _ = loopsim.lqr(A, B, np.diag([1.0, 1.0, 10.0, 1.0]), np.eye(1))


def wrap(angle: float) -> float:
    """The angle in [−π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


class SwingUp:
    """Energy pumping until |θ| < CATCH, then LQR (latched until the next reset)."""

    A_MAX = 5.0  # m/s², the swing's largest cart acceleration
    K_E = 100.0  # m/s² per J of energy error
    K_X = 9.0  # 1/s², cart centering (a PD at 3 rad/s, critically damped)
    CATCH = 0.3  # rad

    def reset(self) -> None:
        self.caught_at = None

    def update(self, t: float, x: np.ndarray) -> float:
        pos, vel, theta, omega = x
        th = wrap(theta)
        if self.caught_at is None and abs(th) < self.CATCH:
            self.caught_at = t
        if self.caught_at is not None:
            return float(-(K @ np.array([pos, vel, th, omega]))[0])
        energy = 0.5 * I * omega**2 + m * g * l * (math.cos(theta) - 1.0)
        direction = 1.0 if omega * math.cos(theta) >= 0 else -1.0
        acc = self.K_E * energy * direction - self.K_X * pos - 2.0 * math.sqrt(self.K_X) * vel
        acc = max(-self.A_MAX, min(self.A_MAX, acc))
        # The force giving cart acceleration acc (the model's two equations of motion).
        c, sn = math.cos(theta), math.sin(theta)
        theta_dd = (m * g * l * sn - m * l * c * acc) / I
        return (M + m) * acc + m * l * c * theta_dd + b * vel - m * l * omega**2 * sn


for plant in ("physics", "analytic"):
    ctl = SwingUp()
    p = loopsim.run(s, controller=ctl, plants=[plant])[plant]
    th = np.array([wrap(v) for v in p["theta"]])
    caught = "never" if ctl.caught_at is None else f"at t = {ctl.caught_at:.3f} s"
    print(f"{plant:>9}: caught {caught}; at t = {p['t'][-1]:.2f} s theta = {th[-1]:+.2e} rad, "
          f"x = {p['x'][-1]:+.3f} m; max |x| = {np.max(np.abs(p['x'])):.2f} m, "
          f"peak |force| = {np.max(np.abs(p['force'])):.1f} N")
