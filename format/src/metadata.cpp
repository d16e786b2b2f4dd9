#include <overcast/format/metadata.hpp>

#include <nlohmann/json.hpp>

namespace overcast::format {

namespace {

std::string string_at(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return {};
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

BakeMetadata read_bake_metadata(std::string_view json) {
  BakeMetadata out;
  const nlohmann::json meta = nlohmann::json::parse(json, nullptr, false);
  if (!meta.is_object()) return out;
  out.is_object = true;
  out.tool_version = string_at(meta, "tool_version");
  if (const auto src = meta.find("source"); src != meta.end() && src->is_object()) {
    if (const auto h = src->find("xxh3"); h != src->end() && h->is_string()) {
      const auto f = src->find("file");
      out.source = BakeSource{f != src->end() && f->is_string() ? f->get<std::string>() : "?", h->get<std::string>()};
    }
  }
  if (const auto st = meta.find("settings"); st != meta.end() && st->is_object()) {
    out.sky = string_at(*st, "sky");
    out.light_sources = string_at(*st, "light_sources");
    if (const auto b = st->find("bounces"); b != st->end() && b->is_number_unsigned()) out.bounces = b->get<std::uint64_t>();
  }
  return out;
}

}  // namespace overcast::format
