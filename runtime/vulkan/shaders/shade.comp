#version 450
#extension GL_GOOGLE_include_directive : require
// Shading pass: atlas lookup, masking, dominant light with runtime deringing, hybrid vertex
// luminance, screen-space cone-traced visibility, sun / local light.
#include "shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

const uint kFeatureMasking = 1u;
const uint kFeatureDominant = 2u;
const uint kFeatureDering = 4u;
const uint kFeatureHybrid = 16u;
const uint kFeatureConeDominant = 32u;
const uint kFeatureConeDirect = 64u;

layout(std140, set = 0, binding = 0) uniform FrameUbo {
  mat4 view_proj;
  vec4 eye;
  vec4 forward;
  vec4 background;
  uvec4 size_flags;  // width, height, feature bits, cone steps
  vec4 cone;         // dominant tan, direct tan, max distance, thickness
  vec4 direct_dir;   // xyz towards the light, w kind (0 none, 1 directional, 2 point)
  vec4 direct_pos;
  vec4 direct_irr;
  vec4 atlas_extent;  // texels per axis
  vec4 triple[81];    // [k * 9 + i] = (G_i0k, G_i1k, G_i2k, G_i3k)
} u;

layout(set = 0, binding = 1) uniform sampler2D g_position_depth;
layout(set = 0, binding = 2) uniform sampler2D g_normal_mesh;
layout(set = 0, binding = 3) uniform sampler2D g_luminance;
layout(set = 0, binding = 4) uniform sampler3D atlas[kAtlasTextures];

struct MeshInfo {
  vec4 albedo;  // xyz
  uvec4 box;    // x: atlas box index
};
layout(std430, set = 0, binding = 5) readonly buffer Meshes { MeshInfo meshes[]; };

struct BoxInfo {
  vec4 center;
  vec4 axis0;
  vec4 axis1;
  vec4 axis2;
  vec4 half_extent;
};
layout(std430, set = 0, binding = 6) readonly buffer Boxes { BoxInfo boxes[]; };

layout(set = 0, binding = 7, rgba32f) uniform writeonly image2D out_image;

Sh3Rgb mask_hemisphere(Sh3Rgb f, vec3 n) {
  float b[9];
  sh3_basis(n, b);
  vec4 g = vec4(1.772453851, kPiF * b[1], kPiF * b[2], kPiF * b[3]);
  Sh3Rgb h;
  for (int k = 0; k < 9; ++k) {
    vec3 s = vec3(0.0);
    for (int i = 0; i < 9; ++i) s += f.c[i] * dot(u.triple[k * 9 + i], g);
    h.c[k] = s;
  }
  return h;
}

float cone_visibility(vec3 p, vec3 n, vec3 l, float max_distance, float tan_half) {
  vec3 origin = p + n * kConeNormalBias;
  vec2 size = vec2(u.size_flags.xy);
  uint steps = u.size_flags.w;
  float vis = 1.0;
  for (uint i = 0u; i < steps; ++i) {
    float t = kConeStartDistance + (max_distance - kConeStartDistance) * (float(i + 1u) / float(steps));
    vec3 q = origin + l * t;
    vec4 clip = u.view_proj * vec4(q, 1.0);
    if (clip.w <= 1e-6) break;
    float px = (clip.x / clip.w * 0.5 + 0.5) * size.x;
    float py = (clip.y / clip.w * 0.5 + 0.5) * size.y;
    if (!(px >= 0.0 && py >= 0.0 && px < size.x && py < size.y)) break;
    float scene = texelFetch(g_position_depth, ivec2(uint(px), uint(py)), 0).w;
    if (scene <= 0.0) continue;
    float delta = dot(q - u.eye.xyz, u.forward.xyz) - scene;
    if (delta > u.cone.w) continue;
    float r = max(t * tan_half, 1e-4);
    vis = min(vis, clamp((r - delta) / (2.0 * r), 0.0, 1.0));
  }
  return vis * vis * (3.0 - 2.0 * vis);
}

Sh3Rgb sample_atlas(uint box_index, vec3 t) {
  uvec2 block = uvec2(box_index % kAtlasBlocksPerRow, box_index / kAtlasBlocksPerRow) * kAtlasBlockTexels;
  // Texel centres of the block's two layers per axis are at +0.5 and +1.5: t in [0, 1] spans them.
  vec3 coord = (vec3(vec2(block), 0.0) + 0.5 + t) / u.atlas_extent.xyz;
  // Constant indices: dynamic indexing of sampler arrays would need an optional device feature.
  vec4 s[7] = vec4[7](texture(atlas[0], coord), texture(atlas[1], coord), texture(atlas[2], coord),
                      texture(atlas[3], coord), texture(atlas[4], coord), texture(atlas[5], coord),
                      texture(atlas[6], coord));
  float v[28];
  for (int k = 0; k < 7; ++k) {
    v[4 * k] = s[k].x;
    v[4 * k + 1] = s[k].y;
    v[4 * k + 2] = s[k].z;
    v[4 * k + 3] = s[k].w;
  }
  Sh3Rgb f;
  for (int i = 0; i < 9; ++i) f.c[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return f;
}

void main() {
  uvec2 pix = gl_GlobalInvocationID.xy;
  if (pix.x >= u.size_flags.x || pix.y >= u.size_flags.y) return;
  ivec2 ip = ivec2(pix);
  vec4 nm = texelFetch(g_normal_mesh, ip, 0);
  if (nm.w <= 0.0) {
    imageStore(out_image, ip, vec4(u.background.xyz, 0.0));
    return;
  }
  uint flags = u.size_flags.z;
  MeshInfo mesh = meshes[uint(nm.w) - 1u];
  vec3 p = texelFetch(g_position_depth, ip, 0).xyz;
  vec3 n = nm.xyz;
  BoxInfo box = boxes[mesh.box.x];
  vec3 rel = p - box.center.xyz;
  vec3 t = clamp(0.5 + 0.5 * vec3(dot(rel, box.axis0.xyz), dot(rel, box.axis1.xyz), dot(rel, box.axis2.xyz)) /
                           box.half_extent.xyz, 0.0, 1.0);
  Sh3Rgb radiance = sample_atlas(mesh.box.x, t);

  // irradiance_terms() = runtime::shade_probe_lit with the feature switches.
  vec3 d_premask = dominant_direction(radiance);
  // codec::sh3_extract_dominant finds no light (colour 0) when band 1 vanishes.
  vec3 band1 = vec3(-luminance709(radiance.c[3]), -luminance709(radiance.c[1]), luminance709(radiance.c[2]));
  bool has_light = dot(band1, band1) > 1e-30 && luminance709(dominant_intensity(radiance, d_premask)) > 0.0;
  Sh3Rgb lit = (flags & kFeatureMasking) != 0u ? mask_hemisphere(radiance, n) : radiance;
  vec3 d = dominant_direction(lit);
  float n_dot_l = max(0.0, dot(n, d));
  vec3 dominant_color = vec3(0.0);
  if ((flags & kFeatureDominant) != 0u) {
    vec3 c = dominant_intensity(lit, d) * (has_light ? 1.0 : 0.0);
    if ((flags & kFeatureDering) != 0u) c *= dering_fraction(dot(n, d_premask));
    float y[9];
    sh3_basis(d, y);
    for (int i = 0; i < 9; ++i) lit.c[i] -= (kDominantLightScale * y[i]) * c;
    dominant_color = kPiF * c;
  }
  vec3 ambient = max(sh3_irradiance(lit, n), vec3(0.0));

  float vis_dom = 1.0;
  if ((flags & kFeatureConeDominant) != 0u && (flags & kFeatureDominant) != 0u && n_dot_l > 0.0)
    vis_dom = cone_visibility(p, n, d, u.cone.z, u.cone.x);
  vec3 e = ambient + dominant_color * (n_dot_l * vis_dom);
  vec4 lum = texelFetch(g_luminance, ip, 0);
  if ((flags & kFeatureHybrid) != 0u && lum.z > 0.5) e = combine_hybrid_lit(lum.xy, n_dot_l, vis_dom, e);

  uint kind = uint(u.direct_dir.w);
  if (kind != 0u) {
    vec3 l = u.direct_dir.xyz;
    vec3 ei = u.direct_irr.xyz;
    float max_d = u.cone.z;
    if (kind == 2u) {
      vec3 v = u.direct_pos.xyz - p;
      float d2 = max(dot(v, v), 1e-8);
      float dist = sqrt(d2);
      l = v / dist;
      ei /= d2;
      max_d = min(max_d, dist);
    }
    float ndl = dot(n, l);
    if (ndl > 0.0) {
      float vis = 1.0;
      if ((flags & kFeatureConeDirect) != 0u && max_d > kConeStartDistance)
        vis = cone_visibility(p, n, l, max_d, u.cone.y);
      e += ei * (ndl * vis);
    }
  }
  vec3 color = mesh.albedo.xyz * e * (1.0 / kPiF);
  imageStore(out_image, ip, vec4(color, 1.0));
}
