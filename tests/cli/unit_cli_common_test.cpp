// The option helpers of tools/overcast/cli_common.hpp on a CLI::App in-process: what they accept,
// what they store, and that what they refuse is a CLI11 parse error (exit code 2 in main.cpp).
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cli_common.hpp"

namespace overcast::cli {
namespace {

// Parses `args` (after the program name) on `app`; the message of the ParseError, "" when none.
std::string parse(CLI::App& app, std::vector<std::string> args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them back to front
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(CliCommon, ImageSizes) {
  const auto s = parse_image_size("640x360");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->width, 640u);
  EXPECT_EQ(s->height, 360u);
  EXPECT_TRUE(parse_image_size("1X1"));
  EXPECT_TRUE(parse_image_size("8192x8192"));
  for (const char* bad : {"", "x", "640", "640x", "x360", "640x360junk", "junk640x360", "640x360x2", "0x1", "1x0",
                          "8193x1", "1x8193", "-1x1", "+1x1", " 1x1", "1x1 ", "1.0x1", "4294967297x1"}) {
    EXPECT_FALSE(parse_image_size(bad)) << bad;
  }
}

TEST(CliCommon, SizeOptionStoresWxHAndRefusesTheRest) {
  CLI::App app;
  ImageSize size{480, 270};
  add_size_option(app, size, "");
  EXPECT_EQ(parse(app, {}), "");
  EXPECT_EQ(size.width, 480u);  // the default stays
  EXPECT_EQ(parse(app, {"--size", "1920x1080"}), "");
  EXPECT_EQ(size.width, 1920u);
  EXPECT_EQ(size.height, 1080u);
  CLI::App again;
  add_size_option(again, size, "");
  EXPECT_EQ(parse(again, {"--size", "480x270junk"}), "--size: '480x270junk' is not WxH with 1..8192 pixels per side");
  EXPECT_EQ(size.width, 1920u);  // untouched by a refused value
}

TEST(CliCommon, NumberListsNeedExactlyTheirCountOfFiniteNumbers) {
  for (const auto& [arg, error] : std::vector<std::pair<std::string, std::string>>{
           {"1,2,3", ""},
           {"1,2", "--v: At least 3 required but received 2"},
           {"1,2,3,4", "--v: At Most 3 required but received 4"},
           {"1,inf,3", "--v: 'inf' is not a finite number"},
           {"1,nan,3", "--v: 'nan' is not a finite number"},
           {"1,,3", "--v: At least 3 required but received 2"},  // CLI11 drops the empty item
       }) {
    CLI::App app;
    std::vector<float> v;
    add_number_list_option(app, "--v", v, 3, "three numbers");
    EXPECT_EQ(parse(app, {"--v", arg}), error) << arg;
    if (error.empty()) {
      EXPECT_EQ(v, (std::vector<float>{1, 2, 3}));
    }
  }
}

TEST(CliCommon, NumberChecksRefuseNonFiniteValues) {
  for (const auto& [arg, positive, non_negative] : std::vector<std::tuple<std::string, bool, bool>>{
           {"1", true, true}, {"1e-30", true, true}, {"0", false, true}, {"-0.5", false, false},
           {"inf", false, false}, {"nan", false, false}, {"", false, false}, {"1x", false, false}}) {
    std::string s = arg;
    EXPECT_EQ(kPositiveFinite(s).empty(), positive) << arg;
    s = arg;
    EXPECT_EQ(kNonNegativeFinite(s).empty(), non_negative) << arg;
  }
  std::string s = "-inf";
  EXPECT_EQ(kFinite(s), "'-inf' is not a finite number");
}

TEST(CliCommon, JsonFlag) {
  CLI::App app;
  bool json = false;
  add_json_flag(app, json);
  EXPECT_EQ(parse(app, {"--json"}), "");
  EXPECT_TRUE(json);
}

}  // namespace
}  // namespace overcast::cli
