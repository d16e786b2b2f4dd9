// Whole bakes: determinism, buried probes, sealed boxes and occlusion, deringing over an open
// plane, file variants, cells.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "scene_builders.hpp"
#include "temp_dir.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

fs::path temp_dir(const std::string& name) {
  return overcast::test::fresh_temp_dir("bake_" + name);
}

/// `s` baked with `rays` rays and probe_rays_max `max_rays`.
baker::Result<baker::BakeOutput> bake_with_rays(const baker::Scene& scene, const baker::Sky& sky, baker::BakeSettings s,
                                                std::uint32_t rays, std::uint32_t max_rays) {
  s.rays = rays;
  s.probe_rays_max = max_rays;
  auto r = baker::bake(scene, sky, s);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r;
}

/// The adaptive-ray tests' three bakes, all with the same seed.
struct RayVariants {
  baker::Result<baker::BakeOutput> adaptive;  // 256 rays, refined where the lighting is uneven
  baker::Result<baker::BakeOutput> fixed;     // 256 rays everywhere
  baker::Result<baker::BakeOutput> truth;     // 16384 rays everywhere: the reference
  bool ok() const { return adaptive.ok() && fixed.ok() && truth.ok(); }
};

/// The room with a window beside open ground under the uniform sky 1, baked with `s` three ways.
RayVariants bake_window_room_ray_variants(const baker::BakeSettings& s) {
  baker::Scene scene;
  test::add_window_room(scene, glm::vec3(0.5f));
  test::add_ground(scene, 100.0f, glm::vec3(0.5f), -0.01f);
  const auto sky = baker::Sky::uniform(glm::vec3(1.0f));
  return {bake_with_rays(scene, sky, s, 256, 0), bake_with_rays(scene, sky, s, 256, 256),
          bake_with_rays(scene, sky, s, 16384, 16384)};
}

baker::Scene test_scene() { return test::room_ground_box(30.0f, 6.0f); }

std::vector<std::byte> container_bytes(const format::BakeData& d) {
  auto sections = format::bake_sections(d);
  EXPECT_TRUE(sections.ok()) << (sections.ok() ? "" : sections.error().message);
  if (!sections.ok()) return {};
  auto bytes = format::write_container(*sections);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::vector<std::byte>{};
}

/// A small grid over test_scene(): several cells, 2 bounces, `rays` probe and occlusion rays.
baker::BakeSettings test_settings(std::uint32_t rays) {
  baker::BakeSettings s;
  s.bounds = std::make_pair(glm::vec3(-1, 0.5f, -1), glm::vec3(7.5f, 2.5f, 5));
  s.rays = rays;
  s.bounces = 2;
  s.occlusion_rays = rays;
  s.cell = 3.0f;
  return s;
}

TEST(BakerBake, ByteIdenticalForAnyThreadCount) {
  const baker::Scene scene = test_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(2.0f);
  baker::BakeSettings s = test_settings(32);
  s.keep_authoring = true;
  std::vector<std::byte> reference;
  for (unsigned threads : {1u, 2u, 3u, 8u}) {
    s.threads = threads;
    auto r = baker::bake(scene, sky, s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_GT(r->report.vertices, 0u);
    EXPECT_GT(r->data.cells.size(), 1u);
    const auto bytes = container_bytes(r->data);
    ASSERT_FALSE(bytes.empty());
    if (reference.empty()) {
      reference = bytes;
    } else {
      EXPECT_TRUE(bytes == reference) << "threads = " << threads;
    }
  }
  s.seed = 2;
  auto other = baker::bake(scene, sky, s);
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(container_bytes(other->data) == reference) << "the seed must matter";
}

/// Counts rays per phase, from any thread.
class CountRays final : public baker::RayRecorder {
 public:
  std::mutex mutex;
  std::vector<std::pair<std::string, std::uint64_t>> phases;  // in begin_phase order
  void begin_phase(std::string_view name) override {
    std::lock_guard<std::mutex> lock(mutex);
    phases.emplace_back(std::string(name), 0);
  }
  void record(std::span<const baker::TracedRay> rays) override {
    std::lock_guard<std::mutex> lock(mutex);
    if (!phases.empty()) phases.back().second += rays.size();
  }
};

TEST(BakerBake, RayRecorderSeesEveryPhaseRayAndChangesNoByte) {
  const baker::Scene scene = test_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(2.0f);
  baker::BakeSettings s = test_settings(24);
  s.threads = 2;
  auto plain = baker::bake(scene, sky, s);
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  CountRays count;
  s.ray_recorder = &count;
  auto recorded = baker::bake(scene, sky, s);
  ASSERT_TRUE(recorded.ok()) << recorded.error().message;
  EXPECT_TRUE(container_bytes(recorded->data) == container_bytes(plain->data));
  ASSERT_EQ(count.phases.size(), recorded->report.phases.size());
  for (std::size_t i = 0; i < count.phases.size(); ++i) {
    EXPECT_EQ(count.phases[i].first, recorded->report.phases[i].name);
    EXPECT_EQ(count.phases[i].second, recorded->report.phases[i].rays_traced) << count.phases[i].first;
  }
  EXPECT_EQ(count.phases.front().first, "probes");
}

TEST(BakerBake, BuriedProbesAreMovedOrInvalidated) {
  baker::Scene scene;
  test::add_box(scene, {0, 0, 0}, {4, 4, 4}, glm::vec3(0.5f), true);
  baker::BakeSettings s;
  s.probes = {{2, 2, 2}, {2, 2, 3.9f}, {2, 2, 6}};
  s.rays = 64;
  s.occlusion_rays = 32;
  s.vertex_lighting = baker::VertexLighting::kNone;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->report.probes, 3u);
  EXPECT_EQ(r->report.invalid_probes, 1u);
  EXPECT_EQ(r->report.moved_probes, 1u);
  // One cell, so the stored order is the given order.
  ASSERT_EQ(r->data.probes.size(), 3u);
  EXPECT_EQ(r->data.probes[0].flags, 0u);
  EXPECT_EQ(r->data.probes[1].flags, format::kProbeValid | format::kProbeMoved);
  // Now outside the +Z face, a quarter spacing (0.25 m) past it.
  EXPECT_GT(r->data.probes[1].position[2], 4.2f);
  EXPECT_LT(r->data.probes[1].position[2], 4.3f);
  EXPECT_EQ(r->data.probes[2].flags, format::kProbeValid);
  // The invalid probe stores no light; the moved one sees the sky.
  const codec::Sh3Rgb dead = codec::decode_probe_sh(r->data.probe_sh[0]);
  EXPECT_NEAR(codec::sh3_irradiance(dead, {0, 1, 0}).y, 0.0f, 1e-3f);
  EXPECT_GT(codec::sh3_irradiance(codec::decode_probe_sh(r->data.probe_sh[1]), {0, 0, 1}).y, 1.0f);
}

TEST(BakerBake, ProbesUnderOrOnASingleSidedGroundAreMovedUp) {
  baker::Scene scene;
  test::add_ground(scene, 50.0f, glm::vec3(0.5f));
  baker::BakeSettings s;
  s.probes = {{0.3f, -0.2f, 0.1f}, {1.3f, 0.0f, 2.1f}, {0, -3, 0}, {0, 1, 0}};
  s.rays = 64;
  s.occlusion_rays = 16;
  s.vertex_lighting = baker::VertexLighting::kNone;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& p = r->data.probes;
  ASSERT_EQ(p.size(), 4u);
  for (int i : {0, 1}) {
    EXPECT_EQ(p[i].flags, format::kProbeValid | format::kProbeMoved) << "probe " << i;
    EXPECT_GT(p[i].position[1], 0.2f) << "probe " << i;  // a quarter spacing above the ground
    EXPECT_LT(p[i].position[1], 0.3f) << "probe " << i;
  }
  EXPECT_EQ(p[2].flags, 0u);  // 3 m under: too far to move
  EXPECT_EQ(p[3].flags, format::kProbeValid);
  EXPECT_EQ(r->report.invalid_probes, 1u);
  EXPECT_EQ(r->report.moved_probes, 2u);
}

TEST(BakerBake, SealedBoxOnPlaneIsDarkAndHidesItsInside) {
  baker::Scene scene;
  test::add_ground(scene, 100.0f, glm::vec3(0.0f));
  const glm::vec3 lo(0, 0.2f, 0), hi(4, 3, 4);
  test::add_sealed_room(scene, lo, hi, 0.2f, glm::vec3(0.8f));
  baker::BakeSettings s;
  s.probes = {{1, 1, 1}, {2, 1.5f, 2}, {3.5f, 2.5f, 3.5f}, {-1.5f, 1.5f, 2}, {2, 1.5f, 5.5f}, {2, 5, 2}};
  s.rays = 256;
  s.bounces = 3;
  s.occlusion_rays = 256;
  s.occlusion_max_distance = 10.0f;
  s.vertex_lighting = baker::VertexLighting::kNone;
  s.keep_authoring = true;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->report.invalid_probes, 0u);
  EXPECT_FLOAT_EQ(r->data.layout.occlusion_max_distance, 10.0f);
  const glm::vec3 centre = (lo + hi) * 0.5f;
  for (std::size_t i = 0; i < r->data.probes.size(); ++i) {
    const glm::vec3 p(r->data.probes[i].position[0], r->data.probes[i].position[1], r->data.probes[i].position[2]);
    const bool inside = glm::all(glm::greaterThan(p, lo)) && glm::all(glm::lessThan(p, hi));
    const codec::Sh3Rgb sh = codec::decode_probe_sh(r->data.probe_sh[i]);
    if (inside) {
      for (glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1)}) {
        EXPECT_NEAR(codec::sh3_irradiance(sh, n).y, 0.0f, 1e-3f) << "probe " << i;
      }
      for (int c = 0; c < codec::kSh3Count; ++c) EXPECT_EQ(r->data.authoring_sh[i].c[c], glm::vec3(0.0f));
      continue;
    }
    // Outside: the sky is seen, and the occlusion record says the box's inside is hidden.
    EXPECT_GT(codec::sh3_irradiance(sh, {0, 1, 0}).y, 1.0f) << "probe " << i;
    const codec::OcclusionFit fit = codec::decode_occlusion(r->data.occlusion[i], r->data.layout.occlusion_max_distance);
    for (glm::vec3 target : {centre, glm::vec3(1, 1, 1), glm::vec3(3, 2.5f, 3)}) {
      const glm::vec3 d = glm::normalize(target - p);
      const float dist = glm::length(target - p);
      const float depth = codec::occlusion_depth(fit, d, codec::occlusion_model_of(r->data.occlusion_record_version));
      EXPECT_LT(depth, dist) << "probe " << i << " sees the inside of the box";
      EXPECT_LT(codec::occlusion_visibility(depth, dist), 0.5f) << "probe " << i;
    }
  }
}

TEST(BakerBake, GltfGlbAndDracoGiveTheSameLighting) {
  const fs::path dir = temp_dir("variants");
  const baker::Scene original = test_scene();
  baker::BakeSettings s;
  s.probes = {{2, 1.5f, 2}, {3, 1, 3}, {-2, 1, 2}, {6.5f, 1.5f, 0.5f}};
  s.rays = 512;
  s.bounces = 2;
  s.occlusion_rays = 64;
  s.vertex_lighting = baker::VertexLighting::kNone;
  s.keep_authoring = true;
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  std::vector<baker::BakeOutput> outs;
  for (auto [name, opt] : {std::pair{"a.gltf", baker::SaveOptions{false, false, 14}}, std::pair{"a.glb", baker::SaveOptions{true, false, 14}},
                           std::pair{"a_draco.glb", baker::SaveOptions{true, true, 14}}}) {
    const std::string path = (dir / name).string();
    ASSERT_TRUE(baker::save_gltf(original, path, opt).ok());
    auto scene = baker::load_gltf(path);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    auto r = baker::bake(*scene, sky, s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    outs.push_back(std::move(*r));
  }
  // .gltf and .glb hold the same floats: the same records.
  ASSERT_EQ(outs[0].data.probe_sh.size(), outs[1].data.probe_sh.size());
  for (std::size_t i = 0; i < outs[0].data.probe_sh.size(); ++i) {
    EXPECT_EQ(outs[0].data.probe_sh[i].bytes, outs[1].data.probe_sh[i].bytes);
    EXPECT_EQ(outs[0].data.occlusion[i].bits, outs[1].data.occlusion[i].bits);
  }
  // Draco moves vertices by up to half a quantization step (mm): the same random paths see
  // almost the same scene, so the irradiance agrees to well under a percent of the sky's.
  for (std::size_t i = 0; i < outs[0].data.authoring_sh.size(); ++i) {
    for (glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0, -1, 0)}) {
      const float a = codec::sh3_irradiance(outs[0].data.authoring_sh[i], n).y;
      const float b = codec::sh3_irradiance(outs[2].data.authoring_sh[i], n).y;
      EXPECT_NEAR(a, b, 0.03f * static_cast<float>(kPi)) << "probe " << i;
    }
  }
  fs::remove_all(dir);
}

// Streaming cell coordinates are int32 in the file: a level that spans 2^30 cells of the chosen
// size on an axis is refused with a message naming the cell size, by bake() and estimate_bake()
// alike; four times larger cells make the same level fit (3e9 m / 4 m < 2^30).
TEST(BakerBake, LevelSpanningTooManyStreamingCellsIsRefused) {
  baker::Scene scene;
  test::add_ground(scene, 10.0f, glm::vec3(0.0f));
  baker::BakeSettings s;
  s.probes = {{0, 1, 0}, {3.0e9f, 1, 0}};
  s.rays = 16;
  s.occlusion_rays = 0;
  s.cell = 1.0f;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("2^30 streaming cells of 1.0"), std::string::npos) << r.error().message;
  auto e = baker::estimate_bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message, r.error().message);
  s.cell = 4.0f;
  auto fits = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(fits.ok()) << fits.error().message;
  EXPECT_EQ(fits->data.cells.size(), 2u);
}

TEST(BakerBake, VertexLuminanceUnderOpenSky) {
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));
  baker::BakeSettings s;
  s.probes = {{0, 1, 0}};
  s.rays = 1024;
  s.occlusion_rays = 0;
  s.keep_authoring = true;
  const float L = 1.5f;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(L)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->report.vertices, 4u);
  ASSERT_EQ(r->data.vertices.size(), 4u);
  ASSERT_EQ(r->data.authoring_vertex.size(), 8u);
  EXPECT_TRUE(r->data.occlusion.empty());
  for (std::size_t v = 0; v < 4; ++v) {
    // The dominant light of a uniform upper hemisphere points along the normal, so the hybrid
    // rule base + directional * max(0, n.l) must give the irradiance pi L.
    const float base = r->data.authoring_vertex[2 * v], dir = r->data.authoring_vertex[2 * v + 1];
    EXPECT_NEAR(base + dir, kPi * L, 0.02 * kPi * L) << "vertex " << v;
    EXPECT_GE(base, 0.0f);
    EXPECT_GE(dir, 0.0f);
    const codec::VertexLuminance dec = codec::decode_vertex_luminance(r->data.vertices[v]);
    EXPECT_NEAR(dec.base + dec.directional, base + dir, 0.02 * (base + dir));
  }
}

// Bake-time deringing keeps what is shaded non-negative, the irradiance, not the radiance: a
// probe above an open plane under a uniform sky L sees a hemisphere step (sky above, the plane's
// exit radiance a L below), whose radiance SH3 rings (1/2 + 3z/4 for a black plane: -1/4 straight
// down) while its irradiance is exact (lighting.md 7.1). Deringing the radiance would window
// band 1 to 2/3 and light a downward face with pi L / 6 over a black plane. The truth here is
// closed-form: the plane (1 km across, 1 m below) is lit by the sky alone, so a downward face
// gets E = pi a L and an upward one pi L.
TEST(BakerBake, OpenPlaneUnderUniformSkyShadesDownwardFacesByThePlane) {
  const float L = 1.5f;
  for (const float albedo : {0.0f, 0.1f}) {
    baker::Scene scene;
    test::add_ground(scene, 1000.0f, glm::vec3(albedo));
    baker::BakeSettings s;
    s.probes = {{0, 1, 0}, {3, 2, -1}};
    s.rays = 1024;
    s.bounces = 1;
    s.occlusion_rays = 0;
    s.vertex_lighting = baker::VertexLighting::kNone;
    s.keep_authoring = true;
    auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(L)), s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->data.authoring_sh.size(), 2u);
    const float up_truth = static_cast<float>(kPi) * L, down_truth = static_cast<float>(kPi) * albedo * L;
    for (std::size_t i = 0; i < 2; ++i) {
      const codec::Sh3Rgb& stored = r->data.authoring_sh[i];
      const codec::Sh3Rgb decoded = codec::decode_probe_sh(r->data.probe_sh[i]);
      // The stored radiance rings (the old radiance criterion would have windowed it) ...
      codec::Sh3 green;
      for (int c = 0; c < codec::kSh3Count; ++c) green.c[c] = stored.c[c].y;
      EXPECT_LT(codec::sh3_minimum(green), -0.1f * L) << "albedo " << albedo << " probe " << i;
      // ... so deringing left it alone: it is its own deringing, bit for bit.
      glm::vec2 h;
      const codec::Sh3Rgb again = codec::sh3_dering(stored, &h);
      EXPECT_EQ(h, glm::vec2(1.0f)) << "albedo " << albedo << " probe " << i;
      EXPECT_EQ(std::memcmp(&again, &stored, sizeof stored), 0);  // NOLINT(bugprone-suspicious-memory-comparison): the test asserts identical bytes
      // The stored SH shades both faces within 3% of the truth (a black plane: the downward face
      // within 3% of pi L of 0) ...
      const glm::vec3 down = codec::sh3_irradiance(stored, {0, -1, 0}), up = codec::sh3_irradiance(stored, {0, 1, 0});
      // ... and so does the shipped 24-byte record, to its quantization (a fraction of the
      // probe's irradiance scale, not of a dim face's).
      const glm::vec3 down_dec = codec::sh3_irradiance(decoded, {0, -1, 0}), up_dec = codec::sh3_irradiance(decoded, {0, 1, 0});
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(up[ch], up_truth, 0.03f * up_truth) << "albedo " << albedo << " probe " << i;
        EXPECT_NEAR(down[ch], down_truth, 0.03f * (albedo > 0.0f ? down_truth : up_truth)) << "albedo " << albedo << " probe " << i;
        EXPECT_NEAR(up_dec[ch], up_truth, 0.03f * up_truth) << "albedo " << albedo << " probe " << i;
        EXPECT_NEAR(down_dec[ch], down_truth, 0.03f * up_truth) << "albedo " << albedo << " probe " << i;
      }
    }
  }
}

/// The inside of a 6 x 3 x 6 m room (inward faces) with a 2 x 2 m skylight in the middle of its
/// ceiling, as one mesh whose faces are split into quads of at most `cell` m (0: one quad each).
baker::MeshInstance skylight_room(std::uint32_t id, float cell) {
  baker::MeshInstance m;
  m.gltf_node = m.gltf_mesh = id;
  m.albedo_factor = glm::vec3(0.5f);
  auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    test::append_split_quad(m, a, b, c, d, cell);
  };
  const float X = 6, Y = 3, Z = 6;
  quad({0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0});  // floor
  quad({0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z});  // walls
  quad({0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0});
  quad({0, 0, Z}, {0, Y, Z}, {X, Y, Z}, {X, 0, Z});
  quad({X, 0, 0}, {X, 0, Z}, {X, Y, Z}, {X, Y, 0});
  // Ceiling around the skylight x, z in [2, 4].
  auto ceiling = [&](float x0, float x1, float z0, float z1) { quad({x0, Y, z0}, {x1, Y, z0}, {x1, Y, z1}, {x0, Y, z1}); };
  ceiling(0, 2, 0, Z);
  ceiling(4, X, 0, Z);
  ceiling(2, 4, 0, 2);
  ceiling(2, 4, 4, Z);
  return m;
}

// Which lighting each mesh gets (lighting.md 10): a room of large faces lit through a skylight
// has its light in the middle of its floor, which the floor's four corner vertices cannot say, so
// the baker lights it with the probes; the same room split into 0.5 m quads keeps its vertices
// (nothing longer than a spacing to test), and so does a large open plane, whose corners say it
// all. Forcing either choice is honoured and traces nothing extra.
TEST(BakerBake, MeshLightingAutoSendsLargeFacesThatVerticesCannotShadeToProbes) {
  baker::Scene scene;
  scene.meshes.push_back(skylight_room(0, 0.0f));
  baker::MeshInstance split = skylight_room(1, 0.5f);
  for (auto& p : split.positions) p.x += 10.0f;  // a second room beside the first
  scene.meshes.push_back(split);
  test::add_ground(scene, 8.0f, glm::vec3(0.5f));
  for (auto& p : scene.meshes.back().positions) p += glm::vec3(30.0f, -0.01f, 0.0f);  // open, away from both
  baker::BakeSettings s;
  s.rays = 128;
  s.bounces = 2;
  s.occlusion_rays = 0;
  const auto sky = baker::Sky::uniform(glm::vec3(1.0f));
  auto r = baker::bake(scene, sky, s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& rep = r->report;
  ASSERT_EQ(rep.mesh_vertex_miss.size(), 3u);
  EXPECT_GT(rep.mesh_vertex_miss[0], baker::kMeshVertexMissShare);
  // No triangle longer than a spacing; what it has of wall crossings (none, or quads at its
  // edges) its vertices light well.
  EXPECT_LE(rep.mesh_vertex_miss[1], baker::kMeshVertexMissShare);
  EXPECT_GE(rep.mesh_vertex_miss[2], 0.0f);
  EXPECT_LE(rep.mesh_vertex_miss[2], baker::kMeshVertexMissShare);
  EXPECT_EQ(rep.meshes, 3u);
  EXPECT_EQ(rep.meshes_lit_by_probes, 1u);
  EXPECT_GT(rep.mesh_test_points, 0u);
  // The container holds the choice per mesh, in mesh-table order.
  ASSERT_EQ(r->data.mesh_lighting.size(), r->data.meshes.size());
  for (std::size_t i = 0; i < r->data.meshes.size(); ++i) {
    const auto want = r->data.meshes[i].gltf_node == 0 ? format::MeshLighting::kProbes : format::MeshLighting::kVertex;
    EXPECT_EQ(r->data.mesh_lighting[i], want) << "mesh node " << r->data.meshes[i].gltf_node;
  }
  for (const auto choice : {baker::MeshLightingChoice::kVertex, baker::MeshLightingChoice::kProbes}) {
    s.mesh_lighting = choice;
    auto f = baker::bake(scene, sky, s);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->report.mesh_test_points, 0u);
    EXPECT_LT(f->report.rays_traced, rep.rays_traced);
    const auto want = choice == baker::MeshLightingChoice::kVertex ? format::MeshLighting::kVertex : format::MeshLighting::kProbes;
    ASSERT_EQ(f->data.mesh_lighting.size(), 3u);
    for (const auto l : f->data.mesh_lighting) EXPECT_EQ(l, want);
  }
}

// Terrain running under a sealed house (the terrain is its floor, spec/lighting.md 10): its
// triangles span the walls, so its vertices interpolate light across them (the outside's into the
// house with 2 m quads, the inside's darkness onto the ground outside with 0.5 m quads whose
// vertices sit on the walls' inner faces). Auto sends the terrain to the probes at both sizes,
// and without the house it keeps its vertices.
TEST(BakerBake, MeshLightingAutoSendsTerrainRunningUnderWallsToProbes) {
  for (const int n : {12, 48, -12}) {
    baker::Scene scene;
    test::add_terrain(scene, std::abs(n), 24.0f);
    for (auto& p : scene.meshes.back().positions) p -= glm::vec3(12.0f, 0.0f, 12.0f);
    const glm::vec3 albedo(0.5f);
    if (n > 0) {
      test::add_box(scene, {-3.1f, -0.3f, -3.1f}, {3.1f, 3.0f, -3.0f}, albedo, true);
      test::add_box(scene, {-3.1f, -0.3f, 3.0f}, {3.1f, 3.0f, 3.1f}, albedo, true);
      test::add_box(scene, {-3.1f, -0.3f, -3.0f}, {-3.0f, 3.0f, 3.0f}, albedo, true);
      test::add_box(scene, {3.0f, -0.3f, -3.0f}, {3.1f, 3.0f, 3.0f}, albedo, true);
      test::add_box(scene, {-3.1f, 3.0f, -3.1f}, {3.1f, 3.1f, 3.1f}, albedo, true);
    }
    baker::BakeSettings s = test::quick_bake(64, 1, 0);
    auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const float miss = r->report.mesh_vertex_miss[0];  // the terrain (scene order)
    const bool house = n > 0;
    if (house) {
      EXPECT_GT(miss, baker::kMeshVertexMissShare) << n;
    } else {
      EXPECT_LE(miss, baker::kMeshVertexMissShare) << "no house";
    }
    for (std::size_t i = 0; i < r->data.meshes.size(); ++i) {
      if (r->data.meshes[i].gltf_node != 0) continue;  // the container's mesh-table order
      EXPECT_EQ(r->data.mesh_lighting[i], house ? format::MeshLighting::kProbes : format::MeshLighting::kVertex) << n;
    }
  }
}

// Adaptive probe rays: probes inside a room lit through a window get more rays, the open-sky
// probe does not, and the refined probes are closer to a 16384-ray reference than probes traced
// with the base count (the same seed).
TEST(BakerBake, AdaptiveProbeRaysGoWhereTheLightingIsUneven) {
  baker::BakeSettings s;
  s.probes = {{1, 1.5f, 2}, {2, 1, 1}, {3, 2, 3}, {1, 2.5f, 1}, {40, 2, 40}};
  s.rays = 128;
  s.bounces = 2;
  s.occlusion_rays = 0;
  s.vertex_lighting = baker::VertexLighting::kNone;
  s.keep_authoring = true;
  // At 256 rays the open-sky probe's naive error (1.29 / 16 facing up) is under the default 0.1.
  const RayVariants bakes = bake_window_room_ray_variants(s);
  ASSERT_TRUE(bakes.ok());
  const auto &adaptive = bakes.adaptive, &fixed = bakes.fixed, &truth = bakes.truth;
  EXPECT_EQ(fixed->report.refined_probes, 0u);
  EXPECT_EQ(adaptive->report.refined_probes, 4u) << "the four probes in the room, not the open one";
  double err_adaptive = 0.0, err_fixed = 0.0;
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (std::size_t i = 0; i < 4; ++i) {  // the stored order is by cell: find each probe by position
    auto find = [&](const format::BakeData& d) {
      for (std::size_t k = 0; k < d.probes.size(); ++k)
        if (glm::length(glm::vec3(d.probes[k].position[0], d.probes[k].position[1], d.probes[k].position[2]) - s.probes[i]) < 1e-4f)
          return k;
      return d.probes.size();
    };
    const std::size_t a = find(adaptive->data), f = find(fixed->data), t = find(truth->data);
    ASSERT_LT(a, adaptive->data.probes.size());
    for (const glm::vec3& n : axes) {
      const float e = codec::sh3_irradiance(truth->data.authoring_sh[t], n).y;
      err_adaptive += std::abs(codec::sh3_irradiance(adaptive->data.authoring_sh[a], n).y - e);
      err_fixed += std::abs(codec::sh3_irradiance(fixed->data.authoring_sh[f], n).y - e);
    }
  }
  EXPECT_LT(err_adaptive, 0.8 * err_fixed) << "adaptive " << err_adaptive << " fixed " << err_fixed;
}

TEST(BakerBake, SceneBuiltWithoutNormalsGetsFaceNormals) {
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));
  scene.meshes[0].normals.clear();
  scene.meshes[0].uvs.resize(1);  // inconsistent uvs are ignored, not read past
  scene.meshes[0].albedo_texture = 0;
  scene.textures.resize(1);
  baker::BakeSettings s = test::quick_bake(256, 3);
  s.probes = {{0, 1, 0}};
  s.keep_authoring = true;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->data.authoring_vertex.size(), 8u);
  // Facing up (from the winding): the whole sky, irradiance pi.
  EXPECT_NEAR(r->data.authoring_vertex[0] + r->data.authoring_vertex[1], kPi, 0.03 * kPi);
}

TEST(BakerBake, StreamingCellsAreContiguousRanges) {
  const baker::Scene scene = test_scene();
  baker::BakeSettings s;
  s.spacing = 1.0f;
  s.bounds = std::make_pair(glm::vec3(-3, -1, -3), glm::vec3(9, 3, 6));
  s.rays = 8;
  s.bounces = 0;
  s.occlusion_rays = 8;
  s.cell = 2.0f;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const format::BakeData& d = r->data;
  ASSERT_EQ(d.cells.size(), d.streaming.cell_count);
  EXPECT_EQ(d.layout.kind, static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid));
  EXPECT_EQ(std::uint64_t{d.layout.dims[0]} * d.layout.dims[1] * d.layout.dims[2], d.probes.size());
  std::uint32_t next_probe = 0, next_mesh = 0;
  std::uint64_t next_vertex = 0;
  const glm::vec3 origin(d.streaming.origin[0], d.streaming.origin[1], d.streaming.origin[2]);
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    const format::StreamingCell& cell = d.cells[c];
    EXPECT_EQ(cell.first_probe, next_probe);
    EXPECT_EQ(cell.first_mesh, next_mesh);
    EXPECT_EQ(cell.first_vertex, next_vertex);
    next_probe += cell.probe_count;
    next_mesh += cell.mesh_count;
    next_vertex += cell.vertex_count;
    for (std::uint32_t i = cell.first_probe; i < cell.first_probe + cell.probe_count; ++i) {
      const glm::vec3 p(d.probes[i].position[0], d.probes[i].position[1], d.probes[i].position[2]);
      const glm::ivec3 coord(glm::floor((p - origin) / d.streaming.cell_size));
      EXPECT_EQ(coord, glm::ivec3(cell.coord[0], cell.coord[1], cell.coord[2]));
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(p[a], cell.bounds_min[a]);
        EXPECT_LE(p[a], cell.bounds_max[a]);
      }
    }
    std::uint64_t verts = 0;
    for (std::uint32_t m = cell.first_mesh; m < cell.first_mesh + cell.mesh_count; ++m) {
      EXPECT_EQ(d.meshes[m].cell, c);
      EXPECT_EQ(d.meshes[m].first_vertex, cell.first_vertex + verts);
      verts += d.meshes[m].vertex_count;
    }
    EXPECT_EQ(verts, cell.vertex_count);
  }
  EXPECT_EQ(next_probe, d.probes.size());
  EXPECT_EQ(next_mesh, d.meshes.size());
  EXPECT_EQ(next_mesh, scene.meshes.size());
  EXPECT_EQ(next_vertex, d.vertices.size());
  EXPECT_EQ(d.vertices.size(), scene.vertex_count());
  // Rays per phase add up to the total.
  std::uint64_t rays = 0;
  for (const auto& ph : r->report.phases) rays += ph.rays_traced;
  EXPECT_EQ(rays, r->report.rays_traced);
  ASSERT_EQ(r->report.phases.size(), 4u);
  EXPECT_EQ(r->report.phases[3].name, "mesh tests");
}

TEST(BakerBake, WritesAValidContainerWithMetadata) {
  const fs::path dir = temp_dir("write");
  baker::Scene scene = test_scene();
  ASSERT_TRUE(baker::save_gltf(scene, (dir / "s.glb").string(), {true, false, 14}).ok());
  auto loaded = baker::load_gltf((dir / "s.glb").string());
  ASSERT_TRUE(loaded.ok());
  baker::BakeSettings s;
  s.spacing = 2.0f;
  s.bounds = std::make_pair(glm::vec3(-2, 0, -2), glm::vec3(8, 3, 6));
  s.rays = 16;
  s.occlusion_rays = 16;
  s.keep_authoring = true;
  auto r = baker::bake(*loaded, baker::Sky::cie_overcast(1.0f), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const std::string out = (dir / "s.ovc").string();
  auto w = baker::write_bake(out, *r);
  ASSERT_TRUE(w.ok()) << w.error().message;
  const format::ValidationReport report = format::validate_file(out);
  EXPECT_TRUE(report.valid) << (report.diagnostics.empty() ? "" : report.diagnostics[0].message);
  auto c = format::Container::open(out);
  ASSERT_TRUE(c.ok()) << c.error().message;
  auto back = format::read_bake(*c);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->probes.size(), r->data.probes.size());
  EXPECT_EQ(back->authoring_sh.size(), r->data.probes.size());
  EXPECT_NE(back->metadata_json.find("\"xxh3\""), std::string::npos);
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(loaded->source_hash));
  EXPECT_NE(back->metadata_json.find(hash), std::string::npos);
  EXPECT_NE(back->metadata_json.find("\"rays\": 16"), std::string::npos) << back->metadata_json;
  fs::remove_all(dir);
}

TEST(BakerBake, SettingsOutOfRangeAreRefused) {
  const baker::Scene scene = test_scene();
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  auto refuse = [&](const baker::BakeSettings& s, const char* what) {
    auto r = baker::bake(scene, sky, s);
    EXPECT_FALSE(r.ok()) << what;
    if (!r.ok()) {
      EXPECT_NE(r.error().message.find("bake settings"), std::string::npos) << r.error().message;
    }
  };
  // Each case: the default settings with one value out of range.
  const std::pair<const char*, std::function<void(baker::BakeSettings&)>> cases[] = {
      {"spacing 0", [](baker::BakeSettings& s) { s.spacing = 0; }},
      {"rays 0", [](baker::BakeSettings& s) { s.rays = 0; }},
      {"3 occlusion rays", [](baker::BakeSettings& s) { s.occlusion_rays = 3; }},
      {"a grid of billions", [](baker::BakeSettings& s) { s.spacing = 0.001f; }},
      {"NaN probe",
       [](baker::BakeSettings& s) {
         s.probes = {{0, std::nanf(""), 0}};
       }},
      {"inverted bounds",
       [](baker::BakeSettings& s) { s.bounds = std::make_pair(glm::vec3(1), glm::vec3(0)); }},
  };
  for (const auto& [what, edit] : cases) {
    baker::BakeSettings s;
    edit(s);
    refuse(s, what);
  }
  auto empty = baker::bake(baker::Scene{}, sky, {});
  EXPECT_FALSE(empty.ok());
}

TEST(BakerBake, ProbeFilesJsonAndCsv) {
  const fs::path dir = temp_dir("probes");
  std::ofstream(dir / "a.json") << "[[1, 2, 3], [4, 5, 6]]";
  std::ofstream(dir / "b.json") << R"({"probes": [{"position": [1, 2, 3]}, [7, 8, 9]]})";
  std::ofstream(dir / "c.csv") << "x,y,z\n1,2,3\n# comment\n\n4, 5, 6\r\n";
  for (const char* f : {"a.json", "b.json", "c.csv"}) {
    auto r = baker::load_probe_positions((dir / f).string());
    ASSERT_TRUE(r.ok()) << f << ": " << r.error().message;
    ASSERT_EQ(r->size(), 2u);
    EXPECT_EQ((*r)[0], glm::vec3(1, 2, 3));
  }
  std::ofstream(dir / "bad.json") << "[[1, 2]]";
  std::ofstream(dir / "bad.csv") << "1,2,3\n1,2,x\n";
  std::ofstream(dir / "empty.csv") << "x,y,z\n";
  std::ofstream(dir / "p.txt") << "1,2,3\n";
  std::ofstream(dir / "deep.json") << std::string(100000, '[') + std::string(100000, ']');
  auto deep = baker::load_probe_positions((dir / "deep.json").string());
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.error().message.find("nests deeper than"), std::string::npos) << deep.error().message;
  for (const char* f : {"bad.json", "bad.csv", "empty.csv", "p.txt", "absent.json", "deep.json"}) {
    auto r = baker::load_probe_positions((dir / f).string());
    ASSERT_FALSE(r.ok()) << f;
    EXPECT_NE(r.error().message.find(f), std::string::npos) << r.error().message;
  }
  fs::remove_all(dir);
}

}  // namespace

// Adaptive rays for vertices too (lighting.md 7.4): inside a room lit through a window the vertex
// irradiance is noisy at 256 rays, so those vertices trace more batches and land nearer a 16384-ray
// bake; vertices under the open sky (the ground's far corners) do not.
TEST(BakerBake, AdaptiveVertexRaysGoWhereTheLightingIsUneven) {
  baker::BakeSettings s;
  s.probes = {{1, 1.5f, 2}};
  s.bounces = 2;
  s.occlusion_rays = 0;
  s.keep_authoring = true;
  s.mesh_lighting = baker::MeshLightingChoice::kVertex;
  const RayVariants bakes = bake_window_room_ray_variants(s);
  ASSERT_TRUE(bakes.ok());
  const auto &adaptive = bakes.adaptive, &fixed = bakes.fixed, &truth = bakes.truth;
  EXPECT_EQ(fixed->report.refined_vertices, 0u);
  const std::size_t n = truth->data.vertices.size();
  ASSERT_EQ(adaptive->data.vertices.size(), n);
  // The ground is the last mesh added; its 4 vertices see the open sky.
  EXPECT_GT(adaptive->report.refined_vertices, n / 4) << "of " << n;
  EXPECT_LE(adaptive->report.refined_vertices, n - 4);
  double err_adaptive = 0.0, err_fixed = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    auto e = [&](const format::BakeData& d) { return d.authoring_vertex[2 * v] + d.authoring_vertex[2 * v + 1]; };
    err_adaptive += std::abs(e(adaptive->data) - e(truth->data));
    err_fixed += std::abs(e(fixed->data) - e(truth->data));
  }
  EXPECT_LT(err_adaptive, 0.8 * err_fixed) << "adaptive " << err_adaptive << " fixed " << err_fixed;
}
