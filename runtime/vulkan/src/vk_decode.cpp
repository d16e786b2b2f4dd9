// decode_vertex_luminance_on_device: one compute dispatch of shaders/decode_luminance.comp.
#include <cstring>

#include <overcast/vulkan/vulkan_backend.hpp>
#include "vk_context.hpp"

namespace overcast::vulkan {

namespace {

const std::uint32_t kDecodeComp[] = {
#include "decode_luminance.comp.inc"
};

// Everything the dispatch creates, released in reverse on every path out.
struct DecodeObjects {
  detail::Context* ctx = nullptr;
  detail::Buffer in, out;
  VkShaderModule module = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkCommandPool cmd_pool = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  ~DecodeObjects() {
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
    ctx->destroy(in);
  }
};

Result<void> dispatch(DecodeObjects& o, std::span<const codec::VertexLuminanceRecord> records) {
  detail::Context& ctx = *o.ctx;
  VkDevice dev = ctx.device();
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  auto in = ctx.create_buffer(records.size_bytes(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, host);
  if (!in) return in.error();
  o.in = *in;
  std::memcpy(o.in.mapped, records.data(), records.size_bytes());
  auto out = ctx.create_buffer(records.size() * 8, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, host);
  if (!out) return out.error();
  o.out = *out;

  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = sizeof(kDecodeComp);
  mi.pCode = kDecodeComp;
  OVERCAST_VK_TRY(vkCreateShaderModule(dev, &mi, nullptr, &o.module));
  VkDescriptorSetLayoutBinding b[2] = {};
  for (std::uint32_t i = 0; i < 2; ++i) {
    b[i].binding = i;
    b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    b[i].descriptorCount = 1;
    b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sl.bindingCount = 2;
  sl.pBindings = b;
  OVERCAST_VK_TRY(vkCreateDescriptorSetLayout(dev, &sl, nullptr, &o.set_layout));
  const VkPushConstantRange pr{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(std::uint32_t)};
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

  const VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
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
  const VkDescriptorBufferInfo bufs[2] = {{o.in.buffer, 0, VK_WHOLE_SIZE}, {o.out.buffer, 0, VK_WHOLE_SIZE}};
  VkWriteDescriptorSet w[2] = {};
  for (std::uint32_t i = 0; i < 2; ++i) {
    w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w[i].dstSet = set;
    w[i].dstBinding = i;
    w[i].descriptorCount = 1;
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = &bufs[i];
  }
  vkUpdateDescriptorSets(dev, 2, w, 0, nullptr);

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
  const auto count = static_cast<std::uint32_t>(records.size());
  vkCmdPushConstants(cmd, o.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(count), &count);
  vkCmdDispatch(cmd, (count + 63) / 64, 1, 1);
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
  return {};
}

}  // namespace

Result<std::vector<codec::VertexLuminance>> decode_vertex_luminance_on_device(
    std::span<const codec::VertexLuminanceRecord> records, const VulkanOptions& options) {
  if (records.size() > (std::size_t{1} << 26))
    return Error{ErrorCode::kInvalidArgument, "at most 2^26 records per decode"};
  if (records.empty()) return std::vector<codec::VertexLuminance>{};
  auto ctx = detail::Context::create(options);
  if (!ctx) return ctx.error();
  std::vector<codec::VertexLuminance> out(records.size());
  {
    DecodeObjects o;
    o.ctx = ctx->get();
    OVERCAST_TRY(dispatch(o, records));
    static_assert(sizeof(codec::VertexLuminance) == 8);
    std::memcpy(out.data(), o.out.mapped, out.size() * sizeof(codec::VertexLuminance));
  }
  return out;
}

}  // namespace overcast::vulkan
