#include "tools_gpu_audit.hpp"

#include <algorithm>
#include <utility>

#include <overcast/runtime/world.hpp>

namespace overcast::tools {

namespace {
format::Error invalid(const std::string& what) { return format::Error{format::ErrorCode::kInvalidArgument, 0, what}; }

// The atlas and the slots of every cell the World holds now (their records: LuminanceStats::wanted_bytes).
std::uint64_t wanted_bytes(const runtime::World& world, const render::GpuBudgetPlan& plan) {
  std::uint64_t slots = 0;
  for (std::uint32_t c : world.resident_cells()) {
    auto cell = world.cell(c);
    if (cell) slots += (std::uint64_t{cell->probe_count} + plan.slot_probes - 1) / plan.slot_probes;
  }
  return plan.atlas_bytes + slots * plan.slot_bytes;
}
}  // namespace

nlohmann::json gpu_plan_json(const render::GpuBudgetPlan& plan) {
  return {{"budget_bytes", plan.budget_bytes},   {"slot_probes", plan.slot_probes},
          {"slot_bytes", plan.slot_bytes},       {"atlas_bytes", plan.atlas_bytes},
          {"fixed_bytes", plan.fixed_bytes},     {"pool_slots", plan.pool_slots},
          {"pool_bytes", plan.pool_bytes},       {"luminance_fixed_bytes", plan.luminance_fixed_bytes},
          {"luminance_level_bytes", plan.luminance_level_bytes}, {"luminance_pool_bytes", plan.luminance_pool_bytes},
          {"allocated_bytes", plan.allocated_bytes}};
}

format::Result<GpuAudit> audit_gpu(const std::string& file, const format::Container& container, std::uint64_t gpu_budget,
                                   std::uint32_t slot_probes, std::uint32_t atlas_blocks, std::span<const glm::vec3> path,
                                   float radius) {
  runtime::WorldOptions wo;
  wo.worker_thread = false;
  wo.atlas_blocks = atlas_blocks;
  auto world = runtime::World::from_memory(container.bytes(), wo);
  if (!world) return invalid(file + ": " + world.error().message);
  runtime::World& w = **world;
  auto plan = render::plan_gpu_budget(w, gpu_budget, slot_probes, atlas_blocks);
  if (!plan) return invalid(file + ": " + plan.error().message);
  GpuAudit out;
  out.plan = *plan;
  render::ResidencyOptions ro;
  ro.slot_probes = slot_probes;
  ro.budget_bytes = plan->pool_budget_bytes;
  auto residency = render::ProbeResidency::create(w, ro);
  if (!residency) return invalid(file + ": " + residency.error().message);
  render::LuminanceResidencyOptions lo;
  lo.budget_bytes = plan->luminance_pool_bytes;
  auto luminance = render::LuminanceResidency::create(w, lo);
  if (!luminance) return invalid(file + ": " + luminance.error().message);
  const auto frame = [&](const glm::vec3& camera) {
    const render::ResidencyStats st = (*residency)->sync(w, camera);
    const render::LuminanceStats ls = (*luminance)->sync(w, camera);
    const std::uint64_t used = plan->atlas_bytes + st.used_bytes + ls.used_bytes;
    out.waiting_mesh_frames += ls.meshes_waiting;
    out.peak_used_bytes = std::max(out.peak_used_bytes, used);
    out.peak_wanted_bytes = std::max(out.peak_wanted_bytes, wanted_bytes(w, *plan) + ls.wanted_bytes);
    out.waiting_cell_frames += st.cells_waiting;
    return used;
  };
  if (path.empty()) {
    out.mode = "all-resident";
    w.update_all();
    w.wait_idle();
    frame(glm::vec3(0.0f));
  } else {
    out.mode = "camera-path";
    for (const glm::vec3& camera : path) {
      w.update(camera, radius);
      w.wait_idle();
      out.used_per_frame.push_back(frame(camera));
    }
  }
  return out;
}

}  // namespace overcast::tools
