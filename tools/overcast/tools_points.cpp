#include "tools_points.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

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
  auto bad = [&](std::size_t lineno, const std::string& what) {
    return format::Error{format::ErrorCode::kInvalidArgument, 0, name + ":" + std::to_string(lineno) + ": " + what};
  };
  std::vector<SamplePoint> out;
  std::size_t lineno = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view t = trim(text.substr(start, end - start));
    start = end + 1;
    ++lineno;
    if (t.empty() || t[0] == '#') continue;
    float v[6] = {0, 0, 0, 0, 0, 0};
    std::size_t field = 0, pos = 0;
    bool ok = true;
    while (ok && field < 6) {
      const std::size_t comma = t.find(',', pos);
      const std::string_view tok = trim(t.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
      const char* tok_end = tok.data() + tok.size();
      auto [ptr, ec] = std::from_chars(tok.data(), tok_end, v[field]);
      if (tok.empty() || ec != std::errc() || ptr != tok_end || !std::isfinite(v[field])) ok = false;
      ++field;
      if (comma == std::string_view::npos) break;
      pos = comma + 1;
      if (field == 6) ok = false;  // a seventh field
    }
    if (!ok || field != 6) {
      const std::string shown = t.size() > 80 ? std::string(t.substr(0, 80)) + "..." : std::string(t);
      return bad(lineno, "expected x,y,z,nx,ny,nz (6 finite numbers), got '" + shown + "'");
    }
    // In double: the squares of finite floats cannot overflow there, so any finite direction
    // normalizes, (1e30, 0, 0) included.
    const glm::dvec3 n(v[3], v[4], v[5]);
    const double len = glm::length(n);
    if (!(len > 1e-12)) {
      return bad(lineno, "the normal (" + trimmed_number(v[3]) + ", " + trimmed_number(v[4]) + ", " +
                             trimmed_number(v[5]) + ") has zero length");
    }
    out.push_back({glm::vec3(v[0], v[1], v[2]), glm::vec3(n / len)});
  }
  return out;
}

}  // namespace overcast::tools
