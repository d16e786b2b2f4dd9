// Private: the Vulkan renderer (a G-buffer raster pass, one compute shading pass, a read-back),
// one class over three files: vk_renderer.cpp (device setup, the frame, teardown),
// vk_renderer_scene.cpp (scene resources: buffers, probes, atlas, render targets) and
// vk_renderer_frame.cpp (frame uniforms, descriptors and the recorded command buffer).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <bit>
#include <cstddef>
#include <cstring>

#include "frame.hpp"
#include <overcast/render/gpu_layout.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/render/constants_shading.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>
#include "frame_features.hpp"
#include "vk_context.hpp"
#include "vk_pipelines.hpp"

namespace overcast::vulkan::detail {

// shade.comp's FrameUbo (std140), from the one field list both include.
namespace glsl {
using vec4 = float[4];
using uvec4 = std::uint32_t[4];
using mat4 = float[16];
}  // namespace glsl
struct FrameUbo {
#define OVERCAST_FRAME_FIELD(type, name) glsl::type name;
#define OVERCAST_FRAME_ARRAY(type, name, count) glsl::type name[count];
#include "frame_ubo.def"
#undef OVERCAST_FRAME_FIELD
#undef OVERCAST_FRAME_ARRAY
};
static_assert(sizeof(FrameUbo) % 16 == 0 && offsetof(FrameUbo, triple) % 16 == 0, "std140 needs 16-byte fields");

// shade.comp's ProbeGpu (std430): the render module's device layout, which the residency's GPU
// budget and the audit count.
using render::GpuProbe;

struct MeshInfo {
  float albedo[4];
  float emission[4];
  std::uint32_t box[4];
};
struct BoxInfo {
  float center[4], axis0[4], axis1[4], axis2[4], half_extent[4];
};

struct GpuMesh {
  Buffer position, normal, luminance, index;
  std::uint32_t index_count = 0;
  bool has_luminance = false;
  bool has_records = false;         ///< hybrid luminance from the shared raw-record buffer
  VkDeviceSize records_offset = 0;  ///< of the mesh's first record in that buffer
  const void* position_in_place = nullptr;  ///< the caller's array the position buffer imports, or null (staged)
  const void* normal_in_place = nullptr;
};

inline void put3(float* dst, const glm::vec3& v, float w = 0.0f) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
  dst[3] = w;
}

inline void put_box(BoxInfo& dst, const AtlasBox& box) {
  put3(dst.center, box.center);
  put3(dst.axis0, box.axes[0]);
  put3(dst.axis1, box.axes[1]);
  put3(dst.axis2, box.axes[2]);
  put3(dst.half_extent, box.half_extent);
}

class VulkanRenderer final : public Renderer {
 public:
  explicit VulkanRenderer(std::unique_ptr<Context> ctx, bool validation) : ctx_(std::move(ctx)), validation_(validation) {}
  ~VulkanRenderer() override { release_all(); }

  Result<void> init();
  Result<void> set_scene(const Scene& scene) override;
  Result<Image> render(const RenderRequest& req) override;
  Result<void> set_atlas_box(std::size_t index, const AtlasBox& box) override;
  Result<void> update_scene(const Scene& scene, const SceneChanges& changes) override;
  RenderStats stats() const override;
  bool imports_records(const Scene& scene) const override { return records_importable(scene); }
 private:
  // The kd-tree of field_ into the node buffer (its capacity is every record).
  void write_probe_nodes();
  // update_scene's copies into device-local buffers: queued through one growing staging buffer
  // (a mapped destination is written directly), submitted by flush_staged.
  Result<void> stage_into(const Buffer& device, const void* data, std::size_t size);
  Result<void> flush_staged();
  // Host import widens the records to the import alignment at both ends; with a mapping given,
  // that widened range must lie inside it (a container section starts on a 4096-byte boundary
  // and the file is padded to 4096, so it does whenever the alignment is at most 4096).
  bool records_importable(const Scene& scene) const;
  Result<Buffer> host_buffer(const void* data, std::size_t size, VkBufferUsageFlags usage);
  Result<void> submit_and_wait();
  Result<void> create_atlas(render::detail::AtlasExtent e);
  // The atlas blocks are cached (ObjectAtlas: only boxes that moved, or all after the occlusion
  // switch, are evaluated again); the changed ones are written to the staging texels and copied
  // alone (every texel the first time). Texture k holds
  // floats 4k..4k+3 of the texel's 27 (coefficient-major RGB).
  void fill_atlas_staging(bool occlusion, bool object_shadow);
  void fill_ubo(const RenderRequest& req, const render::detail::Frame& frame);
  Result<void> create_targets(std::uint32_t w, std::uint32_t h);
  void update_descriptors();
  static VkImageMemoryBarrier image_barrier(VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
                                            VkAccessFlags dst) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.oldLayout = from;
    b.newLayout = to;
    b.srcAccessMask = src;
    b.dstAccessMask = dst;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    return b;
  }

  Result<void> record(const RenderRequest& req, const render::detail::Frame& frame);
  void release_targets();
  void release_scene();
  void release_all();

  std::unique_ptr<Context> ctx_;
  bool validation_ = false;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkSampler nearest_ = VK_NULL_HANDLE, linear_ = VK_NULL_HANDLE;
  detail::Pipelines pipes_;
  Buffer ubo_, dummy_luminance_, mesh_info_, box_info_, atlas_staging_, readback_;
  Buffer probe_info_, probe_nodes_buf_;  ///< per-pixel probe lighting: decoded probes, kd-tree nodes
  std::uint32_t probe_nodes_ = 0;
  bool probes_have_occlusion_ = false;
  Buffer records_;  ///< Scene::luminance_records, imported in place or staged
  bool records_imported_ = false;
  Buffer update_staging_;  ///< update_scene's staging, kept and grown (never per frame)
  VkDeviceSize staged_used_ = 0;
  std::vector<std::pair<VkBuffer, VkBufferCopy>> staged_copies_;
  render::SceneShape shape_;
  std::vector<GpuMesh> meshes_;
  std::array<Image2D, kAtlasTextures> atlas_{};
  render::detail::AtlasExtent atlas_extent_;
  bool atlas_whole_ = true;                  ///< the next render copies every texel (new images)
  std::vector<std::uint32_t> atlas_changed_;  ///< boxes whose block the next render copies
  std::vector<VkBufferImageCopy> atlas_regions_;  ///< record()'s scratch: the copies of each texture
  Image2D gpos_, gnrm_, glum_, depth_, out_;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  std::uint32_t width_ = 0, height_ = 0;
  bool descriptors_dirty_ = true;
  Lighting lighting_;
  ProbeField field_;   // points into lighting_.records
  ObjectAtlas object_atlas_;  // points to field_
  RenderStats stats_;
};

}  // namespace overcast::vulkan::detail
