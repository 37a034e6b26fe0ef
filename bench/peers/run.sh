#!/usr/bin/env bash
# Peer benchmark: the cart-pole of urdf/cart_pendulum.urdf in loopsim and in MuJoCo, on this
# machine, in one go. Writes bench/peers/results.md and results.csv and prints the table.
#
#   bash bench/peers/run.sh                 # from anywhere in the repository
#   REPEATS=3 bash bench/peers/run.sh       # timed repeats per row (default 5, best kept)
#
# It creates its own Python venv in bench/peers/.venv (gitignored) with the pinned MuJoCo, builds
# and runs the loopsim side (`cargo run --release --example peer_cartpole`), then the MuJoCo side
# (bench/peers/peers.py). Nothing here depends on rapier's precision: after the f64 physics
# lands, rerunning it measures that build.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
repeats="${REPEATS:-5}"
mujoco_version="4.0.1"
venv="$here/.venv"

# The system OpenBLAS that the loopsim build links (on Debian; elsewhere the build says so).
if command -v dpkg >/dev/null && ! dpkg -s libopenblas-dev >/dev/null 2>&1; then
    echo "error: libopenblas-dev is not installed (the loopsim build links the system OpenBLAS)" >&2
    echo "  help: run bash scripts/setup.sh once, then this again" >&2
    exit 2
fi

if [ ! -x "$venv/bin/python" ]; then
    echo "peers: creating $venv" >&2
    python3 -m venv "$venv"
fi
have_mujoco="import mujoco, sys; sys.exit(mujoco.__version__ != '$mujoco_version')"
if ! "$venv/bin/python" -c "$have_mujoco" 2>/dev/null; then
    echo "peers: installing mujoco==$mujoco_version into $venv" >&2
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "mujoco==$mujoco_version"
fi
if ! "$venv/bin/python" -c "import tomllib" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check tomli
fi

mkdir -p "$here/out"
echo "peers: loopsim side (cargo run --release --example peer_cartpole)" >&2
cargo run --release --quiet --example peer_cartpole -- \
    --out "$here/out/loopsim.toml" --repeats "$repeats"
echo "peers: MuJoCo side" >&2
# One BLAS thread for NumPy too: nothing else may compete for the cores while timing.
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 "$venv/bin/python" "$here/peers.py" \
    --loopsim "$here/out/loopsim.toml" --repeats "$repeats" \
    --markdown "$here/results.md" --csv "$here/results.csv"
echo "peers: wrote $here/results.md and $here/results.csv" >&2
