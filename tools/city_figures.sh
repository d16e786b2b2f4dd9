#!/usr/bin/env bash
# The city level's figures for the README (issue 13): generates the procedural district
# (`overcast generate city`), bakes it in N shards one after another (`bake --shard K/N`, what a
# Slurm array runs on N nodes) and merges them, then measures the container, `audit --budget ps4`
# and World::open (bench_streaming_scale's BM_OpenLevel on the file), and extrapolates from the
# measured per-probe and per-vertex costs to a level of 1M probes and 10M vertices.
#
#   tools/city_figures.sh [OUT_DIR]         (default city-figures/)
#
# Environment: BUILD (build), BLOCKS (2,2), SEED (1), SHARDS (4), THREADS (0: every core),
# BAKE_ARGS (the bake settings below), NODE_THREADS (32: threads per farm node in the estimate),
# TARGET_MINUTES (15: the wall time the estimate sizes the shard count for), SKIP_BAKE=1 (derive
# the tables again from the files an earlier run left in OUT_DIR).
# Prints two markdown tables (measured, estimated) and writes OUT_DIR/figures.json.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${BUILD:-$root/build}
bin=$build/bin/overcast
bench=$build/bench/bench_streaming_scale
out=${1:-city-figures}
blocks=${BLOCKS:-2,2}
seed=${SEED:-1}
shards=${SHARDS:-4}
threads=${THREADS:-0}
bake_args=${BAKE_ARGS:---spacing 2 --rays 64 --bounces 2 --occlusion-rays 64 --cell 16}
node_threads=${NODE_THREADS:-32}
target_minutes=${TARGET_MINUTES:-15}
need() { [ -x "$1" ] || { echo "city_figures: $1 is not built (cmake --build $build --target overcast bench_streaming_scale)" >&2; exit 2; }; }
need "$bin"
mkdir -p "$out"
now() { date +%s.%N; }

if [ "${SKIP_BAKE:-0}" != 1 ]; then
  "$bin" generate city --blocks "$blocks" --seed "$seed" -o "$out/city.gltf" --json > "$out/generate.json"
  shard_files=()
  t0=$(now)
  for ((k = 0; k < shards; ++k)); do
    # shellcheck disable=SC2086
    "$bin" bake "$out/city.gltf" -o "$out/city.$k.ovcs" $bake_args --seed "$seed" --threads "$threads" \
      --shard "$k/$shards" --json > "$out/shard.$k.json"
    shard_files+=("$out/city.$k.ovcs")
  done
  t1=$(now)
  "$bin" merge "${shard_files[@]}" -o "$out/city.ovc" --json > "$out/merge.json"
  t2=$(now)
  python3 -c 'import json, sys; t = [float(x) for x in sys.argv[1:]]; print(json.dumps({"bake_seconds": t[1] - t[0], "merge_seconds": t[2] - t[1]}))' \
    "$t0" "$t1" "$t2" > "$out/times.json"
  set +e
  "$bin" audit "$out/city.ovc" --budget ps4 --json > "$out/audit.json"
  echo $? > "$out/audit.rc"
  set -e
  "$bin" inspect "$out/city.ovc" --json > "$out/inspect.json"
  need "$bench"
  OVERCAST_LEVEL="$out/city.ovc" "$bench" --benchmark_filter=BM_OpenLevel --benchmark_format=json > "$out/open.json"
fi

python3 - "$out" "$shards" "$node_threads" "$target_minutes" "$bake_args" <<'PY'
import json, math, os, sys
out, shards, node_threads, target_minutes, bake_args = sys.argv[1:]
shards, node_threads, target_minutes = int(shards), int(node_threads), float(target_minutes)
load = lambda n: json.load(open(os.path.join(out, n)))
times = load("times.json")
audit_rc = int(open(os.path.join(out, "audit.rc")).read())
gen, merge, audit, inspect, open_ = load("generate.json"), load("merge.json"), load("audit.json"), load("inspect.json"), load("open.json")
parts = [load(f"shard.{k}.json") for k in range(shards)]
threads = parts[0]["estimate"]["threads"]
container = os.path.getsize(os.path.join(out, "city.ovc"))
probes, vertices, meshes = merge["probes"], merge["vertices"], merge["meshes"]
rays = merge["rays_traced"]
bake_s, merge_s = times["bake_seconds"], times["merge_seconds"]
shard_s = [p["seconds"] for p in parts]
# What a shard process spends besides tracing (start, glTF load, BVH, calibration, writing): the
# wall time of the shard runs less their phases, per shard; scaled with the vertices in the estimate.
overhead_s = max(0.0, (bake_s - sum(ph["seconds"] for p in parts for ph in p["phases"])) / shards)
# Per-item cost from the phases, summed over the shards: core-seconds per probe (probes +
# occlusion phases) and per vertex (vertices + mesh tests).
core = {"probe": 0.0, "vertex": 0.0}
for p in parts:
    for ph in p["phases"]:
        kind = "probe" if ph["name"] in ("probes", "occlusion") else "vertex"
        core[kind] += ph["seconds"] * threads
per_probe_s, per_vertex_s = core["probe"] / probes, core["vertex"] / max(vertices, 1)
# Bytes by section (inspect), per probe and per vertex.
sec = {s["name"]: s["stored_bytes"] for s in inspect["sections"]}
probe_sections = sum(sec.get(n, 0) for n in ("probe_layout", "probe_sh", "probe_occlusion"))
vertex_sections = sum(sec.get(n, 0) for n in ("vertex_luminance", "mesh_table", "mesh_lighting"))
per_probe_b, per_vertex_b = probe_sections / probes, vertex_sections / max(vertices, 1)
other_b = container - probe_sections - vertex_sections
bench = [b for b in open_["benchmarks"] if b["name"].startswith("BM_OpenLevel")][0]
open_ms, open_x_read = bench["open_ms"], bench["x_read_file"]
P, V = 1_000_000, 10_000_000
est_bytes = P * per_probe_b + V * per_vertex_b + other_b * (P / probes)
est_core_s = P * per_probe_s + V * per_vertex_s
est_overhead_s = overhead_s * V / max(vertices, 1)
est_merge_s = merge_s * est_bytes / container
# Shards: the fewest whose tracing, on NODE_THREADS-thread nodes in parallel, ends within
# TARGET_MINUTES of wall time beside the per-shard overhead (tracing taken linear in threads).
budget_s = max(60.0, target_minutes * 60 - est_overhead_s)
est_shards = max(1, math.ceil(est_core_s / (node_threads * budget_s)))
est_wall_s = est_overhead_s + est_core_s / (est_shards * node_threads) + est_merge_s
fig = {
    "blocks": gen["blocks"], "buildings": gen["buildings"], "triangles": gen["triangles"], "bake_args": bake_args,
    "shards": shards, "threads": threads, "probes": probes, "vertices": vertices, "meshes": meshes,
    "bake_seconds": bake_s, "shard_seconds": shard_s, "merge_seconds": merge_s, "shard_overhead_seconds": overhead_s,
    "rays_traced": rays,
    "rays_per_second": rays / sum(shard_s), "container_bytes": container, "audit_ps4_exit": int(audit_rc),
    "audit_ps4": {k: audit[k] for k in ("fits", "budget_bytes", "total_bytes", "peak_resident_bytes", "peak_mode") if k in audit},
    "open_ms": open_ms, "open_x_read_file": open_x_read,
    "core_seconds_per_probe": per_probe_s, "core_seconds_per_vertex": per_vertex_s,
    "bytes_per_probe": per_probe_b, "bytes_per_vertex": per_vertex_b,
    "estimate_1M_probes_10M_vertices": {"bytes": est_bytes, "core_hours": est_core_s / 3600, "node_threads": node_threads,
                                        "shards": est_shards, "shard_overhead_seconds": est_overhead_s,
                                        "merge_seconds": est_merge_s, "wall_seconds": est_wall_s},
}
json.dump(fig, open(os.path.join(out, "figures.json"), "w"), indent=2)
mb = lambda b: f"{b / 1e6:.1f} MB"
print(f"| city {gen['blocks'][0]} x {gen['blocks'][1]} blocks ({gen['buildings']} buildings, {gen['triangles']} triangles) | measured |")
print("|---|---|")
print(f"| probes / vertices / meshes | {probes} / {vertices} / {meshes} |")
print(f"| bake ({shards} shards in turn, {threads} threads, `{bake_args}`) | {bake_s:.0f} s (shards {', '.join(f'{s:.0f}' for s in shard_s)} s, of which {overhead_s:.1f} s each not tracing; merge {merge_s:.1f} s) |")
print(f"| rays traced, rays per second | {rays / 1e6:.1f} M, {rays / sum(shard_s) / 1e6:.2f} M/s |")
print(f"| container | {mb(container)} ({per_probe_b:.1f} B a probe, {per_vertex_b:.2f} B a vertex) |")
print(f"| `audit --budget ps4` | {'fits' if audit.get('fits') else 'over budget'} (exit {audit_rc}): peak resident {mb(audit['peak_resident_bytes'])} ({audit['peak_mode']}) |")
print(f"| `World::open` | {open_ms:.2f} ms ({open_x_read:.3f} x reading the file) |")
print(f"| cost | {per_probe_s * 1e3:.2f} core-ms a probe, {per_vertex_s * 1e3:.3f} core-ms a vertex |")
print()
print("| 1M probes, 10M vertices (estimate) | |")
print("|---|---|")
print(f"| container | {mb(est_bytes)} |")
print(f"| bake work | {est_core_s / 3600:.1f} core-hours |")
print(f"| shards ({node_threads}-thread nodes, wall <= {target_minutes:g} min) | {est_shards} |")
print(f"| wall time (shards in parallel, tracing linear in threads) | {est_wall_s / 60:.1f} min ({est_overhead_s / 60:.1f} min load and BVH a shard, {est_core_s / (est_shards * node_threads) / 60:.1f} min tracing, {est_merge_s:.0f} s merge) |")
PY
