// The one place a renderer backend is chosen: `--backend auto|cpu|vulkan` of every command, the
// Python module and an engine that wants "Vulkan when there is a device, else the CPU" all call
// open_renderer. It sits above both backends (render <- vulkan <- backends) so that render builds
// without Vulkan and this module builds either way: without Vulkan, kAuto is the CPU backend and
// kVulkan a clear kNoDevice error.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <overcast/render/renderer.hpp>
#include <overcast/render/result.hpp>

namespace overcast::backends {

enum class Backend : std::uint8_t {
  kAuto,    ///< Vulkan when a usable device exists, else the CPU backend (saying why)
  kCpu,     ///< render::make_cpu_renderer()
  kVulkan,  ///< Vulkan or an error: never a silent fallback
};

/// "auto", "cpu", "vulkan".
std::string_view name(Backend backend);
/// The inverse of name(); kInvalidArgument naming the accepted words otherwise.
render::Result<Backend> parse_backend(std::string_view text);

/// Whether this build has the Vulkan backend (OVERCAST_VULKAN=ON).
bool has_vulkan_backend();

struct BackendOptions {
  Backend backend = Backend::kAuto;
  /// Vulkan device index; -1: $OVERCAST_VULKAN_DEVICE if set, else the best (vulkan::VulkanOptions).
  int device = -1;
  /// Vulkan: count the validation layer's messages (RenderStats).
  bool validation = false;
  /// Vulkan: import mapped memory with VK_EXT_external_memory_host where supported.
  bool host_import = true;
};

struct OpenedRenderer {
  std::unique_ptr<render::Renderer> renderer;
  /// Empty unless kAuto fell back to the CPU backend: why Vulkan was not used.
  std::string fallback_reason;
};

/// The renderer `options` asks for. kCpu never fails. kVulkan fails with the backend's error
/// (kNoDevice: no driver, no usable device, an index out of range, or a build without Vulkan).
/// kAuto fails never: it falls back to the CPU backend and says why in fallback_reason.
render::Result<OpenedRenderer> open_renderer(const BackendOptions& options);

}  // namespace overcast::backends
