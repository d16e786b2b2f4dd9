#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <overcast/codec/sh.hpp>

namespace oc = overcast::codec;

// spec/lighting.md 2: the basis at (0, 0.6, 0.8), Condon-Shortley phase.
TEST(Sh3Basis, MatchesReferenceVector) {
  const oc::Sh3 b = oc::sh3_basis({0.0f, 0.6f, 0.8f});
  const float expected[9] = {0.282095f, -0.293162f, 0.390882f, 0.0f,     0.0f,
                             -0.524423f, 0.290160f, 0.0f,      -0.196659f};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(b.c[i], expected[i], 2e-6f) << "coefficient " << i;
}

// Orthonormality by Monte Carlo over a deterministic stratified sphere grid.
TEST(Sh3Basis, IsOrthonormal) {
  double gram[9][9] = {};
  const int nt = 256, np = 512;
  for (int it = 0; it < nt; ++it) {
    const double z = 1.0 - (2.0 * it + 1.0) / nt;
    const double r = std::sqrt(1.0 - z * z);
    for (int ip = 0; ip < np; ++ip) {
      const double phi = 2.0 * M_PI * (ip + 0.5) / np;
      const oc::Sh3 b = oc::sh3_basis({static_cast<float>(r * std::cos(phi)),
                                       static_cast<float>(r * std::sin(phi)), static_cast<float>(z)});
      for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j) gram[i][j] += double(b.c[i]) * b.c[j];
    }
  }
  const double w = 4.0 * M_PI / (nt * np);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) EXPECT_NEAR(gram[i][j] * w, i == j ? 1.0 : 0.0, 2e-3) << i << "," << j;
}

// A uniform sky of radiance 1 projects to (sqrt(4 pi), 0...) and gives irradiance pi any way.
TEST(Sh3Irradiance, UniformRadianceGivesPi) {
  oc::Sh3 f;
  f.c[0] = std::sqrt(4.0f * oc::kPi);
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (int k = 0; k < 100; ++k) {
    glm::vec3 n(g(rng), g(rng), g(rng));
    n /= std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    EXPECT_NEAR(oc::sh3_irradiance(f, n), oc::kPi, 1e-5f);
  }
}

// Projecting max(0, cos) about +z by quadrature gives the zonal coefficients of spec/lighting.md 3.
TEST(Sh3Projection, ClampedCosineZonalCoefficients) {
  oc::Sh3 acc;
  const int nt = 512, np = 64;
  const float w = 4.0f * oc::kPi / (nt * np);
  for (int it = 0; it < nt; ++it) {
    const float z = 1.0f - (2.0f * it + 1.0f) / nt;
    const float r = std::sqrt(1.0f - z * z);
    for (int ip = 0; ip < np; ++ip) {
      const float phi = 2.0f * oc::kPi * (ip + 0.5f) / np;
      oc::sh3_accumulate(acc, {r * std::cos(phi), r * std::sin(phi), z}, std::max(0.0f, z), w);
    }
  }
  EXPECT_NEAR(acc.c[0], 0.886227f, 1e-3f);
  EXPECT_NEAR(acc.c[2], 1.023327f, 1e-3f);
  EXPECT_NEAR(acc.c[6], 0.495416f, 1e-3f);
  for (int i : {1, 3, 4, 5, 7, 8}) EXPECT_NEAR(acc.c[i], 0.0f, 1e-3f);
}
