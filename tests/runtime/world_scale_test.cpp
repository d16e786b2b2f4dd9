// World::open of a large level (the 100x-area level of bench/bench_streaming_scale.cpp: 60 x 60
// streaming cells at the baked city's density) maps the file without reading it whole: the
// file-backed resident memory of the process (RssFile) grows at open by at most the records open
// checks (the probe positions, the mesh table, the streaming index: spec/container.md 5.2), not
// by the SH, occlusion and vertex records that make most of the file. Then streaming a few cells
// in touches their records only.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/scenes/synthetic.hpp>

namespace {

// RssFile of /proc/self/status, bytes (-1 when the kernel does not report it).
long long rss_file_bytes() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "RssFile:") {
      long long kib = 0;
      f >> kib;
      return kib * 1024;
    }
    std::string rest;
    std::getline(f, rest);
  }
  return -1;
}

TEST(WorldScale, OpenMapsTheLevelWithoutReadingItWhole) {
  if (rss_file_bytes() < 0) GTEST_SKIP() << "/proc/self/status has no RssFile";
  namespace fmt = overcast::format;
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
  // What open may read: positions (16 B a probe), mesh entries (32 B), cells (72 B), and the
  // headers and the page rounding and kernel fault-around of each (1 MiB).
  const long long checked = static_cast<long long>(probes * 16 + meshes * 32 + cells * 72) + (1 << 20);
  ASSERT_LT(checked * 3, file_size) << "the level is not dominated by records open must not read";

  const long long before = rss_file_bytes();
  overcast::runtime::WorldOptions o;
  o.worker_thread = false;
  auto world = overcast::runtime::World::open(path, o);
  ASSERT_TRUE(world) << world.error().message;
  const long long opened = rss_file_bytes();
  EXPECT_EQ((*world)->cell_count(), 3600u);
  EXPECT_LE(opened - before, checked) << "open made " << (opened - before) << " of " << file_size
                                      << " file bytes resident";
  // Streaming the cells within 20 m of a corner adds about their records, not the level's.
  (*world)->update({0.0f, 1.0f, 0.0f}, 20.0f);
  (*world)->wait_idle();
  const long long streamed = rss_file_bytes();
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

}  // namespace
