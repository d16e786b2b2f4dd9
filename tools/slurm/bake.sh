#!/usr/bin/env bash
# A sharded bake on a Slurm cluster: a job array of `overcast bake --shard K/N` (one task per
# shard) and a merge job that runs after every task succeeded (`overcast merge`, spec/shard.md).
#
#   tools/slurm/bake.sh SCENE -o OUT.ovc --shards N [options] [sbatch options]
#   tools/slurm/bake.sh --resubmit SHARD_DIR K [K...] [sbatch options]
#
# Options:
#   --bake "ARGS"      options of `overcast bake` for every shard (word-split: --spacing 1 --rays 64 ...);
#                      the merged file is the one `overcast bake SCENE -o OUT ARGS` writes, byte for byte
#   --shard-dir DIR    where the shard files, job scripts and logs go (default OUT.shards/); it and
#                      SCENE and OUT must be on a file system every node sees
#   --overcast PATH    the overcast binary the nodes run (default: $OVERCAST, else `overcast` on
#                      PATH, else build/bin/overcast of this checkout)
#   --json             print the job ids as JSON
# Every other argument goes to sbatch for both jobs, in the --name=value form (--partition=bake,
# --account=..., --time=..., --cpus-per-task=8, --mem=16G, --qos=...). Each shard bakes with
# --cpus-per-task threads (every hardware thread of its node when unset).
#
# A failed (or killed) shard leaves no shard file (the writer is atomic) and its merge job never
# runs (afterok); `--resubmit SHARD_DIR K` submits shard K alone again, with the original sbatch
# options, and a new merge job after it (the old one, if still pending, is cancelled).
# Prints "shards: JOBID (array 0-(N-1))" and "merge: JOBID"; exit 0 when submitted, 2 bad
# arguments, 1 sbatch failed.
set -euo pipefail

die() { echo "slurm/bake.sh: $*" >&2; exit 2; }
abs() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }

sbatch_bin=${SBATCH:-sbatch}
json=0
resubmit=""
scene="" out="" shards="" bake_args="" shard_dir="" overcast="${OVERCAST:-}"
sbatch_opts=()
resubmit_ks=()

if [ "${1:-}" = "--resubmit" ]; then
  [ $# -ge 3 ] || die "usage: --resubmit SHARD_DIR K [K...] [sbatch options]"
  resubmit=$(abs "$2"); shift 2
  while [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; do resubmit_ks+=("$1"); shift; done
  [ ${#resubmit_ks[@]} -gt 0 ] || die "--resubmit: no shard number K given"
  while [ $# -gt 0 ]; do
    case "$1" in
      --json) json=1 ;;
      *) sbatch_opts+=("$1") ;;
    esac
    shift
  done
else
  while [ $# -gt 0 ]; do
    case "$1" in
      -o|--output) [ $# -ge 2 ] || die "$1 needs a value"; out=$2; shift ;;
      --shards) [ $# -ge 2 ] || die "$1 needs a value"; shards=$2; shift ;;
      --bake) [ $# -ge 2 ] || die "$1 needs a value"; bake_args=$2; shift ;;
      --shard-dir) [ $# -ge 2 ] || die "$1 needs a value"; shard_dir=$2; shift ;;
      --overcast) [ $# -ge 2 ] || die "$1 needs a value"; overcast=$2; shift ;;
      --json) json=1 ;;
      -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
      -*) sbatch_opts+=("$1") ;;
      *) if [ -z "$scene" ]; then scene=$1; else die "unexpected argument '$1' (give sbatch options as --name=value)"; fi ;;
    esac
    shift
  done
  [ -n "$scene" ] || die "no SCENE given"
  [ -n "$out" ] || die "no -o OUT given"
  [[ "$shards" =~ ^[0-9]+$ ]] && [ "$shards" -ge 1 ] && [ "$shards" -le 65536 ] || die "--shards N: N must be 1..65536"
  [ -f "$scene" ] || die "$scene: no such file"
  scene=$(abs "$scene")
  out=$(abs "$out")
  shard_dir=$(abs "${shard_dir:-$out.shards}")
  if [ -z "$overcast" ]; then
    if command -v overcast >/dev/null 2>&1; then overcast=$(command -v overcast)
    else overcast="$(cd "$(dirname "$0")/../.." && pwd)/build/bin/overcast"; fi
  fi
  [ -x "$overcast" ] || die "$overcast: not an executable overcast (give --overcast PATH)"
  overcast=$(abs "$overcast")
  mkdir -p "$shard_dir/logs"
  # The job scripts: everything a node needs, so a shard can be resubmitted from them alone.
  # shellcheck disable=SC2206
  bake_words=($bake_args)
  {
    echo '#!/usr/bin/env bash'
    echo '# One shard of a sharded overcast bake (tools/slurm/bake.sh); SLURM_ARRAY_TASK_ID is K.'
    echo 'set -euo pipefail'
    echo "k=\${SLURM_ARRAY_TASK_ID:?run as a Slurm array task}"
    printf 'exec %q bake %q -o %q/shard-"$k".ovcs --shard "$k/%s" --threads "${SLURM_CPUS_PER_TASK:-0}"' \
      "$overcast" "$scene" "$shard_dir" "$shards"
    for w in "${bake_words[@]}"; do printf ' %q' "$w"; done
    echo
  } > "$shard_dir/shard.sbatch"
  {
    echo '#!/usr/bin/env bash'
    echo '# The merge of a sharded overcast bake (tools/slurm/bake.sh).'
    echo 'set -euo pipefail'
    printf 'exec %q merge' "$overcast"
    for ((k = 0; k < shards; ++k)); do printf ' %q' "$shard_dir/shard-$k.ovcs"; done
    printf ' -o %q\n' "$out"
  } > "$shard_dir/merge.sbatch"
  {
    printf 'shards=%q\n' "$shards"
    declare -p sbatch_opts
  } > "$shard_dir/job.env"
fi

submit() {  # sbatch --parsable ...: prints the job id
  local id
  if ! id=$("$sbatch_bin" --parsable "$@"); then echo "slurm/bake.sh: sbatch failed" >&2; exit 1; fi
  printf '%s\n' "${id%%;*}"
}

if [ -n "$resubmit" ]; then
  [ -f "$resubmit/job.env" ] && [ -f "$resubmit/shard.sbatch" ] || die "$resubmit: not a shard folder of tools/slurm/bake.sh"
  extra=("${sbatch_opts[@]+"${sbatch_opts[@]}"}")
  # shellcheck disable=SC1091
  source "$resubmit/job.env"
  for k in "${resubmit_ks[@]}"; do [ "$k" -lt "$shards" ] || die "shard $k: the bake has $shards shards (0..$((shards - 1)))"; done
  shard_dir=$resubmit
  array=$(IFS=,; echo "${resubmit_ks[*]}")
  if [ -f "$shard_dir/merge.jobid" ] && command -v scancel >/dev/null 2>&1; then
    scancel --state=PENDING "$(cat "$shard_dir/merge.jobid")" 2>/dev/null || true
  fi
else
  extra=()
  array="0-$((shards - 1))"
fi

opts=("${sbatch_opts[@]+"${sbatch_opts[@]}"}" "${extra[@]+"${extra[@]}"}")
shard_job=$(submit --job-name=overcast-shard --array="$array" --output="$shard_dir/logs/shard-%a-%A.log" \
  "${opts[@]+"${opts[@]}"}" "$shard_dir/shard.sbatch")
merge_job=$(submit --job-name=overcast-merge --dependency="afterok:$shard_job" --output="$shard_dir/logs/merge-%j.log" \
  "${opts[@]+"${opts[@]}"}" "$shard_dir/merge.sbatch")
echo "$merge_job" > "$shard_dir/merge.jobid"

if [ "$json" = 1 ]; then
  printf '{"shard_job": "%s", "array": "%s", "merge_job": "%s", "shard_dir": "%s"}\n' "$shard_job" "$array" "$merge_job" "$shard_dir"
else
  echo "shards: $shard_job (array $array)"
  echo "merge: $merge_job (after the shards succeed)"
  echo "shard folder: $shard_dir (resubmit a failed shard: $0 --resubmit $shard_dir K)"
fi
