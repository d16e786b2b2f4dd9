// runtime::probe_weights reads the records as ProbeData::occlusion_model says (codec::
// OcclusionModel; spec/records/occlusion.md, "The box reading"): two probes on the two sides of
// a 5 cm wall, records fitted to the wall's exact ray distances, a sample 5 cm past the wall
// seen 50 degrees off its normal from the near probe. The blend reading lets the probe across
// the wall light it (the leak beside thin walls); the box reading does not.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>
#include <overcast/runtime/lighting.hpp>

namespace rt = overcast::runtime;
namespace oc = overcast::codec;

namespace {

constexpr float kMaxDistance = 16.0f;
constexpr float kWallNear = 0.25f, kWallFar = 0.30f;  // the wall: x in [0.25, 0.30]

oc::ProbeShRecord constant_probe(float radiance) {
  oc::Sh3Rgb s{};
  s.c[0] = glm::vec3(radiance / 0.28209479177387814f);
  return oc::encode_probe_sh(s);
}

// The probe at x = px records its closest hits on the wall face it sees (open sky otherwise).
template <class Fit>
oc::OcclusionRecord wall_record(float px, Fit&& fit) {
  std::vector<glm::vec3> dirs;
  std::vector<float> dist;
  for (std::uint32_t i = 0; i < 256; ++i) {
    const glm::vec3 d = oc::sf_direction(i, 256);
    dirs.push_back(d);
    float t = kMaxDistance;
    if (px < kWallNear && d.x > 1e-6f) t = (kWallNear - px) / d.x;
    if (px > kWallFar && d.x < -1e-6f) t = (px - kWallFar) / -d.x;
    dist.push_back(std::min(t, kMaxDistance));
  }
  return oc::encode_occlusion(fit(dirs, dist, kMaxDistance), kMaxDistance);
}

TEST(OcclusionModel, TheBoxReadingKeepsAPointPastAThinWallOnItsSide) {
  const std::array<overcast::format::ProbePosition, 2> positions = {{{{0.0f, 0.0f, 0.0f}}, {{1.0f, 0.0f, 0.0f}}}};
  const std::array<oc::ProbeShRecord, 2> sh = {constant_probe(1.0f), constant_probe(0.0f)};  // lit outside, black inside
  const glm::vec3 q(kWallFar + 0.05f, (kWallFar + 0.05f) * std::tan(glm::radians(50.0f)), 0.0f);
  std::array<rt::ProbeNeighbor, 2> nb{};
  for (std::uint32_t i = 0; i < 2; ++i) {
    const glm::vec3 p(positions[i].position[0], positions[i].position[1], positions[i].position[2]);
    nb[i] = {i, glm::dot(q - p, q - p)};
  }
  ASSERT_LT(nb[0].distance2, nb[1].distance2);  // the lit probe across the wall is the nearer
  rt::WeightOptions plain;  // the reading alone, as static lookups use it
  plain.visible_group = false;
  const glm::vec3 n(-1.0f, 0.0f, 0.0f);  // facing the wall

  const std::array<oc::OcclusionRecord, 2> blend = {
      wall_record(0.0f, [](auto&&... a) { return oc::fit_occlusion(a...); }),
      wall_record(1.0f, [](auto&&... a) { return oc::fit_occlusion(a...); })};
  const rt::ProbeData with_blend{positions, sh, blend, kMaxDistance};
  const rt::ProbeWeights wb = rt::probe_weights(with_blend, nb, q, n, plain);
  ASSERT_EQ(wb.count, 2u);
  EXPECT_GT(wb.items[0].weight, 0.3f) << "the blend reading no longer leaks here: the test lost its point";

  const std::array<oc::OcclusionRecord, 2> box = {
      wall_record(0.0f, [](auto&&... a) { return oc::fit_occlusion_box(a...); }),
      wall_record(1.0f, [](auto&&... a) { return oc::fit_occlusion_box(a...); })};
  rt::ProbeData with_box{positions, sh, box, kMaxDistance};
  with_box.occlusion_model = oc::OcclusionModel::kBox;
  const rt::ProbeWeights wx = rt::probe_weights(with_box, nb, q, n, plain);
  ASSERT_EQ(wx.count, 2u);
  EXPECT_FALSE(wx.fallback);
  EXPECT_EQ(wx.items[0].weight, 0.0f);
  EXPECT_NEAR(wx.items[1].weight, 1.0f, 1e-6f);
  EXPECT_EQ(rt::irradiance(rt::blend_probes(with_box, wx), n), glm::vec3(0.0f));
  // The same box records read as the blend are another reading: the model is what decides.
  const rt::ProbeData box_as_blend{positions, sh, box, kMaxDistance};
  EXPECT_NE(rt::probe_weights(box_as_blend, nb, q, n, plain).items[0].weight, 0.0f);
}

// A point 5 cm past the wall whose 11 nearest probes all stand on the wall's lit side (as a
// corner in a room's corner whose nearest grid probes were outside), with its own side's
// probes farther: read as boxes, every near probe is hidden, and the point query takes the
// visible ones among the kProbeWideQuery nearest instead (point_probe_weights): black, as its
// side is. Static lookups (no visible group) and the blend reading do not widen.
TEST(OcclusionModel, APointWhoseNearProbesAreAllHiddenLooksFartherWithTheBoxReading) {
  std::vector<overcast::format::ProbePosition> positions;
  std::vector<oc::ProbeShRecord> sh;
  std::vector<oc::OcclusionRecord> box, blend;
  const auto add = [&](float x, float y, float z, float radiance) {
    positions.push_back({{x, y, z}});
    sh.push_back(constant_probe(radiance));
    box.push_back(wall_record(x, [](auto&&... a) { return oc::fit_occlusion_box(a...); }));
    blend.push_back(wall_record(x, [](auto&&... a) { return oc::fit_occlusion(a...); }));
  };
  for (int j = -1; j <= 1; ++j)  // the lit side: 12 probes within 0.8 m of the point
    for (int k = -1; k <= 1; ++k) add(0.0f, 0.4f * static_cast<float>(j), 0.4f * static_cast<float>(k), 1.0f);
  add(-0.3f, 0.0f, 0.0f, 1.0f);
  add(-0.3f, 0.4f, 0.0f, 1.0f);
  add(-0.3f, 0.0f, 0.4f, 1.0f);
  const std::size_t lit = positions.size();
  for (int j = -1; j <= 1; ++j)  // its own side, farther: 1.3 m and more
    for (int k = -1; k <= 1; ++k) add(1.65f, 0.5f * static_cast<float>(j), 0.5f * static_cast<float>(k), 0.0f);
  const glm::vec3 q(kWallFar + 0.05f, 0.0f, 0.0f);
  const auto nearest = [&](rt::NeighborList& out) { rt::nearest_probes_linear(positions, 0, q, out); };
  rt::NeighborList near(rt::kProbeQueryCount);
  nearest(near);
  for (const auto& nb : near.items()) ASSERT_LT(nb.probe, lit) << "the 11 nearest must all be across the wall";
  const glm::vec3 n(1.0f, 0.0f, 0.0f);  // facing away from the wall
  rt::ProbeData with_box{positions, sh, box, kMaxDistance};
  with_box.occlusion_model = oc::OcclusionModel::kBox;
  const rt::WeightOptions point;  // occlusion and the visible group: a dynamic object's lookup

  const rt::ProbeWeights first = rt::probe_weights(with_box, near.items(), q, n, point);
  EXPECT_LT(first.visible_share, rt::kWidenBelow);
  const rt::ProbeWeights w = rt::point_probe_weights(with_box, near.items(), nearest, q, n, point);
  EXPECT_TRUE(w.widened);
  EXPECT_FALSE(w.fallback);
  ASSERT_GT(w.count, 0u);
  float own = 0.0f;
  for (std::size_t i = 0; i < w.count; ++i) own += w.items[i].probe >= lit ? w.items[i].weight : 0.0f;
  EXPECT_NEAR(own, 1.0f, 1e-5f);
  EXPECT_EQ(rt::irradiance(rt::blend_probes(with_box, w), n), glm::vec3(0.0f));
  // Without the wide query the first weights stand: the lit side's probes, however faint.
  EXPECT_FALSE(rt::point_probe_weights(with_box, near.items(), {}, q, n, point).widened);

  rt::WeightOptions plain = point;  // a static lookup
  plain.visible_group = false;
  EXPECT_FALSE(rt::point_probe_weights(with_box, near.items(), nearest, q, n, plain).widened);
  const rt::ProbeData with_blend{positions, sh, blend, kMaxDistance};
  EXPECT_FALSE(rt::point_probe_weights(with_blend, near.items(), nearest, q, n, point).widened);
}

}  // namespace
