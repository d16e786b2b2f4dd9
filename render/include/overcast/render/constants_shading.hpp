// Constants of the shading model shared by the CPU reference and the shaders. The shaders see
// them through the header cmake/GenerateShaderConstants.cmake generates from this file (and from
// codec/include/overcast/codec/constants_*.hpp), so the two backends cannot drift.
// Keep every line in the form `inline constexpr <type> kName = <literal or expression>;`.
#pragma once

#include <cstdint>

namespace overcast::render {

// The dominant light's constants are the codec's (constants_probe_sh.hpp: kDominantLightNorm and
// the least-squares weights), so the shaders and the CPU backend extract the same light.

// Runtime deringing uses the codec's curve: smoothstep(kRuntimeDeringCosLo, kRuntimeDeringCosHi,
// dot(n, d_premask)) from codec/constants_probe_sh.hpp.

// The static lookup's bias (runtime::kStaticNormalBias, runtime::static_normal_bias) reaches the
// shaders in metres through the frame's probe_info, not as a constant.
/// The runtime's probe weights (runtime/lighting.hpp, checked equal there): neighbours used,
/// orientation floor, and the weight sum below which the nearest probe alone is used.
inline constexpr std::uint32_t kProbeNeighborsUsed = 10u;
inline constexpr float kProbeOrientationFloor = 0.2f;
inline constexpr float kProbeMinWeightSum = 1e-6f;
/// The static lookup interpolates at this fraction of its bias off the surface and tests
/// occlusion from the whole bias (runtime::kStaticLookupFraction, checked equal there).
inline constexpr float kStaticLookupFraction = 0.25f;

/// Cone tracing: the first sample is this many metres along the cone axis, the surface point is
/// pushed this far along its normal first (avoids self-intersection with the own depth).
inline constexpr float kConeStartDistance = 0.02f;
inline constexpr float kConeNormalBias = 0.01f;
/// Each step of the dominant light's cone samples its cross-section at kConeRays points: the axis
/// and 2 more this fraction of its radius off it across the surface (+-u, u perpendicular to the
/// cone and the normal), each tested as the axis is; the step's visibility is their mean, the
/// cone's the least of its steps', so a thin upright occluder on the axis (a pillar) hides the
/// part of the cone it covers, not all of it (spec/lighting.md 14).
inline constexpr std::uint32_t kConeRays = 3u;
inline constexpr float kConeTapOffset = 0.7f;
/// The light lobe's angular radius (IrradianceTerms::lobe_tan_half) from the SH3 basis's band-0
/// and band-1 constants Y0 = 1 / (2 sqrt(pi)) and Y1 = sqrt(3 / (4 pi)); a lobe flatter than a
/// hemisphere reads as kLobeTanFlat.
inline constexpr float kShY0 = 0.282094792f;
inline constexpr float kShY1 = 0.488602512f;
inline constexpr float kLobeTanFlat = 1.0e4f;

/// Texels per atlas block edge (2x2x2 blocks, spec/lighting.md 11), and blocks per atlas row.
inline constexpr std::uint32_t kAtlasBlockTexels = 2u;
inline constexpr std::uint32_t kAtlasBlocksPerRow = 256u;
/// RGBA textures holding the 27 SH3 RGB floats of a texel (7 x 4 = 28, the last unused).
inline constexpr std::uint32_t kAtlasTextures = 7u;

}  // namespace overcast::render
