// JSON values in error messages: a bounded description (type, or a short prefix of a scalar),
// never the whole value (dump() recurses once per nesting level and copies everything).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace overcast::tools {

/// "an object with 3 keys", "an array of 2 elements", or a scalar as JSON ("\"ps5\"", 12,
/// true, null) cut to about 40 characters with "...".
std::string describe_json(const nlohmann::json& v);

}  // namespace overcast::tools
