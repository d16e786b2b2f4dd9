#!/usr/bin/env bash
# Installs what is missing, builds overcast and runs the built-in demo (bake, audit, render).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tools/bootstrap.sh
cmake -S . -B build -G Ninja -DOVERCAST_BUILD_TESTS=OFF -DOVERCAST_BUILD_BENCH=OFF >/dev/null
cmake --build build -j "$(nproc)" --target overcast
exec build/bin/overcast demo --out "${1:-demo-out}"
