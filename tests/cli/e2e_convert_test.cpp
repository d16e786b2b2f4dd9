// `overcast convert` end to end: interchange JSON/CSV (checked against closed forms: a constant
// sky, a probe in a box room), authoring re-encoding, unknown sections, version pinning, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "e2e_support.hpp"
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::clitest {
namespace {

// Half extents of the box room around the probe, metres.
const glm::vec3 kRoom(1.0f, 2.0f, 3.0f);

// Distance from the room centre to its wall along unit d (the closed-form hit distance).
float wall_distance(const glm::vec3& d) {
  float t = 1e30f;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) > 1e-6f) t = std::min(t, kRoom[k] / std::fabs(d[k]));
  }
  return t;
}

std::vector<glm::vec3> fib_dirs(int n) {
  std::vector<glm::vec3> out;
  for (int i = 0; i < n; ++i) {
    const float z = 1.0f - (2.0f * i + 1.0f) / n;
    const float phi = 2.39996323f * i;
    const float s = std::sqrt(1.0f - z * z);
    out.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
  }
  return out;
}

// Two probes 20 m apart (two cells), constant sky SH, box-room rays.
nlohmann::json interchange() {
  nlohmann::json doc;
  doc["format"] = "overcast-probes";
  doc["version"] = 1;
  doc["occlusion_max_distance"] = 8.0;
  for (int p = 0; p < 2; ++p) {
    nlohmann::json probe;
    probe["position"] = {20.0 * p, 1.0, 0.0};
    std::vector<double> sh(27, 0.0);
    sh[0] = sh[1] = sh[2] = 3.544908 * (p + 1);  // constant radiance p + 1
    probe["sh"] = sh;
    for (const auto& d : fib_dirs(128)) {
      probe["rays"]["directions"].push_back({d.x, d.y, d.z});
      probe["rays"]["distances"].push_back(wall_distance(d));
    }
    doc["probes"].push_back(probe);
  }
  return doc;
}

format::Result<format::BakeData> read_back(const std::string& path) {
  auto c = format::Container::open(path);
  if (!c) return c.error();
  return format::read_bake(*c);
}

TEST(CliConvertE2E, JsonProbesMatchClosedForms) {
  const auto dir = scratch_dir("convert_json");
  write_text(dir + "p.json", interchange().dump());
  auto r = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "p.ovc") + " --cell-size 8 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["probes"], 2);
  EXPECT_EQ(j["bytes_before"], file_size(dir + "p.json"));
  EXPECT_EQ(j["bytes_after"], file_size(dir + "p.ovc"));
  ASSERT_EQ(j["quality"].size(), 2u);
  EXPECT_EQ(j["quality"][0]["kind"], "probe_sh");
  EXPECT_LT(j["quality"][0]["max"].get<double>(), 0.01);  // a constant sky encodes almost exactly
  EXPECT_EQ(j["quality"][1]["kind"], "occlusion");

  EXPECT_TRUE(format::validate_file(dir + "p.ovc").valid);
  auto bake = read_back(dir + "p.ovc");
  ASSERT_TRUE(bake.ok()) << bake.error().message;
  ASSERT_EQ(bake->probes.size(), 2u);
  EXPECT_EQ(bake->cells.size(), 2u);  // 20 m apart, 8 m cells
  EXPECT_EQ(bake->layout.occlusion_max_distance, 8.0f);
  for (int p = 0; p < 2; ++p) {
    EXPECT_FLOAT_EQ(bake->probes[p].position[0], 20.0f * p);
    const auto sh = codec::decode_probe_sh(bake->probe_sh[p]);
    EXPECT_NEAR(sh.c[0].y, 3.544908f * (p + 1), 0.01f * 3.544908f * (p + 1));
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(sh.c[i].y, 0.0f, 0.02f * (p + 1)) << i;
    // Convert wires the rays through unchanged: its record is the codec's fit of the same rays.
    std::vector<glm::vec3> dirs = fib_dirs(128);
    std::vector<float> dist;
    dist.reserve(dirs.size());
    for (const auto& dd : dirs) dist.push_back(wall_distance(dd));
    const auto expected = codec::encode_occlusion(codec::fit_occlusion(dirs, dist, 8.0f), 8.0f);
    EXPECT_EQ(bake->occlusion[p].bits, expected.bits);
    // And the cube sees the room's shape: nearest wall along x, farthest along z.
    const auto fit = codec::decode_occlusion(bake->occlusion[p], 8.0f);
    const float dx = codec::occlusion_depth(fit, {1, 0, 0}), dy = codec::occlusion_depth(fit, {0, -1, 0}),
                dz = codec::occlusion_depth(fit, {0, 0, 1});
    EXPECT_LT(dx, dy);
    EXPECT_LT(dy, dz);
    EXPECT_NEAR(dx, 1.0f, 0.35f);
    EXPECT_NEAR(dz, 3.0f, 0.35f * 3.0f);
  }
  // The human report names each record kind and the byte counts.
  auto human = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "p2.ovc"));
  ASSERT_EQ(human.exit_code, 0) << human.err;
  EXPECT_NE(human.out.find("probe_sh"), std::string::npos);
  EXPECT_NE(human.out.find("bytes:"), std::string::npos);
}

TEST(CliConvertE2E, CsvGivesTheSameRecordsAsJson) {
  const auto dir = scratch_dir("convert_csv");
  const auto doc = interchange();
  write_text(dir + "p.json", doc.dump());
  std::string csv = "x,y,z";
  for (int i = 0; i < 9; ++i) {
    for (const char* c : {"r", "g", "b"}) csv += ",sh" + std::to_string(i) + "_" + c;
  }
  csv += "\n";
  std::string rays = "probe,dx,dy,dz,distance\n";
  char buf[128];
  for (std::size_t p = 0; p < doc["probes"].size(); ++p) {
    const auto& pj = doc["probes"][p];
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g", pj["position"][0].get<double>(), pj["position"][1].get<double>(),
                  pj["position"][2].get<double>());
    csv += buf;
    for (const auto& v : pj["sh"]) {
      std::snprintf(buf, sizeof buf, ",%.9g", v.get<double>());
      csv += buf;
    }
    csv += "\n";
    for (std::size_t k = 0; k < pj["rays"]["distances"].size(); ++k) {
      const auto& d = pj["rays"]["directions"][k];
      std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g,%.9g,%.9g\n", p, d[0].get<double>(), d[1].get<double>(),
                    d[2].get<double>(), pj["rays"]["distances"][k].get<double>());
      rays += buf;
    }
  }
  write_text(dir + "p.csv", csv);
  write_text(dir + "rays.csv", rays);
  ASSERT_EQ(run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "a.ovc")).exit_code, 0);
  auto r = run_overcast("convert " + quote(dir + "p.csv") + " --rays " + quote(dir + "rays.csv") +
                        " --occlusion-max-distance 8 -o " + quote(dir + "b.ovc"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto a = read_back(dir + "a.ovc");
  auto b = read_back(dir + "b.ovc");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->probe_sh.size(), b->probe_sh.size());
  for (std::size_t i = 0; i < a->probe_sh.size(); ++i) {
    EXPECT_EQ(a->probe_sh[i].bytes, b->probe_sh[i].bytes);
    EXPECT_EQ(a->occlusion[i].bits, b->occlusion[i].bits);
  }
  // Rays without the escape distance are refused.
  auto no_max = run_overcast("convert " + quote(dir + "p.csv") + " --rays " + quote(dir + "rays.csv") + " -o " +
                             quote(dir + "c.ovc"));
  EXPECT_EQ(no_max.exit_code, 2);
  EXPECT_NE(no_max.err.find("--occlusion-max-distance"), std::string::npos);
  EXPECT_FALSE(exists(dir + "c.ovc"));
}

TEST(CliConvertE2E, ReencodesAuthoringAndKeepsUnknownSections) {
  const auto dir = scratch_dir("convert_authoring");
  auto d = row_of_cells(3, 10.0f, 4, 1, 10, false);
  for (std::size_t i = 0; i < d.probes.size(); ++i) {
    codec::Sh3Rgb sh;
    sh.c[0] = glm::vec3(2.0f + 0.1f * i, 1.5f, 1.0f);
    sh.c[2] = glm::vec3(0.3f, 0.2f, 0.1f);
    d.authoring_sh.push_back(sh);
    d.probe_sh[i] = codec::ProbeShRecord{};  // stale records: convert must replace them
  }
  for (std::size_t v = 0; v < d.vertices.size(); ++v) {
    d.authoring_vertex.push_back(0.25f + 0.01f * v);
    d.authoring_vertex.push_back(2.0f);
  }
  auto sections = format::bake_sections(d);
  ASSERT_TRUE(sections.ok()) << sections.error().message;
  format::SectionInput unknown;
  unknown.type = 4242;
  unknown.flags = 0;  // optional
  unknown.data = {std::byte{'h'}, std::byte{'i'}, std::byte{'!'}};
  sections->push_back(unknown);
  ASSERT_TRUE(format::write_container_file(dir + "in.ovc", *sections).ok());

  auto r = run_overcast("convert " + quote(dir + "in.ovc") + " -o " + quote(dir + "out.ovc") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["unknown_sections_carried"], 1);
  std::vector<std::string> kinds;
  for (const auto& q : j["quality"]) kinds.push_back(q["kind"]);
  EXPECT_EQ(kinds, (std::vector<std::string>{"probe_sh", "vertex_luminance"}));
  auto out = read_back(dir + "out.ovc");
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_TRUE(out->authoring_sh.empty());  // shipping output drops authoring by default
  for (std::size_t i = 0; i < out->probe_sh.size(); ++i) {
    const auto sh = codec::decode_probe_sh(out->probe_sh[i]);
    EXPECT_NEAR(sh.c[0].x, d.authoring_sh[i].c[0].x, 0.01f * d.authoring_sh[i].c[0].x);
    EXPECT_NEAR(sh.c[2].x, 0.3f, 0.02f);
  }
  for (std::size_t v = 0; v < out->vertices.size(); ++v) {
    const auto l = codec::decode_vertex_luminance(out->vertices[v]);
    EXPECT_NEAR(l.base, d.authoring_vertex[2 * v], 0.01f * d.authoring_vertex[2 * v]);
    EXPECT_NEAR(l.directional, 2.0f, 0.02f);
  }
  ASSERT_EQ(out->unknown_optional.size(), 1u);
  EXPECT_EQ(out->unknown_optional[0].type, 4242u);
  EXPECT_EQ(out->unknown_optional[0].data, unknown.data);

  ASSERT_EQ(run_overcast("convert " + quote(dir + "in.ovc") + " --keep-authoring -o " + quote(dir + "keep.ovc")).exit_code, 0);
  auto keep = read_back(dir + "keep.ovc");
  ASSERT_TRUE(keep.ok());
  EXPECT_EQ(keep->authoring_sh.size(), d.authoring_sh.size());
}

TEST(CliConvertE2E, FormatVersionPinning) {
  const auto dir = scratch_dir("convert_version");
  write_text(dir + "p.json", interchange().dump());
  auto ok = run_overcast("convert " + quote(dir + "p.json") + " --format-version 1.0 -o " + quote(dir + "v10.ovc"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  auto c = format::Container::open(dir + "v10.ovc");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->version_major(), 1);
  EXPECT_EQ(c->version_minor(), 0);
  for (const char* v : {"2.0", "0.9", "1.99", "one", "1"}) {
    auto r = run_overcast("convert " + quote(dir + "p.json") + " --format-version " + v + " -o " + quote(dir + "bad.ovc"));
    EXPECT_EQ(r.exit_code, 2) << v;
    EXPECT_NE(r.err.find("--format-version"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(dir + "bad.ovc")) << v;
  }
}

// --occlusion-model box fits the rays as a box (record version 2, container 1.3), whose reading
// is the room's exact wall distance up to the depths' quantization; written for 1.2 the records
// are folded into blends (version 1) and the report says so; a container input has no rays to
// fit, so the option is refused there.
TEST(CliConvertE2E, BoxOcclusionModelFromRays) {
  const auto dir = scratch_dir("convert_box");
  write_text(dir + "p.json", interchange().dump());
  auto r = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "box.ovc") + " --occlusion-model box --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto box = read_back(dir + "box.ovc");
  ASSERT_TRUE(box.ok()) << box.error().message;
  EXPECT_EQ(box->occlusion_record_version, 2u);
  auto blend = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "blend.ovc"));
  ASSERT_EQ(blend.exit_code, 0) << blend.err;
  auto bl = read_back(dir + "blend.ovc");
  ASSERT_TRUE(bl.ok());
  EXPECT_EQ(bl->occlusion_record_version, 1u);
  double box_error = 0.0, blend_error = 0.0;
  const std::vector<glm::vec3> dirs = fib_dirs(128);
  for (std::size_t p = 0; p < 2; ++p) {
    const auto fb = codec::decode_occlusion(box->occlusion[p], 8.0f);
    const auto fl = codec::decode_occlusion(bl->occlusion[p], 8.0f);
    for (const auto& d : dirs) {
      const float truth = wall_distance(d);
      box_error += std::fabs(codec::occlusion_depth(fb, d, codec::OcclusionModel::kBox) - truth) / truth / 256.0;
      blend_error += std::fabs(codec::occlusion_depth(fl, d) - truth) / truth / 256.0;
    }
  }
  std::printf("mean relative depth error over the rays: box %.4f, blend %.4f\n", box_error, blend_error);
  EXPECT_LT(box_error, 0.03);  // 7-bit log depths: about 2.7% a step
  EXPECT_LT(box_error, 0.5 * blend_error);
  // Its quality figure is the box reading's error against the rays (metres, over a 1-3 m room).
  EXPECT_LT(r.json()["quality"][1]["mean"].get<double>(), 0.1);

  auto old = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "v12.ovc") +
                          " --occlusion-model box --format-version 1.2");
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_NE(old.out.find("folded into blend records for container 1.2"), std::string::npos) << old.out;
  auto folded = read_back(dir + "v12.ovc");
  ASSERT_TRUE(folded.ok());
  EXPECT_EQ(folded->occlusion_record_version, 1u);
  for (std::size_t p = 0; p < 2; ++p) {
    const auto want = codec::encode_occlusion(
        codec::occlusion_as_blend(codec::decode_occlusion(box->occlusion[p], 8.0f), 8.0f), 8.0f);
    EXPECT_EQ(folded->occlusion[p].bits, want.bits);
  }

  auto refused = run_overcast("convert " + quote(dir + "box.ovc") + " -o " + quote(dir + "again.ovc") + " --occlusion-model box");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--occlusion-model is for probe data with rays"), std::string::npos) << refused.err;
  EXPECT_FALSE(exists(dir + "again.ovc"));
  auto bad = run_overcast("convert " + quote(dir + "p.json") + " -o " + quote(dir + "bad.ovc") + " --occlusion-model cube");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--occlusion-model"), std::string::npos) << bad.err;
  EXPECT_FALSE(exists(dir + "bad.ovc"));
}

TEST(CliConvertE2E, BadInputsExitTwoWithAClearMessageAndNoOutput) {
  const auto dir = scratch_dir("convert_bad");
  auto doc = interchange();
  doc["probes"][1].erase("position");
  write_text(dir + "missing.json", doc.dump());
  write_text(dir + "broken.json", "{\"probes\": [");
  write_text(dir + "short.csv", "x,y,z\n1,2,3\n");
  ASSERT_TRUE(format::write_bake_file(dir + "good.ovc", row_of_cells(2, 10.0f, 2, 0, 0, false)).ok());
  const std::string bytes = read_text(dir + "good.ovc");
  write_text(dir + "truncated.ovc", bytes.substr(0, bytes.size() - 100));
  std::string magic = bytes;
  magic[1] = '?';
  write_text(dir + "magic.ovc", magic);
  const std::string out = dir + "out.ovc";
  struct Case { std::string input; std::string message; };
  for (const Case& c : {Case{"missing.json", "probe 1: missing field 'position'"}, Case{"broken.json", "not valid JSON"},
                        Case{"short.csv", "sh0_r"}, Case{"truncated.ovc", "OVC0002"}, Case{"magic.ovc", "OVC0003"},
                        Case{"absent.json", "absent.json"}}) {
    auto r = run_overcast("convert " + quote(dir + c.input) + " -o " + quote(out));
    EXPECT_EQ(r.exit_code, 2) << c.input << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.input << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find(c.input), std::string::npos) << "the message names the file: " << r.err;
    EXPECT_FALSE(exists(out)) << c.input;
  }
  auto unwritable = run_overcast("convert " + quote(dir + "good.ovc") + " -o " + quote(dir + "no/such/dir/out.ovc"));
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.err;
}

}  // namespace
}  // namespace overcast::clitest
