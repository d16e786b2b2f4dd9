// format::json_nesting_problem, the depth guard every JSON reader of overcast runs before a JSON
// library sees the text (budget files, interchange files, glTF): arrays and objects count,
// brackets in strings (and escaped quotes) do not, and 100k levels are refused without a crash.
#include <gtest/gtest.h>

#include <string>

#include <overcast/format/json_depth.hpp>

namespace overcast::format {
namespace {

std::string arrays(std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }

std::string objects(std::size_t depth) {
  std::string s;
  for (std::size_t i = 0; i < depth; ++i) s += "{\"k\":";
  s += "1";
  return s + std::string(depth, '}');
}

TEST(JsonDepth, AtTheLimitPassesOneDeeperIsNamed) {
  EXPECT_EQ(json_nesting_problem(arrays(kMaxJsonDepth)), "");
  EXPECT_EQ(json_nesting_problem(objects(kMaxJsonDepth)), "");
  const std::string a = json_nesting_problem(arrays(kMaxJsonDepth + 1));
  EXPECT_NE(a.find("deeper than " + std::to_string(kMaxJsonDepth)), std::string::npos) << a;
  EXPECT_NE(a.find("byte " + std::to_string(kMaxJsonDepth)), std::string::npos) << a;  // the first bracket too many
  EXPECT_NE(json_nesting_problem(objects(kMaxJsonDepth + 1)), "");
  EXPECT_NE(json_nesting_problem("[{\"a\":[{}]}]", 3), "");
  EXPECT_EQ(json_nesting_problem("[{\"a\":[{}]}]", 4), "");
}

TEST(JsonDepth, SiblingsDoNotAddUp) {
  std::string wide = "[";
  for (int i = 0; i < 10000; ++i) wide += (i ? ",[[1]]" : "[[1]]");
  wide += "]";
  EXPECT_EQ(json_nesting_problem(wide, 3), "");
  EXPECT_NE(json_nesting_problem(wide, 2), "");
}

TEST(JsonDepth, BracketsInStringsAndEscapesAreSkipped) {
  const std::string inside = "{\"s\":\"" + std::string(1000, '[') + "\"}";
  EXPECT_EQ(json_nesting_problem(inside), "");
  // An escaped quote does not end the string; an escaped backslash before a quote does.
  EXPECT_EQ(json_nesting_problem("[\"\\\"" + std::string(100, '{') + "\"]"), "");
  EXPECT_NE(json_nesting_problem("[\"\\\\\"" + std::string(100, '{') + "\"]"), "");
  // Closing brackets in strings do not lower the depth either.
  EXPECT_NE(json_nesting_problem("[[[\"]]]]]]\"[[[", 5), "");
}

TEST(JsonDepth, HostileDepthIsRefusedAndMalformedTextLeftToTheParser) {
  EXPECT_NE(json_nesting_problem(arrays(100000)), "");  // 200 KB: the size of the reported crash
  EXPECT_NE(json_nesting_problem(std::string(1000000, '{')), "");
  EXPECT_EQ(json_nesting_problem(""), "");
  EXPECT_EQ(json_nesting_problem("]]]]}}}"), "");        // unbalanced: the parser reports it
  EXPECT_EQ(json_nesting_problem("\"unterminated [[["), "");
  EXPECT_EQ(json_nesting_problem("[\"trailing backslash\\"), "");
}

}  // namespace
}  // namespace overcast::format
