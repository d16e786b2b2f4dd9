// SH3 operations beyond evaluation: convolution, zonal rotation, triple product, hemisphere
// masking, dominant light extraction, deringing. Pure, allocation-free.
// (Declared here as the contract other modules code against; spec/lighting.md documents them.)
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "overcast/codec/sh.hpp"

namespace overcast::codec {

/// Multiplies band l by the cosine-lobe factor A_l (radiance SH -> irradiance SH).
Sh3 sh3_convolve_cosine(const Sh3& radiance);
Sh3Rgb sh3_convolve_cosine(const Sh3Rgb& radiance);

/// Zonal function with per-band coefficients z = (z0, z1, z2) rotated to unit axis n:
/// f_lm = sqrt(4 pi / (2l + 1)) z_l Y_lm(n).
Sh3 sh3_rotate_zonal(const glm::vec3& zonal, const glm::vec3& n);

/// h = f * g projected back to SH3 (the 83-entry triple-product tensor).
Sh3 sh3_product(const Sh3& f, const Sh3& g);
Sh3Rgb sh3_product(const Sh3Rgb& f, const Sh3& g);

/// The hemisphere step (1 where dot(w, n) > 0) as SH3, rotated to unit normal n.
Sh3 sh3_hemisphere_mask(const glm::vec3& n);
/// f * hemisphere(n): light from behind the surface masked out.
Sh3Rgb sh3_mask_hemisphere(const Sh3Rgb& f, const glm::vec3& n);

/// A directional light extracted from radiance SH (Sloan 2008).
struct DominantLight {
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  ///< unit, towards the light
  glm::vec3 color{0.0f};                  ///< intensity c per channel (>= 0)
};
/// Direction from band 1 of the luminance, intensity per channel by least squares on bands 1-2
/// after cosine convolution, so that a pure normalized light (16 pi / 17) y(d) extracts exactly.
DominantLight sh3_extract_dominant(const Sh3Rgb& radiance);
/// The SH3 projection of `light` at the normalization above: (16 pi / 17) c y(d).
Sh3Rgb sh3_directional_light(const DominantLight& light);
/// radiance minus the extracted light's projection (the ambient remainder).
Sh3Rgb sh3_remove_light(const Sh3Rgb& radiance, const DominantLight& light);

/// Bake-time deringing (Sloan 2017): the weakest window that makes the reconstruction
/// non-negative everywhere. Returns the windowed function; `window_out` (optional) gets h_1, h_2.
Sh3Rgb sh3_dering(const Sh3Rgb& radiance, glm::vec2* window_out = nullptr);
Sh3 sh3_dering(const Sh3& f, glm::vec2* window_out = nullptr);
/// Minimum of an SH3 function over the sphere (dense search refined locally).
float sh3_minimum(const Sh3& f, glm::vec3* where = nullptr);

/// Runtime deringing: the fraction (0..1) of the dominant light to extract at a surface whose
/// normal makes angle acos(n_dot_d) with the dominant direction found *before* masking.
float runtime_dering_extraction(float n_dot_d);

}  // namespace overcast::codec
