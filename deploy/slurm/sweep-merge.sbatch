#!/usr/bin/env bash
# The merge of a sharded sweep: `rspm sweep merge OUT/shards/0 ... OUT/shards/N-1 --out
# OUT/merged` writes into OUT/merged what the unsharded sweep writes (rows.parquet, sweep.json, summary.json,
# report.md, figures/). submit.sh submits it to start after every task of the array job
# (sweep-array.sbatch) succeeded: `--dependency=afterok:<array job id>`.
#
# Environment (sbatch hands the submitting shell's environment to the job):
#   RSPM           the rspm binary [rspm, from PATH]
#   SWEEP_OUT      the sweep's output folder, holding shards/0 ... shards/N-1   (required)
#   SWEEP_SHARDS   N, the number of shards                                      (required)
#   SWEEP_MODULES  environment modules to `module load` first, space-separated [none]
# Every shard is named, so a missing one is an error of rspm naming its indices.
#
# Requests: edit these lines, or override them on sbatch's command line.
#SBATCH --job-name=rspm-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=rspm-sweep-merge-%j.out
set -euo pipefail

: "${SWEEP_OUT:?sweep-merge.sbatch: set SWEEP_OUT to the output folder}"
if ! [[ ${SWEEP_SHARDS:-} =~ ^[1-9][0-9]*$ ]]; then
  echo "sweep-merge.sbatch: SWEEP_SHARDS is '${SWEEP_SHARDS:-}', not a positive number of shards" >&2
  exit 2
fi

if [[ -n ${SWEEP_MODULES:-} ]]; then
  if ! type module >/dev/null 2>&1; then
    echo "sweep-merge.sbatch: SWEEP_MODULES is set but this shell has no module command (submit from a login shell, or start the script with #!/bin/bash -l)" >&2
    exit 2
  fi
  # shellcheck disable=SC2086 # the list is split on purpose
  module load $SWEEP_MODULES
fi

dirs=()
for ((i = 0; i < SWEEP_SHARDS; i++)); do
  dirs+=("$SWEEP_OUT/shards/$i")
done
# Into a folder of its own: an output folder is replaced whole (docs/output.md), and OUT
# holds the shards and the logs.
echo "rspm sweep merge: $SWEEP_SHARDS shards into $SWEEP_OUT/merged"
exec "${RSPM:-rspm}" sweep merge "${dirs[@]}" --out "$SWEEP_OUT/merged"
