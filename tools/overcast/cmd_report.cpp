// overcast report LEVEL.ovc --scene SCENE.gltf -o REPORT.html [--budget ps4|FILE] [--size WxH]
//   [--paths N] [--bounces N] [--seed N] [--cameras N] [--block N] [--leaks N] [--features LIST]
//   [--exposure X] [--play STATS.json] [--json]
// One self-contained HTML page about a bake: its settings (metadata), bytes per category against
// a budget (the audit chart), a top view of the level (probes by validity, streaming cells by
// bytes), renders from framing cameras (default features, probes only, the path-traced
// reference) with a relative-error heat map, and the places where our render is brighter than a
// dark reference (leaks) with world coordinates. Everything is computed in process (CPU
// renderer, the baker's path tracer) and inlined: PNGs as base64 data: URIs, SVG as markup.
// Exit 0 written, 1 output not written, 2 bad input (files, arguments, a scene that is not the
// one the level was baked from).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "render_scene.hpp"
#include "tools_audit.hpp"
#include "tools_budget.hpp"
#include "tools_compare.hpp"
#include "tools_report.hpp"
#include "tools_svg.hpp"

#include <overcast/baker/reference.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/format/metadata.hpp>
#include <overcast/render/image_io.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::cli {
namespace {

constexpr const char* kCommand = "report";
using tools::Category;
using tools::kCategoryCount;

struct ReportArgs {
  std::string file, scene, output, budget = "ps4", features = "all";
  ImageSize size{320, 180};
  std::uint32_t paths = 16, cameras = 3, block = 8, leaks = 8;
  std::optional<std::uint32_t> bounces;
  std::uint64_t seed = 1;
  float exposure = 1.0f;
  std::string play;
  bool json = false, any_scene = false;
};

int fail(int code, const std::string& message) {
  print_error(kCommand, message);
  return code;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fixed(double v, int digits = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string vec_text(const glm::vec3& v) {
  return "(" + fixed(static_cast<double>(v.x)) + ", " + fixed(static_cast<double>(v.y)) + ", " +
         fixed(static_cast<double>(v.z)) + ")";
}

/// Every leaf of the metadata object as "a.b.c" -> its JSON text (strings without quotes).
void flatten(const nlohmann::json& j, const std::string& prefix, std::vector<std::vector<std::string>>& rows) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), rows);
    return;
  }
  if (j.is_number_float()) {
    // Settings are floats stored as doubles (0.1f is 0.1000000014901161): the shortest text that
    // reads back as the same float.
    const double v = j.get<double>();
    char buf[32];
    for (int digits = 1; digits <= 17; ++digits) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, v);
      if (static_cast<float>(std::strtod(buf, nullptr)) == static_cast<float>(v)) break;
    }
    rows.push_back({prefix, buf});
    return;
  }
  rows.push_back({prefix, j.is_string() ? j.get<std::string>() : j.dump()});
}

struct Leak {
  std::string camera;
  std::string render;  ///< "default" or "probes only"
  tools::LeakBlock block;
  glm::vec3 position{0.0f};
};

struct CameraResult {
  tools::ReportCamera camera;
  render::Image ours, probes_only, reference;
  double ours_ms = 0.0, probes_ms = 0.0, reference_s = 0.0;
  std::uint64_t rays = 0;
  tools::CompareResult compare;
};

int run_report(const ReportArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  auto budget = tools::parse_budget_argument(a.budget);
  if (!budget) return fail(kExitBadInput, budget.error().message);
  auto features = render::Features::parse(a.features);
  if (!features) return fail(kExitBadInput, "--features: " + features.error().message);
  // A fly-through's stats (overcast play's stats.json), read and checked before any work.
  std::optional<tools::PlayChart> play;
  if (!a.play.empty()) {
    bool ok = false;
    const std::string text = read_text(a.play, ok);
    if (!ok) return fail(kExitBadInput, a.play + ": cannot read the play stats");
    auto chart = tools::play_chart_from_stats(text, a.play);
    if (!chart) return fail(kExitBadInput, chart.error().message);
    play = std::move(*chart);
  }
  // The output's folder must exist before minutes go into the renders (the write is atomic anyway).
  {
    const std::filesystem::path out(a.output);
    std::error_code ec;
    const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(dir, ec))
      return fail(kExitFailure, a.output + ": cannot write the report: folder '" + dir.string() + "' does not exist");
    if (std::filesystem::is_directory(out, ec)) return fail(kExitFailure, a.output + ": cannot write the report: it is a folder");
  }

  Progress progress(!a.json);
  progress.update("open", 0.0);
  auto bake = tools::open_bake(a.file);
  if (!bake) return fail(exit_code(bake.error().code, Stage::kReading), a.file + ": " + error_text(bake.error()));
  const format::LightingView& view = (*bake)->view;
  auto acc = tools::audit_file(a.file, *(*bake)->container, runtime::WorldOptions{}.atlas_blocks);
  if (!acc) return fail(kExitBadInput, acc.error().message);
  const format::BakeMetadata meta = format::read_bake_metadata(view.metadata_json);

  auto gltf = baker::load_gltf(a.scene, {.drop_degenerate_triangles = true});
  if (!gltf) return fail(exit_code(gltf.error().code, Stage::kReading), error_text(gltf.error()));
  // The scene must be the one the level was baked from (its file hash, recorded in the metadata).
  if (const int code = accept_scene(kCommand, view.metadata_json, a.file, a.scene, gltf->source_hash, a.any_scene); code != kExitOk) {
    return code;
  }
  auto built = tools::build_render_scene(*bake, *gltf, tools::ProbeLighting::kPerPixel);
  if (!built) return fail(kExitBadInput, a.file + " with " + a.scene + ": " + built.error().message);
  auto lighting = tools::reference_lighting(view.metadata_json, a.file, "", "");
  if (!lighting) return fail(kExitBadInput, lighting.error().message);
  std::uint32_t bounces = 2;
  if (a.bounces) {
    bounces = *a.bounces;
  } else if (meta.bounces) {
    bounces = static_cast<std::uint32_t>(std::min<std::uint64_t>(*meta.bounces, 3));
  }
  const double t_open = seconds_since(t_start);

  // Cameras from the level bounds; the inside views from valid probes closed in on every side
  // (their occlusion), else, for a level without a room, from any valid probe (open space).
  const glm::vec3 lo = built->lo, hi = built->hi;
  std::vector<glm::vec3> free_points = tools::inside_points(view, lo, hi);
  const bool enclosed = !free_points.empty();
  if (!enclosed) {
    for (const auto& p : view.probes) {
      const glm::vec3 q(p.position[0], p.position[1], p.position[2]);
      if ((p.flags & format::kProbeValid) && glm::all(glm::greaterThanEqual(q, lo)) && glm::all(glm::lessThanEqual(q, hi)))
        free_points.push_back(q);
    }
  }
  const auto cameras = tools::framing_cameras(lo, hi, free_points, a.cameras,
                                               static_cast<float>(a.size.width) / static_cast<float>(a.size.height), enclosed);

  auto renderer = render::make_cpu_renderer();
  if (auto ok = renderer->set_scene(built->scene); !ok) return fail(kExitBadInput, a.scene + ": " + ok.error().message);
  const float extent = std::max(glm::length(hi - lo), 1.0f);
  const glm::vec3 background(0.8f, 0.85f, 0.9f);
  auto request = [&](const tools::ReportCamera& c, const render::Features& f) {
    render::RenderRequest req;
    req.width = a.size.width;
    req.height = a.size.height;
    req.features = f;
    req.background = background;
    req.camera.eye = c.eye;
    req.camera.target = c.target;
    req.camera.fovy_degrees = c.fovy_degrees;
    req.camera.z_near = std::max(extent * 1e-4f, 1e-3f);
    req.camera.z_far = extent * 100.0f;
    return req;
  };
  render::Features probes_only = *features;
  probes_only.hybrid = false;

  std::vector<CameraResult> results;
  const double steps = static_cast<double>(cameras.size()) * 3.0;
  double step = 0.0;
  for (const auto& c : cameras) {
    CameraResult r;
    r.camera = c;
    for (int pass = 0; pass < 2; ++pass) {
      progress.update("render " + c.name, step / steps);
      const auto t0 = std::chrono::steady_clock::now();
      const auto req = request(c, pass == 0 ? *features : probes_only);
      if (auto ok = render::validate_request(req); !ok) return fail(kExitBadInput, "camera " + c.name + ": " + ok.error().message);
      auto image = renderer->render(req);
      if (!image) return fail(kExitFailure, "camera " + c.name + ": " + image.error().message);
      (pass == 0 ? r.ours_ms : r.probes_ms) = seconds_since(t0) * 1e3;
      (pass == 0 ? r.ours : r.probes_only) = std::move(*image);
      step += 1.0;
    }
    baker::ReferenceSettings rs;
    rs.width = a.size.width;
    rs.height = a.size.height;
    rs.paths = a.paths;
    rs.bounces = bounces;
    rs.seed = a.seed;
    rs.background = background;
    rs.light_sources = lighting->sources;
    const double base = step;
    auto ref = baker::render_reference(*gltf, lighting->sky, {c.eye, c.target, glm::vec3(0, 1, 0), c.fovy_degrees}, rs,
                                       [&](std::uint32_t done, std::uint32_t rows) {
                                         progress.update("pathtrace " + c.name, (base + (rows ? double(done) / rows : 1.0)) / steps);
                                       });
    if (!ref) return fail(exit_code(ref.error().code, Stage::kReading), "camera " + c.name + ": " + error_text(ref.error()));
    r.reference.width = ref->width;
    r.reference.height = ref->height;
    r.reference.rgba = std::move(ref->rgba);
    r.reference_s = ref->seconds;
    r.rays = ref->rays;
    step += 1.0;
    results.push_back(std::move(r));
  }

  // One "lit" level for every camera: the reference's mean over all compared pixels (an inside
  // view of a closed room is black in the reference; its own mean would make every pixel a leak).
  double lit_sum = 0.0;
  std::uint64_t lit_n = 0;
  for (auto& r : results) {
    std::string error;
    tools::CompareOptions co;
    co.block = a.block;
    if (!tools::compare_images({r.ours.width, r.ours.height, r.ours.rgba}, {r.reference.width, r.reference.height, r.reference.rgba},
                               co, r.compare, error))
      return fail(kExitFailure, "camera " + r.camera.name + ": " + error);
    lit_sum += r.compare.mean_reference * static_cast<double>(r.compare.compared);
    lit_n += r.compare.compared;
  }
  const double lit = lit_n && lit_sum > 0.0 ? lit_sum / static_cast<double>(lit_n) : 1.0;

  // Leaks: dark blocks of the reference where ours is brighter, positioned by tracing the ray of
  // their brightest-excess pixel; nearby duplicates (seen from two cameras) are listed once.
  auto tracer = baker::Tracer::create(*gltf, baker::Sky::uniform(glm::vec3(0.0f)), baker::LightSources::kSky);
  if (!tracer) return fail(exit_code(tracer.error().code, Stage::kReading), a.scene + ": " + error_text(tracer.error()));
  std::vector<Leak> candidates;
  tools::LeakOptions lo_opt;
  lo_opt.block = a.block;
  lo_opt.lit = lit;
  for (const auto& r : results) {
    const baker::ReferenceCamera cam{r.camera.eye, r.camera.target, glm::vec3(0, 1, 0), r.camera.fovy_degrees};
    for (int pass = 0; pass < 2; ++pass) {  // the default render, then the probes alone
      const render::Image& ours = pass == 0 ? r.ours : r.probes_only;
      const auto blocks = tools::find_leak_blocks({ours.width, ours.height, ours.rgba},
                                                  {r.reference.width, r.reference.height, r.reference.rgba}, lo_opt);
      for (std::size_t i = 0; i < blocks.size() && i < 64; ++i) {
        const glm::vec3 dir = baker::reference_ray(cam, ours.width, ours.height, blocks[i].pixel_x, blocks[i].pixel_y);
        const baker::RayHit hit = tracer->intersect(cam.eye, dir, std::numeric_limits<float>::infinity());
        if (!hit.hit) continue;
        candidates.push_back({r.camera.name, pass == 0 ? "default" : "probes only", blocks[i], cam.eye + dir * hit.t});
      }
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Leak& x, const Leak& y) { return x.block.excess > y.block.excess; });
  const float separation = std::max(0.5f, view.has_probe_layout ? 0.5f * view.layout.spacing[0] : 0.5f);
  std::vector<Leak> leaks;
  for (const auto& c : candidates) {
    if (leaks.size() >= a.leaks) break;
    const bool near = std::any_of(leaks.begin(), leaks.end(),
                                  [&](const Leak& l) { return glm::length(l.position - c.position) < separation; });
    if (!near) leaks.push_back(c);
  }
  progress.update("page", 1.0);

  // ---- The page.
  tools::ReportPage page;
  page.title = "overcast report: " + std::filesystem::path(a.file).filename().string();
  page.subtitle = a.file + " with " + a.scene;

  tools::ReportSection settings{"settings", "Bake settings", "", {}, {}, 0};
  {
    tools::ReportTable t{"metadata of the container", {"key", "value"}, {}};
    // Every key the bake recorded, known to BakeMetadata or not.
    const nlohmann::json all = nlohmann::json::parse(view.metadata_json, nullptr, false);
    if (all.is_object()) flatten(all, "", t.rows);
    settings.tables.push_back(std::move(t));
    const auto counts_rows = std::vector<std::vector<std::string>>{
        {"container version", std::to_string((*bake)->container->version_major()) + "." + std::to_string((*bake)->container->version_minor())},
        {"file bytes", tools::format_bytes((*bake)->container->file_size())},
        {"probes", std::to_string(view.probes.size())},
        {"mesh streams", std::to_string(view.meshes.size())},
        {"vertex records", std::to_string(view.vertices.size())},
        {"streaming cells", std::to_string(view.cells.size())},
        {"level bounds", vec_text(lo) + " to " + vec_text(hi)}};
    settings.tables.push_back({"contents", {"", ""}, counts_rows});
    tools::ReportTable timings{"timings of this report (the container records no bake timings: spec/container.md 5 keeps "
                               "everything that varies between runs out of the file)",
                               {"phase", "time"}, {}};
    timings.rows.push_back({"open, check and audit the container, load the scene", fixed(t_open, 2) + " s"});
    for (const auto& r : results) {
      timings.rows.push_back({r.camera.name + ": CPU render, default features", fixed(r.ours_ms, 1) + " ms"});
      timings.rows.push_back({r.camera.name + ": CPU render, probes only", fixed(r.probes_ms, 1) + " ms"});
      timings.rows.push_back({r.camera.name + ": path-traced reference (" + std::to_string(a.paths) + " paths, " +
                                  std::to_string(bounces) + " bounces, " + fixed(static_cast<double>(r.rays) * 1e-6, 2) + " Mrays)",
                              fixed(r.reference_s, 2) + " s"});
    }
    settings.tables.push_back(std::move(timings));
  }
  page.sections.push_back(std::move(settings));

  // Budget: the audit chart with everything resident (as `overcast audit` without a radius).
  const auto& peak = acc->resident_total;
  const auto over = tools::overages(peak, *budget);
  {
    tools::ReportSection s{"budget", "Memory against the budget", "", {}, {}, 0};
    s.intro = over.empty() ? "Fits " + budget->source + " with everything resident."
                           : "OVER BUDGET (" + budget->source + ") with everything resident.";
    tools::AuditChart chart;
    chart.title = "bytes per category: " + std::filesystem::path(a.file).filename().string() + " (" + budget->source + ")";
    tools::ReportTable t{"resident bytes per category", {"category", "bytes", "budget", ""}, {}};
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      chart.bars.push_back({std::string(tools::category_label(c)), peak[k], (*budget)[c]});
      const auto& lim = (*budget)[c];
      t.rows.push_back({std::string(tools::category_label(c)), tools::format_bytes(peak[k]),
                        lim ? tools::format_bytes(*lim) : "-", lim ? (peak[k] <= *lim ? "ok" : "OVER") : ""});
    }
    chart.total_limit = (*budget)[Category::kTotal];
    chart.plot_note = "no camera path: everything resident";
    std::string svg = tools::render_audit_svg(chart);
    if (svg.rfind("<?xml", 0) == 0) svg.erase(0, svg.find('\n') + 1);  // inline: no XML declaration
    s.figures.push_back({"bytes per category as a share of its budget", "", svg, 0, 0, false});
    s.tables.push_back(std::move(t));
    page.sections.push_back(std::move(s));
  }

  // Top view.
  {
    tools::TopView tv;
    tv.title = "top view of " + std::filesystem::path(a.file).filename().string();
    tv.x0 = lo.x;
    tv.x1 = hi.x;
    tv.z0 = lo.z;
    tv.z1 = hi.z;
    for (const auto& p : view.probes) {
      tv.probes.push_back({p.position[0], p.position[2], p.flags});
      tv.x0 = std::min(tv.x0, p.position[0]);
      tv.x1 = std::max(tv.x1, p.position[0]);
      tv.z0 = std::min(tv.z0, p.position[2]);
      tv.z1 = std::max(tv.z1, p.position[2]);
    }
    // Cells: the footprint of their grid square (summed over the cells stacked in one column),
    // or their content bounds in a file without a streaming index.
    std::map<std::pair<std::int32_t, std::int32_t>, tools::TopViewRect> columns;
    const bool grid = view.has_streaming_index && !view.cells.empty() && acc->cells.size() == view.cells.size();
    for (std::size_t i = 0; i < acc->cells.size(); ++i) {
      const auto& c = acc->cells[i];
      tools::TopViewRect rect;
      if (grid) {
        const float cs = view.streaming.cell_size;
        rect.x0 = view.streaming.origin[0] + static_cast<float>(c.coord[0]) * cs;
        rect.z0 = view.streaming.origin[2] + static_cast<float>(c.coord[2]) * cs;
        rect.x1 = rect.x0 + cs;
        rect.z1 = rect.z0 + cs;
      } else {
        rect = {c.bounds_min.x, c.bounds_min.z, c.bounds_max.x, c.bounds_max.z, 0};
      }
      auto& col = columns[{grid ? c.coord[0] : static_cast<std::int32_t>(i), grid ? c.coord[2] : 0}];
      const std::uint64_t bytes = col.bytes + c.bytes[static_cast<int>(Category::kTotal)];
      col = rect;
      col.bytes = bytes;
    }
    for (auto [key, rect] : columns) {  // clipped to the area drawn (the grid is wider than the level)
      rect.x0 = std::max(rect.x0, tv.x0);
      rect.z0 = std::max(rect.z0, tv.z0);
      rect.x1 = std::min(rect.x1, tv.x1);
      rect.z1 = std::min(rect.z1, tv.z1);
      if (rect.x1 > rect.x0 && rect.z1 > rect.z0) tv.cells.push_back(rect);
    }
    for (const auto& m : gltf->meshes) {
      if (m.positions.empty() || tv.meshes.size() >= 5000) continue;
      glm::vec3 mlo = m.positions[0], mhi = m.positions[0];
      for (const auto& p : m.positions) {
        mlo = glm::min(mlo, p);
        mhi = glm::max(mhi, p);
      }
      tv.meshes.push_back({mlo.x, mlo.z, mhi.x, mhi.z, 0});
    }
    for (const auto& l : leaks) tv.marks.push_back(l.position);
    const auto n = tools::count_probes(tv);
    tools::ReportSection s{"topview", "Top view", "", {}, {}, 0};
    s.intro = std::to_string(view.probes.size()) + " probes (" + std::to_string(n.valid) + " valid, " + std::to_string(n.moved) +
              " moved out of geometry, " + std::to_string(n.invalid) + " invalid), " + std::to_string(acc->cells.size()) +
              " streaming cells of " + fixed(static_cast<double>(acc->cell_size), 1) + " m shaded by their resident bytes, mesh bounds outlined; "
              "numbered circles are the leaks listed below.";
    s.figures.push_back({"probes by validity and streaming cells by bytes, seen from above", "", tools::render_top_view_svg(tv), 0, 0, false});
    page.sections.push_back(std::move(s));
  }

  // Renders and heat maps.
  nlohmann::json cameras_json = nlohmann::json::array();
  {
    tools::ReportSection s{"renders", "Renders against the path-traced reference", "", {}, {}, 4};
    s.intro = "Each row: the CPU render with features '" + features->to_string() + "', the same without vertex lighting "
              "(probes only), the path-traced reference (" + std::to_string(a.paths) + " paths per pixel, " +
              std::to_string(bounces) + " bounces; noisy by design, raise --paths), and the relative error of the "
              "default render per " + std::to_string(a.block) + " px block, |ours - reference| / max(reference, 5% of the "
              "mean lit level), on luminance. Grey: no geometry in one of the images.";
    tools::ReportTable t{"error per camera (luminance, pixels hit in both)",
                         {"camera", "eye", "target", "mean relative error", "block relative error", "bias", "leak / lit"}, {}};
    for (const auto& r : results) {
      auto png = [&](const render::Image& im) -> format::Result<std::string> {
        auto bytes = render::encode_png(im, a.exposure);
        if (!bytes) return format::Error{format::ErrorCode::kIo, 0, bytes.error().message};
        return tools::base64(*bytes);
      };
      const auto e = tools::block_error({r.ours.width, r.ours.height, r.ours.rgba},
                                        {r.reference.width, r.reference.height, r.reference.rgba}, a.block, 0.05 * lit);
      const auto heat = tools::heat_map_rgba8(e, r.ours.width, r.ours.height, 1.0);
      auto heat_png = render::encode_png_rgba8(r.ours.width, r.ours.height, heat);
      auto p0 = png(r.ours), p1 = png(r.probes_only), p2 = png(r.reference);
      if (!p0 || !p1 || !p2 || !heat_png) return fail(kExitFailure, "cannot encode the PNG images");
      const std::uint32_t w = r.ours.width, h = r.ours.height;
      s.figures.push_back({r.camera.name + ": default features", *p0, "", w, h, false});
      s.figures.push_back({r.camera.name + ": probes only", *p1, "", w, h, false});
      s.figures.push_back({r.camera.name + ": path-traced reference", *p2, "", w, h, false});
      s.figures.push_back({r.camera.name + ": relative error of the default", tools::base64(*heat_png), "", w, h, true});
      t.rows.push_back({r.camera.name, vec_text(r.camera.eye), vec_text(r.camera.target), fixed(100.0 * r.compare.mean_relative, 1) + "%",
                        fixed(100.0 * r.compare.block_relative, 1) + "%", fixed(100.0 * r.compare.bias, 1) + "%",
                        fixed(100.0 * r.compare.leak_ratio, 2) + "%"});
      cameras_json.push_back({{"name", r.camera.name},
                              {"eye", {r.camera.eye.x, r.camera.eye.y, r.camera.eye.z}},
                              {"target", {r.camera.target.x, r.camera.target.y, r.camera.target.z}},
                              {"fovy_degrees", r.camera.fovy_degrees},
                              {"mean_relative_error", r.compare.mean_relative},
                              {"block_relative_error", r.compare.block_relative},
                              {"bias", r.compare.bias},
                              {"leak_ratio", r.compare.leak_ratio},
                              {"render_ms", r.ours_ms},
                              {"pathtrace_seconds", r.reference_s}});
    }
    s.figures.push_back({"colour scale of the relative error", "", tools::heat_scale_svg(1.0), 0, 0, false});
    s.tables.push_back(std::move(t));
    page.sections.push_back(std::move(s));
  }

  // Leaks.
  nlohmann::json leaks_json = nlohmann::json::array();
  {
    tools::ReportSection s{"leaks", "Where the bake leaks most", "", {}, {}, 0};
    s.intro = "Blocks of " + std::to_string(a.block) + " px where the reference is dark (below " +
              fixed(100.0 * lo_opt.dark_fraction, 0) + "% of the lit level " + fixed(lit, 4) +
              ") and our render (default features, or probes only) is brighter, largest excess first, one per " + fixed(static_cast<double>(separation), 1) +
              " m; the position is where the ray of the block's brightest-excess pixel meets the scene.";
    if (leaks.empty()) s.intro += " None found.";
    tools::ReportTable t{"leaks", {"#", "camera", "render", "pixel", "world position (m)", "ours", "reference", "excess", "excess / lit"}, {}};
    for (std::size_t i = 0; i < leaks.size(); ++i) {
      const auto& l = leaks[i];
      t.rows.push_back({std::to_string(i + 1), l.camera, l.render, std::to_string(l.block.pixel_x) + ", " + std::to_string(l.block.pixel_y),
                        vec_text(l.position), fixed(l.block.ours, 4), fixed(l.block.reference, 4), fixed(l.block.excess, 4),
                        fixed(100.0 * l.block.excess / lit, 1) + "%"});
      leaks_json.push_back({{"camera", l.camera},
                            {"render", l.render},
                            {"pixel", {l.block.pixel_x, l.block.pixel_y}},
                            {"position", {l.position.x, l.position.y, l.position.z}},
                            {"ours", l.block.ours},
                            {"reference", l.block.reference},
                            {"excess", l.block.excess},
                            {"excess_over_lit", l.block.excess / lit}});
    }
    s.tables.push_back(std::move(t));
    page.sections.push_back(std::move(s));
  }

  if (play) {
    tools::ReportSection s{"play", "Fly-through", "", {}, {}, 1};
    s.intro = "Per-frame stats of `overcast play` (" + a.play + "): what the World and the renderer hold, and what each frame uploaded.";
    const auto series_peak = [](const tools::PlaySeries& series) { return *std::max_element(series.values.begin(), series.values.end()); };
    const auto series_sum = [](const tools::PlaySeries& series) {
      std::uint64_t t = 0;
      for (std::uint64_t v : series.values) t += v;
      return t;
    };
    tools::ReportTable t{"along the path (" + std::to_string(play->panels[0].series[0].values.size()) + " frames)",
                         {"series", "peak per frame", "sum over frames"}, {}};
    for (const auto& panel : play->panels)
      for (const auto& series : panel.series)
        t.rows.push_back({series.label, tools::format_bytes(series_peak(series)), tools::format_bytes(series_sum(series))});
    s.tables.push_back(std::move(t));
    std::string svg = tools::render_play_svg(*play);
    if (svg.rfind("<?xml", 0) == 0) svg.erase(0, svg.find('\n') + 1);  // inline: no XML declaration
    s.figures.push_back({"memory and uploads per frame", "", svg, 0, 0, false});
    page.sections.push_back(std::move(s));
  }

  const std::string html = tools::render_report_html(page);
  if (auto w = format::write_file_atomic(a.output, std::as_bytes(std::span(html.data(), html.size()))); !w)
    return fail(exit_code(w.error().code, Stage::kWriting), a.output + ": " + error_text(w.error()));
  progress.finish();
  const double total = seconds_since(t_start);
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["bytes"] = html.size();
    j["file"] = a.file;
    j["scene"] = a.scene;
    j["bounds"] = {{lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z}};
    j["budget_source"] = budget->source;
    j["fits"] = over.empty();
    j["lit"] = lit;
    j["width"] = a.size.width;
    j["height"] = a.size.height;
    j["paths"] = a.paths;
    j["bounces"] = bounces;
    j["cameras"] = cameras_json;
    j["leaks"] = leaks_json;
    j["seconds"] = total;
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("%s: %s, %zu camera%s, %zu leak%s listed%s, %.1f s\n", a.output.c_str(), tools::format_bytes(html.size()).c_str(),
                results.size(), results.size() == 1 ? "" : "s", leaks.size(), leaks.size() == 1 ? "" : "s",
                over.empty() ? "" : ", OVER BUDGET", total);
  }
  return kExitOk;
}

}  // namespace

void register_report(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "report",
                                 "Write one self-contained HTML page about a bake (settings, budget, "
                                 "top view, renders against the reference, leaks)",
                                 run_report);
  sub->add_option("file", args->file, "the .ovc bake")->required();
  sub->add_option("--scene", args->scene, "the glTF scene the bake was made from")->required();
  add_any_scene_flag(*sub, args->any_scene);
  sub->add_option("-o,--output", args->output, "the HTML page to write")->required();
  sub->add_option("--budget", args->budget, "budget for the bytes chart: ps4 (default), a byte count or a budget JSON file");
  add_size_option(*sub, args->size, "a page of 12 images that opens fast");
  sub->add_option("--paths", args->paths, "reference: paths per pixel (default 16, a page of 3 cameras in seconds; render --backend pathtrace takes 256 for one view)")->check(CLI::Range(1u, 65536u));
  sub->add_option("--bounces", args->bounces, "reference: bounces (default: the bake's, at most 3)")->check(CLI::Range(0u, 64u));
  sub->add_option("--seed", args->seed, "reference: random seed (default 1)");
  sub->add_option("--cameras", args->cameras, "framing cameras: 1 (overview) to 3 (and two inside views; default)")
      ->check(CLI::Range(1u, 3u));
  sub->add_option("--block", args->block, "block side in pixels for the heat map and the leaks (default 8)")
      ->check(CLI::Range(1u, 256u));
  sub->add_option("--leaks", args->leaks, "leaks listed (default 8)")->check(CLI::Range(0u, 1000u));
  sub->add_option("--features", args->features, "features of the default render (as render --features; default all)");
  sub->add_option("--exposure", args->exposure, "PNG exposure scale (default 1)")->check(kPositiveFinite);
  sub->add_option("--play", args->play, "a fly-through's stats.json (overcast play): adds its memory and upload chart");
  add_json_flag(*sub, args->json, "print a summary as JSON (output, bytes, cameras, leaks)");
  exit_codes_footer(*sub, "0 once the page is written, over budget or not (the page and --json say so), 2 also for a --scene other than the baked one (unless --any-scene)");
}

}  // namespace overcast::cli
