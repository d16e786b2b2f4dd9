// Streaming at scale (issue 13): levels of 1x, 10x and 100x the area of the baked city district
// (scenes::tiled_level at the city's per-cell density: CellDensity's defaults, measured by
// tools/city_figures.sh), the same camera loop through the middle of each. Per frame:
// World::update (the inline loads it triggers included: worker_thread off, so the work is on the
// measured thread) and the pool's resident bytes.
//  - BM_StreamingScale: x_update_100_vs_1 = per-frame update time on the 100x level / on the 1x
//    level (must be <= 1.2: the per-frame cost does not grow with the level); x_resident_100_vs_1
//    the same for the mean resident bytes (fixed bytes included: the index header and its lookup
//    of 16 B per row of cells; the cells' index entries count with the cells),
//    x_cell_bytes_100_vs_1 for the streamed cells' bytes alone, tracked_100_vs_1 for the cells
//    the pool keeps state for (its bookkeeping); x_scan_100_vs_1 the update ratio for a baseline
//    that computes every cell's camera distance and calls update(priorities) (what a scan of the
//    cells costs).
// Levels are built in memory (format::bake_sections + write_container) and opened with
// World::from_memory; the three levels are measured in turn, 5 rounds, best round per level.
//  - BM_OpenLevel: World::open of the file $OVERCAST_LEVEL (default: the 100x level written to a
//    temporary file) against reading the same file whole into memory (x_read_file = open time /
//    read time; page cache warm for both).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <vector>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/residency.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/scenes/synthetic.hpp>

namespace rt = overcast::runtime;
namespace fmt = overcast::format;
namespace sc = overcast::scenes;

namespace {
using Clock = std::chrono::steady_clock;

// The 1x level: the baked city's 6 x 6 cells of 16 m (2 x 2 blocks, 96 m); 10x and 100x in area.
constexpr std::uint32_t kSides[3] = {6, 19, 60};
constexpr float kRadius = 24.0f;
constexpr int kFrames = 400;
constexpr int kRounds = 5;

std::vector<std::byte> level_bytes(std::uint32_t side) {
  auto sections = fmt::bake_sections(sc::tiled_level(side, side));
  if (!sections) return {};
  auto bytes = fmt::write_container(*sections);
  return bytes ? std::move(*bytes) : std::vector<std::byte>{};
}

// A square loop of 24 m a side around the level's middle: the view sphere stays inside even the
// 1x level (96 m), so every level streams the same cells along it.
glm::vec3 camera_at(std::uint32_t side, int frame) {
  const float mid = 0.5f * 16.0f * static_cast<float>(side), h = 12.0f;
  const float t = 4.0f * static_cast<float>(frame % kFrames) / kFrames;  // 0..4 around the square
  const int leg = static_cast<int>(t);
  const float f = t - static_cast<float>(leg);
  const float a = -h + 2.0f * h * f;
  switch (leg) {
    case 0: return {mid + a, 1.7f, mid - h};
    case 1: return {mid + h, 1.7f, mid + a};
    case 2: return {mid - a, 1.7f, mid + h};
    default: return {mid - h, 1.7f, mid - a};
  }
}

struct Lap {
  double seconds_per_frame = 0;
  double resident_bytes = 0;  // the pool's resident_bytes: fixed + streamed cells
  double cell_bytes = 0;      // the streamed cells' part (resident_bytes - fixed_bytes)
  double tracked = 0;         // cells the pool keeps a slot for
};

// One lap of the loop; scan: the baseline that computes every cell's distance itself.
Lap lap(rt::World& w, std::uint32_t side, bool scan, std::vector<float>& priority) {
  double t = 0, resident = 0, cell = 0, tracked = 0;
  auto& pool = w.streaming();
  for (int f = 0; f < kFrames; ++f) {
    const glm::vec3 cam = camera_at(side, f);
    const auto t0 = Clock::now();
    if (scan) {
      for (std::uint32_t i = 0; i < pool.cell_count(); ++i) {
        const auto c = pool.footprint(i);
        const float d = rt::distance_to_box(cam, c.bounds_min, c.bounds_max);
        priority[i] = d <= kRadius ? d : std::numeric_limits<float>::infinity();
      }
      (void)pool.update(priority);
      w.poll();
    } else {
      w.update(cam, kRadius);
    }
    t += std::chrono::duration<double>(Clock::now() - t0).count();
    const auto st = pool.stats();
    resident += static_cast<double>(st.resident_bytes);
    cell += static_cast<double>(st.resident_bytes - st.fixed_bytes);
    tracked += static_cast<double>(pool.tracked_cells());
  }
  return {t / kFrames, resident / kFrames, cell / kFrames, tracked / kFrames};
}

void BM_StreamingScale(benchmark::State& state) {
  std::vector<std::vector<std::byte>> bytes;
  std::vector<std::unique_ptr<rt::World>> worlds;
  for (std::uint32_t side : kSides) {
    bytes.push_back(level_bytes(side));
    rt::WorldOptions o;
    o.worker_thread = false;
    o.atlas_blocks = 1;
    auto w = rt::World::from_memory(bytes.back(), o);
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      return;
    }
    worlds.push_back(std::move(*w));
  }
  Lap best[3], best_scan[3];
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    for (int round = 0; round < kRounds; ++round) {
      for (int scan = 0; scan < 2; ++scan) {
        for (std::size_t l = 0; l < worlds.size(); ++l) {
          std::vector<float> priority(worlds[l]->cell_count());
          lap(*worlds[l], kSides[l], scan != 0, priority);  // warm: the loop's cells loaded once
          const Lap r = lap(*worlds[l], kSides[l], scan != 0, priority);
          Lap& b = scan ? best_scan[l] : best[l];
          if (b.seconds_per_frame == 0 || r.seconds_per_frame < b.seconds_per_frame) b = r;
        }
      }
    }
  }
  const char* names[3] = {"1x", "10x", "100x"};
  for (int l = 0; l < 3; ++l) {
    state.counters[std::string("cells_") + names[l]] = double(worlds[l]->cell_count());
    state.counters[std::string("us_per_frame_") + names[l]] = best[l].seconds_per_frame * 1e6;
    state.counters[std::string("resident_MB_") + names[l]] = best[l].resident_bytes * 1e-6;
    state.counters[std::string("cell_MB_") + names[l]] = best[l].cell_bytes * 1e-6;
    state.counters[std::string("scan_us_per_frame_") + names[l]] = best_scan[l].seconds_per_frame * 1e6;
  }
  state.counters["file_MB_100x"] = double(bytes[2].size()) * 1e-6;
  const double x_update = best[2].seconds_per_frame / best[0].seconds_per_frame;
  state.counters["x_update_100_vs_1"] = x_update;
  state.counters["x_resident_100_vs_1"] = best[2].resident_bytes / best[0].resident_bytes;
  state.counters["x_cell_bytes_100_vs_1"] = best[2].cell_bytes / best[0].cell_bytes;
  state.counters["tracked_cells_100x"] = best[2].tracked;
  state.counters["tracked_100_vs_1"] = best[2].tracked / best[0].tracked;
  state.counters["x_scan_100_vs_1"] = best_scan[2].seconds_per_frame / best_scan[0].seconds_per_frame;
  const double x_resident = best[2].resident_bytes / best[0].resident_bytes;
  if (x_update > 1.2) state.SetLabel("per-frame cost grows with the level (> 1.2)");
  if (x_resident > 1.2) state.SetLabel("resident bytes grow with the level (> 1.2)");
}
BENCHMARK(BM_StreamingScale)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The render side on the same loop (issue 22): per frame World::update and the renderer's probe
// pool and vertex-record pool following it (render::ProbeResidency::sync, 1 MiB pool, 64 KiB
// upload cap; render::LuminanceResidency::sync, 256 KiB pool, what the probes left of the cap),
// as `overcast play` runs them. x_frame_100_vs_1: per-frame time on the 100x level / the 1x
// level; x_uploaded_100_vs_1: probe and record bytes uploaded per frame, the same ratio (both
// must stay <= 1.2); records_KB_per_frame_* the records' share.
constexpr std::uint64_t kCapBytes = 64u << 10;  // the frame's upload cap, probes and records together

void BM_StreamingRenderScale(benchmark::State& state) {
  struct Level {
    std::vector<std::byte> bytes;
    std::unique_ptr<rt::World> world;
    std::unique_ptr<overcast::render::ProbeResidency> pool;
    std::unique_ptr<overcast::render::LuminanceResidency> records;
  };
  std::vector<Level> levels(3);
  for (std::size_t l = 0; l < 3; ++l) {
    levels[l].bytes = level_bytes(kSides[l]);
    rt::WorldOptions o;
    o.worker_thread = false;
    o.atlas_blocks = 1;
    auto w = rt::World::from_memory(levels[l].bytes, o);
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      return;
    }
    levels[l].world = std::move(*w);
    overcast::render::ResidencyOptions ro;
    ro.budget_bytes = 1u << 20;
    ro.upload_bytes_per_frame = kCapBytes;
    auto p = overcast::render::ProbeResidency::create(*levels[l].world, ro);
    if (!p) {
      state.SkipWithError(p.error().message.c_str());
      return;
    }
    levels[l].pool = std::move(*p);
    overcast::render::LuminanceResidencyOptions lo;
    lo.budget_bytes = 256u << 10;
    auto r = overcast::render::LuminanceResidency::create(*levels[l].world, lo);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    levels[l].records = std::move(*r);
  }
  double best[3] = {0, 0, 0}, uploaded[3] = {0, 0, 0}, records[3] = {0, 0, 0};
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    for (int round = 0; round < kRounds; ++round) {
      for (std::size_t l = 0; l < 3; ++l) {
        for (int warm = 0; warm < 2; ++warm) {
          double t = 0, bytes = 0, record_bytes = 0;
          for (int f = 0; f < kFrames; ++f) {
            const glm::vec3 cam = camera_at(kSides[l], f);
            const auto t0 = Clock::now();
            levels[l].world->update(cam, kRadius);
            const overcast::render::ResidencyStats ps = levels[l].pool->sync(*levels[l].world, cam);
            const std::uint64_t left = kCapBytes - std::min(kCapBytes, ps.uploaded_bytes);
            const overcast::render::LuminanceStats ls =
                levels[l].records->sync(*levels[l].world, cam, left, ps.cells_uploaded == 0);
            t += std::chrono::duration<double>(Clock::now() - t0).count();
            bytes += static_cast<double>(ps.uploaded_bytes + ls.uploaded_bytes);
            record_bytes += static_cast<double>(ls.uploaded_bytes);
          }
          if (warm == 0) continue;  // the first lap loads the loop's cells once
          if (best[l] == 0 || t / kFrames < best[l]) best[l] = t / kFrames;
          uploaded[l] = bytes / kFrames;
          records[l] = record_bytes / kFrames;
        }
      }
    }
  }
  const char* names[3] = {"1x", "10x", "100x"};
  for (int l = 0; l < 3; ++l) {
    state.counters[std::string("us_per_frame_") + names[l]] = best[l] * 1e6;
    state.counters[std::string("uploaded_KB_per_frame_") + names[l]] = uploaded[l] * 1e-3;
    state.counters[std::string("records_KB_per_frame_") + names[l]] = records[l] * 1e-3;
  }
  const double x_frame = best[2] / best[0], x_uploaded = uploaded[0] > 0 ? uploaded[2] / uploaded[0] : 0.0;
  state.counters["x_frame_100_vs_1"] = x_frame;
  state.counters["x_uploaded_100_vs_1"] = x_uploaded;
  if (x_frame > 1.2 || x_uploaded > 1.2) state.SetLabel("the render side's per-frame cost grows with the level (> 1.2)");
}
BENCHMARK(BM_StreamingRenderScale)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OpenLevel(benchmark::State& state) {
  std::string path;
  bool temporary = false;
  if (const char* env = std::getenv("OVERCAST_LEVEL")) {
    path = env;
  } else {
    path = (std::filesystem::temp_directory_path() / "overcast_bench_level_100x.ovc").string();
    const auto bytes = level_bytes(kSides[2]);
    if (bytes.empty() || !fmt::write_file_atomic(path, bytes)) {
      state.SkipWithError("could not write the level");
      return;
    }
    temporary = true;
  }
  double t_open = 0, t_read = 0;
  std::size_t n = 0, file_bytes = 0, cells = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    auto t = Clock::now();
    auto w = rt::World::open(path);
    t_open += std::chrono::duration<double>(Clock::now() - t).count();
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      break;
    }
    cells = (*w)->cell_count();
    w->reset();
    t = Clock::now();
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    std::vector<char> all(static_cast<std::size_t>(f.tellg()));
    f.seekg(0);
    f.read(all.data(), static_cast<std::streamsize>(all.size()));
    benchmark::DoNotOptimize(all.data());
    t_read += std::chrono::duration<double>(Clock::now() - t).count();
    file_bytes = all.size();
    ++n;
  }
  if (temporary) std::filesystem::remove(path);
  if (n == 0) return;
  state.counters["open_ms"] = t_open / double(n) * 1e3;
  state.counters["read_file_ms"] = t_read / double(n) * 1e3;
  state.counters["x_read_file"] = t_open / t_read;
  state.counters["file_MB"] = double(file_bytes) * 1e-6;
  state.counters["cells"] = double(cells);
}
BENCHMARK(BM_OpenLevel)->Iterations(10)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
