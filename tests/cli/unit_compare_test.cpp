// compare_images (tools_compare.hpp) on images whose figures follow in closed form.
#include <gtest/gtest.h>

#include <vector>

#include "tools_compare.hpp"

namespace overcast::tools {
namespace {

std::vector<float> image(std::uint32_t w, std::uint32_t h, float value, float alpha = 1.0f) {
  std::vector<float> px(static_cast<std::size_t>(w) * h * 4);
  for (std::size_t i = 0; i < px.size(); i += 4) px[i] = px[i + 1] = px[i + 2] = value, px[i + 3] = alpha;
  return px;
}

TEST(CompareImages, IdenticalImagesHaveNoError) {
  const auto a = image(16, 8, 0.3f);
  CompareResult r;
  std::string err;
  ASSERT_TRUE(compare_images({16, 8, a}, {16, 8, a}, {}, r, err)) << err;
  EXPECT_EQ(r.compared, 128u);
  EXPECT_EQ(r.coverage_mismatch, 0u);
  EXPECT_DOUBLE_EQ(r.bias, 0.0);
  EXPECT_DOUBLE_EQ(r.mean_relative, 0.0);
  EXPECT_DOUBLE_EQ(r.block_relative, 0.0);
  EXPECT_EQ(r.over_tolerance, 0u);
  EXPECT_NEAR(r.mean_reference, 0.3, 1e-6);  // grey: luminance = value
}

TEST(CompareImages, TwiceTooBrightIsBiasOneAndErrorOne) {
  const auto ours = image(16, 16, 0.8f), ref = image(16, 16, 0.4f);
  CompareResult r;
  std::string err;
  ASSERT_TRUE(compare_images({16, 16, ours}, {16, 16, ref}, {}, r, err));
  EXPECT_NEAR(r.bias, 1.0, 1e-6);
  EXPECT_NEAR(r.mean_relative, 1.0, 1e-6);
  EXPECT_NEAR(r.block_relative, 1.0, 1e-6);
  EXPECT_NEAR(r.max_block_relative, 1.0, 1e-6);
  EXPECT_EQ(r.over_tolerance, 256u);
  EXPECT_EQ(r.dark_blocks, 0u);  // nothing in the reference is below 5% of its lit level (its 90th-percentile block)
}

TEST(CompareImages, LeakIsTheExcessWhereTheReferenceIsDark) {
  // Left half of the reference black, right half 1; ours 0.1 on the left, 1 on the right.
  const std::uint32_t w = 16, h = 8;
  auto ref = image(w, h, 1.0f), ours = image(w, h, 1.0f);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w / 2; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 4;
      ref[i] = ref[i + 1] = ref[i + 2] = 0.0f;
      ours[i] = ours[i + 1] = ours[i + 2] = 0.1f;
    }
  CompareOptions opt;
  opt.lit = 1.0;
  CompareResult r;
  std::string err;
  ASSERT_TRUE(compare_images({w, h, ours}, {w, h, ref}, opt, r, err));
  EXPECT_EQ(r.dark_blocks, 1u);  // blocks are 8x8: one dark, one lit
  EXPECT_NEAR(r.leak, 0.1, 1e-6);
  EXPECT_NEAR(r.leak_ratio, 0.1, 1e-6);
  EXPECT_EQ(r.worst_leak_x, 0u);
  // Relative errors divide by max(r, 5% of the reference mean 0.5) on the black half.
  EXPECT_NEAR(r.mean_relative, 0.5 * (0.1 / 0.025), 1e-5);
}

// A view mostly inside a dim room (80% of the blocks at 0.03) with some open ground (20% at 1):
// its mean (0.224) sinks towards the room, so 5% of it (0.0112) finds no dark block and the leak
// was hidden ("0 over 0 dark blocks"). The default lit is the reference's 90th-percentile block,
// the open ground: the room's blocks are dark, and ours' +0.01 there is the leak.
TEST(CompareImages, DefaultLitIsTheLitSurfacesNotTheMean) {
  const std::uint32_t b = 8, w = 10 * b, h = b;  // 10 blocks in a row
  auto ref = image(w, h, 0.03f), ours = image(w, h, 0.04f);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 8 * b; x < w; ++x) {  // the last 2 blocks: the open ground, right in ours
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 4;
      ref[i] = ref[i + 1] = ref[i + 2] = 1.0f;
      ours[i] = ours[i + 1] = ours[i + 2] = 1.0f;
    }
  CompareResult r;
  std::string err;
  ASSERT_TRUE(compare_images({w, h, ours}, {w, h, ref}, {}, r, err));
  EXPECT_TRUE(r.lit_from_reference);
  EXPECT_NEAR(r.lit, 1.0, 1e-6);
  EXPECT_EQ(r.dark_blocks, 8u);
  EXPECT_NEAR(r.leak, 0.01, 1e-6);
  EXPECT_NEAR(r.leak_ratio, 0.01, 1e-6);
  // What the mean would have said: no dark block.
  CompareOptions by_mean;
  by_mean.lit = r.mean_reference;
  ASSERT_TRUE(compare_images({w, h, ours}, {w, h, ref}, by_mean, r, err));
  EXPECT_EQ(r.dark_blocks, 0u);
  EXPECT_FALSE(r.lit_from_reference);
}

TEST(CompareImages, CoverageMismatchAndBadInput) {
  const auto hit = image(4, 4, 0.5f), miss = image(4, 4, 0.0f, 0.0f);
  CompareResult r;
  std::string err;
  ASSERT_TRUE(compare_images({4, 4, hit}, {4, 4, miss}, {}, r, err));
  EXPECT_EQ(r.compared, 0u);
  EXPECT_EQ(r.coverage_mismatch, 16u);
  EXPECT_FALSE(compare_images({4, 4, hit}, {2, 8, hit}, {}, r, err));
  EXPECT_NE(err.find("sizes differ"), std::string::npos);
  EXPECT_FALSE(compare_images({4, 4, std::span<const float>(hit).first(10)}, {4, 4, hit}, {}, r, err));
  CompareOptions zero;
  zero.block = 0;
  EXPECT_FALSE(compare_images({4, 4, hit}, {4, 4, hit}, zero, r, err));
}

}  // namespace
}  // namespace overcast::tools
