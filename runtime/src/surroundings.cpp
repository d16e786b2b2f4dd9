#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>
#include <overcast/runtime/surroundings.hpp>

namespace overcast::runtime {
namespace {

// A spherical Fibonacci set of N directions with the SH3 basis at each, computed once.
template <std::uint32_t N>
struct Quadrature {
  std::array<glm::vec3, N> dir{};
  std::array<codec::Sh3, N> basis{};
};
template <std::uint32_t N>
const Quadrature<N>& quadrature() {
  static const Quadrature<N> q = [] {
    Quadrature<N> out;
    for (std::uint32_t i = 0; i < N; ++i) {
      out.dir[i] = codec::sf_direction(i, N);
      out.basis[i] = codec::sh3_basis(out.dir[i]);
    }
    return out;
  }();
  return q;
}

// f at the direction whose basis values are y (codec::sh3_evaluate without recomputing them).
glm::vec3 evaluate(const codec::Sh3Rgb& f, const codec::Sh3& y) {
  glm::vec3 v(0.0f);
  for (int i = 0; i < codec::kSh3Count; ++i) v += f.c[i] * y.c[i];
  return v;
}

// Point p in box coordinates along each axis.
glm::vec3 local(const Obb& box, const glm::vec3& p) {
  const glm::vec3 r = p - box.center;
  return {glm::dot(r, box.axis[0]), glm::dot(r, box.axis[1]), glm::dot(r, box.axis[2])};
}

bool inside(const Obb& box, const glm::vec3& p) {
  const glm::vec3 l = local(box, p);
  for (int a = 0; a < 3; ++a)
    if (!(std::abs(l[a]) < box.half_extents[a])) return false;
  return true;
}

// Whether the ray o + s v (s > 0) passes through the box for longer than `least` (slab test in
// box coordinates): a ray from a point on a face's plane that runs along the face, or leaves it
// a rounding error inside, does not count.
bool ray_meets_box(const Obb& box, const glm::vec3& o, const glm::vec3& v, float least) {
  const glm::vec3 lo = local(box, o);
  float s0 = 0.0f, s1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    const float va = glm::dot(v, box.axis[a]);
    const float h = box.half_extents[a];
    if (std::abs(va) < 1e-12f) {
      if (std::abs(lo[a]) > h) return false;
      continue;
    }
    float ta = (-h - lo[a]) / va, tb = (h - lo[a]) / va;
    if (ta > tb) std::swap(ta, tb);
    s0 = std::max(s0, ta);
    s1 = std::min(s1, tb);
    if (s0 > s1) return false;
  }
  return s1 - s0 > least;
}

glm::vec3 nonnegative(const glm::vec3& v) { return glm::max(v, glm::vec3(0.0f)); }

// The box's largest half extent (at least 1 mm): the scale of the nudges off its faces.
float box_scale(const Obb& box) { return std::max({box.half_extents.x, box.half_extents.y, box.half_extents.z, 1e-3f}); }

// The normal of the face of the cube `fit` that direction w meets, turned back along w: the
// axis of the largest |w . a| for the blend, the face w reaches first (smallest depth / |c|) for
// the box reading.
glm::vec3 face_normal(const codec::OcclusionFit& fit, const glm::vec3& w, codec::OcclusionModel model) {
  const glm::vec3 a0(fit.primary[0], fit.primary[1], fit.primary[2]);
  const glm::vec3 a1(fit.secondary[0], fit.secondary[1], fit.secondary[2]);
  const glm::vec3 axes[3] = {a0, a1, glm::cross(a0, a1)};
  glm::vec3 normal = axes[0];
  float best = -1.0f;
  for (std::size_t k = 0; k < 3; ++k) {
    const float c = glm::dot(w, axes[k]);
    const float a = std::abs(c);
    // Larger is better for both: |c| (blend) or |c| / depth (box, the inverse of the reach).
    const float score = model == codec::OcclusionModel::kBox ? a / std::max(fit.depth[2 * k + (c >= 0.0f ? 0 : 1)], 1e-9f) : a;
    if (score > best) {
      best = score;
      normal = c >= 0.0f ? -axes[k] : axes[k];
    }
  }
  return normal;
}

}  // namespace

namespace detail {

glm::vec3 light_through_box(const Obb& box, const glm::vec3& p, const glm::vec3& n, const codec::Sh3Rgb& there,
                            const codec::Sh3Rgb& object, float object_albedo) {
  const float size = box_scale(box);
  const glm::vec3 origin = p + 1e-3f * size * n;
  constexpr float kWeight = 4.0f * codec::kPi / static_cast<float>(kSurroundingsSurfaceDirections);
  // Only directions inside the cone around the box's bounding sphere can meet it.
  const glm::vec3 to_box = box.center - origin;
  const float d = glm::length(to_box), r = glm::length(box.half_extents);
  const float cone = d > r ? std::sqrt(1.0f - (r / d) * (r / d)) : -1.0f;
  const glm::vec3 axis = d > 0.0f ? to_box / d : n;
  glm::vec3 blocked(0.0f), total(0.0f);
  const auto& q = quadrature<kSurroundingsSurfaceDirections>();
  for (std::uint32_t k = 0; k < kSurroundingsSurfaceDirections; ++k) {
    const glm::vec3& v = q.dir[k];
    const float cosine = glm::dot(n, v);
    if (cosine <= 0.0f) continue;
    const glm::vec3 light = nonnegative(evaluate(there, q.basis[k]));
    total += (kWeight * cosine) * light;
    if (glm::dot(v, axis) < cone || !ray_meets_box(box, origin, v, 1e-3f * size)) continue;
    const glm::vec3 reflected = object_albedo / codec::kPi * irradiance(object, -v);
    blocked += (kWeight * cosine) * nonnegative(light - reflected);
  }
  glm::vec3 f(0.0f);
  for (int c = 0; c < 3; ++c) f[c] = total[c] > 0.0f ? std::clamp(blocked[c] / total[c], 0.0f, 1.0f) : 0.0f;
  return f;
}

}  // namespace detail

codec::Sh3Rgb shadow_surroundings(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors,
                                  const ProbeWeights& weights, float static_bias, const Obb& box,
                                  const glm::vec3& corner, const codec::Sh3Rgb& radiance, float object_albedo) {
  if (probes.occlusion.empty() || weights.count == 0 || neighbors.empty()) return radiance;
  const float max_distance = probes.occlusion_max_distance;
  struct Used {
    glm::vec3 position;
    codec::OcclusionFit fit;
    float weight;
  };
  std::array<Used, kProbeNeighbors> used{};
  std::size_t n = 0;
  float total_weight = 0.0f;
  for (std::size_t i = 0; i < weights.count && i < kProbeNeighbors; ++i) {
    const WeightedProbe& w = weights.items[i];
    if (!(w.weight > 0.0f) || w.probe >= probes.positions.size() || w.probe >= probes.occlusion.size()) continue;
    const auto& pp = probes.positions[w.probe].position;
    used[n++] = {glm::vec3(pp[0], pp[1], pp[2]), codec::decode_occlusion(probes.occlusion[w.probe], max_distance), w.weight};
    total_weight += w.weight;
  }
  if (n == 0) return radiance;
  // Heaviest first: its cube gives the surfaces' normals.
  std::sort(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(n),
            [](const Used& a, const Used& b) { return a.weight > b.weight; });

  const auto& sphere = quadrature<kSurroundingsDirections>();
  const float step = 1e-3f * box_scale(box);
  const float sphere_weight = 4.0f * codec::kPi / static_cast<float>(kSurroundingsDirections);
  codec::Sh3Rgb removed{};
  for (std::uint32_t k = 0; k < kSurroundingsDirections; ++k) {
    const glm::vec3& u = sphere.dir[k];
    if (inside(box, corner + step * u)) continue;  // into the object: not its surroundings
    // The surface along u, from the probes that lit the corner: each one's hit along u (its
    // position plus occlusion_depth), projected onto the corner's ray, weighted; the heaviest
    // hitting probe's cube face that u meets gives the normal. A probe that sees the sky along u
    // (depth >= 0.95 max_distance) votes for no surface.
    float hit_weight = 0.0f, t_sum = 0.0f;
    glm::vec3 normal(0.0f);
    for (std::size_t i = 0; i < n; ++i) {
      const float depth = codec::occlusion_depth(used[i].fit, u, probes.occlusion_model);
      if (!(depth < 0.95f * max_distance)) continue;
      t_sum += used[i].weight * std::max(glm::dot(used[i].position - corner, u) + depth, 0.0f);
      hit_weight += used[i].weight;
      if (normal == glm::vec3(0.0f)) normal = face_normal(used[i].fit, u, probes.occlusion_model);  // the heaviest probe's
    }
    if (hit_weight < 0.5f * total_weight) continue;
    const glm::vec3 p = corner + (t_sum / hit_weight) * u;
    if (inside(box, p)) continue;
    // A surface the box covers too little of to matter: the cosine-weighted share of a bounding
    // sphere of radius r at distance d is at most (r / d)^2.
    const float d2 = glm::dot(p - box.center, p - box.center);
    if (glm::dot(box.half_extents, box.half_extents) < kSurroundingsNegligible * d2) continue;
    // Its light, as static geometry there looks it up, from the corner's neighbours.
    // (section 9: the plain blend, tested from the whole bias off the surface)
    const ProbeWeights at = probe_weights(probes, neighbors, static_lookup_point(p, normal, static_bias), normal,
                                          static_lookup_options(p, normal, static_bias));
    if (at.count == 0) continue;
    const glm::vec3 f = detail::light_through_box(box, p, normal, blend_probes(probes, at), radiance, object_albedo);
    if (f == glm::vec3(0.0f)) continue;
    const glm::vec3 removed_along = nonnegative(evaluate(radiance, sphere.basis[k])) * f;
    for (int i = 0; i < codec::kSh3Count; ++i) removed.c[i] += (sphere_weight * sphere.basis[k].c[i]) * removed_along;
  }
  codec::Sh3Rgb out = radiance;
  for (int i = 0; i < codec::kSh3Count; ++i) out.c[i] -= removed.c[i];
  return out;
}

codec::Sh3Rgb corner_radiance(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors, const glm::vec3& corner,
                              const glm::vec3& outward, const Obb& box, WeightOptions options, bool object_shadow,
                              float static_bias, const WideQuery& wide) {
  options.visibility_from = box.center;  // tested from inside the object (spec/lighting.md 11)
  const ProbeWeights weights = point_probe_weights(probes, neighbors, wide, corner, outward, options);
  const codec::Sh3Rgb blend = blend_probes(probes, weights);
  if (!options.occlusion || !object_shadow) return blend;
  return shadow_surroundings(probes, neighbors, weights, static_bias, box, corner, blend);
}

}  // namespace overcast::runtime
