// Hybrid vertex luminance (the talk, section 6): base and directional HDR luminance in 4 bytes,
// combined at runtime with the chroma of the probe lighting.
#pragma once

#include <glm/vec3.hpp>

#include "overcast/codec/records.hpp"

namespace overcast::codec {

struct VertexLuminance {
  float base = 0.0f;         ///< luminance of the ambient (non-directional) irradiance, >= 0
  float directional = 0.0f;  ///< luminance of the dominant light's irradiance at n.d = 1, >= 0
};

/// Negative and NaN inputs are clamped to 0, +inf and overflow to the largest value (spec).
VertexLuminanceRecord encode_vertex_luminance(const VertexLuminance& v);
/// Any 4 bytes decode to finite, non-negative values.
VertexLuminance decode_vertex_luminance(VertexLuminanceRecord record);

/// The combination rule, shared by the CPU runtime and the shaders:
///   E = chroma(probe_irradiance) * (base + directional * max(0, n_dot_l))
/// with chroma(c) = c / luminance(c) (white when luminance(c) is ~0), n_dot_l the cosine between
/// the surface normal and the probes' dominant light direction.
glm::vec3 combine_hybrid(const VertexLuminance& v, float n_dot_l, const glm::vec3& probe_irradiance);

}  // namespace overcast::codec
