// overcast demo [--out DIR]: the built-in scene (demo_scene.hpp) generated, baked under the CIE
// overcast sky, audited against the ps4 preset, leak-checked inside the dark room, rendered to
// EXR and PNG, and summarized. Steps that cannot run in this build or on this machine are
// reported as skipped, with the reason; nothing is faked.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <glm/geometric.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "demo_render.hpp"
#include "demo_scene.hpp"
#include "play_folder.hpp"
#include "render_scene.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/render/image_io.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/backends/open_renderer.hpp>
#include "tools_audit.hpp"
#include "tools_budget.hpp"

namespace overcast::cli {
namespace {

struct DemoArgs {
  std::string out = "demo-out";
  std::string backend = "auto";
  ImageSize size{480, 270};
  bool no_render = false;
  bool json = false;
};

constexpr const char* kCmd = "demo";
constexpr int kTotal = static_cast<int>(tools::Category::kTotal);

struct Leak {
  glm::vec3 with_occlusion{0.0f};
  glm::vec3 without_occlusion{0.0f};
  glm::vec3 reference{0.0f};
  glm::vec3 courtyard{0.0f};
};

// demo-out/fly: 24 frames at 320x180 along demo.fly, on the render step's backend choice.
int play_fly_through(const std::string& dir, const std::string& ovc, const std::string& scene_path, const baker::Scene& scene,
                     const tools::DemoScene& demo, const std::string& backend, bool progress, nlohmann::json& j,
                     std::vector<std::string>& skipped) {
  runtime::WorldOptions wo;
  wo.worker_thread = false;  // the same frames on every run
  auto world = runtime::World::open(ovc, wo);
  auto bake = tools::open_bake(ovc);
  if (!world || !bake) {
    print_error(kCmd, "fly-through: " + (world ? format::to_string(bake.error()) : world.error().message));
    return kExitFailure;  // the demo reads back only what it wrote: internal
  }
  backends::BackendOptions bo;
  bo.backend = *backends::parse_backend(backend);  // CLI11 has checked it (register_demo)
  auto opened = backends::open_renderer(bo);
  if (!opened) {
    print_error(kCmd, "fly-through: " + opened.error().message);
    return kExitFailure;
  }
  std::unique_ptr<render::Renderer> renderer = std::move(opened->renderer);
  const std::string fallback = opened->fallback_reason;
  tools::PlayOptions po;
  po.fps = 30.0f;
  po.radius = 16.0f;
  po.request.width = 320;
  po.request.height = 180;
  auto player = tools::Player::create(**world, *bake, scene, *renderer, po);
  if (!player) {
    print_error(kCmd, "fly-through: " + player.error().message);
    return kExitFailure;
  }
  std::vector<tools::PlayCamera> path;
  for (const auto& [eye, target] : demo.fly) path.push_back({eye, target, glm::vec3(0, 1, 0)});
  PlayFolderOptions fo;
  fo.level = ovc;
  fo.scene = scene_path;
  fo.output = dir + "fly";
  fo.fps = po.fps;
  fo.progress = progress;
  PlayFolderResult played;
  if (const int code = play_to_folder("demo", **player, *renderer, path, fo, played); code != kExitOk) return code;
  std::uint64_t evaluations = 0, moved_frames = 0;
  for (const auto& f : played.stats["per_frame"]) {
    evaluations += f["atlas_evaluations"].get<std::uint64_t>();
    moved_frames += f["objects_moved"].get<std::uint64_t>() > 0 ? 1 : 0;
  }
  j["fly_through"] = {{"folder", fo.output},           {"frames", path.size()},
                      {"backend", renderer->stats().backend}, {"dynamic_objects", (*player)->dynamic_objects()},
                      {"frames_with_motion", moved_frames},   {"atlas_evaluations", evaluations},
                      {"video", played.video ? nlohmann::json(fo.output + "/play.mp4") : nlohmann::json(nullptr)},
                      {"stats", fo.output + "/stats.json"},   {"chart", fo.output + "/stats.svg"}};
  if (!fallback.empty()) j["fly_through"]["vulkan_unavailable"] = fallback;
  if (!played.video) skipped.push_back("fly-through MP4: " + played.video_note);
  return kExitOk;
}

int run_demo(const DemoArgs& a) {
  // CLI11 has checked --size and --backend (register_demo below).
  const std::uint32_t width = a.size.width, height = a.size.height;
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    print_error(kCmd, a.out + ": cannot create the output folder (" + ec.message() + ")");
    return kExitFailure;
  }
  const std::string dir = (std::filesystem::path(a.out) / "").string();
  nlohmann::json j;
  j["out"] = a.out;
  std::vector<std::string> skipped;
  Progress progress(!a.json);

  // 1. The scene, written as glTF and read back so the bake's node/mesh indices are the file's.
  const tools::DemoScene demo = tools::make_demo_scene();
  const std::string scene_path = dir + "demo_scene.gltf";
  if (auto w = baker::save_gltf(demo.scene, scene_path, tools::demo_save_options(demo)); !w) {
    return fail(kCmd, scene_path + ": " + error_text(w.error()), w.error().code, Stage::kWriting);
  }
  auto scene = baker::load_gltf(scene_path);
  if (!scene) {
    print_error(kCmd, "internal: the generated scene does not load back: " + error_text(scene.error()));
    return kExitFailure;  // the demo reads back only what it wrote: internal
  }

  // 2. Bake. Small settings: the point is a minute on two cores, not a production bake.
  const baker::BakeSettings settings = tools::demo_bake_settings();
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  auto bake = baker::bake(*scene, sky, settings, [&](std::string_view phase, double f, std::uint64_t, double) {
    progress.update(std::string("baking ") + std::string(phase), f);
  });
  progress.finish();
  if (!bake) {
    print_error(kCmd, "bake failed: " + error_text(bake.error()));
    return kExitFailure;  // the demo reads back only what it wrote: internal
  }
  const std::string ovc = dir + "demo.ovc";
  if (auto w = baker::write_bake(ovc, *bake); !w) {
    return fail(kCmd, ovc + ": " + error_text(w.error()), w.error().code, Stage::kWriting);
  }
  const auto& rep = bake->report;
  j["scene"] = scene_path;
  j["bake"] = {{"file", ovc}, {"seconds", rep.seconds}, {"probes", rep.probes}, {"invalid_probes", rep.invalid_probes},
               {"moved_probes", rep.moved_probes}, {"vertices", rep.vertices}, {"rays", rep.rays_traced},
               {"rays_per_second", rep.rays_per_second}, {"file_bytes", std::filesystem::file_size(ovc, ec)}};

  // 3. Audit against ps4: everything resident, and the worst case for a 16 m streaming radius.
  auto container = format::Container::open(ovc);
  if (!container) {
    print_error(kCmd, ovc + ": " + error_text(container.error()));
    return kExitFailure;  // the demo reads back only what it wrote: internal
  }
  auto acc = tools::audit_file(ovc, *container, runtime::WorldOptions{}.atlas_blocks);
  if (!acc) {
    print_error(kCmd, "audit: " + acc.error().message);
    return kExitFailure;  // the demo reads back only what it wrote: internal
  }
  const auto budget = tools::ps4_budget();
  const auto worst = tools::worst_case_resident(*acc, 16.0f);
  const auto over = tools::overages(acc->resident_total, budget);
  nlohmann::json cats;
  for (int k = 0; k < tools::kCategoryCount; ++k) {
    const auto c = static_cast<tools::Category>(k);
    cats[std::string(tools::category_key(c))] = {{"bytes", acc->resident_total[k]},
                                                 {"worst_case_16m_bytes", worst.upper_bound[k]},
                                                 {"budget_bytes", *budget[c]}};
  }
  j["audit"] = {{"budget", "ps4"}, {"fits", over.empty()}, {"total_bytes", acc->resident_total[kTotal]},
                {"peak_resident_bytes", acc->resident_total[kTotal]}, {"categories", cats},
                {"cells", acc->cells.size()}};

  // 4. Leak check: irradiance at the back of the dark room from the probes, with and without
  // probe occlusion, against a path-traced reference at the same point.
  Leak leak;
  bool leak_ok = false;
  {
    runtime::WorldOptions wo;
    wo.worker_thread = false;
    auto world = runtime::World::open(ovc, wo);
    auto tracer = baker::Tracer::create(*scene, sky);
    if (world && tracer) {
      (*world)->update_all();
      (*world)->wait_idle();
      auto on = (*world)->irradiance(demo.dark_room_point, demo.dark_room_normal, runtime::WeightOptions(true));
      auto off = (*world)->irradiance(demo.dark_room_point, demo.dark_room_normal, runtime::WeightOptions(false));
      auto yard = (*world)->irradiance(demo.courtyard_point, {0, 1, 0}, runtime::WeightOptions(true));
      const auto ref_sh = tracer->trace_surface(demo.dark_room_point, demo.dark_room_normal, 4096, settings.bounces,
                                                baker::stream_id(settings.seed, 99, 0));
      if (on && off && yard) {
        leak = {*on, *off, codec::sh3_irradiance(ref_sh, demo.dark_room_normal), *yard};
        leak_ok = true;
      }
    }
    if (!leak_ok) skipped.push_back("leak check: the runtime world or the tracer could not be created");
  }
  if (leak_ok) {
    const double ref = static_cast<double>(codec::luminance(leak.reference));
    const double yard = static_cast<double>(codec::luminance(leak.courtyard));
    const double on = static_cast<double>(codec::luminance(leak.with_occlusion));
    const double off = static_cast<double>(codec::luminance(leak.without_occlusion));
    // A leak: the probes put clearly more light at the back of the room than reaches it (more than
    // twice the reference, and more than 2 % of the open courtyard, so noise in a dark room does
    // not count).
    const bool leaks = on > 2.0 * ref && on - ref > 0.02 * yard;
    j["leak_check"] = {{"point", {demo.dark_room_point.x, demo.dark_room_point.y, demo.dark_room_point.z}},
                       {"probe_irradiance_luminance", on},
                       {"probe_irradiance_luminance_without_occlusion", off},
                       {"path_traced_reference_luminance", ref},
                       {"courtyard_luminance", yard},
                       {"leaks", leaks}};
  }

  // 5. Render.
  if (a.no_render) {
    skipped.push_back("render: --no-render");
  } else {
    auto r = tools::render_bake(ovc, *scene, demo.camera_eye, demo.camera_target, width, height, a.backend);
    if (!r) {
      if (a.backend == "vulkan") {
        print_error(kCmd, "render: " + r.error().message);
        return kExitFailure;
      }
      skipped.push_back("render: " + r.error().message);
    } else {
      const std::string exr = dir + "demo.exr", png = dir + "demo.png";
      auto we = render::write_exr(exr, r->image);
      auto wp = render::write_png(png, r->image, 1.0f);
      if (!we || !wp) {
        const render::Error& e = we ? wp.error() : we.error();
        print_error(kCmd, "cannot write the images: " + e.message);
        return exit_code(e.code, Stage::kWriting);
      }
      j["render"] = {{"backend", r->stats.backend}, {"device", r->stats.device_name}, {"exr", exr}, {"png", png},
                     {"width", width}, {"height", height}, {"frame_ms", r->stats.frame_ms}};
      if (!r->fallback_reason.empty()) j["render"]["vulkan_unavailable"] = r->fallback_reason;
    }
  }
  // 6. The fly-through: the level streamed as an engine does (World, the renderer's probe pool,
  // the crate moving and lit through the World's atlas), into fly/ with its MP4 and stats chart.
  if (!a.no_render) {
    const int code = play_fly_through(dir, ovc, scene_path, *scene, demo, a.backend, !a.json, j, skipped);
    if (code != kExitOk) return code;
  }
  j["skipped"] = skipped;

  if (a.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("overcast demo: courtyard, covered walkway, pillars and a dark room under the CIE overcast sky\n");
    std::printf("  scene      %s (%zu meshes, %zu vertices)\n", scene_path.c_str(), scene->meshes.size(),
                scene->vertex_count());
    std::printf("  bake       %s: %.1f s, %llu probes (%llu invalid, %llu moved), %llu vertices, %.2f Mrays/s\n",
                ovc.c_str(), rep.seconds, static_cast<unsigned long long>(rep.probes),
                static_cast<unsigned long long>(rep.invalid_probes), static_cast<unsigned long long>(rep.moved_probes),
                static_cast<unsigned long long>(rep.vertices), rep.rays_per_second / 1e6);
    std::printf("  audit      ps4 preset: %s\n", over.empty() ? "fits" : "OVER BUDGET");
    for (int k = 0; k < tools::kCategoryCount; ++k) {
      const auto c = static_cast<tools::Category>(k);
      std::printf("             %-16s %10s  (worst case at 16 m: %s; budget %s)\n",
                  std::string(tools::category_label(c)).c_str(), tools::format_bytes(acc->resident_total[k]).c_str(),
                  tools::format_bytes(worst.upper_bound[k]).c_str(), tools::format_bytes(*budget[c]).c_str());
    }
    if (leak_ok) {
      std::printf("  leak check dark room back corner: probes %.4f (no occlusion: %.4f), path traced %.4f, courtyard %.4f: %s\n",
                  static_cast<double>(codec::luminance(leak.with_occlusion)),
                  static_cast<double>(codec::luminance(leak.without_occlusion)),
                  static_cast<double>(codec::luminance(leak.reference)), static_cast<double>(codec::luminance(leak.courtyard)),
                  j["leak_check"]["leaks"].get<bool>() ? "LEAK" : "no leak");
    }
    if (j.contains("render")) {
      std::printf("  render     %s on %s, %ux%u: %s, %s\n", j["render"]["backend"].get<std::string>().c_str(),
                  j["render"]["device"].get<std::string>().c_str(), width, height,
                  j["render"]["exr"].get<std::string>().c_str(), j["render"]["png"].get<std::string>().c_str());
      if (j["render"].contains("vulkan_unavailable")) {
        std::printf("             (Vulkan unavailable: %s)\n", j["render"]["vulkan_unavailable"].get<std::string>().c_str());
      }
    }
    if (j.contains("fly_through")) {
      const auto& f = j["fly_through"];
      std::printf("  fly-through %s: %llu frames (%s), %llu moving object(s), %llu atlas evaluations on %llu frames with motion%s\n",
                  f["folder"].get<std::string>().c_str(), static_cast<unsigned long long>(f["frames"].get<std::uint64_t>()),
                  f["backend"].get<std::string>().c_str(), static_cast<unsigned long long>(f["dynamic_objects"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(f["atlas_evaluations"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(f["frames_with_motion"].get<std::uint64_t>()),
                  f["video"].is_string() ? (", " + f["video"].get<std::string>()).c_str() : "");
    }
    for (const auto& s : skipped) std::printf("  skipped    %s\n", s.c_str());
  }
  return kExitOk;
}

}  // namespace

void register_demo(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "demo", "Bake, audit and render the built-in scene", run_demo);
  sub->add_option("--out", args->out, "Output folder (default demo-out)");
  sub->add_option("--backend", args->backend, "auto (Vulkan, else CPU), vulkan or cpu")
      ->check(CLI::IsMember({"auto", "vulkan", "cpu"}));
  add_size_option(*sub, args->size, "a first look that renders in seconds on a CPU");
  sub->add_flag("--no-render", args->no_render, "Skip rendering (bake, audit and leak check only)");
  add_json_flag(*sub, args->json, "Print the summary as JSON");
}

}  // namespace overcast::cli
