// The path tracer against closed forms and an independent brute-force reference tracer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
constexpr double kPi = 3.14159265358979323846;

float irradiance(const codec::Sh3Rgb& sh, glm::vec3 n) { return codec::sh3_irradiance(sh, n).y; }

TEST(BakerTracer, OpenBlackPlaneUnderUniformSky) {
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));
  const float L = 2.0f;
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(L));
  auto tracer = baker::Tracer::create(scene, sky);
  ASSERT_TRUE(tracer.ok()) << tracer.error().message;
  const baker::ProbeTrace t = tracer->trace_probe({0.3f, 1.0f, -0.2f}, 2048, 3, 7);
  // A plane of half-size S seen from height h hides all of the lower hemisphere except a
  // solid angle of about 2 pi h / S near the horizon: corrections of ~1e-3 here.
  const double tol = 0.01 * kPi * L;
  EXPECT_NEAR(irradiance(t.radiance, {0, 1, 0}), kPi * L, tol);
  EXPECT_NEAR(irradiance(t.radiance, {1, 0, 0}), kPi * L / 2, tol);
  EXPECT_NEAR(irradiance(t.radiance, {0, 0, -1}), kPi * L / 2, tol);
  EXPECT_NEAR(irradiance(t.radiance, {0, -1, 0}), 0.0, tol);
  EXPECT_EQ(t.back_face_fraction, 0.0f);
  EXPECT_NEAR(t.hit_fraction, 0.5, 0.01);
}

TEST(BakerTracer, CieOvercastIrradianceFacingUp) {
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));
  const float LZ = 3.0f;
  const baker::Sky sky = baker::Sky::cie_overcast(LZ);
  EXPECT_FLOAT_EQ(sky.radiance({0, 1, 0}).x, LZ);
  EXPECT_FLOAT_EQ(sky.radiance({1, 0, 0}).x, LZ / 3.0f);
  EXPECT_EQ(sky.radiance({0, -0.5f, std::sqrt(0.75f)}).x, 0.0f);
  auto tracer = baker::Tracer::create(scene, sky);
  ASSERT_TRUE(tracer.ok());
  const baker::ProbeTrace t = tracer->trace_probe({0, 1, 0}, 4096, 2, 3);
  // Integral of LZ (1 + 2 cos) / 3 cos over the hemisphere = 7 pi LZ / 9. SH3 truncation of
  // this smooth radiance changes the irradiance by less than 2 %.
  EXPECT_NEAR(irradiance(t.radiance, {0, 1, 0}), 7.0 * kPi * LZ / 9.0, 0.02 * 7.0 * kPi * LZ / 9.0);
}

TEST(BakerTracer, SealedRoomIsDark) {
  baker::Scene scene;
  test::add_ground(scene, 100.0f, glm::vec3(0.5f));
  test::add_sealed_room(scene, {0, 0.2f, 0}, {4, 3, 4}, 0.2f, glm::vec3(0.9f));
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)));
  ASSERT_TRUE(tracer.ok());
  for (glm::vec3 p : {glm::vec3(2, 1.5f, 2), glm::vec3(0.1f, 0.3f, 0.1f), glm::vec3(3.9f, 2.9f, 3.95f)}) {
    const baker::ProbeTrace t = tracer->trace_probe(p, 512, 4, 11);
    for (int i = 0; i < codec::kSh3Count; ++i) EXPECT_EQ(t.radiance.c[i], glm::vec3(0.0f)) << "coefficient " << i;
    EXPECT_EQ(t.hit_fraction, 1.0f);
    EXPECT_EQ(t.back_face_fraction, 0.0f);  // the room's inner faces look inwards
  }
  // Outside the room, the sky is there.
  const baker::ProbeTrace out = tracer->trace_probe({-2, 1, 2}, 512, 2, 11);
  EXPECT_GT(irradiance(out.radiance, {0, 1, 0}), 2.0f);
}

TEST(BakerTracer, BackFacesAreDetectedInsideASolid) {
  baker::Scene scene;
  test::add_box(scene, {0, 0, 0}, {2, 2, 2}, glm::vec3(0.5f), true);
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)));
  ASSERT_TRUE(tracer.ok());
  const baker::ProbeTrace t = tracer->trace_probe({1, 1, 1.8f}, 256, 1, 5);
  EXPECT_EQ(t.back_face_fraction, 1.0f);
  EXPECT_NEAR(t.nearest_back_face, 0.2f, 0.01f);
  EXPECT_GT(t.nearest_back_face_dir.z, 0.9f);
}

// ---- An independent reference: brute-force Moller-Trumbore over every triangle, its own SH basis
// (spec/lighting.md 2), its own random numbers; shares nothing with the baker but the scene.
struct RefTri {
  glm::dvec3 a, b, c, n;
  double albedo;
};

struct RefHit {
  bool hit = false;
  double t = 0;
  int tri = -1;
};

RefHit ref_intersect(const std::vector<RefTri>& tris, glm::dvec3 o, glm::dvec3 d) {
  RefHit best;
  best.t = 1e300;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const RefTri& T = tris[i];
    const glm::dvec3 e1 = T.b - T.a, e2 = T.c - T.a;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-14) continue;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - T.a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0 || u > 1) continue;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0 || u + v > 1) continue;
    const double t = glm::dot(e2, q) * inv;
    if (t > 1e-9 && t < best.t) {
      best.hit = true;
      best.t = t;
      best.tri = static_cast<int>(i);
    }
  }
  return best;
}

std::array<double, 9> ref_basis(glm::dvec3 d) {
  const double x = d.x, y = d.y, z = d.z;
  return {0.282095, -0.488603 * y, 0.488603 * z, -0.488603 * x, 1.092548 * x * y,
          -1.092548 * y * z, 0.315392 * (3 * z * z - 1), -1.092548 * x * z, 0.546274 * (x * x - y * y)};
}

TEST(BakerTracer, WindowRoomMatchesBruteForceReference) {
  baker::Scene scene;
  test::add_window_room(scene, glm::vec3(0.6f));
  const float L = 1.0f;
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(L));
  const unsigned bounces = 2;
  std::vector<RefTri> tris;
  for (const auto& m : scene.meshes) {
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      RefTri T{glm::dvec3(m.positions[m.indices[3 * t]]), glm::dvec3(m.positions[m.indices[3 * t + 1]]),
               glm::dvec3(m.positions[m.indices[3 * t + 2]]), {}, m.albedo_factor.x};
      T.n = glm::normalize(glm::cross(T.b - T.a, T.c - T.a));
      tris.push_back(T);
    }
  }
  auto tracer = baker::Tracer::create(scene, sky);
  ASSERT_TRUE(tracer.ok());
  const glm::dvec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const double A[9] = {kPi, 2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4, kPi / 4, kPi / 4, kPi / 4, kPi / 4};
  for (glm::dvec3 probe : {glm::dvec3(2.0, 1.5, 2.0), glm::dvec3(3.2, 1.2, 1.0)}) {
    // Reference: N independent uniform-sphere paths; per-ray contributions to E(n) give the
    // sample variance, so the tolerance is the Monte Carlo error itself.
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const int N = 40000;
    std::vector<double> sum(6, 0.0), sum2(6, 0.0);
    for (int i = 0; i < N; ++i) {
      const double z = 1 - 2 * U(rng), phi = 2 * kPi * U(rng), r = std::sqrt(std::max(0.0, 1 - z * z));
      const glm::dvec3 d0(r * std::cos(phi), r * std::sin(phi), z);
      glm::dvec3 o = probe, d = d0;
      double thr = 1.0, radiance = 0.0;
      for (unsigned b = 0;; ++b) {
        const RefHit h = ref_intersect(tris, o, d);
        if (!h.hit) {
          radiance += thr * L;
          break;
        }
        if (b >= bounces) break;
        glm::dvec3 n = tris[h.tri].n;
        if (glm::dot(n, d) > 0) n = -n;
        thr *= tris[h.tri].albedo;
        o = o + d * h.t + n * 1e-7;
        // cosine-weighted direction about n
        const double r1 = U(rng), r2 = U(rng);
        const glm::dvec3 t = glm::normalize(std::abs(n.x) > 0.5 ? glm::cross(n, glm::dvec3(0, 1, 0)) : glm::cross(n, glm::dvec3(1, 0, 0)));
        const glm::dvec3 bt = glm::cross(n, t);
        d = glm::normalize(t * (std::sqrt(r1) * std::cos(2 * kPi * r2)) + bt * (std::sqrt(r1) * std::sin(2 * kPi * r2)) +
                           n * std::sqrt(1 - r1));
      }
      const auto y = ref_basis(d0);
      for (int k = 0; k < 6; ++k) {
        const auto yn = ref_basis(normals[k]);
        double e = 0;
        for (int c = 0; c < 9; ++c) e += A[c] * y[c] * yn[c];
        const double contribution = 4 * kPi * radiance * e;
        sum[k] += contribution;
        sum2[k] += contribution * contribution;
      }
    }
    const baker::ProbeTrace t = tracer->trace_probe(glm::vec3(probe), 16384, bounces, 99);
    for (int k = 0; k < 6; ++k) {
      const double mean = sum[k] / N;
      const double se_ref = std::sqrt(std::max(0.0, sum2[k] / N - mean * mean) / N);
      // The baker's 16384 stratified rays have at most the error of 16384 independent ones.
      const double se_baker = se_ref * std::sqrt(double(N) / 16384.0);
      const double got = irradiance(t.radiance, glm::vec3(normals[k]));
      EXPECT_NEAR(got, mean, 4.0 * std::hypot(se_ref, se_baker) + 1e-4)
          << "probe (" << probe.x << ", " << probe.y << ", " << probe.z << ") normal " << k;
    }
  }
}

TEST(BakerTracer, AlbedoTextureIsSampledAtTheHitUv) {
  // A white Lambertian plane under a uniform upper-hemisphere sky L reflects radiance L, so a
  // probe facing down sees E = pi L from it; a texture black on the u < 0.5 half (x < 0 here,
  // add_quad's uv (0,0) is the -x corner) halves that.
  const float L = 1.0f;
  for (int variant = 0; variant < 3; ++variant) {
    baker::Scene scene;
    test::add_ground(scene, 1000.0f, glm::vec3(1.0f));
    baker::AlbedoTexture tex;
    tex.width = 2;
    tex.height = 1;
    const glm::vec3 left = variant == 1 ? glm::vec3(1.0f) : glm::vec3(0.0f);
    const glm::vec3 right = variant == 2 ? glm::vec3(0.0f) : glm::vec3(1.0f);
    tex.texels = {left, right};
    scene.textures.push_back(tex);
    scene.meshes[0].albedo_texture = 0;
    // Sky only above the horizon, so the plane's brightness comes from one bounce.
    auto tracer = baker::Tracer::create(scene, baker::Sky::cie_overcast(1.0f));
    ASSERT_TRUE(tracer.ok());
    const baker::ProbeTrace t = tracer->trace_probe({0, 1, 0}, 4096, 1, 21);
    // Radiance of the lit white plane: E_sky / pi = 7 LZ / 9.
    const double white = kPi * 7.0 / 9.0;
    const double expect = variant == 0 ? white / 2 : (variant == 1 ? white : 0.0);
    EXPECT_NEAR(irradiance(t.radiance, {0, -1, 0}), expect, 0.03 * white) << "variant " << variant;
  }
  (void)L;
}

TEST(BakerTracer, SurfaceHemisphereSeesOnlyTheUpperSide) {
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)));
  ASSERT_TRUE(tracer.ok());
  std::uint64_t rays = 0;
  const codec::Sh3Rgb sh = tracer->trace_surface({0, 0, 0}, {0, 1, 0}, 1024, 2, 4, &rays);
  EXPECT_EQ(rays, 1024u);  // nothing above a black plane: every ray escapes at once
  // Upper hemisphere of radiance 1: irradiance pi at the normal, pi/2 sideways.
  EXPECT_NEAR(irradiance(sh, {0, 1, 0}), kPi, 0.01 * kPi);
  EXPECT_NEAR(irradiance(sh, {1, 0, 0}), kPi / 2, 0.01 * kPi);
}

TEST(BakerTracer, StreamsAreDeterministicAndDistinct) {
  std::vector<glm::vec3> a(64), b(64), c(64);
  baker::stratified_sphere(64, baker::stream_id(1, 1, 5), a);
  baker::stratified_sphere(64, baker::stream_id(1, 1, 5), b);
  baker::stratified_sphere(64, baker::stream_id(1, 1, 6), c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  glm::vec3 mean(0.0f);
  for (const auto& d : a) {
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
    mean += d / 64.0f;
  }
  EXPECT_LT(glm::length(mean), 0.05f);  // stratified: nearly balanced
}

/// Keeps every ray it is handed (single-threaded tests only).
class KeepRays final : public baker::RayRecorder {
 public:
  std::vector<std::string> phases;
  std::vector<baker::TracedRay> rays;
  void begin_phase(std::string_view name) override { phases.emplace_back(name); }
  void record(std::span<const baker::TracedRay> r) override { rays.insert(rays.end(), r.begin(), r.end()); }
};

bool same_sh(const codec::Sh3Rgb& a, const codec::Sh3Rgb& b) {
  return std::memcmp(a.c.data(), b.c.data(), sizeof(a.c)) == 0;  // NOLINT(bugprone-suspicious-memory-comparison): the test asserts identical bytes
}

TEST(BakerRayRecorder, SeesEveryRayAndChangesNothing) {
  baker::Scene scene;
  test::add_ground(scene, 50.0f, glm::vec3(0.5f));
  test::add_window_room(scene, glm::vec3(0.7f));
  auto tracer = baker::Tracer::create(scene, baker::Sky::cie_overcast(1.0f));
  ASSERT_TRUE(tracer.ok());
  const glm::vec3 p(2.0f, 1.2f, 2.0f);
  const baker::ProbeTrace plain = tracer->trace_probe(p, 64, 3, 11);
  std::uint64_t surface_plain_rays = 0;
  const codec::Sh3Rgb surface_plain = tracer->trace_surface({1, 0.0f, 1}, {0, 1, 0}, 32, 2, 12, &surface_plain_rays);

  KeepRays keep;
  tracer->set_ray_recorder(&keep);
  const baker::ProbeTrace recorded = tracer->trace_probe(p, 64, 3, 11);
  ASSERT_EQ(keep.rays.size(), recorded.rays);
  // The primary rays come first, from p along the probe's stratified directions, unbounded.
  std::vector<glm::vec3> dirs(64);
  baker::stratified_sphere(64, 11, dirs);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(keep.rays[i].origin, p);
    EXPECT_EQ(keep.rays[i].dir, dirs[i]);
    EXPECT_EQ(keep.rays[i].tnear, 0.0f);
    EXPECT_TRUE(std::isinf(keep.rays[i].tfar));
  }
  EXPECT_GT(recorded.rays, 64u);  // bounces inside the room
  keep.rays.clear();
  std::uint64_t surface_rays = 0;
  const codec::Sh3Rgb surface = tracer->trace_surface({1, 0.0f, 1}, {0, 1, 0}, 32, 2, 12, &surface_rays);
  EXPECT_EQ(keep.rays.size(), surface_rays);
  tracer->set_ray_recorder(nullptr);

  EXPECT_TRUE(same_sh(plain.radiance, recorded.radiance));
  EXPECT_EQ(plain.rays, recorded.rays);
  EXPECT_TRUE(same_sh(surface_plain, surface));
  EXPECT_EQ(surface_plain_rays, surface_rays);
}

TEST(BakerTracer, BatchedClosestHitsEqualSingleRays) {
  // closest_distances casts its rays as one Embree stream; Tracer::intersect one by one. Both
  // must give the same distances, bit for bit (the bake's bytes depend on it).
  baker::Scene scene;
  test::add_ground(scene, 50.0f, glm::vec3(0.5f));
  test::add_window_room(scene, glm::vec3(0.7f));
  test::add_box(scene, {-3, 0, -3}, {-1, 2.5f, -0.5f}, glm::vec3(0.4f), true);
  auto tracer = baker::Tracer::create(scene, baker::Sky::uniform(glm::vec3(1.0f)));
  ASSERT_TRUE(tracer.ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-4.0f, 6.0f);
  std::size_t hits = 0;
  for (int probe = 0; probe < 40; ++probe) {
    const glm::vec3 p(u(rng), std::abs(u(rng)) * 0.5f + 0.05f, u(rng));
    for (std::uint32_t n : {1u, 7u, 64u, 333u}) {
      std::vector<glm::vec3> dirs(n);
      baker::stratified_sphere(n, baker::stream_id(3, 1, static_cast<std::uint64_t>(probe)), dirs);
      std::vector<float> batched(n);
      const float max_distance = 6.0f;
      tracer->closest_distances(p, dirs, max_distance, batched);
      for (std::uint32_t i = 0; i < n; ++i) {
        const baker::RayHit h = tracer->intersect(p, dirs[i], max_distance);
        const float single = h.hit ? std::min(h.t, max_distance) : max_distance;
        hits += h.hit ? 1 : 0;
        ASSERT_EQ(std::memcmp(&batched[i], &single, sizeof(float)), 0) << "probe "  // NOLINT(bugprone-suspicious-memory-comparison): the test asserts identical bytes
                << probe << " ray " << i << " of " << n;
      }
    }
  }
  EXPECT_GT(hits, 1000u);
}

TEST(BakerTracer, DirectionOrderKeyStartsWithTheOctant) {
  const std::uint32_t px = baker::direction_order_key(glm::normalize(glm::vec3(1, 1, 1)));
  const std::uint32_t nx = baker::direction_order_key(glm::normalize(glm::vec3(-1, 1, 1)));
  const std::uint32_t nz = baker::direction_order_key(glm::normalize(glm::vec3(1, 1, -1)));
  EXPECT_EQ(px >> 20, 0u);
  EXPECT_EQ(nx >> 20, 1u);
  EXPECT_EQ(nz >> 20, 4u);
  // Neighbours within an octant are closer in key than directions across the octant.
  const std::uint32_t near = baker::direction_order_key(glm::normalize(glm::vec3(1, 1.01f, 1)));
  const std::uint32_t far = baker::direction_order_key(glm::normalize(glm::vec3(1, 0.05f, 0.02f)));
  EXPECT_LT(near > px ? near - px : px - near, far > px ? far - px : px - far);
  EXPECT_EQ(baker::direction_order_key(glm::vec3(0.0f)), 0u);
}

}  // namespace
