// Runtime benchmarks. Every claim is a ratio against a baseline measured in the same run:
//  - BM_ObjectUpdates: atlas object updates per second (8 corners x 10 probes, occlusion on) with
//    the per-cell kd-tree, against a linear scan of all probes (speedup_vs_linear) and against the
//    arithmetic floor: kFlopsPerUpdate / the peak FLOP rate of an FMA loop (x_floor = how many
//    times slower than the floor). These are without the object's shadow on its surroundings;
//    x_object_shadow is the time of an update with it (World::update_objects' default) over one
//    without, on the same moves.
//  - BM_StreamCell: making cells resident (worker load: index build + page touch, publish) against
//    memcpy of the same footprint bytes (x_memcpy).
//  - BM_Sample: World::irradiance points per second, occlusion on; x_no_occlusion = time ratio
//    against the same points without occlusion.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>

namespace rt = overcast::runtime;
namespace oc = overcast::codec;
namespace fmt = overcast::format;

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// FLOPs one object update needs at least, per probe of each corner: distance (8), orientation
// (12), occlusion depth over 6 faces (30) and visibility (8), the SH3 RGB blend (27 FMA = 54);
// decoding records and the kd-tree walk are not counted. 8 corners x 10 probes x 112.
constexpr double kFlopsPerUpdate = 8.0 * 10.0 * 112.0;

// Peak single-thread FLOP rate: independent FMA chains the compiler can vectorize.
double peak_flops() {
  static const double peak = [] {
    constexpr int kLanes = 64;
    alignas(64) float acc[kLanes];
    for (int i = 0; i < kLanes; ++i) acc[i] = 1.0f + i * 1e-3f;
    const float m = 0.999999f, a = 1e-7f;
    double best = 0;
    for (int rep = 0; rep < 5; ++rep) {
      const int iters = 2000000;
      const auto t = Clock::now();
      for (int k = 0; k < iters; ++k) {
        for (int i = 0; i < kLanes; ++i) acc[i] = acc[i] * m + a;
        benchmark::ClobberMemory();
      }
      const double s = seconds_since(t);
      benchmark::DoNotOptimize(acc);
      best = std::max(best, 2.0 * kLanes * double(iters) / s);
    }
    return best;
  }();
  return peak;
}

struct BenchWorld {
  std::vector<std::byte> bytes;
  std::unique_ptr<rt::World> world;
};

// A probe grid nx x ny x nz at 1 m, 16 m streaming cells, occlusion records with random depths.
std::vector<std::byte> make_grid_file(int nx, int ny, int nz) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  struct P {
    glm::vec3 p;
  };
  std::vector<glm::vec3> pos;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) pos.push_back({x + 0.5f, y + 0.5f, z + 0.5f});
  auto cell_key = [](glm::vec3 p) { return std::array<int, 3>{int(p.x / 16), int(p.y / 16), int(p.z / 16)}; };
  std::stable_sort(pos.begin(), pos.end(), [&](glm::vec3 a, glm::vec3 b) { return cell_key(a) < cell_key(b); });
  fmt::BakeData d;
  d.layout.kind = 1;
  d.layout.probe_count = static_cast<std::uint32_t>(pos.size());
  d.layout.occlusion_max_distance = 8.0f;
  d.streaming.cell_size = 16.0f;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    d.probes.push_back({{pos[i].x, pos[i].y, pos[i].z}, fmt::kProbeValid});
    oc::Sh3Rgb sh{};
    for (int k = 0; k < 9; ++k) sh.c[k] = glm::vec3(u(rng), u(rng), u(rng)) * (k == 0 ? 3.0f : 0.5f);
    d.probe_sh.push_back(oc::encode_probe_sh(sh));
    oc::OcclusionFit fit;
    for (auto& dep : fit.depth) dep = 1.0f + 7.0f * u(rng);
    d.occlusion.push_back(oc::encode_occlusion(fit, 8.0f));
    const auto k = cell_key(pos[i]);
    if (d.cells.empty() || std::memcmp(d.cells.back().coord, k.data(), sizeof k) != 0) {
      fmt::StreamingCell c;
      std::memcpy(c.coord, k.data(), sizeof k);
      c.first_probe = static_cast<std::uint32_t>(i);
      for (int a = 0; a < 3; ++a) c.bounds_min[a] = c.bounds_max[a] = pos[i][a];
      d.cells.push_back(c);
    }
    auto& c = d.cells.back();
    ++c.probe_count;
    for (int a = 0; a < 3; ++a) {
      c.bounds_min[a] = std::min(c.bounds_min[a], pos[i][a]);
      c.bounds_max[a] = std::max(c.bounds_max[a], pos[i][a]);
    }
  }
  d.streaming.cell_count = static_cast<std::uint32_t>(d.cells.size());
  auto sections = fmt::bake_sections(d);
  if (!sections) return {};
  auto bytes = fmt::write_container(*sections);
  return bytes ? *bytes : std::vector<std::byte>{};
}

BenchWorld& shared_world() {
  static BenchWorld w = [] {
    BenchWorld b;
    b.bytes = make_grid_file(64, 8, 64);  // 32768 probes, 16 cells
    rt::WorldOptions o;
    o.atlas_blocks = 1024;
    auto r = rt::World::from_memory(b.bytes, o);
    if (r) {
      b.world = std::move(*r);
      b.world->update_all();
      b.world->wait_idle();
    }
    return b;
  }();
  return w;
}

// One object update the naive way: a linear scan of every probe per corner.
void update_linear(const rt::World& w, const rt::Obb& box, oc::Sh3Rgb out[8]) {
  const rt::ProbeData pd = w.probes();
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c = rt::obb_corner(box, k);
    rt::NeighborList near;
    rt::nearest_probes_linear(pd.positions, 0, c, near);
    const auto wt = rt::probe_weights(pd, near.items(), c, glm::normalize(c - box.center));
    out[k] = rt::blend_probes(pd, wt);
  }
}

// The shared world, or null after marking the benchmark skipped when it could not be built.
rt::World* shared_world_or_skip(benchmark::State& state) {
  rt::World* const w = shared_world().world.get();
  if (!w) state.SkipWithError("could not build the benchmark world");
  return w;
}

void BM_ObjectUpdates(benchmark::State& state) {
  rt::World* const world = shared_world_or_skip(state);
  if (!world) return;
  rt::World& w = *world;
  const int objects = 256;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> ux(2.0f, 62.0f), uy(1.0f, 7.0f);
  std::vector<rt::ObjectId> ids;
  std::vector<rt::Obb> boxes;
  for (int i = 0; i < objects; ++i) {
    rt::Obb b;
    b.center = {ux(rng), uy(rng), ux(rng)};
    b.half_extents = {0.4f, 0.6f, 0.3f};
    auto id = w.add_object(b);
    if (!id) {
      state.SkipWithError("atlas full");
      return;
    }
    ids.push_back(*id);
    boxes.push_back(b);
  }
  w.update_objects();
  double t_index = 0, t_linear = 0, t_shadow = 0;
  std::uint64_t n_index = 0, n_linear = 0, n_shadow = 0;
  float jitter = 0.01f;
  const auto move_all = [&] {
    for (int i = 0; i < objects; ++i) {
      boxes[i].center.x += jitter;
      (void)w.set_object_box(ids[i], boxes[i]);
    }
    jitter = -jitter;
  };
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    move_all();
    auto t = Clock::now();
    const std::size_t n = w.update_objects({}, /*object_shadow=*/false);
    t_index += seconds_since(t);
    n_index += n;
    move_all();
    t = Clock::now();
    n_shadow += w.update_objects();
    t_shadow += seconds_since(t);
    // Baseline on a slice (the linear scan is slow): 16 objects per iteration.
    oc::Sh3Rgb out[8];
    t = Clock::now();
    for (int i = 0; i < 16; ++i) update_linear(w, boxes[i], out);
    t_linear += seconds_since(t);
    n_linear += 16;
    benchmark::DoNotOptimize(out);
  }
  for (auto id : ids) (void)w.remove_object(id);
  const double per_update = t_index / double(n_index);
  state.counters["updates_per_s"] = double(n_index) / t_index;
  state.counters["shadow_updates_per_s"] = double(n_shadow) / t_shadow;
  state.counters["x_object_shadow"] = (t_shadow / double(n_shadow)) / per_update;
  state.counters["linear_updates_per_s"] = double(n_linear) / t_linear;
  state.counters["speedup_vs_linear"] = (t_linear / double(n_linear)) / per_update;
  state.counters["peak_gflops"] = peak_flops() * 1e-9;
  state.counters["x_floor"] = per_update / (kFlopsPerUpdate / peak_flops());
  state.counters["probes"] = double(w.probe_count());
}
BENCHMARK(BM_ObjectUpdates)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StreamCell(benchmark::State& state) {
  const bool worker = state.range(0) != 0;
  BenchWorld& bw = shared_world();
  if (bw.bytes.empty()) {
    state.SkipWithError("could not build the benchmark world");
    return;
  }
  // Budget for about one quarter of the map: alternating between opposite corners streams
  // every cell of each quarter in and out.
  rt::WorldOptions o;
  o.atlas_blocks = 1;
  o.worker_thread = worker;
  o.budget_bytes = rt::VolumeAtlas::bytes_for(1) + std::uint64_t{4} * std::uint64_t{2048} * std::uint64_t{16 + 24 + 8 + 16} + 4096;  // 4 cells of 16 x 16 x 8 probes
  auto r = rt::World::from_memory(bw.bytes, o);
  if (!r) {
    state.SkipWithError(r.error().message.c_str());
    return;
  }
  rt::World& w = **r;
  std::vector<std::byte> src(8 << 20), dst(8 << 20);
  std::memset(src.data(), 1, src.size());
  double t_stream = 0, t_copy = 0;
  std::uint64_t bytes_streamed = 0;
  bool flip = false;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    const auto before = w.streaming().stats();
    const glm::vec3 cam = flip ? glm::vec3(0.0f, 4.0f, 0.0f) : glm::vec3(64.0f, 4.0f, 64.0f);
    flip = !flip;
    auto t = Clock::now();
    w.update(cam, 24.0f);
    w.wait_idle();
    t_stream += seconds_since(t);
    const auto after = w.streaming().stats();
    std::uint64_t loaded = 0;
    for (auto c : w.streaming().resident_cells()) loaded += w.streaming().footprint(c).bytes;
    if (after.loads > before.loads) {
      bytes_streamed += loaded;
      const std::size_t n = std::min<std::size_t>(loaded, src.size());
      t = Clock::now();
      std::memcpy(dst.data(), src.data(), n);
      benchmark::ClobberMemory();
      t_copy += seconds_since(t) * double(loaded) / double(n);
    }
  }
  state.counters["MB_per_s"] = double(bytes_streamed) / t_stream * 1e-6;
  state.counters["memcpy_MB_per_s"] = double(bytes_streamed) / t_copy * 1e-6;
  state.counters["x_memcpy"] = t_stream / t_copy;
  state.counters["cells_loaded"] = double(w.streaming().stats().loads);
}
// Arg 1: loads on the worker thread (what an engine gets); 0: inline, the load work alone.
BENCHMARK(BM_StreamCell)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Sample(benchmark::State& state) {
  rt::World* const world = shared_world_or_skip(state);
  if (!world) return;
  rt::World& w = *world;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> ux(0.0f, 64.0f), uy(0.0f, 8.0f);
  std::vector<glm::vec3> pts(4096);
  for (auto& p : pts) p = {ux(rng), uy(rng), ux(rng)};
  double t_on = 0, t_off = 0;
  std::uint64_t n = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    glm::vec3 acc(0.0f);
    auto t = Clock::now();
    for (const auto& p : pts) acc += w.irradiance(p, {0, 1, 0}).value();
    t_on += seconds_since(t);
    t = Clock::now();
    for (const auto& p : pts) acc += w.irradiance(p, {0, 1, 0}, {false}).value();
    t_off += seconds_since(t);
    n += pts.size();
    benchmark::DoNotOptimize(acc);
  }
  state.counters["points_per_s"] = double(n) / t_on;
  state.counters["x_no_occlusion"] = t_on / t_off;
}
BENCHMARK(BM_Sample)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
