// `overcast convert SCENE.gltf --probes PROBES.ovc`: baked RGB vertex lighting from another tool
// (a COLOR_0 or _LIGHTING attribute, float or normalized integers, VEC3 or VEC4) to the 4-byte
// hybrid luminance record, with the chroma supplied at runtime by the probes.
//
// The attribute holds linear irradiance per vertex (normalized integers map to [0, 1]); _LIGHTING
// wins over COLOR_0 when a primitive has both. Each vertex becomes base = luminance(rgb),
// directional = 0 (plain colours carry no direction). The output is the probe file's probes and
// cells plus a mesh table and vertex stream; a mesh goes to the cell of its bounds centre (a new
// probe-less cell when the probe file has none there).
#pragma once

#include <string>
#include <vector>

#include <overcast/format/lighting.hpp>
#include "tools_convert.hpp"

namespace overcast::tools {

/// quality gets "vertex_luminance": |combine_hybrid(decoded, 0, probe irradiance) - input rgb|
/// (largest channel) / luminance(input), i.e. what the 4-byte record plus probe chroma lose.
format::Result<format::BakeData> bake_from_gltf_lighting(const std::string& gltf_path, const std::string& probes_path,
                                                         std::vector<RecordQuality>& quality);

}  // namespace overcast::tools
