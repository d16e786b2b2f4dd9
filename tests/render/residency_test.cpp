// render::ProbeResidency: the renderer's slot pool mirroring the World's resident cells. Oracles:
// the fully resident render of the same camera (every probe of the file, in file order), the
// file's records (what a slot holds), the budget's closed form, and a second pool with another
// poison (a free slot that any lookup read would change the image).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/residency.hpp>
#include <overcast/runtime/world.hpp>
#include "residency_level.hpp"

namespace overcast::render {
namespace {
using test::expect_incremental_equals_whole;
using test::floor_scene;
using test::level;
using test::open;
using test::render;
using test::view;
using test::write;

// The fully resident render: every probe of the file in file order, no streaming.
ProbeRecords whole_file(const format::BakeData& d, float normal_bias) {
  ProbeRecords r = own_probe_records(d.probes, d.probe_sh, d.occlusion, d.layout.occlusion_max_distance);
  r.normal_bias = normal_bias;
  return r;
}

double max_relative_difference(const Image& a, const Image& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    const double x = a.rgba[i], y = b.rgba[i];
    worst = std::max(worst, std::abs(x - y) / std::max(std::abs(y), 1e-6));
  }
  return worst;
}

TEST(ProbeResidency, WithEveryWantedCellInPlaceTheFrameIsTheFullyResidentOne) {
  for (const bool occlusion : {false, true}) {
    const format::BakeData d = level(occlusion);
    const auto bytes = write(d);
    auto world = open(bytes);
    const glm::vec3 camera(8.0f, 1.0f, 8.0f);
    world->update(camera, 4.0f);  // the cells around the middle
    world->wait_idle();
    ASSERT_GT(world->resident_cells().size(), 3u);
    ASSERT_LT(world->resident_cells().size(), 16u);
    ResidencyOptions o;
    o.slot_probes = 20;  // a cell takes 2 slots, the second partly poisoned
    auto res = ProbeResidency::create(*world, o);
    ASSERT_TRUE(res.ok()) << res.error().message;
    const ResidencyStats st = (*res)->sync(*world, camera);
    EXPECT_EQ(st.cells_mirrored, world->resident_cells().size());
    EXPECT_EQ(st.cells_waiting, 0u);
    // Every slot holds the file's records of its cell, in the cell's order.
    for (std::uint32_t c : world->resident_cells()) {
      const auto slots = (*res)->cell_slots(c);
      ASSERT_EQ(slots.size(), 2u);
      const runtime::CellInfo cell = world->cell(c).value();
      const ProbeRecords pool = (*res)->records();
      for (std::uint32_t k = 0; k < cell.probe_count; ++k) {
        const std::size_t at = std::size_t{slots[k / 20]} * 20 + k % 20;
        const format::ProbePosition& want = d.probes[cell.first_probe + k];
        for (int a = 0; a < 3; ++a) EXPECT_EQ(pool.positions[at].position[a], want.position[a]);
        EXPECT_EQ(pool.positions[at].flags, want.flags);
        EXPECT_EQ(std::memcmp(&pool.sh[at], &d.probe_sh[cell.first_probe + k], sizeof(codec::ProbeShRecord)), 0);
      }
    }
    // A view whose lookups stay among the resident cells (straight down onto the middle, 1 m
    // across) renders as the whole file does.
    RenderRequest near = view({8.0f, 0.0f, 8.0f});
    near.camera.eye = {8.0f, 1.2f, 8.01f};
    near.camera.fovy_degrees = 40.0f;
    const ProbeRecords full = whole_file(d, world->static_normal_bias());
    const Image streamed = render((*res)->records(), near);
    const Image whole = render(full, near);
    ASSERT_EQ(streamed.rgba.size(), whole.rgba.size());
    EXPECT_LE(max_relative_difference(streamed, whole), 1e-6) << "occlusion " << occlusion;
    // Every cell wanted (and fitting): the whole level's view, from the pool, is the file's.
    world->update_all();
    world->wait_idle();
    (*res)->sync(*world, camera);
    ASSERT_EQ((*res)->stats().cells_mirrored, 16u);
    const RenderRequest wide = view({8.0f, 0.0f, 8.0f});
    EXPECT_LE(max_relative_difference(render((*res)->records(), wide), render(full, wide)), 1e-6) << "occlusion " << occlusion;
    // Not a vacuous match: the pool with only the middle cells differs from the file far out.
    world->update(camera, 1.0f);
    world->wait_idle();
    (*res)->sync(*world, camera);
    EXPECT_GT(max_relative_difference(render((*res)->records(), wide), render(full, wide)), 1e-3);
  }
}

// Under a pool smaller than the World's resident set, and after evictions, every frame renders
// from the mirrored cells only: two pools that differ only in what their free slots hold give
// the same image, bit for bit.
TEST(ProbeResidency, NoFreedOrUnusedSlotIsEverRead) {
  const format::BakeData d = level(true);
  const auto bytes = write(d);
  auto world = open(bytes);
  ResidencyOptions o;
  o.slot_probes = 32;
  o.budget_bytes = 5 * ProbeResidency::slot_bytes(32) + 7;  // 5 cells of the World's 16
  ResidencyOptions other = o;
  other.poison = -3.0e5f;
  auto a = ProbeResidency::create(*world, o);
  auto b = ProbeResidency::create(*world, other);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ((*a)->stats().slots_total, 5u);
  EXPECT_LE((*a)->pool_bytes(), o.budget_bytes);
  const glm::vec3 path[] = {{2, 1, 2}, {8, 1, 8}, {14, 1, 14}, {14, 1, 2}, {2, 1, 14}};
  world->update_all();
  world->wait_idle();
  for (const glm::vec3& camera : path) {
    world->update(camera, 5.0f);
    world->wait_idle();
    const ResidencyStats sa = (*a)->sync(*world, camera);
    (*b)->sync(*world, camera);
    EXPECT_LE(sa.slots_used, 5u);
    EXPECT_EQ(sa.cells_mirrored + sa.cells_waiting, world->resident_cells().size());
    for (std::uint32_t c = 0; c < world->cell_count(); ++c) {
      if ((*a)->mirrored(c)) {
        EXPECT_TRUE(world->cell(c)->resident) << "the pool holds an evicted cell";
      }
    }
    // The whole floor in view: most of it lies far from the mirrored cells, where a readable
    // free slot (at the origin) would be among a lookup's nearest probes.
    RenderRequest req = view({8.0f, 0.0f, 8.0f});
    req.camera.eye = {8.0f, 14.0f, 20.0f};
    const Image ia = render((*a)->records(), req), ib = render((*b)->records(), req);
    ASSERT_EQ(ia.rgba.size(), ib.rgba.size());
    EXPECT_EQ(std::memcmp(ia.rgba.data(), ib.rgba.data(), ia.rgba.size() * sizeof(float)), 0);
    for (float v : ia.rgba) ASSERT_TRUE(std::isfinite(v) && v < 100.0f);
  }
  EXPECT_GT((*a)->stats().total_uploaded_bytes, 0u);
}

// The budget is hard (closed form, every budget), the upload cap spreads a burst over frames,
// nearest cells first, and what cannot be held is refused up front.
TEST(ProbeResidency, BudgetAndUploadCapHold) {
  const format::BakeData d = level(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  const std::uint64_t slot = ProbeResidency::slot_bytes(32);
  EXPECT_EQ(slot, 32u * (192 + 16));  // a GpuProbe and its kd-tree node per probe (the device layout)
  for (std::uint64_t budget : {slot, slot + 1, 3 * slot - 1, 7 * slot + 100, std::uint64_t{1} << 30}) {
    ResidencyOptions o;
    o.slot_probes = 32;
    o.budget_bytes = budget;
    auto r = ProbeResidency::create(*world, o);
    ASSERT_TRUE(r.ok()) << budget;
    EXPECT_LE((*r)->pool_bytes(), budget);
    EXPECT_EQ((*r)->pool_bytes(), (*r)->stats().slots_total * slot);
    EXPECT_LE((*r)->stats().slots_total, 16u + 512u / 32u + 1u);  // never more than the level needs: cells + probes / slot + 1
  }
  ResidencyOptions tiny;
  tiny.slot_probes = 32;
  tiny.budget_bytes = slot - 1;
  EXPECT_EQ(ProbeResidency::fixed_gpu_bytes(*world, 32), slot);  // every cell holds 32 probes: one slot
  auto refused = ProbeResidency::create(*world, tiny);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(ProbeResidency::pool_slots(*world, tiny), 0u);
  // Both numbers, so the user sees how far off the budget is.
  EXPECT_NE(refused.error().message.find(std::to_string(slot - 1) + " bytes is below the level's fixed GPU bytes, " +
                                         std::to_string(slot)),
            std::string::npos)
      << refused.error().message;
  // Slots of 20 probes: a cell of 32 takes 2, so one slot's budget cannot draw any cell.
  ResidencyOptions narrow;
  narrow.slot_probes = 20;
  narrow.budget_bytes = ProbeResidency::slot_bytes(20) * 2 - 1;
  EXPECT_EQ(ProbeResidency::fixed_gpu_bytes(*world, 20), 2 * ProbeResidency::slot_bytes(20));
  EXPECT_FALSE(ProbeResidency::create(*world, narrow).ok());
  narrow.budget_bytes += 1;
  EXPECT_TRUE(ProbeResidency::create(*world, narrow).ok());
  ResidencyOptions zero;
  zero.slot_probes = 0;
  EXPECT_FALSE(ProbeResidency::create(*world, zero).ok());

  ResidencyOptions capped;
  capped.slot_probes = 32;
  capped.upload_bytes_per_frame = std::uint64_t{2} * 32 * sizeof(GpuProbe);  // two cells a frame
  auto r = ProbeResidency::create(*world, capped);
  ASSERT_TRUE(r.ok());
  world->update_all();
  world->wait_idle();
  const glm::vec3 camera(0.5f, 1.0f, 0.5f);
  const auto distance = [&](std::uint32_t c) {
    const runtime::Residency::Cell rc = world->cell_residency(c);
    const glm::vec3 q = glm::clamp(camera, rc.bounds_min, rc.bounds_max);
    return glm::length(q - camera);
  };
  int frames = 0;
  for (; frames < 20; ++frames) {
    const ResidencyStats st = (*r)->sync(*world, camera);
    EXPECT_LE(st.uploaded_bytes, capped.upload_bytes_per_frame);
    EXPECT_LE(st.cells_uploaded, 2u);
    // Nearest first: every mirrored cell is at least as near as every waiting one.
    float farthest_in = 0.0f, nearest_out = 1e30f;
    for (std::uint32_t c = 0; c < world->cell_count(); ++c) {
      if ((*r)->mirrored(c)) {
        farthest_in = std::max(farthest_in, distance(c));
      } else {
        nearest_out = std::min(nearest_out, distance(c));
      }
    }
    EXPECT_LE(farthest_in, nearest_out) << "frame " << frames;
    if (st.cells_waiting == 0) break;
  }
  EXPECT_EQ(frames, 7);  // 16 cells, 2 a frame: the 8th sync uploads the last two
  EXPECT_EQ((*r)->stats().cells_mirrored, 16u);
  EXPECT_TRUE((*r)->mirrored(0));  // the camera's own cell went first
}

// The engine loop's per-frame update_scene renders exactly what a whole set_scene does, frame by
// frame, with cells evicted and reloaded, a moving atlas object and vertex records bound and
// unbound (the CPU backend; tests/render/vulkan/residency_vulkan_test.cpp on Vulkan).
TEST(ProbeResidency, UpdateSceneRendersAsTheWholeScene) {
  auto cpu = make_cpu_renderer();
  EXPECT_EQ(expect_incremental_equals_whole(*cpu, [] { return make_cpu_renderer(); }), 8);
  auto given = make_cpu_renderer();
  EXPECT_EQ(expect_incremental_equals_whole(*given, [] { return make_cpu_renderer(); }, /*given_blocks=*/true), 8);
  EXPECT_EQ(given->stats().atlas_evaluations, 0u);  // the caller's blocks: the renderer evaluates none
}

// What update_scene refuses: another scene's shape, or indices out of range; the renderer keeps
// rendering what it had.
TEST(ProbeResidency, UpdateSceneRefusesAnotherScene) {
  const format::BakeData d = level(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  auto pool = ProbeResidency::create(*world, ResidencyOptions{});
  ASSERT_TRUE(pool.ok());
  world->update_all();
  world->wait_idle();
  (*pool)->sync(*world, glm::vec3(8, 1, 8));
  auto cpu = make_cpu_renderer();
  Scene scene = floor_scene((*pool)->records());
  ASSERT_TRUE(cpu->set_scene(scene).ok());
  const RenderRequest req = view({8.0f, 0.0f, 8.0f});
  auto before = cpu->render(req);
  ASSERT_TRUE(before.ok());
  const auto refused = [&](const Scene& s, const SceneChanges& c, const std::string& says) {
    auto ok = cpu->update_scene(s, c);
    ASSERT_FALSE(ok.ok()) << says;
    EXPECT_NE(ok.error().message.find(says), std::string::npos) << ok.error().message;
  };
  SceneChanges none;
  Scene more = scene;
  more.meshes.push_back(scene.meshes[0]);
  refused(more, none, "2 meshes, the renderer holds 1");
  Scene other = floor_scene(own_probe_records({format::ProbePosition{}}, {codec::ProbeShRecord{}}));
  refused(other, none, "probe records are not the ones");
  SceneChanges range;
  range.probe_ranges.push_back({scene.lighting.records.positions.size() - 1, 2});
  refused(scene, range, "exceeds the");
  SceneChanges moved;
  moved.moved_meshes.push_back(3);
  refused(scene, moved, "moved mesh 3 does not exist");
  Scene nan = scene;
  nan.meshes[0].positions[1].x = std::nanf("");
  moved.moved_meshes = {0};
  refused(nan, moved, "vertex 1 is not finite");
  Scene fewer = scene;
  fewer.meshes[0].positions.pop_back();
  fewer.meshes[0].normals.pop_back();
  refused(fewer, moved, "has 3 vertices, the renderer holds 4");
  SceneChanges box;
  box.boxes.push_back(0);
  refused(scene, box, "atlas box 0 does not exist");
  auto after = cpu->render(req);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(std::memcmp(before->rgba.data(), after->rgba.data(), before->rgba.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace overcast::render

namespace overcast::render {
namespace {
using test::level_with_meshes;
using test::strip_mesh;
using test::strip_probe_lit;

// The vertex-record pool along a path that loads and evicts cells: every frame it holds the
// file's records of the meshes it says it mirrors, in disjoint ranges inside its budget, the
// poison everywhere else, never a probe-lit mesh; what changed since the last frame lies inside
// the ranges it lists; every vertex-lit mesh of a resident cell is mirrored or waiting.
TEST(LuminanceResidency, MirrorsTheResidentVertexLitMeshesInsideItsBudget) {
  const format::BakeData d = level_with_meshes(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  std::uint64_t level = 0, largest = 0;
  for (std::uint32_t m = 0; m < d.meshes.size(); ++m)
    if (!strip_probe_lit(m)) {
      level += d.meshes[m].vertex_count;
      largest = std::max<std::uint64_t>(largest, d.meshes[m].vertex_count);
    }
  EXPECT_EQ(LuminanceResidency::level_bytes(*world), 4 * level);
  EXPECT_EQ(LuminanceResidency::fixed_gpu_bytes(*world), 4 * largest);
  LuminanceResidencyOptions o;
  o.budget_bytes = 4 * 30 + 3;  // 30 records and change: fewer than the resident cells' meshes
  o.poison = 0xDEADBEEFu;
  auto r = LuminanceResidency::create(*world, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ((*r)->pool_bytes(), 4u * 30);
  const glm::vec3 path[] = {{2, 1, 2}, {8, 1, 8}, {14, 1, 14}, {14, 1, 2}, {2, 1, 14}, {2, 1, 2}, {8, 1, 8}};
  std::vector<codec::VertexLuminanceRecord> before((*r)->records().begin(), (*r)->records().end());
  int waited = 0, evicted = 0;
  for (const glm::vec3& camera : path) {
    world->update(camera, 5.0f);
    world->wait_idle();
    const LuminanceStats st = (*r)->sync(*world, camera);
    const auto pool = (*r)->records();
    ASSERT_EQ(pool.size(), 30u);
    std::vector<int> owner(pool.size(), -1);
    std::uint32_t vertex_lit_resident = 0, mirrored = 0;
    std::uint64_t used = 0;
    for (std::uint32_t m = 0; m < d.meshes.size(); ++m) {
      const format::MeshEntry& e = d.meshes[m];
      const bool resident = std::binary_search(world->resident_cells().begin(), world->resident_cells().end(), e.cell);
      if (resident && !strip_probe_lit(m)) ++vertex_lit_resident;
      const std::uint64_t first = (*r)->first(m);
      if (first == Mesh::kNoRecords) continue;
      EXPECT_TRUE(resident) << "mesh " << m << " of an evicted cell is still mirrored";
      EXPECT_FALSE(strip_probe_lit(m)) << "probe-lit mesh " << m << " took records";
      ASSERT_LE(first + e.vertex_count, pool.size());
      ++mirrored;
      used += std::uint64_t{4} * e.vertex_count;
      for (std::uint32_t v = 0; v < e.vertex_count; ++v) {
        EXPECT_EQ(owner[first + v], -1) << "record " << first + v << " held twice";
        owner[first + v] = static_cast<int>(m);
        EXPECT_EQ(pool[first + v].bits, d.vertices[e.first_vertex + v].bits) << "mesh " << m << " vertex " << v;
      }
    }
    for (std::size_t i = 0; i < pool.size(); ++i) {
      if (owner[i] < 0) {
        EXPECT_EQ(pool[i].bits, o.poison) << "free record " << i;
      }
    }
    EXPECT_EQ(st.meshes_mirrored, mirrored);
    EXPECT_EQ(st.used_bytes, used);
    EXPECT_EQ(st.meshes_mirrored + st.meshes_waiting, vertex_lit_resident);
    for (std::size_t i = 0; i < pool.size(); ++i) {
      if (pool[i].bits == before[i].bits) continue;
      bool listed = false;
      for (const RecordRange& c : (*r)->changed_ranges()) listed = listed || (i >= c.first && i < c.first + c.count);
      EXPECT_TRUE(listed) << "record " << i << " changed unlisted";
    }
    before.assign(pool.begin(), pool.end());
    waited += st.meshes_waiting > 0 ? 1 : 0;
    evicted += static_cast<int>(st.meshes_evicted);
  }
  EXPECT_GT(waited, 0);   // the budget held fewer than the resident set somewhere
  EXPECT_GT(evicted, 0);  // and the path moved cells out
}

// No freed or unused record is ever read: the strips rendered through two pools that differ only
// in their poison give the same image every frame, while the cells come and go.
TEST(LuminanceResidency, NoFreedRecordIsEverRead) {
  const format::BakeData d = level_with_meshes(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  auto probes = ProbeResidency::create(*world, ResidencyOptions{});
  ASSERT_TRUE(probes.ok());
  LuminanceResidencyOptions a, b;
  a.budget_bytes = b.budget_bytes = std::uint64_t{4} * 36;
  a.poison = 0u;
  b.poison = 0xFFFFFFFFu;
  auto pa = LuminanceResidency::create(*world, a), pb = LuminanceResidency::create(*world, b);
  ASSERT_TRUE(pa.ok() && pb.ok());
  RenderRequest req = view({8.0f, 0.0f, 8.0f});
  req.camera.eye = {8.0f, 12.0f, 18.0f};
  const glm::vec3 path[] = {{2, 1, 2}, {14, 1, 14}, {2, 1, 14}, {8, 1, 8}};
  int hybrid_frames = 0;
  for (const glm::vec3& camera : path) {
    world->update(camera, 5.0f);
    world->wait_idle();
    (*probes)->sync(*world, camera);
    std::vector<Image> images;
    for (auto* pool : {pa->get(), pb->get()}) {
      pool->sync(*world, camera);
      Scene scene = floor_scene((*probes)->records());
      scene.luminance_records = pool->records();
      for (std::uint32_t c = 0; c < d.cells.size(); ++c)
        for (std::uint32_t k = 0; k < d.cells[c].mesh_count; ++k) {
          const std::uint32_t m = d.cells[c].first_mesh + k;
          scene.meshes.push_back(strip_mesh(d.meshes[m], k));
          scene.meshes.back().luminance_first = pool->first(m);
        }
      auto cpu = make_cpu_renderer();
      ASSERT_TRUE(cpu->set_scene(scene).ok());
      auto img = cpu->render(req);
      ASSERT_TRUE(img.ok());
      images.push_back(*img);
      if (pool == pa->get() && cpu->stats().luminance_path == "cpu") ++hybrid_frames;
    }
    EXPECT_EQ(images[0].rgba, images[1].rgba);
  }
  EXPECT_EQ(hybrid_frames, 4);
}

// The upload cap spreads the meshes over frames (a mesh larger than the cap alone goes up only as
// the frame's first upload); a budget below the largest mesh is refused with both numbers.
TEST(LuminanceResidency, UploadCapAndFixedBytesHold) {
  const format::BakeData d = level_with_meshes(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  world->update_all();
  world->wait_idle();
  LuminanceResidencyOptions o;
  o.budget_bytes = LuminanceResidency::level_bytes(*world);
  auto r = LuminanceResidency::create(*world, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)->sync(*world, glm::vec3(0.0f), 1, /*first_upload=*/false).meshes_uploaded, 0u);
  std::uint32_t frames = 0, total = 0;
  for (; frames < 100; ++frames) {
    const LuminanceStats st = (*r)->sync(*world, glm::vec3(0.0f), 1, /*first_upload=*/true);
    EXPECT_LE(st.meshes_uploaded, 1u);
    total += st.meshes_uploaded;
    if (st.meshes_waiting == 0) break;
  }
  std::uint32_t vertex_lit = 0;
  for (std::uint32_t m = 0; m < d.meshes.size(); ++m) vertex_lit += strip_probe_lit(m) ? 0 : 1;
  EXPECT_EQ(total, vertex_lit);
  EXPECT_EQ(frames + 1, vertex_lit);  // one a frame
  EXPECT_EQ((*r)->stats().used_bytes, (*r)->pool_bytes());  // the level's whole size: it fills exactly

  LuminanceResidencyOptions tiny;
  tiny.budget_bytes = LuminanceResidency::fixed_gpu_bytes(*world) - 1;
  auto refused = LuminanceResidency::create(*world, tiny);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find(std::to_string(tiny.budget_bytes) + " bytes is below the level's largest "
                                         "vertex-lit mesh, " + std::to_string(tiny.budget_bytes + 1)),
            std::string::npos)
      << refused.error().message;
}

// The plan of a GPU budget: never more than the budget, the fixed bytes of both pools refused
// below, exactly the fixed bytes at the edge, and a budget that holds the whole level gives each
// pool the whole level.
TEST(LuminanceResidency, GpuBudgetPlanSplitsTheBudgetBetweenThePools) {
  const format::BakeData d = level_with_meshes(false);
  const auto bytes = write(d);
  auto world = open(bytes);
  const std::uint64_t slot = ProbeResidency::slot_bytes(32);
  const std::uint64_t atlas = gpu_atlas_bytes(1);
  const std::uint64_t lf = LuminanceResidency::fixed_gpu_bytes(*world), ll = LuminanceResidency::level_bytes(*world);
  const std::uint64_t fixed = atlas + slot + lf;  // every cell holds 32 probes: one slot
  EXPECT_FALSE(plan_gpu_budget(*world, fixed - 1, 32, 1).ok());
  auto edge = plan_gpu_budget(*world, fixed, 32, 1);
  ASSERT_TRUE(edge.ok()) << edge.error().message;
  EXPECT_EQ(edge->fixed_bytes, fixed);
  EXPECT_EQ(edge->luminance_pool_bytes, lf);
  EXPECT_EQ(edge->pool_slots, 1u);
  const std::uint64_t whole = atlas + 16 * slot + ll;
  for (std::uint64_t budget = fixed; budget <= whole + 2 * slot; budget += 997) {
    auto p = plan_gpu_budget(*world, budget, 32, 1);
    ASSERT_TRUE(p.ok()) << budget;
    EXPECT_LE(p->allocated_bytes, budget);
    EXPECT_EQ(p->allocated_bytes, p->atlas_bytes + p->pool_bytes + p->luminance_pool_bytes);
    EXPECT_EQ(p->luminance_pool_bytes % 4, 0u);
    EXPECT_GE(p->luminance_pool_bytes, lf);
    EXPECT_LE(p->luminance_pool_bytes, ll);
    EXPECT_GE(p->pool_slots, 1u);
  }
  auto all = plan_gpu_budget(*world, whole, 32, 1);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->luminance_pool_bytes, ll);
  EXPECT_GE(all->pool_slots, 16u);
}

}  // namespace
}  // namespace overcast::render
