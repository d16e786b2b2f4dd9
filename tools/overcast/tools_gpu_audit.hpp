// The GPU side of `overcast audit` (spec/budgets.md, "GPU"): the renderer's device memory for
// streamed lighting under a GPU budget, computed by the same code that sizes it at runtime
// (render::plan_gpu_budget, render::ProbeResidency, render::LuminanceResidency) over a runtime::World of the file, so the
// audit's figures are the bytes the Vulkan backend allocates and the slots it fills, to the byte.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <overcast/format/container.hpp>
#include <overcast/format/result.hpp>
#include <overcast/render/residency.hpp>

namespace overcast::tools {

struct GpuAudit {
  render::GpuBudgetPlan plan;
  /// Device bytes the wanted cells would take (the atlas plus the slots of every cell the World
  /// holds and the records of their vertex-lit meshes), the largest frame: everything resident
  /// without a camera path. Judged: the budget is met when the pools can hold every wanted cell
  /// (<= budget).
  std::uint64_t peak_wanted_bytes = 0;
  std::uint64_t peak_used_bytes = 0;            ///< the atlas, the used slots and the mirrored records, largest frame
  std::vector<std::uint64_t> used_per_frame;    ///< camera path: the same after each frame
  std::uint64_t waiting_cell_frames = 0;        ///< cells the World held that the pool could not, summed over frames
  std::uint64_t waiting_mesh_frames = 0;        ///< vertex-lit meshes the World held that the record pool could not, summed
  std::string mode;                             ///< "all-resident" or "camera-path"
};

/// Opens `container` (the file `file`, on its mapping) as an engine does (runtime::World, no
/// worker, no CPU cap, an atlas of `atlas_blocks`) and sizes the GPU side for `gpu_budget`: the
/// plan, then along `path` (each frame World::update(camera, radius), wait_idle,
/// ProbeResidency::sync and LuminanceResidency::sync with no upload cap), or
/// with every cell resident when the path is empty. kInvalidArgument when the budget is below
/// the level's fixed GPU bytes (both numbers in the message).
format::Result<GpuAudit> audit_gpu(const std::string& file, const format::Container& container, std::uint64_t gpu_budget,
                                   std::uint32_t slot_probes, std::uint32_t atlas_blocks, std::span<const glm::vec3> path,
                                   float radius);

/// The plan as JSON, the same keys in `audit --json` and `play`'s stats.json.
nlohmann::json gpu_plan_json(const render::GpuBudgetPlan& plan);

}  // namespace overcast::tools
