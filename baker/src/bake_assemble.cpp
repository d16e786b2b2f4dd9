// merge_shards(): shards into the shipping sections (spec/shard.md 4, spec/container.md 5), in
// named steps of an internal ShardMerge.
#include <overcast/baker/shard.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include "bake_plan.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::baker {

namespace {

using detail::cell_of;
using detail::CoordLess;

// A streaming cell being assembled: its probes and meshes by global index.
struct Cell {
  glm::ivec3 coord{0};
  std::vector<std::uint32_t> probes;
  std::vector<std::uint32_t> meshes;
};

/// One merge: the shards, the output, and what its steps hand on. merge_shards() runs the steps
/// in order.
struct ShardMerge {
  explicit ShardMerge(std::span<const ShardData> all)
      : shards(all), h(all.front()), probe_count(h.probe_count), mesh_count(h.mesh_count),
        has_occlusion(h.occlusion_max_distance > 0.0f), occlusion_max(h.occlusion_max_distance) {}

  const std::span<const ShardData> shards;
  const ShardData& h;
  BakeOutput out;
  BakeReport& report = out.report;
  format::BakeData& data = out.data;
  std::vector<glm::vec3>& out_vertex_rgb = out.vertex_rgb;
  const std::size_t probe_count;
  const std::size_t mesh_count;
  const bool has_occlusion;
  const float occlusion_max;
  // index_shards()
  std::vector<const ShardProbe*> probe;
  std::vector<const ShardMesh*> mesh;
  // choose_mesh_lighting()
  std::vector<format::MeshLighting> mesh_lighting;
  // place_cells()
  glm::vec3 origin{std::numeric_limits<float>::max()};
  std::map<glm::ivec3, Cell, CoordLess> cells;
  std::uint64_t vertex_total = 0;

  // Every probe and mesh by its global index (spec/shard.md 4: check_shards made sure each is
  // there once; this refuses what it did not check).
  Result<void> index_shards() {
    probe.assign(probe_count, nullptr);
    mesh.assign(mesh_count, nullptr);
    for (const ShardData& sd : shards) {
      report.rays_traced += sd.rays_traced;
      for (const ShardProbe& p : sd.probes) {
        if (p.index >= probe_count || probe[p.index]) return Error{ErrorCode::kShardMismatch, "merge: probe index out of range or repeated"};
        probe[p.index] = &p;
      }
      for (const ShardMesh& m : sd.meshes) {
        if (m.index >= mesh_count || mesh[m.index]) return Error{ErrorCode::kShardMismatch, "merge: mesh index out of range or repeated"};
        mesh[m.index] = &m;
      }
    }
    for (const ShardProbe* p : probe)
      if (!p) return Error{ErrorCode::kShardMismatch, "merge: a probe is in no shard"};
    for (const ShardMesh* m : mesh)
      if (!m) return Error{ErrorCode::kShardMismatch, "merge: a mesh is in no shard"};
    if (shards.size() == 1) report.phases = h.phases;
    return {};
  }

  // Mesh lighting (lighting.md 10): the floor of the miss is 1% of the scene's brightest vertex.
  void choose_mesh_lighting() {
    mesh_lighting.assign(mesh_count, h.mesh_lighting);
    if (h.test_meshes) {
      float brightest = 0.0f;
      for (const ShardMesh* m : mesh) brightest = std::max(brightest, m->brightest);
      const float floor = 0.01f * brightest;
      report.mesh_vertex_miss.assign(mesh_count, -1.0f);
      for (std::size_t m = 0; m < mesh_count; ++m) {
        double num = 0.0, den = 0.0;
        for (const ShardTest& tp : mesh[m]->tests) {  // fixed order: the sums do not depend on threads
          if (tp.buried) continue;
          const float miss = std::abs(tp.interpolated - tp.traced) / (std::max(tp.interpolated, tp.traced) + floor);
          if (miss > kMeshVertexMiss) num += static_cast<double>(tp.area);
          den += static_cast<double>(tp.area);
        }
        report.mesh_test_points += mesh[m]->tests.size();
        if (!(den > 0.0)) continue;
        report.mesh_vertex_miss[m] = static_cast<float>(num / den);
        if (num > static_cast<double>(kMeshVertexMissShare) * den) mesh_lighting[m] = format::MeshLighting::kProbes;
      }
    }
  }

  // Streaming cells (spec/container.md 5): every probe by its position, every lit mesh by its
  // bounds centre, in cells of the streaming origin.
  Result<void> place_cells() {
    std::vector<glm::vec3> positions(probe_count), centres(mesh_count);
    for (std::size_t i = 0; i < probe_count; ++i) positions[i] = probe[i]->position;
    for (std::size_t m = 0; m < mesh_count; ++m) centres[m] = (mesh[m]->bounds_min + mesh[m]->bounds_max) * 0.5f;
    auto o = detail::streaming_origin(positions, centres, h.cell_size);
    if (!o) return o.error();
    origin = *o;
    for (std::size_t i = 0; i < probe_count; ++i) {
      const glm::ivec3 c = cell_of(positions[i], origin, h.cell_size);
      Cell& cell = cells[c];
      cell.coord = c;
      cell.probes.push_back(static_cast<std::uint32_t>(i));
    }
    for (std::size_t m = 0; m < mesh_count; ++m) {
      const glm::ivec3 c = cell_of(centres[m], origin, h.cell_size);
      Cell& cell = cells[c];
      cell.coord = c;
      cell.meshes.push_back(static_cast<std::uint32_t>(m));
      vertex_total += mesh[m]->vertices.size();
    }
    return {};
  }

  // Assemble the sections in cell order (spec/container.md 5, 5.1; every array reserved at its
  // final size).
  void assemble_sections() {
    data.layout.kind = static_cast<std::uint32_t>(h.grid ? format::ProbeLayoutKind::kGrid : format::ProbeLayoutKind::kExplicit);
    data.layout.probe_count = static_cast<std::uint32_t>(probe_count);
    if (h.grid) {
      for (int a = 0; a < 3; ++a) {
        data.layout.origin[a] = h.grid_origin[a];
        data.layout.spacing[a] = h.spacing;
        data.layout.dims[a] = h.dims[a];
      }
    }
    data.layout.occlusion_max_distance = occlusion_max;
    data.occlusion_record_version = static_cast<std::uint32_t>(h.occlusion_model);
    data.streaming.cell_size = h.cell_size;
    for (int a = 0; a < 3; ++a) data.streaming.origin[a] = origin[a];
    data.streaming.cell_count = static_cast<std::uint32_t>(cells.size());
    const bool keep_rgb = std::any_of(mesh.begin(), mesh.end(), [](const ShardMesh* m) { return !m->rgb.empty(); });
    data.probes.reserve(probe_count);
    data.probe_sh.reserve(probe_count);
    if (has_occlusion) data.occlusion.reserve(probe_count);
    data.meshes.reserve(mesh_count);
    data.mesh_lighting.reserve(mesh_count);
    data.vertices.reserve(vertex_total);
    data.cells.reserve(cells.size());
    if (keep_rgb) {
      out_vertex_rgb.reserve(vertex_total);
      out.vertex_sample.reserve(vertex_total);
    }
    if (h.keep_authoring) {
      data.authoring_sh.reserve(probe_count);
      if (has_occlusion) data.authoring_occlusion.reserve(probe_count);
      data.authoring_vertex.reserve(2 * vertex_total);
    }
    for (const auto& [coord, cell] : cells) {
      format::StreamingCell sc;
      sc.coord[0] = coord.x;
      sc.coord[1] = coord.y;
      sc.coord[2] = coord.z;
      sc.first_probe = static_cast<std::uint32_t>(data.probes.size());
      sc.probe_count = static_cast<std::uint32_t>(cell.probes.size());
      sc.first_mesh = static_cast<std::uint32_t>(data.meshes.size());
      sc.mesh_count = static_cast<std::uint32_t>(cell.meshes.size());
      sc.first_vertex = data.vertices.size();
      glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
      for (std::uint32_t i : cell.probes) {
        const ShardProbe& p = *probe[i];
        format::ProbePosition pp;
        for (int a = 0; a < 3; ++a) pp.position[a] = p.position[a];
        pp.flags = p.flags;
        data.probes.push_back(pp);
        data.probe_sh.push_back(codec::encode_probe_sh(p.sh));
        if (has_occlusion) data.occlusion.push_back(codec::encode_occlusion(p.fit, occlusion_max));
        if (h.keep_authoring) {
          data.authoring_sh.push_back(p.sh);
          if (has_occlusion) data.authoring_occlusion.push_back(p.fit);
        }
        lo = glm::min(lo, p.position);
        hi = glm::max(hi, p.position);
      }
      for (std::uint32_t m : cell.meshes) {
        const ShardMesh& sm = *mesh[m];
        format::MeshEntry e;
        e.gltf_node = sm.gltf_node;
        e.gltf_mesh = sm.gltf_mesh;
        e.gltf_primitive = sm.gltf_primitive;
        e.gltf_instance = sm.gltf_instance;
        e.vertex_count = static_cast<std::uint32_t>(sm.vertices.size());
        e.first_vertex = data.vertices.size();
        e.cell = static_cast<std::uint32_t>(data.cells.size());  // the cell being built
        data.meshes.push_back(e);
        data.mesh_lighting.push_back(mesh_lighting[m]);
        for (std::size_t k = 0; k < sm.vertices.size(); ++k) {
          const codec::VertexLuminance& v = sm.vertices[k];
          data.vertices.push_back(codec::encode_vertex_luminance(v));
          if (keep_rgb) {
            out_vertex_rgb.push_back(sm.rgb[k]);
            out.vertex_sample.push_back(k < sm.sample.size() ? sm.sample[k] : glm::vec3(0.0f));
          }
          if (h.keep_authoring) {
            data.authoring_vertex.push_back(v.base);
            data.authoring_vertex.push_back(v.directional);
          }
        }
        lo = glm::min(lo, sm.bounds_min);
        hi = glm::max(hi, sm.bounds_max);
      }
      sc.vertex_count = data.vertices.size() - sc.first_vertex;
      for (int a = 0; a < 3; ++a) {
        sc.bounds_min[a] = lo[a];
        sc.bounds_max[a] = hi[a];
      }
      data.cells.push_back(sc);
    }
    data.metadata_json = h.metadata_json;
  }

  // The bake report: what lit the bake, as its metadata records it (lighting.md 12.3), and the
  // counts of probes, vertices and meshes.
  void fill_report() {
    {
      const nlohmann::ordered_json meta = nlohmann::ordered_json::parse(h.metadata_json, nullptr, false);
      if (meta.is_object() && meta.contains("settings") && meta["settings"].is_object()) {
        const auto& st = meta["settings"];
        if (st.contains("light_sources") && st["light_sources"].is_string()) report.light_sources = st["light_sources"].get<std::string>();
        if (st.contains("punctual_lights") && st["punctual_lights"].is_number_unsigned()) {
          report.punctual_lights = st["punctual_lights"].get<std::uint64_t>();
        }
        if (st.contains("emissive_meshes") && st["emissive_meshes"].is_number_unsigned()) {
          report.emissive_meshes = st["emissive_meshes"].get<std::uint64_t>();
        }
      }
    }

    report.probes = probe_count;
    for (const ShardProbe* p : probe) {
      report.refined_probes += p->refined ? 1 : 0;
      if (!(p->flags & format::kProbeValid)) ++report.invalid_probes;
      if (p->flags & format::kProbeMoved) ++report.moved_probes;
    }
    for (const ShardMesh* m : mesh)
      for (std::uint8_t r : m->refined) report.refined_vertices += r;
    report.vertices = vertex_total;
    report.meshes = mesh_count;
    for (format::MeshLighting l : mesh_lighting) report.meshes_lit_by_probes += l == format::MeshLighting::kProbes;
  }
};

}  // namespace

Result<BakeOutput> merge_shards(std::span<const ShardData> shards) {
  if (shards.empty()) return Error{ErrorCode::kShardMismatch, "merge: no shards"};
  ShardMerge merge(shards);
  if (auto ok = merge.index_shards(); !ok) return ok.error();
  merge.choose_mesh_lighting();
  if (auto ok = merge.place_cells(); !ok) return ok.error();
  merge.assemble_sections();
  merge.fill_report();
  return std::move(merge.out);
}

}  // namespace overcast::baker
