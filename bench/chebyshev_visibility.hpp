// A DDGI-style Chebyshev visibility baseline (Majercik et al. 2019, "Dynamic Diffuse Global
// Illumination with Ray-Traced Irradiance Fields"; the production settings of NVIDIA's RTXGI and
// of Majercik et al. 2021, "Scaling Probe-Based Real-Time Dynamic Global Illumination for
// Production"), to compare with the 8-byte occlusion record in bench_visibility --study.
//
// Per probe, 1024 bytes: an octahedral map of 16 x 16 texels of two binary16 values (RG16F), the
// mean and the mean square of the ray hit distance, as RTXGI stores it: 14 x 14 interior texels
// and a one-texel border that repeats the octahedral neighbours, so a bilinear fetch never leaves
// the probe's tile. Filtering (the DDGI blend): interior texel t of direction w_t holds
//   sum_r c_r (d_r, d_r^2) / sum_r c_r,  c_r = max(0, w_t . u_r)^kDistanceExponent,
// over the probe's rays u_r with distances d_r = min(hit, max_distance); escaped rays count as
// max_distance = kMaxDistanceScale x |spacing vector| (RTXGI's default, 2.6 m at 1 m spacing).
//
// Visibility of a point at distance d from the probe along w (DDGI):
//   (mu, m2) = bilinear fetch at w;  s2 = max(|m2 - mu^2|, kVarianceFloor);
//   cheb = 1 if d <= mu, else (s2 / (s2 + (d - mu)^2))^3   (the cube: DDGI's sharpening).
// The point is first moved by the surface bias of Majercik et al. 2021:
//   p' = p + (0.2 n + 0.8 v) x 0.75 x spacing x kSelfShadowBias,
// n the surface normal, v the unit direction towards the viewer; d and w are measured from the
// probe to p'. Only the visibility test uses p': the distance and orientation weights stay on p,
// as in DDGI.
//
// Two ways to put it into the runtime's weights (w_d = distance, w_o = orientation, both exactly
// runtime::probe_weights'; DDGI's own orientation term is the same wrapped cosine):
//   kPure: w = w_d w_o cheb, then the runtime's normalisation and fallback: the drop-in for the
//          occlusion record's visibility;
//   kDdgi: w = w_d crush(max(1e-6, w_o max(kChebyshevFloor, cheb))) as RTXGI blends a probe
//          (the 0.05 floor keeps a fully occluded probe at 5%; crush(x) = x^3 / 0.2^2 below 0.2).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <overcast/runtime/lighting.hpp>
#include "probe_baselines.hpp"

namespace overcast::bench::ddgi {

inline constexpr int kInteriorTexels = 14;
inline constexpr int kTexels = kInteriorTexels + 2;
inline constexpr float kDistanceExponent = 50.0f;
inline constexpr float kMaxDistanceScale = 1.5f;
/// m^2 (1 cm standard deviation): keeps s2 / (s2 + x^2) defined where every ray of a texel hit
/// the same flat wall.
inline constexpr float kVarianceFloor = 1e-4f;
inline constexpr float kChebyshevFloor = 0.05f;
inline constexpr float kCrushThreshold = 0.2f;
inline constexpr float kSelfShadowBias = 0.3f;

/// What the GPU stores: RG16F, 16 x 16 texels, row-major.
struct ChebyshevRecord {
  std::array<std::uint16_t, 2 * kTexels * kTexels> halves{};
};
static_assert(sizeof(ChebyshevRecord) == 1024);

/// The record as a texture unit reads it (binary16 decoded once, at load).
struct ChebyshevMap {
  std::array<glm::vec2, kTexels * kTexels> texels{};
};

/// Octahedral mapping, unit direction <-> [-1, 1]^2 (the lower hemisphere folded over the
/// diagonals; the edges of the square are mirrored about their midpoints).
inline glm::vec2 oct_encode(const glm::vec3& d) {
  const float l1 = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
  glm::vec2 p(d.x / l1, d.y / l1);
  if (d.z < 0.0f) {
    const glm::vec2 s(p.x >= 0.0f ? 1.0f : -1.0f, p.y >= 0.0f ? 1.0f : -1.0f);
    p = glm::vec2(1.0f - std::abs(p.y), 1.0f - std::abs(p.x)) * s;
  }
  return p;
}
inline glm::vec3 oct_decode(const glm::vec2& e) {
  glm::vec3 v(e.x, e.y, 1.0f - std::abs(e.x) - std::abs(e.y));
  if (v.z < 0.0f) {
    const glm::vec2 s(e.x >= 0.0f ? 1.0f : -1.0f, e.y >= 0.0f ? 1.0f : -1.0f);
    v.x = (1.0f - std::abs(e.y)) * s.x;
    v.y = (1.0f - std::abs(e.x)) * s.y;
  }
  return glm::normalize(v);
}

/// Direction of interior texel (i, j), 0 <= i, j < kInteriorTexels (its centre).
inline glm::vec3 texel_direction(int i, int j) {
  const float n = static_cast<float>(kInteriorTexels);
  return oct_decode({(static_cast<float>(i) + 0.5f) / n * 2.0f - 1.0f, (static_cast<float>(j) + 0.5f) / n * 2.0f - 1.0f});
}

inline float max_distance(float spacing) { return kMaxDistanceScale * std::sqrt(3.0f) * spacing; }

/// The DDGI blend of one probe's rays into a record. dirs unit, distances already clamped to
/// max_dist (escaped rays = max_dist), dirs.size() == distances.size().
inline ChebyshevRecord bake_chebyshev(std::span<const glm::vec3> dirs, std::span<const float> distances, float max_dist) {
  const int n = kInteriorTexels;
  std::array<glm::vec2, kTexels * kTexels> t{};
  auto at = [&](int x, int y) -> glm::vec2& { return t[static_cast<std::size_t>(y * kTexels + x)]; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const glm::vec3 w = texel_direction(i, j);
      double s1 = 0.0, s2 = 0.0, sw = 0.0;
      for (std::size_t r = 0; r < dirs.size(); ++r) {
        const float c = glm::dot(w, dirs[r]);
        if (!(c > 0.0f)) continue;
        const float c2 = c * c, c16 = c2 * c2 * c2 * c2 * c2 * c2 * c2 * c2, c32 = c16 * c16;  // c^50
        const double wr = static_cast<double>(c32 * c16 * c2);
        const double d = std::min(distances[r], max_dist);
        s1 += wr * d;
        s2 += wr * d * d;
        sw += wr;
      }
      at(i + 1, j + 1) = sw > 0.0 ? glm::vec2(float(s1 / sw), float(s2 / sw)) : glm::vec2(max_dist, max_dist * max_dist);
    }
  }
  // Border: the octahedral neighbour of each edge texel (edges mirrored, corners diagonal).
  for (int k = 0; k < n; ++k) {
    at(k + 1, 0) = at(n - k, 1);
    at(k + 1, n + 1) = at(n - k, n);
    at(0, k + 1) = at(1, n - k);
    at(n + 1, k + 1) = at(n, n - k);
  }
  at(0, 0) = at(n, n);
  at(n + 1, 0) = at(1, n);
  at(0, n + 1) = at(n, 1);
  at(n + 1, n + 1) = at(1, 1);
  ChebyshevRecord rec;
  for (std::size_t k = 0; k < t.size(); ++k) {
    rec.halves[2 * k] = encode_half(t[k].x);
    rec.halves[2 * k + 1] = encode_half(t[k].y);
  }
  return rec;
}

inline ChebyshevMap decode_chebyshev(const ChebyshevRecord& rec) {
  ChebyshevMap m;
  for (std::size_t k = 0; k < m.texels.size(); ++k)
    m.texels[k] = glm::vec2(decode_half(rec.halves[2 * k]), decode_half(rec.halves[2 * k + 1]));
  return m;
}

/// Bilinear fetch of the moments at unit direction w (texel centres at integer + 0.5, the
/// interior spanning [1, 15] of the 16-texel tile).
inline glm::vec2 sample_moments(const ChebyshevMap& m, const glm::vec3& w) {
  const glm::vec2 e = oct_encode(w);
  const float n = static_cast<float>(kInteriorTexels);
  const float sx = 1.0f + (e.x * 0.5f + 0.5f) * n - 0.5f, sy = 1.0f + (e.y * 0.5f + 0.5f) * n - 0.5f;
  const int x0 = std::clamp(static_cast<int>(std::floor(sx)), 0, kTexels - 2);
  const int y0 = std::clamp(static_cast<int>(std::floor(sy)), 0, kTexels - 2);
  const float fx = std::clamp(sx - static_cast<float>(x0), 0.0f, 1.0f), fy = std::clamp(sy - static_cast<float>(y0), 0.0f, 1.0f);
  auto at = [&](int x, int y) { return m.texels[static_cast<std::size_t>(y * kTexels + x)]; };
  return glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), fx), glm::mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), fx), fy);
}

/// DDGI's visibility of a point at `distance` from the probe given the fetched moments.
inline float chebyshev_visibility(const glm::vec2& moments, float distance) {
  const float mean = moments.x;
  if (!(distance > mean)) return 1.0f;
  const float var = std::max(std::abs(moments.y - mean * mean), kVarianceFloor);
  const float x = distance - mean;
  const float c = var / (var + x * x);
  return c * c * c;
}

/// Majercik et al. 2021's surface bias (metres); n the unit normal, to_viewer unit.
inline glm::vec3 surface_bias(const glm::vec3& n, const glm::vec3& to_viewer, float spacing) {
  return (0.2f * n + 0.8f * to_viewer) * (0.75f * spacing * kSelfShadowBias);
}

enum class Blend { kPure, kDdgi };

/// runtime::probe_weights with the Chebyshev visibility in place of the occlusion record's (see
/// the file comment): same neighbours, radius, distance and orientation weights, normalisation
/// and fallback. `maps` is indexed by global probe index; `biased` is point + surface_bias.
inline runtime::ProbeWeights chebyshev_probe_weights(const runtime::ProbeData& probes, std::span<const ChebyshevMap> maps,
                                                     std::span<const runtime::ProbeNeighbor> neighbors, const glm::vec3& point,
                                                     const glm::vec3& orientation, const glm::vec3& biased, Blend blend) {
  runtime::ProbeWeights out;
  const std::size_t n = std::min(neighbors.size(), runtime::kProbeNeighbors);
  if (n == 0) return out;
  float radius = neighbors.size() > runtime::kProbeNeighbors ? std::sqrt(neighbors[runtime::kProbeNeighbors].distance2)
                                                            : 2.0f * std::sqrt(neighbors[n - 1].distance2);
  radius = std::max(radius, 1e-3f);
  float sum = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = neighbors[i].probe;
    const float d = std::sqrt(neighbors[i].distance2);
    const float t = std::max(0.0f, 1.0f - d / radius);
    const float wd = t * t;
    const auto& pp = probes.positions[id].position;
    const glm::vec3 probe(pp[0], pp[1], pp[2]);
    const glm::vec3 to_probe = d > 1e-6f ? (probe - point) / d : glm::vec3(0.0f);
    const float c = 0.5f * (1.0f + glm::dot(orientation, to_probe));
    const float wo = glm::dot(orientation, orientation) > 0.0f ? c * c + runtime::kOrientationFloor : 1.0f;
    const glm::vec3 r = biased - probe;
    const float dr = glm::length(r);
    const float cheb = dr > 1e-6f ? chebyshev_visibility(sample_moments(maps[id], r / dr), dr) : 1.0f;
    float w;
    if (blend == Blend::kPure) {
      w = wd * wo * cheb;
    } else {
      float v = std::max(1e-6f, wo * std::max(kChebyshevFloor, cheb));
      if (v < kCrushThreshold) v *= v * v / (kCrushThreshold * kCrushThreshold);
      w = wd * v;
    }
    if (!(w >= 0.0f) || !std::isfinite(w)) w = 0.0f;
    out.items[i] = {id, w};
    sum += w;
  }
  out.count = n;
  if (sum < runtime::kMinWeightSum) {
    out.count = 1;
    out.items[0] = {neighbors[0].probe, 1.0f};
    out.fallback = true;
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) out.items[i].weight /= sum;
  return out;
}

}  // namespace overcast::bench::ddgi
