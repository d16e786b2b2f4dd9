// The plain pieces of `overcast report` (tools_report.hpp): base64 against RFC 4648's test
// vectors, the leak search and block error on images with a known answer, the top view's
// contents, the heat colours, the framing cameras and the page's self-containment.
#include <gtest/gtest.h>

#include <overcast/codec/occlusion.hpp>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "tools_report.hpp"

namespace overcast::tools {
namespace {

std::string b64(const std::string& s) { return base64(std::as_bytes(std::span(s.data(), s.size()))); }

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

TEST(ReportBase64, Rfc4648Vectors) {
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const std::vector<std::byte> high{std::byte{0xFF}, std::byte{0xFE}, std::byte{0xFD}};
  EXPECT_EQ(base64(high), "//79");
}

/// A w x h image, every pixel hit, luminance v (grey).
std::vector<float> grey(std::uint32_t w, std::uint32_t h, float v) {
  std::vector<float> px(static_cast<std::size_t>(w) * h * 4);
  for (std::size_t i = 0; i < px.size(); i += 4) px[i] = px[i + 1] = px[i + 2] = v, px[i + 3] = 1.0f;
  return px;
}
void set(std::vector<float>& px, std::uint32_t w, std::uint32_t x, std::uint32_t y, float v) {
  const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 4;
  px[i] = px[i + 1] = px[i + 2] = v;
}

TEST(ReportLeaks, FindsTheBrightBlocksOfADarkReferenceLargestFirst) {
  constexpr std::uint32_t w = 32, h = 16;
  auto ref = grey(w, h, 1.0f), ours = grey(w, h, 1.0f);
  // Reference dark in the right half; ours brighter there in two blocks (8 px), by 0.3 and 0.6
  // on average, the second with one pixel much brighter than the rest.
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 16; x < w; ++x) set(ref, w, x, y, 0.0f), set(ours, w, x, y, 0.0f);
  for (std::uint32_t y = 0; y < 8; ++y)
    for (std::uint32_t x = 16; x < 24; ++x) set(ours, w, x, y, 0.3f);
  for (std::uint32_t y = 8; y < 16; ++y)
    for (std::uint32_t x = 24; x < 32; ++x) set(ours, w, x, y, 0.5f);
  set(ours, w, 27, 11, 0.5f + 0.1f * 64.0f);  // block mean 0.6
  // A bright block of ours over a lit reference is an error, not a leak.
  for (std::uint32_t y = 0; y < 8; ++y)
    for (std::uint32_t x = 0; x < 8; ++x) set(ours, w, x, y, 3.0f);
  LeakOptions o;
  o.block = 8;
  o.lit = 1.0;
  const auto leaks = find_leak_blocks({w, h, ours}, {w, h, ref}, o);
  ASSERT_EQ(leaks.size(), 2u);
  EXPECT_EQ(leaks[0].block_x, 24u);
  EXPECT_EQ(leaks[0].block_y, 8u);
  EXPECT_EQ(leaks[0].pixel_x, 27u);
  EXPECT_EQ(leaks[0].pixel_y, 11u);
  EXPECT_NEAR(leaks[0].excess, 0.6, 1e-5);
  EXPECT_NEAR(leaks[1].excess, 0.3, 1e-5);
  EXPECT_EQ(leaks[1].block_x, 16u);
  EXPECT_EQ(leaks[1].block_y, 0u);
  // Below the noise floor: nothing.
  o.min_excess_fraction = 0.7;
  EXPECT_TRUE(find_leak_blocks({w, h, ours}, {w, h, ref}, o).empty());
}

TEST(ReportBlockError, RelativeErrorPerBlockWithFloorAndMisses) {
  constexpr std::uint32_t w = 8, h = 4;
  auto ref = grey(w, h, 2.0f), ours = grey(w, h, 2.0f);
  for (std::uint32_t y = 0; y < 4; ++y)
    for (std::uint32_t x = 0; x < 4; ++x) set(ours, w, x, y, 3.0f);  // +50 %
  for (std::uint32_t y = 0; y < 4; ++y)
    for (std::uint32_t x = 4; x < 8; ++x) ref[(y * w + x) * 4 + 3] = 0.0f;  // not hit in the reference
  const BlockError e = block_error({w, h, ours}, {w, h, ref}, 4, 0.1);
  ASSERT_EQ(e.columns, 2u);
  ASSERT_EQ(e.rows, 1u);
  EXPECT_NEAR(e.relative[0], 0.5, 1e-6);
  EXPECT_LT(e.relative[1], 0.0);
  // A black reference divides by the floor.
  auto black = grey(w, h, 0.0f);
  const BlockError f = block_error({w, h, ours}, {w, h, black}, 8, 0.5);
  EXPECT_NEAR(f.relative[0], (3.0 * 16 + 2.0 * 16) / 32.0 / 0.5, 1e-6);
  const auto px = heat_map_rgba8(e, w, h, 1.0);
  ASSERT_EQ(px.size(), w * h * 4u);
  const auto c = heat_colour(0.5);
  EXPECT_EQ(px[0], c[0]);
  EXPECT_EQ(px[1], c[1]);
  EXPECT_EQ(px[2], c[2]);
  EXPECT_EQ(px[std::size_t{4} * 4], 200);  // uncompared: grey
}

TEST(ReportHeatColour, EndsAndLuminanceRisesToYellow) {
  auto lum = [](const std::array<std::uint8_t, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; };
  EXPECT_EQ(heat_colour(-1.0), heat_colour(0.0));
  EXPECT_EQ(heat_colour(std::nan("")), heat_colour(0.0));
  EXPECT_EQ(heat_colour(5.0), heat_colour(1.0));
  for (int k = 1; k <= 75; ++k) EXPECT_GE(lum(heat_colour(k / 100.0)), lum(heat_colour((k - 1) / 100.0)) - 1e-9) << k;
  EXPECT_GT(heat_colour(1.0)[0], heat_colour(1.0)[2]);  // the top is red
}

TEST(ReportTopView, DrawsEveryProbeByKindCellsAndMarks) {
  TopView v;
  v.title = "a <level>";
  v.x0 = 0;
  v.x1 = 10;
  v.z0 = 0;
  v.z1 = 5;
  v.probes = {{1, 1, 1}, {2, 1, 1}, {3, 1, 3}, {4, 1, 0}, {5, 1, 2}};  // valid, valid, moved, invalid, invalid (moved)
  v.cells = {{0, 0, 5, 5, 100}, {5, 0, 10, 5, 300}};
  v.marks = {{2, 0, 2}};
  const auto n = count_probes(v);
  EXPECT_EQ(n.valid, 2u);
  EXPECT_EQ(n.moved, 1u);
  EXPECT_EQ(n.invalid, 2u);
  const std::string svg = render_top_view_svg(v);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_NE(svg.find("a &lt;level&gt;"), std::string::npos);
  EXPECT_EQ(count(svg, "<circle"), 5u + 1u + 3u);  // probes, the mark, the legend dots
  EXPECT_NE(svg.find("probes valid 2"), std::string::npos);
  EXPECT_NE(svg.find("probes moved 1"), std::string::npos);
  EXPECT_NE(svg.find("probes invalid 2"), std::string::npos);
  EXPECT_NE(svg.find("300 B"), std::string::npos);  // the legend's top is the largest cell
  EXPECT_EQ(svg, render_top_view_svg(v));
}

TEST(ReportTopView, ProbesAboveOneSpotAreOneDotColouredByTheirMix) {
  // A column of ten probes above one spot, one of them moved, and one invalid probe elsewhere:
  // nothing is drawn over anything (one dot per spot), and the column's dot is mostly green.
  TopView v;
  v.x0 = 0;
  v.x1 = 10;
  v.z0 = 0;
  v.z1 = 10;
  for (int y = 0; y < 10; ++y) v.probes.push_back({2.0f, 3.0f, y == 4 ? 3u : 1u});
  v.probes.push_back({8.0f, 8.0f, 0u});
  const std::string svg = render_top_view_svg(v);
  EXPECT_EQ(count(svg, "<circle"), 2u + 3u);  // two spots and the legend's dots
  EXPECT_NE(svg.find("<title>valid 9, moved 1, invalid 0</title>"), std::string::npos);
  EXPECT_NE(svg.find("<title>valid 0, moved 0, invalid 1</title>"), std::string::npos);
  // 0.9 x #2ca02c + 0.1 x #ff7f0e = (65, 157, 41); the invalid spot is #d62728.
  EXPECT_NE(svg.find("fill=\"#419d29\"><title>valid 9"), std::string::npos) << svg;
  EXPECT_NE(svg.find("fill=\"#d62728\"><title>valid 0"), std::string::npos);
  EXPECT_NE(svg.find("probes moved 1"), std::string::npos);
}

TEST(ReportCameras, InsideViewsStandUnderARoofOrAreNamedForEyeLevel) {
  // Two valid probes, one in a room (every face of its occlusion fit at 1 m), one under a roof
  // with open sides (only its +y face near), and an invalid one in the room.
  const float range = 4.0f;
  codec::OcclusionFit roof, open;
  roof.depth = {1, 1, 1, 1, 1, 1};
  open.primary = {0, 1, 0};  // faces +primary, -primary, +secondary, ... (records.hpp)
  open.secondary = {1, 0, 0};
  open.depth = {1, range, range, range, range, range};
  const std::vector<format::ProbePosition> probes{{{0, 1, 0}, format::kProbeValid}, {{5, 1, 0}, format::kProbeValid},
                                                  {{1, 1, 0}, 0}};
  const std::vector<codec::OcclusionRecord> occlusion{codec::encode_occlusion(roof, range),
                                                      codec::encode_occlusion(open, range),
                                                      codec::encode_occlusion(roof, range)};
  format::LightingView view;
  view.layout.occlusion_max_distance = range;
  view.probes = probes;
  view.occlusion = occlusion;
  const auto inside = inside_points(view, glm::vec3(-10), glm::vec3(10));
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_EQ(inside[0], glm::vec3(0, 1, 0));
  EXPECT_TRUE(inside_points(view, glm::vec3(2), glm::vec3(10)).empty());  // outside the bounds
  view.occlusion = {};
  EXPECT_TRUE(inside_points(view, glm::vec3(-10), glm::vec3(10)).empty());  // no occlusion: none known
  const std::vector<glm::vec3> free{{0, 1, 0}, {5, 1, 0}};
  EXPECT_EQ(framing_cameras(glm::vec3(-10, 0, -10), glm::vec3(10, 3, 10), free, 3, 1.5f, true)[1].name, "inside-1");
  EXPECT_EQ(framing_cameras(glm::vec3(-10, 0, -10), glm::vec3(10, 3, 10), free, 3, 1.5f, false)[1].name, "eye-level-1");
}

TEST(ReportCameras, OverviewSeesTheBoundsAndInsideViewsStartAtFreePoints) {
  const glm::vec3 lo(-10, 0, -5), hi(10, 4, 5);
  const std::vector<glm::vec3> free{{0.2f, 1.5f, 0.1f}, {-5, 1.5f, -2.5f}, {8, 3.5f, 4}};
  const float aspect = 16.0f / 9.0f;
  const auto cams = framing_cameras(lo, hi, free, 3, aspect);
  ASSERT_EQ(cams.size(), 3u);
  // The overview is above the level, every corner of the bounds is inside its frame, and it is
  // close: moved 10 % nearer along its axis, some corner leaves the frame.
  EXPECT_GT(cams[0].eye.y, hi.y);
  auto inside = [&](const glm::vec3& eye, const glm::vec3& p) {
    const glm::vec3 f = glm::normalize(cams[0].target - eye), right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::vec3 up = glm::cross(right, f), v = p - eye;
    const float z = glm::dot(v, f), t = std::tan(0.5f * glm::radians(cams[0].fovy_degrees));
    return z > 0 && std::abs(glm::dot(v, up)) <= t * z && std::abs(glm::dot(v, right)) <= t * aspect * z;
  };
  const glm::vec3 nearer = cams[0].target + (cams[0].eye - cams[0].target) * 0.9f;
  bool all_in = true, all_in_nearer = true;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
    all_in = all_in && inside(cams[0].eye, p);
    all_in_nearer = all_in_nearer && inside(nearer, p);
  }
  EXPECT_TRUE(all_in);
  EXPECT_FALSE(all_in_nearer);
  EXPECT_EQ(cams[1].eye, free[0]);
  EXPECT_EQ(cams[2].eye, free[1]);
  for (std::size_t i = 1; i < 3; ++i) EXPECT_FLOAT_EQ(cams[i].target.y, cams[i].eye.y);  // level
  EXPECT_EQ(framing_cameras(lo, hi, {}, 3, aspect).size(), 1u);
  EXPECT_EQ(framing_cameras(lo, hi, free, 1, aspect).size(), 1u);
}

TEST(ReportHtml, EscapesTextAndInlinesEverything) {
  ReportPage p;
  p.title = "r <&>";
  ReportSection s{"s", "Section", "intro \"quoted\"", {}, {}, 0};
  s.tables.push_back({"t", {"a"}, {{"<b>"}}});
  s.figures.push_back({"img", "iVBORw0KGgo=", "", 4, 2, true});
  s.figures.push_back({"svg", "", "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>", 0, 0, false});
  p.sections.push_back(s);
  const std::string html = render_report_html(p);
  EXPECT_NE(html.find("<title>r &lt;&amp;&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;b&gt;</td>"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgo=\" width=\"4\" height=\"2\""), std::string::npos);
  EXPECT_NE(html.find("class=\"map\""), std::string::npos);
  EXPECT_NE(html.find("<svg xmlns"), std::string::npos);
  EXPECT_EQ(count(html, "http"), 1u);
  EXPECT_EQ(count(html, "<script"), 0u);
}

// play's stats.json read back for the chart: every series is the file's numbers, frame by frame,
// the GPU budget is the limit line, and the same chart gives the same SVG bytes.
TEST(PlayChart, SeriesAreTheStatsNumbersAndTheSvgIsStable) {
  const std::string stats = R"({"level": "a.ovc", "gpu": {"budget_bytes": 4194304}, "per_frame": [
    {"cpu_resident_bytes": 100, "gpu_used_bytes": 200, "uploaded_bytes": 30, "device_uploaded_bytes": 40, "atlas_upload_bytes": 5},
    {"cpu_resident_bytes": 110, "gpu_used_bytes": 210, "uploaded_bytes": 0, "device_uploaded_bytes": 0, "atlas_upload_bytes": 0},
    {"cpu_resident_bytes": 120, "gpu_used_bytes": 190, "uploaded_bytes": 7, "device_uploaded_bytes": 9, "atlas_upload_bytes": 1}]})";
  auto chart = play_chart_from_stats(stats, "s.json");
  ASSERT_TRUE(chart.ok()) << chart.error().message;
  ASSERT_EQ(chart->panels.size(), 2u);
  EXPECT_EQ(chart->panels[0].limit, std::optional<std::uint64_t>(4194304));
  EXPECT_EQ(chart->panels[0].series[0].values, (std::vector<std::uint64_t>{100, 110, 120}));
  EXPECT_EQ(chart->panels[0].series[1].values, (std::vector<std::uint64_t>{200, 210, 190}));
  EXPECT_EQ(chart->panels[1].series[0].values, (std::vector<std::uint64_t>{30, 0, 7}));
  EXPECT_EQ(chart->panels[1].series[1].values, (std::vector<std::uint64_t>{40, 0, 9}));
  EXPECT_EQ(chart->panels[1].series[2].values, (std::vector<std::uint64_t>{5, 0, 1}));
  EXPECT_EQ(chart->title, "overcast play: a.ovc");
  const std::string svg = render_play_svg(*chart);
  EXPECT_EQ(svg, render_play_svg(*chart));
  std::size_t lines = 0;
  for (std::size_t at = svg.find("class=\"series\""); at != std::string::npos; at = svg.find("class=\"series\"", at + 1)) ++lines;
  EXPECT_EQ(lines, 5u);
  EXPECT_NE(svg.find("gpu budget 4.00 MiB"), std::string::npos);
  // Bad stats are refused, naming the file and the key.
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"[]", "JSON object"},
           {"{\"per_frame\": []}", "'per_frame' must be a non-empty array"},
           {"{\"per_frame\": [{\"cpu_resident_bytes\": 1}]}", "has no 'gpu_used_bytes'"},
           {"{\"per_frame\": [{\"cpu_resident_bytes\": -1, \"gpu_used_bytes\": 0, \"uploaded_bytes\": 0, "
            "\"device_uploaded_bytes\": 0, \"atlas_upload_bytes\": 0}]}",
            "per_frame[0].cpu_resident_bytes must be a byte count"},
           {"{\"per_frame\": [1.5]}", "per_frame[0] must be an object"},
           {"not json", "not valid JSON"}}) {
    auto r = play_chart_from_stats(text, "s.json");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message.find("s.json: "), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
  }
}

}  // namespace
}  // namespace overcast::tools
