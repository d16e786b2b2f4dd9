// The demo's frame through streaming against the fully resident frame (issue 22): the demo scene
// (tools/overcast/demo_scene.cpp, its crate sliding) baked as `overcast demo` bakes it, then two
// Vulkan renderers (lavapipe on CI machines) at 1280x720 along the demo's fly-through path:
//  - resident: the whole level given once (build_render_scene over the mapped file, every probe
//    and vertex record), the crate's box and geometry moved each frame as play moves them
//    (update_scene), the renderer evaluating its own atlas;
//  - streaming: tools::Player, the engine loop of `overcast play` (World::update, the World's
//    atlas, the probe residency under a 64 MiB GPU budget, update_scene with the frame's
//    changes), radius 16 m.
// Alternating frame by frame in each iteration. Counters: resident_ms, streaming_ms (the GPU
// frame, submit to fence), ratio_streaming_over_resident (<= 1: streaming is no slower), and
// streaming_loop_ms / resident_loop_ms, the whole frame on the host (streaming, uploads, render).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#if __has_include("overcast/vulkan/vulkan_backend.hpp")  // absent with -DOVERCAST_VULKAN=OFF

#include <unistd.h>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>

#include "demo_scene.hpp"
#include "render_scene.hpp"
#include "tools_play.hpp"

namespace {

using namespace overcast;

struct DemoLevel {
  std::string ovc, gltf;
  std::vector<tools::PlayCamera> path;
};

// The demo's scene and bake (its settings), written once to a temporary folder.
const DemoLevel* demo_level() {
  static DemoLevel* level = [] {
    auto* l = new DemoLevel();
    const auto dir = std::filesystem::temp_directory_path() / ("overcast_bench_play_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    l->gltf = (dir / "demo_scene.gltf").string();
    l->ovc = (dir / "demo.ovc").string();
    const tools::DemoScene demo = tools::make_demo_scene();
    if (!baker::save_gltf(demo.scene, l->gltf, tools::demo_save_options(demo)).ok()) return static_cast<DemoLevel*>(nullptr);
    auto scene = baker::load_gltf(l->gltf);
    if (!scene) return static_cast<DemoLevel*>(nullptr);
    auto bake = baker::bake(*scene, baker::Sky::cie_overcast(1.0f), tools::demo_bake_settings());
    if (!bake || !baker::write_bake(l->ovc, *bake).ok()) return static_cast<DemoLevel*>(nullptr);
    for (const auto& [eye, target] : demo.fly) l->path.push_back({eye, target, glm::vec3(0, 1, 0)});
    return l;
  }();
  return level;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

void BM_DemoFrameStreamingVsResident(benchmark::State& state) {
  const DemoLevel* level = demo_level();
  if (level == nullptr) return state.SkipWithError("the demo level could not be baked");
  auto ra = vulkan::make_vulkan_renderer({});
  auto rb = vulkan::make_vulkan_renderer({});
  if (!ra || !rb) return state.SkipWithError("no Vulkan device");
  auto gltf = baker::load_gltf(level->gltf, {.drop_degenerate_triangles = true});
  auto bake = tools::open_bake(level->ovc);
  runtime::WorldOptions wo;
  wo.worker_thread = false;
  auto world = runtime::World::open(level->ovc, wo);
  if (!gltf || !bake || !world) return state.SkipWithError("the demo level does not open");
  // Resident: the whole file's records, the crate moved by hand as play moves it.
  auto built = tools::build_render_scene(*bake, *gltf, tools::ProbeLighting::kPerPixel);
  if (!built) return state.SkipWithError("build_render_scene failed");
  render::Scene& whole = built->scene;
  if (!(*ra)->set_scene(whole).ok()) return state.SkipWithError("set_scene failed");
  // Streaming: the engine loop.
  tools::PlayOptions po;
  po.radius = 16.0f;
  po.request.width = 1280;
  po.request.height = 720;
  auto player = tools::Player::create(**world, *bake, *gltf, **rb, po);
  if (!player) return state.SkipWithError(player.error().message.c_str());
  render::RenderRequest req = po.request;
  const auto& path = level->path;
  double resident_ms = 0, streaming_ms = 0, resident_loop = 0, streaming_loop = 0;
  std::uint64_t frames = 0;
  render::Image image;
  std::uint32_t index = 0;
  // One warm-up frame each (pipeline compilation, first uploads).
  (void)(*player)->frame(index, path[0], image);
  (void)(*ra)->render(req);
  for (auto _ : state) {
    for (std::size_t i = 1; i < path.size(); ++i, ++frames) {
      ++index;
      const tools::PlayCamera& cam = path[i];
      auto t0 = std::chrono::steady_clock::now();
      auto f = (*player)->frame(index, cam, image);
      streaming_loop += ms_since(t0);
      if (!f) return state.SkipWithError(f.error().message.c_str());
      streaming_ms += f->frame_ms;
      // The resident renderer: the crate where play put it, then the same view.
      t0 = std::chrono::steady_clock::now();
      render::SceneChanges changes;
      for (const auto& [dynamic, mesh] : built->dynamic_render_mesh) {
        const baker::MeshInstance& rest = gltf->dynamic_meshes[dynamic];
        const glm::mat4 motion(gltf->animation.motion(rest.gltf_node, f->time));
        render::Mesh& m = whole.meshes[mesh];
        whole.lighting.boxes[m.atlas_box] = tools::place_dynamic_mesh(m, rest, motion);
        changes.moved_meshes.push_back(static_cast<std::uint32_t>(mesh));
        changes.boxes.push_back(m.atlas_box);
      }
      if (!(*ra)->update_scene(whole, changes).ok()) return state.SkipWithError("update_scene failed");
      req.camera.eye = cam.eye;
      req.camera.target = cam.target;
      auto img = (*ra)->render(req);
      resident_loop += ms_since(t0);
      if (!img) return state.SkipWithError(img.error().message.c_str());
      resident_ms += (*ra)->stats().frame_ms;
      benchmark::DoNotOptimize(img);
    }
  }
  const double n = static_cast<double>(frames);
  state.counters["resident_ms"] = resident_ms / n;
  state.counters["streaming_ms"] = streaming_ms / n;
  state.counters["ratio_streaming_over_resident"] = streaming_ms / resident_ms;
  state.counters["resident_loop_ms"] = resident_loop / n;
  state.counters["streaming_loop_ms"] = streaming_loop / n;
  state.counters["ratio_loop_streaming_over_resident"] = streaming_loop / resident_loop;
  state.SetLabel((*rb)->stats().device_name);
}
BENCHMARK(BM_DemoFrameStreamingVsResident)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

#else
static void BM_NoVulkan(benchmark::State& state) { state.SkipWithError("built without Vulkan"); }
BENCHMARK(BM_NoVulkan);
#endif

BENCHMARK_MAIN();
