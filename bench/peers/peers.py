"""Peer benchmark: the cart-pole of loopsim's urdf/cart_pendulum.urdf in MuJoCo beside loopsim's
own rows (written by `cargo run --release --example peer_cartpole`), each against one RK4
reference, as an accuracy-vs-cost table. Run through bench/peers/run.sh; see README.md there.
"""

import argparse
import sys

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11 (run.sh installs tomli there)
    import tomli as tomllib

import mujoco
import numpy as np

import mujoco_side
import report

MUJOCO_DT_S = [1e-3, 5e-4, 2.5e-4, 1e-4]

# MuJoCo RK4 at the smallest step must agree with loopsim's RK4 reference to this, rad: both
# integrate the same equations to ~1e-12 rad there (measured 4e-12 on the release, 2e-15 on the
# LQR run), while a parameter off by 1e-6 relative already moves θ by more over 5 s.
AGREEMENT_RAD = 1e-8

TITLES = {
    "release": "Passive release from θ₀ = {theta0} rad, {duration:g} s",
    "lqr": "LQR balance from θ₀ = {theta0} rad, {duration:g} s",
}


def mujoco_rows(run, repeats):
    rows = []
    for integrator in mujoco_side.INTEGRATORS:
        for dt in MUJOCO_DT_S:
            print(f"mujoco: {run['name']} {integrator} dt = {dt * 1e3:g} ms", file=sys.stderr)
            rows.append(mujoco_side.timed_row(run, integrator, dt, repeats))
    return rows


def check_agreement(run, rows):
    """The independent check of the parameters: MuJoCo's RK4 at its smallest step against
    loopsim's RK4 reference."""
    rk4 = min((r for r in rows if r["integrator"] == "RK4" and r["engine"].startswith("MuJoCo")),
              key=lambda r: r["dt_s"])
    if rk4["max_abs_dtheta_rad"] > AGREEMENT_RAD:
        raise mujoco_side.ModelMismatch(
            f"{run['name']}: MuJoCo RK4 at dt = {rk4['dt_s']} s differs from loopsim's RK4 "
            f"reference by {rk4['max_abs_dtheta_rad']:.3e} rad (> {AGREEMENT_RAD:g}): the two "
            "models are not the same cart-pole")
    return rk4


def run_section(run, repeats):
    """The table, summary and CSV rows of one run."""
    rows = report.add_errors(run, mujoco_rows(run, repeats) + report.loopsim_rows(run))
    rk4 = check_agreement(run, rows)
    theta0 = run["x0"][run["state_names"].index("theta")]
    physics_theta0 = run["physics_x0"][run["state_names"].index("theta")]
    title = TITLES.get(run["name"], run["name"]).format(theta0=theta0, duration=run["duration_s"])
    text = [f"## {title}", "",
            f"Scenario `{run['scenario']}`, controller: {run['controller']}, every "
            f"{run['control_period_s'] * 1e3:g} ms with zero-order hold. Reference: loopsim's "
            f"analytic model (RK4) at dt = {run['reference_dt_s'] * 1e3:g} ms; MuJoCo RK4 at "
            f"dt = {rk4['dt_s'] * 1e3:g} ms agrees with it to {rk4['max_abs_dtheta_rad']:.1e} rad. "
            f"The physics plant starts from θ = {physics_theta0!r} "
            f"({'exact' if physics_theta0 == theta0 else 'f32-rounded'}).", "",
            report.markdown_table(rows)]
    text += ["- " + line for line in report.summary(run, rows)]
    return "\n".join(text) + "\n", rows


def header(info, loopsim, repeats):
    return "\n".join([
        "# Peer benchmark: loopsim and MuJoCo on the cart-pole", "",
        f"Measured {info['date']} on {info['cpu']} ({info['os']}, load average "
        f"{info['load']} at the start), loopsim `{info['commit']}` ({info['rustc']}, release), "
        f"MuJoCo {mujoco.__version__} (Python {info['python']}, NumPy {np.__version__}). "
        f"Rerun with `bash bench/peers/run.sh`; what the columns mean is in README.md.", "",
        f"Wall times are the best of at least {repeats} (MuJoCo) and {loopsim['repeats']} "
        "(loopsim) repeats of the whole 5 s run, timed in-process (rows shorter than 0.3 s "
        "repeat until 0.3 s were timed). *Compiled loop*: loopsim's closed loop "
        "in Rust (plant steps and the controller), MuJoCo's `rollout` stepping in C (replaying "
        "the closed loop's controls). *Python loop*: `mj_step` called from Python with the "
        "controller in Python. A step is one call of the engine's step at dt.", ""])


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--loopsim", required=True, help="the TOML written by the peer_cartpole example")
    p.add_argument("--repeats", type=int, default=5, help="timed repeats per MuJoCo row")
    p.add_argument("--markdown", required=True, help="where to write the report")
    p.add_argument("--csv", required=True, help="where to write the rows")
    args = p.parse_args()
    with open(args.loopsim, "rb") as f:
        loopsim = tomllib.load(f)
    sections, tables = [], []
    for run in loopsim["runs"]:
        text, rows = run_section(run, args.repeats)
        sections.append(text)
        tables.append((run["name"], rows))
    doc = header(report.machine(), loopsim, args.repeats) + "\n" + "\n".join(sections)
    print(doc)
    with open(args.markdown, "w") as f:
        f.write(doc)
    report.write_csv(args.csv, tables)


if __name__ == "__main__":
    try:
        main()
    except mujoco_side.ModelMismatch as e:
        sys.exit(f"error: {e}")
