// overcast audit FILE.ovc --budget B [--camera-path PATH.csv] [--radius M] [--json] [--svg OUT.svg]
// Bytes per category and per streaming cell, the peak resident set (all loaded, worst case over
// every camera position for a radius, or along a camera path replayed through the runtime
// streaming pool), checked against a budget (spec/budgets.md).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>
#include "tools_audit.hpp"
#include "tools_budget.hpp"
#include "tools_gpu_audit.hpp"
#include "tools_replay.hpp"
#include "tools_svg.hpp"

namespace overcast::cli {
namespace {

using tools::Category;
using tools::CategoryBytes;
using tools::kCategoryCount;

struct AuditArgs {
  std::string file;
  std::string budget = "ps4";
  std::string camera_path;
  std::optional<float> radius;
  std::string svg;
  bool json = false;
  std::size_t cells_shown = 10;
  std::uint32_t atlas_blocks = runtime::WorldOptions{}.atlas_blocks;
  std::uint32_t slot_probes = render::ResidencyOptions{}.slot_probes;
};

constexpr int kTotal = static_cast<int>(Category::kTotal);

nlohmann::json limit_json(const std::optional<std::uint64_t>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json category_bytes_json(const CategoryBytes& b) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kCategoryCount; ++k) j[std::string(tools::category_key(static_cast<Category>(k)))] = b[k];
  return j;
}

int run_audit(const AuditArgs& args) {
  const char* cmd = "audit";
  auto budget = tools::parse_budget_argument(args.budget);
  if (!budget) return fail(cmd, budget.error().message, budget.error().code, Stage::kReading);
  std::vector<glm::vec3> path;
  if (!args.camera_path.empty()) {
    bool ok = false;
    const std::string text = read_text(args.camera_path, ok);
    if (!ok) {
      print_error(cmd, args.camera_path + ": cannot read the camera path");
      return kExitBadInput;
    }
    auto p = tools::parse_camera_path(text, args.camera_path);
    if (!p) return fail(cmd, p.error().message, p.error().code, Stage::kReading);
    path = std::move(*p);
  }
  auto container = format::Container::open(args.file);
  if (!container) {
    return fail(cmd, args.file + ": " + error_text(container.error()), container.error().code, Stage::kReading);
  }
  auto acc = tools::audit_file(args.file, *container, args.atlas_blocks);
  if (!acc) return fail(cmd, acc.error().message, acc.error().code, Stage::kReading);

  // The peak: everything loaded, the worst case over all camera positions, or the camera path.
  const float radius = args.radius.value_or(2.0f * acc->cell_size);
  CategoryBytes peak = acc->resident_total;
  std::string mode = "all-resident";
  nlohmann::json streaming_json = nlohmann::json::object();
  std::vector<std::uint64_t> per_frame;
  if (!path.empty()) {
    auto replay = tools::replay_camera_path(*acc, path, radius, (*budget)[Category::kTotal]);
    if (!replay) {
      print_error(cmd, replay.error().message);
      return kExitFailure;  // the streaming pool refused what the audit accounted: internal
    }
    peak = replay->peak;
    mode = "camera-path";
    per_frame = replay->resident_per_frame;
    streaming_json["replayed_through"] = "runtime::StreamingPool";
    streaming_json["frames"] = path.size();
    streaming_json["peak_frame"] = replay->peak_frame;
    streaming_json["pool_peak_bytes"] = replay->pool_peak_bytes;
    streaming_json["resident_bytes_per_frame"] = per_frame;
    if (replay->dropped_at_budget) streaming_json["dropped_cell_frames_at_budget"] = *replay->dropped_at_budget;
  } else if (args.radius) {
    const auto w = tools::worst_case_resident(*acc, radius);
    peak = w.upper_bound;  // conservative: no camera position anywhere can hold more
    mode = "worst-case-radius";
    streaming_json["sampled_peak_bytes"] = w.achieved[kTotal];
    streaming_json["sampled_peak_at"] = {w.where.x, w.where.y, w.where.z};
    streaming_json["sample_step_m"] = w.step;
    streaming_json["positions_sampled"] = w.positions;
  }
  streaming_json["mode"] = mode;
  streaming_json["radius_m"] = mode == "all-resident" ? nlohmann::json(nullptr) : nlohmann::json(radius);
  streaming_json["cell_size_m"] = acc->cell_size;
  streaming_json["cells"] = acc->cells.size();

  // A path away from the level streams nothing there, and "fits" says nothing of it: say so.
  std::vector<std::string> warnings;
  if (!path.empty() && !acc->cells.empty()) {
    std::size_t away = 0, first = 0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      float nearest = std::numeric_limits<float>::max();
      for (const auto& c : acc->cells) nearest = std::min(nearest, tools::distance_to_box(path[i], c.bounds_min, c.bounds_max));
      if (nearest > radius) {
        if (away++ == 0) first = i;
      }
    }
    if (away > 0) {
      warnings.push_back(std::to_string(away) + " of " + std::to_string(path.size()) + " camera positions (the first: number " +
                         std::to_string(first + 1) + ") are farther than the radius (" + std::to_string(static_cast<int>(std::lround(radius))) +
                         " m) from every cell of the level: nothing streams there");
    }
  }
  for (const auto& w : warnings) print_error(cmd, "warning: " + w);

  auto over = tools::overages(peak, *budget);
  // The GPU side, when the budget has one: the renderer's pool and atlas along the same frames.
  std::optional<tools::GpuAudit> gpu;
  if (budget->gpu) {
    auto g = tools::audit_gpu(args.file, *budget->gpu, args.slot_probes, args.atlas_blocks, path, radius);
    if (!g) return fail(cmd, g.error().message, g.error().code, Stage::kReading);  // below the fixed bytes: exit 2
    gpu = std::move(*g);
  }
  const bool gpu_fits = !gpu || gpu->peak_wanted_bytes <= gpu->plan.budget_bytes;
  const bool fits = over.empty() && gpu_fits;

  if (!args.svg.empty()) {
    tools::AuditChart chart;
    chart.title = "overcast audit: " + args.file + " (" + budget->source + ")";
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      chart.bars.push_back({std::string(tools::category_label(c)), peak[k], (*budget)[c]});
    }
    chart.resident_per_frame = per_frame;
    chart.total_limit = (*budget)[Category::kTotal];
    chart.plot_note = mode == "all-resident" ? "no camera path: everything resident"
                                             : "no camera path: worst case over all positions shown in the bars";
    const std::string svg = tools::render_audit_svg(chart);
    auto w = format::write_file_atomic(args.svg, std::as_bytes(std::span(svg.data(), svg.size())));
    if (!w) return fail(cmd, args.svg + ": " + error_text(w.error()), w.error().code, Stage::kWriting);
  }

  for (const auto& o : over) {
    print_error(cmd, "over budget: " + std::string(tools::category_label(o.category)) + " " +
                         tools::format_bytes(o.bytes) + " (" + std::to_string(o.bytes) + " B) > budget " +
                         tools::format_bytes(o.limit) + " (" + std::to_string(o.limit) + " B), over by " +
                         tools::format_bytes(o.bytes - o.limit));
  }

  if (!gpu_fits) {
    print_error(cmd, "over budget: gpu " + tools::format_bytes(gpu->peak_wanted_bytes) + " (" +
                         std::to_string(gpu->peak_wanted_bytes) + " B) wanted > budget " +
                         tools::format_bytes(gpu->plan.budget_bytes) + " (" + std::to_string(gpu->plan.budget_bytes) +
                         " B): the probe pool cannot hold every wanted cell");
  }

  if (args.json) {
    nlohmann::json j;
    j["file"] = args.file;
    j["fits"] = fits;
    j["warnings"] = warnings;
    j["budget_bytes"] = limit_json((*budget)[Category::kTotal]);
    j["budget_source"] = budget->source;
    j["total_bytes"] = acc->resident_total[kTotal];
    j["file_bytes"] = container->file_size();
    j["section_bytes"] = acc->file_bytes;
    j["not_resident_bytes"] = acc->not_resident_bytes;
    j["peak_resident_bytes"] = peak[kTotal];
    j["peak_mode"] = mode;
    nlohmann::json cats = nlohmann::json::object();
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      cats[std::string(tools::category_key(c))] = {
          {"bytes", acc->resident_total[k]},
          {"peak_resident_bytes", peak[k]},
          {"always_resident_bytes", acc->always_resident[k]},
          {"budget_bytes", limit_json((*budget)[c])},
          {"fits", !(*budget)[c] || peak[k] <= *(*budget)[c]}};
    }
    j["categories"] = cats;
    j["overages"] = nlohmann::json::array();
    for (const auto& o : over) {
      j["overages"].push_back({{"category", tools::category_key(o.category)}, {"bytes", o.bytes}, {"budget_bytes", o.limit}});
    }
    j["sections"] = nlohmann::json::array();
    for (const auto& s : acc->sections) {
      j["sections"].push_back({{"name", s.name}, {"type", s.type}, {"stored_bytes", s.stored}, {"decoded_bytes", s.decoded},
                               {"resident", s.resident},
                               {"category", s.category ? nlohmann::json(tools::category_key(*s.category)) : nlohmann::json(nullptr)}});
    }
    j["cells"] = nlohmann::json::array();
    for (const auto& c : acc->cells) {
      j["cells"].push_back({{"index", c.index}, {"coord", c.coord}, {"probes", c.probes}, {"meshes", c.meshes},
                            {"vertices", c.vertices}, {"bytes", category_bytes_json(c.bytes)}});
    }
    j["streaming"] = streaming_json;
    if (gpu) {
      nlohmann::json g = tools::gpu_plan_json(gpu->plan);
      g["mode"] = gpu->mode;
      g["peak_wanted_bytes"] = gpu->peak_wanted_bytes;
      g["peak_used_bytes"] = gpu->peak_used_bytes;
      g["waiting_cell_frames"] = gpu->waiting_cell_frames;
      g["fits"] = gpu_fits;
      if (!gpu->used_per_frame.empty()) g["used_bytes_per_frame"] = gpu->used_per_frame;
      j["gpu"] = g;
    } else {
      j["gpu"] = nullptr;
    }
    if (!args.svg.empty()) j["svg"] = args.svg;
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("%s: container %u.%u, %s on disk, %s resident when fully loaded (%s)\n", args.file.c_str(),
                container->version_major(), container->version_minor(), tools::format_bytes(container->file_size()).c_str(),
                tools::format_bytes(acc->resident_total[kTotal]).c_str(), budget->source.c_str());
    if (mode == "camera-path") {
      std::printf("peak: along the camera path (%zu frames, radius %.1f m, runtime streaming pool)\n", path.size(),
                  static_cast<double>(radius));
    } else if (mode == "worst-case-radius") {
      std::printf("peak: worst case over every camera position, radius %.1f m (upper bound; %llu positions sampled)\n",
                  static_cast<double>(radius), static_cast<unsigned long long>(streaming_json["positions_sampled"].get<std::uint64_t>()));
    } else {
      std::printf("peak: everything resident (no --radius or --camera-path)\n");
    }
    std::printf("\n%-16s %12s %14s %12s  %s\n", "category", "all loaded", "peak resident", "budget", "");
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      const auto& lim = (*budget)[c];
      const bool ok = !lim || peak[k] <= *lim;
      std::printf("%-16s %12s %14s %12s  %s\n", std::string(tools::category_label(c)).c_str(),
                  tools::format_bytes(acc->resident_total[k]).c_str(), tools::format_bytes(peak[k]).c_str(),
                  lim ? tools::format_bytes(*lim).c_str() : "-", lim ? (ok ? "ok" : "OVER") : "");
    }
    if (acc->not_resident_bytes) {
      std::printf("(not resident: %s of metadata, authoring and unknown sections)\n",
                  tools::format_bytes(acc->not_resident_bytes).c_str());
    }
    if (!acc->cells.empty()) {
      std::vector<const tools::CellBytes*> order;
      for (const auto& c : acc->cells) order.push_back(&c);
      std::stable_sort(order.begin(), order.end(),
                       [](const auto* a, const auto* b) { return a->bytes[kTotal] > b->bytes[kTotal]; });
      const std::size_t n = std::min(args.cells_shown, order.size());
      std::printf("\n%zu streaming cells of %.1f m; the %zu largest:\n%6s %16s %8s %10s %12s\n", acc->cells.size(),
                  static_cast<double>(acc->cell_size), n, "cell", "coord", "probes", "vertices", "bytes");
      for (std::size_t i = 0; i < n; ++i) {
        const auto& c = *order[i];
        char coord[48];
        std::snprintf(coord, sizeof coord, "(%d,%d,%d)", c.coord[0], c.coord[1], c.coord[2]);
        std::printf("%6u %16s %8u %10llu %12s\n", c.index, coord, c.probes, static_cast<unsigned long long>(c.vertices),
                    tools::format_bytes(c.bytes[kTotal]).c_str());
      }
    }
    if (gpu) {
      std::printf("\ngpu (%s, %u-probe slots): %s allocated (%s probe pool, %s atlas), %s wanted at peak, budget %s  %s\n",
                  gpu->mode == "camera-path" ? "along the camera path" : "everything resident", gpu->plan.slot_probes,
                  tools::format_bytes(gpu->plan.allocated_bytes).c_str(), tools::format_bytes(gpu->plan.pool_bytes).c_str(),
                  tools::format_bytes(gpu->plan.atlas_bytes).c_str(), tools::format_bytes(gpu->peak_wanted_bytes).c_str(),
                  tools::format_bytes(gpu->plan.budget_bytes).c_str(), gpu_fits ? "ok" : "OVER");
    }
    std::printf("\n%s\n", fits ? "fits the budget" : "OVER BUDGET");
    if (!args.svg.empty()) std::printf("chart: %s\n", args.svg.c_str());
  }
  return fits ? kExitOk : kExitOverBudget;
}

}  // namespace

void register_audit(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "audit", "Audit a container against a memory budget", run_audit);
  sub->add_option("file", args->file, "Container to audit (.ovc)")->required();
  sub->add_option("--budget", args->budget,
                  "Budget: a byte count (48MiB), a budget JSON file, or ps4[:key=size,...] (spec/budgets.md); "
                  "default ps4, as report's")
      ->capture_default_str();
  sub->add_option("--camera-path", args->camera_path, "CSV of camera positions x,y,z (metres), one per frame");
  sub->add_option("--radius", args->radius, "Streaming radius in metres (default with a camera path: 2 cells)")
      ->check(kNonNegativeFinite)
      ->check(CLI::Range(0.0f, 1e7f));
  sub->add_option("--svg", args->svg, "Write a bar chart and resident-bytes plot to this SVG file");
  sub->add_option("--cells", args->cells_shown, "Streaming cells listed in the table (default 10)");
  sub->add_option("--atlas-blocks", args->atlas_blocks,
                  "Volumetric atlas capacity the engine opens the world with (objects; counted as 'atlas')")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1u << 20));
  sub->add_option("--slot-probes", args->slot_probes, "Probes per slot of the renderer's GPU probe pool (with a gpu budget)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 65536u));
  add_json_flag(*sub, args->json, "Print a JSON report instead of the table");
  exit_codes_footer(*sub, "3 over budget (each overage named; also a GPU budget the path does not fit)");
}

}  // namespace overcast::cli
