#include "demo_render.hpp"

#include <map>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "overcast/codec/occlusion.hpp"
#include "overcast/codec/probe_record.hpp"
#include "overcast/codec/vertex_luminance.hpp"
#if OVERCAST_HAVE_VULKAN
#include "overcast/vulkan/vulkan_backend.hpp"
#endif

namespace overcast::tools {
namespace {

format::Error err(const std::string& m) { return format::Error{format::ErrorCode::kInvalidArgument, 0, m}; }

}  // namespace

format::Result<DemoRenderResult> render_bake(const format::BakeData& bake, const baker::Scene& scene,
                                             const glm::vec3& eye, const glm::vec3& target, std::uint32_t width,
                                             std::uint32_t height, const std::string& backend) {
  render::Scene vs;
  const float max_distance = bake.layout.occlusion_max_distance;
  for (std::size_t i = 0; i < bake.probes.size(); ++i) {
    if ((bake.probes[i].flags & format::kProbeValid) == 0) continue;
    render::Probe p;
    p.position = glm::vec3(bake.probes[i].position[0], bake.probes[i].position[1], bake.probes[i].position[2]);
    p.radiance = codec::decode_probe_sh(bake.probe_sh[i]);
    if (i < bake.occlusion.size() && max_distance > 0.0f) {
      p.has_occlusion = true;
      p.occlusion = codec::decode_occlusion(bake.occlusion[i], max_distance);
    }
    vs.lighting.probes.push_back(p);
  }
  if (vs.lighting.probes.empty()) return err("the bake has no valid probes");
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, const format::MeshEntry*> streams;
  for (const auto& m : bake.meshes) streams[{m.gltf_node, m.gltf_mesh, m.gltf_primitive}] = &m;
  for (const auto& inst : scene.meshes) {
    if (inst.indices.empty()) continue;
    render::Mesh m;
    m.positions = inst.positions;
    m.normals = inst.normals;
    m.indices = inst.indices;
    m.albedo = glm::clamp(inst.albedo_factor, glm::vec3(0.0f), glm::vec3(1.0f));
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : m.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    render::AtlasBox box;
    box.center = (lo + hi) * 0.5f;
    box.half_extent = glm::max((hi - lo) * 0.5f, glm::vec3(0.05f));
    m.atlas_box = static_cast<std::uint32_t>(vs.lighting.boxes.size());
    vs.lighting.boxes.push_back(box);
    auto it = streams.find({inst.gltf_node, inst.gltf_mesh, inst.gltf_primitive});
    if (it != streams.end() && it->second->vertex_count == m.positions.size() &&
        it->second->first_vertex + it->second->vertex_count <= bake.vertices.size()) {
      for (std::uint32_t v = 0; v < it->second->vertex_count; ++v) {
        m.vertex_luminance.push_back(codec::decode_vertex_luminance(bake.vertices[it->second->first_vertex + v]));
      }
    }
    vs.meshes.push_back(std::move(m));
  }
  render::RenderRequest req;
  req.width = width;
  req.height = height;
  req.camera.eye = eye;
  req.camera.target = target;
  req.camera.fovy_degrees = 60.0f;
  req.camera.z_near = 0.05f;
  req.camera.z_far = 200.0f;
  // A pale sky behind the geometry so the PNG reads as outdoors.
  req.background = glm::vec3(0.8f, 0.85f, 0.9f);

  DemoRenderResult out;
  std::unique_ptr<render::Renderer> renderer;
#if OVERCAST_HAVE_VULKAN
  if (backend != "cpu") {
    auto r = vulkan::make_vulkan_renderer();
    if (r) {
      renderer = std::move(*r);
    } else if (backend == "vulkan") {
      return format::Error{format::ErrorCode::kIo, 0, r.error().message};
    } else {
      out.fallback_reason = r.error().message;
    }
  }
#else
  if (backend == "vulkan") return format::Error{format::ErrorCode::kIo, 0, "this build has no Vulkan backend"};
  if (backend != "cpu") out.fallback_reason = "this build has no Vulkan backend";
#endif
  if (!renderer) renderer = render::make_cpu_renderer();
  if (auto ok = renderer->set_scene(vs); !ok) return err("set_scene: " + ok.error().message);
  auto image = renderer->render(req);
  if (!image) return err("render: " + image.error().message);
  out.image = std::move(*image);
  out.stats = renderer->stats();
  return out;
}

}  // namespace overcast::tools
