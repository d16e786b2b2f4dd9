#include <overcast/runtime/streaming.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include <glm/common.hpp>

namespace overcast::runtime {

float distance_to_box(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi) {
  const float dx = std::max({lo.x - p.x, 0.0f, p.x - hi.x});
  const float dy = std::max({lo.y - p.y, 0.0f, p.y - hi.y});
  const float dz = std::max({lo.z - p.z, 0.0f, p.z - hi.z});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

namespace {
struct Completion {
  std::uint32_t cell = 0;
  bool ran = false;  // load() was called (false: skipped because cancelled before it started)
  bool ok = false;
};

// The catalog of a footprint vector (StreamingPool::create(vector)): the boxes filed in a uniform
// grid of buckets, so cells_near() costs the cells near the point, not the level.
class VectorCatalog final : public CellCatalog {
 public:
  explicit VectorCatalog(std::vector<CellFootprint> footprints)
      : cells(std::move(footprints)), stamp(cells.size(), 0u) {
    build_grid();
  }
  std::uint32_t cell_count() const override { return static_cast<std::uint32_t>(cells.size()); }
  CellFootprint footprint(std::uint32_t cell) const override { return cells[cell]; }
  void cells_near(const glm::vec3& camera, float radius, std::vector<std::uint32_t>& out) override {
    if (++query == 0) {  // the stamps wrapped around: start over
      std::fill(stamp.begin(), stamp.end(), 0u);
      query = 1;
    }
    // The query box, in double and a little larger than the sphere's: what float rounding in
    // distance_to_box might still call within `radius` is not left out (the pool measures each cell).
    std::array<double, 3> q0{}, q1{};
    for (int a = 0; a < 3; ++a) {
      const double c = static_cast<double>(camera[a]), r = static_cast<double>(radius);
      const double margin = 1e-5 * (std::abs(c) + r) + 1e-5;
      q0[static_cast<std::size_t>(a)] = c - r - margin;
      q1[static_cast<std::size_t>(a)] = c + r + margin;
    }
    const auto b0 = bucket_of(q0), b1 = bucket_of(q1);
    for (std::int64_t z = b0[2]; z <= b1[2]; ++z) {
      for (std::int64_t y = b0[1]; y <= b1[1]; ++y) {
        for (std::int64_t x = b0[0]; x <= b1[0]; ++x) {
          const auto b = static_cast<std::size_t>((z * grid.dims[1] + y) * grid.dims[0] + x);
          for (std::uint32_t k = grid.start[b]; k < grid.start[b + 1]; ++k) {
            const std::uint32_t i = grid.cells[k];
            if (stamp[i] == query) continue;
            stamp[i] = query;
            out.push_back(i);
          }
        }
      }
    }
    for (std::uint32_t i : grid.overflow) out.push_back(i);
  }

 private:
  std::vector<CellFootprint> cells;
  struct Grid {
    std::array<double, 3> lo{0.0, 0.0, 0.0};
    double bucket = 1.0;  // edge, metres
    std::array<std::int64_t, 3> dims{0, 0, 0};
    std::vector<std::uint32_t> start;     // per bucket, into cells (CSR), dims product + 1
    std::vector<std::uint32_t> cells;
    std::vector<std::uint32_t> overflow;  // cells whose box is not finite or spans many buckets
  } grid;
  std::vector<std::uint32_t> stamp;  // per cell: the query that last saw it
  std::uint32_t query = 0;

  static bool finite_box(const CellFootprint& c) {
    return std::isfinite(c.bounds_min.x) && std::isfinite(c.bounds_min.y) && std::isfinite(c.bounds_min.z) &&
           std::isfinite(c.bounds_max.x) && std::isfinite(c.bounds_max.y) && std::isfinite(c.bounds_max.z) &&
           c.bounds_min.x <= c.bounds_max.x && c.bounds_min.y <= c.bounds_max.y && c.bounds_min.z <= c.bounds_max.z;
  }

  std::array<std::int64_t, 3> bucket_of(const std::array<double, 3>& p) const {
    std::array<std::int64_t, 3> b{};
    for (std::size_t a = 0; a < 3; ++a) {
      const double t = std::floor((p[a] - grid.lo[a]) / grid.bucket);
      b[a] = static_cast<std::int64_t>(std::clamp(t, 0.0, static_cast<double>(grid.dims[a] - 1)));
    }
    return b;
  }
  std::array<std::int64_t, 3> bucket_of(const glm::vec3& p) const {
    return bucket_of(std::array<double, 3>{static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z)});
  }

  // Largest side of a finite box, in double (a float difference of huge bounds can overflow).
  static double side_of(const CellFootprint& c) {
    return std::max({static_cast<double>(c.bounds_max.x) - static_cast<double>(c.bounds_min.x),
                     static_cast<double>(c.bounds_max.y) - static_cast<double>(c.bounds_min.y),
                     static_cast<double>(c.bounds_max.z) - static_cast<double>(c.bounds_min.z)});
  }

  // Buckets about the size of a typical cell (the median of the boxes' largest sides), at most
  // about 4 per cell, over the extent of the regular cells (finite boxes at most kOutlier x the
  // median). A regular cell is filed under every bucket its box overlaps; the others (non-finite,
  // outliers, or spanning more than kMaxBucketsPerCell buckets) go to `overflow`, which every
  // query checks.
  void build_grid() {
    static constexpr std::int64_t kMaxBucketsPerCell = 64;
    static constexpr double kOutlier = 4.0;
    grid = Grid{};
    std::vector<double> sides;
    for (const CellFootprint& c : cells) {
      if (finite_box(c)) sides.push_back(side_of(c));
    }
    if (sides.empty()) {
      for (std::uint32_t i = 0; i < cells.size(); ++i) grid.overflow.push_back(i);
      grid.dims = {1, 1, 1};
      grid.start.assign(2, 0);
      return;
    }
    std::nth_element(sides.begin(), sides.begin() + static_cast<std::ptrdiff_t>(sides.size() / 2), sides.end());
    const double median = std::max(sides[sides.size() / 2], 1e-3);
    const auto regular = [&](const CellFootprint& c) { return finite_box(c) && side_of(c) <= kOutlier * median; };
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (const CellFootprint& c : cells) {
      if (!regular(c)) continue;
      lo = glm::min(lo, c.bounds_min);
      hi = glm::max(hi, c.bounds_max);
    }
    const std::array<double, 3> span = {static_cast<double>(hi.x) - static_cast<double>(lo.x),
                                        static_cast<double>(hi.y) - static_cast<double>(lo.y),
                                        static_cast<double>(hi.z) - static_cast<double>(lo.z)};
    const double extent = std::max({span[0], span[1], span[2], 1e-3});
    double edge = std::max({median, extent * 1e-6, 1e-3});
    const double max_buckets = 4.0 * static_cast<double>(cells.size()) + 64.0;
    auto count = [&](double e) {
      double n = 1.0;
      for (double s : span) n *= std::floor(s / e) + 1.0;
      return n;
    };
    while (count(edge) > max_buckets) edge *= 2.0;
    grid.lo = {static_cast<double>(lo.x), static_cast<double>(lo.y), static_cast<double>(lo.z)};
    grid.bucket = edge;
    for (int a = 0; a < 3; ++a) {
      grid.dims[static_cast<std::size_t>(a)] =
          static_cast<std::int64_t>(std::floor(span[static_cast<std::size_t>(a)] / grid.bucket)) + 1;
    }
    const auto n_buckets = static_cast<std::size_t>(grid.dims[0] * grid.dims[1] * grid.dims[2]);
    std::vector<std::uint32_t> counts(n_buckets + 1, 0);
    // Two passes (count, then fill): the CSR lists.
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::uint32_t> fill;
      if (pass == 1) {
        grid.start.assign(n_buckets + 1, 0);
        for (std::size_t b = 0; b < n_buckets; ++b) grid.start[b + 1] = grid.start[b] + counts[b];
        grid.cells.assign(grid.start.back(), 0);
        fill.assign(grid.start.begin(), grid.start.end() - 1);
      }
      for (std::uint32_t i = 0; i < cells.size(); ++i) {
        if (!regular(cells[i])) {
          if (pass == 0) grid.overflow.push_back(i);
          continue;
        }
        const auto b0 = bucket_of(cells[i].bounds_min), b1 = bucket_of(cells[i].bounds_max);
        if ((b1[0] - b0[0] + 1) * (b1[1] - b0[1] + 1) * (b1[2] - b0[2] + 1) > kMaxBucketsPerCell) {
          if (pass == 0) grid.overflow.push_back(i);
          continue;
        }
        for (std::int64_t z = b0[2]; z <= b1[2]; ++z) {
          for (std::int64_t y = b0[1]; y <= b1[1]; ++y) {
            for (std::int64_t x = b0[0]; x <= b1[0]; ++x) {
              const auto b = static_cast<std::size_t>((z * grid.dims[1] + y) * grid.dims[0] + x);
              if (pass == 0) {
                ++counts[b];
              } else {
                grid.cells[fill[b]++] = i;
              }
            }
          }
        }
      }
    }
  }

};

constexpr std::uint32_t kNotLive = 0xFFFFFFFFu;  // Slot::live_pos of a cell not in `live`

// What the pool holds for one cell it is using. A cell without a slot is absent, unpinned, out of
// the target and unwanted.
struct Slot {
  CellFootprint fp;  // read from the catalog once, when the slot is made
  CellState state = CellState::kAbsent;
  bool pinned = false;
  bool target = false;
  float priority = std::numeric_limits<float>::infinity();
  std::uint32_t live_pos = kNotLive;
};
// A hash node (next pointer, key, slot), its bucket pointer, an entry in each of the wanted,
// live, target and scratch lists, and a node of the cancel set.
static_assert(sizeof(void*) + 8 + sizeof(Slot) + sizeof(void*) + 4 * sizeof(std::uint32_t) + 3 * sizeof(void*) <=
                  StreamingPool::kSlotBytes,
              "kSlotBytes must cover one slot");
}  // namespace

struct StreamingPool::Impl {
  std::unique_ptr<CellCatalog> owned_catalog;  // create(vector)
  CellCatalog* catalog = nullptr;
  std::uint32_t cell_count = 0;
  CellLoader* loader = nullptr;
  StreamingOptions options;
  AccountingHook hook;

  // Engine-thread state. Per-frame work and memory are proportional to the cells near the camera
  // and the cells held, not to the level: the catalog finds the cells near the camera; a slot
  // exists only for a cell that is wanted, live (loading or resident), pinned, in the target or
  // failed; the wanted cells, the pinned cells (ascending) and the live cells (with each one's
  // place in `live`) are lists.
  std::unordered_map<std::uint32_t, Slot> slots;
  std::vector<std::uint32_t> target_order;  // target cells, most useful first
  std::vector<std::uint32_t> order_scratch;
  std::vector<std::pair<float, std::uint32_t>> ranked;  // compute_target: (priority, cell) of the wanted
  std::vector<std::uint32_t> near_scratch;
  std::vector<std::uint32_t> wanted;
  std::vector<std::uint32_t> pinned_list;
  std::vector<std::uint32_t> live;
  std::uint64_t reserved = 0;  // fixed + footprints of loading and resident cells
  StreamingStats stats;

  // Shared with the worker, under mu.
  std::mutex mu;
  std::condition_variable work_cv;
  std::condition_variable done_cv;
  std::deque<std::uint32_t> queue;
  std::vector<Completion> done;
  std::unordered_set<std::uint32_t> cancel;  // read by the worker before it starts a load
  bool stopping = false;
  std::thread worker;

  static Result<std::unique_ptr<Impl>> make(CellCatalog& catalog, CellLoader& loader, const StreamingOptions& options) {
    if (catalog.cell_count() > (std::uint32_t{1} << 31)) {
      return Error{Errc::kInvalidArgument,
                   "streaming pool: " + std::to_string(catalog.cell_count()) + " cells (max 2^31)"};
    }
    if (options.fixed_bytes > options.budget_bytes) {
      return Error{Errc::kOverBudget, "streaming pool: fixed reservation of " + std::to_string(options.fixed_bytes) +
                                          " bytes exceeds the budget of " + std::to_string(options.budget_bytes)};
    }
    auto impl = std::make_unique<Impl>();
    impl->catalog = &catalog;
    impl->cell_count = catalog.cell_count();
    impl->loader = &loader;
    impl->options = options;
    impl->reserved = options.fixed_bytes;
    impl->stats.peak_bytes = options.fixed_bytes;
    return impl;
  }

  Slot& slot(std::uint32_t i) {
    auto it = slots.find(i);
    if (it != slots.end()) return it->second;
    return make_slot(i, catalog->footprint(i));
  }
  Slot& make_slot(std::uint32_t i, const CellFootprint& fp) {
    Slot s;
    s.fp = fp;
    return slots.emplace(i, s).first->second;
  }
  const Slot* find(std::uint32_t i) const {
    auto it = slots.find(i);
    return it == slots.end() ? nullptr : &it->second;
  }
  CellState state_of(std::uint32_t i) const {
    const Slot* s = find(i);
    return s ? s->state : CellState::kAbsent;
  }
  std::uint64_t bytes_of(std::uint32_t i) const {
    const Slot* s = find(i);
    return s ? s->fp.bytes : catalog->footprint(i).bytes;
  }

  // Drops the slots that hold nothing any more (at the end of every public call).
  void collect() {
    for (auto it = slots.begin(); it != slots.end();) {
      const Slot& s = it->second;
      if (s.state == CellState::kAbsent && !s.pinned && !s.target && !std::isfinite(s.priority)) {
        it = slots.erase(it);
      } else {
        ++it;
      }
    }
  }

  void account(bool reserve, std::uint32_t cell) {
    const std::uint64_t b = slot(cell).fp.bytes;
    reserved = reserve ? reserved + b : reserved - b;
    stats.peak_bytes = std::max(stats.peak_bytes, reserved);
    if (hook) hook(AccountingEvent{reserve, cell, b, reserved, options.budget_bytes});
  }

  void worker_main() {
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      work_cv.wait(lock, [&] { return stopping || !queue.empty(); });
      if (queue.empty()) return;  // stopping and drained
      const std::uint32_t cell = queue.front();
      queue.pop_front();
      Completion c{cell, false, false};
      if (!cancel.contains(cell) && !stopping) {
        lock.unlock();
        c.ran = true;
        c.ok = loader->load(cell).ok();
        lock.lock();
      }
      done.push_back(c);
      done_cv.notify_all();
    }
  }

  // Runs the queue on the engine thread (worker_thread == false).
  void run_inline() {
    for (;;) {
      std::uint32_t cell = 0;
      bool skip = false;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (queue.empty()) return;
        cell = queue.front();
        queue.pop_front();
        skip = cancel.contains(cell) || stopping;
      }
      Completion c{cell, !skip, false};
      if (!skip) c.ok = loader->load(cell).ok();
      std::lock_guard<std::mutex> lock(mu);
      done.push_back(c);
    }
  }

  // Every state change goes through here, so `live` holds exactly the loading and resident cells.
  void set_state(std::uint32_t i, CellState st) {
    Slot& s = slot(i);
    const bool was = s.state == CellState::kLoading || s.state == CellState::kResident;
    const bool is = st == CellState::kLoading || st == CellState::kResident;
    s.state = st;
    if (is && !was) {
      s.live_pos = static_cast<std::uint32_t>(live.size());
      live.push_back(i);
    } else if (was && !is) {
      const std::uint32_t at = s.live_pos, last = live.back();
      live[at] = last;
      slot(last).live_pos = at;
      live.pop_back();
      s.live_pos = kNotLive;
    }
  }

  void unwant() {
    for (std::uint32_t i : wanted) slot(i).priority = std::numeric_limits<float>::infinity();
    wanted.clear();
  }

  // The cells within `radius` of `camera`, into `wanted` with their distance as priority.
  void want_near(const glm::vec3& camera, float radius) {
    unwant();
    // One lookup per cell; the catalog is read only for a cell the pool holds no slot for.
    auto consider = [&](std::uint32_t i) {
      const auto it = slots.find(i);
      const CellFootprint fp = it != slots.end() ? it->second.fp : catalog->footprint(i);
      const float d = distance_to_box(camera, fp.bounds_min, fp.bounds_max);
      if (d <= radius && std::isfinite(d)) {  // an infinite priority is "not wanted"
        (it != slots.end() ? it->second : make_slot(i, fp)).priority = d;
        wanted.push_back(i);
      }
    };
    const bool finite = std::isfinite(camera.x) && std::isfinite(camera.y) && std::isfinite(camera.z) &&
                        std::isfinite(radius);
    if (!finite) {  // the plain rule over every cell: rare, and exact whatever the values
      for (std::uint32_t i = 0; i < cell_count; ++i) consider(i);
      return;
    }
    if (!(radius >= 0.0f)) return;  // nothing is within a negative radius
    near_scratch.clear();
    catalog->cells_near(camera, radius, near_scratch);
    for (std::uint32_t i : near_scratch) consider(i);
  }

  void compute_target() {
    for (std::uint32_t i : target_order) slot(i).target = false;
    target_order.clear();
    const std::uint64_t available = options.budget_bytes - options.fixed_bytes;
    std::uint64_t sum = 0;
    // Pinned cells first, in index order (their total fits: pin() checked it).
    for (std::uint32_t i : pinned_list) {
      Slot& s = slot(i);
      if (s.state != CellState::kFailed) {
        s.target = true;
        target_order.push_back(i);
        sum += s.fp.bytes;
      }
    }
    ranked.clear();
    for (std::uint32_t i : wanted) {
      const Slot& s = slot(i);
      if (!s.pinned && s.state != CellState::kFailed && std::isfinite(s.priority)) ranked.emplace_back(s.priority, i);
    }
    std::sort(ranked.begin(), ranked.end());  // by priority, ties by lower index
    for (const auto& entry : ranked) {
      const std::uint32_t i = entry.second;
      Slot& s = slot(i);
      if (s.fp.bytes > available - sum) break;
      sum += s.fp.bytes;
      s.target = true;
      target_order.push_back(i);
    }
  }

  void process_completions() {
    std::vector<Completion> finished;
    {
      std::lock_guard<std::mutex> lock(mu);
      finished.swap(done);
      for (const Completion& c : finished) cancel.erase(c.cell);
    }
    for (const Completion& c : finished) {
      const std::uint32_t i = c.cell;
      Slot& s = slot(i);
      --stats.loading_cells;
      if (c.ran && !c.ok) {
        loader->unload(i);
        set_state(i, CellState::kFailed);
        ++stats.load_failures;
        account(false, i);
        if (s.target) {
          s.target = false;
          target_order.erase(std::find(target_order.begin(), target_order.end(), i));
        }
      } else if (c.ran && s.target) {
        set_state(i, CellState::kResident);
        ++stats.loads;
        ++stats.resident_cells;
      } else {
        if (c.ran) loader->unload(i);
        set_state(i, CellState::kAbsent);
        ++stats.cancelled;
        account(false, i);
      }
    }
  }

  // Evicts resident cells outside the target, cancels loads outside it, then queues target cells
  // in order while they fit.
  void reconcile() {
    evict_and_cancel();
    std::vector<std::uint32_t> to_queue;
    for (std::uint32_t i : target_order) {
      Slot& s = slot(i);
      if (s.state != CellState::kAbsent) continue;
      if (reserved > options.budget_bytes || s.fp.bytes > options.budget_bytes - reserved) break;  // wait for cancelled loads to drain
      account(true, i);
      set_state(i, CellState::kLoading);
      ++stats.loading_cells;
      to_queue.push_back(i);
    }
    if (!to_queue.empty()) {
      std::lock_guard<std::mutex> lock(mu);
      for (std::uint32_t i : to_queue) queue.push_back(i);
      work_cv.notify_one();
    }
  }

  void evict_and_cancel() {
    // Only live cells can be resident or loading; evicting changes `live`, so walk a copy.
    order_scratch.assign(live.begin(), live.end());
    std::sort(order_scratch.begin(), order_scratch.end());  // eviction in index order, as before
    for (std::uint32_t i : order_scratch) {
      const Slot& s = slot(i);
      if (s.target) continue;
      if (s.state == CellState::kResident) {
        loader->unload(i);
        set_state(i, CellState::kAbsent);
        --stats.resident_cells;
        ++stats.evictions;
        account(false, i);
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    for (std::uint32_t i : live) {
      const Slot& s = slot(i);
      if (s.state != CellState::kLoading) continue;
      if (s.target) {
        cancel.erase(i);
      } else {
        cancel.insert(i);
      }
    }
  }

  void count_misses() {
    for (std::uint32_t i : wanted) {
      if (state_of(i) != CellState::kResident) ++stats.misses;
    }
    for (std::uint32_t i : pinned_list) {
      const Slot* s = find(i);
      if (!std::isfinite(s->priority) && s->state != CellState::kResident) ++stats.misses;
    }
  }

  void step() {
    process_completions();
    reconcile();
    if (!options.worker_thread) {
      run_inline();
      process_completions();
      reconcile();
    }
  }

  // After `wanted` changed: the target, then loads and evictions.
  void plan() {
    count_misses();
    process_completions();
    compute_target();
    step();
    collect();
  }
};

Result<std::unique_ptr<StreamingPool>> StreamingPool::create(std::vector<CellFootprint> cells, CellLoader& loader,
                                                             const StreamingOptions& options) {
  if (cells.size() > (std::size_t{1} << 31)) {
    return Error{Errc::kInvalidArgument, "streaming pool: " + std::to_string(cells.size()) + " cells (max 2^31)"};
  }
  auto catalog = std::make_unique<VectorCatalog>(std::move(cells));
  auto impl = Impl::make(*catalog, loader, options);
  if (!impl) return impl.error();
  (*impl)->owned_catalog = std::move(catalog);
  return std::unique_ptr<StreamingPool>(new StreamingPool(std::move(*impl)));
}

Result<std::unique_ptr<StreamingPool>> StreamingPool::create(CellCatalog& catalog, CellLoader& loader,
                                                             const StreamingOptions& options) {
  auto impl = Impl::make(catalog, loader, options);
  if (!impl) return impl.error();
  return std::unique_ptr<StreamingPool>(new StreamingPool(std::move(*impl)));
}

StreamingPool::StreamingPool(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {
  if (impl_->options.worker_thread) {
    Impl* p = impl_.get();
    impl_->worker = std::thread([p] { p->worker_main(); });
  }
}

StreamingPool::~StreamingPool() {
  Impl& m = *impl_;
  m.hook = nullptr;  // the audit hook may capture state its owner already destroyed
  {
    std::lock_guard<std::mutex> lock(m.mu);
    m.stopping = true;
  }
  m.work_cv.notify_all();
  if (m.worker.joinable()) m.worker.join();
  if (!m.options.worker_thread) m.run_inline();
  for (std::uint32_t i : m.target_order) m.slot(i).target = false;
  m.target_order.clear();
  m.process_completions();
  std::vector<std::uint32_t> live(m.live.begin(), m.live.end());
  std::sort(live.begin(), live.end());
  for (std::uint32_t i : live) {
    if (m.state_of(i) == CellState::kResident) {
      m.loader->unload(i);
      m.set_state(i, CellState::kAbsent);
      m.account(false, i);
    }
  }
}

void StreamingPool::set_accounting_hook(AccountingHook hook) { impl_->hook = std::move(hook); }

void StreamingPool::update(const glm::vec3& camera, float radius) {
  Impl& m = *impl_;
  m.want_near(camera, radius);
  m.plan();
}

Result<void> StreamingPool::update(std::span<const float> priority) {
  Impl& m = *impl_;
  if (priority.size() != m.cell_count) {
    return Error{Errc::kInvalidArgument, "streaming pool: " + std::to_string(priority.size()) +
                                             " priorities for " + std::to_string(m.cell_count) + " cells"};
  }
  m.unwant();
  for (std::uint32_t i = 0; i < m.cell_count; ++i) {
    if (!std::isfinite(priority[i])) continue;  // infinite or NaN: not wanted
    m.slot(i).priority = priority[i];
    m.wanted.push_back(i);
  }
  m.plan();
  return {};
}

void StreamingPool::update_all() {
  Impl& m = *impl_;
  m.unwant();
  for (std::uint32_t i = 0; i < m.cell_count; ++i) {
    m.slot(i).priority = static_cast<float>(i);
    m.wanted.push_back(i);
  }
  m.plan();
}

Result<void> StreamingPool::pin(std::uint32_t cell) {
  Impl& m = *impl_;
  if (cell >= m.cell_count) {
    return Error{Errc::kInvalidArgument, "streaming pool: pin of cell " + std::to_string(cell) + " of " +
                                             std::to_string(m.cell_count)};
  }
  if (m.state_of(cell) == CellState::kFailed) {
    return Error{Errc::kLoadFailed, "streaming pool: cell " + std::to_string(cell) + " failed to load"};
  }
  if (const Slot* s = m.find(cell); s && s->pinned) return {};
  const std::uint64_t room = m.options.budget_bytes - m.options.fixed_bytes - m.stats.pinned_bytes;
  const std::uint64_t bytes = m.bytes_of(cell);
  if (bytes > room) {
    return Error{Errc::kOverBudget, "streaming pool: pinning cell " + std::to_string(cell) + " (" +
                                        std::to_string(bytes) + " bytes) needs more than the " +
                                        std::to_string(room) + " bytes the budget has left for pinned cells"};
  }
  m.slot(cell).pinned = true;
  m.pinned_list.insert(std::lower_bound(m.pinned_list.begin(), m.pinned_list.end(), cell), cell);
  m.stats.pinned_bytes += bytes;
  m.process_completions();
  m.compute_target();
  m.step();
  m.collect();
  return {};
}

Result<void> StreamingPool::set_budget(std::uint64_t budget) {
  Impl& m = *impl_;
  if (m.options.fixed_bytes > budget || m.stats.pinned_bytes > budget - m.options.fixed_bytes) {
    return Error{Errc::kOverBudget, "streaming pool: a budget of " + std::to_string(budget) +
                                        " bytes cannot hold the fixed and pinned " +
                                        std::to_string(m.options.fixed_bytes + m.stats.pinned_bytes) + " bytes"};
  }
  m.process_completions();
  if (budget < m.options.budget_bytes) {
    // The target under the new budget; the old one still caps every event until the
    // reservations fit the new one.
    const std::uint64_t old = m.options.budget_bytes;
    m.options.budget_bytes = budget;
    m.compute_target();
    m.options.budget_bytes = old;
    m.evict_and_cancel();
    while (m.reserved > budget) {
      if (!m.options.worker_thread) {
        m.run_inline();
      } else {
        std::unique_lock<std::mutex> lock(m.mu);
        m.done_cv.wait(lock, [&] { return !m.done.empty(); });
      }
      m.process_completions();
    }
  }
  m.options.budget_bytes = budget;
  m.compute_target();
  m.step();
  m.collect();
  return {};
}

void StreamingPool::unpin(std::uint32_t cell) {
  Impl& m = *impl_;
  const auto it = m.slots.find(cell);
  if (it == m.slots.end() || !it->second.pinned) return;
  it->second.pinned = false;
  m.pinned_list.erase(std::lower_bound(m.pinned_list.begin(), m.pinned_list.end(), cell));
  m.stats.pinned_bytes -= it->second.fp.bytes;
  m.process_completions();
  m.compute_target();
  m.step();
  m.collect();
}

void StreamingPool::poll() {
  impl_->step();
  impl_->collect();
}

void StreamingPool::wait_idle() {
  Impl& m = *impl_;
  for (;;) {
    m.step();
    if (m.stats.loading_cells == 0) break;
    std::unique_lock<std::mutex> lock(m.mu);
    m.done_cv.wait(lock, [&] { return !m.done.empty(); });
  }
  m.collect();
}

std::size_t StreamingPool::cell_count() const { return impl_->cell_count; }
CellFootprint StreamingPool::footprint(std::uint32_t cell) const {
  const Slot* s = impl_->find(cell);
  return s ? s->fp : impl_->catalog->footprint(cell);
}
CellState StreamingPool::state(std::uint32_t cell) const { return impl_->state_of(cell); }
bool StreamingPool::in_target(std::uint32_t cell) const {
  const Slot* s = impl_->find(cell);
  return s != nullptr && s->target;
}
std::vector<std::uint32_t> StreamingPool::resident_cells() const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i : impl_->live) {
    if (impl_->state_of(i) == CellState::kResident) out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}
StreamingStats StreamingPool::stats() const {
  StreamingStats s = impl_->stats;
  s.budget_bytes = impl_->options.budget_bytes;
  s.fixed_bytes = impl_->options.fixed_bytes;
  s.resident_bytes = impl_->reserved;
  return s;
}
std::size_t StreamingPool::tracked_cells() const { return impl_->slots.size(); }

}  // namespace overcast::runtime
