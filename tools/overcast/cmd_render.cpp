// overcast render FILE.ovc --scene SCENE.gltf [--camera ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees]
//   [--size WxH] -o OUT.exr|OUT.png [--backend vulkan|cpu|auto] [--features LIST] [--device N]
//   [--sun dx,dy,dz,irradiance] [--exposure X] [--no-host-import] [--json]
//   [--backend pathtrace [--paths N] [--bounces N] [--seed N] [--sky SPEC]]
// Shades the glTF scene with the baked lighting: probes of FILE.ovc into one volumetric-atlas
// block per mesh instance (its world bounding box), hybrid vertex luminance where the bake has
// a stream for the instance. `--backend pathtrace` renders the same view as the reference: the
// baker's Embree path tracer under the bake's sky (baker/reference.hpp), for `overcast compare`.
// Exit 0 ok, 1 no Vulkan device / output not written, 2 bad input.
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "render_options.hpp"
#include "render_scene.hpp"

#include <overcast/baker/reference.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/image_io.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/backends/open_renderer.hpp>

namespace overcast::cli {
namespace {

constexpr const char* kCommand = "render";

struct RenderArgs {
  std::string file, scene, output, backend = "vulkan", features = "all", sky, light_sources;
  ImageSize size{640, 360};
  std::vector<float> camera, sun;  // empty, or 10 and 4 finite numbers (CLI11 checks the count)
  std::string probe_lighting = "pixel";
  int device = -1;
  std::uint32_t paths = 256, bounces = baker::kDefaultBounces;
  std::uint64_t seed = 1;
  float exposure = 1.0f;
  bool json = false;
  bool no_host_import = false;
  bool any_scene = false;
};

int fail(int code, const std::string& message) {
  print_error(kCommand, message);
  return code;
}

/// The reference view of the same request: the bake's sky (or --sky), the baker's tracer.
int run_pathtrace(const RenderArgs& a, const format::LightingView& bake, const baker::Scene& scene,
                  const render::RenderRequest& req) {
  auto lighting = tools::reference_lighting(bake.metadata_json, a.file, a.light_sources, a.sky);
  if (!lighting) return fail(kExitBadInput, lighting.error().message);
  const std::string& sources_name = lighting->sources_name;
  const std::string& sky_spec = lighting->sky_spec;
  const auto* sources = &lighting->sources;
  const auto* sky = &lighting->sky;
  baker::ReferenceCamera cam{req.camera.eye, req.camera.target, req.camera.up, req.camera.fovy_degrees};
  baker::ReferenceSettings rs;
  rs.width = req.width;
  rs.height = req.height;
  rs.paths = a.paths;
  rs.bounces = a.bounces;
  rs.seed = a.seed;
  rs.background = req.background;
  rs.light_sources = *sources;
  Progress progress(!a.json);
  // The frame as it stands: the dynamic nodes' meshes in place, occluding and lit like the rest.
  const baker::Scene* traced = &scene;
  baker::Scene in_place;
  if (!scene.dynamic_meshes.empty()) {
    in_place = scene;
    in_place.place_dynamic_as_static();
    traced = &in_place;
  }
  auto ref = baker::render_reference(*traced, *sky, cam, rs, [&](std::uint32_t done, std::uint32_t rows) {
    progress.update("pathtrace", rows ? static_cast<double>(done) / rows : 1.0);
  });
  progress.finish();
  if (!ref) return fail(exit_code(ref.error().code, Stage::kReading), error_text(ref.error()));
  render::Image image;
  image.width = ref->width;
  image.height = ref->height;
  image.rgba = std::move(ref->rgba);
  if (auto ok = render::write_image(a.output, image, a.exposure); !ok) return fail(exit_code(ok.error().code, Stage::kWriting), ok.error().message);
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["backend"] = "pathtrace";
    j["sky"] = sky_spec;
    j["light_sources"] = sources_name;
    j["width"] = rs.width;
    j["height"] = rs.height;
    j["paths"] = rs.paths;
    j["bounces"] = rs.bounces;
    j["seed"] = rs.seed;
    j["rays"] = ref->rays;
    j["seconds"] = ref->seconds;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    const std::string lit = *sources == baker::LightSources::kLights ? std::string("the scene's lights")
                            : *sources == baker::LightSources::kSky  ? sky_spec
                                                                     : sky_spec + " and the scene's lights";
    std::printf("%s: %ux%u, pathtrace under %s (%u paths per pixel, %u bounces), %.2f Mrays in %.1f s\n",
                a.output.c_str(), rs.width, rs.height, lit.c_str(), rs.paths, rs.bounces,
                static_cast<double>(ref->rays) * 1e-6, ref->seconds);
  }
  return kExitOk;
}

int run_render(const RenderArgs& a) {
  // Arguments first: nothing is read before they are known to be good.
  // CLI11 has checked --size, --backend, --probe-lighting, --features, --paths, --bounces,
  // --exposure and the counts of --camera and --sun (register_render below).
  render::RenderRequest req;
  req.width = a.size.width;
  req.height = a.size.height;
  auto features = render::Features::parse(a.features);
  if (!features) return fail(exit_code(features.error().code, Stage::kReading), "--features: " + features.error().message);
  req.features = *features;
  const bool pathtrace = a.backend == "pathtrace";
  if (pathtrace && !a.sun.empty()) return fail(kExitBadInput, "--sun is not supported with --backend pathtrace");
  const std::vector<float>& cam = a.camera;
  const std::vector<float>& sun = a.sun;
  if (!sun.empty() && !(glm::length(glm::vec3(sun[0], sun[1], sun[2])) > 0.0f))
    return fail(kExitBadInput, "--sun must be dx,dy,dz,irradiance (direction towards the sun, non-zero)");
  const std::string ext = a.output.size() >= 4 ? a.output.substr(a.output.size() - 4) : "";
  if (ext != ".exr" && ext != ".png" && ext != ".EXR" && ext != ".PNG")
    return fail(kExitBadInput, "-o '" + a.output + "' must end in .exr or .png");

  // The bake, mapped and checked: its probe and vertex records go to the renderer in place (an
  // uncompressed vertex_luminance section is imported by Vulkan with VK_EXT_external_memory_host;
  // zstd sections are decoded once by the view).
  auto bake = tools::open_bake(a.file);
  if (!bake) return fail(exit_code(bake.error().code, Stage::kReading), a.file + ": " + error_text(bake.error()));
  // The scene.
  auto gltf = baker::load_gltf(a.scene, {.drop_degenerate_triangles = true});
  if (!gltf) return fail(exit_code(gltf.error().code, Stage::kReading), error_text(gltf.error()));
  if (const int code = accept_scene(kCommand, (*bake)->view.metadata_json, a.file, a.scene, gltf->source_hash, a.any_scene); code != kExitOk) {
    return code;
  }
  auto built = tools::build_render_scene(*bake, *gltf,
                                         a.probe_lighting == "pixel" ? tools::ProbeLighting::kPerPixel
                                                                     : tools::ProbeLighting::kAtlas);
  if (!built) return fail(exit_code(built.error().code, Stage::kReading), a.file + " with " + a.scene + ": " + built.error().message);
  render::Scene& scene = built->scene;
  const glm::vec3 lo = built->lo, hi = built->hi;
  const std::size_t hybrid_meshes = built->hybrid_meshes, valid_probes = built->valid_probes,
                    probe_lit_meshes = built->probe_lit_meshes;

  if (!sun.empty()) {
    scene.lighting.direct.kind = render::DirectLight::Kind::kDirectional;
    scene.lighting.direct.direction = glm::normalize(glm::vec3(sun[0], sun[1], sun[2]));
    scene.lighting.direct.irradiance = glm::vec3(sun[3]);
  }
  if (cam.empty()) {  // default: look at the scene's centre from above and in front
    const glm::vec3 c = (lo + hi) * 0.5f;
    const float r = std::max(glm::length(hi - lo) * 0.5f, 0.1f);
    req.camera.eye = c + glm::normalize(glm::vec3(0.6f, 0.5f, 1.0f)) * (r * 2.2f);
    req.camera.target = c;
    req.camera.fovy_degrees = 50.0f;
  } else {
    req.camera.eye = {cam[0], cam[1], cam[2]};
    req.camera.target = {cam[3], cam[4], cam[5]};
    req.camera.up = {cam[6], cam[7], cam[8]};
    req.camera.fovy_degrees = cam[9];
  }
  const float extent = std::max(glm::length(hi - lo), 1.0f);
  req.camera.z_near = std::max(extent * 1e-4f, 1e-3f);
  req.camera.z_far = extent * 100.0f;
  if (auto ok = render::validate_request(req); !ok) return fail(exit_code(ok.error().code, Stage::kReading), ok.error().message);
  if (pathtrace) return run_pathtrace(a, (*bake)->view, *gltf, req);

  backends::BackendOptions bo;
  bo.backend = *backends::parse_backend(a.backend);  // CLI11 has checked it: vulkan, cpu or auto
  bo.device = a.device;
  bo.host_import = !a.no_host_import;
  auto opened = backends::open_renderer(bo);
  if (!opened) return fail(exit_code(opened.error().code, Stage::kReading), opened.error().message + " (--backend cpu renders without Vulkan)");
  std::unique_ptr<render::Renderer> renderer = std::move(opened->renderer);
  if (auto ok = renderer->set_scene(scene); !ok) return fail(exit_code(ok.error().code, Stage::kReading), a.scene + ": " + ok.error().message);
  auto image = renderer->render(req);
  if (!image) return fail(exit_code(image.error().code, Stage::kReading),
                          image.error().message);
  if (auto ok = render::write_image(a.output, *image, a.exposure); !ok) return fail(exit_code(ok.error().code, Stage::kWriting), ok.error().message);
  const render::RenderStats st = renderer->stats();
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["backend"] = st.backend;
    if (!opened->fallback_reason.empty()) j["vulkan_unavailable"] = opened->fallback_reason;  // --backend auto
    j["device"] = st.device_name;
    j["upload_path"] = st.upload_path;
    j["uploaded_bytes"] = st.uploaded_bytes;
    j["luminance_path"] = st.luminance_path;      // host-import / staging / cpu / none
    j["luminance_source"] = built->luminance_source;    // mapped / decoded (zstd) / none
    j["width"] = req.width;
    j["height"] = req.height;
    j["features"] = req.features.to_string();
    j["meshes"] = scene.meshes.size();
    j["hybrid_meshes"] = hybrid_meshes;
    j["probe_lit_meshes"] = probe_lit_meshes;  // marked by the bake (mesh_lighting): probes per pixel only
    j["probes"] = valid_probes;
    j["frame_ms"] = st.frame_ms;
    j["upload_ms"] = st.upload_ms;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: %ux%u, %s on %s (upload: %s; vertex luminance: %s, %s), %zu meshes (%zu hybrid, %zu lit by "
                "probes), %zu probes, %.1f ms\n",
                a.output.c_str(), req.width, req.height, st.backend.c_str(), st.device_name.c_str(),
                st.upload_path.c_str(), built->luminance_source.c_str(), st.luminance_path.c_str(), scene.meshes.size(),
                hybrid_meshes, probe_lit_meshes, valid_probes, st.frame_ms);
    if (!opened->fallback_reason.empty()) std::printf("  (Vulkan unavailable: %s)\n", opened->fallback_reason.c_str());
  }
  return kExitOk;
}

}  // namespace

void register_render(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "render",
                                 "Render a scene with the baked lighting (EXR or PNG)", run_render);
  sub->add_option("file", args->file, "the .ovc bake")->required();
  sub->add_option("--scene", args->scene, "the glTF scene the bake was made from")->required();
  add_any_scene_flag(*sub, args->any_scene);
  sub->add_option("-o,--output", args->output, "OUT.exr (linear HDR) or OUT.png (tonemapped sRGB); alpha is coverage, 0 (transparent) for the sky")->required();
  add_number_list_option(*sub, "--camera", args->camera, 10,
                         "ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees (default: frames the scene)");
  add_size_option(*sub, args->size, "one view");
  sub->add_option("--backend", args->backend,
                  "vulkan (default), cpu (the CPU backend), auto (Vulkan, else the CPU, saying why) or pathtrace "
                  "(the path-traced reference view)")
      ->check(CLI::IsMember({"vulkan", "cpu", "auto", "pathtrace"}));
  sub->add_option("--probe-lighting", args->probe_lighting,
                  "pixel (default: every pixel lit by the probes around it, as static level geometry) or atlas "
                  "(one 2x2x2 atlas block over each mesh's bounds in its glTF node's frame, the dynamic-object scheme)")
      ->check(CLI::IsMember({"pixel", "atlas"}));
  sub->add_option("--paths", args->paths, "pathtrace: paths per pixel (default 256, for one view; report's 16 keep a page of 9 images cheap)")->check(CLI::Range(1u, 65536u));
  sub->add_option("--bounces", args->bounces, "pathtrace: bounces after the visible surface, at most (the first 3 for certain, the rest by Russian roulette; report takes the bake's, at most 3, to stay cheap)")
      ->check(CLI::Range(0u, 64u));
  sub->add_option("--seed", args->seed, "pathtrace: random seed (default 1)");
  sub->add_option("--sky", args->sky, "pathtrace: sky spec (default: the sky the bake recorded)");
  sub->add_option("--light-sources", args->light_sources,
                  "pathtrace: sky, lights (the scene's KHR_lights_punctual lights and emissive surfaces), both or auto "
                  "(default: what the bake recorded)");
  add_features_option(*sub, args->features);
  sub->add_option("--device", args->device, "Vulkan device index (default: $OVERCAST_VULKAN_DEVICE, else the best)");
  add_number_list_option(*sub, "--sun", args->sun, 4,
                         "dx,dy,dz,irradiance: a directional light towards (dx,dy,dz), irradiance in lux on a surface facing it (spec/lighting.md 12), shadowed by the narrow cone");
  sub->add_option("--exposure", args->exposure, "PNG exposure scale (default 1)")->check(kPositiveFinite);
  add_json_flag(*sub, args->json, "print what was rendered as JSON");
  sub->add_flag("--no-host-import", args->no_host_import,
                "copy through staging buffers instead of importing mapped memory (VK_EXT_external_memory_host)");
  exit_codes_footer(*sub, "2 also for a --scene other than the one the level was baked from (unless --any-scene)");
}

}  // namespace overcast::cli
