// The bake's metadata section (spec/container.md 5: one JSON object), typed: what the tools and
// the bindings look up in it, read in one place. Fields a reader does not know stay in the JSON
// (format::Bake::metadata_json; Python's Level.metadata gives all of it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace overcast::format {

/// The scene a bake was made from (metadata `source`).
struct BakeSource {
  std::string file;  ///< source.file, "?" when absent or not a string
  std::string xxh3;  ///< source.xxh3: 16 hex digits of the scene's hash
};

struct BakeMetadata {
  /// Whether the text parsed as one JSON object; false leaves every field below empty.
  bool is_object = false;
  std::string tool_version;  ///< "" when absent or not a string
  /// Present when `source` is an object whose `xxh3` is a string.
  std::optional<BakeSource> source;
  /// settings.sky and settings.light_sources (spec/lighting.md 12.3), "" when absent or not
  /// strings (a file without light_sources was lit by its sky).
  std::string sky;
  std::string light_sources;
  /// settings.bounces when it is an unsigned integer.
  std::optional<std::uint64_t> bounces;
};

/// Reads `json`; never fails: malformed text, another JSON type or fields of the wrong type read
/// as absent.
BakeMetadata read_bake_metadata(std::string_view json);

}  // namespace overcast::format
