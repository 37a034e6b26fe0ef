#!/usr/bin/env bash
# Scaling benchmark (issue 32, item 5): wall ms per simulated second of loopsim's analytic twin and
# physics plant (1 and 4 substeps) beside MuJoCo (Euler, RK4) on planar chains and branched trees
# of n = 2 … 64 links, passive release, 1 ms steps, medians of interleaved repeats; and loopsim's
# q̈ of the same URDFs against Pinocchio's ABA. Writes bench/scaling/results.md, prints it.
#
#   bash bench/scaling/run.sh                       # from anywhere in the repository
#   LOOPSIM=/path/to/loopsim URDF_DYNAMICS=/path/to/urdf_dynamics bash bench/scaling/run.sh
#   bash bench/scaling/run.sh --repeats 9           # extra arguments go to bench.py (--help)
#
# No cargo: it times already-built release binaries. It copies target/release/loopsim to
# $LOOPSIM (default /tmp/loopsim-scaling) and target/release/examples/urdf_dynamics to
# $URDF_DYNAMICS (default /tmp/urdf_dynamics-scaling) unless they exist, so that a rebuild of the
# tree cannot swap a binary mid-run (build them once with `cargo build --release --bin loopsim
# --example urdf_dynamics`). The Python side has its own venv, bench/scaling/.venv (pinned
# MuJoCo, Pinocchio and NumPy), created if missing. Takes about 6 minutes on 2 cores.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
mujoco_version="4.0.1"
pin_version="4.1.0"
numpy_version="2.4.6"
venv="$here/.venv"
py="$venv/bin/python"
loopsim="${LOOPSIM:-/tmp/loopsim-scaling}"
dynamics="${URDF_DYNAMICS:-/tmp/urdf_dynamics-scaling}"

copy_binary() {   # $1 destination, $2 the tree's build, $3 what to build
    if [ -x "$1" ]; then return; fi
    if [ ! -x "$2" ]; then
        echo "error: no binary at $1 nor at ${2#"$root"/}" >&2
        echo "  help: build it once (\`cargo build --release $3\`), or set the variable to a built one" >&2
        exit 2
    fi
    echo "scaling: copying ${2#"$root"/} to $1" >&2
    cp -p "$2" "$1"
}
copy_binary "$loopsim" "$root/target/release/loopsim" "--bin loopsim"
copy_binary "$dynamics" "$root/target/release/examples/urdf_dynamics" "--example urdf_dynamics"

if [ ! -x "$py" ]; then
    echo "scaling: creating $venv" >&2
    python3 -m venv "$venv"
fi
have="import mujoco, pinocchio, numpy, sys; sys.exit(not (mujoco.__version__ == '$mujoco_version' and pinocchio.__version__ == '$pin_version' and numpy.__version__ == '$numpy_version'))"
if ! "$py" -c "$have" 2>/dev/null; then
    echo "scaling: installing mujoco==$mujoco_version pin==$pin_version numpy==$numpy_version into $venv" >&2
    "$py" -m pip install --quiet --disable-pip-version-check \
        "mujoco==$mujoco_version" "pin==$pin_version" "numpy==$numpy_version"
fi

mkdir -p "$here/out"
# One BLAS thread, MuJoCo single-threaded: the machine is small and shared with builds.
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 "$py" "$here/bench.py" \
    --loopsim "$loopsim" --urdf-dynamics "$dynamics" \
    --out "$here/out" --markdown "$here/results.md" "$@"
