#!/usr/bin/env bash
# The sharded bake on a real (private, single-node) Slurm cluster, end to end:
#  1. tools/slurm/local_cluster.sh starts munged, slurmctld and slurmd under WORK/cluster;
#  2. tools/slurm/bake.sh bakes the demo scene in 4 shards (job array + dependent merge job); the
#     merged file must equal a local single-run `overcast bake` byte for byte;
#  3. the same bake again, with shard 2 stopped mid-run and killed by `scancel --signal=KILL`: no
#     shard file and no temporary file is left, the merge job does not run, and
#     `bake.sh --resubmit DIR 2` (that shard alone) gives the same bytes;
#  4. the cluster is stopped by process id (also on failure).
# Usage: slurm_bake_test.sh OVERCAST_BINARY WORK_DIR SOURCE_DIR
# Without slurm-wlm/munge it skips (exit 77), or fails when OVERCAST_REQUIRE_SLURM=1 (tools/test.sh).
set -euo pipefail
bin=$1
work=$2
src=$3

for b in munged slurmctld slurmd sbatch scontrol scancel; do
  if ! command -v "$b" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$b" ]; then
    if [ "${OVERCAST_REQUIRE_SLURM:-0}" = 1 ]; then
      echo "FAIL: $b not found and OVERCAST_REQUIRE_SLURM=1 (tools/bootstrap.sh installs slurm-wlm and munge)" >&2
      exit 1
    fi
    echo "SKIP: $b not found (install slurm-wlm and munge: tools/bootstrap.sh)"
    exit 77
  fi
done
export PATH="$PATH:/usr/sbin"

# A run killed before its trap (a ctest timeout) left daemons: stop them by their pid files first.
[ -d "$work/cluster/run" ] && "$src/tools/slurm/local_cluster.sh" stop "$work/cluster"
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
cluster=$work/cluster
t_start=$(date +%s.%N)
trap '"$src/tools/slurm/local_cluster.sh" stop "$cluster"' EXIT
"$src/tools/slurm/local_cluster.sh" start "$cluster"
export SLURM_CONF=$cluster/etc/slurm.conf

fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*/logs/*.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }; done
  exit 1
}

# job_state ID: the distinct states of a job (every task of an array), space separated.
job_state() { scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort -u | tr '\n' ' '; }
# wait_done ID SECONDS: until every task COMPLETED; fails on any other end state.
wait_done() {
  local id=$1 limit=$2 st
  for _ in $(seq $((limit * 10))); do
    st=$(job_state "$id")
    case "$st" in
      "COMPLETED ") return 0 ;;
      *FAILED*|*CANCELLED*|*TIMEOUT*|*NODE_FAIL*|*OUT_OF_MEMORY*|*BOOT_FAIL*|*DEADLINE*) fail "job $id ended as: $st" ;;
    esac
    sleep 0.1
  done
  fail "job $id not done after $limit s (state: $st)"
}
json_field() { python3 -c 'import json, sys; print(json.load(sys.stdin)[sys.argv[1]])' "$1"; }

"$bin" demo --out "$work/scene" --no-render >/dev/null
scene=$work/scene/demo_scene.gltf
args="--spacing 1 --rays 32 --occlusion-rays 32 --bounces 1 --cell 4 --seed 7"
# shellcheck disable=SC2086
"$bin" bake "$scene" -o "$work/local.ovc" $args --threads 2 >/dev/null

# The script refuses bad arguments before submitting anything (exit 2).
expect_refusal() {  # expect_refusal WHAT ARGS...: exit 2 and a message
  local what=$1 rc=0 err
  shift
  err=$("$src/tools/slurm/bake.sh" "$@" 2>&1 >/dev/null) || rc=$?
  [ "$rc" = 2 ] || fail "bake.sh $what: exit $rc, expected 2"
  [ -n "$err" ] || fail "bake.sh $what: no message"
}
expect_refusal "without --shards" "$scene" -o "$work/x.ovc" --overcast "$bin"
expect_refusal "--shards 0" "$scene" -o "$work/x.ovc" --shards 0 --overcast "$bin"
expect_refusal "a missing scene" "$work/none.gltf" -o "$work/x.ovc" --shards 2 --overcast "$bin"
expect_refusal "--resubmit of no shard folder" --resubmit "$work" 1
[ -z "$(squeue -h 2>/dev/null)" ] || fail "a refused bake.sh submitted a job"

# 2. Four shards through Slurm.
t0=$(date +%s.%N)
ids=$("$src/tools/slurm/bake.sh" "$scene" -o "$work/a/level.ovc" --shards 4 --bake "$args" --overcast "$bin" --json \
  --shard-dir "$work/a" --cpus-per-task=1)
echo "submitted: $ids"
merge=$(echo "$ids" | json_field merge_job)
shard_job=$(echo "$ids" | json_field shard_job)
wait_done "$shard_job" 120
wait_done "$merge" 60
t1=$(date +%s.%N)
cmp "$work/local.ovc" "$work/a/level.ovc" || fail "the merged file differs from the local bake"
for k in 0 1 2 3; do
  [ -f "$work/a/shard-$k.ovcs" ] || fail "no shard file $k"
  "$bin" merge "$work/a/shard-$k.ovcs" -o "$work/a/alone.ovc" >/dev/null 2>&1 && fail "shard $k alone merged (no gap found)"
done
echo "4 shards via Slurm: byte-identical ($(stat -c %s "$work/a/level.ovc") bytes; shard files: $(stat -c %s "$work"/a/shard-*.ovcs | tr '\n' ' ')), $(python3 -c "print(round($t1 - $t0, 2))") s from submit to merged"

# 3. Shard 2 stopped mid-run (once it runs more than one thread: Embree's BVH build or the bake's
#    workers, after the scene is loaded) and killed by Slurm, then resubmitted alone.
wrapper=$work/overcast-wrapper.sh
cat > "$wrapper" <<EOF
#!/usr/bin/env bash
# Shard 2's first run is stopped once it runs more than one thread, so the test can kill it mid-run.
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ ! -e "$work/b/stopped" ]; then
  "$bin" "\$@" &
  pid=\$!
  # Polled with builtins only (no fork, no sleep: a few microseconds a look), so a shard that
  # traces for a tenth of a second is still caught before it writes.
  while :; do
    threads=0
    { while read -r key value; do [ "\$key" = Threads: ] && { threads=\$value; break; }; done < /proc/\$pid/status; } 2>/dev/null || break
    [ "\$threads" -gt 1 ] && break
  done
  kill -STOP \$pid
  if [ -d /proc/\$pid ]; then echo "\$pid" > "$work/b/stopped"; else echo done > "$work/b/finished-too-early"; fi
  wait \$pid
  exit \$?
fi
exec "$bin" "\$@"
EOF
chmod +x "$wrapper"
mkdir -p "$work/b"
ids=$("$src/tools/slurm/bake.sh" "$scene" -o "$work/b/level.ovc" --shards 4 --bake "$args" --overcast "$wrapper" --json \
  --shard-dir "$work/b" --cpus-per-task=1)
shard_job=$(echo "$ids" | json_field shard_job)
old_merge=$(echo "$ids" | json_field merge_job)
for _ in $(seq 600); do [ -e "$work/b/stopped" ] || [ -e "$work/b/finished-too-early" ] && break; sleep 0.1; done
[ -e "$work/b/stopped" ] || fail "shard 2 was not caught mid-run"
scancel --signal=KILL --full "${shard_job}_2"
for _ in $(seq 300); do
  st=$(job_state "${shard_job}_2")
  case "$st" in *CANCELLED*|*FAILED*) break ;; esac
  sleep 0.1
done
case "$st" in *CANCELLED*|*FAILED*) ;; *) fail "shard 2 not killed (state: $st)" ;; esac
for k in 0 1 3; do wait_done "${shard_job}_$k" 120; done
[ -e "$work/b/shard-2.ovcs" ] && fail "the killed shard left a shard file"
ls -a "$work/b" | grep -E '\.tmp|~' && fail "the killed shard left a temporary file"
sleep 1
st=$(job_state "$old_merge")
case "$st" in *PENDING*|*CANCELLED*) ;; *) fail "the merge job ran after a killed shard (state: $st)" ;; esac
[ -e "$work/b/level.ovc" ] && fail "a merged file exists although shard 2 was killed"
expect_refusal "--resubmit of shard 4 of 4" --resubmit "$work/b" 4
ids=$("$src/tools/slurm/bake.sh" --resubmit "$work/b" 2 --json)
echo "resubmitted: $ids"
wait_done "$(echo "$ids" | json_field shard_job)" 120
wait_done "$(echo "$ids" | json_field merge_job)" 60
cmp "$work/local.ovc" "$work/b/level.ovc" || fail "the merge after a killed and resubmitted shard differs from the local bake"
echo "killed shard 2 mid-run, resubmitted alone: byte-identical"
echo "PASS in $(python3 -c "import time; print(round(time.time() - $t_start, 1))") s"
