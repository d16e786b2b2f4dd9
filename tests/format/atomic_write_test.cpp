// Atomic writes: a failure at any step leaves the destination as it was and no temporary file.
#include <gtest/gtest.h>

#include <filesystem>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "atomic_write_hook.hpp"
#include "format_test_util.hpp"
#include "temp_dir.hpp"

namespace overcast::format {
namespace {

namespace fs = std::filesystem;
using detail::AtomicWriteStep;

fs::path fresh_dir(const std::string& name) {
  return overcast::test::fresh_temp_dir("format_" + name);
}

std::size_t entries(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

AtomicWriteStep g_fail_step;
std::uint64_t g_fail_after = 0;
bool fail_hook(AtomicWriteStep step, std::uint64_t written) {
  return step == g_fail_step && written >= g_fail_after;
}

TEST(FormatAtomicWrite, WritesAndReplaces) {
  const fs::path d = fresh_dir("replace");
  const std::string path = (d / "a.ovc").string();
  ASSERT_TRUE(write_bake_file(path, testing::sample_bake()));
  auto c = Container::open(path);
  ASSERT_TRUE(c) << to_string(c.error());
  auto back = read_bake(c.value());
  ASSERT_TRUE(back);
  EXPECT_TRUE(testing::same_bake(testing::sample_bake(), back.value()));
  EXPECT_TRUE(validate_file(path).valid);
  ASSERT_TRUE(write_bake_file(path, testing::sample_bake(false)));
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(FormatAtomicWrite, FailureMidwayLeavesOldFileIntact) {
  const fs::path d = fresh_dir("inject");
  const std::string path = (d / "bake.ovc").string();
  ASSERT_TRUE(write_bake_file(path, testing::sample_bake(false)));
  const testing::Bytes before = testing::read_all(path);
  // A new content large enough to need several write() chunks.
  std::vector<std::byte> big(5 * detail::kAtomicWriteChunk + 123, std::byte{0x42});
  detail::set_atomic_write_failure_hook(fail_hook);
  for (AtomicWriteStep step : {AtomicWriteStep::kCreateTemp, AtomicWriteStep::kWrite, AtomicWriteStep::kFsync,
                               AtomicWriteStep::kRename}) {
    g_fail_step = step;
    g_fail_after = step == AtomicWriteStep::kWrite ? 2 * detail::kAtomicWriteChunk : 0;
    auto r = write_file_atomic(path, big);
    ASSERT_FALSE(r) << "step " << static_cast<int>(step);
    EXPECT_EQ(r.error().code, ErrorCode::kIo);
    EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error().message;
    EXPECT_EQ(testing::read_all(path), before) << "step " << static_cast<int>(step);
    EXPECT_EQ(entries(d), 1u) << "temporary file left behind at step " << static_cast<int>(step);
  }
  detail::set_atomic_write_failure_hook(nullptr);
  ASSERT_TRUE(write_file_atomic(path, big));
  EXPECT_EQ(testing::read_all(path).size(), big.size());
  fs::remove_all(d);
}

TEST(FormatAtomicWrite, RealSystemFailuresAreErrorsNotCrashes) {
  const fs::path d = fresh_dir("errors");
  const std::vector<std::byte> bytes(100, std::byte{1});
  auto missing = write_file_atomic((d / "no" / "such" / "dir.ovc").string(), bytes);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
  // Renaming a file over a non-empty directory fails after the temporary file exists.
  fs::create_directories(d / "taken.ovc" / "child");
  auto over_dir = write_file_atomic((d / "taken.ovc").string(), bytes);
  ASSERT_FALSE(over_dir);
  EXPECT_EQ(entries(d), 1u);  // only the directory; the temporary file was removed
  auto opened = Container::open((d / "taken.ovc").string());
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kIo);
  auto absent = Container::open((d / "absent.ovc").string());
  ASSERT_FALSE(absent);
  EXPECT_NE(absent.error().message.find("absent.ovc"), std::string::npos);
  fs::remove_all(d);
}

}  // namespace
}  // namespace overcast::format
