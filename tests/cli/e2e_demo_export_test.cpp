// `overcast demo` and `overcast export` end to end. The demo's bake is the export's input; the
// exported attributes are checked against the bake's records decoded independently here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <utility>

#include "e2e_support.hpp"
#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/probe_index.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::clitest {
namespace {

class CliDemoExportE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(scratch_dir("demo"));
    auto r = run_overcast("demo --out " + quote(*dir_ + "out") + " --no-render --json");
    demo_ = new RunResult(r);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete demo_;
  }
  static std::string* dir_;
  static RunResult* demo_;
};
std::string* CliDemoExportE2E::dir_ = nullptr;
RunResult* CliDemoExportE2E::demo_ = nullptr;

TEST_F(CliDemoExportE2E, DemoBakesAuditsAndChecksTheDarkRoom) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const auto j = demo_->json();
  const std::string out = *dir_ + "out/";
  EXPECT_TRUE(exists(out + "demo.ovc"));
  EXPECT_TRUE(exists(out + "demo_scene.gltf"));
  EXPECT_TRUE(format::validate_file(out + "demo.ovc").valid);
  EXPECT_GT(j["bake"]["probes"].get<int>(), 100);
  EXPECT_GT(j["bake"]["vertices"].get<int>(), 100);
  EXPECT_EQ(j["audit"]["fits"], true);
  // The audit's total is what the runtime holds with everything loaded, counted here from the
  // records: the sections, a kd-tree node per probe, the default atlas, and the streaming
  // lookup's 16 B per row of cells with the same (z, y) (the baker writes them in order).
  auto c = format::Container::open(out + "demo.ovc");
  ASSERT_TRUE(c.ok());
  auto bake = format::read_bake(*c);
  ASSERT_TRUE(bake.ok());
  std::set<std::pair<std::int32_t, std::int32_t>> zy;
  for (const auto& cell : bake->cells) zy.insert({cell.coord[2], cell.coord[1]});
  const std::uint64_t rows = zy.size();
  const std::uint64_t expect = 64 + bake->probes.size() * (16 + 24) + bake->occlusion.size() * 8 +
                               bake->meshes.size() * 32 + bake->vertices.size() * 4 + 32 + bake->cells.size() * 72 +
                               16 * rows + runtime::ProbeIndex::bytes_for(bake->probes.size()) +
                               runtime::VolumeAtlas::bytes_for(256);
  EXPECT_EQ(j["audit"]["total_bytes"], expect);
  // The dark room: probes must not put more light at its back than path tracing finds there by
  // a wide margin, and occlusion must not make it brighter.
  ASSERT_TRUE(j.contains("leak_check")) << j.dump(2);
  EXPECT_EQ(j["leak_check"]["leaks"], false);
  EXPECT_LE(j["leak_check"]["probe_irradiance_luminance"].get<double>(),
            j["leak_check"]["probe_irradiance_luminance_without_occlusion"].get<double>());
  EXPECT_LT(j["leak_check"]["probe_irradiance_luminance"].get<double>(),
            0.1 * j["leak_check"]["courtyard_luminance"].get<double>());
  ASSERT_EQ(j["skipped"].size(), 1u);
  EXPECT_NE(j["skipped"][0].get<std::string>().find("--no-render"), std::string::npos);
}

TEST_F(CliDemoExportE2E, DemoRendersExrAndPngOnTheCpu) {
  const std::string out = *dir_ + "render/";
  auto r = run_overcast("demo --out " + quote(out) + " --backend cpu --size 48x27 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["render"]["backend"], "cpu");
  const std::string png = read_text(out + "demo.png"), exr = read_text(out + "demo.exr");
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  ASSERT_GE(exr.size(), 4u);
  EXPECT_EQ(static_cast<unsigned char>(exr[0]), 0x76);  // OpenEXR magic 20000630
  EXPECT_EQ(static_cast<unsigned char>(exr[1]), 0x2f);
  // The fly-through: the crate slides for 0.5 s (frames 0-15 at 30 fps), then rests; it is
  // evaluated exactly on the frames it moved, its cells and slots stream, and stats.json is
  // what the summary says.
  const auto& fly = j["fly_through"];
  ASSERT_TRUE(fly.is_object()) << j.dump();
  EXPECT_EQ(fly["frames"], 24);
  EXPECT_EQ(fly["backend"], "cpu");
  EXPECT_EQ(fly["dynamic_objects"], 1);
  EXPECT_EQ(fly["frames_with_motion"], 16);
  EXPECT_EQ(fly["atlas_evaluations"], 16);
  const auto stats = nlohmann::json::parse(read_text(out + "fly/stats.json"));
  ASSERT_EQ(stats["per_frame"].size(), 24u);
  for (std::size_t i = 0; i < 24; ++i) {
    const auto& f = stats["per_frame"][i];
    EXPECT_EQ(f["objects_moved"].get<int>(), i < 16 ? 1 : 0) << i;
    EXPECT_EQ(f["atlas_evaluations"].get<int>(), i < 16 ? 1 : 0) << i;
    EXPECT_TRUE(exists(out + "fly/" + f["image"].get<std::string>())) << i;
  }
  EXPECT_TRUE(exists(out + "fly/stats.svg"));
  if (std::system("command -v ffmpeg > /dev/null 2>&1") == 0) {
    EXPECT_EQ(fly["video"], out + "fly/play.mp4");
    EXPECT_TRUE(exists(out + "fly/play.mp4"));
  }
}

TEST_F(CliDemoExportE2E, DemoBadArguments) {
  EXPECT_EQ(run_overcast("demo --out " + quote(*dir_ + "x") + " --size 0x5").exit_code, 2);
  EXPECT_EQ(run_overcast("demo --out " + quote(*dir_ + "x") + " --backend metal").exit_code, 2);
  EXPECT_FALSE(exists(*dir_ + "x"));
  write_text(*dir_ + "file", "not a folder");
  EXPECT_EQ(run_overcast("demo --out " + quote(*dir_ + "file/sub")).exit_code, 1);
}

// GLB: 12-byte header, JSON chunk, BIN chunk.
struct Glb {  // NOLINT(bugprone-exception-escape): the implicit members are nlohmann::json's and std::string's; nothing here adds a throw
  nlohmann::json json;
  std::string bin;
};
Glb parse_glb(const std::string& b) {
  Glb g;
  if (b.size() < 20 || b.substr(0, 4) != "glTF") return g;
  std::uint32_t len0 = 0, len1 = 0;
  std::memcpy(&len0, b.data() + 12, 4);
  g.json = nlohmann::json::parse(b.substr(20, len0), nullptr, false);
  const std::size_t bin_at = 20 + len0;
  if (bin_at + 8 <= b.size()) {
    std::memcpy(&len1, b.data() + bin_at, 4);
    g.bin = b.substr(bin_at + 8, len1);
  }
  return g;
}
std::vector<float> read_floats(const Glb& g, int accessor) {
  const auto& acc = g.json["accessors"][accessor];
  const auto& view = g.json["bufferViews"][acc["bufferView"].get<int>()];
  const std::size_t comps = acc["type"] == "VEC2" ? 2 : (acc["type"] == "VEC3" ? 3 : 1);
  const std::size_t n = acc["count"].get<std::size_t>() * comps;
  std::vector<float> out(n);
  const std::size_t off = view.value("byteOffset", 0) + acc.value("byteOffset", 0);
  if (off + n * 4 <= g.bin.size()) std::memcpy(out.data(), g.bin.data() + off, n * 4);
  return out;
}

TEST_F(CliDemoExportE2E, ExportCarriesTheBakedLighting) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const std::string out = *dir_ + "out/";
  auto r = run_overcast("export " + quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " +
                        quote(*dir_ + "demo.glb") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Glb g = parse_glb(read_text(*dir_ + "demo.glb"));
  ASSERT_TRUE(g.json.is_object());
  auto c = format::Container::open(out + "demo.ovc");
  ASSERT_TRUE(c.ok());
  auto bake = format::read_bake(*c);
  ASSERT_TRUE(bake.ok());
  EXPECT_EQ(r.json()["vertices"], bake->vertices.size());
  std::size_t checked = 0;
  for (const auto& m : bake->meshes) {
    const int mesh = g.json["nodes"][m.gltf_node]["mesh"];
    const auto& attrs = g.json["meshes"][mesh]["primitives"][m.gltf_primitive]["attributes"];
    ASSERT_TRUE(attrs.contains("COLOR_0") && attrs.contains("_OVERCAST_LUMINANCE"));
    const auto lum = read_floats(g, attrs["_OVERCAST_LUMINANCE"]);
    const auto col = read_floats(g, attrs["COLOR_0"]);
    ASSERT_EQ(lum.size(), 2u * m.vertex_count);
    ASSERT_EQ(col.size(), 3u * m.vertex_count);
    for (std::uint32_t v = 0; v < m.vertex_count; ++v) {
      const auto l = codec::decode_vertex_luminance(bake->vertices[m.first_vertex + v]);
      EXPECT_EQ(lum[2 * std::size_t{v}], l.base);
      EXPECT_EQ(lum[2 * std::size_t{v} + 1], l.directional);
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(col[3 * v + k], 0.0f);
        EXPECT_LT(col[3 * v + k], 1.0f);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, bake->vertices.size());
}

std::string glb_bytes(const Glb& g) {
  std::string json = g.json.dump();
  json.append((4 - json.size() % 4) % 4, ' ');
  std::string bin = g.bin;
  bin.append((4 - bin.size() % 4) % 4, '\0');
  const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const auto total = static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size());
  return "glTF" + u32(2) + u32(total) + u32(static_cast<std::uint32_t>(json.size())) + "JSON" + json +
         u32(static_cast<std::uint32_t>(bin.size())) + std::string("BIN\0", 4) + bin;
}

std::size_t probe_lit(const std::string& ovc) {
  auto c = format::Container::open(ovc);
  auto b = c ? format::read_bake(*c) : format::Result<format::BakeData>(format::Error{});
  std::size_t n = 0;
  if (b) {
    for (std::size_t m = 0; m < b->meshes.size(); ++m) n += format::mesh_lighting_of(*b, m) == format::MeshLighting::kProbes;
  }
  return n;
}

// The README's export -> convert round trip: the level re-converted from the exported file renders
// as the bake did (issue 25: it rendered 64% too dark while convert reported 0.007). From
// _OVERCAST_LUMINANCE the records come back as they were (same image); from the tonemapped COLOR_0
// alone (what a viewer or DCC keeps) within 1% bias; without export's mark the same COLOR_0 is
// read as linear irradiance, as a foreign file's is: far too dark, which is why the mark is there.
TEST_F(CliDemoExportE2E, ExportThenConvertRendersAsTheBake) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const std::string out = *dir_ + "out/", d = *dir_ + "rt_";
  ASSERT_EQ(run_overcast("export " + quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " +
                         quote(d + "lit.glb")).exit_code, 0);
  const std::string view = " --size 96x72 --backend cpu --camera 14,9,14,0,1,0,0,1,0,50";
  ASSERT_EQ(run_overcast("render " + quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " +
                         quote(d + "bake.exr") + view).exit_code, 0);
  const Glb lit = parse_glb(read_text(d + "lit.glb"));
  ASSERT_TRUE(lit.json.is_object());
  Glb colour_only = lit, unmarked = lit;
  for (auto* g : {&colour_only, &unmarked}) {
    for (auto& m : g->json["meshes"]) {
      for (auto& prim : m["primitives"]) {
        prim["attributes"].erase("_OVERCAST_LUMINANCE");
        if (g == &unmarked) prim.erase("extras");
      }
    }
  }
  write_text(d + "colour.glb", glb_bytes(colour_only));
  write_text(d + "unmarked.glb", glb_bytes(unmarked));
  struct Case { const char* name; const char* kind; double max_bias; };
  for (const Case c : {Case{"lit", "vertex_luminance", 1e-6}, Case{"colour", "vertex_rgb", 0.01}, Case{"unmarked", "vertex_rgb", -1.0}}) {
    const std::string glb = d + c.name + ".glb", ovc = d + c.name + ".ovc", exr = d + c.name + ".exr";
    auto conv = run_overcast("convert " + quote(glb) + " --probes " + quote(out + "demo.ovc") + " -o " + quote(ovc) + " --json");
    ASSERT_EQ(conv.exit_code, 0) << c.name << ": " << conv.err;
    ASSERT_EQ(conv.json()["quality"].size(), 1u) << c.name;
    EXPECT_EQ(conv.json()["quality"][0]["kind"], c.kind) << c.name;
    // The probe-lit meshes stay probe-lit (export's extras.overcast.lighting); unmarked, all are vertex-lit.
    EXPECT_EQ(probe_lit(ovc), c.max_bias >= 0.0 ? probe_lit(out + "demo.ovc") : 0u) << c.name;
    EXPECT_GT(probe_lit(out + "demo.ovc"), 0u);
    // The converted level's scene is the file it came from.
    auto r = run_overcast("render " + quote(ovc) + " --scene " + quote(glb) + " -o " + quote(exr) + view);
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    auto cmp = run_overcast("compare " + quote(exr) + " " + quote(d + "bake.exr") + " --json");
    ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
    const double bias = cmp.json()["bias"].get<double>();
    if (c.max_bias >= 0.0) {
      EXPECT_LE(std::abs(bias), c.max_bias) << c.name;
    } else {
      EXPECT_LT(bias, -0.3) << c.name;  // tonemapped values read as linear irradiance
    }
  }
  // Marks that say something else are refused, naming the primitive.
  Glb odd = colour_only;
  odd.json["meshes"][0]["primitives"][0]["extras"]["overcast"]["COLOR_0"] = "srgb";
  write_text(d + "odd.glb", glb_bytes(odd));
  auto bad = run_overcast("convert " + quote(d + "odd.glb") + " --probes " + quote(out + "demo.ovc") + " -o " + quote(d + "odd.ovc"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("odd.glb: mesh 0 primitive 0: extras.overcast.COLOR_0"), std::string::npos) << bad.err;
  EXPECT_FALSE(exists(d + "odd.ovc"));
}

// render, export and play take only the scene the level was baked from (its file hash, as report
// does): the same glTF saved again with one byte more is another file. --any-scene takes it with
// a warning.
TEST_F(CliDemoExportE2E, OtherSceneIsRefusedUnlessAsked) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const std::string out = *dir_ + "out/", d = *dir_ + "scene_";
  write_text(d + "resaved.gltf", read_text(out + "demo_scene.gltf") + "\n");
  write_text(d + "path.csv", "0,1.5,0\n2,1.5,0\n");
  const std::string level = quote(out + "demo.ovc"), other = quote(d + "resaved.gltf");
  struct Case { std::string args, output; };
  const std::vector<Case> cases = {
      {"render " + level + " --scene " + other + " --backend cpu --size 32x18 -o " + quote(d + "v.png"), d + "v.png"},
      {"export " + level + " --scene " + other + " -o " + quote(d + "x.glb"), d + "x.glb"},
      {"play " + level + " --scene " + other + " --backend cpu --size 32x18 --no-mp4 --camera-path " +
           quote(d + "path.csv") + " -o " + quote(d + "fly"), d + "fly"},
  };
  for (const auto& c : cases) {
    auto r = run_overcast(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find("resaved.gltf is not the scene"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("demo_scene.gltf"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(c.output)) << c.args;
    auto anyway = run_overcast(c.args + " --any-scene");
    EXPECT_EQ(anyway.exit_code, 0) << c.args << "\n" << anyway.err;
    EXPECT_NE(anyway.err.find("warning: "), std::string::npos) << anyway.err;
    EXPECT_TRUE(exists(c.output)) << c.args;
  }
}

TEST_F(CliDemoExportE2E, ExportBadInputs) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const std::string out = *dir_ + "out/";
  const std::string glb = *dir_ + "bad.glb";
  // A one-triangle glTF that is not the baked scene.
  write_text(*dir_ + "other.gltf", R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
    "bufferViews":[{"buffer":0,"byteLength":36}],
    "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})");
  const std::string bytes = read_text(out + "demo.ovc");
  write_text(*dir_ + "truncated.ovc", bytes.substr(0, 5000));
  struct Case { std::string args; int code; std::string message; };
  const std::vector<Case> cases = {
      {quote(out + "demo.ovc") + " --scene " + quote(*dir_ + "other.gltf") + " -o " + quote(glb), 2, "other.gltf"},
      {quote(out + "demo.ovc") + " --scene " + quote(*dir_ + "absent.gltf") + " -o " + quote(glb), 2, "absent.gltf"},
      {quote(*dir_ + "truncated.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " + quote(glb), 2, "OVC0002"},
      {quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " + quote(*dir_ + "x.txt"), 2, ".glb"},
  };
  for (const auto& c : cases) {
    auto r = run_overcast("export " + c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(exists(glb));
  }
  EXPECT_EQ(run_overcast("export " + quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " +
                         quote(*dir_ + "no/dir/x.glb")).exit_code, 1);
}

}  // namespace
}  // namespace overcast::clitest

namespace overcast::clitest {
namespace {

// The README's `play` run: the demo's bake along 12 look-at rows circling the courtyard, with a
// 64 KiB upload cap spreading the first frames' cells over three frames. The printed line is the
// README's.
TEST_F(CliDemoExportE2E, PlaysTheReadmeFlyThrough) {
  ASSERT_EQ(demo_->exit_code, 0) << demo_->err;
  const std::string out = *dir_ + "out/";
  std::string csv;
  for (int i = 0; i < 12; ++i) {
    const double a = i / 12.0 * 3.14159265358979323846;
    char row[96];
    std::snprintf(row, sizeof row, "%g,%g,%g,0,1,0\n", 12 * std::cos(a), 4.0, 12 * std::sin(a));
    csv += row;
  }
  write_text(out + "fly.csv", csv);
  auto r = run_overcast("play " + quote(out + "demo.ovc") + " --scene " + quote(out + "demo_scene.gltf") + " -o " +
                        quote(out + "fly") + " --camera-path " + quote(out + "fly.csv") +
                        " --radius 16 --size 320x180 --gpu-budget 4MiB --upload-cap 256KiB --backend cpu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n') + 1),
            out + "fly: 12 frames at 30 fps (cpu), 1 dynamic object, 12 atlas evaluations, 913536 probe bytes uploaded\n");
  if (std::system("command -v ffmpeg > /dev/null 2>&1") == 0) {
    EXPECT_NE(r.out.find("video: " + out + "fly/play.mp4\n"), std::string::npos) << r.out;
  }
  const auto stats = nlohmann::json::parse(read_text(out + "fly/stats.json"));
  const auto& f = stats["per_frame"];
  ASSERT_EQ(f.size(), 12u);
  const int mirrored[3] = {5, 10, 14};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f[i]["cells_mirrored"].get<int>(), mirrored[i]) << i;
    EXPECT_LE(f[i]["uploaded_bytes"].get<int>(), 256 * 1024) << i;
  }
  EXPECT_EQ(f[0]["cells_resident"].get<int>(), 12);
  EXPECT_EQ(f[2]["cells_gpu_waiting"].get<int>(), 0);
}

}  // namespace
}  // namespace overcast::clitest
