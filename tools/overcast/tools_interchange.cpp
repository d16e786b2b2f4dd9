#include "tools_interchange.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

#include <overcast/format/csv.hpp>
#include <overcast/format/json_depth.hpp>
#include "tools_json.hpp"

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;
using nlohmann::json;

constexpr std::size_t kMaxProbes = 1u << 24;
constexpr std::size_t kMinRays = 6;

Error bad(std::string m) { return Error{ErrorCode::kInvalidArgument, 0, std::move(m)}; }

std::optional<float> finite_number(const json& v) {
  if (!v.is_number()) return std::nullopt;
  const double d = v.get<double>();
  if (!std::isfinite(d) || std::fabs(d) > 3.0e38) return std::nullopt;
  return static_cast<float>(d);
}

format::Result<glm::vec3> vec3_from(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) return bad(where + " must be an array of 3 numbers");
  glm::vec3 out(0.0f);
  for (int k = 0; k < 3; ++k) {
    const auto f = finite_number(v[static_cast<std::size_t>(k)]);
    if (!f) return bad(where + "[" + std::to_string(k) + "] is not a finite number");
    out[k] = *f;
  }
  return out;
}

// Directions are renormalized; anything far from unit length is a unit mix-up, not rounding.
format::Result<glm::vec3> unit_direction(glm::vec3 d, const std::string& where) {
  const float len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  if (!(len > 0.5f && len < 2.0f)) return bad(where + " is not a unit direction (length " + std::to_string(len) + ")");
  return d / len;
}

// Distances: finite >= 0; escaped (null in JSON, empty/inf in CSV) and over-long ones become max.
format::Result<float> hit_distance(std::optional<double> d, float max_distance, const std::string& where) {
  if (!d || std::isinf(*d)) return max_distance;
  if (std::isnan(*d) || *d < 0.0) return bad(where + " must be a distance >= 0 in metres (or null for an escaped ray)");
  return std::min(static_cast<float>(*d), max_distance);
}

}  // namespace

bool InterchangeData::has_rays() const {
  for (const auto& p : probes) {
    if (!p.ray_directions.empty()) return true;
  }
  return false;
}

namespace {
format::Result<void> check_rays(const InterchangeData& d, const std::string& name) {
  const bool any = d.has_rays();
  for (std::size_t i = 0; i < d.probes.size(); ++i) {
    const auto& p = d.probes[i];
    if (any && p.ray_directions.size() < kMinRays) {
      return bad(name + ": probe " + std::to_string(i) + " has " + std::to_string(p.ray_directions.size()) +
                 " rays; when any probe has rays every probe needs at least " + std::to_string(kMinRays));
    }
  }
  return {};
}
}  // namespace

format::Result<InterchangeData> parse_interchange_json(std::string_view text, const std::string& name) {
  if (const std::string deep = format::json_nesting_problem(text); !deep.empty()) return bad(name + ": " + deep);
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return bad(name + ": not valid JSON");
  if (!doc.is_object()) return bad(name + ": the top level must be an object with a 'probes' array");
  if (auto it = doc.find("format"); it != doc.end() && (!it->is_string() || *it != "overcast-probes")) {
    return bad(name + ": 'format' is " + describe_json(*it) + ", expected \"overcast-probes\"");
  }
  if (auto it = doc.find("version"); it != doc.end() && (!it->is_number_integer() || it->get<int>() != 1)) {
    return bad(name + ": 'version' is " + describe_json(*it) + "; this build reads interchange version 1");
  }
  const auto probes_it = doc.find("probes");
  if (probes_it == doc.end()) return bad(name + ": missing field 'probes'");
  if (!probes_it->is_array() || probes_it->empty()) return bad(name + ": 'probes' must be a non-empty array");
  if (probes_it->size() > kMaxProbes) return bad(name + ": more than 2^24 probes");

  InterchangeData out;
  if (auto it = doc.find("occlusion_max_distance"); it != doc.end()) {
    const auto f = finite_number(*it);
    if (!f || *f <= 0.0f) return bad(name + ": 'occlusion_max_distance' must be a number > 0 (metres)");
    out.occlusion_max_distance = *f;
  }
  out.probes.reserve(probes_it->size());
  for (std::size_t i = 0; i < probes_it->size(); ++i) {
    const json& pj = (*probes_it)[i];
    const std::string where = name + ": probe " + std::to_string(i);
    if (!pj.is_object()) return bad(where + " is not an object");
    InterchangeProbe p;
    const auto pos = pj.find("position");
    if (pos == pj.end()) return bad(where + ": missing field 'position'");
    auto v = vec3_from(*pos, where + ": 'position'");
    if (!v) return v.error();
    p.position = *v;
    const auto sh = pj.find("sh");
    if (sh == pj.end()) return bad(where + ": missing field 'sh'");
    if (!sh->is_array() || sh->size() != 27) {
      return bad(where + ": 'sh' must be an array of 27 numbers (9 coefficients x RGB), got " +
                 (sh->is_array() ? std::to_string(sh->size()) + " entries" : sh->type_name()));
    }
    for (std::size_t k = 0; k < 27; ++k) {
      const auto f = finite_number((*sh)[k]);
      if (!f) return bad(where + ": 'sh'[" + std::to_string(k) + "] is not a finite number");
      p.sh.c[k / 3][static_cast<int>(k % 3)] = *f;
    }
    if (auto rays = pj.find("rays"); rays != pj.end()) {
      if (out.occlusion_max_distance <= 0.0f) {
        return bad(where + " has 'rays' but the file has no 'occlusion_max_distance'");
      }
      if (!rays->is_object()) return bad(where + ": 'rays' must be an object with 'directions' and 'distances'");
      const auto dirs = rays->find("directions");
      const auto dists = rays->find("distances");
      if (dirs == rays->end()) return bad(where + ": 'rays': missing field 'directions'");
      if (dists == rays->end()) return bad(where + ": 'rays': missing field 'distances'");
      if (!dirs->is_array() || !dists->is_array() || dirs->size() != dists->size()) {
        return bad(where + ": 'rays': 'directions' and 'distances' must be arrays of the same length");
      }
      for (std::size_t r = 0; r < dirs->size(); ++r) {
        const std::string rw = where + ": ray " + std::to_string(r);
        auto d = vec3_from((*dirs)[r], rw + " direction");
        if (!d) return d.error();
        auto u = unit_direction(*d, rw + " direction");
        if (!u) return u.error();
        const json& dj = (*dists)[r];
        std::optional<double> dist;
        if (!dj.is_null()) {
          if (!dj.is_number()) return bad(rw + " distance must be a number or null");
          dist = dj.get<double>();
        }
        auto h = hit_distance(dist, out.occlusion_max_distance, rw + " distance");
        if (!h) return h.error();
        p.ray_directions.push_back(*u);
        p.ray_distances.push_back(*h);
      }
    }
    out.probes.push_back(std::move(p));
  }
  if (auto r = check_rays(out, name); !r) return r.error();
  return out;
}

format::Result<InterchangeData> parse_interchange_csv(std::string_view text, const std::string& name,
                                                      std::string_view rays_text, const std::string& rays_name,
                                                      std::optional<float> max_distance) {
  // spec/interchange.md, "CSV" and "CSV rules": a required header naming the columns.
  format::CsvReader reader(text, name);
  auto header = reader.read_header(format::CsvHeaderRule::kRequired);
  if (!header) return header.error();
  const format::CsvHeader& h = **header;
  std::vector<std::size_t> need;
  std::vector<std::string> need_names = {"x", "y", "z"};
  static const char* const kChannels[] = {"r", "g", "b"};
  for (int i = 0; i < 9; ++i) {
    for (const char* ch : kChannels) need_names.push_back("sh" + std::to_string(i) + "_" + ch);
  }
  for (const auto& n : need_names) {
    const auto c = h.find(n);
    if (!c) return bad(name + ": header has no column '" + n + "' (spec/interchange.md)");
    need.push_back(*c);
  }
  InterchangeData out;
  format::CsvRecord rec;
  while (reader.next(rec)) {
    if (out.probes.size() == kMaxProbes) return bad(name + ": more than 2^24 probes");
    InterchangeProbe p;
    for (std::size_t k = 0; k < need.size(); ++k) {
      if (need[k] >= rec.cells.size()) return reader.error_at(rec, "missing field '" + need_names[k] + "'");
      const std::string_view cell = rec.cells[need[k]];
      const auto f = format::parse_csv_float(cell);
      if (!f) {
        return reader.error_at(rec, "'" + need_names[k] + "' is not a finite number: '" + format::csv_excerpt(cell) + "'");
      }
      if (k < 3) {
        p.position[static_cast<int>(k)] = *f;
      } else {
        p.sh.c[(k - 3) / 3][static_cast<int>((k - 3) % 3)] = *f;
      }
    }
    out.probes.push_back(std::move(p));
  }
  if (out.probes.empty()) return bad(name + ": no probe rows after the header");
  if (!rays_text.empty()) {
    if (!max_distance || !(*max_distance > 0.0f) || !std::isfinite(*max_distance)) {
      return bad(rays_name + ": rays need --occlusion-max-distance > 0 (metres)");
    }
    out.occlusion_max_distance = *max_distance;
    format::CsvReader rays(rays_text, rays_name);
    auto rays_header = rays.read_header(format::CsvHeaderRule::kRequired);
    if (!rays_header) return rays_header.error();
    static const char* const kRayCols[] = {"probe", "dx", "dy", "dz", "distance"};
    std::size_t rc[5];
    for (int k = 0; k < 5; ++k) {
      const auto c = (*rays_header)->find(kRayCols[k]);
      if (!c) return bad(rays_name + ": header has no column '" + kRayCols[k] + "' (probe,dx,dy,dz,distance)");
      rc[k] = *c;
    }
    while (rays.next(rec)) {
      const std::string where = rays_name + ":" + std::to_string(rec.line);
      double v[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k < 5; ++k) {
        if (rc[k] >= rec.cells.size()) return rays.error_at(rec, std::string("missing field '") + kRayCols[k] + "'");
        const std::string_view cell = rec.cells[rc[k]];
        if (k == 4 && (cell.empty() || cell == "inf" || cell == "escaped")) {
          v[k] = HUGE_VAL;
          continue;
        }
        const auto d = format::parse_csv_number(cell);
        if (!d) {
          return rays.error_at(rec, std::string("'") + kRayCols[k] + "' is not a finite number: '" +
                                        format::csv_excerpt(cell) + "'");
        }
        v[k] = *d;
      }
      if (!(v[0] >= 0.0) || v[0] != std::floor(v[0]) || v[0] >= static_cast<double>(out.probes.size())) {
        return bad(where + ": 'probe' must be a probe row index 0.." + std::to_string(out.probes.size() - 1));
      }
      auto u = unit_direction(glm::vec3(static_cast<float>(v[1]), static_cast<float>(v[2]), static_cast<float>(v[3])),
                              where + ": direction");
      if (!u) return u.error();
      auto h2 = hit_distance(v[4], out.occlusion_max_distance, where + ": 'distance'");
      if (!h2) return h2.error();
      auto& p = out.probes[static_cast<std::size_t>(v[0])];
      p.ray_directions.push_back(*u);
      p.ray_distances.push_back(*h2);
    }
  }
  if (auto r = check_rays(out, name); !r) return r.error();
  return out;
}

format::Result<InterchangeData> interchange_from_arrays(std::size_t n, std::span<const float> positions,
                                                        std::span<const float> sh, std::size_t rays_per_probe,
                                                        std::span<const float> directions,
                                                        std::span<const float> distances,
                                                        std::optional<float> max_distance, const std::string& name) {
  if (n == 0) return bad(name + ": no probes");
  if (n > kMaxProbes) return bad(name + ": more than 2^24 probes");
  if (positions.size() != 3 * n || sh.size() != 27 * n) return bad(name + ": positions and sh do not hold n probes");
  if (directions.size() != 3 * n * rays_per_probe || distances.size() != n * rays_per_probe) {
    return bad(name + ": the rays do not hold rays_per_probe rays per probe");
  }
  InterchangeData out;
  if (rays_per_probe > 0) {
    if (!max_distance || !(*max_distance > 0.0f) || !std::isfinite(*max_distance)) {
      return bad(name + ": rays need an occlusion_max_distance > 0 (metres)");
    }
    out.occlusion_max_distance = *max_distance;
  }
  auto finite = [](float v) { return std::isfinite(v) && std::fabs(v) <= 3.0e38f; };
  out.probes.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string where = name + ": probe " + std::to_string(i);
    InterchangeProbe& p = out.probes[i];
    for (int k = 0; k < 3; ++k) {
      const float v = positions[3 * i + static_cast<std::size_t>(k)];
      if (!finite(v)) return bad(where + ": 'position'[" + std::to_string(k) + "] is not a finite number");
      p.position[k] = v;
    }
    for (std::size_t k = 0; k < 27; ++k) {
      const float v = sh[27 * i + k];
      if (!finite(v)) return bad(where + ": 'sh'[" + std::to_string(k) + "] is not a finite number");
      p.sh.c[k / 3][static_cast<int>(k % 3)] = v;
    }
    for (std::size_t r = 0; r < rays_per_probe; ++r) {
      const std::string rw = where + ": ray " + std::to_string(r);
      const std::size_t at = i * rays_per_probe + r;
      const glm::vec3 d(directions[3 * at], directions[3 * at + 1], directions[3 * at + 2]);
      if (!finite(d.x) || !finite(d.y) || !finite(d.z)) return bad(rw + " direction is not finite");
      auto u = unit_direction(d, rw + " direction");
      if (!u) return u.error();
      auto h = hit_distance(static_cast<double>(distances[at]), out.occlusion_max_distance, rw + " distance");
      if (!h) return h.error();
      p.ray_directions.push_back(*u);
      p.ray_distances.push_back(*h);
    }
  }
  if (auto r = check_rays(out, name); !r) return r.error();
  return out;
}

}  // namespace overcast::tools
