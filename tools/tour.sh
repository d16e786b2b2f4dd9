#!/usr/bin/env bash
# The README's tour of the commands, run in order on files it makes (test readme.tour):
#   tools/tour.sh [OVERCAST_BINARY] [WORK_DIR]
# (default: build/bin/overcast, a new temporary folder). Every `$ ` line of README.md's tour
# (but the Slurm one, which needs a cluster) is a line of this script, in the README's order; the
# test checks that, and the README's outputs are pasted from this script's run. The other lines
# make what the tour's commands read (a shard the README does not show, probes.json) and check
# what a command must refuse.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(realpath "${1:-$here/../build/bin/overcast}")
work=${2:-$(mktemp -d)}
mkdir -p "$work"
cd "$work"
overcast() { "$bin" "$@"; }
echo "tour in $work"

overcast demo --out demo-out
cp demo-out/demo_scene.gltf scene.gltf
overcast bake scene.gltf -o level.ovc --spacing 1 --rays 64 --occlusion-rays 64 --bounces 2 --cell 8 --keep-authoring
for k in 0 2 3; do
  overcast bake scene.gltf -o s$k.ovcs --shard $k/4 --spacing 1 --rays 32 --occlusion-rays 32 --bounces 1 --cell 4 --seed 7
done
overcast bake scene.gltf -o s1.ovcs --shard 1/4 --spacing 1 --rays 32 --occlusion-rays 32 --bounces 1 --cell 4 --seed 7
overcast merge s0.ovcs s1.ovcs s2.ovcs s3.ovcs -o sharded.ovc
overcast merge s0.ovcs s2.ovcs s3.ovcs -o sharded.ovc || [ $? = 4 ]  # a gap: exit 4, nothing written
overcast generate city --blocks 2,2 -o city.gltf
overcast convert level.ovc -o shipping.ovc
overcast validate shipping.ovc
# Another baker's probes (spec/interchange.md): one probe under a uniform sky of radiance 1.
printf '{"format": "overcast-probes", "version": 1, "probes": [{"position": [0, 1, 0], "sh": [%s]}]}\n' \
  "3.5449077,3.5449077,3.5449077$(printf ',0%.0s' $(seq 24))" > probes.json
overcast convert probes.json -o probes.ovc
printf '0,1.5,0\n4,1.5,0\n8,1.5,2\n12,1.5,4\n' > path.csv
overcast audit shipping.ovc --budget ps4:total=64KiB --camera-path path.csv --radius 6 --svg audit.svg || [ $? = 3 ]  # over budget: exit 3
overcast render shipping.ovc --scene scene.gltf -o view.png --size 320x180
awk 'BEGIN { for (i = 0; i < 12; i++) { a = i / 12 * 3.14159265358979323846; printf "%g,%g,%g,0,1,0\n", 12 * cos(a), 4, 12 * sin(a) } }' > fly.csv
overcast play demo-out/demo.ovc --scene demo-out/demo_scene.gltf -o fly --camera-path fly.csv --radius 16 --size 320x180 --gpu-budget 4MiB --upload-cap 256KiB --backend cpu
overcast export shipping.ovc --scene scene.gltf -o lit.glb
overcast convert lit.glb --chroma-from shipping.ovc -o relit.ovc
overcast render shipping.ovc --scene scene.gltf -o ref.exr --backend pathtrace --paths 128 --size 96x72 --camera 5,1.6,-2.5,9.5,1,2,0,1,0,75
overcast render shipping.ovc --scene scene.gltf -o ours.exr --backend cpu --features=-hybrid --size 96x72 --camera 5,1.6,-2.5,9.5,1,2,0,1,0,75
overcast compare ours.exr ref.exr --lit 0.36
overcast report demo-out/demo.ovc --scene demo-out/demo_scene.gltf -o report.html
echo "tour: every command ran"
