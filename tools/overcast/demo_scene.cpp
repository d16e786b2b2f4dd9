#include "demo_scene.hpp"

#include <array>
#include <cmath>
#include <cstdint>

namespace overcast::tools {
namespace {

baker::MeshInstance box(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& albedo) {
  baker::MeshInstance m;
  m.albedo_factor = albedo;
  // Per face: normal and the 4 corners counter-clockwise seen from outside.
  struct Face { glm::vec3 n; std::array<glm::vec3, 4> c; };
  const std::array<Face, 6> faces = {{
      {{1, 0, 0}, {{{hi.x, lo.y, hi.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}}}},
      {{-1, 0, 0}, {{{lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {lo.x, hi.y, lo.z}}}},
      {{0, 1, 0}, {{{lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z}}}},
      {{0, -1, 0}, {{{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}}}},
      {{0, 0, 1}, {{{lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}}}},
      {{0, 0, -1}, {{{hi.x, lo.y, lo.z}, {lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}}}},
  }};
  for (const auto& f : faces) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    for (const auto& c : f.c) {
      m.positions.push_back(c);
      m.normals.push_back(f.n);
    }
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
  }
  return m;
}

// Ground: a closed slab whose top is a grid of 1 m quads (the vertices the hybrid lighting uses).
baker::MeshInstance ground(float half, const glm::vec3& albedo) {
  baker::MeshInstance m = box({-half, -0.5f, -half}, {half, -0.001f, half}, albedo);
  // Replace the slab's top face (face 2, vertices 8..11, indices 12..17) by the grid at y = 0.
  m.positions.erase(m.positions.begin() + 8, m.positions.begin() + 12);
  m.normals.erase(m.normals.begin() + 8, m.normals.begin() + 12);
  std::vector<std::uint32_t> idx;
  for (std::size_t i = 0; i < m.indices.size(); ++i) {
    if (i >= 12 && i < 18) continue;
    const std::uint32_t v = m.indices[i];
    idx.push_back(v > 11 ? v - 4 : v);
  }
  m.indices = idx;
  const int n = static_cast<int>(2.0f * half);
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (int z = 0; z <= n; ++z) {
    for (int x = 0; x <= n; ++x) {
      m.positions.emplace_back(-half + static_cast<float>(x), 0.0f, -half + static_cast<float>(z));
      m.normals.emplace_back(0.0f, 1.0f, 0.0f);
    }
  }
  const auto row = static_cast<std::uint32_t>(n + 1);
  for (std::uint32_t z = 0; z < static_cast<std::uint32_t>(n); ++z) {
    for (std::uint32_t x = 0; x < static_cast<std::uint32_t>(n); ++x) {
      const std::uint32_t a = base + z * row + x, b = a + 1, c = a + row, d = c + 1;
      // Counter-clockwise seen from +Y: (a, c, d), (a, d, b).
      for (std::uint32_t v : {a, c, d, a, d, b}) m.indices.push_back(v);
    }
  }
  return m;
}

}  // namespace

DemoScene make_demo_scene() {
  DemoScene d;
  auto& meshes = d.scene.meshes;
  const glm::vec3 stone(0.55f, 0.52f, 0.48f), plaster(0.75f, 0.72f, 0.68f), dark(0.35f, 0.33f, 0.30f);
  meshes.push_back(ground(12.0f, glm::vec3(0.40f, 0.38f, 0.35f)));

  // The dark room: x in [4, 10], z in [-3, 3], 3 m high, walls 0.2 m, doorway in the west wall.
  const float t = 0.2f;
  meshes.push_back(box({10.0f - t, 0.0f, -3.0f}, {10.0f, 3.0f, 3.0f}, plaster));  // east (back) wall
  meshes.push_back(box({4.0f, 0.0f, -3.0f}, {10.0f, 3.0f, -3.0f + t}, plaster));   // north
  meshes.push_back(box({4.0f, 0.0f, 3.0f - t}, {10.0f, 3.0f, 3.0f}, plaster));     // south
  meshes.push_back(box({4.0f, 0.0f, -3.0f + t}, {4.0f + t, 3.0f, -0.6f}, plaster)); // west, left of door
  meshes.push_back(box({4.0f, 0.0f, 0.6f}, {4.0f + t, 3.0f, 3.0f - t}, plaster));   // west, right of door
  meshes.push_back(box({4.0f, 2.2f, -0.6f}, {4.0f + t, 3.0f, 0.6f}, plaster));      // lintel
  meshes.push_back(box({4.0f, 3.0f, -3.0f}, {10.0f, 3.0f + t, 3.0f}, dark));        // roof

  // Covered walkway: a roof on x in [-9, -5] along z, on two rows of pillars.
  meshes.push_back(box({-9.0f, 3.0f, -10.0f}, {-5.0f, 3.0f + t, 10.0f}, dark));
  for (int i = 0; i < 6; ++i) {
    const float z = -9.0f + 3.6f * static_cast<float>(i);
    meshes.push_back(box({-9.0f, 0.0f, z - 0.2f}, {-8.6f, 3.0f, z + 0.2f}, stone));
    meshes.push_back(box({-5.4f, 0.0f, z - 0.2f}, {-5.0f, 3.0f, z + 0.2f}, stone));
  }
  // Free-standing pillars in the courtyard.
  for (const glm::vec2 p : {glm::vec2(-1.5f, -6.0f), glm::vec2(1.5f, -6.0f), glm::vec2(-1.5f, 6.0f), glm::vec2(1.5f, 6.0f)}) {
    meshes.push_back(box({p.x - 0.3f, 0.0f, p.y - 0.3f}, {p.x + 0.3f, 2.5f, p.y + 0.3f}, stone));
  }
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    meshes[i].gltf_node = static_cast<std::uint32_t>(i);
    meshes[i].gltf_mesh = static_cast<std::uint32_t>(i);
    meshes[i].gltf_primitive = 0;
  }
  d.dark_room_point = {9.5f, 1.2f, 2.2f};  // back corner, 0.3 m from the east wall's inner face
  d.dark_room_normal = {1.0f, 0.0f, 0.0f};
  d.courtyard_point = {0.0f, 0.05f, 0.0f};
  d.camera_eye = {-3.0f, 1.7f, 9.0f};
  d.camera_target = {4.0f, 1.2f, 0.0f};
  // The moving object: a crate sliding 5 m north to south across the courtyard in 0.5 s, then at
  // rest (so the fly-through shows atlas evaluations stop when it stops).
  d.scene.dynamic_meshes.push_back(box({-0.4f, 0.0f, -3.0f}, {0.4f, 0.8f, -2.2f}, {0.75f, 0.55f, 0.35f}));
  d.crate_track = {0, {0.0f, 0.5f}, {glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 5.0f)}};
  // 24 frames on an arc south of the courtyard, 8.5 m out and 4 m up (over the pillars), looking down at its centre
  // between the free-standing pillars, where the crate slides.
  for (int i = 0; i < 24; ++i) {
    const float a = (1.0f / 3.0f) * 3.14159265f + (1.0f / 3.0f) * 3.14159265f * static_cast<float>(i) / 23.0f;
    d.fly.emplace_back(glm::vec3(8.5f * std::cos(a), 4.0f, 8.5f * std::sin(a)), glm::vec3(0.0f, 0.4f, -1.0f));
  }
  return d;
}

baker::BakeSettings demo_bake_settings() {
  baker::BakeSettings settings;
  settings.spacing = 1.0f;
  settings.rays = 96;
  settings.bounces = 2;
  settings.occlusion_rays = 96;
  settings.cell = 8.0f;
  settings.seed = 1;
  return settings;
}

baker::SaveOptions demo_save_options(const DemoScene& demo) {
  baker::SaveOptions save;
  save.tracks.push_back(demo.crate_track);
  return save;
}

}  // namespace overcast::tools
