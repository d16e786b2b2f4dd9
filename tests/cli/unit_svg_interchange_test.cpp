// The audit SVG and the interchange parsers (spec/interchange.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <regex>
#include <sstream>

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
  // 100k levels as the format or version value overflowed the stack in the message's dump().
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  for (const char* key : {"format", "version"}) {
    auto r = parse_interchange_json("{\"" + std::string(key) + "\": " + deep + ", \"probes\": []}", "deep.json");
    ASSERT_FALSE(r.ok()) << key;
    EXPECT_NE(r.error().message.find("deep.json"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("nests deeper than"), std::string::npos) << r.error().message;
  }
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
}

}  // namespace
}  // namespace overcast::tools
