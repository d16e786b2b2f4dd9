// Vulkan against the CPU reference on the same scenes, with the Khronos validation layer on.
//
// Tolerance (documented here and in the module README): a pixel matches when every channel is
// within 2e-3 + 1% of the larger value. Both backends run the same float math, but lavapipe's
// rasterizer snaps vertices to 1/256 pixel and uses its own trilinear weights, so a pixel whose
// centre lies on a triangle edge, or whose cone sample lands on a texel boundary, can go either
// way: at most 1% of the pixels may be outliers or differ in coverage.
#include <gtest/gtest.h>

#include "overcast/codec/probe_record.hpp"
#include "test_scenes.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

constexpr double kTolAbs = 2e-3, kTolRel = 0.01, kMaxOutlierFraction = 0.01;

void expect_backends_agree(const Scene& scene, const RenderRequest& req, const char* what) {
  OVERCAST_VULKAN_OR_SKIP(gpu);
  auto cpu = make_cpu_renderer();
  ASSERT_TRUE(cpu->set_scene(scene).ok());
  auto ok = gpu->set_scene(scene);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  auto a = cpu->render(req);
  auto b = gpu->render(req);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  const test::ImageDiff d = test::compare(*a, *b, kTolAbs, kTolRel);
  std::size_t hit = 0;
  for (std::uint32_t y = 0; y < req.height; ++y)
    for (std::uint32_t x = 0; x < req.width; ++x) hit += a->alpha(x, y) > 0.5f;
  ASSERT_GT(hit, d.pixels / 4) << what << ": the scene should fill a good part of the image";
  const double bad = double(d.outliers + d.coverage_mismatch) / double(d.pixels);
  EXPECT_LE(bad, kMaxOutlierFraction) << what << ": " << d.outliers << " outliers, " << d.coverage_mismatch
                                      << " coverage mismatches of " << d.pixels;
  ::testing::Test::RecordProperty(std::string(what) + "_max_abs", std::to_string(d.max_abs));
  std::printf("[%s] max abs %.3g, mean abs %.3g, outliers %zu, coverage mismatches %zu of %zu (upload %s)\n", what,
              d.max_abs, d.mean_abs, d.outliers, d.coverage_mismatch, d.pixels, gpu->stats().upload_path.c_str());
  const auto messages = validation_messages();
  EXPECT_EQ(messages.size(), 0u) << (messages.empty() ? "" : messages.front());
}

TEST(VulkanVsCpu, ShowcaseAllFeatures) {
  RenderRequest req;
  req.camera = test::showcase_camera();
  req.width = 160;
  req.height = 120;
  expect_backends_agree(test::showcase_scene(), req, "showcase_all");
}

TEST(VulkanVsCpu, ShowcaseEachFeatureOff) {
  for (const char* off : {"-masking", "-dominant", "-dering", "-occlusion", "-hybrid", "-cone", "none"}) {
    RenderRequest req;
    req.camera = test::showcase_camera();
    req.width = 96;
    req.height = 72;
    auto f = Features::parse(off);
    ASSERT_TRUE(f.ok());
    req.features = *f;
    expect_backends_agree(test::showcase_scene(), req, off);
  }
}

TEST(VulkanVsCpu, PointLightAndNonSquareImage) {
  Scene s = test::showcase_scene();
  s.lighting.direct.kind = DirectLight::Kind::kPoint;
  s.lighting.direct.position = {0.8f, 1.6f, 1.2f};
  s.lighting.direct.irradiance = glm::vec3(3.0f);
  RenderRequest req;
  req.camera = test::showcase_camera();
  req.width = 123;
  req.height = 61;
  expect_backends_agree(s, req, "point_light");
}

TEST(VulkanVsCpu, UniformSkyExtractsNoLight) {
  Scene s = test::showcase_scene();
  const ProbeRecords& old = s.lighting.records;
  std::vector<codec::ProbeShRecord> uniform(
      old.sh.size(), codec::encode_probe_sh(test::sky_and_light(glm::vec3(0.3f, 0.35f, 0.4f), {0, 1, 0}, glm::vec3(0.0f))));
  ProbeRecords rec = own_probe_records({old.positions.begin(), old.positions.end()}, std::move(uniform),
                                       {old.occlusion.begin(), old.occlusion.end()}, old.occlusion_max_distance);
  rec.normal_bias = old.normal_bias;
  s.lighting.records = std::move(rec);
  s.lighting.direct.kind = DirectLight::Kind::kNone;
  RenderRequest req;
  req.camera = test::showcase_camera();
  req.width = 80;
  req.height = 60;
  expect_backends_agree(s, req, "uniform_sky");
}

TEST(VulkanVsCpu, StagingPathMatchesHostImport) {
  OVERCAST_VULKAN_OR_SKIP(imported, true, true);
  OVERCAST_VULKAN_OR_SKIP(staged, true, false);
  const Scene s = test::showcase_scene();
  ASSERT_TRUE(imported->set_scene(s).ok());
  ASSERT_TRUE(staged->set_scene(s).ok());
  EXPECT_EQ(staged->stats().upload_path, "staging");
  RenderRequest req;
  req.camera = test::showcase_camera();
  req.width = 64;
  req.height = 64;
  auto a = imported->render(req);
  auto b = staged->render(req);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->rgba, b->rgba) << "the upload path must not change a single bit";
  EXPECT_EQ(validation_messages().size(), 0u);
}

}  // namespace
}  // namespace overcast::vulkan
