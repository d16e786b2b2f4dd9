// Vertex luminance record version 1 constants shared with the shaders. One `inline constexpr`
// per line, literal values only: a CMake script turns these lines into a GLSL header.
// Meaning of each value: spec/records/vertex_luminance.md.
#pragma once

#include <cstdint>

namespace overcast::codec {

inline constexpr std::uint32_t kVertexLuminanceCodeBits = 16;
inline constexpr std::uint32_t kVertexLuminanceMaxCode = 65535u;
inline constexpr float kVertexLuminanceCodeBias = 32768.0f;
inline constexpr float kVertexLuminanceCodesPerStop = 2048.0f;
inline constexpr float kVertexLuminanceMin = 1.52639543e-05f;
inline constexpr float kVertexLuminanceMax = 65513.82f;
inline constexpr float kVertexLuminanceChromaEpsilon = 1e-6f;
inline constexpr float kVertexLuminanceWeightR = 0.2126f;
inline constexpr float kVertexLuminanceWeightG = 0.7152f;
inline constexpr float kVertexLuminanceWeightB = 0.0722f;

}  // namespace overcast::codec
