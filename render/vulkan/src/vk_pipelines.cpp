#include "vk_pipelines.hpp"

#include <array>

#include <glm/vec3.hpp>

#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/constants_shading.hpp>

namespace overcast::vulkan::detail {

namespace {

const std::uint32_t kGbufferVert[] = {
#include "gbuffer.vert.inc"
};
const std::uint32_t kGbufferFrag[] = {
#include "gbuffer.frag.inc"
};
const std::uint32_t kShadeComp[] = {
#include "shade.comp.inc"
};

Result<VkShaderModule> module(Context& ctx, const std::uint32_t* code, std::size_t bytes) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = bytes;
  ci.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  OVERCAST_VK_TRY(vkCreateShaderModule(ctx.device(), &ci, nullptr, &m));
  return m;
}

Result<void> create_render_pass(Context& ctx, Pipelines& p) {
  std::array<VkAttachmentDescription, 4> att{};
  for (int i = 0; i < 3; ++i) {
    att[i].format = kGbufferFormat;
    att[i].samples = VK_SAMPLE_COUNT_1_BIT;
    att[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[i].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[i].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[i].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[i].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[i].finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  }
  att[3] = att[0];
  att[3].format = kDepthFormat;
  att[3].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[3].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  std::array<VkAttachmentReference, 3> color{};
  for (std::uint32_t i = 0; i < 3; ++i) color[i] = {i, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth{3, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 3;
  sub.pColorAttachments = color.data();
  sub.pDepthStencilAttachment = &depth;
  std::array<VkSubpassDependency, 2> deps{};
  // Previous frame's compute reads of the G-buffer before this frame overwrites it.
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                         VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[0].srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  // G-buffer writes before the shading pass reads them.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = static_cast<std::uint32_t>(att.size());
  ci.pAttachments = att.data();
  ci.subpassCount = 1;
  ci.pSubpasses = &sub;
  ci.dependencyCount = static_cast<std::uint32_t>(deps.size());
  ci.pDependencies = deps.data();
  OVERCAST_VK_TRY(vkCreateRenderPass(ctx.device(), &ci, nullptr, &p.render_pass));
  return {};
}

Result<void> create_pipeline_objects(Context& ctx, Pipelines& p) {
  VkDevice dev = ctx.device();
  // G-buffer pipeline.
  VkPushConstantRange pr{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(GbufferPush)};
  VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  li.pushConstantRangeCount = 1;
  li.pPushConstantRanges = &pr;
  OVERCAST_VK_TRY(vkCreatePipelineLayout(dev, &li, nullptr, &p.gbuffer_layout));
  auto vs = module(ctx, kGbufferVert, sizeof(kGbufferVert));
  if (!vs) return vs.error();
  auto fs = module(ctx, kGbufferFrag, sizeof(kGbufferFrag));
  if (!fs) {
    vkDestroyShaderModule(dev, *vs, nullptr);
    return fs.error();
  }
  std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, *vs, "main", nullptr};
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, *fs, "main", nullptr};
  // Binding 3: the raw 4-byte vertex luminance records (the container's section, bound at the
  // mesh's first record), decoded in the vertex shader.
  const std::array<VkVertexInputBindingDescription, 4> bindings = {{
      {0, sizeof(glm::vec3), VK_VERTEX_INPUT_RATE_VERTEX},
      {1, sizeof(glm::vec3), VK_VERTEX_INPUT_RATE_VERTEX},
      {2, sizeof(codec::VertexLuminance), VK_VERTEX_INPUT_RATE_VERTEX},
      {3, sizeof(codec::VertexLuminanceRecord), VK_VERTEX_INPUT_RATE_VERTEX},
  }};
  const std::array<VkVertexInputAttributeDescription, 4> attrs = {{
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
      {1, 1, VK_FORMAT_R32G32B32_SFLOAT, 0},
      {2, 2, VK_FORMAT_R32G32_SFLOAT, 0},
      {3, 3, VK_FORMAT_R32_UINT, 0},
  }};
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = 4;
  vi.pVertexBindingDescriptions = bindings.data();
  vi.vertexAttributeDescriptionCount = 4;
  vi.pVertexAttributeDescriptions = attrs.data();
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = VK_TRUE;
  ds.depthWriteEnable = VK_TRUE;
  ds.depthCompareOp = VK_COMPARE_OP_LESS;
  std::array<VkPipelineColorBlendAttachmentState, 3> blend{};
  for (auto& b : blend)
    b.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 3;
  cb.pAttachments = blend.data();
  const std::array<VkDynamicState, 2> dyn = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn.data();
  VkGraphicsPipelineCreateInfo gi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gi.stageCount = 2;
  gi.pStages = stages.data();
  gi.pVertexInputState = &vi;
  gi.pInputAssemblyState = &ia;
  gi.pViewportState = &vp;
  gi.pRasterizationState = &rs;
  gi.pMultisampleState = &ms;
  gi.pDepthStencilState = &ds;
  gi.pColorBlendState = &cb;
  gi.pDynamicState = &dy;
  gi.layout = p.gbuffer_layout;
  gi.renderPass = p.render_pass;
  const VkResult gr = vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gi, nullptr, &p.gbuffer);
  vkDestroyShaderModule(dev, *vs, nullptr);
  vkDestroyShaderModule(dev, *fs, nullptr);
  if (gr != VK_SUCCESS) return Error{ErrorCode::kVulkan, detail::vk_error("vkCreateGraphicsPipelines", gr)};

  // Shading pipeline.
  std::array<VkDescriptorSetLayoutBinding, 10> b{};
  const VkDescriptorType types[10] = {
      VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,         VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
      VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
      VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
      VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,         VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
      VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,         VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  for (std::uint32_t i = 0; i < 10; ++i) {
    b[i].binding = i;
    b[i].descriptorType = types[i];
    b[i].descriptorCount = i == 4 ? kAtlasTextures : 1;
    b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dli.bindingCount = 10;
  dli.pBindings = b.data();
  OVERCAST_VK_TRY(vkCreateDescriptorSetLayout(dev, &dli, nullptr, &p.shade_set_layout));
  VkPipelineLayoutCreateInfo sli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  sli.setLayoutCount = 1;
  sli.pSetLayouts = &p.shade_set_layout;
  OVERCAST_VK_TRY(vkCreatePipelineLayout(dev, &sli, nullptr, &p.shade_layout));
  auto cs = module(ctx, kShadeComp, sizeof(kShadeComp));
  if (!cs) return cs.error();
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, *cs, "main", nullptr};
  ci.layout = p.shade_layout;
  const VkResult cr = vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &p.shade);
  vkDestroyShaderModule(dev, *cs, nullptr);
  if (cr != VK_SUCCESS) return Error{ErrorCode::kVulkan, detail::vk_error("vkCreateComputePipelines", cr)};

  const std::array<VkDescriptorPoolSize, 4> sizes = {{{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                                      {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3 + kAtlasTextures},
                                                      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4},
                                                      {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1}}};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = 1;
  dpi.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  dpi.pPoolSizes = sizes.data();
  OVERCAST_VK_TRY(vkCreateDescriptorPool(dev, &dpi, nullptr, &p.descriptor_pool));
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = p.descriptor_pool;
  dai.descriptorSetCount = 1;
  dai.pSetLayouts = &p.shade_set_layout;
  OVERCAST_VK_TRY(vkAllocateDescriptorSets(dev, &dai, &p.descriptor_set));
  return {};
}

}  // namespace

Result<void> create_pipelines(Context& ctx, Pipelines& p) {
  if (auto r = create_render_pass(ctx, p); !r) return r;
  return create_pipeline_objects(ctx, p);
}

void destroy_pipelines(Context& ctx, Pipelines& p) {
  VkDevice dev = ctx.device();
  if (p.descriptor_pool != VK_NULL_HANDLE) vkDestroyDescriptorPool(dev, p.descriptor_pool, nullptr);
  if (p.shade != VK_NULL_HANDLE) vkDestroyPipeline(dev, p.shade, nullptr);
  if (p.shade_layout != VK_NULL_HANDLE) vkDestroyPipelineLayout(dev, p.shade_layout, nullptr);
  if (p.shade_set_layout != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(dev, p.shade_set_layout, nullptr);
  if (p.gbuffer != VK_NULL_HANDLE) vkDestroyPipeline(dev, p.gbuffer, nullptr);
  if (p.gbuffer_layout != VK_NULL_HANDLE) vkDestroyPipelineLayout(dev, p.gbuffer_layout, nullptr);
  if (p.render_pass != VK_NULL_HANDLE) vkDestroyRenderPass(dev, p.render_pass, nullptr);
  p = Pipelines{};
}

}  // namespace overcast::vulkan::detail
