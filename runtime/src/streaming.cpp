#include <overcast/runtime/streaming.hpp>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>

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
}  // namespace

struct StreamingPool::Impl {
  std::vector<CellFootprint> cells;
  CellLoader* loader = nullptr;
  StreamingOptions options;
  AccountingHook hook;

  // Engine-thread state.
  std::vector<CellState> state;
  std::vector<std::uint8_t> pinned;
  std::vector<std::uint8_t> target;
  std::vector<std::uint32_t> target_order;  // target cells, most useful first
  std::vector<float> priority;              // last priorities (pin/unpin recompute with them)
  std::vector<std::uint32_t> order_scratch;
  std::uint64_t reserved = 0;  // fixed + footprints of loading and resident cells
  StreamingStats stats;

  // Shared with the worker, under mu.
  std::mutex mu;
  std::condition_variable work_cv;
  std::condition_variable done_cv;
  std::deque<std::uint32_t> queue;
  std::vector<Completion> done;
  std::vector<std::uint8_t> cancel;  // per cell, read by the worker before it starts a load
  bool stopping = false;
  std::thread worker;

  void account(bool reserve, std::uint32_t cell) {
    const std::uint64_t b = cells[cell].bytes;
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
      if (!cancel[cell] && !stopping) {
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
        skip = cancel[cell] != 0;
      }
      Completion c{cell, !skip, false};
      if (!skip) c.ok = loader->load(cell).ok();
      std::lock_guard<std::mutex> lock(mu);
      done.push_back(c);
    }
  }

  void compute_target() {
    std::fill(target.begin(), target.end(), std::uint8_t{0});
    target_order.clear();
    const std::uint64_t available = options.budget_bytes - options.fixed_bytes;
    std::uint64_t sum = 0;
    // Pinned cells first, in index order (their total fits: pin() checked it).
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if (pinned[i] && state[i] != CellState::kFailed) {
        target[i] = 1;
        target_order.push_back(i);
        sum += cells[i].bytes;
      }
    }
    order_scratch.clear();
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if (!pinned[i] && state[i] != CellState::kFailed && std::isfinite(priority[i])) order_scratch.push_back(i);
    }
    std::sort(order_scratch.begin(), order_scratch.end(), [&](std::uint32_t a, std::uint32_t b) {
      return priority[a] != priority[b] ? priority[a] < priority[b] : a < b;
    });
    for (std::uint32_t i : order_scratch) {
      if (cells[i].bytes > available - sum) break;
      sum += cells[i].bytes;
      target[i] = 1;
      target_order.push_back(i);
    }
  }

  void process_completions() {
    std::vector<Completion> finished;
    {
      std::lock_guard<std::mutex> lock(mu);
      finished.swap(done);
    }
    for (const Completion& c : finished) {
      const std::uint32_t i = c.cell;
      {
        std::lock_guard<std::mutex> lock(mu);
        cancel[i] = 0;
      }
      --stats.loading_cells;
      if (c.ran && !c.ok) {
        loader->unload(i);
        state[i] = CellState::kFailed;
        ++stats.load_failures;
        account(false, i);
        if (target[i]) {
          target[i] = 0;
          target_order.erase(std::find(target_order.begin(), target_order.end(), i));
        }
      } else if (c.ran && target[i]) {
        state[i] = CellState::kResident;
        ++stats.loads;
        ++stats.resident_cells;
      } else {
        if (c.ran) loader->unload(i);
        state[i] = CellState::kAbsent;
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
      if (state[i] != CellState::kAbsent) continue;
      if (reserved > options.budget_bytes || cells[i].bytes > options.budget_bytes - reserved) break;  // wait for cancelled loads to drain
      account(true, i);
      state[i] = CellState::kLoading;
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
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if (target[i]) continue;
      if (state[i] == CellState::kResident) {
        loader->unload(i);
        state[i] = CellState::kAbsent;
        --stats.resident_cells;
        ++stats.evictions;
        account(false, i);
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if (state[i] == CellState::kLoading) cancel[i] = target[i] ? 0 : 1;
    }
  }

  void count_misses() {
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if ((std::isfinite(priority[i]) || pinned[i]) && state[i] != CellState::kResident) ++stats.misses;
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
};

Result<std::unique_ptr<StreamingPool>> StreamingPool::create(std::vector<CellFootprint> cells, CellLoader& loader,
                                                             const StreamingOptions& options) {
  if (cells.size() > (std::size_t{1} << 31)) {
    return Error{Errc::kInvalidArgument, "streaming pool: " + std::to_string(cells.size()) + " cells (max 2^31)"};
  }
  if (options.fixed_bytes > options.budget_bytes) {
    return Error{Errc::kOverBudget, "streaming pool: fixed reservation of " + std::to_string(options.fixed_bytes) +
                                        " bytes exceeds the budget of " + std::to_string(options.budget_bytes)};
  }
  auto impl = std::make_unique<Impl>();
  const std::size_t n = cells.size();
  impl->cells = std::move(cells);
  impl->loader = &loader;
  impl->options = options;
  impl->state.assign(n, CellState::kAbsent);
  impl->pinned.assign(n, 0);
  impl->target.assign(n, 0);
  impl->cancel.assign(n, 0);
  impl->priority.assign(n, std::numeric_limits<float>::infinity());
  impl->reserved = options.fixed_bytes;
  impl->stats.peak_bytes = options.fixed_bytes;
  if (options.worker_thread) {
    Impl* p = impl.get();
    impl->worker = std::thread([p] { p->worker_main(); });
  }
  return std::unique_ptr<StreamingPool>(new StreamingPool(std::move(impl)));
}

StreamingPool::StreamingPool(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

StreamingPool::~StreamingPool() {
  Impl& m = *impl_;
  m.hook = nullptr;  // the audit hook may capture state its owner already destroyed
  {
    std::lock_guard<std::mutex> lock(m.mu);
    m.stopping = true;
    std::fill(m.cancel.begin(), m.cancel.end(), std::uint8_t{1});
  }
  m.work_cv.notify_all();
  if (m.worker.joinable()) m.worker.join();
  if (!m.options.worker_thread) m.run_inline();
  std::fill(m.target.begin(), m.target.end(), std::uint8_t{0});
  m.target_order.clear();
  m.process_completions();
  for (std::uint32_t i = 0; i < m.cells.size(); ++i) {
    if (m.state[i] == CellState::kResident) {
      m.loader->unload(i);
      m.state[i] = CellState::kAbsent;
      m.account(false, i);
    }
  }
}

void StreamingPool::set_accounting_hook(AccountingHook hook) { impl_->hook = std::move(hook); }

void StreamingPool::update(const glm::vec3& camera, float radius) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    const float d = distance_to_box(camera, m.cells[i].bounds_min, m.cells[i].bounds_max);
    m.priority[i] = (d <= radius) ? d : std::numeric_limits<float>::infinity();
  }
  m.count_misses();
  m.process_completions();
  m.compute_target();
  m.step();
}

Result<void> StreamingPool::update(std::span<const float> priority) {
  Impl& m = *impl_;
  if (priority.size() != m.cells.size()) {
    return Error{Errc::kInvalidArgument, "streaming pool: " + std::to_string(priority.size()) +
                                             " priorities for " + std::to_string(m.cells.size()) + " cells"};
  }
  for (std::size_t i = 0; i < priority.size(); ++i) {
    m.priority[i] = std::isnan(priority[i]) ? std::numeric_limits<float>::infinity() : priority[i];
  }
  m.count_misses();
  m.process_completions();
  m.compute_target();
  m.step();
  return {};
}

void StreamingPool::update_all() {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.cells.size(); ++i) m.priority[i] = static_cast<float>(i);
  m.count_misses();
  m.process_completions();
  m.compute_target();
  m.step();
}

Result<void> StreamingPool::pin(std::uint32_t cell) {
  Impl& m = *impl_;
  if (cell >= m.cells.size()) {
    return Error{Errc::kInvalidArgument, "streaming pool: pin of cell " + std::to_string(cell) + " of " +
                                             std::to_string(m.cells.size())};
  }
  if (m.state[cell] == CellState::kFailed) {
    return Error{Errc::kLoadFailed, "streaming pool: cell " + std::to_string(cell) + " failed to load"};
  }
  if (m.pinned[cell]) return {};
  const std::uint64_t room = m.options.budget_bytes - m.options.fixed_bytes - m.stats.pinned_bytes;
  if (m.cells[cell].bytes > room) {
    return Error{Errc::kOverBudget, "streaming pool: pinning cell " + std::to_string(cell) + " (" +
                                        std::to_string(m.cells[cell].bytes) + " bytes) needs more than the " +
                                        std::to_string(room) + " bytes the budget has left for pinned cells"};
  }
  m.pinned[cell] = 1;
  m.stats.pinned_bytes += m.cells[cell].bytes;
  m.process_completions();
  m.compute_target();
  m.step();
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
  return {};
}

void StreamingPool::unpin(std::uint32_t cell) {
  Impl& m = *impl_;
  if (cell >= m.cells.size() || !m.pinned[cell]) return;
  m.pinned[cell] = 0;
  m.stats.pinned_bytes -= m.cells[cell].bytes;
  m.process_completions();
  m.compute_target();
  m.step();
}

void StreamingPool::poll() { impl_->step(); }

void StreamingPool::wait_idle() {
  Impl& m = *impl_;
  for (;;) {
    m.step();
    if (m.stats.loading_cells == 0) return;
    std::unique_lock<std::mutex> lock(m.mu);
    m.done_cv.wait(lock, [&] { return !m.done.empty(); });
  }
}

std::size_t StreamingPool::cell_count() const { return impl_->cells.size(); }
const CellFootprint& StreamingPool::footprint(std::uint32_t cell) const { return impl_->cells[cell]; }
CellState StreamingPool::state(std::uint32_t cell) const {
  return cell < impl_->state.size() ? impl_->state[cell] : CellState::kAbsent;
}
bool StreamingPool::in_target(std::uint32_t cell) const {
  return cell < impl_->target.size() && impl_->target[cell] != 0;
}
std::vector<std::uint32_t> StreamingPool::resident_cells() const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < impl_->state.size(); ++i) {
    if (impl_->state[i] == CellState::kResident) out.push_back(i);
  }
  return out;
}
StreamingStats StreamingPool::stats() const {
  StreamingStats s = impl_->stats;
  s.budget_bytes = impl_->options.budget_bytes;
  s.fixed_bytes = impl_->options.fixed_bytes;
  s.resident_bytes = impl_->reserved;
  return s;
}

}  // namespace overcast::runtime
