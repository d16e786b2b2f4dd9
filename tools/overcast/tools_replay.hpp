// Camera-path replay of `overcast audit` through the real runtime streaming pool
// (runtime/streaming.hpp), so the audit measures what an engine would hold, frame by frame.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "tools_audit.hpp"

namespace overcast::tools {

struct ReplayResult {
  std::vector<std::uint64_t> resident_per_frame;  ///< pool bytes (fixed + cells) after each frame
  CategoryBytes peak{};          ///< per category, each its own maximum over frames
  std::uint64_t peak_frame = 0;  ///< frame of the largest total
  std::uint64_t pool_peak_bytes = 0;  ///< the pool's own peak counter (includes in-flight loads)
  /// Replayed again with the pool capped at the total budget (when there is one): cells within
  /// the radius that the pool could not hold once idle, summed over frames. 0 = never degraded.
  std::optional<std::uint64_t> dropped_at_budget;
};

/// Streams the cells of `a` along `path` (camera positions, metres) with streaming radius
/// `radius`: every frame update(), then wait_idle(), then the resident set is read back. The pool
/// runs without a worker thread, so the result is deterministic. Errors name the problem.
format::Result<ReplayResult> replay_camera_path(const Accounting& a, std::span<const glm::vec3> path, float radius,
                                                std::optional<std::uint64_t> total_budget);

}  // namespace overcast::tools
