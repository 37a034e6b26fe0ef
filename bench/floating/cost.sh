#!/usr/bin/env bash
# Cost benchmark: µs per 1 ms step of loopsim's physics plant and analytic twin beside MuJoCo
# (Euler, RK4) on Solo-12 and TALOS (reduced), floating bases dropped onto the floor under joint PD,
# all in one run of interleaved repeats. Writes bench/floating/cost.md, prints a summary.
#
#   bash bench/floating/cost.sh                  # from anywhere in the repository
#   LOOPSIM=/path/to/loopsim bash bench/floating/cost.sh
#   bash bench/floating/cost.sh --repeats 9      # extra arguments go to cost.py
#
# No cargo: it times an already-built release binary. It copies target/release/loopsim to
# $LOOPSIM (default /tmp/loopsim-bench) unless that exists, so that a rebuild of the tree cannot
# swap the binary mid-run. The Python side reuses run.sh's venv (bench/floating/.venv, pinned
# MuJoCo and NumPy), created if missing. Takes about 2 minutes on 2 cores.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
mujoco_version="4.0.1"
venv="$here/.venv"
py="$venv/bin/python"
robots="$root/target/published-robots/example-robot-data-6.0.0/cmeel.prefix/share/example-robot-data/robots"
loopsim="${LOOPSIM:-/tmp/loopsim-bench}"

for f in "$robots/solo_description/robots/solo12.urdf" "$robots/solo_description/srdf/solo.srdf" \
         "$robots/talos_data/robots/talos_reduced.urdf" "$robots/talos_data/srdf/talos.srdf"; do
    if [ ! -f "$f" ]; then
        echo "error: $f is missing" >&2
        echo "  help: run \`bash scripts/setup.sh\` once (it installs example-robot-data), then this again" >&2
        exit 2
    fi
done

if [ ! -x "$loopsim" ]; then
    if [ ! -x "$root/target/release/loopsim" ]; then
        echo "error: no loopsim binary at $loopsim nor at target/release/loopsim" >&2
        echo "  help: build it once (\`cargo build --release\`), or set LOOPSIM=/path/to/loopsim" >&2
        exit 2
    fi
    echo "floating: copying target/release/loopsim to $loopsim" >&2
    cp -p "$root/target/release/loopsim" "$loopsim"
fi

if [ ! -x "$py" ]; then
    echo "floating: creating $venv" >&2
    python3 -m venv "$venv"
fi
have="import mujoco, numpy, sys; sys.exit(mujoco.__version__ != '$mujoco_version')"
if ! "$py" -c "$have" 2>/dev/null; then
    echo "floating: installing mujoco==$mujoco_version and numpy into $venv" >&2
    "$py" -m pip install --quiet --disable-pip-version-check "mujoco==$mujoco_version" numpy
fi

mkdir -p "$here/out/cost"
# One BLAS thread, MuJoCo single-threaded: the machine is small and shared with builds.
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 "$py" "$here/cost.py" \
    --loopsim "$loopsim" --out "$here/out/cost" --markdown "$here/cost.md" \
    --json "$here/out/cost/cost.json" "$@"
echo "floating: wrote $here/cost.md" >&2
