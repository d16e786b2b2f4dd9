// KHR_lights_punctual lights and emissive surfaces (spec/lighting.md 12): the bake's vertices and
// probes, the tracer and the reference renderer against closed forms; the glTF loader's lights.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/reference.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/format/container.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
constexpr double kPi = 3.14159265358979323846;

/// A planar grid mesh of n x n quads: corner a, edges u and v (front = cross(u, v)).
baker::MeshInstance grid_plane(glm::vec3 a, glm::vec3 u, glm::vec3 v, int n, glm::vec3 albedo) {
  baker::MeshInstance m;
  const glm::vec3 normal = glm::normalize(glm::cross(u, v));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.positions.push_back(a + u * (static_cast<float>(i) / n) + v * (static_cast<float>(j) / n));
      m.normals.push_back(normal);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto p0 = static_cast<std::uint32_t>(j * (n + 1) + i), p1 = p0 + 1, p3 = p0 + static_cast<std::uint32_t>(n + 1),
                 p2 = p3 + 1;
      m.indices.insert(m.indices.end(), {p0, p1, p2, p0, p2, p3});
    }
  m.albedo_factor = albedo;
  return m;
}

baker::PunctualLight point_light(glm::vec3 position, float candela, glm::vec3 color = glm::vec3(1.0f)) {
  baker::PunctualLight l;
  l.type = baker::PunctualLight::Type::kPoint;
  l.name = "lamp";
  l.position = position;
  l.intensity = candela;
  l.color = color;
  return l;
}

/// Settings for a bake whose vertices are what is measured: lights only, no bounce, one probe.
baker::BakeSettings vertex_settings() {
  baker::BakeSettings s;
  s.probes = {glm::vec3(0.0f, 0.5f, 0.0f)};
  s.rays = 16;
  s.bounces = 0;
  s.occlusion_rays = 0;
  s.mesh_lighting = baker::MeshLightingChoice::kVertex;
  s.keep_vertex_rgb = true;
  s.keep_authoring = true;
  s.light_sources = baker::LightSources::kLights;
  return s;
}

/// Order-3 irradiance of a unit delta light at cosine z (spec/lighting.md 3).
double sh3_delta_irradiance(double z) { return 0.25 + z / 2.0 + (15.0 * z * z - 5.0) / 32.0; }

/// Irradiance at a point on the normal through a corner of an a x b rectangle at distance c,
/// uniform radiance L: pi L F with the form factor of a parallel rectangle (Siegel and Howell).
double rectangle_corner_irradiance(double a, double b, double c, double L) {
  const double X = a / c, Y = b / c;
  const double F = (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
                    Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y))) /
                   (2.0 * kPi);
  return kPi * L * F;
}

TEST(Lights, PointLightOverBlackPlaneVertexIrradianceIsICosOverDSquared) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, 16, glm::vec3(0.0f)));
  const glm::vec3 light(0.3f, 1.5f, -0.2f), color(1.0f, 0.5f, 0.25f);
  const float I = 10.0f;
  scene.lights.push_back(point_light(light, I, color));
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), vertex_settings());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->report.light_sources, "lights");
  EXPECT_EQ(r->report.punctual_lights, 1u);
  const auto& pos = scene.meshes[0].positions;
  ASSERT_EQ(r->vertex_rgb.size(), pos.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const glm::dvec3 to = glm::dvec3(light) - glm::dvec3(pos[i]);
    const double d2 = glm::dot(to, to), cos = to.y / std::sqrt(d2);
    const glm::dvec3 expect = glm::dvec3(color) * (I * cos / d2);
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(r->vertex_rgb[i][c] - expect[c]) / expect[c]);
    // The stored record's base + directional is the same irradiance's luminance.
    const double stored = r->data.authoring_vertex[2 * i] + r->data.authoring_vertex[2 * i + 1];
    const double lum = 0.2126 * expect.x + 0.7152 * expect.y + 0.0722 * expect.z;
    EXPECT_NEAR(stored, lum, 2e-3 * lum) << "vertex " << i;
  }
  std::printf("point light over a plane: worst relative vertex error %.2e over %zu vertices\n", worst, pos.size());
  // The vertex's rays leave from 10 surface offsets above it (about 0.6 mm here): up to 8e-4.
  EXPECT_LT(worst, 2e-3);
}

TEST(Lights, PointLightRangeFalloff) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}, 12, glm::vec3(0.0f)));
  baker::PunctualLight l = point_light({0, 1, 0}, 4.0f);
  l.range = 2.5f;
  scene.lights.push_back(l);
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), vertex_settings());
  ASSERT_TRUE(r.ok()) << r.error().message;
  int cut = 0, inside = 0;
  for (std::size_t i = 0; i < scene.meshes[0].positions.size(); ++i) {
    const glm::dvec3 to = glm::dvec3(l.position) - glm::dvec3(scene.meshes[0].positions[i]);
    const double d = glm::length(to), q = std::pow(d / l.range, 4.0);
    const double expect = 4.0 * (to.y / d) / (d * d) * std::max(0.0, 1.0 - q);
    (expect == 0.0 ? cut : inside)++;
    EXPECT_NEAR(r->vertex_rgb[i].x, expect, 3e-3 * 4.0 * (to.y / d) / (d * d)) << "d = " << d;
  }
  EXPECT_GT(cut, 0);
  EXPECT_GT(inside, 0);
}

TEST(Lights, SpotConeEdge) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, 48, glm::vec3(0.0f)));
  baker::PunctualLight l;
  l.type = baker::PunctualLight::Type::kSpot;
  l.name = "spot";
  l.position = {0.1f, 2.0f, 0.0f};
  l.direction = {0.0f, -1.0f, 0.0f};
  l.intensity = 6.0f;
  l.inner_cone = 0.3f;
  l.outer_cone = 0.5f;
  scene.lights.push_back(l);
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), vertex_settings());
  ASSERT_TRUE(r.ok()) << r.error().message;
  int full = 0, none = 0, edge = 0;
  const double ci = std::cos(0.3), co = std::cos(0.5);
  for (std::size_t i = 0; i < scene.meshes[0].positions.size(); ++i) {
    const glm::dvec3 to = glm::dvec3(l.position) - glm::dvec3(scene.meshes[0].positions[i]);
    const double d = glm::length(to), cos = to.y / d;  // the axis is -Y: the angle off axis is the incidence angle
    const double unattenuated = 6.0 * cos / (d * d);
    double k = 0.0;
    if (cos >= ci) {
      k = 1.0;
      ++full;
    } else if (cos <= co) {
      k = 0.0;
      ++none;
    } else {
      const double t = (cos - co) / (ci - co);
      k = t * t;
      ++edge;
    }
    // 5e-3: the falloff's slope times the rays' 0.6 mm start above the vertex.
    EXPECT_NEAR(r->vertex_rgb[i].x, unattenuated * k, 5e-3 * unattenuated) << "cos " << cos;
  }
  std::printf("spot: %d vertices inside the inner cone, %d in the falloff, %d outside\n", full, edge, none);
  EXPECT_GT(full, 10);
  EXPECT_GT(edge, 10);
  EXPECT_GT(none, 10);
}

TEST(Lights, DirectionalLuxOnATiltedPlane) {
  baker::Scene scene;
  const float tilt = 0.61f;  // 35 degrees about Z
  scene.meshes.push_back(
      grid_plane({-1, 0, 1}, {2 * std::cos(tilt), 2 * std::sin(tilt), 0}, {0, 0, -2}, 4, glm::vec3(0.0f)));
  baker::PunctualLight sun;
  sun.type = baker::PunctualLight::Type::kDirectional;
  sun.name = "sun";
  sun.direction = glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f));
  sun.intensity = 3.0f;  // lux
  scene.lights.push_back(sun);
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), vertex_settings());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const glm::dvec3 n(-std::sin(tilt), std::cos(tilt), 0.0);
  const double expect = 3.0 * glm::dot(n, -glm::dvec3(sun.direction));
  for (const glm::vec3& e : r->vertex_rgb) EXPECT_NEAR(e.x, expect, 1e-4 * expect);
}

TEST(Lights, ProbesProjectAPointLightAnalytically) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, 2, glm::vec3(0.0f)));
  // A black blocker over the probe at (1.5, 0.5, 1.5): that probe sees no light.
  test::add_quad(scene, {1.0f, 1.0f, 1.0f}, {2.0f, 1.0f, 1.0f}, {2.0f, 1.0f, 2.0f}, {1.0f, 1.0f, 2.0f}, glm::vec3(0.0f));
  const glm::vec3 light(0.0f, 2.0f, 0.0f);
  const float I = 8.0f;
  scene.lights.push_back(point_light(light, I));
  const std::vector<glm::vec3> probes = {{0.5f, 0.5f, -0.3f}, {-1.0f, 1.2f, 0.4f}, {0.0f, 0.3f, 0.0f}, {1.5f, 0.5f, 1.5f}};
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)), baker::LightSources::kLights);
  ASSERT_TRUE(tracer.ok()) << tracer.error().message;
  std::vector<codec::Sh3Rgb> oracle;
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const glm::dvec3 to = glm::dvec3(light) - glm::dvec3(probes[k]);
    const double d2 = glm::dot(to, to);
    const double E = k == 3 ? 0.0 : I / d2;  // the last one is shadowed
    const glm::vec3 w = glm::vec3(to / std::sqrt(d2));
    const codec::Sh3 y = codec::sh3_basis(w);
    codec::Sh3Rgb o;
    for (int i = 0; i < codec::kSh3Count; ++i) o.c[i] = glm::vec3(static_cast<float>(E * y.c[i]));
    oracle.push_back(o);
    const baker::ProbeTrace t = tracer->trace_probe(probes[k], 64, 2, 7);
    for (int i = 0; i < codec::kSh3Count; ++i) EXPECT_NEAR(t.radiance.c[i].x, E * y.c[i], 1e-5 * I / d2) << "probe " << k << " coefficient " << i;
    // Its irradiance is the order-3 closed form of a delta light, E (1/4 + z/2 + (15 z^2 - 5) / 32).
    for (const glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), w, glm::normalize(glm::vec3(1, 1, 0))}) {
      const double z = glm::dot(glm::dvec3(n), glm::dvec3(w));
      EXPECT_NEAR(codec::sh3_irradiance(t.radiance, n).x, E * sh3_delta_irradiance(z), 1e-5 * I / d2);
    }
  }
  // The bake stores that projection, deringed (lighting.md 7.1), whatever the ray count.
  baker::BakeSettings s = vertex_settings();
  s.probes = probes;
  s.vertex_lighting = baker::VertexLighting::kNone;
  s.bounces = 2;
  auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->data.authoring_sh.size(), probes.size());
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const glm::vec3 at(r->data.probes[k].position[0], r->data.probes[k].position[1], r->data.probes[k].position[2]);
    std::size_t j = 0;
    while (j < probes.size() && glm::length(probes[j] - at) > 1e-6f) ++j;
    ASSERT_LT(j, probes.size());
    const codec::Sh3Rgb want = codec::sh3_dering(oracle[j]);
    for (int i = 0; i < codec::kSh3Count; ++i) EXPECT_NEAR(r->data.authoring_sh[k].c[i].x, want.c[i].x, 1e-4) << "probe " << j;
  }
}

TEST(Lights, EmissiveRectangleIrradianceOnItsAxis) {
  baker::Scene scene;
  const double a = 1.0, b = 1.5, h = 1.0, L = 0.8;
  // Facing down (front = -Y), centred over the origin.
  scene.meshes.push_back(grid_plane({-0.5f, 1.0f, -0.75f}, {1, 0, 0}, {0, 0, 1.5f}, 1, glm::vec3(0.0f)));
  scene.meshes.back().emissive_factor = glm::vec3(static_cast<float>(L));
  const double expect = 4.0 * rectangle_corner_irradiance(a / 2, b / 2, h, L);
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)), baker::LightSources::kLights);
  ASSERT_TRUE(tracer.ok());
  const glm::vec3 e = tracer->irradiance({0, 0, 0}, {0, 1, 0}, 16384, 0, 3);
  std::printf("emissive rectangle: traced %.5f, closed form %.5f (%.2f%%)\n", e.x, expect, 100.0 * (e.x / expect - 1.0));
  EXPECT_NEAR(e.x, expect, 0.01 * expect);
  // Baked into a vertex right under its centre (a black floor): the vertex's hemisphere SH3
  // (lighting.md 8) holds the patch's radiance to order 3, whose irradiance is close, not exact.
  baker::Scene floor = scene;
  floor.meshes.push_back(grid_plane({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, 2, glm::vec3(0.0f)));
  baker::BakeSettings s = vertex_settings();
  s.rays = 4096;
  s.probe_rays_max = 4096;
  auto r = baker::bake(floor, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->report.emissive_meshes, 1u);
  const std::size_t centre = scene.meshes[0].positions.size() + 4;  // the floor's middle vertex
  ASSERT_LT(glm::length(floor.meshes[1].positions[4]), 1e-6f);
  const double baked = r->vertex_rgb[centre].x;
  std::printf("emissive rectangle: vertex %.5f, closed form %.5f (%.2f%%)\n", baked, expect, 100.0 * (baked / expect - 1.0));
  EXPECT_NEAR(baked, expect, 0.05 * expect);
  // Its back face emits nothing.
  EXPECT_EQ(tracer->irradiance({0, 2, 0}, {0, -1, 0}, 256, 0, 3).x, 0.0f);
  // The sky alone does not see it as a light.
  auto sky_only = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kSky);
  ASSERT_TRUE(sky_only.ok());
  EXPECT_EQ(sky_only->irradiance({0, 0, 0}, {0, 1, 0}, 256, 0, 3).x, 0.0f);
}

// Next-event estimation (spec/lighting.md 12.2): every path samples the emitters directly, weighted
// against its own directions by the balance heuristic. A small light 2 m away covers 1.5% of the
// cosine lobe: 64 cosine paths alone meet it about once, so their estimate is off by 100% or more;
// with a light sample each they are within a few percent.
TEST(Lights, EmitterSamplesMakeAFewPathsEnoughForASmallLight) {
  baker::Scene scene;
  const double a = 0.5, h = 2.0, L = 4.0;
  scene.meshes.push_back(grid_plane({-0.25f, 2.0f, -0.25f}, {0.5f, 0, 0}, {0, 0, 0.5f}, 1, glm::vec3(0.0f)));
  scene.meshes.back().emissive_factor = glm::vec3(static_cast<float>(L));
  const double expect = 4.0 * rectangle_corner_irradiance(a / 2, a / 2, h, L);
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kLights);
  ASSERT_TRUE(tracer.ok());
  double worst = 0.0;
  for (std::uint64_t stream = 1; stream <= 8; ++stream) {
    const double e = tracer->irradiance({0, 0, 0}, {0, 1, 0}, 64, 0, stream).x;
    worst = std::max(worst, std::abs(e / expect - 1.0));
  }
  std::printf("small light, 64 paths: worst of 8 streams %.2f%% off the closed form %.5f\n", 100.0 * worst, expect);
  EXPECT_LT(worst, 0.03);
  // A probe's SH sees it too: band 0 holds L x solid angle x Y00, band 1 (y) L x the projected
  // solid angle x Y1 (here pi F, F the form factor), from 256 rays and 256 light samples.
  const double solid_angle = 4.0 * std::asin(a * a / 4.0 / ((a * a / 4.0 + h * h)));
  const double projected = expect / L;
  const baker::ProbeTrace t = tracer->trace_probe({0, 0, 0}, 256, 0, 5);
  const double y00 = 0.28209479177387814;
  const double y1 = codec::sh3_basis({0, 1, 0}).c[1];  // the band-1 function along y, its sign included
  EXPECT_NEAR(t.radiance.c[0].x, L * solid_angle * y00, 0.02 * L * solid_angle * y00);
  EXPECT_NEAR(t.radiance.c[1].x, L * projected * y1, 0.02 * L * projected * std::abs(y1));
}

// At bounces the light samples must add what the paths alone find, no more: the same room lit by
// a ceiling panel, once with the panel among the emitters and once alpha-tested (always opaque),
// which leaves it to the paths; a wall point that sees the panel only through the floor and walls.
TEST(Lights, EmitterSamplesAtBouncesAgreeWithPathsAlone) {
  auto room = [](bool sampled) {
    baker::Scene s;
    test::add_box(s, {-2, 0, -2}, {2, 3, 2}, glm::vec3(0.6f), false);
    s.meshes.push_back(grid_plane({-0.4f, 2.99f, -0.4f}, {0.8f, 0, 0}, {0, 0, 0.8f}, 1, glm::vec3(0.5f)));
    s.meshes.back().emissive_factor = glm::vec3(6.0f);
    if (!sampled) {
      s.meshes.back().alpha_mode = baker::AlphaMode::kMask;  // factor 1 >= cutoff: opaque, not sampled
    }
    return s;
  };
  const baker::Scene with = room(true), without = room(false);
  auto tw = baker::Tracer::create(with, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kLights);
  auto to = baker::Tracer::create(without, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kLights);
  ASSERT_TRUE(tw.ok() && to.ok());
  // On the ceiling beside the panel, facing down: it sees the panel's back and edge-on only.
  const glm::vec3 p(1.5f, 2.999f, 1.5f), n(0, -1, 0);
  const double sampled = tw->irradiance(p, n, 65536, 3, 11).x;
  const double paths = to->irradiance(p, n, 262144, 3, 12).x;
  std::printf("bounce light: with light samples %.5f, paths alone %.5f (%.2f%%)\n", sampled, paths, 100.0 * (sampled / paths - 1.0));
  EXPECT_NEAR(sampled, paths, 0.02 * paths);
  // And on the floor under the panel, where the direct light dominates.
  const double d_sampled = tw->irradiance({0.3f, 0, 0.2f}, {0, 1, 0}, 16384, 3, 13).x;
  const double d_paths = to->irradiance({0.3f, 0, 0.2f}, {0, 1, 0}, 262144, 3, 14).x;
  EXPECT_NEAR(d_sampled, d_paths, 0.02 * d_paths);
}

// Inside a closed box whose walls all emit L_e and reflect albedo a, the radiance is the same
// everywhere and in every direction: L_B = L_e (1 - a^(B+1)) / (1 - a) with paths of B bounces,
// so the irradiance at any point is pi L_B. The first 3 bounces are followed for certain, the
// rest by Russian roulette (spec/lighting.md 12.2): it must keep the closed form, at a fraction
// of the rays of full-length paths.
TEST(Lights, RussianRouletteKeepsTheClosedFormOfAGlowingBox) {
  for (const float a : {0.5f, 0.8f}) {
    const baker::Scene scene = test::glowing_box(a);
    auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kLights);
    ASSERT_TRUE(tracer.ok());
    double rays_at_3 = 0.0;
    for (const std::uint32_t bounces : {3u, 8u, 16u}) {
      const double want = kPi * (1.0 - std::pow(static_cast<double>(a), bounces + 1.0)) / (1.0 - a);
      std::uint64_t rays = 0;
      const double got = tracer->irradiance({0.2f, 0.7f, -0.3f}, glm::normalize(glm::vec3(0.3f, 1, 0.2f)), 32768, bounces, 21, &rays).x;
      const double per_path = static_cast<double>(rays) / 32768.0;
      std::printf("glowing box, albedo %.1f, %2u bounces: %.4f, closed form %.4f (%.2f%%), %.1f rays a path\n", a, bounces,
                  got, want, 100.0 * (got / want - 1.0), per_path);
      EXPECT_NEAR(got, want, 0.01 * want) << "albedo " << a << ", " << bounces << " bounces";
      if (bounces == 3) {
        rays_at_3 = per_path;
        continue;
      }
      // Past the third, a bounce survives with probability a: a (1 - a^(B-3)) / (1 - a) more on
      // average, plus the light sample at the fourth hit, each at most a ray and a light sample.
      // Full-length paths would cost 2 (B - 3) more.
      const double extra = 2.0 * (1.0 + a * (1.0 - std::pow(static_cast<double>(a), bounces - 3.0)) / (1.0 - a));
      EXPECT_LE(per_path - rays_at_3, 1.02 * extra) << "albedo " << a << ", " << bounces << " bounces";
    }
  }
}

TEST(Lights, EmissiveTextureThroughTheLoader) {
  // The rectangle again, emissive factor 1 x a 2 x 1 texture: 0.2 over x < 0, 0.8 over x > 0.
  // Symmetric about the axis point, so its irradiance there is the mean texel's closed form.
  baker::Scene scene;
  test::add_quad(scene, {-0.5f, 1.0f, -0.75f}, {0.5f, 1.0f, -0.75f}, {0.5f, 1.0f, 0.75f}, {-0.5f, 1.0f, 0.75f}, glm::vec3(0.0f));
  scene.meshes[0].emissive_factor = glm::vec3(1.0f);
  baker::AlbedoTexture t;
  t.width = 2;
  t.height = 1;
  t.texels = {glm::vec3(0.2f), glm::vec3(0.8f)};
  scene.textures.push_back(t);
  scene.meshes[0].emissive_texture = 0;
  const std::string path = ::testing::TempDir() + "emissive_texture.gltf";
  ASSERT_TRUE(baker::save_gltf(scene, path).ok());
  auto loaded = baker::load_gltf(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->meshes.size(), 1u);
  const int tex = loaded->meshes[0].emissive_texture;
  ASSERT_GE(tex, 0);
  const auto& texels = loaded->textures[static_cast<std::size_t>(tex)].texels;
  ASSERT_EQ(texels.size(), 2u);
  EXPECT_NEAR(texels[0].x, 0.2f, 0.005f);  // through 8-bit sRGB
  EXPECT_NEAR(texels[1].x, 0.8f, 0.005f);
  auto tracer = baker::Tracer::create(*loaded, baker::Sky::uniform(glm::vec3(1.0f)), baker::LightSources::kLights);
  ASSERT_TRUE(tracer.ok());
  const double expect = 4.0 * rectangle_corner_irradiance(0.5, 0.75, 1.0, 0.5 * (texels[0].x + texels[1].x));
  const glm::vec3 e = tracer->irradiance({0, 0, 0}, {0, 1, 0}, 16384, 0, 3);
  std::printf("emissive texture: traced %.5f, closed form %.5f (%.2f%%)\n", e.x, expect, 100.0 * (e.x / expect - 1.0));
  EXPECT_NEAR(e.x, expect, 0.01 * expect);
  // Off the axis each half counts with its own texel: the signed sum of corner rectangles.
  auto rect = [](double x0, double x1, double z0, double z1, double L) {  // relative to the foot point
    auto g = [&](double a, double b) {
      if (a == 0.0 || b == 0.0) return 0.0;
      return (a > 0 ? 1.0 : -1.0) * (b > 0 ? 1.0 : -1.0) * rectangle_corner_irradiance(std::abs(a), std::abs(b), 1.0, L);
    };
    return g(x1, z1) - g(x0, z1) - g(x1, z0) + g(x0, z0);
  };
  for (const float x : {0.3f, -0.3f}) {
    const double want = rect(-0.5 - x, -x, -0.75, 0.75, texels[0].x) + rect(-x, 0.5 - x, -0.75, 0.75, texels[1].x);
    const double got = tracer->irradiance({x, 0, 0}, {0, 1, 0}, 16384, 0, 3).x;
    EXPECT_NEAR(got, want, 0.01 * want) << "x = " << x;
  }
}

TEST(Lights, ReferenceRenderSeesPointLightsAndEmission) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}, 1, glm::vec3(0.5f)));
  // A small emitter facing up (u = +X, v = -Z: front +Y), towards the camera, off to one side.
  scene.meshes.push_back(grid_plane({-1.5f, 0.5f, -0.5f}, {1, 0, 0}, {0, 0, -1}, 1, glm::vec3(0.0f)));
  scene.meshes.back().emissive_factor = glm::vec3(0.7f, 0.6f, 0.5f);
  const glm::vec3 light(0.5f, 1.5f, 0.2f);
  scene.lights.push_back(point_light(light, 5.0f));
  baker::ReferenceCamera cam{{0.0f, 4.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, {0, 1, 0}, 70.0f};
  const baker::ReferenceSettings rs{.width = 48,
                                    .height = 36,
                                    .paths = 4,
                                    .bounces = 0,
                                    .light_sources = baker::LightSources::kLights};
  auto img = baker::render_reference(scene, baker::Sky::uniform(glm::vec3(1.0f)), cam, rs);
  ASSERT_TRUE(img.ok()) << img.error().message;
  int plane = 0, emitter = 0, shade = 0;
  for (std::uint32_t y = 0; y < rs.height; ++y)
    for (std::uint32_t x = 0; x < rs.width; ++x) {
      const glm::vec3 d = baker::reference_ray(cam, rs.width, rs.height, x, y);
      const float* px = &img->rgba[(static_cast<std::size_t>(y) * rs.width + x) * 4];
      // Where the ray meets y = 0.5 inside the emitter, or else the plane y = 0.
      const float te = (0.5f - cam.eye.y) / d.y;
      const glm::vec3 qe = cam.eye + d * te;
      if (qe.x > -1.5f && qe.x < -0.5f && qe.z > -1.5f && qe.z < -0.5f) {
        EXPECT_NEAR(px[0], 0.7f, 1e-5f);
        EXPECT_NEAR(px[2], 0.5f, 1e-5f);
        ++emitter;
        continue;
      }
      const glm::vec3 q = cam.eye + d * (-cam.eye.y / d.y);
      if (std::abs(q.x) > 2.9f || std::abs(q.z) > 2.9f) continue;
      if (q.x > -1.6f && q.x < -0.4f && q.z > -1.6f && q.z < -0.4f) continue;  // the emitter's shadow and edges
      const glm::dvec3 to = glm::dvec3(light) - glm::dvec3(q);
      const double d2 = glm::dot(to, to);
      // In the emitter's shadow (the segment to the lamp crosses it): black.
      const glm::dvec3 cross = glm::dvec3(q) + to * ((0.5 - q.y) / to.y);
      const bool shadowed = cross.x > -1.5 && cross.x < -0.5 && cross.z > -1.5 && cross.z < -0.5;
      const double expect = shadowed ? 0.0 : 0.5 / kPi * 5.0 * (to.y / std::sqrt(d2)) / d2;
      shade += shadowed;
      // 3e-3: the irradiance paths leave from 10 surface offsets (0.9 mm) above the visible point.
      EXPECT_NEAR(px[0], expect, 3e-3 * expect + 1e-6) << x << "," << y;
      ++plane;
    }
  EXPECT_GT(plane, 500);
  EXPECT_GT(emitter, 4);
  EXPECT_GT(shade, 4);
}

TEST(Lights, LightSourcesChooseWhatLights) {
  baker::Scene dark;
  dark.meshes.push_back(grid_plane({-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 2, glm::vec3(0.5f)));
  baker::BakeSettings s = vertex_settings();
  s.light_sources = baker::LightSources::kLights;
  auto refused = baker::bake(dark, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("no KHR_lights_punctual light"), std::string::npos) << refused.error().message;
  // auto: the sky when the scene has no lights, both when it has.
  s.light_sources = baker::LightSources::kAuto;
  auto sky = baker::bake(dark, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(sky.ok());
  EXPECT_EQ(sky->report.light_sources, "sky");
  baker::Scene lit = dark;
  lit.lights.push_back(point_light({0, 1, 0}, 2.0f));
  auto both = baker::bake(lit, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(both->report.light_sources, "both");
  EXPECT_NE(both->data.metadata_json.find("\"light_sources\": \"both\""), std::string::npos) << both->data.metadata_json;
  // Both = sky + lights at every vertex (bounces 0: the two add).
  auto lights_only = baker::bake(lit, baker::Sky::uniform(glm::vec3(1.0f)), [&] {
    auto t = s;
    t.light_sources = baker::LightSources::kLights;
    return t;
  }());
  ASSERT_TRUE(lights_only.ok());
  for (std::size_t i = 0; i < both->vertex_rgb.size(); ++i)
    EXPECT_NEAR(both->vertex_rgb[i].x, sky->vertex_rgb[i].x + lights_only->vertex_rgb[i].x, 1e-3 * both->vertex_rgb[i].x);
  // sky on a scene with lights ignores them: the same vertices as the scene without.
  s.light_sources = baker::LightSources::kSky;
  auto ignored = baker::bake(lit, baker::Sky::uniform(glm::vec3(1.0f)), s);
  ASSERT_TRUE(ignored.ok());
  EXPECT_EQ(ignored->vertex_rgb, sky->vertex_rgb);
}

TEST(Lights, LitBakeIsByteIdenticalForAnyThreadCount) {
  baker::Scene scene;
  test::add_window_room(scene, glm::vec3(0.6f));
  scene.lights.push_back(point_light({2, 2.5f, 2}, 5.0f));
  baker::PunctualLight spot;
  spot.type = baker::PunctualLight::Type::kSpot;
  spot.position = {1, 2.8f, 1};
  spot.direction = {0, -1, 0};
  spot.intensity = 3.0f;
  scene.lights.push_back(spot);
  scene.meshes[0].emissive_factor = glm::vec3(0.2f);
  baker::BakeSettings s;
  s.rays = 16;
  s.bounces = 2;
  s.occlusion_rays = 8;
  s.spacing = 1.0f;
  std::vector<std::byte> first;
  for (unsigned threads : {1u, 3u}) {
    s.threads = threads;
    auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    // The estimate's ray bound counts the shadow rays too.
    auto e = baker::estimate_bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), s);
    ASSERT_TRUE(e.ok());
    EXPECT_LE(r->report.rays_traced, e->rays_max);
    auto sections = format::bake_sections(r->data);
    ASSERT_TRUE(sections.ok());
    auto bytes = format::write_container(*sections);
    ASSERT_TRUE(bytes.ok());
    if (first.empty()) first = *bytes;
    else EXPECT_TRUE(*bytes == first);
  }
}

TEST(Lights, NonFiniteOrNegativeLightsAreRefused) {
  baker::Scene scene;
  scene.meshes.push_back(grid_plane({-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 1, glm::vec3(0.5f)));
  for (float bad : {std::nanf(""), -1.0f, std::numeric_limits<float>::infinity()}) {
    baker::PunctualLight l = point_light({0, 1, 0}, bad);
    l.name = "bulb";
    EXPECT_FALSE(baker::punctual_light_problem(l).empty()) << bad;
    scene.lights = {l};
    auto t = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)), baker::LightSources::kBoth);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("bulb"), std::string::npos) << t.error().message;
    auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(1.0f)), vertex_settings());
    EXPECT_FALSE(r.ok());
  }
  baker::PunctualLight nan_colour = point_light({0, 1, 0}, 1.0f, glm::vec3(1.0f, std::nanf(""), 1.0f));
  EXPECT_FALSE(baker::punctual_light_problem(nan_colour).empty());
  EXPECT_TRUE(baker::punctual_light_problem(point_light({0, 1, 0}, 0.0f)).empty());  // 0 cd: dark, not wrong
}

// ---- the glTF loader ---------------------------------------------------------------------

baker::Result<baker::Scene> load_text(const std::string& json) {
  return baker::load_gltf_memory(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()),
                                 "lights.gltf");
}

std::string gltf_with(const std::string& lights, const std::string& nodes, const std::string& roots) {
  return R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"], "extensionsRequired": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [)" + lights + R"(]}},
    "scenes": [{"nodes": [)" + roots + R"(]}], "scene": 0, "nodes": [)" + nodes + "]}";
}

TEST(Lights, LoaderPlacesLightsByTheirNodes) {
  const std::string lights = R"({"type": "directional", "name": "sun", "intensity": 2.5, "color": [1, 0.9, 0.8]},
    {"type": "point", "intensity": 40, "range": 6},
    {"type": "spot", "name": "spot", "intensity": 12, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}})";
  // Node 0: -90 degrees about X (-Z becomes -Y). Node 1 at (1, 2, 3) holds the point light and a
  // child at (0, 1, 0) in its frame, with the spot.
  const std::string nodes = R"({"rotation": [-0.70710678, 0, 0, 0.70710678], "extensions": {"KHR_lights_punctual": {"light": 0}}},
    {"translation": [1, 2, 3], "children": [2], "extensions": {"KHR_lights_punctual": {"light": 1}}},
    {"translation": [0, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 2}}})";
  auto s = load_text(gltf_with(lights, nodes, "0, 1"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->lights.size(), 3u);
  const auto& sun = s->lights[0];
  EXPECT_EQ(sun.type, baker::PunctualLight::Type::kDirectional);
  EXPECT_EQ(sun.name, "sun");
  EXPECT_FLOAT_EQ(sun.intensity, 2.5f);
  EXPECT_NEAR(sun.direction.y, -1.0f, 1e-6f);
  EXPECT_NEAR(sun.color.z, 0.8f, 1e-6f);
  EXPECT_EQ(s->lights[1].name, "light 1");
  EXPECT_FLOAT_EQ(s->lights[1].range, 6.0f);
  EXPECT_NEAR(glm::length(s->lights[1].position - glm::vec3(1, 2, 3)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(s->lights[2].position - glm::vec3(1, 3, 3)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(s->lights[2].direction - glm::vec3(0, 0, -1)), 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(s->lights[2].outer_cone, 0.6f);
  EXPECT_TRUE(s->has_lights());
  // save_gltf writes them back: the same lights after a round trip.
  const std::string path = ::testing::TempDir() + "lights_roundtrip.gltf";
  ASSERT_TRUE(baker::save_gltf(*s, path).ok());
  auto back = baker::load_gltf(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->lights.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back->lights[i].type, s->lights[i].type);
    EXPECT_NEAR(glm::length(back->lights[i].direction - s->lights[i].direction), 0.0f, 1e-5f) << i;
    EXPECT_NEAR(glm::length(back->lights[i].position - s->lights[i].position), 0.0f, 1e-5f) << i;
    EXPECT_FLOAT_EQ(back->lights[i].intensity, s->lights[i].intensity);
  }
}

TEST(Lights, LoaderRefusesBadLightsNamingTheFileAndTheLight) {
  const std::string node = R"({"extensions": {"KHR_lights_punctual": {"light": 0}}})";
  const struct {
    const char* light;
    const char* says;
  } cases[] = {
      {R"({"type": "point", "name": "bulb", "intensity": -3})", "intensity is negative"},
      {R"({"type": "spot", "name": "bulb", "spot": {"innerConeAngle": 0.7, "outerConeAngle": 0.5}})", "outerConeAngle"},
      {R"({"type": "spot", "name": "bulb", "spot": {"innerConeAngle": 0.1, "outerConeAngle": 2.0}})", "pi / 2"},
      {R"({"type": "area", "name": "bulb"})", "unknown type 'area'"},
      {R"({"type": "point", "name": "bulb", "color": [1, -1, 1]})", "negative channel"},
      {R"({"type": "point", "name": "bulb", "range": -2})", "range"},
  };
  for (const auto& c : cases) {
    auto s = load_text(gltf_with(c.light, node, "0"));
    ASSERT_FALSE(s.ok()) << c.light;
    EXPECT_NE(s.error().message.find("lights.gltf"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find(c.says), std::string::npos) << s.error().message;
  }
  auto missing = load_text(gltf_with(R"({"type": "point"})", R"({"extensions": {"KHR_lights_punctual": {"light": 4}}})", "0"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("light 4, which does not exist"), std::string::npos) << missing.error().message;
}

}  // namespace
