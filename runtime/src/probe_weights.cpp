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
  float sum = 0.0f;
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
    if (use_occlusion && id < probes.occlusion.size() && d > 1e-6f) {
      const codec::OcclusionFit fit = codec::decode_occlusion(probes.occlusion[id], probes.occlusion_max_distance);
      w *= codec::occlusion_visibility(codec::occlusion_depth(fit, -to_probe), d);
    }
    if (!(w >= 0.0f) || !std::isfinite(w)) w = 0.0f;  // hostile records never give NaN weights
    out.items[i] = {id, w};
    sum += w;
  }
  out.count = n;
  if (sum < kMinWeightSum) {
    out.count = 1;
    out.items[0] = {neighbors[0].probe, 1.0f};
    out.fallback = true;
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) out.items[i].weight /= sum;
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
