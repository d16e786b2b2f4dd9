// format::read_bake_metadata: the fields readers look up, typed, from what the baker writes and
// from everything else a file may hold (no throw, no crash: wrong types read as absent).
#include <gtest/gtest.h>

#include <string>

#include <overcast/format/metadata.hpp>

namespace overcast::format {
namespace {

TEST(BakeMetadata, ReadsWhatTheBakerWrites) {
  const BakeMetadata m = read_bake_metadata(
      R"({"tool_version":"0.1.0","source":{"file":"level.gltf","xxh3":"00ff00ff00ff00ff"},)"
      R"("settings":{"bounces":2,"sky":"uniform:1","light_sources":"both","seed":7}})");
  EXPECT_TRUE(m.is_object);
  EXPECT_EQ(m.tool_version, "0.1.0");
  ASSERT_TRUE(m.source.has_value());
  EXPECT_EQ(m.source->file, "level.gltf");
  EXPECT_EQ(m.source->xxh3, "00ff00ff00ff00ff");
  EXPECT_EQ(m.sky, "uniform:1");
  EXPECT_EQ(m.light_sources, "both");
  ASSERT_TRUE(m.bounces.has_value());
  EXPECT_EQ(*m.bounces, 2u);
}

TEST(BakeMetadata, MissingFieldsReadAsAbsent) {
  const BakeMetadata m = read_bake_metadata("{}");
  EXPECT_TRUE(m.is_object);
  EXPECT_TRUE(m.tool_version.empty());
  EXPECT_FALSE(m.source.has_value());
  EXPECT_TRUE(m.sky.empty());
  EXPECT_TRUE(m.light_sources.empty());
  EXPECT_FALSE(m.bounces.has_value());
  // A source without a file name still names its hash; the file reads as "?".
  const BakeMetadata s = read_bake_metadata(R"({"source":{"xxh3":"0123456789abcdef"}})");
  ASSERT_TRUE(s.source.has_value());
  EXPECT_EQ(s.source->file, "?");
}

TEST(BakeMetadata, WrongTypesReadAsAbsent) {
  const BakeMetadata m = read_bake_metadata(
      R"({"tool_version":3,"source":{"file":"x","xxh3":12},"settings":{"bounces":-1,"sky":false,"light_sources":[]}})");
  EXPECT_TRUE(m.is_object);
  EXPECT_TRUE(m.tool_version.empty());
  EXPECT_FALSE(m.source.has_value());  // a hash that is not a string: no source
  EXPECT_FALSE(m.bounces.has_value());  // negative: not an unsigned count
  EXPECT_TRUE(m.sky.empty());
  EXPECT_TRUE(m.light_sources.empty());
  EXPECT_FALSE(read_bake_metadata(R"({"settings":{"bounces":1.5}})").bounces.has_value());
  EXPECT_FALSE(read_bake_metadata(R"({"settings":[1,2]})").bounces.has_value());
  EXPECT_FALSE(read_bake_metadata(R"({"source":"level.gltf"})").source.has_value());
}

TEST(BakeMetadata, TextThatIsNoObjectReadsAsNothing) {
  for (const char* text : {"", "[]", "3", "\"s\"", "{", "{\"a\":", "null", "\xff\xfe"}) {
    const BakeMetadata m = read_bake_metadata(text);
    EXPECT_FALSE(m.is_object) << text;
    EXPECT_FALSE(m.source.has_value()) << text;
    EXPECT_FALSE(m.bounces.has_value()) << text;
  }
}

}  // namespace
}  // namespace overcast::format
