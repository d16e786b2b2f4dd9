// Audit accounting (spec/budgets.md, "What is counted" and "Streaming model").
#include <gtest/gtest.h>

#include <random>

#include "tools_audit.hpp"
#include "tools_camera_path.hpp"
#include "tools_points.hpp"

namespace overcast::tools {
namespace {

using format::SectionInfo;
using format::SectionType;

SectionInfo section(SectionType t, std::uint64_t decoded, std::uint32_t record_size = 0, std::uint64_t count = 0,
                    std::uint64_t stored = 0) {
  SectionInfo s;
  s.type = static_cast<std::uint32_t>(t);
  s.decoded_size = decoded;
  s.stored_size = stored ? stored : decoded;
  s.record_size = record_size;
  s.record_count = count;
  return s;
}

format::StreamingCell cell(glm::vec3 lo, glm::vec3 hi, std::uint32_t first_probe, std::uint32_t probes,
                           std::uint32_t first_mesh = 0, std::uint32_t meshes = 0, std::uint64_t first_vertex = 0,
                           std::uint64_t vertices = 0) {
  format::StreamingCell c;
  for (int k = 0; k < 3; ++k) {
    c.bounds_min[k] = lo[k];
    c.bounds_max[k] = hi[k];
  }
  c.first_probe = first_probe;
  c.probe_count = probes;
  c.first_mesh = first_mesh;
  c.mesh_count = meshes;
  c.first_vertex = first_vertex;
  c.vertex_count = vertices;
  return c;
}

// Two cells of 10 probes and one mesh of 100 vertices each, `gap` metres apart along x.
AuditInput two_cells(float gap) {
  AuditInput in;
  in.sections = {
      section(SectionType::kMetadata, 300),
      section(SectionType::kProbeLayout, 64 + 20 * 16, 16, 20),
      section(SectionType::kProbeSh, std::uint64_t{20} * 24, 24, 20),
      section(SectionType::kProbeOcclusion, std::uint64_t{20} * 8, 8, 20),
      section(SectionType::kMeshTable, std::uint64_t{2} * 32, 32, 2),
      section(SectionType::kVertexLuminance, std::uint64_t{200} * 4, 4, 200, 333),
      section(SectionType::kStreamingIndex, 32 + 2 * 72, 72, 2),
      section(SectionType::kAuthoringProbeSh, std::uint64_t{20} * 108, 108, 20, 1000),
  };
  in.cells = {cell({0, 0, 0}, {1, 1, 1}, 0, 10, 0, 1, 0, 100),
              cell({1 + gap, 0, 0}, {2 + gap, 1, 1}, 10, 10, 1, 1, 100, 100)};
  return in;
}

constexpr int P = static_cast<int>(Category::kProbes);
constexpr int O = static_cast<int>(Category::kOcclusion);
constexpr int V = static_cast<int>(Category::kVertexLighting);
constexpr int T = static_cast<int>(Category::kTotal);

TEST(CliAudit, CategoriesFromSectionSizes) {
  auto a = account(two_cells(10.0f));
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->resident_total[P], 64u + 20 * 16 + 20 * 24);
  EXPECT_EQ(a->resident_total[O], 20u * 8);
  EXPECT_EQ(a->resident_total[V], 2u * 32 + 200 * 4);  // decoded, not the 333 stored bytes
  EXPECT_EQ(a->resident_total[static_cast<int>(Category::kAtlas)], 0u);
  EXPECT_EQ(a->resident_total[T], a->resident_total[P] + a->resident_total[O] + a->resident_total[V] + 32 + std::uint64_t{2} * 72);
  EXPECT_EQ(a->not_resident_bytes, 300u + 20 * 108);  // metadata + authoring
  EXPECT_EQ(a->file_bytes, 300u + 64 + 320 + 480 + 160 + 64 + 333 + 176 + 1000);
  ASSERT_EQ(a->cells.size(), 2u);
  EXPECT_EQ(a->cells[0].bytes[P], 10u * (16 + 24));
  EXPECT_EQ(a->cells[0].bytes[O], 10u * 8);
  EXPECT_EQ(a->cells[0].bytes[V], 32u + 100 * 4);
  EXPECT_EQ(a->cells[0].bytes[T], 10u * 48 + 432);
  // What no cell owns stays resident: the layout header and the streaming index.
  EXPECT_EQ(a->always_resident[P], 64u);
  EXPECT_EQ(a->always_resident[O], 0u);
  EXPECT_EQ(a->always_resident[T], 64u + 32 + 2 * 72);
}

TEST(CliAudit, CellsClaimingMissingRecordsAreRejected) {
  auto in = two_cells(10.0f);
  in.cells[1].probe_count = 11;
  EXPECT_FALSE(account(in).ok());
  in = two_cells(10.0f);
  in.cells[1].vertex_count = 101;
  EXPECT_FALSE(account(in).ok());
  in = two_cells(10.0f);
  in.cells[1].first_probe = 0;  // overlaps cell 0 but stays in range: caught by the totals
  in.cells[1].probe_count = 20;
  EXPECT_FALSE(account(in).ok());
}

TEST(CliAudit, DistanceToBox) {
  EXPECT_FLOAT_EQ(distance_to_box({0.5f, 0.5f, 0.5f}, {0, 0, 0}, {1, 1, 1}), 0.0f);
  EXPECT_FLOAT_EQ(distance_to_box({4, 0.5f, 0.5f}, {0, 0, 0}, {1, 1, 1}), 3.0f);
  EXPECT_FLOAT_EQ(distance_to_box({4, 5, 0.5f}, {0, 0, 0}, {1, 1, 1}), 5.0f);  // 3-4-5
}

// Closed form: two unit boxes `gap` apart can both be within r of one point iff gap <= 2r.
TEST(CliAudit, WorstCaseMatchesTheClosedForm) {
  const float gap = 6.0f;
  auto a = account(two_cells(gap));
  ASSERT_TRUE(a.ok());
  const std::uint64_t one = a->cells[0].bytes[T];
  const std::uint64_t fixed = a->always_resident[T];
  const auto both = worst_case_resident(*a, 3.2f);  // 2r = 6.4 > gap
  EXPECT_EQ(both.achieved[T], fixed + 2 * one);
  EXPECT_EQ(both.upper_bound[T], fixed + 2 * one);
  const auto single = worst_case_resident(*a, 2.0f, 0.05f);  // 2r = 4 < gap: never both
  EXPECT_EQ(single.achieved[T], fixed + one);
  EXPECT_EQ(single.upper_bound[T], fixed + one);  // slack 0.043 m cannot bridge 2 m
  // The reported position really holds the reported set.
  EXPECT_EQ(resident_at(*a, both.where, 3.2f)[T], both.achieved[T]);
}

// Independent oracle: random camera positions never exceed the upper bound, and the sampled
// maximum is at least what random search finds minus one cell's worth of grid error.
TEST(CliAudit, WorstCaseBoundsRandomSearch) {
  AuditInput in;
  in.sections = {section(SectionType::kProbeLayout, 64 + 64 * 16, 16, 64),
                 section(SectionType::kProbeSh, std::uint64_t{64} * 24, 24, 64)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 40.0f);
  for (std::uint32_t i = 0; i < 16; ++i) {
    const glm::vec3 lo(u(rng), 0.0f, u(rng));
    in.cells.push_back(cell(lo, lo + glm::vec3(4, 2, 4), i * 4, 4));
  }
  auto a = account(in);
  ASSERT_TRUE(a.ok());
  const float r = 6.0f;
  const auto w = worst_case_resident(*a, r, 0.25f);
  std::uint64_t best = 0;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 p(u(rng) - 5.0f, u(rng) / 10.0f, u(rng) - 5.0f);
    best = std::max(best, resident_at(*a, p, r)[T]);
  }
  EXPECT_LE(best, w.upper_bound[T]);
  EXPECT_LE(w.achieved[T], w.upper_bound[T]);
  EXPECT_GE(w.achieved[T], best);  // a 0.25 m grid beats 20k random points on this layout
}

TEST(CliAudit, NoCellsMeansEverythingResident) {
  AuditInput in;
  in.sections = {section(SectionType::kProbeSh, 240, 24, 10)};
  auto a = account(in);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->always_resident[T], 240u);
  EXPECT_EQ(worst_case_resident(*a, 5.0f).achieved[T], 240u);
}

TEST(CliAudit, CameraPaths) {
  auto p = parse_camera_path("x,y,z\n0,1,2\n# comment\n\n3.5, -1 ,2e1\r\n", "path.csv");
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_EQ(p->size(), 2u);
  EXPECT_EQ((*p)[1], glm::vec3(3.5f, -1.0f, 20.0f));

  auto bad = parse_camera_path("0,0,0\n1,abc,2\n", "cam.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("cam.csv:2"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(parse_camera_path("1,2\n", "c").ok());
  EXPECT_FALSE(parse_camera_path("1,2,3,4\n", "c").ok());
  EXPECT_FALSE(parse_camera_path("1,2,nan\n", "c").ok());
  EXPECT_FALSE(parse_camera_path("", "c").ok());
  EXPECT_FALSE(parse_camera_path("x,y,z\n", "c").ok());
  // Finite as a double, infinite as a float: refused, not an infinite position.
  auto huge = parse_camera_path("0,0,0\n0,-1e39,0\n", "far.csv");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("far.csv:2: y is out of range"), std::string::npos) << huge.error().message;
  EXPECT_TRUE(parse_camera_path("3.4e38,0,-3.4e38\n", "c").ok());
}

// x,y,z rows look along the path: each camera at the next position, the last one as the one
// before it, a repeated position keeping the previous direction.
TEST(CliPlayPath, LooksAlongThePath) {
  auto p = parse_play_path("0,0,0\n0,0,2\n0,0,2\n3,0,2\n", "play.csv");
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_EQ(p->size(), 4u);
  EXPECT_EQ((*p)[0].target, glm::vec3(0, 0, 1));
  EXPECT_EQ((*p)[1].target, glm::vec3(0, 0, 3));  // the next position is the same: the last direction
  EXPECT_EQ((*p)[2].target, glm::vec3(1, 0, 2));
  EXPECT_EQ((*p)[3].target, glm::vec3(4, 0, 2));  // the last row: the step before it
  // Two positions a denormal apart (the float step's squared length underflows to 0): the
  // direction is still the step's, never NaN.
  auto tiny = parse_play_path("0,0,1\n1e-45,0,1\n", "play.csv");
  ASSERT_TRUE(tiny.ok()) << tiny.error().message;
  EXPECT_EQ((*tiny)[0].target, glm::vec3(1, 0, 1));
  // At the coordinate bound, a unit step still moves the target off the eye.
  auto far = parse_play_path("1e7,1e7,1e7\n-1e7,-1e7,-1e7\n", "play.csv");
  ASSERT_TRUE(far.ok()) << far.error().message;
  for (const PlayCamera& c : *far) EXPECT_NE(c.target, c.eye);
  auto single = parse_play_path("1,2,3\n", "play.csv");
  ASSERT_TRUE(single.ok());
  EXPECT_EQ((*single)[0].target, glm::vec3(1, 2, 2));  // no step: looking down -z
}

TEST(CliSample, PointsFile) {
  auto p = tools::parse_sample_points("# x,y,z,nx,ny,nz\n1,0.5,0.5,0,2,0\n\n 1e30 , 0, 0, 1e30,1e30,0 \r\n", "pts.csv");
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_EQ(p->size(), 2u);
  EXPECT_EQ((*p)[0].n, glm::vec3(0, 1, 0));
  EXPECT_NEAR((*p)[1].n.x, 0.70710678f, 1e-6f);  // normalized without overflowing
  // The shared CSV rules (spec/interchange.md): an optional header; a trailing comma is a 7th cell.
  auto headed = tools::parse_sample_points("x,y,z,nx,ny,nz\n1,2,3,0,1,0\n", "h.csv");
  ASSERT_TRUE(headed.ok()) << headed.error().message;
  EXPECT_EQ(headed->size(), 1u);
  auto trailing = tools::parse_sample_points("1,2,3,0,1,0,\n", "t.csv");
  ASSERT_FALSE(trailing.ok());
  EXPECT_EQ(trailing.error().message, "t.csv:1: expected x,y,z,nx,ny,nz (6 finite numbers), got '1,2,3,0,1,0,'");
  for (const char* bad : {"1,2,3,0,1\n", "1,2,3,0,1,0,7\n", "1,2,x,0,1,0\n", "1,2,3,0,0,0\n", "1,2,3,0,inf,0\n",
                          "1,2,1e39,0,1,0\n"}) {
    auto r = tools::parse_sample_points(std::string("0,0,0,0,1,0\n") + bad, "pts.csv");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().message.rfind("pts.csv:2: ", 0), 0u) << r.error().message;
  }
}

TEST(CliAudit, OveragesNameEachCategory) {
  Budget b;
  b[Category::kProbes] = 100;
  b[Category::kTotal] = 1000;
  CategoryBytes peak{};
  peak[P] = 101;
  peak[O] = 1u << 30;  // no occlusion limit
  peak[T] = 1000;      // equal fits
  const auto o = overages(peak, b);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0].category, Category::kProbes);
  EXPECT_EQ(o[0].bytes, 101u);
  EXPECT_EQ(o[0].limit, 100u);
}

}  // namespace
}  // namespace overcast::tools

#include "tools_replay.hpp"

namespace overcast::tools {
namespace {

// The runtime pool with no budget holds exactly the cells within the radius: the audit's own
// model (resident_at) is the oracle, frame by frame.
TEST(CliAuditReplay, PoolMatchesTheDistanceModel) {
  AuditInput in;
  in.sections = {section(SectionType::kProbeLayout, 64 + 64 * 16, 16, 64),
                 section(SectionType::kProbeSh, std::uint64_t{64} * 24, 24, 64),
                 section(SectionType::kStreamingIndex, 32 + 16 * 72, 72, 16)};
  for (std::uint32_t i = 0; i < 16; ++i) {
    const std::uint32_t row = i / 4;  // integer division: the cells' grid row
    const glm::vec3 lo(static_cast<float>(i % 4) * 8.0f, 0.0f, static_cast<float>(row) * 8.0f);
    in.cells.push_back(cell(lo, lo + glm::vec3(4, 2, 4), i * 4, 4));
  }
  auto a = account(in);
  ASSERT_TRUE(a.ok());
  std::vector<glm::vec3> path;
  path.reserve(40);
  for (int f = 0; f < 40; ++f) path.emplace_back(f * 0.9f, 1.0f, f * 0.7f);
  auto r = replay_camera_path(*a, path, 5.0f, std::nullopt);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->resident_per_frame.size(), path.size());
  std::uint64_t peak = 0;
  for (std::size_t f = 0; f < path.size(); ++f) {
    const auto expect = resident_at(*a, path[f], 5.0f)[T];
    EXPECT_EQ(r->resident_per_frame[f], expect) << "frame " << f;
    peak = std::max(peak, expect);
  }
  EXPECT_EQ(r->peak[T], peak);
  EXPECT_FALSE(r->dropped_at_budget.has_value());

  // Capped at the fixed bytes plus one cell: every frame that wants k cells drops k - 1.
  const std::uint64_t one = a->cells[0].bytes[T];
  auto capped = replay_camera_path(*a, path, 5.0f, a->always_resident[T] + one);
  ASSERT_TRUE(capped.ok());
  std::uint64_t expect_dropped = 0;
  for (const auto& p : path) {
    const std::uint64_t wanted = (resident_at(*a, p, 5.0f)[T] - a->always_resident[T]) / one;
    expect_dropped += wanted > 1 ? wanted - 1 : 0;
  }
  EXPECT_EQ(capped->dropped_at_budget, expect_dropped);
}

}  // namespace
}  // namespace overcast::tools
