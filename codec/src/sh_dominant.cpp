// Dominant directional light extraction (Sloan 2008) and the runtime deringing curve
// (spec/lighting.md, sections 5 and 7).
#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/codec/sh_ops.hpp>

namespace overcast::codec {
namespace {

// The constants are literals in constants_probe_sh.hpp (the shaders read them from there); these
// are their derivations. A unit light is projected as (16 pi / 17) y(d): the normalization under
// which the exit radiance of an albedo-1 surface straight under it is 1 at order 3. Least squares
// on bands 1-2 after the normalized cosine convolution a_l = A_l / pi = (2/3, 1/4):
// c = sum a_l^2 f_lm y_lm(d) / (kLightNorm * sum_l a_l^2 (2l+1) / (4 pi)), and
// sum_l a_l^2 (2l+1)/(4 pi) = 79 / (192 pi), so 1 / (kLightNorm * 79/(192 pi)) = 204/79.
constexpr float kLightNorm = kDominantLightNorm;
static_assert(kDominantLightNorm == 16.0f * kPi / 17.0f);
static_assert(kDominantBand1Weight == 4.0f / 9.0f);
static_assert(kDominantBand2Weight == 1.0f / 16.0f);
static_assert(kDominantIntensityScale == 204.0f / 79.0f);

bool all_finite(const Sh3Rgb& f) {
  for (const glm::vec3& c : f.c)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) return false;
  return true;
}

}  // namespace

glm::vec3 sh3_dominant_direction(const Sh3Rgb& radiance) {
  // With the Condon-Shortley phase, band 1 is (-y, z, -x) * sqrt(3 / (4 pi)).
  const glm::vec3 d(-luminance(radiance.c[3]), -luminance(radiance.c[1]), luminance(radiance.c[2]));
  const float len2 = d.x * d.x + d.y * d.y + d.z * d.z;
  if (!(len2 > 1e-30f) || !std::isfinite(len2)) return {0.0f, 1.0f, 0.0f};
  return d / std::sqrt(len2);
}

DominantLight sh3_extract_dominant(const Sh3Rgb& radiance) {
  DominantLight light;
  if (!all_finite(radiance)) return light;
  const glm::vec3 d(-luminance(radiance.c[3]), -luminance(radiance.c[1]), luminance(radiance.c[2]));
  const float len2 = d.x * d.x + d.y * d.y + d.z * d.z;
  if (!(len2 > 1e-30f) || !std::isfinite(len2)) return light;
  light.direction = d / std::sqrt(len2);
  light.color = sh3_dominant_intensity(radiance, light.direction);
  return light;
}

glm::vec3 sh3_dominant_intensity(const Sh3Rgb& radiance, const glm::vec3& d) {
  const Sh3 y = sh3_basis(d);
  glm::vec3 dot(0.0f);
  for (int i = 1; i < 4; ++i) dot += radiance.c[i] * (kDominantBand1Weight * y.c[i]);
  for (int i = 4; i < kSh3Count; ++i) dot += radiance.c[i] * (kDominantBand2Weight * y.c[i]);
  return glm::max(dot * kDominantIntensityScale, glm::vec3(0.0f));
}

Sh3Rgb sh3_directional_light(const DominantLight& light) {
  const Sh3 y = sh3_basis(light.direction);
  Sh3Rgb out;
  for (int i = 0; i < kSh3Count; ++i) out.c[i] = light.color * (kLightNorm * y.c[i]);
  return out;
}

Sh3Rgb sh3_remove_light(const Sh3Rgb& radiance, const DominantLight& light) {
  const Sh3Rgb l = sh3_directional_light(light);
  Sh3Rgb out;
  for (int i = 0; i < kSh3Count; ++i) out.c[i] = radiance.c[i] - l.c[i];
  return out;
}

float runtime_dering_extraction(float n_dot_d) {
  if (!(n_dot_d == n_dot_d)) return 0.0f;  // NaN: extract nothing, the safe side
  const float t = std::clamp((n_dot_d - kRuntimeDeringCosLo) / (kRuntimeDeringCosHi - kRuntimeDeringCosLo),
                             0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace overcast::codec
