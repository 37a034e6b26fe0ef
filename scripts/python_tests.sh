#!/usr/bin/env bash
# The Python package (python/, docs/python.md) as a user gets it: a fresh virtual environment,
# the documented install command, an import from outside the source tree, then its pytest suite
# twice: with numpy's OpenBLAS on the CPU's own kernel and on another one (Haswell; Sandybridge
# where the CPU's own is Haswell), so that an assertion that holds on one BLAS kernel only fails
# on any machine (issue 34). After `cargo test --release` the install compiles only the binding
# crate and PyO3 (the rest of the build is shared through the workspace's target/ folder).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
venv="$(mktemp -d)/venv"
python3 -m venv "$venv"
echo "python: pip install ./python[test] into a fresh venv ($venv)"
"$venv/bin/pip" install --quiet --disable-pip-version-check "./python[test]"
(cd "$(mktemp -d)" && "$venv/bin/python" -c \
    "import loopsim; print('python: imported loopsim', loopsim.__version__, 'from', loopsim.__file__)")
# The kernel OpenBLAS picks for this CPU when nothing forces one.
native="$(env -u OPENBLAS_CORETYPE OPENBLAS_VERBOSE=2 "$venv/bin/python" -c \
    "import numpy; numpy.ones((2, 2)) @ numpy.ones(2)" 2>&1 | sed -n 's/^Core: //p' | head -n1)"
other=Haswell
if [ "$native" = Haswell ]; then
    other=Sandybridge
fi
echo "python: pytest with numpy's native OpenBLAS kernel (${native:-unknown})"
env -u OPENBLAS_CORETYPE "$venv/bin/python" -m pytest -q python/tests
echo "python: pytest again with OPENBLAS_CORETYPE=$other"
OPENBLAS_CORETYPE="$other" "$venv/bin/python" -m pytest -q python/tests
