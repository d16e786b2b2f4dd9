// The shading model's steps against closed forms and spec/lighting.md's vectors (independent oracles:
// brute-force quadrature, the published constants).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/render/constants_shading.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include "test_scenes.hpp"

namespace overcast::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An independent oracle for the masking table: the triple integrals by quadrature. A product of
// three band <= 2 harmonics is a polynomial of degree <= 6, so 8 Gauss-Legendre nodes in z (exact
// to degree 15) times 16 azimuths (exact below trigonometric degree 16) integrate it exactly.
double triple_by_quadrature(int a, int b, int c) {
  constexpr int kNz = 8, kNphi = 16;
  double sum = 0.0;
  for (int i = 0; i < kNz; ++i) {
    // Node i of Gauss-Legendre by Newton on P_8, and its weight.
    double x = std::cos(kPi * (i + 0.75) / (kNz + 0.5)), dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= kNz; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = kNz * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    const double w = 2.0 / ((1.0 - x * x) * dp * dp), r = std::sqrt(std::max(0.0, 1.0 - x * x));
    for (int j = 0; j < kNphi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / kNphi, px = r * std::cos(phi), py = r * std::sin(phi), pz = x;
      const double y[9] = {0.282094791773878, -0.488602511902920 * py, 0.488602511902920 * pz,
                           -0.488602511902920 * px, 1.092548430592079 * px * py, -1.092548430592079 * py * pz,
                           0.315391565252520 * (3.0 * pz * pz - 1.0), -1.092548430592079 * px * pz,
                           0.546274215296040 * (px * px - py * py)};
      sum += w * (2.0 * kPi / kNphi) * y[a] * y[b] * y[c];
    }
  }
  return sum;
}

TEST(ShadingModel, MaskTableIsTheTripleIntegralsByQuadrature) {
  const TripleMaskTable& t = triple_mask_table();
  int nonzero = 0, exact = 0;
  double worst = 0.0;
  for (int k = 0; k < 9; ++k)
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 4; ++j) {
        const double q = triple_by_quadrature(i, j, k);
        const float v = t[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        if (std::abs(q) < 1e-9) {
          EXPECT_EQ(v, 0.0f) << "k " << k << " i " << i << " j " << j;  // vanishes analytically
          continue;
        }
        ++nonzero;
        exact += v == static_cast<float>(q);
        worst = std::max(worst, std::abs(double(v) - q) / std::abs(q));
        EXPECT_NEAR(v, q, 1e-7 * std::abs(q)) << "k " << k << " i " << i << " j " << j;
      }
  std::printf("mask table: %d non-zero entries, %d the float of the quadrature exactly, worst %.3g relative\n",
              nonzero, exact, worst);
  // Gamma_00k = y0 delta_0k: the integral of y0^3 is 1 / sqrt(4 pi).
  EXPECT_NEAR(t[0][0][0], 1.0 / std::sqrt(4.0 * kPi), 1e-7);
  // Symmetric in its indices where the table holds both orders (j and i below 4).
  for (int k = 0; k < 9; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) EXPECT_EQ(t[k][i][j], t[k][j][i]);
}

TEST(ShadingModel, MaskTimesOneIntegratesToHemisphereSolidAngle) {
  codec::Sh3Rgb one;
  one.c[0] = glm::vec3(3.544907702f);  // the projection of the constant 1
  for (const glm::vec3 n : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f))}) {
    const codec::Sh3Rgb h = codec::sh3_mask_hemisphere(one, n);
    // The integral of f over the sphere is sqrt(4 pi) f_0.
    EXPECT_NEAR(h.c[0].x * 3.544907702f, 2.0 * kPi, 1e-4);
    // The product of 1 and the mask is the mask: g00 = sqrt(pi), g1m = pi Y1m(n), g2m = 0.
    const codec::Sh3 y = codec::sh3_basis(n);
    EXPECT_NEAR(h.c[0].y, 1.772454f, 1e-5f);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(h.c[i].z, kPi * y.c[i], 1e-5);
    for (int i = 4; i < 9; ++i) EXPECT_NEAR(h.c[i].x, 0.0f, 1e-5f);
  }
}

TEST(ShadingModel, MaskMatchesBruteForceProjection) {
  // Project f(w) * step(dot(w, n)) by dense Monte Carlo (stratified) and compare with the
  // triple product. Only bands 0-1 of the true product are exact under SH3 truncation of the
  // mask (its band 2 is 0 but higher bands are not), so compare the SH3 product of the SH3
  // truncations: i.e. the projection of f_sh3(w) * mask_sh3(w).
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  codec::Sh3Rgb f;
  for (auto& c : f.c) c = glm::vec3(g(rng), g(rng), g(rng));
  const glm::vec3 n = glm::normalize(glm::vec3(0.2f, 0.9f, -0.4f));
  const codec::Sh3 yn = codec::sh3_basis(n);
  codec::Sh3 mask;
  mask.c[0] = 1.772453851f;
  for (int i = 1; i < 4; ++i) mask.c[i] = codec::kPi * yn.c[i];
  codec::Sh3Rgb brute;
  const int kZ = 200, kPhi = 400;
  for (int a = 0; a < kZ; ++a)
    for (int b = 0; b < kPhi; ++b) {
      const float z = 1.0f - 2.0f * (a + 0.5f) / kZ, r = std::sqrt(1.0f - z * z);
      const float ph = 2.0f * codec::kPi * (b + 0.5f) / kPhi;
      const glm::vec3 w(r * std::cos(ph), r * std::sin(ph), z);
      const glm::vec3 value = codec::sh3_evaluate(f, w) * codec::sh3_evaluate(mask, w);
      codec::sh3_accumulate(brute, w, value, 4.0f * codec::kPi / (kZ * kPhi));
    }
  const codec::Sh3Rgb h = codec::sh3_mask_hemisphere(f, n);
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(h.c[i][c], brute.c[i][c], 2e-3f) << i << "," << c;
}

TEST(ShadingModel, DominantLightOfPureNormalizedLightExtractsExactly) {
  // spec/lighting.md 6: (16 pi / 17) y(+z) = (0.834096, 0, 1.444697, 0, 0, 0, 1.865095, 0, 0).
  const codec::Sh3Rgb plus_z = test::sky_and_light(glm::vec3(0.0f), {0, 0, 1}, glm::vec3(1.0f));
  const float expected[9] = {0.834096f, 0, 1.444697f, 0, 0, 0, 1.865095f, 0, 0};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(plus_z.c[i].x, expected[i], 1e-5f);
  EXPECT_NEAR(codec::kDominantLightNorm, 16.0 * kPi / 17.0, 1e-6);
  // The least squares' scale is 1 / (g . g) of the convolved normalized light, 867 / (316 pi),
  // spread over the band weights (2/3)^2 and (1/4)^2: 204 / 79 = (867 / (316 pi)) (16 pi / 17).
  EXPECT_NEAR(codec::kDominantIntensityScale, 204.0 / 79.0, 1e-6);
  EXPECT_NEAR(codec::kDominantIntensityScale, 867.0 / (316.0 * kPi) * (16.0 * kPi / 17.0), 1e-6);
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  for (int t = 0; t < 20; ++t) {
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const glm::vec3 color(0.5f + t * 0.1f, 1.0f, 2.0f);
    const codec::Sh3Rgb f = test::sky_and_light(glm::vec3(0.0f), d, color);
    const glm::vec3 dd = codec::sh3_dominant_direction(f);
    EXPECT_NEAR(glm::dot(dd, d), 1.0f, 1e-5f);
    const glm::vec3 c = codec::sh3_dominant_intensity(f, dd);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], color[k], 1e-4f * color[k]);
    // Band 0 does not take part: adding a sky changes nothing.
    const glm::vec3 c2 = codec::sh3_dominant_intensity(test::sky_and_light(glm::vec3(0.7f), d, color), dd);
    EXPECT_NEAR(c2.y, color.y, 1e-4f);
  }
}

TEST(ShadingModel, IrradianceTermsOfPureLightFacingIt) {
  // Extraction without masking/deringing: ambient ~0, the light gives irradiance pi at n = d,
  // i.e. exit radiance exactly 1 for albedo 1 (the normalization of spec/lighting.md 6).
  Features f = Features::none();
  f.dominant = true;
  const glm::vec3 d = glm::normalize(glm::vec3(0.3f, 0.8f, -0.2f));
  const IrradianceTerms t = irradiance_terms(test::sky_and_light(glm::vec3(0.0f), d, glm::vec3(1.0f)), d, f);
  EXPECT_NEAR(t.dominant_color.x, kPi, 1e-3);
  EXPECT_NEAR(t.n_dot_l, 1.0f, 1e-5f);
  EXPECT_NEAR(t.ambient.x, 0.0f, 1e-4f);
  // All features off: plain SH3 irradiance; a uniform sky L gives pi L whatever the normal.
  const IrradianceTerms sky = irradiance_terms(test::sky_and_light(glm::vec3(0.25f), d, glm::vec3(0.0f)),
                                               glm::vec3(0, -1, 0), Features::none());
  EXPECT_NEAR(sky.ambient.y, 0.25 * kPi, 1e-5);
}

// The CPU reference is the runtime's model: with every switch on, irradiance_terms equals
// runtime::shade_probe_lit, and the table the GPU uploads gives the codec's masking.
TEST(ShadingModel, MatchesRuntimeReferenceShading) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  for (int t = 0; t < 200; ++t) {
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    codec::Sh3Rgb f = test::sky_and_light(glm::vec3(0.1f + 0.05f * g(rng) * g(rng)), d,
                                          glm::vec3(1.0f, 0.8f, 0.6f) * std::abs(g(rng)));
    for (auto& c : f.c) c += 0.02f * glm::vec3(g(rng), g(rng), g(rng));
    const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const runtime::PixelShading ref = runtime::shade_probe_lit(f, n);
    const IrradianceTerms ours = irradiance_terms(f, n, Features{});
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(ours.ambient[c], ref.ambient[c], 1e-4f + 1e-4f * ref.ambient[c]) << t;
      EXPECT_NEAR(ours.dominant_color[c] * ours.n_dot_l, ref.direct[c], 1e-4f + 1e-4f * ref.direct[c]) << t;
    }
  }
  // A uniform sky has no dominant light: nothing is extracted, whatever the masking makes of it.
  const IrradianceTerms sky = irradiance_terms(test::sky_and_light(glm::vec3(0.3f), {0, 1, 0}, glm::vec3(0.0f)),
                                               glm::vec3(1, 0, 0), Features{});
  EXPECT_EQ(sky.dominant_color, glm::vec3(0.0f));
}

// Hybrid: what both renderers compute with full visibility (combine_hybrid_lit of the CPU
// reference, which the shader mirrors) is runtime::shade_hybrid, what `overcast export` writes.
TEST(ShadingModel, HybridMatchesTheRuntimeAndExport) {
  std::mt19937 rng(12);
  std::normal_distribution<float> g;
  for (int t = 0; t < 200; ++t) {
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const codec::Sh3Rgb f = test::sky_and_light(glm::vec3(0.1f, 0.12f, 0.15f) * (1.0f + std::abs(g(rng))), d,
                                                glm::vec3(1.0f, 0.8f, 0.6f) * std::abs(g(rng)));
    const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    const codec::VertexLuminance v{0.3f + std::abs(g(rng)), std::abs(g(rng))};
    const codec::VertexLuminanceRecord rec = codec::encode_vertex_luminance(v);
    const codec::VertexLuminance q = codec::decode_vertex_luminance(rec);
    const IrradianceTerms terms = irradiance_terms(f, n, Features{});
    const glm::vec3 lit = terms.ambient + terms.dominant_color * terms.n_dot_l;
    for (std::uint32_t version : {codec::kVertexLuminanceRecordVersionUnitCosine, codec::kVertexLuminanceRecordVersion}) {
      const glm::vec3 ours = combine_hybrid_lit(q, codec::hybrid_cosine(version, terms.n_dot_l), 1.0f, lit);
      const glm::vec3 runtime_value = runtime::shade_hybrid(rec, version, n, f);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ours[c], runtime_value[c], 1e-4f * (1.0f + ours[c])) << t << " v" << version;
    }
  }
}

TEST(ShadingModel, DeringFractionFallsAwayFromTheLight) {
  EXPECT_FLOAT_EQ(dering_fraction(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(dering_fraction(codec::kRuntimeDeringCosHi), 1.0f);
  EXPECT_FLOAT_EQ(dering_fraction(codec::kRuntimeDeringCosLo), 0.0f);
  EXPECT_FLOAT_EQ(dering_fraction(-1.0f), 0.0f);
  EXPECT_NEAR(dering_fraction(0.5f * (codec::kRuntimeDeringCosLo + codec::kRuntimeDeringCosHi)), 0.5f, 1e-6f);
  for (float x = -1.0f; x < 1.0f; x += 0.01f)  // NOLINT(clang-analyzer-security.FloatLoopCounter): the accumulated 0.01 steps are the sampled values
    EXPECT_LE(dering_fraction(x), dering_fraction(x + 0.01f) + 1e-7f);
}

TEST(ShadingModel, HybridCombination) {
  const glm::vec3 probe(0.6f, 0.3f, 0.1f);
  const glm::vec3 e = combine_hybrid_lit({1.0f, 2.0f}, 0.5f, 0.5f, probe);
  // luminance(e) = base + directional * cosine * visibility = 1.5; chroma preserved.
  EXPECT_NEAR(codec::luminance(e), 1.5f, 1e-5f);
  EXPECT_NEAR(e.x / e.y, 2.0f, 1e-5f);
  EXPECT_EQ(combine_hybrid_lit({1.0f, 0.0f}, 1.0f, 1.0f, glm::vec3(0.0f)), glm::vec3(1.0f));  // white when dark
  EXPECT_NEAR(codec::luminance(combine_hybrid_lit({1.0f, 2.0f}, -0.3f, 1.0f, probe)), 1.0f, 1e-5f);
}

TEST(ShadingModel, AtlasTrilinearReproducesCornersAndLinearFields) {
  AtlasBox box;
  box.center = {1.0f, 2.0f, 3.0f};
  const float c = std::cos(0.4f), s = std::sin(0.4f);
  box.axes = {glm::vec3(c, 0, -s), glm::vec3(0, 1, 0), glm::vec3(s, 0, c)};
  box.half_extent = {0.5f, 1.0f, 2.0f};
  AtlasBlock block;
  for (int k = 0; k < 8; ++k) block[k].c[0] = glm::vec3(float(k & 1), float((k >> 1) & 1), float(k >> 2));
  // Corner k sits at centre + sum (+-half) axes, and the block's value there is corner k's.
  for (int k = 0; k < 8; ++k) {
    glm::vec3 p = box.center;
    for (int a = 0; a < 3; ++a) p += box.axes[a] * (((k >> a) & 1) ? 1.0f : -1.0f) * box.half_extent[a];
    const glm::vec3 t = box_local(box, p);
    const codec::Sh3Rgb v = sample_atlas_block(block, t);
    EXPECT_NEAR(glm::length(v.c[0] - block[k].c[0]), 0.0f, 1e-5f);
  }
  // A field linear in each local coordinate is reproduced exactly at the centre and beyond (clamped).
  EXPECT_NEAR(sample_atlas_block(block, box_local(box, box.center)).c[0].x, 0.5f, 1e-6f);
  EXPECT_NEAR(sample_atlas_block(block, box_local(box, box.center + box.axes[0] * 10.0f)).c[0].x, 1.0f, 1e-6f);
}

// The object atlas is a cache: every box is evaluated after reset, then only the boxes that
// moved; switching occlusion re-evaluates all; its corners are the field's blend at the corner
// with the corner's direction from the centre as orientation, the runtime's model.
TEST(ShadingModel, ObjectAtlasEvaluatesOnlyWhatMoved) {
  std::vector<Probe> probes;
  for (int i = 0; i < 12; ++i) {
    Probe p;
    const int row = i / 4;  // integer division: the grid row
    p.position = {0.7f * static_cast<float>(i % 4), 0.5f * static_cast<float>(row), 0.3f * static_cast<float>(i % 3)};
    p.radiance = test::sky_and_light(glm::vec3(0.1f * static_cast<float>(i + 1)), glm::normalize(glm::vec3(1, 2, 3)), glm::vec3(0.5f));
    probes.push_back(p);
  }
  Lighting l;
  l.records = encode_probes(probes);
  for (int b = 0; b < 3; ++b) l.boxes.push_back(test::box_around(glm::vec3(0.5f * b), glm::vec3(0.5f * b + 0.4f)));
  const ProbeField field(l.records);
  ObjectAtlas atlas;
  atlas.reset(l, field);
  EXPECT_EQ(atlas.update(true), 3u);
  EXPECT_EQ(atlas.update(true), 0u);
  EXPECT_TRUE(atlas.set_box(1, l.boxes[1]).ok());  // unchanged: stays clean
  EXPECT_EQ(atlas.update(true), 0u);
  AtlasBox moved = l.boxes[1];
  moved.center += glm::vec3(0.3f, 0.0f, 0.0f);
  ASSERT_TRUE(atlas.set_box(1, moved).ok());
  EXPECT_EQ(atlas.update(true), 1u);
  EXPECT_EQ(atlas.update(false), 3u);  // occlusion switched
  EXPECT_FALSE(atlas.set_box(7, moved).ok());
  moved.half_extent.x = 0.0f;
  EXPECT_FALSE(atlas.set_box(1, moved).ok());
  const AtlasBlock block = atlas.block(1);
  const AtlasBox& box = atlas.box(1);
  for (int k = 0; k < 8; ++k) {
    glm::vec3 offset(0.0f);
    for (int a = 0; a < 3; ++a) offset += box.axes[a] * (((k >> a) & 1) ? 1.0f : -1.0f) * box.half_extent[a];
    const codec::Sh3Rgb want = field.radiance_at(box.center + offset, glm::normalize(offset), runtime::WeightOptions(false));
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(glm::length(block[k].c[i] - want.c[i]), 0.0f, 1e-5f) << "corner " << k;
  }
}

// With the bake's records, the atlas comes from the runtime's weights: one valid probe (an invalid
// one beside it is skipped) gives every corner that probe's decoded radiance.
TEST(ShadingModel, AtlasFromRecordsUsesTheRuntimeWeights) {
  codec::Sh3Rgb lit = test::sky_and_light(glm::vec3(0.2f, 0.3f, 0.4f), glm::normalize(glm::vec3(1, 2, 3)), glm::vec3(0.5f));
  codec::Sh3Rgb other = test::sky_and_light(glm::vec3(5.0f), {0, 1, 0}, glm::vec3(0.0f));
  Lighting l;
  format::ProbePosition valid, invalid;
  valid.position[0] = 0.5f;
  invalid.position[0] = 0.1f;  // nearer, but buried
  invalid.flags = 0;
  const std::vector<format::ProbePosition> positions = {valid, invalid};
  const std::vector<codec::ProbeShRecord> sh = {codec::encode_probe_sh(lit), codec::encode_probe_sh(other)};
  l.records = own_probe_records(positions, sh);
  const codec::Sh3Rgb decoded = codec::decode_probe_sh(l.records.sh[0]);
  l.boxes = {AtlasBox{}};
  const ProbeField field(l.records);
  ObjectAtlas atlas;
  atlas.reset(l, field);
  atlas.update(true);
  for (const auto& corner : atlas.block(0))
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(glm::length(corner.c[i] - decoded.c[i]), 0.0f, 1e-5f);
  Scene s;
  s.lighting = l;
  s.lighting.records = own_probe_records(positions, sh, std::vector<codec::OcclusionRecord>(1), 16.0f);  // must match the positions
  EXPECT_FALSE(validate_scene(s).ok());
}

TEST(ShadingModel, FeatureParsing) {
  auto f = Features::parse("-masking,-cone");
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->masking);
  EXPECT_FALSE(f->cone_dominant);
  EXPECT_FALSE(f->cone_direct);
  EXPECT_TRUE(f->dominant && f->dering && f->occlusion && f->object_shadow && f->hybrid);
  auto s = Features::parse("-object_shadow");
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->object_shadow);
  EXPECT_TRUE(s->occlusion);
  EXPECT_EQ(s->to_string().find("object_shadow"), std::string::npos);
  EXPECT_EQ(Features::parse("none," + s->to_string())->to_string(), s->to_string());  // the list is of what is on
  EXPECT_FALSE(Features::none().object_shadow);
  auto g = Features::parse("none,+hybrid");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->to_string(), "hybrid");
  EXPECT_EQ(Features::parse("all")->to_string(), Features{}.to_string());
  auto bad = Features::parse("masking,sparkles");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("sparkles"), std::string::npos);
}

}  // namespace
}  // namespace overcast::render
