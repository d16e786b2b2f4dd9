// The runtime's World from memory (runtime module): open with a budget, stream every cell in,
// query probes and irradiance, place and update an atlas object. Each input runs as it is and
// repaired (ovc_fixup.hpp), so that mutations reach the open-time content checks.
#include <memory>
#include <vector>

#include "fuzz_common.hpp"
#include <overcast/format/container.hpp>
#include <overcast/runtime/world.hpp>
#include "ovc_fixup.hpp"

namespace {

using namespace overcast;

void exercise(std::span<const std::byte> bytes) {
  runtime::WorldOptions options;
  options.budget_bytes = 64u << 20;  // a hostile file may not make the runtime hold more
  options.atlas_blocks = 4;
  options.worker_thread = false;     // deterministic: cells load inside update_all()
  auto opened = runtime::World::from_memory(bytes, options);
  // A file that validates has finite, sane lighting: the runtime opens it (when it fits the
  // budget) and what it returns is finite. The runtime needs a probe_layout section, which
  // validate does not require (spec/container.md 5.2 rule 4: "present whenever any probe
  // section is"), so the open is promised only for files that have one.
  const bool valid = format::validate_memory(bytes).valid;
  if (!opened) {
    OVERCAST_FUZZ_CHECK(!opened.error().message.empty());
    auto c = format::Container::from_memory(bytes);
    const bool has_layout = c && c->find(format::SectionType::kProbeLayout) != nullptr;
    if (valid && has_layout && opened.error().code != runtime::Errc::kOverBudget) {
      std::fprintf(stderr, "valid file refused by the runtime: %s\n", opened.error().message.c_str());
      OVERCAST_FUZZ_CHECK(!valid);
    }
    return;
  }
  runtime::World& w = **opened;
  w.update_all();
  w.wait_idle();
  const runtime::StreamingStats stats = w.streaming().stats();
  OVERCAST_FUZZ_CHECK(stats.resident_bytes <= stats.budget_bytes);
  if (valid) OVERCAST_FUZZ_CHECK(stats.load_failures == 0);
  const auto probes = w.probes();
  OVERCAST_FUZZ_CHECK(probes.positions.size() == w.probe_count());
  const glm::vec3 points[] = {{0, 0, 0}, {1.5f, 0.5f, -2}, {-40, 3, 17}};
  const glm::vec3 normal(0, 1, 0);
  for (const glm::vec3& p : points) {
    runtime::NeighborList near;
    w.nearest_probes(p, near);
    OVERCAST_FUZZ_CHECK(near.size() <= near.capacity());
    for (const bool occlusion : {true, false}) {
      runtime::WeightOptions wo;
      wo.occlusion = occlusion;
      auto e = w.irradiance(p, normal, wo);
      if (e && valid) OVERCAST_FUZZ_CHECK(fuzz::finite(*e));
      auto s = w.sample(p, normal, wo);
      (void)s;
      auto st = w.static_irradiance(p, normal, wo);
      if (st && valid) OVERCAST_FUZZ_CHECK(fuzz::finite(*st));
    }
  }
  // The engine's view of the file: every cell's and mesh's ranges lie inside their sections.
  for (std::uint32_t c = 0; c < w.cell_count(); ++c) {
    auto cell = w.cell(c);
    OVERCAST_FUZZ_CHECK(cell.ok());
    OVERCAST_FUZZ_CHECK(std::uint64_t{cell->first_probe} + cell->probe_count <= w.probe_count());
    OVERCAST_FUZZ_CHECK(std::uint64_t{cell->first_mesh} + cell->mesh_count <= w.mesh_count());
  }
  OVERCAST_FUZZ_CHECK(!w.cell(static_cast<std::uint32_t>(w.cell_count())).ok());
  for (std::uint32_t m = 0; m < w.mesh_count(); ++m) {
    auto mesh = w.mesh(m);
    OVERCAST_FUZZ_CHECK(mesh.ok() && mesh->vertices.size() == mesh->entry.vertex_count);
    for (const codec::VertexLuminanceRecord& r : mesh->vertices) (void)r.bits;  // in range (ASan)
  }
  if (w.probe_count() > 0) {
    const glm::vec3 first(probes.positions[0].position[0], probes.positions[0].position[1],
                          probes.positions[0].position[2]);
    if (valid) OVERCAST_FUZZ_CHECK(fuzz::finite(first));
  }
  runtime::Obb box;
  box.center = glm::vec3(0.5f, 0.5f, 0.5f);
  auto id = w.add_object(box);
  if (id) {
    (void)w.update_objects();
    box.center = glm::vec3(3, 1, -2);
    box.half_extents = glm::vec3(2, 0.25f, 1);
    OVERCAST_FUZZ_CHECK(w.set_object_box(*id, box).ok());
    (void)w.update_objects();
    for (const codec::Sh3Rgb& t : w.atlas().texels()) {
      for (const glm::vec3& c : t.c) {
        if (valid) OVERCAST_FUZZ_CHECK(fuzz::finite(c));
      }
    }
    std::vector<std::uint32_t> changed;
    w.take_changed_blocks(changed);
    OVERCAST_FUZZ_CHECK(changed.size() <= 1);
    OVERCAST_FUZZ_CHECK(w.remove_object(*id).ok());
  }
  w.update(glm::vec3(0.0f), 1.0f);
  w.wait_idle();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return overcast::fuzz::exercise_as_is_and_repaired(data, size, exercise);
}
