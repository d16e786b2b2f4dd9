# Sourced by the CTest scripts that need an optional tool (run_gltf_validator.sh,
# browser_report.sh): `skip_or_fail REQUIRE_VARIABLE MESSAGE` exits 77 (CTest skip), or 1 (a
# failure) when the named OVERCAST_REQUIRE_* variable is 1: tools/test.sh sets it where
# bootstrap installed the tool, so a skip in CI would hide a broken install.
skip_or_fail() {
  local var=$1 message=$2
  if [ "${!var:-0}" = 1 ]; then
    echo "FAIL ($var=1): $message"
    exit 1
  fi
  echo "SKIP: $message"
  exit 77
}
