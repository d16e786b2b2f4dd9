// `overcast audit` end to end: exit codes 0/2/3/1, JSON fields against byte counts computed from
// the record sizes, the worst case and the camera path against closed forms, bad inputs.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "e2e_support.hpp"
#include <overcast/runtime/world.hpp>
#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/probe_index.hpp>

namespace overcast::clitest {
namespace {

// 5 cells 10 m apart, 8 probes with occlusion and 2 meshes of 50 vertices each.
constexpr std::uint32_t kCells = 5, kProbes = 8, kMeshes = 2, kVerts = 50;
constexpr float kPitch = 10.0f;
// The runtime's own costs (runtime::World::residency): a kd-tree node per probe of a resident
// cell, the default atlas (256 objects) for the world's life.
const std::uint64_t kIndexPerProbe = runtime::ProbeIndex::bytes_for(1);
const std::uint64_t kAtlas = runtime::VolumeAtlas::bytes_for(256);
RowBytes row() { return row_bytes(kCells, kProbes, kMeshes, kVerts, true, kIndexPerProbe, kAtlas); }

std::string write_row(const std::string& dir) {
  std::string path = dir + "row.ovc";
  auto w = format::write_bake_file(path, row_of_cells(kCells, kPitch, kProbes, kMeshes, kVerts, true));
  EXPECT_TRUE(w.ok()) << w.error().message;
  return path;
}

TEST(CliAuditE2E, FitsWithJsonFields) {
  const auto dir = scratch_dir("audit_fits");
  const auto ovc = write_row(dir);
  const auto b = row();
  auto r = run_overcast("audit " + quote(ovc) + " --budget 48MiB --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["fits"], true);
  EXPECT_EQ(j["budget_bytes"], 48u << 20);
  EXPECT_EQ(j["total_bytes"], b.total);
  EXPECT_EQ(j["peak_resident_bytes"], b.total);  // no radius: all resident
  EXPECT_EQ(j["categories"]["probes"]["bytes"], 64u + std::uint64_t{kCells} * kProbes * (40u + kIndexPerProbe));
  EXPECT_EQ(j["categories"]["occlusion"]["bytes"], kCells * kProbes * 8u);
  EXPECT_EQ(j["categories"]["vertex_lighting"]["bytes"], kCells * kMeshes * (32u + kVerts * 4u));
  EXPECT_EQ(j["categories"]["atlas"]["bytes"], kAtlas);
  EXPECT_EQ(j["file_bytes"], file_size(ovc));
  ASSERT_EQ(j["cells"].size(), kCells);
  EXPECT_EQ(j["cells"][3]["bytes"]["total"], b.per_cell);
  EXPECT_EQ(j["cells"][3]["vertices"], kMeshes * kVerts);

  auto human = run_overcast("audit " + quote(ovc) + " --budget ps4");
  EXPECT_EQ(human.exit_code, 0) << human.err;
  EXPECT_NE(human.out.find("fits the budget"), std::string::npos);
  EXPECT_NE(human.out.find("vertex lighting"), std::string::npos);
  // No --budget is the ps4 preset, as for report.
  auto preset = run_overcast("audit " + quote(ovc));
  EXPECT_EQ(preset.exit_code, 0) << preset.err;
  EXPECT_EQ(preset.out, human.out);
  // "1M" is binary, as --max-memory reads it: the same figures as 1MiB.
  auto m = run_overcast("audit " + quote(ovc) + " --budget 1M --json");
  auto mib = run_overcast("audit " + quote(ovc) + " --budget 1MiB --json");
  ASSERT_EQ(m.exit_code, mib.exit_code) << m.err;
  nlohmann::json jm = m.json(), jmib = mib.json();
  EXPECT_EQ(jm["budget_bytes"], 1048576);
  jm.erase("budget_source");  // "--budget 1M" and "--budget 1MiB"
  jmib.erase("budget_source");
  EXPECT_EQ(jm, jmib);
}

TEST(CliAuditE2E, OverBudgetNamesEachOverage) {
  const auto dir = scratch_dir("audit_over");
  const auto ovc = write_row(dir);
  const auto b = row();
  write_text(dir + "budget.json", R"({"probes": 100, "occlusion": "1KiB", "vertex_lighting": 10, "total": "1MiB"})");
  auto r = run_overcast("audit " + quote(ovc) + " --budget " + quote(dir + "budget.json") + " --json --svg " +
                        quote(dir + "chart.svg"));
  ASSERT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("over budget: probes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("over budget: vertex lighting"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("over budget: occlusion"), std::string::npos) << r.err;  // 320 B <= 1 KiB
  EXPECT_EQ(r.err.find("over budget: total"), std::string::npos) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["fits"], false);
  EXPECT_EQ(j["overages"].size(), 2u);
  EXPECT_EQ(j["categories"]["probes"]["fits"], false);
  EXPECT_EQ(j["categories"]["occlusion"]["fits"], true);
  EXPECT_EQ(j["total_bytes"], b.total);
  const std::string svg = read_text(dir + "chart.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("data-category=\"probes\" data-bytes=\"" + std::to_string(64 + std::uint64_t{kCells} * kProbes * (40 + kIndexPerProbe)) + "\""),
            std::string::npos);

  // Total-only byte budget one byte short.
  auto tight = run_overcast("audit " + quote(ovc) + " --budget " + std::to_string(b.total - 1));
  EXPECT_EQ(tight.exit_code, 3);
  EXPECT_NE(tight.err.find("over budget: total"), std::string::npos);
  EXPECT_EQ(run_overcast("audit " + quote(ovc) + " --budget " + std::to_string(b.total)).exit_code, 0);
}

// Closed form: with radius r, a camera between cells i and i+1 holds both iff the 9 m gap
// between their boxes is <= 2r; three need the 19 m from cell 0 to cell 2 <= 2r. Radii stay
// 0.5 m away from the thresholds, more than the sampling slack (step 1/8 m).
TEST(CliAuditE2E, WorstCaseOverCameraPositions) {
  const auto dir = scratch_dir("audit_radius");
  const auto ovc = write_row(dir);
  const auto b = row();
  struct Case { float radius; std::uint64_t cells; };
  for (const Case c : {Case{0.5f, 1}, Case{4.0f, 1}, Case{5.0f, 2}, Case{9.0f, 2}, Case{10.0f, 3}}) {
    auto r = run_overcast("audit " + quote(ovc) + " --budget ps4 --json --radius " + std::to_string(c.radius));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = r.json();
    EXPECT_EQ(j["peak_resident_bytes"], b.fixed + c.cells * b.per_cell) << "radius " << c.radius;
    EXPECT_EQ(j["streaming"]["sampled_peak_bytes"], b.fixed + c.cells * b.per_cell) << "radius " << c.radius;
  }
}

TEST(CliAuditE2E, CameraPathThroughTheStreamingPool) {
  const auto dir = scratch_dir("audit_path");
  const auto ovc = write_row(dir);
  const auto b = row();
  // Frames: inside cell 0; midway between cells 1 and 2 (4.5 m from each box); far away.
  write_text(dir + "path.csv", "x,y,z\n0.5,0.5,0.5\n15.5,0.5,0.5\n500,0,0\n");
  auto r = run_overcast("audit " + quote(ovc) + " --budget ps4 --json --radius 5 --camera-path " + quote(dir + "path.csv") +
                        " --svg " + quote(dir + "path.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  const auto& frames = j["streaming"]["resident_bytes_per_frame"];
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0], b.fixed + b.per_cell);
  EXPECT_EQ(frames[1], b.fixed + 2 * b.per_cell);
  EXPECT_EQ(frames[2], b.fixed);
  EXPECT_EQ(j["peak_resident_bytes"], b.fixed + 2 * b.per_cell);
  EXPECT_EQ(j["streaming"]["peak_frame"], 1);
  EXPECT_EQ(j["streaming"]["dropped_cell_frames_at_budget"], 0);
  EXPECT_NE(read_text(dir + "path.svg").find("<polyline"), std::string::npos);
  // The far frame streams nothing: said on stderr and in "warnings" (frames 1 and 2 are within 5 m).
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("1 of 3 camera positions (the first: number 3)"), std::string::npos) << j;
  EXPECT_NE(r.err.find("warning: 1 of 3 camera positions"), std::string::npos) << r.err;

  // A total budget that holds one cell but not two: over budget, and the capped pool drops one.
  auto capped = run_overcast("audit " + quote(ovc) + " --json --radius 5 --camera-path " + quote(dir + "path.csv") +
                             " --budget " + std::to_string(b.fixed + b.per_cell + 10));
  ASSERT_EQ(capped.exit_code, 3) << capped.err;
  EXPECT_EQ(capped.json()["streaming"]["dropped_cell_frames_at_budget"], 1);
}

// One accounting (issue 12): for camera paths, the audit's per-frame and peak resident bytes are
// the bytes the runtime's own World streaming pool holds on the same path, to the byte, for a
// file used in place and for one whose records are zstd-compressed (decoded at open, fixed).
TEST(CliAuditE2E, CameraPathPeakEqualsTheRuntimePoolsOwn) {
  const auto dir = scratch_dir("audit_equals_runtime");
  const auto data = row_of_cells(kCells, kPitch, kProbes, kMeshes, kVerts, true);
  for (const bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "zstd records" : "in place");
    const std::string ovc = dir + (compress ? "z.ovc" : "p.ovc");
    format::BakeWriteOptions wo;
    wo.compress_records = compress;
    ASSERT_TRUE(format::write_bake_file(ovc, data, wo).ok());
    std::mt19937 rng(compress ? 5 : 4);
    std::uniform_real_distribution<float> x(-10.0f, kCells * kPitch + 10.0f), yz(-3.0f, 3.0f);
    std::vector<glm::vec3> path(60);
    std::string csv = "x,y,z\n";
    for (auto& p : path) {
      p = {x(rng), yz(rng), yz(rng)};
      csv += std::to_string(p.x) + "," + std::to_string(p.y) + "," + std::to_string(p.z) + "\n";
    }
    write_text(dir + "path.csv", csv);
    for (const float radius : {3.0f, 7.5f, 14.0f}) {
      runtime::WorldOptions o;
      o.worker_thread = false;
      auto world = runtime::World::open(ovc, o);
      ASSERT_TRUE(world.ok()) << world.error().message;
      std::vector<std::uint64_t> frames;
      for (const auto& p : path) {
        (*world)->update(p, radius);
        (*world)->wait_idle();
        frames.push_back((*world)->streaming().stats().resident_bytes);
      }
      auto r = run_overcast("audit " + quote(ovc) + " --budget ps4 --json --radius " + std::to_string(radius) + " --camera-path " +
                            quote(dir + "path.csv"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const auto j = r.json();
      ASSERT_EQ(j["streaming"]["resident_bytes_per_frame"].size(), frames.size());
      for (std::size_t f = 0; f < frames.size(); ++f)
        EXPECT_EQ(j["streaming"]["resident_bytes_per_frame"][f], frames[f]) << "radius " << radius << " frame " << f;
      EXPECT_EQ(j["peak_resident_bytes"], (*world)->streaming().stats().peak_bytes) << "radius " << radius;
      EXPECT_EQ(j["streaming"]["pool_peak_bytes"], (*world)->streaming().stats().peak_bytes) << "radius " << radius;
    }
  }
}

TEST(CliAuditE2E, BadInputsExitTwoWithAClearMessageAndNoOutput) {
  const auto dir = scratch_dir("audit_bad");
  const auto ovc = write_row(dir);
  const std::string bytes = read_text(ovc);
  write_text(dir + "truncated.ovc", bytes.substr(0, bytes.size() / 2));
  std::string magic = bytes;
  magic[0] = 'X';
  write_text(dir + "magic.ovc", magic);
  write_text(dir + "negative.json", R"({"probes": -5, "total": "48MiB"})");
  write_text(dir + "broken.json", R"({"total": )");
  write_text(dir + "path.csv", "x,y,z\n0,0,0\n1,two,3\n");
  const std::string svg = dir + "out.svg";
  struct Case { std::string args; std::string message; };
  const std::vector<Case> cases = {
      {quote(dir + "truncated.ovc") + " --budget ps4", "truncated.ovc"},
      {quote(dir + "magic.ovc") + " --budget ps4", "magic.ovc"},
      {quote(dir + "missing.ovc") + " --budget ps4", "missing.ovc"},
      {quote(ovc) + " --budget " + quote(dir + "negative.json"), "negative"},
      {quote(ovc) + " --budget " + quote(dir + "broken.json"), "broken.json"},
      {quote(ovc) + " --budget -48MiB", "negative"},
      {quote(ovc) + " --budget 48parsecs", "unit"},
      {quote(ovc) + " --budget ps4 --camera-path " + quote(dir + "path.csv"), "path.csv:3"},
      {quote(ovc) + " --budget ps4 --camera-path " + quote(dir + "nope.csv"), "nope.csv"},
      {quote(ovc) + " --budget ps4 --radius -1", "--radius"},
  };
  for (const auto& c : cases) {
    auto r = run_overcast("audit " + c.args + " --svg " + quote(svg));
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\nstderr: " << r.err;
    EXPECT_FALSE(exists(svg)) << c.args;
  }
  EXPECT_EQ(run_overcast("audit " + quote(dir + "magic.ovc") + " --budget ps4").err.find("OVC0003") == std::string::npos, false);
}

TEST(CliAuditE2E, UnwritableSvgIsAnEnvironmentFailure) {
  const auto dir = scratch_dir("audit_svg_fail");
  const auto ovc = write_row(dir);
  auto r = run_overcast("audit " + quote(ovc) + " --budget ps4 --svg " + quote(dir + "no/such/folder/out.svg"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("out.svg"), std::string::npos);
}

}  // namespace
}  // namespace overcast::clitest
