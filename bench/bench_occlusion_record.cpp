// Occlusion record benchmarks: encode/decode of the 8-byte record, the spherical Fibonacci
// index and direction, and the runtime visibility query against float storage.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <glm/glm.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>

#include "occlusion_scenes.hpp"

namespace oc = overcast::codec;

namespace {

using scenes::make_probes;
using scenes::thread_seconds;

std::vector<oc::OcclusionFit> make_fits(int count) {
  std::vector<oc::OcclusionFit> fits;
  for (const auto& p : make_probes(count, 3)) fits.push_back(oc::fit_occlusion(p.dirs, p.dist, p.max_distance));
  return fits;
}

void BM_EncodeOcclusion(benchmark::State& state) {
  const auto fits = make_fits(256);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(oc::encode_occlusion(fits[i++ % fits.size()], 30.0f));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeOcclusion);

void BM_DecodeOcclusion(benchmark::State& state) {
  std::vector<oc::OcclusionRecord> recs;
  for (const auto& f : make_fits(256)) recs.push_back(oc::encode_occlusion(f, 30.0f));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(oc::decode_occlusion(recs[i++ % recs.size()], 30.0f));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeOcclusion);

void BM_SfIndex(benchmark::State& state) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  std::mt19937_64 rng(4);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> dirs(1024);
  for (auto& d : dirs) d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(oc::sf_index(dirs[i++ & 1023], n));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SfIndex)->Arg(4096)->Arg(1 << 17)->Arg((1 << 24) - 1);

void BM_SfDirection(benchmark::State& state) {
  std::uint32_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(oc::sf_direction((i++ * 2654435761u) >> 15, 1u << 17));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SfDirection);

// The runtime query, per (probe, direction, distance): the 8-byte record decoded on the fly,
// against the same model read from float storage (OcclusionFit: 6 float depths = 24 bytes, plus
// the float frame). Both loops run in the same iteration; ratio = record time / float time.
void BM_VisibilityRecordVsFloat(benchmark::State& state) {
  const auto fits = make_fits(1024);
  std::vector<oc::OcclusionRecord> recs;
  std::vector<oc::OcclusionFit> floats;
  for (const auto& f : fits) {
    recs.push_back(oc::encode_occlusion(f, 30.0f));
    floats.push_back(oc::decode_occlusion(recs.back(), 30.0f));  // same model values
  }
  std::mt19937_64 rng(5);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(0.0f, 20.0f);
  struct Query {
    std::uint32_t probe;
    glm::vec3 dir;
    float dist;
  };
  std::vector<Query> qs(4096);
  for (auto& q : qs)
    q = {std::uint32_t(rng() % recs.size()), glm::normalize(glm::vec3(g(rng), g(rng), g(rng))), u(rng)};
  double t_rec = 0.0, t_float = 0.0;
  for (auto _ : state) {
    float acc = 0.0f;
    auto t0 = thread_seconds();
    for (const Query& q : qs) {
      const oc::OcclusionFit f = oc::decode_occlusion(recs[q.probe], 30.0f);
      acc += oc::occlusion_visibility(oc::occlusion_depth(f, q.dir), q.dist);
    }
    auto t1 = thread_seconds();
    for (const Query& q : qs) acc += oc::occlusion_visibility(oc::occlusion_depth(floats[q.probe], q.dir), q.dist);
    auto t2 = thread_seconds();
    benchmark::DoNotOptimize(acc);
    t_rec += 1e9 * (t1 - t0);
    t_float += 1e9 * (t2 - t1);
  }
  const double n = double(state.iterations()) * qs.size();
  state.counters["ns_record"] = t_rec / n;
  state.counters["ns_float"] = t_float / n;
  state.counters["ratio"] = t_rec / t_float;
  state.SetItemsProcessed(static_cast<std::int64_t>(2 * n));
}
BENCHMARK(BM_VisibilityRecordVsFloat)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
