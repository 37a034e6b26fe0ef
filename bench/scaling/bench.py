"""Scaling bench (issue 32, item 5): the cost of loopsim's analytic twin and physics plant against
MuJoCo as planar chains and branched trees grow from n = 2 to 64 links, and loopsim's rigid-body
accelerations of the same URDFs against Pinocchio's.

    python bench.py --loopsim L --urdf-dynamics U --markdown results.md   # (bash run.sh does this)

The models are gen.py's (chain_N, tree_N: 0.1 m, 0.1 kg links with full inertia tensors, revolute
joints about y, no damping), released passively from q_k = 0.5 cos(0.9 k), q̇_k = 0.2 sin(1.3 k).
Configurations, all on the same URDF file, 1 ms steps:

- loopsim twin: `[run] plants = ["analytic"]` (RK4 at the step unless the twin splits it;
  `analytic_substeps` of the JSON is recorded and must be 1 for the like-for-like ratio);
- loopsim physics, 4 substeps (`[physics] solver_iterations = 4`, the default) and 1 substep
  (`solver_iterations = 1`): `plants = ["physics"]`;
- MuJoCo 4.0.1 Euler and RK4: `mujoco.MjSpec.from_file(URDF)` (its own URDF importer),
  gravity (0, 0, −9.81) and the step set, stepped in C (`mj_step(m, d, nstep=K)`).

loopsim is timed through its CLI (`loopsim run S --no-save --format json`) as bench/floating/
cost.py does: each scenario at SHORT s and at LONG s of simulated time, the cost per simulated
second (wall(LONG) − wall(SHORT)) / (LONG − SHORT), which removes the process start-up, the URDF
parse and the set-up (the twin's linearisation for its step choice). LONG is chosen per
configuration from an untimed 1 s probe so that the timed difference is about --target-wall s of
wall time (at least 1 s simulated, at most --max-sim), because a 2-link twin simulates 1 s in
~2 ms, inside the start-up's jitter. MuJoCo runs SHORT s untimed from the same initial state,
then the timed LONG − SHORT s (LONG chosen the same way). A passive release with no contact has
a per-step cost that does not depend on the state (no constraint is ever active), so the segment
length changes the resolution, not the quantity.

Each repeat runs every configuration once, in an order rotated by one per repeat; medians over
the repeats are reported, with the spread (max − min) / median. The ratios use the medians; the
spread of a ratio is the min–max of the per-repeat ratios (the two configurations of one repeat
ran minutes apart at most).

Accuracy: `urdf_dynamics URDF --samples N --seed S` (loopsim's generic model at random
(q, q̇, τ)) against `pinocchio.aba` on Pinocchio's own model of the same file, through
bench/rbd/check.py's compare_one (relative error |Δq̈| / max(1, |q̈|), tolerance 1e-9, and the
floor: Pinocchio's ABA against its own CRBA + RNEA solve).
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.dont_write_bytecode = True   # no __pycache__ beside the borrowed modules of bench/rbd, peers
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "bench" / "peers"))
sys.path.insert(0, str(ROOT / "bench" / "rbd"))
import gen  # noqa: E402  (this folder)
import mujoco_side as ms  # noqa: E402  (bench/peers: the URDF readers of its model check)

DT_S = 0.001
GRAVITY_M_S2 = 9.81
LOOPSIM_CONFIGS = {  # name → (plants, solver_iterations)
    "twin": ("analytic", 4),
    "physics4": ("physics", 4),
    "physics1": ("physics", 1),
}
MJ_CONFIGS = {"mj_euler": "Euler", "mj_rk4": "RK4"}
COLUMNS = ("twin", "physics4", "physics1", "mj_euler", "mj_rk4")
LABEL = {"twin": "loopsim twin (RK4)", "physics4": "loopsim physics, 4 substeps",
         "physics1": "loopsim physics, 1 substep", "mj_euler": "MuJoCo Euler",
         "mj_rk4": "MuJoCo RK4"}
# Issue 32's targets: (what, structure or None for both, n, numerator, denominator, bound).
RATIO_TARGETS = [
    ("twin ÷ MuJoCo RK4", 2, "twin", "mj_rk4", 0.5),
    ("twin ÷ MuJoCo RK4", 32, "twin", "mj_rk4", 1.0),
    ("physics 1 substep ÷ MuJoCo Euler", 2, "physics1", "mj_euler", 1.5),
    ("physics 1 substep ÷ MuJoCo Euler", 32, "physics1", "mj_euler", 8.0),
]
GROWTH_TARGET = ("twin", 16, 64, 1.3)
ACC_TOL = 1e-9


def log(msg: str) -> None:
    print(f"scaling: {msg}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------- loopsim side

def write_variant(out: Path, structure: str, n: int, urdf: Path, config: str,
                  duration: float) -> Path:
    plant, iters = LOOPSIM_CONFIGS[config]
    path = out / f"{structure}_{n}_{config}_{duration:g}s.toml"
    path.write_text(gen.scenario(structure, n, urdf.resolve(), duration, (plant,), iters,
                                 name=f"{structure}_{n}_{config}"))
    return path


def child_cpu() -> float:
    r = os.times()
    return r.children_user + r.children_system


def run_loopsim(exe: str, scenario: Path) -> dict:
    """One CLI run: wall and child CPU seconds, the parsed JSON (or an error)."""
    c0 = child_cpu()
    t0 = time.perf_counter()
    proc = subprocess.run([exe, "run", str(scenario), "--no-save", "--format", "json"],
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    cpu = child_cpu() - c0
    if proc.returncode != 0:
        raise LoopsimError(f"`{exe} run {scenario} --no-save --format json` exited "
                           f"{proc.returncode}:\n{proc.stderr.strip()}")
    return {"wall": wall, "cpu": cpu, "doc": json.loads(proc.stdout), "stderr": proc.stderr}


class LoopsimError(Exception):
    pass


def plant_summary(doc: dict, expect_steps: int) -> dict:
    (p,) = doc["plants"]
    if p["diverged"] or p["steps"] != expect_steps:
        raise LoopsimError(f"{doc['scenario']}: {p['steps']} steps of {expect_steps}, diverged "
                           f"{p['diverged']} ({p['divergence']})")
    final = {s["name"]: s["final"] for s in p["states"]}
    return {"final": final, "limit_events": p["limit_events"],
            "analytic_substeps": doc.get("analytic_substeps"), "warnings": doc.get("warnings", [])}


# ---------------------------------------------------------------- MuJoCo side

def mj_model(urdf: Path, integrator: str) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(urdf))
    spec.option.timestep = DT_S
    spec.option.integrator = ms.INTEGRATORS[integrator]
    spec.option.gravity = [0.0, 0.0, -GRAVITY_M_S2]
    return spec.compile()


def mj_check(m: mujoco.MjModel, urdf: Path) -> None:
    """bench/peers' model check (mujoco_side.model_problems: every link's mass, centre of mass
    and full inertia tensor, every joint's parent, child, origin, axis, type, damping, friction
    and armature, gravity; the URDF's `base` fused into MuJoCo's world), without its actuator,
    and here also every joint's range, the joint count, and no geoms (nothing to collide)."""
    problems = ms.model_problems(m, str(urdf), GRAVITY_M_S2, fused_root="base")
    joints = ms.urdf_joints(str(urdf))
    for joint in joints:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if j >= 0:
            ms._close(f"{joint} range (rad)", m.jnt_range[j], [-gen.LIMIT_RAD, gen.LIMIT_RAD],
                      problems)
    if m.njnt != len(joints) or m.nv != len(joints):
        problems.append(f"MuJoCo has {m.njnt} joints, nv {m.nv}; the URDF {len(joints)} joints")
    if m.ngeom != 0:
        problems.append(f"MuJoCo has {m.ngeom} geoms (contacts would cost): expected none")
    if problems:
        raise SystemExit("\n  ".join([f"error: MuJoCo's model of {urdf} is not the URDF's:"]
                                     + problems))


class MjRun:
    def __init__(self, urdf: Path, integrator: str, n: int):
        self.m = mj_model(urdf, integrator)
        mj_check(self.m, urdf)
        m = self.m
        names = [gen.joint_name(k) for k in range(1, n + 1)]
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names]
        self.names = names
        self.qadr = np.array([m.jnt_qposadr[j] for j in ids])
        self.vadr = np.array([m.jnt_dofadr[j] for j in ids])
        init = gen.initial_state(n)
        self.q0 = np.array([init[j] for j in names])
        self.v0 = np.array([init[j + "_dot"] for j in names])

    def fresh(self) -> mujoco.MjData:
        d = mujoco.MjData(self.m)
        d.qpos[self.qadr] = self.q0
        d.qvel[self.vadr] = self.v0
        mujoco.mj_forward(self.m, d)
        return d

    def segment(self, k0: int, k1: int) -> dict:
        """Steps 0..k1 from the initial state; wall and CPU of steps k0..k1, in C."""
        m, d = self.m, self.fresh()
        if k0:
            mujoco.mj_step(m, d, nstep=k0)
        w0, c0 = time.perf_counter(), time.process_time()
        mujoco.mj_step(m, d, nstep=k1 - k0)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        final = {}
        for j, qa, va in zip(self.names, self.qadr, self.vadr):
            final[j], final[j + "_dot"] = float(d.qpos[qa]), float(d.qvel[va])
        warn = [f"{mujoco.mjtWarning(i).name}: {d.warning[i].number}"
                for i in range(len(d.warning)) if d.warning[i].number > 0]
        return {"wall": wall, "cpu": cpu, "final": final, "warnings": warn,
                "nefc_max": int(d.nefc)}

    def python_loop(self, steps: int) -> float:
        """Wall s of `steps` mj_step calls from a Python loop (the binding's per-call cost)."""
        m, d = self.m, self.fresh()
        step = mujoco.mj_step
        t0 = time.perf_counter()
        for _ in range(steps):
            step(m, d)
        return time.perf_counter() - t0


# ---------------------------------------------------------------- accuracy

def max_condition(doc: dict) -> float:
    """The largest 2-norm condition number of Pinocchio's mass matrix H(q) over the samples."""
    import check
    import pinocchio as pin
    model, _ = check.load_model(doc["urdf"], doc["gravity_m_s2"])
    data = model.createData()
    ids = check.joint_map(model, doc["joints"], doc["urdf"])
    worst = 0.0
    for smp in doc["samples"]:
        q, _, _ = check.to_pinocchio(model, ids, smp["q"], smp["qd"], smp["tau"])
        h = pin.crba(model, data, q)
        h = np.triu(h) + np.triu(h, 1).T
        worst = max(worst, float(np.linalg.cond(h)))
    return worst


def acc_verdict(r: dict) -> str:
    """bench/rbd's verdict (≤ 1e-9 relative, damping equal), with one allowance: where
    Pinocchio's own two algorithms (ABA, CRBA + RNEA) already differ by more than a tenth of
    the tolerance (H badly conditioned: long chains), loopsim passes within 10× that floor."""
    if r["damping_diff"] > 0.0:
        return f"FAIL (damping differs by {r['damping_diff']:.3g})"
    if r["max_rel"] <= ACC_TOL:
        return "pass"
    if r["max_rel"] <= 10 * r["floor_rel"]:
        return "pass (≤ 10 × floor)"
    return "FAIL"


# ---------------------------------------------------------------- the bench

def nice_duration(x: float) -> float:
    """The nearest (on a log scale) of 1, 2 or 5 × 10^k s."""
    k = math.floor(math.log10(x))
    return float(min((f * 10 ** k for f in (1, 2, 5, 10)), key=lambda y: abs(math.log(y / x))))


def calibrate(segment, wall: float, span: float, args) -> float:
    """The timed segment's length (s simulated): about args.target_wall s of wall time, at least
    1 s, at most args.max_sim. `wall` is what a segment of `span` s took; while that is under a
    tenth of the target (too short to trust), a ten times longer segment is measured
    (`segment(span)` returns its wall s)."""
    while wall < 0.1 * args.target_wall and span < args.max_sim:
        span = min(args.max_sim, 10 * span)
        wall = segment(span)
    want = args.target_wall * span / max(wall, 1e-9)
    return min(args.max_sim, max(1.0, nice_duration(want)))


def max_diff(a: dict, b: dict, suffix: str = "") -> float:
    keys = [k for k in a if k.endswith("_dot") == (suffix == "_dot")]
    return max(abs(a[k] - b[k]) for k in keys)


def slope(c: dict, n0: int, n1: int) -> float | None:
    if n0 not in c or n1 not in c or c[n0] <= 0 or c[n1] <= 0:
        return None
    return math.log(c[n1] / c[n0]) / math.log(n1 / n0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--loopsim", required=True, help="the loopsim binary")
    ap.add_argument("--urdf-dynamics", required=True, help="loopsim's urdf_dynamics example")
    ap.add_argument("--sizes", type=int, nargs="+", default=[2, 4, 8, 16, 32, 64])
    ap.add_argument("--structures", nargs="+", default=list(gen.STRUCTURES),
                    choices=gen.STRUCTURES)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--short", type=float, default=0.05, help="short duration, s")
    ap.add_argument("--target-wall", type=float, default=0.4,
                    help="wall s each timed segment should take (sets LONG per configuration)")
    ap.add_argument("--max-sim", type=float, default=200.0, help="longest timed segment, s")
    ap.add_argument("--samples", type=int, default=1000, help="accuracy samples per URDF")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=HERE / "out")
    ap.add_argument("--markdown", type=Path, default=HERE / "results.md")
    args = ap.parse_args()
    t_begin = time.perf_counter()
    started = datetime.datetime.now(datetime.timezone.utc)
    load_start = os.getloadavg()
    exe = args.loopsim
    models = gen.write_models(args.out / "models", args.sizes)
    runs_dir = args.out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    for old in runs_dir.glob("*.toml"):
        old.unlink()
    k_short = round(args.short / DT_S)
    facts: dict = {"probe": {}, "long": {}, "notes": []}

    # ---- accuracy first (fast; a model error stops the bench before the timing)
    import check  # bench/rbd/check.py (needs pinocchio)
    import pinocchio
    acc = {}
    acc_dir = args.out / "accuracy"
    acc_dir.mkdir(parents=True, exist_ok=True)
    for (s, n), p in models.items():
        if s not in args.structures:
            continue
        out = acc_dir / f"{s}_{n}.json"
        proc = subprocess.run([args.urdf_dynamics, str(p["urdf"]), "--samples", str(args.samples),
                               "--seed", str(args.seed), "--gravity-m-s2", str(GRAVITY_M_S2)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise LoopsimError(f"urdf_dynamics {p['urdf']} exited {proc.returncode}:\n"
                               f"{proc.stderr.strip()}")
        out.write_text(proc.stdout)
        doc = json.loads(proc.stdout)
        r = check.compare_one(doc)
        r["cond_max"] = max_condition(doc)
        r["verdict"] = acc_verdict(r)
        acc[(s, n)] = r
        log(f"accuracy {s}_{n}: max rel {r['max_rel']:.2e} (floor {r['floor_rel']:.2e}, "
            f"cond(H) ≤ {r['cond_max']:.1e}), {r['verdict']}")

    # ---- probes: every configuration once for 1 s (untimed), the cross-checks, LONG per config
    configs = []
    long_s: dict = {}
    mj: dict = {}
    for s in args.structures:
        for n in args.sizes:
            urdf = models[(s, n)]["urdf"]
            for c in LOOPSIM_CONFIGS:
                short = write_variant(runs_dir, s, n, urdf, c, args.short)
                a = run_loopsim(exe, short)
                b = run_loopsim(exe, write_variant(runs_dir, s, n, urdf, c, 1.0))
                summ = plant_summary(b["doc"], 1000)
                facts["probe"][(s, n, c)] = summ

                def segment(span, s=s, n=n, c=c, urdf=urdf, short=short):
                    long = run_loopsim(exe, write_variant(runs_dir, s, n, urdf, c,
                                                          args.short + span))
                    return long["wall"] - run_loopsim(exe, short)["wall"]
                long_s[(s, n, c)] = args.short + calibrate(segment, b["wall"] - a["wall"],
                                                           1.0 - args.short, args)
                configs.append((s, n, c))
            for c, integ in MJ_CONFIGS.items():
                run = MjRun(urdf, integ, n)
                mj[(s, n, c)] = run
                r = run.segment(0, 1000)
                facts["probe"][(s, n, c)] = {"final": r["final"], "warnings": r["warnings"],
                                             "nefc": r["nefc_max"]}
                long_s[(s, n, c)] = args.short + calibrate(
                    lambda span, run=run: run.segment(0, round(span / DT_S))["wall"],
                    r["wall"], 1.0, args)
                configs.append((s, n, c))
            m = mj[(s, n, "mj_euler")].m
            facts.setdefault("mj_model", {})[(s, n)] = {
                "nbody": m.nbody, "nv": m.nv, "ngeom": m.ngeom,
                "jacobian": "dense" if mujoco.mj_isSparse(m) == 0 else "sparse"}
            log(f"probe {s}_{n}: LONG " + ", ".join(f"{c} {long_s[(s, n, c)]:g} s"
                                                    for c in COLUMNS))

    # The MuJoCo binding's per-call cost, for reading other benches' Python-loop numbers.
    py_loop = {}
    if 2 in args.sizes:
        for c in MJ_CONFIGS:
            run = mj[(args.structures[0], 2, c)]
            k = 20000
            py = statistics.median(run.python_loop(k) for _ in range(3))
            cl = statistics.median(run.segment(0, k)["wall"] for _ in range(3))
            py_loop[c] = {"python_us": py / k * 1e6, "c_us": cl / k * 1e6}

    # ---- the timed repeats
    samples = {c: {"wall": [], "cpu": []} for c in configs}
    t_rep = time.perf_counter()
    for rep in range(args.repeats):
        order = configs[rep % len(configs):] + configs[:rep % len(configs)]
        for key in order:
            s, n, c = key
            long = long_s[key]
            span = long - args.short
            if c in LOOPSIM_CONFIGS:
                urdf = models[(s, n)]["urdf"]
                a = run_loopsim(exe, runs_dir / f"{s}_{n}_{c}_{args.short:g}s.toml")
                b = run_loopsim(exe, write_variant(runs_dir, s, n, urdf, c, long))
                facts["long"][key] = plant_summary(b["doc"], round(long / DT_S))
                samples[key]["wall"].append((b["wall"] - a["wall"]) / span)
                samples[key]["cpu"].append((b["cpu"] - a["cpu"]) / span)
            else:
                r = mj[key].segment(k_short, round(long / DT_S))
                samples[key]["wall"].append(r["wall"] / span)
                samples[key]["cpu"].append(r["cpu"] / span)
        log(f"repeat {rep + 1}/{args.repeats} done ({time.perf_counter() - t_rep:.0f} s)")

    # ms per simulated second
    res = {}
    for key, v in samples.items():
        w = [x * 1e3 for x in v["wall"]]
        u = [x * 1e3 for x in v["cpu"]]
        med = statistics.median(w)
        res[key] = {"med": med, "min": min(w), "max": max(w),
                    "spread": (max(w) - min(w)) / med if med > 0 else float("nan"),
                    "cpu_med": statistics.median(u), "walls": w, "cpus": u,
                    "long_s": long_s[key]}
    facts["bench_seconds"] = time.perf_counter() - t_begin
    facts["repeat_seconds"] = time.perf_counter() - t_rep
    facts["load_start"], facts["load_end"] = load_start, os.getloadavg()
    facts["started"] = started
    facts["py_loop"] = py_loop
    facts["versions"] = versions(exe, args.urdf_dynamics, pinocchio.__version__)

    raw = {"|".join(map(str, k)): v for k, v in res.items()}
    raw_acc = {f"{s}_{n}": {k: v for k, v in r.items() if k != "worst"} | {"worst": r["worst"]}
               for (s, n), r in acc.items()}
    (args.out / "results.json").write_text(json.dumps(
        {"timing": raw, "accuracy": raw_acc, "long_s": {"|".join(map(str, k)): v
                                                         for k, v in long_s.items()}},
        indent=1, default=str))
    text = markdown(args, facts, res, acc)
    args.markdown.write_text(text)
    print(text)
    log(f"wrote {args.markdown} ({facts['bench_seconds']:.0f} s in all)")
    return 0 if all(r["verdict"].startswith("pass") for r in acc.values()) else 1


# ---------------------------------------------------------------- the report

def sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


def versions(exe: str, dyn: str, pin_version: str) -> dict:
    def git(*a):
        return subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True,
                              text=True).stdout.strip()
    ver = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip()
    mtime = lambda p: datetime.datetime.fromtimestamp(  # noqa: E731
        os.path.getmtime(p), datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return {
        "loopsim": ver, "loopsim_path": os.path.realpath(exe), "loopsim_sha": sha256(exe),
        "loopsim_mtime": mtime(exe), "urdf_dynamics_path": os.path.realpath(dyn),
        "urdf_dynamics_sha": sha256(dyn), "urdf_dynamics_mtime": mtime(dyn),
        "head": git("rev-parse", "--short", "HEAD"),
        "dirty": bool(git("status", "--porcelain", "--", "src", "crates", "Cargo.toml",
                          "Cargo.lock")),
        "mujoco": mujoco.__version__, "pinocchio": pin_version, "numpy": np.__version__,
        "python": platform.python_version(),
    }


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def fmt(x: float) -> str:
    """Three significant digits, thousands separated."""
    if x >= 1000:
        return f"{x:,.0f}"
    if x >= 100:
        return f"{x:.0f}"
    if x >= 10:
        return f"{x:.1f}"
    return f"{x:.2f}"


def ratio(res, s, n, num, den):
    """(median ratio, min, max of the per-repeat ratios) or None."""
    a, b = res.get((s, n, num)), res.get((s, n, den))
    if not a or not b:
        return None
    per = [x / y for x, y in zip(a["walls"], b["walls"])]
    return a["med"] / b["med"], min(per), max(per)


def markdown(args, facts, res, acc) -> str:
    L: list[str] = []
    add = L.append
    v = facts["versions"]
    sizes = args.sizes
    add("# Scaling: loopsim's twin and physics against MuJoCo, chains and trees of n links\n")
    add(f"Written by `bash bench/scaling/run.sh` (bench/scaling/bench.py) on "
        f"{facts['started'].strftime('%Y-%m-%d %H:%M UTC')}: **all numbers from one run** of "
        f"{args.repeats} interleaved repeats (each repeat runs every configuration once, the order "
        "rotated by one per repeat); medians, spread = (max − min) / median over the repeats. "
        f"{os.cpu_count()} cores, load average {facts['load_start'][0]:.2f} at the start and "
        f"{facts['load_end'][0]:.2f} at the end (1 min): absolute times move with the machine's "
        "load, **compare ratios within this run**. The bench took "
        f"{facts['bench_seconds'] / 60:.1f} min ({facts['repeat_seconds'] / 60:.1f} min of it "
        "the timed repeats). How it is measured: [README.md](README.md).\n")
    add("## Wall ms per simulated second (1 ms steps), and the ratios of issue 32\n")
    add("Each cell: median (spread). Ratios: of the medians (min–max of the per-repeat ratios).\n")
    add("| model | n | twin (RK4) | physics, 4 substeps | physics, 1 substep | MuJoCo Euler | "
        "MuJoCo RK4 | twin ÷ MuJoCo RK4 | physics 1 ÷ MuJoCo Euler |")
    add("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in args.structures:
        for n in sizes:
            cells = []
            for c in COLUMNS:
                r = res[(s, n, c)]
                cells.append(f"{fmt(r['med'])} ({100 * r['spread']:.0f} %)")
            for num, den in (("twin", "mj_rk4"), ("physics1", "mj_euler")):
                q = ratio(res, s, n, num, den)
                cells.append(f"**{q[0]:.2f}** ({q[1]:.2f}–{q[2]:.2f})")
            add(f"| {s} | {n} | " + " | ".join(cells) + " |")
    add("")
    add("## Growth exponents\n")
    add("d log(cost) / d log(n): from n = 16 to 64 (the endpoints), and per doubling "
        "(16→32, 32→64). The medians above.\n")
    add("| model | " + " | ".join(LABEL[c] for c in COLUMNS) + " |")
    add("|---|" + "---:|" * len(COLUMNS))
    slopes = {}
    for s in args.structures:
        cells = []
        for c in COLUMNS:
            cost = {n: res[(s, n, c)]["med"] for n in sizes}
            e, a, b = slope(cost, 16, 64), slope(cost, 16, 32), slope(cost, 32, 64)
            slopes[(s, c)] = e
            g = lambda x: "–" if x is None else f"{x:.2f}"  # noqa: E731
            cells.append(f"**{g(e)}** ({g(a)}, {g(b)})")
        add(f"| {s} | " + " | ".join(cells) + " |")
    add("")
    add("## Issue 32's targets, from this run\n")
    for what, n, num, den, bound in RATIO_TARGETS:
        for s in args.structures:
            q = ratio(res, s, n, num, den)
            if q is None:
                continue
            ok = "met" if q[0] <= bound else "**not met**"
            add(f"- {what} at n = {n}, {s}: {q[0]:.2f} (per repeat {q[1]:.2f}–{q[2]:.2f}); "
                f"target ≤ {bound:g}: {ok}")
    c, n0, n1, bound = GROWTH_TARGET
    for s in args.structures:
        e = slopes.get((s, c))
        if e is not None:
            ok = "met" if e <= bound else "**not met**"
            add(f"- twin growth exponent from n = {n0} to {n1}, {s}: {e:.2f}; target ≤ {bound:g}: "
                f"{ok}")
    add("")
    add("## Accuracy: loopsim's q̈ against Pinocchio's ABA\n")
    add(f"`urdf_dynamics` at {args.samples} random (q, q̇, τ) per URDF (seed {args.seed}; q in "
        "±π, q̇ in ±3, τ in ±2), against `pinocchio.aba` on Pinocchio's model of the same file "
        "(bench/rbd/check.py's `compare_one`). Relative error |Δq̈| / max(1, |q̈|) per joint and "
        f"sample, tolerance {ACC_TOL:g} (bench/rbd's); *floor*: Pinocchio's ABA against its own "
        "CRBA + RNEA solve, what rounding alone gives; where the floor is above a tenth of the "
        "tolerance (long chains: H(q) badly conditioned, cond(H) its largest 2-norm condition "
        "number over the samples), the check allows 10 × the floor instead.\n")
    add("| model | n | max abs error (rad/s²) | max rel error | Pinocchio floor (rel) | "
        "max cond(H) | result |")
    add("|---|---:|---:|---:|---:|---:|---|")
    for (s, n), r in sorted(acc.items(), key=lambda x: (gen.STRUCTURES.index(x[0][0]), x[0][1])):
        add(f"| {s} | {n} | {r['max_abs']:.2e} | {r['max_rel']:.2e} | {r['floor_rel']:.2e} | "
            f"{r['cond_max']:.1e} | {r['verdict']} |")
    for (s, n), r in acc.items():
        if not r["verdict"].startswith("pass"):
            w = r["worst"]
            add(f"\nWorst sample of {s}_{n} (#{w['index']}):\n\n```\n"
                + json.dumps({**w["sample"], "qdd_pinocchio": w["qdd_pinocchio"]}) + "\n```")
    add("")
    add("## The runs behind the numbers\n")
    add("Final states after the 1 s probe (untimed, every configuration from the same initial "
        "state): the largest |Δq| (rad) over the joints between two configurations. The twin and "
        "MuJoCo RK4 integrate the same equations with the same method and step; the physics at "
        "1 substep and MuJoCo Euler are both first-order (rapier in f32); physics at 4 "
        "substeps integrates at 0.25 ms.\n")
    add("| model | n | twin − MuJoCo RK4 | physics 1 − MuJoCo Euler | physics 4 − twin | "
        "MuJoCo Euler − RK4 | timed segment, s simulated: twin, phys 4, phys 1, Euler, RK4 |")
    add("|---|---:|---:|---:|---:|---:|---|")
    pr = facts["probe"]
    for s in args.structures:
        for n in sizes:
            f = lambda c: pr[(s, n, c)]["final"]  # noqa: E731
            add(f"| {s} | {n} | {max_diff(f('twin'), f('mj_rk4')):.1e} | "
                f"{max_diff(f('physics1'), f('mj_euler')):.1e} | "
                f"{max_diff(f('physics4'), f('twin')):.1e} | "
                f"{max_diff(f('mj_euler'), f('mj_rk4')):.1e} | "
                + ", ".join(f"{res[(s, n, c)]['long_s'] - args.short:g}" for c in COLUMNS) + " |")
    add("")
    subs = {pr[k]["analytic_substeps"] for k in pr if k[2] == "twin"}
    add(f"- The twin's RK4 substeps per 1 ms step (`analytic_substeps`): "
        f"{', '.join(map(str, sorted(subs)))} at every n (1: RK4 at the 1 ms step, like MuJoCo "
        "RK4).")
    lim = [(k, e) for k, x in list(pr.items()) + list(facts["long"].items())
           for e in x.get("limit_events", [])]
    add("- Joint-limit events (limits at ±100 rad): "
        + ("none in any probe or long run." if not lim else
           "; ".join(f"{k}: {e}" for k, e in lim)))
    warns = sorted({w for x in list(pr.values()) + list(facts["long"].values())
                    for w in x.get("warnings", [])})
    add("- Warnings: " + ("none from loopsim or MuJoCo." if not warns else "; ".join(warns)))
    nefc = max(x.get("nefc", 0) for x in pr.values())
    add("- MuJoCo's active constraint rows (`nefc`) at the end of the probes: "
        + ("none in any model (the ±100 rad limits never engage)." if nefc == 0 else
           f"up to {nefc}."))
    mjm = facts["mj_model"]
    sparse = [f"{s}_{n}" for s in args.structures for n in sizes
              if mjm[(s, n)]["jacobian"] != "dense"]
    add("- MuJoCo's models: no geoms, the URDF's `base` fused into the world body; Jacobians "
        + (f"sparse for {', '.join(sparse)}, dense for the others" if sparse else "all dense")
        + " (`jacobian = auto`: sparse from nv ≥ 60). Every model checked against the URDF "
        "(masses, centres of mass, full inertia tensors, joint frames, axes, ranges, damping, "
        "armature, gravity) to 1e-9 relative before timing.")
    pl = facts["py_loop"]
    if pl:
        add("- MuJoCo from a Python loop (one `mj_step` call per step, 20,000 steps at n = 2) "
            "against the C loop used above: "
            + "; ".join(f"{MJ_CONFIGS[c]} {x['python_us']:.2f} µs/step against {x['c_us']:.2f}"
                        for c, x in pl.items())
            + ": the binding's per-call cost, which the table leaves out.")
    add("- CPU time (ms per simulated s, medians; loopsim: the child's user + sys): "
        + "; ".join(f"{s}_{n} " + "/".join(fmt(res[(s, n, c)]['cpu_med']) for c in COLUMNS)
                    for s in args.structures for n in (sizes[0], sizes[-1])) + " (columns as "
        "the table's).")
    add("")
    add("## Versions and machine\n")
    add(f"- loopsim: `{v['loopsim']}`, `{v['loopsim_path']}` (dated {v['loopsim_mtime']}, sha256 "
        f"{v['loopsim_sha']}…); `urdf_dynamics`: `{v['urdf_dynamics_path']}` (dated "
        f"{v['urdf_dynamics_mtime']}, sha256 {v['urdf_dynamics_sha']}…). The tree was at commit "
        f"`{v['head']}`" + (" with uncommitted changes to the Rust sources (the binaries may "
                            "hold some of them)" if v["dirty"] else "") + ".")
    add(f"- MuJoCo {v['mujoco']}, Pinocchio {v['pinocchio']} (PyPI `pin`), NumPy {v['numpy']}, "
        f"Python {v['python']} (bench/scaling/.venv)")
    add(f"- Machine: {cpu_model()}, {os.cpu_count()} cores, {platform.system()} "
        f"{platform.release()}")
    add(f"- Settings: sizes {' '.join(map(str, sizes))}; SHORT {args.short:g} s; target wall "
        f"{args.target_wall:g} s per timed segment (≥ 1 s, ≤ {args.max_sim:g} s simulated); "
        f"OPENBLAS_NUM_THREADS=1, OMP_NUM_THREADS=1")
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    try:
        sys.exit(main())
    except LoopsimError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(3)
