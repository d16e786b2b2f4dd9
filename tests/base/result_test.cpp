// base/result.hpp: the one Result shape, OVERCAST_TRY / OVERCAST_TRY_ASSIGN, and name() for every
// code of every module's error enum.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include <overcast/base/result.hpp>
#include <overcast/format/result.hpp>
#include <overcast/render/result.hpp>
#include <overcast/runtime/status.hpp>

namespace overcast {
namespace {

struct TestError {
  int code = 0;
  std::string message;
};
template <class T>
using R = Result<T, TestError>;

R<int> parse(int v) {
  if (v < 0) return TestError{1, "negative"};
  return v * 2;
}

int calls = 0;
R<void> step(bool fail) {
  ++calls;
  if (fail) return TestError{2, "step failed"};
  return {};
}

R<int> twice(int v) {
  OVERCAST_TRY_ASSIGN(const int a, parse(v));
  OVERCAST_TRY_ASSIGN(int b, parse(a));
  return b;
}

R<int> steps(bool first_fails) {
  OVERCAST_TRY(step(first_fails));
  OVERCAST_TRY(step(false));
  return 7;
}

TEST(BaseResult, TryAssignPassesTheValueOrTheFirstError) {
  auto ok = twice(3);
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, 12);
  auto bad = twice(-1);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, 1);
  EXPECT_EQ(bad.error().message, "negative");
}

TEST(BaseResult, TryStopsAtTheFirstFailingStep) {
  calls = 0;
  EXPECT_EQ(*steps(false), 7);
  EXPECT_EQ(calls, 2);
  calls = 0;
  auto r = steps(true);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, 2);
  EXPECT_EQ(calls, 1);  // the second step never ran
}

TEST(BaseResult, ErrorsMoveOutOfATemporary) {
  std::string big(1000, 'x');
  R<void> r = TestError{3, big};
  TestError e = std::move(r).error();
  EXPECT_EQ(e.message, big);
}

// Every code of every module has its own name (none "unknown"), so logs and --json can say it.
template <class Code>
void expect_distinct_names(std::initializer_list<Code> codes) {
  std::set<std::string> seen;
  for (Code c : codes) {
    const std::string n = name(c);
    EXPECT_NE(n, "unknown") << static_cast<int>(c);
    EXPECT_TRUE(seen.insert(n).second) << n << " named twice";
  }
}

TEST(BaseResult, EveryModuleCodeHasADistinctName) {
  using F = format::ErrorCode;
  expect_distinct_names({F::kOk, F::kIo, F::kTruncated, F::kBadMagic, F::kUnsupportedMajor, F::kBadHeader,
                         F::kHeaderChecksum, F::kBadSectionTable, F::kUnknownRequired, F::kSectionHash, F::kDecompress,
                         F::kBadSectionContent, F::kBufferTooSmall, F::kNotFound, F::kInvalidArgument,
                         F::kNonZeroPadding});
  using E = runtime::Errc;
  expect_distinct_names({E::kOk, E::kOverBudget, E::kInvalidArgument, E::kBadContainer, E::kNotResident,
                         E::kAtlasFull, E::kLoadFailed});
  using V = render::ErrorCode;
  expect_distinct_names({V::kNoDevice, V::kVulkan, V::kInvalidArgument, V::kIo});
  // Pinned values (spec/container.md's OVC numbers; the runtime's and render's frozen enums).
  EXPECT_EQ(static_cast<int>(F::kNonZeroPadding), 15);
  EXPECT_EQ(static_cast<int>(E::kLoadFailed), 6);
  EXPECT_EQ(static_cast<int>(V::kIo), 4);
  EXPECT_EQ(format::error_code_name(F::kBadSectionTable), "OVC0007");
}

}  // namespace
}  // namespace overcast
