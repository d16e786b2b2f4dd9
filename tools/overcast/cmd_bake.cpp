// overcast bake SCENE.gltf|glb -o OUT.ovc [options]: probe SH, occlusion and vertex luminance
// by path tracing (baker::bake), written atomically. Before tracing it states its estimate
// (baker::estimate_bake, calibrated by a sample of the work) and refuses a bake whose estimated
// peak memory is over --max-memory. Exit 0 ok, 1 internal or I/O failure, 2 bad input (scene,
// sky, probe file, settings), 3 over --max-memory; nothing is written unless the bake succeeds.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake_report.hpp"
#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/shard.hpp>
#include <overcast/baker/sky.hpp>
#include "tools_budget.hpp"
#include "tools_memory.hpp"

namespace overcast::cli {
namespace {

struct BakeArgs {
  std::string scene;
  std::string output;
  std::string sky = "cie-overcast:1";
  float spacing = 1.0f;
  std::vector<float> bounds;  // empty, or 6 finite numbers (CLI11 checks the count)
  std::string probes;
  unsigned rays = 256;
  unsigned probe_rays_max = 0;
  float probe_noise = 0.1f;
  unsigned bounces = baker::kDefaultBounces;
  std::string bounce_cache = "on";
  unsigned occlusion_rays = 256;
  std::string occlusion_model = "box";
  std::string vertex_lighting = "all";
  std::string mesh_lighting = "auto";
  std::string light_sources = "auto";
  float cell = 16.0f;
  unsigned threads = 0;
  std::uint64_t seed = 1;
  bool keep_authoring = false;
  std::string max_memory;  // empty: the default cap
  std::string shard;       // "K/N": bake shard K (0-based) of N into a shard file (spec/shard.md)
  bool json = false;
};

/// "K/N" with 0 <= K < N <= 65536, digits only.
bool parse_shard(const std::string& text, std::uint32_t& k, std::uint32_t& n) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return false;
  auto number = [](const std::string& t, std::uint32_t& v) {
    if (t.empty() || t.size() > 6) return false;
    v = 0;
    for (char c : t) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + static_cast<std::uint32_t>(c - '0');
    }
    return true;
  };
  return number(text.substr(0, slash), k) && number(text.substr(slash + 1), n) && n >= 1 && n <= 65536 && k < n;
}

/// "sky", "2 lights + 1 emissive mesh", "sky + 1 light": what lit the bake, for the summary line.
std::string light_summary(const baker::BakeReport& r) {
  std::string out = r.light_sources == "lights" ? "" : "sky";
  auto add = [&](std::uint64_t n, const char* one, const char* many) {
    if (n == 0) return;
    out += (out.empty() ? "" : " + ") + std::to_string(n) + " " + (n == 1 ? one : many);
  };
  add(r.punctual_lights, "light", "lights");
  add(r.emissive_meshes, "emissive mesh", "emissive meshes");
  return out;
}

/// The bake's phases for --json (a full bake and a shard alike).
template <class Phases>
nlohmann::ordered_json phases_json(const Phases& phases) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& ph : phases) {
    out.push_back({{"name", ph.name},
                   {"items", ph.items},
                   {"rays_traced", ph.rays_traced},
                   {"seconds", ph.seconds},
                   {"rays_per_second", ph.rays_per_second}});
  }
  return out;
}

std::string rate(double rays_per_second) {
  char buf[32];
  if (rays_per_second >= 1e6) {
    std::snprintf(buf, sizeof buf, "%.2f Mrays/s", rays_per_second / 1e6);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f krays/s", rays_per_second / 1e3);
  }
  return buf;
}

std::string mega(std::uint64_t n) {
  char buf[32];
  if (n >= 10'000'000) std::snprintf(buf, sizeof buf, "%.0f M", static_cast<double>(n) / 1e6);
  else if (n >= 1'000'000) std::snprintf(buf, sizeof buf, "%.2f M", static_cast<double>(n) / 1e6);
  else std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(n));
  return buf;
}

std::string seconds_text(double s) {
  char buf[32];
  if (s < 10.0) std::snprintf(buf, sizeof buf, "%.2g s", s);
  else if (s < 600.0) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
  return buf;
}

nlohmann::ordered_json estimate_json(const baker::BakeEstimate& e, const tools::MemoryCap& cap) {
  nlohmann::ordered_json j;
  j["probes"] = e.probes;
  j["vertices"] = e.vertices;
  j["triangles"] = e.triangles;
  j["mesh_test_points"] = e.mesh_test_points;
  j["threads"] = e.threads;
  j["rays"] = e.rays_max;  // at most
  j["rays_expected"] = e.rays_expected;
  j["peak_memory_bytes"] = e.memory.peak;
  j["max_memory_bytes"] = cap.bytes;
  j["max_memory_source"] = cap.source;
  j["output_bytes"] = e.output_bytes;
  j["seconds"] = e.seconds;
  j["calibration_seconds"] = e.calibration_seconds;
  j["calibration_items"] = e.calibration_items;
  j["memory"] = {{"fixed", e.memory.fixed},     {"workers", e.memory.workers}, {"scene", e.memory.scene},
                 {"loading", e.memory.loading}, {"tracer", e.memory.tracer},   {"bake", e.memory.bake},
                 {"data", e.memory.data},       {"writing", e.memory.writing}};
  return j;
}

/// "2645 probes, 12 vertices, 12 triangles; at most 1.23 M rays; peak memory 45 MiB (limit ...);
/// output 444 KiB" (+ "; about 0.4 s" once calibrated).
std::string estimate_text(const baker::BakeEstimate& e, const tools::MemoryCap& cap, bool calibrated) {
  std::string t = std::to_string(e.probes) + " probes, " + std::to_string(e.vertices) + " vertices, " +
                  std::to_string(e.triangles) + " triangles; ";
  if (calibrated) t += "about " + mega(e.rays_expected) + " rays (at most " + mega(e.rays_max) + "); ";
  else t += "at most " + mega(e.rays_max) + " rays; ";
  t += "peak memory " + tools::format_bytes(e.memory.peak);
  t += cap.bytes > 0 ? " (limit " + tools::format_bytes(cap.bytes) + ", " + cap.source + ")" : " (no limit)";
  t += "; output " + tools::format_bytes(e.output_bytes);
  if (calibrated) t += "; about " + seconds_text(e.seconds) + " on " + std::to_string(e.threads) + " threads";
  return t;
}

int run_bake(const BakeArgs& a) {
  std::uint32_t shard_index = 0, shard_count = 0;
  if (!a.shard.empty() && !parse_shard(a.shard, shard_index, shard_count)) {
    print_error("bake", "--shard '" + a.shard + "': expected K/N with 0 <= K < N <= 65536 (K counts from 0)");
    return kExitBadInput;
  }
  auto scene = baker::load_gltf(a.scene);
  if (!scene) return fail("bake", scene.error().message, scene.error().code, Stage::kReading);
  auto sky = baker::Sky::parse(a.sky);
  if (!sky) return fail("bake", sky.error().message, sky.error().code, Stage::kReading);
  // What the loader skipped or approximated (not fatal): said on stderr and in --json.
  const baker::LoadSummary& loaded = scene->load_summary;
  if (loaded.degenerate_triangles + loaded.non_finite_triangles > 0) {
    print_error("bake", "note: " + a.scene + ": skipped " + std::to_string(loaded.degenerate_triangles) +
                            " degenerate and " + std::to_string(loaded.non_finite_triangles) + " non-finite triangles");
  }
  for (const std::string& n : loaded.notes) print_error("bake", "note: " + a.scene + ": " + n);
  baker::BakeSettings s;
  s.spacing = a.spacing;
  if (const auto sources = baker::parse_light_sources(a.light_sources)) {
    s.light_sources = *sources;
  } else {
    print_error("bake", "--light-sources must be auto, sky, lights or both (got '" + a.light_sources + "')");
    return kExitBadInput;
  }
  if (auto used = baker::resolve_light_sources(s.light_sources, *scene); !used) {
    return fail("bake", a.scene + ": " + used.error().message, used.error().code, Stage::kReading);
  }
  if (!a.bounds.empty()) {
    const glm::vec3 lo(a.bounds[0], a.bounds[1], a.bounds[2]), hi(a.bounds[3], a.bounds[4], a.bounds[5]);
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) {
      print_error("bake", "--bounds: expected x0,y0,z0,x1,y1,z1 with min <= max");
      return kExitBadInput;
    }
    s.bounds = std::make_pair(lo, hi);
  }
  if (!a.probes.empty()) {
    auto probes = baker::load_probe_positions(a.probes);
    if (!probes) return fail("bake", probes.error().message, probes.error().code, Stage::kReading);
    s.probes = std::move(*probes);
  }
  s.rays = a.rays;
  s.probe_rays_max = a.probe_rays_max;
  s.probe_noise = a.probe_noise;
  s.bounces = a.bounces;
  s.bounce_cache = a.bounce_cache == "on";  // CLI11 checked the name
  s.occlusion_rays = a.occlusion_rays;
  codec::parse_occlusion_model(a.occlusion_model, s.occlusion_model);  // CLI11 checked the name
  s.vertex_lighting = *baker::parse_vertex_lighting(a.vertex_lighting);  // CLI11 checked the names
  s.mesh_lighting = *baker::parse_mesh_lighting(a.mesh_lighting);
  s.cell = a.cell;
  s.threads = a.threads;
  s.seed = a.seed;
  s.keep_authoring = a.keep_authoring;

  tools::MemoryCap cap;
  if (a.max_memory.empty()) {
    cap = tools::default_memory_cap();
  } else {
    auto m = tools::parse_memory_size(a.max_memory);
    if (!m) return fail("bake", m.error().message, m.error().code, Stage::kReading);
    cap.bytes = *m;
    cap.source = "--max-memory";
  }

  // Units first: a model in centimetres is often refused just below for its grid's size.
  const std::vector<std::string> warnings = baker::scale_warnings(*scene, s);
  for (const std::string& w : warnings) print_error("bake", "warning: " + a.scene + ": " + w);
  // The estimate, before anything big is allocated: refused settings exit here like bake() would.
  auto estimate = baker::estimate_bake(*scene, *sky, s);
  if (!estimate) return fail("bake", estimate.error().message, estimate.error().code, Stage::kReading);
  if (cap.bytes > 0 && estimate->memory.peak > cap.bytes) {
    print_error("bake", a.scene + ": the bake would need about " + tools::format_bytes(estimate->memory.peak) +
                            " of memory at its peak, more than the limit of " + tools::format_bytes(cap.bytes) + " (" +
                            cap.source + "); nothing was traced or written. Estimate: " + estimate_text(*estimate, cap, false) +
                            ". Use a larger --spacing, --bounds, fewer --rays, or raise --max-memory (0: no limit)");
    if (a.json) {
      nlohmann::ordered_json j;
      j["error"] = "over --max-memory";
      j["output"] = nullptr;
      j["estimate"] = estimate_json(*estimate, cap);
      j["warnings"] = warnings;
      std::cout << j.dump(2) << '\n';
    }
    return kExitOverBudget;
  }

  baker::BakeEstimate calibrated = *estimate;
  auto before_tracing = [&](const baker::BakeEstimate& e) {
    calibrated = e;
    if (stderr_is_terminal()) std::cerr << "estimate: " << estimate_text(e, cap, true) << '\n' << std::flush;
    return true;
  };

  Progress progress(true);
  auto on_progress = [&](std::string_view phase, double fraction, std::uint64_t rays, double seconds) {
    std::string detail = rate(seconds > 0 ? static_cast<double>(rays) / seconds : 0.0);
    if (fraction > 0.01 && fraction < 1.0) {
      char buf[32];
      std::snprintf(buf, sizeof buf, ", %.0f s left", seconds * (1.0 - fraction) / fraction);
      detail += buf;
    }
    progress.update(phase, fraction, detail);
  };
  if (shard_count > 0) {
    auto shard = baker::bake_shard(*scene, *sky, s, shard_index, shard_count, on_progress, before_tracing);
    progress.finish();
    if (!shard) return fail("bake", shard.error().message, shard.error().code, Stage::kReading);
    auto written = baker::write_shard_file(a.output, *shard);
    if (!written) return fail("bake", a.output + ": " + written.error().message, written.error().code, Stage::kWriting);
    std::uint64_t vertices = 0;
    for (const auto& m : shard->meshes) vertices += m.vertices.size();
    const double rps = shard->seconds > 0 ? static_cast<double>(shard->rays_traced) / shard->seconds : 0.0;
    if (a.json) {
      nlohmann::ordered_json j;
      j["output"] = a.output;
      j["shard"] = shard_index;
      j["shard_count"] = shard_count;
      j["plan_cells"] = shard->plan_cells;
      j["first_cell"] = shard->first_cell;
      j["end_cell"] = shard->end_cell;
      j["probes"] = shard->probes.size();
      j["meshes"] = shard->meshes.size();
      j["vertices"] = vertices;
      j["bake_probes"] = shard->probe_count;
      j["bake_meshes"] = shard->mesh_count;
      j["bake_vertices"] = shard->vertex_count;
      j["rays_traced"] = shard->rays_traced;
      j["seconds"] = shard->seconds;
      j["rays_per_second"] = rps;
      j["estimate"] = estimate_json(calibrated, cap);
      j["warnings"] = warnings;
      j["phases"] = phases_json(shard->phases);
      std::cout << j.dump(2) << '\n';
    } else {
      std::cout << a.output << ": shard " << shard_index << "/" << shard_count << ", plan cells [" << shard->first_cell << ", "
                << shard->end_cell << ") of " << shard->plan_cells << ": " << shard->probes.size() << " of " << shard->probe_count
                << " probes, " << vertices << " of " << shard->vertex_count << " vertices (" << shard->meshes.size() << " of "
                << shard->mesh_count << " meshes), " << shard->rays_traced << " rays in " << shard->seconds << " s ("
                << rate(rps) << ")\n";
    }
    return kExitOk;
  }
  auto result = baker::bake(*scene, *sky, s, on_progress, before_tracing);
  progress.finish();
  if (!result) return fail("bake", result.error().message, result.error().code, Stage::kReading);
  auto written = baker::write_bake(a.output, *result);
  if (!written) return fail("bake", a.output + ": " + written.error().message, written.error().code, Stage::kWriting);
  const baker::BakeReport& r = result->report;
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    put_bake_report(j, r);
    j["seconds"] = r.seconds;
    j["rays_per_second"] = r.rays_per_second;
    j["estimate"] = estimate_json(calibrated, cap);
    j["warnings"] = warnings;
    j["skipped_degenerate_triangles"] = loaded.degenerate_triangles;
    j["skipped_non_finite_triangles"] = loaded.non_finite_triangles;
    j["skipped_point_line_primitives"] = loaded.point_line_primitives;
    j["load_notes"] = loaded.notes;
    j["phases"] = phases_json(r.phases);
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << a.output << ": " << r.probes << " probes (" << r.invalid_probes << " invalid, " << r.moved_probes
              << " moved, " << r.refined_probes << " refined), " << r.vertices << " vertices (" << r.meshes << " meshes, " << r.meshes_lit_by_probes
              << " lit by probes), lit by " << light_summary(r) << ", " << r.rays_traced << " rays in " << r.seconds << " s ("
              << rate(r.rays_per_second) << ")";
    if (loaded.degenerate_triangles + loaded.non_finite_triangles > 0) {
      std::cout << "; skipped " << loaded.degenerate_triangles << " degenerate, " << loaded.non_finite_triangles
                << " non-finite triangles";
    }
    std::cout << "\n";
  }
  return kExitOk;
}

}  // namespace

void register_bake(CLI::App& app, CommandContext& ctx) {
  auto [sub, a] = add_command(app, ctx, "bake", "Bake probe and vertex lighting for a glTF scene", run_bake);
  sub->add_option("scene", a->scene, "the scene (.gltf or .glb)")->required();
  sub->add_option("-o,--output", a->output, "the .ovc file to write")->required();
  sub->add_option("--sky", a->sky, "uniform:R,G,B | cie-overcast:LZ | FILE.exr (lat-long, row 0 = +Y)")
      ->capture_default_str();
  sub->add_option("--light-sources", a->light_sources,
                  "sky, lights (the scene's KHR_lights_punctual lights and emissive materials), both, or auto "
                  "(both when the scene has lights, else sky)")
      ->capture_default_str();
  sub->add_option("--spacing", a->spacing, "metres between grid probes")->capture_default_str()->check(CLI::PositiveNumber);
  add_number_list_option(*sub, "--bounds", a->bounds, 6,
                         "grid bounds x0,y0,z0,x1,y1,z1 (default: scene bounds + one spacing)");
  sub->add_option("--probes", a->probes, "explicit probe positions (.json or .csv) instead of a grid");
  sub->add_option("--rays", a->rays, "rays per probe and per vertex")->capture_default_str()->check(CLI::Range(1u, 1u << 20));
  sub->add_option("--probe-rays-max", a->probe_rays_max,
                  "adaptive: a probe (or vertex) whose irradiance is noisier than --probe-noise traces more batches of "
                  "--rays, up to this many rays (0: 4 x --rays; --rays: off)")
      ->capture_default_str()
      ->check(CLI::Range(0u, 1u << 22));
  sub->add_option("--probe-noise", a->probe_noise,
                  "adaptive: target relative standard error of a probe's irradiance (largest of six axes) and of a "
                  "vertex's (at its normal)")
      ->capture_default_str()
      ->check(CLI::Range(1e-4f, 1.0f));
  sub->add_option("--bounces", a->bounces, "Lambertian bounces, at most: the first 3 for certain, the rest by Russian roulette")->capture_default_str()->check(CLI::Range(0u, 64u));
  sub->add_option("--bounce-cache", a->bounce_cache,
                  "on (a primary ray that hits a wall takes the irradiance gathered once in its cell, spec/lighting.md "
                  "12.5) | off (every primary ray follows its own path)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--occlusion-rays", a->occlusion_rays, "closest-hit rays per probe for occlusion (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0u, 1u << 20));
  sub->add_option("--occlusion-model", a->occlusion_model,
                  "box (record version 2, container 1.3: points beside thin walls get no light from their far side; "
                  "the fit costs about 5.7x the blend's) | blend (version 1, every reader)")
      ->capture_default_str()
      ->check(CLI::IsMember({"blend", "box"}));
  sub->add_option("--vertex-lighting", a->vertex_lighting, "none | all")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "all"}));
  sub->add_option("--mesh-lighting", a->mesh_lighting,
                  "auto (measure per mesh whether its vertices reproduce its lighting; else probes per pixel) | vertex | probes")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "vertex", "probes"}));
  sub->add_option("--cell", a->cell, "streaming cell size, metres")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--threads", a->threads, "worker threads (0: all cores)")->capture_default_str();
  sub->add_option("--seed", a->seed, "random seed")->capture_default_str();
  sub->add_flag("--keep-authoring", a->keep_authoring, "also store float SH, occlusion fits and vertex luminance");
  sub->add_option("--max-memory", a->max_memory,
                  "refuse the bake (exit 3, nothing traced or written) when its estimated peak memory is over this: "
                  "bytes, or with a unit (512M, 8G, 2GiB, 1.5GB; K/M/G/T are binary); 0: no limit "
                  "(default: 50% of physical memory, or of the cgroup limit when lower)");
  sub->add_option("--shard", a->shard,
                  "K/N: trace only shard K (0-based) of N of the work, split by streaming cell and balanced by rays, into a "
                  "shard file at -o (spec/shard.md); `overcast merge` assembles the N files into the container this bake "
                  "would write, byte for byte");
  add_json_flag(*sub, a->json,
                "print a JSON summary (probes, invalid_probes, vertices, meshes, meshes_lit_by_probes, rays_traced, seconds, "
                "rays_per_second, estimate, warnings, skipped_degenerate_triangles, skipped_non_finite_triangles, "
                "skipped_point_line_primitives, load_notes, phases)");
  sub->footer(
      "Before tracing, bake estimates what it will take: probes, vertices, triangles, rays (at most, and\n"
      "about), peak memory, output bytes and time. Peak memory is an upper bound: the scene, Embree's\n"
      "buffers and BVH (256 bytes per triangle), the bake's arrays, the assembled data, the output\n"
      "buffers and zstd contexts, plus 32 MiB + 2 MiB per hardware thread. The time comes from a\n"
      "calibration run that traces a small deterministic sample of every phase (about 2%, at most\n"
      "256 items) and extrapolates its CPU time: the time on idle cores, up to the file write. The\n"
      "estimate is printed on stderr when that is a terminal and is the \"estimate\" object of --json.\n"
      "Scenes whose size suggests other units than metres (more than 2 km across, or over 100000\n"
      "probes and 50 spacings across; or less than 2 spacings across) get a warning on stderr (and\n"
      "in \"warnings\"). Exit codes: 0 ok, 1 I/O or internal failure, 2 bad input, 3 over --max-memory.");
}

}  // namespace overcast::cli
