// The probe residency on the Vulkan backend: the renderer's pool (render::ProbeResidency) renders
// on the GPU as on the CPU backend, and what a free slot holds never reaches a Vulkan pixel either
// (the shader walks the kd-tree built over valid probes only).
#include <gtest/gtest.h>

#include <cstring>

#include <overcast/render/residency.hpp>
#include "residency_level.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

TEST(ResidencyVulkan, ThePoolRendersAsOnTheCpuAndNoFreeSlotIsRead) {
  OVERCAST_VULKAN_OR_SKIP(gpu, /*validation=*/true);
  const format::BakeData d = render::test::level(true);
  const auto bytes = render::test::write(d);
  auto world = render::test::open(bytes);
  ResidencyOptions o;
  o.slot_probes = 20;
  o.budget_bytes = 12 * ProbeResidency::slot_bytes(20);  // 6 of the World's cells
  ResidencyOptions other = o;
  other.poison = -7.0e4f;
  auto a = ProbeResidency::create(*world, o);
  auto b = ProbeResidency::create(*world, other);
  ASSERT_TRUE(a.ok() && b.ok());
  const glm::vec3 camera(6.0f, 1.0f, 6.0f);
  world->update_all();
  world->wait_idle();
  (*a)->sync(*world, camera);
  (*b)->sync(*world, camera);
  ASSERT_EQ((*a)->stats().cells_mirrored, 6u);
  RenderRequest req = render::test::view({8.0f, 0.0f, 8.0f});
  req.camera.eye = {8.0f, 14.0f, 20.0f};
  const Image on_gpu = render::test::render((*a)->records(), req, gpu.get());
  const Image poisoned = render::test::render((*b)->records(), req, gpu.get());
  ASSERT_EQ(on_gpu.rgba.size(), poisoned.rgba.size());
  EXPECT_EQ(std::memcmp(on_gpu.rgba.data(), poisoned.rgba.data(), on_gpu.rgba.size() * sizeof(float)), 0);
  const Image on_cpu = render::test::render((*a)->records(), req);
  const test::ImageDiff diff = test::compare(on_gpu, on_cpu, 1e-5, 1e-3);
  EXPECT_LE(diff.outliers, on_gpu.rgba.size() / 4 / 1000) << "pixels beyond 1e-3 of the CPU backend";
  EXPECT_EQ(diff.coverage_mismatch, 0u);
  EXPECT_EQ(validation_messages().size(), 0u) << (validation_messages().empty() ? "" : validation_messages()[0]);
}

// update_scene on Vulkan (host import on and off: moved meshes are rewritten in place or copied
// through the update staging buffer) renders exactly what a fresh set_scene does, frame by frame;
// and the probe buffers it allocates are the residency's pool bytes, to the byte.
TEST(ResidencyVulkan, UpdateSceneRendersAsTheWholeSceneAndAllocatesThePool) {
  for (const bool import : {true, false}) {
    VulkanOptions vo;
    vo.validation = true;
    vo.host_import = import;
    auto gpu = make_vulkan_renderer(vo);
    if (!gpu) GTEST_SKIP() << gpu.error().message;
    const auto fresh = [&]() -> std::unique_ptr<Renderer> {
      auto r = make_vulkan_renderer(vo);
      return r ? std::move(*r) : nullptr;
    };
    EXPECT_EQ(render::test::expect_incremental_equals_whole(**gpu, fresh), 8) << "import " << import;
    // The caller's atlas blocks, uploaded block by block as they change.
    auto given = fresh();
    ASSERT_NE(given, nullptr);
    EXPECT_EQ(render::test::expect_incremental_equals_whole(*given, fresh, /*given_blocks=*/true), 8) << "import " << import;
    EXPECT_EQ(given->stats().atlas_evaluations, 0u);
    // The probe buffers hold a GpuProbe and a kd-tree node per pool probe: 9 slots of 16.
    EXPECT_EQ((*gpu)->stats().probe_device_bytes, 9 * ProbeResidency::slot_bytes(16));
    EXPECT_EQ((*gpu)->stats().atlas_device_bytes, gpu_atlas_bytes(1));
    EXPECT_EQ(validation_messages().size(), 0u) << (validation_messages().empty() ? "" : validation_messages()[0]);
  }
}

}  // namespace
}  // namespace overcast::vulkan
