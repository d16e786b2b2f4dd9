// Budget parsing (spec/budgets.md): units, the ps4 preset and its overrides, budget files.
#include <gtest/gtest.h>

#include <optional>

#include <cstdio>
#include <fstream>

#include "deep_json.hpp"
#include "tools_budget.hpp"

namespace overcast::tools {
namespace {

TEST(CliBudget, ParsesByteCountsWithUnits) {
  EXPECT_EQ(*parse_byte_size("48MiB"), 48ull * 1024 * 1024);
  EXPECT_EQ(*parse_byte_size("48 mib"), 48ull * 1024 * 1024);
  EXPECT_EQ(*parse_byte_size("1.5GiB"), 1610612736ull);  // 1.5 * 2^30
  EXPECT_EQ(*parse_byte_size("2KB"), 2000ull);
  EXPECT_EQ(*parse_byte_size("3MB"), 3000000ull);
  EXPECT_EQ(*parse_byte_size("4096"), 4096ull);
  EXPECT_EQ(*parse_byte_size("7B"), 7ull);
  EXPECT_EQ(*parse_byte_size("0.5KiB"), 512ull);
  // Exact integer path: above 2^53 a double would lose the last byte.
  EXPECT_EQ(*parse_byte_size("9007199254740993"), 9007199254740993ull);
}

TEST(CliBudget, RejectsBadByteCountsWithTheirText) {
  for (const char* text : {"-5MiB", "", "MiB", "12 parsecs", "1e400", "99999999999999999999"}) {
    auto r = parse_byte_size(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_FALSE(r.error().message.empty());
  }
  EXPECT_NE(parse_byte_size("-5MiB").error().message.find("negative"), std::string::npos);
  EXPECT_NE(parse_byte_size("12 parsecs").error().message.find("unit"), std::string::npos);
}

TEST(CliBudget, Ps4PresetCategoriesSumToTheTotalShare) {
  const Budget b = ps4_budget();
  std::uint64_t sum = 0;
  for (auto c : {Category::kProbes, Category::kOcclusion, Category::kVertexLighting, Category::kAtlas}) {
    ASSERT_TRUE(b[c].has_value());
    sum += *b[c];
  }
  ASSERT_TRUE(b[Category::kTotal].has_value());
  EXPECT_EQ(sum, *b[Category::kTotal]);
  // The stated share: 1/96 of the 4.5 GiB guaranteed to a PS4 game (spec/budgets.md, the ps4 preset).
  EXPECT_EQ(*b[Category::kTotal] * 96, 4608ull * 1024 * 1024);
}

TEST(CliBudget, ArgumentFormsAndOverrides) {
  auto total = parse_budget_argument("48MiB");
  ASSERT_TRUE(total.ok());
  EXPECT_EQ((*total)[Category::kTotal], 48ull << 20);
  EXPECT_FALSE((*total)[Category::kProbes].has_value());

  auto over = parse_budget_argument("ps4:probes=8MiB,total=64MiB");
  ASSERT_TRUE(over.ok()) << over.error().message;
  EXPECT_EQ((*over)[Category::kProbes], 8ull << 20);
  EXPECT_EQ((*over)[Category::kTotal], 64ull << 20);
  EXPECT_EQ((*over)[Category::kOcclusion], ps4_budget()[Category::kOcclusion]);

  EXPECT_FALSE(parse_budget_argument("ps4:probes").ok());
  EXPECT_FALSE(parse_budget_argument("ps4:lightmaps=1MiB").ok());
  EXPECT_FALSE(parse_budget_argument("ps4:probes=-1MiB").ok());
  EXPECT_FALSE(parse_budget_argument("-48MiB").ok());
  auto missing = parse_budget_argument("/nonexistent/budget.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/budget.json"), std::string::npos);
}

// The GPU limit: in the preset (32 MiB, not part of total), as an override and as a JSON key, and
// named among the known keys when a key is wrong.
TEST(CliBudget, GpuKey) {
  EXPECT_EQ(ps4_budget().gpu, std::optional<std::uint64_t>(32ull << 20));
  EXPECT_FALSE(parse_budget_argument("48MiB")->gpu.has_value());
  auto over = parse_budget_argument("ps4:gpu=8MiB");
  ASSERT_TRUE(over.ok()) << over.error().message;
  EXPECT_EQ(over->gpu, std::optional<std::uint64_t>(8ull << 20));
  EXPECT_EQ((*over)[Category::kTotal], ps4_budget()[Category::kTotal]);
  auto file = parse_budget_json(R"({"gpu": "2 MiB"})", "b.json");
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ(file->gpu, std::optional<std::uint64_t>(2ull << 20));
  EXPECT_FALSE((*file)[Category::kTotal].has_value());
  auto typo = parse_budget_json(R"({"gpus": 1})", "b.json");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("unknown budget key 'gpus' (known: probes, occlusion, vertex_lighting, atlas, total, gpu"),
            std::string::npos)
      << typo.error().message;
  EXPECT_FALSE(parse_budget_argument("ps4:gpu=-1").ok());
}

TEST(CliBudget, JsonFiles) {
  auto b = parse_budget_json(R"({"probes": "2MiB", "vertex_lighting": 1000, "total": "4 MiB"})", "b.json");
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ((*b)[Category::kProbes], 2ull << 20);
  EXPECT_EQ((*b)[Category::kVertexLighting], 1000ull);
  EXPECT_EQ((*b)[Category::kTotal], 4ull << 20);
  EXPECT_FALSE((*b)[Category::kAtlas].has_value());

  auto preset = parse_budget_json(R"({"preset": "ps4", "atlas": 0})", "p.json");
  ASSERT_TRUE(preset.ok());
  EXPECT_EQ((*preset)[Category::kAtlas], 0ull);
  EXPECT_EQ((*preset)[Category::kProbes], ps4_budget()[Category::kProbes]);

  auto neg = parse_budget_json(R"({"probes": -5})", "neg.json");
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.error().message.find("neg.json"), std::string::npos);
  EXPECT_NE(neg.error().message.find("probes"), std::string::npos);
  EXPECT_NE(neg.error().message.find("negative"), std::string::npos);

  EXPECT_FALSE(parse_budget_json(R"({"probe": 5})", "typo.json").ok());
  EXPECT_FALSE(parse_budget_json(R"({})", "empty.json").ok());
  EXPECT_FALSE(parse_budget_json(R"([1,2])", "array.json").ok());
  EXPECT_FALSE(parse_budget_json(R"({"total": "5 MiB)", "broken.json").ok());
  EXPECT_FALSE(parse_budget_json(R"({"total": true})", "bool.json").ok());
  EXPECT_FALSE(parse_budget_json(R"({"preset": "xbox"})", "preset.json").ok());

  const std::string path = ::testing::TempDir() + "cli_budget_file.json";
  std::ofstream(path) << R"({"total": "1KiB"})";
  auto file = parse_budget_argument(path);
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ((*file)[Category::kTotal], 1024ull);
  std::remove(path.c_str());
}

TEST(CliBudget, DeepOrHugeValuesAreDescribedNotDumped) {
  test::expect_deep_values_refused(
      [](const std::string& text, const std::string& name) {
        return parse_budget_json(text, name);
      },
      {"total", "preset"});
  // Within the depth limit a wrong value is named by its type, not printed whole.
  std::string wide = "[";
  for (int i = 0; i < 100000; ++i) wide += i ? ",1" : "1";
  wide += "]";
  auto r = parse_budget_json(R"({"total": )" + wide + "}", "wide.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("an array of 100000 elements"), std::string::npos) << r.error().message;
  EXPECT_LT(r.error().message.size(), 200u);
  auto p = parse_budget_json(R"({"preset": ")" + std::string(100000, 'x') + "\"}", "long.json");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("\"xxxx"), std::string::npos) << p.error().message;
  EXPECT_LT(p.error().message.size(), 200u);
}

TEST(CliBudget, FormatsBytes) {
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(48ull << 20), "48.0 MiB");
  EXPECT_EQ(format_bytes(1536), "1.50 KiB");
}

}  // namespace
}  // namespace overcast::tools
