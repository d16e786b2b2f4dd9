#version 450
// G-buffer pass: world position, normal and hybrid vertex luminance, interpolated.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_luminance;  // base, directional

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 eye;        // xyz eye
  vec4 forward;    // xyz view direction
  uint mesh_tag;   // mesh index + 1
  uint has_luminance;
} pc;

layout(location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_luminance;

void main() {
  v_position = in_position;
  v_normal = in_normal;
  v_luminance = in_luminance;
  gl_Position = pc.view_proj * vec4(in_position, 1.0);
}
