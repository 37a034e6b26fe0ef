"""The MuJoCo side of the peer benchmark: the cart-pole loaded from loopsim's URDF, checked
against that URDF, and run in the same closed loop as loopsim (controller every control period,
output held in between), timed in a Python loop of `mj_step` and in C through `mujoco.rollout`.
"""

import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from mujoco import rollout

INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
}

# loopsim's cart-pendulum state, each as (joint, qpos or qvel).
STATE_MAP = {
    "x": ("cart_slider", "qpos"),
    "x_dot": ("cart_slider", "qvel"),
    "theta": ("pole_hinge", "qpos"),
    "theta_dot": ("pole_hinge", "qvel"),
}
ACTUATED_JOINT = "cart_slider"

# Relative tolerance of the model check: MuJoCo stores inertias as principal moments and a
# frame (an eigen-decomposition), which rebuilds the URDF tensor to ~1e-16 relative.
CHECK_RTOL = 1e-9


class ModelMismatch(Exception):
    """The compiled MuJoCo model differs from the URDF."""


def build_model(urdf_path, gravity_m_s2, integrator, dt_s):
    """The URDF as MuJoCo's own URDF importer reads it, with the step, integrator and gravity
    set and a force actuator (gear 1, clamped to the URDF's effort limit) on the cart slider."""
    spec = mujoco.MjSpec.from_file(str(urdf_path))
    spec.option.timestep = dt_s
    spec.option.integrator = INTEGRATORS[integrator]
    spec.option.gravity = [0.0, 0.0, -gravity_m_s2]
    effort = urdf_joints(urdf_path)[ACTUATED_JOINT]["effort"]
    act = spec.add_actuator()
    act.name = "force"
    act.target = ACTUATED_JOINT
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_motor()
    act.gear[0] = 1.0
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = [-effort, effort]
    return spec.compile()


def rpy_matrix(rpy):
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _origin(elem):
    o = elem.find("origin") if elem is not None else None
    get = (lambda k: o.get(k, "0 0 0")) if o is not None else (lambda k: "0 0 0")
    return np.array(get("xyz").split(), float), rpy_matrix(np.array(get("rpy").split(), float))


def urdf_links(path):
    """Per link with an <inertial>: mass, centre of mass and inertia tensor in the link frame."""
    links = {}
    for link in ET.parse(path).getroot().findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        xyz, rot = _origin(inertial)
        i = inertial.find("inertia").attrib
        tensor = np.array(
            [
                [float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                [float(i["ixz"]), float(i["iyz"]), float(i["izz"])],
            ]
        )
        links[link.get("name")] = {
            "mass": float(inertial.find("mass").get("value")),
            "com": xyz,
            "inertia": rot @ tensor @ rot.T,
        }
    return links


def urdf_joints(path):
    """Per joint: type, parent, child, origin, axis, damping, friction and effort limit."""
    joints = {}
    for j in ET.parse(path).getroot().findall("joint"):
        xyz, rot = _origin(j)
        axis = j.find("axis")
        dyn = j.find("dynamics")
        limit = j.find("limit")
        joints[j.get("name")] = {
            "type": j.get("type"),
            "parent": j.find("parent").get("link"),
            "child": j.find("child").get("link"),
            "xyz": xyz,
            "rot": rot,
            "axis": np.array((axis.get("xyz") if axis is not None else "1 0 0").split(), float),
            "damping": float(dyn.get("damping", 0)) if dyn is not None else 0.0,
            "friction": float(dyn.get("friction", 0)) if dyn is not None else 0.0,
            "effort": float(limit.get("effort")) if limit is not None else np.inf,
        }
    return joints


def _close(what, got, want, problems):
    got, want = np.asarray(got, float), np.asarray(want, float)
    # Relative to the largest entry (an inertia tensor's off-diagonal zeros are held to its
    # diagonal's scale); an all-zero quantity must be zero to 1e-15.
    scale = max(float(np.max(np.abs(want), initial=0.0)), 1e-15 / CHECK_RTOL)
    if got.shape != want.shape or np.max(np.abs(got - want), initial=0.0) > CHECK_RTOL * scale:
        problems.append(f"{what}: MuJoCo has {got.tolist()}, the URDF says {want.tolist()}")


def model_problems(m, urdf_path, gravity_m_s2, fused_root=None):
    """What differs between the compiled model and the URDF: every massive link's mass, centre
    of mass and inertia tensor, every moving joint's parent, child, origin, axis, type, damping,
    friction and armature, and gravity. `fused_root`: a URDF root link MuJoCo merged into its
    world body (a fixed base without geoms), whose joints' parent is then `world`."""
    problems = []
    name = lambda obj, i: mujoco.mj_id2name(m, obj, i)  # noqa: E731
    body = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
    for link, want in urdf_links(urdf_path).items():
        b = body(link)
        if b < 0:
            problems.append(f"link {link}: no MuJoCo body of that name")
            continue
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[b])
        rot = rot.reshape(3, 3)
        _close(f"{link} mass (kg)", m.body_mass[b], want["mass"], problems)
        _close(f"{link} centre of mass (m)", m.body_ipos[b], want["com"], problems)
        tensor = rot @ np.diag(m.body_inertia[b]) @ rot.T
        _close(f"{link} inertia tensor (kg m^2)", tensor, want["inertia"], problems)
    kinds = {"prismatic": mujoco.mjtJoint.mjJNT_SLIDE, "revolute": mujoco.mjtJoint.mjJNT_HINGE,
             "continuous": mujoco.mjtJoint.mjJNT_HINGE}
    for joint, want in urdf_joints(urdf_path).items():
        if want["type"] == "fixed":
            continue
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if j < 0:
            problems.append(f"joint {joint}: no MuJoCo joint of that name")
            continue
        b, dof = m.jnt_bodyid[j], m.jnt_dofadr[j]
        parent = name(mujoco.mjtObj.mjOBJ_BODY, m.body_parentid[b])
        want_parent = "world" if want["parent"] == fused_root else want["parent"]
        if name(mujoco.mjtObj.mjOBJ_BODY, b) != want["child"] or parent != want_parent:
            problems.append(f"joint {joint}: MuJoCo moves {name(mujoco.mjtObj.mjOBJ_BODY, b)} "
                            f"on {parent}, the URDF {want['child']} on {want['parent']}")
        if m.jnt_type[j] != kinds.get(want["type"]):
            problems.append(f"joint {joint}: MuJoCo type {m.jnt_type[j]}, URDF {want['type']}")
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.body_quat[b])
        _close(f"{joint} origin xyz (m)", m.body_pos[b], want["xyz"], problems)
        _close(f"{joint} origin rotation", rot.reshape(3, 3), want["rot"], problems)
        _close(f"{joint} axis", m.jnt_axis[j], want["axis"], problems)
        _close(f"{joint} position in the child frame (m)", m.jnt_pos[j], np.zeros(3), problems)
        _close(f"{joint} damping", m.dof_damping[dof], want["damping"], problems)
        _close(f"{joint} friction", m.dof_frictionloss[dof], want["friction"], problems)
        _close(f"{joint} armature", m.dof_armature[dof], 0.0, problems)
    _close("gravity (m/s^2)", m.opt.gravity, [0.0, 0.0, -gravity_m_s2], problems)
    return problems


def check_model(m, urdf_path, gravity_m_s2):
    """[`model_problems`] and the actuator's unit gain; raises ModelMismatch listing every
    difference."""
    problems = model_problems(m, urdf_path, gravity_m_s2)
    _close("actuator gain", m.actuator_gainprm[0, 0], 1.0, problems)
    if problems:
        raise ModelMismatch("\n  ".join(["MuJoCo's model is not the URDF's:"] + problems))


def _state_index(m):
    """Where each loopsim state lives in MuJoCo: (array name, index) by state name."""
    out = {}
    for state, (joint, part) in STATE_MAP.items():
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
        out[state] = (part, m.jnt_qposadr[j] if part == "qpos" else m.jnt_dofadr[j])
    return out


def initial_data(m, state_names, x0):
    """Fresh data at loopsim's initial state x0 (in loopsim's state order)."""
    d = mujoco.MjData(m)
    index = _state_index(m)
    for name, value in zip(state_names, x0):
        part, i = index[name]
        getattr(d, part)[i] = value
    mujoco.mj_forward(m, d)
    return d


def python_loop(m, run, substeps):
    """The closed loop in Python: every control period read the state, u = u0 - K x into ctrl,
    then `substeps` calls of mj_step. Returns (wall s, theta per sample, ctrl per period)."""
    d = initial_data(m, run["state_names"], run["x0"])
    samples = round(run["duration_s"] / run["control_period_s"])
    index = _state_index(m)
    reads = [(getattr(d, index[n][0]), int(index[n][1])) for n in run["state_names"]]
    (qth, ith) = reads[run["state_names"].index("theta")]
    (a0, i0), (a1, i1), (a2, i2), (a3, i3) = reads
    k0, k1, k2, k3 = [float(v) for v in run["k"][0]]
    u0 = float(run["u0"][0])
    theta, ctrl = [0.0] * (samples + 1), [0.0] * samples
    step, c = mujoco.mj_step, d.ctrl
    start = time.perf_counter()
    for j in range(samples):
        theta[j] = qth[ith]
        u = u0 - (k0 * a0[i0] + k1 * a1[i1] + k2 * a2[i2] + k3 * a3[i3])
        c[0] = u
        ctrl[j] = u
        for _ in range(substeps):
            step(m, d)
    wall = time.perf_counter() - start
    theta[samples] = qth[ith]
    return wall, np.array(theta), np.array(ctrl)


def rollout_replay(m, run, substeps, ctrl):
    """The same run stepped in C by `mujoco.rollout`: the controls the Python loop computed,
    held over `substeps` steps each, applied open-loop from the same initial state (rollout has
    no per-step feedback; replaying the closed loop's controls gives the same trajectory, which
    is checked). Returns (wall s, theta per sample)."""
    d = initial_data(m, run["state_names"], run["x0"])
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, x0, spec)
    control = np.repeat(ctrl, substeps).reshape(1, -1, 1)
    nstep = control.shape[1]
    state = np.zeros((1, nstep, x0.size))
    start = time.perf_counter()
    rollout.rollout(m, d, x0[None, :], control, state=state)
    wall = time.perf_counter() - start
    theta = np.empty(nstep // substeps + 1)
    theta[0] = run["x0"][run["state_names"].index("theta")]
    scratch = mujoco.MjData(m)
    qadr = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "pole_hinge")]
    for j in range(1, theta.size):
        mujoco.mj_setState(m, scratch, state[0, j * substeps - 1], spec)
        theta[j] = scratch.qpos[qadr]
    return wall, theta


# Short rows are repeated until this much wall time was timed (at most MAX_REPEATS times), so
# that the best run of a 5 ms row is not one that the scheduler happened to interrupt.
MIN_TIMED_S = 0.3
MAX_REPEATS = 200


def best_of(timed_run, repeats):
    """The fastest of at least `repeats` calls of `timed_run` (which returns (wall s, theta,
    ...)); every call must give the same theta."""
    runs, total = [], 0.0
    while len(runs) < repeats or (total < MIN_TIMED_S and len(runs) < MAX_REPEATS):
        runs.append(timed_run())
        total += runs[-1][0]
        if not np.array_equal(runs[-1][1], runs[0][1]):
            raise RuntimeError("a repeat of the same run gave other numbers")
    return min(runs, key=lambda r: r[0])


def timed_row(run, integrator, dt_s, repeats):
    """One MuJoCo row: the best wall times (of at least `repeats` runs) of the Python loop and of
    the rollout, and theta per sample (identical in both, else an error)."""
    m = build_model(run["urdf"], run["gravity_m_s2"], integrator, dt_s)
    check_model(m, run["urdf"], run["gravity_m_s2"])
    substeps = round(run["control_period_s"] / dt_s)
    if abs(substeps * dt_s - run["control_period_s"]) > 1e-12:
        raise ValueError(f"dt = {dt_s} s does not divide the control period")
    wall_py, theta, ctrl = best_of(lambda: python_loop(m, run, substeps), repeats)
    wall_c, theta_c = best_of(lambda: rollout_replay(m, run, substeps, ctrl), repeats)
    if not np.array_equal(theta, theta_c):
        raise RuntimeError(
            f"MuJoCo {integrator} dt = {dt_s}: rollout replay differs from the Python loop by "
            f"{np.max(np.abs(theta - theta_c)):.3e} rad"
        )
    steps = (theta.size - 1) * substeps
    return {
        "engine": "MuJoCo " + mujoco.__version__,
        "integrator": integrator,
        "dt_s": dt_s,
        "steps": steps,
        "steps_per_s_compiled": steps / wall_c,
        "steps_per_s_python": steps / wall_py,
        "theta": theta,
    }
