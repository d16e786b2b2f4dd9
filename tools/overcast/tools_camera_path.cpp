#include "tools_camera_path.hpp"

#include <cmath>
#include <span>

#include <glm/geometric.hpp>

#include <overcast/format/csv.hpp>

namespace overcast::tools {

format::Result<std::vector<PlayCamera>> parse_play_path(std::string_view text, const std::string& name) {
  format::CsvReader reader(text, name);
  if (auto h = reader.read_header(format::CsvHeaderRule::kOptional); !h) return h.error();
  std::vector<PlayCamera> out;
  std::vector<bool> look_at;
  std::size_t width = 0;
  format::CsvRecord rec;
  while (reader.next(rec)) {
    if (width == 0) width = rec.cells.size();
    if (rec.cells.size() != width || (width != 3 && width != 6)) {
      return reader.error_at(rec, "expected " + std::string(width == 6 ? "x,y,z,tx,ty,tz" : "x,y,z") +
                                      " on every row (3 numbers, or 6 for look-at rows), got " +
                                      std::to_string(rec.cells.size()) + " values: " + format::csv_excerpt(rec.text));
    }
    float v[6] = {};
    if (auto r = format::csv_floats(reader, rec, std::span<float>(v, width), width == 6 ? "x,y,z,tx,ty,tz" : "x,y,z"); !r) {
      return r.error();
    }
    for (std::size_t k = 0; k < width; ++k) {
      if (!(std::abs(v[k]) <= kMaxPathCoordinate)) {
        return reader.error_at(rec, "coordinate " + format::csv_excerpt(rec.cells[k]) + " is beyond 1e7 m (a unit error?)");
      }
    }
    PlayCamera c;
    c.eye = {v[0], v[1], v[2]};
    if (width == 6) {
      c.target = {v[3], v[4], v[5]};
      if (c.target == c.eye) return reader.error_at(rec, "the target is the eye: the camera looks nowhere");
    }
    out.push_back(c);
  }
  if (out.empty()) return reader.error("the camera path has no positions");
  if (width == 3) {  // look along the path
    // The step is normalised in double: two positions a denormal apart have a float difference
    // whose squared length underflows to 0 (glm::normalize would give NaN). A unit step moves a
    // coordinate within kMaxPathCoordinate (float spacing <= 1 m there) by at least one ulp, so
    // the target is never the eye.
    glm::vec3 dir(0.0f, 0.0f, -1.0f);
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (i + 1 < out.size()) {
        const glm::dvec3 step = glm::dvec3(out[i + 1].eye) - glm::dvec3(out[i].eye);
        const double length = glm::length(step);
        if (length > 0.0) dir = glm::vec3(step / length);
      }
      out[i].target = out[i].eye + dir;
    }
  }
  return out;
}

}  // namespace overcast::tools
