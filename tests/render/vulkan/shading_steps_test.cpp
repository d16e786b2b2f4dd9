// Each step of the shading model, as shade.comp runs it (shaders/shading_steps.comp, one compute
// dispatch a step), against its C++ counterpart (codec, render/shading_model.hpp), case by case:
// 4096 random cases a step (seeded), within 1e-6 of the value's scale, max(1, |cpu|). Both sides
// are float32; what differs is only the order of operations and the compiler's contractions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

constexpr int kCases = 4096;
constexpr double kTolerance = 1e-6;

glm::vec3 unit(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (;;) {
    const glm::vec3 v(g(rng), g(rng), g(rng));
    if (glm::dot(v, v) > 1e-6f) return glm::normalize(v);
  }
}

// A probe's radiance: a positive band 0, the other bands up to half of it either way, so some
// directions read negative before deringing (what the masking and extraction must handle).
codec::Sh3Rgb radiance(std::mt19937& rng) {
  std::uniform_real_distribution<float> dc(0.05f, 3.0f), rest(-0.5f, 0.5f);
  codec::Sh3Rgb f;
  const glm::vec3 c0(dc(rng), dc(rng), dc(rng));
  f.c[0] = c0;
  for (int i = 1; i < 9; ++i) f.c[i] = glm::vec3(rest(rng), rest(rng), rest(rng)) * c0;
  return f;
}

// Runs `step` on the cases and compares lane by lane with `cpu`; `lanes` of the result are read,
// each through `map` on both sides first (the identity unless a step is ill-conditioned).
void expect_step(ShadingStep step, const std::vector<ShadingStepCase>& cases,
                 const std::function<glm::vec4(const ShadingStepCase&)>& cpu, int lanes, const char* name,
                 const std::function<double(double)>& map = [](double x) { return x; }) {
  auto gpu = run_shading_step_on_device(step, cases);
  if (!gpu && gpu.error().code == ErrorCode::kNoDevice) OVERCAST_SKIP_WITHOUT_VULKAN(gpu.error().message);
  ASSERT_TRUE(gpu.ok()) << gpu.error().message;
  ASSERT_EQ(gpu->size(), cases.size());
  double worst = 0.0;
  std::size_t bad = 0, first_bad = cases.size();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const glm::vec4 c = cpu(cases[i]), g = (*gpu)[i];
    for (int k = 0; k < lanes; ++k) {
      const double cm = map(double(c[k])), gm = map(double(g[k]));
      const double err = std::abs(gm - cm) / std::max(1.0, std::abs(cm));
      worst = std::max(worst, err);
      if (!(err <= kTolerance)) {
        ++bad;
        first_bad = std::min(first_bad, i);
      }
    }
  }
  std::printf("%s: %zu cases, worst difference %.3g of max(1, |cpu|)\n", name, cases.size(), worst);
  EXPECT_EQ(bad, 0u) << name << ": first case " << first_bad << ", gpu "
                     << (first_bad < cases.size() ? (*gpu)[first_bad].x : 0.0f) << " cpu "
                     << (first_bad < cases.size() ? cpu(cases[first_bad]).x : 0.0f);
}

std::vector<ShadingStepCase> probe_cases(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<ShadingStepCase> cases(kCases);
  for (ShadingStepCase& c : cases) {
    c.radiance = radiance(rng);
    c.v = unit(rng);
  }
  return cases;
}

glm::vec4 xyz(const glm::vec3& v) { return glm::vec4(v, 0.0f); }

TEST(ShadingSteps, IrradianceMatchesTheCodec) {
  expect_step(ShadingStep::kIrradiance, probe_cases(1),
              [](const ShadingStepCase& c) { return xyz(codec::sh3_irradiance(c.radiance, c.v)); }, 3, "irradiance");
}

TEST(ShadingSteps, DominantDirectionMatches) {
  auto cases = probe_cases(2);
  cases[0].radiance = codec::Sh3Rgb{};  // no band 1: the fixed up direction on both sides
  cases[0].radiance.c[0] = glm::vec3(1.0f);
  expect_step(ShadingStep::kDominantDirection, cases,
              [](const ShadingStepCase& c) { return xyz(codec::sh3_dominant_direction(c.radiance)); }, 3, "dominant direction");
}

TEST(ShadingSteps, DominantIntensityMatches) {
  expect_step(ShadingStep::kDominantIntensity, probe_cases(3),
              [](const ShadingStepCase& c) { return xyz(codec::sh3_dominant_intensity(c.radiance, c.v)); }, 3,
              "dominant intensity");
}

// Compared as the half-angle, atan(tan): near a hemisphere (cos a -> 0) tan a magnifies one ulp of
// the cosine a thousandfold (96.7470 against 96.7459: the same angle to 1.2e-7 rad), and what the
// cone uses is the angle, clamped far below there.
TEST(ShadingSteps, LobeTanHalfMatchesIncludingFlatLobes) {
  auto cases = probe_cases(4);
  std::mt19937 rng(40);
  std::uniform_real_distribution<float> s(0.0f, 3.0f);
  // Band 1 from none to three times band 0: narrow lobes, wide ones and the flat cap.
  for (ShadingStepCase& c : cases)
    for (int i = 1; i < 4; ++i) c.radiance.c[i] *= s(rng);
  cases[1].radiance = codec::Sh3Rgb{};  // no light at all: flat
  expect_step(ShadingStep::kLobeTanHalf, cases,
              [](const ShadingStepCase& c) { return glm::vec4(lobe_tan_half(c.radiance), 0, 0, 0); }, 1,
              "lobe half-angle", [](double t) { return std::atan(t); });
}

TEST(ShadingSteps, DeringFractionMatchesOverTheWholeRange) {
  std::vector<ShadingStepCase> cases(kCases);
  for (int i = 0; i < kCases; ++i) cases[i].a = -1.0f + 2.0f * float(i) / float(kCases - 1);
  expect_step(ShadingStep::kDeringFraction, cases,
              [](const ShadingStepCase& c) { return glm::vec4(dering_fraction(c.a), 0, 0, 0); }, 1, "dering fraction");
}

TEST(ShadingSteps, HybridCosineMatchesForBothRecordVersions) {
  std::vector<ShadingStepCase> cases(kCases);
  constexpr int kPairs = kCases / 2;  // each cosine once per record version
  for (int i = 0; i < kCases; ++i) {
    const int pair = i / 2;
    cases[i].a = -1.0f + 2.0f * float(pair) / float(kPairs - 1);
    cases[i].b = float(1 + i % 2);
  }
  expect_step(ShadingStep::kHybridCosine, cases,
              [](const ShadingStepCase& c) {
                return glm::vec4(codec::hybrid_cosine(static_cast<std::uint32_t>(c.b), c.a), 0, 0, 0);
              },
              1, "hybrid cosine");
}

// The drift the render-stack issue found: the renderer's and the shader's chroma took 1e-8 as
// their epsilon and no clamp of negative channels, the codec 1e-6 and a clamp. Cases with a
// negative channel and with a luminance between the two epsilons tell them apart.
TEST(ShadingSteps, CombineHybridMatchesTheCodecsChromaRule) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> lum(0.0f, 10.0f), cosine(-1.0f, 1.0f), vis(0.0f, 1.0f), chan(-0.3f, 2.0f);
  std::vector<ShadingStepCase> cases(kCases);
  for (int i = 0; i < kCases; ++i) {
    ShadingStepCase& c = cases[i];
    c.radiance.c[0] = glm::vec3(lum(rng), lum(rng), 0.0f);  // base, directional
    c.a = cosine(rng);
    c.b = vis(rng);
    c.v = glm::vec3(chan(rng), chan(rng), chan(rng));  // the probes' irradiance, some channels < 0
    if (i % 8 == 1) c.v *= 3e-7f;  // luminance between 1e-8 and 1e-6: white chroma
  }
  std::size_t negative = 0, tiny = 0;
  for (const ShadingStepCase& c : cases) {
    negative += c.v.x < 0.0f || c.v.y < 0.0f || c.v.z < 0.0f;
    const float l = codec::luminance(glm::max(c.v, glm::vec3(0.0f)));
    tiny += l > 1e-8f && l <= 1e-6f;
  }
  ASSERT_GT(negative, 100u);
  ASSERT_GT(tiny, 100u);
  expect_step(ShadingStep::kCombineHybrid, cases,
              [](const ShadingStepCase& c) {
                return xyz(combine_hybrid_lit({c.radiance.c[0].x, c.radiance.c[0].y}, c.a, c.b, c.v));
              },
              3, "combine hybrid");
  // And the renderer's is the codec's: full visibility is codec::combine_hybrid exactly.
  for (const ShadingStepCase& c : cases) {
    const codec::VertexLuminance v{c.radiance.c[0].x, c.radiance.c[0].y};
    const glm::vec3 r = combine_hybrid_lit(v, c.a, 1.0f, c.v), k = codec::combine_hybrid(v, c.a, c.v);
    ASSERT_EQ(r, k);
  }
}

TEST(ShadingSteps, OcclusionVisibilityMatchesAcrossTheStep) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.01f, 20.0f), frac(0.0f, 2.0f);
  std::vector<ShadingStepCase> cases(kCases);
  for (ShadingStepCase& c : cases) {
    c.a = depth(rng);
    c.b = c.a * frac(rng);
  }
  cases[0].a = 0.0f;  // a zero depth: the step collapses to "at or before the probe"
  cases[0].b = 0.0f;
  cases[1].a = 0.0f;
  cases[1].b = 0.5f;
  expect_step(ShadingStep::kOcclusionVisibility, cases,
              [](const ShadingStepCase& c) { return glm::vec4(codec::occlusion_visibility(c.a, c.b), 0, 0, 0); }, 1,
              "occlusion visibility");
}

TEST(ShadingSteps, MaskHemisphereMatchesEveryCoefficient) {
  auto cases = probe_cases(8);
  for (int i = 0; i < kCases; ++i) cases[i].b = float(i % 9);
  expect_step(ShadingStep::kMaskHemisphere, cases,
              [](const ShadingStepCase& c) {
                return xyz(codec::sh3_mask_hemisphere(c.radiance, c.v).c[static_cast<std::size_t>(c.b)]);
              },
              3, "mask hemisphere");
}

TEST(ShadingSteps, BadStepsAndEmptyInputsAreHandled) {
  auto none = run_shading_step_on_device(ShadingStep::kIrradiance, {});
  if (!none && none.error().code == ErrorCode::kNoDevice) OVERCAST_SKIP_WITHOUT_VULKAN(none.error().message);
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_TRUE(none->empty());
  // A number no step has: the shader marks every lane -1, so a test never reads zeros as a pass.
  std::vector<ShadingStepCase> one(1);
  auto bad = run_shading_step_on_device(static_cast<ShadingStep>(99), one);
  ASSERT_TRUE(bad.ok()) << bad.error().message;
  EXPECT_EQ((*bad)[0], glm::vec4(-1.0f));
}

}  // namespace
}  // namespace overcast::vulkan
