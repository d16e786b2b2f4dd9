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
#include "tools_audit_report.hpp"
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

int run_audit(const AuditArgs& args) {
  const char* cmd = "audit";
  tools::AuditRequest request;
  request.file = args.file;
  request.budget = args.budget;
  request.radius = args.radius;
  request.atlas_blocks = args.atlas_blocks;
  request.slot_probes = args.slot_probes;
  if (!args.camera_path.empty()) {
    bool ok = false;
    const std::string text = read_text(args.camera_path, ok);
    if (!ok) {
      print_error(cmd, args.camera_path + ": cannot read the camera path");
      return kExitBadInput;
    }
    auto p = tools::parse_camera_path(text, args.camera_path);
    if (!p) return fail(cmd, p.error().message, p.error().code, Stage::kReading);
    request.camera_path = std::move(*p);
  }
  bool internal = false;
  auto report = tools::audit_report(request, internal);
  if (!report) {
    if (internal) {
      print_error(cmd, report.error().message);
      return kExitFailure;  // the streaming pool refused what the audit accounted: internal
    }
    return fail(cmd, report.error().message, report.error().code, Stage::kReading);
  }
  const tools::AuditReport& r = *report;
  const tools::Accounting& acc = r.accounting;
  const tools::Budget& budget = r.budget;
  const CategoryBytes& peak = r.peak;
  const std::string& mode = r.mode;
  const float radius = r.radius;
  const std::optional<tools::GpuAudit>& gpu = r.gpu;
  const bool gpu_fits = r.gpu_fits;
  const bool fits = r.fits;
  for (const auto& w : r.warnings) print_error(cmd, "warning: " + w);

  if (!args.svg.empty()) {
    tools::AuditChart chart;
    chart.title = "overcast audit: " + args.file + " (" + budget.source + ")";
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      chart.bars.push_back({std::string(tools::category_label(c)), peak[k], budget[c]});
    }
    chart.resident_per_frame = r.resident_per_frame;
    chart.total_limit = budget[Category::kTotal];
    chart.plot_note = mode == "all-resident" ? "no camera path: everything resident"
                                             : "no camera path: worst case over all positions shown in the bars";
    const std::string svg = tools::render_audit_svg(chart);
    auto w = format::write_file_atomic(args.svg, std::as_bytes(std::span(svg.data(), svg.size())));
    if (!w) return fail(cmd, args.svg + ": " + error_text(w.error()), w.error().code, Stage::kWriting);
  }

  for (const auto& o : r.overages) {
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
    nlohmann::json j = tools::audit_json(r);
    if (!args.svg.empty()) j["svg"] = args.svg;
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("%s: container %u.%u, %s on disk, %s resident when fully loaded (%s)\n", args.file.c_str(),
                r.version_major, r.version_minor, tools::format_bytes(r.file_size).c_str(),
                tools::format_bytes(acc.resident_total[kTotal]).c_str(), budget.source.c_str());
    if (mode == "camera-path") {
      std::printf("peak: along the camera path (%zu frames, radius %.1f m, runtime streaming pool)\n", static_cast<std::size_t>(r.frames),
                  static_cast<double>(radius));
    } else if (mode == "worst-case-radius") {
      std::printf("peak: worst case over every camera position, radius %.1f m (upper bound; %llu positions sampled)\n",
                  static_cast<double>(radius), static_cast<unsigned long long>(r.streaming["positions_sampled"].get<std::uint64_t>()));
    } else {
      std::printf("peak: everything resident (no --radius or --camera-path)\n");
    }
    std::printf("\n%-16s %12s %14s %12s  %s\n", "category", "all loaded", "peak resident", "budget", "");
    for (int k = 0; k < kCategoryCount; ++k) {
      const auto c = static_cast<Category>(k);
      const auto& lim = budget[c];
      const bool ok = !lim || peak[k] <= *lim;
      std::printf("%-16s %12s %14s %12s  %s\n", std::string(tools::category_label(c)).c_str(),
                  tools::format_bytes(acc.resident_total[k]).c_str(), tools::format_bytes(peak[k]).c_str(),
                  lim ? tools::format_bytes(*lim).c_str() : "-", lim ? (ok ? "ok" : "OVER") : "");
    }
    if (acc.not_resident_bytes) {
      std::printf("(not resident: %s of metadata, authoring and unknown sections)\n",
                  tools::format_bytes(acc.not_resident_bytes).c_str());
    }
    if (!acc.cells.empty()) {
      std::vector<const tools::CellBytes*> order;
      for (const auto& c : acc.cells) order.push_back(&c);
      std::stable_sort(order.begin(), order.end(),
                       [](const auto* a, const auto* b) { return a->bytes[kTotal] > b->bytes[kTotal]; });
      const std::size_t n = std::min(args.cells_shown, order.size());
      std::printf("\n%zu streaming cells of %.1f m; the %zu largest:\n%6s %16s %8s %10s %12s\n", acc.cells.size(),
                  static_cast<double>(acc.cell_size), n, "cell", "coord", "probes", "vertices", "bytes");
      for (std::size_t i = 0; i < n; ++i) {
        const auto& c = *order[i];
        char coord[48];
        std::snprintf(coord, sizeof coord, "(%d,%d,%d)", c.coord[0], c.coord[1], c.coord[2]);
        std::printf("%6u %16s %8u %10llu %12s\n", c.index, coord, c.probes, static_cast<unsigned long long>(c.vertices),
                    tools::format_bytes(c.bytes[kTotal]).c_str());
      }
    }
    if (gpu) {
      std::printf("\ngpu (%s, %u-probe slots): %s allocated (%s probe pool, %s vertex records, %s atlas), %s wanted at "
                  "peak, budget %s  %s\n",
                  gpu->mode == "camera-path" ? "along the camera path" : "everything resident", gpu->plan.slot_probes,
                  tools::format_bytes(gpu->plan.allocated_bytes).c_str(), tools::format_bytes(gpu->plan.pool_bytes).c_str(),
                  tools::format_bytes(gpu->plan.luminance_pool_bytes).c_str(),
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
