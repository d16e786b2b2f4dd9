// The probes a renderer reads: the bake's records in place (a mapped container) or records
// built in code, and the encoder that turns decoded probes into them.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/format/lighting.hpp>

namespace overcast::render {

/// A probe as a scene built in code gives it (decoded values); encode_probes turns a list into
/// the ProbeRecords every renderer reads.
struct Probe {
  glm::vec3 position{0.0f};
  codec::Sh3Rgb radiance;          ///< deringed at bake time
  bool has_occlusion = false;
  codec::OcclusionFit occlusion;   ///< depths in metres
};


/// The bake's probe records exactly as the runtime reads them from a container, not copied: spans
/// into a mapped container (format::view_lighting) or into records built in code, kept alive by
/// `owner` (copies of a ProbeRecords share it). Every probe lookup (atlas corners, per-pixel
/// static lighting) is the runtime's model over them (runtime::probe_weights +
/// runtime::blend_probes over the 10 nearest valid probes, the same numbers `overcast sample`
/// gives).
struct ProbeRecords {
  std::span<const format::ProbePosition> positions;
  std::span<const codec::ProbeShRecord> sh;           ///< one per position
  std::span<const codec::OcclusionRecord> occlusion;  ///< empty, or one per position
  float occlusion_max_distance = 0.0f;                ///< metres (ProbeLayoutHeader)
  /// How the occlusion records are read: the probe_occlusion section's record_version
  /// (spec/records/occlusion.md; kBlend for records encoded in code by encode_probes).
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBlend;
  /// Metres static geometry samples its probes off the surface (runtime::static_normal_bias of
  /// the layout; runtime::static_lookup_point).
  float normal_bias = 0.6f;
  /// Whatever holds the memory the spans point into (a container and its view, or owned vectors).
  std::shared_ptr<const void> owner;
};

/// Records that own their memory (scenes built in code, tests): the spans point into vectors
/// held by the returned owner.
ProbeRecords own_probe_records(std::vector<format::ProbePosition> positions, std::vector<codec::ProbeShRecord> sh,
                               std::vector<codec::OcclusionRecord> occlusion = {}, float occlusion_max_distance = 0.0f);

/// Encodes decoded probes (scenes built in code) into records: SH by codec::encode_probe_sh,
/// occlusion fits by codec::encode_occlusion at `occlusion_max_distance` metres (every probe
/// gets an occlusion record when any has one; the others get a fit that sees nothing nearer than
/// the maximum). All probes are valid.
ProbeRecords encode_probes(std::span<const Probe> probes, float occlusion_max_distance = 16.0f);

}  // namespace overcast::render
