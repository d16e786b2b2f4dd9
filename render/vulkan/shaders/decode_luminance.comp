#version 450
#extension GL_GOOGLE_include_directive : require
// Decodes raw vertex luminance records with the very function the G-buffer vertex shader uses,
// so a test can hold the GLSL decoder to codec::decode_vertex_luminance record by record.
#include "overcast_constants.glsl"
#include "vertex_luminance.glsl"

layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer Records { uint records[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Decoded { vec2 decoded[]; };
layout(push_constant) uniform Push { uint count; } pc;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i < pc.count) decoded[i] = decode_vertex_luminance(records[i]);
}
