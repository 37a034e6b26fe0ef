#!/usr/bin/env bash
# One-time set-up on a fresh Debian machine; safe to run again (installs only what is missing):
# - the system OpenBLAS that clarabel's SDP cones link (see build.rs);
# - the stock rerun CLI of the version loopsim writes (rerun-sdk 0.36.3), which the tests use to
#   verify recordings and people use to view them;
# - Chromium, which tests/suite/report.rs and scripts/report_shots.sh run headless to render the pages
#   of `loopsim report`;
# - Python's venv module, with which scripts/python_tests.sh installs the Python package
#   (python/) into a fresh virtual environment;
# - a C++ compiler, which the meshopt crate (mesh simplification for recordings) builds
#   meshoptimizer with.
set -euo pipefail

if ! command -v c++ >/dev/null 2>&1; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        sudo="sudo"
    fi
    echo "setup: installing g++ (the meshopt crate compiles meshoptimizer)" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq g++ >/dev/null
fi

if ! dpkg -s libopenblas-dev >/dev/null 2>&1; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        sudo="sudo"
    fi
    echo "setup: installing libopenblas-dev (BLAS/LAPACK for clarabel)" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libopenblas-dev >/dev/null
fi

if ! command -v chromium >/dev/null 2>&1; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        sudo="sudo"
    fi
    echo "setup: installing chromium (headless rendering of the report pages)" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi

if ! python3 -c "import venv, ensurepip" >/dev/null 2>&1; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        sudo="sudo"
    fi
    echo "setup: installing python3-venv (virtual environments for the Python package)" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
fi

rerun_version() {
    XDG_CONFIG_HOME="$(mktemp -d)" XDG_DATA_HOME="$(mktemp -d)" python3 -m rerun --version 2>/dev/null || true
}
if ! rerun_version | grep -q "0\.36\.3"; then
    echo "setup: installing rerun-sdk 0.36.3 (the rerun viewer and CLI)" >&2
    python3 -m pip install --quiet --disable-pip-version-check rerun-sdk==0.36.3
fi

# The published robots that tests/suite/published_robots.rs loads as shipped: example-robot-data
# 6.0.0 from PyPI (69 URDFs with their meshes, 415 MB unpacked; the wheel is 131 MB), unpacked
# under target/ where `cargo clean` removes it with the build.
robots="$(dirname "$0")/../target/published-robots/example-robot-data-6.0.0"
if [ ! -f "$robots/.complete" ]; then
    echo "setup: installing example-robot-data 6.0.0 (published robot URDFs for the tests)" >&2
    rm -rf "$robots"
    python3 -m pip install --quiet --disable-pip-version-check --no-deps --target "$robots" \
        example-robot-data==6.0.0
    touch "$robots/.complete"
fi
