#include "render_scene.hpp"

#include <cmath>
#include <map>
#include <tuple>

#include <glm/common.hpp>

#include <overcast/format/metadata.hpp>
#include <overcast/runtime/lighting.hpp>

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

namespace {

// A mesh's emitted radiance for the renderers: emissiveFactor x strength, times the mean texel of
// its emissive texture when it has one; 0 for anything not finite or negative.
glm::vec3 emission_of(const baker::Scene& gltf, const baker::MeshInstance& inst) {
  glm::vec3 e = inst.emissive_factor;
  if (inst.emissive_texture >= 0 && static_cast<std::size_t>(inst.emissive_texture) < gltf.textures.size()) {
    const auto& texels = gltf.textures[static_cast<std::size_t>(inst.emissive_texture)].texels;
    if (!texels.empty()) {
      glm::dvec3 sum(0.0);
      for (const glm::vec3& t : texels) sum += glm::dvec3(t);
      e *= glm::vec3(sum / static_cast<double>(texels.size()));
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (!(e[c] >= 0.0f) || !std::isfinite(e[c])) e[c] = 0.0f;
  }
  return e;
}

}  // namespace

format::Result<RenderScene> build_render_scene(const std::shared_ptr<const OpenBake>& open, const baker::Scene& gltf,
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
  rec.occlusion_model = codec::occlusion_model_of(bake.occlusion_record_version);
  rec.normal_bias = runtime::static_normal_bias(bake.layout);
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
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>, const format::MeshEntry*> streams;
  for (const auto& m : bake.meshes) streams[{m.gltf_node, m.gltf_mesh, m.gltf_primitive, m.gltf_instance}] = &m;
  glm::vec3 lo(1e30f), hi(-1e30f);
  // Emissive surfaces show their emission when the bake took the scene's lights (as the
  // path-traced reference of the same bake does: lighting.md 12.2): the factor, times the
  // emissive texture's mean texel (a mesh emits one radiance here).
  const auto recorded = reference_lighting(bake.metadata_json, "", "", "none");
  const bool emitters = recorded.ok() && recorded->sources != baker::LightSources::kSky;
  // Static meshes, then the dynamic nodes' (spec/lighting.md 13), each through its atlas block.
  const std::size_t static_count = gltf.meshes.size();
  for (std::size_t k = 0; k < static_count + gltf.dynamic_meshes.size(); ++k) {
    const bool dynamic = k >= static_count;
    const baker::MeshInstance& inst = dynamic ? gltf.dynamic_meshes[k - static_count] : gltf.meshes[k];
    if (inst.indices.empty()) continue;
    render::Mesh m;
    m.positions = inst.positions;
    m.normals = inst.normals;
    m.indices = inst.indices;
    m.albedo = glm::clamp(inst.albedo_factor, glm::vec3(0.0f), glm::vec3(1.0f));
    if (emitters) m.emission = emission_of(gltf, inst);
    glm::vec3 mlo(1e30f), mhi(-1e30f);
    for (const auto& p : m.positions) {
      mlo = glm::min(mlo, p);
      mhi = glm::max(mhi, p);
    }
    lo = glm::min(lo, mlo);
    hi = glm::max(hi, mhi);
    if (dynamic) {
      ++out.dynamic_meshes;
      out.dynamic_render_mesh.emplace_back(k - static_count, scene.meshes.size());
    }
    std::int64_t entry = -1;
    if (lighting == ProbeLighting::kPerPixel && !dynamic) {
      m.per_pixel_probes = true;
    } else {
      // A dynamic object's box turns with its node (the talk's object-oriented atlas blocks).
      const render::AtlasBox box = render::oriented_box(m.positions, inst.node_to_world);
      m.atlas_box = static_cast<std::uint32_t>(scene.lighting.boxes.size());
      scene.lighting.boxes.push_back(box);
    }
    // A dynamic mesh has no stream (the bake left it out); a file baked before it was marked may.
    auto it = dynamic ? streams.end() : streams.find({inst.gltf_node, inst.gltf_mesh, inst.gltf_primitive, inst.gltf_instance});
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
      entry = it->second - bake.meshes.data();
      ++out.hybrid_meshes;
    }
    out.mesh_entry.push_back(entry);
    scene.meshes.push_back(std::move(m));
  }
  if (scene.meshes.empty()) return format::Error{format::ErrorCode::kInvalidArgument, 0, "no triangles to render"};
  out.lo = lo;
  out.hi = hi;
  return out;
}

format::Result<ReferenceLighting> reference_lighting(std::string_view metadata_json, const std::string& file,
                                                     const std::string& sources_override,
                                                     const std::string& sky_override) {
  const auto bad = [](const std::string& m) { return format::Error{format::ErrorCode::kInvalidArgument, 0, m}; };
  const format::BakeMetadata meta = format::read_bake_metadata(metadata_json);
  ReferenceLighting out;
  out.sources_name = sources_override;
  if (out.sources_name.empty()) out.sources_name = meta.light_sources;
  if (out.sources_name.empty()) out.sources_name = "sky";
  const auto sources = baker::parse_light_sources(out.sources_name);
  if (!sources) return bad("--light-sources must be auto, sky, lights or both (got '" + out.sources_name + "')");
  out.sources = *sources;
  out.sky_spec = sky_override;
  if (out.sky_spec.empty()) out.sky_spec = meta.sky;
  if (out.sources == baker::LightSources::kLights) out.sky_spec = "none";
  if (out.sky_spec.empty()) return bad(file + ": the bake records no sky; pass --sky");
  if (out.sky_spec != "none") {
    auto sky = baker::Sky::parse(out.sky_spec);
    if (!sky) return bad("--sky: " + sky.error().message);
    out.sky = std::move(*sky);
  }
  return out;
}

}  // namespace overcast::tools
