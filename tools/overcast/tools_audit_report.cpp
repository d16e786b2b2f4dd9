#include "tools_audit_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <overcast/format/container.hpp>
#include "tools_replay.hpp"

namespace overcast::tools {
namespace {

constexpr int kTotal = static_cast<int>(Category::kTotal);

nlohmann::json limit_json(const std::optional<std::uint64_t>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json category_bytes_json(const CategoryBytes& b) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kCategoryCount; ++k) j[std::string(category_key(static_cast<Category>(k)))] = b[k];
  return j;
}

/// A path away from the level streams nothing there, and "fits" says nothing of it: say so.
std::vector<std::string> away_warnings(const Accounting& acc, const std::vector<glm::vec3>& path, float radius) {
  std::vector<std::string> warnings;
  if (path.empty() || acc.cells.empty()) return warnings;
  std::size_t away = 0, first = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    float nearest = std::numeric_limits<float>::max();
    for (const auto& c : acc.cells) nearest = std::min(nearest, distance_to_box(path[i], c.bounds_min, c.bounds_max));
    if (nearest > radius && away++ == 0) first = i;
  }
  if (away > 0) {
    warnings.push_back(std::to_string(away) + " of " + std::to_string(path.size()) + " camera positions (the first: number " +
                       std::to_string(first + 1) + ") are farther than the radius (" +
                       std::to_string(static_cast<int>(std::lround(radius))) + " m) from every cell of the level: nothing streams there");
  }
  return warnings;
}

// The audit of an open container with a parsed budget.
format::Result<AuditReport> audit_container(const AuditRequest& request, Budget budget, const format::Container& container,
                                            bool& internal) {
  internal = false;
  AuditReport r;
  r.file = request.file;
  r.budget = std::move(budget);
  r.version_major = container.version_major();
  r.version_minor = container.version_minor();
  r.file_size = container.file_size();
  auto acc = audit_file(request.file, container, request.atlas_blocks);
  if (!acc) return acc.error();
  r.accounting = std::move(*acc);
  const Accounting& a = r.accounting;
  const std::vector<glm::vec3>& path = request.camera_path;

  // The peak: everything loaded, the worst case over all camera positions, or the camera path.
  r.radius = request.radius.value_or(2.0f * a.cell_size);
  r.frames = path.size();
  r.peak = a.resident_total;
  r.mode = "all-resident";
  r.streaming = nlohmann::json::object();
  if (!path.empty()) {
    auto replay = replay_camera_path(a, path, r.radius, r.budget[Category::kTotal]);
    if (!replay) {
      internal = true;  // the streaming pool refused what the audit accounted
      return replay.error();
    }
    r.peak = replay->peak;
    r.mode = "camera-path";
    r.resident_per_frame = replay->resident_per_frame;
    r.streaming["replayed_through"] = "runtime::StreamingPool";
    r.streaming["frames"] = path.size();
    r.streaming["peak_frame"] = replay->peak_frame;
    r.streaming["pool_peak_bytes"] = replay->pool_peak_bytes;
    r.streaming["resident_bytes_per_frame"] = r.resident_per_frame;
    if (replay->dropped_at_budget) r.streaming["dropped_cell_frames_at_budget"] = *replay->dropped_at_budget;
  } else if (request.radius) {
    const WorstCase w = worst_case_resident(a, r.radius);
    r.peak = w.upper_bound;  // conservative: no camera position anywhere can hold more
    r.mode = "worst-case-radius";
    r.streaming["sampled_peak_bytes"] = w.achieved[kTotal];
    r.streaming["sampled_peak_at"] = {w.where.x, w.where.y, w.where.z};
    r.streaming["sample_step_m"] = w.step;
    r.streaming["positions_sampled"] = w.positions;
  }
  r.streaming["mode"] = r.mode;
  r.streaming["radius_m"] = r.mode == "all-resident" ? nlohmann::json(nullptr) : nlohmann::json(r.radius);
  r.streaming["cell_size_m"] = a.cell_size;
  r.streaming["cells"] = a.cells.size();
  r.warnings = away_warnings(a, path, r.radius);
  r.overages = overages(r.peak, r.budget);
  // The GPU side, when the budget has one: the renderer's pool and atlas along the same frames.
  if (r.budget.gpu) {
    auto g = audit_gpu(request.file, container, *r.budget.gpu, request.slot_probes, request.atlas_blocks, path, r.radius);
    if (!g) return g.error();  // below the fixed bytes
    r.gpu = std::move(*g);
  }
  r.gpu_fits = !r.gpu || r.gpu->peak_wanted_bytes <= r.gpu->plan.budget_bytes;
  r.fits = r.overages.empty() && r.gpu_fits;
  return r;
}

}  // namespace

format::Result<AuditReport> audit_report(const AuditRequest& request, bool& internal) {
  internal = false;
  auto budget = parse_budget_argument(request.budget);  // before the file: its errors come first
  if (!budget) return budget.error();
  auto container = format::Container::open(request.file);
  if (!container) {
    format::Error e = container.error();
    e.message = request.file + ": " + (e.code == format::ErrorCode::kInvalidArgument ? e.message : format::to_string(e));
    return e;
  }
  return audit_container(request, std::move(*budget), *container, internal);
}

format::Result<AuditReport> audit_report(const AuditRequest& request, const format::Container& container, bool& internal) {
  internal = false;
  auto budget = parse_budget_argument(request.budget);
  if (!budget) return budget.error();
  return audit_container(request, std::move(*budget), container, internal);
}

nlohmann::json audit_json(const AuditReport& r) {
  const Accounting& a = r.accounting;
  nlohmann::json j;
  j["file"] = r.file;
  j["fits"] = r.fits;
  j["warnings"] = r.warnings;
  j["budget_bytes"] = limit_json(r.budget[Category::kTotal]);
  j["budget_source"] = r.budget.source;
  j["total_bytes"] = a.resident_total[kTotal];
  j["file_bytes"] = r.file_size;
  j["section_bytes"] = a.file_bytes;
  j["not_resident_bytes"] = a.not_resident_bytes;
  j["peak_resident_bytes"] = r.peak[kTotal];
  j["peak_mode"] = r.mode;
  nlohmann::json cats = nlohmann::json::object();
  for (int k = 0; k < kCategoryCount; ++k) {
    const auto c = static_cast<Category>(k);
    cats[std::string(category_key(c))] = {{"bytes", a.resident_total[k]},
                                          {"peak_resident_bytes", r.peak[k]},
                                          {"always_resident_bytes", a.always_resident[k]},
                                          {"budget_bytes", limit_json(r.budget[c])},
                                          {"fits", !r.budget[c] || r.peak[k] <= *r.budget[c]}};
  }
  j["categories"] = cats;
  j["overages"] = nlohmann::json::array();
  for (const auto& o : r.overages) {
    j["overages"].push_back({{"category", category_key(o.category)}, {"bytes", o.bytes}, {"budget_bytes", o.limit}});
  }
  j["sections"] = nlohmann::json::array();
  for (const auto& s : a.sections) {
    j["sections"].push_back({{"name", s.name}, {"type", s.type}, {"stored_bytes", s.stored}, {"decoded_bytes", s.decoded},
                             {"resident", s.resident},
                             {"category", s.category ? nlohmann::json(category_key(*s.category)) : nlohmann::json(nullptr)}});
  }
  j["cells"] = nlohmann::json::array();
  for (const auto& c : a.cells) {
    j["cells"].push_back({{"index", c.index}, {"coord", c.coord}, {"probes", c.probes}, {"meshes", c.meshes},
                          {"vertices", c.vertices}, {"bytes", category_bytes_json(c.bytes)}});
  }
  j["streaming"] = r.streaming;
  if (r.gpu) {
    nlohmann::json g = gpu_plan_json(r.gpu->plan);
    g["mode"] = r.gpu->mode;
    g["peak_wanted_bytes"] = r.gpu->peak_wanted_bytes;
    g["peak_used_bytes"] = r.gpu->peak_used_bytes;
    g["waiting_cell_frames"] = r.gpu->waiting_cell_frames;
    g["waiting_mesh_frames"] = r.gpu->waiting_mesh_frames;
    g["fits"] = r.gpu_fits;
    if (!r.gpu->used_per_frame.empty()) g["used_bytes_per_frame"] = r.gpu->used_per_frame;
    j["gpu"] = g;
  } else {
    j["gpu"] = nullptr;
  }
  return j;
}

}  // namespace overcast::tools
