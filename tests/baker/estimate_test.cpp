// estimate_bake() against brute-force counts and against what bake() then does: probes, vertices,
// triangles, mesh test points, the ray bound, the output file size, the assembled data's bytes;
// the calibration hook (called once before tracing, cancels, does not change the output); the
// unit-scale warnings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;

baker::Scene room_scene() { return test::room_ground_box(8.0f, 5.0f); }

using test::add_terrain;

baker::BakeSettings quick() { return test::quick_bake(16, 1, 16); }

template <class T>
std::uint64_t capacity_bytes(const std::vector<T>& v) {
  return static_cast<std::uint64_t>(v.capacity()) * sizeof(T);
}

/// Brute force: every grid position of bake()'s rule, counted one by one.
std::uint64_t count_grid(const baker::Scene& scene, const baker::BakeSettings& s) {
  glm::vec3 lo, hi;
  if (s.bounds) {
    lo = s.bounds->first;
    hi = s.bounds->second;
  } else {
    scene.bounds(lo, hi);
    lo -= glm::vec3(s.spacing);
    hi += glm::vec3(s.spacing);
  }
  std::uint64_t n = 0;
  for (int z = 0; lo.z + static_cast<float>(z) * s.spacing <= hi.z + 1e-4f * s.spacing; ++z) {
    for (int y = 0; lo.y + static_cast<float>(y) * s.spacing <= hi.y + 1e-4f * s.spacing; ++y) {
      for (int x = 0; lo.x + static_cast<float>(x) * s.spacing <= hi.x + 1e-4f * s.spacing; ++x) ++n;
    }
  }
  return n;
}

/// Brute force: triangles with an edge longer than the spacing and a positive area, at most
/// kMeshTestTriangles per mesh.
/// The test points of the largest triangles (exact), and the most wall-crossing points there can
/// be (one per triangle of non-zero area, at most kMeshTestTriangles a mesh).
std::uint64_t count_test_points(const baker::Scene& scene, float spacing, bool with_crossings) {
  std::uint64_t total = 0;
  for (const baker::MeshInstance& m : scene.meshes) {
    std::uint64_t n = 0, crossings = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]], c = m.positions[m.indices[3 * t + 2]];
      const float edge = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
      if (edge > spacing && glm::length(glm::cross(b - a, c - a)) > 0.0f) ++n;
      if (glm::length(glm::cross(b - a, c - a)) > 0.0f) ++crossings;
    }
    total += std::min<std::uint64_t>(n, baker::kMeshTestTriangles);
    if (with_crossings) total += std::min<std::uint64_t>(crossings, baker::kMeshTestTriangles);
  }
  return total;
}

TEST(BakerEstimate, CountsMatchBruteForceAndTheBake) {
  const baker::Scene scene = room_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  for (float spacing : {0.7f, 1.0f, 2.5f}) {
    baker::BakeSettings s = quick();
    s.spacing = spacing;
    auto e = baker::estimate_bake(scene, sky, s);
    ASSERT_TRUE(e) << e.error().message;
    EXPECT_EQ(e->probes, count_grid(scene, s)) << spacing;
    std::uint64_t vertices = 0, triangles = 0;
    for (const auto& m : scene.meshes) {
      vertices += m.positions.size();
      triangles += m.indices.size() / 3;
    }
    EXPECT_EQ(e->vertices, vertices);
    EXPECT_EQ(e->triangles, triangles);
    EXPECT_EQ(e->meshes, scene.meshes.size());
    EXPECT_EQ(e->mesh_test_points, count_test_points(scene, spacing, true)) << spacing;
    EXPECT_EQ(e->threads, 2u);

    auto out = baker::bake(scene, sky, s);
    ASSERT_TRUE(out) << out.error().message;
    EXPECT_EQ(out->report.probes, e->probes);
    EXPECT_EQ(out->report.vertices, e->vertices);
    EXPECT_LE(out->report.mesh_test_points, e->mesh_test_points);  // crossings are found by tracing
    EXPECT_GE(out->report.mesh_test_points, count_test_points(scene, spacing, false));
    EXPECT_LE(out->report.rays_traced, e->rays_max);
  }
  // A sealed room lit only by an emissive panel: every path runs its full length, and each of
  // its vertices casts a light sample's shadow ray too (spec/lighting.md 12.2).
  {
    baker::Scene lit;
    test::add_sealed_room(lit, {0, 0, 0}, {3, 2.5f, 3}, 0.2f, glm::vec3(0.8f));
    test::add_quad(lit, {1, 2.49f, 1}, {2, 2.49f, 1}, {2, 2.49f, 2}, {1, 2.49f, 2}, glm::vec3(0.5f));
    lit.meshes.back().emissive_factor = glm::vec3(3.0f);
    baker::BakeSettings ls = quick();
    auto le = baker::estimate_bake(lit, sky, ls);
    ASSERT_TRUE(le) << le.error().message;
    auto lo = baker::bake(lit, sky, ls);
    ASSERT_TRUE(lo) << lo.error().message;
    EXPECT_EQ(lo->report.emissive_meshes, 1u);
    EXPECT_LE(lo->report.rays_traced, le->rays_max);
  }
  // Explicit probes and --bounds grids too.
  baker::BakeSettings s = quick();
  s.probes = {{1, 1, 1}, {2, 1, 2}, {30, 1, 30}};
  auto explicit_probes = baker::estimate_bake(scene, sky, s);
  ASSERT_TRUE(explicit_probes);
  EXPECT_EQ(explicit_probes->probes, 3u);
  s.probes.clear();
  s.bounds = std::make_pair(glm::vec3(-1, 0, -1), glm::vec3(3.2f, 2, 5));
  auto bounded = baker::estimate_bake(scene, sky, s);
  ASSERT_TRUE(bounded);
  EXPECT_EQ(bounded->probes, count_grid(scene, s));
  EXPECT_EQ(bounded->probes, 5u * 3u * 7u);
  // vertex_lighting none: no lit vertices, no mesh tests.
  s.vertex_lighting = baker::VertexLighting::kNone;
  auto unlit = baker::estimate_bake(scene, sky, s);
  ASSERT_TRUE(unlit);
  EXPECT_EQ(unlit->vertices, 0u);
  EXPECT_EQ(unlit->mesh_test_points, 0u);
}

TEST(BakerEstimate, RefusesWhatBakeRefusesWithTheSameMessage) {
  const baker::Scene scene = room_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  baker::BakeSettings s = quick();
  s.spacing = 0.001f;  // a grid over max_probes
  auto e = baker::estimate_bake(scene, sky, s);
  auto b = baker::bake(scene, sky, s);
  ASSERT_FALSE(e);
  ASSERT_FALSE(b);
  EXPECT_EQ(e.error().message, b.error().message);
  EXPECT_NE(e.error().message.find("more than 4194304"), std::string::npos) << e.error().message;
  s = quick();
  s.rays = 0;
  ASSERT_FALSE(baker::estimate_bake(scene, sky, s));
  EXPECT_FALSE(baker::estimate_bake(baker::Scene{}, sky, quick()));
}

TEST(BakerEstimate, OutputBytesAreTheFileSize) {
  // Probes above an open ground and the room: those over the ground never move, so the file is
  // exactly the estimate; the room's moved probes can only add cells.
  baker::Scene open_ground;
  test::add_ground(open_ground, 8.0f, glm::vec3(0.3f));
  const baker::Scene room = room_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  const fs::path dir = fs::temp_directory_path() / ("overcast_estimate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Small cells: the streaming section spans several 4096-byte pages, so its size shows whether
  // the cells were counted right.
  int exact = 0;
  for (const baker::Scene* scene_ptr : std::initializer_list<const baker::Scene*>{&open_ground, &room}) {
  const baker::Scene& scene = *scene_ptr;
  for (float cell : {1.0f, 3.0f, 16.0f}) {
    for (bool authoring : {false, true}) {
      baker::BakeSettings s = quick();
      s.spacing = 0.8f;
      if (scene_ptr == &open_ground) s.bounds = std::make_pair(glm::vec3(-7.5f, 0.4f, -7.5f), glm::vec3(7.5f, 3.2f, 7.5f));
      s.cell = cell;
      s.keep_authoring = authoring;
      auto e = baker::estimate_bake(scene, sky, s);
      ASSERT_TRUE(e);
      auto out = baker::bake(scene, sky, s);
      ASSERT_TRUE(out);
      const std::string path = (dir / "b.ovc").string();
      ASSERT_TRUE(baker::write_bake(path, *out));
      const std::uint64_t size = fs::file_size(path);
      if (out->report.moved_probes == 0 && !authoring) {
        EXPECT_EQ(e->output_bytes, size) << "cell " << cell;
        ++exact;
      }
      EXPECT_GE(e->output_bytes, size) << "cell " << cell << (authoring ? " authoring" : "");
      // The assembled data: every array's bytes (capacity), counted one by one.
      const format::BakeData& d = out->data;
      const std::uint64_t data = d.metadata_json.size() + capacity_bytes(d.probes) + capacity_bytes(d.probe_sh) +
                                 capacity_bytes(d.occlusion) + capacity_bytes(d.meshes) + capacity_bytes(d.vertices) +
                                 capacity_bytes(d.cells) + capacity_bytes(d.authoring_sh) +
                                 capacity_bytes(d.authoring_occlusion) + capacity_bytes(d.authoring_vertex) +
                                 capacity_bytes(d.mesh_lighting);
      EXPECT_GE(e->memory.data, data) << "cell " << cell;
      EXPECT_LE(e->memory.data, data + 4096 + 72 * out->report.moved_probes) << "cell " << cell;
    }
  }
  }
  EXPECT_GT(exact, 0) << "no bake without moved probes: the exact size was never compared";
  fs::remove_all(dir);
}

TEST(BakerEstimate, PeakIsTheLargestStagePlusTheFixedPart) {
  baker::Scene scene = room_scene();
  add_terrain(scene, 100, 10.0f);
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  baker::BakeSettings s = quick();
  auto e = baker::estimate_bake(scene, sky, s);
  ASSERT_TRUE(e);
  const baker::MemoryEstimate& m = e->memory;
  const std::uint64_t loading = m.scene + m.loading;
  const std::uint64_t tracing = m.scene + m.tracer + m.bake + m.data + m.workers;
  const std::uint64_t writing = m.scene + m.data + m.writing;
  EXPECT_EQ(m.peak, m.fixed + std::max({loading, tracing, writing}));
  // The BVH term is what the documented factor says, per triangle.
  EXPECT_GE(m.tracer, e->triangles * baker::kEstimateBvhBytesPerTriangle);
  // The scene's arrays, counted one by one.
  std::uint64_t scene_bytes = 0;
  for (const auto& mesh : scene.meshes) {
    scene_bytes += capacity_bytes(mesh.positions) + capacity_bytes(mesh.normals) + capacity_bytes(mesh.uvs) +
                   capacity_bytes(mesh.indices);
  }
  EXPECT_GE(m.scene, scene_bytes);
  // More probes, more memory: the per-probe arrays are counted.
  s.spacing = 0.5f;
  auto dense = baker::estimate_bake(scene, sky, s);
  ASSERT_TRUE(dense);
  EXPECT_GT(dense->memory.bake, m.bake + (dense->probes - e->probes) * sizeof(codec::Sh3Rgb));
}

TEST(BakerEstimate, ContainerFileSizeIsWhatTheWriterWrites) {
  std::vector<std::vector<std::byte>> payloads = {std::vector<std::byte>(10), std::vector<std::byte>(4096),
                                                  std::vector<std::byte>(5000), {}};
  std::vector<format::SectionInput> sections;
  std::vector<std::uint64_t> sizes;
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    format::SectionInput in;
    in.type = 0x1000u + static_cast<std::uint32_t>(i);
    in.data = payloads[i];
    sections.push_back(in);
    sizes.push_back(payloads[i].size());
  }
  auto bytes = format::write_container(sections);
  ASSERT_TRUE(bytes);
  EXPECT_EQ(format::container_file_size(sizes), bytes->size());
  EXPECT_GE(format::zstd_stored_bound(100000), 100000u);
  EXPECT_GT(format::zstd_section_memory(1u << 20, 19), format::zstd_stored_bound(1u << 20));
}

TEST(BakerEstimate, CalibrationRunsOnceBeforeTracingAndChangesNothing) {
  const baker::Scene scene = room_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  const baker::BakeSettings s = quick();
  auto plain = baker::bake(scene, sky, s);
  ASSERT_TRUE(plain);
  int calls = 0, progress_before = 0, progress_calls = 0;
  baker::BakeEstimate seen;
  auto calibrated = baker::bake(
      scene, sky, s, [&](std::string_view, double, std::uint64_t, double) { ++progress_calls; },
      [&](const baker::BakeEstimate& e) {
        ++calls;
        progress_before = progress_calls;
        seen = e;
        return true;
      });
  ASSERT_TRUE(calibrated);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(progress_before, 0);  // before any phase
  EXPECT_GT(seen.seconds, 0.0);
  EXPECT_GT(seen.calibration_seconds, 0.0);
  EXPECT_GE(seen.seconds, seen.calibration_seconds);
  EXPECT_GT(seen.calibration_items, 0u);
  EXPECT_LT(seen.calibration_items, seen.probes + seen.vertices + seen.mesh_test_points);
  EXPECT_GT(seen.rays_expected, 0u);
  EXPECT_LE(seen.rays_expected, seen.rays_max);
  EXPECT_EQ(seen.probes, plain->report.probes);
  // The traced sample is thrown away: the bake is the same, byte for byte.
  auto a = format::bake_sections(plain->data), b = format::bake_sections(calibrated->data);
  ASSERT_TRUE(a && b);
  auto fa = format::write_container(*a), fb = format::write_container(*b);
  ASSERT_TRUE(fa && fb);
  EXPECT_TRUE(*fa == *fb);
  // Returning false cancels before the first phase.
  progress_calls = 0;
  auto cancelled = baker::bake(
      scene, sky, s, [&](std::string_view, double, std::uint64_t, double) { ++progress_calls; },
      [](const baker::BakeEstimate&) { return false; });
  ASSERT_FALSE(cancelled);
  EXPECT_NE(cancelled.error().message.find("cancelled"), std::string::npos);
  EXPECT_EQ(progress_calls, 0);
}

TEST(BakerEstimate, ScaleWarnings) {
  auto warnings = [](const baker::Scene& scene, float spacing) {
    baker::BakeSettings s = quick();
    s.spacing = spacing;
    return baker::scale_warnings(scene, s);
  };
  EXPECT_TRUE(warnings(room_scene(), 1.0f).empty());  // a 16 m scene at 1 m
  // A 0.7 m model in centimetres: 70 units, 390k probes at the default spacing.
  baker::Scene cm;
  test::add_box(cm, {0, 0, 0}, {70, 70, 70}, glm::vec3(0.5f), true);
  const auto large = warnings(cm, 1.0f);
  ASSERT_EQ(large.size(), 1u);
  EXPECT_NE(large[0].find("centimetres"), std::string::npos) << large[0];
  EXPECT_NE(large[0].find("--spacing"), std::string::npos) << large[0];
  EXPECT_TRUE(warnings(cm, 100.0f / 70.0f * 10.0f).empty());  // the same at 14 units per probe
  // A level 3 km across, whatever the spacing.
  baker::Scene huge;
  test::add_ground(huge, 1500.0f, glm::vec3(0.5f));
  EXPECT_EQ(warnings(huge, 200.0f).size(), 1u);
  // A prop smaller than two spacings.
  baker::Scene tiny;
  test::add_box(tiny, {0, 0, 0}, {0.3f, 0.3f, 0.3f}, glm::vec3(0.5f), true);
  const auto small = warnings(tiny, 1.0f);
  ASSERT_EQ(small.size(), 1u);
  EXPECT_NE(small[0].find("smaller --spacing"), std::string::npos) << small[0];
  EXPECT_TRUE(warnings(tiny, 0.1f).empty());
  // A 4 m room in centimetres: a grid far over max_probes, still warned about.
  baker::Scene room_cm = room_scene();
  for (auto& m : room_cm.meshes)
    for (auto& p : m.positions) p *= 100.0f;
  const auto over = warnings(room_cm, 1.0f);
  ASSERT_EQ(over.size(), 1u);
  EXPECT_NE(over[0].find("centimetres"), std::string::npos) << over[0];
}

}  // namespace
