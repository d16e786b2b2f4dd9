// Volumetric probe lighting (spec/lighting.md 11): per object, SH3 radiance evaluated at the 8
// corners of its oriented bounding box, stored as a 2x2x2 texel block of a 3D atlas and looked up
// per pixel with trilinear interpolation. Blocks are cached: an object is re-evaluated only when
// it moved or changed extents.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/runtime/status.hpp>

namespace overcast::runtime {

/// Oriented bounding box: center + sum_i s_i half_extents[i] axis[i], s_i in [-1, 1]. Axes are
/// unit and orthogonal (precondition, not checked); half extents in metres, >= 0.
struct Obb {
  glm::vec3 center{0.0f};
  glm::vec3 axis[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  glm::vec3 half_extents{0.5f};
};
bool operator==(const Obb& a, const Obb& b);

/// Corner k (0..7) of the box: bit a of k selects +axis[a] (set) or -axis[a].
glm::vec3 obb_corner(const Obb& box, int k);
/// Box coordinates of p in [0,1]^3 (clamped): 0 at the -axis face, 1 at the +axis face.
glm::vec3 obb_local(const Obb& box, const glm::vec3& p);

/// The GPU packing of one SH3 RGB texel: 27 floats as 7 RGBA32F values, coefficient i's channel
/// c at float 3 i + c and float 27 zero; value k belongs in the k-th of 7 RGBA32F 3D textures
/// of the atlas' extent, which a shader samples with hardware trilinear filtering and unpacks
/// in the same order (render/vulkan's shade.comp, sample_atlas). Exact: unpack(pack(s)) == s.
inline constexpr std::uint32_t kGpuTexelPlanes = 7;
using GpuTexel = std::array<float, std::size_t{4} * kGpuTexelPlanes>;
GpuTexel pack_gpu_texel(const codec::Sh3Rgb& sh);
codec::Sh3Rgb unpack_gpu_texel(const GpuTexel& texel);

/// Opaque handle of an atlas object; 0 is never a valid handle.
using ObjectId = std::uint32_t;

struct AtlasStats {
  std::uint32_t capacity_blocks = 0;
  std::uint32_t blocks_in_use = 0;
  std::uint64_t allocations = 0;   ///< add_object calls that got a block
  std::uint64_t frees = 0;         ///< remove_object calls
  std::uint64_t evaluations = 0;   ///< objects (re)evaluated by update(); 8 corners each
  std::uint64_t skipped_clean = 0; ///< objects update() left alone because nothing changed
};

/// Radiance SH3 at a corner; `outward` is the unit direction from the box center to the corner
/// (the orientation weight of spec/lighting.md 11), `box` the object's box (its centre is where
/// the occlusion test is taken from; the box is what shadows the object's surroundings). Returns
/// false when no probe data covers the point (the object then stays dirty and is retried by the
/// next update()).
using CornerEvaluator =
    std::function<bool(const glm::vec3& corner, const glm::vec3& outward, const Obb& box, codec::Sh3Rgb& out)>;

/// Fixed-capacity atlas. Layout, for a GPU upload: blocks_x() x blocks_y() x blocks_z() blocks of
/// 2x2x2 texels; texel (x, y, z) of the whole atlas is texels()[x + width() * (y + height() * z)];
/// block b sits at texel origin (2 (b % bx), 2 ((b / bx) % by), 2 (b / (bx by))); inside a block,
/// texel (i, j, k) holds corner i + 2j + 4k. Trilinear sampling at texel-centre coordinates
/// origin + 0.5 + obb_local(p) stays inside the block, so hardware filtering never bleeds.
/// Thread-compatible (one engine thread).
class VolumeAtlas {
 public:
  /// capacity_blocks >= 1 (0 is raised to 1).
  explicit VolumeAtlas(std::uint32_t capacity_blocks);
  /// Bytes of the texel store and bookkeeping for a capacity (the streaming budget reserves it).
  static std::uint64_t bytes_for(std::uint32_t capacity_blocks);
  std::uint64_t bytes() const { return bytes_for(capacity_); }

  /// A new object, dirty until the next update(). kAtlasFull when every block is taken.
  Result<ObjectId> add_object(const Obb& box);
  /// Marks the object dirty only when the box actually changed (moved, rotated or resized).
  Result<void> set_box(ObjectId id, const Obb& box);
  /// Every object dirty (the evaluator changed: e.g. probe occlusion switched on or off).
  void mark_all_dirty();
  /// Frees the block for reuse by the next add_object().
  Result<void> remove_object(ObjectId id);
  bool contains(ObjectId id) const;
  bool dirty(ObjectId id) const;
  /// The block index the object occupies (tests, GPU uploads); -1 for an unknown id.
  std::int64_t block_of(ObjectId id) const;
  const Obb* box(ObjectId id) const;

  /// Re-evaluates the 8 corners of every dirty object, in ascending id order. Returns how many
  /// objects were evaluated.
  std::size_t update(const CornerEvaluator& evaluate);

  /// Trilinear lookup of the object's block at world point p (clamped to the box).
  /// kInvalidArgument for an unknown id.
  Result<codec::Sh3Rgb> sample(ObjectId id, const glm::vec3& p) const;
  /// The same interpolation on plain data: corners in the block order above, uvw in [0,1]^3.
  static codec::Sh3Rgb trilinear(std::span<const codec::Sh3Rgb, 8> corners, const glm::vec3& uvw);

  std::uint32_t blocks_x() const { return bx_; }
  std::uint32_t blocks_y() const { return by_; }
  std::uint32_t blocks_z() const { return bz_; }
  std::uint32_t width() const { return 2 * bx_; }
  std::uint32_t height() const { return 2 * by_; }
  std::uint32_t depth() const { return 2 * bz_; }
  std::span<const codec::Sh3Rgb> texels() const { return texels_; }
  /// Texel index of corner k of block b.
  std::size_t texel_index(std::uint32_t block, int k) const;
  /// Texel coordinates (x, y, z) of block b's corner 0: the block is the 2x2x2 region there.
  std::array<std::uint32_t, 3> block_origin(std::uint32_t block) const;

  /// For a partial upload: replaces `out` with the blocks whose texels update() rewrote since the
  /// last call, ascending, and forgets them (a block of an object removed since is left out).
  /// An object that did not move is never listed; one evaluated again lists its block once.
  void take_changed_blocks(std::vector<std::uint32_t>& out);
  /// Block b's 8 texels in GPU packing, in corner order (corner k at block_origin +
  /// (k & 1, (k >> 1) & 1, (k >> 2) & 1)); zeros for a block >= the capacity.
  std::array<GpuTexel, 8> gpu_block(std::uint32_t block) const;
  AtlasStats stats() const;

 private:
  struct Object {
    Obb box;
    std::uint32_t block = 0;
    bool live = false;
    bool dirty = false;
    bool changed = false;  // evaluated since the last take_changed_blocks
  };
  Object* find(ObjectId id);
  const Object* find(ObjectId id) const;
  std::uint32_t capacity_;
  std::uint32_t bx_ = 1, by_ = 1, bz_ = 1;
  std::vector<codec::Sh3Rgb> texels_;
  std::vector<Object> objects_;          // slot = id - 1
  std::vector<std::uint32_t> free_ids_;  // reusable object slots (LIFO)
  std::vector<std::uint32_t> free_blocks_;  // LIFO: the block freed last is reused first
  AtlasStats stats_;
};

}  // namespace overcast::runtime
