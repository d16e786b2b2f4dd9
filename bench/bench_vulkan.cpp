// Vulkan backend benchmarks (lavapipe on CI machines; any GPU when present).
//  BM_FrameOverhead: frame time at 1280x720 of the full pipeline (masking, per-pixel dominant
//    light with deringing, hybrid vertex luminance, two screen-space cones, sun) against a plain
//    SH3-irradiance shader (every feature off) on the same scene, the same renderer, alternating
//    in each iteration. ratio_full_over_plain = t_full / t_plain (the talk's features' overhead).
//    Times are submit-to-fence (G-buffer + shading + read-back), not the host copy of the image.
//  BM_PerPixelProbes: the same scene and view at 1280x720 with every mesh lit per pixel from the
//    probes (static geometry: a kd-tree query and the runtime's weights per pixel) against the
//    same meshes lit through their atlas blocks (cached: no block is re-evaluated between frames).
//    ratio_per_pixel_over_atlas = t_per_pixel / t_atlas.
//  BM_Upload: set_scene of a 1M-triangle mesh with VK_EXT_external_memory_host import against the
//    staging-copy path. ratio_staging_over_import = t_staging / t_import (> 1: import is faster).
//  BM_LuminanceSection: a 16 MiB kVertexLuminance section (4M records) in a memory-mapped
//    container given to set_scene in place: host import vs forced staging, and the path
//    `overcast render` took before (codec-decode every record to floats on the CPU, 2x the bytes,
//    then stage). ratio_staging_over_import, ratio_cpu_decode_over_import (decode + staged upload
//    of the 32 MiB of floats, relative to the import).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#if __has_include("overcast/vulkan/vulkan_backend.hpp")  // absent with -DOVERCAST_VULKAN=OFF

#include "../tests/render/test_scenes.hpp"
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>

namespace {

using namespace overcast::vulkan;
using namespace overcast::render;

std::unique_ptr<Renderer> make(bool host_import) {
  VulkanOptions o;
  o.host_import = host_import;
  auto r = make_vulkan_renderer(o);
  if (!r) return nullptr;
  return std::move(*r);
}

// Two renderers, host import on or off for each; both null, with the benchmark marked skipped,
// when there is no Vulkan device.
std::pair<std::unique_ptr<Renderer>, std::unique_ptr<Renderer>> renderers_or_skip(
    benchmark::State& state, bool a_import, bool b_import) {
  auto a = make(a_import), b = make(b_import);
  if (a && b) return {std::move(a), std::move(b)};
  state.SkipWithError("no Vulkan device");
  return {};
}

// Mean frame times (ms) of two renderers timed alternately in every iteration.
struct AlternatingFrames {
  double a_ms = 0.0, b_ms = 0.0;
  double a_atlas_evaluations = 0.0;  // per frame of `a`
};

// One warm-up frame each (first-use allocations, pipeline compilation, the atlas blocks' one
// evaluation), then `a` renders `qa` and `b` renders `qb` in turn in every iteration.
AlternatingFrames time_alternating(benchmark::State& state, Renderer& a, const RenderRequest& qa,
                                   Renderer& b, const RenderRequest& qb) {
  (void)a.render(qa);
  (void)b.render(qb);
  AlternatingFrames t;
  std::uint64_t evaluations = 0;
  for (auto _ : state) {
    auto ia = a.render(qa);
    t.a_ms += a.stats().frame_ms;
    evaluations += a.stats().atlas_evaluations;
    auto ib = b.render(qb);
    t.b_ms += b.stats().frame_ms;
    benchmark::DoNotOptimize(ia);
    benchmark::DoNotOptimize(ib);
  }
  const double n = static_cast<double>(state.iterations());
  t.a_ms /= n;
  t.b_ms /= n;
  t.a_atlas_evaluations = static_cast<double>(evaluations) / n;
  return t;
}

// set_scene of `scene` on both renderers, each one's upload time added to its total; false, with
// the benchmark marked skipped, when either fails.
bool upload_both(benchmark::State& state, Renderer& imported, Renderer& staged, const Scene& scene,
                 double& t_import, double& t_staging) {
  if (!imported.set_scene(scene).ok() || !staged.set_scene(scene).ok()) {
    state.SkipWithError("set_scene failed");
    return false;
  }
  t_import += imported.stats().upload_ms;
  t_staging += staged.stats().upload_ms;
  return true;
}

void BM_FrameOverhead(benchmark::State& state) {
  auto r = make(true);
  if (!r) return state.SkipWithError("no Vulkan device");
  const Scene scene = test::showcase_scene();
  if (!r->set_scene(scene).ok()) {
    state.SkipWithError("set_scene failed");
    return;
  }
  const RenderRequest full = test::showcase_request(1280, 720);
  RenderRequest plain = full;
  plain.features = Features::none();
  const AlternatingFrames t = time_alternating(state, *r, full, *r, plain);
  state.counters["full_ms"] = t.a_ms;
  state.counters["plain_ms"] = t.b_ms;
  state.counters["ratio_full_over_plain"] = t.a_ms / t.b_ms;
  state.SetLabel(r->stats().device_name);
}
BENCHMARK(BM_FrameOverhead)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_PerPixelProbes(benchmark::State& state) {
  auto [atlas_r, pixel_r] = renderers_or_skip(state, true, true);
  if (!atlas_r) return;
  const Scene atlas_scene = test::showcase_scene();
  Scene pixel_scene = atlas_scene;
  for (Mesh& m : pixel_scene.meshes) m.per_pixel_probes = true;
  if (!atlas_r->set_scene(atlas_scene).ok() || !pixel_r->set_scene(pixel_scene).ok()) {
    state.SkipWithError("set_scene failed");
    return;
  }
  const RenderRequest req = test::showcase_request(1280, 720);
  const AlternatingFrames t = time_alternating(state, *atlas_r, req, *pixel_r, req);
  state.counters["atlas_ms"] = t.a_ms;
  state.counters["per_pixel_ms"] = t.b_ms;
  state.counters["ratio_per_pixel_over_atlas"] = t.b_ms / t.a_ms;
  state.counters["atlas_evaluations_per_frame"] = t.a_atlas_evaluations;
  state.SetLabel(atlas_r->stats().device_name);
}
BENCHMARK(BM_PerPixelProbes)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_Upload(benchmark::State& state) {
  auto [imported, staged] = renderers_or_skip(state, true, false);
  if (!imported) return;
  Scene scene;
  Mesh m;
  test::add_sphere(m, {0, 0, 0}, 1.0f, 500, 1000);  // ~1M triangles, ~500k vertices
  scene.meshes = {m};
  scene.lighting.boxes = {test::box_around({-1, -1, -1}, {1, 1, 1})};
  double t_import = 0.0, t_staging = 0.0;
  for (auto _ : state) {
    if (!upload_both(state, *imported, *staged, scene, t_import, t_staging)) return;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["import_ms"] = t_import / n;
  state.counters["staging_ms"] = t_staging / n;
  state.counters["ratio_staging_over_import"] = t_staging / t_import;
  state.counters["MB"] = static_cast<double>(imported->stats().uploaded_bytes) / 1e6;
  state.SetLabel(imported->stats().upload_path + " vs " + staged->stats().upload_path);
}
BENCHMARK(BM_Upload)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_LuminanceSection(benchmark::State& state) {
  auto [imported, staged] = renderers_or_skip(state, true, false);
  if (!imported) return;
  constexpr std::size_t kRecords = std::size_t{1} << 22;
  overcast::format::SectionInput sec;
  sec.type = static_cast<std::uint32_t>(overcast::format::SectionType::kVertexLuminance);
  sec.record_size = 4;
  sec.record_count = kRecords;
  sec.data.resize(kRecords * 4);
  for (std::size_t i = 0; i < kRecords; ++i) {
    const std::uint32_t bits = static_cast<std::uint32_t>(i * 2654435761u);
    std::memcpy(sec.data.data() + 4 * i, &bits, 4);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "overcast_bench_luminance.ovc").string();
  const std::vector<overcast::format::SectionInput> sections{sec};
  if (!overcast::format::write_container_file(path, sections).ok()) {
    state.SkipWithError("cannot write the container");
    return;
  }
  auto file = overcast::format::Container::open(path);
  if (!file) {
    state.SkipWithError("cannot map the container");
    return;
  }
  auto view = file->view(*file->find(overcast::format::SectionType::kVertexLuminance));
  const std::span<const overcast::codec::VertexLuminanceRecord> records(
      reinterpret_cast<const overcast::codec::VertexLuminanceRecord*>(view->data()), kRecords);
  // One mesh using the section's first records; the whole section is what set_scene uploads.
  Scene scene;
  Mesh m;
  test::add_floor(m, 1.0f, 0.0f, 2);
  m.luminance_first = 0;
  scene.meshes = {m};
  scene.lighting.boxes = {test::box_around({-1, -1, -1}, {1, 1, 1})};
  scene.luminance_records = records;
  scene.luminance_mapping = file->bytes();
  // The previous path: floats for every record, staged (a mesh with as many vertices).
  Scene old;
  Mesh big;
  big.positions.assign(kRecords, glm::vec3(0.0f));
  big.normals.assign(kRecords, glm::vec3(0.0f, 1.0f, 0.0f));
  big.indices = {0, 1, 2};
  old.meshes = {big};
  old.lighting.boxes = scene.lighting.boxes;
  double t_import = 0.0, t_staging = 0.0, t_old = 0.0, t_old_positions = 0.0;
  std::string staged_path;
  for (auto _ : state) {
    if (!upload_both(state, *imported, *staged, scene, t_import, t_staging)) return;
    staged_path = staged->stats().luminance_path;
    // Without luminance first (the positions/normals cost), then with the decoded floats: the
    // difference is the old path's luminance cost.
    old.meshes[0].vertex_luminance.clear();
    if (!staged->set_scene(old).ok()) return state.SkipWithError("set_scene failed");
    t_old_positions += staged->stats().upload_ms;
    const auto start = std::chrono::steady_clock::now();
    old.meshes[0].vertex_luminance.resize(kRecords);
    for (std::size_t i = 0; i < kRecords; ++i)
      old.meshes[0].vertex_luminance[i] = overcast::codec::decode_vertex_luminance(records[i]);
    const double decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!staged->set_scene(old).ok()) return state.SkipWithError("set_scene failed");
    t_old += decode_ms + staged->stats().upload_ms;
  }
  const double n = static_cast<double>(state.iterations());
  const double old_lum = (t_old - t_old_positions) / n;
  state.counters["import_ms"] = t_import / n;
  state.counters["staging_ms"] = t_staging / n;
  state.counters["cpu_decode_ms"] = old_lum;
  state.counters["ratio_staging_over_import"] = t_staging / t_import;
  state.counters["ratio_cpu_decode_over_import"] = old_lum / (t_import / n);
  state.SetLabel(imported->stats().luminance_path + " vs " + staged_path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_LuminanceSection)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
#endif

BENCHMARK_MAIN();
