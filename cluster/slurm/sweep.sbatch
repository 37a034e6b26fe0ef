#!/usr/bin/env bash
# One shard of a loopsim sweep as one task of a Slurm job array: array task K of N runs
#
#   loopsim sweep "$SWEEP" --shard K/N --jobs $SLURM_CPUS_PER_TASK --out "$OUT/shard-K"
#
# that is the sweep's runs i with i mod N = K, on the task's CPUs, writing $OUT/shard-K.parquet
# and $OUT/shard-K.csv. `loopsim sweep merge` joins the N tables into the whole sweep's table;
# cluster/slurm/submit.sh submits this array and the merge as a job that depends on it.
#
# N is the variable SHARDS, and the array must be exactly 0-(N-1). #SBATCH lines cannot read
# variables, so the --array below is a default (N = 4) that the command line overrides:
#
#   SWEEP=$PWD/my_sweep.toml OUT=$PWD/results SHARDS=16 \
#       sbatch --array=0-15 --cpus-per-task=4 cluster/slurm/sweep.sbatch
#
# (submit.sh does this for you). SWEEP and OUT must be on a file system every node sees;
# LOOPSIM names the binary (default: `loopsim` on the PATH of the node). Partition, account and
# the like come from sbatch's own options or its SBATCH_* environment variables.
#
#SBATCH --job-name=loopsim-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=4
#SBATCH --ntasks=1
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

fail() {
    echo "error: $1" >&2
    echo "  help: $2" >&2
    exit 2
}

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1) (cluster/slurm/submit.sh)}"
: "${SWEEP:?set SWEEP to the sweep file (a path every node can read)}"
: "${OUT:?set OUT to the results folder (on a file system every node can write)}"
n="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}"
k="$SLURM_ARRAY_TASK_ID"
loopsim="${LOOPSIM:-loopsim}"
[[ "$n" =~ ^[1-9][0-9]*$ ]] || fail "SHARDS=$n is not a positive whole number" "set SHARDS to N, the array's task count"

# The shards must be exactly 0 … N−1: an array of another range or step (0-9:2) would leave
# runs out of every shard, or run some twice.
if [ "${SLURM_ARRAY_TASK_COUNT:-}" != "$n" ] || [ "${SLURM_ARRAY_TASK_MIN:-}" != 0 ] \
    || [ "${SLURM_ARRAY_TASK_MAX:-}" != "$((n - 1))" ]; then
    fail "the array is ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} (${SLURM_ARRAY_TASK_COUNT:-?} tasks) but SHARDS is $n" \
        "submit with --array=0-$((n - 1)) and SHARDS=$n (a throttle such as %4 is fine), or use cluster/slurm/submit.sh"
fi
[ -r "$SWEEP" ] || fail "cannot read the sweep file $SWEEP on $(hostname)" "put it on a file system the compute nodes share"
mkdir -p "$OUT"

# loopsim runs OpenBLAS on one thread itself (its --jobs threads are the task's CPUs); this also
# stops the library from starting one thread per core of the node when it loads.
export OPENBLAS_NUM_THREADS=1
jobs="${SLURM_CPUS_PER_TASK:-1}"
echo "loopsim-sweep: shard $k/$n of $SWEEP on $(hostname), --jobs $jobs" >&2
"$loopsim" sweep "$SWEEP" --shard "$k/$n" --jobs "$jobs" --out "$OUT/shard-$k"
for f in "$OUT/shard-$k.parquet" "$OUT/shard-$k.csv"; do
    [ -s "$f" ] || fail "loopsim wrote no $f" "check that this loopsim build writes tables (loopsim sweep --help)"
done
