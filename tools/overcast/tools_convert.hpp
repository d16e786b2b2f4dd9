// The encoding half of `overcast convert`: probe data from other bakers (tools_interchange.hpp)
// or the float authoring sections of our own bakes, to shipping records, with a quality report
// of what the encoding lost.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <overcast/format/lighting.hpp>
#include "tools_interchange.hpp"

namespace overcast::tools {

/// Error of one record kind against its input.
struct RecordQuality {
  std::string kind;    ///< "probe_sh", "occlusion", "vertex_luminance", "vertex_rgb" (glTF colours)
  std::string metric;  ///< what mean/max measure, with units
  std::uint64_t records = 0;
  double mean = 0.0;
  double max = 0.0;
};

struct ConvertOptions {
  float cell_size = 16.0f;      ///< streaming cell size for data without one, metres
  bool keep_authoring = false;  ///< also store the float input as authoring sections
  bool dering = false;          ///< window input SH (codec::sh3_dering) before encoding
  /// How occlusion fitted from interchange rays is read (bake's --occlusion-model): the blend
  /// (record version 1) or the oriented box (version 2, container 1.3).
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBlend;
};

/// Sorts probes (stably) into streaming cells of `cell_size` metres: origin at the minimum probe
/// position, cells in ascending (z, y, x) coordinate order, bounds = the cell's probe bounds.
/// Reorders probes, probe_sh, occlusion and authoring_sh/authoring_occlusion alike. Data with
/// meshes is refused (kInvalidArgument): meshes keep the cells their bake gave them.
format::Result<void> assign_probe_cells(format::BakeData& data, float cell_size);

/// Interchange probes to a shipping bake: explicit layout, SH encoded, occlusion fitted when the
/// probes carry rays. Quality: SH irradiance error and occlusion depth error against the input.
format::Result<format::BakeData> bake_from_interchange(const InterchangeData& in, const ConvertOptions& options,
                                                       std::vector<RecordQuality>& quality);

/// Re-encodes every record kind that has authoring data (float SH, occlusion fits, vertex
/// luminance); record kinds without authoring data are copied as they are. Unknown optional
/// sections are kept. Quality compares the new records with the authoring data.
format::Result<format::BakeData> reencode_authoring(const format::BakeData& in, const ConvertOptions& options,
                                                    std::vector<RecordQuality>& quality);

/// Error metrics shared by both paths (spec/interchange.md, "Quality report"):
/// SH: |E_decoded(n) - E_input(n)| (largest channel) over 64 spherical Fibonacci normals, divided
/// by the input's mean irradiance luminance (pi * luminance(L00) * Y00).
RecordQuality sh_quality(const std::vector<codec::Sh3Rgb>& input, const std::vector<codec::ProbeShRecord>& encoded);

/// The quality report as `convert --json` prints it: [{kind, metric, records, mean, max}, ...].
nlohmann::json quality_json(const std::vector<RecordQuality>& quality);

}  // namespace overcast::tools
