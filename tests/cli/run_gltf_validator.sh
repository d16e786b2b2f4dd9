#!/usr/bin/env bash
# CTest cli.export.gltf_validator: bakes the built-in demo scene, exports it with
# `overcast export` and checks the .glb with the Khronos glTF-Validator (zero errors).
# CTest cli.generate.gltf_validator (third argument `city`): checks what `overcast generate city`
# writes instead.
# Usage: run_gltf_validator.sh OVERCAST_BINARY WORK_DIR [export|city]
# The validator is the npm package gltf-validator, found at (first match):
#   $OVERCAST_GLTF_VALIDATOR  (the package folder, or a node_modules folder holding it)
#   <repo>/.cache/npm/node_modules/gltf-validator   (npm install --prefix .cache/npm gltf-validator)
#   <repo>/node_modules/gltf-validator, $(npm root -g)/gltf-validator
# Exits 77 (CTest skip) when node or the validator is not installed, or 1 (a failure) when
# OVERCAST_REQUIRE_GLTF_VALIDATOR=1 (tools/test.sh sets it: bootstrap installs the validator, so a
# skip in CI would hide a broken install).
set -euo pipefail
# here, root, bin, work and skip MESSAGE:
# shellcheck source=skip_or_fail.sh
. "$(dirname "$0")/skip_or_fail.sh" OVERCAST_REQUIRE_GLTF_VALIDATOR "$1" "$2"

if ! command -v node >/dev/null 2>&1; then
  skip "node is not installed (Debian package nodejs), cannot run gltf-validator"
fi
candidates=()
if [ -n "${OVERCAST_GLTF_VALIDATOR:-}" ]; then
  candidates+=("$OVERCAST_GLTF_VALIDATOR" "$OVERCAST_GLTF_VALIDATOR/gltf-validator" "$OVERCAST_GLTF_VALIDATOR/node_modules/gltf-validator")
fi
candidates+=("$root/.cache/npm/node_modules/gltf-validator" "$root/node_modules/gltf-validator")
if command -v npm >/dev/null 2>&1; then
  candidates+=("$(npm root -g 2>/dev/null)/gltf-validator")
fi
validator=""
for c in "${candidates[@]}"; do
  if [ -f "$c/package.json" ] && grep -q '"name": *"gltf-validator"' "$c/package.json"; then validator=$c; break; fi
done
if [ -z "$validator" ]; then
  skip "gltf-validator not found; install it with: npm install --prefix $root/.cache/npm gltf-validator (or set OVERCAST_GLTF_VALIDATOR to its folder)"
fi

rm -rf "$work"
mkdir -p "$work"
if [ "${3:-export}" = city ]; then
  "$bin" generate city --blocks 2,1 --seed 5 -o "$work/city.gltf" --json > "$work/generate.json"
  exec node "$here/validate_gltf.js" "$validator" "$work/city.gltf"
fi
# The demo writes its scene (demo_scene.gltf) and its bake (demo.ovc); rendering is not needed.
"$bin" demo --out "$work/demo" --no-render --json > "$work/demo.json"
"$bin" export "$work/demo/demo.ovc" --scene "$work/demo/demo_scene.gltf" -o "$work/demo.glb" --json > "$work/export.json"
node "$here/validate_gltf.js" "$validator" "$work/demo.glb"
# The shipped sample has no NORMAL: export writes its primitives again flat (non-indexed, with
# the flat normals and min/max on the new POSITION).
"$bin" bake "$root/samples/box_on_ground.gltf" -o "$work/box.ovc" --spacing 2 --rays 16 --occlusion-rays 16 --json > "$work/box.json"
"$bin" export "$work/box.ovc" --scene "$root/samples/box_on_ground.gltf" -o "$work/box.glb" --json > "$work/export_box.json"
node "$here/validate_gltf.js" "$validator" "$work/box.glb"
