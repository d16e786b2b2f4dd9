// Probe data from other bakers, as `overcast convert` reads it (spec/interchange.md): JSON, or
// CSV with an optional ray CSV beside it. Parsing only; tools_convert.hpp encodes.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/format/result.hpp>

namespace overcast::tools {

struct InterchangeProbe {
  glm::vec3 position{0.0f};  ///< metres, glTF frame (+Y up)
  codec::Sh3Rgb sh;          ///< radiance SH3, CS phase (spec/lighting.md)
  /// Optional closest-hit rays for the occlusion fit: unit directions and distances in metres,
  /// escaped rays already replaced by the file's occlusion_max_distance.
  std::vector<glm::vec3> ray_directions;
  std::vector<float> ray_distances;
};

struct InterchangeData {
  std::vector<InterchangeProbe> probes;
  float occlusion_max_distance = 0.0f;  ///< metres; > 0 whenever any probe has rays
  bool has_rays() const;
};

/// Every probe needs position and sh; rays are all-or-nothing across probes, >= 6 per probe.
/// `name` (the file name) prefixes every error, which also names the probe and the field.
format::Result<InterchangeData> parse_interchange_json(std::string_view text, const std::string& name);

/// CSV: a header naming x,y,z and sh0_r..sh8_b (any column order, extra columns ignored), one
/// probe per row. `rays_text` (may be empty) is the optional ray CSV: probe,dx,dy,dz,distance.
/// max_distance is required (> 0) when rays are given.
format::Result<InterchangeData> parse_interchange_csv(std::string_view text, const std::string& name,
                                                      std::string_view rays_text, const std::string& rays_name,
                                                      std::optional<float> max_distance);

/// Probe data held in arrays (the Python module's convert), under the rules of the parsers: n
/// probes; positions 3n floats (metres); sh 27n floats, coefficient-major per probe as the JSON's
/// `sh`; optionally rays_per_probe (>= 6) rays per probe, directions 3 floats each (renormalized,
/// refused outside length (0.5, 2)) and distances (metres >= 0; inf = escaped; longer ones clamped
/// to max_distance, which rays require). Errors name `name`, the probe and the field.
format::Result<InterchangeData> interchange_from_arrays(std::size_t n, std::span<const float> positions,
                                                        std::span<const float> sh, std::size_t rays_per_probe,
                                                        std::span<const float> directions,
                                                        std::span<const float> distances,
                                                        std::optional<float> max_distance, const std::string& name);

}  // namespace overcast::tools
