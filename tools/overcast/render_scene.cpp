#include "render_scene.hpp"

#include <map>
#include <tuple>

#include <glm/common.hpp>

namespace overcast::tools {

format::Result<std::shared_ptr<const OpenBake>> open_bake(const std::string& path) {
  auto c = format::Container::open(path);
  if (!c) return c.error();
  auto bake = std::make_shared<OpenBake>();
  bake->container.emplace(std::move(*c));
  auto view = format::view_lighting(*bake->container);  // spans into the container just placed
  if (!view) return view.error();
  bake->view = std::move(*view);
  return std::shared_ptr<const OpenBake>(std::move(bake));
}

format::Result<RenderScene> build_render_scene(std::shared_ptr<const OpenBake> open, const baker::Scene& gltf,
                                               ProbeLighting lighting) {
  RenderScene out;
  render::Scene& scene = out.scene;
  const format::LightingView& bake = open->view;
  // The records go to the renderer as stored (not copied): it weighs and blends them with the
  // runtime's model (runtime::probe_weights / blend_probes), exactly like `overcast sample`.
  render::ProbeRecords& rec = scene.lighting.records;
  rec.positions = bake.probes;
  rec.sh = bake.probe_sh;
  rec.occlusion = bake.occlusion;
  rec.occlusion_max_distance = bake.layout.occlusion_max_distance;
  rec.normal_bias = render::static_normal_bias(bake.layout);
  rec.owner = open;
  for (const auto& p : rec.positions) out.valid_probes += (p.flags & format::kProbeValid) != 0;
  if (out.valid_probes == 0)
    return format::Error{format::ErrorCode::kInvalidArgument, 0, "the bake has no valid probes"};
  const std::span<const codec::VertexLuminanceRecord> records = bake.vertices;
  const bool mapped = bake.in_place(format::SectionType::kVertexLuminance);
  if (!records.empty()) out.luminance_source = mapped ? "mapped" : "decoded";
  const std::span<const std::byte> mapping = mapped ? open->container->bytes() : std::span<const std::byte>{};
  scene.luminance_records = records;
  scene.luminance_mapping = mapping;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, const format::MeshEntry*> streams;
  for (const auto& m : bake.meshes) streams[{m.gltf_node, m.gltf_mesh, m.gltf_primitive}] = &m;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& inst : gltf.meshes) {
    if (inst.indices.empty()) continue;
    render::Mesh m;
    m.positions = inst.positions;
    m.normals = inst.normals;
    m.indices = inst.indices;
    m.albedo = glm::clamp(inst.albedo_factor, glm::vec3(0.0f), glm::vec3(1.0f));
    glm::vec3 mlo(1e30f), mhi(-1e30f);
    for (const auto& p : m.positions) {
      mlo = glm::min(mlo, p);
      mhi = glm::max(mhi, p);
    }
    lo = glm::min(lo, mlo);
    hi = glm::max(hi, mhi);
    if (lighting == ProbeLighting::kPerPixel) {
      m.per_pixel_probes = true;
    } else {
      // A dynamic object's box turns with its node (the talk's object-oriented atlas blocks).
      const render::AtlasBox box = render::oriented_box(m.positions, inst.node_to_world);
      m.atlas_box = static_cast<std::uint32_t>(scene.lighting.boxes.size());
      scene.lighting.boxes.push_back(box);
    }
    auto it = streams.find({inst.gltf_node, inst.gltf_mesh, inst.gltf_primitive});
    // Meshes the baker measured to be better lit by the probes (container 1.1 mesh_lighting)
    // keep per-pixel probe lighting alone; 1.0 files light every mesh with its vertices.
    const bool probe_lit =
        it != streams.end() && format::mesh_lighting_of(bake, static_cast<std::size_t>(it->second - bake.meshes.data())) ==
                                   format::MeshLighting::kProbes;
    if (probe_lit) ++out.probe_lit_meshes;
    if (it != streams.end() && !probe_lit && it->second->vertex_count == m.positions.size() &&
        it->second->first_vertex <= records.size() && records.size() - it->second->first_vertex >= it->second->vertex_count) {
      m.luminance_first = it->second->first_vertex;
      m.luminance_version = bake.vertex_record_version;
      ++out.hybrid_meshes;
    }
    scene.meshes.push_back(std::move(m));
  }
  if (scene.meshes.empty()) return format::Error{format::ErrorCode::kInvalidArgument, 0, "no triangles to render"};
  out.lo = lo;
  out.hi = hi;
  return out;
}

}  // namespace overcast::tools
