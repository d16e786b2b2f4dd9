#version 450
#extension GL_GOOGLE_include_directive : require
#include "overcast_constants.glsl"
#include "vertex_luminance.glsl"
// G-buffer pass: world position, normal and hybrid vertex luminance, interpolated.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_luminance;  // base, directional (has_luminance 1)
layout(location = 3) in uint in_record;     // raw 4-byte record (has_luminance 2)

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 eye;        // xyz eye
  vec4 forward;    // xyz view direction
  uint mesh_tag;   // mesh index + 1
  uint has_luminance;  // 0 none, 1 decoded floats, 2 raw records
} pc;

layout(location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_luminance;

void main() {
  v_position = in_position;
  v_normal = in_normal;
  v_luminance = pc.has_luminance == 2u ? decode_vertex_luminance(in_record) : in_luminance;
  gl_Position = pc.view_proj * vec4(in_position, 1.0);
}
