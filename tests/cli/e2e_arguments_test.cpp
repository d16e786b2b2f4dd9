// Arguments refused by CLI11 itself (tools/overcast/cli_common.hpp: the size, number-list and
// number helpers; IsMember and Range checks): every refusal is exit code 2 (README, "Exit
// codes") with "<option>: <problem>" on stderr, before anything is read or written.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "e2e_support.hpp"

namespace overcast::clitest {
namespace {

struct Case {
  std::string args;     ///< after the subcommand and its required arguments
  std::string message;  ///< expected on stderr
};

// Runs `prefix + c.args` for every case: exit 2, the message, nothing on stdout, no output file.
void expect_refused(const std::string& prefix, const std::string& output, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const RunResult r = run_overcast(prefix + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << prefix << " " << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": stderr is\n" << r.err;
    EXPECT_EQ(r.out, "") << c.args;
    if (!output.empty()) {
      EXPECT_FALSE(exists(output)) << c.args;
    }
  }
}

// --size: one helper for render and demo, one limit (1..8192 per side), nothing after WxH.
TEST(CliArguments, SizeIsWxHWithOneLimitForEveryCommand) {
  const std::string dir = scratch_dir("args_size");
  const std::string out = dir + "out.png";
  const std::string render = "render " + quote(dir + "x.ovc") + " --scene " + quote(dir + "s.gltf") + " -o " + quote(out);
  const std::string demo = "demo --no-render --out " + quote(dir + "demo");
  for (const std::string& prefix : {render, demo}) {
    std::vector<Case> cases;
    for (const char* bad : {"480x270junk", "480x", "x270", "480", "0x270", "480x0", "8193x1", "1x8193", "-1x5",
                            "+4x4", "4.5x4", "4x4x4", "99999999999x1", "480 x270"}) {
      cases.push_back({"--size " + quote(bad),
                       "--size: '" + std::string(bad) + "' is not WxH with 1..8192 pixels per side"});
    }
    expect_refused(prefix, out, cases);
  }
  EXPECT_FALSE(exists(dir + "demo"));  // refused before the output folder is made
}

TEST(CliArguments, RenderEnumsRangesAndLists) {
  const std::string dir = scratch_dir("args_render");
  const std::string out = dir + "out.exr";
  expect_refused("render " + quote(dir + "x.ovc") + " --scene " + quote(dir + "s.gltf") + " -o " + quote(out),
                 out,
                 {
                     {"--backend gl", "--backend: gl not in {vulkan,cpu,auto,pathtrace}"},
                     {"--probe-lighting vertex", "--probe-lighting: vertex not in {pixel,atlas}"},
                     {"--features=-glitter", "--features: unknown feature 'glitter'"},
                     {"--paths 0", "--paths: Value 0 not in range 1 to 65536"},
                     {"--paths 65537", "--paths: Value 65537 not in range 1 to 65536"},
                     {"--bounces 65", "--bounces: Value 65 not in range 0 to 64"},
                     {"--exposure 0", "--exposure: '0' is not a finite number > 0"},
                     {"--exposure inf", "--exposure: 'inf' is not a finite number > 0"},
                     {"--exposure nan", "--exposure: 'nan' is not a finite number > 0"},
                     {"--camera 0,0,5,0,0,0,0,1,0", "--camera: At least 10 required but received 9"},
                     {"--camera 0,0,5,0,0,0,0,1,0,50,1", "--camera: At Most 10 required but received 11"},
                     {"--camera 0,0,5,0,0,0,0,1,0,inf", "--camera: 'inf' is not a finite number"},
                     {"--sun 0,1,0", "--sun: At least 4 required but received 3"},
                     {"--sun 0,1,0,nan", "--sun: 'nan' is not a finite number"},
                 });
}

// Every command's --help ends with its exit codes (they were in 4 commands' help only).
TEST(CliArguments, EveryCommandsHelpGivesItsExitCodes) {
  for (const char* cmd : {"bake", "convert", "inspect", "validate", "audit", "sample", "render", "export", "demo",
                          "compare", "merge", "generate city", "report", "play"}) {
    auto r = run_overcast(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Exit codes: 0 ok"), std::string::npos) << cmd << "\n" << r.out;
  }
  auto audit = run_overcast("audit --help");
  EXPECT_NE(audit.out.find("3 over budget"), std::string::npos) << audit.out;
}

// Defaults read one way in every command's --help, "(default X)" after the description, never
// CLI11's "TYPE=X"; and where commands' defaults differ (--size), each says why.
TEST(CliArguments, DefaultsReadOneWayAndDifferingSizesSayWhy) {
  const std::regex typed_default(R"((TEXT|UINT|INT|FLOAT|N,N,\.\.\.)[^ ]*=[^ ]|\]=[^ ])");  // "FLOAT:POSITIVE=16", "in [1 - 64]=3"
  for (const char* cmd : {"bake", "convert", "inspect", "validate", "audit", "sample", "render", "export", "demo",
                          "compare", "merge", "generate city", "report", "play"}) {
    const auto r = run_overcast(std::string(cmd) + " --help");
    std::smatch m;
    EXPECT_FALSE(std::regex_search(r.out, m, typed_default)) << cmd << ": " << m.str() << "\n" << r.out;
  }
  EXPECT_NE(run_overcast("bake --help").out.find("rays per probe and per vertex (default 256)"), std::string::npos);
  for (const char* cmd : {"render", "demo", "report", "play"}) {
    const std::string help = run_overcast(std::string(cmd) + " --help").out;
    EXPECT_TRUE(std::regex_search(help, std::regex(R"(\(default \d+x\d+: [a-z])"))) << cmd << "\n" << help;
  }
}

TEST(CliArguments, OtherCommandsRangesAndEnums) {
  const std::string dir = scratch_dir("args_other");
  const std::string ovc = quote(dir + "x.ovc");
  expect_refused("demo --no-render --out " + quote(dir + "demo"), dir + "demo",
                 {{"--backend metal", "--backend: metal not in {auto,vulkan,cpu}"}});
  expect_refused("compare " + quote(dir + "a.exr") + " " + quote(dir + "b.exr"), "",
                 {
                     {"--block 0", "--block: Value 0 not in range 1 to 4096"},
                     {"--block 4097", "--block: Value 4097 not in range 1 to 4096"},
                     {"--tolerance 0", "--tolerance: '0' is not a finite number > 0"},
                     {"--lit -1", "--lit: '-1' is not a finite number >= 0"},
                 });
  // A PNG (tonemapped, 8-bit) is named as such, not as "not an image file".
  write_text(dir + "view.png", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(64, '\0'));
  for (const std::string& args : {quote(dir + "view.png") + " " + quote(dir + "b.exr"), quote(dir + "b.exr") + " " + quote(dir + "view.png")}) {
    auto png = run_overcast("compare " + args);
    EXPECT_EQ(png.exit_code, 2) << args;
    EXPECT_NE(png.err.find("view.png is a PNG (tonemapped, 8-bit): compare reads linear EXR"), std::string::npos) << png.err;
  }
  expect_refused("audit " + ovc + " --budget ps4", "",
                 {
                     {"--radius -1", "--radius: '-1' is not a finite number >= 0"},
                     {"--radius inf", "--radius: 'inf' is not a finite number >= 0"},
                     {"--radius 2e7", "--radius: Value 2e7 not in range"},
                 });
  const std::string out = dir + "out.ovc";
  expect_refused("convert " + quote(dir + "p.csv") + " -o " + quote(out), out,
                 {
                     {"--cell-size 0", "--cell: '0' is not a finite number > 0"},  // the older name of --cell
                     {"--cell 0", "--cell: '0' is not a finite number > 0"},
                     {"--occlusion-max-distance nan", "--occlusion-max-distance: 'nan' is not a finite number > 0"},
                     {"--format-version 1.0x", "--format-version: '1.0x' is not MAJOR.MINOR"},
                     {"--format-version ' 1.0'", "--format-version: ' 1.0' is not MAJOR.MINOR"},
                     {"--format-version 1.", "--format-version: '1.' is not MAJOR.MINOR"},
                     {"--format-version 2.0", "--format-version: 2.0: this build writes container 1.0 to 1."},
                 });
  expect_refused("bake " + quote(dir + "s.gltf") + " -o " + quote(out), out,
                 {
                     {"--bounds 0,0,0,1,1", "--bounds: At least 6 required but received 5"},
                     {"--bounds 0,0,0,1,1,nan", "--bounds: 'nan' is not a finite number"},
                     {"--vertex-lighting some", "--vertex-lighting: some not in {none,all}"},
                 });
}

}  // namespace
}  // namespace overcast::clitest
