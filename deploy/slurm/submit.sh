#!/usr/bin/env bash
# Submits a sharded robustness sweep to Slurm: an array of SHARDS tasks, each running one
# shard (sweep-array.sbatch), and the merge (sweep-merge.sbatch), which starts only after
# every task succeeded (--dependency=afterok) and is cancelled if one fails.
#
#   deploy/slurm/submit.sh SPEC OUT SHARDS [SBATCH_OPTION...]
#
# SPEC is the sweep file, OUT the output folder (merged/ the merged sweep, shards/I and logs/
# inside it), SHARDS the number of tasks. Options after SHARDS go to both sbatch calls
# (e.g. --partition=short --account=lab --time=00:20:00) and win over the scripts'
# #SBATCH lines. RSPM names the rspm binary (default: rspm from PATH); it is resolved here
# to an absolute path, as are SPEC and OUT, so the jobs do not depend on their folder.
# Prints `array_job=ID` and `merge_job=ID`.
set -euo pipefail

usage() {
  echo "usage: deploy/slurm/submit.sh SPEC OUT SHARDS [SBATCH_OPTION...]" >&2
  exit 2
}
(($# >= 3)) || usage
spec=$1 out=$2 shards=$3
shift 3
if ! [[ $shards =~ ^[1-9][0-9]*$ ]]; then
  echo "submit.sh: SHARDS is '$shards', not a positive number" >&2
  exit 2
fi
if [[ ! -f $spec ]]; then
  echo "submit.sh: no sweep file at $spec" >&2
  exit 2
fi
if ! rspm=$(command -v "${RSPM:-rspm}"); then
  echo "submit.sh: no rspm binary '${RSPM:-rspm}' (set RSPM to its path)" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)

export RSPM SWEEP_SPEC SWEEP_OUT SWEEP_SHARDS
RSPM=$(realpath "$rspm")
SWEEP_SPEC=$(realpath "$spec")
SWEEP_OUT=$(realpath -m "$out")
SWEEP_SHARDS=$shards
# Slurm opens the log files but does not create their folder.
mkdir -p "$SWEEP_OUT/logs"

# --parsable prints "ID" or "ID;CLUSTER".
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" \
  --output="$SWEEP_OUT/logs/%x-%A_%a.out" "$@" "$here/sweep-array.sbatch")
array=${array%%;*}
if ! merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$SWEEP_OUT/logs/%x-%j.out" "$@" "$here/sweep-merge.sbatch"); then
  echo "submit.sh: the merge job was refused; cancelling the array job $array" >&2
  scancel "$array"
  exit 2
fi
merge=${merge%%;*}
echo "array_job=$array"
echo "merge_job=$merge"
