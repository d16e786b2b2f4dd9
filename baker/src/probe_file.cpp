// Explicit probe positions from JSON or CSV (bake --probes).
#include <cmath>

#include <nlohmann/json.hpp>

#include "format_error.hpp"
#include "gltf_util.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/format/csv.hpp>
#include <overcast/format/json_depth.hpp>

namespace overcast::baker {


namespace {

Error probe_error(const std::string& path, const std::string& what) {
  return Error{ErrorCode::kBadInput, path + ": " + what};
}

bool point_from_json(const nlohmann::json& item, glm::vec3& p) {
  const nlohmann::json* arr = &item;
  if (item.is_object()) {
    if (!item.contains("position")) return false;
    arr = &item["position"];
  }
  if (!arr->is_array() || arr->size() != 3) return false;
  for (int a = 0; a < 3; ++a) {
    const auto& v = (*arr)[static_cast<std::size_t>(a)];
    if (!v.is_number()) return false;
    p[a] = v.get<float>();
    if (!std::isfinite(p[a])) return false;
  }
  return true;
}

}  // namespace

Result<std::vector<glm::vec3>> load_probe_positions(const std::string& path) {
  auto bytes = detail::read_file(path);
  if (!bytes) return bytes.error();
  return parse_probe_positions(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()), path);
}

Result<std::vector<glm::vec3>> parse_probe_positions(std::string_view text_view, const std::string& path) {
  const std::string text(text_view);
  std::vector<glm::vec3> out;
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  const bool csv = path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
  if (json) {
    if (const std::string deep = format::json_nesting_problem(text); !deep.empty()) return probe_error(path, deep);
    const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_discarded()) return probe_error(path, "not valid JSON");
    const nlohmann::json* list = &doc;
    if (doc.is_object()) {
      if (!doc.contains("probes")) return probe_error(path, "JSON object has no \"probes\" array");
      list = &doc["probes"];
    }
    if (!list->is_array()) return probe_error(path, "probes must be an array");
    for (std::size_t i = 0; i < list->size(); ++i) {
      glm::vec3 p;
      if (!point_from_json((*list)[i], p)) {
        return probe_error(path, "probe " + std::to_string(i) + " is not [x, y, z] or {\"position\": [x, y, z]} of finite numbers");
      }
      out.push_back(p);
    }
  } else if (csv) {
    // spec/interchange.md, "CSV rules": an optional header, then x,y,z per line.
    format::CsvReader reader(text_view, path);
    if (auto h = reader.read_header(format::CsvHeaderRule::kOptional); !h) return Error{ErrorCode::kBadInput, h.error().message};
    format::CsvRecord rec;
    while (reader.next(rec)) {
      float v[3];
      if (auto r = format::csv_floats(reader, rec, v, "x,y,z"); !r) return Error{ErrorCode::kBadInput, r.error().message};
      out.emplace_back(v[0], v[1], v[2]);
    }
  } else {
    return probe_error(path, "probe file must end in .json or .csv");
  }
  if (out.empty()) return probe_error(path, "holds no probe positions");
  return out;
}

}  // namespace overcast::baker
