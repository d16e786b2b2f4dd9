// The shading model of overcast/render/shading_model.hpp, step for step (the CPU reference).
#ifndef OVERCAST_SHADING_GLSL
#define OVERCAST_SHADING_GLSL

#include "overcast_constants.glsl"

const float kPiF = 3.14159265358979323846;

struct Sh3Rgb {
  vec3 c[9];
};

void sh3_basis(vec3 d, out float b[9]) {
  b[0] = 0.282094791773878;
  b[1] = -0.488602511902920 * d.y;
  b[2] = 0.488602511902920 * d.z;
  b[3] = -0.488602511902920 * d.x;
  b[4] = 1.092548430592079 * d.x * d.y;
  b[5] = -1.092548430592079 * d.y * d.z;
  b[6] = 0.315391565252520 * (3.0 * d.z * d.z - 1.0);
  b[7] = -1.092548430592079 * d.x * d.z;
  b[8] = 0.546274215296040 * (d.x * d.x - d.y * d.y);
}

// codec::luminance: Rec. 709 weights, the codec's generated constants.
float luminance709(vec3 c) {
  return kVertexLuminanceWeightR * c.x + kVertexLuminanceWeightG * c.y + kVertexLuminanceWeightB * c.z;
}

vec3 sh3_irradiance(Sh3Rgb f, vec3 n) {
  float b[9];
  sh3_basis(n, b);
  const float a[9] = float[9](kPiF, 2.0 * kPiF / 3.0, 2.0 * kPiF / 3.0, 2.0 * kPiF / 3.0, kPiF / 4.0,
                              kPiF / 4.0, kPiF / 4.0, kPiF / 4.0, kPiF / 4.0);
  vec3 s = vec3(0.0);
  for (int i = 0; i < 9; ++i) s += f.c[i] * (a[i] * b[i]);
  return s;
}

// codec::sh3_dominant_direction: band 1 of the luminance, normalized; +Y when it vanishes.
vec3 dominant_direction(Sh3Rgb f) {
  vec3 d = vec3(-luminance709(f.c[3]), -luminance709(f.c[1]), luminance709(f.c[2]));
  float len2 = d.x * d.x + d.y * d.y + d.z * d.z;
  if (!(len2 > 1e-30) || isinf(len2)) return vec3(0.0, 1.0, 0.0);
  return d / sqrt(len2);
}

// render::lobe_tan_half: tan of the half-angle of the uniform cap with f's band-1 / band-0
// luminance ratio (its mean cosine (1 + cos a) / 2), at most kLobeTanFlat.
float lobe_tan_half(Sh3Rgb f) {
  float l0 = luminance709(f.c[0]) / kShY0;
  if (!(l0 > 0.0)) return kLobeTanFlat;
  vec3 l1 = vec3(luminance709(f.c[1]), luminance709(f.c[2]), luminance709(f.c[3]));
  float rho = clamp(length(l1) / kShY1 / l0, 0.0, 1.0);
  float cos_a = 2.0 * rho - 1.0;
  if (cos_a <= 0.0) return kLobeTanFlat;
  return min(sqrt(max(0.0, 1.0 - cos_a * cos_a)) / cos_a, kLobeTanFlat);
}

// codec::sh3_dominant_intensity: least squares over bands 1-2 after the normalized cosine
// convolution, clamped at 0.
vec3 dominant_intensity(Sh3Rgb f, vec3 d) {
  float y[9];
  sh3_basis(d, y);
  vec3 acc = vec3(0.0);
  for (int i = 1; i < 4; ++i) acc += f.c[i] * (kDominantBand1Weight * y[i]);
  for (int i = 4; i < 9; ++i) acc += f.c[i] * (kDominantBand2Weight * y[i]);
  return max(acc * kDominantIntensityScale, vec3(0.0));
}

float smoothstep01(float e0, float e1, float x) {
  if (e1 <= e0) return x < e0 ? 0.0 : 1.0;
  float t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

float dering_fraction(float n_dot_d) { return smoothstep01(kRuntimeDeringCosLo, kRuntimeDeringCosHi, n_dot_d); }

// codec::hybrid_cosine: version-2 records hold the cosine, version 1 takes the probes' one.
float hybrid_cosine(uint record_version, float n_dot_l) { return record_version == 1u ? max(0.0, n_dot_l) : 1.0; }

// codec::combine_hybrid with the directional part scaled by the light's visibility: the probes'
// chroma (negative channels clamped to 0, white below kVertexLuminanceChromaEpsilon) times the
// record's luminance.
vec3 combine_hybrid_lit(vec2 v, float cosine, float visibility, vec3 probe_irradiance) {
  vec3 c = max(probe_irradiance, vec3(0.0));
  float lum = luminance709(c);
  vec3 chroma = lum > kVertexLuminanceChromaEpsilon ? c / lum : vec3(1.0);
  return chroma * (v.x + v.y * visibility * max(0.0, cosine));
}

// codec::occlusion_visibility: 1 up to the fitted depth (plus its bias), a Hermite step to 0
// over kOcclusionVisibilityWidth of it.
float occlusion_visibility_gpu(float depth, float distance) {
  float e0 = depth * (1.0 + kOcclusionVisibilityBias);
  float e1 = e0 + depth * kOcclusionVisibilityWidth;
  if (!(e1 > e0)) return distance <= e0 ? 1.0 : 0.0;
  float t = clamp((distance - e0) / (e1 - e0), 0.0, 1.0);
  return 1.0 - t * t * (3.0 - 2.0 * t);
}

#endif  // OVERCAST_SHADING_GLSL
