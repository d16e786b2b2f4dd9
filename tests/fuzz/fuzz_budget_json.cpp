// tools: the budget JSON of `overcast audit --budget FILE.json` (tools_budget.cpp,
// spec/budgets.md), byte sizes with units ("48MiB"), and the preset overrides of --budget
// ps4:KEY=SIZE,... (the input is put after "ps4:", so no file is ever opened).
#include <string>

#include "fuzz_common.hpp"
#include "tools_budget.hpp"

namespace {

constexpr std::uint64_t kMaxBytes = std::uint64_t{1} << 63;

void check_budget(const overcast::tools::Budget& b) {
  for (const auto& limit : b.limit) {
    if (limit) OVERCAST_FUZZ_CHECK(*limit <= kMaxBytes);
  }
  if (b.gpu) OVERCAST_FUZZ_CHECK(*b.gpu <= kMaxBytes);
  OVERCAST_FUZZ_CHECK(!b.source.empty());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  const std::string_view text = fuzz::as_text(data, size);
  auto budget = tools::parse_budget_json(text, "budget.json");
  if (budget) {
    check_budget(*budget);
  } else {
    OVERCAST_FUZZ_CHECK(budget.error().message.find("budget.json") != std::string::npos);
  }
  if (size <= 4096) {
    auto bytes = tools::parse_byte_size(text);
    if (bytes) {
      OVERCAST_FUZZ_CHECK(*bytes <= kMaxBytes);
      OVERCAST_FUZZ_CHECK(!tools::format_bytes(*bytes).empty());
    }
    auto preset = tools::parse_budget_argument("ps4:" + std::string(text));
    if (preset) check_budget(*preset);
  }
  return 0;
}
