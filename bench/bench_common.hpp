// What the benchmark executables share: the thread CPU clock they time with, best-of-rounds timing
// of a target against its baseline, and a main() with a `--study` mode (bench/README.md).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <utility>

namespace overcast::bench {

// Thread CPU time: the build machine is shared and loaded, so wall-clock ratios would mostly
// measure preemption (the neighbours' work).
inline double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// Thread CPU seconds per call of `f`, over `reps` calls.
template <class F>
double seconds_per_call(F&& f, int reps) {
  const double t0 = thread_seconds();
  for (int r = 0; r < reps; ++r) f();
  return (thread_seconds() - t0) / reps;
}

/// Seconds per call of `target` and of `baseline` ({target, baseline}): five interleaved rounds of
/// `reps` calls each, best of each, since the shared machine's noise only ever adds time.
template <class T, class B>
std::pair<double, double> best_of(T&& target, B&& baseline, int reps) {
  double t = 1e300, b = 1e300;
  for (int round = 0; round < 5; ++round) {
    t = std::min(t, seconds_per_call(target, reps));
    b = std::min(b, seconds_per_call(baseline, reps));
  }
  return {t, b};
}

/// A non-negative integer command-line value (`--paths 512`); 0 for anything else (callers clamp).
inline std::uint32_t arg_u32(const char* text) {
  char* end = nullptr;
  const unsigned long v = std::strtoul(text, &end, 10);
  return end != text && *end == '\0' && v <= 0xffffffffUL ? static_cast<std::uint32_t>(v) : 0u;
}

/// main() of a benchmark executable that also has a study mode: `--study` anywhere on the
/// command line runs `study` (tables printed, not timed) instead of the benchmarks.
inline int main_with_study(int argc, char** argv, int (*study)()) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--study") == 0) return study();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace overcast::bench
