// Occlusion on a *baked* sealed box (overcast::baker, Embree): a closed room of 8 x 4 x 8 m with
// 0.2 m walls under a uniform sky. Inside it is pitch dark; probes 0.5 m outside each wall are
// bright. Points just inside a wall, facing it, stay dark with the occlusion weights and leak
// light without them.
#include <gtest/gtest.h>

#include <cstdio>

#include <overcast/baker/bake.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>

#include "scene_builders.hpp"

namespace rt = overcast::runtime;
namespace bk = overcast::baker;
namespace fmt = overcast::format;

namespace {
constexpr float kPi = 3.14159265358979f;

// Axis-aligned box surface, faces pointing outward (or inward for the room's inner shell).
void add_box(bk::MeshInstance& m, glm::vec3 lo, glm::vec3 hi, bool inward) {
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      glm::vec3 q[4];
      const float uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int k = 0; k < 4; ++k) {
        q[k][a] = side ? hi[a] : lo[a];
        q[k][u] = uv[k][0] ? hi[u] : lo[u];
        q[k][v] = uv[k][1] ? hi[v] : lo[v];
      }
      // (q1 - q0) x (q2 - q0) = +e_a: counter-clockwise seen from +a.
      bool facing_plus = side == 1;
      if (inward) facing_plus = !facing_plus;
      glm::vec3 n(0.0f);
      n[a] = facing_plus ? 1.0f : -1.0f;
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (int k = 0; k < 4; ++k) {
        m.positions.push_back(q[k]);
        m.normals.push_back(n);
      }
      const std::uint32_t ccw[6] = {0, 1, 2, 0, 2, 3}, cw[6] = {0, 2, 1, 0, 3, 2};
      for (int k = 0; k < 6; ++k) m.indices.push_back(base + (facing_plus ? ccw[k] : cw[k]));
    }
  }
}
}  // namespace

TEST(BakedSealedBox, InsideStaysDarkWithOcclusionAndLeaksWithout) {
  bk::Scene scene;
  bk::MeshInstance m;
  m.albedo_factor = glm::vec3(0.5f);
  add_box(m, {-4.2f, -0.2f, -4.2f}, {4.2f, 4.2f, 4.2f}, false);
  add_box(m, {-4.0f, 0.0f, -4.0f}, {4.0f, 4.0f, 4.0f}, true);
  scene.meshes.push_back(m);
  bk::BakeSettings s = overcast::test::quick_bake(64, 1, 192);
  s.bounds = std::make_pair(glm::vec3(-6.5f, -1.5f, -6.5f), glm::vec3(6.5f, 5.5f, 6.5f));
  s.vertex_lighting = bk::VertexLighting::kNone;
  auto baked = bk::bake(scene, bk::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  auto sections = fmt::bake_sections(baked->data);
  ASSERT_TRUE(sections.ok()) << fmt::to_string(sections.error());
  auto bytes = fmt::write_container(*sections);
  ASSERT_TRUE(bytes.ok());
  rt::WorldOptions o;
  o.worker_thread = false;
  auto w = rt::World::from_memory(*bytes, o);
  ASSERT_TRUE(w.ok()) << w.error().message;
  (*w)->update_all();
  (*w)->wait_idle();

  double with = 0, without = 0;
  int n = 0;
  for (int it = 0; it <= 8; ++it) {  // -3 .. 3 in steps of 0.75, exact in float
    const float t = -3.0f + 0.75f * static_cast<float>(it);
    for (float y : {1.0f, 2.0f, 3.0f}) {
      // 0.3 m inside each of the four side walls, facing it.
      const glm::vec3 pts[4] = {{3.7f, y, t}, {-3.7f, y, t}, {t, y, 3.7f}, {t, y, -3.7f}};
      const glm::vec3 nrm[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}};
      for (int k = 0; k < 4; ++k) {
        auto a = (*w)->irradiance(pts[k], nrm[k], {true});
        auto b = (*w)->irradiance(pts[k], nrm[k], {false});
        ASSERT_TRUE(a.ok() && b.ok());
        with += a->y;
        without += b->y;
        ++n;
      }
    }
  }
  with /= n;
  without /= n;
  std::printf("baked sealed box (%llu probes, %llu invalid): inside near a wall E = %.4f with occlusion, %.4f without\n",
              static_cast<unsigned long long>(baked->report.probes),
              static_cast<unsigned long long>(baked->report.invalid_probes), with, without);
  EXPECT_LT(with, 0.05 * kPi);
  EXPECT_GT(without, 0.15 * kPi);
  EXPECT_GT(without, 5.0 * with);
}
