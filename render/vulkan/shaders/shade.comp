#version 450
#extension GL_GOOGLE_include_directive : require
// Shading pass: atlas lookup, masking, dominant light with runtime deringing, hybrid vertex
// luminance, screen-space cone-traced visibility, sun / local light.
#include "shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// kFeature* come from the backend's src/frame_features.hpp (overcast_constants.glsl), the frame
// block's fields from frame_ubo.def: the C++ side reads the same two files.
#define OVERCAST_FRAME_FIELD(type, name) type name;
#define OVERCAST_FRAME_ARRAY(type, name, count) type name[count];
layout(std140, set = 0, binding = 0) uniform FrameUbo {
#include "frame_ubo.def"
} u;

layout(set = 0, binding = 1) uniform sampler2D g_position_depth;
layout(set = 0, binding = 2) uniform sampler2D g_normal_mesh;
layout(set = 0, binding = 3) uniform sampler2D g_luminance;
layout(set = 0, binding = 4) uniform sampler3D atlas[kAtlasTextures];

struct MeshInfo {
  vec4 albedo;    // xyz
  vec4 emission;  // xyz: the front faces' emitted radiance
  uvec4 box;    // x: atlas box index, y: 1 = per-pixel probe lighting (static geometry), z: luminance record version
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

// Per-pixel probe lighting of static meshes: the runtime's model (runtime::probe_weights over
// the nearest probes found in the runtime's kd-tree, runtime::ProbeIndex), step for step.
struct ProbeGpu {
  vec4 position;   // xyz metres
  vec4 sh[7];      // decoded radiance SH3, 27 floats (c[i] = sh[(3i)/4]...)
  vec4 primary;    // occlusion fit frame (xyz)
  vec4 secondary;
  vec4 depth_a;    // faces +p, -p, +s, -s
  vec4 depth_b;    // faces +t, -t; z: the reading (1 blend, 2 box: codec::OcclusionModel)
};
layout(std430, set = 0, binding = 8) readonly buffer Probes { ProbeGpu probes[]; };
layout(std430, set = 0, binding = 9) readonly buffer Nodes { vec4 nodes[]; };  // xyz, w: probe | axis << 30

const int kQuery = int(kProbeNeighborsUsed) + 1;
float g_nd2[kQuery];
uint g_nid[kQuery];
int g_ncount = 0;

float bound2() { return g_ncount == kQuery ? g_nd2[kQuery - 1] : 3.0e38; }

void offer(uint id, float d2) {
  if (g_ncount == kQuery && !(d2 < g_nd2[kQuery - 1] || (d2 == g_nd2[kQuery - 1] && id < g_nid[kQuery - 1]))) return;
  int i = g_ncount == kQuery ? kQuery - 1 : g_ncount++;
  while (i > 0 && (d2 < g_nd2[i - 1] || (d2 == g_nd2[i - 1] && id < g_nid[i - 1]))) {
    g_nd2[i] = g_nd2[i - 1];
    g_nid[i] = g_nid[i - 1];
    --i;
  }
  g_nd2[i] = d2;
  g_nid[i] = id;
}

void nearest_probes(vec3 q) {
  g_ncount = 0;
  uint st_lo[32], st_hi[32];
  float st_need[32];
  int sp = 0;
  st_lo[0] = 0u;
  st_hi[0] = u.probe_info.x;
  st_need[0] = 0.0;
  sp = 1;
  while (sp > 0) {
    --sp;
    uint lo = st_lo[sp], hi = st_hi[sp];
    if (st_need[sp] > bound2()) continue;
    while (hi > lo) {
      uint mid = lo + (hi - lo) / 2u;
      vec4 nd = nodes[mid];
      uint bits = floatBitsToUint(nd.w);
      vec3 dv = nd.xyz - q;
      float d2 = dv.x * dv.x + dv.y * dv.y + dv.z * dv.z;
      if (d2 <= bound2()) offer(bits & 0x3FFFFFFFu, d2);
      if (hi - lo == 1u) break;
      uint axis = bits >> 30;
      float delta = q[axis] - nd[axis];
      uint near_lo = lo, near_hi = mid, far_lo = mid + 1u, far_hi = hi;
      if (delta > 0.0) {
        near_lo = mid + 1u;
        near_hi = hi;
        far_lo = lo;
        far_hi = mid;
      }
      if (far_hi > far_lo && sp < 32) {
        st_lo[sp] = far_lo;
        st_hi[sp] = far_hi;
        st_need[sp] = delta * delta;
        ++sp;
      }
      lo = near_lo;
      hi = near_hi;
    }
  }
}

float occlusion_depth_gpu(ProbeGpu pr, vec3 d) {
  vec3 pa = pr.primary.xyz, sa = pr.secondary.xyz;
  vec3 ta = vec3(pa.y * sa.z - pa.z * sa.y, pa.z * sa.x - pa.x * sa.z, pa.x * sa.y - pa.y * sa.x);
  float c0 = dot(pa, d), c1 = dot(sa, d), c2 = dot(ta, d);
  if (pr.depth_b.z == 2.0) {  // the box: min over the faces toward d of depth / |c| (codec::occlusion_depth)
    float depth = 3.402823466e38;
    vec3 c = vec3(c0, c1, c2);
    vec3 faces = vec3(c0 >= 0.0 ? pr.depth_a.x : pr.depth_a.y, c1 >= 0.0 ? pr.depth_a.z : pr.depth_a.w,
                      c2 >= 0.0 ? pr.depth_b.x : pr.depth_b.y);
    for (int k = 0; k < 3; ++k)
      if (abs(c[k]) > 1e-6) depth = min(depth, faces[k] / abs(c[k]));
    return depth;
  }
  return c0 * c0 * (c0 >= 0.0 ? pr.depth_a.x : pr.depth_a.y) + c1 * c1 * (c1 >= 0.0 ? pr.depth_a.z : pr.depth_a.w) +
         c2 * c2 * (c2 >= 0.0 ? pr.depth_b.x : pr.depth_b.y);
}


Sh3Rgb probe_sh(uint id) {
  float v[28];
  for (int k = 0; k < 7; ++k) {
    vec4 s4 = probes[id].sh[k];
    v[4 * k] = s4.x;
    v[4 * k + 1] = s4.y;
    v[4 * k + 2] = s4.z;
    v[4 * k + 3] = s4.w;
  }
  Sh3Rgb f;
  for (int i = 0; i < 9; ++i) f.c[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return f;
}

Sh3Rgb static_probe_radiance(vec3 p, vec3 n, bool use_occlusion) {
  // runtime::static_lookup_point and static_visibility_point: interpolated near the surface, the
  // occlusion tested from the whole bias.
  float bias = uintBitsToFloat(u.probe_info.z);
  vec3 q = p + n * (kStaticLookupFraction * bias);
  vec3 q_test = p + n * bias;
  nearest_probes(q);
  Sh3Rgb acc;
  for (int i = 0; i < 9; ++i) acc.c[i] = vec3(0.0);
  if (g_ncount == 0) return acc;
  int count = min(g_ncount, int(kProbeNeighborsUsed));
  float radius = g_ncount > int(kProbeNeighborsUsed) ? sqrt(g_nd2[kProbeNeighborsUsed])
                                                      : 2.0 * sqrt(g_nd2[count - 1]);
  radius = max(radius, 1e-3);
  bool occ = use_occlusion && u.probe_info.y != 0u;
  float w[kQuery];
  float sum = 0.0;
  for (int i = 0; i < count; ++i) {
    uint id = g_nid[i];
    float d = sqrt(g_nd2[i]);
    float t = max(0.0, 1.0 - d / radius);
    float wi = t * t;
    vec3 to_probe = vec3(0.0);
    if (d > 1e-6) to_probe = (probes[id].position.xyz - q) / d;
    float c = 0.5 * (1.0 + dot(n, to_probe));
    wi *= c * c + kProbeOrientationFloor;
    if (occ) {
      vec3 r = probes[id].position.xyz - q_test;
      float dist = length(r);
      if (dist > 1e-6) wi *= occlusion_visibility_gpu(occlusion_depth_gpu(probes[id], -r / dist), dist);
    }
    if (!(wi >= 0.0) || isinf(wi)) wi = 0.0;
    w[i] = wi;
    sum += wi;
  }
  if (sum < kProbeMinWeightSum) return probe_sh(g_nid[0]);
  for (int i = 0; i < count; ++i) {
    if (w[i] == 0.0) continue;
    Sh3Rgb s = probe_sh(g_nid[i]);
    float wi = w[i] / sum;
    for (int k = 0; k < 9; ++k) acc.c[k] += wi * s.c[k];
  }
  return acc;
}

#define OVERCAST_TRIPLE(index) u.triple[index]
#include "masking.glsl"

// render::detail::cone_visibility step for step (screen_of, tap_visibility there).
bool screen_of(vec3 q, out vec2 pix) {
  vec2 size = vec2(u.size_flags.xy);
  vec4 clip = u.view_proj * vec4(q, 1.0);
  pix = vec2(0.0);
  if (clip.w <= 1e-6) return false;
  pix = vec2((clip.x / clip.w * 0.5 + 0.5) * size.x, (clip.y / clip.w * 0.5 + 0.5) * size.y);
  return pix.x >= 0.0 && pix.y >= 0.0 && pix.x < size.x && pix.y < size.y;
}

float tap_visibility(vec3 q, vec2 pix, float r) {
  float scene = texelFetch(g_position_depth, ivec2(uint(pix.x), uint(pix.y)), 0).w;
  if (scene <= 0.0) return 1.0;
  float delta = dot(q - u.eye.xyz, u.forward.xyz) - scene;
  if (delta > u.cone.w) return 1.0;
  return clamp((r - delta) / (2.0 * r), 0.0, 1.0);
}

float cone_visibility(vec3 p, vec3 n, vec3 l, float max_distance, float tan_half, bool across) {
  vec3 origin = p + n * kConeNormalBias;
  vec3 cu = cross(l, n);
  if (!(dot(cu, cu) > 1e-8)) cu = cross(l, abs(l.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0));
  cu = normalize(cu);
  uint points = across ? kConeRays : 1u;
  uint steps = u.size_flags.w;
  float vis = 1.0;
  for (uint i = 0u; i < steps; ++i) {
    float t = kConeStartDistance + (max_distance - kConeStartDistance) * (float(i + 1u) / float(steps));
    vec3 c = origin + l * t;
    vec2 pix;
    if (!screen_of(c, pix)) break;
    float r = max(t * tan_half, 1e-4);
    float sum = tap_visibility(c, pix, r);
    vec3 o = cu * (kConeTapOffset * r);
    for (uint k = 1u; k < points; ++k) {
      vec3 q = k == 1u ? c + o : c - o;
      float above = dot(q - origin, n);
      if (above < 0.0) q -= n * above;
      vec2 qpix;
      sum += screen_of(q, qpix) ? tap_visibility(q, qpix, r) : 1.0;
    }
    vis = min(vis, sum / float(points));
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
  Sh3Rgb radiance;
  if (mesh.box.y != 0u) {
    radiance = static_probe_radiance(p, n, (flags & kFeatureOcclusion) != 0u);
  } else {
    BoxInfo box = boxes[mesh.box.x];
    vec3 rel = p - box.center.xyz;
    vec3 t = clamp(0.5 + 0.5 * vec3(dot(rel, box.axis0.xyz), dot(rel, box.axis1.xyz), dot(rel, box.axis2.xyz)) /
                             box.half_extent.xyz, 0.0, 1.0);
    radiance = sample_atlas(mesh.box.x, t);
  }

  // irradiance_terms() = runtime::shade_probe_lit with the feature switches.
  vec3 d_premask = dominant_direction(radiance);
  // codec::sh3_extract_dominant finds no light (colour 0) when band 1 vanishes.
  vec3 band1 = vec3(-luminance709(radiance.c[3]), -luminance709(radiance.c[1]), luminance709(radiance.c[2]));
  bool has_light = dot(band1, band1) > 1e-30 && luminance709(dominant_intensity(radiance, d_premask)) > 0.0;
  Sh3Rgb lit = (flags & kFeatureMasking) != 0u ? mask_hemisphere(radiance, n) : radiance;
  vec3 d = dominant_direction(lit);
  Sh3Rgb remainder = radiance;
  float n_dot_l = max(0.0, dot(n, d));
  vec3 dominant_color = vec3(0.0);
  if ((flags & kFeatureDominant) != 0u) {
    vec3 c = dominant_intensity(lit, d) * (has_light ? 1.0 : 0.0);
    if ((flags & kFeatureDering) != 0u) c *= dering_fraction(dot(n, d_premask));
    float y[9];
    sh3_basis(d, y);
    // Masking chooses the light; the remainder is the unmasked radiance's (spec/lighting.md 5).
    for (int i = 0; i < 9; ++i) remainder.c[i] -= c * (kDominantLightNorm * y[i]);
    dominant_color = kPiF * c;
  }
  vec3 ambient = max(sh3_irradiance(remainder, n), vec3(0.0));

  vec4 lum = texelFetch(g_luminance, ip, 0);
  bool hybrid = (flags & kFeatureHybrid) != 0u && lum.z > 0.5;
  float vis_dom = 1.0;
  if ((flags & kFeatureConeDominant) != 0u && (flags & kFeatureDominant) != 0u && n_dot_l > 0.0) {
    // render::detail::dominant_cone_tan: probes alone widen the cone to the lobe's radius.
    float tan_half = hybrid ? u.cone.x : clamp(lobe_tan_half(lit), u.cone.x, u.cone_lobe.x);
    vis_dom = cone_visibility(p, n, d, u.cone.z, tan_half, true);
  }
  vec3 e = ambient + dominant_color * (n_dot_l * vis_dom);
  if (hybrid)
    e = combine_hybrid_lit(lum.xy, hybrid_cosine(mesh.box.z, n_dot_l), vis_dom, e);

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
        vis = cone_visibility(p, n, l, max_d, u.cone.y, false);
      e += ei * (ndl * vis);
    }
  }
  vec3 color = mesh.albedo.xyz * e * (1.0 / kPiF) + (lum.w > 0.5 ? mesh.emission.xyz : vec3(0.0));
  imageStore(out_image, ip, vec4(color, 1.0));
}
