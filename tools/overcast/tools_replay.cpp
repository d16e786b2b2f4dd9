#include "tools_replay.hpp"

#include <algorithm>
#include <limits>

#include <overcast/runtime/streaming.hpp>

namespace overcast::tools {
namespace {

// The audit only counts bytes: loading a cell does nothing.
class CountingLoader final : public runtime::CellLoader {
 public:
  runtime::Result<void> load(std::uint32_t) override { return {}; }
  void unload(std::uint32_t) override {}
};

constexpr int kTotal = static_cast<int>(Category::kTotal);

std::vector<runtime::CellFootprint> footprints(const Accounting& a) {
  std::vector<runtime::CellFootprint> out;
  out.reserve(a.cells.size());
  for (const auto& c : a.cells) {
    runtime::CellFootprint f;
    f.bytes = c.bytes[kTotal];
    f.bounds_min = c.bounds_min;
    f.bounds_max = c.bounds_max;
    out.push_back(f);
  }
  return out;
}

format::Error pool_error(const runtime::Error& e) {
  return format::Error{format::ErrorCode::kInvalidArgument, 0,
                       std::string("streaming pool: ") + runtime::errc_name(e.code) + ": " + e.message};
}

}  // namespace

format::Result<ReplayResult> replay_camera_path(const Accounting& a, std::span<const glm::vec3> path, float radius,
                                                std::optional<std::uint64_t> total_budget) {
  ReplayResult out;
  CountingLoader loader;
  runtime::StreamingOptions options;
  options.fixed_bytes = a.always_resident[kTotal];
  options.worker_thread = false;
  auto pool = runtime::StreamingPool::create(footprints(a), loader, options);
  if (!pool) return pool_error(pool.error());
  out.peak = a.always_resident;
  for (std::size_t frame = 0; frame < path.size(); ++frame) {
    (*pool)->update(path[frame], radius);
    (*pool)->poll();
    (*pool)->wait_idle();
    CategoryBytes now = a.always_resident;
    for (std::uint32_t cell : (*pool)->resident_cells()) {
      for (int k = 0; k < kCategoryCount; ++k) now[k] += a.cells[cell].bytes[k];
    }
    const std::uint64_t pool_bytes = (*pool)->stats().resident_bytes;
    out.resident_per_frame.push_back(pool_bytes);
    if (pool_bytes > out.peak[kTotal] || frame == 0) out.peak_frame = frame;
    for (int k = 0; k < kCategoryCount; ++k) out.peak[k] = std::max(out.peak[k], now[k]);
    out.peak[kTotal] = std::max(out.peak[kTotal], pool_bytes);
  }
  out.pool_peak_bytes = (*pool)->stats().peak_bytes;

  if (total_budget && *total_budget >= options.fixed_bytes) {
    runtime::StreamingOptions capped = options;
    capped.budget_bytes = *total_budget;
    auto limited = runtime::StreamingPool::create(footprints(a), loader, capped);
    if (!limited) return pool_error(limited.error());
    std::uint64_t dropped = 0;
    for (const auto& p : path) {
      (*limited)->update(p, radius);
      (*limited)->poll();
      (*limited)->wait_idle();
      for (std::uint32_t c = 0; c < a.cells.size(); ++c) {
        const auto& cell = a.cells[c];
        if (distance_to_box(p, cell.bounds_min, cell.bounds_max) <= radius && !(*limited)->resident(c)) ++dropped;
      }
    }
    out.dropped_at_budget = dropped;
  }
  return out;
}

}  // namespace overcast::tools
