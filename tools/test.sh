#!/usr/bin/env bash
# Installs what is missing, configures, builds (Ninja, warnings as errors) and runs every test.
#   tools/test.sh                 the default suite (build/)
#   OVERCAST_SANITIZE=1 tools/test.sh   the same under ASan+UBSan (build-asan/)
#   OVERCAST_TSAN=1 tools/test.sh       the streaming tests under ThreadSanitizer (build-tsan/)
#   OVERCAST_NOVULKAN=1 tools/test.sh   the suite of a build without the Vulkan backend (build-novk/)
#   OVERCAST_LONG=1 tools/test.sh       also the long fuzz/soak tests (label "long"), then tools/fuzz.sh
# Every suite but TSan's includes the sharded bake on a private Slurm cluster (label "slurm",
# tests/slurm/); OVERCAST_REQUIRE_SLURM=1 (the default here) makes it fail, not skip, without Slurm.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tools/bootstrap.sh
export OVERCAST_REQUIRE_SLURM=${OVERCAST_REQUIRE_SLURM:-1}

jobs=$(nproc)
# bootstrap.sh installed lavapipe, the glTF-Validator, Chromium, playwright-core and ffmpeg: a
# test that would skip without them fails instead, so a skip is never read as a pass (the
# Vulkan-off build has no Vulkan tests).
export OVERCAST_REQUIRE_GLTF_VALIDATOR=1
export OVERCAST_REQUIRE_BROWSER=1
export OVERCAST_REQUIRE_FFMPEG=1
[ "${OVERCAST_NOVULKAN:-0}" = 1 ] || export OVERCAST_REQUIRE_VULKAN=1
build=build
flags=(-DOVERCAST_WERROR=ON)
label_args=(-LE long)
if [ "${OVERCAST_SANITIZE:-0}" = 1 ]; then
  build=build-asan; flags+=(-DOVERCAST_SANITIZE=ON -DOVERCAST_BUILD_BENCH=OFF)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fi
if [ "${OVERCAST_TSAN:-0}" = 1 ]; then
  build=build-tsan; flags+=(-DOVERCAST_TSAN=ON -DOVERCAST_BUILD_BENCH=OFF -DOVERCAST_VULKAN=OFF)
  label_args=(-L tsan)
fi
if [ "${OVERCAST_NOVULKAN:-0}" = 1 ]; then
  build=build-novk; flags+=(-DOVERCAST_VULKAN=OFF -DOVERCAST_BUILD_BENCH=OFF)
fi
[ "${OVERCAST_LONG:-0}" = 1 ] && label_args=()

cmake -S . -B "$build" -G Ninja "${flags[@]}"
if [ "${OVERCAST_TSAN:-0}" = 1 ]; then
  # Only the executables of the tsan-labelled tests: the rest of the tree is not run here.
  cmake --build "$build" -j "$jobs" --target overcast_tsan_tests
else
  cmake --build "$build" -j "$jobs"
fi
if [ "${OVERCAST_SANITIZE:-0}" = 1 ]; then
  # Mesa's Vulkan driver leaks at unload, from frames LeakSanitizer cannot symbolize after the
  # dlclose: the Vulkan tests run with ASan and UBSan but without leak detection.
  if [ "${OVERCAST_LONG:-0}" = 1 ]; then excl=vulkan; else excl="long|vulkan"; fi
  ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE "$excl"
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
    ctest --test-dir "$build" --output-on-failure -j "$jobs" -L vulkan "${label_args[@]}"
else
  ctest --test-dir "$build" --output-on-failure -j "$jobs" "${label_args[@]}"
fi
# Long runs also fuzz every parser for a time box (clang, build-fuzz/; OVERCAST_FUZZ_SECONDS each).
if [ "${OVERCAST_LONG:-0}" = 1 ]; then tools/fuzz.sh "${OVERCAST_FUZZ_SECONDS:-60}"; fi
