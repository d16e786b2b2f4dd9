// The streaming pool: keeps the most useful streaming cells resident under a hard byte budget.
//
// Model. The pool knows, for every cell, how many bytes it costs while resident (its footprint:
// mapped section bytes counted at section size, plus the pool memory its loader will use). Each
// update() turns the camera (or a caller priority per cell) into a *target set*:
//   1. every pinned cell;
//   2. then the wanted cells (finite priority) in order of increasing priority (ties: lower index
//      first), while the running total of fixed + target bytes stays within the budget; the first
//      cell that does not fit ends the set (so the resident set never has holes: it is always the
//      k nearest wanted cells, for the largest k that fits).
// Resident cells outside the target are evicted at once; cells of the target are loaded, nearest
// first, on the worker thread. Bytes are *reserved* before a load is queued and released only
// after the loader is done with them, so
//     fixed + sum of footprints of queued, loading and resident cells <= budget
// holds at every instant. A cancelled load keeps its reservation until the worker returns.
// After wait_idle() the resident set equals the target set exactly.
//
// Threads. All member functions are called from one thread (the engine thread; "thread-
// compatible"). The loader's load() runs on the pool's worker thread (or inside poll() when
// StreamingOptions::worker_thread is false); unload() always runs on the engine thread. The
// caller never blocks on I/O: update() and poll() only publish finished loads and queue new ones.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/runtime/status.hpp>

namespace overcast::runtime {

/// What one cell costs while resident and where it is.
struct CellFootprint {
  std::uint64_t bytes = 0;        ///< resident cost, bytes (> 0 for a cell that holds data)
  glm::vec3 bounds_min{0.0f};     ///< metres; camera distance is measured to this box
  glm::vec3 bounds_max{0.0f};
};

/// Loads and unloads cell data. load() runs on the worker thread and must touch only the data of
/// `cell` (the pool never loads one cell twice at once, and never calls unload() on a cell whose
/// load() is running). It must not use more memory than the cell's footprint reserved.
class CellLoader {
 public:
  virtual ~CellLoader() = default;
  virtual Result<void> load(std::uint32_t cell) = 0;
  /// Frees what load() made (also after a failed load). Engine thread.
  virtual void unload(std::uint32_t cell) = 0;
};

/// What the pool knows of the cells, asked on demand: the pool keeps state only for the cells it
/// is using (wanted, loading, resident, pinned or failed), so its memory follows the view, not the
/// level. A World reads these from the mapped streaming index. Engine thread only; the answers
/// for a cell must not change while a pool uses the catalog.
class CellCatalog {
 public:
  virtual ~CellCatalog() = default;
  virtual std::uint32_t cell_count() const = 0;
  virtual CellFootprint footprint(std::uint32_t cell) const = 0;  ///< precondition: cell < cell_count()
  /// Appends to `out`, each at most once, every cell whose box may lie within `radius` of `p`
  /// (more is allowed: the pool measures each one). Called with finite p and radius >= 0 only.
  virtual void cells_near(const glm::vec3& p, float radius, std::vector<std::uint32_t>& out) = 0;
};

struct StreamingOptions {
  /// Hard cap on fixed + cell bytes. No default budget is "safe"; the engine sets it.
  std::uint64_t budget_bytes = std::numeric_limits<std::uint64_t>::max();
  /// Bytes reserved for the pool's whole life (the atlas, decoded zstd sections).
  std::uint64_t fixed_bytes = 0;
  /// false: loads run inside poll() on the calling thread (tools, deterministic tests).
  bool worker_thread = true;
};

enum class CellState : std::uint8_t {
  kAbsent = 0,    ///< not resident, no reservation
  kLoading = 1,   ///< bytes reserved, queued or being loaded by the worker
  kResident = 2,  ///< loaded and usable from the engine thread
  kFailed = 3,    ///< load() failed; never retried, never part of a target set
};

struct StreamingStats {
  std::uint64_t budget_bytes = 0;
  std::uint64_t resident_bytes = 0;  ///< fixed + reserved cell bytes now (queued, loading, resident)
  std::uint64_t peak_bytes = 0;      ///< highest resident_bytes ever
  std::uint64_t fixed_bytes = 0;
  std::uint64_t pinned_bytes = 0;
  std::uint64_t loads = 0;           ///< loads completed and published as resident
  std::uint64_t evictions = 0;       ///< resident cells released
  std::uint64_t cancelled = 0;       ///< loads that finished (or were skipped) after leaving the target
  std::uint64_t misses = 0;          ///< sum over update() calls of wanted cells not resident then
  std::uint64_t load_failures = 0;
  std::uint32_t resident_cells = 0;
  std::uint32_t loading_cells = 0;
};

/// Called on the engine thread every time the reserved total changes (tests and tools audit the
/// budget with it). `cell` is the cell whose reservation changed.
struct AccountingEvent {
  bool reserve = true;         ///< false: release
  std::uint32_t cell = 0;
  std::uint64_t bytes = 0;     ///< the cell's footprint
  std::uint64_t total_after = 0;
  std::uint64_t budget = 0;
};
using AccountingHook = std::function<void(const AccountingEvent&)>;

class StreamingPool {
 public:
  /// Fails with kOverBudget when fixed_bytes > budget_bytes, kInvalidArgument for more than 2^31
  /// cells. The loader must outlive the pool.
  static Result<std::unique_ptr<StreamingPool>> create(std::vector<CellFootprint> cells, CellLoader& loader,
                                                       const StreamingOptions& options);
  /// The same over a catalog, which must outlive the pool (it is not copied: nothing per cell of
  /// the level is held).
  static Result<std::unique_ptr<StreamingPool>> create(CellCatalog& catalog, CellLoader& loader,
                                                       const StreamingOptions& options);
  ~StreamingPool();  ///< stops the worker (waiting for a running load), unloads every cell
  StreamingPool(const StreamingPool&) = delete;
  StreamingPool& operator=(const StreamingPool&) = delete;

  /// Audit hook; set it before the first update().
  void set_accounting_hook(AccountingHook hook);

  /// Wants every cell whose box is within `radius` metres of `camera`, nearest first.
  void update(const glm::vec3& camera, float radius);
  /// Caller priorities, one per cell: lower is more useful; +inf or NaN means not wanted.
  /// kInvalidArgument when priority.size() != cell_count().
  Result<void> update(std::span<const float> priority);
  /// Wants every cell (priority = index): tools that need the whole file resident.
  void update_all();

  /// Changes the budget. Raising it queues what now fits. Lowering it recomputes the target under
  /// the new budget, evicts and cancels what falls outside, and returns once the reservations fit
  /// it (it waits for cancelled loads already running, at most one load per cell): the old budget
  /// caps every accounting event until then, the new one every event after. kOverBudget (nothing
  /// changed) when fixed + pinned bytes exceed `budget_bytes`.
  Result<void> set_budget(std::uint64_t budget_bytes);

  /// Keeps `cell` in every target set until unpin(). kOverBudget (and nothing pinned) when
  /// fixed + pinned + this footprint would exceed the budget.
  Result<void> pin(std::uint32_t cell);
  void unpin(std::uint32_t cell);

  /// Publishes finished loads and queues what now fits. Never blocks on a load.
  void poll();
  /// Blocks until no load is in flight; afterwards resident set == target set.
  void wait_idle();

  std::size_t cell_count() const;
  CellFootprint footprint(std::uint32_t cell) const;  ///< precondition: cell < cell_count()
  CellState state(std::uint32_t cell) const;                 ///< kAbsent for cell >= cell_count()
  bool resident(std::uint32_t cell) const { return state(cell) == CellState::kResident; }
  bool in_target(std::uint32_t cell) const;
  /// The cells resident now, ascending.
  std::vector<std::uint32_t> resident_cells() const;
  StreamingStats stats() const;
  /// Cells the pool keeps state for now (wanted, loading, resident, pinned or failed): its
  /// bookkeeping is about kSlotBytes for each, and nothing for the other cells of the level.
  std::size_t tracked_cells() const;
  static constexpr std::size_t kSlotBytes = 128;

 private:
  struct Impl;
  explicit StreamingPool(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Distance in metres from p to the box [lo, hi] (0 inside).
float distance_to_box(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi);

}  // namespace overcast::runtime
