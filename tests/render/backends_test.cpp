// The backend factory (overcast::backends::open_renderer), in builds with and without Vulkan:
// the choice's words, the CPU backend on request, and what auto and vulkan do when Vulkan cannot
// be had (the loader pointed at a driver manifest that does not exist, or a build without it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include <overcast/backends/open_renderer.hpp>

namespace overcast::backends {
namespace {

// Points the Vulkan loader at no driver for the life of the object.
struct NoVulkanDriver {
  std::string icd, drv;
  bool had_icd, had_drv;
  NoVulkanDriver() {
    const char* i = std::getenv("VK_ICD_FILENAMES");
    const char* d = std::getenv("VK_DRIVER_FILES");
    had_icd = i != nullptr;
    had_drv = d != nullptr;
    icd = i ? i : "";
    drv = d ? d : "";
    ::setenv("VK_ICD_FILENAMES", "/nonexistent/overcast_icd.json", 1);
    ::setenv("VK_DRIVER_FILES", "/nonexistent/overcast_icd.json", 1);
  }
  ~NoVulkanDriver() {
    had_icd ? ::setenv("VK_ICD_FILENAMES", icd.c_str(), 1) : ::unsetenv("VK_ICD_FILENAMES");
    had_drv ? ::setenv("VK_DRIVER_FILES", drv.c_str(), 1) : ::unsetenv("VK_DRIVER_FILES");
  }
  NoVulkanDriver(const NoVulkanDriver&) = delete;
  NoVulkanDriver& operator=(const NoVulkanDriver&) = delete;
};

TEST(Backends, NamesParseBackAndOthersAreRefused) {
  for (const Backend b : {Backend::kAuto, Backend::kCpu, Backend::kVulkan}) {
    auto p = parse_backend(name(b));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, b);
  }
  auto bad = parse_backend("metal");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, render::ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("metal"), std::string::npos);
  EXPECT_NE(bad.error().message.find("auto, cpu or vulkan"), std::string::npos);
  EXPECT_FALSE(parse_backend("").ok());
  EXPECT_FALSE(parse_backend("CPU").ok());
}

TEST(Backends, CpuIsTheCpuBackendWithoutAFallback) {
  BackendOptions o;
  o.backend = Backend::kCpu;
  auto r = open_renderer(o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_NE(r->renderer, nullptr);
  EXPECT_EQ(r->renderer->stats().backend, "cpu");
  EXPECT_TRUE(r->fallback_reason.empty());
}

TEST(Backends, BuildFlagMatchesTheBuild) { EXPECT_EQ(has_vulkan_backend(), OVERCAST_TEST_HAVE_VULKAN != 0); }

TEST(Backends, WithoutVulkanAutoFallsBackSayingWhyAndVulkanIsAnError) {
  const NoVulkanDriver none;
  BackendOptions o;
  auto a = open_renderer(o);  // kAuto
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_NE(a->renderer, nullptr);
  EXPECT_EQ(a->renderer->stats().backend, "cpu");
  EXPECT_FALSE(a->fallback_reason.empty());
  o.backend = Backend::kVulkan;
  auto v = open_renderer(o);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().code, render::ErrorCode::kNoDevice);
  EXPECT_EQ(v.error().message, a->fallback_reason);  // the same reason, whichever asked
  if (!has_vulkan_backend()) {
    EXPECT_NE(v.error().message.find("OVERCAST_VULKAN=OFF"), std::string::npos);
  }
}

#if OVERCAST_TEST_HAVE_VULKAN
// (Only in builds with Vulkan: without it there are no devices to index.)
TEST(Backends, AnIndexPastTheDevicesIsAnErrorNotAFallbackToAnother) {
  BackendOptions o;
  o.backend = Backend::kVulkan;
  o.device = 1000;
  auto v = open_renderer(o);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().code, render::ErrorCode::kNoDevice);
}
#endif

}  // namespace
}  // namespace overcast::backends
