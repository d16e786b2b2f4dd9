// Linear SH3 operations against spec/lighting.md's closed forms and independent quadrature.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <tuple>

#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>

#include "random_sh.hpp"

namespace oc = overcast::codec;

namespace {

using overcast::test::random_sh;
using overcast::test::random_unit;

// Gauss-Legendre in z (16 nodes) x uniform phi (32 steps): exact for the degree-6 polynomials of
// the triple product and accurate to ~1e-6 for the smooth projections below.
void sphere_quadrature(const std::function<void(const glm::vec3&, double)>& fn, int nz = 16, int nphi = 32) {
  // Nodes by Newton on P_n, computed here so the test depends on nothing in codec.
  for (int i = 0; i < nz; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (nz + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= nz; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = nz * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-15) break;
    }
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    const double r = std::sqrt(1.0 - x * x);
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * M_PI * (j + 0.5) / nphi;
      fn(glm::vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(x)), w * 2.0 * M_PI / nphi);
    }
  }
}

}  // namespace

TEST(Sh3Convolve, BandFactorsAreTheCosineLobe) {
  std::mt19937 rng(1);
  const oc::Sh3 f = random_sh(rng);
  const oc::Sh3 e = oc::sh3_convolve_cosine(f);
  const double a[3] = {M_PI, 2.0 * M_PI / 3.0, M_PI / 4.0};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(e.c[i], a[oc::sh3_band(i)] * f.c[i], 1e-6) << i;
  // Convolving then evaluating is the irradiance.
  for (int k = 0; k < 20; ++k) {
    const glm::vec3 n = random_unit(rng);
    EXPECT_NEAR(oc::sh3_evaluate(e, n), oc::sh3_irradiance(f, n), 1e-5);
  }
}

// spec/lighting.md 3: the cosine-convolved unit directional light is E(z) = 1/4 + z/2 + (15 z^2 - 5)/32.
TEST(Sh3Convolve, DirectionalLightIrradianceClosedForm) {
  std::mt19937 rng(2);
  for (int k = 0; k < 50; ++k) {
    const glm::vec3 d = random_unit(rng), n = random_unit(rng);
    const oc::Sh3 light = oc::sh3_basis(d);  // a unit delta projects to y(d)
    const double z = d.x * n.x + d.y * n.y + d.z * n.z;
    EXPECT_NEAR(oc::sh3_irradiance(light, n), 0.25 + z / 2 + (15 * z * z - 5) / 32, 2e-6);
  }
}

// spec/lighting.md 3: f_lm = sqrt(4 pi / (2l+1)) z_l Y_lm(n) reproduces max(0, n.w) projected by quadrature.
TEST(Sh3RotateZonal, ClampedCosineMatchesQuadrature) {
  std::mt19937 rng(3);
  for (int k = 0; k < 5; ++k) {
    const glm::vec3 n = random_unit(rng);
    const oc::Sh3 r = oc::sh3_rotate_zonal({0.886227f, 1.023327f, 0.495416f}, n);
    double proj[9] = {};
    sphere_quadrature(
        [&](const glm::vec3& w, double wt) {
          const double v = std::max(0.0f, n.x * w.x + n.y * w.y + n.z * w.z);
          const oc::Sh3 y = oc::sh3_basis(w);
          for (int i = 0; i < 9; ++i) proj[i] += wt * v * y.c[i];
        },
        64, 128);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.c[i], proj[i], 2e-4) << i;
  }
}

TEST(Sh3Tensor, Has83EntriesSymmetricUnderPermutation) {
  const auto t = oc::sh3_triple_product_tensor();
  ASSERT_EQ(t.size(), 83u);
  std::set<std::tuple<int, int, int>> present;
  std::set<std::tuple<int, int, int>> distinct;
  double value[9][9][9] = {};
  for (const auto& e : t) {
    EXPECT_TRUE(present.insert({e.i, e.j, e.k}).second) << "duplicate entry";
    value[e.i][e.j][e.k] = e.value;
    int s[3] = {e.i, e.j, e.k};
    std::sort(s, s + 3);
    distinct.insert({s[0], s[1], s[2]});
  }
  EXPECT_EQ(distinct.size(), 25u);
  for (const auto& e : t) {
    const int i = e.i, j = e.j, k = e.k;
    for (auto [a, b, c] : {std::tuple{i, k, j}, std::tuple{j, i, k}, std::tuple{j, k, i}, std::tuple{k, i, j},
                           std::tuple{k, j, i}})
      EXPECT_FLOAT_EQ(value[a][b][c], e.value) << i << j << k;
  }
}

// Every entry of all 729 (zeros included) against Gauss-Legendre quadrature of sh3_basis().
TEST(Sh3Tensor, MatchesQuadratureOfBasisTriples) {
  double q[9][9][9] = {};
  sphere_quadrature([&](const glm::vec3& w, double wt) {
    const oc::Sh3 y = oc::sh3_basis(w);
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j)
        for (int k = 0; k < 9; ++k) q[i][j][k] += wt * y.c[i] * y.c[j] * y.c[k];
  });
  double value[9][9][9] = {};
  for (const auto& e : oc::sh3_triple_product_tensor()) value[e.i][e.j][e.k] = e.value;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (int k = 0; k < 9; ++k) EXPECT_NEAR(value[i][j][k], q[i][j][k], 2e-6) << i << j << k;
  // Gamma_00k = Y00 delta: the constant case below relies on it.
  EXPECT_NEAR(value[0][0][0], 0.28209479, 1e-7);
}

// spec/lighting.md 5: a constant c (f0 = c sqrt(4 pi)) times g returns c g.
TEST(Sh3Product, ConstantTimesGIsScaledG) {
  std::mt19937 rng(4);
  for (int k = 0; k < 10; ++k) {
    const float c = std::uniform_real_distribution<float>(-3, 3)(rng);
    oc::Sh3 f;
    f.c[0] = c * std::sqrt(4.0f * oc::kPi);
    const oc::Sh3 g = random_sh(rng);
    const oc::Sh3 h = oc::sh3_product(f, g);
    const oc::Sh3 h2 = oc::sh3_product(g, f);
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(h.c[i], c * g.c[i], 2e-5f * (1 + std::abs(c * g.c[i])));
      EXPECT_NEAR(h2.c[i], h.c[i], 1e-5f);
    }
  }
}

// The product is the SH3 projection of f(w) g(w), by independent quadrature.
TEST(Sh3Product, MatchesProjectionOfPointwiseProduct) {
  std::mt19937 rng(5);
  for (int k = 0; k < 10; ++k) {
    const oc::Sh3 f = random_sh(rng), g = random_sh(rng);
    double proj[9] = {};
    sphere_quadrature([&](const glm::vec3& w, double wt) {
      const double v = double(oc::sh3_evaluate(f, w)) * oc::sh3_evaluate(g, w);
      const oc::Sh3 y = oc::sh3_basis(w);
      for (int i = 0; i < 9; ++i) proj[i] += wt * v * y.c[i];
    });
    const oc::Sh3 h = oc::sh3_product(f, g);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(h.c[i], proj[i], 1e-4) << i;
    // The RGB overload is the scalar product per channel.
    oc::Sh3Rgb frgb;
    for (int i = 0; i < 9; ++i) frgb.c[i] = glm::vec3(f.c[i], 2.0f * f.c[i], -f.c[i]);
    const oc::Sh3Rgb hrgb = oc::sh3_product(frgb, g);
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(hrgb.c[i].x, h.c[i], 1e-5);
      EXPECT_NEAR(hrgb.c[i].y, 2.0f * h.c[i], 2e-5);
      EXPECT_NEAR(hrgb.c[i].z, -h.c[i], 1e-5);
    }
  }
}

// spec/lighting.md 5: g00 = sqrt(pi), g1m = pi Y1m(n), g2m = 0; mask times 1 integrates to 2 pi.
TEST(Sh3Mask, HemisphereCoefficientsAndSolidAngle) {
  std::mt19937 rng(6);
  for (int k = 0; k < 20; ++k) {
    const glm::vec3 n = random_unit(rng);
    const oc::Sh3 m = oc::sh3_hemisphere_mask(n);
    const oc::Sh3 y = oc::sh3_basis(n);
    EXPECT_NEAR(m.c[0], 1.772454f, 1e-5f);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(m.c[i], oc::kPi * y.c[i], 1e-5f);
    for (int i = 4; i < 9; ++i) EXPECT_NEAR(m.c[i], 0.0f, 1e-6f);
    oc::Sh3Rgb one;
    one.c[0] = glm::vec3(std::sqrt(4.0f * oc::kPi));
    const oc::Sh3Rgb masked = oc::sh3_mask_hemisphere(one, n);
    // The integral of an SH function is f0 sqrt(4 pi).
    EXPECT_NEAR(masked.c[0].x * std::sqrt(4.0f * oc::kPi), 2.0f * oc::kPi, 1e-4f);
  }
}

// Masking a uniform sky to the upper hemisphere: irradiance at the normal itself is still ~pi
// (all the light it sees is in front), straight away from it ~0 (order-3 truncation aside).
TEST(Sh3Mask, MaskedUniformSkyKeepsFrontIrradiance) {
  oc::Sh3Rgb one;
  one.c[0] = glm::vec3(std::sqrt(4.0f * oc::kPi));
  const glm::vec3 n(0.0f, 1.0f, 0.0f);
  const oc::Sh3Rgb masked = oc::sh3_mask_hemisphere(one, n);
  // Exact order-3 projection of the step, cosine-convolved: E(z) = pi/2 + (pi/2) z (band 2 is 0).
  for (float z : {-1.0f, -0.3f, 0.0f, 0.5f, 1.0f}) {
    const glm::vec3 d(std::sqrt(1 - z * z), z, 0.0f);
    EXPECT_NEAR(oc::sh3_irradiance(masked, d).x, oc::kPi / 2 + oc::kPi / 2 * z, 2e-4f) << z;
  }
}

// The masking fast path (band-2-free mask) equals the general product with the mask.
TEST(Sh3Mask, MaskEqualsProductWithMask) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (int k = 0; k < 50; ++k) {
    oc::Sh3Rgb f;
    for (auto& c : f.c) c = glm::vec3(g(rng), g(rng), g(rng));
    const glm::vec3 n = random_unit(rng);
    const oc::Sh3Rgb a = oc::sh3_mask_hemisphere(f, n);
    const oc::Sh3Rgb b = oc::sh3_product(f, oc::sh3_hemisphere_mask(n));
    for (int i = 0; i < 9; ++i)
      for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a.c[i][ch], b.c[i][ch], 1e-5f);
  }
}
