#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <overcast/vulkan/vulkan_backend.hpp>
#include "test_scenes.hpp"  // tests/render: the scenes both backends' tests draw

namespace overcast::vulkan::test {
using namespace overcast::render;  // NOLINT: the backends implement the render module
using namespace overcast::render::test;  // NOLINT: test:: names the scenes here too

/// A Vulkan renderer with validation on, or nullptr after GTEST_SKIP when the machine has no
/// Vulkan device at all. Any other failure is a test failure.
inline std::unique_ptr<Renderer> vulkan_or_skip(bool validation = true, bool host_import = true) {
  VulkanOptions o;
  o.validation = validation;
  o.host_import = host_import;
  auto r = make_vulkan_renderer(o);
  if (!r && r.error().code == ErrorCode::kNoDevice) {
    return nullptr;
  }
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r ? std::move(*r) : nullptr;
}

/// True where a missing Vulkan device must fail the test rather than skip it: tools/test.sh sets
/// OVERCAST_REQUIRE_VULKAN=1 (it installs lavapipe), so a skip in CI is never read as a pass.
inline bool vulkan_required() {
  const char* v = std::getenv("OVERCAST_REQUIRE_VULKAN");
  return v != nullptr && std::string(v) == "1";
}

/// Skips the test with `why`, or fails it when Vulkan is required (vulkan_required()).
#define OVERCAST_SKIP_WITHOUT_VULKAN(why)                                                     \
  do {                                                                                      \
    if (::overcast::vulkan::test::vulkan_required()) {                                      \
      FAIL() << "OVERCAST_REQUIRE_VULKAN=1 but " << why;                                   \
    }                                                                                       \
    GTEST_SKIP() << why;                                                                    \
  } while (false)

#define OVERCAST_VULKAN_OR_SKIP(var, ...)                                                    \
  auto var = ::overcast::vulkan::test::vulkan_or_skip(__VA_ARGS__);                         \
  if (!var) {                                                                               \
    if (::testing::Test::HasFailure()) return;                                              \
    OVERCAST_SKIP_WITHOUT_VULKAN("no Vulkan device on this machine (install mesa-vulkan-drivers for lavapipe)"); \
  }

/// Per-pixel comparison of two renders of the same scene.
struct ImageDiff {
  double max_abs = 0.0;          ///< over pixels both hit, excluding the outliers below
  double mean_abs = 0.0;
  std::size_t outliers = 0;      ///< pixels beyond tolerance (coverage/texel-boundary flips)
  std::size_t coverage_mismatch = 0;
  std::size_t pixels = 0;
};

/// Error of a pixel: max over channels of |a - b| / (tol_abs + tol_rel * max(|a|, |b|)); a pixel is
/// within tolerance when that is <= 1.
inline ImageDiff compare(const Image& a, const Image& b, double tol_abs, double tol_rel) {
  ImageDiff d;
  d.pixels = static_cast<std::size_t>(a.width) * a.height;
  double sum = 0.0;
  std::size_t counted = 0;
  for (std::uint32_t y = 0; y < a.height; ++y)
    for (std::uint32_t x = 0; x < a.width; ++x) {
      if ((a.alpha(x, y) > 0.5f) != (b.alpha(x, y) > 0.5f)) {
        ++d.coverage_mismatch;
        continue;
      }
      const glm::vec3 pa = a.rgb(x, y), pb = b.rgb(x, y);
      double worst = 0.0, abs_err = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double e = std::abs(double(pa[c]) - pb[c]);
        abs_err = std::max(abs_err, e);
        worst = std::max(worst, e / (tol_abs + tol_rel * std::max(std::abs(pa[c]), std::abs(pb[c]))));
      }
      if (worst > 1.0) {
        ++d.outliers;
        continue;
      }
      d.max_abs = std::max(d.max_abs, abs_err);
      sum += abs_err;
      ++counted;
    }
  d.mean_abs = counted ? sum / counted : 0.0;
  return d;
}

/// Mean RGB over the pixels of a rectangle that hit geometry.
inline glm::vec3 mean_rgb(const Image& img, std::uint32_t x0, std::uint32_t y0, std::uint32_t x1, std::uint32_t y1) {
  glm::dvec3 s(0.0);
  std::size_t n = 0;
  for (std::uint32_t y = y0; y < y1; ++y)
    for (std::uint32_t x = x0; x < x1; ++x)
      if (img.alpha(x, y) > 0.5f) {
        s += glm::dvec3(img.rgb(x, y));
        ++n;
      }
  return n ? glm::vec3(s / double(n)) : glm::vec3(0.0f);
}

}  // namespace overcast::vulkan::test
