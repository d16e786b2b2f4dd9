// The lighting quality suite (CTest label `quality`): scenes generated here, baked, rendered and
// compared with the path-traced reference of the same camera, all through the `overcast` binary
// as a user runs it (bake, render --backend cpu / vulkan / pathtrace, compare). Each scene is a
// class where probe lighting fails: closed rooms (thick and 5 cm walls), a room with a window
// (large faces, and the same with every face split into 0.5 m quads), a half-open portico, an
// open plane, a closed room lit only by a lamp (KHR_lights_punctual), the demo courtyard, and
// issue 23's classes (a corridor lit from its open end, a storey open to the sky, an arcade and
// its gallery beside a courtyard, each with one quad per face and in 0.5 m quads). Each view is rendered with default features and with probes
// only (-hybrid), on the CPU backend and on Vulkan (which must give the same image). The table of
// figures is written to <build>/quality/quality_table.md (the README's quality table is that file).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <nlohmann/json.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/render/image_io.hpp>
#include "tools_compare.hpp"
#include "e2e_support.hpp"
#include "scene_builders.hpp"

namespace overcast::test {
namespace {

using clitest::quote;
using clitest::run_overcast;

// ---- scene building: each building is one mesh instance (the large-mesh case) ---------------

struct MeshBuilder {
  baker::MeshInstance m;
  explicit MeshBuilder(std::uint32_t id, glm::vec3 albedo) {
    m.gltf_node = m.gltf_mesh = id;
    m.albedo_factor = albedo;
  }
  /// Quad a b c d (counter-clockwise seen from the front), split into cells of at most `cell` m.
  void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, float cell) {
    append_split_quad(m, a, b, c, d, cell);
  }
  /// Solid axis-aligned box, outward faces.
  void box(glm::vec3 lo, glm::vec3 hi, float cell) { append_split_box(m, lo, hi, cell); }
};

constexpr glm::vec3 kGrey{0.5f};

/// Open ground y = height; rooms stand on it (their floor slab's underside at the same height, so
/// no two visible faces are coplanar).
void add_ground(baker::Scene& s, float half, float cell, float height = 0.0f) {
  MeshBuilder g(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float y = height;
  g.quad({-half, y, half}, {half, y, half}, {half, y, -half}, {-half, y, -half}, cell);
  s.meshes.push_back(g.m);
}

/// A 6 x 4 x 6 m room (interior [-3,3] x [0,4] x [-3,3]) with walls of `t` on the ground, one
/// mesh; a window of 2 x 1.5 m in the +X wall when `window`; faces split into `cell` m quads.
void add_room(baker::Scene& s, float t, bool window, float cell) {
  MeshBuilder r(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float X = 3, Y = 4, Z = 3;
  r.box({-X - t, -t, -Z - t}, {X + t, 0, Z + t}, cell);      // floor slab (its top is the ground level)
  r.box({-X - t, Y, -Z - t}, {X + t, Y + t, Z + t}, cell);   // roof
  r.box({-X - t, 0, -Z - t}, {-X, Y, Z + t}, cell);          // -X wall
  r.box({-X, 0, -Z - t}, {X, Y, -Z}, cell);                  // -Z wall
  r.box({-X, 0, Z}, {X, Y, Z + t}, cell);                    // +Z wall
  if (!window) {
    r.box({X, 0, -Z - t}, {X + t, Y, Z + t}, cell);          // +X wall
  } else {  // window y in [1, 2.5], z in [-1, 1]
    r.box({X, 0, -Z - t}, {X + t, 1, Z + t}, cell);
    r.box({X, 2.5f, -Z - t}, {X + t, Y, Z + t}, cell);
    r.box({X, 1, -Z - t}, {X + t, 2.5f, -1}, cell);
    r.box({X, 1, 1}, {X + t, 2.5f, Z + t}, cell);
  }
  s.meshes.push_back(r.m);
}

/// A roof slab 6 x 6 m at 3 m on four 0.4 m pillars, one mesh.
void add_portico(baker::Scene& s) {
  MeshBuilder p(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  p.box({-3, 3, -3}, {3, 3.3f, 3}, 0.0f);
  for (float x : {-2.8f, 2.4f})
    for (float z : {-2.8f, 2.4f}) p.box({x, 0, z}, {x + 0.4f, 3, z + 0.4f}, 0.0f);
  s.meshes.push_back(p.m);
}

struct Camera {
  glm::vec3 eye, target;
  float fovy = 70.0f;
  std::string arg() const {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%g,%g,%g,%g,%g,%g,0,1,0,%g", eye.x, eye.y, eye.z, target.x, target.y, target.z,
                  fovy);
    return buf;
  }
};

struct Case {
  std::string name;
  std::string view;
  Camera camera;
};

struct Figures {
  double mean_ours = 0, mean_ref = 0, block_rel = 0, leak_ratio = 0, bias = 0;
};

constexpr const char* kSize = "96x72";
constexpr int kPaths = 128;
constexpr double kLitGround = 0.5;  // radiance of open ground, albedo 0.5 under uniform sky 1

class Quality : public ::testing::Test {
 public:
  static std::string dir() {
    static const std::string d = clitest::scratch_dir("quality");
    return d;
  }
  /// Bakes `scene` once (cached by name) under `sky`; returns the .ovc path.
  static std::string bake(const std::string& name, const baker::Scene& scene, const std::string& sky,
                          const std::string& extra = "") {
    const std::string gltf = dir() + name + ".gltf";
    std::string ovc = dir() + name + ".ovc";
    if (clitest::exists(ovc)) return ovc;
    EXPECT_TRUE(static_cast<bool>(baker::save_gltf(scene, gltf)));
    auto r = run_overcast("bake " + quote(gltf) + " -o " + quote(ovc) + " --sky " + sky +
                          " --spacing 1" + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ovc;
  }
  static std::string reference(const std::string& ovc, const std::string& gltf, const Case& c) {
    std::string out = dir() + c.name + "_" + c.view + "_ref.exr";
    if (clitest::exists(out)) return out;
    auto r = run_overcast("render " + quote(ovc) + " --scene " + quote(gltf) + " -o " + quote(out) +
                          " --backend pathtrace --paths " + std::to_string(kPaths) + " --size " + kSize +
                          " --camera " + c.camera.arg());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }
  static Figures measure(const std::string& ovc, const std::string& gltf, const Case& c, const std::string& mode) {
    const std::string backend = "cpu";
    const std::string ref = reference(ovc, gltf, c);
    const std::string out = dir() + c.name + "_" + c.view + "_" + mode + "_" + backend + ".exr";
    const std::string features = mode == "default" ? "all" : "-hybrid";
    auto r = run_overcast("render " + quote(ovc) + " --scene " + quote(gltf) + " -o " + quote(out) + " --backend " +
                          backend + " --features=" + features + " --size " + kSize + " --camera " + c.camera.arg());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto cmp = run_overcast("compare " + quote(out) + " " + quote(ref) + " --json --lit " + std::to_string(kLitGround));
    EXPECT_EQ(cmp.exit_code, 0) << cmp.err;
#if OVERCAST_HAVE_VULKAN
    // The two backends shade the same per-pixel probe model: every pixel of the Vulkan image is
    // within 1e-3 relative of the CPU image, except where the two rasterizers give a pixel to
    // different triangles (a silhouette or crease pixel: at most 0.1% of the image).
    const std::string vk = dir() + c.name + "_" + c.view + "_" + mode + "_vulkan.exr";
    auto rv = run_overcast("render " + quote(ovc) + " --scene " + quote(gltf) + " -o " + quote(vk) +
                           " --backend vulkan --features=" + features + " --size " + kSize + " --camera " + c.camera.arg());
    EXPECT_EQ(rv.exit_code, 0) << rv.err;
    auto same = run_overcast("compare " + quote(vk) + " " + quote(out) + " --json --tolerance 1e-3");
    EXPECT_EQ(same.exit_code, 0) << same.err;
    const auto sj = same.json();
    if (sj.is_object()) {
      EXPECT_LE(sj["pixels_over_tolerance"].get<double>(), 1e-3 * sj["compared_pixels"].get<double>())
          << c.name << " " << mode << ": Vulkan and CPU images differ";
    }
#endif
    const auto j = cmp.json();
    Figures f;
    if (!j.is_object()) return f;
    f.mean_ours = j["mean_ours"].get<double>();
    f.mean_ref = j["mean_reference"].get<double>();
    f.block_rel = j["block_relative_error"].get<double>();
    f.leak_ratio = j["leak_ratio"].get<double>();
    f.bias = j["bias"].is_number() ? j["bias"].get<double>() : 0.0;
    return f;
  }
  /// One row of the table: the figures and the target for the case, met or not.
  static void record(const Case& c, const std::string& mode, const Figures& f, const std::string& target, bool met) {
    char line[640], err[32];
    if (f.mean_ref > 1e-4) {
      std::snprintf(err, sizeof err, "%.3f", f.block_rel);
    } else {
      std::snprintf(err, sizeof err, "(black)");
    }
    std::snprintf(line, sizeof line, "| %s | %s | %s | %.4f | %.4f | %.2f%% | %s | %.2f%% | %s %s |\n", c.name.c_str(),
                  c.view.c_str(), mode.c_str(), f.mean_ours, f.mean_ref, f.mean_ours / kLitGround * 100.0, err,
                  f.leak_ratio * 100.0, target.c_str(), met ? "met" : "**not met**");
    // One file per row: ctest runs every test in its own process; the table gathers them all.
    const std::string root = std::string(OVERCAST_BINARY_DIR) + "/quality/";
    std::ofstream(root + "rows/" + c.name + "_" + c.view + "_" + mode + ".md") << line;
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(root + "rows")) names.push_back(e.path().string());
    std::sort(names.begin(), names.end());
    std::ofstream t(root + "quality_table.md");
    t << "| scene | view | features | mean ours | mean reference | ours / lit ground | block-mean rel. error | "
         "leak (of lit ground) | target |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& n : names) t << clitest::read_text(n);
  }
  static void SetUpTestSuite() {
    std::filesystem::create_directories(std::string(OVERCAST_BINARY_DIR) + "/quality/rows");
  }
};

/// The target for a figure, and the guard the suite enforces today where the target is
/// not reached yet (the table says which): a regression past the guard fails the test.
void check(const Case& c, const std::string& mode, const Figures& f, bool black, double target, double guard) {
  const double value = black ? f.mean_ours / kLitGround : f.block_rel;
  char text[96];
  std::snprintf(text, sizeof text, black ? "mean <= %.0f%% of lit ground:" : "block error <= %.2f:",
                black ? target * 100.0 : target);
  Quality::record(c, mode, f, text, value <= target);
  if (black) {
    EXPECT_LE(f.mean_ref, 1e-4) << c.name << ": the reference of a closed room must be black";
  }
  EXPECT_LE(value, std::max(target, guard)) << c.name << " " << mode;
}

/// The target and guard (check) of one feature set.
struct Bar {
  double target, guard;
};

/// Case `c` of the bake `ovc` of `gltf` rendered with the default features and with the probes
/// alone (features -hybrid), each figure checked against its bar.
void check_modes(const std::string& ovc, const std::string& gltf, const Case& c, bool black,
                 Bar all, Bar probes) {
  check(c, "default", Quality::measure(ovc, gltf, c, "default"), black, all.target, all.guard);
  check(c, "probes", Quality::measure(ovc, gltf, c, "probes"), black, probes.target, probes.guard);
}

/// `scene` baked as `name` under the uniform sky 1 and seen from `camera` (the case's `view`):
/// check_modes.
void check_scene(const std::string& name, const baker::Scene& scene, const std::string& view,
                 const Camera& camera, bool black, Bar all, Bar probes) {
  const std::string ovc = Quality::bake(name, scene, "uniform:1,1,1");
  check_modes(ovc, Quality::dir() + name + ".gltf", Case{name, view, camera}, black, all, probes);
}

baker::Scene closed_room(float wall) {
  baker::Scene s;
  add_ground(s, 8.0f, 0.0f, -wall);
  add_room(s, wall, false, 0.0f);
  return s;
}

/// The room with a window in 20 cm walls on the ground; faces split into `cell` m quads (0: not).
baker::Scene window_room(float cell) {
  baker::Scene s;
  add_ground(s, 8.0f, cell, -0.2f);
  add_room(s, 0.2f, true, cell);
  return s;
}

const Camera kInside{{-2.0f, 1.6f, -2.0f}, {3.0f, 1.0f, 3.0f}, 75.0f};
const Camera kInsideWindow{{-2.5f, 1.6f, 1.5f}, {3.0f, 1.2f, -2.0f}, 75.0f};

// Guards (second number) are today's figures plus margin where the target (first) is not met.
TEST_F(Quality, ClosedRoomThickWallsIsBlack) {
  check_scene("closed20", closed_room(0.2f), "inside", kInside, true, {0.01, 0.01}, {0.01, 0.01});
}

TEST_F(Quality, ClosedRoomThinWallsIsBlack) {
  check_scene("closed05", closed_room(0.05f), "inside", kInside, true, {0.03, 0.03}, {0.03, 0.03});
}

// `overcast sample` at surface points inside the sealed 5 cm room looks its probes up where the
// renderer does (off the surface): the irradiance it reports is as dark as the render, at most
// 3% of the lit ground's pi (the bar for this room); at the points themselves
// (`--at point`) the thin walls' probes leak.
TEST_F(Quality, SampleAtSurfacePointsInsideTheThinRoomIsDark) {
  const auto ovc = bake("closed05", closed_room(0.05f), "uniform:1,1,1");
  std::string csv;
  int count = 0;
  // Every half metre from -2.75 to 2.75 (12 steps, exact in float).
  for (int ix = 0; ix < 12; ++ix)
    for (int iz = 0; iz < 12; ++iz) {
      const float x = -2.75f + 0.5f * static_cast<float>(ix), z = -2.75f + 0.5f * static_cast<float>(iz);
      char line[128];
      std::snprintf(line, sizeof line, "%g,0,%g,0,1,0\n%g,4,%g,0,-1,0\n", x, z, x, z);  // floor, ceiling
      csv += line;
      count += 2;
    }
  for (int iy = 0; iy < 8; ++iy)  // 0.25 .. 3.75
    for (int it = 0; it < 12; ++it) {
      const float y = 0.25f + 0.5f * static_cast<float>(iy), t = -2.75f + 0.5f * static_cast<float>(it);
      char line[160];
      std::snprintf(line, sizeof line, "-3,%g,%g,1,0,0\n3,%g,%g,-1,0,0\n%g,%g,-3,0,0,1\n%g,%g,3,0,0,-1\n", y, t, y, t, t,
                    y, t, y);
      csv += line;
      count += 4;
    }
  clitest::write_text(dir() + "inside.csv", csv);
  auto r = run_overcast("sample " + quote(ovc) + " --points " + quote(dir() + "inside.csv") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(static_cast<int>(j.size()), count);
  double sum = 0.0;
  for (const auto& e : j) sum += 0.2126 * e[0].get<double>() + 0.7152 * e[1].get<double>() + 0.0722 * e[2].get<double>();
  const double share = sum / count / 3.14159265358979;
  std::printf("sample inside the 5 cm room: mean E / pi = %.4f over %d surface points\n", share, count);
  EXPECT_LE(share, 0.03);
}

// Issue 23's bar for dynamic objects beside thin walls: `sample --at point` (a dynamic object's
// lookup) at points 5, 10, 20 and 30 cm from every wall, the floor and the ceiling of the sealed
// 5 cm room, and at 0.5 and 1 m, 25 points per surface and distance (the truth is black), over
// 4 phases of the probe grid against the walls (which probes hug a wall depends on it; bake
// --bounds): with the bake's defaults (the box reading, occlusion record version 2) mean <= 0.01
// pi and worst <= 0.05 pi at every distance. The blend's figures (--occlusion-model blend, the
// default before) are printed beside them.
TEST_F(Quality, PointsBesideThinWallsAreDark) {
  const float distances[] = {0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 1.0f};
  constexpr int kDistances = 6;
  const glm::vec3 phases[] = {{0.1f, 0.1f, 0.1f}, {0.25f, 0.25f, 0.25f}, {0.5f, 0.5f, 0.5f}, {0.1f, 0.4f, 0.3f}};
  std::string csv[kDistances];
  int count = 0;
  for (int di = 0; di < kDistances; ++di) {
    count = 0;
    for (int face = 0; face < 6; ++face) {
      const int axis = face / 2, a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const float sign = face % 2 == 0 ? 1.0f : -1.0f;  // the inward normal
      const float wall = axis == 1 ? (sign > 0 ? 0.0f : 4.0f) : (sign > 0 ? -3.0f : 3.0f);
      const auto along = [](int a, int step) {  // 5 points over the face, 0.5 m in from its edges
        return a == 1 ? 0.5f + 0.75f * static_cast<float>(step) : -2.5f + 1.25f * static_cast<float>(step);
      };
      for (int i = 0; i < 5; ++i)
        for (int k = 0; k < 5; ++k) {
          glm::vec3 p(0.0f), n(0.0f);
          p[axis] = wall + sign * distances[di];
          p[a1] = along(a1, i);
          p[a2] = along(a2, k);
          n[axis] = sign;
          char line[160];
          std::snprintf(line, sizeof line, "%g,%g,%g,%g,%g,%g\n", p.x, p.y, p.z, n.x, n.y, n.z);
          csv[di] += line;
          ++count;
        }
    }
    clitest::write_text(dir() + "beside_" + std::to_string(di) + ".csv", csv[di]);
  }
  struct Leak {
    double mean = 0.0, worst = 0.0;
  };
  Leak box[kDistances], blend[kDistances];
  const auto sample = [&](const std::string& ovc, int di, Leak& f) {
    auto r = run_overcast("sample " + quote(ovc) + " --points " + quote(dir() + "beside_" + std::to_string(di) + ".csv") +
                          " --at point --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = r.json();
    ASSERT_TRUE(j.is_array());
    ASSERT_EQ(static_cast<int>(j.size()), count);
    for (const auto& e : j) {
      const double y = (0.2126 * e[0].get<double>() + 0.7152 * e[1].get<double>() + 0.0722 * e[2].get<double>()) /
                       3.14159265358979;
      f.mean += y / (count * static_cast<double>(std::size(phases)));
      f.worst = std::max(f.worst, y);
    }
  };
  for (std::size_t k = 0; k < std::size(phases); ++k) {
    // The room and 1 m around it (the interior is [-3, 3] x [0, 4] x [-3, 3], walls 5 cm), the
    // grid's lower corner moved by -phase.
    const glm::vec3 lo = glm::vec3(-4.05f, -1.05f, -4.05f) - phases[k], hi(4.05f, 5.05f, 4.05f);
    char bounds[160];
    std::snprintf(bounds, sizeof bounds, " --bounds %g,%g,%g,%g,%g,%g", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    const std::string name = "closed05_phase" + std::to_string(k);
    const auto with_box = bake(name, closed_room(0.05f), "uniform:1,1,1", bounds);
    const auto with_blend = bake(name + "_blend", closed_room(0.05f), "uniform:1,1,1",
                                 std::string(bounds) + " --occlusion-model blend");
    for (int di = 0; di < kDistances; ++di) {
      sample(with_box, di, box[di]);
      sample(with_blend, di, blend[di]);
    }
  }
  for (int di = 0; di < kDistances; ++di) {
    std::printf("points %.2f m from the 5 cm room's surfaces (%d x %zu phases): box mean %.4f worst %.4f; blend mean %.4f "
                "worst %.4f (of pi)\n",
                distances[di], count, std::size(phases), box[di].mean, box[di].worst, blend[di].mean, blend[di].worst);
    EXPECT_LE(box[di].mean, 0.01) << distances[di];
    EXPECT_LE(box[di].worst, 0.05) << distances[di];
  }
}

TEST_F(Quality, WindowRoom) {
  check_scene("window", window_room(0.0f), "inside", kInsideWindow, false, {0.25, 0.70},
              {0.25, 0.60});
}

TEST_F(Quality, WindowRoomSplitFaces) {
  check_scene("window_split", window_room(0.5f), "inside", kInsideWindow, false, {0.25, 0.25},
              {0.25, 0.60});
}

TEST_F(Quality, Portico) {
  baker::Scene s;
  add_ground(s, 8.0f, 1.0f);
  add_portico(s);
  check_scene("portico", s, "outside", {{7.0f, 2.0f, 5.0f}, {0, 1.2f, 0}, 60}, false, {0.10, 0.10},
              {0.10, 0.10});
}

TEST_F(Quality, OpenPlane) {
  baker::Scene s;
  add_ground(s, 8.0f, 1.0f);
  check_scene("plane", s, "above", {{0, 3, 5}, {0, 0, 0}, 60}, false, {0.03, 0.03}, {0.03, 0.03});
}

// The closed room lit only by a lamp (a KHR_lights_punctual point light under the roof): the sky
// outside cannot get in, so everything seen is the lamp's direct light and its bounces. The bake
// and the reference both take the file's light (light sources auto = both).
baker::Scene lamp_room(float cell) {
  baker::Scene s;
  add_ground(s, 8.0f, cell, -0.2f);
  add_room(s, 0.2f, false, cell);
  baker::PunctualLight lamp;
  lamp.type = baker::PunctualLight::Type::kPoint;
  lamp.name = "lamp";
  lamp.position = {0.3f, 2.6f, -0.2f};  // a pendant, 1.4 m under the ceiling
  lamp.intensity = 8.0f;  // candela: about 1.2 lux on the floor below
  lamp.color = {1.0f, 0.85f, 0.7f};
  s.lights.push_back(lamp);
  return s;
}

// Where the vertices carry the luminance (faces in 0.5 m quads, default features) the lamp's
// inverse-square falloff is reproduced: the target holds. Lit by the probes alone the room was
// about 30% too bright (0.29; lighting.md 12.4): a surface read the probes 0.6 spacings in front
// of it, nearer the lamp. It interpolates them 0.15 spacings off now (section 9): 0.148 for the
// one-quad-per-face room (which goes to the probes), 0.155 for the split one's probes alone.
// Those figures were against a reference of 4 bounces from a bake of 3: both dark by the light
// of the bounces they left out, which hid part of the probes' excess. Since bake and reference
// follow paths to 16 bounces (the first 3 for certain, then Russian roulette, lighting.md 12.2)
// the vertices are within 0.008 of the reference, and the probes' excess shows whole: 0.169 and
// 0.176, 18% too bright. Part of that was the masking: the ambient was the irradiance of the
// masked radiance's SH3 projection, not of the radiance (lighting.md 5); with masking choosing only
// the light, 0.132 and 0.138, 15% too bright: the target is met; 0.115 and 0.118 with the box
// reading and the dominant cone sampled across (lighting.md 14).
TEST_F(Quality, LampRoom) {
  check_scene("lamp", lamp_room(0.0f), "inside", kInside, false, {0.15, 0.15}, {0.15, 0.15});
}

TEST_F(Quality, LampRoomSplitFaces) {
  check_scene("lamp_split", lamp_room(0.5f), "inside", kInside, false, {0.15, 0.15}, {0.15, 0.15});
}

TEST_F(Quality, DemoCourtyard) {
  const std::string d = dir() + "demo/";
  if (!clitest::exists(d + "demo.ovc")) {
    auto r = run_overcast("demo --out " + quote(d) + " --no-render --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const Case c{"demo", "courtyard", {{-3.0f, 1.7f, 9.0f}, {4.0f, 1.2f, 0.0f}, 60}};
  check_modes(d + "demo.ovc", d + "demo_scene.gltf", c, false, {0.15, 0.15}, {0.15, 0.15});
}


// ---- where probes light static meshes (issue 23, item 2) -------------------------------------
// Classes where probe lighting was biased: a corridor lit only from its open end (dark), a storey
// open to the sky (bright), a covered arcade beside a courtyard and the gallery above it. Each
// building is one mesh; faces one quad each (`cell` 0: auto lights them by the probes) or in
// 0.5 m quads (the vertices carry the luminance with default features).

/// A corridor 2 m wide, 3 m high and 12 m long (interior x in [-1, 1], z in [-12, 0]) with 20 cm
/// walls, floor slab and roof, closed at z = -12 and open at z = 0, on open ground.
baker::Scene corridor(float cell) {
  baker::Scene s;
  add_ground(s, 14.0f, cell, -0.2f);
  MeshBuilder c(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float t = 0.2f;
  c.box({-1 - t, -t, -12 - t}, {1 + t, 0, 0}, cell);    // floor slab
  c.box({-1 - t, 3, -12 - t}, {1 + t, 3 + t, 0}, cell);  // roof
  c.box({-1 - t, 0, -12 - t}, {-1, 3, 0}, cell);         // -x wall
  c.box({1, 0, -12 - t}, {1 + t, 3, 0}, cell);           // +x wall
  c.box({-1, 0, -12 - t}, {1, 3, -12}, cell);            // closed end
  s.meshes.push_back(c.m);
  return s;
}
const Camera kCorridor{{0.0f, 1.6f, -0.5f}, {0.0f, 1.0f, -12.0f}, 60.0f};

/// A closed 8 x 3 x 8 m house whose flat roof is an upper storey open to the sky, with a 1 m
/// parapet around it (walls and roof 20 cm).
baker::Scene open_storey(float cell) {
  baker::Scene s;
  add_ground(s, 14.0f, cell, -0.2f);
  MeshBuilder h(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float t = 0.2f, X = 4.0f, Y = 3.0f;
  h.box({-X - t, -t, -X - t}, {X + t, Y, X + t}, cell);  // the house, solid: its top is the storey's floor
  h.box({-X - t, Y, -X - t}, {-X, Y + 1, X + t}, cell);  // parapet
  h.box({X, Y, -X - t}, {X + t, Y + 1, X + t}, cell);
  h.box({-X, Y, -X - t}, {X, Y + 1, -X}, cell);
  h.box({-X, Y, X}, {X, Y + 1, X + t}, cell);
  s.meshes.push_back(h.m);
  return s;
}
const Camera kOpenStorey{{-3.0f, 4.7f, 3.0f}, {1.5f, 3.0f, -1.5f}, 70.0f};

/// A courtyard 10 x 10 m closed on three sides by 6 m walls; along its fourth side (z = -5) a
/// covered arcade 3 m deep under a gallery: the arcade's ceiling at 3 m is the gallery's floor, its
/// outer edge on 5 pillars, the gallery roofed at 6 m and open to the courtyard above a 1 m rail.
baker::Scene arcade(float cell) {
  baker::Scene s;
  add_ground(s, 14.0f, cell, -0.2f);
  MeshBuilder a(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float t = 0.2f;
  a.box({-5 - t, -t, -8 - t}, {5 + t, 0, 5 + t}, cell);      // paving
  a.box({-5 - t, 0, -8 - t}, {-5, 6, 5 + t}, cell);          // -x wall
  a.box({5, 0, -8 - t}, {5 + t, 6, 5 + t}, cell);            // +x wall
  a.box({-5, 0, -8 - t}, {5, 6, -8}, cell);                  // back wall of the arcade
  a.box({-5, 3, -8}, {5, 3 + t, -5}, cell);                  // arcade ceiling / gallery floor
  a.box({-5, 6, -8}, {5, 6 + t, -5}, cell);                  // gallery roof
  a.box({-5, 3 + t, -5.2f}, {5, 4 + t, -5}, cell);           // gallery rail
  for (int i = 0; i < 5; ++i) {
    const float x = -4.2f + 2.0f * static_cast<float>(i);
    a.box({x, 0, -5.3f}, {x + 0.4f, 3, -4.9f}, cell);        // pillars
  }
  s.meshes.push_back(a.m);
  return s;
}
const Camera kArcade{{-4.0f, 1.6f, -7.0f}, {4.0f, 1.0f, -5.5f}, 70.0f};
const Camera kGallery{{-4.0f, 4.8f, -7.5f}, {4.0f, 3.6f, -5.5f}, 70.0f};

// When these rows were added (aec4fd8), probes alone, the corridor read 23% too dark (0.230), the
// storey 7% too bright (0.065), the arcade and the gallery 0.178 and 0.154. With the static lookup
// interpolated 0.15 spacings off the surface instead of 0.6 (spec/lighting.md 9): 0.105, 0.052,
// 0.137 and 0.083. The corridor's 9% too dark was the bake's 3 bounces: with paths to 16 (the
// first 3 for certain, then Russian roulette, lighting.md 12.2) in the bake and the reference,
// 0.077 (0.035 in 0.5 m quads, default features), and the arcade 0.134, the gallery 0.085. With
// masking choosing only the light (lighting.md 5): corridor 0.059, storey 0.029, arcade 0.124,
// gallery 0.071; the arcade's remaining error was the dominant light's cone, which its pillars
// hid as a whole (0.097 without the cone). With the box reading the bake's default
// (records/occlusion.md) and the cone sampled across (lighting.md 14): corridor 0.050, arcade
// 0.085, its 0.5 m quads' probes 0.074, the gallery 0.082 (the rail's shadow reads lighter).
TEST_F(Quality, CorridorLitFromItsOpenEnd) {
  check_scene("corridor", corridor(0.0f), "down", kCorridor, false, {0.10, 0.10}, {0.10, 0.10});
  check_scene("corridor_split", corridor(0.5f), "down", kCorridor, false, {0.10, 0.10}, {0.10, 0.10});
}

TEST_F(Quality, StoreyOpenToTheSky) {
  check_scene("storey", open_storey(0.0f), "floor", kOpenStorey, false, {0.10, 0.10}, {0.10, 0.10});
  check_scene("storey_split", open_storey(0.5f), "floor", kOpenStorey, false, {0.10, 0.10}, {0.10, 0.10});
}

TEST_F(Quality, ArcadeAndGallery) {
  const baker::Scene whole = arcade(0.0f), split = arcade(0.5f);
  check_scene("arcade", whole, "arcade", kArcade, false, {0.10, 0.10}, {0.10, 0.10});
  check_scene("arcade_split", split, "arcade", kArcade, false, {0.10, 0.10}, {0.10, 0.10});
  check_modes(Quality::bake("arcade", whole, "uniform:1,1,1"), Quality::dir() + "arcade.gltf",
              Case{"arcade", "gallery", kGallery}, false, {0.10, 0.10}, {0.10, 0.10});
  check_modes(Quality::bake("arcade_split", split, "uniform:1,1,1"), Quality::dir() + "arcade_split.gltf",
              Case{"arcade_split", "gallery", kGallery}, false, {0.10, 0.10}, {0.10, 0.10});
}

// ---- emissive surfaces (issue 23; render::Mesh::emission) ------------------------------------
// A black panel (albedo 0) emitting L = (0.8, 0.6, 0.4) from its front face, on open ground under
// the sky: seen from the front, every pixel inside it is L exactly in the path tracer (a camera
// ray that meets an emitter's front face returns its emission, and albedo 0 reflects nothing) and
// must be L in both backends (the CPU one alone in a build without Vulkan); seen from behind it
// is black in all.
TEST_F(Quality, EmissivePanelShowsItsEmissionFromTheFront) {
  baker::Scene s;
  add_ground(s, 8.0f, 0.0f);
  MeshBuilder panel(static_cast<std::uint32_t>(s.meshes.size()), glm::vec3(0.0f));
  panel.quad({-1.0f, 0.5f, 0.0f}, {1.0f, 0.5f, 0.0f}, {1.0f, 2.0f, 0.0f}, {-1.0f, 2.0f, 0.0f}, 0.0f);  // faces +z
  panel.m.emissive_factor = {0.8f, 0.6f, 0.4f};
  s.meshes.push_back(panel.m);
  const std::string ovc = bake("emissive_panel", s, "uniform:1,1,1");
  const std::string gltf = dir() + "emissive_panel.gltf";
  const glm::vec3 want = panel.m.emissive_factor;
  for (const bool front : {true, false}) {
    const Camera cam{{0.0f, 1.25f, front ? 3.0f : -3.0f}, {0.0f, 1.25f, 0.0f}, 30.0f};
#if OVERCAST_HAVE_VULKAN
    const char* const backends[] = {"cpu", "vulkan", "pathtrace"};
#else
    const char* const backends[] = {"cpu", "pathtrace"};
#endif
    for (const std::string backend : backends) {
      const std::string out = dir() + "emissive_" + (front ? "front_" : "back_") + backend + ".exr";
      auto r = run_overcast("render " + quote(ovc) + " --scene " + quote(gltf) + " -o " + quote(out) + " --backend " +
                            backend + " --size 32x24 --camera " + cam.arg() + (backend == "pathtrace" ? " --paths 16" : ""));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const auto img = render::read_exr(out);
      ASSERT_TRUE(img.ok()) << out;
      // The central 8 x 6 pixels: inside the panel (it fills about 11 x 8 of them).
      for (std::uint32_t y = 9; y < 15; ++y) {
        for (std::uint32_t x = 12; x < 20; ++x) {
          const float* px = &img->rgba[4 * (static_cast<std::size_t>(y) * img->width + x)];
          const glm::vec3 got(px[0], px[1], px[2]);
          const glm::vec3 expect = front ? want : glm::vec3(0.0f);
          EXPECT_NEAR(glm::length(got - expect), 0.0f, 1e-4f) << backend << (front ? " front" : " back") << " pixel " << x
                                                                << "," << y << ": " << got.x << " " << got.y << " " << got.z;
        }
      }
    }
  }
}

// The sealed room with 20 cm walls, faces one quad each, lit only by a 2 x 2 m panel emitting
// radiance 1 under the middle of its ceiling (facing down; the sky outside cannot get in): issue
// 23's closed box lit by an emissive panel. Auto lights the large quads by the probes. Met since
// masking chooses only the light (lighting.md 5): 0.098, 9% too bright (0.095 with the box
// reading and the cone sampled across, lighting.md 14); before, 0.123 and 12% too
// bright (0.26 and 24% before the dominant light's cone took its
// lobe's width, spec/lighting.md 14, and the static lookup interpolated 0.15 spacings off the
// surface instead of 0.6, section 9; 0.117, then 0.109 once the panel was sampled as a light,
// 12.2, against a reference of 4 bounces from a bake of 3, 0.123 with both to 16; the issue's
// Blender Cornell box: 0.21, 13%).
TEST_F(Quality, ClosedRoomLitByAnEmissivePanel) {
  baker::Scene s = closed_room(0.2f);
  MeshBuilder panel(static_cast<std::uint32_t>(s.meshes.size()), glm::vec3(0.5f));
  panel.quad({-1.0f, 3.99f, -1.0f}, {1.0f, 3.99f, -1.0f}, {1.0f, 3.99f, 1.0f}, {-1.0f, 3.99f, 1.0f}, 0.0f);  // faces -y
  panel.m.emissive_factor = glm::vec3(1.0f);
  s.meshes.push_back(panel.m);
  check_scene("panel_room", s, "inside", kInside, false, {0.10, 0.10}, {0.10, 0.10});
}

// ---- dynamic objects (issue 22; spec/lighting.md 13) -----------------------------------------
// A 0.6 m crate marked extras.overcast.dynamic: the bake leaves it out, the renderer lights it
// through its atlas block (8 corners x the 10 nearest probes). Against the path-traced frame with
// the crate in place, over the crate's own pixels (those that change when only its albedo does).

/// `scene` + the crate at [lo, lo + 0.6] of albedo `albedo`, saved with the crate's node marked.
// Paths per pixel of the crates' references: the room's dim crate needs them (its figure reads
// 0.178 at 128 paths, 0.140 at 256 and 0.172 at 1024: below 1024 the reference's noise decides).
constexpr int kCratePaths = 1024;

std::string save_with_crate(const std::string& name, baker::Scene scene, glm::vec3 lo, float albedo) {
  MeshBuilder crate(static_cast<std::uint32_t>(scene.meshes.size()), glm::vec3(albedo));
  crate.box(lo, lo + glm::vec3(0.6f), 0.0f);
  scene.meshes.push_back(crate.m);
  std::string path = Quality::dir() + name + ".gltf";
  EXPECT_TRUE(static_cast<bool>(baker::save_gltf(scene, path)));
  nlohmann::json doc = nlohmann::json::parse(clitest::read_text(path));
  doc["nodes"][doc["nodes"].size() - 1]["extras"] = {{"overcast", {{"dynamic", true}}}};
  clitest::write_text(path, doc.dump());
  return path;
}

tools::ImageView view_of(const render::Image& i) { return {i.width, i.height, i.rgba}; }

render::Image read(const std::string& path) {
  auto img = render::read_exr(path);
  EXPECT_TRUE(img.ok()) << path;
  return img ? *img : render::Image{};
}

void check_crate(const std::string& name, const baker::Scene& scene, glm::vec3 lo, const Camera& camera, double target,
                 double guard) {
  const std::string gltf = save_with_crate(name, scene, lo, 0.5f);
  const std::string other = save_with_crate(name + "_dark", scene, lo, 0.25f);
  const std::string ovc = Quality::dir() + name + ".ovc";
  auto b = run_overcast("bake " + quote(gltf) + " -o " + quote(ovc) + " --sky uniform:1,1,1 --spacing 1");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto render_view = [&](const std::string& scene_file, const std::string& out, const std::string& extra) {
    auto r = run_overcast("render " + quote(ovc) + " --scene " + quote(scene_file) + " -o " + quote(out) + " --size " +
                          kSize + " --camera " + camera.arg() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read(out);
  };
  const render::Image ours = render_view(gltf, Quality::dir() + name + "_ours.exr", " --backend cpu");
  // The darker crate is another file than the one baked (--any-scene), but the same level.
  const render::Image dark = render_view(other, Quality::dir() + name + "_dark.exr", " --backend cpu --any-scene");
  const render::Image ref = render_view(gltf, Quality::dir() + name + "_ref.exr",
                                        " --backend pathtrace --paths " + std::to_string(kCratePaths));
  ASSERT_EQ(ours.rgba.size(), ref.rgba.size());
  ASSERT_EQ(ours.rgba.size(), dark.rgba.size());
  // Only the crate's pixels: everything else is hidden (alpha 0) in both.
  render::Image o = ours, r = ref;
  std::size_t pixels = 0;
  for (std::size_t p = 0; p < o.rgba.size() / 4; ++p) {
    const bool crate = std::abs(tools::luminance709(&ours.rgba[4 * p]) - tools::luminance709(&dark.rgba[4 * p])) > 1e-6;
    if (!crate) o.rgba[4 * p + 3] = r.rgba[4 * p + 3] = 0.0f;
    pixels += crate;
  }
  ASSERT_GT(pixels, 200u) << "the crate must fill part of the view";
  tools::CompareOptions co;
  co.lit = kLitGround;
  tools::CompareResult res;
  std::string error;
  ASSERT_TRUE(tools::compare_images(view_of(o), view_of(r), co, res, error)) << error;
  Figures f;
  f.mean_ours = res.mean_ours;
  f.mean_ref = res.mean_reference;
  f.block_rel = res.block_relative;
  f.leak_ratio = res.leak_ratio;
  std::printf("%s: crate pixels %zu, mean ours %.4f, reference %.4f, block error %.3f\n", name.c_str(), pixels,
              res.mean_ours, res.mean_reference, res.block_relative);
  check(Case{name, "crate", camera}, "dynamic", f, false, target, guard);
}

TEST_F(Quality, DynamicCrateInTheOpen) {
  baker::Scene s;
  add_ground(s, 8.0f, 1.0f);
  check_crate("crate_open", s, {-0.3f, 0.0f, -0.3f}, {{1.6f, 1.3f, 1.9f}, {0.0f, 0.3f, 0.0f}, 40}, 0.15, 0.15);
}

TEST_F(Quality, DynamicCrateInTheWindowRoom) {
  // The face turned away from the window takes its light from the floor in front of it, which
  // in the reference lies in the crate's own shadow; the probes were baked without the crate (it
  // is dynamic), so their field holds that floor lit. The atlas corners take the crate's shadow
  // on its surroundings out (object_shadow, runtime::shadow_surroundings): 0.250 -> 0.151, that
  // face from 1.2-1.6x the reference to 0.94-1.00x at every height. The narrow side face was
  // then 0.48x in its lower half: the screen-space cone toward its dominant light (SH3's, lower
  // than the window, the average of the window and the lit floor) met the wall under the window.
  // The dominant cone now takes the width of the light lobe it stands for (spec/lighting.md 14):
  // 0.125 (0.126 since the static lookup interpolates nearer the surface, section 9). Without the
  // cone the figure is 0.060. Against a reference of 16 bounces instead of 4 (lighting.md 12.2),
  // 3% brighter, 0.151: the crate read 7% dark. 0.129 with the bounce cache (lighting.md 12.5), 0.096
  // since masking chooses only the light (section 5); 0.147 with the box reading, the bake's default
  // (records/occlusion.md), and 0.106 with the dominant cone sampled across (section 14).
  check_crate("crate_room", window_room(0.0f), {1.6f, 0.0f, -0.3f}, {{-1.5f, 1.5f, 1.0f}, {1.9f, 0.3f, 0.0f}, 40}, 0.15,
              0.15);
}

}  // namespace
}  // namespace overcast::test
