// The render side of streaming (issue 22 item 2, first part): a pool of fixed-size probe slots
// that mirrors the runtime::World's resident cells under the renderer's own byte budget, with a
// per-frame upload cap and a table from cells to their slots. Its records are what a backend
// renders from (ProbeRecords over the whole pool): slots are reused, never reallocated, and a
// free slot holds invalid, poisoned probes that no lookup may read (the kd-tree leaves invalid
// probes out; a test renders with two poisons and gets the same image).
//
// The shape is Unity APV's brick pool: a cell of n probes takes ceil(n / slot_probes) slots; the
// pool is sized once from the GPU budget, in the device layout a GPU backend allocates for it
// (render/gpu_layout.hpp: kGpuBytesPerProbe a probe), so the budget, `overcast audit` and the
// Vulkan backend's allocation are the same bytes.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/gpu_layout.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/result.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::render {

struct ResidencyOptions {
  /// Hard cap on the device bytes of the pool (slots x slot_bytes): pool_bytes() never exceeds
  /// it. create() refuses a budget below the level's fixed GPU bytes (fixed_gpu_bytes: the slots
  /// its largest cell takes, without which that cell could never be drawn).
  std::uint64_t budget_bytes = 64ull << 20;
  std::uint32_t slot_probes = 64;  ///< probes per slot, 1..65536
  /// Device bytes (kGpuBytesPerProbe a probe) copied into the pool per sync() at most; a cell
  /// that does not fit waits for a later frame (a cell larger than the cap alone is copied when it
  /// is the frame's first).
  std::uint64_t upload_bytes_per_frame = std::numeric_limits<std::uint64_t>::max();
  /// Radiance every free slot's SH holds (tests: two poisons must render the same image).
  float poison = 1.0e4f;
};

struct ResidencyStats {
  std::uint32_t slots_total = 0, slots_used = 0;
  std::uint32_t cells_mirrored = 0;   ///< World-resident cells whose probes are in the pool
  std::uint32_t cells_waiting = 0;    ///< World-resident cells not (yet) in the pool: cap or slots
  std::uint32_t cells_uploaded = 0;   ///< this sync
  std::uint32_t cells_evicted = 0;    ///< this sync: no longer resident in the World
  std::uint64_t uploaded_bytes = 0;   ///< this sync: the mirrored cells' probes, device layout
  std::uint64_t total_uploaded_bytes = 0;
  std::uint64_t pool_bytes = 0;       ///< == ProbeResidency::pool_bytes(): allocated, device layout
  std::uint64_t used_bytes = 0;       ///< slots_used x slot_bytes: what the pool holds now
};

/// How a GPU budget for streamed lighting splits on a level: the object atlas first (its size is
/// fixed by the number of objects), then the level's fixed bytes of the two pools (the probe
/// slots of its largest cell, the vertex records of its largest vertex-lit mesh), then what is
/// left shared between the pools in proportion to what each still lacks to hold the whole level
/// (so a budget that holds everything gives each pool all it needs). `allocated_bytes` is what
/// a GPU backend creates for them (Vulkan, staging the records: RenderStats::probe_device_bytes +
/// atlas_device_bytes + luminance_device_bytes; a backend that imports the mapping in place
/// allocates no luminance pool).
struct GpuBudgetPlan {
  std::uint64_t budget_bytes = 0;
  std::uint32_t slot_probes = 0;
  std::uint64_t slot_bytes = 0;       ///< ProbeResidency::slot_bytes
  std::uint64_t atlas_bytes = 0;      ///< gpu_atlas_bytes(atlas_blocks)
  /// atlas + ProbeResidency::fixed_gpu_bytes + luminance_fixed_bytes: needed whatever the camera
  std::uint64_t fixed_bytes = 0;
  std::uint64_t pool_budget_bytes = 0;  ///< budget - atlas - luminance pool: ResidencyOptions::budget_bytes
  std::uint64_t pool_slots = 0;       ///< ProbeResidency::pool_slots
  std::uint64_t pool_bytes = 0;       ///< pool_slots x slot_bytes
  std::uint64_t luminance_fixed_bytes = 0;  ///< LuminanceResidency::fixed_gpu_bytes
  std::uint64_t luminance_level_bytes = 0;  ///< LuminanceResidency::level_bytes
  /// The vertex-record pool (LuminanceResidencyOptions::budget_bytes), a multiple of 4, at most
  /// luminance_level_bytes.
  std::uint64_t luminance_pool_bytes = 0;
  std::uint64_t allocated_bytes = 0;  ///< pool + atlas + luminance pool, <= budget
};

class ProbeResidency;

/// The plan for `gpu_budget` bytes on `world` with an atlas of `atlas_blocks` objects (0 counts as
/// 1: a backend always creates one block). kInvalidArgument when slot_probes is out of range or
/// the budget is below the fixed bytes: the message gives both numbers and what they hold.
Result<GpuBudgetPlan> plan_gpu_budget(const runtime::World& world, std::uint64_t gpu_budget, std::uint32_t slot_probes,
                                      std::size_t atlas_blocks);

class ProbeResidency {
 public:
  /// Device bytes one slot costs: slot_probes x kGpuBytesPerProbe (a GpuProbe and its kd-tree
  /// node; the Vulkan backend allocates exactly this per slot).
  static std::uint64_t slot_bytes(std::uint32_t slot_probes);
  /// The GPU bytes `world`'s level needs whatever the camera: the slots of its largest cell.
  static std::uint64_t fixed_gpu_bytes(const runtime::World& world, std::uint32_t slot_probes);
  /// The pool's slot count for `options` on `world` (what create() allocates; 0 when refused).
  static std::uint64_t pool_slots(const runtime::World& world, const ResidencyOptions& options);
  /// kInvalidArgument when slot_probes is out of range or the budget is below fixed_gpu_bytes
  /// (the message gives both numbers).
  static Result<std::unique_ptr<ProbeResidency>> create(const runtime::World& world, const ResidencyOptions& options);

  /// Mirrors `world`'s resident cells: cells it no longer holds are evicted (their slots poisoned
  /// and freed); cells it holds that the pool lacks are copied in, nearest to `camera` first, while
  /// the frame's cap and the free slots allow; the rest wait. Returns what this frame did.
  ResidencyStats sync(const runtime::World& world, const glm::vec3& camera);

  /// The pool as the renderer's probe records (every slot; free and unused ones invalid). They
  /// stay valid, at the same addresses, as long as the residency; their contents change at sync().
  ProbeRecords records() const;
  /// The slots of cell `cell` in the pool (empty when it is not mirrored), in the cell's probe
  /// order: probe k of the cell is pool probe slots[k / slot_probes] * slot_probes + k % slot_probes.
  std::span<const std::uint32_t> cell_slots(std::uint32_t cell) const;
  /// The slots the last sync() wrote (filled with a cell, or poisoned when freed), ascending: pool
  /// probes [s x slot_probes, (s + 1) x slot_probes) changed for each. A backend uploads these
  /// alone (SceneChanges::probe_ranges, changed_probe_ranges()).
  std::span<const std::uint32_t> changed_slots() const { return changed_; }
  /// changed_slots() as probe ranges, neighbours merged.
  std::vector<ProbeRange> changed_probe_ranges() const;
  /// Host bytes of the pool's own copy of the records it mirrors (the CPU side of the pool).
  std::uint64_t host_bytes() const;
  bool mirrored(std::uint32_t cell) const { return cells_.count(cell) != 0; }
  std::uint64_t pool_bytes() const { return stats_.pool_bytes; }
  std::uint32_t slot_probes() const { return slot_probes_; }
  const ResidencyStats& stats() const { return stats_; }

 private:
  ProbeResidency() = default;
  void poison_slot(std::uint32_t slot);
  struct Pool;
  std::shared_ptr<Pool> pool_;  // the records (shared with the ProbeRecords handed out)
  std::uint32_t slot_probes_ = 0;
  ResidencyOptions options_;
  float normal_bias_ = 0.0f;
  float occlusion_max_distance_ = 0.0f;
  codec::OcclusionModel occlusion_model_ = codec::OcclusionModel::kBlend;
  bool occlusion_ = false;
  std::vector<std::uint32_t> free_slots_;  // LIFO
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> cells_;  // cell -> its slots
  std::vector<std::uint32_t> changed_;  // slots the last sync wrote
  std::vector<std::pair<float, std::uint32_t>> waiting_;  // sync's scratch: (distance, cell), kept to reuse its memory
  ResidencyStats stats_;
  codec::ProbeShRecord poison_sh_{};
};

struct LuminanceResidencyOptions {
  /// Hard cap on the pool's bytes (4 a record): pool_bytes() is this, rounded down to a record,
  /// and at most what the level's vertex-lit meshes hold together. create() refuses a budget
  /// below fixed_gpu_bytes.
  std::uint64_t budget_bytes = 16ull << 20;
  /// The bits every free record holds (tests: two poisons must render the same image).
  std::uint32_t poison = 0xFFFFFFFFu;
};

struct LuminanceStats {
  std::uint32_t meshes_mirrored = 0;  ///< vertex-lit meshes of World-resident cells whose records are in the pool
  std::uint32_t meshes_waiting = 0;   ///< such meshes not (yet) in the pool: the cap, or no free range long enough
  std::uint32_t meshes_uploaded = 0;  ///< this sync
  std::uint32_t meshes_evicted = 0;   ///< this sync: their cell is no longer resident
  std::uint64_t uploaded_bytes = 0;   ///< this sync
  std::uint64_t total_uploaded_bytes = 0;
  std::uint64_t pool_bytes = 0;       ///< == LuminanceResidency::pool_bytes()
  std::uint64_t used_bytes = 0;       ///< the mirrored meshes' records
  /// The records of every vertex-lit mesh of a World-resident cell (mirrored or waiting): what
  /// a pool that holds them all would use (the audit's wanted bytes)
  std::uint64_t wanted_bytes = 0;
};

/// The vertex side of the GPU mirror: the 4-byte luminance records (spec/records/
/// vertex_luminance.md) of the World's resident vertex-lit meshes (MeshInfo::lighting kVertex)
/// in one pool of fixed size, each mesh in one contiguous range (a mesh is drawn with its
/// records bound at its first), taken first-fit from the free ranges (lowest offset first) and
/// given back when its cell leaves, merged with its free neighbours. A free record holds the
/// poison. What a renderer that does not read the mapping in place (staging, the CPU backend)
/// takes as Scene::luminance_records, with Mesh::luminance_first = first(entry).
class LuminanceResidency {
 public:
  static constexpr std::uint64_t kRecordBytes = sizeof(codec::VertexLuminanceRecord);
  /// The bytes of `world`'s largest vertex-lit mesh: without them that mesh could never be
  /// vertex-lit.
  static std::uint64_t fixed_gpu_bytes(const runtime::World& world);
  /// The bytes of every vertex-lit mesh of `world`: a pool of this size never waits.
  static std::uint64_t level_bytes(const runtime::World& world);
  /// kInvalidArgument when the budget is below fixed_gpu_bytes (the message gives both numbers).
  static Result<std::unique_ptr<LuminanceResidency>> create(const runtime::World& world,
                                                            const LuminanceResidencyOptions& options);

  /// Mirrors `world`'s resident vertex-lit meshes: those whose cell left are evicted (their range
  /// poisoned and freed); the others the pool lacks are copied in, the cells nearest `camera`
  /// first and a cell's meshes in table order, while `upload_cap` bytes and the free ranges
  /// allow (a mesh larger than the cap alone is copied when `first_upload`: nothing else went up
  /// this frame); the first that does not fit and every mesh after it wait.
  LuminanceStats sync(const runtime::World& world, const glm::vec3& camera,
                      std::uint64_t upload_cap = std::numeric_limits<std::uint64_t>::max(), bool first_upload = true);
  /// The pool, every record (free ones poisoned): valid at the same address as long as the
  /// residency; its contents change at sync().
  std::span<const codec::VertexLuminanceRecord> records() const { return pool_; }
  /// Mesh-table entry `mesh`'s first record in the pool, or Mesh::kNoRecords when not mirrored.
  std::uint64_t first(std::uint32_t mesh) const;
  /// The record ranges the last sync() wrote (filled, or poisoned when freed), ascending and
  /// merged: what a backend copies again (SceneChanges::luminance_ranges).
  std::span<const RecordRange> changed_ranges() const { return changed_; }
  std::uint64_t pool_bytes() const { return pool_.size() * kRecordBytes; }
  const LuminanceStats& stats() const { return stats_; }

 private:
  LuminanceResidency() = default;
  void release(std::uint64_t first, std::uint64_t count);
  std::vector<codec::VertexLuminanceRecord> pool_;
  codec::VertexLuminanceRecord poison_{};
  std::map<std::uint64_t, std::uint64_t> free_;  // first -> count, disjoint, never adjacent
  std::unordered_map<std::uint32_t, std::pair<std::uint64_t, std::uint64_t>> meshes_;  // entry -> (first, count)
  std::vector<RecordRange> changed_;
  std::vector<std::pair<float, std::uint32_t>> waiting_;  // sync's scratch: (distance of its cell, mesh)
  LuminanceStats stats_;
};

}  // namespace overcast::render
