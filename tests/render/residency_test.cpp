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
  o.budget_bytes = 5 * ProbeResidency::slot_bytes(32, true) + 7;  // 5 cells of the World's 16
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
  const std::uint64_t slot = ProbeResidency::slot_bytes(32, false);
  EXPECT_EQ(slot, 32u * (16 + 24) + 8);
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
  auto refused = ProbeResidency::create(*world, tiny);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("holds no slot"), std::string::npos) << refused.error().message;
  ResidencyOptions zero;
  zero.slot_probes = 0;
  EXPECT_FALSE(ProbeResidency::create(*world, zero).ok());

  ResidencyOptions capped;
  capped.slot_probes = 32;
  capped.upload_bytes_per_frame = std::uint64_t{2} * 32 * (16 + 24);  // two cells a frame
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

}  // namespace
}  // namespace overcast::render
