// Occlusion record version 1 constants shared with the shaders. One `inline constexpr` per line,
// literal values only: a CMake script turns these lines into a GLSL header.
// Meaning of each value: spec/records/occlusion.md.
#pragma once

#include <cstdint>

namespace overcast::codec {

inline constexpr std::uint32_t kOcclusionSfBits = 16;
inline constexpr std::uint32_t kOcclusionSfPoints = 131072;
inline constexpr std::uint32_t kOcclusionRotationBits = 6;
inline constexpr std::uint32_t kOcclusionDepthBits = 7;
inline constexpr std::uint32_t kOcclusionDepthMaxCode = 127;
inline constexpr float kOcclusionDepthLogStops = 10.0f;
inline constexpr std::uint32_t kOcclusionSfGoldenFrac32 = 2654435769u;
inline constexpr std::uint32_t kOcclusionSfGoldenFracLo32 = 2135587862u;
inline constexpr float kOcclusionSfPhiScale = 1.46291807926715968e-9f;
inline constexpr float kOcclusionRotationStep = 0.0245436926061702597f;
inline constexpr float kOcclusionVisibilityBias = 0.1f;
inline constexpr float kOcclusionVisibilityWidth = 0.2f;

}  // namespace overcast::codec
