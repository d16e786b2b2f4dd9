// The Vulkan renderer's frame: the uniform block, descriptor sets and the recorded command
// buffer (G-buffer raster pass, shading dispatch, read-back copy).
#include "vk_renderer.hpp"

namespace overcast::vulkan {
namespace detail {

void VulkanRenderer::fill_ubo(const RenderRequest& req, const render::detail::Frame& frame) {
  auto* u = static_cast<FrameUbo*>(ubo_.mapped);
  std::memcpy(u->view_proj, &frame.view_proj[0][0], sizeof(u->view_proj));
  put3(u->eye, frame.eye);
  put3(u->forward, frame.forward);
  put3(u->background, req.background);
  const Features& f = req.features;
  const std::uint32_t flags = (f.masking ? kFeatureMasking : 0u) | (f.dominant ? kFeatureDominant : 0u) |
                              (f.dering ? kFeatureDering : 0u) | (f.occlusion ? kFeatureOcclusion : 0u) |
                              (f.hybrid ? kFeatureHybrid : 0u) |
                              (f.cone_dominant ? kFeatureConeDominant : 0u) | (f.cone_direct ? kFeatureConeDirect : 0u);
  u->probe_info[0] = probe_nodes_;
  u->probe_info[1] = probes_have_occlusion_ ? 1u : 0u;
  std::memcpy(&u->probe_info[2], &lighting_.records.normal_bias, sizeof(float));
  u->size_flags[0] = req.width;
  u->size_flags[1] = req.height;
  u->size_flags[2] = flags;
  u->size_flags[3] = req.cone.steps;
  u->cone[0] = req.cone.dominant_tan_half_angle;
  u->cone[1] = req.cone.direct_tan_half_angle;
  u->cone[2] = req.cone.max_distance;
  u->cone[3] = req.cone.thickness;
  u->cone_lobe[0] = req.cone.dominant_max_tan_half_angle;
  u->cone_lobe[1] = u->cone_lobe[2] = u->cone_lobe[3] = 0.0f;
  const DirectLight& d = lighting_.direct;
  put3(u->direct_dir, d.direction, static_cast<float>(static_cast<std::uint32_t>(d.kind)));
  put3(u->direct_pos, d.position);
  put3(u->direct_irr, d.irradiance);
  put3(u->atlas_extent, glm::vec3(static_cast<float>(atlas_extent_.width), static_cast<float>(atlas_extent_.height),
                                  static_cast<float>(atlas_extent_.depth)));
  const TripleMaskTable& t = triple_mask_table();
  for (std::size_t k = 0; k < 9; ++k)
    for (std::size_t i = 0; i < 9; ++i)
      for (std::size_t j = 0; j < 4; ++j) u->triple[k * 9 + i][j] = t[k][i][j];
}

void VulkanRenderer::update_descriptors() {
  const VkDescriptorBufferInfo ubo{ubo_.buffer, 0, sizeof(FrameUbo)};
  const VkDescriptorImageInfo g[3] = {{nearest_, gpos_.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                      {nearest_, gnrm_.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                      {nearest_, glum_.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
  VkDescriptorImageInfo atlas[kAtlasTextures];
  for (std::size_t k = 0; k < kAtlasTextures; ++k) atlas[k] = {linear_, atlas_[k].view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  const VkDescriptorBufferInfo meshes{mesh_info_.buffer, 0, VK_WHOLE_SIZE};
  const VkDescriptorBufferInfo boxes{box_info_.buffer, 0, VK_WHOLE_SIZE};
  const VkDescriptorImageInfo out{VK_NULL_HANDLE, out_.view, VK_IMAGE_LAYOUT_GENERAL};
  const VkDescriptorBufferInfo probes{probe_info_.buffer, 0, VK_WHOLE_SIZE};
  const VkDescriptorBufferInfo nodes{probe_nodes_buf_.buffer, 0, VK_WHOLE_SIZE};
  std::array<VkWriteDescriptorSet, 10> w{};
  for (std::uint32_t i = 0; i < 10; ++i) {
    w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w[i].dstSet = pipes_.descriptor_set;
    w[i].dstBinding = i;
    w[i].descriptorCount = 1;
  }
  w[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[0].pBufferInfo = &ubo;
  for (std::uint32_t i = 1; i <= 3; ++i) {
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w[i].pImageInfo = &g[i - 1];
  }
  w[4].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w[4].descriptorCount = kAtlasTextures;
  w[4].pImageInfo = atlas;
  w[5].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[5].pBufferInfo = &meshes;
  w[6].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[6].pBufferInfo = &boxes;
  w[7].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  w[7].pImageInfo = &out;
  w[8].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[8].pBufferInfo = &probes;
  w[9].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[9].pBufferInfo = &nodes;
  vkUpdateDescriptorSets(ctx_->device(), 10, w.data(), 0, nullptr);
  descriptors_dirty_ = false;
}

Result<void> VulkanRenderer::record(const RenderRequest& req, const render::detail::Frame& frame) {
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  OVERCAST_VK_TRY(vkResetCommandBuffer(cmd_, 0));
  OVERCAST_VK_TRY(vkBeginCommandBuffer(cmd_, &bi));

  // Atlas upload (the previous frame's reads finished: we waited on its fence): every texel into
  // new images, then only the blocks that changed, into images that keep the rest.
  if (atlas_whole_ || !atlas_changed_.empty()) {
    std::array<VkImageMemoryBarrier, kAtlasTextures> to_dst{}, to_read{};
    const VkImageLayout from = atlas_whole_ ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    for (std::size_t k = 0; k < kAtlasTextures; ++k) {
      to_dst[k] = image_barrier(atlas_[k].image, from, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                atlas_whole_ ? 0 : VK_ACCESS_SHADER_READ_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
      to_read[k] = image_barrier(atlas_[k].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT);
    }
    vkCmdPipelineBarrier(cmd_, atlas_whole_ ? VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, kAtlasTextures, to_dst.data());
    const VkDeviceSize texels = static_cast<VkDeviceSize>(atlas_extent_.width) * atlas_extent_.height * atlas_extent_.depth;
    atlas_regions_.clear();
    if (atlas_whole_) {
      VkBufferImageCopy c{};
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {atlas_extent_.width, atlas_extent_.height, atlas_extent_.depth};
      atlas_regions_.push_back(c);
    } else {
      for (std::uint32_t b : atlas_changed_) {
        const std::uint32_t bx = (b % kAtlasBlocksPerRow) * kAtlasBlockTexels, by = (b / kAtlasBlocksPerRow) * kAtlasBlockTexels;
        VkBufferImageCopy c{};
        c.bufferOffset = (bx + static_cast<VkDeviceSize>(atlas_extent_.width) * by) * 16;
        c.bufferRowLength = atlas_extent_.width;
        c.bufferImageHeight = atlas_extent_.height;
        c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        c.imageOffset = {static_cast<std::int32_t>(bx), static_cast<std::int32_t>(by), 0};
        c.imageExtent = {kAtlasBlockTexels, kAtlasBlockTexels, kAtlasBlockTexels};
        atlas_regions_.push_back(c);
      }
    }
    const std::size_t regions = atlas_regions_.size();
    for (std::size_t k = 0; k < kAtlasTextures; ++k) {
      for (std::size_t r = 0; r < regions; ++r) {
        VkBufferImageCopy c = atlas_regions_[r];
        c.bufferOffset += k * texels * 16;
        atlas_regions_.push_back(c);
      }
      vkCmdCopyBufferToImage(cmd_, atlas_staging_.buffer, atlas_[k].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                             static_cast<std::uint32_t>(regions), atlas_regions_.data() + regions * (k + 1));
    }
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0,
                         nullptr, kAtlasTextures, to_read.data());
    atlas_whole_ = false;
  }

  // G-buffer pass.
  std::array<VkClearValue, 4> clear{};
  clear[3].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = pipes_.render_pass;
  rp.framebuffer = framebuffer_;
  rp.renderArea = {{0, 0}, {req.width, req.height}};
  rp.clearValueCount = 4;
  rp.pClearValues = clear.data();
  vkCmdBeginRenderPass(cmd_, &rp, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes_.gbuffer);
  const VkViewport viewport{0.0f, 0.0f, static_cast<float>(req.width), static_cast<float>(req.height), 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {req.width, req.height}};
  vkCmdSetViewport(cmd_, 0, 1, &viewport);
  vkCmdSetScissor(cmd_, 0, 1, &scissor);
  GbufferPush push{};
  std::memcpy(push.view_proj, &frame.view_proj[0][0], sizeof(push.view_proj));
  put3(push.eye, frame.eye);
  put3(push.forward, frame.forward);
  for (std::size_t m = 0; m < meshes_.size(); ++m) {
    const GpuMesh& g = meshes_[m];
    if (g.index_count == 0) continue;
    push.mesh_tag = static_cast<std::uint32_t>(m + 1);
    push.has_luminance = g.has_luminance ? 1u : (g.has_records ? 2u : 0u);
    vkCmdPushConstants(cmd_, pipes_.gbuffer_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(push), &push);
    const Buffer& lum = g.has_luminance ? g.luminance : dummy_luminance_;
    const VkBuffer rec = g.has_records ? records_.buffer : dummy_luminance_.buffer;
    const VkDeviceSize rec_off = g.has_records ? g.records_offset : dummy_luminance_.offset;
    const VkBuffer vbs[4] = {g.position.buffer, g.normal.buffer, lum.buffer, rec};
    const VkDeviceSize offs[4] = {g.position.offset, g.normal.offset, lum.offset, rec_off};
    vkCmdBindVertexBuffers(cmd_, 0, 4, vbs, offs);
    vkCmdBindIndexBuffer(cmd_, g.index.buffer, g.index.offset, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd_, g.index_count, 1, 0, 0, 0);
  }
  vkCmdEndRenderPass(cmd_);

  // Shading pass.
  const VkImageMemoryBarrier out_general = image_barrier(out_.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                                                         VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &out_general);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipes_.shade);
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipes_.shade_layout, 0, 1, &pipes_.descriptor_set, 0, nullptr);
  vkCmdDispatch(cmd_, (req.width + 7) / 8, (req.height + 7) / 8, 1);
  const VkImageMemoryBarrier out_src = image_barrier(out_.image, VK_IMAGE_LAYOUT_GENERAL,
                                                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_SHADER_WRITE_BIT,
                                                     VK_ACCESS_TRANSFER_READ_BIT);
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &out_src);
  VkBufferImageCopy c{};
  c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  c.imageExtent = {req.width, req.height, 1};
  vkCmdCopyImageToBuffer(cmd_, out_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.buffer, 1, &c);
  VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  host.srcQueueFamilyIndex = host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.buffer = readback_.buffer;
  host.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &host, 0, nullptr);
  OVERCAST_VK_TRY(vkEndCommandBuffer(cmd_));
  return {};
}

}  // namespace detail

}  // namespace overcast::vulkan
