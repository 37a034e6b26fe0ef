#!/usr/bin/env bash
# The lints, run before every commit to main (not in .ci/run: clippy's check build of the whole
# tree takes ~4 minutes on two cores, which CI's 45-minute budget no longer holds beside the
# Python package). Formatting, then clippy on every target of every crate, warnings as errors
# (too_many_lines at 120: clippy.toml); then the synthesis crate built and tested alone (its
# dependencies with its own features: a rebuild of about a minute that left CI for the same
# reason).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all --check
cargo clippy --release --all-targets --workspace -- -D warnings
LOOPSIM_CACHE_DIR=off cargo test --release -p loopsim-synth --lib
