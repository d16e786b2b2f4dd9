#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/runtime/lighting.hpp>

namespace overcast::runtime {

float static_normal_bias(const format::ProbeLayoutHeader& layout) {
  if (layout.kind != static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid)) return kStaticNormalBias;
  const float s = std::min({layout.spacing[0], layout.spacing[1], layout.spacing[2]});
  return std::isfinite(s) && s > 0.0f ? kStaticNormalBias * s : kStaticNormalBias;
}

namespace {

// The visible-group filter of probe_weights (lighting.hpp): links, union-find over at most
// kProbeNeighbors items; the group of the largest score (w_d times the margin by which the
// sample is in front of the probe's occluder, max(0, 1 - d / depth); by weight when every
// margin is 0; ties: the group of the nearer probe) keeps its weights. Returns the new sum.
float keep_visible_group(const ProbeData& probes, const codec::OcclusionFit* fits, const float* score, ProbeWeights& out,
                         std::size_t n) {
  glm::vec3 pos[kProbeNeighbors];
  int parent[kProbeNeighbors];
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = out.items[i].probe;
    pos[i] = id < probes.positions.size()
                 ? glm::vec3(probes.positions[id].position[0], probes.positions[id].position[1], probes.positions[id].position[2])
                 : glm::vec3(0.0f);
    parent[i] = static_cast<int>(i);
  }
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t a = 0; a < n; ++a) {
    if (!(out.items[a].weight > 0.0f)) continue;
    for (std::size_t b = a + 1; b < n; ++b) {
      if (!(out.items[b].weight > 0.0f) || find(static_cast<int>(a)) == find(static_cast<int>(b))) continue;
      const glm::vec3 ab = pos[b] - pos[a];
      const float l = glm::length(ab);
      const auto sees = [&](std::size_t from, const glm::vec3& dir) {
        return codec::occlusion_visibility(codec::occlusion_depth(fits[from], dir, probes.occlusion_model), l) >= kGroupLink;
      };
      const bool linked = !(l > 1e-6f) || (sees(a, ab / l) && sees(b, -ab / l));
      if (linked) {  // the root stays the set's smallest index: the nearest probe (ties go to it)
        const int ra = find(static_cast<int>(a)), rb = find(static_cast<int>(b));
        parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  float total[kProbeNeighbors] = {};
  float all = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    if (out.items[i].weight > 0.0f) total[find(static_cast<int>(i))] += score[i];
    all += out.items[i].weight > 0.0f ? score[i] : 0.0f;
  }
  if (!(all > 0.0f)) {
    for (std::size_t i = 0; i < n; ++i) total[i] = 0.0f;
    for (std::size_t i = 0; i < n; ++i) total[find(static_cast<int>(i))] += out.items[i].weight;
  }
  int best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (total[i] > total[best]) best = static_cast<int>(i);
  }
  float sum = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    if (find(static_cast<int>(i)) != best) out.items[i].weight = 0.0f;
    sum += out.items[i].weight;
  }
  return sum;
}

}  // namespace

ProbeWeights probe_weights(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors,
                           const glm::vec3& point, const glm::vec3& orientation, const WeightOptions& options) {
  ProbeWeights out;
  const std::size_t n = std::min(neighbors.size(), kProbeNeighbors);
  if (n == 0) return out;
  float radius = 0.0f;
  if (neighbors.size() > kProbeNeighbors) {
    radius = std::sqrt(neighbors[kProbeNeighbors].distance2);
  } else {
    radius = 2.0f * std::sqrt(neighbors[n - 1].distance2);
  }
  radius = std::max(radius, 1e-3f);
  const bool use_occlusion = options.occlusion && probes.occlusion.size() == probes.positions.size();
  const bool groups = use_occlusion && options.visible_group && n > 1;
  codec::OcclusionFit fits[kProbeNeighbors];
  float score[kProbeNeighbors] = {};
  float sum = 0.0f, unoccluded = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = neighbors[i].probe;
    const float d = std::sqrt(neighbors[i].distance2);
    const float t = std::max(0.0f, 1.0f - d / radius);
    float w = t * t;
    glm::vec3 to_probe(0.0f);
    if (id < probes.positions.size() && d > 1e-6f) {
      const auto& pp = probes.positions[id].position;
      to_probe = (glm::vec3(pp[0], pp[1], pp[2]) - point) / d;
    }
    const float c = 0.5f * (1.0f + glm::dot(orientation, to_probe));
    w *= (glm::dot(orientation, orientation) > 0.0f) ? c * c + kOrientationFloor : 1.0f;
    if (w >= 0.0f && std::isfinite(w)) unoccluded += w;
    if (use_occlusion && id < probes.occlusion.size() && id < probes.positions.size()) {
      fits[i] = codec::decode_occlusion(probes.occlusion[id], probes.occlusion_max_distance);
      // The test from the sample, or from the box centre for an atlas corner (lighting.hpp).
      glm::vec3 to = to_probe;
      float dist = d;
      if (options.visibility_from) {
        const auto& pp = probes.positions[id].position;
        const glm::vec3 r = glm::vec3(pp[0], pp[1], pp[2]) - *options.visibility_from;
        dist = glm::length(r);
        to = dist > 1e-6f ? r / dist : glm::vec3(0.0f);
      }
      if (dist > 1e-6f) {
        const float depth = codec::occlusion_depth(fits[i], -to, probes.occlusion_model);
        w *= codec::occlusion_visibility(depth, dist);
        score[i] = t * t * std::max(0.0f, 1.0f - dist / depth);
      }
    }
    if (!(score[i] >= 0.0f) || !std::isfinite(score[i])) score[i] = 0.0f;
    if (!(w >= 0.0f) || !std::isfinite(w)) w = 0.0f;  // hostile records never give NaN weights
    out.items[i] = {id, w};
    sum += w;
  }
  out.count = n;
  out.visible_share = unoccluded > 0.0f ? std::min(1.0f, sum / unoccluded) : 1.0f;
  if (groups && sum >= kMinWeightSum) sum = keep_visible_group(probes, fits, score, out, n);
  if (sum < kMinWeightSum) {
    out.count = 1;
    out.items[0] = {neighbors[0].probe, 1.0f};
    out.fallback = true;
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) out.items[i].weight /= sum;
  return out;
}

ProbeWeights point_probe_weights(const ProbeData& probes, std::span<const ProbeNeighbor> near, const WideQuery& wide,
                                 const glm::vec3& point, const glm::vec3& orientation, const WeightOptions& options) {
  ProbeWeights first = probe_weights(probes, near, point, orientation, options);
  // Only the box reading widens: it errs towards occluded, while the blend reads too far beside a
  // wall seen at an angle, so the farther probes it calls visible include ones behind walls
  // (bench_visibility --points, the 20 cm room's points 10 cm from a wall: worst 0 -> 0.92 if it did).
  const bool tested = options.occlusion && options.visible_group && probes.occlusion.size() == probes.positions.size() &&
                      probes.occlusion_model == codec::OcclusionModel::kBox;
  if (!tested || !wide || !(first.visible_share < kWidenBelow)) return first;
  NeighborList all(kProbeWideQuery);
  wide(all);
  const glm::vec3 from = options.visibility_from.value_or(point);
  NeighborList seen(kProbeQueryCount);
  for (const ProbeNeighbor& nb : all.items()) {
    if (nb.probe >= probes.positions.size()) continue;
    const auto& pp = probes.positions[nb.probe].position;
    const glm::vec3 r = glm::vec3(pp[0], pp[1], pp[2]) - from;
    const float dist = glm::length(r);
    bool visible = !(dist > 1e-6f);
    if (!visible) {
      const codec::OcclusionFit fit = codec::decode_occlusion(probes.occlusion[nb.probe], probes.occlusion_max_distance);
      visible = codec::occlusion_visibility(codec::occlusion_depth(fit, -r / dist, probes.occlusion_model), dist) >= kGroupLink;
    }
    if (visible) seen.offer(nb.probe, nb.distance2);
  }
  if (seen.size() == 0) return first;
  ProbeWeights out = probe_weights(probes, seen.items(), point, orientation, options);
  out.widened = true;
  return out;
}

codec::Sh3Rgb blend_probes(const ProbeData& probes, const ProbeWeights& weights) {
  codec::Sh3Rgb acc{};
  for (std::size_t i = 0; i < weights.count; ++i) {
    const auto [id, w] = weights.items[i];
    if (id >= probes.sh.size() || w == 0.0f) continue;
    const codec::Sh3Rgb p = codec::decode_probe_sh(probes.sh[id]);
    for (int k = 0; k < codec::kSh3Count; ++k) acc.c[k] += w * p.c[k];
  }
  return acc;
}

}  // namespace overcast::runtime
