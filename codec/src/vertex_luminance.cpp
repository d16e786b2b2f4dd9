#include <overcast/codec/vertex_luminance.hpp>

#include <algorithm>
#include <cmath>

#include <overcast/codec/constants_vertex_luminance.hpp>
#include <overcast/codec/sh.hpp>

namespace overcast::codec {

static_assert(kVertexLuminanceMaxCode == (1u << kVertexLuminanceCodeBits) - 1u);
// The shader constants must be the weights codec::luminance uses.
static_assert(luminance(glm::vec3(1.0f, 0.0f, 0.0f)) == kVertexLuminanceWeightR);
static_assert(luminance(glm::vec3(0.0f, 1.0f, 0.0f)) == kVertexLuminanceWeightG);
static_assert(luminance(glm::vec3(0.0f, 0.0f, 1.0f)) == kVertexLuminanceWeightB);

std::uint16_t encode_luminance_log16(float value) {
  if (!(value > 0.0f)) return 0;  // zero, negative and NaN
  if (!(value < kVertexLuminanceMax)) return static_cast<std::uint16_t>(kVertexLuminanceMaxCode);
  if (value < kVertexLuminanceMin) {
    // Between 0 and the smallest code: the nearer one, in linear terms.
    return value < 0.5f * kVertexLuminanceMin ? std::uint16_t{0} : std::uint16_t{1};
  }
  // Rounding in the log domain keeps the relative error symmetric: at most half a code,
  // 2^(1/4096) - 1 = 1.69e-4.
  const double c = std::log2(static_cast<double>(value)) * static_cast<double>(kVertexLuminanceCodesPerStop) +
                   static_cast<double>(kVertexLuminanceCodeBias);
  const long r = std::lround(c);
  return static_cast<std::uint16_t>(std::clamp(r, 1L, static_cast<long>(kVertexLuminanceMaxCode)));
}

float decode_luminance_log16(std::uint16_t code) {
  if (code == 0) return 0.0f;
  // (c - 32768) / 2048 is exact in float, so powers of two decode exactly.
  return std::exp2((static_cast<float>(code) - kVertexLuminanceCodeBias) / kVertexLuminanceCodesPerStop);
}

VertexLuminanceRecord encode_vertex_luminance(const VertexLuminance& v) {
  return VertexLuminanceRecord{static_cast<std::uint32_t>(encode_luminance_log16(v.base)) |
                               (static_cast<std::uint32_t>(encode_luminance_log16(v.directional)) << 16)};
}

VertexLuminance decode_vertex_luminance(VertexLuminanceRecord record) {
  VertexLuminance v;
  v.base = decode_luminance_log16(static_cast<std::uint16_t>(record.bits & 0xFFFFu));
  v.directional = decode_luminance_log16(static_cast<std::uint16_t>(record.bits >> 16));
  return v;
}

glm::vec3 combine_hybrid(const VertexLuminance& v, float n_dot_l, const glm::vec3& probe_irradiance) {
  const auto clamp0 = [](float x) { return x > 0.0f ? x : 0.0f; };  // NaN -> 0 as well
  const glm::vec3 c(clamp0(probe_irradiance.x), clamp0(probe_irradiance.y), clamp0(probe_irradiance.z));
  const float lum = luminance(c);
  const glm::vec3 chroma = lum > kVertexLuminanceChromaEpsilon ? c / lum : glm::vec3(1.0f);
  const float cosine = n_dot_l > 0.0f ? n_dot_l : 0.0f;
  return chroma * (v.base + v.directional * cosine);
}

float hybrid_cosine(std::uint32_t record_version, float n_dot_l) {
  if (record_version != kVertexLuminanceRecordVersionUnitCosine) return 1.0f;
  return n_dot_l > 0.0f ? n_dot_l : 0.0f;  // NaN -> 0 as well
}

VertexLuminance vertex_luminance_as_version1(const VertexLuminance& v2) {
  return {v2.base + v2.directional, 0.0f};
}

}  // namespace overcast::codec
