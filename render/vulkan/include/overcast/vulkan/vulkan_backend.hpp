// The Vulkan backend: headless Vulkan 1.2, any device with a graphics+compute queue (Mesa's
// lavapipe in CI, a real GPU when present).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/result.hpp>

namespace overcast::vulkan {

// The renderer interface and its error type belong to the render module; the Vulkan backend
// implements them.
using render::Error;
using render::ErrorCode;
using render::Renderer;
using render::Result;

/// Environment variable naming the device index when VulkanOptions::device is -1.
inline constexpr const char* kDeviceEnvVar = "OVERCAST_VULKAN_DEVICE";

struct VulkanOptions {
  /// Index into list_vulkan_devices(); -1: $OVERCAST_VULKAN_DEVICE if set, else the first
  /// discrete GPU, then integrated, then any (lavapipe).
  int device = -1;
  /// Enable VK_LAYER_KHRONOS_validation and count its warnings and errors (RenderStats).
  bool validation = false;
  /// Import caller memory with VK_EXT_external_memory_host where supported; false forces the
  /// staging-copy path (benchmarks compare the two).
  bool host_import = true;
};

struct VulkanDeviceInfo {
  int index = 0;
  std::string name;
  std::string type;  ///< "discrete", "integrated", "virtual", "cpu", "other"
  std::uint32_t api_version = 0;
  bool usable = false;  ///< Vulkan >= 1.2 with a graphics+compute queue
  bool external_memory_host = false;
};

/// Devices the loader reports; kNoDevice when there is no Vulkan driver at all.
Result<std::vector<VulkanDeviceInfo>> list_vulkan_devices();

/// Creates the Vulkan renderer; kNoDevice (with the reason) when no usable device exists or the
/// requested index is out of range.
Result<std::unique_ptr<Renderer>> make_vulkan_renderer(const VulkanOptions& options = {});

/// Decodes `records` on the device with the shaders' GLSL decoder (shaders/vertex_luminance.glsl,
/// the function the G-buffer vertex shader applies to mapped records), in one compute dispatch.
/// For tests and diagnostics that hold it to codec::decode_vertex_luminance. At most 2^26 records.
Result<std::vector<codec::VertexLuminance>> decode_vertex_luminance_on_device(
    std::span<const codec::VertexLuminanceRecord> records, const VulkanOptions& options = {});

/// The shading model's steps as the shaders run them (shaders/shading_steps.comp), for tests that
/// hold each to its C++ counterpart. The value is the step's number in the shader.
enum class ShadingStep : std::uint32_t {
  kIrradiance = 0,         ///< codec::sh3_irradiance(radiance, v)
  kDominantDirection = 1,  ///< codec::sh3_dominant_direction(radiance)
  kDominantIntensity = 2,  ///< codec::sh3_dominant_intensity(radiance, v)
  kLobeTanHalf = 3,        ///< render::lobe_tan_half(radiance), in x
  kDeringFraction = 4,     ///< render::dering_fraction(a), in x
  kHybridCosine = 5,       ///< codec::hybrid_cosine(record version b, a), in x
  kCombineHybrid = 6,      ///< render::combine_hybrid_lit({c[0].x, c[0].y}, a, b, v)
  kOcclusionVisibility = 7,  ///< codec::occlusion_visibility(a, b), in x
  kMaskHemisphere = 8,     ///< codec::sh3_mask_hemisphere(radiance, v).c[b]
};

/// One case of a step: its inputs, each step reading the ones its line above names.
struct ShadingStepCase {
  codec::Sh3Rgb radiance;
  glm::vec3 v{0.0f, 0.0f, 1.0f};
  float a = 0.0f, b = 0.0f;
};

/// Runs `step` on every case in one compute dispatch; result i is case i's (unused lanes 0). At
/// most 2^24 cases.
Result<std::vector<glm::vec4>> run_shading_step_on_device(ShadingStep step, std::span<const ShadingStepCase> cases,
                                                         const VulkanOptions& options = {});

/// Validation-layer messages (warnings and errors) seen by this process so far, with their text,
/// for tests that assert there are none.
std::vector<std::string> validation_messages();

}  // namespace overcast::vulkan
