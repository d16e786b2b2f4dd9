// The points file of `overcast sample --points`: one point per line, x,y,z,nx,ny,nz (metres, any
// non-zero normal), after an optional header; blank lines and # comments are skipped (the CSV
// rules of spec/interchange.md, format/csv.hpp). Parsing only; cmd_sample.cpp reads
// the file and samples.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/format/result.hpp>

namespace overcast::tools {

struct SamplePoint {
  glm::vec3 p{0.0f};  ///< metres
  glm::vec3 n{0.0f, 1.0f, 0.0f};  ///< unit normal (the file's, normalized)
};

/// Every point line must hold exactly 6 finite numbers and a normal of non-zero length. Errors
/// (kInvalidArgument) name `name`, the line number and what was there ("pts.csv:3: expected ...").
format::Result<std::vector<SamplePoint>> parse_sample_points(std::string_view text, const std::string& name);

}  // namespace overcast::tools
