// Soak test of the streaming pool (issue 12): adversarial random moves (camera updates with the
// camera on cell boundaries, raw priorities with NaN and infinities, pins, unpins, budget changes
// up and down, polls, waits) with the worker thread on and loads that sometimes fail. At every
// accounting event the reserved total must be within the budget in force, and the loader's live
// bytes within what the pool reserved for cells. OVERCAST_SOAK_MOVES moves (20 000 in the default
// suite and under TSan, 1 000 000 with label long).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <vector>

#include <overcast/runtime/streaming.hpp>

#ifndef OVERCAST_SOAK_MOVES
#define OVERCAST_SOAK_MOVES 20000
#define OVERCAST_SOAK_SUITE StreamingSoak
#else
#define OVERCAST_SOAK_SUITE StreamingSoakLong  // a distinct CTest name for the long build
#endif

namespace rt = overcast::runtime;

namespace {

constexpr std::uint32_t kSide = 8;  // 8 x 8 cells, 10 m apart
constexpr float kPitch = 10.0f;

class SoakLoader final : public rt::CellLoader {
 public:
  SoakLoader(std::vector<std::uint64_t> bytes, std::uint64_t fixed) : bytes_(std::move(bytes)), fixed_(fixed), loaded_(bytes_.size()) {}

  rt::Result<void> load(std::uint32_t cell) override {  // worker thread
    if (loaded_[cell].exchange(1) != 0) double_load_ = true;
    live_.fetch_add(bytes_[cell]);
    // Reserved first, live second: only this thread raises live, and the engine lowers it (unload)
    // before it lowers the reservation, so a fresh live against an older reservation is a sound check.
    const std::uint64_t reserved = reserved_.load();
    if (live_.load() > reserved - fixed_) over_reserved_ = true;
    std::uint32_t roll = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      roll = static_cast<std::uint32_t>(rng_() % 200);
    }
    // A few cells fail for good (a failed cell is never retried), the rest keep streaming.
    if (roll == 0 && failures_.fetch_add(1) < 4) return rt::Error{rt::Errc::kLoadFailed, "injected"};
    return {};
  }
  void unload(std::uint32_t cell) override {  // engine thread
    if (loaded_[cell].exchange(0) == 0) unload_unloaded_ = true;
    live_.fetch_sub(bytes_[cell]);
  }
  void on_event(const rt::AccountingEvent& e) {  // engine thread
    if (e.total_after > e.budget) ++over_budget_;
    reserved_.store(e.total_after);
    if (live_.load() > e.total_after - fixed_) over_reserved_ = true;
    ++events_;
  }

  std::vector<std::uint64_t> bytes_;
  std::uint64_t fixed_;
  std::vector<std::atomic<int>> loaded_;
  std::atomic<std::uint64_t> live_{0};
  std::atomic<std::uint64_t> reserved_{0};
  std::atomic<bool> double_load_{false}, unload_unloaded_{false}, over_reserved_{false};
  std::atomic<int> failures_{0};
  std::uint64_t over_budget_ = 0, events_ = 0;
  std::mutex mu_;
  std::mt19937 rng_{99};
};

TEST(OVERCAST_SOAK_SUITE, BudgetHoldsAtEveryAccountingEventUnderAdversarialMoves) {
  std::mt19937 rng(2026);
  std::vector<rt::CellFootprint> cells;
  std::vector<std::uint64_t> bytes;
  std::uint64_t all = 0;
  for (std::uint32_t j = 0; j < kSide; ++j)
    for (std::uint32_t i = 0; i < kSide; ++i) {
      rt::CellFootprint f;
      f.bytes = 1 + rng() % 10000;
      f.bounds_min = {i * kPitch, 0.0f, j * kPitch};
      f.bounds_max = f.bounds_min + glm::vec3(kPitch * 0.8f, 4.0f, kPitch * 0.8f);
      cells.push_back(f);
      bytes.push_back(f.bytes);
      all += f.bytes;
    }
  const std::uint64_t fixed = 5000;
  SoakLoader loader(bytes, fixed);
  rt::StreamingOptions o;
  o.fixed_bytes = fixed;
  o.budget_bytes = fixed + all / 3;
  o.worker_thread = true;
  loader.reserved_ = fixed;
  auto created = rt::StreamingPool::create(cells, loader, o);
  ASSERT_TRUE(created.ok());
  rt::StreamingPool& pool = **created;
  pool.set_accounting_hook([&](const rt::AccountingEvent& e) { loader.on_event(e); });

  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> prio(cells.size());
  std::uint64_t budget_refusals = 0, pin_refusals = 0, idle_checks = 0;
  const long moves = OVERCAST_SOAK_MOVES;
  for (long k = 0; k < moves; ++k) {
    const float r = u(rng);
    if (r < 0.40f) {
      glm::vec3 cam(u(rng) * kSide * kPitch, u(rng) * 4.0f, u(rng) * kSide * kPitch);
      if (u(rng) < 0.3f) {  // exactly on a cell's face or corner
        const auto& c = cells[rng() % cells.size()];
        cam.x = u(rng) < 0.5f ? c.bounds_min.x : c.bounds_max.x;
        if (u(rng) < 0.5f) cam.z = u(rng) < 0.5f ? c.bounds_min.z : c.bounds_max.z;
      }
      const float radius = u(rng) < 0.1f ? 0.0f : u(rng) * 3.0f * kPitch;
      pool.update(cam, radius);
    } else if (r < 0.50f) {
      for (float& p : prio) {
        const float q = u(rng);
        p = q < 0.1f ? std::numeric_limits<float>::quiet_NaN()
                     : q < 0.3f ? std::numeric_limits<float>::infinity() : (q - 0.5f) * 100.0f;
      }
      ASSERT_TRUE(pool.update(prio).ok());
    } else if (r < 0.60f) {
      auto p = pool.pin(static_cast<std::uint32_t>(rng() % cells.size()));
      if (!p) {
        ASSERT_TRUE(p.error().code == rt::Errc::kOverBudget || p.error().code == rt::Errc::kLoadFailed);
        ++pin_refusals;
      }
    } else if (r < 0.70f) {
      pool.unpin(static_cast<std::uint32_t>(rng() % cells.size()));
    } else if (r < 0.80f) {
      const std::uint64_t before = pool.stats().budget_bytes;
      const std::uint64_t b = fixed + static_cast<std::uint64_t>(u(rng) * 1.2f * static_cast<float>(all));
      auto s = pool.set_budget(b);
      if (s) {
        ASSERT_EQ(pool.stats().budget_bytes, b);
        ASSERT_LE(pool.stats().resident_bytes, b);
      } else {
        ASSERT_EQ(s.error().code, rt::Errc::kOverBudget);
        ASSERT_EQ(pool.stats().budget_bytes, before);  // refused: nothing changed
        ++budget_refusals;
      }
    } else if (r < 0.95f) {
      pool.poll();
    } else {
      pool.wait_idle();
      ++idle_checks;
      for (std::uint32_t i = 0; i < cells.size(); ++i) {
        if (pool.state(i) == rt::CellState::kFailed) continue;
        ASSERT_EQ(pool.resident(i), pool.in_target(i)) << "cell " << i << " after wait_idle, move " << k;
      }
    }
    ASSERT_LE(pool.stats().resident_bytes, pool.stats().budget_bytes) << "move " << k;
    ASSERT_EQ(loader.over_budget_, 0u) << "an accounting event over the budget, move " << k;
    ASSERT_FALSE(loader.over_reserved_.load()) << "the loader held more than the pool reserved, move " << k;
    ASSERT_FALSE(loader.double_load_.load()) << "move " << k;
    ASSERT_FALSE(loader.unload_unloaded_.load()) << "move " << k;
  }
  pool.wait_idle();
  // Every kind of move happened, often.
  EXPECT_GT(loader.events_, static_cast<std::uint64_t>(moves) / 4);
  EXPECT_GT(budget_refusals + pin_refusals, 0u);
  EXPECT_GT(idle_checks, static_cast<std::uint64_t>(moves) / 50);
  EXPECT_GT(pool.stats().loads, 0u);
  EXPECT_GT(pool.stats().load_failures, 0u);
}

}  // namespace
