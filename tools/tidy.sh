#!/usr/bin/env bash
# clang-tidy-14 over our own sources, with the checks of .clang-tidy, using the compile database
# of a build (CMAKE_EXPORT_COMPILE_COMMANDS is on for the top-level project). Fails on any finding
# (every enabled check is an error here).
#   tools/tidy.sh [BUILD_DIR]          the files changed against the merge base with origin/main
#                                      (or main) plus the fixed list below: what CI runs
#   OVERCAST_TIDY_ALL=1 tools/tidy.sh  every .cpp of ours in the compile database
# OVERCAST_TIDY_JOBS (default: nproc) files are checked in parallel.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=${1:-build}
db="$build/compile_commands.json"
[ -f "$db" ] || { echo "tidy.sh: $db not found (configure $build first)" >&2; exit 2; }
tidy=$(command -v clang-tidy-14 || true)
[ -n "$tidy" ] || { echo "tidy.sh: clang-tidy-14 not found (tools/bootstrap.sh installs it)" >&2; exit 2; }
jobs=${OVERCAST_TIDY_JOBS:-$(nproc)}

# Our translation units in the database: not third-party code, not generated files.
mapfile -t ours < <(python3 - "$db" "$root" <<'PY'
import json, os, sys
db, root = sys.argv[1], os.path.realpath(sys.argv[2])
seen = set()
for e in json.load(open(db)):
    f = os.path.realpath(os.path.join(e["directory"], e["file"]))
    rel = os.path.relpath(f, root)
    if rel.startswith("..") or not rel.endswith(".cpp") or rel.split(os.sep)[0].startswith("build"):
        continue
    if rel not in seen:
        seen.add(rel)
        print(rel)
PY
)

# The fixed list: the error system and the CLI's exit-code table, checked on every run.
fixed=(
  tools/overcast/cli_common.cpp
  baker/src/shard.cpp
  baker/src/probe_file.cpp
)
if [ "${OVERCAST_TIDY_ALL:-0}" = 1 ]; then
  files=("${ours[@]}")
else
  base=$(git merge-base HEAD origin/main 2>/dev/null || git merge-base HEAD main 2>/dev/null || echo HEAD)
  mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" -- '*.cpp'; git ls-files --others --exclude-standard -- '*.cpp')
  files=()
  for f in "${fixed[@]}" "${changed[@]}"; do
    for o in "${ours[@]}"; do
      if [ "$f" = "$o" ]; then files+=("$f"); break; fi
    done
  done
  mapfile -t files < <(printf '%s\n' "${files[@]}" | sort -u)
fi
[ "${#files[@]}" -gt 0 ] || { echo "tidy.sh: nothing to check"; exit 0; }

echo "tidy.sh: ${#files[@]} files, $jobs at a time" >&2
log=$(mktemp)
trap 'rm -f "$log"' EXIT
start=$(date +%s)
# --warnings-as-errors='*': a finding fails the file; output is kept per file, printed once.
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -I{} sh -c \
  'out=$("$0" -p "$1" --quiet --warnings-as-errors="*" "$2" 2>&1) || { printf "%s\n" "$out"; echo "tidy.sh: FAILED $2"; }' \
  "$tidy" "$build" {} >"$log" 2>&1 || true
echo "tidy.sh: $(( $(date +%s) - start )) s" >&2
if grep -q '^tidy.sh: FAILED' "$log"; then
  grep -v '^[0-9]* warnings\? generated\.$\|^Suppressed\|^Use -header-filter\|^Use -system-headers' "$log" >&2
  exit 1
fi
echo "tidy.sh: clean" >&2
