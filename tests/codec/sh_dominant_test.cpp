// Dominant light extraction (spec/lighting.md 6) and the runtime deringing curve.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/codec/sh_ops.hpp>

#include "random_sh.hpp"

namespace oc = overcast::codec;

using overcast::test::random_rgb;
using overcast::test::random_unit;

TEST(Sh3Dominant, NormalizedLightMatchesFactsVector) {
  const oc::Sh3Rgb f = oc::sh3_directional_light({{0.0f, 0.0f, 1.0f}, {1.0f, 1.0f, 1.0f}});
  const float expected[9] = {0.834096f, 0, 1.444697f, 0, 0, 0, 1.865095f, 0, 0};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(f.c[i].y, expected[i], 2e-6f) << i;
  // Exit radiance of an albedo-1 surface under it: E(d) / pi = 1.
  EXPECT_NEAR(oc::sh3_irradiance(f, {0.0f, 0.0f, 1.0f}).x / oc::kPi, 1.0f, 1e-5f);
}

TEST(Sh3Dominant, PureLightExtractsExactly) {
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const glm::vec3 d = random_unit(rng);
    const glm::vec3 c(std::uniform_real_distribution<float>(0.01f, 50.0f)(rng),
                      std::uniform_real_distribution<float>(0.01f, 50.0f)(rng),
                      std::uniform_real_distribution<float>(0.01f, 50.0f)(rng));
    const oc::DominantLight got = oc::sh3_extract_dominant(oc::sh3_directional_light({d, c}));
    EXPECT_NEAR(got.direction.x, d.x, 2e-6f);
    EXPECT_NEAR(got.direction.y, d.y, 2e-6f);
    EXPECT_NEAR(got.direction.z, d.z, 2e-6f);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got.color[ch], c[ch], 2e-5f * c[ch]);
    // Nothing is left behind.
    const oc::Sh3Rgb rest = oc::sh3_remove_light(oc::sh3_directional_light({d, c}), got);
    for (const auto& v : rest.c) EXPECT_NEAR(std::abs(v.x) + std::abs(v.y) + std::abs(v.z), 0.0f, 1e-4f * (c.x + c.y + c.z));
  }
}

// spec/lighting.md 6: d = normalize(-f3, -f1, f2) on luminance and c = (f_hat . g_hat) 867 / (316 pi),
// f_hat, g_hat the bands 1-2 of f and of the normalized light (16 pi/17) y(d) after the
// normalized cosine convolution (2/3, 1/4); band-0 residual f0 - c 8 sqrt(pi)/17.
TEST(Sh3Dominant, MatchesSloanConstantsOnGeneralInput) {
  std::mt19937 rng(12);
  for (int k = 0; k < 100; ++k) {
    const oc::Sh3Rgb f = random_rgb(rng);
    const oc::DominantLight got = oc::sh3_extract_dominant(f);
    glm::vec3 d(-oc::luminance(f.c[3]), -oc::luminance(f.c[1]), oc::luminance(f.c[2]));
    d /= std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    EXPECT_NEAR(got.direction.x, d.x, 1e-5f);
    EXPECT_NEAR(got.direction.y, d.y, 1e-5f);
    EXPECT_NEAR(got.direction.z, d.z, 1e-5f);
    const oc::Sh3 y = oc::sh3_basis(d);
    for (int ch = 0; ch < 3; ++ch) {
      double dot = 0.0;
      for (int i = 1; i < 9; ++i) {
        const double a = oc::sh3_band(i) == 1 ? 2.0 / 3.0 : 0.25;
        dot += (a * f.c[i][ch]) * (a * (16.0 * M_PI / 17.0) * y.c[i]);
      }
      const double c = std::max(0.0, dot * 867.0 / (316.0 * M_PI));
      EXPECT_NEAR(got.color[ch], c, 1e-4 * (1.0 + c));
      const oc::Sh3Rgb rest = oc::sh3_remove_light(f, got);
      EXPECT_NEAR(rest.c[0][ch], f.c[0][ch] - got.color[ch] * 0.834096f, 1e-4f);
    }
  }
}

// The intensity is the least-squares optimum: moving it either way grows the residual of bands
// 1-2 after cosine convolution.
TEST(Sh3Dominant, IntensityMinimizesConvolvedResidual) {
  std::mt19937 rng(13);
  auto residual = [](const oc::Sh3Rgb& f, const oc::DominantLight& l, int ch) {
    const oc::Sh3Rgb r = oc::sh3_remove_light(f, l);
    double s = 0.0;
    for (int i = 1; i < 9; ++i) {
      const double a = oc::sh3_band(i) == 1 ? 2.0 / 3.0 : 0.25;
      s += a * a * r.c[i][ch] * r.c[i][ch];
    }
    return s;
  };
  for (int k = 0; k < 50; ++k) {
    oc::Sh3Rgb f = random_rgb(rng);
    const oc::DominantLight l = oc::sh3_extract_dominant(f);
    for (int ch = 0; ch < 3; ++ch) {
      if (l.color[ch] <= 0.01f) continue;  // clamped at 0: not an interior optimum
      oc::DominantLight up = l, down = l;
      up.color[ch] *= 1.01f;
      down.color[ch] *= 0.99f;
      EXPECT_LT(residual(f, l, ch), residual(f, up, ch));
      EXPECT_LT(residual(f, l, ch), residual(f, down, ch));
    }
  }
}

TEST(Sh3Dominant, DegenerateAndNonFiniteInputGiveDefaultLight) {
  oc::Sh3Rgb flat;
  flat.c[0] = glm::vec3(1.0f);
  oc::DominantLight l = oc::sh3_extract_dominant(flat);
  EXPECT_EQ(l.color, glm::vec3(0.0f));
  EXPECT_EQ(l.direction, glm::vec3(0.0f, 1.0f, 0.0f));
  oc::Sh3Rgb bad = flat;
  bad.c[2].x = NAN;
  l = oc::sh3_extract_dominant(bad);
  EXPECT_EQ(l.color, glm::vec3(0.0f));
  EXPECT_TRUE(std::isfinite(l.direction.x));
  EXPECT_EQ(oc::sh3_dominant_direction(flat), glm::vec3(0.0f, 1.0f, 0.0f));
}

TEST(RuntimeDering, CurveIsAMonotoneHermiteStep) {
  EXPECT_EQ(oc::runtime_dering_extraction(1.0f), 1.0f);
  EXPECT_EQ(oc::runtime_dering_extraction(oc::kRuntimeDeringCosHi), 1.0f);
  EXPECT_EQ(oc::runtime_dering_extraction(oc::kRuntimeDeringCosLo), 0.0f);
  EXPECT_EQ(oc::runtime_dering_extraction(-1.0f), 0.0f);
  EXPECT_NEAR(oc::runtime_dering_extraction(0.5f * (oc::kRuntimeDeringCosLo + oc::kRuntimeDeringCosHi)), 0.5f, 1e-6f);
  EXPECT_EQ(oc::runtime_dering_extraction(NAN), 0.0f);
  float prev = 0.0f;
  for (int i = 0; i <= 2000; ++i) {
    const float x = -1.0f + i / 1000.0f;
    const float k = oc::runtime_dering_extraction(x);
    EXPECT_GE(k, prev);
    EXPECT_LE(k - prev, 0.003f);  // continuous: no jump larger than the slope allows
    prev = k;
  }
}

// The talk's problem and fix: on normals facing away from the light, the light extracted from the
// masked environment is larger than what the environment holds in that hemisphere, so removing all
// of it leaves a negative ambient remainder; scaling the extraction by the curve of the angle to the
// pre-mask dominant direction removes it. The remainder is the unmasked environment less the light
// (masking only chooses the light, spec/lighting.md 5). The probe is stored as baked: a sun with this
// much ambient already has a non-negative irradiance, so bake-time deringing leaves it sharp. On
// normals facing away the curve's remainder is >= 0 (full extraction: down to -17% of the peak
// irradiance; with the remainder of the masked environment, as before, the curve's went to -1.8%).
// The curve's range, smoothstep(-1, 0), was chosen on the quality suite: a narrower one, (-0.5,
// 0.5), raised the window room's block-mean error from 0.30 to 0.42 (spec/lighting.md 7.3).
TEST(RuntimeDering, CurveKeepsTheAmbientNonNegativeFacingAway) {
  for (float ambient : {0.05f, 0.2f}) {
    oc::Sh3Rgb env = oc::sh3_directional_light({{0, 0, 1}, {1, 1, 1}});
    env.c[0] += glm::vec3(ambient * std::sqrt(4 * oc::kPi));
    env = oc::sh3_dering(env);  // as baked
    const glm::vec3 d0 = oc::sh3_dominant_direction(env);
    const float peak = oc::sh3_irradiance(env, d0).x;
    float worst_full = INFINITY, worst_curve = INFINITY;
    for (int a = 95; a <= 180; a += 5) {  // normals facing away from the light
      const float th = a * oc::kPi / 180;
      const glm::vec3 n(std::sin(th), 0.0f, std::cos(th));
      const oc::Sh3Rgb masked = oc::sh3_mask_hemisphere(env, n);
      const oc::DominantLight l = oc::sh3_extract_dominant(masked);
      oc::DominantLight scaled = l;
      scaled.color *= oc::runtime_dering_extraction(n.x * d0.x + n.y * d0.y + n.z * d0.z);
      worst_full = std::min(worst_full, oc::sh3_irradiance(oc::sh3_remove_light(env, l), n).x);
      worst_curve = std::min(worst_curve, oc::sh3_irradiance(oc::sh3_remove_light(env, scaled), n).x);
    }
    EXPECT_LT(worst_full, -0.1f * peak) << ambient;
    EXPECT_GT(worst_curve, worst_full) << ambient;
    EXPECT_GE(worst_curve, 0.0f) << ambient << " worst " << worst_curve << " full " << worst_full << " peak " << peak;
  }
}
