#include "tools_points.hpp"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <overcast/format/csv.hpp>

namespace overcast::tools {
namespace {

std::string_view trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

std::string trimmed_number(float v) { return std::string(trim(std::to_string(v))); }

}  // namespace

format::Result<std::vector<SamplePoint>> parse_sample_points(std::string_view text, const std::string& name) {
  // spec/interchange.md, "CSV rules": an optional header, then x,y,z,nx,ny,nz per line.
  format::CsvReader reader(text, name);
  if (auto h = reader.read_header(format::CsvHeaderRule::kOptional); !h) return h.error();
  std::vector<SamplePoint> out;
  format::CsvRecord rec;
  while (reader.next(rec)) {
    float v[6];
    if (auto r = format::csv_floats(reader, rec, v, "x,y,z,nx,ny,nz"); !r) return r.error();
    // In double: the squares of finite floats cannot overflow there, so any finite direction
    // normalizes, (1e30, 0, 0) included.
    const glm::dvec3 n(v[3], v[4], v[5]);
    const double len = glm::length(n);
    if (!(len > 1e-12)) {
      return reader.error_at(rec, "the normal (" + trimmed_number(v[3]) + ", " + trimmed_number(v[4]) + ", " +
                             trimmed_number(v[5]) + ") has zero length");
    }
    out.push_back({glm::vec3(v[0], v[1], v[2]), glm::vec3(n / len)});
  }
  return out;
}

}  // namespace overcast::tools
