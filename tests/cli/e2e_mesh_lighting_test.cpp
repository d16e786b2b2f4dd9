// The bake's per-mesh lighting choice (container 1.1 mesh_lighting, spec/container.md 5.3) end to
// end: bake records it, render and export honour it, and a 1.0 copy of the same bake (convert
// --format-version 1.0) lights every mesh with its vertices again.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "e2e_support.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

namespace overcast::clitest {
namespace {

const std::string kSample = std::string(OVERCAST_SOURCE_DIR) + "/samples/box_on_ground.gltf";
const std::string kView = " --scene " + quote(kSample) + " --backend cpu --size 64x48 --camera 6,4,7,0,0.5,0,0,1,0,50";

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

format::BakeData read(const std::string& path) {
  auto c = format::Container::open(path);
  EXPECT_TRUE(c) << path;
  if (!c) return {};
  auto b = format::read_bake(*c);
  EXPECT_TRUE(b) << path;
  return b ? *b : format::BakeData{};
}

TEST(CliMeshLightingE2E, RenderAndExportHonourTheBakesChoice) {
  const std::string dir = scratch_dir("mesh_lighting");
  const std::string bake = "bake " + quote(kSample) + " --spacing 2 --rays 32 --occlusion-rays 32 --bounces 1 --json";
  auto v = run_overcast(bake + " -o " + quote(dir + "vertex.ovc") + " --mesh-lighting vertex");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  auto p = run_overcast(bake + " -o " + quote(dir + "probes.ovc") + " --mesh-lighting probes");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const int meshes = p.json()["meshes"].get<int>();
  ASSERT_GT(meshes, 0);
  EXPECT_EQ(p.json()["meshes_lit_by_probes"].get<int>(), meshes);
  EXPECT_EQ(v.json()["meshes_lit_by_probes"].get<int>(), 0);
  const format::BakeData pd = read(dir + "probes.ovc");
  ASSERT_EQ(pd.mesh_lighting.size(), pd.meshes.size());
  for (auto l : pd.mesh_lighting) EXPECT_EQ(l, format::MeshLighting::kProbes);

  // render: a probe-lit mesh has no hybrid, so the probes bake with every feature is the vertex
  // bake with -hybrid, pixel for pixel (phases before the vertices are the same bytes).
  auto rp = run_overcast("render " + quote(dir + "probes.ovc") + kView + " -o " + quote(dir + "p.exr") + " --json");
  ASSERT_EQ(rp.exit_code, 0) << rp.err;
  EXPECT_EQ(rp.json()["hybrid_meshes"].get<int>(), 0);
  EXPECT_EQ(rp.json()["probe_lit_meshes"].get<int>(), meshes);
  auto rv = run_overcast("render " + quote(dir + "vertex.ovc") + kView + " -o " + quote(dir + "v.exr") +
                         " --features=-hybrid --json");
  ASSERT_EQ(rv.exit_code, 0) << rv.err;
  auto cmp = run_overcast("compare " + quote(dir + "p.exr") + " " + quote(dir + "v.exr") + " --json");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  EXPECT_EQ(cmp.json()["mean_relative_error"].get<double>(), 0.0);
  auto rh = run_overcast("render " + quote(dir + "vertex.ovc") + kView + " -o " + quote(dir + "h.exr") + " --json");
  ASSERT_EQ(rh.exit_code, 0) << rh.err;
  EXPECT_EQ(rh.json()["hybrid_meshes"].get<int>(), meshes);
  EXPECT_EQ(rh.json()["probe_lit_meshes"].get<int>(), 0);

  // export: probe-lit primitives are counted and still exported.
  auto ex = run_overcast("export " + quote(dir + "probes.ovc") + " --scene " + quote(kSample) + " -o " +
                         quote(dir + "p.glb") + " --json");
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  EXPECT_EQ(ex.json()["probe_lit_primitives"].get<int>(), meshes);
  EXPECT_EQ(ex.json()["primitives"].get<int>(), meshes);

  // A 1.0 copy drops the section (1.0 has none): every mesh is vertex lit again.
  auto c10 = run_overcast("convert " + quote(dir + "probes.ovc") + " --format-version 1.0 -o " + quote(dir + "p10.ovc"));
  ASSERT_EQ(c10.exit_code, 0) << c10.err;
  auto c = format::Container::open(dir + "p10.ovc");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->version_minor(), 0);
  for (const auto& s : c->sections()) EXPECT_NE(s.type, static_cast<std::uint32_t>(format::SectionType::kMeshLighting));
  EXPECT_TRUE(read(dir + "p10.ovc").mesh_lighting.empty());
  auto r10 = run_overcast("render " + quote(dir + "p10.ovc") + kView + " -o " + quote(dir + "p10.exr") + " --json");
  ASSERT_EQ(r10.exit_code, 0) << r10.err;
  EXPECT_EQ(r10.json()["hybrid_meshes"].get<int>(), meshes);
  // ... and a 1.1 copy keeps it.
  auto c11 = run_overcast("convert " + quote(dir + "probes.ovc") + " -o " + quote(dir + "p11.ovc"));
  ASSERT_EQ(c11.exit_code, 0) << c11.err;
  EXPECT_EQ(read(dir + "p11.ovc").mesh_lighting, pd.mesh_lighting);
  std::filesystem::remove_all(dir);
}

// The automatic choice is deterministic: the same scene and seed give the same bytes on any
// number of threads, mesh tests included.
TEST(CliMeshLightingE2E, AutoChoiceIsTheSameBytesOnAnyThreadCount) {
  const std::string dir = scratch_dir("mesh_lighting_threads");
  const std::string bake = "bake " + quote(kSample) + " --spacing 2 --rays 32 --occlusion-rays 16 --bounces 1 --json";
  auto one = run_overcast(bake + " --threads 1 -o " + quote(dir + "t1.ovc"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  auto two = run_overcast(bake + " --threads 2 -o " + quote(dir + "t2.ovc"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_GT(one.json()["mesh_test_points"].get<int>(), 0);  // the 20 m ground quad is tested
  EXPECT_EQ(bytes_of(dir + "t1.ovc"), bytes_of(dir + "t2.ovc"));
  std::filesystem::remove_all(dir);
}

// The shipped sample has no NORMAL: its box is flat-shaded as glTF says, and the render matches
// the path tracer's box. With the normals averaged over the box's corners (the loader before
// issue 25) this view read 0.061 block error and 0.378 in the worst block; flat, 0.035 and 0.244.
TEST(CliMeshLightingE2E, SampleBoxWithoutNormalsRendersAsABox) {
  const std::string dir = scratch_dir("mesh_lighting_flat");
  const std::string view = " --scene " + quote(kSample) + " --size 96x72 --camera 6,4,7,1,0.8,1,0,1,0,40";
  auto b = run_overcast("bake " + quote(kSample) + " -o " + quote(dir + "s.ovc") + " --spacing 1 --rays 128 --occlusion-rays 64");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  ASSERT_EQ(run_overcast("render " + quote(dir + "s.ovc") + view + " --backend cpu -o " + quote(dir + "o.exr")).exit_code, 0);
  ASSERT_EQ(run_overcast("render " + quote(dir + "s.ovc") + view + " --backend pathtrace --paths 64 -o " + quote(dir + "r.exr"))
                .exit_code, 0);
  auto cmp = run_overcast("compare " + quote(dir + "o.exr") + " " + quote(dir + "r.exr") + " --json");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  EXPECT_LT(cmp.json()["block_relative_error"].get<double>(), 0.045) << cmp.out;
  EXPECT_LT(cmp.json()["max_block_relative_error"].get<double>(), 0.30) << cmp.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace overcast::clitest
