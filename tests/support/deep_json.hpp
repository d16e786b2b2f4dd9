// The refusal of JSON nested too deep, shared by the unit tests of the parsers of outside JSON:
// 100k levels (200 KB) as a value overflowed the stack in the error message's dump() once.
#pragma once

#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "nested_json.hpp"

namespace overcast::test {

/// For each key, `parse(text, "deep.json")` of {"<key>": <100 000 nested arrays><rest>} must fail
/// with a message that names the file and says the value nests too deep.
template <class Parse>
void expect_deep_values_refused(Parse&& parse, std::initializer_list<const char*> keys,
                                const std::string& rest = "") {
  const std::string deep = nested_arrays(100000);
  for (const char* key : keys) {
    auto r = parse("{\"" + std::string(key) + "\": " + deep + rest + "}", "deep.json");
    ASSERT_FALSE(r.ok()) << key;
    EXPECT_NE(r.error().message.find("deep.json"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("nests deeper than"), std::string::npos) << r.error().message;
  }
}

}  // namespace overcast::test
