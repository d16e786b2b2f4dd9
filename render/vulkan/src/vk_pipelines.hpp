// Render pass, pipelines and descriptor layout of the Vulkan backend (private).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

#include "vk_context.hpp"

namespace overcast::vulkan::detail {

inline constexpr VkFormat kGbufferFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

// Mirrors the G-buffer shaders' push constants.
struct GbufferPush {
  float view_proj[16];
  float eye[4];
  float forward[4];
  std::uint32_t mesh_tag;
  std::uint32_t has_luminance;  ///< 0 none, 1 decoded floats (binding 2), 2 raw records (binding 3)
};

struct Pipelines {
  VkRenderPass render_pass = VK_NULL_HANDLE;  ///< G-buffer: 3 RGBA32F colour + D32 depth
  VkPipelineLayout gbuffer_layout = VK_NULL_HANDLE, shade_layout = VK_NULL_HANDLE;
  VkPipeline gbuffer = VK_NULL_HANDLE, shade = VK_NULL_HANDLE;
  VkDescriptorSetLayout shade_set_layout = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool = VK_NULL_HANDLE;
  VkDescriptorSet descriptor_set = VK_NULL_HANDLE;  ///< the shading pass's one set
};

/// Creates everything in `p` from the embedded SPIR-V; on failure `p` holds what was created
/// (destroy_pipelines releases it).
Result<void> create_pipelines(Context& ctx, Pipelines& p);
void destroy_pipelines(Context& ctx, Pipelines& p);

}  // namespace overcast::vulkan::detail
