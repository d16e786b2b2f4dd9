// The three shipping record types, as opaque fixed-size values. Their bit layouts are defined in
// spec/records/*.md; encode/decode live in probe_record.hpp, occlusion.hpp, vertex_luminance.hpp.
// Each record kind has a version; a reader decodes every version it has ever shipped.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace overcast::codec {

/// An SH3 RGB irradiance probe in 24 bytes (spec/records/probe_sh.md).
struct ProbeShRecord {
  std::array<std::uint8_t, 24> bytes{};
};
static_assert(sizeof(ProbeShRecord) == 24);

/// Probe occlusion: an oriented cube of 6 depths in 64 bits (spec/records/occlusion.md).
struct OcclusionRecord {
  std::uint64_t bits = 0;
};
static_assert(sizeof(OcclusionRecord) == 8);

/// Hybrid vertex luminance: base + directional HDR luminance in 32 bits.
struct VertexLuminanceRecord {
  std::uint32_t bits = 0;
};
static_assert(sizeof(VertexLuminanceRecord) == 4);

inline constexpr std::uint32_t kProbeShRecordVersion = 1;
/// Occlusion records read as a blend of 3 faces (every container; what the baker writes by default).
inline constexpr std::uint32_t kOcclusionRecordVersion = 1;
/// Occlusion records read as an oriented box (container 1.3; bake --occlusion-model box).
inline constexpr std::uint32_t kOcclusionRecordVersionBox = 2;
/// What the baker writes: version 2 (container 1.2), `directional` at the vertex's own normal.
inline constexpr std::uint32_t kVertexLuminanceRecordVersion = 2;
/// Version 1 (containers 1.0 and 1.1): `directional` at n.l = 1, the runtime applies max(0, n.l).
inline constexpr std::uint32_t kVertexLuminanceRecordVersionUnitCosine = 1;

/// How a record's 6 depths are read back (spec/records/occlusion.md). The value is the
/// probe_occlusion section's record_version that means it.
enum class OcclusionModel : std::uint8_t {
  kBlend = 1,  ///< record version 1 (the default): the c_k^2 blend of the 3 faces toward d
  kBox = 2,    ///< record version 2 (container 1.3): the distance to the oriented box, min over
               ///< the faces toward d of D_k / |c_k| (spec/records/occlusion.md, "The box reading")
};
/// The reading of a probe_occlusion record_version the validator accepted (1 or 2).
inline OcclusionModel occlusion_model_of(std::uint32_t record_version) {
  return record_version == kOcclusionRecordVersionBox ? OcclusionModel::kBox : OcclusionModel::kBlend;
}
/// "blend" or "box": the name bake's and convert's --occlusion-model and the bake metadata use.
inline const char* occlusion_model_name(OcclusionModel m) { return m == OcclusionModel::kBox ? "box" : "blend"; }
/// The reading of a name occlusion_model_name gives; false for any other text.
inline bool parse_occlusion_model(std::string_view name, OcclusionModel& out) {
  if (name != "blend" && name != "box") return false;
  out = name == "box" ? OcclusionModel::kBox : OcclusionModel::kBlend;
  return true;
}

/// Unquantized occlusion fit (also the on-disk authoring record, 48 bytes): the cube frame is
/// (primary, secondary, primary x secondary), orthonormal; depth[] in metres for the faces
/// +primary, -primary, +secondary, -secondary, +third, -third.
struct OcclusionFit {
  std::array<float, 3> primary{0.0f, 0.0f, 1.0f};
  std::array<float, 3> secondary{1.0f, 0.0f, 0.0f};
  std::array<float, 6> depth{};
};
static_assert(sizeof(OcclusionFit) == 48);

}  // namespace overcast::codec
