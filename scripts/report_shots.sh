#!/usr/bin/env bash
# The screenshots of docs/reports.md: `loopsim report` pages of the cart LQR run, of the bundled
# region-map and Monte Carlo sweeps and of the DOB reproduction, rendered by headless Chromium at
# 1280 × 2000 into docs/images/report-*.png. Run from anywhere; needs chromium
# (scripts/setup.sh installs it). The inputs and pages are kept in target/report-shots/.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v chromium >/dev/null || { echo "report_shots: chromium missing; run scripts/setup.sh" >&2; exit 1; }
# The release binary (`cargo test --release` builds it too); built if missing.
bin=target/release/loopsim
[ -x "$bin" ] || cargo build --release --bin loopsim
work=target/report-shots
mkdir -p "$work" docs/images

$bin run scenarios/cart_pendulum_lqr.toml --out "$work/cart_pendulum_lqr.rrd" >/dev/null
$bin report "$work/cart_pendulum_lqr.rrd"
for sweep in cart_lqr_region_map cart_lqr_monte_carlo; do
    $bin sweep "scenarios/sweeps/$sweep.toml" --out "$work/$sweep" >/dev/null
    $bin report "$work/$sweep.parquet"
done
$bin reproduce dob --out "$work/dob" >/dev/null
$bin report "$work/dob.json"

profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
for page in cart_pendulum_lqr cart_lqr_region_map cart_lqr_monte_carlo dob; do
    chromium --headless --no-sandbox --disable-gpu --hide-scrollbars \
        --user-data-dir="$profile" --window-size=1280,2000 \
        --screenshot="docs/images/report-$page.png" "file://$PWD/$work/$page.html" 2>/dev/null
    echo "report_shots: docs/images/report-$page.png ($(( $(stat -c %s "docs/images/report-$page.png") / 1024 )) KB)"
done
