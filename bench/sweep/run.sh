#!/usr/bin/env bash
# The sweep benchmark of issue 18: how much faster 2 threads run a sweep and `loopsim test`
# than 1. Times, in one go and interleaved (1, 2, 1, 2, …, REPEATS of each):
#   - `loopsim sweep bench/sweep/sweep_1000.toml --jobs 1` and `--jobs 2` (1,000 runs of the cart
#     LQR, 5 s each, analytic plant only);
#   - `loopsim test scenarios --jobs 1` and `--jobs 2`;
# then, once each, what explains the ratio: the fixed cost of a sweep process (a 1-run sweep), the
# cost of a run that integrates nothing (the 1,000 runs cut to 10 ms), and every scenario of
# `loopsim test` alone (the long pole). Writes bench/sweep/results.md and prints it.
#
#   bash bench/sweep/run.sh                # from anywhere in the repository; REPEATS=3
#   REPEATS=7 bash bench/sweep/run.sh
#
# Wall times are of the whole process (start, load, runs, summary, table). Run it on a quiet
# machine: the report gives the load average before and after, and every other process on the
# cores shows up in the wall times (CPU times, user + sys, are reported beside them).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
repeats="${REPEATS:-3}"
[[ "$repeats" =~ ^[1-9][0-9]*$ ]] || {
    echo "error: REPEATS=$repeats is not a positive whole number" >&2
    echo "  help: REPEATS=3 bash bench/sweep/run.sh" >&2
    exit 2
}
loopsim="$root/target/release/loopsim"
sweep="bench/sweep/sweep_1000.toml"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
times="$tmp/times" # one line per timed process: label real_s cpu_s exit_code
: >"$times"

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
: >"$tmp/others"
echo "bench/sweep: cargo build --release" >&2
cargo build --release --quiet

# timed LABEL CMD…: runs CMD (output to $tmp/LABEL.out), appends its wall and CPU seconds.
timed() {
    local label="$1" t rc=0
    shift
    local TIMEFORMAT="%R %U %S"
    # Other runnable processes now (the running count includes the awk reading it).
    awk '{ split($4, r, "/"); print r[1] - 1 }' /proc/loadavg >>"$tmp/others"
    t="$({ time "$@" >"$tmp/$label.out" 2>&1; } 2>&1)" || rc=$?
    # A failing `time` pipeline still prints its times; a sweep or loopsim itself failing is
    # recorded (test exits 1 when a check fails) and, for the sweeps, fatal below.
    t="$(tail -n 1 <<<"$t")"
    echo "$label $(awk '{ printf "%.3f %.3f", $1, $2 + $3 }' <<<"$t") $rc" >>"$times"
}

# walls LABEL [COLUMN]: LABEL's wall times (column 2; 3: CPU times), one a line, sorted.
walls() {
    awk -v l="$1" -v c="${2:-2}" '$1 == l { print $c }' "$times" | sort -g
}

# The median of sorted numbers, one a line.
median() {
    awk '{ v[NR] = $1 } END {
        if (NR == 0) print "nan"
        else if (NR % 2) printf "%.3f\n", v[(NR + 1) / 2]
        else printf "%.3f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

# a / b to 2 decimals.
ratio() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "nan" }'
}

# One table row: | what | repeats | min | median | CPU median | every wall time in run order |
row() {
    local n all
    n="$(walls "$2" | wc -l)"
    all="$(awk -v l="$2" '$1 == l { printf "%s%s", sep, $2; sep = ", " }' "$times")"
    echo "| $1 | $n | $(walls "$2" | head -n 1) | $(walls "$2" | median) | $(walls "$2" 3 | median) | $all |"
}

# The ratios row of a pair of labels: | what | t(1)/t(2) of the medians | of the mins |
ratios() {
    local med min
    med="$(ratio "$(walls "$2" | median)" "$(walls "$3" | median)")"
    min="$(ratio "$(walls "$2" | head -n 1)" "$(walls "$3" | head -n 1)")"
    echo "| $1 | $med | $min |"
}

# The scenarios of `loopsim test`, each alone on 1 thread, longest first, then their sum and
# the best 2-thread ratio their lengths allow: sum / max(longest, sum / 2). The lengths are CPU
# times (user + sys), which other processes on the cores change less than wall times.
scenarios_table() {
    echo "| scenario (alone, --jobs 1) | wall (s) | CPU (s) | exit |"
    echo "|---|---:|---:|---:|"
    awk '$1 ~ /^scenario-/ { n = $1; sub(/^scenario-/, "", n); sub(/-j1$/, "", n); print $2, $3, $4, n }' "$times" |
        sort -gr | awk '{ printf "| %s | %.2f | %.2f | %s |\n", $4, $1, $2, $3 }'
    awk -f - "$times" <<'AWK'
$1 ~ /^scenario-/ { s += $3; if ($3 > m) { m = $3; n = $1 } }
END {
    sub(/^scenario-/, "", n); sub(/-j1$/, "", n)
    b = (m > s / 2) ? m : s / 2
    printf "\nCPU times: sum %.2f s; the longest, %s, %.2f s (%.0f %% of the sum). ", s, n, m, 100 * m / s
    printf "(Alone, a scenario solves its own designs; in one `loopsim test` process scenarios with the same design share one solve, the in-process memo, so this sum can exceed the CPU time of `loopsim test --jobs 1`.) "
    printf "Each on one thread and scheduled perfectly on 2, they take at least "
    printf "max(longest, sum / 2) = %.2f s: t(1)/t(2) ≤ %.2f.\n", b, s / b
}
AWK
    # Longest first, each to the less loaded thread (LPT, Graham 1969): a schedule the lengths
    # allow when no scenario is split. `loopsim test` itself takes them in file order.
    awk '$1 ~ /^scenario-/ { print $3 }' "$times" | sort -gr | awk '
        { if (a <= b) a += $1; else b += $1; s += $1 }
        END { m = (a > b) ? a : b; printf "Longest first on 2 threads (LPT): %.2f s and %.2f s, t(1)/t(2) = %.2f.\n", a, b, s / m }'
}

# What a sweep run costs besides integrating, from the diagnostics.
sweep_costs() {
    awk -v one="$(walls one-j1 | head -n 1)" -v s1="$(walls short-j1 | head -n 1)" \
        -v s2="$(walls short-j2 | head -n 1)" -v f1="$(walls sweep-j1 | median)" -f - <<'AWK'
BEGIN {
    printf "| a 1-run sweep: process, files, base scenario and its LQR design (serial) | %.3f s |\n", one
    printf "| the 1,000 runs cut to 10 ms, --jobs 1 | %.3f s: %.3f ms a run besides integrating |\n", s1, s1 - one
    printf "| the 1,000 runs cut to 10 ms, --jobs 2 | %.3f s: t(1)/t(2) = %.2f |\n", s2, (s2 > 0 ? s1 / s2 : 0)
    printf "| the 1,000 runs of 5 s, --jobs 1 (median) | %.3f s: %.3f ms a run |\n", f1, f1 - one
    f = (f1 > 0) ? one / f1 : 0
    printf "\nThe serial part is %.1f %% of the 1-thread sweep: by Amdahl's law 2 threads give ", 100 * f
    printf "t(1)/t(2) ≤ 1 / (f + (1 − f) / 2) = %.2f, whatever the runs do.\n", 1 / (f + (1 - f) / 2)
}
AWK
}

# A warning when other processes were running: a 1-minute load average above 0.5 before this
# script started anything, or more than one other runnable process on average just before the
# timed commands (/proc/loadavg's running count less the one reading it). On a quiet machine
# that count is not 0: it catches kernel threads and the previous command's threads as they
# end (measured: 0.8 on average, 2 at most, at a load average of 0.14), so a whole core's worth
# of others is the threshold.
busy() {
    awk -v b="${load_before%% *}" '{ s += $1; n++; if ($1 > m) m = $1 } END {
        mean = (n > 0) ? s / n : 0
        if (b > 0.5 || mean > 1.0)
            printf "**The machine was busy** (1-minute load average %s at the start; other runnable processes just before the timed commands: %.1f on average, %d at most): other processes shared the cores, so these wall times and ratios measure the machine as much as loopsim. Rerun on a quiet machine.\n", b, mean, m }' "$tmp/others"
}

# results.md.
report() {
    local version cpu test_codes
    version="$(git rev-parse --short HEAD)"
    if ! git diff --quiet HEAD -- . ":(exclude)bench/sweep/results.md"; then version="$version-dirty"; fi
    cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -n 1)"
    test_codes="$(awk '$1 ~ /^test-/ { print $4 }' "$times" | sort -u | tr '\n' ' ')"
    cat <<EOF
# Sweep benchmark (issue 18)

Measured by \`REPEATS=$repeats bash bench/sweep/run.sh\` at commit $version on $(date -u '+%Y-%m-%d %H:%M UTC').
Machine: $(nproc) cores (nproc), $cpu; load average (1, 5, 15 min) $load_before at the start,
$load_after at the end (these runs included). Wall times are of the whole \`loopsim\` process; the runs were interleaved
(1, 2, 1, 2, …), after one untimed warm-up run of each command (page cache, LMI design cache).

| configuration | repeats | min wall (s) | median wall (s) | median CPU, user + sys (s) | wall times in run order (s) |
|---|---:|---:|---:|---:|---|
$(row "\`loopsim sweep $sweep --jobs 1\`" sweep-j1)
$(row "\`loopsim sweep $sweep --jobs 2\`" sweep-j2)
$(row "\`loopsim test scenarios --jobs 1\`" test-j1)
$(row "\`loopsim test scenarios --jobs 2\`" test-j2)

| | t(1)/t(2), medians | t(1)/t(2), mins |
|---|---:|---:|
$(ratios "sweep (1,000 runs)" sweep-j1 sweep-j2)
$(ratios "test (scenarios/)" test-j1 test-j2)

$(busy)

The issue's target is t(1)/t(2) ≥ 1.8. \`loopsim test\` exit codes seen: $test_codes(0: all
passed, 1: a check failed).

## What the sweep's ratio is made of

| measured once | |
|---|---|
$(sweep_costs)

## What the test's ratio is made of

$(scenarios_table)
EOF
}

# Untimed, once: the binary and files into the page cache, and loopsim's LMI design cache
# (~/.cache/loopsim/lmi) filled, so that every timed run starts from the same state.
echo "bench/sweep: warm-up (untimed)" >&2
"$loopsim" sweep "$sweep" --jobs 2 --out "$tmp/sweep" >/dev/null 2>&1
"$loopsim" test scenarios --jobs 2 >/dev/null 2>&1 || true

for ((r = 1; r <= repeats; r++)); do
    for j in 1 2; do
        echo "bench/sweep: repeat $r/$repeats: sweep --jobs $j" >&2
        timed "sweep-j$j" "$loopsim" sweep "$sweep" --jobs "$j" --out "$tmp/sweep"
    done
    for j in 1 2; do
        echo "bench/sweep: repeat $r/$repeats: test scenarios --jobs $j" >&2
        timed "test-j$j" "$loopsim" test scenarios --jobs "$j"
    done
done
if awk '$1 ~ /^sweep/ && $4 != 0 { bad = 1 } END { exit !bad }' "$times"; then
    echo "error: a timed sweep failed; its output:" >&2
    cat "$tmp"/sweep-j*.out >&2
    exit 1
fi

# Diagnostics, once each. A 1-run sweep: process start, reading the files, building the base
# scenario and designing its LQR. The same 1,000 runs cut to 10 ms (10 of the 5,000 steps):
# what a run costs besides integrating.
base="$root/scenarios/cart_pendulum_lqr.toml"
cat >"$tmp/one.toml" <<EOF
[sweep]
scenario = "$base"
expect = false
[set]
"run.plants" = ["analytic"]
[[axis]]
key = "initial.theta"
values = [0.3]
EOF
sed -e "s|^scenario = .*|scenario = \"$base\"|" -e 's|^"run.duration_s" = .*|"run.duration_s" = 0.01|' \
    "$sweep" >"$tmp/short.toml"
grep -q '"run.duration_s" = 0.01' "$tmp/short.toml" || {
    echo "error: $sweep has no \"run.duration_s\" line to shorten" >&2
    echo "  help: keep the [set] \"run.duration_s\" line in $sweep" >&2
    exit 2
}
echo "bench/sweep: diagnostics" >&2
timed one-j1 "$loopsim" sweep "$tmp/one.toml" --jobs 1 --out "$tmp/one"
for j in 1 2; do
    timed "short-j$j" "$loopsim" sweep "$tmp/short.toml" --jobs "$j" --out "$tmp/short"
done
for f in scenarios/*.toml; do
    name="$(basename "$f" .toml)"
    grep -q '^\[expect\]' "$f" || continue
    timed "scenario-$name-j1" "$loopsim" test "$f" --jobs 1
done
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

report >"$here/results.md"
cat "$here/results.md"
echo "bench/sweep: wrote $here/results.md" >&2
