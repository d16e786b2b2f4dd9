// Camera matrices, screen-space cone tracing and the atlas layout shared by the CPU backend and
// the Vulkan host code (which passes the same matrices to the shaders). Private to render and its
// backends (render/vulkan adds this folder to its private include path); not installed.
#pragma once

#include <cstdint>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <overcast/render/renderer.hpp>

namespace overcast::render::detail {

struct Frame {
  glm::mat4 view_proj{1.0f};  ///< world -> Vulkan clip space (depth 0..1, +y down on screen)
  glm::vec3 eye{0.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f};
  std::uint32_t width = 1, height = 1;
};

Frame make_frame(const Camera& camera, std::uint32_t width, std::uint32_t height);

/// Read access to the G-buffer's view depth (metres; <= 0 where no geometry), row-major.
struct DepthView {
  const glm::vec4* position_depth = nullptr;  ///< xyz world position, w view depth
  std::uint32_t width = 0, height = 0;
};

/// Visibility in [0, 1] of a cone of half-angle atan(tan_half) from surface point p (normal n)
/// along unit direction l, up to max_distance metres, marched against the depth buffer as a
/// height field (spec/lighting.md 14), the least visibility of its steps. `across`: a step's is
/// the mean over kConeRays points of its cross-section, the axis and 2 more kConeTapOffset of
/// its radius off it across the surface (the dominant light's wide cone); else the axis alone
/// (the narrow cone of a sun or a local light). Mirrors cone_visibility() in shade.comp step for step.
float cone_visibility(const Frame& frame, const DepthView& depth, const ConeParams& cone,
                      const glm::vec3& p, const glm::vec3& n, const glm::vec3& l,
                      float max_distance, float tan_half, bool across);

/// The dominant light's cone (spec/lighting.md 14): a pixel lit by the probes alone widens it to
/// its light lobe's angular radius, clamped to [dominant_tan_half_angle,
/// dominant_max_tan_half_angle]; a hybrid pixel, whose vertex luminance was traced at the surface
/// with its surroundings' occlusion in it, keeps dominant_tan_half_angle.
float dominant_cone_tan(const ConeParams& cone, float lobe_tan_half, bool hybrid);

/// Atlas layout: block b of B lives at texel (2 (b % kAtlasBlocksPerRow), 2 (b / kAtlasBlocksPerRow), 0).
struct AtlasExtent {
  std::uint32_t width = 2, height = 2, depth = 2;
};
AtlasExtent atlas_extent(std::size_t blocks);

}  // namespace overcast::render::detail
