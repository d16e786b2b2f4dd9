// World::open of a large level (the 100x-area level of bench/bench_streaming_scale.cpp: 60 x 60
// streaming cells at the baked city's density) maps the file without reading it whole: the
// file-backed resident memory of the process (RssFile) grows at open by at most the records open
// checks (the mesh table and the streaming index: spec/container.md 5.2; a cell's probe
// positions are checked when it loads), not by the probe, SH, occlusion and vertex records that
// make the file. Then streaming a few cells in touches their records only.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <cstdio>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/scenes/synthetic.hpp>

namespace {
namespace fmt = overcast::format;

// Resident bytes of this process's mappings of the file `path` (the Rss of its entries in
// /proc/self/smaps), -1 when the kernel does not report them. Only that file's pages count: the
// process-wide RssFile also grows by the library code a first call faults in (larger under
// ASan), which is not the level being read.
long long resident_bytes_of(const std::string& path) {
  std::ifstream f("/proc/self/smaps");
  if (!f) return -1;
  std::error_code ec;
  const std::string file = std::filesystem::canonical(path, ec).string();
  if (ec) return -1;
  long long sum = 0;
  bool ours = false;
  std::string line;
  while (std::getline(f, line)) {
    const std::string first = line.substr(0, line.find(' '));
    if (first.find('-') != std::string::npos && first.back() != ':') {  // a mapping's header line
      ours = line.size() >= file.size() && line.compare(line.size() - file.size(), file.size(), file) == 0;
    } else if (ours && first == "Rss:") {
      sum += std::stoll(line.substr(4)) * 1024;  // "Rss:   123 kB"
    }
  }
  return sum;
}

// A level written as a container in memory and opened as a World that loads inline. The
// World maps `bytes`, whose buffer moves with the struct. world is null on failure, reported as
// a test failure.
struct Level {
  std::vector<std::byte> bytes;
  std::unique_ptr<overcast::runtime::World> world;
};
// Appends a streaming cell at `coord` holding valid probes at `positions` (SH zero), its declared
// bounds their box, and keeps the probe and cell counts of `d` in step.
void append_cell(fmt::BakeData& d, const std::array<int, 3>& coord, const std::vector<glm::vec3>& positions) {
  fmt::StreamingCell cell;
  cell.first_probe = static_cast<std::uint32_t>(d.probes.size());
  cell.probe_count = static_cast<std::uint32_t>(positions.size());
  for (int a = 0; a < 3; ++a) {
    cell.coord[a] = coord[static_cast<std::size_t>(a)];
    cell.bounds_min[a] = std::numeric_limits<float>::max();
    cell.bounds_max[a] = std::numeric_limits<float>::lowest();
  }
  for (const glm::vec3& q : positions) {
    fmt::ProbePosition p;
    for (int a = 0; a < 3; ++a) {
      p.position[a] = q[a];
      cell.bounds_min[a] = std::min(cell.bounds_min[a], q[a]);
      cell.bounds_max[a] = std::max(cell.bounds_max[a], q[a]);
    }
    p.flags = fmt::kProbeValid;
    d.probes.push_back(p);
    d.probe_sh.push_back({});
  }
  d.cells.push_back(cell);
  d.layout.probe_count = static_cast<std::uint32_t>(d.probes.size());
  d.streaming.cell_count = static_cast<std::uint32_t>(d.cells.size());
}

Level open_level(const fmt::BakeData& d) {
  Level l;
  auto sections = fmt::bake_sections(d);
  EXPECT_TRUE(sections) << (sections ? "" : fmt::to_string(sections.error()));
  if (!sections) return l;
  auto bytes = fmt::write_container(*sections);
  EXPECT_TRUE(bytes);
  if (!bytes) return l;
  l.bytes = std::move(*bytes);
  overcast::runtime::WorldOptions o;
  o.worker_thread = false;
  auto w = overcast::runtime::World::from_memory(l.bytes, o);
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  if (w) l.world = std::move(*w);
  return l;
}

TEST(WorldScale, OpenMapsTheLevelWithoutReadingItWhole) {
  const overcast::scenes::CellDensity density;
  const fmt::BakeData data = overcast::scenes::tiled_level(60, 60, density);
  const std::uint64_t probes = data.probes.size(), meshes = data.meshes.size(), cells = data.cells.size();
  const auto path = (std::filesystem::path(OVERCAST_BINARY_DIR) / "tests" / "world_scale_100x.ovc").string();
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  {
    auto sections = fmt::bake_sections(data);
    ASSERT_TRUE(sections) << fmt::to_string(sections.error());
    ASSERT_TRUE(fmt::write_container_file(path, *sections));
  }
  const auto file_size = static_cast<long long>(std::filesystem::file_size(path));
  // What open may read: mesh entries (32 B), cells (72 B), and the headers and the page
  // rounding and kernel fault-around of each (1 MiB); not the probes' 16 B positions.
  const long long checked = static_cast<long long>(meshes * 32 + cells * 72) + (1 << 20);
  ASSERT_LT(checked * 20, file_size) << "the level is not dominated by records open must not read";
  ASSERT_GT(static_cast<long long>(probes * 16), checked) << "reading the positions would show";

  const long long before = resident_bytes_of(path);
  ASSERT_GE(before, 0) << "/proc/self/smaps must report the process's mappings";
  overcast::runtime::WorldOptions o;
  o.worker_thread = false;
  auto world = overcast::runtime::World::open(path, o);
  ASSERT_TRUE(world) << world.error().message;
  const long long opened = resident_bytes_of(path);
  EXPECT_EQ((*world)->cell_count(), 3600u);
  EXPECT_LE(opened - before, checked) << "open made " << (opened - before) << " of " << file_size
                                      << " file bytes resident";
  // Streaming the cells within 20 m of a corner adds about their records, not the level's.
  (*world)->update({0.0f, 1.0f, 0.0f}, 20.0f);
  (*world)->wait_idle();
  const long long streamed = resident_bytes_of(path);
  const auto stats = (*world)->streaming().stats();
  EXPECT_GT(stats.resident_cells, 0u);
  EXPECT_LT(stats.resident_cells, 16u);
  EXPECT_LE(streamed - opened, static_cast<long long>(stats.resident_bytes) + (1 << 20));
  EXPECT_LT(streamed - before, file_size / 3);
  std::printf("[ figures  ] file %lld B; resident after open +%lld B (%.1f %%), after streaming %u cells +%lld B\n",
              file_size, opened - before, 100.0 * static_cast<double>(opened - before) / static_cast<double>(file_size),
              stats.resident_cells, streamed - opened);
  world->reset();
  std::filesystem::remove(path);
}

// What a World holds does not grow with the level: between the 6 x 6 and the 60 x 60 cell levels
// the fixed bytes differ only by the lookup's 16 B per row of cells (one row per z here), and
// the same camera loop keeps the same cells resident, with the same bytes, and the pool keeps
// state for the cells in use only.
TEST(WorldScale, NothingIsHeldPerCellOfTheLevel) {
  std::vector<Level> levels;
  for (std::uint32_t side : {6u, 60u}) {
    levels.push_back(open_level(overcast::scenes::tiled_level(side, side)));
    ASSERT_TRUE(levels.back().world);
  }
  auto& small = *levels[0].world;
  auto& large = *levels[1].world;
  ASSERT_EQ(small.cell_count(), 36u);
  ASSERT_EQ(large.cell_count(), 3600u);
  EXPECT_EQ(large.streaming().stats().fixed_bytes - small.streaming().stats().fixed_bytes, 16u * (60 - 6));
  // The same 24 m loop around (40, 40) in both (inside the small level's 96 m).
  for (int f = 0; f < 200; ++f) {
    const float a = 6.2831853f * static_cast<float>(f) / 200.0f;
    const glm::vec3 cam(40.0f + 24.0f * std::cos(a), 1.7f, 40.0f + 24.0f * std::sin(a));
    small.update(cam, 24.0f);
    large.update(cam, 24.0f);
    small.wait_idle();
    large.wait_idle();
    const auto rs = small.streaming().stats(), rl = large.streaming().stats();
    ASSERT_EQ(rl.resident_bytes - rl.fixed_bytes, rs.resident_bytes - rs.fixed_bytes) << "frame " << f;
    ASSERT_EQ(rl.resident_cells, rs.resident_cells) << "frame " << f;
    // Cell (i, 0, j) is index j * side + i in both levels: the same cells.
    for (std::uint32_t c : small.streaming().resident_cells()) {
      const std::uint32_t i = c % 6, j = c / 6;
      ASSERT_TRUE(large.streaming().resident(j * 60 + i)) << "frame " << f << " cell " << c;
    }
    ASSERT_EQ(large.streaming().tracked_cells(), small.streaming().tracked_cells()) << "frame " << f;
    ASSERT_LE(large.streaming().tracked_cells(), rl.resident_cells + 1) << "frame " << f;
  }
}

// The cells a World streams for a camera are exactly those whose box (its coordinate box cut to
// its declared bounds) is within the radius: the lookup by coordinates against a scan of every
// cell, on cells stored in (z, y, x) order and in another order, with several rows in y.
TEST(WorldScale, StreamedCellsMatchAScanOfEveryCell) {
  std::mt19937 rng(7);
  for (bool shuffled : {false, true}) {
    // Sparse cells of 4 m on three levels of y; each probe inside its cell's box.
    fmt::BakeData d;
    d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kExplicit);
    d.streaming.cell_size = 4.0f;
    d.streaming.origin[0] = -10.0f;
    d.streaming.origin[2] = 3.5f;
    std::vector<std::array<int, 3>> coords;
    for (int z = 0; z < 12; ++z)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 12; ++x)
          if ((rng() % 3) != 0) coords.push_back({x, y, z});
    if (shuffled) std::shuffle(coords.begin(), coords.end(), rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (const auto& c : coords) {
      std::vector<glm::vec3> positions(1 + rng() % 3);
      for (glm::vec3& q : positions) {
        for (int a = 0; a < 3; ++a) {
          q[a] = d.streaming.origin[a] + 4.0f * (static_cast<float>(c[static_cast<std::size_t>(a)]) + u(rng));
        }
      }
      append_cell(d, c, positions);
    }
    const Level level = open_level(d);
    ASSERT_TRUE(level.world);
    auto& world = *level.world;
    std::uniform_real_distribution<float> cam_x(-20.0f, 50.0f), cam_y(-6.0f, 18.0f), cam_z(-6.0f, 60.0f), rad(0.0f, 9.0f);
    for (int q = 0; q < 300; ++q) {
      const glm::vec3 cam(cam_x(rng), cam_y(rng), cam_z(rng));
      const float r = rad(rng);
      world.update(cam, r);
      world.wait_idle();
      std::vector<std::uint32_t> want;
      for (std::uint32_t c = 0; c < world.cell_count(); ++c) {
        const auto rc = world.cell_residency(c);
        // The box holds the cell's probes (what load() checks) ...
        const fmt::StreamingCell& cell = d.cells[c];
        for (std::uint32_t k = 0; k < cell.probe_count; ++k) {
          const auto& p = d.probes[cell.first_probe + k].position;
          for (int a = 0; a < 3; ++a) {
            ASSERT_GE(p[a], rc.bounds_min[a]);
            ASSERT_LE(p[a], rc.bounds_max[a]);
          }
        }
        // ... and here, where the declared bounds lie in the coordinate box, it is those bounds.
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(rc.bounds_min[a], cell.bounds_min[a]);
          ASSERT_EQ(rc.bounds_max[a], cell.bounds_max[a]);
        }
        if (overcast::runtime::distance_to_box(cam, rc.bounds_min, rc.bounds_max) <= r) want.push_back(c);
      }
      ASSERT_EQ(world.streaming().resident_cells(), want) << (shuffled ? "shuffled" : "sorted") << " query " << q;
    }
    EXPECT_EQ(world.streaming().stats().load_failures, 0u);
  }
}

// What open no longer reads, the load checks: a cell with a non-finite probe position, and one
// whose probe lies outside its coordinate box, open (validate refuses the file, naming the
// rule) and fail to load when they stream in; the other cells stream as before.
TEST(WorldScale, ACellWithBadProbePositionsFailsToLoadAndIsNeverUsed) {
  for (int broken = 0; broken < 2; ++broken) {
    fmt::BakeData d = overcast::scenes::tiled_level(3, 3);
    const fmt::StreamingCell bad = d.cells[4];  // the middle cell, (1, 0, 1)
    if (broken == 0) {
      d.probes[bad.first_probe + 3].position[1] = std::numeric_limits<float>::quiet_NaN();
    } else {
      d.probes[bad.first_probe + 3].position[0] += 16.0f;  // in cell (2, 0, 1)'s box
      d.cells[4].bounds_max[0] += 16.0f;                    // and inside the declared bounds
    }
    // The writer refuses it (the rules every reader shares) ...
    ASSERT_FALSE(fmt::bake_sections(d));
    // ... so the file is written section by section, past those checks.
    fmt::BakeData good = overcast::scenes::tiled_level(3, 3);
    auto sections = fmt::bake_sections(good);
    ASSERT_TRUE(sections);
    for (auto& sec : *sections) {
      if (sec.type == static_cast<std::uint32_t>(fmt::SectionType::kProbeLayout)) {
        std::memcpy(sec.data.data() + sizeof(fmt::ProbeLayoutHeader), d.probes.data(),
                    d.probes.size() * sizeof(fmt::ProbePosition));
      }
      if (sec.type == static_cast<std::uint32_t>(fmt::SectionType::kStreamingIndex)) {
        std::memcpy(sec.data.data() + sizeof(fmt::StreamingIndexHeader), d.cells.data(),
                    d.cells.size() * sizeof(fmt::StreamingCell));
      }
    }
    auto bytes = fmt::write_container(*sections);
    ASSERT_TRUE(bytes);
    const auto report = fmt::validate_memory(*bytes);
    ASSERT_FALSE(report.valid);
    EXPECT_NE(report.diagnostics.front().message.find(broken == 0 ? "not finite" : "coordinate box"), std::string::npos)
        << report.diagnostics.front().message;
    overcast::runtime::WorldOptions o;
    o.worker_thread = false;
    auto w = overcast::runtime::World::from_memory(*bytes, o);
    ASSERT_TRUE(w) << w.error().message;
    auto& world = **w;
    world.update_all();
    world.wait_idle();
    EXPECT_EQ(world.streaming().state(4), overcast::runtime::CellState::kFailed);
    EXPECT_EQ(world.streaming().stats().load_failures, 1u);
    EXPECT_EQ(world.streaming().resident_cells().size(), 8u);
    // No query takes a probe of the failed cell: near its middle, the neighbours answer.
    overcast::runtime::NeighborList near;
    world.nearest_probes({24.0f, 5.0f, 24.0f}, near);
    ASSERT_GT(near.size(), 0u);
    for (const auto& n : near.items()) {
      EXPECT_FALSE(n.probe >= bad.first_probe && n.probe < bad.first_probe + bad.probe_count) << n.probe;
    }
  }
}

// Far-apart coordinates (a sparse file: cells at z = 0, 2^28 and 2^29 of 1 m, on two y rows):
// a camera query of any radius visits the rows the file has, and finds exactly the cells whose
// boxes are within reach.
TEST(WorldScale, FarApartCellsAreFoundByTheirRows) {
  fmt::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kExplicit);
  d.streaming.cell_size = 1.0f;
  const std::int32_t zs[3] = {0, 1 << 28, 1 << 29};
  for (std::int32_t z : zs) {
    for (std::int32_t y : {0, 7}) {
      // On the cell's lower face in z: exact in float.
      append_cell(d, {0, y, z}, {glm::vec3(0.5f, static_cast<float>(y) + 0.5f, static_cast<float>(z))});
    }
  }
  const Level level = open_level(d);
  ASSERT_TRUE(level.world);
  auto& world = *level.world;
  // Everything, from the first cell (the query spans 2^30 z values and every y between the rows).
  world.update({0.5f, 0.5f, 0.0f}, 1.5e9f);
  world.wait_idle();
  EXPECT_EQ(world.streaming().resident_cells().size(), 6u);
  // Only the far end's two cells (z = 2^29; the rows at 0 and 2^28 are skipped by their z).
  world.update({0.5f, 3.5f, static_cast<float>(1 << 29)}, 5.0f);
  world.wait_idle();
  EXPECT_EQ(world.streaming().resident_cells(), (std::vector<std::uint32_t>{4, 5}));
  // Between the rows in y, nearer y = 0 than 7: one cell.
  world.update({0.5f, 1.0f, static_cast<float>(1 << 28)}, 1.0f);
  world.wait_idle();
  EXPECT_EQ(world.streaming().resident_cells(), (std::vector<std::uint32_t>{2}));
}

}  // namespace
