// The occlusion fit before the single-pass normal equations: the baseline of bench_occlusion's
// *VsLegacy benchmarks (moved out of bench_occlusion.cpp; the code is unchanged).
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <glm/glm.hpp>

#include <overcast/codec/nnls.hpp>
#include <overcast/codec/occlusion.hpp>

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

inline float sanitize_max(std::span<const float> distances, float max_distance) {
  if (std::isfinite(max_distance) && max_distance > 0.0f) return max_distance;
  float m = 0.0f;
  for (float d : distances)
    if (std::isfinite(d)) m = std::max(m, d);
  return m > 0.0f ? m : 1.0f;
}

inline double clean_distance(float d, float max_distance) {
  if (std::isnan(d)) return max_distance;
  return std::clamp(static_cast<double>(d), 0.0, static_cast<double>(max_distance));
}

inline bool clean_dir(const glm::vec3& d, V3& out) {
  out = V3(d.x, d.y, d.z);
  const double l = out.norm();
  if (!(l > 1e-12) || !std::isfinite(l)) return false;
  out /= l;
  return true;
}

inline V3 any_perpendicular(const V3& p) {
  const V3 a = std::abs(p.x()) < 0.9 ? V3(1, 0, 0) : V3(0, 1, 0);
  return (a - a.dot(p) * p).normalized();
}

inline V3 principal_axis(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m);
  return es.eigenvectors().col(2).normalized();  // eigenvalues ascending
}

struct Frame {
  V3 p = V3::UnitZ(), s = V3::UnitX(), t = V3::UnitY();
};

// Face weights of the runtime reconstruction (occlusion_depth) for one direction.
inline void face_weights(const Frame& f, const V3& u, std::array<double, 6>& w) {
  w.fill(0.0);
  const double c[3] = {u.dot(f.p), u.dot(f.s), u.dot(f.t)};
  for (int k = 0; k < 3; ++k) w[static_cast<std::size_t>(2 * k + (c[k] < 0.0 ? 1 : 0))] = c[k] * c[k];
}

// NNLS of the 6 depths for a frame; returns the residual norm. Rows are weighted by 1/distance,
// so the fit minimises relative error: the visibility test compares distances relative to the
// depth, and unweighted rows let the far rays of a room swamp the wall next to the probe
// (spec/records/occlusion.md has the measurement). A weak ridge term toward the mean distance
// keeps faces that no ray constrains (few rays) at a plausible depth instead of 0.
inline double fit_depths(const Frame& f, std::span<const glm::vec3> dirs, std::span<const float> dist,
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

inline OcclusionFit fit_impl(std::span<const glm::vec3> dirs, std::span<const float> distances,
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
