// `overcast report` end to end on small bakes made here: the page is one self-contained HTML file
// (inline SVG charts, PNGs as data: URIs, no network references), its leak list lies in the
// level, a closed room with thin walls inside a lit yard is found leaking inside the room, and
// bad inputs exit 2 (or 1 for an output that cannot be written) without writing anything.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include "scene_builders.hpp"
#include <overcast/baker/scene.hpp>

namespace overcast::clitest {
namespace {

// The room's empty interior; its walls are 4 cm thick, far thinner than the 1.5 m probe spacing,
// so the probes outside (under the open sky) reach into it.
const glm::vec3 kRoomLo(-1.6f, 0.1f, -1.6f), kRoomHi(1.6f, 2.2f, 1.6f);
constexpr float kWall = 0.04f;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

/// The yard: an 12 m ground under the sky with the closed room in its middle.
std::string write_yard(const std::string& dir, const std::string& name, bool with_room) {
  baker::Scene s;
  test::add_ground(s, 6.0f, glm::vec3(0.5f));
  if (with_room) test::add_sealed_room(s, kRoomLo, kRoomHi, kWall, glm::vec3(0.6f));
  test::add_box(s, {3.0f, 0.0f, 3.0f}, {4.0f, 1.0f, 4.0f}, glm::vec3(0.4f), true);
  std::string path = dir + name;
  EXPECT_TRUE(baker::save_gltf(s, path, {true, false, 14}).ok());
  return path;
}

class ReportE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch_dir("report");
    scene_ = write_yard(dir_, "yard.glb", true);
    ovc_ = dir_ + "yard.ovc";
    const auto r = run_overcast("bake " + quote(scene_) + " -o " + quote(ovc_) +
                                " --spacing 1.5 --rays 64 --occlusion-rays 16 --bounces 1 --cell 4 --threads 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static std::string dir_, scene_, ovc_;
};
std::string ReportE2E::dir_, ReportE2E::scene_, ReportE2E::ovc_;

TEST_F(ReportE2E, WritesOneSelfContainedPageWithChartsImagesAndLeaks) {
  const std::string html_path = dir_ + "report.html";
  const auto r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(html_path) +
                              " --size 160x96 --paths 16 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // quiet when stderr is not a terminal
  const auto j = r.json();
  EXPECT_EQ(j["output"], html_path);
  const std::string html = read_text(html_path);
  EXPECT_EQ(j["bytes"].get<std::uint64_t>(), html.size());
  ASSERT_EQ(j["cameras"].size(), 3u);
  // The inside views stand in the closed room (the valid probes under its roof), not in the yard.
  for (std::size_t c = 1; c < 3; ++c) {
    const auto& cam = j["cameras"][c];
    EXPECT_EQ(cam["name"], "inside-" + std::to_string(c));
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(cam["eye"][k].get<float>(), kRoomLo[k]) << cam.dump();
      EXPECT_LT(cam["eye"][k].get<float>(), kRoomHi[k]) << cam.dump();
    }
  }

  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  // Charts: the audit bars, the top view with its probe groups, the heat scale.
  EXPECT_GE(count(html, "<svg "), 3u);
  EXPECT_NE(html.find("class=\"topview\""), std::string::npos);
  EXPECT_NE(html.find("<g class=\"probes\">"), std::string::npos);
  EXPECT_NE(html.find("<title>valid "), std::string::npos);  // each dot's counts
  EXPECT_NE(html.find("class=\"heatscale\""), std::string::npos);
  EXPECT_NE(html.find("cie"), std::string::npos);  // the bake's sky, from its metadata
  // A float setting reads as it was set (0.1f is stored as the double 0.10000000149011612).
  EXPECT_NE(html.find("<td>settings.probe_noise</td><td>0.1</td>"), std::string::npos);
  EXPECT_EQ(html.find("0.1000000014901"), std::string::npos);
  // Four PNGs per camera (default, probes only, reference, heat map), each a real PNG.
  const std::string png = "data:image/png;base64,";
  EXPECT_EQ(count(html, png), 4 * j["cameras"].size());
  EXPECT_EQ(count(html, png + "iVBORw0KGgo"), count(html, png));  // the PNG signature, base64
  // No network references: the only URLs are the SVG namespace.
  const std::string ns = "http://www.w3.org/2000/svg";
  EXPECT_EQ(count(html, "http://"), count(html, ns));
  EXPECT_EQ(count(html, "https://"), 0u);
  EXPECT_EQ(count(html, "<script"), 0u);
  EXPECT_EQ(count(html, "<link"), 0u);
  EXPECT_EQ(count(html, " src=\""), count(html, " src=\"data:"));

  // The leaks lie on the level's geometry (inside its bounds), and the worst one is in the
  // closed room: its reference is black, the probes outside light it.
  const auto lo = j["bounds"][0], hi = j["bounds"][1];
  ASSERT_FALSE(j["leaks"].empty()) << r.out;
  for (const auto& l : j["leaks"]) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(l["position"][a].get<double>(), lo[a].get<double>() - 1e-3) << l.dump();
      EXPECT_LE(l["position"][a].get<double>(), hi[a].get<double>() + 1e-3) << l.dump();
    }
    EXPECT_GT(l["excess"].get<double>(), 0.0);
  }
  const auto& worst = j["leaks"][0];
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(worst["position"][a].get<double>(), kRoomLo[a] - 1e-3) << worst.dump();
    EXPECT_LE(worst["position"][a].get<double>(), kRoomHi[a] + 1e-3) << worst.dump();
  }
  EXPECT_LT(worst["reference"].get<double>(), worst["ours"].get<double>());
}

TEST_F(ReportE2E, HumanSummaryAndBudgetOverage) {
  const std::string html_path = dir_ + "small_budget.html";
  const auto r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(html_path) +
                              " --size 64x40 --paths 4 --cameras 1 --budget 1KiB");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("OVER BUDGET"), std::string::npos) << r.out;
  const std::string html = read_text(html_path);
  EXPECT_NE(html.find("OVER BUDGET"), std::string::npos);
  EXPECT_EQ(count(html, "data:image/png;base64,"), 4u);
}

TEST_F(ReportE2E, DrawsProgressOnATerminalOnly) {
  const std::string html_path = dir_ + "terminal.html";
  SpawnOptions o;
  o.stderr_terminal = true;
  Child child({"report", ovc_, "--scene", scene_, "-o", html_path, "--size", "48x32", "--paths", "2"}, o);
  ASSERT_TRUE(child.started());
  EXPECT_TRUE(child.run_until(120.0)) << child.terminal();
  const ChildExit e = child.wait();
  EXPECT_TRUE(e.exited && e.code == 0) << child.terminal();
  EXPECT_NE(child.terminal().find("open"), std::string::npos) << child.terminal();
  EXPECT_NE(child.terminal().find("page 100.0%"), std::string::npos) << child.terminal();
  EXPECT_TRUE(exists(html_path));
}

TEST_F(ReportE2E, BadInputsWriteNothing) {
  const std::string out = dir_ + "bad.html";
  const std::string small = " --size 32x24 --paths 1 --cameras 1";
  // Missing level, missing scene.
  auto r = run_overcast("report " + quote(dir_ + "missing.ovc") + " --scene " + quote(scene_) + " -o " + quote(out) + small);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.ovc"), std::string::npos) << r.err;
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(dir_ + "missing.glb") + " -o " + quote(out) + small);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.glb"), std::string::npos) << r.err;
  // Not a container.
  write_text(dir_ + "junk.ovc", "not a container");
  r = run_overcast("report " + quote(dir_ + "junk.ovc") + " --scene " + quote(scene_) + " -o " + quote(out) + small);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("junk.ovc"), std::string::npos) << r.err;
  // Another scene than the level was baked from.
  const std::string other = write_yard(dir_, "other.glb", false);
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(other) + " -o " + quote(out) + small);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is not the scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("yard.glb"), std::string::npos) << r.err;
  // A bad budget, bad features.
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(out) + small + " --budget lots");
  EXPECT_EQ(r.exit_code, 2);
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(out) + small + " --features -glow");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--features"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out));
  // An output that cannot be written: its folder does not exist, or it is a folder.
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(dir_ + "no/such/dir/r.html") + small);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no/such/dir"), std::string::npos) << r.err;
  r = run_overcast("report " + quote(ovc_) + " --scene " + quote(scene_) + " -o " + quote(dir_) + small);
  EXPECT_EQ(r.exit_code, 1);
}

}  // namespace
}  // namespace overcast::clitest
