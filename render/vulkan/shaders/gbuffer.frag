#version 450
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 eye;
  vec4 forward;
  uint mesh_tag;
  uint has_luminance;
} pc;

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_luminance;

layout(location = 0) out vec4 out_position_depth;  // xyz world, w view depth (0: empty)
layout(location = 1) out vec4 out_normal_mesh;     // xyz normal, w mesh index + 1 (0: empty)
layout(location = 2) out vec4 out_luminance;       // base, directional, has, front face

void main() {
  vec3 n = normalize(v_normal);
  bool front = dot(n, pc.eye.xyz - v_position) >= 0.0;
  if (!front) n = -n;  // two-sided: face the viewer
  out_position_depth = vec4(v_position, dot(v_position - pc.eye.xyz, pc.forward.xyz));
  out_normal_mesh = vec4(n, float(pc.mesh_tag));
  out_luminance = vec4(v_luminance, pc.has_luminance != 0u ? 1.0 : 0.0, front ? 1.0 : 0.0);  // w: the front face
}
