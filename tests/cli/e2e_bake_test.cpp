// `overcast bake` end to end: JSON summary, a valid container, and bad input exiting 2 without
// writing anything; the estimate (--json "estimate", an upper bound of the measured peak memory),
// --max-memory refusing before tracing (exit 3), unit-scale warnings.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;

using overcast::clitest::run_overcast;
using overcast::clitest::run_overcast_argv;
using CliRun = overcast::clitest::RunResult;  // with the command's peak resident set, max_rss_kib


class BakerCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("overcast_bake_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    baker::Scene s;
    test::add_window_room(s, glm::vec3(0.6f));
    test::add_ground(s, 6.0f, glm::vec3(0.3f), -0.01f);
    ASSERT_TRUE(baker::save_gltf(s, (dir_ / "room.glb").string(), {true, false, 14}).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(BakerCli, BakesAndPrintsTheJsonSummary) {
  const CliRun r = run_overcast("bake " + path("room.glb") + " -o " + path("room.ovc") +
                    " --spacing 2 --rays 16 --occlusion-rays 16 --bounces 1 --threads 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  for (const char* key : {"probes", "invalid_probes", "vertices", "meshes", "meshes_lit_by_probes", "mesh_test_points",
                          "mesh_vertex_miss", "rays_traced", "seconds", "rays_per_second", "phases"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_GT(j["probes"].get<int>(), 0);
  EXPECT_EQ(j["vertices"].get<int>(), 4 * 10);  // 10 quads
  ASSERT_EQ(j["phases"].size(), 4u);  // probes, occlusion, vertices, mesh tests
  EXPECT_EQ(j["meshes"].get<int>(), 10);
  EXPECT_EQ(j["mesh_vertex_miss"].size(), 10u);
  EXPECT_LE(j["meshes_lit_by_probes"].get<int>(), 10);
  std::uint64_t rays = 0;
  for (const auto& ph : j["phases"]) rays += ph["rays_traced"].get<std::uint64_t>();
  EXPECT_EQ(rays, j["rays_traced"].get<std::uint64_t>());
  EXPECT_TRUE(format::validate_file(path("room.ovc")).valid);
}

TEST_F(BakerCli, LightSourcesAreChosenAndReported) {
  baker::Scene s;
  test::add_window_room(s, glm::vec3(0.6f));
  baker::PunctualLight lamp;
  lamp.position = {2.0f, 2.5f, 2.0f};
  lamp.intensity = 20.0f;
  s.lights.push_back(lamp);
  ASSERT_TRUE(baker::save_gltf(s, path("lamp.gltf")).ok());
  const std::string small = " --spacing 2 --rays 8 --occlusion-rays 8 --bounces 1 --json";
  for (const auto& [flag, used, lights] : {std::tuple{"", "both", 1}, {" --light-sources sky", "sky", 0},
                                          {" --light-sources lights", "lights", 1}}) {
    const CliRun r = run_overcast("bake " + path("lamp.gltf") + " -o " + path("lamp.ovc") + flag + small);
    ASSERT_EQ(r.exit_code, 0) << flag;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j["light_sources"], used) << flag;
    EXPECT_EQ(j["punctual_lights"].get<int>(), lights) << flag;
    auto container = format::Container::open(path("lamp.ovc"));
    ASSERT_TRUE(container.ok());
    auto file = format::read_bake(*container);
    ASSERT_TRUE(file.ok());
    const auto meta = nlohmann::json::parse(file->metadata_json);
    EXPECT_EQ(meta["settings"]["light_sources"], used) << flag;
  }
}

// --bounce-cache (spec/lighting.md 12.5): recorded in the metadata either way; off traces every
// primary ray's own path (other bytes, more rays here); a name other than on/off exits 2.
TEST_F(BakerCli, BounceCacheIsAnOptionAndRecorded) {
  const std::string small = " --spacing 1 --rays 64 --occlusion-rays 0 --bounces 4 --threads 2 --json";
  std::uint64_t rays[2] = {0, 0};
  std::string bytes[2];
  for (int i = 0; i < 2; ++i) {
    const std::string value = i == 0 ? "on" : "off";
    const std::string out = path(i == 0 ? "on.ovc" : "off.ovc");
    const CliRun r = run_overcast("bake " + path("room.glb") + " -o " + out + " --bounce-cache " + value + small);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    rays[i] = j["rays_traced"].get<std::uint64_t>();
    auto container = format::Container::open(out);
    ASSERT_TRUE(container.ok());
    auto file = format::read_bake(*container);
    ASSERT_TRUE(file.ok());
    const auto meta = nlohmann::json::parse(file->metadata_json);
    EXPECT_EQ(meta["settings"]["bounce_cache"].get<bool>(), i == 0);
    EXPECT_EQ(meta["settings"].contains("bounce_cache_paths"), i == 0);
    if (i == 0) {
      EXPECT_EQ(meta["settings"]["bounce_cache_paths"].get<int>(), 128);  // max(128, 64 / 4)
      EXPECT_FLOAT_EQ(meta["settings"]["bounce_cache_cell"].get<float>(), 0.5f);  // half of --spacing 1
    }
    std::ifstream f(out, std::ios::binary);
    bytes[i].assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  EXPECT_NE(bytes[0], bytes[1]);
  EXPECT_NE(rays[0], rays[1]);
  const CliRun bad = run_overcast("bake " + path("room.glb") + " -o " + path("bad.ovc") + " --bounce-cache maybe");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--bounce-cache"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("bad.ovc")));
}

/// Standard base64 of raw bytes (for data: uris).
std::string base64(const unsigned char* in, std::size_t size) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < size; i += 3) {
    unsigned v = in[i] << 16;
    if (i + 1 < size) v |= in[i + 1] << 8;
    if (i + 2 < size) v |= in[i + 2];
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < size ? t[(v >> 6) & 63] : '=';
    out += i + 2 < size ? t[v & 63] : '=';
  }
  return out;
}

TEST_F(BakerCli, SkippedTrianglesAreCountedInTheSummary) {
  // A 4 m floor of two triangles, one collinear triangle and one with a NaN vertex.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> pos = {-2, 0, 2,  2, 0, 2,  2, 0, -2,  -2, 0, 2,  2, 0, -2,  -2, 0, -2,
                                  0, 0, 0,  1, 0, 0,  2, 0, 0,   0, 0, 0,  nan, 0, 0,  0, 0, 1};
  const auto* bytes = reinterpret_cast<const unsigned char*>(pos.data());
  nlohmann::json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = {{{"byteLength", pos.size() * 4}, {"uri", "data:application/octet-stream;base64," + base64(bytes, pos.size() * 4)}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteLength", pos.size() * 4}}};
  j["accessors"] = {{{"bufferView", 0}, {"componentType", 5126}, {"count", pos.size() / 3}, {"type", "VEC3"}}};
  j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}};
  j["nodes"] = {{{"mesh", 0}}};
  j["scenes"] = {{{"nodes", {0}}}};
  std::ofstream(path("skip.gltf")) << j.dump();
  const CliRun r = run_overcast("bake " + path("skip.gltf") + " -o " + path("skip.ovc") + " --spacing 2 --rays 8 --occlusion-rays 8 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json out = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(out.is_discarded()) << r.out;
  EXPECT_EQ(out["skipped_degenerate_triangles"].get<int>(), 1);
  EXPECT_EQ(out["skipped_non_finite_triangles"].get<int>(), 1);
  EXPECT_EQ(out["skipped_point_line_primitives"].get<int>(), 0);
  EXPECT_TRUE(out["load_notes"].is_array());
  EXPECT_EQ(out["vertices"].get<int>(), 6);  // no NORMAL: flat, the 2 kept triangles' own vertices
  const CliRun text = run_overcast("bake " + path("skip.gltf") + " -o " + path("skip.ovc") + " --spacing 2 --rays 8 --occlusion-rays 8");
  EXPECT_NE(text.out.find("skipped 1 degenerate, 1 non-finite triangles"), std::string::npos) << text.out;
}

TEST_F(BakerCli, BadInputExitsTwoAndWritesNothing) {
  std::ofstream(path("nobuffer.gltf")) << "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 4, \"uri\": \"x.bin\"}]}";
  std::ofstream(path("bad.gltf")) << "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 4, \"uri\": \"../x.bin\"}]}";
  std::ofstream(path("sky.exr")) << "not an exr";
  const std::string small = " --spacing 2 --rays 8 --occlusion-rays 8";
  const std::string cases[] = {
      "bake " + path("bad.gltf") + " -o " + path("out.ovc") + small,
      "bake " + path("nobuffer.gltf") + " -o " + path("out.ovc") + small,
      "bake " + path("missing.glb") + " -o " + path("out.ovc") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --sky " + path("sky.exr") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --sky uniform:1,2" + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --bounds 1,2,3" + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --probes " + path("none.csv") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --spacing 2 --rays 8 --occlusion-rays 3",
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --vertex-lighting some" + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --light-sources lamps" + small,
      // The room has no light: asking for its lights is a mistake, not a black bake.
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --light-sources lights" + small,
  };
  for (const std::string& c : cases) {
    EXPECT_EQ(run_overcast(c).exit_code, 2) << c;
    EXPECT_FALSE(fs::exists(path("out.ovc"))) << c;
  }
}

}  // namespace

namespace {

// The exit code comes from the baker's error code through the CLI's table, not from the message:
// a setting the baker refuses is bad input (2), an output that cannot be written an environment
// failure (1), an input that cannot be read bad input (2); none of them prints a container code.
TEST_F(BakerCli, ExitCodesFollowTheErrorCodes) {
  const std::string small = " --spacing 2 --rays 8 --occlusion-rays 8";
  struct Case {
    std::string args;
    int exit;
    const char* says;
  };
  const Case cases[] = {
      {"bake " + path("room.glb") + " -o " + path("out.ovc") + small + " --probe-rays-max 4", 2,
       "bake settings: probe_rays_max must be 0 or at least rays"},
      {"bake " + path("room.glb") + " -o " + path("no_such_dir/out.ovc") + small, 1, "no_such_dir/out.ovc"},
      {"bake " + path("missing.glb") + " -o " + path("out.ovc") + small, 2, "missing.glb"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_overcast(c.args);
    EXPECT_EQ(r.exit_code, c.exit) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("OVC"), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(path("out.ovc"))) << c.args;
  }
}

TEST_F(BakerCli, JsonCarriesTheEstimate) {
  const CliRun r = run_overcast("bake " + path("room.glb") + " -o " + path("room.ovc") +
                       " --spacing 2 --rays 16 --occlusion-rays 16 --bounces 1 --threads 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.contains("estimate")) << r.out;
  const auto& e = j["estimate"];
  for (const char* key : {"probes", "vertices", "triangles", "rays", "rays_expected", "peak_memory_bytes", "max_memory_bytes",
                          "output_bytes", "seconds", "calibration_seconds", "memory"}) {
    EXPECT_TRUE(e.contains(key)) << key;
  }
  EXPECT_EQ(e["probes"], j["probes"]);
  EXPECT_EQ(e["vertices"], j["vertices"]);
  EXPECT_EQ(e["threads"], 2);
  EXPECT_GE(e["rays"].get<std::uint64_t>(), j["rays_traced"].get<std::uint64_t>());
  EXPECT_GT(e["rays_expected"].get<std::uint64_t>(), 0u);
  EXPECT_GT(e["seconds"].get<double>(), 0.0);
  EXPECT_GE(e["output_bytes"].get<std::uint64_t>(), fs::file_size(path("room.ovc")));
  EXPECT_GT(e["max_memory_bytes"].get<std::uint64_t>(), e["peak_memory_bytes"].get<std::uint64_t>());
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(BakerCli, MaxMemoryRefusesBeforeTracingAndWritesNothing) {
  const std::string bake = "bake " + path("room.glb") + " -o " + path("capped.ovc") + " --spacing 2 --rays 8 --occlusion-rays 8 --json";
  const CliRun probe = run_overcast(bake + " --max-memory 0");  // no limit: the estimate to cap at
  ASSERT_EQ(probe.exit_code, 0) << probe.out;
  const auto peak = nlohmann::json::parse(probe.out)["estimate"]["peak_memory_bytes"].get<std::uint64_t>();
  fs::remove(path("capped.ovc"));
  // One byte under the estimate: refused with exit 3, the estimate in the JSON, no file.
  const CliRun under = run_overcast(bake + " --max-memory " + std::to_string(peak - 1));
  EXPECT_EQ(under.exit_code, 3) << under.out;
  EXPECT_FALSE(fs::exists(path("capped.ovc")));
  const nlohmann::json j = nlohmann::json::parse(under.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << under.out;
  EXPECT_EQ(j["estimate"]["peak_memory_bytes"].get<std::uint64_t>(), peak);
  EXPECT_EQ(j["estimate"]["max_memory_bytes"].get<std::uint64_t>(), peak - 1);
  EXPECT_EQ(j["estimate"]["seconds"].get<double>(), 0.0);  // refused before the calibration traced anything
  // At the estimate: it bakes.
  EXPECT_EQ(run_overcast(bake + " --max-memory " + std::to_string(peak)).exit_code, 0);
  EXPECT_TRUE(fs::exists(path("capped.ovc")));
  fs::remove(path("capped.ovc"));
  // Units, and the message names the scene, the need and the limit.
  const CliRun m = run_overcast_argv({"bake", path("room.glb"), "-o", path("capped.ovc"), "--max-memory", "1M"});
  EXPECT_EQ(m.exit_code, 3);
  EXPECT_NE(m.err.find("room.glb"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("more than the limit of 1.00 MiB (--max-memory)"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(path("capped.ovc")));
  for (const char* bad : {"lots", "-5", "12Q", "1.5X"}) {
    EXPECT_EQ(run_overcast("bake " + path("room.glb") + " -o " + path("capped.ovc") + " --max-memory " + bad).exit_code, 2) << bad;
  }
  EXPECT_EQ(run_overcast(bake + " --max-memory 8G").exit_code, 0);
}

// Not built under sanitizers: their runtimes (shadow memory, quarantine) are not part of the
// estimate, and a test that skips in CI would read as a pass. The default build runs it.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
TEST_F(BakerCli, EstimatedPeakBoundsTheMeasuredPeak) {
  // The baseline: the same binary doing nothing.
  const CliRun idle = run_overcast_argv({"--version"});
  ASSERT_EQ(idle.exit_code, 0);
  // A scene with many triangles (the BVH term) and a dense grid (the per-probe terms).
  baker::Scene big;
  test::add_terrain(big, 250, 20.0f);  // 125k triangles
  test::add_window_room(big, glm::vec3(0.6f));
  ASSERT_TRUE(baker::save_gltf(big, path("terrain.glb"), {true, false, 14}).ok());
  struct Case {
    std::string scene;
    std::vector<std::string> args;
  };
  const Case cases[] = {
      {path("room.glb"), {"--spacing", "2", "--rays", "16", "--occlusion-rays", "16", "--bounces", "1"}},
      {path("room.glb"), {"--spacing", "0.3", "--rays", "1", "--probe-rays-max", "1", "--occlusion-rays", "6", "--bounces", "0",
                          "--keep-authoring"}},
      {path("terrain.glb"), {"--spacing", "1", "--rays", "4", "--probe-rays-max", "4", "--occlusion-rays", "6", "--bounces", "0"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"bake", c.scene, "-o", path("peak.ovc"), "--threads", "2", "--json"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliRun r = run_overcast_argv(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    const auto estimate = j["estimate"]["peak_memory_bytes"].get<std::uint64_t>();
    const std::uint64_t measured = static_cast<std::uint64_t>(r.max_rss_kib) * 1024;
    const std::uint64_t growth = static_cast<std::uint64_t>(std::max(0L, r.max_rss_kib - idle.max_rss_kib)) * 1024;
    std::printf("%s %zu probes, %zu triangles: estimated peak %.1f MiB, measured peak %.1f MiB (%.1f MiB over `--version`)\n",
                fs::path(c.scene).filename().c_str(), j["probes"].get<std::size_t>(),
                j["estimate"]["triangles"].get<std::size_t>(), static_cast<double>(estimate) / 1048576.0,
                static_cast<double>(measured) / 1048576.0, static_cast<double>(growth) / 1048576.0);
    EXPECT_GE(estimate, growth) << c.scene;
    // Less the fixed part, the estimate still bounds the growth where the variable terms are large.
    const auto fixed = j["estimate"]["memory"]["fixed"].get<std::uint64_t>();
    if (growth > (32u << 20)) {
      EXPECT_GE(estimate - fixed, growth - (16u << 20)) << c.scene;
    }
    fs::remove(path("peak.ovc"));
  }
}
#endif

TEST_F(BakerCli, ScenesInOtherUnitsGetAWarning) {
  baker::Scene cm;  // the window room modelled in centimetres
  test::add_window_room(cm, glm::vec3(0.6f));
  for (auto& m : cm.meshes)
    for (auto& p : m.positions) p *= 100.0f;
  ASSERT_TRUE(baker::save_gltf(cm, path("cm.glb"), {true, false, 14}).ok());
  // At the default spacing its grid is refused (exit 2): the warning says why.
  const CliRun r = run_overcast_argv({"bake", path("cm.glb"), "-o", path("cm.ovc")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("centimetres"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than 4194304"), std::string::npos) << r.err;
  // At 5 units its 430k probes are under max_probes; over --max-memory 1M it is refused with the
  // warning in the JSON too.
  const CliRun capped =
      run_overcast_argv({"bake", path("cm.glb"), "-o", path("cm.ovc"), "--spacing", "5", "--max-memory", "1M", "--json"});
  EXPECT_EQ(capped.exit_code, 3);
  const nlohmann::json j = nlohmann::json::parse(capped.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << capped.out;
  EXPECT_EQ(j["warnings"].size(), 1u) << capped.err;
  EXPECT_FALSE(fs::exists(path("cm.ovc")));
}

}  // namespace

namespace {

// spec/lighting.md 13, end to end: a node marked extras.overcast.dynamic is left out of the bake,
// which says so (a load note, in the text and --json output) and records the count in its
// metadata; the same scene unmarked keeps every mesh and no such key.
TEST_F(BakerCli, DynamicNodesAreReportedAndLeftOut) {
  baker::Scene s;
  test::add_window_room(s, glm::vec3(0.6f));
  test::add_ground(s, 6.0f, glm::vec3(0.3f), -0.01f);
  ASSERT_TRUE(baker::save_gltf(s, path("plain.gltf")).ok());
  nlohmann::json doc = nlohmann::json::parse(clitest::read_text(path("plain.gltf")));
  ASSERT_GE(doc["nodes"].size(), 2u);
  doc["nodes"][1]["extras"] = {{"overcast", {{"dynamic", true}}}};
  clitest::write_text(path("marked.gltf"), doc.dump());
  const std::string flags = " --spacing 2 --rays 8 --occlusion-rays 8 --bounces 1 --json";
  const auto metadata = [&](const char* file) {
    auto c = format::Container::open(path(file));
    EXPECT_TRUE(c.ok());
    auto v = format::view_lighting(*c);
    EXPECT_TRUE(v.ok());
    return nlohmann::json::parse(std::string(v->metadata_json));
  };
  const CliRun plain = run_overcast("bake " + path("plain.gltf") + " -o " + path("plain.ovc") + flags);
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  const CliRun marked = run_overcast("bake " + path("marked.gltf") + " -o " + path("marked.ovc") + flags);
  ASSERT_EQ(marked.exit_code, 0) << marked.out;
  const auto pj = nlohmann::json::parse(plain.out), mj = nlohmann::json::parse(marked.out);
  EXPECT_EQ(mj["meshes"].get<int>(), pj["meshes"].get<int>() - 1);
  EXPECT_EQ(mj["vertices"].get<int>(), pj["vertices"].get<int>() - 4);
  const std::string notes = mj["load_notes"].dump();
  EXPECT_NE(notes.find("1 meshes of dynamic nodes"), std::string::npos) << notes;
  EXPECT_EQ(pj["load_notes"].dump().find("dynamic"), std::string::npos);
  EXPECT_EQ(metadata("marked.ovc")["source"]["dynamic_meshes"].get<int>(), 1);
  EXPECT_FALSE(metadata("plain.ovc")["source"].contains("dynamic_meshes"));
  // The text output names it too (on stderr, as every load note).
  const CliRun text = run_overcast("bake " + path("marked.gltf") + " -o " + path("marked.ovc") +
                                   " --spacing 2 --rays 8 --occlusion-rays 8 --bounces 1");
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.err.find("note: " + path("marked.gltf") + ": 1 meshes of dynamic nodes"), std::string::npos) << text.err;
  // A mark that is not a boolean is bad input: exit 2, the node named, nothing written.
  doc["nodes"][1]["extras"] = {{"overcast", {{"dynamic", "yes"}}}};
  clitest::write_text(path("bad.gltf"), doc.dump());
  const CliRun bad = run_overcast("bake " + path("bad.gltf") + " -o " + path("bad.ovc") + flags);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.err.find("node 1: extras.overcast.dynamic must be true or false"), std::string::npos) << bad.err;
  EXPECT_FALSE(clitest::exists(path("bad.ovc")));
}

}  // namespace
