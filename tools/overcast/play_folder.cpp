#include "play_folder.hpp"

#include <cstdio>
#include <filesystem>

#include <overcast/format/container.hpp>
#include <overcast/render/image_io.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "tools_gpu_audit.hpp"
#include "tools_report.hpp"
#include "tools_svg.hpp"
#include "tools_video.hpp"

namespace overcast::cli {

nlohmann::json play_frame_json(const tools::PlayFrame& f, const std::string& image) {
  return {{"frame", f.index}, {"time", f.time}, {"image", image},
          {"eye", {f.camera.eye.x, f.camera.eye.y, f.camera.eye.z}},
          {"target", {f.camera.target.x, f.camera.target.y, f.camera.target.z}},
          {"cpu_resident_bytes", f.cpu_resident_bytes}, {"gpu_pool_bytes", f.gpu_pool_bytes},
          {"gpu_slots_used", f.gpu_slots_used}, {"gpu_used_bytes", f.gpu_used_bytes}, {"uploaded_bytes", f.uploaded_bytes},
          {"luminance_uploaded_bytes", f.luminance_uploaded_bytes},
          {"cells_resident", f.cells_resident}, {"cells_loaded", f.cells_loaded}, {"cells_evicted", f.cells_evicted},
          {"cells_missed", f.cells_missed}, {"cells_mirrored", f.cells_mirrored},
          {"cells_gpu_waiting", f.cells_gpu_waiting}, {"objects_moved", f.objects_moved},
          {"atlas_evaluations", f.atlas_evaluations}, {"scene_updated", f.scene_updated},
          {"device_uploaded_bytes", f.device_uploaded_bytes}, {"gpu_probe_bytes", f.gpu_probe_bytes},
          {"gpu_atlas_bytes", f.gpu_atlas_bytes}, {"gpu_luminance_bytes", f.gpu_luminance_bytes},
          {"luminance_pool_bytes", f.luminance_pool_bytes}, {"luminance_used_bytes", f.luminance_used_bytes},
          {"meshes_mirrored", f.meshes_mirrored}, {"meshes_gpu_waiting", f.meshes_gpu_waiting},
          {"atlas_upload_bytes", f.atlas_upload_bytes}, {"frame_ms", f.frame_ms}};
}

int play_to_folder(const char* command, tools::Player& player, render::Renderer& renderer,
                   std::span<const tools::PlayCamera> path, const PlayFolderOptions& o, PlayFolderResult& out) {
  const auto fail = [&](int code, const std::string& message) {
    print_error(command, message);
    return code;
  };
  std::error_code ec;
  std::filesystem::create_directories(o.output, ec);
  if (ec) return fail(kExitFailure, o.output + ": cannot create the folder (" + ec.message() + ")");
  nlohmann::json frames = nlohmann::json::array();
  Progress progress(o.progress);
  render::Image image;
  for (std::uint32_t i = 0; i < path.size(); ++i) {
    auto f = player.frame(i, path[i], image);
    if (!f) return fail(kExitBadInput, format::to_string(f.error()));
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04u.%s", i, o.exr ? "exr" : "png");
    const std::string file = (std::filesystem::path(o.output) / name).string();
    if (auto ok = render::write_image(file, image); !ok) return fail(exit_code(ok.error().code, Stage::kWriting), ok.error().message);
    frames.push_back(play_frame_json(*f, name));
    progress.update(command, static_cast<double>(i + 1) / static_cast<double>(path.size()));
  }
  progress.finish();
  // The MP4 beside the frames, when Debian's ffmpeg is there (PNG frames only).
  nlohmann::json video = nullptr;
  if (!o.mp4) {
    out.video_note = o.mp4_off_reason;
  } else if (o.exr) {
    out.video_note = "EXR frames (no MP4)";
  } else if (const std::string ffmpeg = tools::find_ffmpeg(); ffmpeg.empty()) {
    out.video_note = "no ffmpeg on PATH (tools/bootstrap.sh installs it)";
  } else {
    const std::string mp4 = (std::filesystem::path(o.output) / "play.mp4").string();
    if (auto ok = tools::encode_mp4(ffmpeg, o.output, static_cast<std::uint32_t>(frames.size()), o.fps, mp4); !ok) {
      return fail(kExitFailure, ok.error().message);
    }
    video = "play.mp4";
    out.video = true;
  }
  out.stats = {{"level", o.level}, {"scene", o.scene}, {"frames", frames.size()}, {"fps", o.fps}, {"video", video},
               {"backend", renderer.stats().backend}, {"dynamic_objects", player.dynamic_objects()},
               {"gpu", tools::gpu_plan_json(player.gpu_plan())}, {"per_frame", frames}};
  out.stats_text = out.stats.dump(2) + "\n";
  const std::string stats_path = (std::filesystem::path(o.output) / "stats.json").string();
  if (auto ok = format::write_file_atomic(stats_path, std::as_bytes(std::span(out.stats_text.data(), out.stats_text.size()))); !ok) {
    return fail(kExitFailure, stats_path + ": " + format::to_string(ok.error()));
  }
  // The same stats as a chart (what `overcast report --play` shows).
  auto chart = tools::play_chart_from_stats(out.stats_text, stats_path);
  if (!chart) return fail(kExitFailure, chart.error().message);  // our own stats: internal
  const std::string svg = tools::render_play_svg(*chart);
  const std::string svg_path = (std::filesystem::path(o.output) / "stats.svg").string();
  if (auto ok = format::write_file_atomic(svg_path, std::as_bytes(std::span(svg.data(), svg.size()))); !ok) {
    return fail(kExitFailure, svg_path + ": " + format::to_string(ok.error()));
  }
  return kExitOk;
}

}  // namespace overcast::cli
