// The scene's mesh instance of each mesh-table entry of a bake, by the glTF names both carry
// (node, mesh, primitive, EXT_mesh_gpu_instancing instance): for `export` and the Python module's
// vertex_lighting, which shade the baked scene's own vertices. Header-only: its users link the
// baker, the tools library does not.
#pragma once

#include <cstdint>
#include <map>
#include <tuple>

#include <overcast/baker/scene.hpp>
#include <overcast/format/lighting.hpp>

namespace overcast::tools {

class SceneInstances {
 public:
  explicit SceneInstances(const baker::Scene& scene) {
    for (const auto& m : scene.meshes) by_key_[{m.gltf_node, m.gltf_mesh, m.gltf_primitive, m.gltf_instance}] = &m;
  }
  /// The instance `entry` names, or nullptr when the scene has none or its vertex count differs
  /// (not the scene the level was baked from).
  const baker::MeshInstance* find(const format::MeshEntry& entry) const {
    const auto it = by_key_.find({entry.gltf_node, entry.gltf_mesh, entry.gltf_primitive, entry.gltf_instance});
    return it == by_key_.end() || it->second->positions.size() != entry.vertex_count ? nullptr : it->second;
  }

 private:
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>, const baker::MeshInstance*> by_key_;
};

}  // namespace overcast::tools
