#include "vk_compute.hpp"

#include <cstring>
#include <vector>

namespace overcast::vulkan::detail {

namespace {

// Everything the dispatch creates, released in reverse on every path out.
struct ComputeObjects {
  Context* ctx = nullptr;
  std::vector<Buffer> in;
  Buffer out;
  VkShaderModule module = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkCommandPool cmd_pool = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  ~ComputeObjects() {
    VkDevice d = ctx->device();
    ctx->wait_idle();
    if (fence != VK_NULL_HANDLE) vkDestroyFence(d, fence, nullptr);
    if (cmd_pool != VK_NULL_HANDLE) vkDestroyCommandPool(d, cmd_pool, nullptr);
    if (pool != VK_NULL_HANDLE) vkDestroyDescriptorPool(d, pool, nullptr);
    if (pipeline != VK_NULL_HANDLE) vkDestroyPipeline(d, pipeline, nullptr);
    if (layout != VK_NULL_HANDLE) vkDestroyPipelineLayout(d, layout, nullptr);
    if (set_layout != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(d, set_layout, nullptr);
    if (module != VK_NULL_HANDLE) vkDestroyShaderModule(d, module, nullptr);
    ctx->destroy(out);
    for (Buffer& b : in) ctx->destroy(b);
  }
};

Result<void> dispatch(ComputeObjects& o, std::span<const std::uint32_t> spirv,
                      std::span<const std::span<const std::byte>> inputs, std::span<std::byte> output,
                      std::span<const std::byte> push, std::uint32_t groups) {
  Context& ctx = *o.ctx;
  VkDevice dev = ctx.device();
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  for (const auto& data : inputs) {
    auto in = ctx.create_buffer(data.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, host);
    if (!in) return in.error();
    o.in.push_back(*in);
    std::memcpy(o.in.back().mapped, data.data(), data.size());
  }
  auto out = ctx.create_buffer(output.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, host);
  if (!out) return out.error();
  o.out = *out;
  const auto bindings = static_cast<std::uint32_t>(inputs.size() + 1);

  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = spirv.size_bytes();
  mi.pCode = spirv.data();
  OVERCAST_VK_TRY(vkCreateShaderModule(dev, &mi, nullptr, &o.module));
  std::vector<VkDescriptorSetLayoutBinding> b(bindings);
  for (std::uint32_t i = 0; i < bindings; ++i) {
    b[i].binding = i;
    b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    b[i].descriptorCount = 1;
    b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sl.bindingCount = bindings;
  sl.pBindings = b.data();
  OVERCAST_VK_TRY(vkCreateDescriptorSetLayout(dev, &sl, nullptr, &o.set_layout));
  const VkPushConstantRange pr{VK_SHADER_STAGE_COMPUTE_BIT, 0, static_cast<std::uint32_t>(push.size())};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &o.set_layout;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &pr;
  OVERCAST_VK_TRY(vkCreatePipelineLayout(dev, &pl, nullptr, &o.layout));
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, o.module,
              "main", nullptr};
  ci.layout = o.layout;
  OVERCAST_VK_TRY(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &o.pipeline));

  const VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, bindings};
  VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dp.maxSets = 1;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &ps;
  OVERCAST_VK_TRY(vkCreateDescriptorPool(dev, &dp, nullptr, &o.pool));
  VkDescriptorSetAllocateInfo da{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  da.descriptorPool = o.pool;
  da.descriptorSetCount = 1;
  da.pSetLayouts = &o.set_layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  OVERCAST_VK_TRY(vkAllocateDescriptorSets(dev, &da, &set));
  std::vector<VkDescriptorBufferInfo> bufs;
  for (const Buffer& in : o.in) bufs.push_back({in.buffer, 0, VK_WHOLE_SIZE});
  bufs.push_back({o.out.buffer, 0, VK_WHOLE_SIZE});
  std::vector<VkWriteDescriptorSet> w(bindings);
  for (std::uint32_t i = 0; i < bindings; ++i) {
    w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w[i].dstSet = set;
    w[i].dstBinding = i;
    w[i].descriptorCount = 1;
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = &bufs[i];
  }
  vkUpdateDescriptorSets(dev, bindings, w.data(), 0, nullptr);

  VkCommandPoolCreateInfo cp{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cp.queueFamilyIndex = ctx.queue_family();
  OVERCAST_VK_TRY(vkCreateCommandPool(dev, &cp, nullptr, &o.cmd_pool));
  VkCommandBufferAllocateInfo ca{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ca.commandPool = o.cmd_pool;
  ca.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ca.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  OVERCAST_VK_TRY(vkAllocateCommandBuffers(dev, &ca, &cmd));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  OVERCAST_VK_TRY(vkBeginCommandBuffer(cmd, &bi));
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, o.pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, o.layout, 0, 1, &set, 0, nullptr);
  vkCmdPushConstants(cmd, o.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, static_cast<std::uint32_t>(push.size()), push.data());
  vkCmdDispatch(cmd, groups, 1, 1);
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0,
                       nullptr);
  OVERCAST_VK_TRY(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  OVERCAST_VK_TRY(vkCreateFence(dev, &fi, nullptr, &o.fence));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  OVERCAST_VK_TRY(vkQueueSubmit(ctx.queue(), 1, &si, o.fence));
  OVERCAST_VK_TRY(vkWaitForFences(dev, 1, &o.fence, VK_TRUE, UINT64_MAX));
  std::memcpy(output.data(), o.out.mapped, output.size());
  return {};
}

}  // namespace

Result<void> run_compute_once(Context& ctx, std::span<const std::uint32_t> spirv,
                              std::span<const std::span<const std::byte>> inputs, std::span<std::byte> output,
                              std::span<const std::byte> push, std::uint32_t groups) {
  if (spirv.empty() || output.empty() || push.empty() || push.size() > 128 || groups == 0)
    return Error{ErrorCode::kInvalidArgument, "run_compute_once: empty shader, output or push constants"};
  for (const auto& in : inputs)
    if (in.empty()) return Error{ErrorCode::kInvalidArgument, "run_compute_once: an empty input buffer"};
  ComputeObjects o;
  o.ctx = &ctx;
  return dispatch(o, spirv, inputs, output, push, groups);
}

}  // namespace overcast::vulkan::detail
