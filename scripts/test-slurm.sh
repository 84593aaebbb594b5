#!/usr/bin/env bash
# The Slurm test, for real: installs Slurm and MUNGE from Debian's packages (once),
# starts a one-node cluster on localhost from a temporary folder (munged, slurmctld,
# slurmd, each on its own socket or ports), runs a sweep unsharded, submits the same sweep
# through deploy/slurm/submit.sh as a 4-task job array plus its merge (afterok), waits,
# and checks that the merged rows.parquet, sweep.json, summary.json and report.md equal the
# unsharded run's byte for byte. Whatever happens, it cancels its jobs, stops the daemons
# it started by their pids and removes its folder.
#
# Needs root (apt, daemons run as root). Environment:
#   RSPM                an rspm binary to use [built here: cargo build --release --bin rspm]
#   SWEEP_SPEC          the sweep file [sweeps/smoke.toml]
#   SLURM_TEST_TIMEOUT  seconds to wait for the jobs [900]
set -euo pipefail
cd "$(dirname "$0")/.."
spec=$(realpath "${SWEEP_SPEC:-sweeps/smoke.toml}")
timeout_s=${SLURM_TEST_TIMEOUT:-900}
shards=4
started=${EPOCHREALTIME/./}

say() { printf 'test-slurm: %s\n' "$*"; }
die() {
  printf 'test-slurm: FAILED: %s\n' "$*" >&2
  exit 1
}
# Microseconds now; seconds (one decimal) from $1 to $2 microseconds.
now() { echo "${EPOCHREALTIME/./}"; }
secs() { printf '%d.%d' $((($2 - $1) / 1000000)) $((($2 - $1) / 100000 % 10)); }

# --- Debian's packages, installed once ---------------------------------------------------
missing=()
# (iproute2 for ss, which finds free ports.)
for p in slurmctld slurmd slurm-client munge iproute2; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  say "installing ${missing[*]} from Debian"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
t_install=$(now)

# --- rspm --------------------------------------------------------------------------------
if [[ -z ${RSPM:-} ]]; then
  say "building rspm (release)"
  cargo build --release --quiet --bin rspm
  RSPM=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')/release/rspm
fi
RSPM=$(realpath "$RSPM")
export RSPM
t_build=$(now)

# --- the cluster's folder and the cleanup that runs on every exit --------------------------
pids=() # daemons started here, as pid:name, in start order
submitted_jobs=() # job ids submitted here, cancelled on exit

stop_pid() { # pid name: TERM, up to 10 s, then KILL
  local pid=$1 name=$2 i
  kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || return 0
  for ((i = 0; i < 100; i++)); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  say "$name (pid $pid) ignored TERM for 10 s; killing it"
  kill -KILL "$pid" 2>/dev/null || true
}
cleanup() {
  local rc=$? i
  set +e
  trap - EXIT INT TERM
  if ((${#submitted_jobs[@]})); then
    scancel "${submitted_jobs[@]}" 2>/dev/null
    # Let slurmd end the jobs' steps before it stops.
    for ((i = 0; i < 100; i++)); do
      [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.1
    done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    stop_pid "${pids[i]%%:*}" "${pids[i]#*:}"
  done
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    wait "${pids[i]%%:*}" 2>/dev/null
  done
  rm -rf "$tmp"
  exit "$rc"
}
tmp=$(mktemp -d /tmp/rspm-slurm.XXXXXX)
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
# munged wants every folder above its socket searchable by all.
chmod 755 "$tmp"
mkdir -p "$tmp"/{munge,state,spool,log}

# A free TCP port from $1 up.
free_port() {
  local p=$1
  while [[ -n $(ss -Htln "sport = :$p") ]]; do p=$((p + 1)); done
  echo "$p"
}
# Waits up to $2 s for the command $3... to succeed; says what it waited for ($1) if not.
wait_for() {
  local what=$1 limit=$2 i
  shift 2
  for ((i = 0; i < limit * 10; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  die "$what: not ready after $limit s"
}

# --- munged on a private socket and key ----------------------------------------------------
mungekey --create --keyfile="$tmp/munge/munge.key"
munged --foreground --socket="$tmp/munge/munge.socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/log/munged.log" >>"$tmp/log/munged.out" 2>&1 &
pids+=("$!:munged")
munge_ok() { munge -n -S "$tmp/munge/munge.socket" | unmunge -S "$tmp/munge/munge.socket"; }
wait_for "munged (log $tmp/log/munged.log)" 10 munge_ok

# --- slurm.conf: one node, this machine, no cgroups or systemd -----------------------------
host=$(hostname -s)
ctld_port=$(free_port 6817)
slurmd_port=$(free_port $((ctld_port + 1)))
# The node as slurmd sees it (CPUs, sockets, cores, threads, memory), memory 10 % under.
node=$(slurmd -C | head -n 1)
mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node")
node=${node/RealMemory=$mem/RealMemory=$((mem * 9 / 10))}
cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node")
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=rspm-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
# Finished jobs stay visible to scontrol for the summary.
MinJobAge=3600
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
$node NodeAddr=127.0.0.1
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -f "$SLURM_CONF" >>"$tmp/log/slurmctld.out" 2>&1 &
pids+=("$!:slurmctld")
wait_for "slurmctld (log $tmp/log/slurmctld.log)" 30 scontrol ping
slurmd -D -N "$host" -f "$SLURM_CONF" >>"$tmp/log/slurmd.out" 2>&1 &
pids+=("$!:slurmd")
node_idle() { [[ $(sinfo -h -n "$host" -o %T) == idle ]]; }
if ! (wait_for "node $host idle" 60 node_idle); then
  sinfo -N -l >&2 || true
  tail -n 20 "$tmp/log/slurmd.log" >&2 || true
  die "the node $host did not become idle (slurmd log above)"
fi
t_cluster=$(now)
say "one-node cluster up: $host, ports $ctld_port/$slurmd_port, $cpus CPUs"

# --- the sweep, unsharded and through Slurm ------------------------------------------------
unsharded=$tmp/unsharded
sharded=$tmp/sharded
"$RSPM" sweep "$spec" --out "$unsharded" >"$tmp/log/unsharded.out" 2>&1 ||
  die "the unsharded sweep failed: $(tail -n 20 "$tmp/log/unsharded.out")"
t_unsharded=$(now)

t_submit=$(now)
waited=$SECONDS
submitted=$(deploy/slurm/submit.sh "$spec" "$sharded" "$shards" --cpus-per-task=1 --mem=1G) ||
  die "deploy/slurm/submit.sh failed (its message above)"
array=$(sed -n 's/^array_job=//p' <<<"$submitted")
merge=$(sed -n 's/^merge_job=//p' <<<"$submitted")
[[ -n $array && -n $merge ]] || die "submit.sh printed no job ids: $submitted"
submitted_jobs=("$array" "$merge")
say "submitted: array job $array ($shards tasks), merge job $merge (afterok:$array)"

# A job's field from scontrol, one line per array task.
field() { scontrol -o show job "$1" | grep -o "$2=[^ ]*" | cut -d= -f2-; }
# The final state of a job, or nothing while it is pending or running.
final_state() {
  local s
  s=$(field "$1" JobState)
  case $s in PENDING | RUNNING | CONFIGURING | COMPLETING | SUSPENDED | REQUEUED) ;; *) echo "$s" ;; esac
}
# A summary of every job, one line a task: its id, state, exit code, run time and log.
report_jobs() {
  local id line k v f
  for id in "$array" "$merge"; do
    scontrol -o show job "$id" | while read -r line; do
      f=()
      for k in JobName ArrayTaskId JobId JobState ExitCode RunTime StdOut; do
        v=$(grep -o " $k=[^ ]*" <<<" $line" | cut -d= -f2-) && f+=("$k=$v")
      done
      echo "  ${f[*]}"
    done | sort -V
  done
}
# On standard error: every job, and the end of the log of each that did not complete
# (the logs go with the cluster's folder).
explain_jobs() {
  local log
  report_jobs >&2
  report_jobs | grep -v 'JobState=COMPLETED' | sed -n 's/.*StdOut=//p' | while read -r log; do
    [[ -f $log ]] || continue
    echo "--- the end of $log" >&2
    tail -n 20 "$log" >&2
  done
}
until state=$(final_state "$merge") && [[ -n $state ]]; do
  for p in "${pids[@]}"; do
    kill -0 "${p%%:*}" 2>/dev/null || die "${p#*:} (pid ${p%%:*}) stopped while the jobs ran: $(tail -n 20 "$tmp"/log/"${p#*:}".*)"
  done
  if ((SECONDS - waited > timeout_s)); then
    explain_jobs
    die "the merge job $merge is still $(field "$merge" JobState) after $timeout_s s (the jobs, and the logs of those that did not complete, above)"
  fi
  sleep 1
done
t_sharded=$(now)

if [[ $state != COMPLETED ]]; then
  explain_jobs
  die "the merge job $merge ended $state (the jobs, and the logs of those that did not complete, above)"
fi
submitted_jobs=()

# --- the merged sweep is the unsharded one --------------------------------------------------
for f in rows.parquet sweep.json summary.json report.md; do
  cmp "$unsharded/$f" "$sharded/merged/$f" || die "$f of the $shards-shard sweep differs from the unsharded run's"
done
for ((i = 0; i < shards; i++)); do
  [[ -s $sharded/shards/$i/rows.parquet && -s $sharded/shards/$i/sweep.json ]] ||
    die "shard $i wrote no rows.parquet or sweep.json"
done

say "jobs:"
report_jobs
say "times: install $(secs "$started" "$t_install") s, rspm build $(secs "$t_install" "$t_build") s, cluster up $(secs "$t_build" "$t_cluster") s,"
say "  unsharded sweep $(secs "$t_cluster" "$t_unsharded") s, $shards-shard array + merge $(secs "$t_submit" "$t_sharded") s (submission to the merge's end), total $(secs "$started" "$(now)") s"
say "passed: rows.parquet, sweep.json, summary.json, report.md of the $shards-shard sweep equal the unsharded run's byte for byte"
