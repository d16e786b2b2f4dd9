// Hostile inputs end to end (issue 12): JSON nested 100k levels deep as a budget file, as the
// format or version of an interchange file, or in a glTF's extras; zstd sections whose table and
// frame header both claim a huge decoded size. Every command must exit 2 with a message naming
// the file and the problem, never crash, and keep its peak memory far below the claimed size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include <overcast/format/container.hpp>
#include "e2e_support.hpp"
#include "nested_json.hpp"
#include "zstd_frames.hpp"

namespace overcast::clitest {
namespace {

using overcast::test::nested_arrays;
using overcast::test::triangle_gltf_with_extras;

TEST(CliHostileE2E, DeeplyNestedBudgetAndInterchangeJsonExitTwo) {
  const auto dir = scratch_dir("hostile_json");
  const std::string deep = nested_arrays(100000);  // 200 KB, as in the report
  const std::string ovc = dir + "row.ovc";
  ASSERT_TRUE(format::write_bake_file(ovc, row_of_cells(2, 10.0f, 4, 1, 8, false)).ok());
  write_text(dir + "budget.json", R"({"total": )" + deep + "}");
  write_text(dir + "preset.json", R"({"preset": )" + deep + "}");
  write_text(dir + "format.json", R"({"format": )" + deep + R"(, "probes": []})");
  write_text(dir + "version.json", R"({"version": )" + deep + R"(, "probes": []})");
  struct Case { std::string args; std::string file; };
  const std::vector<Case> cases = {
      {"audit " + quote(ovc) + " --budget " + quote(dir + "budget.json"), "budget.json"},
      {"audit " + quote(ovc) + " --budget " + quote(dir + "preset.json"), "preset.json"},
      {"convert " + quote(dir + "format.json") + " -o " + quote(dir + "out.ovc"), "format.json"},
      {"convert " + quote(dir + "version.json") + " -o " + quote(dir + "out.ovc"), "version.json"},
  };
  for (const auto& c : cases) {
    const auto r = run_overcast(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("nests deeper than"), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(exists(dir + "out.ovc")) << c.args;
  }
}

TEST(CliHostileE2E, DeeplyNestedGltfExtrasExitTwoInBakeAndConvert) {
  const auto dir = scratch_dir("hostile_gltf");
  // A valid one-triangle glTF (so only the nesting can be what is refused) with 20k levels of
  // arrays in its extras: 40 KB.
  write_text(dir + "ok.gltf", triangle_gltf_with_extras(nested_arrays(8)));
  write_text(dir + "deep.gltf", triangle_gltf_with_extras(nested_arrays(20000)));
  nlohmann::json probes;
  std::vector<double> sh(27, 0.0);
  for (int i = 0; i < 8; ++i) {
    probes["probes"].push_back({{"position", {(i & 1) ? 2.0 : -2.0, (i & 2) ? 1.0 : 0.2, (i & 4) ? 2.0 : -2.0}}, {"sh", sh}});
  }
  write_text(dir + "probes.json", probes.dump());
  ASSERT_EQ(run_overcast("convert " + quote(dir + "probes.json") + " -o " + quote(dir + "probes.ovc")).exit_code, 0);
  const std::string small = " --spacing 2 --rays 8 --occlusion-rays 8 --bounces 1 --threads 1";
  // The shallow file bakes: the refusal below is about the depth.
  const auto ok = run_overcast("bake " + quote(dir + "ok.gltf") + " -o " + quote(dir + "ok.ovc") + small);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const std::vector<std::string> cases = {
      "bake " + quote(dir + "deep.gltf") + " -o " + quote(dir + "out.ovc") + small,
      "convert " + quote(dir + "deep.gltf") + " --probes " + quote(dir + "probes.ovc") + " -o " + quote(dir + "out.ovc"),
  };
  for (const auto& args : cases) {
    const auto r = run_overcast(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("deep.gltf"), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("nests deeper than"), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(exists(dir + "out.ovc")) << args;
  }
}

// A small valid bake whose probe_sh section is replaced by a lying zstd frame; the hashes and
// the checksum are the writer's, so only the decoded size is wrong.
std::string write_lying_bake(const std::string& path, std::uint64_t claimed, std::size_t payload) {
  auto sections = format::bake_sections(row_of_cells(2, 10.0f, 4, 1, 8, false));
  EXPECT_TRUE(sections.ok());
  overcast::test::replace_with_lying_frame(*sections, format::SectionType::kProbeSh, claimed,
                                           payload);
  auto bytes = format::write_container(*sections);
  EXPECT_TRUE(bytes.ok()) << (bytes.ok() ? "" : bytes.error().message);
  EXPECT_TRUE(format::write_file_atomic(path, *bytes).ok());
  return path;
}

TEST(CliHostileE2E, ZstdSectionsClaimingHugeSizesExitTwoWithBoundedMemory) {
  const auto dir = scratch_dir("hostile_zstd");
  write_text(dir + "points.csv", "1,0.5,0.5,0,1,0\n");
  constexpr std::uint64_t kGiB = std::uint64_t{1} << 30;
  struct File { std::string name; std::uint64_t claimed; std::size_t payload; };
  const std::vector<File> files = {
      {"claims_4gib.ovc", 4 * kGiB, std::size_t{160} * 1024},     // the reported 168 KB file
      {"claims_32gib.ovc", 32 * kGiB, std::size_t{1024} * 1024},  // the reported 1 MB file (was bad_alloc)
      {"claims_512mib.ovc", kGiB / 2, std::size_t{150} * 1024},   // under the 1 GiB cap: caught while decoding
  };
  // Far below every claim; before the fix each command committed the claimed size.
  constexpr long kMaxRssKiB = 200L * 1024;
  for (const auto& f : files) {
    const std::string path = write_lying_bake(dir + f.name, f.claimed, f.payload);
    ASSERT_GT(file_size(path), f.claimed / 32768) << "the file must pass the ratio rule";
    const std::vector<std::vector<std::string>> commands = {
        {"validate", path},
        {"sample", path, "--points", dir + "points.csv"},
        {"convert", path, "-o", dir + "out.ovc"},
    };
    for (const auto& args : commands) {
      const RunResult m = run_overcast_argv(args);  // no shell: the rusage is the command's own
      const std::string what = args[0] + " " + f.name;
      const std::string said = m.out + m.err;  // validate reports on stdout, the others on stderr
      EXPECT_EQ(m.exit_code, 2) << what << "\n" << said;
      EXPECT_NE(said.find("OVC0010"), std::string::npos) << what << "\n" << said;
      EXPECT_NE(said.find(f.name), std::string::npos) << what << "\n" << said;
      EXPECT_LT(m.max_rss_kib, kMaxRssKiB) << what;
      EXPECT_FALSE(exists(dir + "out.ovc")) << what;
    }
  }
}

}  // namespace
}  // namespace overcast::clitest
