// Probe occlusion as an oriented cube of 6 depths (the talk, section 5), packed in 8 bytes.
#pragma once

#include <span>

#include <glm/vec3.hpp>

#include "overcast/codec/records.hpp"

namespace overcast::codec {

/// Fits the cube to closest-hit distances: frame from the two most-occluded directions, then
/// NNLS for the 6 face depths of the runtime reconstruction. Escaped rays must be passed as
/// max_distance. dirs are unit vectors; dirs.size() == distances.size() >= 6.
OcclusionFit fit_occlusion(std::span<const glm::vec3> dirs, std::span<const float> distances,
                           float max_distance);

/// Packs the fit (depths quantized against max_distance, spec/records/occlusion.md).
OcclusionRecord encode_occlusion(const OcclusionFit& fit, float max_distance);
/// Unpacks any 8 bytes to a finite fit with an orthonormal frame.
OcclusionFit decode_occlusion(OcclusionRecord record, float max_distance);

/// The runtime reconstruction: weighted sum of the 6 faces for unit direction d.
float occlusion_depth(const OcclusionFit& fit, const glm::vec3& d);

/// Visibility weight in [0, 1] of a sample at `distance` from the probe along a direction whose
/// occlusion depth is `depth`: 1 well in front of the occluder, 0 well behind it, a Hermite
/// (smoothstep) transition in between (parameters in spec/records/occlusion.md).
float occlusion_visibility(float depth, float distance);

}  // namespace overcast::codec
