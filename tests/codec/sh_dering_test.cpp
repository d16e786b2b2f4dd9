// Exact SH3 minimum and bake-time deringing (spec/lighting.md 7.1-7.2, Sloan 2017). Deringing windows the
// radiance so that its *irradiance* (what is shaded) is non-negative: the checks below convolve
// with the cosine lobe themselves (A_l from spec/lighting.md 3) and sample the result on a dense grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <glm/geometric.hpp>

#include <overcast/codec/sh_ops.hpp>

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

// The oracle of spec/lighting.md 3, E(z) = 1/4 + z/2 + (15 z^2 - 5)/32 about axis +z, as SH3 coefficients.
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

// Irradiance SH of a radiance SH, written out here (spec/lighting.md 3: A = pi, 2 pi / 3, pi / 4) so the
// checks do not lean on the convolution the code under test uses.
oc::Sh3 irradiance_of(const oc::Sh3& radiance) {
  oc::Sh3 e = radiance;
  e.c[0] *= float(M_PI);
  for (int i = 1; i < 4; ++i) e.c[i] *= float(2.0 * M_PI / 3.0);
  for (int i = 4; i < 9; ++i) e.c[i] *= float(M_PI / 4.0);
  return e;
}

oc::Sh3 channel(const oc::Sh3Rgb& f, int ch) {
  oc::Sh3 out;
  for (int i = 0; i < 9; ++i) out.c[i] = f.c[i][ch];
  return out;
}

// Mean irradiance over all normals: pi Y_00 L_00.
float mean_irradiance(const oc::Sh3& radiance) { return float(M_PI) * 0.28209479f * radiance.c[0]; }

// The width w >= 2 of a sinc^4 window, recovered from h_1 (monotone in w there) by bisection.
double width_of(const glm::vec2& h) {
  double lo = 2.0, hi = 1e6;
  for (int it = 0; it < 100; ++it) {
    const double mid = std::sqrt(lo * hi);
    (oc::sh3_sinc4_window(float(mid)).x < h.x ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

bool bit_identical(const oc::Sh3Rgb& a, const oc::Sh3Rgb& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;  // NOLINT(bugprone-suspicious-memory-comparison): the test asserts identical bytes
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
    EXPECT_TRUE(bit_identical(out, f)) << k;
  }
}

// spec/lighting.md 3: a unit directional light's radiance SH is y(d) (its irradiance is the oracle
// E(z) = 1/4 + z/2 + (15 z^2 - 5)/32), whose irradiance becomes non-negative for sinc^4 widths
// w <= 3.3145; the window found is that weakest one (a slightly weaker window still rings), and
// it is applied to the stored radiance.
TEST(Sh3Dering, DirectionalLightGetsTheWeakestSinc4WindowOnItsIrradiance) {
  for (const glm::vec3 axis : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(0.3f, -0.8f, 0.52f)), glm::vec3(0, 1, 0)}) {
    const oc::Sh3 light = oc::sh3_basis(axis);
    // The radiance normalization is the oracle's: about +z its irradiance has the closed form.
    for (int i = 0; i < 9; ++i) {
      if (axis.z == 1.0f) {
        EXPECT_NEAR(irradiance_of(light).c[i], oracle().c[i], 1e-6f) << i;
      }
      EXPECT_NEAR(irradiance_of(light).c[i], rotated_oracle(axis).c[i], 1e-6f) << i;
    }
    EXPECT_NEAR(oc::sh3_minimum(irradiance_of(light)), -0.039583f, 2e-6f);
    oc::Sh3Rgb f;
    for (int i = 0; i < 9; ++i) f.c[i] = glm::vec3(light.c[i], 2.0f * light.c[i], 0.5f * light.c[i]);
    glm::vec2 h;
    const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
    EXPECT_NEAR(width_of(h), 3.3145, 2e-3);
    const glm::vec2 expected = oc::sh3_sinc4_window(3.3145f);
    EXPECT_NEAR(h.x, expected.x, 2e-4f);
    EXPECT_NEAR(h.y, expected.y, 2e-4f);
    // Stored radiance = windowed radiance, band 0 unchanged.
    for (int i = 0; i < 9; ++i) {
      const float s = i == 0 ? 1.0f : i < 4 ? h.x : h.y;
      for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(out.c[i][ch], f.c[i][ch] * s) << i << " " << ch;
    }
    for (int ch = 0; ch < 3; ++ch) {
      const float scale = ch == 0 ? 1.0f : ch == 1 ? 2.0f : 0.5f;
      EXPECT_GE(grid_minimum(irradiance_of(channel(out, ch))), -1e-5f * scale) << ch;
    }
    // The weakest: a slightly weaker window leaves the irradiance negative.
    const oc::Sh3 weaker = oc::sh3_apply_window(light, oc::sh3_sinc4_window(3.33f));
    EXPECT_LT(grid_minimum(irradiance_of(weaker)), -1e-5f);
    // Only the irradiance is made non-negative: the stored radiance still rings.
    EXPECT_LT(grid_minimum(channel(out, 0)), -0.01f);
  }
}

// spec/lighting.md 7.1: the minimum is not monotonic in w (-0.030 at w = 5, -0.018 at w = 8, yet
// non-negative at 3.3145), which is why the search scans before it bisects.
TEST(Sh3Dering, MinimumIsNotMonotonicInWidth) {
  const float m5 = oc::sh3_minimum(oc::sh3_apply_window(oracle(), oc::sh3_sinc4_window(5.0f)));
  const float m8 = oc::sh3_minimum(oc::sh3_apply_window(oracle(), oc::sh3_sinc4_window(8.0f)));
  EXPECT_NEAR(m5, -0.030f, 1.5e-3f);
  EXPECT_NEAR(m8, -0.018f, 1.5e-3f);
  EXPECT_LT(m5, m8);
}

// spec/lighting.md 7.1: a sky over black ground (radiance 1 for z > 0, 0 below) reconstructs to
// 1/2 + 3z/4 as radiance (-1/4 at z = -1: it rings), yet its irradiance pi (1/2 + z/2) is exact
// and non-negative, so the probe is stored untouched: no blur, no light on downward faces.
TEST(Sh3Dering, SkyOverBlackGroundIsUntouched) {
  std::mt19937 rng(24);
  std::normal_distribution<float> g;
  for (int k = 0; k < 20; ++k) {
    const glm::vec3 up = k == 0 ? glm::vec3(0, 0, 1) : glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    // The step's exact projection (spec/lighting.md 5): g_00 = sqrt(pi), g_1m = pi Y_1m(up), g_2m = 0.
    const oc::Sh3 y = oc::sh3_basis(up);
    oc::Sh3 step;
    step.c[0] = std::sqrt(float(M_PI));
    for (int i = 1; i < 4; ++i) step.c[i] = float(M_PI) * y.c[i];
    if (k == 0) {
      EXPECT_NEAR(step.c[2], 1.534990f, 1e-5f);
      EXPECT_NEAR(oc::sh3_evaluate(step, -up), -0.25f, 1e-5f);  // the radiance rings
    }
    const glm::vec3 sky(1.0f, 0.8f + 0.01f * k, 0.6f);
    oc::Sh3Rgb f;
    for (int i = 0; i < 9; ++i) f.c[i] = step.c[i] * sky;
    glm::vec2 h;
    const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
    EXPECT_EQ(h, glm::vec2(1.0f)) << k;
    EXPECT_TRUE(bit_identical(out, f)) << k;
    const oc::Sh3 red = channel(out, 0);
    EXPECT_NEAR(oc::sh3_evaluate(irradiance_of(red), -up), 0.0f, 1e-5f) << k;
    EXPECT_NEAR(oc::sh3_evaluate(irradiance_of(red), up), float(M_PI), 1e-4f) << k;
    EXPECT_NEAR(oc::sh3_irradiance(out, up).y, float(M_PI) * sky.y, 1e-4f) << k;
  }
}

namespace {

// A random plausible (non-negative) radiance environment, RGB: a sky over a dimmer ground,
// sun-like delta lobes, a constant, and a sparse Monte Carlo projection of non-negative samples
// (as a bake with few rays makes). Each term is the SH3 projection of a non-negative function.
oc::Sh3Rgb random_environment(std::mt19937& rng) {
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto dir = [&] { return glm::normalize(glm::vec3(g(rng), g(rng), g(rng))); };
  auto colour = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
  oc::Sh3Rgb f;
  auto add = [&](const oc::Sh3& s, const glm::vec3& c) {
    for (int i = 0; i < 9; ++i) f.c[i] += s.c[i] * c;
  };
  oc::Sh3 one;
  one.c[0] = std::sqrt(4.0f * float(M_PI));
  const int kind = std::uniform_int_distribution<int>(0, 3)(rng);
  if (kind == 0 || kind == 3) {  // sky over ground (albedo below 1)
    const glm::vec3 up = dir();
    const oc::Sh3 y = oc::sh3_basis(up);
    oc::Sh3 step;
    step.c[0] = std::sqrt(float(M_PI));
    for (int i = 1; i < 4; ++i) step.c[i] = float(M_PI) * y.c[i];
    const glm::vec3 sky = colour() + 0.1f, ground = sky * (0.3f * u(rng));
    add(step, sky - ground);
    add(one, ground);
  }
  if (kind == 1 || kind == 3) {  // suns
    const int suns = 1 + std::uniform_int_distribution<int>(0, 2)(rng);
    for (int s = 0; s < suns; ++s) add(oc::sh3_basis(dir()), colour() * (4.0f * u(rng)));
    add(one, colour() * (0.1f * u(rng)));
  }
  if (kind == 2) {  // sparse Monte Carlo projection: a few bright samples
    const int n = 2 + std::uniform_int_distribution<int>(0, 30)(rng);
    for (int s = 0; s < n; ++s) {
      const float bright = u(rng) < 0.2f ? 20.0f : 1.0f;
      add(oc::sh3_basis(dir()), colour() * (bright * 4.0f * float(M_PI) / n));
    }
  }
  return f;
}

}  // namespace

// Random plausible environments: after deringing, every channel's irradiance is non-negative on
// a dense grid (to 1e-4 of its mean); those whose irradiance already was non-negative come back
// bit-identical; the others got the weakest window (2% weaker leaves a negative irradiance).
TEST(Sh3Dering, RandomPlausibleEnvironmentsGetNonNegativeIrradiance) {
  std::mt19937 rng(23);
  int untouched = 0, deringed = 0;
  for (int k = 0; k < 300; ++k) {
    const oc::Sh3Rgb f = random_environment(rng);
    bool was_non_negative = true;
    for (int ch = 0; ch < 3; ++ch) was_non_negative &= oc::sh3_minimum(irradiance_of(channel(f, ch))) >= 0.0f;
    glm::vec2 h;
    const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
    for (int ch = 0; ch < 3; ++ch) {
      const oc::Sh3 e = irradiance_of(channel(out, ch));
      EXPECT_GE(grid_minimum(e, 20000), -1e-4f * mean_irradiance(channel(f, ch))) << k << " " << ch;
    }
    if (was_non_negative) {
      ++untouched;
      EXPECT_EQ(h, glm::vec2(1.0f)) << k;
      EXPECT_TRUE(bit_identical(out, f)) << k;
      continue;
    }
    if (h == glm::vec2(1.0f)) continue;  // within the tolerance: ringing of < 1e-6 of the mean
    ++deringed;
    EXPECT_GT(h.x, 0.0f) << k;
    const glm::vec2 weaker = oc::sh3_sinc4_window(float(width_of(h) * 1.02));
    float worst = INFINITY;
    for (int ch = 0; ch < 3; ++ch) {
      worst = std::min(worst, oc::sh3_minimum(irradiance_of(oc::sh3_apply_window(channel(f, ch), weaker))));
    }
    EXPECT_LT(worst, 0.0f) << k;
  }
  EXPECT_GT(untouched, 60);
  EXPECT_GT(deringed, 60);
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

// One window per probe: when only the red channel's irradiance rings, green and blue get the
// same window (so the probe's colour does not shift band by band).
TEST(Sh3Dering, OneWindowForAllChannels) {
  oc::Sh3Rgb f;
  const oc::Sh3 light = oc::sh3_basis({0, 0, 1});  // irradiance: the oracle, which rings
  for (int i = 0; i < 9; ++i) f.c[i] = glm::vec3(light.c[i], 0.0f, 0.0f);
  f.c[0].y = f.c[0].z = 1.0f;  // flat green and blue
  f.c[2].y = 0.3f;             // green has a gentle gradient that needs no window by itself
  glm::vec2 h;
  const oc::Sh3Rgb out = oc::sh3_dering(f, &h);
  EXPECT_LT(h.x, 1.0f);
  EXPECT_NEAR(out.c[2].y, 0.3f * h.x, 1e-7f);
  EXPECT_NEAR(out.c[6].x, light.c[6] * h.y, 1e-7f);
  glm::vec2 hg;
  const oc::Sh3 green = channel(f, 1);
  const oc::Sh3 green_out = oc::sh3_dering(green, &hg);
  EXPECT_EQ(hg, glm::vec2(1.0f));
  EXPECT_EQ(std::memcmp(&green_out, &green, sizeof green), 0);  // NOLINT(bugprone-suspicious-memory-comparison): the test asserts identical bytes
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
