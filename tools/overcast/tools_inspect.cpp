#include "tools_inspect.hpp"

#include <cstdint>

#include <overcast/format/result.hpp>
#include "cli_common.hpp"

namespace overcast::tools {

nlohmann::json inspect_json(const std::string& file, const format::Container& c) {
  std::uint64_t stored = 0, decoded = 0;
  nlohmann::json j;
  j["file"] = file;
  j["version"] = std::to_string(c.version_major()) + "." + std::to_string(c.version_minor());
  j["sections"] = nlohmann::json::array();
  for (const auto& s : c.sections()) {
    stored += s.stored_size;
    decoded += s.decoded_size;
    j["sections"].push_back({{"name", format::section_type_name(s.type)},
                             {"type", s.type},
                             {"flags", s.flags},
                             {"required", s.required()},
                             {"known", format::is_known_section_type(s.type)},
                             {"compression", format::compression_name(s.compression)},
                             {"record_version", s.record_version},
                             {"records", s.record_count},
                             {"record_bytes", s.record_size},
                             {"offset", s.offset},
                             {"stored_bytes", s.stored_size},
                             {"decoded_bytes", s.decoded_size},
                             {"hash", cli::hex64(s.hash)}});
  }
  j["total_bytes"] = c.file_size();
  j["total_stored_bytes"] = stored;
  j["total_decoded_bytes"] = decoded;
  return j;
}

nlohmann::json validate_json(const std::string& file, const format::ValidationReport& r) {
  nlohmann::json j;
  j["file"] = file;
  j["valid"] = r.valid;
  j["diagnostics"] = nlohmann::json::array();
  for (const auto& d : r.diagnostics) {
    j["diagnostics"].push_back({{"code", format::error_code_name(d.code)},
                                {"number", static_cast<int>(d.code)},
                                {"offset", d.offset},
                                {"message", d.message}});
  }
  return j;
}

}  // namespace overcast::tools
