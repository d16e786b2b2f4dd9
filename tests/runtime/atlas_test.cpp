// Volumetric atlas: block allocation and reuse, dirty tracking (only moved or resized objects are
// re-evaluated), the texel layout, and trilinear lookup against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/runtime/atlas.hpp>

namespace rt = overcast::runtime;
namespace oc = overcast::codec;

namespace {
// A field linear in position: trilinear interpolation of its corner values reproduces it exactly.
oc::Sh3Rgb linear_field(const glm::vec3& p) {
  oc::Sh3Rgb f{};
  for (int i = 0; i < 9; ++i) f.c[i] = glm::vec3(1.0f + 0.5f * i) * (0.3f * p.x - 0.2f * p.y + 0.1f * p.z + i);
  return f;
}

rt::Obb rotated_box(glm::vec3 c, glm::vec3 h, float angle) {
  rt::Obb b;
  b.center = c;
  b.half_extents = h;
  b.axis[0] = {std::cos(angle), 0.0f, std::sin(angle)};
  b.axis[1] = {0.0f, 1.0f, 0.0f};
  b.axis[2] = {-std::sin(angle), 0.0f, std::cos(angle)};
  return b;
}

struct CountingEvaluator {
  std::vector<glm::vec3> corners;
  rt::CornerEvaluator fn() {
    return [this](const glm::vec3& c, const glm::vec3& outward, const rt::Obb&, oc::Sh3Rgb& out) {
      corners.push_back(c);
      EXPECT_NEAR(glm::length(outward), 1.0f, 1e-5f);
      out = linear_field(c);
      return true;
    };
  }
};
}  // namespace

TEST(VolumeAtlas, CornersFollowTheDocumentedBitOrder) {
  rt::Obb b = rotated_box({1, 2, 3}, {0.5f, 1.0f, 2.0f}, 0.7f);
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 uvw = rt::obb_local(b, rt::obb_corner(b, k));
    EXPECT_NEAR(uvw.x, (k & 1) ? 1.0f : 0.0f, 1e-5f);
    EXPECT_NEAR(uvw.y, (k & 2) ? 1.0f : 0.0f, 1e-5f);
    EXPECT_NEAR(uvw.z, (k & 4) ? 1.0f : 0.0f, 1e-5f);
  }
}

TEST(VolumeAtlas, TrilinearLookupReproducesLinearFieldInsideRotatedBox) {
  rt::VolumeAtlas atlas(4);
  rt::Obb b = rotated_box({-3, 1, 2}, {1.5f, 0.5f, 2.5f}, 0.4f);
  auto id = atlas.add_object(b);
  ASSERT_TRUE(id.ok());
  CountingEvaluator ev;
  EXPECT_EQ(atlas.update(ev.fn()), 1u);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 200; ++i) {
    glm::vec3 p = b.center;
    for (int a = 0; a < 3; ++a) p += u(rng) * b.half_extents[a] * b.axis[a];
    auto s = atlas.sample(*id, p);
    ASSERT_TRUE(s.ok());
    const oc::Sh3Rgb want = linear_field(p);
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(s->c[k][c], want.c[k][c], 2e-4f * (1 + std::abs(want.c[k][c])));
  }
  // Outside the box the lookup clamps to the nearest face.
  auto out = atlas.sample(*id, b.center + 10.0f * b.axis[0]);
  auto face = atlas.sample(*id, b.center + b.half_extents[0] * b.axis[0]);
  ASSERT_TRUE(out.ok() && face.ok());
  EXPECT_NEAR(out->c[0].x, face->c[0].x, 1e-5f);
}

TEST(VolumeAtlas, OnlyDirtyObjectsAreReevaluated) {
  rt::VolumeAtlas atlas(16);
  std::vector<rt::ObjectId> ids;
  for (int i = 0; i < 10; ++i) {
    auto id = atlas.add_object(rotated_box({float(i), 0, 0}, {0.4f, 0.4f, 0.4f}, 0.1f * i));
    ASSERT_TRUE(id.ok());
    ids.push_back(*id);
  }
  CountingEvaluator ev;
  EXPECT_EQ(atlas.update(ev.fn()), 10u);
  EXPECT_EQ(ev.corners.size(), 80u);
  EXPECT_EQ(atlas.update(ev.fn()), 0u);  // nothing changed
  EXPECT_EQ(ev.corners.size(), 80u);
  // Setting an identical box is not a change; moving one and resizing another are.
  ASSERT_TRUE(atlas.set_box(ids[2], *atlas.box(ids[2])).ok());
  rt::Obb moved = *atlas.box(ids[3]);
  moved.center.y += 0.25f;
  ASSERT_TRUE(atlas.set_box(ids[3], moved).ok());
  rt::Obb resized = *atlas.box(ids[7]);
  resized.half_extents.z *= 2.0f;
  ASSERT_TRUE(atlas.set_box(ids[7], resized).ok());
  EXPECT_FALSE(atlas.dirty(ids[2]));
  EXPECT_TRUE(atlas.dirty(ids[3]));
  ev.corners.clear();
  EXPECT_EQ(atlas.update(ev.fn()), 2u);
  ASSERT_EQ(ev.corners.size(), 16u);
  std::set<std::pair<float, float>> want;
  for (auto id : {ids[3], ids[7]})
    for (int k = 0; k < 8; ++k) want.insert({rt::obb_corner(*atlas.box(id), k).x, rt::obb_corner(*atlas.box(id), k).z});
  for (auto& c : ev.corners) EXPECT_TRUE(want.count({c.x, c.z})) << "evaluated a corner of a clean object";
  EXPECT_EQ(atlas.stats().evaluations, 12u);
  // The moved object's texels hold the field at its new corners.
  auto s = atlas.sample(ids[3], rt::obb_corner(moved, 5));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->c[4].y, linear_field(rt::obb_corner(moved, 5)).c[4].y, 1e-4f);
}

TEST(VolumeAtlas, BlocksAreReusedAndCapacityIsHard) {
  rt::VolumeAtlas atlas(3);
  auto a = atlas.add_object({});
  auto b = atlas.add_object({});
  auto c = atlas.add_object({});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  auto d = atlas.add_object({});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, rt::Errc::kAtlasFull);
  const auto freed = atlas.block_of(*b);
  ASSERT_TRUE(atlas.remove_object(*b).ok());
  EXPECT_FALSE(atlas.contains(*b));
  EXPECT_EQ(atlas.remove_object(*b).error().code, rt::Errc::kInvalidArgument);
  auto e = atlas.add_object({});
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(atlas.block_of(*e), freed);  // the freed block, not a new one
  EXPECT_TRUE(atlas.dirty(*e));          // a reused block is never served stale
  EXPECT_EQ(atlas.stats().blocks_in_use, 3u);
  EXPECT_EQ(atlas.stats().allocations, 4u);
  EXPECT_EQ(atlas.stats().frees, 1u);
  // Churn: thousands of add/remove cycles never need more than the capacity.
  std::mt19937 rng(4);
  std::vector<rt::ObjectId> live = {*a, *c, *e};
  for (int i = 0; i < 5000; ++i) {
    if (!live.empty() && (rng() % 2 || live.size() == 3)) {
      const std::size_t k = rng() % live.size();
      ASSERT_TRUE(atlas.remove_object(live[k]).ok());
      live.erase(live.begin() + k);
    } else {
      auto id = atlas.add_object({});
      ASSERT_TRUE(id.ok());
      ASSERT_GE(atlas.block_of(*id), 0);
      ASSERT_LT(atlas.block_of(*id), 3);
      live.push_back(*id);
    }
    std::set<std::int64_t> blocks;
    for (auto id : live) blocks.insert(atlas.block_of(id));
    ASSERT_EQ(blocks.size(), live.size()) << "two live objects share a block";
  }
}

TEST(VolumeAtlas, TexelLayoutIsABijectionIntoThe3DTexture) {
  for (std::uint32_t cap : {1u, 2u, 7u, 64u, 100u, 256u}) {
    rt::VolumeAtlas atlas(cap);
    EXPECT_GE(atlas.blocks_x() * atlas.blocks_y() * atlas.blocks_z(), cap);
    EXPECT_EQ(atlas.texels().size(), std::size_t(atlas.width()) * atlas.height() * atlas.depth());
    EXPECT_GE(rt::VolumeAtlas::bytes_for(cap), atlas.texels().size() * sizeof(oc::Sh3Rgb));
    std::set<std::size_t> seen;
    for (std::uint32_t b = 0; b < cap; ++b) {
      for (int k = 0; k < 8; ++k) {
        const std::size_t t = atlas.texel_index(b, k);
        ASSERT_LT(t, atlas.texels().size());
        ASSERT_TRUE(seen.insert(t).second);
        // x neighbour of corner 0 is corner 1, etc. (a 2x2x2 block of the 3D texture)
      }
      EXPECT_EQ(atlas.texel_index(b, 1), atlas.texel_index(b, 0) + 1);
      EXPECT_EQ(atlas.texel_index(b, 2), atlas.texel_index(b, 0) + atlas.width());
      EXPECT_EQ(atlas.texel_index(b, 4), atlas.texel_index(b, 0) + std::size_t(atlas.width()) * atlas.height());
    }
  }
}

// The GPU packing: coefficient i's channel c at float 3 i + c of 7 RGBA values, the 28th zero,
// and unpacking gives the texel back bit for bit; gpu_block packs a block's texels in corner order.
TEST(VolumeAtlas, GpuPackingIsSevenRgbaValuesInCoefficientOrder) {
  oc::Sh3Rgb s{};
  for (int i = 0; i < 9; ++i) s.c[i] = glm::vec3(1.0f + i, -2.5f * i, 1e-7f * (i + 1));
  const rt::GpuTexel t = rt::pack_gpu_texel(s);
  static_assert(std::tuple_size_v<rt::GpuTexel> == 28 && rt::kGpuTexelPlanes == 7);
  for (int i = 0; i < 9; ++i)
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(t[3 * i + ch], s.c[i][ch]);
  EXPECT_EQ(t[27], 0.0f);
  const oc::Sh3Rgb back = rt::unpack_gpu_texel(t);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back.c[i], s.c[i]);

  rt::VolumeAtlas atlas(5);
  const rt::Obb b = rotated_box({1, 2, 3}, {0.5f, 1.0f, 0.25f}, 0.3f);
  rt::ObjectId ids[3];
  for (auto& id : ids) id = atlas.add_object(b).value();
  CountingEvaluator eval;
  atlas.update(eval.fn());
  const auto block = static_cast<std::uint32_t>(atlas.block_of(ids[2]));
  const auto origin = atlas.block_origin(block);
  const auto gpu = atlas.gpu_block(block);
  for (int k = 0; k < 8; ++k) {
    const std::uint32_t x = origin[0] + (k & 1), y = origin[1] + ((k >> 1) & 1), z = origin[2] + ((k >> 2) & 1);
    const oc::Sh3Rgb& texel = atlas.texels()[x + atlas.width() * (y + std::size_t{atlas.height()} * z)];
    EXPECT_EQ(gpu[k], rt::pack_gpu_texel(texel));
    EXPECT_EQ(rt::unpack_gpu_texel(gpu[k]).c[4], linear_field(rt::obb_corner(b, k)).c[4]);
  }
}

// The blocks to upload: those update() rewrote since the last take, once each, ascending; an
// object that did not move is never listed, and a removed object's block is left out.
TEST(VolumeAtlas, ChangedBlocksListWhatUpdateRewrote) {
  rt::VolumeAtlas atlas(8);
  std::vector<rt::ObjectId> ids;
  ids.reserve(6);
  for (int i = 0; i < 6; ++i) ids.push_back(atlas.add_object(rotated_box({float(i), 0, 0}, glm::vec3(0.5f), 0.0f)).value());
  CountingEvaluator eval;
  std::vector<std::uint32_t> changed{99};
  atlas.take_changed_blocks(changed);
  EXPECT_TRUE(changed.empty());  // nothing evaluated yet
  EXPECT_EQ(atlas.update(eval.fn()), 6u);
  atlas.take_changed_blocks(changed);
  EXPECT_EQ(changed, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
  atlas.take_changed_blocks(changed);
  EXPECT_TRUE(changed.empty());
  EXPECT_EQ(atlas.update(eval.fn()), 0u);
  atlas.take_changed_blocks(changed);
  EXPECT_TRUE(changed.empty());
  // Two moved (one of them twice between takes), one evaluated then removed.
  for (rt::ObjectId id : {ids[4], ids[1], ids[3]}) {
    rt::Obb m = *atlas.box(id);
    m.center.y += 1.0f;
    ASSERT_TRUE(atlas.set_box(id, m).ok());
  }
  EXPECT_EQ(atlas.update(eval.fn()), 3u);
  rt::Obb m = *atlas.box(ids[4]);
  m.center.z += 1.0f;
  ASSERT_TRUE(atlas.set_box(ids[4], m).ok());
  EXPECT_EQ(atlas.update(eval.fn()), 1u);
  ASSERT_TRUE(atlas.remove_object(ids[3]).ok());
  atlas.take_changed_blocks(changed);
  EXPECT_EQ(changed, (std::vector<std::uint32_t>{static_cast<std::uint32_t>(atlas.block_of(ids[1])),
                                                 static_cast<std::uint32_t>(atlas.block_of(ids[4]))}));
  // A new object reusing the freed block is listed once evaluated.
  const rt::ObjectId again = atlas.add_object(rotated_box({9, 0, 0}, glm::vec3(0.5f), 0.0f)).value();
  EXPECT_EQ(atlas.block_of(again), 3);
  EXPECT_EQ(atlas.update(eval.fn()), 1u);
  atlas.take_changed_blocks(changed);
  EXPECT_EQ(changed, std::vector<std::uint32_t>{3});
}
