#include "tools_json.hpp"

namespace overcast::tools {

std::string describe_json(const nlohmann::json& v) {
  constexpr std::size_t kMaxChars = 40;
  if (v.is_object()) return "an object with " + std::to_string(v.size()) + (v.size() == 1 ? " key" : " keys");
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + (v.size() == 1 ? " element" : " elements");
  if (v.is_string() && v.get_ref<const std::string&>().size() > kMaxChars) {
    // Cut the string itself, not its JSON form: dump() of a long string copies all of it.
    const std::string prefix = v.get_ref<const std::string&>().substr(0, kMaxChars);
    const std::string quoted = nlohmann::json(prefix).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return quoted.substr(0, quoted.size() - 1) + "...\"";
  }
  // Scalars are short (numbers, true/false/null) or strings of at most kMaxChars characters.
  return v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace overcast::tools
