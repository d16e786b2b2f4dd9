// `overcast render` end to end: a small glTF written here, baked with `overcast bake`, rendered
// with both backends; the two EXRs agree; bad input gives exit 2 with a message naming it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "e2e_support.hpp"
#include <overcast/render/image_io.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>
#include "test_scenes.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

namespace fs = std::filesystem;

std::string base64(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const unsigned v = in[i] << 16 | (i + 1 < in.size() ? in[i + 1] << 8 : 0) | (i + 2 < in.size() ? in[i + 2] : 0);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

// One glTF mesh per Mesh, identity nodes, a data: uri buffer.
void write_gltf(const std::string& path, const std::vector<Mesh>& meshes) {
  std::vector<unsigned char> buf;
  auto append = [&buf](const void* p, std::size_t n) {
    const std::size_t off = buf.size();
    buf.insert(buf.end(), static_cast<const unsigned char*>(p), static_cast<const unsigned char*>(p) + n);
    return off;
  };
  std::string views, accessors, gmeshes, nodes, materials;
  int view = 0;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const Mesh& mesh = meshes[m];
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const std::size_t po = append(mesh.positions.data(), mesh.positions.size() * 12);
    const std::size_t no = append(mesh.normals.data(), mesh.normals.size() * 12);
    const std::size_t io = append(mesh.indices.data(), mesh.indices.size() * 4);
    char tmp[1024];
    std::snprintf(tmp, sizeof tmp,
                  "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu},"
                  "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}",
                  m ? "," : "", po, mesh.positions.size() * 12, no, mesh.normals.size() * 12, io, mesh.indices.size() * 4);
    views += tmp;
    std::snprintf(tmp, sizeof tmp,
                  "%s{\"bufferView\":%d,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\",\"min\":[%g,%g,%g],"
                  "\"max\":[%g,%g,%g]},{\"bufferView\":%d,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\"},"
                  "{\"bufferView\":%d,\"componentType\":5125,\"count\":%zu,\"type\":\"SCALAR\"}",
                  m ? "," : "", view, mesh.positions.size(), lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, view + 1,
                  mesh.normals.size(), view + 2, mesh.indices.size());
    accessors += tmp;
    std::snprintf(tmp, sizeof tmp,
                  "%s{\"primitives\":[{\"attributes\":{\"POSITION\":%d,\"NORMAL\":%d},\"indices\":%d,\"material\":%zu}]}",
                  m ? "," : "", view, view + 1, view + 2, m);
    gmeshes += tmp;
    std::snprintf(tmp, sizeof tmp, "%s{\"mesh\":%zu}", m ? "," : "", m);
    nodes += tmp;
    std::snprintf(tmp, sizeof tmp, "%s{\"pbrMetallicRoughness\":{\"baseColorFactor\":[%g,%g,%g,1]}}", m ? "," : "",
                  mesh.albedo.x, mesh.albedo.y, mesh.albedo.z);
    materials += tmp;
    view += 3;
  }
  std::string scene_nodes;
  for (std::size_t m = 0; m < meshes.size(); ++m) scene_nodes += (m ? "," : "") + std::to_string(m);
  std::ofstream f(path);
  f << "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[" << scene_nodes << "]}],\"nodes\":[" << nodes
    << "],\"meshes\":[" << gmeshes << "],\"materials\":[" << materials << "],\"accessors\":[" << accessors
    << "],\"bufferViews\":[" << views << "],\"buffers\":[{\"byteLength\":" << buf.size()
    << ",\"uri\":\"data:application/octet-stream;base64," << base64(buf) << "\"}]}";
}

struct CommandRun {
  int code = -1;
  std::string output;  ///< stdout, then stderr
};

// The tool run by the CLI tests' one runner (tests/cli/e2e_support.hpp).
CommandRun run(const std::string& args) {
  const clitest::RunResult r = clitest::run_overcast(args);
  return {r.exit_code, r.out + r.err};
}

// A 4 m floor and a cube on it.
std::vector<Mesh> floor_and_cube() {
  Mesh floor;
  test::add_floor(floor, 2.0f, 0.0f, 4);
  floor.albedo = glm::vec3(0.7f);
  Mesh cube;
  test::add_box(cube, {-0.4f, 0.0f, -0.4f}, {0.4f, 0.8f, 0.4f});
  cube.albedo = glm::vec3(0.8f, 0.4f, 0.3f);
  return {floor, cube};
}

class RenderCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each test of this suite in its own process, in parallel.
    dir_ = (fs::path(OVERCAST_BINARY_DIR) / "tests" / "render" / "vulkan" / ("render_cmd_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
    write_gltf(dir_ + "/scene.gltf", floor_and_cube());
    bake_ = run("bake " + dir_ + "/scene.gltf -o " + dir_ + "/scene.ovc --rays 16 --occlusion-rays 32 --bounces 1 "
                "--spacing 1 --threads 2");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string dir_;
  static CommandRun bake_;
};
std::string RenderCommand::dir_;
CommandRun RenderCommand::bake_;

TEST_F(RenderCommand, CpuAndVulkanWriteMatchingImages) {
  ASSERT_EQ(bake_.code, 0) << bake_.output;
  const std::string common = dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf --size 96x64 --sun 0.6,0.5,0.4,3 " +
                             "--camera 2.5,2.2,3,0,0.3,0,0,1,0,50";
  const CommandRun cpu = run("render " + common + " -o " + dir_ + "/cpu.exr --backend cpu --json");
  ASSERT_EQ(cpu.code, 0) << cpu.output;
  EXPECT_NE(cpu.output.find("\"backend\": \"cpu\""), std::string::npos) << cpu.output;
  auto a = read_exr(dir_ + "/cpu.exr");
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->width, 96u);
  const CommandRun png = run("render " + common + " -o " + dir_ + "/cpu.png --backend cpu");
  EXPECT_EQ(png.code, 0) << png.output;
  EXPECT_TRUE(fs::exists(dir_ + "/cpu.png"));

  if (!list_vulkan_devices().ok()) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan device: the Vulkan half is skipped");
  const CommandRun gpu = run("render " + common + " -o " + dir_ + "/gpu.exr --json");
  ASSERT_EQ(gpu.code, 0) << gpu.output;
  EXPECT_NE(gpu.output.find("\"upload_path\": \"host-import\""), std::string::npos) << gpu.output;
  auto b = read_exr(dir_ + "/gpu.exr");
  ASSERT_TRUE(b.ok());
  const test::ImageDiff d = test::compare(*a, *b, 2e-3, 0.01);
  EXPECT_LE(d.outliers + d.coverage_mismatch, d.pixels / 100) << d.outliers << " outliers";
  double lit = 0.0;
  for (std::size_t i = 0; i < b->rgba.size(); i += 4) lit += b->rgba[i + 1];
  EXPECT_GT(lit, 0.0) << "the render must not be black";
}

// --backend auto: Vulkan where a device exists, else the CPU backend with the reason, in --json
// and on the terminal; --backend vulkan without a driver is an error that names the way out.
TEST_F(RenderCommand, AutoRendersOnVulkanOrSaysWhyItFellBack) {
  ASSERT_EQ(bake_.code, 0) << bake_.output;
  const std::string common = dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf --size 48x32 ";
  if (!list_vulkan_devices().ok()) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan device: auto would fall back here");
  const CommandRun on = run("render " + common + "-o " + dir_ + "/auto.exr --backend auto --json");
  ASSERT_EQ(on.code, 0) << on.output;
  EXPECT_NE(on.output.find("\"backend\": \"vulkan\""), std::string::npos) << on.output;
  EXPECT_EQ(on.output.find("vulkan_unavailable"), std::string::npos) << on.output;

  // No driver at all: the loader is pointed at a manifest that does not exist (the child inherits it).
  const char* saved = std::getenv("VK_ICD_FILENAMES");
  const char* saved_drv = std::getenv("VK_DRIVER_FILES");
  const std::string keep = saved ? saved : "", keep_drv = saved_drv ? saved_drv : "";
  ::setenv("VK_ICD_FILENAMES", "/nonexistent/overcast_icd.json", 1);
  ::setenv("VK_DRIVER_FILES", "/nonexistent/overcast_icd.json", 1);
  const CommandRun off = run("render " + common + "-o " + dir_ + "/auto_cpu.exr --backend auto --json");
  const CommandRun off_text = run("render " + common + "-o " + dir_ + "/auto_cpu.png --backend auto");
  const CommandRun must = run("render " + common + "-o " + dir_ + "/must.exr --backend vulkan");
  saved ? ::setenv("VK_ICD_FILENAMES", keep.c_str(), 1) : ::unsetenv("VK_ICD_FILENAMES");
  saved_drv ? ::setenv("VK_DRIVER_FILES", keep_drv.c_str(), 1) : ::unsetenv("VK_DRIVER_FILES");
  ASSERT_EQ(off.code, 0) << off.output;
  EXPECT_NE(off.output.find("\"backend\": \"cpu\""), std::string::npos) << off.output;
  EXPECT_NE(off.output.find("\"vulkan_unavailable\""), std::string::npos) << off.output;
  EXPECT_TRUE(fs::exists(dir_ + "/auto_cpu.exr"));
  ASSERT_EQ(off_text.code, 0) << off_text.output;
  EXPECT_NE(off_text.output.find("(Vulkan unavailable: "), std::string::npos) << off_text.output;
  EXPECT_EQ(must.code, 1) << must.output;
  EXPECT_NE(must.output.find("(--backend cpu renders without Vulkan)"), std::string::npos) << must.output;
  EXPECT_FALSE(fs::exists(dir_ + "/must.exr"));
}

// A level baked with the box reading (occlusion record version 2) and every mesh lit by its
// probes per pixel: the shader reads the records as boxes (GpuProbe's reading float), as the CPU
// renderer does, so the two images agree as they do for the blend.
TEST_F(RenderCommand, CpuAndVulkanAgreeOnTheBoxReading) {
  // The floor and the cube, and a 5 cm wall beside the cube: probes on both sides of it, which
  // the two readings weigh differently.
  std::vector<Mesh> meshes = floor_and_cube();
  Mesh wall;
  test::add_box(wall, {-1.5f, 0.0f, -0.85f}, {1.5f, 1.2f, -0.8f});
  wall.albedo = glm::vec3(0.6f);
  meshes.push_back(wall);
  write_gltf(dir_ + "/walled.gltf", meshes);
  const std::string ovc = dir_ + "/box.ovc";
  const CommandRun bake = run("bake " + dir_ + "/walled.gltf -o " + ovc + " --rays 16 --occlusion-rays 64 --bounces 1 " +
                              "--spacing 0.5 --threads 2 --mesh-lighting probes --occlusion-model box");
  ASSERT_EQ(bake.code, 0) << bake.output;
  const CommandRun inspect = run("inspect " + ovc + " --json");
  ASSERT_EQ(inspect.code, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("\"version\": \"1.3\""), std::string::npos) << inspect.output;
  const std::string common = ovc + " --scene " + dir_ + "/walled.gltf --size 96x64 --camera 2.5,2.2,3,0,0.3,-0.8,0,1,0,60";
  const CommandRun cpu = run("render " + common + " -o " + dir_ + "/box_cpu.exr --backend cpu");
  ASSERT_EQ(cpu.code, 0) << cpu.output;
  auto a = read_exr(dir_ + "/box_cpu.exr");
  ASSERT_TRUE(a.ok()) << a.error().message;
  if (!list_vulkan_devices().ok()) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan device: the Vulkan half is skipped");
  const CommandRun gpu = run("render " + common + " -o " + dir_ + "/box_gpu.exr");
  ASSERT_EQ(gpu.code, 0) << gpu.output;
  auto b = read_exr(dir_ + "/box_gpu.exr");
  ASSERT_TRUE(b.ok());
  // Within 1e-3 relative at all but a few edge pixels (measured: none over 1e-3; a shader that
  // read the box records as blends put 265 of the 1925 covered pixels over it, worst block 4%).
  const test::ImageDiff d = test::compare(*a, *b, 1e-5, 1e-3);
  EXPECT_LE(d.outliers + d.coverage_mismatch, d.pixels / 1000) << d.outliers << " outliers";
}

// The bake's vertex luminance section is used from the mapped file: host-imported on a device
// with VK_EXT_external_memory_host (lavapipe), and --no-host-import gives the same image.
TEST_F(RenderCommand, MappedVertexLuminanceIsImportedAndStagingMatches) {
  ASSERT_EQ(bake_.code, 0) << bake_.output;
  auto devs = list_vulkan_devices();
  if (!devs.ok()) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan device");
  bool imports = false;
  for (const auto& d : *devs)
    if (d.usable) {
      imports = d.external_memory_host;
      break;
    }
  const std::string common = dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf --size 80x60 " +
                             "--camera 2.5,2.2,3,0,0.3,0,0,1,0,50 --json";
  const CommandRun a = run("render " + common + " -o " + dir_ + "/zc_import.exr");
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_NE(a.output.find("\"hybrid_meshes\": 2"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("\"luminance_source\": \"mapped\""), std::string::npos) << a.output;
  EXPECT_NE(a.output.find(std::string("\"luminance_path\": \"") + (imports ? "host-import" : "staging") + "\""),
            std::string::npos)
      << a.output;
  const CommandRun b = run("render " + common + " -o " + dir_ + "/zc_staging.exr --no-host-import");
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("\"luminance_path\": \"staging\""), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("\"upload_path\": \"staging\""), std::string::npos) << b.output;
  const CommandRun c = run("render " + common + " -o " + dir_ + "/zc_cpu.exr --backend cpu");
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_NE(c.output.find("\"luminance_path\": \"cpu\""), std::string::npos) << c.output;
  auto ia = read_exr(dir_ + "/zc_import.exr");
  auto ib = read_exr(dir_ + "/zc_staging.exr");
  auto ic = read_exr(dir_ + "/zc_cpu.exr");
  ASSERT_TRUE(ia.ok() && ib.ok() && ic.ok());
  ASSERT_EQ(ia->rgba.size(), ib->rgba.size());
  EXPECT_EQ(ia->rgba, ib->rgba) << "host import and staging must give the same image";
  const test::ImageDiff d = test::compare(*ia, *ic, 2e-3, 0.01);
  EXPECT_LE(d.outliers + d.coverage_mismatch, d.pixels / 100) << d.outliers << " outliers";

  // A zstd vertex luminance section is decoded into a buffer, then uploaded: same records (both
  // converted from one authoring bake), same image as the mapped one.
  const std::string auth = dir_ + "/zc_auth.ovc";
  CommandRun r = run("bake " + dir_ + "/scene.gltf -o " + auth +
                     " --rays 16 --occlusion-rays 32 --bounces 1 --spacing 1 --threads 2 --keep-authoring");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("convert " + auth + " -o " + dir_ + "/zc_plain.ovc");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("convert " + auth + " -o " + dir_ + "/zc_zstd.ovc --compress");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string view = " --scene " + dir_ + "/scene.gltf --size 80x60 --camera 2.5,2.2,3,0,0.3,0,0,1,0,50 --json";
  const CommandRun p = run("render " + dir_ + "/zc_plain.ovc" + view + " -o " + dir_ + "/zc_plain.exr");
  ASSERT_EQ(p.code, 0) << p.output;
  EXPECT_NE(p.output.find("\"luminance_source\": \"mapped\""), std::string::npos) << p.output;
  const CommandRun z = run("render " + dir_ + "/zc_zstd.ovc" + view + " -o " + dir_ + "/zc_zstd.exr");
  ASSERT_EQ(z.code, 0) << z.output;
  EXPECT_NE(z.output.find("\"luminance_source\": \"decoded\""), std::string::npos) << z.output;
  EXPECT_NE(z.output.find("\"hybrid_meshes\": 2"), std::string::npos) << z.output;
  auto ip = read_exr(dir_ + "/zc_plain.exr");
  auto iz = read_exr(dir_ + "/zc_zstd.exr");
  ASSERT_TRUE(ip.ok() && iz.ok());
  EXPECT_EQ(ip->rgba, iz->rgba) << "a zstd section must render like the mapped one";
}

TEST_F(RenderCommand, BadInputIsExitTwoNamingTheProblem) {
  ASSERT_EQ(bake_.code, 0) << bake_.output;
  const std::string scene = " --scene " + dir_ + "/scene.gltf -o " + dir_ + "/x.exr --backend cpu";
  CommandRun r = run("render " + dir_ + "/missing.ovc" + scene);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.ovc"), std::string::npos) << r.output;
  r = run("render " + dir_ + "/scene.gltf" + scene);  // not a container
  EXPECT_EQ(r.code, 2) << r.output;
  r = run("render " + dir_ + "/scene.ovc --scene " + dir_ + "/nope.gltf -o " + dir_ + "/x.exr --backend cpu");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("nope.gltf"), std::string::npos) << r.output;
  r = run("render " + dir_ + "/scene.ovc" + scene + " --size 0x10");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--size"), std::string::npos);
  r = run("render " + dir_ + "/scene.ovc" + scene + " --features -glitter");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("glitter"), std::string::npos);
  r = run("render " + dir_ + "/scene.ovc" + scene + " --camera 1,2,3");
  EXPECT_EQ(r.code, 2);
  r = run("render " + dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf -o " + dir_ + "/x.bmp --backend cpu");
  EXPECT_EQ(r.code, 2);
  r = run("render " + dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf -o " + dir_ + "/no/dir/x.exr --backend cpu");
  EXPECT_EQ(r.code, 1) << r.output;
  r = run("render " + dir_ + "/scene.ovc --scene " + dir_ + "/scene.gltf -o " + dir_ + "/x.exr --device 99");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("--backend cpu"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace overcast::vulkan
