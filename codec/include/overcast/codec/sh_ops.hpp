// SH3 operations beyond evaluation: convolution, zonal rotation, triple product, hemisphere
// masking, dominant light extraction, deringing. Pure, allocation-free, no exceptions; every
// formula and constant is derived in spec/lighting.md. Inputs are radiance SH3 in the basis of
// sh.hpp (Condon-Shortley phase, glTF frame); directions are unit vectors (not checked).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>

namespace overcast::codec {

/// Multiplies band l by the cosine-lobe factor A_l (radiance SH -> irradiance SH).
Sh3 sh3_convolve_cosine(const Sh3& radiance);
Sh3Rgb sh3_convolve_cosine(const Sh3Rgb& radiance);

/// Zonal function with per-band coefficients z = (z0, z1, z2) rotated to unit axis n:
/// f_lm = sqrt(4 pi / (2l + 1)) z_l Y_lm(n).
Sh3 sh3_rotate_zonal(const glm::vec3& zonal, const glm::vec3& n);

/// One non-zero entry of the triple-product tensor Gamma_ijk = integral of Y_i Y_j Y_k.
struct ShTripleEntry {
  std::uint8_t i = 0, j = 0, k = 0;
  float value = 0.0f;
};
inline constexpr std::size_t kSh3TripleCount = 83;
/// The 83 non-zero ordered entries, integrated exactly (closed-form monomial integrals) at
/// compile time, sorted by (i, j, k).
std::span<const ShTripleEntry, kSh3TripleCount> sh3_triple_product_tensor();

/// h = f * g projected back to SH3 (the 83-entry triple-product tensor): h_k = sum Gamma_ijk f_i g_j.
Sh3 sh3_product(const Sh3& f, const Sh3& g);
Sh3Rgb sh3_product(const Sh3Rgb& f, const Sh3& g);

/// The hemisphere step (1 where dot(w, n) > 0) as SH3, rotated to unit normal n.
Sh3 sh3_hemisphere_mask(const glm::vec3& n);
/// f * hemisphere(n): light from behind the surface masked out.
Sh3Rgb sh3_mask_hemisphere(const Sh3Rgb& f, const glm::vec3& n);

/// A directional light extracted from radiance SH (spec/lighting.md 6).
struct DominantLight {
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  ///< unit, towards the light
  glm::vec3 color{0.0f};                  ///< intensity c per channel (>= 0)
};
/// Direction from band 1 of the luminance, intensity per channel by least squares on bands 1-2
/// after cosine convolution, so that a pure normalized light (16 pi / 17) y(d) extracts exactly.
/// A function with no band-1 luminance (or non-finite input) gives the default light (+Y, black).
DominantLight sh3_extract_dominant(const Sh3Rgb& radiance);
/// The intensity per channel (>= 0) of a light from unit direction d that best explains the
/// radiance's bands 1-2 (the least squares above): sh3_extract_dominant's colour for its direction.
glm::vec3 sh3_dominant_intensity(const Sh3Rgb& radiance, const glm::vec3& d);
/// The direction alone (luminance band 1), for the runtime deringing of masked extraction;
/// (0, 1, 0) when band 1 vanishes.
glm::vec3 sh3_dominant_direction(const Sh3Rgb& radiance);
/// The SH3 projection of `light` at the normalization above: (16 pi / 17) c y(d).
Sh3Rgb sh3_directional_light(const DominantLight& light);
/// radiance minus the extracted light's projection (the ambient remainder).
Sh3Rgb sh3_remove_light(const Sh3Rgb& radiance, const DominantLight& light);

/// Bake-time deringing (spec/lighting.md 7.1) of a *radiance* SH3 with the sinc^4 window
/// h_l = sinc(pi l / w)^4. What must be non-negative is what gets shaded, the irradiance
/// E(n) = sum_l A_l h_l sum_m L_lm Y_lm(n) (A_l = pi, 2 pi / 3, pi / 4; `sh3_irradiance` of the
/// result), not the radiance reconstruction (which rings for almost any sky over dark ground
/// while its irradiance is exact). The window is the largest width w >= 2 (weakest window) for
/// which the irradiance of the windowed radiance has `sh3_minimum` >= -1e-6 x its mean in every
/// channel; one window for all three channels. Returns the windowed radiance (bands 1, 2 scaled
/// by h_1, h_2), so storing it stores a probe whose irradiance is non-negative everywhere; the
/// radiance reconstruction itself may still be negative. `window_out` (optional) gets (h_1, h_2).
/// A probe whose irradiance already is non-negative is returned bit-identical with window
/// (1, 1). Input that no width >= 2 can fix (negative mean, not a plausible radiance) keeps
/// band 0 only and reports window (0, 0); so does non-finite input. Deterministic; about 70 us
/// per probe on one core.
Sh3Rgb sh3_dering(const Sh3Rgb& radiance, glm::vec2* window_out = nullptr);
/// The same for one channel: `f` is a radiance SH3, its irradiance is what is made non-negative.
Sh3 sh3_dering(const Sh3& f, glm::vec2* window_out = nullptr);
/// The sinc^4 window of width w > 0 as (h_1, h_2); h_0 is 1.
glm::vec2 sh3_sinc4_window(float width);
/// f with bands 1 and 2 scaled by window (h_1, h_2).
Sh3 sh3_apply_window(const Sh3& f, const glm::vec2& window);
Sh3Rgb sh3_apply_window(const Sh3Rgb& f, const glm::vec2& window);

/// Global minimum of an SH3 function over the unit sphere. On the sphere an SH3 function is
/// c + b.x + x^T Q x, so the minimum is a trust-region subproblem solved exactly (eigenbasis of
/// Q plus a secular-equation root, hard case included), not sampled. `where` gets the argmin.
/// Non-finite input returns NaN (and `where` = +Y).
float sh3_minimum(const Sh3& f, glm::vec3* where = nullptr);

/// Runtime deringing: the fraction (0..1) of the dominant light to extract at a surface whose
/// normal makes angle acos(n_dot_d) with the dominant direction found *before* masking:
/// smoothstep(kRuntimeDeringCosLo, kRuntimeDeringCosHi, n_dot_d) (constants_probe_sh.hpp).
float runtime_dering_extraction(float n_dot_d);

}  // namespace overcast::codec
