// JSON nesting depth without a parser (json_depth.hpp).
#include <overcast/format/json_depth.hpp>

namespace overcast::format {

std::string json_nesting_problem(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character, whatever it is ("\"" does not end the string)
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    switch (c) {
      case '"': in_string = true; break;
      case '[':
      case '{':
        if (++depth > max_depth) {
          return "JSON nests deeper than " + std::to_string(max_depth) + " levels (at byte " + std::to_string(i) + ")";
        }
        break;
      case ']':
      case '}':
        if (depth > 0) --depth;
        break;
      default: break;
    }
  }
  return {};
}

}  // namespace overcast::format
