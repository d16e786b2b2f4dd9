// Exact SH3 minimum and bake-time deringing (facts.md 4, Sloan 2017).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "overcast/codec/sh_ops.hpp"

namespace oc = overcast::codec;

namespace {

// Brute force: a dense spherical Fibonacci grid (independent of the code under test).
float grid_minimum(const oc::Sh3& f, int n = 40000) {
  float m = INFINITY;
  const double golden = 0.5 * (1.0 + std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
    const double fr = i * golden - std::floor(i * golden), phi = 2.0 * M_PI * fr;
    m = std::min(m, oc::sh3_evaluate(f, {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)}));
  }
  return m;
}

// The facts.md oracle, E(z) = 1/4 + z/2 + (15 z^2 - 5)/32 about axis +z, as SH3 coefficients.
oc::Sh3 oracle() {
  oc::Sh3 f;
  f.c[0] = 0.25f / 0.28209479f;
  f.c[2] = 0.5f / 0.48860251f;
  f.c[6] = (5.0f / 32.0f) / 0.31539157f;
  return f;
}

oc::Sh3 rotated_oracle(const glm::vec3& axis) {
  // The cosine-convolved delta at axis is sum_l A_l Y_l(axis) Y_l.
  return oc::sh3_convolve_cosine(oc::sh3_basis(axis));
}

}  // namespace

TEST(Sh3Minimum, OracleClosedForm) {
  glm::vec3 where;
  const float m = oc::sh3_minimum(oracle(), &where);
  EXPECT_NEAR(m, -0.039583f, 2e-6f);
  EXPECT_NEAR(where.z, -8.0f / 15.0f, 1e-4f);
  EXPECT_NEAR(oc::sh3_evaluate(oracle(), where), m, 1e-6f);
}

TEST(Sh3Minimum, MatchesBruteForceOnRandomFunctions) {
  std::mt19937 rng(21);
  std::normal_distribution<float> g;
  for (int k = 0; k < 300; ++k) {
    oc::Sh3 f;
    for (float& c : f.c) c = g(rng);
    if (k % 3 == 1) for (int i = 1; i < 4; ++i) f.c[i] = 0.0f;       // b = 0
    if (k % 3 == 2) for (int i = 4; i < 9; ++i) f.c[i] *= 0.01f;     // nearly linear
    glm::vec3 where;
    const float m = oc::sh3_minimum(f, &where);
    const float brute = grid_minimum(f, 20000);
    // A global minimum is below every sample, and the grid (~1.5 degree spacing) gets close.
    EXPECT_LE(m, brute + 1e-5f) << k;
    EXPECT_GE(m, brute - 2e-3f) << k;
    EXPECT_NEAR(oc::sh3_evaluate(f, where), m, 1e-5f);
    EXPECT_NEAR(where.x * where.x + where.y * where.y + where.z * where.z, 1.0f, 1e-5f);
  }
}

// The trust-region hard case: b orthogonal to the lowest eigenvector of Q.
TEST(Sh3Minimum, HardCase) {
  oc::Sh3 f;  // Y_20 alone: minimum on the equator, -0.315392
  f.c[6] = 1.0f;
  EXPECT_NEAR(oc::sh3_minimum(f), -0.315392f, 1e-6f);
  f.c[2] = 0.1f;  // + z: Q's lowest eigenvectors are x, y, b = z is orthogonal to both
  EXPECT_NEAR(oc::sh3_minimum(f), grid_minimum(f), 5e-4f);
  EXPECT_LE(oc::sh3_minimum(f), grid_minimum(f) + 1e-6f);
}

TEST(Sh3Dering, NonNegativeFunctionIsUntouched) {
  std::mt19937 rng(22);
  std::normal_distribution<float> g;
  for (int k = 0; k < 50; ++k) {
    oc::Sh3Rgb f;
    for (auto& c : f.c) c = glm::vec3(g(rng), g(rng), g(rng)) * 0.1f;
    f.c[0] = glm::vec3(5.0f);  // far above any ringing the small bands can make
    glm::vec2 h;
    const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
    EXPECT_EQ(h, glm::vec2(1.0f));
    for (int i = 0; i < 9; ++i) EXPECT_EQ(out.c[i], f.c[i]);
  }
}

// facts.md 4: the oracle becomes non-negative for sinc^4 widths w <= 3.3145, and the window
// found is that weakest one: a slightly weaker window still rings.
TEST(Sh3Dering, OracleGetsTheWeakestSinc4Window) {
  for (const glm::vec3 axis : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(0.3f, -0.8f, 0.52f))}) {
    oc::Sh3Rgb f;
    const oc::Sh3 o = axis.z == 1.0f ? oracle() : rotated_oracle(axis);
    for (int i = 0; i < 9; ++i) f.c[i] = glm::vec3(o.c[i], 2.0f * o.c[i], 0.5f * o.c[i]);
    glm::vec2 h;
    const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
    const glm::vec2 expected = oc::sh3_sinc4_window(3.3145f);
    EXPECT_NEAR(h.x, expected.x, 2e-4f);
    EXPECT_NEAR(h.y, expected.y, 2e-4f);
    oc::Sh3 g;
    for (int i = 0; i < 9; ++i) g.c[i] = out.c[i].y;
    EXPECT_GE(grid_minimum(g), -1e-5f);
    EXPECT_LT(grid_minimum(oc::sh3_apply_window(o, oc::sh3_sinc4_window(3.33f))), -1e-5f);
  }
}

// facts.md 4: the minimum is not monotonic in w (-0.030 at w = 5, -0.018 at w = 8, yet
// non-negative at 3.3145), which is why the search scans before it bisects.
TEST(Sh3Dering, MinimumIsNotMonotonicInWidth) {
  const float m5 = oc::sh3_minimum(oc::sh3_apply_window(oracle(), oc::sh3_sinc4_window(5.0f)));
  const float m8 = oc::sh3_minimum(oc::sh3_apply_window(oracle(), oc::sh3_sinc4_window(8.0f)));
  EXPECT_NEAR(m5, -0.030f, 1.5e-3f);
  EXPECT_NEAR(m8, -0.018f, 1.5e-3f);
  EXPECT_LT(m5, m8);
}

// Random ringing inputs (a sharp lobe plus a little ambient): the result is non-negative on a
// dense grid, and a 2% weaker window is not.
TEST(Sh3Dering, RandomRingingInputsGetTheWeakestFix) {
  std::mt19937 rng(23);
  std::normal_distribution<float> g;
  int deringed = 0;
  for (int k = 0; k < 40; ++k) {
    glm::vec3 d(g(rng), g(rng), g(rng));
    d = glm::normalize(d);
    oc::Sh3 f = oc::sh3_basis(d);  // a delta: rings at order 3
    for (int i = 0; i < 9; ++i) f.c[i] += 0.02f * g(rng);
    f.c[0] += std::uniform_real_distribution<float>(0.0f, 0.1f)(rng);
    glm::vec2 h;
    const oc::Sh3 out = oc::sh3_dering(f, &h);
    EXPECT_GE(grid_minimum(out, 20000), -2e-5f);
    if (h == glm::vec2(1.0f)) continue;
    ++deringed;
    // Recover the width from h_1 (sinc^4 is monotone in w for w >= 2 at l = 1) by bisection.
    double lo = 2.0, hi = 1e6;
    for (int it = 0; it < 100; ++it) {
      const double mid = std::sqrt(lo * hi);
      (oc::sh3_sinc4_window(float(mid)).x < h.x ? lo : hi) = mid;
    }
    const oc::Sh3 weaker = oc::sh3_apply_window(f, oc::sh3_sinc4_window(float(lo * 1.02)));
    EXPECT_LT(oc::sh3_minimum(weaker), 0.0f) << k;
  }
  EXPECT_GT(deringed, 30);
}

TEST(Sh3Dering, UnfixableInputKeepsBandZero) {
  oc::Sh3 f;
  f.c[0] = -1.0f;
  f.c[2] = 1.0f;
  glm::vec2 h;
  const oc::Sh3 out = oc::sh3_dering(f, &h);
  EXPECT_EQ(h, glm::vec2(0.0f));
  EXPECT_EQ(out.c[0], -1.0f);
  EXPECT_EQ(out.c[2], 0.0f);
}

// One window per probe: when only the red channel rings, green and blue get the same window
// (so the probe's colour does not shift band by band).
TEST(Sh3Dering, OneWindowForAllChannels) {
  oc::Sh3Rgb f;
  const oc::Sh3 o = oracle();
  for (int i = 0; i < 9; ++i) f.c[i] = glm::vec3(o.c[i], 0.0f, 0.0f);
  f.c[0].y = f.c[0].z = 1.0f;  // flat green and blue
  f.c[2].y = 0.3f;             // green has a gentle gradient that needs no window by itself
  glm::vec2 h;
  const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
  EXPECT_LT(h.x, 1.0f);
  EXPECT_NEAR(out.c[2].y, 0.3f * h.x, 1e-7f);
  EXPECT_NEAR(out.c[6].x, o.c[6] * h.y, 1e-7f);
  oc::Sh3 green;
  for (int i = 0; i < 9; ++i) green.c[i] = f.c[i].y;
  glm::vec2 hg;
  oc::sh3_dering(green, &hg);
  EXPECT_EQ(hg, glm::vec2(1.0f));
}

TEST(Sh3Dering, NonFiniteInputIsHandled) {
  oc::Sh3 f = oracle();
  f.c[4] = NAN;
  EXPECT_TRUE(std::isnan(oc::sh3_minimum(f)));
  glm::vec2 h(-1.0f);
  const oc::Sh3 out = oc::sh3_dering(f, &h);
  EXPECT_EQ(h, glm::vec2(0.0f));
  EXPECT_EQ(out.c[2], 0.0f);
  EXPECT_EQ(out.c[0], f.c[0]);
}
