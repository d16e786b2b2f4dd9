// The Vulkan backend inside an engine's own Vulkan device: the caller creates the instance, the
// device and the queue, overcast creates its resources on them and destroys those (and only
// those) when the renderer goes.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>

#include <overcast/vulkan/vulkan_backend.hpp>

namespace overcast::vulkan {

/// An engine's Vulkan objects, borrowed. Requirements (checked, kNoDevice with the reason when one
/// fails): every handle set; the physical device supports Vulkan 1.2 and `queue_family` can do
/// graphics and compute; `queue` is queue 0..n of that family on `device`; `device` was created
/// from `physical_device` of `instance` with API version 1.2 or later. They must outlive the
/// renderer. Threads: the renderer records and submits on `queue` from the thread that calls it and
/// waits for its own fence; Vulkan requires the caller not to use `queue` from another thread
/// during those calls (submit from one render thread, or serialise). The renderer never waits on
/// the whole device (vkQueueWaitIdle on `queue` only) and never destroys what it did not create.
struct ExternalDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queue_family = 0;
  /// The caller enabled VK_EXT_external_memory_host on `device`: mapped vertex luminance records
  /// are then imported in place (when VulkanOptions::host_import), else staged.
  bool external_memory_host_enabled = false;
};

/// The Vulkan renderer on the caller's device. VulkanOptions::device and ::validation are not used
/// (the caller chose the device and the instance's layers); host_import is.
Result<std::unique_ptr<Renderer>> make_vulkan_renderer(const ExternalDevice& device, const VulkanOptions& options = {});

}  // namespace overcast::vulkan
