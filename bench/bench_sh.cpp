// SH3 evaluation, masking, extraction and deringing costs. Every benchmark also times a
// baseline in the same process and reports ratio = target / baseline (bench/README.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>

#include "bench_common.hpp"

namespace oc = overcast::codec;

namespace {

constexpr int kBatch = 1024;

struct Inputs {
  std::vector<oc::Sh3Rgb> probes;
  std::vector<glm::vec3> normals;
  Inputs() {
    std::mt19937 rng(5);
    std::normal_distribution<float> g;
    for (int k = 0; k < kBatch; ++k) {
      oc::Sh3Rgb f;
      for (auto& c : f.c) c = glm::vec3(g(rng), g(rng), g(rng)) * 0.3f;
      f.c[0] += glm::vec3(3.0f);
      probes.push_back(f);
      glm::vec3 n(g(rng), g(rng), g(rng));
      normals.push_back(n / std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z));
    }
  }
};
const Inputs& inputs() {
  static const Inputs in;
  return in;
}

// Runs `target` under the benchmark loop, then times target and baseline back to back.
template <class T, class B>
void run_with_baseline(benchmark::State& state, T&& target, B&& baseline, int reps = 200) {
  for (auto _ : state) target();
  const auto [t, b] = overcast::bench::best_of(target, baseline, reps);
  state.counters["ns_per_call"] = t * 1e9 / kBatch;
  state.counters["baseline_ns"] = b * 1e9 / kBatch;
  state.counters["ratio"] = t / b;
  state.SetItemsProcessed(state.iterations() * kBatch);
}

// Irradiance (cosine convolution folded in) vs plain radiance evaluation of the same SH.
void BM_Sh3Irradiance(benchmark::State& state) {
  const Inputs& in = inputs();
  auto target = [&] {
    for (int k = 0; k < kBatch; ++k) benchmark::DoNotOptimize(oc::sh3_irradiance(in.probes[k], in.normals[k]));
  };
  auto baseline = [&] {
    for (int k = 0; k < kBatch; ++k) benchmark::DoNotOptimize(oc::sh3_evaluate(in.probes[k], in.normals[k]));
  };
  run_with_baseline(state, target, baseline, 400);
}
BENCHMARK(BM_Sh3Irradiance);

// The talk's per-pixel path: mask to the normal (triple product), extract; baseline: extraction
// from the unmasked probe.
void BM_MaskedDominantExtraction(benchmark::State& state) {
  const Inputs& in = inputs();
  auto target = [&] {
    for (int k = 0; k < kBatch; ++k)
      benchmark::DoNotOptimize(oc::sh3_extract_dominant(oc::sh3_mask_hemisphere(in.probes[k], in.normals[k])));
  };
  auto baseline = [&] {
    for (int k = 0; k < kBatch; ++k) benchmark::DoNotOptimize(oc::sh3_extract_dominant(in.probes[k]));
  };
  run_with_baseline(state, target, baseline, 40);
}
BENCHMARK(BM_MaskedDominantExtraction);

// Full runtime shading term: pre-mask direction, mask, extract, deringing curve, remainder
// irradiance; baseline: the masked extraction alone.
void BM_MaskedExtractionWithRuntimeDering(benchmark::State& state) {
  const Inputs& in = inputs();
  auto target = [&] {
    for (int k = 0; k < kBatch; ++k) {
      const glm::vec3 d0 = oc::sh3_dominant_direction(in.probes[k]);
      const glm::vec3& n = in.normals[k];
      const oc::Sh3Rgb m = oc::sh3_mask_hemisphere(in.probes[k], n);
      oc::DominantLight l = oc::sh3_extract_dominant(m);
      l.color *= oc::runtime_dering_extraction(n.x * d0.x + n.y * d0.y + n.z * d0.z);
      benchmark::DoNotOptimize(oc::sh3_irradiance(oc::sh3_remove_light(m, l), n));
    }
  };
  auto baseline = [&] {
    for (int k = 0; k < kBatch; ++k)
      benchmark::DoNotOptimize(oc::sh3_extract_dominant(oc::sh3_mask_hemisphere(in.probes[k], in.normals[k])));
  };
  run_with_baseline(state, target, baseline, 40);
}
BENCHMARK(BM_MaskedExtractionWithRuntimeDering);

// Bake-time deringing of ringing probes (a delta light + small ambient); baseline: one exact
// minimum per channel (the search's unit of work).
void BM_Sh3DeringPerProbe(benchmark::State& state) {
  std::vector<oc::Sh3Rgb> ringing;
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  for (int k = 0; k < kBatch; ++k) {
    glm::vec3 d(g(rng), g(rng), g(rng));
    d /= std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    oc::Sh3Rgb f = oc::sh3_directional_light({d, {1.0f, 0.8f, 0.6f}});
    f.c[0] += glm::vec3(0.05f);
    ringing.push_back(f);
  }
  auto target = [&] {
    for (int k = 0; k < kBatch; ++k) benchmark::DoNotOptimize(oc::sh3_dering(ringing[k]));
  };
  auto baseline = [&] {
    for (int k = 0; k < kBatch; ++k)
      for (int ch = 0; ch < 3; ++ch) {
        oc::Sh3 s;
        for (int i = 0; i < 9; ++i) s.c[i] = ringing[k].c[i][ch];
        benchmark::DoNotOptimize(oc::sh3_minimum(s));
      }
  };
  run_with_baseline(state, target, baseline, 1);
}
BENCHMARK(BM_Sh3DeringPerProbe)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
