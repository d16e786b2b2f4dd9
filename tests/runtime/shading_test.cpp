// CPU reference shading against closed forms: uniform sky (E = pi L), a pure normalized
// directional light (E = pi c facing it, ~0 facing away), and the split ambient + direct.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <random>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/runtime/lighting.hpp>

namespace rt = overcast::runtime;
namespace oc = overcast::codec;

namespace {
constexpr float kPi = 3.14159265358979f;

oc::Sh3Rgb uniform_sky(glm::vec3 L) {
  oc::Sh3Rgb f{};
  f.c[0] = L * std::sqrt(4.0f * kPi);  // spec/lighting.md 2: constant 1 projects to sqrt(4 pi)
  return f;
}

// (16 pi / 17) c y(d), written from spec/lighting.md 6, not from the codec.
oc::Sh3Rgb normalized_light(glm::vec3 d, glm::vec3 c) {
  const float x = d.x, y = d.y, z = d.z;
  const float b[9] = {0.282095f, -0.488603f * y, 0.488603f * z, -0.488603f * x, 1.092548f * x * y,
                      -1.092548f * y * z, 0.315392f * (3 * z * z - 1), -1.092548f * x * z, 0.546274f * (x * x - y * y)};
  oc::Sh3Rgb f{};
  for (int i = 0; i < 9; ++i) f.c[i] = c * (16.0f * kPi / 17.0f * b[i]);
  return f;
}

std::array<float, 9> basis(glm::vec3 d) {
  const float x = d.x, y = d.y, z = d.z;
  return {0.282095f, -0.488603f * y, 0.488603f * z, -0.488603f * x, 1.092548f * x * y,
          -1.092548f * y * z, 0.315392f * (3 * z * z - 1), -1.092548f * x * z, 0.546274f * (x * x - y * y)};
}

glm::vec3 eval(const oc::Sh3Rgb& f, glm::vec3 d) {
  const auto b = basis(d);
  glm::vec3 s(0.0f);
  for (int i = 0; i < 9; ++i) s += f.c[i] * b[i];
  return s;
}

// Irradiance from spec/lighting.md 3's band factors, independent of the codec.
glm::vec3 irradiance_oracle(const oc::Sh3Rgb& f, glm::vec3 n) {
  const float A[9] = {kPi, 2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4, kPi / 4, kPi / 4, kPi / 4, kPi / 4};
  const auto b = basis(n);
  glm::vec3 s(0.0f);
  for (int i = 0; i < 9; ++i) s += f.c[i] * (A[i] * b[i]);
  return s;
}

// The masked environment by quadrature: SH3 projection of f(w) g(w), g the SH3 hemisphere step
// about n, which spec/lighting.md 5 gives as g00 = sqrt(pi), g1m = pi Y1m(n): g(w) = 1/2 + (3/4) n.w.
oc::Sh3Rgb masked_oracle(const oc::Sh3Rgb& f, glm::vec3 n) {
  oc::Sh3Rgb m{};
  const int nt = 1024, np = 16;
  const double dw = 4.0 * M_PI / (nt * np);
  for (int it = 0; it < nt; ++it) {
    const double z = 1.0 - (2.0 * it + 1.0) / nt, r = std::sqrt(1.0 - z * z);
    for (int ip = 0; ip < np; ++ip) {
      const double phi = 2.0 * M_PI * (ip + 0.5) / np;
      const glm::vec3 w(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
      const glm::vec3 v = eval(f, w) * (0.5f + 0.75f * glm::dot(n, w));
      const auto b = basis(w);
      for (int k = 0; k < 9; ++k) m.c[k] += v * float(b[k] * dw);
    }
  }
  return m;
}

glm::vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  glm::vec3 v(g(rng), g(rng), g(rng));
  return glm::normalize(v);
}
}  // namespace

TEST(Shading, UniformSkyGivesPiLOnEveryNormal) {
  std::mt19937 rng(2);
  const glm::vec3 L(0.8f, 1.0f, 1.3f);
  for (int i = 0; i < 100; ++i) {
    const glm::vec3 n = random_unit(rng);
    const glm::vec3 e = rt::irradiance(uniform_sky(L), n);
    const rt::PixelShading s = rt::shade_probe_lit(uniform_sky(L), n);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(e[c], kPi * L[c], 1e-4f);
      EXPECT_NEAR(s.irradiance[c], kPi * L[c], 2e-3f) << "normal " << i;
      EXPECT_NEAR(s.direct[c], 0.0f, 1e-4f);  // no direction to extract
    }
  }
}

// The pipeline's algebra against independent pieces: the masked environment by quadrature gives
// the light (its direction from band 1, its colour within the extraction's bounds); the ambient is
// the irradiance, by band factors, of the *unmasked* environment less that light projected with
// the normalization of spec/lighting.md 6. Masking chooses the light and nothing else: the
// truncated product's own irradiance (f s_n projected to SH3) is not f's, and taking the remainder
// from it biased every probe-lit pixel (the open plane under a uniform sky 1.7% bright).
TEST(Shading, AmbientIsTheUnmaskedEnvironmentLessTheLightOfTheMaskedOne) {
  std::mt19937 rng(3);
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 d = random_unit(rng), n = random_unit(rng);
    const glm::vec3 c(1.0f, 0.5f, 0.25f);
    oc::Sh3Rgb f = normalized_light(d, c);
    const oc::Sh3Rgb sky = uniform_sky(glm::vec3(0.1f, 0.2f, 0.3f));
    for (int k = 0; k < 9; ++k) f.c[k] += sky.c[k];
    const rt::PixelShading s = rt::shade_probe_lit(f, n);
    const oc::Sh3Rgb m = masked_oracle(f, n);
    const oc::Sh3Rgb l = normalized_light(s.light.direction, s.light.color);
    oc::Sh3Rgb rem{};
    for (int k = 0; k < 9; ++k) rem.c[k] = f.c[k] - l.c[k];
    // The light is the masked environment's: along its band 1 (luminance), as the extraction takes it.
    const glm::vec3 band1(-oc::luminance(m.c[3]), -oc::luminance(m.c[1]), oc::luminance(m.c[2]));
    if (glm::length(band1) > 1e-3f && s.extraction > 0.0f) {
      EXPECT_GT(glm::dot(s.light.direction, glm::normalize(band1)), 0.999f) << "case " << i;
    }
    const glm::vec3 ambient = glm::max(irradiance_oracle(rem, n), glm::vec3(0.0f));
    const glm::vec3 direct = kPi * s.light.color * std::max(0.0f, glm::dot(n, s.light.direction));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.ambient[k], ambient[k], 2e-3f) << "case " << i;
      EXPECT_NEAR(s.direct[k], direct[k], 1e-4f) << "case " << i;
      EXPECT_NEAR(s.irradiance[k], s.ambient[k] + s.direct[k], 1e-5f);
      EXPECT_GE(s.irradiance[k], 0.0f);
    }
    EXPECT_GE(s.extraction, 0.0f);
    EXPECT_LE(s.extraction, 1.0f);
  }
}

// Facing a pure light: the mask is symmetric about n = d, so the extracted light points along d and
// nothing is attenuated. The total is within 5% of the masked environment's irradiance: the light's
// pi c', which the SH3 extraction of the masked environment overshoots by ~4%, while the ambient,
// the unmasked environment pi c less that light, clamps at 0.
TEST(Shading, FacingAPureLightExtractsItAlongTheNormal) {
  std::mt19937 rng(5);
  const glm::vec3 c(2.0f, 1.0f, 0.5f);
  for (int i = 0; i < 20; ++i) {
    const glm::vec3 d = random_unit(rng);
    const oc::Sh3Rgb f = normalized_light(d, c);
    const rt::PixelShading s = rt::shade_probe_lit(f, d);
    EXPECT_NEAR(glm::dot(s.light.direction, d), 1.0f, 1e-4f);
    EXPECT_NEAR(s.extraction, 1.0f, 1e-6f);
    const glm::vec3 want = irradiance_oracle(masked_oracle(f, d), d);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.irradiance[k], want[k], 0.05f * want[k]);
      EXPECT_NEAR(s.irradiance[k], std::max(want[k] - s.direct[k], 0.0f) + s.direct[k], 2e-3f * want[k]);
      EXPECT_GT(s.direct[k], s.ambient[k]);  // a pure light is mostly direct
    }
    // Unmasked, the plain irradiance facing a normalized light is pi c (spec/lighting.md 6).
    const glm::vec3 plain = rt::irradiance(f, d);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(plain[k], kPi * c[k], 1e-3f * kPi * c[k]);
  }
}

// Facing away from a light, runtime deringing extracts (almost) nothing.
TEST(Shading, FacingAwayTheExtractionBacksOff) {
  std::mt19937 rng(4);
  for (int i = 0; i < 100; ++i) {
    const glm::vec3 d = random_unit(rng);
    const glm::vec3 n = -d;
    const rt::PixelShading s = rt::shade_probe_lit(normalized_light(d, glm::vec3(1.0f)), n);
    EXPECT_LT(s.extraction, 0.05f);
    EXPECT_LT(s.direct.x, 0.05f * kPi);
  }
}

// Hybrid: E = chroma(probe-lit irradiance at n) * (base + directional * cosine); version-1 records
// take the cosine max(0, n . d), d the dominant direction of the probes' radiance masked to n's
// hemisphere, version-2 records hold it (cosine 1), so their luminance is base + directional
// whatever the probes' direction. Luminance checked against those, chroma against shade_probe_lit's.
TEST(Shading, HybridCombinesVertexLuminanceWithProbeChroma) {
  std::mt19937 rng(6);
  const glm::vec3 d = glm::normalize(glm::vec3(0.3f, 0.9f, -0.2f));
  oc::Sh3Rgb f = normalized_light(d, glm::vec3(1.0f, 0.8f, 0.5f));
  const oc::Sh3Rgb s = uniform_sky(glm::vec3(0.2f, 0.3f, 0.6f));
  for (int k = 0; k < 9; ++k) f.c[k] += s.c[k];
  oc::VertexLuminance v;
  v.base = 1.7f;
  v.directional = 3.2f;
  const oc::VertexLuminanceRecord rec = oc::encode_vertex_luminance(v);
  const oc::VertexLuminance q = oc::decode_vertex_luminance(rec);
  EXPECT_NEAR(q.base, v.base, 0.01f * v.base);
  int checked = 0;
  for (int i = 0; i < 50; ++i) {
    const glm::vec3 n = random_unit(rng);
    const glm::vec3 irr = rt::shade_probe_lit(f, n).irradiance;
    const float lum = 0.2126f * irr.x + 0.7152f * irr.y + 0.0722f * irr.z;
    if (lum < 1e-3f) continue;
    ++checked;
    const glm::vec3 dm = oc::sh3_dominant_direction(oc::sh3_mask_hemisphere(f, n));
    const glm::vec3 e1 = rt::shade_hybrid(rec, oc::kVertexLuminanceRecordVersionUnitCosine, n, f);
    const glm::vec3 want1 = irr / lum * (q.base + q.directional * std::max(0.0f, glm::dot(n, dm)));
    const glm::vec3 e2 = rt::shade_hybrid(rec, oc::kVertexLuminanceRecordVersion, n, f);
    const glm::vec3 want2 = irr / lum * (q.base + q.directional);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(e1[c], want1[c], 1e-3f * (1.0f + want1[c])) << "normal " << i;
      EXPECT_NEAR(e2[c], want2[c], 1e-3f * (1.0f + want2[c])) << "normal " << i;
    }
  }
  EXPECT_GT(checked, 25);
}
