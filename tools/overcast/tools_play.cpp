#include "tools_play.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>


namespace overcast::tools {

namespace {
format::Error invalid(const std::string& what) { return format::Error{format::ErrorCode::kInvalidArgument, 0, what}; }
using render::to_obb;
}  // namespace

render::AtlasBox place_dynamic_mesh(render::Mesh& mesh, const baker::MeshInstance& rest, const glm::mat4& motion) {
  const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(motion)));
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    mesh.positions[v] = glm::vec3(motion * glm::vec4(rest.positions[v], 1.0f));
    mesh.normals[v] = glm::normalize(normal_matrix * rest.normals[v]);
  }
  return render::oriented_box(mesh.positions, motion * rest.node_to_world);
}

format::Result<std::unique_ptr<Player>> Player::create(runtime::World& world, const std::shared_ptr<const OpenBake>& bake,
                                                       const baker::Scene& gltf, render::Renderer& renderer,
                                                       const PlayOptions& options) {
  if (!(options.fps > 0.0f && std::isfinite(options.fps))) return invalid("--fps must be a finite number above 0");
  if (!(options.radius > 0.0f && std::isfinite(options.radius))) return invalid("--radius must be a finite number above 0");
  std::unique_ptr<Player> p(new Player());
  p->world_ = &world;
  p->gltf_ = &gltf;
  p->renderer_ = &renderer;
  p->options_ = options;
  auto built = build_render_scene(bake, gltf, ProbeLighting::kPerPixel);
  if (!built) return built.error();
  p->built_ = std::move(*built);
  auto plan = render::plan_gpu_budget(world, options.gpu_budget_bytes, options.residency.slot_probes,
                                      p->built_.scene.lighting.boxes.size());
  if (!plan) return invalid("--gpu-budget: " + plan.error().message);
  p->plan_ = *plan;
  render::ResidencyOptions ro = options.residency;
  ro.budget_bytes = plan->pool_budget_bytes;
  auto residency = render::ProbeResidency::create(world, ro);
  if (!residency) return invalid(residency.error().message);
  p->residency_ = std::move(*residency);
  // The renderer reads the pool, never the whole file's probes.
  p->built_.scene.lighting.records = p->residency_->records();
  for (const render::Mesh& m : p->built_.scene.meshes) p->luminance_first_.push_back(m.luminance_first);
  // The vertex records: in place where the backend imports the mapping, else through a pool of
  // the plan's size (staged by Vulkan, decoded by the CPU backend).
  if (!renderer.imports_records(p->built_.scene)) {
    render::LuminanceResidencyOptions lo;
    lo.budget_bytes = plan->luminance_pool_bytes;
    auto lum = render::LuminanceResidency::create(world, lo);
    if (!lum) return invalid(lum.error().message);
    p->luminance_ = std::move(*lum);
    p->built_.scene.luminance_records = p->luminance_->records();
    p->built_.scene.luminance_mapping = {};
  }
  // No mesh takes records before its cell is resident (the first frame binds them).
  for (render::Mesh& m : p->built_.scene.meshes) m.luminance_first = render::Mesh::kNoRecords;
  for (const auto& [dynamic, mesh] : p->built_.dynamic_render_mesh) {
    Object o;
    o.dynamic = dynamic;
    o.render_mesh = mesh;
    auto id = world.add_object(to_obb(p->built_.scene.lighting.boxes[p->built_.scene.meshes[mesh].atlas_box]));
    if (!id) return invalid("the World's atlas holds no block for dynamic mesh " + std::to_string(dynamic) + ": " + id.error().message);
    o.id = *id;
    o.motion = glm::mat4(0.0f);  // not applied yet: the first frame places every object
    o.box = p->built_.scene.meshes[mesh].atlas_box;
    const std::int64_t block = world.atlas().block_of(o.id);
    if (block >= 0) p->box_of_block_[static_cast<std::uint32_t>(block)] = o.box;
    p->objects_.push_back(o);
  }
  // The renderer lights the dynamic meshes from the World's atlas blocks (its own evaluation is
  // off): the blocks World::update_objects rewrites are the only atlas texels uploaded.
  p->built_.scene.lighting.blocks.assign(p->built_.scene.lighting.boxes.size(), render::AtlasBlock{});
  return p;
}

format::Result<PlayFrame> Player::frame(std::uint32_t index, const PlayCamera& camera, render::Image& image) {
  PlayFrame f;
  f.index = index;
  f.time = static_cast<double>(index) / static_cast<double>(options_.fps);
  f.camera = camera;
  runtime::World& world = *world_;
  const runtime::StreamingStats before = world.streaming().stats();
  world.update(camera.eye, options_.radius);
  world.wait_idle();
  const runtime::StreamingStats after = world.streaming().stats();
  f.cpu_resident_bytes = after.resident_bytes;
  f.cells_resident = after.resident_cells;
  f.cells_loaded = static_cast<std::uint32_t>(after.loads - before.loads);
  f.cells_evicted = static_cast<std::uint32_t>(after.evictions - before.evictions);
  f.cells_missed = static_cast<std::uint32_t>(after.misses - before.misses);

  // The dynamic meshes at this time: geometry, render box and the World's object move together.
  render::Scene& scene = built_.scene;
  render::SceneChanges& changes = changes_;
  changes.moved_meshes.clear();
  changes.boxes.clear();
  changes.luminance_meshes.clear();
  changes.blocks.clear();
  for (Object& o : objects_) {
    const baker::MeshInstance& rest = gltf_->dynamic_meshes[o.dynamic];
    const glm::mat4 motion(gltf_->animation.motion(rest.gltf_node, f.time));
    if (motion == o.motion) continue;
    o.motion = motion;
    ++f.objects_moved;
    render::Mesh& m = scene.meshes[o.render_mesh];
    changes.moved_meshes.push_back(static_cast<std::uint32_t>(o.render_mesh));
    changes.boxes.push_back(m.atlas_box);
    const render::AtlasBox box = place_dynamic_mesh(m, rest, motion);
    scene.lighting.boxes[m.atlas_box] = box;
    if (auto ok = world.set_object_box(o.id, to_obb(box)); !ok) return invalid(ok.error().message);
  }
  const render::Features& features = options_.request.features;
  f.atlas_evaluations = static_cast<std::uint32_t>(
      world.update_objects(runtime::WeightOptions(features.occlusion), features.object_shadow));
  world.take_changed_blocks(world_blocks_);
  const runtime::VolumeAtlas& atlas = world.atlas();
  for (std::uint32_t block : world_blocks_) {
    auto it = box_of_block_.find(block);
    if (it == box_of_block_.end()) continue;
    render::AtlasBlock& b = scene.lighting.blocks[it->second];
    for (int k = 0; k < 8; ++k) b[static_cast<std::size_t>(k)] = atlas.texels()[atlas.texel_index(block, k)];
    changes.blocks.push_back(it->second);
  }

  // The renderer's pools follow the World; a mesh's vertex records are read only while its cell
  // is resident and, through the pool, once they are in it (else it is lit by the probes around
  // it, as a probe-lit mesh).
  const render::ResidencyStats rs = residency_->sync(world, camera.eye);
  f.gpu_pool_bytes = rs.pool_bytes;
  f.gpu_slots_used = rs.slots_used;
  f.gpu_used_bytes = plan_.atlas_bytes + rs.used_bytes;
  f.uploaded_bytes = rs.uploaded_bytes;
  f.cells_mirrored = rs.cells_mirrored;
  f.cells_gpu_waiting = rs.cells_waiting;
  changes.probe_ranges = residency_->changed_probe_ranges();
  changes.luminance_ranges.clear();
  if (luminance_) {
    // The vertex records share the frame's upload cap with the probes.
    const std::uint64_t cap = options_.residency.upload_bytes_per_frame;
    const render::LuminanceStats ls =
        luminance_->sync(world, camera.eye, cap - std::min(cap, rs.uploaded_bytes), rs.cells_uploaded == 0);
    f.luminance_pool_bytes = ls.pool_bytes;
    f.luminance_used_bytes = ls.used_bytes;
    f.meshes_mirrored = ls.meshes_mirrored;
    f.meshes_gpu_waiting = ls.meshes_waiting;
    f.gpu_used_bytes += ls.used_bytes;
    f.luminance_uploaded_bytes = ls.uploaded_bytes;
    const auto ranges = luminance_->changed_ranges();
    changes.luminance_ranges.assign(ranges.begin(), ranges.end());
  }
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const std::int64_t entry = built_.mesh_entry[m];
    std::uint64_t first = render::Mesh::kNoRecords;
    if (entry >= 0 && luminance_) {
      first = luminance_->first(static_cast<std::uint32_t>(entry));
    } else if (entry >= 0) {
      auto mesh = world.mesh(static_cast<std::uint32_t>(entry));
      if (mesh && mesh->resident) first = luminance_first_[m];
    }
    if (scene.meshes[m].luminance_first == first) continue;
    scene.meshes[m].luminance_first = first;
    changes.luminance_meshes.push_back(static_cast<std::uint32_t>(m));
  }
  // The first frame gives the renderer the scene; later ones only what changed.
  if (first_) {
    if (auto ok = renderer_->set_scene(scene); !ok) return invalid(ok.error().message);
    f.scene_updated = true;
    f.device_uploaded_bytes = renderer_->stats().uploaded_bytes;
  } else if (!changes.empty()) {
    if (auto ok = renderer_->update_scene(scene, changes); !ok) return invalid(ok.error().message);
    f.device_uploaded_bytes = renderer_->stats().uploaded_bytes;
  }
  first_ = false;
  render::RenderRequest req = options_.request;
  req.camera.eye = camera.eye;
  req.camera.target = camera.target;
  req.camera.fovy_degrees = options_.fovy_degrees;
  req.camera.up = camera.up;
  const glm::vec3 dir = glm::normalize(camera.target - camera.eye);
  if (std::abs(glm::dot(dir, glm::normalize(camera.up))) > 0.999f) req.camera.up = {0.0f, 0.0f, -1.0f};  // along up
  auto img = renderer_->render(req);
  if (!img) return invalid(img.error().message);
  image = std::move(*img);
  const render::RenderStats stats = renderer_->stats();
  f.frame_ms = stats.frame_ms;
  f.gpu_probe_bytes = stats.probe_device_bytes;
  f.gpu_atlas_bytes = stats.atlas_device_bytes;
  f.gpu_luminance_bytes = stats.luminance_device_bytes;
  f.atlas_upload_bytes = stats.atlas_upload_bytes;
  return f;
}

}  // namespace overcast::tools
