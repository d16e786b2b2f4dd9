// The Vulkan backend inside an engine's device (external_device.hpp). The test plays the engine:
// it creates the instance (with the validation layer and a messenger of its own), the device (with
// VK_EXT_external_memory_host when the device has it) and takes queue 0. A renderer on them renders
// the showcase exactly as a renderer that owns its device does; once destroyed, it has left the
// device usable and, by the validation layer's report at vkDestroyDevice, no object behind.
#include <gtest/gtest.h>

#include <vulkan/vulkan.h>

#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <overcast/vulkan/external_device.hpp>
#include "test_scenes.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

std::mutex g_mu;
std::vector<std::string> g_engine_messages;  // what the engine's own messenger saw

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  const std::lock_guard<std::mutex> lock(g_mu);
  g_engine_messages.emplace_back(data != nullptr && data->pMessage != nullptr ? data->pMessage : "(none)");
  return VK_FALSE;
}

bool has_layer(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool has_device_extension(VkPhysicalDevice pd, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> ext(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, ext.data());
  for (const auto& e : ext)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// The engine's Vulkan objects: what it made, it destroys.
struct Engine {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  ExternalDevice ext;
  bool validation = false;

  // false when the machine has no usable Vulkan 1.2 device.
  bool create() {
    validation = has_layer("VK_LAYER_KHRONOS_validation");
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "engine";
    app.apiVersion = VK_API_VERSION_1_2;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* debug = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    if (validation) {
      ci.enabledLayerCount = 1;
      ci.ppEnabledLayerNames = &layer;
      ci.enabledExtensionCount = 1;
      ci.ppEnabledExtensionNames = &debug;
    }
    if (vkCreateInstance(&ci, nullptr, &instance) != VK_SUCCESS) return false;
    if (validation) {
      VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
      mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
      mi.pfnUserCallback = on_message;
      auto make = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
      EXPECT_NE(make, nullptr);
      if (make != nullptr) {
        EXPECT_EQ(make(instance, &mi, nullptr, &messenger), VK_SUCCESS);
      }
    }
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> pds(n);
    vkEnumeratePhysicalDevices(instance, &n, pds.data());
    for (VkPhysicalDevice pd : pds) {
      VkPhysicalDeviceProperties p{};
      vkGetPhysicalDeviceProperties(pd, &p);
      if (p.apiVersion < VK_API_VERSION_1_2) continue;
      std::uint32_t nf = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(pd, &nf, nullptr);
      std::vector<VkQueueFamilyProperties> fam(nf);
      vkGetPhysicalDeviceQueueFamilyProperties(pd, &nf, fam.data());
      for (std::uint32_t f = 0; f < nf; ++f) {
        if ((fam[f].queueFlags & VK_QUEUE_GRAPHICS_BIT) == 0 || (fam[f].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) continue;
        ext.physical_device = pd;
        ext.queue_family = f;
        break;
      }
      if (ext.physical_device != VK_NULL_HANDLE) break;
    }
    if (ext.physical_device == VK_NULL_HANDLE) return false;
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qi.queueFamilyIndex = ext.queue_family;
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;
    const char* host = VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME;
    ext.external_memory_host_enabled = has_device_extension(ext.physical_device, host);
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    if (ext.external_memory_host_enabled) {
      di.enabledExtensionCount = 1;
      di.ppEnabledExtensionNames = &host;
    }
    if (vkCreateDevice(ext.physical_device, &di, nullptr, &ext.device) != VK_SUCCESS) return false;
    vkGetDeviceQueue(ext.device, ext.queue_family, 0, &ext.queue);
    ext.instance = instance;
    return true;
  }

  ~Engine() {
    if (ext.device != VK_NULL_HANDLE) vkDestroyDevice(ext.device, nullptr);  // the layer reports leftovers here
    if (messenger != VK_NULL_HANDLE) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy != nullptr) destroy(instance, messenger, nullptr);
    }
    if (instance != VK_NULL_HANDLE) vkDestroyInstance(instance, nullptr);
  }
};

Image render_showcase(Renderer& r) {
  const Scene scene = test::showcase_scene();
  auto ok = r.set_scene(scene);
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  auto img = r.render(test::showcase_request(96, 72));
  EXPECT_TRUE(img.ok()) << img.error().message;
  return img ? *img : Image{};
}

TEST(ExternalDevice, RendersAsItsOwnDeviceDoesAndLeavesTheEnginesDeviceClean) {
  std::vector<float> own_rgba;
  {
    OVERCAST_VULKAN_OR_SKIP(own, /*validation=*/false);
    own_rgba = render_showcase(*own).rgba;
  }
  {
    Engine engine;
    ASSERT_TRUE(engine.create()) << "a Vulkan 1.2 device serves the backend but not the engine";
    {
      auto r = make_vulkan_renderer(engine.ext);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const Image img = render_showcase(**r);
      ASSERT_EQ(img.rgba.size(), own_rgba.size());
      EXPECT_EQ(std::memcmp(img.rgba.data(), own_rgba.data(), own_rgba.size() * sizeof(float)), 0);
      const RenderStats st = (*r)->stats();
      EXPECT_EQ(st.backend, "vulkan");
      // A second frame at another size re-creates the targets (a queue wait, not a device wait).
      auto again = (*r)->render(test::showcase_request(64, 48));
      EXPECT_TRUE(again.ok()) << again.error().message;
    }
    // The engine's device still works after the renderer is gone.
    EXPECT_EQ(vkDeviceWaitIdle(engine.ext.device), VK_SUCCESS);
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 256;
    bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    VkBuffer b = VK_NULL_HANDLE;
    EXPECT_EQ(vkCreateBuffer(engine.ext.device, &bi, nullptr, &b), VK_SUCCESS);
    vkDestroyBuffer(engine.ext.device, b, nullptr);
    EXPECT_TRUE(engine.validation || !test::vulkan_required()) << "tools/bootstrap.sh installs the validation layer";
  }
  // vkDestroyDevice ran: an object the renderer left behind is a validation error.
  const std::lock_guard<std::mutex> lock(g_mu);
  EXPECT_TRUE(g_engine_messages.empty()) << g_engine_messages.size() << " messages, first: " << g_engine_messages.front();
}

TEST(ExternalDevice, IncompleteOrUnfitDevicesAreRefused) {
  auto none = make_vulkan_renderer(ExternalDevice{});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::kNoDevice);
  EXPECT_NE(none.error().message.find("must all be set"), std::string::npos) << none.error().message;
  Engine engine;
  if (!engine.create()) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan 1.2 device on this machine");
  ExternalDevice bad = engine.ext;
  bad.queue_family = 1000;
  auto r = make_vulkan_renderer(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNoDevice);
  EXPECT_NE(r.error().message.find("queue family 1000"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace overcast::vulkan
