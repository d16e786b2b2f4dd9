// The Vulkan renderer's scene resources: meshes, luminance records (imported in place or
// staged), probes, the object atlas and the render targets.
#include "vk_renderer.hpp"

namespace overcast::vulkan {
namespace detail {

Result<void> VulkanRenderer::set_scene(const Scene& scene) {
  if (auto ok = validate_scene(scene); !ok) return ok;
  ctx_->wait_idle();
  release_scene();
  const auto start = std::chrono::steady_clock::now();
  lighting_ = scene.lighting;
  field_ = ProbeField(lighting_.records);
  object_atlas_.reset(lighting_, field_);
  bool all_imported = true;
  std::uint64_t bytes = 0;
  std::vector<std::pair<Buffer, Buffer>> copies;  // staging -> device, recorded in one submit
  auto upload = [&](const void* data, std::size_t size, VkBufferUsageFlags usage, bool may_import = true,
                    bool* imported = nullptr) -> Result<Buffer> {
    bytes += size;
    if (imported) *imported = false;
    if (may_import && ctx_->host_import()) {
      auto b = ctx_->import_host(data, size, usage);
      if (b) {
        if (imported) *imported = true;
        return b;
      }
    }
    all_imported = false;
    auto staging = ctx_->create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                       VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (!staging) return staging.error();
    std::memcpy(staging->mapped, data, size);
    auto device = ctx_->create_buffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!device) {
      ctx_->destroy(*staging);
      return device.error();
    }
    copies.emplace_back(*staging, *device);
    return *device;
  };
  // The raw vertex luminance records, once for all meshes (each binds it at its first record):
  // imported in place when the widened range stays inside the caller's mapping.
  bool records_used = false;
  // (A mesh without vertices may name an empty record range: nothing to upload then.)
  for (const Mesh& mesh : scene.meshes)
    records_used |= mesh.luminance_first != Mesh::kNoRecords && !mesh.positions.empty();
  stats_.luminance_path = "none";
  if (records_used) {
    bool imported = false;
    auto r = upload(scene.luminance_records.data(), scene.luminance_records.size_bytes(),
                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                    records_importable(scene), &imported);
    if (!r) return r.error();
    records_ = *r;
    stats_.luminance_path = imported ? "host-import" : "staging";
  }
  for (const Mesh& mesh : scene.meshes) {
    GpuMesh g;
    if (!mesh.indices.empty()) {
      g.index_count = static_cast<std::uint32_t>(mesh.indices.size());
      auto p = upload(mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
      if (!p) return p.error();
      g.position = *p;
      auto n = upload(mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
      if (!n) return n.error();
      g.normal = *n;
      if (!mesh.vertex_luminance.empty()) {
        static_assert(sizeof(codec::VertexLuminance) == 8);
        auto l = upload(mesh.vertex_luminance.data(), mesh.vertex_luminance.size() * sizeof(codec::VertexLuminance),
                        VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        if (!l) return l.error();
        g.luminance = *l;
        g.has_luminance = true;
      } else if (mesh.luminance_first != Mesh::kNoRecords && records_.buffer != VK_NULL_HANDLE) {
        g.records_offset = records_.offset + mesh.luminance_first * sizeof(codec::VertexLuminanceRecord);
        g.has_records = true;
      }
      auto i = upload(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
      if (!i) return i.error();
      g.index = *i;
    }
    meshes_.push_back(g);
  }
  // Meshes without vertex luminance read zeros: the stride is pipeline state, so the zero
  // buffer must cover the largest such mesh (a shorter one would be read out of bounds).
  // The same zeros serve binding 3 (4-byte records) for meshes without records.
  std::size_t max_vertices = 1;
  for (const Mesh& mesh : scene.meshes) max_vertices = std::max(max_vertices, mesh.positions.size());
  const std::size_t zero_bytes = max_vertices * sizeof(codec::VertexLuminance);
  auto zeros = ctx_->create_buffer(zero_bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!zeros) return zeros.error();
  dummy_luminance_ = *zeros;
  std::memset(dummy_luminance_.mapped, 0, zero_bytes);
  if (!copies.empty()) {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    OVERCAST_VK_TRY(vkResetCommandBuffer(cmd_, 0));
    OVERCAST_VK_TRY(vkBeginCommandBuffer(cmd_, &bi));
    for (auto& [src, dst] : copies) {
      const VkBufferCopy region{0, 0, src.size};
      vkCmdCopyBuffer(cmd_, src.buffer, dst.buffer, 1, &region);
    }
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_INDEX_READ_BIT;
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 1, &mb, 0,
                         nullptr, 0, nullptr);
    OVERCAST_VK_TRY(vkEndCommandBuffer(cmd_));
    if (auto r = submit_and_wait(); !r) return r;
    for (auto& c : copies) ctx_->destroy(c.first);
  }

  // Per-mesh and per-box tables for the shading pass (small; always staged through host memory).
  std::vector<MeshInfo> mi(std::max<std::size_t>(scene.meshes.size(), 1));
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    put3(mi[m].albedo, scene.meshes[m].albedo, 1.0f);
    mi[m].box[0] = scene.meshes[m].atlas_box;
    mi[m].box[1] = scene.meshes[m].per_pixel_probes ? 1u : 0u;
    mi[m].box[2] = scene.meshes[m].luminance_version;
  }
  // Per-pixel probe lighting: the decoded probes and the runtime's kd-tree over them.
  const ProbeField& field = field_;
  const ProbeRecords& rec = lighting_.records;
  std::vector<ProbeGpu> pg(std::max<std::size_t>(rec.positions.size(), 1));
  for (std::size_t i = 0; i < rec.positions.size(); ++i) {
    ProbeGpu& g = pg[i];
    for (int a = 0; a < 3; ++a) g.position[a] = rec.positions[i].position[a];
    const codec::Sh3Rgb sh = codec::decode_probe_sh(rec.sh[i]);
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) g.sh[3 * k + c] = sh.c[k][c];
    if (!rec.occlusion.empty()) {
      const codec::OcclusionFit fit = codec::decode_occlusion(rec.occlusion[i], rec.occlusion_max_distance);
      for (int a = 0; a < 3; ++a) {
        g.primary[a] = fit.primary[a];
        g.secondary[a] = fit.secondary[a];
      }
      for (int d = 0; d < 6; ++d) g.depth[d] = fit.depth[d];
    }
  }
  std::vector<glm::vec4> nodes(std::max<std::size_t>(field.index().nodes().size(), 1));
  for (std::size_t i = 0; i < field.index().nodes().size(); ++i) {
    const auto& nd = field.index().nodes()[i];
    nodes[i] = glm::vec4(nd.pos[0], nd.pos[1], nd.pos[2], std::bit_cast<float>(nd.probe_axis));
  }
  probe_nodes_ = static_cast<std::uint32_t>(field.index().nodes().size());
  probes_have_occlusion_ = !rec.occlusion.empty();
  auto probe_buf = host_buffer(pg.data(), pg.size() * sizeof(ProbeGpu), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!probe_buf) return probe_buf.error();
  probe_info_ = *probe_buf;
  auto node_buf = host_buffer(nodes.data(), nodes.size() * sizeof(glm::vec4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!node_buf) return node_buf.error();
  probe_nodes_buf_ = *node_buf;
  std::vector<BoxInfo> bi(std::max<std::size_t>(scene.lighting.boxes.size(), 1));
  for (std::size_t b = 0; b < scene.lighting.boxes.size(); ++b) put_box(bi[b], scene.lighting.boxes[b]);
  auto mesh_buf = host_buffer(mi.data(), mi.size() * sizeof(MeshInfo), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!mesh_buf) return mesh_buf.error();
  mesh_info_ = *mesh_buf;
  auto box_buf = host_buffer(bi.data(), bi.size() * sizeof(BoxInfo), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!box_buf) return box_buf.error();
  box_info_ = *box_buf;
  if (auto r = create_atlas(render::detail::atlas_extent(scene.lighting.boxes.size())); !r) return r;

  stats_.upload_path = bytes == 0 ? "none" : (all_imported ? "host-import" : "staging");
  stats_.uploaded_bytes = bytes;
  stats_.upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  descriptors_dirty_ = true;
  return {};
}

bool VulkanRenderer::records_importable(const Scene& scene) const {
  if (!ctx_->host_import() || scene.luminance_records.empty()) return false;
  if (scene.luminance_mapping.empty()) return true;
  const VkDeviceSize align = ctx_->host_import_alignment();
  const auto lo = reinterpret_cast<std::uintptr_t>(scene.luminance_mapping.data());
  const auto hi = lo + scene.luminance_mapping.size();
  const auto addr = reinterpret_cast<std::uintptr_t>(scene.luminance_records.data());
  const std::uintptr_t base = addr & ~static_cast<std::uintptr_t>(align - 1);
  const std::uintptr_t end = (addr + scene.luminance_records.size_bytes() + align - 1) & ~static_cast<std::uintptr_t>(align - 1);
  return base >= lo && end <= hi;
}

Result<Buffer> VulkanRenderer::host_buffer(const void* data, std::size_t size, VkBufferUsageFlags usage) {
  auto b = ctx_->create_buffer(size, usage, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!b) return b;
  std::memcpy(b->mapped, data, size);
  return b;
}

Result<void> VulkanRenderer::create_atlas(render::detail::AtlasExtent e) {
  atlas_extent_ = e;
  const VkDeviceSize texels = static_cast<VkDeviceSize>(e.width) * e.height * e.depth;
  for (auto& img : atlas_) {
    auto r = ctx_->create_image(VK_IMAGE_TYPE_3D, kGbufferFormat, {e.width, e.height, e.depth},
                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    if (!r) return r.error();
    img = *r;
  }
  auto s = ctx_->create_buffer(texels * 16 * kAtlasTextures, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!s) return s.error();
  atlas_staging_ = *s;
  return {};
}

void VulkanRenderer::fill_atlas_staging(bool occlusion) {
  stats_.atlas_evaluations = object_atlas_.update(occlusion);
  const render::detail::AtlasExtent e = atlas_extent_;
  const std::size_t texels = static_cast<std::size_t>(e.width) * e.height * e.depth;
  auto* dst = static_cast<float*>(atlas_staging_.mapped);
  std::memset(dst, 0, texels * 16 * kAtlasTextures);
  for (std::size_t b = 0; b < object_atlas_.size(); ++b) {
    const AtlasBlock block = object_atlas_.block(b);
    const std::size_t bx = (b % kAtlasBlocksPerRow) * kAtlasBlockTexels, by = (b / kAtlasBlocksPerRow) * kAtlasBlockTexels;
    for (std::size_t c = 0; c < 8; ++c) {
      const std::size_t x = bx + (c & 1), y = by + ((c >> 1) & 1), z = (c >> 2) & 1;
      const std::size_t texel = x + e.width * (y + static_cast<std::size_t>(e.height) * z);
      const runtime::GpuTexel flat = runtime::pack_gpu_texel(block[c]);  // the runtime's packing, as the World's atlas
      for (std::size_t k = 0; k < kAtlasTextures; ++k) std::memcpy(dst + (k * texels + texel) * 4, flat.data() + 4 * k, 16);
    }
  }
}

Result<void> VulkanRenderer::create_targets(std::uint32_t w, std::uint32_t h) {
  release_targets();
  const VkExtent3D ext{w, h, 1};
  for (Image2D* img : {&gpos_, &gnrm_, &glum_}) {
    auto r = ctx_->create_image(VK_IMAGE_TYPE_2D, kGbufferFormat, ext,
                                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    if (!r) return r.error();
    *img = *r;
  }
  auto d = ctx_->create_image(VK_IMAGE_TYPE_2D, kDepthFormat, ext, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                              VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!d) return d.error();
  depth_ = *d;
  auto o = ctx_->create_image(VK_IMAGE_TYPE_2D, kGbufferFormat, ext,
                              VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
  if (!o) return o.error();
  out_ = *o;
  const std::array<VkImageView, 4> views = {gpos_.view, gnrm_.view, glum_.view, depth_.view};
  VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fi.renderPass = pipes_.render_pass;
  fi.attachmentCount = 4;
  fi.pAttachments = views.data();
  fi.width = w;
  fi.height = h;
  fi.layers = 1;
  OVERCAST_VK_TRY(vkCreateFramebuffer(ctx_->device(), &fi, nullptr, &framebuffer_));
  auto rb = ctx_->create_buffer(static_cast<VkDeviceSize>(w) * h * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!rb) return rb.error();
  readback_ = *rb;
  width_ = w;
  height_ = h;
  descriptors_dirty_ = true;
  return {};
}

}  // namespace detail

}  // namespace overcast::vulkan
