#!/usr/bin/env bash
# Screenshots of the bundled robots' recordings in the stock rerun 0.36.3 viewer, 1600×1000,
# software-rendered under Xvfb, into docs/images/viewer-<scenario>.png (and, with TABS=1,
# viewer-<scenario>-<tab>.png for each further tab, clicked with xdotool).
#
#   scripts/viewer_shots.sh                      # the default scenarios
#   scripts/viewer_shots.sh furuta_lqr           # some of them
#   WAIT_S=70 TABS=1 scripts/viewer_shots.sh     # wait longer for loading, shoot every tab
#
# The recording carries two layouts: a first one at its start and the complete one (every
# panel, the camera) at its end, which the viewer shows once it has loaded the whole file
# (software rendering: 30–45 s here), hence the default wait of 50 s.
#
# Needs: target/release/loopsim (cargo build --release), rerun-sdk 0.36.3 (`rerun` or
# `python3 -m rerun`), and the Debian packages xvfb xdotool mesa-vulkan-drivers libvulkan1
# imagemagick. Uses display :98 and port 9898 (DISPLAY_NUM, PORT to change them).
set -euo pipefail
cd "$(dirname "$0")/.."

DISPLAY_NUM=${DISPLAY_NUM:-98}
PORT=${PORT:-9898}
WAIT_S=${WAIT_S:-50}
TABS=${TABS:-0}
OUT=${OUT:-docs/images}
DEFAULT="cart_pendulum_lqr two_wheel_lqr_kalman three_rrr_pid motor_inertia_step_pdc airplane_dob_pi furuta_lqr"
SCENARIOS=${*:-$DEFAULT}
if command -v rerun >/dev/null; then RERUN=(rerun); else RERUN=(python3 -m rerun); fi

for tool in Xvfb xdotool /usr/bin/import /usr/bin/convert; do
  command -v "$tool" >/dev/null || {
    echo "viewer_shots: $tool is missing: apt-get install -y xvfb xdotool mesa-vulkan-drivers libvulkan1 imagemagick" >&2
    exit 2
  }
done
[ -x target/release/loopsim ] || { echo "viewer_shots: build first: cargo build --release" >&2; exit 2; }

TMP=$(mktemp -d)
XVFB_PID=""
VIEWER_PID=""
stop() {
  # Each was started with setsid: its pid is its process group.
  for pid in $VIEWER_PID $XVFB_PID; do kill -- "-$pid" 2>/dev/null || true; done
  for pid in $VIEWER_PID $XVFB_PID; do
    while kill -0 "$pid" 2>/dev/null; do sleep 0.5; done
  done
  VIEWER_PID=""
  XVFB_PID=""
}
trap 'stop; rm -rf "$TMP"' EXIT

# Shrinks a screenshot to 1200 px wide and 256 colours (a few hundred KB at most).
shrink() { /usr/bin/convert "$1" -resize 1200x -strip -colors 256 "PNG8:$2"; }

# The tab bar of the time-series tabs, px at 1600×1000 (measured on these screenshots): its left
# edge and y, and each tab's width (icon and label). The tabs are in the order states, inputs,
# differences, controller, sensors; those without panels are left out, so which ones a scenario
# has is listed here (what its screenshot shows).
TAB_X0=${TAB_X0:-648}
TAB_Y=${TAB_Y:-41}
declare -A TAB_W=([states]=70 [inputs]=69 [differences]=99 [controller]=89 [sensors]=67)
declare -A TABS_OF=(
  [cart_pendulum_lqr]="states inputs differences"
  [two_wheel_lqr_kalman]="states inputs differences sensors"
  [three_rrr_pid]="states inputs differences controller sensors"
  [motor_inertia_step_pdc]="states inputs differences controller"
  [airplane_dob_pi]="states inputs differences controller"
  [furuta_lqr]="states inputs differences"
)

# Clicks each further tab of scenario $1 and shoots it as viewer-$1-<tab>.png.
shoot_tabs() {
  local s=$1 x=$TAB_X0 first=1
  for tab in ${TABS_OF[$s]:-}; do
    local w=${TAB_W[$tab]}
    if [ $first = 0 ]; then
      DISPLAY=":$DISPLAY_NUM" xdotool mousemove $((x + w / 2)) "$TAB_Y" click 1
      sleep 4
      DISPLAY=":$DISPLAY_NUM" /usr/bin/import -window root "$TMP/shot.png"
      shrink "$TMP/shot.png" "$OUT/viewer-$s-$tab.png"
      echo "$OUT/viewer-$s-$tab.png"
    fi
    first=0
    x=$((x + w))
  done
}

shoot() { # scenario
  local s=$1 rrd="$TMP/$1.rrd"
  target/release/loopsim run "scenarios/$s.toml" --out "$rrd" >"$TMP/$s.log"
  local state="$TMP/state-$s"
  mkdir -p "$state"/{cfg,data,cache,run}
  chmod 700 "$state/run"
  setsid Xvfb ":$DISPLAY_NUM" -screen 0 1600x1000x24 -nolisten tcp -extension Composite \
    >"$TMP/xvfb.log" 2>&1 &
  XVFB_PID=$!
  sleep 2
  DISPLAY=":$DISPLAY_NUM" RERUN_ANALYTICS=0 XDG_CONFIG_HOME="$state/cfg" \
    XDG_DATA_HOME="$state/data" XDG_CACHE_HOME="$state/cache" XDG_RUNTIME_DIR="$state/run" \
    setsid "${RERUN[@]}" --renderer vulkan --port "$PORT" "$rrd" >"$TMP/viewer.log" 2>&1 &
  VIEWER_PID=$!
  sleep "$WAIT_S"
  DISPLAY=":$DISPLAY_NUM" /usr/bin/import -window root "$TMP/shot.png"
  shrink "$TMP/shot.png" "$OUT/viewer-$s.png"
  echo "$OUT/viewer-$s.png"
  if [ "$TABS" = 1 ]; then shoot_tabs "$s"; fi
  stop
}

for s in $SCENARIOS; do shoot "$s"; done
