// baker: glTF 2.0 and .glb from memory (gltf_load.cpp, gltf_convert.cpp), Draco meshes and
// data: uri textures included. A loaded scene must be what scene.hpp promises: indices in range,
// finite positions, unit normals, one normal per position.
#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include "overcast/baker/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  for (const bool drop : {false, true}) {
    baker::LoadOptions options;
    options.drop_degenerate_triangles = drop;
    auto scene = baker::load_gltf_memory(std::span<const std::uint8_t>(data, size), "scene.gltf", options);
    if (!scene) {
      OVERCAST_FUZZ_CHECK(scene.error().message.rfind("scene.gltf", 0) == 0);
      continue;
    }
    for (const baker::MeshInstance& m : scene->meshes) {
      OVERCAST_FUZZ_CHECK(m.indices.size() % 3 == 0);
      OVERCAST_FUZZ_CHECK(m.normals.size() == m.positions.size());
      OVERCAST_FUZZ_CHECK(m.uvs.empty() || m.uvs.size() == m.positions.size());
      for (std::uint32_t i : m.indices) OVERCAST_FUZZ_CHECK(i < m.positions.size());
      for (const glm::vec3& p : m.positions) OVERCAST_FUZZ_CHECK(fuzz::finite(p));
      for (const glm::vec3& n : m.normals) {
        OVERCAST_FUZZ_CHECK(fuzz::finite(n) && std::fabs(glm::length(n) - 1.0f) < 1e-3f);
      }
      OVERCAST_FUZZ_CHECK(m.albedo_texture < static_cast<int>(scene->textures.size()));
      if (m.albedo_texture >= 0) (void)scene->textures[static_cast<std::size_t>(m.albedo_texture)].sample({0.3f, -7.5f});
    }
    for (const baker::AlbedoTexture& t : scene->textures) {
      OVERCAST_FUZZ_CHECK(t.texels.size() == static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height));
    }
  }
  return 0;
}
