#!/usr/bin/env bash
# One-time set-up on a fresh Debian machine: the system OpenBLAS that clarabel's SDP cones link
# (see build.rs). Safe to run again: it installs only what is missing.
set -euo pipefail

if dpkg -s libopenblas-dev >/dev/null 2>&1; then
    exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    sudo="sudo"
fi
echo "setup: installing libopenblas-dev (BLAS/LAPACK for clarabel)" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libopenblas-dev >/dev/null
