#!/usr/bin/env bash
# End-to-end test of scripts/slurm-sweep.sh on a real one-node Slurm cluster:
# installs slurmctld, slurmd and munge from the distribution's packages, starts
# munged, slurmctld and slurmd on localhost with a private configuration (own
# ports, spool and state directories under a temporary directory; nothing in
# /etc is changed), submits a small sweep as a job array plus the dependent merge
# job, and checks that the merged files equal a single-process run of the same
# sweep (every file but timing.csv, byte for byte). Stops the daemons it started.
#
# Skips (exit 0, with a message) when not root or without apt-get. Run by .ci/run
# after `cargo test --release`. Uses the release binary (built if missing).
#
# Two sweeps: the synthetic non-monotone outcome (hidden testing aid
# `--synthetic`) over 10 angles x 21 speeds in 3 shards (exercises refinement and
# non-monotone reports), then a real 2-angle x 3-speed sweep of the default
# scenario in 2 shards.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"

skip() { echo "slurm-ci-test: SKIP: $*"; exit 0; }
[[ "$(id -u)" == 0 ]] || skip "needs root to install and run Slurm"
command -v apt-get >/dev/null || skip "apt-get not available"


echo "slurm-ci-test: installing slurmctld slurmd munge"
export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi

target="${CARGO_TARGET_DIR:-$repo/target}"
derail="$target/release/derail"
[[ -x "$derail" ]] || cargo build --release --bin derail
[[ -x "$derail" ]] || { echo "slurm-ci-test: no binary at $derail" >&2; exit 1; }

work="$(mktemp -d /tmp/derail-slurm-ci.XXXXXX)"
chmod 755 "$work"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  # Wait for the daemons to exit (they write state while shutting down).
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  done
  if [[ $rc -ne 0 ]]; then
    echo "slurm-ci-test: FAILED (rc $rc); logs in $work" >&2
    for f in "$work"/*.log "$work"/*/logs/*.out; do [[ -f "$f" ]] && { echo "== $f"; tail -n 30 "$f"; }; done >&2
  else
    rm -rf "$work" || true
  fi
  exit $rc
}
trap cleanup EXIT

# munge with a private key and socket.
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
mkdir -p "$work/munge"
munged --key-file="$work/munge.key" --socket="$work/munge/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge.seed" --force
for _ in $(seq 50); do [[ -s "$work/munged.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$work/munged.pid")")

host="$(hostname -s)"
cpus="$(nproc)"
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
port=$(( 20000 + RANDOM % 20000 ))
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=derailci
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

slurmctld -i -f "$SLURM_CONF"
for _ in $(seq 50); do [[ -s "$work/slurmctld.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmctld.pid")")
slurmd -f "$SLURM_CONF"
for _ in $(seq 50); do [[ -s "$work/slurmd.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmd.pid")")

echo "slurm-ci-test: waiting for node $host"
for _ in $(seq 120); do
  state="$(sinfo -h -n "$host" -o %t 2>/dev/null || true)"
  [[ "$state" == idle* || "$state" == mix* ]] && break
  sleep 0.5
done
[[ "$state" == idle* || "$state" == mix* ]] || { echo "node state: '$state'" >&2; exit 1; }

check_sweep() { # NAME SHARDS SWEEP ARGS...
  local name="$1" shards="$2"; shift 2
  echo "slurm-ci-test: [$name] single-process reference run"
  "$derail" sweep "$@" --threads 2 --out "$work/$name-single" > /dev/null
  echo "slurm-ci-test: [$name] submitting $shards shards and the merge job"
  local ids array_id merge_id left=1
  ids="$(scripts/slurm-sweep.sh --shards "$shards" --cpus 1 --out "$work/$name" --derail "$derail" -- "$@")"
  read -r array_id merge_id <<< "$ids"
  echo "slurm-ci-test: [$name] array job $array_id, merge job $merge_id"
  for _ in $(seq 1200); do
    left="$(squeue -h -j "$array_id,$merge_id" 2>/dev/null | wc -l)"
    [[ "$left" == 0 ]] && break
    sleep 0.5
  done
  [[ "$left" == 0 ]] || { echo "[$name] jobs still queued after 600 s" >&2; squeue >&2; exit 1; }
  [[ -f "$work/$name/merged/boundary.csv" ]] || { echo "[$name] merge produced no boundary.csv" >&2; exit 1; }
  for ((i = 0; i < shards; i++)); do
    [[ -f "$work/$name/shard-$i/grid.csv" ]] || { echo "[$name] shard $i missing" >&2; exit 1; }
  done
  diff -r -x timing.csv "$work/$name-single" "$work/$name/merged"
  echo "slurm-ci-test: [$name] OK: $shards shards merged equal the single-process run"
}

check_sweep synthetic 3 --synthetic non-monotone --angles 0:45:5 --speeds 50:250:10
check_sweep collision 2 --scenario "$repo/scenarios/en15227-obstacle.toml" --angles 0:15:15 --speeds 100:140:20
echo "slurm-ci-test: OK"
