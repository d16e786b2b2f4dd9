// SH3: real spherical harmonics of bands 0..2 (9 coefficients), the basis every overcast
// record, the baker, the runtime and the shaders share.
//
// Conventions (pinned in spec/lighting.md):
//  - Index i = l(l+1) + m, Condon-Shortley phase (spec/lighting.md 2).
//  - Frame: glTF's, +Y up, right-handed, metres. The basis itself is written in (x, y, z) of that
//    frame; nothing is swizzled.
//  - A probe stores the SH projection of incoming *radiance* L(w). Irradiance on a surface with
//    normal n is E(n) = sum_l A_l sum_m L_lm Y_lm(n), A = (pi, 2pi/3, pi/4), so a uniform sky of
//    radiance L gives E = pi L on an open surface facing any way.
#pragma once

#include <array>

#include <glm/vec3.hpp>

#include <overcast/codec/constants_vertex_luminance.hpp>

namespace overcast::codec {

inline constexpr int kSh3Count = 9;
inline constexpr float kPi = 3.14159265358979323846f;

/// Cosine-lobe convolution factors A_l per band.
inline constexpr float kShCosineBand0 = kPi;
inline constexpr float kShCosineBand1 = 2.0f * kPi / 3.0f;
inline constexpr float kShCosineBand2 = kPi / 4.0f;

/// Band l of coefficient i.
constexpr int sh3_band(int i) { return i == 0 ? 0 : (i < 4 ? 1 : 2); }

/// One scalar SH3 function.
struct Sh3 {
  std::array<float, kSh3Count> c{};
};

/// An RGB SH3 function: one coefficient vector per colour channel, c[i] = (r, g, b) of Y_i.
struct Sh3Rgb {
  std::array<glm::vec3, kSh3Count> c{};
};

/// The 9 basis functions at unit direction d (precondition: |d| = 1; not checked).
Sh3 sh3_basis(const glm::vec3& d);

/// f(d) = sum_i f_i Y_i(d).
float sh3_evaluate(const Sh3& f, const glm::vec3& d);
glm::vec3 sh3_evaluate(const Sh3Rgb& f, const glm::vec3& d);

/// Irradiance E(n) for a radiance SH (cosine-lobe convolution, then evaluation). Not clamped.
float sh3_irradiance(const Sh3& radiance, const glm::vec3& n);
glm::vec3 sh3_irradiance(const Sh3Rgb& radiance, const glm::vec3& n);

/// Adds weight * value * Y(d) to acc. Monte Carlo projection of N uniform sphere samples uses
/// weight = 4 pi / N.
void sh3_accumulate(Sh3Rgb& acc, const glm::vec3& d, const glm::vec3& value, float weight);
void sh3_accumulate(Sh3& acc, const glm::vec3& d, float value, float weight);

/// Luminance of an RGB SH, coefficient-wise (Rec. 709 weights, the same as codec's luminance()).
Sh3 sh3_luminance(const Sh3Rgb& f);

/// Rec. 709 / sRGB-primaries relative luminance (the weights of constants_vertex_luminance.hpp,
/// which the shaders' luminance709 reads too).
inline constexpr float luminance(const glm::vec3& rgb) {
  return kVertexLuminanceWeightR * rgb.x + kVertexLuminanceWeightG * rgb.y + kVertexLuminanceWeightB * rgb.z;
}

}  // namespace overcast::codec
