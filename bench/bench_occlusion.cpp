// Occlusion fit benchmarks and the layout study behind spec/records/occlusion.md.
//   bench_occlusion                 throughput: fit per probe (256 rays), NNLS, and the fit
//                                   against its previous implementation (occlusion_legacy.hpp)
//   bench_occlusion --study         error tables on synthetic probes (rooms, near a wall,
//                                   corridors, open sky over ground) for candidate layouts
// Record encode/decode, SF index and the runtime visibility query: bench_occlusion_record.cpp.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <vector>

// Eigen is not on the bench targets' include path (bench/CMakeLists.txt); Debian installs it here.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <glm/glm.hpp>

#include <overcast/codec/nnls.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>

#include "occlusion_legacy.hpp"
#include "occlusion_scenes.hpp"

namespace oc = overcast::codec;

namespace {

using scenes::Kind;
using scenes::kKinds;
using scenes::make_probes;
using scenes::thread_seconds;

// `fit` over 64 synthetic probes in turn (items: fits).
template <class Fit>
void fit_each_probe(benchmark::State& state, Fit&& fit) {
  const auto probes = make_probes(64, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = probes[i++ % probes.size()];
    benchmark::DoNotOptimize(fit(p));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FitOcclusion(benchmark::State& state) {
  fit_each_probe(state, [](const scenes::Probe& p) {
    return oc::fit_occlusion(p.dirs, p.dist, p.max_distance);
  });
}
BENCHMARK(BM_FitOcclusion)->Unit(benchmark::kMicrosecond);

void BM_FitOcclusionRefined(benchmark::State& state) {
  fit_each_probe(state, [](const scenes::Probe& p) {
    return oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance);
  });
}
BENCHMARK(BM_FitOcclusionRefined)->Unit(benchmark::kMicrosecond);

// The box reading's fit (codec::fit_occlusion_box, record version 2: spec/records/occlusion.md) against
// fit_occlusion over the same probes in the same iteration: x_plain = box time / plain time.
void BM_FitOcclusionBoxVsPlain(benchmark::State& state) {
  const auto probes = make_probes(64, 1);
  double plain = 0.0, box = 0.0;
  std::size_t i = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    const auto& p = probes[i++ % probes.size()];
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(oc::fit_occlusion(p.dirs, p.dist, p.max_distance));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(oc::fit_occlusion_box(p.dirs, p.dist, p.max_distance));
    const auto t2 = std::chrono::steady_clock::now();
    plain += std::chrono::duration<double>(t1 - t0).count();
    box += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["x_plain"] = plain > 0.0 ? box / plain : 0.0;
  state.counters["box_us"] = 1e6 * box / static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
  // The box reading's mean relative error against the raw distances over the probes (what a
  // faster fit must not worsen).
  double e = 0.0;
  for (const auto& p : probes) {
    const oc::OcclusionFit f = oc::fit_occlusion_box(p.dirs, p.dist, p.max_distance);
    double s = 0.0;
    for (std::size_t k = 0; k < p.dirs.size(); ++k)
      s += std::abs(oc::occlusion_depth(f, p.dirs[k], oc::OcclusionModel::kBox) - p.dist[k]) / p.dist[k];
    e += s / static_cast<double>(p.dirs.size());
  }
  state.counters["box_rel"] = e / static_cast<double>(probes.size());
}
BENCHMARK(BM_FitOcclusionBoxVsPlain)->Unit(benchmark::kMicrosecond);

// The fit against the pre-optimisation implementation (legacy:: above), both over the same
// probes in the same iteration; ratio = legacy time / new time (the speedup). Arg: rays per
// probe. mean_rel_* is each fit's mean relative error against the raw distances (quality must
// not move).
template <bool kRefined>
void BM_FitVsLegacy(benchmark::State& state) {
  const int rays = static_cast<int>(state.range(0));
  std::mt19937_64 rng(11);
  std::vector<scenes::Probe> probes;
  for (int i = 0; i < 32; ++i) probes.push_back(scenes::make_probe(kKinds[i % 4], rng, rays));
  const auto rel = [](const scenes::Probe& p, const oc::OcclusionFit& f) {
    double e = 0.0;
    for (std::size_t i = 0; i < p.dirs.size(); ++i) e += std::abs(oc::occlusion_depth(f, p.dirs[i]) - p.dist[i]) / p.dist[i];
    return e / double(p.dirs.size());
  };
  double t_new = 0.0, t_old = 0.0, e_new = 0.0, e_old = 0.0;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    for (const auto& p : probes)
      benchmark::DoNotOptimize(kRefined ? oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                                        : oc::fit_occlusion(p.dirs, p.dist, p.max_distance));
    const double t1 = thread_seconds();
    for (const auto& p : probes)
      benchmark::DoNotOptimize(kRefined ? legacy::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                                        : legacy::fit_occlusion(p.dirs, p.dist, p.max_distance));
    const double t2 = thread_seconds();
    t_new += t1 - t0;
    t_old += t2 - t1;
  }
  for (const auto& p : probes) {
    e_new += rel(p, kRefined ? oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                             : oc::fit_occlusion(p.dirs, p.dist, p.max_distance));
    e_old += rel(p, kRefined ? legacy::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                             : legacy::fit_occlusion(p.dirs, p.dist, p.max_distance));
  }
  const double n = double(state.iterations()) * double(probes.size());
  state.counters["us_new"] = 1e6 * t_new / n;
  state.counters["us_legacy"] = 1e6 * t_old / n;
  state.counters["ratio"] = t_old / t_new;
  state.counters["mean_rel_new"] = e_new / double(probes.size());
  state.counters["mean_rel_legacy"] = e_old / double(probes.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(n));
}
BENCHMARK(BM_FitVsLegacy<false>)->Name("BM_FitOcclusionVsLegacy")->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitVsLegacy<true>)->Name("BM_FitOcclusionRefinedVsLegacy")->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);

// One 256 x 6 NNLS of the fit (face weights of a fixed frame), through the A, b entry point.
void BM_Nnls256x6(benchmark::State& state) {
  const auto probes = make_probes(16, 2);
  std::vector<std::vector<double>> as, bs;
  for (const auto& p : probes) {
    std::vector<double> a, b;
    for (std::size_t r = 0; r < p.dirs.size(); ++r) {
      const glm::vec3 d = p.dirs[r];
      const float c[3] = {d.x, d.y, d.z};
      for (int k = 0; k < 3; ++k) {
        a.push_back(c[k] >= 0 ? double(c[k]) * c[k] : 0.0);
        a.push_back(c[k] < 0 ? double(c[k]) * c[k] : 0.0);
      }
      b.push_back(p.dist[r]);
    }
    as.push_back(std::move(a));
    bs.push_back(std::move(b));
  }
  double x[6];
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % as.size();
    benchmark::DoNotOptimize(oc::nnls_solve(as[k], bs[k].size(), 6, bs[k], x));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Nnls256x6)->Unit(benchmark::kMicrosecond);

// Visibility parameters: the weight a sample gets when it lies on the first surface along a
// random direction (should be 1), in front of it at 0.3-0.9 of the hit distance (should be 1),
// and behind it at 1.5-2.5 times the hit distance (a leak: should be 0), through the v1 record.
void run_visibility_study() {
  const auto vis = [](float depth, float dist, float bias, float width) {
    const float e0 = depth * (1.0f + bias), e1 = e0 + depth * width;
    if (!(e1 > e0)) return dist <= e0 ? 1.0f : 0.0f;
    const float t = std::clamp((dist - e0) / (e1 - e0), 0.0f, 1.0f);
    return 1.0f - t * t * (3.0f - 2.0f * t);
  };
  std::printf("\nvisibility weight, 200 probes (all kinds), 256 random directions each, v1 record\n");
  std::printf("fit      bias width | on surface  in front | behind (leak)\n");
  for (const bool refined : {false, true}) {
    for (const float b : {0.0f, 0.1f, 0.2f, 0.3f}) {
      for (const float w : {0.1f, 0.2f, 0.4f}) {
        double on = 0.0, front = 0.0, behind = 0.0;
        long ns = 0, nb = 0;
        std::mt19937_64 rng(77);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        for (int pi = 0; pi < 200; ++pi) {
          const scenes::Probe p = scenes::make_probe(kKinds[pi % 4], rng);
          const oc::OcclusionFit fit = refined ? oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                                               : oc::fit_occlusion(p.dirs, p.dist, p.max_distance);
          const oc::OcclusionFit f = oc::decode_occlusion(oc::encode_occlusion(fit, p.max_distance), p.max_distance);
          for (int k = 0; k < 256; ++k) {
            const glm::vec3 d = glm::normalize(glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f));
            const float t = p.trace(d), dep = oc::occlusion_depth(f, d);
            on += vis(dep, t, b, w);
            front += vis(dep, t * (0.3f + 0.6f * u(rng)), b, w);
            ++ns;
            if (t < 0.99f * p.max_distance) behind += vis(dep, t * (1.5f + u(rng)), b, w), ++nb;
          }
        }
        std::printf("%-8s %.1f  %.1f   |   %.3f      %.3f   |   %.3f\n", refined ? "refined" : "plain", double(b),
                    double(w), on / ns, front / ns, behind / nb);
      }
    }
  }
}

// Layout study: for each scene kind, the unquantized fit against the raw ray distances, and
// each candidate layout's decoded reconstruction against the unquantized fit.
int run_study() {
  using oc::detail::DepthQuantization;
  struct Candidate {
    oc::detail::OcclusionLayout layout;
    const char* name;
  };
  std::vector<Candidate> cands;
  const int splits[][3] = {{16, 6, 7}, {14, 8, 7}, {18, 4, 7}, {12, 4, 8}, {10, 6, 8}};
  for (const auto& sp : splits) {
    const auto add = [&](DepthQuantization q, float stops, const char* name) {
      oc::detail::OcclusionLayout l;
      l.sf_bits = sp[0], l.rot_bits = sp[1], l.depth_bits = sp[2], l.quantization = q, l.log_stops = stops;
      cands.push_back({l, name});
    };
    add(DepthQuantization::kLinear, 10.0f, "linear");  // stops unused
    add(DepthQuantization::kSqrt, 10.0f, "sqrt");
    for (float st : {8.0f, 10.0f, 12.0f}) add(DepthQuantization::kLog, st, "log");
  }
  const int probes = 400;
  std::printf("%d probes per kind, 256 rays, max_distance 30 m; relative errors |a-b|/b over ray directions\n", probes);
  for (const bool refined : {false, true}) {
    for (Kind k : kKinds) {
      std::mt19937_64 rng(1234);
      double fit_rel = 0.0, fit_abs = 0.0;
      long cnt = 0;
      std::vector<std::vector<double>> err(cands.size());
      std::vector<double> raw(cands.size(), 0.0);
      for (int pi = 0; pi < probes; ++pi) {
        const scenes::Probe p = scenes::make_probe(k, rng);
        const oc::OcclusionFit fit = refined ? oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance)
                                             : oc::fit_occlusion(p.dirs, p.dist, p.max_distance);
        std::vector<float> f(p.dirs.size());
        for (std::size_t i = 0; i < p.dirs.size(); ++i) {
          f[i] = oc::occlusion_depth(fit, p.dirs[i]);
          fit_rel += std::abs(f[i] - p.dist[i]) / p.dist[i];
          fit_abs += std::abs(f[i] - p.dist[i]);
          ++cnt;
        }
        if (refined) continue;
        for (std::size_t c = 0; c < cands.size(); ++c) {
          const oc::OcclusionFit q = oc::detail::decode_occlusion(
              oc::detail::encode_occlusion(fit, p.max_distance, cands[c].layout), p.max_distance, cands[c].layout);
          for (std::size_t i = 0; i < p.dirs.size(); ++i) {
            const float g = oc::occlusion_depth(q, p.dirs[i]);
            err[c].push_back(std::abs(g - f[i]) / std::max(f[i], 1e-3f));
            raw[c] += std::abs(g - p.dist[i]) / p.dist[i];
          }
        }
      }
      std::printf("\n%s fit, %s: fit vs raw mean rel %.4f, mean abs %.3f m\n", refined ? "refined" : "plain",
                  scenes::kind_name(k), fit_rel / cnt, fit_abs / cnt);
      if (refined) continue;
      std::printf("  layout sf/rot/depth quant      | vs fit: mean    p99     max  | vs raw: mean\n");
      for (std::size_t c = 0; c < cands.size(); ++c) {
        auto& v = err[c];
        std::sort(v.begin(), v.end());
        double mean = 0.0;
        for (double e : v) mean += e;
        const auto& l = cands[c].layout;
        std::printf("  %2d/%d/%d %-6s %4.0f           |   %.4f  %.4f  %.4f |   %.4f\n", l.sf_bits, l.rot_bits,
                    l.depth_bits, cands[c].name, l.quantization == DepthQuantization::kLog ? double(l.log_stops) : 0.0, mean / v.size(), v[v.size() * 99 / 100],
                    v.back(), raw[c] / cnt);
      }
    }
  }
  run_visibility_study();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return overcast::bench::main_with_study(argc, argv, run_study); }
