#!/usr/bin/env bash
# Installs the built tree into a scratch prefix, then builds and runs a consumer project that
# finds it with find_package(overcast CONFIG).
set -euo pipefail
build=$1; consumer=$2; work=$3
shift 3  # the rest: extra CMake arguments for the consumer (sanitizer flags)
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
cmake -S "$consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" "$@" >"$work/configure.log"
cmake --build "$work/build" >"$work/build.log"
"$work/build/consumer"
