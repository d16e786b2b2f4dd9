#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang 14 (build-fuzz/, ASan + UBSan, every
# library instrumented) and runs each target for a time box, one after another.
#   tools/fuzz.sh [SECONDS]                      every target, SECONDS each (default 60)
#   OVERCAST_FUZZ_TARGETS="gltf sky_exr" tools/fuzz.sh 600   only these targets
#   OVERCAST_FUZZ_JOBS=1 tools/fuzz.sh           build parallelism (default: nproc)
# Each target starts from a scratch copy of its seed corpus (tests/fuzz/corpus/<name>, never
# modified), its regression inputs (tests/fuzz/regressions/<name>) and the generated big ones,
# with its dictionary and -max_len. Prints per target the executions, the coverage (libFuzzer's
# cov: and ft: at the end) and any crash file; logs, grown corpora and crash files stay in
# build-fuzz/fuzz-run/ until the next run. Exit status 1 when any target crashed, leaked, timed
# out or ran out of memory (add the file to tests/fuzz/regressions/<name>/ once fixed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seconds=${1:-60}
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: tools/fuzz.sh [SECONDS]" >&2
  exit 2
fi
tools/bootstrap.sh >/dev/null

build=build-fuzz
jobs=${OVERCAST_FUZZ_JOBS:-$(nproc)}
cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DOVERCAST_FUZZ=ON -DOVERCAST_WERROR=ON -DOVERCAST_VULKAN=OFF -DOVERCAST_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target fuzz_all

run="$build/fuzz-run"
rm -rf "$run"
mkdir -p "$run/corpus" "$run/artifacts" "$run/logs"
"$build/bin/fuzz_gen_regressions" "$run/generated"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

failed=0
summary="$run/summary.tsv"
printf 'target\texecutions\texec_per_s\tcov\tft\tcorpus\tresult\n' >"$summary"
printf '%-18s %12s %8s %7s %7s %7s  %s\n' target executions exec/s cov ft corpus result
while IFS=$'\t' read -r name binary corpus regressions _generated max_len dict; do
  [[ "$name" == \#* || -z "$name" ]] && continue
  if [ -n "${OVERCAST_FUZZ_TARGETS:-}" ] && ! [[ " $OVERCAST_FUZZ_TARGETS " == *" $name "* ]]; then
    continue
  fi
  work="$run/corpus/$name"
  artifacts="$run/artifacts/$name"
  log="$run/logs/$name.log"
  mkdir -p "$work" "$artifacts"
  cp -R "$corpus/." "$work/"
  inputs=("$work")
  [ -d "$regressions" ] && inputs+=("$regressions")
  [ -d "$run/generated/$name" ] && inputs+=("$run/generated/$name")
  # A fixed seed (OVERCAST_FUZZ_SEED, default 1): a CI run can be replayed exactly.
  args=(-seed="${OVERCAST_FUZZ_SEED:-1}" -max_total_time="$seconds" -max_len="$max_len" -timeout=30 -rss_limit_mb=2560
        -print_final_stats=1 -artifact_prefix="$artifacts/")
  [ "$dict" != "-" ] && args+=(-dict="$dict")
  rc=0
  "$binary" "${args[@]}" "${inputs[@]}" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  last=$(grep -E '^#[0-9]+.* cov: ' "$log" | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  units=$(find "$work" -type f | wc -l)
  found=$(find "$artifacts" -type f | sort)
  result=ok
  if [ -n "$found" ] || [ "$rc" -ne 0 ]; then
    failed=1
    result="FAILED (exit $rc; log $log)"
  fi
  printf '%-18s %12s %8s %7s %7s %7s  %s\n' "$name" "${execs:-?}" "${speed:-?}" "${cov:-?}" "${ft:-?}" "$units" "$result"
  for f in $found; do echo "    crash file: $f"; done
  # CI keeps only what is printed: the failure's own lines (the invariant, the sanitizer's report
  # head, the frame in the target, the input as base64), so a crash can be replayed from CI's log.
  if [ "$result" != ok ]; then
    grep -E 'fuzz invariant failed|ERROR: |runtime error|SUMMARY: |in LLVMFuzzerTestOneInput|^Base64: ' "$log" |
      head -n 12 | cut -c 1-2000 | sed 's/^/    | /' || true
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "${execs:-}" "${speed:-}" "${cov:-}" "${ft:-}" "$units" "$result" >>"$summary"
done <"$build/fuzz_targets.tsv"

if [ "$failed" -ne 0 ]; then
  echo "fuzz: some targets found problems (crash files above; reproduce with the target binary and the file)" >&2
  exit 1
fi
echo "fuzz: no crashes ($seconds s per target; logs in $run/logs)"
