// Probe data from other bakers, as `overcast convert` reads it (spec/interchange.md): JSON, or
// CSV with an optional ray CSV beside it. Parsing only; tools_convert.hpp encodes.
#pragma once

#include <optional>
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

}  // namespace overcast::tools
