#version 450
#extension GL_GOOGLE_include_directive : require
// Runs one step of the shading model per case, with the very functions shade.comp calls, so a test
// can hold each GLSL step to its C++ counterpart (render/shading_model.hpp, codec) case by case
// (vulkan::run_shading_step_on_device; the step numbers are vulkan::ShadingStep's).
// A case is 32 floats: the SH3 RGB f (27, coefficient-major), a vector v (3), two scalars a, b.
// Its result is one vec4.

layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer Cases { float cases[]; };
layout(std430, set = 0, binding = 1) readonly buffer Triple { vec4 triple[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Results { vec4 results[]; };
layout(push_constant) uniform Push { uint count; uint step; } pc;

#define OVERCAST_TRIPLE(index) triple[index]
#include "masking.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.count) return;
  const uint o = i * 32u;
  Sh3Rgb f;
  for (int k = 0; k < 9; ++k) f.c[k] = vec3(cases[o + 3u * k], cases[o + 3u * k + 1u], cases[o + 3u * k + 2u]);
  const vec3 v = vec3(cases[o + 27u], cases[o + 28u], cases[o + 29u]);
  const float a = cases[o + 30u], b = cases[o + 31u];
  vec4 r = vec4(0.0);
  switch (pc.step) {
    case 0u: r.xyz = sh3_irradiance(f, v); break;
    case 1u: r.xyz = dominant_direction(f); break;
    case 2u: r.xyz = dominant_intensity(f, v); break;
    case 3u: r.x = lobe_tan_half(f); break;
    case 4u: r.x = dering_fraction(a); break;
    case 5u: r.x = hybrid_cosine(uint(b), a); break;
    case 6u: r.xyz = combine_hybrid_lit(vec2(f.c[0].x, f.c[0].y), a, b, v); break;
    case 7u: r.x = occlusion_visibility_gpu(a, b); break;
    case 8u: {  // the masked SH's coefficient floor(b) (0..8) as xyz
      Sh3Rgb h = mask_hemisphere(f, v);
      r.xyz = h.c[clamp(int(b), 0, 8)];
      break;
    }
    default: r = vec4(-1.0); break;
  }
  results[i] = r;
}
