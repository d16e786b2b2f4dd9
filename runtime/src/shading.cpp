// Per-pixel probe shading (the CPU reference of the Vulkan backend).
#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/runtime/lighting.hpp>

namespace overcast::runtime {

glm::vec3 irradiance(const codec::Sh3Rgb& radiance, const glm::vec3& n) {
  return glm::max(codec::sh3_irradiance(radiance, n), glm::vec3(0.0f));
}

PixelShading shade_probe_lit(const codec::Sh3Rgb& radiance, const glm::vec3& n) {
  PixelShading s;
  const codec::DominantLight before = codec::sh3_extract_dominant(radiance);
  const codec::Sh3Rgb masked = codec::sh3_mask_hemisphere(radiance, n);
  codec::DominantLight light = codec::sh3_extract_dominant(masked);
  // No dominant light before masking (e.g. a uniform sky): masking alone would invent one along n,
  // so nothing is extracted.
  const bool has_light = codec::luminance(before.color) > 0.0f;
  s.extraction =
      has_light ? std::clamp(codec::runtime_dering_extraction(glm::dot(n, before.direction)), 0.0f, 1.0f) : 0.0f;
  light.color *= s.extraction;
  // Masking chooses the light; the rest of the irradiance is the SH's own (spec/lighting.md 5):
  // the remainder is taken from the unmasked radiance, whose E(n) the truncated product biases.
  const codec::Sh3Rgb remainder = codec::sh3_remove_light(radiance, light);
  s.ambient = irradiance(remainder, n);
  s.direct = codec::kPi * light.color * std::max(0.0f, glm::dot(n, light.direction));
  s.light = light;
  s.irradiance = s.ambient + s.direct;
  return s;
}

}  // namespace overcast::runtime
