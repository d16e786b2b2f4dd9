// The 24-byte SH3 probe record, version 1 (spec/records/probe_sh.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "../../bench/probe_baselines.hpp"
#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>

namespace oc = overcast::codec;
namespace ob = overcast::bench;

namespace {

oc::ProbeShRecord from_bytes(std::initializer_list<int> b) {
  oc::ProbeShRecord r;
  int i = 0;
  for (int v : b) r.bytes[i++] = static_cast<std::uint8_t>(v);
  return r;
}

bool all_finite(const oc::Sh3Rgb& f) {
  for (const auto& c : f.c)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) return false;
  return true;
}

// An "educational decoder" written from the bit-layout table of spec/records/probe_sh.md alone
// (field list, not the production code's helpers), to cross-check decode_probe_sh.
oc::Sh3Rgb reference_decode(const oc::ProbeShRecord& r) {
  auto bits = [&](int first, int count) {  // bit k of the record is bit k % 8 of byte k / 8
    std::uint32_t v = 0;
    for (int k = 0; k < count; ++k) v |= ((r.bytes[(first + k) / 8] >> ((first + k) % 8)) & 1u) << k;
    return v;
  };
  const int e = int(bits(27, 5));
  const double unit = std::ldexp(1.0, e - 22);
  const double dc[3] = {bits(0, 9) * unit, bits(9, 9) * unit, bits(18, 9) * unit};
  const double m = std::max({dc[0], dc[1], dc[2]});
  const double r1 = 1.25 * std::exp2(-double(bits(160 + 25, 4)) / 4.0);
  const double r2 = 0.625 * std::exp2(-double(bits(160 + 29, 3)) / 2.0);
  const double y00 = 0.28209479177387814, a[3] = {M_PI, 2 * M_PI / 3, M_PI / 4};
  oc::Sh3Rgb f;
  for (int ch = 0; ch < 3; ++ch) f.c[0][ch] = float(dc[ch] / (a[0] * y00));
  // Band 1, k = 3 (i - 1) + ch: words 1..4 hold k = 2w-2, 2w-1 at bits 0 and 7; word 5 holds k = 8.
  for (int k = 0; k < 9; ++k) {
    const int start = k == 8 ? 160 : 32 * (1 + k / 2) + 7 * (k % 2);
    const double x = (int(bits(start, 7)) - 64) / 63.0 * r1;
    f.c[1 + k / 3][k % 3] = float(x * m / (a[1] * y00));
  }
  // Band 2, k = 3 (i - 4) + ch: words 1..4 hold three at bits 14, 20, 26; word 5 k = 12..14 at 7, 13, 19.
  for (int k = 0; k < 15; ++k) {
    const int start = k >= 12 ? 160 + 7 + 6 * (k - 12) : 32 * (1 + k / 3) + 14 + 6 * (k % 3);
    const double x = (int(bits(start, 6)) - 32) / 31.0 * r2;
    f.c[4 + k / 3][k % 3] = float(x * m / (a[2] * y00));
  }
  return f;
}

}  // namespace

// Hand-derived from the spec: a uniform sky of radiance 1 has mean irradiance pi, so exponent
// 15 (unit 2^-7) and mantissas round(128 pi) = 402; bands 1-2 are zero (codes 64 and 32) with
// the finest ranges (codes 15 and 7).
TEST(ProbeShRecord, GoldenUniformSkyDerivedFromSpec) {
  oc::Sh3Rgb f;
  f.c[0] = glm::vec3(std::sqrt(4.0f * oc::kPi));
  const std::uint32_t w0 = (15u << 27) | 402u | (402u << 9) | (402u << 18);
  const std::uint32_t wb = 64u | (64u << 7) | (32u << 14) | (32u << 20) | (32u << 26);
  const std::uint32_t w5 = 64u | (32u << 7) | (32u << 13) | (32u << 19) | (15u << 25) | (7u << 29);
  std::uint8_t expected[24];
  const std::uint32_t words[6] = {w0, wb, wb, wb, wb, w5};
  for (int i = 0; i < 6; ++i)
    for (int b = 0; b < 4; ++b) expected[4 * i + b] = std::uint8_t(words[i] >> (8 * b));
  const oc::ProbeShRecord r = oc::encode_probe_sh(f);
  EXPECT_EQ(std::memcmp(r.bytes.data(), expected, 24), 0);
  const oc::Sh3Rgb d = oc::decode_probe_sh(r);
  EXPECT_NEAR(d.c[0].x, 402.0 / 128.0 / (M_PI * 0.28209479177387814), 1e-6);
}

// Frozen for record version 1: these bytes must keep decoding to these inputs' probes, and the
// encoder must keep producing them (a change here is a new record version, spec change log).
TEST(ProbeShRecord, GoldenBytesVersion1) {
  ASSERT_EQ(oc::kProbeShRecordVersion, 1u);
  struct Golden {
    oc::Sh3Rgb input;
    oc::ProbeShRecord bytes;
  };
  oc::Sh3Rgb mixed;
  for (int i = 0; i < 9; ++i) mixed.c[i] = glm::vec3(0.1f * i - 0.3f, 0.05f * (i % 4), -0.02f * i);
  mixed.c[0] = glm::vec3(2.0f, 1.5f, 1.0f);
  oc::Sh3Rgb bright = mixed, dim = mixed;
  for (auto& c : bright.c) c *= 1e4f;
  for (auto& c : dim.c) c *= 1e-4f;
  const Golden golden[] = {
      {oc::sh3_directional_light({{0, 0, 1}, {1.0f, 0.5f, 0.25f}}),
       from_bytes({0x7a, 0x7b, 0x7d, 0x69, 0x40, 0x20, 0x08, 0x82, 0x40, 0x3d, 0x08, 0x82,
                   0xdd, 0x27, 0xef, 0x9e, 0x40, 0x20, 0x08, 0x82, 0x40, 0x10, 0x04, 0x01})},
      {mixed, from_bytes({0xc6, 0xa9, 0x8e, 0x73, 0x93, 0x65, 0x09, 0x72, 0xbb, 0x94, 0x2a, 0x6e,
                          0xd7, 0xdb, 0x5b, 0x6a, 0x40, 0x31, 0x7d, 0x66, 0xb2, 0x1c, 0xc4, 0xde})},
      {oc::Sh3Rgb{}, from_bytes({0x00, 0x00, 0x00, 0x00, 0x40, 0x20, 0x08, 0x82, 0x40, 0x20, 0x08, 0x82,
                                 0x40, 0x20, 0x08, 0x82, 0x40, 0x20, 0x08, 0x82, 0x40, 0x10, 0x04, 0xff})},
      {bright, from_bytes({0x15, 0xa1, 0x29, 0xe2, 0x93, 0x65, 0x09, 0x72, 0xbb, 0x94, 0x2a, 0x6e,
                           0xd7, 0xdb, 0x5b, 0x6a, 0x40, 0x31, 0x7d, 0x66, 0xb2, 0x1c, 0xc4, 0xde})},
      {dim, from_bytes({0x74, 0x2f, 0xea, 0x0a, 0x93, 0x65, 0x09, 0x72, 0xbb, 0x94, 0x2a, 0x6e,
                        0xd7, 0xdb, 0x5b, 0x6a, 0x40, 0x31, 0x7d, 0x66, 0xb2, 0x1c, 0xc4, 0xde})},
  };
  for (const Golden& g : golden) {
    EXPECT_EQ(oc::encode_probe_sh(g.input).bytes, g.bytes.bytes);
    const oc::ProbeShError e = oc::probe_sh_irradiance_error(g.input, oc::decode_probe_sh(g.bytes));
    EXPECT_LE(e.max, 0.01f);
  }
}

// The acceptance set: 5 kinds x 250 environments; mean <= 1% and max <= 3% of the peak.
TEST(ProbeShRecord, RoundTripErrorOnTestSet) {
  const auto envs = ob::probe_test_environments(250);
  ASSERT_GE(envs.size(), 1000u);
  double mean_sum[ob::kEnvKindCount] = {}, worst[ob::kEnvKindCount] = {};
  int count[ob::kEnvKindCount] = {};
  double total = 0.0, total_worst = 0.0;
  for (const auto& env : envs) {
    const oc::ProbeShRecord r = oc::encode_probe_sh(env.radiance);
    const oc::ProbeShError e = oc::probe_sh_irradiance_error(env.radiance, oc::decode_probe_sh(r));
    const int k = int(env.kind);
    mean_sum[k] += e.mean;
    worst[k] = std::max(worst[k], double(e.max));
    ++count[k];
    total += e.mean;
    total_worst = std::max(total_worst, double(e.max));
    ASSERT_EQ(oc::encode_probe_sh(env.radiance).bytes, r.bytes) << "encoder not deterministic";
  }
  const char* names[] = {"random SH", "sky gradient", "sun + ambient", "coloured bounce", "near-black"};
  for (int k = 0; k < ob::kEnvKindCount; ++k) {
    const double mean = mean_sum[k] / count[k];
    std::printf("  %-16s mean %.3f%%  max %.3f%%\n", names[k], 100 * mean, 100 * worst[k]);
    EXPECT_LE(mean, 0.01) << names[k];
    EXPECT_LE(worst[k], 0.03) << names[k];
  }
  std::printf("  all              mean %.3f%%  max %.3f%%\n", 100 * total / envs.size(), 100 * total_worst);
}

// The error metric itself: a known perturbation gives its closed-form error. Adding a constant
// radiance delta to band 0 raises E by pi * Y00 * delta everywhere.
TEST(ProbeShRecord, ErrorMetricClosedForm) {
  oc::Sh3Rgb f;
  f.c[0] = glm::vec3(std::sqrt(4.0f * oc::kPi));  // E = pi everywhere
  oc::Sh3Rgb g = f;
  g.c[0].y += 0.01f * std::sqrt(4.0f * oc::kPi);  // green E = 1.01 pi
  const oc::ProbeShError e = oc::probe_sh_irradiance_error(f, g);
  EXPECT_NEAR(e.max, 0.01f, 1e-5f);
  EXPECT_NEAR(e.mean, 0.01f / 3.0f, 1e-5f);
}

// HDR range: band 0 keeps <= 0.2% relative error for mean irradiance 1e-4 .. 6e4 (9-bit
// mantissas, top bit set), and bands keep their relative shape at every scale.
TEST(ProbeShRecord, FullHdrRange) {
  oc::Sh3Rgb shape = oc::sh3_directional_light({{0.6f, 0.0f, 0.8f}, {1.0f, 0.7f, 0.4f}});
  shape.c[0] += glm::vec3(1.0f);
  for (double mean = 1e-4; mean <= 6e4; mean *= 1.37) {  // NOLINT(clang-analyzer-security.FloatLoopCounter): a geometric sweep of means, each the previous times 1.37
    oc::Sh3Rgb f;
    oc::Sh3Rgb u;
    u.c[0] = glm::vec3(float(mean / (M_PI * 0.28209479177387814)));
    const oc::Sh3Rgb du = oc::decode_probe_sh(oc::encode_probe_sh(u));
    EXPECT_NEAR(du.c[0].x / u.c[0].x, 1.0, 0.002) << mean;
    const float s = float(mean) / (oc::kPi * 0.28209479f * shape.c[0].x);
    for (int i = 0; i < 9; ++i) f.c[i] = shape.c[i] * s;
    const oc::ProbeShError e = oc::probe_sh_irradiance_error(f, oc::decode_probe_sh(oc::encode_probe_sh(f)));
    EXPECT_LE(e.max, 0.01f) << mean;
  }
}

TEST(ProbeShRecord, NonFiniteAndNegativeInputIsClamped) {
  oc::Sh3Rgb f = oc::sh3_directional_light({{0, 1, 0}, {1, 1, 1}});
  f.c[0] += glm::vec3(0.5f);
  oc::Sh3Rgb nan_band = f;
  nan_band.c[5].y = NAN;
  nan_band.c[2].x = INFINITY;
  const oc::Sh3Rgb d1 = oc::decode_probe_sh(oc::encode_probe_sh(nan_band));
  EXPECT_TRUE(all_finite(d1));
  oc::Sh3Rgb neg_dc = f;
  neg_dc.c[0].z = -3.0f;
  const oc::Sh3Rgb d2 = oc::decode_probe_sh(oc::encode_probe_sh(neg_dc));
  EXPECT_EQ(d2.c[0].z, 0.0f);
  EXPECT_TRUE(all_finite(d2));
  oc::Sh3Rgb inf_dc = f;
  inf_dc.c[0] = glm::vec3(INFINITY, NAN, -INFINITY);
  const oc::Sh3Rgb d3 = oc::decode_probe_sh(oc::encode_probe_sh(inf_dc));
  EXPECT_TRUE(all_finite(d3));
  EXPECT_GT(d3.c[0].x, 1e5f);  // saturated, not zero
  EXPECT_EQ(d3.c[0].y, 0.0f);
  EXPECT_EQ(d3.c[0].z, 0.0f);
}

// Any 24 bytes decode to finite values, and decode agrees with the educational decoder.
TEST(ProbeShRecord, RandomBytesDecodeFiniteAndMatchSpecDecoder) {
  std::mt19937 rng(31);
  for (int k = 0; k < 100000; ++k) {
    oc::ProbeShRecord r;
    for (auto& b : r.bytes) b = std::uint8_t(rng());
    if (k == 0) r.bytes.fill(0xff);
    if (k == 1) r.bytes.fill(0x00);
    const oc::Sh3Rgb d = oc::decode_probe_sh(r);
    ASSERT_TRUE(all_finite(d)) << k;
    if (k % 100 == 0) {
      const oc::Sh3Rgb ref = reference_decode(r);
      for (int i = 0; i < 9; ++i)
        for (int ch = 0; ch < 3; ++ch)
          ASSERT_NEAR(d.c[i][ch], ref.c[i][ch], 1e-5 * (1 + std::abs(ref.c[i][ch]))) << k << " " << i;
    }
  }
}

// The comparison layouts of bench/probe_baselines.hpp: their small floats against known bit
// patterns (IEEE binary16; the 11- and 10-bit unsigned floats of R11G11B10F), so the benchmark's
// 28/32-byte error numbers come from correct encoders.
TEST(ProbeShBaselines, SmallFloatBitPatterns) {
  EXPECT_EQ(ob::encode_half(1.0f), 0x3C00);
  EXPECT_EQ(ob::encode_half(-2.0f), 0xC000);
  EXPECT_EQ(ob::encode_half(65504.0f), 0x7BFF);
  EXPECT_EQ(ob::encode_half(1e9f), 0x7BFF);  // saturates, no infinity
  EXPECT_EQ(ob::encode_half(6.103515625e-05f), 0x0400);  // smallest normal
  EXPECT_EQ(ob::encode_half(5.960464477539063e-08f), 0x0001);  // smallest subnormal
  EXPECT_EQ(ob::encode_half(0.333333f), 0x3555);
  EXPECT_FLOAT_EQ(ob::decode_half(0x3555), 0.33325195f);
  EXPECT_EQ(ob::encode_ufloat(1.0f, 6), 15u << 6);   // float11 1.0
  EXPECT_EQ(ob::encode_ufloat(1.0f, 5), 15u << 5);   // float10 1.0
  EXPECT_EQ(ob::encode_ufloat(65024.0f, 6), 0x7BFu);  // float11 max
  EXPECT_FLOAT_EQ(ob::decode_ufloat(0x7BF, 6), 65024.0f);
  EXPECT_FLOAT_EQ(ob::decode_ufloat(0x3DF, 5), 64512.0f);  // float10 max
  EXPECT_EQ(ob::encode_ufloat(-1.0f, 6), 0u);
  for (float v = 1e-4f; v < 6e4f; v *= 1.01f) {  // NOLINT(clang-analyzer-security.FloatLoopCounter): a geometric sweep, each value the previous times 1.01
    EXPECT_NEAR(ob::decode_half(ob::encode_half(v)) / v, 1.0f, 4.9e-4f + 1e-7f) << v;
    EXPECT_NEAR(ob::decode_ufloat(ob::encode_ufloat(v, 6), 6) / v, 1.0f, 1.0f / 128 + 1e-6f) << v;
  }
}

TEST(ProbeShBaselines, UniformSkyRoundTrips) {
  oc::Sh3Rgb f;
  f.c[0] = glm::vec3(1.0f, 0.5f, 0.25f);
  const oc::Sh3Rgb a = ob::decode_unreal(ob::encode_unreal(f));
  const oc::Sh3Rgb b = ob::decode_unity_apv(ob::encode_unity_apv(f));
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(a.c[0][ch], f.c[0][ch]);  // powers of two are exact in both
    EXPECT_EQ(b.c[0][ch], f.c[0][ch]);
  }
  // Zero bands land on code 127.5 -> 128 of the snorm mapping: a small offset, <= 1/255 of the range.
  for (int i = 1; i < 9; ++i)
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_LE(std::abs(a.c[i][ch]), 1.0001f * ob::band_range(i) / 255.0f * f.c[0][ch]);
      EXPECT_LE(std::abs(b.c[i][ch]), 1.0001f * ob::band_range(i) / 255.0f * f.c[0][ch]);
    }
}
