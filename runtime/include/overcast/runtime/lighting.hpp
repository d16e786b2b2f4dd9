// The CPU lighting model: probe weights, probe blending and the per-pixel shading functions.
// Plain functions on plain data; the Vulkan backend is tested against them. Units follow
// spec/lighting.md: probes store radiance SH3, irradiance E = sum_l A_l L_lm Y_lm(n), so a uniform
// sky of radiance L gives E = pi L on an open surface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>

namespace overcast::runtime {

/// Views of one probe set, in the global probe order of the container (all spans the same length,
/// except `occlusion`, which is empty when the file has no occlusion section).
struct ProbeData {
  std::span<const format::ProbePosition> positions;
  std::span<const codec::ProbeShRecord> sh;
  std::span<const codec::OcclusionRecord> occlusion;
  float occlusion_max_distance = 0.0f;  ///< metres (ProbeLayoutHeader)
  /// How the records' depths are read (codec::occlusion_depth): the probe_occlusion section's
  /// record_version (1 the blend, 2 the box: container 1.3, bake --occlusion-model box).
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBlend;
};

struct WeightOptions {
  bool occlusion = true;  ///< false: distance x orientation only (`overcast sample --no-occlusion`)
  /// With occlusion: keep only the neighbours of one mutually visible group (spec/lighting.md
  /// 11): what point queries do (World::sample, the atlas corners). Static lookups turn it off:
  /// their occlusion test from the whole normal bias off the surface already keeps them on their
  /// side of a wall (static_lookup_options), and the shader runs the plain blend.
  bool visible_group = true;
  /// Atlas corners: the occlusion test (the record's depth and the distance) is taken from this
  /// point, the object's box centre, instead of the sample point; a corner touching a wall is
  /// then tested from inside the object's room (spec/lighting.md 11).
  std::optional<glm::vec3> visibility_from;
  /// The defaults with occlusion on or off: `{}`, `{false}` as callers have always written them.
  WeightOptions(bool with_occlusion = true) : occlusion(with_occlusion) {}  // NOLINT(google-explicit-constructor)
};

struct WeightedProbe {
  std::uint32_t probe = 0;
  float weight = 0.0f;
};

struct ProbeWeights {
  WeightedProbe items[kProbeNeighbors];
  std::size_t count = 0;
  /// Every candidate's weight was ~0 (all occluded): the nearest probe alone got weight 1.
  bool fallback = false;
  /// The share of the candidates' distance x orientation weight their occlusion tests kept
  /// (before the visible group; 1 without occlusion): near 0 when every neighbour is hidden.
  float visible_share = 1.0f;
  /// point_probe_weights took these from the visible probes among the kProbeWideQuery nearest.
  bool widened = false;
};

/// Orientation weight floor: a probe straight behind the sample keeps this much weight.
inline constexpr float kOrientationFloor = 0.2f;
/// Below this total the weights are degenerate and the fallback applies.
inline constexpr float kMinWeightSum = 1e-6f;
/// Two probes whose records both see the other at least this much are in one visible group.
inline constexpr float kGroupLink = 0.5f;

/// Weights of the (at most kProbeNeighbors) nearest probes for a sample at `point`.
///   neighbors: sorted nearest first (a NeighborList), up to kProbeQueryCount entries; the
///     (kProbeNeighbors+1)-th, when present, only sets the falloff radius R.
///   orientation: unit vector the sample faces (surface normal, or corner direction from the
///     object's centre); the zero vector disables the orientation term.
/// Per probe i at distance d_i, with v_i the unit direction sample -> probe:
///   distance     w_d = (1 - d_i / R)^2, R = distance of the 11th neighbour (or 2 x the farthest used,
///                at least 1 mm, when there are fewer), so probes enter and leave the set at weight 0;
///   orientation  w_o = ((1 + dot(orientation, v_i)) / 2)^2 + kOrientationFloor;
///   occlusion    w_v = occlusion_visibility(occlusion_depth(decode(record), -v_i), d_i) (1 if off,
///                absent, or d_i ~ 0).
/// Visible group (options.visible_group, with occlusion): two probes are linked when each one's
/// record sees the other (both occlusion_visibility >= kGroupLink at their distance); of the
/// linked groups among the probes of w_i > 0, the one of the largest sum of w_d,i max(0, 1 -
/// d_i / depth_i) (how far in front of each probe's occluder the sample is; the sum of w_i when
/// every such margin is 0) keeps its weights, the others get 0: a probe behind a wall is not
/// linked with the ones in front of it, and sees the sample at or beyond the wall's depth.
/// w_i = w_d w_o w_v, then normalized to sum 1 (all w_i >= 0). When the sum is < kMinWeightSum the
/// nearest probe gets weight 1 (fallback = true): with every candidate occluded there is no better
/// evidence than the closest probe, and a hard black would be worse. count == 0 only when
/// `neighbors` is empty.
ProbeWeights probe_weights(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors,
                           const glm::vec3& point, const glm::vec3& orientation, const WeightOptions& options = {});

/// Below this visible_share a point query looks farther for visible probes (point_probe_weights).
inline constexpr float kWidenBelow = 0.05f;
/// Fills a list (of capacity kProbeWideQuery) with the probes nearest the query's point.
using WideQuery = std::function<void(NeighborList&)>;
/// A point query's weights (World::sample, the atlas corners): probe_weights over `near`; when
/// the query tests visible groups (options.occlusion and options.visible_group: static lookups
/// never widen), the records are read as boxes (OcclusionModel::kBox: the blend reads too far
/// beside walls seen at an angle to be trusted farther out) and the occlusion tests kept less
/// than kWidenBelow of the neighbours' weight
/// (a corner in a room's corner whose nearest probes all stand outside its walls), `wide` gives
/// the kProbeWideQuery nearest, and the weights are probe_weights over those of them whose
/// record sees the test point (occlusion_visibility >= kGroupLink from options.visibility_from,
/// else the point), nearest first, at most kProbeQueryCount (widened = true). When none of them
/// does, or `wide` is empty, the first weights stand (spec/lighting.md 11).
ProbeWeights point_probe_weights(const ProbeData& probes, std::span<const ProbeNeighbor> near, const WideQuery& wide,
                                 const glm::vec3& point, const glm::vec3& orientation, const WeightOptions& options);

/// Static geometry tests its probes' occlusion from this far off the surface along the normal, in
/// probe spacings (metres for explicit probes): the probes behind a thin wall are then farther
/// than the wall seen from them (spec/lighting.md 9).
inline constexpr float kStaticNormalBias = 0.6f;
/// ... and interpolates them (distance and orientation weights, the neighbours) at this fraction
/// of that distance, nearer the surface whose light it is (0.15 spacings).
inline constexpr float kStaticLookupFraction = 0.25f;

/// The static lookup's bias for a probe layout, in metres: kStaticNormalBias times the grid's
/// smallest axis spacing; kStaticNormalBias metres for explicit probes or a degenerate spacing.
float static_normal_bias(const format::ProbeLayoutHeader& layout);

/// Where static geometry at surface point p with unit normal n interpolates its probes:
/// p + kStaticLookupFraction bias n, with n as the orientation of the weights. The one definition
/// `overcast sample --at surface`, both render backends and World::static_sample use (the
/// shaders mirror it in shade.comp).
inline glm::vec3 static_lookup_point(const glm::vec3& p, const glm::vec3& n, float bias) {
  return p + (kStaticLookupFraction * bias) * n;
}
/// Where it tests their occlusion from: p + bias n (WeightOptions::visibility_from).
inline glm::vec3 static_visibility_point(const glm::vec3& p, const glm::vec3& n, float bias) { return p + bias * n; }
/// The static lookup's weight options: `options` with the plain blend (no visible group, as the
/// shader runs it) and the occlusion test from static_visibility_point.
inline WeightOptions static_lookup_options(const glm::vec3& p, const glm::vec3& n, float bias,
                                           WeightOptions options = {}) {
  options.visible_group = false;
  options.visibility_from = static_visibility_point(p, n, bias);
  return options;
}

/// sum_i w_i decode_probe_sh(sh[probe_i]): the interpolated radiance SH3.
codec::Sh3Rgb blend_probes(const ProbeData& probes, const ProbeWeights& weights);

/// Irradiance E(n) of radiance SH3, clamped to >= 0 per channel (n unit).
glm::vec3 irradiance(const codec::Sh3Rgb& radiance, const glm::vec3& n);

/// What shade_probe_lit computed, for inspection and GPU comparisons.
struct PixelShading {
  glm::vec3 irradiance{0.0f};  ///< ambient + direct, >= 0 per channel
  glm::vec3 ambient{0.0f};     ///< irradiance of the masked remainder at n, >= 0
  glm::vec3 direct{0.0f};      ///< pi c max(0, n . light.direction)
  codec::DominantLight light;  ///< the extracted light, colour already attenuated by `extraction`
  float extraction = 0.0f;     ///< runtime deringing fraction in [0, 1]
};

/// Per-pixel probe lighting (spec/lighting.md 5-7), for unit normal n:
///  1. d0 = dominant direction of `radiance` before masking (no light there: nothing is extracted);
///  2. M = radiance masked to the hemisphere around n (SH triple product);
///  3. light = dominant light of M, its colour scaled by runtime_dering_extraction(n . d0);
///  4. ambient = irradiance(M - light's SH projection, n); direct = pi c max(0, n . d)
///     (the normalized light (16 pi / 17) c y(d) has irradiance pi c facing it).
PixelShading shade_probe_lit(const codec::Sh3Rgb& radiance, const glm::vec3& n);

/// Hybrid vertex lighting (section 6): the vertex's 4-byte luminance with the chroma of the probe
/// lighting, as both renderers shade it with full visibility: combine_hybrid(v,
/// hybrid_cosine(record_version, n . d), shade_probe_lit(radiance, n).irradiance), d the dominant
/// direction of `radiance` masked to the hemisphere around n (white when the irradiance is ~0).
/// With version-2 records (what the baker writes) the luminance is base + directional: the bake.
glm::vec3 shade_hybrid(codec::VertexLuminanceRecord vertex, std::uint32_t record_version, const glm::vec3& n,
                       const codec::Sh3Rgb& radiance);

}  // namespace overcast::runtime
