#!/usr/bin/env bash
# One shard of a robustness sweep per task of a Slurm job array: task I of N runs
# `rspm sweep SPEC --out OUT/shards/I --shard I/N --jobs CPUS`. submit.sh submits it with
# the merge job (sweep-merge.sbatch) that waits for it; deploy/slurm/README.md tells more.
#
# Environment (sbatch hands the submitting shell's environment to the job):
#   RSPM           the rspm binary [rspm, from PATH]
#   SWEEP_SPEC     the sweep file (TOML)                                      (required)
#   SWEEP_OUT      the sweep's output folder; this task writes SWEEP_OUT/shards/I (required)
#   SWEEP_SHARDS   N, the number of shards [the array's size]
#   SWEEP_MODULES  environment modules to `module load` first, space-separated [none]
# The shard is the task's id, I = SLURM_ARRAY_TASK_ID, 0 <= I < N. Without SWEEP_SHARDS,
# N = SLURM_ARRAY_TASK_COUNT and the array must be exactly 0-(N-1) (`--array=0-3`, with or
# without a `%k` limit on how many run at once), which is checked. With it (submit.sh sets
# it), any tasks of 0-(N-1) may be submitted: `--array=2` reruns shard 2 alone.
# The worker threads are the CPUs Slurm gave the task (SLURM_CPUS_PER_TASK).
#
# Requests: edit these lines, or override any of them on sbatch's command line (its
# options win over #SBATCH lines), e.g. `--partition=short --time=00:20:00`.
#SBATCH --job-name=rspm-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=rspm-sweep-%A_%a.out
set -euo pipefail

fail() {
  echo "sweep-array.sbatch: $*" >&2
  exit 2
}

: "${SWEEP_SPEC:?sweep-array.sbatch: set SWEEP_SPEC to the sweep file}"
: "${SWEEP_OUT:?sweep-array.sbatch: set SWEEP_OUT to the output folder}"
for v in SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_MIN SLURM_ARRAY_TASK_MAX SLURM_ARRAY_TASK_COUNT; do
  [[ ${!v:-} =~ ^[0-9]+$ ]] || fail "$v is '${!v:-}', not a number: submit this script as a job array (sbatch --array=0-N)"
done
shard=$SLURM_ARRAY_TASK_ID
if [[ -n ${SWEEP_SHARDS:-} ]]; then
  [[ $SWEEP_SHARDS =~ ^[1-9][0-9]*$ ]] || fail "SWEEP_SHARDS is '$SWEEP_SHARDS', not a positive number of shards"
  shards=$SWEEP_SHARDS
elif ((SLURM_ARRAY_TASK_MIN == 0 && SLURM_ARRAY_TASK_MAX == SLURM_ARRAY_TASK_COUNT - 1)); then
  shards=$SLURM_ARRAY_TASK_COUNT
else
  fail "the array's task ids must be 0-$((SLURM_ARRAY_TASK_COUNT - 1)) for $SLURM_ARRAY_TASK_COUNT shards (it has $SLURM_ARRAY_TASK_COUNT tasks from $SLURM_ARRAY_TASK_MIN to $SLURM_ARRAY_TASK_MAX), or SWEEP_SHARDS must say how many shards there are"
fi
((shard < shards)) || fail "task $shard is not a shard of $shards (task ids are 0-$((shards - 1)))"

if [[ -n ${SWEEP_MODULES:-} ]]; then
  type module >/dev/null 2>&1 ||
    fail "SWEEP_MODULES is set but this shell has no module command (submit from a login shell, or start the script with #!/bin/bash -l)"
  # shellcheck disable=SC2086 # the list is split on purpose
  module load $SWEEP_MODULES
fi

echo "rspm sweep: shard $shard of $shards on $(hostname -s), worker threads: ${SLURM_CPUS_PER_TASK:-1}"
exec "${RSPM:-rspm}" sweep "$SWEEP_SPEC" --out "$SWEEP_OUT/shards/$shard" --shard "$shard/$shards" --jobs "${SLURM_CPUS_PER_TASK:-1}"
