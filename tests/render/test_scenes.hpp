// Small code-generated scenes for the renderer tests (no glTF, no bake: plain arrays).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/render/renderer.hpp>

namespace overcast::render::test {
using namespace overcast::render;  // NOLINT: the backends implement the render module

/// Radiance SH of a uniform sky of radiance `sky` plus a normalized directional light of
/// intensity `light` from unit direction d: (16 pi / 17) light y(d) (spec/lighting.md 6).
inline codec::Sh3Rgb sky_and_light(const glm::vec3& sky, const glm::vec3& d, const glm::vec3& light) {
  codec::Sh3Rgb f;
  f.c[0] = sky * 3.544907702f;  // sqrt(4 pi): constant radiance projected
  const codec::Sh3 y = codec::sh3_basis(d);
  for (int i = 0; i < 9; ++i) f.c[i] += light * (16.0f * codec::kPi / 17.0f * y.c[i]);
  return f;
}

/// An axis-aligned box of 12 triangles; normals point outwards (inwards when `inward`).
inline void add_box(Mesh& m, const glm::vec3& lo, const glm::vec3& hi, bool inward = false) {
  const glm::vec3 c = (lo + hi) * 0.5f;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      glm::vec3 n(0.0f);
      n[axis] = side ? 1.0f : -1.0f;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (int k = 0; k < 4; ++k) {
        glm::vec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        p[v] = (k >= 2) ? hi[v] : lo[v];
        m.positions.push_back(p);
        m.normals.push_back(inward ? -n : n);
      }
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
  }
  (void)c;
}

/// A horizontal quad at height y, split in n x n cells (so vertex attributes vary across it).
inline void add_floor(Mesh& m, float half, float y, int n) {
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.positions.emplace_back(-half + 2.0f * half * i / n, y, -half + 2.0f * half * j / n);
      m.normals.emplace_back(0.0f, 1.0f, 0.0f);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = base + j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
}

/// A UV sphere.
inline void add_sphere(Mesh& m, const glm::vec3& center, float r, int rings, int segments) {
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j <= rings; ++j) {
    const float th = codec::kPi * j / rings;
    for (int i = 0; i <= segments; ++i) {
      const float ph = 2.0f * codec::kPi * i / segments;
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      m.positions.push_back(center + r * n);
      m.normals.push_back(n);
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = base + j * (segments + 1) + i, b = a + 1, c = a + (segments + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
    }
}

inline AtlasBox box_around(const glm::vec3& lo, const glm::vec3& hi) {
  AtlasBox b;
  b.center = (lo + hi) * 0.5f;
  b.half_extent = (hi - lo) * 0.5f;
  return b;
}

/// A floor with a cube on it and a sphere, lit by a sky + a light from above-left, probes on a
/// 3x2x3 grid with slightly varying colour, one atlas box per object, a directional sun, and
/// hybrid vertex luminance on the floor.
inline Scene showcase_scene() {
  Scene s;
  const glm::vec3 light_dir = glm::normalize(glm::vec3(-0.5f, 0.8f, 0.3f));
  std::vector<Probe> probes;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) {
        Probe p;
        p.position = glm::vec3(-2.0f + 2.0f * x, 0.5f + 2.0f * y, -2.0f + 2.0f * z);
        const glm::vec3 tint(0.8f + 0.1f * x, 0.9f, 0.8f + 0.1f * z);
        p.radiance = sky_and_light(glm::vec3(0.15f) * tint, light_dir, glm::vec3(1.2f, 1.0f, 0.8f) * (0.6f + 0.2f * y));
        probes.push_back(p);
      }
  s.lighting.records = encode_probes(probes);
  Mesh floor;
  add_floor(floor, 3.0f, 0.0f, 6);
  floor.atlas_box = 0;
  floor.albedo = glm::vec3(0.7f, 0.7f, 0.65f);
  for (const auto& p : floor.positions) {
    const float r = std::sqrt(p.x * p.x + p.z * p.z);
    floor.vertex_luminance.push_back({0.4f + 0.05f * r, 1.5f / (1.0f + 0.2f * r)});
  }
  s.lighting.boxes.push_back(box_around({-3.0f, -0.1f, -3.0f}, {3.0f, 0.1f, 3.0f}));
  Mesh cube;
  add_box(cube, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f});
  cube.atlas_box = 1;
  cube.albedo = glm::vec3(0.8f, 0.4f, 0.3f);
  s.lighting.boxes.push_back(box_around({-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}));
  Mesh sphere;
  add_sphere(sphere, {1.5f, 0.6f, 0.8f}, 0.6f, 16, 24);
  sphere.atlas_box = 2;
  sphere.albedo = glm::vec3(0.5f, 0.7f, 0.9f);
  s.lighting.boxes.push_back(box_around({0.9f, 0.0f, 0.2f}, {2.1f, 1.2f, 1.4f}));
  s.meshes = {floor, cube, sphere};
  s.lighting.direct.kind = DirectLight::Kind::kDirectional;
  s.lighting.direct.direction = glm::normalize(glm::vec3(0.6f, 0.5f, 0.4f));
  s.lighting.direct.irradiance = glm::vec3(2.0f, 1.9f, 1.7f);
  return s;
}

inline Camera showcase_camera() {
  Camera c;
  c.eye = {2.5f, 2.5f, 4.0f};
  c.target = {0.0f, 0.4f, 0.0f};
  c.fovy_degrees = 50.0f;
  return c;
}

/// The showcase view at `width` x `height`, every feature on.
inline RenderRequest showcase_request(std::uint32_t width, std::uint32_t height) {
  RenderRequest r;
  r.camera = showcase_camera();
  r.width = width;
  r.height = height;
  return r;
}

}  // namespace overcast::render::test
