// Point queries beside thin walls (issue 23, item 1; spec/lighting.md 11): what a dynamic object
// reads inside a sealed room must be black. The room, 6 x 4 x 6 m inside with 5 cm walls, floor
// and roof, stands on a ground quad under a uniform sky and is baked at 1 m spacing with the probe
// grid at 5 phases against the walls (where the layers fall decides which probes the baker moves);
// nothing of the sky reaches the inside, so the truth there is 0 and no reference is traced.
// The bake's defaults: occlusion records read as boxes (record version 2, spec/records/occlusion.md).
// Leak = E / (pi sky) of the probe blend, the largest over the 6 axis normals, over all phases:
//  - free points (runtime::point_probe_weights as World::sample calls it) 5-30 cm from the inner
//    faces: mean <= 0.01, max <= 0.05 (issue 23's bar);
//  - the 8 corners of 0.6 m boxes standing against the walls, through the object atlas the CPU
//    renderer lights dynamic objects with (render::ObjectAtlas): mean <= 0.01, max <= 0.05;
//  - 0.5 m and more inside: black; outside, in the open, the visible group changes nothing.
// With the blend (record version 1, the default before) the 5-10 cm points, the 20 cm maximum at
// one phase and the corners' maximum were not met (0.096 / 1.0 at 5 cm, spec/lighting.md 11).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <overcast/baker/bake.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>
#include <overcast/scenes/city.hpp>

namespace overcast::render {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kHalf = 3.0f, kHeight = 4.0f, kWall = 0.05f;
constexpr glm::vec3 kAxes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

baker::Scene sealed_room() {
  baker::Scene s;
  baker::MeshInstance ground;  // one quad, facing up, at the slab's bottom
  ground.gltf_node = ground.gltf_mesh = 0;
  ground.albedo_factor = glm::vec3(0.5f);
  const float g = 8.0f, y = -kWall;
  ground.positions = {{-g, y, g}, {g, y, g}, {g, y, -g}, {-g, y, -g}};
  ground.normals.assign(4, glm::vec3(0, 1, 0));
  ground.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(ground);
  baker::MeshInstance room;
  room.gltf_node = room.gltf_mesh = 1;
  room.albedo_factor = glm::vec3(0.5f);
  const float X = kHalf, Y = kHeight, Z = kHalf, t = kWall;
  scenes::append_box(room, {-X - t, -t, -Z - t}, {X + t, 0, Z + t});  // floor slab
  scenes::append_box(room, {-X - t, Y, -Z - t}, {X + t, Y + t, Z + t});  // roof
  scenes::append_box(room, {-X - t, 0, -Z - t}, {-X, Y, Z + t});
  scenes::append_box(room, {X, 0, -Z - t}, {X + t, Y, Z + t});
  scenes::append_box(room, {-X, 0, -Z - t}, {X, Y, -Z});
  scenes::append_box(room, {-X, 0, Z}, {X, Y, Z + t});
  s.meshes.push_back(room);
  return s;
}

// The grid's lower corner: the default (scene bounds - 1 spacing) moved by -phase.
constexpr glm::vec3 kPhases[] = {{0, 0, 0}, {0.1f, 0.1f, 0.1f}, {0.25f, 0.25f, 0.25f}, {0.5f, 0.5f, 0.5f}, {0.1f, 0.4f, 0.3f}};
constexpr std::size_t kPhaseCount = std::size(kPhases);

class PointLeak : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const baker::Scene scene = sealed_room();
    for (std::size_t k = 0; k < kPhaseCount; ++k) {
      baker::BakeSettings st;
      st.spacing = 1.0f;
      st.rays = 256;
      st.vertex_lighting = baker::VertexLighting::kNone;
      st.mesh_lighting = baker::MeshLightingChoice::kVertex;
      st.threads = 2;
      const glm::vec3 lo(-kHalf - kWall, -kWall, -kHalf - kWall), hi(kHalf + kWall, kHeight + kWall, kHalf + kWall);
      st.bounds = std::make_pair(glm::vec3(-8.0f, lo.y, -8.0f) - glm::vec3(1.0f) - kPhases[k], glm::vec3(8.0f, hi.y, 8.0f) + glm::vec3(1.0f));
      auto out = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), st);
      ASSERT_TRUE(out.ok()) << out.error().message;
      data_[k] = new format::BakeData(std::move(out->data));
    }
  }
  static void TearDownTestSuite() {
    for (auto*& d : data_) {
      delete d;
      d = nullptr;
    }
  }
  static runtime::ProbeData probes(std::size_t k) {
    const format::BakeData& d = *data_[k];
    return {d.probes, d.probe_sh, d.occlusion, d.layout.occlusion_max_distance,
            codec::occlusion_model_of(d.occlusion_record_version)};
  }
  /// Points on the 0.5 m lattice of every inner face, `offset` inside it.
  static std::vector<glm::vec3> points(float offset) {
    std::vector<glm::vec3> out;
    for (int i = 0; i < 12; ++i) {
      const float a = -2.75f + 0.5f * static_cast<float>(i);
      for (int k = 0; k < 12; ++k) {
        const float b = -2.75f + 0.5f * static_cast<float>(k);
        out.push_back({a, offset, b});
        out.push_back({a, kHeight - offset, b});
      }
      for (int k = 0; k < 8; ++k) {
        const float y = 0.25f + 0.5f * static_cast<float>(k);
        out.push_back({-kHalf + offset, y, a});
        out.push_back({kHalf - offset, y, a});
        out.push_back({a, y, -kHalf + offset});
        out.push_back({a, y, kHalf - offset});
      }
    }
    std::erase_if(out, [&](const glm::vec3& p) {  // nearer another face than `offset`
      return std::min({p.x + kHalf, kHalf - p.x, p.y, kHeight - p.y, p.z + kHalf, kHalf - p.z}) < offset - 1e-4f;
    });
    return out;
  }
  /// E / (pi sky) at p, the largest over the axis normals (orientation = the normal), weighed as
  /// World::sample does (point_probe_weights, looking farther when every near probe is hidden).
  static float leak(std::size_t k, const glm::vec3& p, const runtime::WeightOptions& options) {
    const runtime::ProbeData pd = probes(k);
    runtime::NeighborList list;
    runtime::nearest_probes_linear(pd.positions, 0, p, list);
    const runtime::WideQuery wide = [&](runtime::NeighborList& all) { runtime::nearest_probes_linear(pd.positions, 0, p, all); };
    float e = 0.0f;
    for (const glm::vec3& n : kAxes) {
      const runtime::ProbeWeights w = runtime::point_probe_weights(pd, list.items(), wide, p, n, options);
      e = std::max(e, codec::luminance(runtime::irradiance(runtime::blend_probes(pd, w), n)) / kPi);
    }
    return e;
  }
  static format::BakeData* data_[kPhaseCount];
};
format::BakeData* PointLeak::data_[kPhaseCount] = {};

TEST_F(PointLeak, FreePointsBesideThinWallsAreDark) {
  struct Bound {
    float offset;
    double mean, max;  // the bounds
  };
  for (const Bound& b : {Bound{0.05f, 0.01, 0.05}, Bound{0.1f, 0.01, 0.05}, Bound{0.2f, 0.01, 0.05}, Bound{0.3f, 0.01, 0.05}}) {
    double sum = 0.0, worst = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < kPhaseCount; ++k) {
      for (const glm::vec3& p : points(b.offset)) {
        const double e = leak(k, p, {});
        sum += e;
        worst = std::max(worst, e);
        ++n;
      }
    }
    const double mean = sum / static_cast<double>(n);
    std::printf("free points %.0f cm from the walls: %zu over %zu phases, leak mean %.4f, max %.3f\n",
                100.0 * b.offset, n, kPhaseCount, mean, worst);
    EXPECT_LE(mean, b.mean) << b.offset;
    EXPECT_LE(worst, b.max) << b.offset;
  }
}

TEST_F(PointLeak, AtlasCornersOfBoxesAgainstTheWallsAreDark) {
  double sum = 0.0, worst = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < kPhaseCount; ++k) {
    const format::BakeData& d = *data_[k];
    Lighting l;
    l.records = own_probe_records(d.probes, d.probe_sh, d.occlusion, d.layout.occlusion_max_distance);
    l.records.occlusion_model = codec::occlusion_model_of(d.occlusion_record_version);
    const float e = 0.3f;  // half extent
    for (float a : {-2.4f, -1.0f, 0.5f, 2.0f}) {
      for (const glm::vec3& c : {glm::vec3(-kHalf + e, e, a), glm::vec3(kHalf - e, e, a), glm::vec3(a, e, -kHalf + e),
                                 glm::vec3(a, e, kHalf - e), glm::vec3(a, kHeight - e, kHalf - e)}) {
        AtlasBox box;
        box.center = c;
        box.half_extent = glm::vec3(e);
        l.boxes.push_back(box);
      }
    }
    for (float sx : {-1.0f, 1.0f}) {
      for (float sz : {-1.0f, 1.0f}) {  // in the room's corners: against two walls
        AtlasBox box;
        box.center = glm::vec3(sx * (kHalf - e), e, sz * (kHalf - e));
        box.half_extent = glm::vec3(e);
        l.boxes.push_back(box);
      }
    }
    const ProbeField field(l.records);
    ObjectAtlas atlas;
    atlas.reset(l, field);
    ASSERT_EQ(atlas.update(true), l.boxes.size());
    for (std::size_t b = 0; b < l.boxes.size(); ++b) {
      for (const codec::Sh3Rgb& corner : atlas.block(b)) {
        float v = 0.0f;
        for (const glm::vec3& nrm : kAxes) v = std::max(v, codec::luminance(runtime::irradiance(corner, nrm)) / kPi);
        sum += v;
        worst = std::max(worst, double(v));
        ++n;
      }
    }
  }
  const double mean = sum / static_cast<double>(n);
  std::printf("atlas corners against the walls: %zu over %zu phases, leak mean %.4f, max %.3f\n", n, kPhaseCount, mean, worst);
  EXPECT_LE(mean, 0.01);
  EXPECT_LE(worst, 0.05);
}

// Inside, 0.5 m and more from the faces, the room stays black; outside, in the open around it
// (lit, 1-2.5 m from its walls), every neighbour is in one visible group and the blend is the
// plain one.
TEST_F(PointLeak, TheVisibleGroupChangesNothingAwayFromTheWalls) {
  runtime::WeightOptions plain;
  plain.visible_group = false;
  std::size_t lit = 0;
  for (std::size_t k = 0; k < kPhaseCount; ++k) {
    for (float offset : {0.5f, 1.0f}) {
      for (const glm::vec3& p : points(offset)) EXPECT_LE(leak(k, p, {}), 1e-3f) << p.x << "," << p.y << "," << p.z;
    }
    const runtime::ProbeData pd = probes(k);
    for (float r : {4.2f, 5.5f}) {
      for (float y : {0.5f, 1.5f, 3.0f}) {
        for (int step = 0; 0.7f * static_cast<float>(step) <= 2.0f * r; ++step) {
          const float t = -r + 0.7f * static_cast<float>(step);
          for (const glm::vec3& p : {glm::vec3(r, y, t), glm::vec3(-r, y, t), glm::vec3(t, y, r), glm::vec3(t, y, -r)}) {
            runtime::NeighborList list;
            runtime::nearest_probes_linear(pd.positions, 0, p, list);
            for (const glm::vec3& nrm : kAxes) {
              const glm::vec3 a = runtime::irradiance(runtime::blend_probes(pd, runtime::probe_weights(pd, list.items(), p, nrm)), nrm);
              const glm::vec3 b =
                  runtime::irradiance(runtime::blend_probes(pd, runtime::probe_weights(pd, list.items(), p, nrm, plain)), nrm);
              EXPECT_LE(glm::length(a - b), 1e-3f * glm::length(b) + 1e-6f) << k << ": " << p.x << "," << p.y << "," << p.z;
              lit += codec::luminance(b) > 0.1f * kPi ? 1 : 0;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(lit, 2500u) << "the points outside must be lit";
}

}  // namespace
}  // namespace overcast::render
