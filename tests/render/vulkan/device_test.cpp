// Device selection and the backend's refusals: a clear error for a missing driver or index, and
// for scenes and requests it cannot render.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <overcast/vulkan/vulkan_backend.hpp>
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

TEST(VulkanDevice, SelectionErrorsAreClear) {
  auto list = list_vulkan_devices();
  if (!list) OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan driver: " << list.error().message);
  VulkanOptions o;
  o.device = static_cast<int>(list->size()) + 3;
  auto r = make_vulkan_renderer(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNoDevice);
  EXPECT_NE(r.error().message.find("requested"), std::string::npos) << r.error().message;
  ::setenv(kDeviceEnvVar, "not-a-number", 1);
  auto e = make_vulkan_renderer({});
  ::unsetenv(kDeviceEnvVar);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find(kDeviceEnvVar), std::string::npos);
  if (!list->empty() && (*list)[0].usable) {
    ::setenv(kDeviceEnvVar, "0", 1);
    auto ok = make_vulkan_renderer({});
    ::unsetenv(kDeviceEnvVar);
    ASSERT_TRUE(ok.ok()) << ok.error().message;
    EXPECT_EQ((*ok)->stats().device_name, (*list)[0].name);
  }
}

TEST(VulkanDevice, NoDriverIsAClearNoDeviceError) {
  // Point the loader at a driver manifest that does not exist: no Vulkan implementation at all.
  const char* saved_icd = std::getenv("VK_ICD_FILENAMES");
  const char* saved_drv = std::getenv("VK_DRIVER_FILES");
  const std::string keep_icd = saved_icd ? saved_icd : "", keep_drv = saved_drv ? saved_drv : "";
  ::setenv("VK_ICD_FILENAMES", "/nonexistent/overcast_icd.json", 1);
  ::setenv("VK_DRIVER_FILES", "/nonexistent/overcast_icd.json", 1);
  auto r = make_vulkan_renderer({});
  saved_icd ? ::setenv("VK_ICD_FILENAMES", keep_icd.c_str(), 1) : ::unsetenv("VK_ICD_FILENAMES");
  saved_drv ? ::setenv("VK_DRIVER_FILES", keep_drv.c_str(), 1) : ::unsetenv("VK_DRIVER_FILES");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNoDevice);
  EXPECT_FALSE(r.error().message.empty());
  std::printf("no-driver message: %s\n", r.error().message.c_str());
}

}  // namespace
}  // namespace overcast::vulkan
