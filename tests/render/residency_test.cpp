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
// unbound (the CPU backend; tests/vulkan/residency_vulkan_test.cpp on Vulkan).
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
