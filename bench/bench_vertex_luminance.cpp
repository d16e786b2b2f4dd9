// Vertex luminance record: the chosen 2 x 16-bit log code against 2 x binary16 (the obvious
// alternative, glm's software half conversion) in the same process: encode/decode throughput
// (records/s, ratio log16 / half) and relative error over 1e-4..6e4 (counters).
//   bench_vertex_luminance --study   prints the error table of spec/records/vertex_luminance.md
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <glm/gtc/packing.hpp>

#include <overcast/codec/vertex_luminance.hpp>

#include "bench_common.hpp"

namespace oc = overcast::codec;

namespace {

using overcast::bench::thread_seconds;

struct Half2 {
  static std::uint32_t encode(const oc::VertexLuminance& v) {
    const auto h = [](float x) {
      x = x > 0.0f ? std::min(x, 65504.0f) : 0.0f;  // same clamping rules as the record
      return static_cast<std::uint32_t>(glm::packHalf1x16(x));
    };
    return h(v.base) | (h(v.directional) << 16);
  }
  static oc::VertexLuminance decode(std::uint32_t b) {
    return {glm::unpackHalf1x16(static_cast<std::uint16_t>(b & 0xFFFFu)),
            glm::unpackHalf1x16(static_cast<std::uint16_t>(b >> 16))};
  }
};

std::vector<oc::VertexLuminance> inputs(std::size_t n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> e(std::log(1e-4), std::log(6e4));
  std::vector<oc::VertexLuminance> v(n);
  for (auto& x : v) x = {float(std::exp(e(rng))), float(std::exp(e(rng)))};
  return v;
}

// Encode and decode of both layouts timed in the same iteration; ratio = log16 time / half time.
// Runs `log16` then `half` (each over all `records`, writing `out`) in every iteration, each
// timed; counters: records/s of each and ratio = log16 time / half time.
template <class Out, class Log16, class Half>
void log16_vs_half(benchmark::State& state, std::size_t records, Out& out, Log16&& log16,
                   Half&& half) {
  double t_log = 0.0, t_half = 0.0;
  for (auto _ : state) {
    auto t0 = thread_seconds();
    for (std::size_t i = 0; i < records; ++i) out[i] = log16(i);
    benchmark::DoNotOptimize(out.data());
    auto t1 = thread_seconds();
    for (std::size_t i = 0; i < records; ++i) out[i] = half(i);
    benchmark::DoNotOptimize(out.data());
    auto t2 = thread_seconds();
    t_log += (t1 - t0);
    t_half += (t2 - t1);
  }
  const double n = double(state.iterations()) * records;
  state.counters["log16_rec_per_s"] = n / t_log;
  state.counters["half_rec_per_s"] = n / t_half;
  state.counters["ratio"] = t_log / t_half;
}

void BM_EncodeLog16VsHalf(benchmark::State& state) {
  const auto in = inputs(4096);
  std::vector<std::uint32_t> out(in.size());
  log16_vs_half(
      state, in.size(), out, [&](std::size_t i) { return oc::encode_vertex_luminance(in[i]).bits; },
      [&](std::size_t i) { return Half2::encode(in[i]); });
}
BENCHMARK(BM_EncodeLog16VsHalf)->Unit(benchmark::kMicrosecond);

void BM_DecodeLog16VsHalf(benchmark::State& state) {
  std::mt19937_64 rng(2);
  std::vector<std::uint32_t> bits(4096);
  for (auto& b : bits) b = std::uint32_t(rng()) & 0x7BFF7BFFu;  // finite halves for the baseline
  std::vector<oc::VertexLuminance> out(bits.size());
  log16_vs_half(
      state, bits.size(), out,
      [&](std::size_t i) { return oc::decode_vertex_luminance({bits[i]}); },
      [&](std::size_t i) { return Half2::decode(bits[i]); });
}
BENCHMARK(BM_DecodeLog16VsHalf)->Unit(benchmark::kMicrosecond);

void BM_CombineHybrid(benchmark::State& state) {
  const auto in = inputs(1024);
  std::size_t i = 0;
  float acc = 0.0f;
  for (auto _ : state) {
    const glm::vec3 e = oc::combine_hybrid(in[i & 1023], 0.5f, glm::vec3(0.8f, 0.9f, 1.1f));
    acc += e.x;
    ++i;
  }
  benchmark::DoNotOptimize(acc);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CombineHybrid);

// Error per decade for both layouts (log-uniform samples), the numbers in the spec.
int run_study() {
  std::printf("relative error |decode(encode(x)) - x| / x, 200000 log-uniform samples per decade\n");
  std::printf("decade          | log16 mean   max      | half mean    max\n");
  std::mt19937_64 rng(3);
  double worst_log = 0.0, worst_half = 0.0;
  for (int d = -5; d < 5; ++d) {
    std::uniform_real_distribution<double> e(d * std::log(10.0), (d + 1) * std::log(10.0));
    double ml = 0.0, mh = 0.0, xl = 0.0, xh = 0.0;
    int n = 0;
    for (int i = 0; i < 200000; ++i) {
      const float x = float(std::exp(e(rng)));
      if (x > 6e4f) continue;
      const float yl = oc::decode_luminance_log16(oc::encode_luminance_log16(x));
      const float yh = Half2::decode(Half2::encode({x, 0.0f})).base;
      const double el = std::abs(double(yl) - x) / x, eh = std::abs(double(yh) - x) / x;
      ml += el, mh += eh, xl = std::max(xl, el), xh = std::max(xh, eh);
      if (x >= 1e-4f) worst_log = std::max(worst_log, el), worst_half = std::max(worst_half, eh);
      ++n;
    }
    std::printf("1e%+d..1e%+d   | %.3e  %.3e | %.3e  %.3e\n", d, d + 1, ml / n, xl, mh / n, xh);
  }
  std::printf("worst over 1e-4..6e4: log16 %.3e, half %.3e (requirement 2e-3)\n", worst_log, worst_half);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return overcast::bench::main_with_study(argc, argv, run_study); }
