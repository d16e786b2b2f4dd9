// Vertex luminance record: exhaustive code round trips, the accuracy requirement over
// 1e-4..6e4, hand-derived golden bytes, decode safety, and the hybrid combination rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <overcast/codec/constants_vertex_luminance.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace oc = overcast::codec;

TEST(VertexLuminance, EveryCodeRoundTripsAndIsMonotonic) {
  float prev = -1.0f;
  for (std::uint32_t c = 0; c <= 0xFFFFu; ++c) {
    const float v = oc::decode_luminance_log16(static_cast<std::uint16_t>(c));
    ASSERT_TRUE(std::isfinite(v) && v >= 0.0f) << c;
    ASSERT_GT(v, prev) << c;
    ASSERT_EQ(oc::encode_luminance_log16(v), c) << c;
    // Closed form of the spec, evaluated independently in double.
    const double expect = c == 0 ? 0.0 : std::exp2((double(c) - 32768.0) / 2048.0);
    ASSERT_NEAR(v, expect, expect * 1e-7) << c;
    prev = v;
  }
}

TEST(VertexLuminance, RelativeErrorOverTheRequiredRange) {
  // Requirement: <= 0.2% over 1e-4..6e4. Design bound: half a code, 2^(1/4096) - 1.
  const double bound = std::exp2(1.0 / 4096.0) - 1.0;
  double worst = 0.0;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> e(std::log(1e-4), std::log(6e4));
  for (int i = 0; i < 1000000; ++i) {
    const float x = float(std::exp(e(rng)));
    const float y = oc::decode_luminance_log16(oc::encode_luminance_log16(x));
    worst = std::max(worst, std::abs(double(y) - x) / x);
  }
  EXPECT_LE(worst, bound + 3e-7);  // plus float rounding of the decoded value
  EXPECT_LE(worst, 2e-3);
  EXPECT_GT(worst, 0.9 * bound);  // the bound is tight, so the test sees the real quantizer
}

TEST(VertexLuminance, SpecialValuesFollowTheSpec) {
  EXPECT_EQ(oc::encode_luminance_log16(0.0f), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(-0.0f), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(-3.0f), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(NAN), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(-INFINITY), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(INFINITY), 0xFFFFu);
  EXPECT_EQ(oc::encode_luminance_log16(1e30f), 0xFFFFu);
  EXPECT_EQ(oc::encode_luminance_log16(1.0f), 32768u);
  EXPECT_EQ(oc::encode_luminance_log16(2.0f), 32768u + 2048u);
  EXPECT_EQ(oc::encode_luminance_log16(0.25f), 32768u - 4096u);
  EXPECT_EQ(oc::decode_luminance_log16(32768u + 2048u * 10u), 1024.0f);  // powers of two exact
  // Below the smallest code: nearest of 0 and code 1.
  const float lo = oc::decode_luminance_log16(1);
  EXPECT_NEAR(lo, oc::kVertexLuminanceMin, 1e-10f);
  EXPECT_EQ(oc::encode_luminance_log16(0.49f * lo), 0u);
  EXPECT_EQ(oc::encode_luminance_log16(0.51f * lo), 1u);
  EXPECT_EQ(oc::encode_luminance_log16(1e-30f), 0u);
  EXPECT_NEAR(oc::decode_luminance_log16(0xFFFFu), oc::kVertexLuminanceMax, 0.01f);
  EXPECT_GT(oc::kVertexLuminanceMax, 6e4f);
}

// The cosine of the combination rule per record version (spec/records/vertex_luminance.md):
// version 2 holds it, version 1 takes max(0, n.l); folding into version 1 keeps the sum.
TEST(VertexLuminance, CosinePerRecordVersionAndFolding) {
  ASSERT_EQ(oc::kVertexLuminanceRecordVersion, 2u);
  ASSERT_EQ(oc::kVertexLuminanceRecordVersionUnitCosine, 1u);
  for (float c : {-1.0f, -0.2f, 0.0f, 0.3f, 1.0f}) {
    EXPECT_EQ(oc::hybrid_cosine(2, c), 1.0f);
    EXPECT_EQ(oc::hybrid_cosine(1, c), std::max(0.0f, c));
  }
  EXPECT_EQ(oc::hybrid_cosine(1, std::nanf("")), 0.0f);
  const oc::VertexLuminance v{1.25f, 0.5f};
  const oc::VertexLuminance f = oc::vertex_luminance_as_version1(v);
  EXPECT_EQ(f.base, 1.75f);
  EXPECT_EQ(f.directional, 0.0f);
  // What the two renderings give: version 2 at full visibility == the folded version 1 anywhere.
  const glm::vec3 probe(0.7f, 0.5f, 0.2f);
  for (float c : {-0.5f, 0.0f, 0.4f, 1.0f}) {
    const glm::vec3 a = oc::combine_hybrid(v, oc::hybrid_cosine(2, c), probe);
    const glm::vec3 b = oc::combine_hybrid(f, oc::hybrid_cosine(1, c), probe);
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(a[k], b[k]);
    EXPECT_NEAR(oc::luminance(a), 1.75f, 1e-5f);
  }
}

// Golden bytes (versions 1 and 2 share them), derived by hand: code = 32768 + 2048 log2(x), base
// in bits 0-15.
TEST(VertexLuminance, GoldenBytesVersion1) {
  struct {
    float base, dir;
    std::uint32_t bits;
  } golden[] = {
      {0.0f, 0.0f, 0x00000000u},
      {1.0f, 0.0f, 0x00008000u},
      {0.0f, 1.0f, 0x80000000u},
      {2.0f, 0.5f, 0x78008800u},        // 32768+2048 = 0x8800, 32768-2048 = 0x7800
      {65536.0f, 1.0f / 65536.0f, 0x0000FFFFu | (1u << 16)},  // over max clamps; see below
  };
  // 2^-16 is below code 1 (2^-15.9995) by 0.03%: nearer to code 1 than to 0, so code 1.
  for (const auto& g : golden) {
    const oc::VertexLuminanceRecord r = oc::encode_vertex_luminance({g.base, g.dir});
    EXPECT_EQ(r.bits, g.bits) << g.base << " " << g.dir;
  }
  const oc::VertexLuminance d = oc::decode_vertex_luminance(oc::VertexLuminanceRecord{0x78008800u});
  EXPECT_EQ(d.base, 2.0f);
  EXPECT_EQ(d.directional, 0.5f);
}

TEST(VertexLuminance, AnyFourBytesDecodeFinite) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200000; ++i) {
    const oc::VertexLuminance v = oc::decode_vertex_luminance(oc::VertexLuminanceRecord{std::uint32_t(rng())});
    ASSERT_TRUE(std::isfinite(v.base) && v.base >= 0.0f);
    ASSERT_TRUE(std::isfinite(v.directional) && v.directional >= 0.0f);
  }
  const oc::VertexLuminance m = oc::decode_vertex_luminance(oc::VertexLuminanceRecord{0xFFFFFFFFu});
  EXPECT_TRUE(std::isfinite(m.base) && std::isfinite(m.directional));
}

// Independent restatement of the header's rule, with Rec. 709 weights.
TEST(CombineHybrid, FollowsTheDocumentedRule) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 10000; ++i) {
    const glm::vec3 c(5.0f * u(rng), 5.0f * u(rng), 5.0f * u(rng));
    const oc::VertexLuminance v{10.0f * u(rng), 10.0f * u(rng)};
    const float ndl = 2.0f * u(rng) - 1.0f;
    const float lum = 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
    const float scale = v.base + v.directional * std::max(0.0f, ndl);
    const glm::vec3 e = oc::combine_hybrid(v, ndl, c);
    const float tol = 1e-5f * (1.0f + scale / std::max(lum, 1e-3f));
    EXPECT_NEAR(e.x, c.x / lum * scale, tol);
    EXPECT_NEAR(e.y, c.y / lum * scale, tol);
    EXPECT_NEAR(e.z, c.z / lum * scale, tol);
    // The vertex owns the brightness.
    EXPECT_NEAR(0.2126f * e.x + 0.7152f * e.y + 0.0722f * e.z, scale, 1e-4f * (1.0f + scale));
  }
  // Black, negative or NaN probe lighting: white chroma, so the vertex luminance survives.
  const oc::VertexLuminance v{2.0f, 3.0f};
  for (const glm::vec3 c : {glm::vec3(0.0f), glm::vec3(-1.0f, -2.0f, -3.0f), glm::vec3(NAN, 0.0f, 0.0f),
                            glm::vec3(1e-9f)}) {
    const glm::vec3 e = oc::combine_hybrid(v, 0.5f, c);
    EXPECT_FLOAT_EQ(e.x, 3.5f);
    EXPECT_FLOAT_EQ(e.y, 3.5f);
    EXPECT_FLOAT_EQ(e.z, 3.5f);
  }
  // Negative lobes are clamped before the chroma; back-facing light adds nothing; NaN cosine is 0.
  const glm::vec3 e = oc::combine_hybrid(v, -0.7f, glm::vec3(1.0f, -1.0f, 0.0f));
  EXPECT_NEAR(e.x, 2.0f / 0.2126f, 1e-4f);
  EXPECT_EQ(e.y, 0.0f);
  EXPECT_EQ(oc::combine_hybrid(v, NAN, glm::vec3(1.0f)).x, 2.0f);
}
