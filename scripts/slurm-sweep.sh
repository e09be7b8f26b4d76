#!/usr/bin/env bash
# Run a `derail sweep` on a Slurm cluster: one job-array task per shard (split by
# angle), then a merge job that starts when every shard succeeded.
#
#   scripts/slurm-sweep.sh --shards N --out DIR [--cpus C] [--derail PATH] \
#       [--sbatch "EXTRA SBATCH OPTIONS"] -- SWEEP ARGS...
#
# SWEEP ARGS are passed to `derail sweep` unchanged (--scenario, --angles,
# --speeds, --refine-kmh, --mcap, ...; not --out/--shard/--threads). Shard i
# writes DIR/shard-i (resumable: a requeued task continues where it stopped), the
# merge job writes DIR/merged — the same files a single-machine run writes. Logs
# go to DIR/logs. Prints the two job ids ("ARRAY_ID MERGE_ID"). Every path must be
# on a file system shared by the nodes. Partition, account, time limit: pass them
# with --sbatch "-p short -t 1:00:00" or the usual SBATCH_* environment variables.
set -euo pipefail

shards=""; out=""; cpus=2; derail="derail"; extra=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --derail) derail="$2"; shift 2 ;;
    --sbatch) extra="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "slurm-sweep.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$shards" || -z "$out" || ! "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm-sweep.sh: --shards N (N >= 1) and --out DIR are required (see --help)" >&2
  exit 2
fi
command -v sbatch >/dev/null || { echo "slurm-sweep.sh: sbatch not found" >&2; exit 2; }
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
if [[ "$derail" == */* ]]; then derail="$(cd "$(dirname "$derail")" && pwd)/$(basename "$derail")"; fi

# Quote the sweep arguments once, for the job scripts.
sweep_args=""
for a in "$@"; do sweep_args+=" $(printf '%q' "$a")"; done
q_derail=$(printf '%q' "$derail"); q_out=$(printf '%q' "$out")

# shellcheck disable=SC2086
array_id=$(sbatch --parsable $extra --job-name=derail-sweep --array="0-$((shards - 1))" \
  --cpus-per-task="$cpus" --output="$out/logs/shard-%a.out" --wrap \
  "exec $q_derail sweep$sweep_args --threads $cpus --shard \$SLURM_ARRAY_TASK_ID/$shards --out $q_out/shard-\$SLURM_ARRAY_TASK_ID --resume")
array_id="${array_id%%;*}"

merge_dirs=""
for ((i = 0; i < shards; i++)); do merge_dirs+=" $q_out/shard-$i"; done
# shellcheck disable=SC2086
merge_id=$(sbatch --parsable $extra --job-name=derail-merge --dependency="afterok:$array_id" \
  --cpus-per-task=1 --output="$out/logs/merge.out" --wrap \
  "exec $q_derail merge$merge_dirs --out $q_out/merged")
merge_id="${merge_id%%;*}"
echo "$array_id $merge_id"
