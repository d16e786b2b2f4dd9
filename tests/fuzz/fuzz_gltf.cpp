// baker: glTF 2.0 and .glb from memory (gltf_load.cpp, gltf_convert.cpp), Draco meshes and
// data: uri textures included. A loaded scene must be what scene.hpp promises: indices in range,
// finite positions, unit normals, one normal per position.
#include <cmath>

#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include <overcast/baker/scene.hpp>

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
      OVERCAST_FUZZ_CHECK(m.albedo_texture < 0 || m.uvs.size() == m.positions.size());
      if (m.albedo_texture >= 0) {
        const baker::AlbedoTexture& t = scene->textures[static_cast<std::size_t>(m.albedo_texture)];
        (void)t.sample({0.3f, -7.5f});
        OVERCAST_FUZZ_CHECK(t.sample_alpha({std::nanf(""), 1e30f}) >= 0.0f);
      }
      OVERCAST_FUZZ_CHECK(m.emissive_texture < static_cast<int>(scene->textures.size()));
      OVERCAST_FUZZ_CHECK(m.emissive_texture < 0 ? m.emissive_uvs.empty() : m.emissive_uvs.size() == m.positions.size());
      for (const glm::vec2& uv : m.uvs) OVERCAST_FUZZ_CHECK(std::isfinite(uv.x) && std::isfinite(uv.y));
      OVERCAST_FUZZ_CHECK(fuzz::finite(m.emissive_factor) && m.emissive_factor.x >= 0.0f && m.emissive_factor.y >= 0.0f && m.emissive_factor.z >= 0.0f);
      OVERCAST_FUZZ_CHECK(m.alpha_factor >= 0.0f && m.alpha_factor <= 1.0f && std::isfinite(m.alpha_cutoff));
    }
    for (const baker::AlbedoTexture& t : scene->textures) {
      OVERCAST_FUZZ_CHECK(t.texels.size() == static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height));
      OVERCAST_FUZZ_CHECK(t.alpha.empty() || t.alpha.size() == t.texels.size());
    }
    // Strict loading refuses what the default skips and counts.
    if (!drop) {
      OVERCAST_FUZZ_CHECK(scene->load_summary.degenerate_triangles == 0 && scene->load_summary.non_finite_triangles == 0);
    }
  }
  return 0;
}
