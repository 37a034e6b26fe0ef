#!/usr/bin/env bash
# Submits a loopsim sweep to Slurm: a job array of N shards (cluster/slurm/sweep.sbatch), then
# `loopsim sweep merge` as a job that starts only once every array task has succeeded
# (--dependency=afterok on the array's job id), writing OUT/merged.parquet and OUT/merged.csv.
# Slurm's own array and dependency machinery does the scheduling; nothing here waits or polls.
#
#   bash cluster/slurm/submit.sh SWEEP.toml OUT_DIR [N]
#   CPUS=8 SBATCH_PARTITION=short bash cluster/slurm/submit.sh my_sweep.toml /shared/me/run1 32
#
# Arguments: the sweep file; the results folder (on a file system the nodes share; new or
# without shard tables, so that no table of an earlier run is merged); N, the number of shards
# (default 4, or SHARDS). Environment: CPUS, CPUs (and --jobs threads) per shard (default 4);
# LOOPSIM, the binary on the nodes (default `loopsim` on their PATH); sbatch's own SBATCH_*
# variables (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT, …) apply to both jobs.
# Try the sweep with cluster/local-array.sh first: it checks on one machine that the merged
# table equals the unsharded one.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage="usage: bash cluster/slurm/submit.sh SWEEP.toml OUT_DIR [N]   (env: SHARDS, CPUS, LOOPSIM)"

die() {
    echo "error: $1" >&2
    echo "  help: $2" >&2
    exit 2
}

{ [ $# -ge 2 ] && [ $# -le 3 ]; } || die "expected a sweep file, a results folder and optionally N" "$usage"
[ -f "$1" ] || die "no such sweep file: $1" "give the path of a sweep file (scenarios/sweeps/ has examples)"
sweep="$(realpath "$1")"
out="$(realpath -m "$2")"
shards="${3:-${SHARDS:-4}}"
cpus="${CPUS:-4}"
loopsim="${LOOPSIM:-loopsim}"
for v in "N=$shards" "CPUS=$cpus"; do
    [[ "${v#*=}" =~ ^[1-9][0-9]*$ ]] || die "$v is not a positive whole number" "$usage"
done
command -v sbatch >/dev/null || die "sbatch is not on the PATH" "run this on a Slurm login node"

mkdir -p "$out"
if compgen -G "$out/shard-*" >/dev/null || [ -e "$out/merged.parquet" ]; then
    die "$out already holds shard or merged tables" "give a new results folder, so that no table of an earlier run is merged"
fi

# The array: task K runs shard K/N (sweep.sbatch checks that the array is exactly 0-(N-1)).
array_id="$(sbatch --parsable \
    --array="0-$((shards - 1))" \
    --cpus-per-task="$cpus" \
    --output="$out/slurm-%A_%a.out" \
    --export="ALL,SWEEP=$sweep,OUT=$out,SHARDS=$shards,LOOPSIM=$loopsim" \
    "$here/sweep.sbatch")"
array_id="${array_id%%;*}" # --parsable prints "id" or "id;cluster"

# The merge: the shards' tables named one by one (not a glob), so that a missing shard is an
# error of the merge, never a smaller table. afterok on an array's id waits for all its tasks;
# if one fails the dependency can never be met and --kill-on-invalid-dep cancels the merge
# instead of leaving it pending.
inputs=()
for ((k = 0; k < shards; k++)); do
    inputs+=("$out/shard-$k.parquet")
done
merge_cmd="$(printf '%q ' env OPENBLAS_NUM_THREADS=1 "$loopsim" sweep merge "$out/merged" "${inputs[@]}")"
merge_id="$(sbatch --parsable \
    --dependency="afterok:$array_id" \
    --kill-on-invalid-dep=yes \
    --job-name=loopsim-merge \
    --ntasks=1 --cpus-per-task=1 \
    --output="$out/slurm-%j-merge.out" \
    --wrap="$merge_cmd")"
merge_id="${merge_id%%;*}"

echo "submitted  array $array_id: $shards shards of $sweep, $cpus CPUs each"
echo "submitted  merge $merge_id after it: $out/merged.parquet and $out/merged.csv"
echo "watch      squeue -j $array_id,$merge_id    (then: sacct -j $array_id,$merge_id)"
