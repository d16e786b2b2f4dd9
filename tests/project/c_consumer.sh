#!/usr/bin/env bash
# The C interface from outside: installs the built tree into a scratch prefix, bakes the demo
# level with the installed `overcast`, and checks that a C11 program built against the package
# (component c only) and Python's ctypes give `overcast sample`'s numbers at the same points, to
# the printed digit, with and without --at point; then the C program's object, atlas and bad
# input checks. Extra arguments go to the consumer's configure (sanitizer flags); with
# OVERCAST_PRELOAD set (a sanitizer runtime), Python loads it first.
set -euo pipefail
build=$1; consumer=$2; work=$3
shift 3
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
cmake -S "$consumer" -B "$work/c" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" "$@" >"$work/configure.log"
cmake --build "$work/c" >"$work/build.log"
bin=$work/prefix/bin/overcast
"$bin" demo --out "$work/demo" --no-render --json >"$work/demo.json"
level=$work/demo/demo.ovc
# Points over the courtyard and the rooms, at the floor, walls and in the air.
: >"$work/points.csv"
for x in -9 -5 -1 0 3 7 11; do
  for z in -8 -2 0 4 9; do
    printf '%s,0,%s,0,1,0\n%s,1.5,%s,1,0,0\n%s,2.5,%s,0,0,-1\n' "$x" "$z" "$x" "$z" "$x" "$z" >>"$work/points.csv"
  done
done
"$bin" sample "$level" --points "$work/points.csv" >"$work/cli_surface.txt"
"$bin" sample "$level" --points "$work/points.csv" --at point >"$work/cli_point.txt"
"$work/c/c_consumer" "$level" "$work/points.csv" surface >"$work/c_surface.txt"
"$work/c/c_consumer" "$level" "$work/points.csv" point >"$work/c_point.txt"
diff "$work/cli_surface.txt" "$work/c_surface.txt"
diff "$work/cli_point.txt" "$work/c_point.txt"
echo "c: $(wc -l <"$work/points.csv") points each way, the CLI's numbers"
"$work/c/c_consumer" "$level" --objects
lib=$(ls "$work"/prefix/lib*/libovercast_c.so | head -1)
LD_PRELOAD=${OVERCAST_PRELOAD:-} python3 "$consumer/ctypes_test.py" "$lib" "$level" "$work/points.csv" \
  "$work/cli_surface.txt" "$work/cli_point.txt"
# Passed: the prefix and the builds (some 700 MB under the sanitizers) go; a failure keeps them.
rm -rf "$work"
