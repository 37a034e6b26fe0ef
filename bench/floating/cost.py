"""Cost per 1 ms step: loopsim's physics plant and analytic twin beside MuJoCo (Euler and RK4) on
the same two floating-base robots, Solo-12 and TALOS (reduced), dropped onto the floor under joint
PD to their start posture. One process, interleaved repeats, medians.

    python cost.py --loopsim /tmp/loopsim-bench --markdown cost.md      # (bash cost.sh does this)

loopsim is timed through its CLI on the scenario files beside this script
(cost_{solo12,talos}_{physics,analytic}.toml, one plant each, `--no-save`: no recording). Each
is run at two durations, SHORT and LONG s (variants written to out/cost/ with the URDF path made
absolute), and the cost is (wall_LONG - wall_SHORT) / (LONG - SHORT) per simulated second, which
removes the process start-up, URDF/mesh loading and set-up. The CPU time of the child (user +
sys, from wait4) is subtracted the same way.

MuJoCo is timed in this process on the model of mujoco_drop.py (its build() for Solo-12; the same
steps for TALOS, below), over the same simulated segment: steps SHORT..LONG of a run from t = 0.
Only the loop of PD law + mj_step is timed; τ = clip(Kp (q* - q) - Kd q̇, ±effort) with the
scenario's own gains, posture and start (read from its TOML), into qfrc_applied, as in
mujoco_drop.py.

Each repeat runs every configuration once, in an order rotated by one per repeat; the median over
repeats is reported, with the min and max.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import time
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

import mujoco_drop as md   # the reference run's model building (same folder)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
TALOS_URDF = md.SHARE / "robots/talos_data/robots/talos_reduced.urdf"
TALOS_SRDF = md.SHARE / "robots/talos_data/srdf/talos.srdf"
MJ_INTEGRATORS = ("Euler", "RK4")

ROBOTS = {
    "Solo-12": {"key": "solo12", "urdf": md.URDF},
    "TALOS reduced": {"key": "talos", "urdf": TALOS_URDF},
}


# ---------------------------------------------------------------- loopsim side

def scenario_path(robot: str, plant: str) -> Path:
    return HERE / f"cost_{ROBOTS[robot]['key']}_{plant}.toml"


def variant(src: Path, duration: float, out_dir: Path, drop_line: str | None = None) -> Path:
    """A copy of scenario `src` with another duration and an absolute URDF path."""
    text = src.read_text()
    text, n = re.subn(r"(?m)^duration_s = .*$", f"duration_s = {duration!r}", text)
    assert n == 1, src
    m = re.search(r'(?m)^urdf = "([^"]+)"$', text)
    urdf = (src.parent / m.group(1)).resolve()
    text = text[:m.start(1)] + str(urdf) + text[m.end(1):]
    if drop_line is not None:
        text = "\n".join(l for l in text.splitlines() if l.strip() != drop_line) + "\n"
    out_dir.mkdir(parents=True, exist_ok=True)
    tag = "" if drop_line is None else "_probe"
    path = out_dir / f"{src.stem}_{duration:g}s{tag}.toml"
    path.write_text(text)
    return path


def run_loopsim(exe: str, scenario: Path) -> dict:
    """One CLI run: wall and child CPU seconds, the JSON result (or the error text)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([exe, "run", str(scenario), "--no-save", "--format", "json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = proc.communicate()   # reaps the child: its CPU time joins os.times()'s children
    wall = time.perf_counter() - t0
    return {"wall": wall, "rc": proc.returncode, "stdout": out.decode(), "stderr": err.decode()}


class ChildCpu:
    """CPU time (user + sys) of the children reaped so far."""

    @staticmethod
    def now() -> float:
        r = os.times()
        return r.children_user + r.children_system


def loopsim_summary(res: dict) -> dict:
    d = json.loads(res["stdout"])
    (p,) = d["plants"]
    st = {s["name"]: s["final"] for s in p["states"]}
    tilt = 2 * math.degrees(math.acos(min(1.0, math.hypot(st["base_qw"], st["base_qz"]))))
    vel = [abs(v) for k, v in st.items() if k.endswith("_dot")]
    return {
        "steps": p["steps"], "end_s": p["end_s"], "diverged": p["diverged"],
        "divergence": p["divergence"], "analytic_substeps": d.get("analytic_substeps"),
        "warnings": d.get("warnings", []), "inputs": [i["name"] for i in p["inputs"]],
        "base_z": st["base_z"], "base_x": st["base_x"], "base_y": st["base_y"], "tilt_deg": tilt,
        "max_joint_speed": max(vel) if vel else 0.0,
        "limit_events": p["limit_events"], "contact_slip": p["contact_slip"],
        "nan": any(not math.isfinite(v) for v in st.values()),
    }


# ---------------------------------------------------------------- MuJoCo side

def urdf_for_mujoco(urdf: Path, out_dir: Path, name: str) -> Path:
    """mujoco_drop.urdf_for_mujoco for any example-robot-data URDF: absolute mesh paths and the
    same <mujoco><compiler/> block."""
    tree = ET.parse(urdf)
    robot = tree.getroot()
    for mesh in robot.iter("mesh"):
        fn = mesh.get("filename", "")
        if not fn.startswith(md.PACKAGE_PREFIX):
            raise SystemExit(f"error: unexpected mesh path {fn!r} in {urdf}")
        mesh.set("filename", str(md.SHARE / fn[len(md.PACKAGE_PREFIX):]))
    for old in robot.findall("mujoco"):
        robot.remove(old)
    ext = ET.Element("mujoco")
    ET.SubElement(ext, "compiler", md.COMPILER)
    robot.insert(0, ext)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}_abs.urdf"
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path


def build_generic(urdf: Path, name: str, integrator: str, out_dir: Path,
                  base_start) -> mujoco.MjModel:
    """mujoco_drop.build's steps for another URDF: free joint on the root link, floor plane,
    friction 1, robot geoms against the floor only. Joint Coulomb friction (frictionloss) is set
    to 0, as loopsim's `friction = "ignore"`; the URDF's viscous damping is kept."""
    spec = mujoco.MjSpec.from_file(str(urdf_for_mujoco(urdf, out_dir, name)))
    spec.modelname = f"{name}_floating"
    base = spec.body("base_link")
    if base is None or base.parent.name != "world":
        raise SystemExit(f"error: base_link is not a child of the world in {urdf}")
    base.add_freejoint(name="root")
    base.pos = list(base_start)
    base.quat = [1.0, 0.0, 0.0, 0.0]
    for geom in spec.geoms:
        geom.friction = [md.FRICTION, geom.friction[1], geom.friction[2]]
        geom.contype, geom.conaffinity = 1, 0
    for joint in spec.joints:
        joint.frictionloss = 0.0
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
        friction=[md.FRICTION, 0.005, 0.0001], contype=1, conaffinity=1)
    spec.option.timestep = md.TIMESTEP
    spec.option.gravity = list(md.GRAVITY)
    spec.option.integrator = md.INTEGRATORS[integrator]
    return spec.compile()


def effort_limits(urdf: Path) -> dict[str, float]:
    out = {}
    for j in ET.parse(urdf).getroot().findall("joint"):
        lim = j.find("limit")
        if j.get("type") != "fixed" and lim is not None:
            out[j.get("name")] = float(lim.get("effort", "0"))
    return out


class MjRun:
    """A compiled model, the scenario's start, gains and posture in MuJoCo's joint order."""

    def __init__(self, robot: str, integrator: str, scenario: dict, inputs: list[str],
                 out_dir: Path):
        base_start = (scenario["initial"].get("base_x", 0.0), scenario["initial"].get("base_y", 0.0),
                      scenario["initial"]["base_z"])
        if robot == "Solo-12":
            # The reference run's own model (mujoco_drop.build: same URDF copy, MjSpec edits).
            assert tuple(base_start) == tuple(md.BASE_START)
            self.m, _ = md.build(integrator, out_dir / "solo12", self_collision=False)
        else:
            self.m = build_generic(ROBOTS[robot]["urdf"], ROBOTS[robot]["key"], integrator,
                                   out_dir / ROBOTS[robot]["key"], base_start)
        m = self.m
        hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges]
        if set(names) != set(inputs):
            raise SystemExit(f"error: {robot}: MuJoCo joints and loopsim inputs differ: "
                             f"{sorted(set(names) ^ set(inputs))}")
        self.names = names
        self.qadr = np.array([m.jnt_qposadr[j] for j in hinges])
        self.vadr = np.array([m.jnt_dofadr[j] for j in hinges])
        ctl = scenario["controller"]

        def per_joint(x):   # a scalar, or a list in loopsim's input order
            if isinstance(x, list):
                by = dict(zip(inputs, x))
                return np.array([by[n] for n in names], dtype=float)
            return np.full(len(names), float(x))

        self.kp, self.kd = per_joint(ctl["kp"]), per_joint(ctl["kd"])
        self.qstar = np.array([float(ctl["hold"].get(n, 0.0)) for n in names])
        self.q0 = np.array([float(scenario["initial"].get(n, 0.0)) for n in names])
        eff = effort_limits(ROBOTS[robot]["urdf"])
        self.effort = np.array([eff[n] for n in names])
        self.base_start = base_start

    def fresh(self) -> mujoco.MjData:
        d = mujoco.MjData(self.m)
        d.qpos[:3] = self.base_start
        d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        d.qpos[self.qadr] = self.q0
        d.qvel[:] = 0.0
        mujoco.mj_forward(self.m, d)
        return d

    def time_segment(self, k0: int, k1: int, stats: bool = False) -> dict:
        """Steps 0..k1 from the start; wall and CPU of steps k0..k1 (PD + mj_step)."""
        m, d = self.m, self.fresh()
        qadr, vadr, kp, kd, qs, eff = self.qadr, self.vadr, self.kp, self.kd, self.qstar, self.effort
        qfrc = d.qfrc_applied
        ncon = []
        w0 = c0 = 0.0
        for k in range(k1):
            if k == k0:
                w0, c0 = time.perf_counter(), time.process_time()
            tau = kp * (qs - d.qpos[qadr]) - kd * d.qvel[vadr]
            np.clip(tau, -eff, eff, out=tau)
            qfrc[vadr] = tau
            mujoco.mj_step(m, d)
            if stats:
                ncon.append(d.ncon)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        out = {"wall": wall, "cpu": cpu, "steps": k1 - k0}
        if stats:
            q = d.qpos[3:7]
            out.update({
                "ncon_mean": float(np.mean(ncon[k0:])), "ncon_max": int(max(ncon)),
                "base_z": float(d.qpos[2]), "base_x": float(d.qpos[0]),
                "tilt_deg": 2 * math.degrees(math.acos(min(1.0, math.hypot(q[0], q[3])))),
                "max_joint_speed": float(np.abs(d.qvel[vadr]).max()),
                "nan": bool(not np.all(np.isfinite(d.qpos))),
                "warnings": [f"{mujoco.mjtWarning(i).name}: {d.warning[i].number}"
                             for i in range(len(d.warning)) if d.warning[i].number > 0],
            })
        return out


# ---------------------------------------------------------------- the bench

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--loopsim", default="/tmp/loopsim-bench", help="the loopsim binary")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--short", type=float, default=0.05, help="short duration, s")
    ap.add_argument("--long", type=float, default=1.05, help="long duration, s")
    ap.add_argument("--out", type=Path, default=HERE / "out" / "cost")
    ap.add_argument("--markdown", type=Path, default=HERE / "cost.md")
    ap.add_argument("--json", type=Path, default=None, help="also write the raw numbers here")
    args = ap.parse_args()
    md.check_files()
    for f in (TALOS_URDF, TALOS_SRDF):
        if not f.is_file():
            raise md.MissingRobot(f"{f} is missing")
    exe = args.loopsim
    span = args.long - args.short
    k0, k1 = int(round(args.short / md.TIMESTEP)), int(round(args.long / md.TIMESTEP))
    steps = k1 - k0
    log = lambda *a: print("cost:", *a, file=sys.stderr, flush=True)  # noqa: E731

    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip()
    blob = Path(exe).read_bytes()
    facts: dict = {"robots": {}, "refused": {}, "loopsim_version": version,
                   "loopsim_binary": (exe, hashlib.sha256(blob).hexdigest()[:16],
                                      time.strftime("%Y-%m-%d %H:%M UTC",
                                                    time.gmtime(Path(exe).stat().st_mtime)))}
    configs = []          # (robot, kind, name)
    mj: dict = {}
    lsv: dict = {}

    for robot in ROBOTS:
        info = facts["robots"].setdefault(robot, {})
        # Probe: the scenario as is, and (TALOS) without `friction = "ignore"` for the record.
        for plant in ("physics", "analytic"):
            src = scenario_path(robot, plant)
            short = variant(src, args.short, args.out)
            res = run_loopsim(exe, short)
            if res["rc"] != 0:
                msg = res["stderr"].strip()
                log(f"{robot} {plant}: refused: {msg}")
                facts["refused"][(robot, plant)] = msg
                continue
            s = loopsim_summary(res)
            info.setdefault("inputs", s["inputs"])
            info[f"probe_{plant}"] = s
            lsv[(robot, plant)] = (short, variant(src, args.long, args.out))
            configs.append((robot, "loopsim", plant))
            if 'friction = "ignore"' in src.read_text():
                probe = variant(src, args.short, args.out, drop_line='friction = "ignore"')
                r = run_loopsim(exe, probe)
                info[f"without_friction_ignore_{plant}"] = (r["rc"], r["stderr"].strip())
        if "inputs" not in info:
            continue
        scen = tomllib.loads(scenario_path(robot, "physics").read_text())
        info["dof"] = 6 + len(info["inputs"])
        info["joints"] = len(info["inputs"])
        for integ in MJ_INTEGRATORS:
            log(f"{robot}: building MuJoCo model ({integ})")
            run = MjRun(robot, integ, scen, info["inputs"], args.out / "mujoco")
            mj[(robot, integ)] = run
            info[f"mj_{integ}"] = run.time_segment(k0, k1, stats=True)   # also a warm-up
            configs.append((robot, "mujoco", integ))
        m = mj[(robot, "Euler")].m
        info["mj_model"] = {"nq": m.nq, "nv": m.nv, "nbody": m.nbody, "ngeom": m.ngeom,
                            "mass": float(sum(m.body_mass))}

    # Long runs of loopsim once (untimed) for the final-state sanity record.
    for (robot, plant), (_, long) in lsv.items():
        r = run_loopsim(exe, long)
        facts["robots"][robot][f"long_{plant}"] = (loopsim_summary(r) if r["rc"] == 0
                                                   else {"error": r["stderr"].strip()})

    samples: dict = {c: {"wall": [], "cpu": []} for c in configs}
    t_start = time.perf_counter()
    for rep in range(args.repeats):
        order = configs[rep % len(configs):] + configs[:rep % len(configs)]
        for c in order:
            robot, kind, name = c
            if kind == "loopsim":
                short, long = lsv[(robot, name)]
                cpu0 = ChildCpu.now()
                a = run_loopsim(exe, short)
                cpu1 = ChildCpu.now()
                b = run_loopsim(exe, long)
                cpu2 = ChildCpu.now()
                if a["rc"] or b["rc"]:
                    raise SystemExit(f"error: {c}: {a['stderr']}{b['stderr']}")
                # The difference of the two runs is `steps` steps of simulation.
                samples[c]["wall"].append((b["wall"] - a["wall"]) / steps)
                samples[c]["cpu"].append(((cpu2 - cpu1) - (cpu1 - cpu0)) / steps)
            else:
                r = mj[(robot, name)].time_segment(k0, k1)
                samples[c]["wall"].append(r["wall"] / r["steps"])
                samples[c]["cpu"].append(r["cpu"] / r["steps"])
        log(f"repeat {rep + 1}/{args.repeats} done ({time.perf_counter() - t_start:.0f} s)")
    facts["bench_seconds"] = time.perf_counter() - t_start

    # Per step, µs.
    result = {}
    for c, s in samples.items():
        w = [x * 1e6 for x in s["wall"]]
        u = [x * 1e6 for x in s["cpu"]]
        result[c] = {"wall_med": statistics.median(w), "wall_min": min(w), "wall_max": max(w),
                     "cpu_med": statistics.median(u), "walls": w, "cpus": u}
        log(f"{c}: {result[c]['wall_med']:.1f} µs/step (wall, median; {min(w):.1f}-{max(w):.1f}),"
            f" cpu {result[c]['cpu_med']:.1f}")
    if args.json:
        args.json.write_text(json.dumps({"|".join(k): v for k, v in result.items()}, indent=1))
    args.markdown.write_text(markdown(args, facts, result, steps))
    log(f"wrote {args.markdown}")
    return 0


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def markdown(args, facts, result, steps) -> str:
    L: list[str] = []
    add = L.append
    rel = lambda p: Path(p).resolve().relative_to(ROOT)  # noqa: E731
    add("# Cost per step: loopsim's physics and twin beside MuJoCo, Solo-12 and TALOS\n")
    add("Written by `bash bench/floating/cost.sh` (bench/floating/cost.py), **all numbers from one "
        f"run** of {args.repeats} interleaved repeats (each repeat runs every configuration once, "
        "the order rotated by one per repeat); medians, with min–max over the repeats. "
        f"The machine has {os.cpu_count()} cores and is shared (a compiler was running beside "
        "it): absolute times are noisy, **compare the ratios within this one run**, not across "
        "runs.\n")
    add("## Wall time per 1 ms step (µs), and ratio to MuJoCo Euler\n")
    add("| robot | DoF | loopsim physics | loopsim twin | MuJoCo Euler | MuJoCo RK4 |")
    add("| --- | ---: | ---: | ---: | ---: | ---: |")
    for robot, info in facts["robots"].items():
        base = result.get((robot, "mujoco", "Euler"), {}).get("wall_med")
        cells = []
        for c in ((robot, "loopsim", "physics"), (robot, "loopsim", "analytic"),
                  (robot, "mujoco", "Euler"), (robot, "mujoco", "RK4")):
            r = result.get(c)
            if r is None:
                err = facts["refused"].get((robot, c[2]))
                cells.append("refused (below)" if err else "–")
                continue
            ratio = f" (×{r['wall_med'] / base:.2f})" if base else ""
            cells.append(f"**{r['wall_med']:.1f}**{ratio}<br>{r['wall_min']:.1f}–{r['wall_max']:.1f}")
        dof = info.get("dof", "?")
        add(f"| {robot} | {dof} ({info.get('joints', '?')} joints + 6) | " + " | ".join(cells) + " |")
    add("")
    add("CPU time per step (µs, median; loopsim: the child's user + sys, so it counts every "
        "thread, counted in 10 ms clock ticks per run, so ±10 µs per step; MuJoCo: this process's, "
        "single-threaded):\n")
    add("| robot | loopsim physics | loopsim twin | MuJoCo Euler | MuJoCo RK4 |")
    add("| --- | ---: | ---: | ---: | ---: |")
    for robot in facts["robots"]:
        cells = []
        for c in ((robot, "loopsim", "physics"), (robot, "loopsim", "analytic"),
                  (robot, "mujoco", "Euler"), (robot, "mujoco", "RK4")):
            r = result.get(c)
            cells.append(f"{r['cpu_med']:.1f}" if r else "–")
        add(f"| {robot} | " + " | ".join(cells) + " |")
    add("")
    add("## How it is measured\n")
    add(f"- **loopsim**: the CLI (`{facts['loopsim_version']}`, a copy of "
        "`target/release/loopsim` so that a rebuild cannot change it mid-run) runs "
        "`loopsim run SCENARIO --no-save --format json` (no recording at all) on the scenario "
        "files beside this page, one plant each: "
        + ", ".join(f"`{rel(scenario_path(r, p))}`" for r in ROBOTS for p in ("physics", "analytic"))
        + f". Each is run at {args.short:g} s and at {args.long:g} s of simulated time (copies "
        "with only `duration_s` changed and the URDF path made absolute, in "
        f"`bench/floating/out/cost/`); the cost per step is (wall({args.long:g} s) − "
        f"wall({args.short:g} s)) / {steps} steps, which takes out the process start-up, URDF "
        "and mesh loading, hull building and set-up. It still includes what loopsim does per "
        "step besides stepping the plant: the controller, the in-memory samples of every state "
        "and the metrics computed from them at the end. loopsim prints no timing of its own.")
    add(f"- **MuJoCo**: in the same Python process, the same simulated segment: a run from t = 0, "
        f"timing steps {int(round(args.short / md.TIMESTEP))}–{int(round(args.long / md.TIMESTEP))} "
        "(the fall and the landing are inside it, as for loopsim). Only the loop is timed: "
        "τ = clip(Kp (q* − q) − Kd q̇, ±effort) in NumPy, written into `qfrc_applied`, then "
        "`mj_step`; model compilation and `MjData` creation are outside. The gains, posture, "
        "start and effort limits are the scenario's and the URDF's. Single-threaded "
        "(`OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1`; MuJoCo's stepping has no threads of its "
        "own).")
    add("- Solo-12's MuJoCo model is `mujoco_drop.build()` itself (the reference run of "
        "`results.md`); TALOS's is built by the same steps in `cost.py` (`build_generic`): the "
        "URDF importer on a copy with absolute mesh paths and the same `<compiler>` block, a free "
        "joint on `base_link`, a floor plane, friction 1, robot geoms against the floor only, "
        "and the joints' `frictionloss` set to 0 to match loopsim's `friction = \"ignore\"` (the "
        "URDF's viscous damping, 0.5–1 N·m·s/rad on torso, head, arms and grippers, is kept on "
        "both). MuJoCo's contact is its soft default (solref 0.02 s), loopsim's physics rapier's "
        "rigid contact, the twin a compliant floor (k 1e5 N/m, c 500 N·s/m) at each hull's "
        "deepest vertex: the three do not do the same contact work per step.")
    add("")
    add("## The runs behind the numbers\n")
    for robot, info in facts["robots"].items():
        add(f"### {robot}\n")
        if "mj_model" in info:
            mm = info["mj_model"]
            add(f"- MuJoCo model: nq {mm['nq']}, nv {mm['nv']}, {mm['nbody']} bodies, "
                f"{mm['ngeom']} geoms (floor included), mass {mm['mass']:.3f} kg.")
        for plant in ("physics", "analytic"):
            err = facts["refused"].get((robot, plant))
            if err:
                add(f"- loopsim {plant}: **refused**:\n\n```\n{err}\n```\n")
                continue
            p = info.get(f"probe_{plant}")
            lg = info.get(f"long_{plant}", {})
            if p is None:
                continue
            label = "physics (rapier)" if plant == "physics" else "twin"
            if plant == "analytic":
                add(f"- loopsim twin: **{p['analytic_substeps']} RK4 substep(s) per 1 ms step** "
                    "(chosen by the twin for its contact stiffness, `analytic_substeps` of the "
                    "JSON), so "
                    + (f"{result[(robot, 'loopsim', 'analytic')]['wall_med'] / p['analytic_substeps']:.0f}"
                       if (robot, 'loopsim', 'analytic') in result else "?")
                    + " µs per substep (4 dynamics evaluations and the contact pass each); "
                    "contacts: the twin has one point per collision shape, loopsim does not "
                    "report how many are active (nor does it report the physics' contact count "
                    "outside the recording).")
            if "error" in lg:
                add(f"- loopsim {label} at {args.long:g} s: error: `{lg['error']}`")
            else:
                add(f"- loopsim {label} at t = {args.long:g} s: base z {lg['base_z']:.4f} m, "
                    f"x {lg['base_x']:+.4f} m, tilt {lg['tilt_deg']:.2f}°, fastest joint "
                    f"{lg['max_joint_speed']:.3f} rad/s, diverged {lg['diverged']}"
                    + (f" ({lg['divergence']})" if lg['divergence'] else "")
                    + (", **NaN in the final state**" if lg["nan"] else "")
                    + (f", limit events: " + ", ".join(
                        f"{e['joint']} at its {'upper' if e['upper'] else 'lower'} limit "
                        f"{e['limit']:g} (t = {e['time_s']:g} s)" for e in lg["limit_events"])
                       if lg["limit_events"] else "")
                    + (f", contact slip above 1 mm/s in {lg['contact_slip']['above_percent']:.0f}% "
                       f"of the samples (peak {lg['contact_slip']['peak_m_s']:.2f} m/s)"
                       if lg.get("contact_slip") else "")
                    + ".")
        for integ in MJ_INTEGRATORS:
            s = info.get(f"mj_{integ}")
            if s:
                add(f"- MuJoCo {integ} at t = {args.long:g} s: base z {s['base_z']:.4f} m, x "
                    f"{s['base_x']:+.4f} m, tilt {s['tilt_deg']:.2f}°, fastest joint "
                    f"{s['max_joint_speed']:.3f} rad/s; contacts per step {s['ncon_mean']:.1f} "
                    f"on average over the timed steps (max {s['ncon_max']})"
                    + (", **NaN**" if s["nan"] else "")
                    + (f"; warnings: {', '.join(s['warnings'])}" if s["warnings"] else "") + ".")
        w = info.get("probe_physics", {}).get("warnings", [])
        if w:
            add(f"- loopsim prints {len(w)} warning(s) at load:\n")
            add("```")
            for x in w:
                add(x.replace(str(ROOT) + "/", ""))
            add("```")
        for plant in ("physics", "analytic"):
            x = info.get(f"without_friction_ignore_{plant}")
            if x:
                add(f"- Without `friction = \"ignore\"` the {plant} scenario is refused "
                    f"(exit {x[0]}):\n")
                add("```")
                add(x[1].replace(str(ROOT) + "/", ""))
                add("```")
        add("")
    add("## Versions and machine\n")
    exe, sha, mtime = facts["loopsim_binary"]
    head, dirty = git_head()
    add(f"- loopsim: `{facts['loopsim_version']}`, `{exe}`, a copy of this tree's "
        f"`target/release/loopsim` (file dated {mtime}, sha256 {sha}…); the tree was at commit "
        f"`{head}`" + (" with uncommitted changes under src/ (work in progress beside this "
                       "bench), so the binary may hold some of them" if dirty else ""))
    add(f"- MuJoCo {mujoco.__version__} (PyPI, pinned), NumPy {np.__version__}, Python "
        f"{platform.python_version()}")
    add("- Robots: example-robot-data 6.0.0 (`scripts/setup.sh`): "
        f"`{rel(md.URDF)}`, `{rel(TALOS_URDF)}` (postures from their SRDFs: Solo `standing`, "
        "TALOS `half_sitting`, the grippers, not in it, at 0)")
    add(f"- Machine: {cpu_model()}, {os.cpu_count()} cores, {platform.system()} "
        f"{platform.release()}; shared with a compiler during the run, so noisy; the bench "
        f"took {facts['bench_seconds']:.0f} s for {args.repeats} repeats")
    return "\n".join(L) + "\n"


def git_head() -> tuple[str, bool]:
    def git(*a):
        return subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True,
                              text=True).stdout.strip()
    try:
        return git("rev-parse", "--short", "HEAD"), bool(git("status", "--porcelain", "src"))
    except OSError:
        return "?", False


if __name__ == "__main__":
    try:
        sys.exit(main())
    except md.MissingRobot as err:
        print(f"error: {err}\n  help: run `bash scripts/setup.sh` (it installs "
              "example-robot-data under target/published-robots/)", file=sys.stderr)
        sys.exit(2)
