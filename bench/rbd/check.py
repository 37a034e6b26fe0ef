#!/usr/bin/env python3
"""Checks loopsim's generic URDF model (issue 17) against Pinocchio's forward dynamics.

loopsim's `examples/urdf_dynamics.rs` prints one JSON object per URDF:
    {"urdf": path, "gravity_m_s2": g,
     "joints": [{"name": str, "kind": "revolute"|"prismatic", "damping": float}, ...],
     "samples": [{"q": [...], "qd": [...], "tau": [...], "qdd": [...]}, ...]}
with the joints in loopsim's order, tau the generalised force on every moving joint (N or N·m)
and qdd loopsim's acceleration (m/s² or rad/s²) including the viscous term −damping·qd.

For every sample this computes Pinocchio's articulated-body forward dynamics (Featherstone,
"Rigid Body Dynamics Algorithms", 2008, Table 7.1)
    q̈_pin = ABA(q, q̇, τ − b ⊙ q̇),   gravity (0, 0, −g)
on Pinocchio's own model of the same URDF file, and compares it with loopsim's q̈ joint by joint:
    abs = |q̈_loopsim − q̈_pin|,  rel = abs / max(1, |q̈_pin|).
As a floor for what two correct codes can disagree by, it also solves M(q) q̈ = τ − b ⊙ q̇ −
h(q, q̇) with Pinocchio's CRBA and RNEA (a second algorithm on the same model).

Joints are mapped by name. Pinocchio stores a continuous joint's position as (cos q, sin q)
(nq = 2, nv = 1) and a revolute or prismatic one as q (nq = 1); its configuration vector is
built from `pinocchio.neutral` and filled per joint at `model.joints[id].idx_q`, velocities and
forces at `idx_v`.

Subcommands:
    check.py eligible URDF            exit 0 if Pinocchio and this check can take the URDF
    check.py strip URDF OUT           write the URDF without its <loop_closure> elements
    check.py selftest URDF --samples N --seed S
                                      print the JSON above computed by Pinocchio itself (to test
                                      this script before loopsim's example exists)
    check.py compare --markdown OUT.md --tol REL JSON...
                                      compare every file, print and write the table, exit 1 if
                                      any URDF fails
"""

import argparse
import datetime
import json
import math
import os
import platform
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

# Joint types whose motion loopsim's generic model and this check both cover.
TREE_JOINTS = {"fixed", "revolute", "continuous", "prismatic"}
# The name run.sh gives a URDF's copy without its <loop_closure> elements.
TREE_SUFFIX = ".tree.urdf"


def eligibility(urdf_path):
    """Why the URDF cannot be checked, or None. Notes (e.g. ignored loop closures) as a list."""
    root = ET.parse(urdf_path).getroot()
    notes = []
    children = {}
    for joint in root.findall("joint"):
        kind = joint.get("type")
        if kind not in TREE_JOINTS:
            return f"joint `{joint.get('name')}` is of type {kind}", notes
        child = joint.find("child").get("link")
        if child in children:
            return f"link `{child}` is the child of two joints (not a tree)", notes
        children[child] = joint.get("name")
        if kind != "fixed" and joint.find("mimic") is not None:
            # loopsim's q̈ is of the independent joints (reduced coordinates); Pinocchio's ABA
            # has every joint free. tests/suite/rigid.rs checks mimics against the hand-written
            # equation instead.
            return f"joint `{joint.get('name')}` has a <mimic> (Pinocchio's ABA has none)", notes
    loops = root.findall("loop_closure")
    if loops:
        notes.append(f"has {len(loops)} `<loop_closure>` element(s): check its tree part "
                     f"(check.py strip)")
    if urdf_path.endswith(TREE_SUFFIX):
        notes.append(f"the tree part of urdf/{os.path.basename(urdf_path)[:-len(TREE_SUFFIX)]}.urdf "
                     "(`<loop_closure>` elements removed; Pinocchio's model is the same with them)")
    return None, notes


def strip_loop_closures(urdf_path, out_path):
    """Writes the URDF without its <loop_closure> elements (the tree part) to `out_path`.

    loopsim's model applies the closures (its q̈ is then constrained), Pinocchio's URDF parser
    ignores them; the copy gives both the same tree. This checks that Pinocchio's models of the
    original and of the copy are the same (joints, placements, inertias), i.e. that it ignored
    them indeed.
    """
    tree = ET.parse(urdf_path)
    root = tree.getroot()
    for e in root.findall("loop_closure"):
        root.remove(e)
    tree.write(out_path, encoding="unicode", xml_declaration=True)
    a, b = pin.buildModelFromUrdf(urdf_path), pin.buildModelFromUrdf(out_path)
    same = (list(a.names) == list(b.names)
            and all(a.jointPlacements[j].isApprox(b.jointPlacements[j], 0.0) for j in range(a.njoints))
            and all(np.array_equal(a.inertias[j].toDynamicParameters(), b.inertias[j].toDynamicParameters())
                    for j in range(a.njoints)))
    if not same:
        raise SystemExit(f"{urdf_path}: Pinocchio's model changes without the <loop_closure> elements")


def load_model(urdf_path, gravity_m_s2):
    """Pinocchio's fixed-base model of the URDF, with gravity (0, 0, −g), and the damping it read.

    The model's own damping and armature are zeroed so that ABA is the rigid-body dynamics alone
    (this script applies −b q̇ itself, from loopsim's JSON).
    """
    model = pin.buildModelFromUrdf(urdf_path)
    model.gravity.linear = np.array([0.0, 0.0, -gravity_m_s2])
    damping = {model.names[j]: float(model.damping[model.joints[j].idx_v])
               for j in range(1, model.njoints)}
    # Coulomb friction as Pinocchio read it, applied below as loopsim's twin states it.
    load_model.friction = {model.names[j]: float(model.friction[model.joints[j].idx_v])
                           for j in range(1, model.njoints)}
    if np.any(np.asarray(model.armature) != 0.0):
        raise SystemExit(f"{urdf_path}: Pinocchio read a non-zero armature; URDF has none")
    model.damping = np.zeros(model.nv)
    return model, damping


def joint_kind(jmodel):
    """'revolute' or 'prismatic' from Pinocchio's joint model name."""
    short = jmodel.shortname()
    if short.startswith("JointModelR"):
        return "revolute"
    if short.startswith("JointModelP"):
        return "prismatic"
    raise SystemExit(f"unexpected Pinocchio joint model {short}")


def joint_map(model, joints, urdf_path):
    """Pinocchio joint ids in loopsim's order; exits on any mismatch of names, kinds or DoF."""
    problems = []
    ids = []
    for j in joints:
        if not model.existJointName(j["name"]):
            problems.append(f"loopsim joint `{j['name']}` is not a Pinocchio joint")
            continue
        jid = model.getJointId(j["name"])
        ids.append(jid)
        if joint_kind(model.joints[jid]) != j["kind"]:
            problems.append(f"`{j['name']}`: loopsim says {j['kind']}, Pinocchio "
                            f"{model.joints[jid].shortname()}")
    if len(joints) != model.nv:
        problems.append(f"loopsim has {len(joints)} moving joints, Pinocchio nv = {model.nv}")
    if problems:
        raise SystemExit(f"{urdf_path}: " + "; ".join(problems))
    return ids


def to_pinocchio(model, ids, q, qd, tau):
    """Pinocchio's (q, v, τ) from loopsim's per-joint coordinates."""
    q_pin = pin.neutral(model)
    v_pin = np.zeros(model.nv)
    tau_pin = np.zeros(model.nv)
    for k, jid in enumerate(ids):
        jm = model.joints[jid]
        if jm.nq == 2:  # continuous: (cos q, sin q)
            q_pin[jm.idx_q:jm.idx_q + 2] = (math.cos(q[k]), math.sin(q[k]))
        else:
            q_pin[jm.idx_q] = q[k]
        v_pin[jm.idx_v] = qd[k]
        tau_pin[jm.idx_v] = tau[k]
    return q_pin, v_pin, tau_pin


def from_pinocchio(model, ids, a_pin):
    """Per-joint accelerations in loopsim's order."""
    return np.array([a_pin[model.joints[jid].idx_v] for jid in ids])


def forward(model, data, q_pin, v_pin, tau_pin):
    """(ABA, CRBA-and-RNEA) accelerations in Pinocchio's order."""
    a_aba = pin.aba(model, data, q_pin, v_pin, tau_pin).copy()
    mass = pin.crba(model, data, q_pin)
    mass = np.triu(mass) + np.triu(mass, 1).T  # CRBA fills the upper triangle
    bias = pin.nonLinearEffects(model, data, q_pin, v_pin)
    return a_aba, np.linalg.solve(mass, tau_pin - bias)


def compare_one(doc):
    """Errors of loopsim's q̈ against Pinocchio for one JSON document (a dict of figures)."""
    urdf_path = doc["urdf"]
    model, pin_damping = load_model(urdf_path, doc["gravity_m_s2"])
    data = model.createData()
    joints = doc["joints"]
    ids = joint_map(model, joints, urdf_path)
    damping = np.array([j["damping"] for j in joints])
    damping_diff = max((abs(j["damping"] - pin_damping[j["name"]]) for j in joints), default=0.0)
    worst = {"rel": -1.0}
    max_abs = max_rel = floor_rel = 0.0
    for i, s in enumerate(doc["samples"]):
        qd = np.array(s["qd"])
        # The regularised friction law −F tanh(q̇ / v_s) that urdf_dynamics prints q̈ with, with
        # Pinocchio's F (the twin's default applies F as a stick–slip impulse after each step).
        friction = np.array([load_model.friction[j["name"]] for j in joints])
        v_s = doc.get("friction_velocity", 1e-3)
        tau = np.array(s["tau"]) - damping * qd - friction * np.tanh(qd / v_s)
        q_pin, v_pin, tau_pin = to_pinocchio(model, ids, s["q"], qd, tau)
        a_aba, a_crba = forward(model, data, q_pin, v_pin, tau_pin)
        ref = from_pinocchio(model, ids, a_aba)
        err = np.abs(np.array(s["qdd"]) - ref)
        rel = err / np.maximum(1.0, np.abs(ref))
        floor_rel = max(floor_rel, float(np.max(np.abs(a_aba - a_crba) / np.maximum(1.0, np.abs(a_aba)))))
        max_abs = max(max_abs, float(err.max()))
        max_rel = max(max_rel, float(rel.max()))
        if rel.max() > worst["rel"]:
            worst = {"rel": float(rel.max()), "index": i, "sample": s, "qdd_pinocchio": ref.tolist()}
    return {"urdf": urdf_path, "dof": model.nv, "samples": len(doc["samples"]),
            "joints": [j["name"] for j in joints], "max_abs": max_abs, "max_rel": max_rel,
            "floor_rel": floor_rel, "damping_diff": damping_diff, "worst": worst}


def selftest_doc(urdf_path, samples, seed, gravity_m_s2=9.81):
    """The JSON loopsim's example prints, computed by Pinocchio itself, to test this script.

    Its q̈ comes from the CRBA + RNEA solve (not ABA, which `compare` uses) plus −b q̇, and its
    joints are listed in the reverse of Pinocchio's order, so that `compare` has a real mapping
    to make and a real (rounding-level) difference to find.
    """
    model, damping = load_model(urdf_path, gravity_m_s2)
    data = model.createData()
    rng = np.random.default_rng(seed)
    ids = list(range(model.njoints - 1, 0, -1))
    joints = [{"name": model.names[j], "kind": joint_kind(model.joints[j]),
               "damping": damping[model.names[j]]} for j in ids]
    b = np.array([j["damping"] for j in joints])
    out = []
    for _ in range(samples):
        q = rng.uniform(-math.pi, math.pi, model.nv)
        qd = rng.uniform(-5.0, 5.0, model.nv)
        tau = rng.uniform(-10.0, 10.0, model.nv)
        q_pin, v_pin, tau_pin = to_pinocchio(model, ids, q, qd, tau - b * qd)
        qdd = from_pinocchio(model, ids, forward(model, data, q_pin, v_pin, tau_pin)[1])
        out.append({"q": q.tolist(), "qd": qd.tolist(), "tau": tau.tolist(), "qdd": qdd.tolist()})
    return {"urdf": urdf_path, "gravity_m_s2": gravity_m_s2, "joints": joints, "samples": out}


def verdict(r, tol):
    """'pass' or why not."""
    if r["damping_diff"] > 0.0:
        return f"FAIL (damping differs by {r['damping_diff']:.3g})"
    return "pass" if r["max_rel"] <= tol else "FAIL"


def markdown(results, notes, tol, header):
    """The results table and, for any failure, its worst sample."""
    lines = [header, "",
             f"Tolerance: max relative error |Δq̈| / max(1, |q̈|) ≤ {tol:g} per joint and sample. "
             "*Pinocchio floor*: the same relative difference between Pinocchio's own ABA and its "
             "CRBA + RNEA solve, what two correct algorithms differ by in rounding.", "",
             "| URDF | DoF | samples | max abs error (m/s², rad/s²) | max rel error | "
             "Pinocchio floor (rel) | result | Pinocchio | notes |",
             "|---|---:|---:|---:|---:|---:|---|---|---|"]
    for r in results:
        note = "; ".join(notes.get(r["urdf"], []))
        lines.append(f"| `{r['urdf']}` | {r['dof']} | {r['samples']} | {r['max_abs']:.2e} | "
                     f"{r['max_rel']:.2e} | {r['floor_rel']:.2e} | {verdict(r, tol)} | "
                     f"{pin.__version__} | {note} |")
    for r in results:
        if verdict(r, tol) != "pass":
            w = r["worst"]
            lines += ["", f"Worst sample of `{r['urdf']}` (#{w['index']}, joints {r['joints']}):",
                      "", "```", json.dumps({**w["sample"], "qdd_pinocchio": w["qdd_pinocchio"]}),
                      "```"]
    return "\n".join(lines) + "\n"


def cmd_compare(args):
    notes = {}
    results = []
    for path in args.json:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        reason, n = eligibility(doc["urdf"])
        if reason:
            raise SystemExit(f"{path}: {doc['urdf']} cannot be checked: {reason}")
        if not doc["joints"]:
            # A published file with no moving joint (a quadrotor's body alone): no q̈ to compare.
            print(f"rbd: skipping {doc['urdf']}: no moving joint", file=sys.stderr)
            continue
        notes[doc["urdf"]] = n
        results.append(compare_one(doc))
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    header = (f"# loopsim's generic URDF model against Pinocchio\n\n"
              f"Measured {stamp} on {platform.node() or 'this machine'}, Pinocchio "
              f"{pin.__version__} (Python {platform.python_version()}, NumPy {np.__version__})"
              f"{', loopsim ' + args.loopsim if args.loopsim else ''}. "
              f"Rerun with `bash bench/rbd/run.sh`; README.md says what is compared.")
    text = markdown(results, notes, args.tol, header)
    print(text, end="")
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text)
    return 0 if all(verdict(r, args.tol) == "pass" for r in results) else 1


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("eligible")
    e.add_argument("urdf")
    t = sub.add_parser("strip")
    t.add_argument("urdf")
    t.add_argument("out")
    s = sub.add_parser("selftest")
    s.add_argument("urdf")
    s.add_argument("--samples", type=int, default=100)
    s.add_argument("--seed", type=int, default=1)
    c = sub.add_parser("compare")
    c.add_argument("json", nargs="+")
    c.add_argument("--tol", type=float, required=True)
    c.add_argument("--markdown")
    c.add_argument("--loopsim", help="loopsim's version, for the header")
    args = p.parse_args()
    if args.cmd == "eligible":
        reason, notes = eligibility(args.urdf)
        print(reason or "; ".join(notes) or "ok")
        return 1 if reason else 0
    if args.cmd == "strip":
        strip_loop_closures(args.urdf, args.out)
        return 0
    if args.cmd == "selftest":
        json.dump(selftest_doc(args.urdf, args.samples, args.seed), sys.stdout)
        print()
        return 0
    return cmd_compare(args)


if __name__ == "__main__":
    sys.exit(main())
