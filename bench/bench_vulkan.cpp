// Vulkan backend benchmarks (lavapipe on CI machines; any GPU when present).
//  BM_FrameOverhead: frame time at 1280x720 of the full pipeline (masking, per-pixel dominant
//    light with deringing, hybrid vertex luminance, two screen-space cones, sun) against a plain
//    SH3-irradiance shader (every feature off) on the same scene, the same renderer, alternating
//    in each iteration. ratio_full_over_plain = t_full / t_plain (the talk's features' overhead).
//    Times are submit-to-fence (G-buffer + shading + read-back), not the host copy of the image.
//  BM_Upload: set_scene of a 1M-triangle mesh with VK_EXT_external_memory_host import against the
//    staging-copy path. ratio_staging_over_import = t_staging / t_import (> 1: import is faster).
#include <benchmark/benchmark.h>

#include <cstdio>

#if __has_include("overcast/vulkan/vulkan_backend.hpp")  // absent with -DOVERCAST_VULKAN=OFF

#include "../tests/vulkan/test_scenes.hpp"
#include "overcast/vulkan/vulkan_backend.hpp"

namespace {

using namespace overcast::vulkan;

std::unique_ptr<Renderer> make(bool host_import) {
  VulkanOptions o;
  o.host_import = host_import;
  auto r = make_vulkan_renderer(o);
  if (!r) return nullptr;
  return std::move(*r);
}

void BM_FrameOverhead(benchmark::State& state) {
  auto r = make(true);
  if (!r) {
    state.SkipWithError("no Vulkan device");
    return;
  }
  const Scene scene = test::showcase_scene();
  if (!r->set_scene(scene).ok()) {
    state.SkipWithError("set_scene failed");
    return;
  }
  RenderRequest full;
  full.camera = test::showcase_camera();
  full.width = 1280;
  full.height = 720;
  RenderRequest plain = full;
  plain.features = Features::none();
  (void)r->render(full);  // warm-up: first-use allocations and pipeline compilation
  (void)r->render(plain);
  double t_full = 0.0, t_plain = 0.0;
  for (auto _ : state) {
    auto a = r->render(full);
    t_full += r->stats().frame_ms;
    auto b = r->render(plain);
    t_plain += r->stats().frame_ms;
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["full_ms"] = t_full / n;
  state.counters["plain_ms"] = t_plain / n;
  state.counters["ratio_full_over_plain"] = t_full / t_plain;
  state.SetLabel(r->stats().device_name);
}
BENCHMARK(BM_FrameOverhead)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_Upload(benchmark::State& state) {
  auto imported = make(true), staged = make(false);
  if (!imported || !staged) {
    state.SkipWithError("no Vulkan device");
    return;
  }
  Scene scene;
  Mesh m;
  test::add_sphere(m, {0, 0, 0}, 1.0f, 500, 1000);  // ~1M triangles, ~500k vertices
  scene.meshes = {m};
  scene.lighting.boxes = {test::box_around({-1, -1, -1}, {1, 1, 1})};
  double t_import = 0.0, t_staging = 0.0;
  for (auto _ : state) {
    if (!imported->set_scene(scene).ok() || !staged->set_scene(scene).ok()) {
      state.SkipWithError("set_scene failed");
      return;
    }
    t_import += imported->stats().upload_ms;
    t_staging += staged->stats().upload_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["import_ms"] = t_import / n;
  state.counters["staging_ms"] = t_staging / n;
  state.counters["ratio_staging_over_import"] = t_staging / t_import;
  state.counters["MB"] = static_cast<double>(imported->stats().uploaded_bytes) / 1e6;
  state.SetLabel(imported->stats().upload_path + " vs " + staged->stats().upload_path);
}
BENCHMARK(BM_Upload)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
#endif

BENCHMARK_MAIN();
