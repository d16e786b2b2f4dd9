// codec::sh3_mask_hemisphere: f times the hemisphere step around n, by the triple-product tensor
// restricted to the mask's bands 0-1 (render::triple_mask_table, the codec's; spec/lighting.md 5). The includer defines OVERCAST_TRIPLE(index) as its table's vec4 at
// [k * 9 + i] = (G_i0k, G_i1k, G_i2k, G_i3k): shade.comp's frame block, shading_steps.comp's buffer.
#ifndef OVERCAST_MASKING_GLSL
#define OVERCAST_MASKING_GLSL

#include "shading.glsl"

Sh3Rgb mask_hemisphere(Sh3Rgb f, vec3 n) {
  float b[9];
  sh3_basis(n, b);
  vec4 g = vec4(1.772453851, kPiF * b[1], kPiF * b[2], kPiF * b[3]);
  Sh3Rgb h;
  for (int k = 0; k < 9; ++k) {
    vec3 s = vec3(0.0);
    for (int i = 0; i < 9; ++i) s += f.c[i] * dot(OVERCAST_TRIPLE(k * 9 + i), g);
    h.c[k] = s;
  }
  return h;
}

#endif  // OVERCAST_MASKING_GLSL
