// Vulkan against the CPU reference on the same scenes, with the Khronos validation layer on.
//
// Tolerance (documented here and in the module README): a pixel matches when every channel is
// within 2e-3 + 1% of the larger value. Both backends run the same float math, but lavapipe's
// rasterizer snaps vertices to 1/256 pixel and uses its own trilinear weights, so a pixel whose
// centre lies on a triangle edge, or whose cone sample lands on a texel boundary, can go either
// way: at most 1% of the pixels may be outliers or differ in coverage.
#include <gtest/gtest.h>

#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/runtime/lighting.hpp>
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

// A uniform sky has no band 1, so there is no dominant light to extract (closed form: colour 0,
// and irradiance pi L at every normal); in particular masking to the hemisphere around n must
// not invent one along n. So per pixel nothing is extracted, and on both backends the image
// with extraction is the image without it; and the backends agree.
TEST(VulkanVsCpu, UniformSkyExtractsNoLight) {
  const glm::vec3 sky(0.3f, 0.35f, 0.4f);
  const codec::ProbeShRecord record =
      codec::encode_probe_sh(test::sky_and_light(sky, {0, 1, 0}, glm::vec3(0.0f)));
  const codec::Sh3Rgb decoded = codec::decode_probe_sh(record);
  for (int i = 1; i < 9; ++i) EXPECT_EQ(decoded.c[i], glm::vec3(0.0f)) << "coefficient " << i;
  const glm::vec3 radiance = decoded.c[0] / 3.544907702f;  // the sky as stored: L = c0 / sqrt(4 pi)
  EXPECT_NEAR(radiance.x, sky.x, 0.01f * sky.x);
  EXPECT_EQ(codec::sh3_extract_dominant(decoded).color, glm::vec3(0.0f));
  for (const glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1),
                            glm::normalize(glm::vec3(1, 1, 1)), glm::normalize(glm::vec3(-0.3f, 0.2f, 0.9f))}) {
    const runtime::PixelShading p = runtime::shade_probe_lit(decoded, n);
    EXPECT_EQ(p.light.color, glm::vec3(0.0f)) << n.x << "," << n.y << "," << n.z;
    EXPECT_EQ(p.direct, glm::vec3(0.0f));
    EXPECT_EQ(p.irradiance, p.ambient);
    const glm::vec3 e = runtime::irradiance(decoded, n);  // unmasked: exactly pi L in SH3
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], codec::kPi * radiance[c], 1e-5f * codec::kPi) << c;
  }

  Scene s = test::showcase_scene();
  const ProbeRecords& old = s.lighting.records;
  std::vector<codec::ProbeShRecord> uniform(old.sh.size(), record);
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

  OVERCAST_VULKAN_OR_SKIP(gpu);
  auto cpu = make_cpu_renderer();
  ASSERT_TRUE(cpu->set_scene(s).ok());
  ASSERT_TRUE(gpu->set_scene(s).ok());
  // Hybrid vertex lighting off in both: its directional part is cone-shadowed along the dominant
  // direction of the masked radiance whenever the dominant feature is on, light or no light
  // (cpu_renderer.cpp, shade.comp), which is not the extraction this test is about.
  auto with_f = Features::parse("-hybrid"), without_f = Features::parse("-hybrid,-dominant");
  ASSERT_TRUE(with_f.ok() && without_f.ok());
  req.features = *with_f;
  RenderRequest without = req;
  without.features = *without_f;
  auto cpu_with = cpu->render(req), cpu_without = cpu->render(without);
  auto gpu_with = gpu->render(req), gpu_without = gpu->render(without);
  ASSERT_TRUE(cpu_with.ok() && cpu_without.ok() && gpu_with.ok() && gpu_without.ok());
  EXPECT_EQ(cpu_with->rgba, cpu_without->rgba) << "the CPU backend extracted a light from a uniform sky";
  const test::ImageDiff d = test::compare(*gpu_with, *gpu_without, kTolAbs, kTolRel);
  EXPECT_EQ(d.outliers + d.coverage_mismatch, 0u) << "the Vulkan backend extracted a light from a uniform sky";
  EXPECT_LE(d.max_abs, 1e-6) << "the Vulkan backend extracted a light from a uniform sky";
  EXPECT_EQ(validation_messages().size(), 0u);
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
