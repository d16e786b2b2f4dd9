// `overcast bake` end to end: JSON summary, a valid container, and bad input exiting 2 without
// writing anything.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "overcast/baker/scene.hpp"
#include "overcast/format/container.hpp"
#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun run(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(OVERCAST_CLI) + " " + args + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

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
  const CliRun r = run("bake " + path("room.glb") + " -o " + path("room.ovc") +
                    " --spacing 2 --rays 16 --occlusion-rays 16 --bounces 1 --threads 2 --json");
  ASSERT_EQ(r.code, 0) << r.out;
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

TEST_F(BakerCli, BadInputExitsTwoAndWritesNothing) {
  std::ofstream(path("bad.gltf")) << "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 4, \"uri\": \"../x.bin\"}]}";
  std::ofstream(path("sky.exr")) << "not an exr";
  const std::string small = " --spacing 2 --rays 8 --occlusion-rays 8";
  const std::string cases[] = {
      "bake " + path("bad.gltf") + " -o " + path("out.ovc") + small,
      "bake " + path("missing.glb") + " -o " + path("out.ovc") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --sky " + path("sky.exr") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --sky uniform:1,2" + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --bounds 1,2,3" + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --probes " + path("none.csv") + small,
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --spacing 2 --rays 8 --occlusion-rays 3",
      "bake " + path("room.glb") + " -o " + path("out.ovc") + " --vertex-lighting some" + small,
  };
  for (const std::string& c : cases) {
    EXPECT_EQ(run(c).code, 2) << c;
    EXPECT_FALSE(fs::exists(path("out.ovc"))) << c;
  }
}

}  // namespace
