// overcast play FILE.ovc --scene SCENE.gltf -o DIR (--camera-path PATH.csv | --camera ...
//   [--frames N]) [--fps F] [--size WxH] [--backend vulkan|cpu|auto] [--radius M] [--budget SIZE]
//   [--gpu-budget SIZE] [--slot-probes N] [--upload-cap SIZE] [--features LIST] [--no-host-import] [--exr]
//   [--no-mp4] [--json]
// Plays the level as an engine does (tools_play.hpp): frame_NNNN.png (or .exr) in DIR and
// DIR/stats.json, one object per frame. Exit 0 ok, 1 no Vulkan device / a file not written,
// 2 bad input.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "render_options.hpp"
#include "tools_budget.hpp"
#include "tools_gpu_audit.hpp"
#include "play_folder.hpp"

#include <overcast/baker/scene.hpp>
#include <overcast/format/container.hpp>
#include <overcast/render/image_io.hpp>
#include <overcast/backends/open_renderer.hpp>

namespace overcast::cli {
namespace {

constexpr const char* kCommand = "play";

struct PlayArgs {
  std::string file, scene, output, camera_path, backend = "vulkan", features = "all";
  std::string budget, gpu_budget = "64MiB", upload_cap;
  std::vector<float> camera;
  ImageSize size{320, 180};
  std::uint32_t frames = 0;
  std::uint32_t slot_probes = render::ResidencyOptions{}.slot_probes;
  float fps = 30.0f, radius = 48.0f;
  bool exr = false, json = false, no_mp4 = false, any_scene = false, no_host_import = false;
};

int fail(int code, const std::string& message) {
  print_error(kCommand, message);
  return code;
}

int run_play(const PlayArgs& a) {
  // The camera: a path, or one fixed camera for --frames frames.
  std::vector<tools::PlayCamera> path;
  if (a.camera_path.empty() == a.camera.empty()) return fail(kExitBadInput, "give --camera-path or --camera (one of them)");
  if (!a.camera_path.empty()) {
    bool ok = false;
    const std::string text = read_text(a.camera_path, ok);
    if (!ok) return fail(kExitBadInput, a.camera_path + ": cannot read the camera path");
    auto p = tools::parse_play_path(text, a.camera_path);
    if (!p) return fail(kExitBadInput, format::to_string(p.error()));
    path = std::move(*p);
    if (a.frames > path.size()) {
      return fail(kExitBadInput, "--frames " + std::to_string(a.frames) + " is more than the path's " +
                                     std::to_string(path.size()) + " rows");
    }
    if (a.frames > 0) path.resize(a.frames);
  } else {
    tools::PlayCamera c{{a.camera[0], a.camera[1], a.camera[2]}, {a.camera[3], a.camera[4], a.camera[5]},
                        {a.camera[6], a.camera[7], a.camera[8]}};
    if (c.eye == c.target) return fail(kExitBadInput, "--camera: the target is the eye");
    path.assign(a.frames == 0 ? 1 : a.frames, c);
  }
  tools::PlayOptions po;
  po.fps = a.fps;
  po.radius = a.radius;
  po.fovy_degrees = a.camera.empty() ? 60.0f : a.camera[9];
  po.request.width = a.size.width;
  po.request.height = a.size.height;
  po.request.features = render::Features::parse(a.features).value();  // checked by the option
  auto gpu = tools::parse_byte_size(a.gpu_budget);
  if (!gpu) return fail(kExitBadInput, "--gpu-budget: " + gpu.error().message);
  po.gpu_budget_bytes = *gpu;
  po.residency.slot_probes = a.slot_probes;
  if (!a.upload_cap.empty()) {
    auto cap = tools::parse_byte_size(a.upload_cap);
    if (!cap) return fail(kExitBadInput, "--upload-cap: " + cap.error().message);
    po.residency.upload_bytes_per_frame = *cap;
  }
  runtime::WorldOptions wo;
  wo.worker_thread = false;  // loads finish inside update(): the same frames on every run
  if (!a.budget.empty()) {
    auto b = tools::parse_byte_size(a.budget);
    if (!b) return fail(kExitBadInput, "--budget: " + b.error().message);
    wo.budget_bytes = *b;
  }
  auto world = runtime::World::open(a.file, wo);
  if (!world) return fail(exit_code(world.error().code, Stage::kReading), world.error().message);
  auto bake = tools::open_bake(a.file);
  if (!bake) return fail(exit_code(bake.error().code, Stage::kReading), a.file + ": " + format::to_string(bake.error()));
  auto gltf = baker::load_gltf(a.scene, {.drop_degenerate_triangles = true});
  if (!gltf) return fail(exit_code(gltf.error().code, Stage::kReading), error_text(gltf.error()));
  if (const int code = accept_scene(kCommand, (*bake)->view.metadata_json, a.file, a.scene, gltf->source_hash, a.any_scene); code != kExitOk) {
    return code;
  }

  backends::BackendOptions bo;
  bo.backend = *backends::parse_backend(a.backend);  // CLI11 has checked it: vulkan, cpu or auto
  bo.host_import = !a.no_host_import;
  auto opened = backends::open_renderer(bo);
  if (!opened) return fail(exit_code(opened.error().code, Stage::kReading), opened.error().message + " (--backend cpu renders without Vulkan)");
  std::unique_ptr<render::Renderer> renderer = std::move(opened->renderer);
  auto player = tools::Player::create(**world, *bake, *gltf, *renderer, po);
  if (!player) return fail(kExitBadInput, a.file + " with " + a.scene + ": " + player.error().message);

  PlayFolderOptions fo;
  fo.level = a.file;
  fo.scene = a.scene;
  fo.output = a.output;
  fo.fps = a.fps;
  fo.exr = a.exr;
  fo.mp4 = !a.no_mp4;
  fo.mp4_off_reason = "--no-mp4";
  fo.progress = !a.json;
  PlayFolderResult played;
  if (const int code = play_to_folder(kCommand, **player, *renderer, path, fo, played); code != kExitOk) return code;
  const std::string& stats = played.stats_text;
  const nlohmann::json& frames = played.stats["per_frame"];
  const bool has_video = played.video;
  const std::string& video_note = played.video_note;
  if (a.json) {
    std::printf("%s", stats.c_str());
  } else {
    std::uint64_t uploaded = 0, evaluations = 0;
    for (const auto& f : frames) {
      uploaded += f["uploaded_bytes"].get<std::uint64_t>();
      evaluations += f["atlas_evaluations"].get<std::uint64_t>();
    }
    std::printf("%s: %zu frames at %g fps (%s), %zu dynamic object%s, %llu atlas evaluations, %llu probe bytes uploaded\n",
                a.output.c_str(), frames.size(), static_cast<double>(a.fps), renderer->stats().backend.c_str(),
                (*player)->dynamic_objects(), (*player)->dynamic_objects() == 1 ? "" : "s", static_cast<unsigned long long>(evaluations),
                static_cast<unsigned long long>(uploaded));
    if (!opened->fallback_reason.empty()) std::printf("  (Vulkan unavailable: %s)\n", opened->fallback_reason.c_str());
    if (has_video) {
      std::printf("video: %s\n", (std::filesystem::path(a.output) / "play.mp4").string().c_str());
    } else {
      std::printf("video: none (%s)\n", video_note.c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void register_play(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "play", "Stream a level into a renderer along a camera path (PNG frames, an MP4 with ffmpeg)", run_play);
  sub->add_option("file", args->file, "the .ovc bake")->required();
  sub->add_option("--scene", args->scene, "the glTF scene the bake was made from")->required();
  add_any_scene_flag(*sub, args->any_scene);
  sub->add_option("-o,--output", args->output, "folder for frame_NNNN.png (or .exr), play.mp4, stats.json and stats.svg")->required();
  sub->add_option("--camera-path", args->camera_path, "CSV: x,y,z rows (looking along the path) or x,y,z,tx,ty,tz rows, one per frame");
  add_number_list_option(*sub, "--camera", args->camera, 10, "ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees: one fixed camera");
  sub->add_option("--frames", args->frames, "frames to play (default: every path row; 1 with --camera)")
      ->check(CLI::Range(1u, 100000u));
  sub->add_option("--fps", args->fps, "frames per second of the animation clock (default 30)")->check(kPositiveFinite);
  add_size_option(*sub, args->size, "one image a frame, hundreds a run");
  sub->add_option("--backend", args->backend, "vulkan (default), cpu or auto (Vulkan, else the CPU)")
      ->check(CLI::IsMember({"vulkan", "cpu", "auto"}));
  sub->add_flag("--no-host-import", args->no_host_import,
                "copy through staging buffers instead of importing mapped memory (VK_EXT_external_memory_host): "
                "the vertex records then stream through a pool under the GPU budget");
  sub->add_option("--radius", args->radius, "metres around the camera whose cells stream in (default 48)")
      ->check(kPositiveFinite);
  sub->add_option("--budget", args->budget, "the World's CPU budget, e.g. 64MiB (default: unlimited)");
  sub->add_option("--gpu-budget", args->gpu_budget, "the renderer's device memory for lighting: the object atlas, the probe pool and the vertex-record pool (render::plan_gpu_budget), e.g. 16MiB (default 64MiB)");
  sub->add_option("--slot-probes", args->slot_probes, "probes per slot of the GPU probe pool")
      ->capture_default_str()
      ->check(CLI::Range(1u, 65536u));
  sub->add_option("--upload-cap", args->upload_cap, "probe bytes uploaded per frame at most (default: unlimited)");
  add_features_option(*sub, args->features);
  sub->add_flag("--exr", args->exr, "write linear EXR frames instead of PNG (no MP4 then)");
  sub->add_flag("--no-mp4", args->no_mp4, "do not encode play.mp4 (written by default when ffmpeg is on PATH)");
  add_json_flag(*sub, args->json, "print the per-frame stats as JSON");
  exit_codes_footer(*sub, "2 also for a --scene other than the baked one (unless --any-scene) and a GPU budget below the level's fixed GPU bytes");
}

}  // namespace overcast::cli
