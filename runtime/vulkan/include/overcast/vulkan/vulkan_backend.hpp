// The Vulkan backend: headless Vulkan 1.2, any device with a graphics+compute queue (Mesa's
// lavapipe in CI, a real GPU when present).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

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

/// Validation-layer messages (warnings and errors) seen by this process so far, with their text,
/// for tests that assert there are none.
std::vector<std::string> validation_messages();

}  // namespace overcast::vulkan
