// runtime::shadow_surroundings (an object's shadow on its surroundings, as its atlas corners see
// them): against the view factor of a square in closed form, against a brute-force integral over
// the exact geometry of a box on a floor, and where it must change nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>
#include <overcast/runtime/surroundings.hpp>

namespace rt = overcast::runtime;
namespace oc = overcast::codec;

namespace {

constexpr float kPi = oc::kPi;
constexpr float kMaxDistance = 16.0f;
constexpr float kFloorAlbedo = 0.5f;

// Radiance 1 in every direction (exact in SH3: the constant band only).
oc::Sh3Rgb constant_radiance(float l) {
  oc::Sh3Rgb s{};
  s.c[0] = glm::vec3(l / 0.28209479177387814f);
  return s;
}

// View factor from a point to a parallel rectangle of sides a x b whose corner lies straight
// above it at height h (the textbook closed form).
double corner_view_factor(double a, double b, double h) {
  const double x = a / h, y = b / h;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2.0 * M_PI);
}

// Whether the ray passes through the box's inside (by more than 0.1 mm): a ray from a point on
// a face's plane along the face, or out of it, does not.
bool ray_meets_box(const rt::Obb& box, const glm::vec3& o, const glm::vec3& v) {
  float s0 = 0.0f, s1 = 1e30f;
  for (int a = 0; a < 3; ++a) {
    const float lo = box.center[a] - box.half_extents[a], hi = box.center[a] + box.half_extents[a];
    if (std::abs(v[a]) < 1e-12f) {
      if (o[a] < lo || o[a] > hi) return false;
      continue;
    }
    float ta = (lo - o[a]) / v[a], tb = (hi - o[a]) / v[a];
    if (ta > tb) std::swap(ta, tb);
    s0 = std::max(s0, ta);
    s1 = std::min(s1, tb);
  }
  return s1 - s0 > 1e-4f;
}

TEST(ShadowSurroundings, LightThroughASquareIsItsViewFactor) {
  // A thin square slab straight above a floor point, under uniform light; a black object: f is
  // the view factor of its underside.
  for (const auto& [half, height] : std::array<std::pair<float, float>, 3>{{{0.5f, 0.5f}, {0.5f, 1.0f}, {1.0f, 0.5f}}}) {
    rt::Obb slab;
    slab.center = {0.0f, height + 1e-3f, 0.0f};
    slab.half_extents = {half, 1e-3f, half};
    const double want = 4.0 * corner_view_factor(half, half, height);
    const glm::vec3 f = rt::detail::light_through_box(slab, {0, 0, 0}, {0, 1, 0}, constant_radiance(1.0f), {}, 0.0f);
    EXPECT_NEAR(f.x, want, 0.03) << "half " << half << " height " << height;
    EXPECT_EQ(f.x, f.y);
    // A grey object reflects back half of the light it receives from the same sky.
    const glm::vec3 g =
        rt::detail::light_through_box(slab, {0, 0, 0}, {0, 1, 0}, constant_radiance(1.0f), constant_radiance(1.0f), 0.5f);
    EXPECT_NEAR(g.x, 0.5f * f.x, 1e-5f);
    // Turned away from it, the point sees none of it.
    EXPECT_EQ(rt::detail::light_through_box(slab, {0, 0, 0}, {0, -1, 0}, constant_radiance(1.0f), {}, 0.0f).x, 0.0f);
  }
}

// Probes over an infinite floor at y = 0 (albedo kFloorAlbedo) under a uniform sky of radiance 1:
// the radiance is 1 above the horizon and kFloorAlbedo below, at every probe; the occlusion
// records are fitted to the exact ray-floor distances.
struct Floor {
  std::vector<overcast::format::ProbePosition> positions;
  std::vector<oc::ProbeShRecord> sh;
  std::vector<oc::OcclusionRecord> occlusion;
  rt::ProbeData data() const { return {positions, sh, occlusion, kMaxDistance}; }

  explicit Floor(bool records) {
    oc::Sh3Rgb field{};
    constexpr std::uint32_t kN = 20000;
    for (std::uint32_t i = 0; i < kN; ++i) {
      const glm::vec3 d = oc::sf_direction(i, kN);
      oc::sh3_accumulate(field, d, glm::vec3(d.y > 0.0f ? 1.0f : kFloorAlbedo), 4.0f * kPi / kN);
    }
    std::vector<glm::vec3> dirs;
    for (std::uint32_t i = 0; i < 512; ++i) dirs.push_back(oc::sf_direction(i, 512));
    for (int ix = -3; ix <= 3; ++ix)
      for (int iz = -3; iz <= 3; ++iz)
        for (float y : {0.5f, 1.5f}) {
          overcast::format::ProbePosition p;
          p.position[0] = static_cast<float>(ix);
          p.position[1] = y;
          p.position[2] = static_cast<float>(iz);
          positions.push_back(p);
          sh.push_back(oc::encode_probe_sh(field));
          if (!records) continue;
          std::vector<float> dist;
          dist.reserve(dirs.size());
          for (const glm::vec3& d : dirs) dist.push_back(d.y < 0.0f ? std::min(kMaxDistance, y / -d.y) : kMaxDistance);
          occlusion.push_back(oc::encode_occlusion(oc::fit_occlusion(dirs, dist, kMaxDistance), kMaxDistance));
        }
  }

  // A corner of `box` as the atlas evaluates it, with and without the shadow.
  std::pair<oc::Sh3Rgb, oc::Sh3Rgb> corner(const rt::Obb& box, const glm::vec3& c, float albedo) const {
    rt::WeightOptions o;
    o.visibility_from = box.center;
    rt::NeighborList near;
    rt::nearest_probes_linear(positions, 0, c, near);
    const rt::ProbeWeights w = rt::probe_weights(data(), near.items(), c, glm::normalize(c - box.center), o);
    const oc::Sh3Rgb plain = rt::blend_probes(data(), w);
    return {plain, rt::shadow_surroundings(data(), near.items(), w, rt::kStaticNormalBias, box, c, plain, albedo)};
  }
};

// Brute force over the exact geometry (a black box on the floor, the sky above): irradiance at
// point c with normal n, from the sky where it is seen and from the floor, whose radiance is
// kFloorAlbedo times the share of its sky the box leaves it.
double exact_irradiance(const rt::Obb& box, const glm::vec3& c, const glm::vec3& n, bool with_box) {
  constexpr std::uint32_t kOuter = 4096, kInner = 2048;
  double e = 0.0;
  for (std::uint32_t i = 0; i < kOuter; ++i) {
    const glm::vec3 w = oc::sf_direction(i, kOuter);
    const float cosine = glm::dot(n, w);
    if (cosine <= 0.0f) continue;
    if (with_box && ray_meets_box(box, c + 1e-4f * w, w)) continue;  // the box itself: black
    double l = 1.0;
    if (w.y < 0.0f) {
      const glm::vec3 p = c + (c.y / -w.y) * w;
      double seen = 0.0, all = 0.0;
      for (std::uint32_t j = 0; j < kInner; ++j) {
        const glm::vec3 v = oc::sf_direction(j, kInner);
        if (v.y <= 0.0f) continue;
        all += v.y;
        if (!(with_box && ray_meets_box(box, p + glm::vec3(0, 1e-4f, 0), v))) seen += v.y;
      }
      l = kFloorAlbedo * seen / all;
    }
    e += l * cosine * 4.0 * M_PI / kOuter;
  }
  return e;
}

TEST(ShadowSurroundings, BoxOnAFloorTakesTheLightItsShadowTakes) {
  const Floor floor(true);
  rt::Obb box;
  box.center = {0.2f, 0.3f, -0.1f};
  box.half_extents = {0.3f, 0.3f, 0.3f};
  struct Query {
    glm::vec3 corner, normal;
  };
  // Faces at a top and a bottom corner: side faces and the underside.
  const Query queries[] = {{{0.5f, 0.6f, 0.2f}, {1, 0, 0}},
                           {{0.5f, 0.6f, 0.2f}, {0, 0, 1}},
                           {{-0.1f, 0.0f, -0.4f}, {-1, 0, 0}},
                           {{-0.1f, 0.0f, -0.4f}, {0, -1, 0}}};
  // The 8-byte records place the floor coarsely (a probe 0.5 m above it fits a cube of depths
  // 0.26 down and 1.5 to the sides), so each face's figure is approximate: today 1.51, 1.85,
  // 0.45 and 0.75 of the exact shadow, 0.75 of their sum. Bars: each within [0.4, 2] of the
  // exact one, the sum within 35%.
  double sum_ours = 0.0, sum_exact = 0.0;
  for (const Query& q : queries) {
    const auto [plain, shadowed] = floor.corner(box, q.corner, 0.0f);
    const double ours_plain = rt::irradiance(plain, q.normal).y, ours = rt::irradiance(shadowed, q.normal).y;
    const double open = exact_irradiance(box, q.corner, q.normal, false);
    const double exact = exact_irradiance(box, q.corner, q.normal, true);
    std::printf("corner (%.1f %.1f %.1f) n (%g %g %g): exact %.4f -> %.4f, ours %.4f -> %.4f\n", q.corner.x, q.corner.y,
                q.corner.z, q.normal.x, q.normal.y, q.normal.z, open, exact, ours_plain, ours);
    ASSERT_GT(open - exact, 0.01 * open) << "the box must shadow what this face sees";
    // The light the shadow takes, against the exact one.
    EXPECT_GT(ours_plain - ours, 0.4 * (open - exact));
    EXPECT_LT(ours_plain - ours, 2.0 * (open - exact));
    sum_ours += ours_plain - ours;
    sum_exact += open - exact;
  }
  EXPECT_NEAR(sum_ours, sum_exact, 0.35 * sum_exact);
}

TEST(ShadowSurroundings, NothingChangesWithoutSurfacesOrRecords) {
  rt::Obb box;
  box.center = {0.2f, 0.3f, -0.1f};
  box.half_extents = {0.3f, 0.3f, 0.3f};
  const glm::vec3 c = box.center + box.half_extents;
  // Without records there is no geometry to place the surroundings.
  const Floor bare(false);
  const auto [plain, shadowed] = bare.corner(box, c, 0.5f);
  for (int i = 0; i < oc::kSh3Count; ++i) EXPECT_EQ(plain.c[i], shadowed.c[i]);
  // High in the open sky, every direction escapes: nothing to shadow.
  const Floor floor(true);
  rt::Obb high = box;
  high.center.y += 200.0f;
  std::vector<overcast::format::ProbePosition> far = floor.positions;
  for (auto& p : far) p.position[1] += 200.0f;
  rt::ProbeData sky{far, floor.sh, {}, kMaxDistance};
  std::vector<oc::OcclusionRecord> open(floor.occlusion.size());
  oc::OcclusionFit escaped;
  escaped.depth.fill(kMaxDistance);
  for (auto& r : open) r = oc::encode_occlusion(escaped, kMaxDistance);
  sky.occlusion = open;
  rt::NeighborList near;
  const glm::vec3 c_high = high.center + high.half_extents;
  rt::nearest_probes_linear(far, 0, c_high, near);
  const rt::ProbeWeights w = rt::probe_weights(sky, near.items(), c_high, {1, 0, 0});
  const oc::Sh3Rgb r = rt::blend_probes(sky, w);
  const oc::Sh3Rgb s = rt::shadow_surroundings(sky, near.items(), w, rt::kStaticNormalBias, high, c_high, r);
  for (int i = 0; i < oc::kSh3Count; ++i) EXPECT_EQ(r.c[i], s.c[i]);
}

}  // namespace
