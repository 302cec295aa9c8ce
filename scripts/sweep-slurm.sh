#!/usr/bin/env bash
# Runs a cellflow sweep on a Slurm cluster: a job array with one task per shard,
# then a job that starts once every shard has succeeded and merges their tables
# into OUT/results.csv.
#
#   scripts/sweep-slurm.sh SPEC OUT SHARDS [SBATCH OPTION]...
#   scripts/sweep-slurm.sh sweeps/fig4b_clusters.sweep.ron out/sweep4b 8 --cpus-per-task=4 --time=02:00:00
#
# Task I runs `cellflow sweep SPEC --out OUT --shard I/SHARDS --jobs CPUS` (CPUS is
# the task's --cpus-per-task). A shard that stopped (time limit, node failure) keeps
# its finished runs: submit the same command again and only the rest are computed.
# CELLFLOW names the binary (default: cellflow on PATH); sbatch options go to both
# jobs. --print prints the shard and merge commands instead of submitting them.
set -euo pipefail
print=false
if [[ ${1:-} == --print ]]; then
  print=true
  shift
fi
if [[ $# -lt 3 ]]; then
  echo "usage: $0 [--print] SPEC OUT SHARDS [SBATCH OPTION]..." >&2
  exit 2
fi
spec=$1 out=$2 shards=$3
shift 3
if ! [[ $shards =~ ^[1-9][0-9]*$ ]]; then
  echo "error: SHARDS must be a positive whole number, not '$shards'" >&2
  exit 2
fi
cellflow=${CELLFLOW:-cellflow}
# The command of shard $1 on $2 threads (both may be shell variables of the task).
shard_command() {
  printf '%q sweep %q --out %q --shard %s/%s --jobs %s' \
    "$cellflow" "$spec" "$out" "$1" "$shards" "$2"
}
merge_command=$(printf '%q sweep merge %q' "$cellflow" "$out")
if $print; then
  for ((i = 0; i < shards; i++)); do
    shard_command "$i" 1
    echo
  done
  echo "$merge_command"
  exit 0
fi
mkdir -p "$out"
array=$(sbatch --parsable --job-name=cellflow-sweep --array=0-$((shards - 1)) \
  --output="$out/slurm-%A_%a.out" "$@" \
  --wrap "$(shard_command '$SLURM_ARRAY_TASK_ID' '${SLURM_CPUS_PER_TASK:-1}')")
array=${array%%;*}
merge=$(sbatch --parsable --job-name=cellflow-merge --dependency=afterok:"$array" \
  --output="$out/slurm-%j-merge.out" "$@" --wrap "$merge_command")
echo "submitted: shards as array job $array, the merge as job ${merge%%;*} (output in $out)"
