"""The accuracy-vs-cost table of the peer benchmark: rows, the matching summary, the machine,
and the markdown and CSV writers."""

import csv
import datetime
import os
import platform
import subprocess

import numpy as np

CSV_FIELDS = [
    "run", "engine", "integrator", "dt_s", "steps", "max_abs_dtheta_rad",
    "steps_per_s_compiled", "steps_per_s_python", "wall_ms_per_sim_s_compiled",
]


def loopsim_rows(run):
    """The loopsim rows of one run in the table's form (timed in-process in Rust)."""
    rows = []
    for r in run["rows"]:
        rows.append({
            "engine": "loopsim " + r["plant"],
            "integrator": r["integrator"],
            "dt_s": r["dt_s"],
            "steps": r["steps"],
            "steps_per_s_compiled": r["steps_per_s"],
            "steps_per_s_python": None,
            "theta": np.array(r["theta"]),
            "substeps": r["solver_iterations"] if r["plant"] == "physics" else 1,
        })
    return rows


def add_errors(run, rows):
    """max |θ − θ_ref| over every control sample, and the wall time per simulated second."""
    ref = np.array(run["reference_theta"])
    for r in rows:
        if r["theta"].shape != ref.shape:
            raise ValueError(f"{r['engine']} {r['integrator']}: {r['theta'].size} samples, "
                             f"the reference has {ref.size}")
        r["max_abs_dtheta_rad"] = float(np.max(np.abs(r["theta"] - ref)))
        r["wall_ms_per_sim_s_compiled"] = (
            1e3 * r["steps"] / r["steps_per_s_compiled"] / run["duration_s"])
    return rows


def _fmt(v, spec):
    return "—" if v is None else format(v, spec)


def markdown_table(rows):
    head = ("| engine | integrator | dt (ms) | max \\|Δθ\\| (rad) | steps/s, compiled loop "
            "| steps/s, Python loop | wall ms per simulated s (compiled) |\n"
            "|---|---|---:|---:|---:|---:|---:|\n")
    lines = [
        f"| {r['engine']} | {r['integrator']} | {r['dt_s'] * 1e3:g} "
        f"| {r['max_abs_dtheta_rad']:.2e} | {_fmt(r['steps_per_s_compiled'], ',.0f')} "
        f"| {_fmt(r['steps_per_s_python'], ',.0f')} | {r['wall_ms_per_sim_s_compiled']:.2f} |"
        for r in rows
    ]
    return head + "\n".join(lines) + "\n"


def _wall_python(r, duration_s):
    return 1e3 * r["steps"] / r["steps_per_s_python"] / duration_s


def _cheapest(rows):
    return min(rows, key=lambda r: r["wall_ms_per_sim_s_compiled"]) if rows else None


def summary(run, rows):
    """The issue's line: loopsim's physics at the step that matches MuJoCo Euler's error at
    dt = 1 ms, and its cost ratio to MuJoCo Euler per simulated second; then the converse (the
    MuJoCo Euler step that matches loopsim's physics at dt = 1 ms). Both on the measured grid."""
    euler = [r for r in rows if r["engine"].startswith("MuJoCo") and r["integrator"] == "Euler"]
    e1 = next(r for r in euler if r["dt_s"] == run["control_period_s"])
    physics = [r for r in rows if r["engine"] == "loopsim physics"]
    duration = run["duration_s"]
    lines = [f"MuJoCo Euler at dt = {e1['dt_s'] * 1e3:g} ms: max |Δθ| = "
             f"{e1['max_abs_dtheta_rad']:.2e} rad, {e1['wall_ms_per_sim_s_compiled']:.2f} ms "
             f"wall per simulated s in C (rollout), {_wall_python(e1, duration):.2f} ms in a "
             f"Python loop."]
    for label, pool in [("bundled setting, 4 substeps", [r for r in physics if r["substeps"] == 4]),
                        ("any measured setting", physics)]:
        ok = [r for r in pool if r["max_abs_dtheta_rad"] <= e1["max_abs_dtheta_rad"]]
        best = _cheapest(ok)
        if best is None:
            lines.append(f"loopsim physics ({label}): no row reaches that error (best "
                         f"{min(r['max_abs_dtheta_rad'] for r in pool):.2e} rad).")
            continue
        w = best["wall_ms_per_sim_s_compiled"]
        lines.append(
            f"loopsim physics ({label}), cheapest row at least as accurate: dt = "
            f"{best['dt_s'] * 1e3:g} ms, {best['integrator']} "
            f"({best['max_abs_dtheta_rad']:.2e} rad): {w:.2f} ms wall per "
            f"simulated s, i.e. **{e1['wall_ms_per_sim_s_compiled'] / w:.2f}× MuJoCo Euler's "
            f"speed (rollout)**, {_wall_python(e1, duration) / w:.2f}× (Python loop).")
    base = next((r for r in physics if r["substeps"] == 4 and r["dt_s"] == e1["dt_s"]), None)
    if base is not None:
        ok = [r for r in euler if r["max_abs_dtheta_rad"] <= base["max_abs_dtheta_rad"]]
        m = _cheapest(ok)
        lines.append(
            "Converse: loopsim physics at dt = 1 ms (4 substeps) has "
            f"{base['max_abs_dtheta_rad']:.2e} rad; " + (
                f"MuJoCo Euler first reaches that at dt = {m['dt_s'] * 1e3:g} ms "
                f"({m['max_abs_dtheta_rad']:.2e} rad, {m['wall_ms_per_sim_s_compiled']:.2f} ms "
                f"wall per simulated s in C): loopsim is "
                f"{m['wall_ms_per_sim_s_compiled'] / base['wall_ms_per_sim_s_compiled']:.2f}× "
                "its speed at that accuracy." if m else
                "no measured MuJoCo Euler step reaches it."))
    return lines


def _command(args):
    try:
        return subprocess.run(args, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine():
    """What the numbers were measured on, for the report's header."""
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": f"{cpu}, {os.cpu_count()} logical cores",
        "os": f"{platform.system()} {platform.release()}",
        "load": f"{load:.2f}",
        "python": platform.python_version(),
        "rustc": _command(["rustc", "--version"]),
        "commit": _command(["git", "describe", "--always", "--dirty"]),
    }


def write_csv(path, tables):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for run_name, rows in tables:
            for r in rows:
                w.writerow({**r, "run": run_name})
