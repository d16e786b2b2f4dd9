// The feature bits of the Vulkan frame (FrameUbo size_flags.z, shaders/frame_ubo.def), one per
// render::Features switch: the backend's own ABI with shade.comp, not part of render's interface.
// shade.comp sees them through overcast_constants.glsl, which cmake/GenerateShaderConstants.cmake
// makes from this file too; keep every line `inline constexpr <type> kName = <literal>;`.
#pragma once

#include <cstdint>

namespace overcast::vulkan {

inline constexpr std::uint32_t kFeatureMasking = 1u;
inline constexpr std::uint32_t kFeatureDominant = 2u;
inline constexpr std::uint32_t kFeatureDering = 4u;
inline constexpr std::uint32_t kFeatureOcclusion = 8u;
inline constexpr std::uint32_t kFeatureHybrid = 16u;
inline constexpr std::uint32_t kFeatureConeDominant = 32u;
inline constexpr std::uint32_t kFeatureConeDirect = 64u;

}  // namespace overcast::vulkan
