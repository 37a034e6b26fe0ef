#!/usr/bin/env bash
# The Python package (python/, docs/python.md) as a user gets it: a fresh virtual environment,
# the documented install command, an import from outside the source tree, then its pytest suite.
# After `cargo test --release` the install compiles only the binding crate and PyO3 (the rest
# of the build is shared through the workspace's target/ folder).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
venv="$(mktemp -d)/venv"
python3 -m venv "$venv"
echo "python: pip install ./python[test] into a fresh venv ($venv)"
"$venv/bin/pip" install --quiet --disable-pip-version-check "./python[test]"
(cd "$(mktemp -d)" && "$venv/bin/python" -c \
    "import loopsim; print('python: imported loopsim', loopsim.__version__, 'from', loopsim.__file__)")
"$venv/bin/python" -m pytest -q python/tests
