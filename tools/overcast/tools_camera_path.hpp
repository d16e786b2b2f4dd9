// The camera path of `overcast play --camera-path`: the audit's x,y,z rows, or look-at rows
// x,y,z,tx,ty,tz (spec/interchange.md CSV rules). Parsing only; tools_play.cpp plays it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/format/result.hpp>

namespace overcast::tools {

/// One frame's camera: where it is and what it looks at.
struct PlayCamera {
  glm::vec3 eye{0.0f};
  glm::vec3 target{0.0f, 0.0f, -1.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};  ///< path rows: +y (the renderer picks another when looking along it)
};

/// Largest coordinate a camera path may hold, in metres (a planet's radius: larger is a unit error).
inline constexpr float kMaxPathCoordinate = 1.0e7f;

/// A camera path (spec/interchange.md CSV rules: an optional header, then one row per frame):
/// rows of x,y,z (the audit's format; the camera looks towards the next row's position, the last
/// row along the previous direction, a single row along -z) or x,y,z,tx,ty,tz (look-at rows). All
/// rows have the same width; every value is finite and within kMaxPathCoordinate; a look-at row's
/// target differs from its eye. Errors name `name` and the line.
format::Result<std::vector<PlayCamera>> parse_play_path(std::string_view text, const std::string& name);

}  // namespace overcast::tools
