# shellcheck shell=bash
# Sourced by the CTest scripts that need an optional tool (run_gltf_validator.sh,
# browser_report.sh) as
#   . "$(dirname "$0")/skip_or_fail.sh" REQUIRE_VARIABLE OVERCAST_BINARY WORK_DIR
# It sets what those scripts start from: here (this folder), root (the repository), bin and work
# (the two arguments), and `skip MESSAGE`, which exits 77 (CTest skip), or 1 (a failure) when the
# named OVERCAST_REQUIRE_* variable is 1: tools/test.sh sets it where bootstrap installed the
# tool, so a skip in CI would hide a broken install.
skip_or_fail() {
  local var=$1 message=$2
  if [ "${!var:-0}" = 1 ]; then
    echo "FAIL ($var=1): $message"
    exit 1
  fi
  echo "SKIP: $message"
  exit 77
}
require_variable=$1
skip() { skip_or_fail "$require_variable" "$1"; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC2034  # read by the scripts that source this file
{
  root=$(cd "$here/../.." && pwd)
  bin=$2
  work=$3
}
