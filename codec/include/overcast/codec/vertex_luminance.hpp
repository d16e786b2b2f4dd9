// Hybrid vertex luminance (spec/records/vertex_luminance.md, spec/lighting.md 8): base and directional HDR luminance in 4 bytes,
// combined at runtime with the chroma of the probe lighting.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>

namespace overcast::codec {

/// The two values of a record. What `directional` means depends on the record version
/// (spec/records/vertex_luminance.md): version 2 (kVertexLuminanceRecordVersion) the luminance of
/// the dominant light's irradiance at the vertex's own normal, so base + directional is the
/// vertex's baked irradiance; version 1 that light's irradiance at n.l = 1.
struct VertexLuminance {
  float base = 0.0f;         ///< luminance of the ambient (non-directional) irradiance, >= 0
  float directional = 0.0f;  ///< luminance of the dominant light's irradiance (see above), >= 0
};

/// Each value is a 16-bit logarithmic code (spec/records/vertex_luminance.md): code 0 is exactly
/// 0, code c >= 1 is 2^((c - 32768) / 2048), so 2^-16 .. 65514 at <= 0.017% relative error and
/// every power of two exact. Bits 0-15 base, 16-31 directional.
/// Negative and NaN inputs are clamped to 0, +inf and overflow to the largest value (spec);
/// values below the smallest code round to 0 or to it, whichever is nearer.
VertexLuminanceRecord encode_vertex_luminance(const VertexLuminance& v);
/// Any 4 bytes decode to finite, non-negative values.
VertexLuminance decode_vertex_luminance(VertexLuminanceRecord record);

/// One value's 16-bit code and back (the halves of the record).
std::uint16_t encode_luminance_log16(float value);
float decode_luminance_log16(std::uint16_t code);

/// The combination rule, shared by the CPU runtime and the shaders:
///   E = chroma(probe_irradiance) * (base + directional * max(0, n_dot_l))
/// with chroma(c) = c / luminance(c) (white when luminance(c) is ~0), n_dot_l the cosine between
/// the surface normal and the probes' dominant light direction.
/// Precisely: c is first clamped to >= 0 per channel (ringing can leave negative lobes);
/// luminance is Rec. 709 (codec::luminance); "~0" means luminance(c) <= 1e-6
/// (kVertexLuminanceChromaEpsilon), independent of units because probe irradiance that dark
/// is black anyway; a NaN n_dot_l counts as 0. So luminance(result) == base + directional *
/// max(0, n_dot_l): the vertex owns the brightness, the probe only the colour.
glm::vec3 combine_hybrid(const VertexLuminance& v, float n_dot_l, const glm::vec3& probe_irradiance);

/// The cosine a renderer passes to combine_hybrid for records of `record_version`: 1 for version
/// 2 (the cosine is in the record), max(0, n_dot_l) for version 1 (NaN -> 0).
float hybrid_cosine(std::uint32_t record_version, float n_dot_l);
/// A version-2 value as version 1 can hold it (container 1.0/1.1 output): directional folded into
/// base (and directional 0), so a version-1 reader shades exactly the baked brightness; only the
/// screen-space shadowing of the directional part is lost.
VertexLuminance vertex_luminance_as_version1(const VertexLuminance& v2);

}  // namespace overcast::codec
