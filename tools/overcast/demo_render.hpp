// Rendering a bake of a glTF scene for `overcast demo`: the scene build of `overcast render`
// (render_scene.hpp: probes per pixel, hybrid vertex luminance where the bake has a stream), on
// Vulkan when a device exists, else on the CPU backend.
#pragma once

#include <string>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/renderer.hpp>

namespace overcast::tools {

struct DemoRenderResult {
  render::Image image;
  render::RenderStats stats;
  std::string fallback_reason;  ///< why the CPU backend was used ("" when Vulkan rendered)
};

/// Renders the bake written to `ovc` exactly as `overcast render` reads it (open_bake: mapped,
/// checked, not copied). backend: "auto" (Vulkan, else CPU), "vulkan" or "cpu". Errors carry the
/// file's or the renderer's message.
format::Result<DemoRenderResult> render_bake(const std::string& ovc, const baker::Scene& scene,
                                             const glm::vec3& eye, const glm::vec3& target, std::uint32_t width,
                                             std::uint32_t height, const std::string& backend);

}  // namespace overcast::tools
