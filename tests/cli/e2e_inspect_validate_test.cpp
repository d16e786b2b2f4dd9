// `overcast inspect` and `overcast validate`, run as the built binary on the golden files.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <string>

#include "e2e_support.hpp"

namespace {

const std::string kGolden = OVERCAST_SOURCE_DIR "/tests/golden/1.0/";

using overcast::clitest::run_overcast;
using CliRun = overcast::clitest::RunResult;

TEST(FormatCli, InspectJsonHasTheDocumentedKeys) {
  const CliRun r = run_overcast("inspect --json " + kGolden + "valid_zstd.ovc");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j.at("version"), "1.0");
  ASSERT_TRUE(j.at("sections").is_array());
  ASSERT_EQ(j["sections"].size(), 10u);
  for (const auto& s : j["sections"]) {
    for (const char* k : {"name", "records", "record_bytes", "stored_bytes", "decoded_bytes", "compression"}) {
      EXPECT_TRUE(s.contains(k)) << k;
    }
  }
  // probe_sh: 24 records of 24 bytes, zstd, decoding to exactly 576 bytes.
  const auto& sh = j["sections"][2];
  EXPECT_EQ(sh["name"], "probe_sh");
  EXPECT_EQ(sh["records"], 24);
  EXPECT_EQ(sh["record_bytes"], 24);
  EXPECT_EQ(sh["decoded_bytes"], 576);
  EXPECT_EQ(sh["compression"], "zstd");
  EXPECT_EQ(j["sections"][0]["compression"], "none");
  EXPECT_EQ(j.at("total_bytes"), std::filesystem::file_size(kGolden + "valid_zstd.ovc"));
}

TEST(FormatCli, InspectTextAndUnknownSections) {
  const CliRun r = run_overcast("inspect " + kGolden + "valid_minor3_unknown_optional_noauth.ovc");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("1.3"), std::string::npos);
  EXPECT_NE(r.out.find("unknown_4000"), std::string::npos);
  EXPECT_NE(r.out.find("streaming_index"), std::string::npos);
}

TEST(FormatCli, ValidateExitCodesAndDiagnostics) {
  EXPECT_EQ(run_overcast("validate " + kGolden + "valid_plain_noauth.ovc").exit_code, 0);
  const CliRun bad = run_overcast("validate " + kGolden + "fail_hash.ovc");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("OVC0009: "), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("(at byte 12288)"), std::string::npos) << bad.out;  // probe_sh's first byte
  const CliRun json = run_overcast("validate --json " + kGolden + "fail_padding.ovc");
  EXPECT_EQ(json.exit_code, 2);
  const auto j = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << json.out;
  EXPECT_EQ(j["valid"], false);
  EXPECT_EQ(j["diagnostics"][0]["code"], "OVC0015");
  EXPECT_EQ(j["diagnostics"][0]["offset"], 4095);
  const CliRun ok = run_overcast("validate --json " + kGolden + "valid_zstd.ovc");
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(ok.out, nullptr, false)["valid"], true);
}

TEST(FormatCli, UnreadableFilesAreBadInputNamingTheFile) {
  const CliRun v = run_overcast("validate /nonexistent/dir/missing.ovc");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.out.find("missing.ovc"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("OVC0001"), std::string::npos) << v.out;
  const CliRun i = run_overcast("inspect /nonexistent/dir/missing.ovc");
  EXPECT_EQ(i.exit_code, 2);
  EXPECT_NE(i.err.find("missing.ovc"), std::string::npos) << i.err;
  const CliRun t = run_overcast("inspect " + kGolden + "fail_major2.ovc");
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find("OVC0004"), std::string::npos) << t.err;
  EXPECT_EQ(run_overcast("inspect").exit_code, 2);  // missing argument
}

}  // namespace
