// A guard for JSON text from files: the nesting depth of arrays and objects, measured without
// parsing. JSON libraries (nlohmann's dump(), tinygltf's value conversion) recurse once per level,
// so a small file nested 100k levels deep overflows the stack; every reader of JSON in overcast
// (budget files, interchange files, glTF) calls this first and refuses deeper text.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace overcast::format {

/// The deepest nesting of arrays and objects overcast accepts in any JSON text. Real inputs
/// (glTF, budgets, interchange probes) nest fewer than 10 levels.
inline constexpr std::size_t kMaxJsonDepth = 64;

/// Empty when `text` nests arrays and objects at most `max_depth` levels deep; otherwise a
/// message such as "JSON nests deeper than 64 levels (at byte 64)". Brackets inside strings
/// (with their escapes) do not count. Malformed text is not reported here (the parser does
/// that); the scan is linear and allocates only the message.
std::string json_nesting_problem(std::string_view text, std::size_t max_depth = kMaxJsonDepth);

}  // namespace overcast::format
