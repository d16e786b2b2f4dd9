#include "vk_context.hpp"

#include <cstdlib>
#include <cstring>
#include <mutex>

namespace overcast::vulkan {

namespace {

std::mutex g_messages_mutex;
std::vector<std::string> g_messages;  // validation warnings and errors of this process

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* /*user*/) {
  if ((severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) != 0) {
    const std::lock_guard<std::mutex> lock(g_messages_mutex);
    g_messages.emplace_back(data != nullptr && data->pMessage != nullptr ? data->pMessage : "(no message)");
  }
  return VK_FALSE;
}

const char* type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

int type_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

bool has_extension(VkPhysicalDevice pd, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> ext(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, ext.data());
  for (const auto& e : ext)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// Whether queue family `family` of pd exists and can draw and dispatch.
bool graphics_compute(VkPhysicalDevice pd, std::uint32_t family) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> fam(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, fam.data());
  const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  return family < n && (fam[family].queueFlags & need) == need;
}

// A queue family that can draw and dispatch, or -1.
int graphics_compute_family(VkPhysicalDevice pd) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  for (std::uint32_t i = 0; i < n; ++i)
    if (graphics_compute(pd, i)) return static_cast<int>(i);
  return -1;
}

bool layer_available(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

Result<VkInstance> create_instance(bool validation) {
  std::uint32_t api = 0;
  if (vkEnumerateInstanceVersion(&api) != VK_SUCCESS || api < VK_API_VERSION_1_2)
    return Error{ErrorCode::kNoDevice, "the Vulkan loader does not support Vulkan 1.2"};
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "overcast";
  app.apiVersion = VK_API_VERSION_1_2;
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  if (validation) {
    if (!layer_available(layer))
      return Error{ErrorCode::kNoDevice, "validation requested but VK_LAYER_KHRONOS_validation is not installed"};
    ci.enabledLayerCount = 1;
    ci.ppEnabledLayerNames = &layer;
    ci.enabledExtensionCount = 1;
    ci.ppEnabledExtensionNames = &ext;
  }
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    return Error{ErrorCode::kNoDevice, "no Vulkan driver is installed (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER)"};
  if (r != VK_SUCCESS) return Error{ErrorCode::kNoDevice, detail::vk_error("vkCreateInstance", r)};
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(instance, &n, pds.data());
  pds.resize(n);
  return pds;
}

VulkanDeviceInfo describe(VkPhysicalDevice pd, int index) {
  VkPhysicalDeviceProperties p{};
  vkGetPhysicalDeviceProperties(pd, &p);
  VulkanDeviceInfo info;
  info.index = index;
  info.name = p.deviceName;
  info.type = type_name(p.deviceType);
  info.api_version = p.apiVersion;
  info.usable = p.apiVersion >= VK_API_VERSION_1_2 && graphics_compute_family(pd) >= 0;
  info.external_memory_host = has_extension(pd, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
  return info;
}

}  // namespace

std::vector<std::string> validation_messages() {
  const std::lock_guard<std::mutex> lock(g_messages_mutex);
  return g_messages;
}

Result<std::vector<VulkanDeviceInfo>> list_vulkan_devices() {
  auto instance = create_instance(false);
  if (!instance) return instance.error();
  std::vector<VulkanDeviceInfo> out;
  const auto pds = physical_devices(*instance);
  for (std::size_t i = 0; i < pds.size(); ++i) out.push_back(describe(pds[i], static_cast<int>(i)));
  vkDestroyInstance(*instance, nullptr);
  return out;
}

namespace detail {

std::string vk_error(const char* call, VkResult r) {
  return std::string(call) + " failed with VkResult " + std::to_string(static_cast<int>(r));
}

Result<std::unique_ptr<Context>> Context::create(const VulkanOptions& options) {
  std::unique_ptr<Context> ctx(new Context());
  auto instance = create_instance(options.validation);
  if (!instance) return instance.error();
  ctx->instance_ = *instance;
  if (options.validation) {
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = on_validation_message;
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx->instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create_messenger == nullptr) return Error{ErrorCode::kVulkan, "vkCreateDebugUtilsMessengerEXT is unavailable"};
    OVERCAST_VK_TRY(create_messenger(ctx->instance_, &mi, nullptr, &ctx->messenger_));
  }

  const auto pds = physical_devices(ctx->instance_);
  std::vector<VulkanDeviceInfo> infos;
  for (std::size_t i = 0; i < pds.size(); ++i) infos.push_back(describe(pds[i], static_cast<int>(i)));
  if (infos.empty()) return Error{ErrorCode::kNoDevice, "no Vulkan device found (is mesa-vulkan-drivers installed?)"};

  int index = options.device;
  if (index < 0) {
    if (const char* env = std::getenv(kDeviceEnvVar); env != nullptr && *env != '\0') {
      char* end = nullptr;
      const long v = std::strtol(env, &end, 10);
      if (end == env || *end != '\0' || v < 0)
        return Error{ErrorCode::kNoDevice, std::string(kDeviceEnvVar) + "='" + env + "' is not a device index"};
      index = static_cast<int>(v);
    }
  }
  if (index >= static_cast<int>(infos.size()))
    return Error{ErrorCode::kNoDevice, "Vulkan device " + std::to_string(index) + " requested but only " +
                                           std::to_string(infos.size()) + " found"};
  if (index >= 0 && !infos[static_cast<std::size_t>(index)].usable)
    return Error{ErrorCode::kNoDevice, "Vulkan device " + std::to_string(index) + " (" +
                                           infos[static_cast<std::size_t>(index)].name +
                                           ") lacks Vulkan 1.2 or a graphics+compute queue"};
  if (index < 0) {
    int best_rank = 99;
    for (const auto& info : infos) {
      if (!info.usable) continue;
      VkPhysicalDeviceProperties p{};
      vkGetPhysicalDeviceProperties(pds[static_cast<std::size_t>(info.index)], &p);
      if (type_rank(p.deviceType) < best_rank) {
        best_rank = type_rank(p.deviceType);
        index = info.index;
      }
    }
    if (index < 0) return Error{ErrorCode::kNoDevice, "no Vulkan device supports Vulkan 1.2 with a graphics+compute queue"};
  }
  ctx->physical_ = pds[static_cast<std::size_t>(index)];
  vkGetPhysicalDeviceProperties(ctx->physical_, &ctx->props_);
  vkGetPhysicalDeviceMemoryProperties(ctx->physical_, &ctx->mem_props_);
  ctx->device_name_ = ctx->props_.deviceName;
  ctx->queue_family_ = static_cast<std::uint32_t>(graphics_compute_family(ctx->physical_));
  ctx->host_import_ = options.host_import && infos[static_cast<std::size_t>(index)].external_memory_host;

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = ctx->queue_family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  const char* ext = VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME;
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  if (ctx->host_import_) {
    di.enabledExtensionCount = 1;
    di.ppEnabledExtensionNames = &ext;
  }
  OVERCAST_VK_TRY(vkCreateDevice(ctx->physical_, &di, nullptr, &ctx->device_));
  vkGetDeviceQueue(ctx->device_, ctx->queue_family_, 0, &ctx->queue_);
  ctx->init_host_import();
  return ctx;
}

Result<std::unique_ptr<Context>> Context::adopt(const ExternalDevice& ext, const VulkanOptions& options) {
  if (ext.instance == VK_NULL_HANDLE || ext.physical_device == VK_NULL_HANDLE || ext.device == VK_NULL_HANDLE ||
      ext.queue == VK_NULL_HANDLE) {
    return Error{ErrorCode::kNoDevice, "external Vulkan device: instance, physical_device, device and queue must all be set"};
  }
  std::unique_ptr<Context> ctx(new Context());
  ctx->owned_ = false;
  ctx->instance_ = ext.instance;
  ctx->physical_ = ext.physical_device;
  ctx->device_ = ext.device;
  ctx->queue_ = ext.queue;
  ctx->queue_family_ = ext.queue_family;
  vkGetPhysicalDeviceProperties(ctx->physical_, &ctx->props_);
  vkGetPhysicalDeviceMemoryProperties(ctx->physical_, &ctx->mem_props_);
  ctx->device_name_ = ctx->props_.deviceName;
  if (ctx->props_.apiVersion < VK_API_VERSION_1_2) {
    return Error{ErrorCode::kNoDevice, "external Vulkan device " + ctx->device_name_ + " lacks Vulkan 1.2"};
  }
  if (!graphics_compute(ctx->physical_, ext.queue_family)) {
    return Error{ErrorCode::kNoDevice, "external Vulkan device " + ctx->device_name_ + ": queue family " +
                                           std::to_string(ext.queue_family) + " cannot do graphics and compute"};
  }
  ctx->host_import_ = options.host_import && ext.external_memory_host_enabled &&
                      has_extension(ctx->physical_, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
  ctx->init_host_import();
  return ctx;
}

void Context::wait_idle() const {
  if (queue_ != VK_NULL_HANDLE) vkQueueWaitIdle(queue_);
}

void Context::init_host_import() {
  if (host_import_) {
    VkPhysicalDeviceExternalMemoryHostPropertiesEXT hp{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &hp;
    vkGetPhysicalDeviceProperties2(physical_, &p2);
    import_alignment_ = hp.minImportedHostPointerAlignment;
    get_host_pointer_props_ = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
        vkGetDeviceProcAddr(device_, "vkGetMemoryHostPointerPropertiesEXT"));
    if (get_host_pointer_props_ == nullptr) host_import_ = false;
  }
}

Context::~Context() {
  if (!owned_) {  // the caller's device: our work finished, theirs untouched
    wait_idle();
    return;
  }
  if (device_ != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy != nullptr) destroy(instance_, messenger_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

Result<std::uint32_t> Context::memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const {
  for (std::uint32_t i = 0; i < mem_props_.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (mem_props_.memoryTypes[i].propertyFlags & want) == want) return i;
  return Error{ErrorCode::kVulkan, "no memory type with the required properties"};
}

namespace {

// An exclusive buffer of `size` bytes (next: the create info's pNext) into `buffer`, and the
// memory it needs.
Result<VkMemoryRequirements> create_buffer_handle(VkDevice device, VkDeviceSize size, VkBufferUsageFlags usage,
                                                  const void* next, VkBuffer& buffer) {
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.pNext = next;
  bi.size = size;
  bi.usage = usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  OVERCAST_VK_TRY(vkCreateBuffer(device, &bi, nullptr, &buffer));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, buffer, &req);
  return req;
}

// vkAllocateMemory of `size` bytes of memory type `type` (next: the allocate info's pNext) into
// `memory`; `what` names the call in the error. Passes on the error of a type not found.
Result<void> allocate_memory(VkDevice device, VkDeviceSize size, const Result<std::uint32_t>& type, const void* next,
                             const char* what, VkDeviceMemory& memory) {
  if (!type) return type.error();
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.pNext = next;
  ai.allocationSize = size;
  ai.memoryTypeIndex = *type;
  if (const VkResult r = vkAllocateMemory(device, &ai, nullptr, &memory); r != VK_SUCCESS) {
    return Error{ErrorCode::kVulkan, vk_error(what, r)};
  }
  return {};
}

}  // namespace

Result<Buffer> Context::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, VkMemoryPropertyFlags props) {
  Buffer b;
  b.size = size;
  OVERCAST_TRY_ASSIGN(const VkMemoryRequirements req, create_buffer_handle(device_, size, usage, nullptr, b.buffer));
  const auto type = memory_type(req.memoryTypeBits, props);
  if (auto m = allocate_memory(device_, req.size, type, nullptr, "vkAllocateMemory", b.memory); !m) {
    destroy(b);
    return m.error();
  }
  OVERCAST_VK_TRY(vkBindBufferMemory(device_, b.buffer, b.memory, 0));
  if (props & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) OVERCAST_VK_TRY(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

Result<Buffer> Context::import_host(const void* data, VkDeviceSize size, VkBufferUsageFlags usage) {
  if (!host_import_) return Error{ErrorCode::kVulkan, "host import unavailable"};
  const auto addr = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t base = addr & ~static_cast<std::uintptr_t>(import_alignment_ - 1);
  const std::uintptr_t end = (addr + size + import_alignment_ - 1) & ~static_cast<std::uintptr_t>(import_alignment_ - 1);
  // The widened range stays inside the pages that hold the caller's data, which the process owns.
  void* host = reinterpret_cast<void*>(base);  // NOLINT(performance-no-int-to-ptr): the page-aligned start of the caller's pages
  Buffer b;
  b.size = end - base;
  b.offset = addr - base;
  VkMemoryHostPointerPropertiesEXT hp{VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT};
  OVERCAST_VK_TRY(get_host_pointer_props_(device_, VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT, host, &hp));
  VkExternalMemoryBufferCreateInfo ext{VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO};
  ext.handleTypes = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
  OVERCAST_TRY_ASSIGN(const VkMemoryRequirements req, create_buffer_handle(device_, b.size, usage, &ext, b.buffer));
  auto type = memory_type(req.memoryTypeBits & hp.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT);
  if (!type || req.size > b.size) {
    destroy(b);
    return Error{ErrorCode::kVulkan, "host memory cannot back this buffer"};
  }
  VkImportMemoryHostPointerInfoEXT imp{VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT};
  imp.handleType = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
  imp.pHostPointer = host;
  if (auto m = allocate_memory(device_, b.size, type, &imp, "vkAllocateMemory(import host pointer)", b.memory); !m) {
    destroy(b);
    return m.error();
  }
  OVERCAST_VK_TRY(vkBindBufferMemory(device_, b.buffer, b.memory, 0));
  return b;
}

void Context::destroy(Buffer& b) {
  if (b.buffer != VK_NULL_HANDLE) vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory != VK_NULL_HANDLE) vkFreeMemory(device_, b.memory, nullptr);
  b = Buffer{};
}

Result<Image2D> Context::create_image(VkImageType type, VkFormat format, VkExtent3D extent, VkImageUsageFlags usage,
                                      VkImageAspectFlags aspect) {
  Image2D img;
  VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ii.imageType = type;
  ii.format = format;
  ii.extent = extent;
  ii.mipLevels = 1;
  ii.arrayLayers = 1;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = usage;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  OVERCAST_VK_TRY(vkCreateImage(device_, &ii, nullptr, &img.image));
  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(device_, img.image, &req);
  auto mt = memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (!mt) mt = memory_type(req.memoryTypeBits, 0);
  if (auto m = allocate_memory(device_, req.size, mt, nullptr, "vkAllocateMemory(image)", img.memory); !m) {
    destroy(img);
    return m.error();
  }
  OVERCAST_VK_TRY(vkBindImageMemory(device_, img.image, img.memory, 0));
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = img.image;
  vi.viewType = type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D : VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  OVERCAST_VK_TRY(vkCreateImageView(device_, &vi, nullptr, &img.view));
  return img;
}

void Context::destroy(Image2D& i) {
  if (i.view != VK_NULL_HANDLE) vkDestroyImageView(device_, i.view, nullptr);
  if (i.image != VK_NULL_HANDLE) vkDestroyImage(device_, i.image, nullptr);
  if (i.memory != VK_NULL_HANDLE) vkFreeMemory(device_, i.memory, nullptr);
  i = Image2D{};
}

}  // namespace detail
}  // namespace overcast::vulkan
