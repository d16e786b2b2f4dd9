#!/usr/bin/env bash
# blender.addon: runs room_test.py in a headless Blender with its own, empty user folders (the
# add-on is installed there, not in ~/.config/blender).
# Usage: run.sh ZIP MODULE_DIR OVERCAST WORK_DIR
set -euo pipefail
zip=$1 module=$2 cli=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v blender >/dev/null 2>&1; then
  echo "blender not found (tools/bootstrap.sh installs Debian's blender)" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work/user/config" "$work/user/scripts"
export BLENDER_USER_CONFIG="$work/user/config" BLENDER_USER_SCRIPTS="$work/user/scripts"
status=0
blender -b --factory-startup --python-exit-code 1 --python "$here/room_test.py" -- "$zip" "$module" "$cli" "$work/out" \
  >"$work/log.txt" 2>&1 || status=$?
cat "$work/log.txt"
exit "$status"
