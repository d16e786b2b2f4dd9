// The bounce cache (spec/lighting.md 12.5): primary rays whose first hit lands in one of its
// cells take the irradiance its points gathered there instead of following a path of their own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
constexpr double kPi = 3.14159265358979323846;

// A closed box whose walls emit 1 and reflect albedo a has, with B bounces, the radiance
// L = (1 - a^(B+1)) / (1 - a) everywhere inside: the probe's band-0 coefficient is 2 sqrt(pi) L.
// The cache's points gather with B - 1 bounces, the ray that reads it adds the first: the same L.
TEST(BounceCache, GlowingBoxKeepsItsClosedForm) {
  for (const float a : {0.5f, 0.8f}) {
    const baker::Scene scene = test::glowing_box(a);
    auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kLights);
    ASSERT_TRUE(tracer.ok());
    const glm::vec3 p(0.2f, 0.7f, -0.3f);
    const std::uint32_t rays = 4096, bounces = baker::kDefaultBounces;
    const baker::ProbeTrace paths = tracer->trace_probe(p, rays, bounces, 5);
    baker::BounceCacheSettings cs;
    cs.cell = 0.5f;
    cs.paths = 256;
    cs.bounces = bounces;
    const baker::BounceCachePlan plan = tracer->plan_bounce_cache(cs);
    // 24 m^2 of walls in 0.5 m cells: 16 cells a face. The faces lie on cell borders: each is
    // keyed on its inner side, so no cell holds part of one face and no ray misses its entry.
    EXPECT_EQ(plan.entries, 96u);
    const baker::ProbeTrace first = tracer->trace_probe(p, rays, bounces, 5);
    const baker::ProbeTrace again = tracer->trace_probe(p, rays, bounces, 6);
    const double want = 2.0 * std::sqrt(kPi) * (1.0 - std::pow(static_cast<double>(a), bounces + 1.0)) / (1.0 - a);
    for (const baker::ProbeTrace* t : {&paths, &first, &again}) {
      EXPECT_NEAR(t->radiance.c[0].x, want, 0.01 * want) << "albedo " << a;
      // The box is uniform: no direction may differ (band 1 is zero in the closed form).
      for (int k = 1; k < 4; ++k) EXPECT_NEAR(t->radiance.c[static_cast<std::size_t>(k)].x, 0.0, 0.01 * want);
    }
    // Once its entries are gathered, a ray that reads the cache costs its primary, one visibility
    // ray and its emitter sample: 3 rays, where a path of its own costs 10 to 15.
    const double per_ray_paths = static_cast<double>(paths.rays) / rays;
    const double per_ray_cached = static_cast<double>(again.rays) / rays;
    std::printf("glowing box, albedo %.1f: closed form %.4f, paths %.4f (%.1f rays a primary ray), cache %.4f then %.4f "
                "(%.1f)\n",
                a, want, paths.radiance.c[0].x, per_ray_paths, first.radiance.c[0].x, again.radiance.c[0].x, per_ray_cached);
    EXPECT_LE(per_ray_cached, 3.0 + 1e-9);
    EXPECT_GE(per_ray_paths, 9.0);
  }
}

// A sealed room of 5 cm walls standing on a floor that runs on outside under them, under an
// open sky: cache cells straddle the walls (the walls lie inside 0.25 m cells), so an entry
// whose points were averaged over both sides would light the inside. Truth: black, exactly.
TEST(BounceCache, NoLightThroughAThinWallFromCellsThatStraddleIt) {
  baker::Scene scene;
  baker::MeshInstance floor;
  test::append_split_box(floor, {-3.0f, -0.2f, -3.0f}, {3.0f, 0.0f, 3.0f}, 0.5f);
  floor.albedo_factor = glm::vec3(0.5f);
  scene.meshes.push_back(std::move(floor));
  baker::MeshInstance walls;
  const float in = 1.02f, t = 0.05f, h = 2.0f;  // interior |x|, |z| < 1.02, walls 1.02..1.07
  test::append_split_box(walls, {-in - t, 0.0f, -in - t}, {-in, h, in + t}, 0.5f);
  test::append_split_box(walls, {in, 0.0f, -in - t}, {in + t, h, in + t}, 0.5f);
  test::append_split_box(walls, {-in, 0.0f, -in - t}, {in, h, -in}, 0.5f);
  test::append_split_box(walls, {-in, 0.0f, in}, {in, h, in + t}, 0.5f);
  test::append_split_box(walls, {-in - t, h, -in - t}, {in + t, h + t, in + t}, 0.5f);
  walls.albedo_factor = glm::vec3(0.5f);
  scene.meshes.push_back(std::move(walls));

  baker::BakeSettings s = test::quick_bake(128, baker::kDefaultBounces);
  s.spacing = 0.5f;  // cells of 0.25 m
  s.keep_vertex_rgb = true;
  s.keep_authoring = true;
  // Probes 5 to 30 cm from the inside of a wall, from the floor and under the ceiling, and
  // outside, 5 to 30 cm from the wall's outer face.
  std::vector<bool> inside;
  for (const float d : {0.05f, 0.1f, 0.2f, 0.3f}) {
    for (const float y : {0.05f, 0.3f, 1.0f, h - d}) {
      s.probes.push_back({in - d, y, 0.3f});
      s.probes.push_back({0.2f, y, -in + d});
      inside.insert(inside.end(), {true, true});
    }
    s.probes.push_back({in + t + d, 0.3f, 0.3f});
    inside.push_back(false);
  }
  auto out = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(out.ok()) << out.error().message;
  const auto& sh = out->data.authoring_sh;
  ASSERT_EQ(sh.size(), inside.size());
  for (std::size_t i = 0; i < inside.size(); ++i) {
    const float band0 = sh[i].c[0].x + sh[i].c[0].y + sh[i].c[0].z;
    if (inside[i]) {
      EXPECT_EQ(band0, 0.0f) << "probe " << i << " inside at " << s.probes[i].x << ", " << s.probes[i].y << ", " << s.probes[i].z;
    } else {
      EXPECT_GT(band0, 0.5f) << "probe " << i << " outside";
    }
  }
  // Every vertex inside the room (the floor's and the walls' inner faces) is black too, and the
  // floor outside is lit.
  ASSERT_EQ(out->vertex_rgb.size(), out->vertex_sample.size());
  std::size_t in_count = 0, out_lit = 0;
  for (std::size_t v = 0; v < out->vertex_rgb.size(); ++v) {
    const glm::vec3 q = out->vertex_sample[v];
    const float e = 1e-3f;
    const bool interior = std::abs(q.x) <= in + e && std::abs(q.z) <= in + e && q.y >= -e && q.y <= h + e;
    if (interior) {
      ++in_count;
      EXPECT_EQ(out->vertex_rgb[v].x, 0.0f) << "vertex at " << q.x << ", " << q.y << ", " << q.z;
    } else if (q.y > -0.01f && q.y < 0.01f && (std::abs(q.x) > 1.5f || std::abs(q.z) > 1.5f) && out->vertex_rgb[v].x > 0.5f) {
      ++out_lit;
    }
  }
  EXPECT_GT(in_count, 40u);
  EXPECT_GT(out_lit, 40u);
  EXPECT_EQ(out->report.vertices, out->vertex_rgb.size());
}

// What the bake's estimate counts for the cache is at least what the cache holds.
TEST(BounceCache, ItsBytesAreWithinTheEstimate) {
  baker::Scene scene;
  test::add_window_room(scene, glm::vec3(0.5f));
  test::add_ground(scene, 6.0f, glm::vec3(0.3f), -0.05f);
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)));
  ASSERT_TRUE(tracer.ok());
  baker::BounceCacheSettings cs;
  cs.cell = 0.5f;
  const baker::BounceCachePlan size = baker::Tracer::bounce_cache_size(scene, cs);
  const baker::BounceCachePlan plan = tracer->plan_bounce_cache(cs);
  EXPECT_EQ(plan.points, size.points);
  EXPECT_GT(plan.entries, 100u);
  EXPECT_LE(plan.bytes, size.bytes);
  // 4 points per cell x cell of area on average: 16 a square metre.
  double area = 0.0;
  for (const auto& m : scene.meshes) {
    for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
      area += 0.5 * glm::length(glm::cross(m.positions[m.indices[i + 1]] - m.positions[m.indices[i]],
                                           m.positions[m.indices[i + 2]] - m.positions[m.indices[i]]));
    }
  }
  EXPECT_NEAR(static_cast<double>(plan.points), area * 16.0, 0.05 * area * 16.0);

  baker::BakeSettings s = test::quick_bake(64, baker::kDefaultBounces);
  s.bounce_cache_cell = 0.5f;
  auto with = baker::estimate_bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  s.bounce_cache = false;
  auto without = baker::estimate_bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_EQ(with->memory.tracer - without->memory.tracer, size.bytes);
  EXPECT_GT(with->rays_max, without->rays_max);

  // A cap on the points makes the cells larger instead.
  cs.max_points = 1000;
  const baker::BounceCachePlan capped = tracer->plan_bounce_cache(cs);
  EXPECT_GT(capped.cell, cs.cell);
  EXPECT_LE(capped.points, 1100u);
}

}  // namespace
