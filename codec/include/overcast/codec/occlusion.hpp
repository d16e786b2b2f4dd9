// Probe occlusion as an oriented cube of 6 depths (spec/records/occlusion.md), packed in 8 bytes.
// Bit layout, reconstruction and visibility parameters: spec/records/occlusion.md; the values a
// shader needs are in constants_occlusion.hpp.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>

namespace overcast::codec {

/// Fits the cube to closest-hit distances: frame from the two most-occluded directions, then
/// NNLS for the 6 face depths of the runtime reconstruction. "Most occluded": the principal
/// axis of sum w u u^T over ray directions u with w = (d_min / d)^4 (nearest hits dominate),
/// signed toward the hits. The secondary (the rotation about the primary) starts from the same
/// statistics over the rays outside the primary's cones and is then chosen by the fit itself:
/// a 16-angle sweep over the cube's 90-degree symmetry and a local search on the angle, lowest
/// residual wins. The NNLS rows are weighted by 1 / max(d, 1e-3 max_distance), i.e. the fit
/// minimises relative depth error. Escaped rays must be passed as max_distance. dirs are unit
/// vectors (normalized here anyway); dirs.size() == distances.size() >= 6 (extra entries of
/// the longer span are ignored).
/// Robust to bad input: NaN or negative distances count as max_distance and 0 respectively,
/// distances are clamped to max_distance, a non-positive or non-finite max_distance is replaced
/// by the largest finite distance (or 1). Fewer than 6 rays give depths = max_distance.
/// Deterministic; allocation-free (the least squares problem is accumulated as 6x6 normal
/// equations). Uses about 45 KB of stack (fixed blocks of 512 cleaned rays); about 40 us per
/// probe of 256 rays (spec/records/occlusion.md, Cost).
OcclusionFit fit_occlusion(std::span<const glm::vec3> dirs, std::span<const float> distances,
                           float max_distance);

/// fit_occlusion, then a bounded local search (at most 96 NNLS evaluations) over the whole
/// frame, tilts of the primary included, minimising the same weighted residual. Lower error on
/// boxy scenes (spec/records/occlusion.md: mean relative error 0.21 vs 0.26 in rooms, and fewer
/// visible samples judged occluded), but the primary then follows the fit rather than the
/// nearest occluder; about 3x the cost of fit_occlusion. Same input rules.
OcclusionFit fit_occlusion_refined(std::span<const glm::vec3> dirs,
                                   std::span<const float> distances, float max_distance);

/// The box reading's fit (OcclusionModel::kBox): the frame and depths of the oriented box whose
/// distance along each ray best matches the closest hits, in relative error. Frame candidates:
/// each eigenvector of the fit_occlusion direction statistics as the primary, 4 rotations about
/// it, then a bounded local search over the whole frame (at most 60 box fits, each started from
/// the best frame's depths), both on every k-th ray (k = rays / 64, at least 1), then the chosen
/// frame's depths from all of them. Depths, for a
/// frame, by alternating assignment (each ray to the face it reaches first) and a per-face least
/// squares of D_k / c_k against the hit distance, in which a hit read too far weighs 16x one
/// read too near (conservative: where no box fits, as at a convex edge seen from outside, the
/// reading errs towards occluded); escaped rays (max_distance) only push a face out, never in.
/// Same input rules as fit_occlusion; deterministic (about 14 KB more stack, and a copy of the
/// searched rays when k > 1); about 5.7x the cost of fit_occlusion (0.24 ms a probe of 256 rays:
/// bench_occlusion, BM_FitOcclusionBoxVsPlain).
OcclusionFit fit_occlusion_box(std::span<const glm::vec3> dirs, std::span<const float> distances,
                               float max_distance);

/// The fit of `model`'s reading: fit_occlusion (kBlend) or fit_occlusion_box (kBox).
OcclusionFit fit_occlusion_for(std::span<const glm::vec3> dirs, std::span<const float> distances, float max_distance,
                               OcclusionModel model);

/// The fold of a box fit into a blend fit, for a reader of record version 1 (a file written for
/// container 1.2 or older from version-2 records): fit_occlusion of the box reading's distances
/// (occlusion_depth(box, d, kBox), clamped to max_distance) along kOcclusionFoldDirections
/// spherical Fibonacci directions, as if they were the probe's rays. Deterministic.
inline constexpr std::uint32_t kOcclusionFoldDirections = 256;
OcclusionFit occlusion_as_blend(const OcclusionFit& box, float max_distance);

/// Packs the fit (depths quantized against max_distance, spec/records/occlusion.md).
OcclusionRecord encode_occlusion(const OcclusionFit& fit, float max_distance);
/// Unpacks any 8 bytes to a finite fit with an orthonormal frame.
OcclusionFit decode_occlusion(OcclusionRecord record, float max_distance);

/// The runtime reconstruction: weighted sum of the 6 faces for unit direction d. With
/// c = (d.primary, d.secondary, d.third), face weights are c_k^2 (summing to 1 for unit d) on
/// the + face of axis k when c_k >= 0, else on the - face: a convex blend of 3 depths, exact on
/// the 6 axes. Metres, like the depths.
float occlusion_depth(const OcclusionFit& fit, const glm::vec3& d);
/// The depth toward unit d read as `model` says: kBlend is occlusion_depth(fit, d); kBox is
/// min over the 3 faces toward d (|c_k| > 0) of depth_k / |c_k|, the distance from the probe to
/// the box's boundary along d: exact, up to quantization, inside a box-shaped room aligned with
/// the frame and for a wall or floor alone.
float occlusion_depth(const OcclusionFit& fit, const glm::vec3& d, OcclusionModel model);

/// Visibility weight in [0, 1] of a sample at `distance` from the probe along a direction whose
/// occlusion depth is `depth`: 1 well in front of the occluder, 0 well behind it, a Hermite
/// (smoothstep) transition in between (parameters in spec/records/occlusion.md):
///   e0 = depth (1 + kOcclusionVisibilityBias), e1 = e0 + depth kOcclusionVisibilityWidth,
///   weight = 1 - smoothstep(e0, e1, distance); when e0 == e1 a step (1 iff distance <= e0).
/// NaN inputs give 0.
float occlusion_visibility(float depth, float distance);

namespace detail {

/// The knobs the layout was chosen over (bench_occlusion --study measures them; version 1 is
/// the constants_occlusion.hpp values, used by the non-detail functions above). sf_bits +
/// rot_bits + 6 depth_bits must be 64; an invalid layout encodes 0 and decodes the default fit.
enum class DepthQuantization : std::uint8_t { kLinear, kSqrt, kLog };
struct OcclusionLayout {
  int sf_bits = 16;     ///< primary axis: index in the upper half of a 2^(sf_bits+1) SF set
  int rot_bits = 6;     ///< rotation of the secondary axis about the primary, over 90 degrees
  int depth_bits = 7;   ///< per face
  DepthQuantization quantization = DepthQuantization::kLog;
  float log_stops = 10.0f;  ///< kLog: code 1 is max_distance 2^-log_stops, code 0 is 0
};
OcclusionRecord encode_occlusion(const OcclusionFit& fit, float max_distance,
                                 const OcclusionLayout& layout);
OcclusionFit decode_occlusion(OcclusionRecord record, float max_distance,
                              const OcclusionLayout& layout);

}  // namespace detail
}  // namespace overcast::codec
