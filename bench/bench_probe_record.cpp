// The 24-byte SH3 probe record against the shipping layouts it replaces (Unreal 28 bytes, Unity
// APV L2 32 bytes, bench/probe_baselines.hpp): encode/decode throughput (records/s, ratio to the
// Unreal layout timed in the same process) and irradiance error on the 1250-probe test set
// (spec/records/probe_sh.md metric), reported as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include <overcast/codec/probe_record.hpp>
#include "bench_common.hpp"
#include "probe_baselines.hpp"

namespace oc = overcast::codec;
namespace ob = overcast::bench;

namespace {

const std::vector<ob::ProbeEnvironment>& envs() {
  static const std::vector<ob::ProbeEnvironment> e = ob::probe_test_environments(250);
  return e;
}

struct Layout24 {
  static constexpr int kBytes = 24;
  static oc::ProbeShRecord encode(const oc::Sh3Rgb& f) { return oc::encode_probe_sh(f); }
  static oc::Sh3Rgb decode(const oc::ProbeShRecord& r) { return oc::decode_probe_sh(r); }
};
struct Layout28 {
  static constexpr int kBytes = 28;
  static ob::UnrealProbe encode(const oc::Sh3Rgb& f) { return ob::encode_unreal(f); }
  static oc::Sh3Rgb decode(const ob::UnrealProbe& r) { return ob::decode_unreal(r); }
};
struct Layout32 {
  static constexpr int kBytes = 32;
  static ob::UnityApvProbe encode(const oc::Sh3Rgb& f) { return ob::encode_unity_apv(f); }
  static oc::Sh3Rgb decode(const ob::UnityApvProbe& r) { return ob::decode_unity_apv(r); }
};

using ob::best_of;

template <class L>
void error_counters(benchmark::State& state) {
  double mean = 0.0, worst = 0.0;
  for (const auto& e : envs()) {
    const oc::ProbeShError err = oc::probe_sh_irradiance_error(e.radiance, L::decode(L::encode(e.radiance)));
    mean += err.mean;
    worst = std::max(worst, double(err.max));
  }
  mean /= envs().size();
  state.counters["bytes"] = L::kBytes;
  state.counters["mean_err_pct"] = 100.0 * mean;
  state.counters["max_err_pct"] = 100.0 * worst;
  // Error per byte: the mean error times the storage, lower is better.
  state.counters["mean_err_pct_x_bytes"] = 100.0 * mean * L::kBytes;
}

template <class L>
void BM_Encode(benchmark::State& state) {
  const auto& e = envs();
  auto run = [&](auto layout) {
    for (const auto& p : e) benchmark::DoNotOptimize(decltype(layout)::encode(p.radiance));
  };
  for (auto _ : state) run(L{});
  const auto [t, b] = best_of([&] { run(L{}); }, [&] { run(Layout28{}); }, 10);
  state.counters["records_per_s"] = e.size() / t;
  state.counters["time_vs_unreal28"] = t / b;
  state.SetItemsProcessed(state.iterations() * e.size());
  error_counters<L>(state);
}

template <class L>
void BM_Decode(benchmark::State& state) {
  const auto& e = envs();
  std::vector<decltype(L::encode(oc::Sh3Rgb{}))> recs;
  std::vector<ob::UnrealProbe> base;
  for (const auto& p : e) {
    recs.push_back(L::encode(p.radiance));
    base.push_back(ob::encode_unreal(p.radiance));
  }
  auto run = [&] {
    for (const auto& r : recs) benchmark::DoNotOptimize(L::decode(r));
  };
  auto run_base = [&] {
    for (const auto& r : base) benchmark::DoNotOptimize(ob::decode_unreal(r));
  };
  for (auto _ : state) run();
  const auto [t, b] = best_of(run, run_base, 20);
  state.counters["records_per_s"] = e.size() / t;
  state.counters["time_vs_unreal28"] = t / b;
  state.SetItemsProcessed(state.iterations() * e.size());
  error_counters<L>(state);
}

BENCHMARK(BM_Encode<Layout24>)->Name("Encode/overcast24");
BENCHMARK(BM_Encode<Layout28>)->Name("Encode/unreal28");
BENCHMARK(BM_Encode<Layout32>)->Name("Encode/unity_apv32");
BENCHMARK(BM_Decode<Layout24>)->Name("Decode/overcast24");
BENCHMARK(BM_Decode<Layout28>)->Name("Decode/unreal28");
BENCHMARK(BM_Decode<Layout32>)->Name("Decode/unity_apv32");

}  // namespace

BENCHMARK_MAIN();
