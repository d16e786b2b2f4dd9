// Scenes generated in code for the baker tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>

namespace overcast::test {

/// Standard base64 (RFC 4648, padded): the data: uris of the glTF files the tests write.
inline std::string base64(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = in[i] << 16;
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8);
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

/// An n x n grid of quads, 2 n^2 triangles, one mesh, bumpy so that triangles are not coplanar.
inline void add_terrain(baker::Scene& s, int n, float size) {
  baker::MeshInstance m;
  m.gltf_node = m.gltf_mesh = static_cast<std::uint32_t>(s.meshes.size());
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float x = size * static_cast<float>(i) / static_cast<float>(n), z = size * static_cast<float>(j) / static_cast<float>(n);
      m.positions.emplace_back(x, 0.05f * std::sin(3.0f * x) * std::cos(2.0f * z), z);
      m.normals.emplace_back(0.0f, 1.0f, 0.0f);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1, c = a + static_cast<std::uint32_t>(n) + 1, d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  }
  m.albedo_factor = glm::vec3(0.4f);
  s.meshes.push_back(std::move(m));
}

/// Settings of a quick test bake: `rays` rays per probe and per vertex, `bounces` bounces,
/// `occlusion_rays` closest-hit rays per probe (0: no occlusion fit), probes 1 m apart, two
/// threads; everything else the default.
inline baker::BakeSettings quick_bake(std::uint32_t rays, std::uint32_t bounces,
                                      std::uint32_t occlusion_rays = 0) {
  baker::BakeSettings s;
  s.spacing = 1.0f;
  s.rays = rays;
  s.bounces = bounces;
  s.occlusion_rays = occlusion_rays;
  s.threads = 2;
  return s;
}

/// Appends the quad a, b, c, d (counter-clockwise seen from the front) to `m`, split into a grid
/// of quads at most `cell` m along a->b and a->d (cell 0: one quad).
inline void append_split_quad(baker::MeshInstance& m, glm::vec3 a, glm::vec3 b, glm::vec3 c,
                              glm::vec3 d, float cell) {
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const int nu =
      cell > 0.0f ? std::max(1, static_cast<int>(std::ceil(glm::length(b - a) / cell - 1e-4f))) : 1;
  const int nv =
      cell > 0.0f ? std::max(1, static_cast<int>(std::ceil(glm::length(d - a) / cell - 1e-4f))) : 1;
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float u = static_cast<float>(i) / static_cast<float>(nu),
                  v = static_cast<float>(j) / static_cast<float>(nv);
      m.positions.push_back(a + (b - a) * u + (d - a) * v);
      m.normals.push_back(n);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t p0 = base + static_cast<std::uint32_t>(j * (nu + 1) + i), p1 = p0 + 1,
                          p3 = p0 + static_cast<std::uint32_t>(nu + 1), p2 = p3 + 1;
      m.indices.insert(m.indices.end(), {p0, p1, p2, p0, p2, p3});
    }
}

/// Appends the solid axis-aligned box [lo, hi] (outward faces) to `m`, each face split as
/// append_split_quad does.
inline void append_split_box(baker::MeshInstance& m, glm::vec3 lo, glm::vec3 hi, float cell) {
  const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                          {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                          {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3},
                       {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
  for (const auto& q : f) append_split_quad(m, p[q[0]], p[q[1]], p[q[2]], p[q[3]], cell);
}

/// A quad a, b, c, d (counter-clockwise seen from the front) as one mesh instance.
inline void add_quad(baker::Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 albedo) {
  baker::MeshInstance m;
  m.gltf_node = m.gltf_mesh = static_cast<std::uint32_t>(s.meshes.size());
  m.positions = {a, b, c, d};
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  m.normals = {n, n, n, n};
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.albedo_factor = albedo;
  s.meshes.push_back(m);
}

/// Horizontal plane y = height, |x|, |z| <= half, facing up.
inline void add_ground(baker::Scene& s, float half, glm::vec3 albedo, float height = 0.0f) {
  add_quad(s, {-half, height, half}, {half, height, half}, {half, height, -half}, {-half, height, -half}, albedo);
}

/// Axis-aligned box [lo, hi] of 6 quads; outward = true faces outwards (a solid), false inwards
/// (the inside of a room).
inline void add_box(baker::Scene& s, glm::vec3 lo, glm::vec3 hi, glm::vec3 albedo, bool outward) {
  const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                          {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  // Outward-facing quads (counter-clockwise seen from outside).
  const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
  for (const auto& q : f) {
    if (outward) {
      add_quad(s, p[q[0]], p[q[1]], p[q[2]], p[q[3]], albedo);
    } else {
      add_quad(s, p[q[3]], p[q[2]], p[q[1]], p[q[0]], albedo);
    }
  }
}

/// The inside of the closed box [-1, 1] x [0, 2] x [-1, 1] (inward faces) whose walls all emit
/// 1 and reflect `albedo`: radiance (1 - a^(B+1)) / (1 - a) everywhere inside with B bounces.
inline baker::Scene glowing_box(float albedo) {
  baker::Scene scene;
  add_box(scene, {-1, 0, -1}, {1, 2, 1}, glm::vec3(albedo), false);
  for (auto& m : scene.meshes) m.emissive_factor = glm::vec3(1.0f);
  return scene;
}

/// A closed room: solid walls of `thickness` around the empty interior [lo, hi].
inline void add_sealed_room(baker::Scene& s, glm::vec3 lo, glm::vec3 hi, float thickness, glm::vec3 albedo) {
  add_box(s, lo - glm::vec3(thickness), hi + glm::vec3(thickness), albedo, true);
  add_box(s, lo, hi, albedo, false);
}

/// Interior of a room [0,4] x [0,3] x [0,4] (inward faces) whose +X wall has a window
/// y in [1, 2], z in [1.5, 2.5]; all surfaces albedo `albedo`.
inline void add_window_room(baker::Scene& s, glm::vec3 albedo) {
  const float X = 4, Y = 3, Z = 4;
  // floor, ceiling, -X, -Z, +Z walls (inward)
  add_quad(s, {0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0}, albedo);
  add_quad(s, {0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z}, albedo);
  add_quad(s, {0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z}, albedo);
  add_quad(s, {0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0}, albedo);
  add_quad(s, {0, 0, Z}, {0, Y, Z}, {X, Y, Z}, {X, 0, Z}, albedo);
  // +X wall facing -X, around the window hole.
  auto wall = [&](float y0, float y1, float z0, float z1) {
    add_quad(s, {X, y0, z0}, {X, y0, z1}, {X, y1, z1}, {X, y1, z0}, albedo);
  };
  wall(0, 1, 0, Z);
  wall(2, Y, 0, Z);
  wall(1, 2, 0, 1.5f);
  wall(1, 2, 2.5f, Z);
}

/// The window room (add_window_room, albedo 0.6 0.5 0.4) on grey ground |x|, |z| <= ground_half
/// 5 cm under its floor, beside a solid 1 m box [box_x, box_x + 1] x [0, 1] x [0, 1].
inline baker::Scene room_ground_box(float ground_half, float box_x) {
  baker::Scene s;
  add_window_room(s, glm::vec3(0.6f, 0.5f, 0.4f));
  add_ground(s, ground_half, glm::vec3(0.3f), -0.05f);
  add_box(s, {box_x, 0, 0}, {box_x + 1, 1, 1}, glm::vec3(0.5f), true);
  return s;
}

}  // namespace overcast::test
