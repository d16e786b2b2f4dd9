// Decoder of the 4-byte hybrid vertex luminance record (spec/records/vertex_luminance.md), the
// GLSL twin of codec::decode_vertex_luminance; constants from the generated header.
#ifndef OVERCAST_VERTEX_LUMINANCE_GLSL
#define OVERCAST_VERTEX_LUMINANCE_GLSL

// Code 0 is exactly 0; (c - bias) / codes_per_stop is exact in float, so only exp2 rounds.
float decode_luminance_log16(uint code) {
  return code == 0u ? 0.0 : exp2((float(code) - kVertexLuminanceCodeBias) / kVertexLuminanceCodesPerStop);
}

// x: base (bits 0-15), y: directional (bits 16-31).
vec2 decode_vertex_luminance(uint record) {
  const uint mask = (1u << kVertexLuminanceCodeBits) - 1u;
  return vec2(decode_luminance_log16(record & mask), decode_luminance_log16(record >> kVertexLuminanceCodeBits));
}

#endif
