// Occlusion record benchmarks and the layout study behind spec/records/occlusion.md.
//   bench_occlusion                 throughput: fit per probe (256 rays), NNLS, encode/decode,
//                                   SF inverse, decode + visibility vs the float reference,
//                                   and the fit against its previous implementation (legacy::)
//   bench_occlusion --study         error tables on synthetic probes (rooms, near a wall,
//                                   corridors, open sky over ground) for candidate layouts
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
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

namespace oc = overcast::codec;

// The fit as it was before the single-pass normal equations (commit dd4739e): the baseline of
// BM_FitOcclusionVsLegacy and of the quality test's reference numbers. Same algorithm, per
// candidate frame it re-cleans every ray and accumulates the dense 6x6 outer product.
namespace legacy {
namespace oc = overcast::codec;
using oc::NnlsResult;
using oc::nnls_solve_normal;
using oc::OcclusionFit;
using V3 = Eigen::Vector3d;

constexpr double kHalfPi = 1.57079632679489661923;
// Candidate rotations of the secondary axis tried around the principal-direction estimate.
constexpr int kRotationCandidates = 16;
// Budget of the local frame refinement (each evaluation is one 6x6 NNLS over all rays).
constexpr int kMaxRefineEvaluations = 96;

float sanitize_max(std::span<const float> distances, float max_distance) {
  if (std::isfinite(max_distance) && max_distance > 0.0f) return max_distance;
  float m = 0.0f;
  for (float d : distances)
    if (std::isfinite(d)) m = std::max(m, d);
  return m > 0.0f ? m : 1.0f;
}

double clean_distance(float d, float max_distance) {
  if (std::isnan(d)) return max_distance;
  return std::clamp(static_cast<double>(d), 0.0, static_cast<double>(max_distance));
}

bool clean_dir(const glm::vec3& d, V3& out) {
  out = V3(d.x, d.y, d.z);
  const double l = out.norm();
  if (!(l > 1e-12) || !std::isfinite(l)) return false;
  out /= l;
  return true;
}

V3 any_perpendicular(const V3& p) {
  const V3 a = std::abs(p.x()) < 0.9 ? V3(1, 0, 0) : V3(0, 1, 0);
  return (a - a.dot(p) * p).normalized();
}

V3 principal_axis(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m);
  return es.eigenvectors().col(2).normalized();  // eigenvalues ascending
}

struct Frame {
  V3 p = V3::UnitZ(), s = V3::UnitX(), t = V3::UnitY();
};

// Face weights of the runtime reconstruction (occlusion_depth) for one direction.
void face_weights(const Frame& f, const V3& u, std::array<double, 6>& w) {
  w.fill(0.0);
  const double c[3] = {u.dot(f.p), u.dot(f.s), u.dot(f.t)};
  for (int k = 0; k < 3; ++k) w[static_cast<std::size_t>(2 * k + (c[k] < 0.0 ? 1 : 0))] = c[k] * c[k];
}

// NNLS of the 6 depths for a frame; returns the residual norm. Rows are weighted by 1/distance,
// so the fit minimises relative error: the visibility test compares distances relative to the
// depth, and unweighted rows let the far rays of a room swamp the wall next to the probe
// (spec/records/occlusion.md has the measurement). A weak ridge term toward the mean distance
// keeps faces that no ray constrains (few rays) at a plausible depth instead of 0.
double fit_depths(const Frame& f, std::span<const glm::vec3> dirs, std::span<const float> dist,
                  float max_distance, std::array<double, 6>& x) {
  std::array<double, 36> g{};
  std::array<double, 6> atb{};
  double btb = 0.0, sum = 0.0, wsum = 0.0;
  std::size_t used = 0;
  std::array<double, 6> w{};
  const double floor_d = 1e-3 * static_cast<double>(max_distance);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    V3 u;
    if (!clean_dir(dirs[i], u)) continue;
    const double d = clean_distance(dist[i], max_distance);
    const double rw = 1.0 / std::max(d, floor_d);
    face_weights(f, u, w);
    for (std::size_t a = 0; a < 6; ++a) {
      if (w[a] == 0.0) continue;
      atb[a] += w[a] * rw * rw * d;
      for (std::size_t b = 0; b < 6; ++b) g[a * 6 + b] += w[a] * w[b] * rw * rw;
    }
    btb += d * d * rw * rw;
    sum += d * rw * rw;
    wsum += rw * rw;
    ++used;
  }
  const double prior = wsum > 0.0 ? sum / wsum : static_cast<double>(max_distance);
  const double ridge = 1e-6 * (wsum > 0.0 ? wsum : 1.0);
  for (std::size_t a = 0; a < 6; ++a) {
    g[a * 6 + a] += ridge;
    atb[a] += ridge * prior;
  }
  btb += 6.0 * ridge * prior * prior;
  const NnlsResult r = nnls_solve_normal(g, atb, btb, 6, x);
  if (!r.converged) x.fill(prior);
  return r.residual_norm;
}

OcclusionFit fit_impl(std::span<const glm::vec3> dirs, std::span<const float> distances,
                      float max_distance, bool refine) {
  const std::size_t n = std::min(dirs.size(), distances.size());
  dirs = dirs.first(n);
  distances = distances.first(n);
  const float maxd = sanitize_max(distances, max_distance);
  OcclusionFit fit;
  fit.depth.fill(maxd);
  if (n < 6) return fit;

  // "Most occluded" = nearest hits. Weights (d_min / d)^4 make the closest surface dominate the
  // direction statistics (a plane at distance h contributes ~cos^4 around its normal) without
  // trusting a single ray.
  double dmin = static_cast<double>(maxd);
  for (std::size_t i = 0; i < n; ++i) dmin = std::min(dmin, clean_distance(distances[i], maxd));
  dmin = std::max(dmin, 1e-4 * static_cast<double>(maxd));
  Eigen::Matrix3d m1 = Eigen::Matrix3d::Zero();
  V3 mean = V3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    V3 u;
    if (!clean_dir(dirs[i], u)) continue;
    const double r = dmin / std::max(dmin, clean_distance(distances[i], maxd));
    const double w = r * r * r * r;
    m1 += w * u * u.transpose();
    mean += w * u;
  }
  Frame f;
  f.p = principal_axis(m1);
  if (!f.p.allFinite() || f.p.norm() < 0.5) f.p = V3(0, 0, 1);
  if (mean.dot(f.p) < 0.0) f.p = -f.p;  // primary points at the nearest occluder

  // Secondary: the same statistics over the rays outside the primary's two 45-degree cones
  // (those belong to the +-p faces), re-normalised to their own nearest hit and projected off
  // the primary.
  double dmin2 = static_cast<double>(maxd);
  const double cone = std::sqrt(0.5);
  for (std::size_t i = 0; i < n; ++i) {
    V3 u;
    if (clean_dir(dirs[i], u) && std::abs(u.dot(f.p)) < cone)
      dmin2 = std::min(dmin2, clean_distance(distances[i], maxd));
  }
  dmin2 = std::max(dmin2, 1e-4 * static_cast<double>(maxd));
  Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    V3 u;
    if (!clean_dir(dirs[i], u) || std::abs(u.dot(f.p)) >= cone) continue;
    const double r = dmin2 / std::max(dmin2, clean_distance(distances[i], maxd));
    const V3 up = u - u.dot(f.p) * f.p;
    m2 += (r * r * r * r) * up * up.transpose();
  }
  V3 s0 = principal_axis(m2);
  s0 = s0 - s0.dot(f.p) * f.p;
  s0 = (s0.allFinite() && s0.norm() > 1e-6) ? V3(s0.normalized()) : any_perpendicular(f.p);
  const V3 s90 = f.p.cross(s0);

  // The projected statistics are a weak cue for the secondary (grazing hits on the primary's
  // wall spread in every direction), so the rotation about the primary is chosen by the fit
  // itself: the cube is symmetric under quarter turns, so [0, 90 deg) covers every secondary;
  // a sweep, then a local search on the angle alone, keeps the lowest residual.
  std::array<double, 6> best_x{}, x{};
  Frame best_f = f;
  best_f.s = s0;
  best_f.t = s90;
  double best = fit_depths(best_f, dirs, distances, maxd, best_x);
  for (int k = 1; k < kRotationCandidates; ++k) {
    const double a = kHalfPi * k / kRotationCandidates;
    Frame c = f;
    c.s = std::cos(a) * s0 + std::sin(a) * s90;
    c.t = c.p.cross(c.s);
    const double r = fit_depths(c, dirs, distances, maxd, x);
    if (r < best) best = r, best_x = x, best_f = c;
  }

  // Local search with a shrinking step: on the angle about the primary only (fit_occlusion), or
  // on the whole frame, tilts of the primary included (fit_occlusion_refined). Bounded, so the
  // fit stays a fixed cost per probe.
  double step = kHalfPi / kRotationCandidates / 2.0;
  int evaluations = 0;
  const int axes = refine ? 3 : 1;
  while (step > 1e-3 && evaluations < kMaxRefineEvaluations) {
    bool improved = false;
    for (int axis = 0; axis < axes && !improved; ++axis) {
      for (const double sign : {1.0, -1.0}) {
        const V3 about = axis == 0 ? best_f.p : (axis == 1 ? best_f.s : best_f.t);
        const Eigen::AngleAxisd r(sign * step, about);
        Frame c;
        c.p = (r * best_f.p).normalized();
        c.s = r * best_f.s;
        c.s = (c.s - c.s.dot(c.p) * c.p).normalized();
        c.t = c.p.cross(c.s);
        ++evaluations;
        const double res = fit_depths(c, dirs, distances, maxd, x);
        if (res < best * (1.0 - 1e-9)) {
          best = res, best_x = x, best_f = c;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }

  for (int k = 0; k < 3; ++k) {
    fit.primary[static_cast<std::size_t>(k)] = static_cast<float>(best_f.p[k]);
    fit.secondary[static_cast<std::size_t>(k)] = static_cast<float>(best_f.s[k]);
  }
  for (std::size_t k = 0; k < 6; ++k)
    fit.depth[k] = static_cast<float>(std::clamp(best_x[k], 0.0, static_cast<double>(maxd)));
  return fit;
}


inline OcclusionFit fit_occlusion(std::span<const glm::vec3> dirs, std::span<const float> distances,
                                  float max_distance) {
  return fit_impl(dirs, distances, max_distance, false);
}
inline OcclusionFit fit_occlusion_refined(std::span<const glm::vec3> dirs, std::span<const float> distances,
                                          float max_distance) {
  return fit_impl(dirs, distances, max_distance, true);
}
}  // namespace legacy

// Synthetic probe environments: analytic closest-hit distances inside boxes and above ground.
namespace scenes {

enum class Kind { kRoom, kNearWall, kCorridor, kOpenGround };
inline const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kRoom: return "room";
    case Kind::kNearWall: return "near wall";
    case Kind::kCorridor: return "corridor";
    case Kind::kOpenGround: return "open sky + ground";
  }
  return "?";
}

struct Probe {
  std::vector<glm::vec3> dirs;
  std::vector<float> dist;
  // Geometry, for evaluating the true distance in any direction.
  bool box = true;
  glm::mat3 rot{1.0f};   // world = rot * local
  glm::vec3 lo{0}, hi{0};  // box in local coordinates, probe at the origin
  float ground = 0.0f;     // open: plane y = -ground
  float max_distance = 30.0f;
  float trace(const glm::vec3& d) const {
    float t = max_distance;
    if (box) {
      const glm::vec3 l = glm::transpose(rot) * d;
      for (int k = 0; k < 3; ++k) {
        if (l[k] > 1e-9f) t = std::min(t, hi[k] / l[k]);
        if (l[k] < -1e-9f) t = std::min(t, lo[k] / l[k]);
      }
    } else if (d.y < -1e-9f) {
      t = std::min(t, ground / -d.y);
    }
    return t;
  }
};

inline glm::mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<float> g;
  glm::vec4 q(g(rng), g(rng), g(rng), g(rng));
  q = glm::normalize(q);
  const float w = q.x, x = q.y, y = q.z, z = q.w;
  return glm::mat3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
                   2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
                   2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
}

inline glm::mat3 yaw(float a) {
  const float c = std::cos(a), s = std::sin(a);
  return glm::mat3(c, 0, -s, 0, 1, 0, s, 0, c);
}

inline Probe make_probe(Kind kind, std::mt19937_64& rng, int rays = 256, float max_distance = 30.0f) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Probe p;
  p.max_distance = max_distance;
  const float a = 6.2831853f * u(rng);
  p.rot = yaw(a);  // rooms stand upright at any yaw
  switch (kind) {
    case Kind::kRoom:
    case Kind::kNearWall: {
      const glm::vec3 size(2.0f + 18.0f * u(rng), 2.4f + 3.6f * u(rng), 2.0f + 18.0f * u(rng));
      glm::vec3 pos(0.2f + (size.x - 0.4f) * u(rng), 0.2f + (size.y - 0.4f) * u(rng),
                    0.2f + (size.z - 0.4f) * u(rng));
      if (kind == Kind::kNearWall) {
        const int axis = static_cast<int>(u(rng) * 3.0f) % 3;
        const float gap = 0.1f + 0.4f * u(rng);
        pos[axis] = u(rng) < 0.5f ? gap : size[axis] - gap;
      }
      p.lo = -pos;
      p.hi = size - pos;
      break;
    }
    case Kind::kCorridor: {
      const float w = 1.0f + 1.0f * u(rng), h = 2.4f + 0.6f * u(rng), len = 60.0f;
      const glm::vec3 pos(0.15f + (w - 0.3f) * u(rng), 0.3f + (h - 0.6f) * u(rng), len * u(rng));
      p.lo = -pos;
      p.hi = glm::vec3(w, h, len) - pos;
      break;
    }
    case Kind::kOpenGround:
      p.box = false;
      p.ground = 0.2f + 2.8f * u(rng);
      break;
  }
  const glm::mat3 ray_rot = random_rotation(rng);
  for (int i = 0; i < rays; ++i) {
    const glm::vec3 d = ray_rot * overcast::codec::sf_direction(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(rays));
    p.dirs.push_back(glm::normalize(d));
    p.dist.push_back(p.trace(p.dirs.back()));
  }
  return p;
}

}  // namespace scenes

namespace {

// Thread CPU time: the build machine is shared and loaded, so wall-clock ratios would mostly
// measure preemption.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

using scenes::Kind;
constexpr Kind kKinds[] = {Kind::kRoom, Kind::kNearWall, Kind::kCorridor, Kind::kOpenGround};

std::vector<scenes::Probe> make_probes(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<scenes::Probe> out;
  for (int i = 0; i < count; ++i) out.push_back(scenes::make_probe(kKinds[i % 4], rng));
  return out;
}

void BM_FitOcclusion(benchmark::State& state) {
  const auto probes = make_probes(64, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = probes[i++ % probes.size()];
    benchmark::DoNotOptimize(oc::fit_occlusion(p.dirs, p.dist, p.max_distance));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitOcclusion)->Unit(benchmark::kMicrosecond);

void BM_FitOcclusionRefined(benchmark::State& state) {
  const auto probes = make_probes(64, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = probes[i++ % probes.size()];
    benchmark::DoNotOptimize(oc::fit_occlusion_refined(p.dirs, p.dist, p.max_distance));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitOcclusionRefined)->Unit(benchmark::kMicrosecond);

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

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--study") == 0) return run_study();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
