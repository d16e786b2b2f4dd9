// The audit SVG and the interchange parsers (spec/interchange.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <map>
#include <regex>
#include <sstream>

#include "deep_json.hpp"
#include "tools_interchange.hpp"
#include "tools_svg.hpp"

namespace overcast::tools {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(CliSvg, BarsPlotAndEscaping) {
  AuditChart c;
  c.title = "a<b & \"c\"";
  c.bars = {{"probes", 200, 100}, {"occlusion", 50, std::nullopt}};
  c.resident_per_frame = {10, 20, 30};
  c.total_limit = 25;
  const std::string svg = render_audit_svg(c);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"bar\""), 2);
  EXPECT_NE(svg.find("data-bytes=\"200\" data-limit=\"100\""), std::string::npos);
  EXPECT_NE(svg.find("#c0392b"), std::string::npos);  // the over-budget bar is red
  // The polyline has one point per frame; the highest frame (30) is at the plot top.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("points=\"([^\"]*)\"")));
  std::istringstream pts(m[1].str());
  std::string pt;
  int n = 0;
  while (pts >> pt) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(count(svg, "<svg"), 1);
  EXPECT_EQ(count(svg, "</svg>"), 1);

  AuditChart none;
  none.bars = {{"total", 1, 2}};
  none.plot_note = "audited without a camera path";
  EXPECT_NE(render_audit_svg(none).find("audited without a camera path"), std::string::npos);
}

// --- helpers that read the SVG text back -------------------------------------------------------

constexpr std::uint64_t kKiB = 1024, kMiB = kKiB * 1024;

double attr(const std::string& element, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(element, m, std::regex(" " + name + "=\"(-?[0-9.]+)\""))) return -1;
  return std::stod(m[1].str());
}

/// The first element whose opening tag contains `marker`, e.g. `class="fill"`.
std::string element(const std::string& svg, const std::string& marker) {
  const auto at = svg.find(marker);
  if (at == std::string::npos) return "";
  const auto open = svg.rfind('<', at);
  return svg.substr(open, svg.find('>', at) - open + 1);
}

/// The text of the first <text> whose opening tag contains `marker`.
std::string text_of(const std::string& svg, const std::string& marker) {
  const auto at = svg.find(marker);
  if (at == std::string::npos) return "";
  const auto start = svg.find('>', at) + 1;
  return svg.substr(start, svg.find('<', start) - start);
}

/// Each bar's <g> ... </g> by category.
std::map<std::string, std::string> bar_groups(const std::string& svg) {
  std::map<std::string, std::string> out;
  const std::regex g("<g class=\"bar\" data-category=\"([^\"]*)\"[^>]*>([\\s\\S]*?)</g>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), g); it != std::sregex_iterator(); ++it) {
    out[(*it)[1].str()] = (*it)[0].str();
  }
  return out;
}

/// "500 KiB" -> 512000, "1.25 MiB", "0".
double label_bytes(const std::string& label) {
  std::istringstream in(label);
  double v = 0;
  std::string unit;
  in >> v >> unit;
  if (unit == "KiB") v *= kKiB;
  if (unit == "MiB") v *= kMiB;
  return v;
}

struct Tick {
  double y, bytes;
};
/// The y-axis ticks, bottom (0) first.
std::vector<Tick> y_ticks(const std::string& svg) {
  const auto a = svg.find("<g class=\"y-axis\"");
  const std::string axis = svg.substr(a, svg.find("</g>", a) - a);
  std::vector<Tick> out;
  const std::regex t("<text class=\"tick\" x=\"[0-9.]+\" y=\"([0-9.]+)\"[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(axis.begin(), axis.end(), t); it != std::sregex_iterator(); ++it) {
    out.push_back({std::stod((*it)[1].str()) - 4, label_bytes((*it)[2].str())});  // baseline 4 below the tick
  }
  return out;
}

std::vector<std::pair<double, double>> polyline_points(const std::string& svg) {
  std::smatch m;
  std::vector<std::pair<double, double>> out;
  if (!std::regex_search(svg, m, std::regex("<polyline[^>]*points=\"([^\"]*)\""))) return out;
  std::istringstream pts(m[1].str());
  double x = 0.0, y = 0.0;
  char comma = 0;
  while (pts >> x >> comma >> y) out.emplace_back(x, y);
  return out;
}

AuditChart small_level(std::uint64_t total_limit) {
  AuditChart c;
  c.title = "small level";
  c.bars = {{"probes", 239 * kKiB, 16 * kMiB},
            {"occlusion", 40 * kKiB, 4 * kMiB},
            {"atlas", 12 * kKiB, std::nullopt},
            {"total", 420 * kKiB, total_limit}};
  // 20 frames between 200 and 400 KiB; the peak (400 KiB) at frame 8.
  for (std::uint64_t i = 0; i < 20; ++i) c.resident_per_frame.push_back(200 * kKiB + (i * 37 % 11) * 20 * kKiB);
  c.total_limit = total_limit;
  return c;
}

TEST(CliSvg, BarsAreSharesOfTheirOwnBudgetWithValuesWritten) {
  const std::string svg = render_audit_svg(small_level(48 * kMiB));
  const auto bars = bar_groups(svg);
  ASSERT_EQ(bars.size(), 4u);
  // Bar length / track length = bytes / that category's budget (to the 0.1 px the SVG writes).
  const auto share_px = [&](const std::string& cat) {
    const auto& g = bars.at(cat);
    return std::pair(attr(element(g, "class=\"fill\""), "width"), attr(element(g, "class=\"track\""), "width"));
  };
  const auto [probes, track] = share_px("probes");
  ASSERT_GT(track, 100.0);
  EXPECT_NEAR(probes, track * 239.0 / (16 * 1024), 0.06);
  EXPECT_GE(probes, 3.0);  // visible, not a sliver of a 48 MiB scale
  EXPECT_NEAR(share_px("occlusion").first, track * 40.0 / (4 * 1024), 0.06);
  EXPECT_NEAR(share_px("total").first, track * 420.0 / (48 * 1024), 0.06);
  // Values beside the bars: human bytes and percent of the category's budget.
  EXPECT_EQ(text_of(bars.at("probes"), "class=\"value\""), "239 KiB  (1.5% of 16.0 MiB)");
  EXPECT_EQ(text_of(bars.at("occlusion"), "class=\"value\""), "40.0 KiB  (1.0% of 4.00 MiB)");
  EXPECT_EQ(text_of(bars.at("total"), "class=\"value\""), "420 KiB  (0.9% of 48.0 MiB)");
  // No limit: bytes and "no limit", no bar.
  EXPECT_EQ(text_of(bars.at("atlas"), "class=\"value\""), "12.0 KiB  (no limit)");
  EXPECT_EQ(bars.at("atlas").find("class=\"fill\""), std::string::npos);
  EXPECT_EQ(svg.find("class=\"overflow\""), std::string::npos);
}

TEST(CliSvg, OverBudgetBarIsCappedWithAnOverflowMarker) {
  const std::string svg = render_audit_svg(small_level(64 * kKiB));
  const auto groups = bar_groups(svg);  // a copy: a reference into the temporary would dangle
  const auto& total = groups.at("total");
  const double fill = attr(element(total, "class=\"fill\""), "width");
  EXPECT_EQ(fill, attr(element(total, "class=\"track\""), "width"));  // capped at 100 %
  EXPECT_NE(element(total, "class=\"fill\"").find("#c0392b"), std::string::npos);
  EXPECT_NE(total.find("class=\"overflow\""), std::string::npos);
  EXPECT_EQ(text_of(total, "class=\"value\""), "420 KiB  (656% of 64.0 KiB, over)");
  EXPECT_EQ(bar_groups(svg).at("probes").find("class=\"overflow\""), std::string::npos);
}

TEST(CliSvg, ResidentPlotIsScaledToItsDataWithTheBudgetNotedWhenFarAbove) {
  const auto chart = small_level(48 * kMiB);
  const std::string svg = render_audit_svg(chart);
  const double peak = 400.0 * kKiB;
  const auto ticks = y_ticks(svg);
  ASSERT_GE(ticks.size(), 5u);
  ASSERT_EQ(ticks.front().bytes, 0.0);
  const Tick top = ticks.back();
  EXPECT_GE(top.bytes, peak);
  EXPECT_LE(top.bytes, 1.5 * peak);
  // Round, evenly spaced tick values, labelled in KiB.
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    EXPECT_NEAR(ticks[k].bytes, top.bytes * static_cast<double>(k) / static_cast<double>(ticks.size() - 1), 0.5);
  }
  EXPECT_NE(svg.find(">100 KiB</text>"), std::string::npos);
  // The curve is drawn on that axis: the peak point sits at peak/top of the axis height.
  const auto pts = polyline_points(svg);
  ASSERT_EQ(pts.size(), 20u);
  const double zero_y = ticks.front().y;
  EXPECT_NEAR((zero_y - pts[8].second) / (zero_y - top.y), peak / top.bytes, 0.01);
  EXPECT_NEAR((zero_y - pts[0].second) / (zero_y - top.y), 200.0 * kKiB / top.bytes, 0.01);
  // The budget is far above: a note, not a line.
  EXPECT_EQ(svg.find("class=\"budget\""), std::string::npos);
  EXPECT_EQ(text_of(svg, "class=\"budget-note\""), "budget 48.0 MiB (off the chart, 123x the peak)");
  // Axis titles and the peak frame.
  const auto second_title = svg.substr(svg.find("class=\"axis-title\"") + 1);
  EXPECT_EQ(text_of(svg, "class=\"axis-title\""), "resident bytes");
  EXPECT_EQ(text_of(second_title, "class=\"axis-title\""), "frame (20 frames along the camera path)");
  EXPECT_NE(svg.find("<g class=\"peak\" data-frame=\"8\" data-bytes=\"409600\""), std::string::npos);
  EXPECT_NE(svg.find(">peak 400 KiB at frame 8</text>"), std::string::npos);
  const auto dot = element(svg, "<circle");
  EXPECT_NEAR(attr(dot, "cx"), pts[8].first, 0.05);
  EXPECT_NEAR(attr(dot, "cy"), pts[8].second, 0.05);
  // Same chart, same bytes.
  EXPECT_EQ(render_audit_svg(chart), svg);
}

TEST(CliSvg, BudgetWithinThePlottedRangeIsALineAtItsValue) {
  const std::string svg = render_audit_svg(small_level(300 * kKiB));
  const auto ticks = y_ticks(svg);
  ASSERT_GE(ticks.size(), 2u);
  const auto line = element(svg, "class=\"budget\"");
  ASSERT_FALSE(line.empty());
  const double zero_y = ticks.front().y;
  EXPECT_NEAR((zero_y - attr(line, "y1")) / (zero_y - ticks.back().y), 300.0 * kKiB / ticks.back().bytes, 0.01);
  EXPECT_EQ(text_of(svg, "class=\"budget-label\""), "budget 300 KiB");
  EXPECT_EQ(svg.find("class=\"budget-note\""), std::string::npos);
}

TEST(CliSvg, ByteAxisTopIsARoundValueJustAboveTheData) {
  for (std::uint64_t max : {7ull, 100ull, 1000ull, 1024ull, 5000ull, 300000ull, 409600ull, 1234567ull, 5242881ull,
                            50331648ull, 3000000000ull}) {
    const ByteAxis a = byte_axis(max);
    const double m = static_cast<double>(max);
    EXPECT_GE(a.top, 1.05 * m) << max;
    EXPECT_LE(a.top, 1.5 * m) << max;
    EXPECT_GE(a.ticks, 4) << max;
    EXPECT_LE(a.ticks, 8) << max;
    EXPECT_NEAR(a.top, a.step * a.ticks, 1e-6 * a.top) << max;
  }
  EXPECT_EQ(byte_axis(409600).unit_name, "KiB");
  EXPECT_EQ(axis_label(byte_axis(409600), 100 * 1024), "100 KiB");
  EXPECT_EQ(axis_label(byte_axis(1234567), 256 * 1024), "0.25 MiB");
  EXPECT_EQ(axis_label(byte_axis(1234567), 0), "0");
}

nlohmann::json probe_json(int i, bool rays) {
  nlohmann::json p;
  p["position"] = {i, 1.5, -i};
  std::vector<double> sh(27);
  for (int k = 0; k < 27; ++k) sh[k] = 0.01 * (k + 1) + i;
  p["sh"] = sh;
  if (rays) {
    std::vector<std::vector<double>> dirs = {{1, 0, 0}, {-1, 0, 0}, {0, 1.5, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    p["rays"]["directions"] = dirs;
    p["rays"]["distances"] = {1.0, 2.0, nullptr, 30.0, 0.5, 4.0};
  }
  return p;
}

TEST(CliInterchange, JsonProbesAndRays) {
  nlohmann::json doc;
  doc["format"] = "overcast-probes";
  doc["version"] = 1;
  doc["occlusion_max_distance"] = 8.0;
  doc["probes"] = {probe_json(0, true), probe_json(1, true)};
  auto d = parse_interchange_json(doc.dump(), "p.json");
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->probes.size(), 2u);
  EXPECT_TRUE(d->has_rays());
  const auto& p = d->probes[1];
  EXPECT_EQ(p.position, glm::vec3(1.0f, 1.5f, -1.0f));
  // Coefficient-major RGB: sh[3 i + channel].
  EXPECT_FLOAT_EQ(p.sh.c[0].x, 1.01f);
  EXPECT_FLOAT_EQ(p.sh.c[0].z, 1.03f);
  EXPECT_FLOAT_EQ(p.sh.c[8].z, 1.27f);
  EXPECT_EQ(p.ray_directions[2], glm::vec3(0, 1, 0));  // renormalized
  EXPECT_FLOAT_EQ(p.ray_distances[2], 8.0f);            // null = escaped = max
  EXPECT_FLOAT_EQ(p.ray_distances[3], 8.0f);            // clamped to max
  EXPECT_FLOAT_EQ(p.ray_distances[4], 0.5f);
}

TEST(CliInterchange, DeepFormatOrVersionIsRefusedWithoutDumpingIt) {
  // As the format or version value.
  test::expect_deep_values_refused(
      [](const std::string& text, const std::string& name) {
        return parse_interchange_json(text, name);
      },
      {"format", "version"}, ", \"probes\": []");
  auto shallow = parse_interchange_json(R"({"format": {"a": [1, 2]}, "probes": []})", "f.json");
  ASSERT_FALSE(shallow.ok());
  EXPECT_NE(shallow.error().message.find("'format' is an object with 1 key"), std::string::npos)
      << shallow.error().message;
  auto version = parse_interchange_json(R"({"version": [[2]], "probes": []})", "v.json");
  ASSERT_FALSE(version.ok());
  EXPECT_NE(version.error().message.find("'version' is an array of 1 element"), std::string::npos)
      << version.error().message;
}

TEST(CliInterchange, JsonErrorsNameProbeAndField) {
  nlohmann::json doc;
  doc["probes"] = {probe_json(0, false), probe_json(1, false)};
  doc["probes"][1].erase("sh");
  auto r = parse_interchange_json(doc.dump(), "p.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("p.json"), std::string::npos);
  EXPECT_NE(r.error().message.find("probe 1"), std::string::npos);
  EXPECT_NE(r.error().message.find("missing field 'sh'"), std::string::npos);

  EXPECT_FALSE(parse_interchange_json("{", "x").ok());
  EXPECT_FALSE(parse_interchange_json("{}", "x").ok());
  EXPECT_FALSE(parse_interchange_json(R"({"probes": []})", "x").ok());
  doc["probes"][1] = probe_json(1, false);
  doc["probes"][1]["sh"][4] = "x";
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
  doc["probes"][1] = probe_json(1, true);  // rays without occlusion_max_distance
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
  doc["occlusion_max_distance"] = 8.0;  // rays on one probe only
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
  doc["probes"][0] = probe_json(0, true);
  ASSERT_TRUE(parse_interchange_json(doc.dump(), "x").ok());
  doc["probes"][0]["rays"]["distances"][0] = -1.0;
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
  doc["probes"][0] = probe_json(0, true);
  doc["probes"][0]["rays"]["directions"][0] = {0, 0, 0};
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
  doc["version"] = 2;
  EXPECT_FALSE(parse_interchange_json(doc.dump(), "x").ok());
}

std::string csv_header() {
  std::string h = "x,y,z";
  for (int i = 0; i < 9; ++i) {
    for (const char* c : {"r", "g", "b"}) h += ",sh" + std::to_string(i) + "_" + c;
  }
  return h + "\n";
}
std::string csv_row(int i) {
  std::string r = std::to_string(i) + ",2,3";
  for (int k = 0; k < 27; ++k) r += "," + std::to_string(0.5 * k);
  return r + "\n";
}

TEST(CliInterchange, CsvProbesAndRays) {
  const std::string probes = csv_header() + csv_row(0) + "# note\n" + csv_row(1);
  std::string rays = "probe,dx,dy,dz,distance\n";
  for (int p = 0; p < 2; ++p) {
    for (const char* d : {"1,0,0,1", "-1,0,0,2", "0,1,0,", "0,-1,0,inf", "0,0,1,3", "0,0,-1,4"}) {
      rays += std::to_string(p) + "," + d + "\n";
    }
  }
  auto d = parse_interchange_csv(probes, "p.csv", rays, "r.csv", 5.0f);
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->probes.size(), 2u);
  EXPECT_EQ(d->probes[1].position, glm::vec3(1, 2, 3));
  EXPECT_FLOAT_EQ(d->probes[1].sh.c[8].z, 13.0f);
  EXPECT_EQ(d->probes[0].ray_directions.size(), 6u);
  EXPECT_FLOAT_EQ(d->probes[0].ray_distances[2], 5.0f);
  EXPECT_FLOAT_EQ(d->probes[0].ray_distances[3], 5.0f);

  EXPECT_FALSE(parse_interchange_csv(probes, "p.csv", rays, "r.csv", std::nullopt).ok());
  auto short_row = parse_interchange_csv(csv_header() + "1,2,3,4\n", "p.csv", "", "", std::nullopt);
  ASSERT_FALSE(short_row.ok());
  EXPECT_NE(short_row.error().message.find("p.csv:2"), std::string::npos) << short_row.error().message;
  EXPECT_NE(short_row.error().message.find("missing field"), std::string::npos);
  EXPECT_FALSE(parse_interchange_csv("x,y,z\n1,2,3\n", "p.csv", "", "", std::nullopt).ok());
  EXPECT_FALSE(parse_interchange_csv(csv_header() + "1,2,zz" + csv_row(0).substr(5), "p.csv", "", "", std::nullopt).ok());
  EXPECT_FALSE(parse_interchange_csv(probes, "p.csv", "probe,dx,dy,dz,distance\n7,1,0,0,1\n", "r.csv", 5.0f).ok());
  auto dup = parse_interchange_csv("x," + csv_header() + csv_row(0), "d.csv", "", "", std::nullopt);
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().message, "d.csv:1: the header names the column 'x' twice");
  auto inf = parse_interchange_csv(csv_header() + "inf" + csv_row(0).substr(1), "i.csv", "", "", std::nullopt);
  ASSERT_FALSE(inf.ok());
  EXPECT_EQ(inf.error().message, "i.csv:2: 'x' is not a finite number: 'inf'");
}

}  // namespace
}  // namespace overcast::tools
