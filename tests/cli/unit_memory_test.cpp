// --max-memory parsing and the default memory cap of `overcast bake` (tools_memory.hpp).
#include <gtest/gtest.h>

#include "tools_memory.hpp"

namespace overcast::tools {
namespace {

TEST(CliMemory, ParsesSizesWithBinaryLetters) {
  EXPECT_EQ(*parse_memory_size("512M"), 512ull << 20);
  EXPECT_EQ(*parse_memory_size("8G"), 8ull << 30);
  EXPECT_EQ(*parse_memory_size("8g"), 8ull << 30);
  EXPECT_EQ(*parse_memory_size("64k"), 64ull << 10);
  EXPECT_EQ(*parse_memory_size("2T"), 2ull << 40);
  EXPECT_EQ(*parse_memory_size("1.5G"), 3ull << 29);
  EXPECT_EQ(*parse_memory_size("2GiB"), 2ull << 30);
  EXPECT_EQ(*parse_memory_size("1GB"), 1000000000ull);
  EXPECT_EQ(*parse_memory_size("4096"), 4096u);
  EXPECT_EQ(*parse_memory_size("0"), 0u);
  for (const char* bad : {"", "M", "lots", "-1G", "5Q", "1.5X", "G8"}) {
    auto r = parse_memory_size(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find("--max-memory"), std::string::npos) << r.error().message;
  }
}

TEST(CliMemory, DefaultCapIsHalfOfTheSmallerLimit) {
  const MemoryCap physical = memory_cap_for(16ull << 30, 0);
  EXPECT_EQ(physical.bytes, 8ull << 30);
  EXPECT_NE(physical.source.find("physical memory"), std::string::npos) << physical.source;
  const MemoryCap cgroup = memory_cap_for(16ull << 30, 4ull << 30);
  EXPECT_EQ(cgroup.bytes, 2ull << 30);
  EXPECT_NE(cgroup.source.find("cgroup"), std::string::npos) << cgroup.source;
  EXPECT_EQ(memory_cap_for(16ull << 30, 32ull << 30).bytes, 8ull << 30);  // a looser cgroup changes nothing
  EXPECT_EQ(memory_cap_for(0, 0).bytes, 0u);                               // nothing known: no cap
  EXPECT_GT(default_memory_cap().bytes, 0u);                                // this machine
}

}  // namespace
}  // namespace overcast::tools
