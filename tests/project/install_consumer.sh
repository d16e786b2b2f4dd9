#!/usr/bin/env bash
# Installs the built tree into a scratch prefix, then builds and runs a consumer project that
# finds it with find_package(overcast CONFIG): once asking for everything, once for the runtime
# component alone with Embree, Draco, tinygltf, OpenEXR and Vulkan made unfindable (a REQUIRED
# find of any of them then fails the configure), as an engine that links only the runtime.
set -euo pipefail
build=$1; consumer=$2; work=$3
shift 3  # the rest: extra CMake arguments for the consumer (sanitizer flags)
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
cmake -S "$consumer" -B "$work/all" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" "$@" >"$work/configure-all.log"
cmake --build "$work/all" >"$work/build-all.log"
"$work/all/consumer"
"$work/all/consumer_backends"
if ! cmake -S "$consumer" -B "$work/runtime" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
    -DOVERCAST_CONSUMER_COMPONENTS=runtime \
    -DCMAKE_DISABLE_FIND_PACKAGE_embree=ON -DCMAKE_DISABLE_FIND_PACKAGE_draco=ON \
    -DCMAKE_DISABLE_FIND_PACKAGE_TinyGLTF=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenEXR=ON \
    -DCMAKE_DISABLE_FIND_PACKAGE_Vulkan=ON -DCMAKE_DISABLE_FIND_PACKAGE_meshoptimizer=ON \
    "$@" >"$work/configure-runtime.log" 2>&1; then
  cat "$work/configure-runtime.log"
  exit 1
fi
cmake --build "$work/runtime" >"$work/build-runtime.log"
"$work/runtime/consumer"
# Passed: the prefix and the builds (some 700 MB under the sanitizers) go; a failure keeps them.
rm -rf "$work"
