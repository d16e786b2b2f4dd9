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

}  // namespace
