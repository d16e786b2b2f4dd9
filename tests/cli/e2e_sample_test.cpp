// `overcast sample` end to end: the built binary on containers written here. Uniform sky gives
// pi L on an open up-facing point; --json; --no-occlusion changes the answer where occlusion
// matters; bad points lines are named (exit 2); bad containers exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "sections.hpp"

namespace fs = std::filesystem;
namespace oc = overcast::codec;
namespace fmt = overcast::format;

namespace {

// Reads "x,y,z" at the start of s, as sscanf("%f,%f,%f") would: how many of the three it read.
int parse_xyz(const std::string& s, glm::vec3& v) {
  const char* p = s.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    const float x = std::strtof(p, &end);
    if (end == p) return k;
    v[k] = x;
    p = end;
    if (k < 2) {
      if (*p != ',') return k + 1;
      ++p;
    }
  }
  return 3;
}
constexpr float kPi = 3.14159265358979f;

using overcast::clitest::run_overcast;
using CliRun = overcast::clitest::RunResult;

oc::Sh3Rgb sky(glm::vec3 L) {
  oc::Sh3Rgb f{};
  f.c[0] = L * std::sqrt(4.0f * kPi);
  return f;
}

// Probes at the given positions, one streaming cell, optional occlusion records.
void write_file(const fs::path& path, const std::vector<glm::vec3>& pos, const std::vector<oc::Sh3Rgb>& sh,
                const std::vector<oc::OcclusionRecord>& occ, float max_dist) {
  fmt::BakeData d;
  d.layout.kind = 1;
  d.layout.probe_count = static_cast<std::uint32_t>(pos.size());
  d.layout.occlusion_max_distance = max_dist;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    d.probes.push_back({{pos[i].x, pos[i].y, pos[i].z}, fmt::kProbeValid});
    d.probe_sh.push_back(oc::encode_probe_sh(sh[i]));
  }
  d.occlusion = occ;
  fmt::StreamingCell cell;  // one cell holding every probe
  cell.probe_count = d.layout.probe_count;
  for (int a = 0; a < 3; ++a) {
    cell.bounds_min[a] = 1e30f;
    cell.bounds_max[a] = -1e30f;
    for (const auto& p : pos) {
      cell.bounds_min[a] = std::min(cell.bounds_min[a], p[a]);
      cell.bounds_max[a] = std::max(cell.bounds_max[a], p[a]);
    }
  }
  for (const auto& p : pos) {
    for (int a = 0; a < 3; ++a) {
      if (std::floor(p[a] / d.streaming.cell_size) != 0) cell.coord[a] = int(std::floor(p[a] / d.streaming.cell_size));
    }
  }
  d.cells.push_back(cell);
  d.streaming.cell_count = 1;
  auto r = fmt::write_bake_file(path.string(), d);
  ASSERT_TRUE(r.ok()) << fmt::to_string(r.error());
}

class SampleCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("overcast_sample_cli_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};
}  // namespace

TEST_F(SampleCli, UniformSkyGivesPiLAndJsonMatchesText) {
  const glm::vec3 L(0.5f, 1.0f, 2.0f);
  std::vector<glm::vec3> pos;
  for (int x = 0; x < 4; ++x)
    for (int z = 0; z < 4; ++z) pos.push_back({float(x), 1.0f, float(z)});
  write_file(dir / "sky.ovc", pos, std::vector<oc::Sh3Rgb>(pos.size(), sky(L)), {}, 0.0f);
  std::ofstream(dir / "pts.csv") << "# x,y,z,nx,ny,nz\n1.5,1,1.5,0,1,0\n\n0.2, 1.1, 2.9, 0, 2, 0\n3,1,0,0,0,1\n";
  CliRun r = run_overcast("sample " + (dir / "sky.ovc").string() + " --points " + (dir / "pts.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<glm::vec3> text;
  while (std::getline(lines, line)) {
    glm::vec3 v(0.0f);
    ASSERT_EQ(parse_xyz(line, v), 3) << line;
    text.push_back(v);
  }
  ASSERT_EQ(text.size(), 3u);
  for (const auto& v : text)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[c], kPi * L[c], 0.01f * kPi * L[c]);
  CliRun j = run_overcast("sample " + (dir / "sky.ovc").string() + " --points " + (dir / "pts.csv").string() + " --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto arr = nlohmann::json::parse(j.out);
  ASSERT_TRUE(arr.is_array());
  ASSERT_EQ(arr.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(arr[i][c].get<float>(), text[i][c], 1e-5f * (1 + text[i][c]));
}

// A point far from the level still gets the nearest probes' light, but with a warning naming it;
// points inside (or within a spacing of) the level's cells get none.
TEST_F(SampleCli, PointsFarOutsideTheLevelAreWarnedAbout) {
  const glm::vec3 L(1.0f);
  std::vector<glm::vec3> pos;
  for (int x = 0; x < 4; ++x)
    for (int z = 0; z < 4; ++z) pos.push_back({float(x), 1.0f, float(z)});
  write_file(dir / "sky.ovc", pos, std::vector<oc::Sh3Rgb>(pos.size(), sky(L)), {}, 0.0f);
  std::ofstream(dir / "in.csv") << "1.5,1,1.5,0,1,0\n3.5,1,1,0,1,0\n";
  std::ofstream(dir / "far.csv") << "1.5,1,1.5,0,1,0\n10000,1,0,0,1,0\n2,1,-50,0,1,0\n";
  CliRun in = run_overcast("sample " + (dir / "sky.ovc").string() + " --points " + (dir / "in.csv").string());
  ASSERT_EQ(in.exit_code, 0) << in.err;
  EXPECT_EQ(in.err.find("warning"), std::string::npos) << in.err;
  CliRun far = run_overcast("sample " + (dir / "sky.ovc").string() + " --points " + (dir / "far.csv").string() + " --json");
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_NE(far.err.find("warning: 2 of 3 points lie more than"), std::string::npos) << far.err;
  EXPECT_NE(far.err.find("farthest: point 2, 999"), std::string::npos) << far.err;
  EXPECT_EQ(nlohmann::json::parse(far.out).size(), 3u);  // the values are still given, in the same shape
}

TEST_F(SampleCli, NoOcclusionLeaksThroughAWall) {
  // Probe A (bright) has a wall 0.3 m to its +x; probe B (dark) is open. The point lies behind
  // A's wall: occlusion removes A, --no-occlusion lets its light through.
  std::vector<glm::vec3> dirs;
  std::vector<float> distA, distB;
  for (std::uint32_t i = 0; i < 256; ++i) {
    const float z = 1.0f - (2.0f * i + 1.0f) / 256.0f, r = std::sqrt(1.0f - z * z);
    const float phi = 2.0f * kPi * std::fmod(i * 0.6180339887f, 1.0f);
    const glm::vec3 d(r * std::cos(phi), r * std::sin(phi), z);
    dirs.push_back(d);
    distA.push_back(d.x > 1e-3f ? std::min(0.3f / d.x, 8.0f) : 8.0f);
    distB.push_back(8.0f);
  }
  std::vector<oc::OcclusionRecord> occ = {oc::encode_occlusion(oc::fit_occlusion(dirs, distA, 8.0f), 8.0f),
                                          oc::encode_occlusion(oc::fit_occlusion(dirs, distB, 8.0f), 8.0f)};
  write_file(dir / "wall.ovc", {{0, 1, 0}, {2.5f, 1, 0}}, {sky(glm::vec3(1.0f)), sky(glm::vec3(0.0f))}, occ, 8.0f);
  std::ofstream(dir / "p.csv") << "1.2,1,0,0,1,0\n";
  CliRun with = run_overcast("sample " + (dir / "wall.ovc").string() + " --points " + (dir / "p.csv").string());
  CliRun without = run_overcast("sample " + (dir / "wall.ovc").string() + " --points " + (dir / "p.csv").string() +
                        " --no-occlusion");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  ASSERT_EQ(without.exit_code, 0) << without.err;
  glm::vec3 va(-1.0f), vb(-1.0f);
  ASSERT_EQ(parse_xyz(with.out, va), 3);
  ASSERT_EQ(parse_xyz(without.out, vb), 3);
  const float a = va.x, b = vb.x;
  EXPECT_LT(a, 0.05f * kPi);
  EXPECT_GT(b, 0.3f * kPi);
}

TEST_F(SampleCli, BadPointsLineIsNamedAndBadContainerExits2) {
  write_file(dir / "ok.ovc", {{0, 0, 0}}, {sky(glm::vec3(1.0f))}, {}, 0.0f);
  std::ofstream(dir / "bad.csv") << "0,0,0,0,1,0\n1,2,3,0,1,0\n1,2,x,0,1,0\n";
  CliRun r = run_overcast("sample " + (dir / "ok.ovc").string() + " --points " + (dir / "bad.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
  std::ofstream(dir / "short.csv") << "1,2,3,0,1\n";
  r = run_overcast("sample " + (dir / "ok.ovc").string() + " --points " + (dir / "short.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("short.csv:1"), std::string::npos) << r.err;
  std::ofstream(dir / "zero.csv") << "1,2,3,0,0,0\n";
  r = run_overcast("sample " + (dir / "ok.ovc").string() + " --points " + (dir / "zero.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("zero.csv:1"), std::string::npos) << r.err;
  std::ofstream(dir / "junk.ovc") << std::string(5000, 'j');
  r = run_overcast("sample " + (dir / "junk.ovc").string() + " --points " + (dir / "zero.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  std::ofstream(dir / "good.csv") << "1,2,3,0,1,0\n";
  r = run_overcast("sample " + (dir / "junk.ovc").string() + " --points " + (dir / "good.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("junk.ovc"), std::string::npos) << r.err;
  r = run_overcast("sample " + (dir / "missing.ovc").string() + " --points " + (dir / "good.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
}

namespace {
// A valid 2x2x1 grid bake (one cell, one mesh of 4 vertices) with one field broken by `edit`
// before writing; the hashes and checksums are the writer's, so validate rejects the file only
// for that field.
template <class Edit>
void write_broken(const fs::path& path, Edit edit) {
  fmt::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kGrid);
  d.layout.dims[0] = d.layout.dims[1] = 2;
  d.layout.dims[2] = 1;
  fmt::StreamingCell cell;
  for (int i = 0; i < 4; ++i) {
    const int row = i / 2;  // integer division: the probe's grid row
    d.probes.push_back({{float(i % 2), float(row), 0.0f}, fmt::kProbeValid});
    d.probe_sh.push_back(oc::encode_probe_sh(sky(glm::vec3(1.0f))));
  }
  cell.probe_count = 4;
  cell.bounds_max[0] = cell.bounds_max[1] = 1.0f;
  fmt::MeshEntry m;
  m.vertex_count = 4;
  d.meshes.push_back(m);
  d.vertices.assign(4, oc::VertexLuminanceRecord{0x3c003c00u});
  cell.mesh_count = 1;
  cell.vertex_count = 4;
  d.cells.push_back(cell);
  d.streaming.cell_size = 4.0f;
  auto sections = fmt::bake_sections(d);
  ASSERT_TRUE(sections.ok()) << fmt::to_string(sections.error());
  edit(*sections);
  auto bytes = fmt::write_container(*sections);
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(fmt::write_file_atomic(path.string(), *bytes).ok());
}

using overcast::test::section_of;

template <class T>
void patch(fmt::SectionInput& s, std::size_t at, T v) {
  std::memcpy(s.data.data() + at, &v, sizeof v);
}
}  // namespace

TEST_F(SampleCli, ContainersValidateRejectsExitTwoNotZero) {
  using T = fmt::SectionType;
  using Sections = std::vector<fmt::SectionInput>;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    std::string file, message;
    std::function<void(Sections&)> edit;
  };
  const std::vector<Case> cases = {
      {"ok.ovc", "", [](Sections&) {}},
      {"nan_spacing.ovc", "spacing", [&](Sections& s) { patch(section_of(s, T::kProbeLayout), 20, nan); }},
      {"zero_spacing.ovc", "spacing", [&](Sections& s) { patch(section_of(s, T::kProbeLayout), 28, 0.0f); }},
      {"zero_cell.ovc", "cell_size", [&](Sections& s) { patch(section_of(s, T::kStreamingIndex), 0, 0.0f); }},
      {"nan_cell.ovc", "cell_size", [&](Sections& s) { patch(section_of(s, T::kStreamingIndex), 0, nan); }},
      {"mesh.ovc", "the mesh table has 100000 vertices",
       [&](Sections& s) { patch(section_of(s, T::kMeshTable), 12, std::uint32_t{100000}); }},
      // 4 x 2^62 = 2^64: the wrapped count times the record size is the payload size.
      {"wrapped.ovc", "record_count",
       [&](Sections& s) { section_of(s, T::kVertexLuminance).record_count += std::uint64_t{1} << 62; }},
  };
  std::ofstream(dir / "p.csv") << "0.5,0.5,0,0,0,1\n";
  for (const auto& c : cases) {
    write_broken(dir / c.file, c.edit);
    const bool valid = fmt::validate_file((dir / c.file).string()).valid;
    CliRun r = run_overcast("sample " + (dir / c.file).string() + " --points " + (dir / "p.csv").string());
    if (c.message.empty()) {
      ASSERT_TRUE(valid);
      ASSERT_EQ(r.exit_code, 0) << r.err;  // the fixture itself samples
      continue;
    }
    EXPECT_FALSE(valid) << c.file << ": the fixture must be one validate rejects";
    EXPECT_EQ(r.exit_code, 2) << c.file << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << c.file << ": " << r.out;
  }
}
