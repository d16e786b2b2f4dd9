// A fork-join loop over independent work items on std::threads. Items write their results by
// index, so the output does not depend on the thread count or on scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace overcast::baker::detail {

/// Runs body(i) for i in [0, n) on `threads` threads; body returns the rays it cast. `tick`
/// is called on the calling thread about 50 times a second with (items done, rays so far), and
/// once at the end; the call returns as soon as the last worker is done (no polling delay).
/// Returns false when a body threw (the message goes to `error`). When `stop` is given and becomes
/// true, no further chunk starts (the items running finish); the caller tells a stop by its flag.
template <class Body, class Tick>
bool parallel_for(std::size_t n, unsigned threads, Body&& body, Tick&& tick, std::uint64_t& rays_out,
                  std::string& error, const std::atomic<bool>* stop = nullptr) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<std::uint64_t> rays{0};
  std::atomic<bool> failed{false};
  std::string first_error;
  std::atomic_flag error_taken = ATOMIC_FLAG_INIT;
  // Small chunks keep the load balanced; the atomic counter is cheap next to tracing a probe.
  const std::size_t chunk = std::max<std::size_t>(1, std::min<std::size_t>(64, n / (std::size_t{threads} * 16 + 1)));
  std::mutex exit_mutex;
  std::condition_variable exited;
  std::size_t finished = 0;  // workers that returned (guarded by exit_mutex)
  auto worker = [&] {
    struct Exit {
      std::mutex& m;
      std::condition_variable& cv;
      std::size_t& finished;
      ~Exit() {
        {
          std::lock_guard<std::mutex> lock(m);
          ++finished;
        }
        cv.notify_one();
      }
    } on_exit{exit_mutex, exited, finished};
    try {
      for (;;) {
        const std::size_t begin = next.fetch_add(chunk);
        if (begin >= n || failed.load(std::memory_order_relaxed)) break;
        if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
        const std::size_t end = std::min(n, begin + chunk);
        std::uint64_t local = 0;
        for (std::size_t i = begin; i < end; ++i) local += body(i);
        rays.fetch_add(local, std::memory_order_relaxed);
        done.fetch_add(end - begin, std::memory_order_relaxed);
      }
    } catch (const std::exception& e) {
      if (!error_taken.test_and_set()) first_error = e.what();
      failed.store(true);
    } catch (...) {
      if (!error_taken.test_and_set()) first_error = "unknown exception";
      failed.store(true);
    }
  };
  const unsigned count = std::max(1u, threads);
  std::vector<std::thread> pool;
  pool.reserve(count);
  try {
    for (unsigned t = 0; t < count; ++t) pool.emplace_back(worker);
  } catch (const std::exception& e) {
    failed.store(true);
    first_error = std::string("cannot start threads: ") + e.what();
  }
  {
    std::unique_lock<std::mutex> lock(exit_mutex);
    while (finished < pool.size()) {
      lock.unlock();
      tick(done.load(), rays.load());
      lock.lock();
      exited.wait_for(lock, std::chrono::milliseconds(20), [&] { return finished == pool.size(); });
    }
  }
  for (auto& th : pool) {
    if (th.joinable()) th.join();
  }
  tick(done.load(), rays.load());
  rays_out = rays.load();
  if (failed.load()) {
    error = first_error;
    return false;
  }
  return true;
}

}  // namespace overcast::baker::detail
