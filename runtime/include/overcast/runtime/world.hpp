// A baked world as an engine sees it: the container mapped once, its probes streamed cell by cell
// under a hard budget, probe queries, and the volumetric atlas of the probe-lit objects.
//
//   auto world = overcast::runtime::World::open("level.ovc", {.budget_bytes = 64 << 20});
//   if (!world) { log(world.error().message); return; }
//   each frame:  (*world)->update(camera, 48.0f);          // never blocks on I/O
//                (*world)->set_object_box(id, box);         // objects that moved
//                (*world)->update_objects();                // re-evaluates only dirty objects
//                (*world)->take_changed_blocks(blocks);     // upload atlas().gpu_block(b) for these
//                ... draw resident_cells()' meshes (mesh(m)), static_irradiance for static geometry ...
// runtime/README.md's engine loop is this, built from the installed package by a test.
//
// Memory. Uncompressed sections are used in place from the mapping (zero copy); a zstd-compressed
// section is decoded once into pool memory at open (one zstd frame per section, so it cannot be
// streamed per cell; bake with compress_records off for streaming) and counted as fixed bytes,
// with the atlas, in the budget. A streaming cell costs its probes' bytes in the mapped sections
// (16 + 24 + 8 per probe), its meshes' (32 per mesh, 4 per vertex) and its probe index.
//
// Threads. All calls come from one engine thread; const queries may run on several threads at
// once between two non-const calls. The pool's worker builds cell indices in the background.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>
#include <overcast/runtime/status.hpp>
#include <overcast/runtime/streaming.hpp>

namespace overcast::runtime {

/// What a World holds, by part: the one accounting its streaming pool enforces and `overcast
/// audit` reports (spec/budgets.md, "What is counted").
///  - fixed, held from open to close: the atlas (VolumeAtlas::bytes_for(atlas_blocks)), every
///    zstd section decoded at open (by the part of its section), and what every camera query
///    reads: the probe layout header and the streaming index header (in place), and the index's
///    lookup by coordinates (16 B per row of cells with the same z and y; 4 B more per cell
///    when the file's cells are not in (z, y, x) order);
///  - per cell, while resident: its probe index (ProbeIndex::bytes_for) and the in-place records
///    of its probes (16 B position, 24 B SH, 8 B occlusion), meshes (32 B), vertices (4 B) and
///    streaming index entry (72 B) that its load touches; a cell holding nothing costs 1 byte
///    (kOther), so the pool tracks it.
/// The pool's fixed_bytes is total(fixed) and cell i's footprint total(cell_residency(i).bytes).
/// Nothing is held per cell of the level: the pool's bookkeeping (StreamingPool::kSlotBytes) and
/// the World's (a resident cell's index and box) exist only for the cells in use, and are not
/// counted; neither are the file's other pages.
struct Residency {
  enum Part : int { kProbes = 0, kOcclusion = 1, kVertexLighting = 2, kAtlas = 3, kOther = 4, kPartCount = 5 };
  using Bytes = std::array<std::uint64_t, kPartCount>;
  struct Cell {
    Bytes bytes{};
    /// What the pool measures camera distance to: the cell's coordinate box (grown by 1/1000 of
    /// a cell for float rounding), cut to the declared bounds of what it holds.
    glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
  };
  Bytes fixed{};
  static std::uint64_t total(const Bytes& b) {
    std::uint64_t t = 0;
    for (std::uint64_t x : b) t += x;
    return t;
  }
};

struct WorldOptions {
  std::uint64_t budget_bytes = std::numeric_limits<std::uint64_t>::max();
  std::uint32_t atlas_blocks = 256;  ///< volumetric atlas capacity (objects), reserved in the budget
  bool worker_thread = true;         ///< false: cells load inside update()/poll() (tools)
};

/// One radiance sample and how it was obtained.
struct ProbeSample {
  codec::Sh3Rgb radiance;
  ProbeWeights weights;
};

/// A streaming cell as the file lays it out (spec/container.md 5.1, StreamingCell): its ranges of
/// the probe, mesh and vertex records, read from the mapped index on each call. A file without a
/// streaming index is one cell holding everything.
struct CellInfo {
  std::array<std::int32_t, 3> coord{0, 0, 0};
  std::uint32_t first_probe = 0, probe_count = 0;  ///< into probes() (global probe order)
  std::uint32_t first_mesh = 0, mesh_count = 0;    ///< into the mesh table (World::mesh)
  std::uint64_t first_vertex = 0, vertex_count = 0;
  bool resident = false;  ///< loaded and usable now (its probes answer queries)
};

/// One entry of the mesh table with what a renderer needs to shade it (spec/container.md 5.3):
/// how it is lit, and its 4-byte vertex luminance records in place (the mapping, or the decoded
/// zstd section), valid as long as the World. Read them only while `resident`: the budget counts
/// a mesh's records with its cell, and only a resident cell's pages have been read.
struct MeshInfo {
  format::MeshEntry entry;
  format::MeshLighting lighting = format::MeshLighting::kVertex;
  /// The records' record_version (spec/records/vertex_luminance.md): what the values mean.
  std::uint32_t luminance_version = 0;
  std::span<const codec::VertexLuminanceRecord> vertices;  ///< entry.vertex_count records
  bool resident = false;  ///< its cell (entry.cell) is resident
};

class World {
 public:
  /// Maps the file. kBadContainer (message names the file) for anything unreadable or
  /// inconsistent; kOverBudget when the atlas and decoded sections alone exceed the budget.
  /// Checks at open what the runtime relies on, cheaply (no pass over the records beyond the
  /// meshes and cells): record sizes, record counts against the payloads and against each other, the
  /// layout's and the streaming index's parameters (finite, spacing and cell_size > 0), and
  /// that every mesh and cell range lies inside its sections. The probe positions are not read at
  /// open: a cell's are checked when it loads (finite, inside its bounds and coordinate box), and
  /// a cell that fails is never used (StreamingStats::load_failures). validate checks the rest.
  static Result<std::unique_ptr<World>> open(const std::string& path, const WorldOptions& options = {});
  /// The same on caller memory, which must outlive the World.
  static Result<std::unique_ptr<World>> from_memory(std::span<const std::byte> bytes,
                                                    const WorldOptions& options = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Streaming (see streaming.hpp for the target-set rule).
  void update(const glm::vec3& camera, float radius);
  void update_all();  ///< every cell wanted, nearest-index first (tools)
  void poll();
  void wait_idle();
  StreamingPool& streaming();
  const StreamingPool& streaming() const;
  /// The bytes the pool accounts, by part (fixed at open).
  const Residency& residency() const;
  /// What cell `cell` (< cell_count()) costs while resident, by part, and its box; read from the
  /// streaming index on each call.
  Residency::Cell cell_residency(std::uint32_t cell) const;
  std::size_t cell_count() const;
  std::size_t probe_count() const;
  /// The container's probe layout header (grid spacing, origin, dims; checked at open).
  const format::ProbeLayoutHeader& layout() const;

  /// Views of the probe sections (all probes, resident or not: the mapping is always valid).
  ProbeData probes() const;

  /// The kProbeQueryCount nearest valid probes among resident cells (cells are pruned by box).
  void nearest_probes(const glm::vec3& p, NeighborList& out) const;
  /// Blended radiance at `point`; kNotResident when no resident probe exists.
  Result<ProbeSample> sample(const glm::vec3& point, const glm::vec3& orientation,
                             const WeightOptions& options = {}) const;
  /// Irradiance (>= 0) at a point with unit normal n, the normal also being the orientation: the
  /// point query of a dynamic object (`overcast sample --at point`).
  Result<glm::vec3> irradiance(const glm::vec3& point, const glm::vec3& n, const WeightOptions& options = {}) const;

  /// The static lookup: how static level geometry at surface point p (unit normal n) takes its
  /// light, at runtime::static_lookup_point(p, n, static_normal_bias()) with orientation n. The
  /// same numbers as `overcast sample --at surface` and both render backends' per-pixel probes.
  Result<ProbeSample> static_sample(const glm::vec3& p, const glm::vec3& n, const WeightOptions& options = {}) const;
  Result<glm::vec3> static_irradiance(const glm::vec3& p, const glm::vec3& n, const WeightOptions& options = {}) const;
  /// Metres: runtime::static_normal_bias of the file's layout.
  float static_normal_bias() const;

  /// What lights a point no resident probe answers (nothing is resident yet, or every cell was
  /// evicted): the mean radiance of the valid probes of the cells resident now, or of the last
  /// cells that were, weighted by probe count. Zero (has_fallback() false) until a cell holding a
  /// valid probe has loaded. update_objects uses it for such corners.
  const codec::Sh3Rgb& fallback_radiance() const;
  bool has_fallback() const;

  // What a renderer reads of the file, without the format layer.
  /// Cell `cell` (< cell_count()); kInvalidArgument past the end.
  Result<CellInfo> cell(std::uint32_t cell) const;
  /// The resident cells, ascending, as of the last update/poll/wait_idle.
  std::span<const std::uint32_t> resident_cells() const;
  std::size_t mesh_count() const;
  /// Mesh-table entry `mesh` (< mesh_count()); kInvalidArgument past the end.
  Result<MeshInfo> mesh(std::uint32_t mesh) const;

  // Probe-lit objects and their atlas blocks.
  Result<ObjectId> add_object(const Obb& box);
  Result<void> set_object_box(ObjectId id, const Obb& box);
  Result<void> remove_object(ObjectId id);
  /// Evaluates the 8 corners of every object that moved or changed extents (or whose corners had
  /// no resident probes last time: those corners get fallback_radiance(), never zero once any cell
  /// has loaded, and the object is evaluated again next time). Returns how many objects were
  /// evaluated; VolumeAtlas::take_changed_blocks lists their blocks for the upload.
  /// `object_shadow` (with options.occlusion): each corner without the object's shadow on its
  /// surroundings (runtime::shadow_surroundings, spec/lighting.md 11). The options apply to the
  /// objects evaluated by this call.
  std::size_t update_objects(const WeightOptions& options = {}, bool object_shadow = true);
  const VolumeAtlas& atlas() const;
  /// VolumeAtlas::take_changed_blocks: the blocks update_objects rewrote since the last call.
  void take_changed_blocks(std::vector<std::uint32_t>& out);

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace overcast::runtime
