// Streaming pool: the hard budget at every instant, typed errors, and the resident set against an
// independent reference model of the documented target rule, over 10^5 random camera moves.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <vector>

#include <overcast/runtime/streaming.hpp>

namespace rt = overcast::runtime;

namespace {

// A loader that really allocates each cell's footprint and audits, from the worker's side, that
// the bytes live at any instant never exceed the budget.
class AuditingLoader : public rt::CellLoader {
 public:
  AuditingLoader(std::vector<std::uint64_t> costs, std::uint64_t budget, std::uint64_t fixed)
      : costs_(std::move(costs)), data_(costs_.size()), busy_(costs_.size()), budget_(budget) {
    live_ = fixed;
    max_live_ = fixed;
  }
  rt::Result<void> load(std::uint32_t cell) override {
    if (busy_[cell].exchange(1) != 0) double_load_ = true;
    const std::uint64_t now = live_.fetch_add(costs_[cell]) + costs_[cell];
    std::uint64_t prev = max_live_.load();
    while (now > prev && !max_live_.compare_exchange_weak(prev, now)) {
    }
    if (fail_cell_ == static_cast<std::int64_t>(cell)) {
      return rt::Error{rt::Errc::kLoadFailed, "injected failure"};
    }
    data_[cell].assign(costs_[cell], static_cast<std::byte>(cell & 0xff));
    return {};
  }
  void unload(std::uint32_t cell) override {
    if (!data_[cell].empty() || busy_[cell].load() != 0) live_.fetch_sub(costs_[cell]);
    data_[cell].clear();
    data_[cell].shrink_to_fit();
    busy_[cell].store(0);
  }
  // Engine thread, resident cells only: the worker's writes must be visible (TSan checks it).
  bool data_ok(std::uint32_t cell) const {
    const auto& d = data_[cell];
    return d.size() == costs_[cell] &&
           std::all_of(d.begin(), d.end(), [&](std::byte b) { return b == static_cast<std::byte>(cell & 0xff); });
  }
  std::uint64_t max_live() const { return max_live_.load(); }
  /// The highest live total seen is within the budget the loader was made for.
  bool within_budget() const { return max_live_.load() <= budget_; }
  bool double_load() const { return double_load_.load(); }
  std::int64_t fail_cell_ = -1;

 private:
  std::vector<std::uint64_t> costs_;
  std::vector<std::vector<std::byte>> data_;
  std::vector<std::atomic<int>> busy_;
  std::uint64_t budget_;
  std::atomic<std::uint64_t> live_{0};
  std::atomic<std::uint64_t> max_live_{0};
  std::atomic<bool> double_load_{false};
};

struct Grid {
  std::vector<rt::CellFootprint> cells;
  std::vector<std::uint64_t> costs;
};

// nx x nz cells of 16 m on the ground plane, each with its own cost.
Grid make_grid(int nx, int nz, std::mt19937& rng, std::uint64_t min_cost, std::uint64_t max_cost) {
  Grid g;
  std::uniform_int_distribution<std::uint64_t> cost(min_cost, max_cost);
  for (int z = 0; z < nz; ++z) {
    for (int x = 0; x < nx; ++x) {
      rt::CellFootprint c;
      c.bytes = cost(rng);
      c.bounds_min = {16.0f * x, 0.0f, 16.0f * z};
      c.bounds_max = {16.0f * x + 16.0f, 8.0f, 16.0f * z + 16.0f};
      g.cells.push_back(c);
      g.costs.push_back(c.bytes);
    }
  }
  return g;
}

// Independent model of the documented rule: pinned cells, then wanted cells by (priority, index)
// while fixed + total fits; the first misfit ends the set.
std::vector<std::uint32_t> model_target(const std::vector<float>& prio, const std::vector<std::uint64_t>& costs,
                                        const std::set<std::uint32_t>& pinned, std::uint64_t budget,
                                        std::uint64_t fixed) {
  std::vector<std::uint32_t> out(pinned.begin(), pinned.end());
  std::uint64_t total = fixed;
  for (auto i : pinned) total += costs[i];
  std::vector<std::pair<float, std::uint32_t>> wanted;
  for (std::uint32_t i = 0; i < prio.size(); ++i) {
    if (std::isfinite(prio[i]) && !pinned.count(i)) wanted.push_back({prio[i], i});
  }
  std::sort(wanted.begin(), wanted.end());
  for (auto [p, i] : wanted) {
    if (total + costs[i] > budget) break;
    total += costs[i];
    out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<float> camera_priorities(const Grid& g, const glm::vec3& cam, float radius) {
  std::vector<float> p(g.cells.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& c = g.cells[i];
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double lo = c.bounds_min[a], hi = c.bounds_max[a], v = cam[a];
      const double e = v < lo ? lo - v : (v > hi ? v - hi : 0.0);
      d2 += e * e;
    }
    const float d = static_cast<float>(std::sqrt(d2));
    p[i] = d <= radius ? d : std::numeric_limits<float>::infinity();
  }
  return p;
}

struct BudgetAudit {
  std::uint64_t violations = 0;
  std::uint64_t events = 0;
  std::uint64_t max_total = 0;
  rt::AccountingHook hook() {
    return [this](const rt::AccountingEvent& e) {
      ++events;
      max_total = std::max(max_total, e.total_after);
      if (e.total_after > e.budget) ++violations;
    };
  }
};

// A pool over the grid's cells with the auditing loader (budget, fixed reservation), every
// accounting event audited; `pool` is null when create failed.
struct AuditedPool {
  AuditingLoader loader;
  BudgetAudit audit;
  std::unique_ptr<rt::StreamingPool> pool;
  AuditedPool(const Grid& g, std::uint64_t budget, std::uint64_t fixed)
      : loader(g.costs, budget, fixed) {
    rt::StreamingOptions o;
    o.budget_bytes = budget;
    o.fixed_bytes = fixed;
    auto created = rt::StreamingPool::create(g.cells, loader, o);
    if (!created.ok()) return;
    pool = std::move(*created);
    pool->set_accounting_hook(audit.hook());
  }
};

}  // namespace

TEST(StreamingPool, FixedReservationOverBudgetIsTypedError) {
  AuditingLoader loader({10}, 100, 0);
  rt::StreamingOptions o;
  o.budget_bytes = 100;
  o.fixed_bytes = 101;
  auto pool = rt::StreamingPool::create({rt::CellFootprint{10, {}, {}}}, loader, o);
  ASSERT_FALSE(pool.ok());
  EXPECT_EQ(pool.error().code, rt::Errc::kOverBudget);
}

TEST(StreamingPool, PinnedSetOverBudgetFailsWithoutOvershoot) {
  std::vector<rt::CellFootprint> cells = {{60, {0, 0, 0}, {1, 1, 1}}, {50, {2, 0, 0}, {3, 1, 1}}, {30, {4, 0, 0}, {5, 1, 1}}};
  AuditingLoader loader({60, 50, 30}, 100, 5);
  rt::StreamingOptions o;
  o.budget_bytes = 100;
  o.fixed_bytes = 5;
  auto pool = rt::StreamingPool::create(cells, loader, o);
  ASSERT_TRUE(pool.ok());
  BudgetAudit audit;
  (*pool)->set_accounting_hook(audit.hook());
  ASSERT_TRUE((*pool)->pin(0).ok());
  auto r = (*pool)->pin(1);  // 5 + 60 + 50 > 100
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, rt::Errc::kOverBudget);
  ASSERT_TRUE((*pool)->pin(2).ok());  // 5 + 60 + 30 fits
  (*pool)->update_all();
  (*pool)->wait_idle();
  EXPECT_EQ((*pool)->resident_cells(), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ((*pool)->stats().resident_bytes, 95u);
  EXPECT_EQ((*pool)->stats().pinned_bytes, 90u);
  EXPECT_EQ(audit.violations, 0u);
  EXPECT_LE(loader.max_live(), 100u);
  EXPECT_TRUE(loader.within_budget());
  (*pool)->unpin(0);
  (*pool)->wait_idle();  // unpinned, cell 0 still comes first in update_all's order
  EXPECT_EQ((*pool)->resident_cells(), (std::vector<std::uint32_t>{0, 2}));
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> prefer1 = {inf, 0.0f, inf};
  ASSERT_TRUE((*pool)->update(prefer1).ok());
  (*pool)->wait_idle();  // cell 0 evicted, cell 1 (50) fits beside pinned cell 2
  EXPECT_EQ((*pool)->resident_cells(), (std::vector<std::uint32_t>{1, 2}));
  EXPECT_TRUE(loader.data_ok(1));
  EXPECT_EQ(audit.violations, 0u);
}

TEST(StreamingPool, PriorityVectorSizeIsChecked) {
  AuditingLoader loader({1, 1}, 10, 0);
  auto pool = rt::StreamingPool::create({{1, {}, {}}, {1, {}, {}}}, loader, {});
  ASSERT_TRUE(pool.ok());
  std::vector<float> p(3, 0.0f);
  auto r = (*pool)->update(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, rt::Errc::kInvalidArgument);
}

TEST(StreamingPool, FailedLoadReleasesBytesAndIsNotRetried) {
  std::mt19937 rng(3);
  Grid g = make_grid(4, 1, rng, 100, 100);
  AuditingLoader loader(g.costs, 1000, 0);
  loader.fail_cell_ = 1;
  rt::StreamingOptions o;
  o.budget_bytes = 1000;
  auto pool = rt::StreamingPool::create(g.cells, loader, o);
  ASSERT_TRUE(pool.ok());
  for (int k = 0; k < 3; ++k) {
    (*pool)->update_all();
    (*pool)->wait_idle();
  }
  EXPECT_EQ((*pool)->state(1), rt::CellState::kFailed);
  EXPECT_EQ((*pool)->stats().load_failures, 1u);
  EXPECT_EQ((*pool)->resident_cells(), (std::vector<std::uint32_t>{0, 2, 3}));
  EXPECT_EQ((*pool)->stats().resident_bytes, 300u);
  EXPECT_EQ((*pool)->pin(1).error().code, rt::Errc::kLoadFailed);
}

// 10^5 moves, each drained: random jumps, scans whose wanted set is far larger than the budget,
// and cyclic working sets of budget+1 equal cells. Resident set == model after every move.
TEST(StreamingPool, StressMatchesReferenceModelAndNeverExceedsBudget) {
  std::mt19937 rng(12345);
  Grid g = make_grid(16, 8, rng, 512, 4096);
  // Make a row of 9 equal cells for the cyclic phase: budget holds exactly 8 of them.
  for (int x = 0; x < 9; ++x) g.costs[x] = g.cells[x].bytes = 2048;
  const std::uint64_t fixed = 1000;
  const std::uint64_t budget = fixed + std::uint64_t{8} * 2048;
  AuditedPool audited(g, budget, fixed);
  ASSERT_TRUE(audited.pool);
  rt::StreamingPool& pool = *audited.pool;

  std::uniform_real_distribution<float> ux(-20.0f, 16.0f * 16 + 20.0f), uz(-20.0f, 16.0f * 8 + 20.0f);
  std::uniform_real_distribution<float> rad(0.0f, 40.0f);
  std::set<std::uint32_t> pinned;
  const int kMoves = 100000;
  int mismatches = 0, over = 0;
  std::uint64_t expected_evictions_lower = 0;
  std::vector<std::uint32_t> prev;
  for (int step = 0; step < kMoves; ++step) {
    const int phase = (step / 1000) % 4;
    std::vector<float> prio;
    if (phase == 0) {  // random jumps, small radius
      glm::vec3 cam(ux(rng), 4.0f, uz(rng));
      float r = rad(rng);
      prio = camera_priorities(g, cam, r);
      pool.update(cam, r);
    } else if (phase == 1) {  // a scan: the wanted set is the whole map, far over the budget
      glm::vec3 cam(16.0f * ((step % 1000) % 16) + 8.0f, 4.0f, 16.0f * (((step % 1000) / 16) % 8) + 8.0f);
      prio = camera_priorities(g, cam, 1000.0f);
      pool.update(cam, 1000.0f);
    } else if (phase == 2) {  // cyclic working set of budget+1 cells (cells 0..8), rotating priorities
      prio.assign(g.cells.size(), std::numeric_limits<float>::infinity());
      for (int j = 0; j < 9; ++j) prio[j] = static_cast<float>((j - step % 9 + 9) % 9);
      ASSERT_TRUE(pool.update(prio).ok());
    } else {  // random jumps with a random pinned cell now and then
      if (step % 97 == 0) {
        std::uint32_t c = rng() % g.cells.size();
        if (pinned.count(c)) {
          pool.unpin(c);
          pinned.erase(c);
        } else {
          std::uint64_t ps = fixed;
          for (auto i : pinned) ps += g.costs[i];
          auto r = pool.pin(c);
          if (ps + g.costs[c] <= budget) {
            ASSERT_TRUE(r.ok()) << step;
            pinned.insert(c);
          } else {
            ASSERT_FALSE(r.ok());
            ASSERT_EQ(r.error().code, rt::Errc::kOverBudget);
          }
        }
      }
      glm::vec3 cam(ux(rng), 4.0f, uz(rng));
      float r = rad(rng);
      prio = camera_priorities(g, cam, r);
      pool.update(cam, r);
    }
    if (pool.stats().resident_bytes > budget) ++over;
    pool.wait_idle();
    if (pool.stats().resident_bytes > budget) ++over;
    const auto want = model_target(prio, g.costs, pinned, budget, fixed);
    const auto have = pool.resident_cells();
    if (have != want) {
      if (++mismatches < 5) ADD_FAILURE() << "step " << step << ": resident set differs from the model";
    }
    for (auto c : prev) {
      if (!std::binary_search(have.begin(), have.end(), c)) ++expected_evictions_lower;
    }
    prev = have;
    if (step % 4999 == 0) {
      for (auto c : have) ASSERT_TRUE(audited.loader.data_ok(c)) << "cell " << c;
    }
  }
  const auto s = pool.stats();
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(over, 0);
  EXPECT_EQ(audited.audit.violations, 0u);
  EXPECT_LE(audited.audit.max_total, budget);
  EXPECT_LE(s.peak_bytes, budget);
  EXPECT_LE(audited.loader.max_live(), budget);
  EXPECT_TRUE(audited.loader.within_budget());
  EXPECT_FALSE(audited.loader.double_load());
  // Drained each step, every cell lost between steps was evicted (pin() may evict and reload
  // within one step, so this is a lower bound).
  EXPECT_GE(s.evictions, expected_evictions_lower);
  EXPECT_GT(expected_evictions_lower, 10000u);
  EXPECT_GT(s.loads, 10000u);
  EXPECT_GT(s.misses, 0u);
}

// The same moves without waiting: loads overlap updates, cancellations happen mid-flight. The
// budget still holds at every accounting event and from the loader's own view; once drained, the
// resident set is the model's.
TEST(StreamingPool, AsyncStressNeverExceedsBudget) {
  std::mt19937 rng(777);
  Grid g = make_grid(16, 8, rng, 256, 8192);
  const std::uint64_t fixed = 4096;
  const std::uint64_t budget = fixed + 40000;
  AuditedPool audited(g, budget, fixed);
  ASSERT_TRUE(audited.pool);
  rt::StreamingPool& pool = *audited.pool;
  std::uniform_real_distribution<float> ux(0.0f, 256.0f), uz(0.0f, 128.0f), rad(0.0f, 200.0f);
  glm::vec3 cam{};
  float r = 0;
  for (int step = 0; step < 100000; ++step) {
    cam = {ux(rng), 4.0f, uz(rng)};
    r = rad(rng);
    pool.update(cam, r);
    if (pool.stats().resident_bytes > budget) ADD_FAILURE() << "over budget at step " << step;
    if (step % 7 == 0) pool.poll();
  }
  pool.wait_idle();
  EXPECT_EQ(pool.resident_cells(), model_target(camera_priorities(g, cam, r), g.costs, {}, budget, fixed));
  EXPECT_EQ(audited.audit.violations, 0u);
  EXPECT_LE(audited.loader.max_live(), budget);
  EXPECT_TRUE(audited.loader.within_budget());
  EXPECT_FALSE(audited.loader.double_load());
  EXPECT_GT(pool.stats().cancelled, 0u);
}

TEST(StreamingPool, InlineModeLoadsOnCallerThread) {
  std::mt19937 rng(5);
  Grid g = make_grid(4, 4, rng, 10, 10);
  AuditingLoader loader(g.costs, 55, 0);
  rt::StreamingOptions o;
  o.budget_bytes = 55;
  o.worker_thread = false;
  auto pool = rt::StreamingPool::create(g.cells, loader, o);
  ASSERT_TRUE(pool.ok());
  (*pool)->update({0.0f, 0.0f, 0.0f}, 100.0f);  // no wait: inline loads complete inside update
  const auto want = model_target(camera_priorities(g, {0, 0, 0}, 100.0f), g.costs, {}, 55, 0);
  EXPECT_EQ(want.size(), 5u);
  EXPECT_EQ((*pool)->resident_cells(), want);
}

namespace {

// set_budget against the model: lowering it evicts down to the model's target under the new
// budget (the reservations fit before it returns), raising it loads back; a budget below fixed +
// pinned is refused and changes nothing.
TEST(StreamingPool, SetBudgetFollowsTheModelBothWays) {
  std::mt19937 rng(31);
  Grid g = make_grid(6, 6, rng, 100, 900);
  const std::uint64_t fixed = 250;
  std::uint64_t all = 0;
  for (auto c : g.costs) all += c;
  for (const bool worker : {false, true}) {
    SCOPED_TRACE(worker ? "worker thread" : "inline");
    AuditingLoader loader(g.costs, fixed + all, fixed);
    rt::StreamingOptions o;
    o.fixed_bytes = fixed;
    o.budget_bytes = fixed + all;
    o.worker_thread = worker;
    auto pool = rt::StreamingPool::create(g.cells, loader, o);
    ASSERT_TRUE(pool.ok());
    BudgetAudit audit;
    (*pool)->set_accounting_hook(audit.hook());
    ASSERT_TRUE((*pool)->pin(7).ok());
    const glm::vec3 cam(40.0f, 2.0f, 40.0f);
    const auto prio = camera_priorities(g, cam, 60.0f);
    (*pool)->update(cam, 60.0f);
    (*pool)->wait_idle();
    for (const std::uint64_t budget : {fixed + all / 2, fixed + all / 5, fixed + all, fixed + all / 3}) {
      ASSERT_TRUE((*pool)->set_budget(budget).ok());
      EXPECT_LE((*pool)->stats().resident_bytes, budget);  // already when it returns
      (*pool)->wait_idle();
      EXPECT_EQ((*pool)->resident_cells(), model_target(prio, g.costs, {7}, budget, fixed)) << budget;
    }
    const auto before = (*pool)->resident_cells();
    auto refused = (*pool)->set_budget(fixed + g.costs[7] - 1);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, rt::Errc::kOverBudget);
    EXPECT_EQ((*pool)->stats().budget_bytes, fixed + all / 3);
    EXPECT_EQ((*pool)->resident_cells(), before);
    EXPECT_EQ(audit.violations, 0u);
    EXPECT_GT(audit.events, 10u);
  }
}

}  // namespace

// update(camera, radius) finds its cells through a grid of buckets; the cells it wants must be
// exactly those a scan of every cell with a finite distance_to_box <= radius finds, whatever the boxes
// (tiny, huge, overlapping, points, non-finite) and the queries (inside, outside, radius 0,
// negative, NaN, infinite, far cameras).
class NullLoader : public rt::CellLoader {
 public:
  rt::Result<void> load(std::uint32_t) override { return {}; }
  void unload(std::uint32_t) override {}
};

TEST(StreamingPool, CameraQueriesWantExactlyTheCellsAScanFinds) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<rt::CellFootprint> cells;
  for (int i = 0; i < 400; ++i) {  // a 20 x 20 grid of 16 m cells, probe boxes inset by 1 m
    const int row = i / 20;  // integer division: the grid row
    const glm::vec3 lo(16.0f * (i % 20) + 1.0f, 0.0f, 16.0f * static_cast<float>(row) + 1.0f);
    cells.push_back({1, lo, lo + glm::vec3(14.0f, 20.0f, 14.0f)});
  }
  for (int i = 0; i < 40; ++i) {  // odd ones: random sizes from a point to the whole level
    const float side = std::pow(10.0f, -2.0f + 5.0f * u(rng));
    const glm::vec3 lo(400.0f * u(rng) - 40.0f, 30.0f * u(rng) - 5.0f, 400.0f * u(rng) - 40.0f);
    cells.push_back({1, lo, lo + glm::vec3(side * u(rng), side * u(rng), side * u(rng))});
  }
  cells.push_back({1, glm::vec3(5.0f), glm::vec3(5.0f)});
  cells.push_back({1, glm::vec3(-inf, 0.0f, 0.0f), glm::vec3(10.0f)});
  cells.push_back({1, glm::vec3(nan), glm::vec3(nan)});
  cells.push_back({1, glm::vec3(-3e38f), glm::vec3(3e38f)});
  NullLoader loader;
  rt::StreamingOptions o;
  o.worker_thread = false;
  auto pool = rt::StreamingPool::create(cells, loader, o);
  ASSERT_TRUE(pool);
  struct Query {
    glm::vec3 camera;
    float radius;
  };
  std::vector<Query> queries = {{{160, 2, 160}, 0.0f}, {{160, 2, 160}, -1.0f}, {{160, 2, 160}, nan},
                                {{160, 2, 160}, inf},  {{-1e6f, 0, 0}, 10.0f}, {{1e30f, 1e30f, 0}, 1e31f},
                                {{nan, 0, 0}, 50.0f},  {{inf, 0, 0}, inf},     {{5, 5, 5}, 0.0f}};
  for (int i = 0; i < 300; ++i) {
    queries.push_back({{420.0f * u(rng) - 50.0f, 40.0f * u(rng) - 10.0f, 420.0f * u(rng) - 50.0f},
                       std::pow(10.0f, -1.0f + 3.5f * u(rng))});
  }
  for (const Query& q : queries) {
    (*pool)->update(q.camera, q.radius);
    std::size_t wanted = 0;
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      // The documented rule: priority = the distance when within the radius; +inf is not wanted.
      const float d = rt::distance_to_box(q.camera, cells[i].bounds_min, cells[i].bounds_max);
      const bool want = d <= q.radius && std::isfinite(d);
      wanted += want;
      ASSERT_EQ((*pool)->in_target(i), want) << "cell " << i << " camera " << q.camera.x << "," << q.camera.y << ","
                                             << q.camera.z << " radius " << q.radius;
      ASSERT_EQ((*pool)->resident(i), want) << "cell " << i;
    }
    ASSERT_EQ((*pool)->resident_cells().size(), wanted);
  }
}
