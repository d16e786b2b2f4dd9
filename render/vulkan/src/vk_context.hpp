// Instance, device and memory helpers of the Vulkan backend (private).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

#include <overcast/vulkan/external_device.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>

namespace overcast::vulkan {
// The backend implements the render module's interface: its types are used unqualified here.
using namespace overcast::render;  // NOLINT(google-build-using-namespace)
}  // namespace overcast::vulkan

namespace overcast::vulkan::detail {

std::string vk_error(const char* call, VkResult r);
#define OVERCAST_VK_TRY(call)                                                    \
  do {                                                                           \
    const VkResult overcast_vk_r = (call);                                       \
    if (overcast_vk_r != VK_SUCCESS)                                             \
      return ::overcast::vulkan::Error{::overcast::vulkan::ErrorCode::kVulkan,   \
                                       ::overcast::vulkan::detail::vk_error(#call, overcast_vk_r)}; \
  } while (0)

/// A buffer with its own memory. `mapped` is set for host-visible memory.
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  VkDeviceSize offset = 0;  ///< where the caller's data starts (host import rounds down to a page)
  void* mapped = nullptr;
};

struct Image2D {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

class Context {
 public:
  static Result<std::unique_ptr<Context>> create(const VulkanOptions& options);
  /// On the caller's objects (external_device.hpp): nothing of theirs is destroyed by ~Context.
  static Result<std::unique_ptr<Context>> adopt(const ExternalDevice& device, const VulkanOptions& options);
  /// Waits until the queue this context submits to is idle (never the whole device: with an
  /// adopted device other queues belong to the engine).
  void wait_idle() const;
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkDevice device() const { return device_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  const std::string& device_name() const { return device_name_; }
  bool host_import() const { return host_import_; }
  VkDeviceSize host_import_alignment() const { return import_alignment_; }
  const VkPhysicalDeviceProperties& properties() const { return props_; }

  Result<std::uint32_t> memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const;
  Result<Buffer> create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, VkMemoryPropertyFlags props);
  /// Wraps caller memory [data, data + size) without copying (VK_EXT_external_memory_host). The
  /// range is widened to the import alignment; Buffer::offset is where `data` starts.
  Result<Buffer> import_host(const void* data, VkDeviceSize size, VkBufferUsageFlags usage);
  void destroy(Buffer& b);
  Result<Image2D> create_image(VkImageType type, VkFormat format, VkExtent3D extent, VkImageUsageFlags usage,
                               VkImageAspectFlags aspect);
  void destroy(Image2D& i);

 private:
  Context() = default;
  void init_host_import();  // the import alignment and entry point, or host_import_ off
  bool owned_ = true;  // false: adopt()ed, the device and instance are the caller's
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkPhysicalDeviceProperties props_{};
  VkPhysicalDeviceMemoryProperties mem_props_{};
  std::string device_name_;
  bool host_import_ = false;
  VkDeviceSize import_alignment_ = 4096;
  PFN_vkGetMemoryHostPointerPropertiesEXT get_host_pointer_props_ = nullptr;
};

}  // namespace overcast::vulkan::detail
