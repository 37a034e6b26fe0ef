#!/usr/bin/env bash
# Runs a sweep the way a cluster job array does, on this one machine: N processes
# `loopsim sweep SWEEP --shard K/N` (K = 0 … N−1, at most PARALLEL at a time), then
# `loopsim sweep merge`, then the whole sweep unsharded, and checks with `cmp` that the merged
# table (.parquet and .csv) equals the unsharded one byte for byte. Try a sweep with it before
# submitting it to Slurm (cluster/slurm/) or Kubernetes (cluster/k8s/): what it checks is what
# the cluster's merge relies on.
#
#   bash cluster/local-array.sh scenarios/sweeps/cart_lqr_region_map.toml           # 4 shards
#   SHARDS=3 JOBS=1 bash cluster/local-array.sh SWEEP.toml OUT_DIR
#
# Arguments: the sweep file; the folder for the tables and logs (default: a new folder under
# ${TMPDIR:-/tmp}; it must be empty or new, so that no table of an earlier run is merged).
# Environment:
#   SHARDS    N, the number of shards (default 4)
#   JOBS      threads per shard process, its --jobs (default 1)
#   PARALLEL  shard processes at a time (default: cores / JOBS, at least 1)
#   WHOLE_JOBS  threads of the unsharded run (default: all cores; a different --jobs from the
#             shards' on purpose: the table must not depend on it either)
#   LOOPSIM   the loopsim binary (default: the repository's target/release/loopsim)
# Exit status: 0 when the tables are identical, 1 when they differ, 2 on a usage error or when
# a loopsim process fails (its log is printed).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
usage="usage: bash cluster/local-array.sh SWEEP.toml [OUT_DIR]   (env: SHARDS, JOBS, PARALLEL, WHOLE_JOBS, LOOPSIM)"

die() {
    echo "error: $1" >&2
    echo "  help: $2" >&2
    exit 2
}

{ [ $# -ge 1 ] && [ $# -le 2 ]; } || die "expected a sweep file and optionally an output folder" "$usage"
sweep="$1"
[ -f "$sweep" ] || die "no such sweep file: $sweep" "give the path of a sweep file (scenarios/sweeps/ has examples)"
cores="$(nproc)"
shards="${SHARDS:-4}"
jobs="${JOBS:-1}"
whole_jobs="${WHOLE_JOBS:-$cores}"
for v in "SHARDS=$shards" "JOBS=$jobs" "WHOLE_JOBS=$whole_jobs"; do
    [[ "${v#*=}" =~ ^[1-9][0-9]*$ ]] || die "$v is not a positive whole number" "$usage"
done
parallel="${PARALLEL:-$(( cores / jobs > 0 ? cores / jobs : 1 ))}"
[[ "$parallel" =~ ^[1-9][0-9]*$ ]] || die "PARALLEL=$parallel is not a positive whole number" "$usage"
loopsim="${LOOPSIM:-$root/target/release/loopsim}"
[ -x "$loopsim" ] || die "no loopsim binary at $loopsim" "run cargo build --release in $root, or set LOOPSIM"

out="${2:-$(mktemp -d "${TMPDIR:-/tmp}/local-array.XXXXXX")}"
mkdir -p "$out"
[ -z "$(ls -A "$out")" ] || die "$out is not empty" "give a new or empty folder, so that no table of an earlier run is merged"
# As on the cluster (cluster/slurm/sweep.sbatch, cluster/k8s/Dockerfile): loopsim runs OpenBLAS
# on one thread itself; this also keeps it from starting a thread per core when it loads.
export OPENBLAS_NUM_THREADS=1

# Runs loopsim with its output in LOG; on failure prints the log's end and exits 2.
run() {
    local log="$1"
    shift
    if ! "$loopsim" "$@" >"$log" 2>&1; then
        echo "error: \`loopsim $*\` failed; the end of $log:" >&2
        tail -n 20 "$log" >&2
        exit 2
    fi
}

# Fails unless PREFIX.parquet and PREFIX.csv were written.
written() {
    local f
    for f in "$1.parquet" "$1.csv"; do
        [ -s "$f" ] || die "loopsim wrote no $f (see $1.log)" "loopsim's table writer must write PREFIX.parquet and PREFIX.csv; check that this build has it"
    done
}

# Waits for the oldest shard process still running; if it failed, ends the others and exits 2.
pids=()
wait_oldest() {
    if ! wait "${pids[0]}"; then
        kill "${pids[@]:1}" 2>/dev/null || true
        exit 2
    fi
    pids=("${pids[@]:1}")
}

# Seconds since START_NS (date +%s%N), to 0.1 s.
since() {
    local ds=$(( ($(date +%s%N) - $1) / 100000000 ))
    echo "$((ds / 10)).$((ds % 10))"
}

echo "local-array: $shards shards of $sweep, $parallel at a time with --jobs $jobs, in $out" >&2
start=$(date +%s%N)
for ((k = 0; k < shards; k++)); do
    run "$out/shard-$k.log" sweep "$sweep" --shard "$k/$shards" --jobs "$jobs" --out "$out/shard-$k" &
    pids+=($!)
    if [ "${#pids[@]}" -ge "$parallel" ]; then
        wait_oldest
    fi
done
while [ "${#pids[@]}" -gt 0 ]; do
    wait_oldest
done
inputs=()
for ((k = 0; k < shards; k++)); do
    written "$out/shard-$k"
    inputs+=("$out/shard-$k.parquet")
done
run "$out/merged.log" sweep merge "$out/merged" "${inputs[@]}"
written "$out/merged"
sharded_s="$(since "$start")"

start=$(date +%s%N)
run "$out/whole.log" sweep "$sweep" --jobs "$whole_jobs" --out "$out/whole"
written "$out/whole"
echo "local-array: sharded and merged in $sharded_s s, unsharded (--jobs $whole_jobs) in $(since "$start") s" >&2

status=0
for ext in parquet csv; do
    if cmp "$out/merged.$ext" "$out/whole.$ext"; then
        echo "identical  $out/merged.$ext and $out/whole.$ext"
    else
        echo "DIFFERENT  $out/merged.$ext and $out/whole.$ext (the merged table is not the unsharded one)"
        status=1
    fi
done
exit "$status"
