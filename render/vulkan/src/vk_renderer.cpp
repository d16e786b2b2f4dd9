// The Vulkan backend: device-side setup (command pool, fence, samplers, pipelines), the frame
// (render: record, submit, read back) and teardown. Scene resources: vk_renderer_scene.cpp;
// the recorded passes: vk_renderer_frame.cpp.
#include "vk_renderer.hpp"

namespace overcast::vulkan {
namespace detail {

Result<void> VulkanRenderer::init() {
  VkDevice dev = ctx_->device();
  VkFormatProperties fp{};
  vkGetPhysicalDeviceFormatProperties(ctx_->physical(), kGbufferFormat, &fp);
  const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT |
                                    VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT | VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
  if ((fp.optimalTilingFeatures & need) != need)
    return Error{ErrorCode::kNoDevice, ctx_->device_name() + " cannot render, filter and store RGBA32F images"};

  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = ctx_->queue_family();
  OVERCAST_VK_TRY(vkCreateCommandPool(dev, &pi, nullptr, &pool_));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  OVERCAST_VK_TRY(vkAllocateCommandBuffers(dev, &ai, &cmd_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  OVERCAST_VK_TRY(vkCreateFence(dev, &fi, nullptr, &fence_));

  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = VK_FILTER_NEAREST;
  si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  si.maxLod = 0.0f;
  OVERCAST_VK_TRY(vkCreateSampler(dev, &si, nullptr, &nearest_));
  si.magFilter = si.minFilter = VK_FILTER_LINEAR;
  OVERCAST_VK_TRY(vkCreateSampler(dev, &si, nullptr, &linear_));

  if (auto r = detail::create_pipelines(*ctx_, pipes_); !r) return r;
  auto ubo = ctx_->create_buffer(sizeof(FrameUbo), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!ubo) return ubo.error();
  ubo_ = *ubo;
  stats_.backend = "vulkan";
  stats_.device_name = ctx_->device_name();
  stats_.upload_path = "none";
  return {};
}

Result<Image> VulkanRenderer::render(const RenderRequest& req) {
  OVERCAST_TRY(validate_request(req));
  if (mesh_info_.buffer == VK_NULL_HANDLE) return Error{ErrorCode::kInvalidArgument, "render before set_scene"};
  if (req.width != width_ || req.height != height_) {
    ctx_->wait_idle();
    OVERCAST_TRY(create_targets(req.width, req.height));
  }
  if (descriptors_dirty_) update_descriptors();
  const render::detail::Frame frame = render::detail::make_frame(req.camera, req.width, req.height);
  fill_atlas_staging(req.features.occlusion, req.features.object_shadow);
  fill_ubo(req, frame);

  const auto start = std::chrono::steady_clock::now();
  OVERCAST_TRY(record(req, frame));
  OVERCAST_TRY(submit_and_wait());
  stats_.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  Image img;
  img.width = req.width;
  img.height = req.height;
  img.rgba.resize(static_cast<std::size_t>(req.width) * req.height * 4);
  std::memcpy(img.rgba.data(), readback_.mapped, img.rgba.size() * sizeof(float));
  return img;
}

Result<void> VulkanRenderer::set_atlas_box(std::size_t index, const AtlasBox& box) {
  if (auto ok = object_atlas_.set_box(index, box); !ok) return ok;
  // The box table is host-coherent and the last frame has finished (render waits for it).
  put_box(static_cast<BoxInfo*>(box_info_.mapped)[index], box);
  return {};
}

RenderStats VulkanRenderer::stats() const {
  RenderStats s = stats_;
  s.validation_messages = validation_ ? validation_messages().size() : 0;
  return s;
}

Result<void> VulkanRenderer::submit_and_wait() {
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  OVERCAST_VK_TRY(vkResetFences(ctx_->device(), 1, &fence_));
  OVERCAST_VK_TRY(vkQueueSubmit(ctx_->queue(), 1, &si, fence_));
  OVERCAST_VK_TRY(vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX));
  return {};
}

void VulkanRenderer::release_targets() {
  VkDevice dev = ctx_->device();
  if (framebuffer_ != VK_NULL_HANDLE) vkDestroyFramebuffer(dev, framebuffer_, nullptr);
  framebuffer_ = VK_NULL_HANDLE;
  for (Image2D* img : {&gpos_, &gnrm_, &glum_, &depth_, &out_}) ctx_->destroy(*img);
  ctx_->destroy(readback_);
  width_ = height_ = 0;
}

void VulkanRenderer::release_scene() {
  for (GpuMesh& g : meshes_)
    for (Buffer* b : {&g.position, &g.normal, &g.luminance, &g.index}) ctx_->destroy(*b);
  meshes_.clear();
  ctx_->destroy(records_);
  ctx_->destroy(mesh_info_);
  ctx_->destroy(box_info_);
  ctx_->destroy(probe_info_);
  ctx_->destroy(probe_nodes_buf_);
  ctx_->destroy(dummy_luminance_);
  for (auto& img : atlas_) ctx_->destroy(img);
  ctx_->destroy(atlas_staging_);
}

void VulkanRenderer::release_all() {
  if (!ctx_ || ctx_->device() == VK_NULL_HANDLE) return;
  VkDevice dev = ctx_->device();
  ctx_->wait_idle();
  release_scene();
  release_targets();
  ctx_->destroy(update_staging_);
  ctx_->destroy(ubo_);
  detail::destroy_pipelines(*ctx_, pipes_);
  if (nearest_ != VK_NULL_HANDLE) vkDestroySampler(dev, nearest_, nullptr);
  if (linear_ != VK_NULL_HANDLE) vkDestroySampler(dev, linear_, nullptr);
  if (fence_ != VK_NULL_HANDLE) vkDestroyFence(dev, fence_, nullptr);
  if (pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(dev, pool_, nullptr);
}

}  // namespace detail

Result<std::unique_ptr<Renderer>> make_vulkan_renderer(const VulkanOptions& options) {
  auto ctx = detail::Context::create(options);
  if (!ctx) return ctx.error();
  auto r = std::make_unique<detail::VulkanRenderer>(std::move(*ctx), options.validation);
  OVERCAST_TRY(r->init());
  return std::unique_ptr<Renderer>(std::move(r));
}

Result<std::unique_ptr<Renderer>> make_vulkan_renderer(const ExternalDevice& device, const VulkanOptions& options) {
  auto ctx = detail::Context::adopt(device, options);
  if (!ctx) return ctx.error();
  auto r = std::make_unique<detail::VulkanRenderer>(std::move(*ctx), false);
  OVERCAST_TRY(r->init());
  return std::unique_ptr<Renderer>(std::move(r));
}

}  // namespace overcast::vulkan
