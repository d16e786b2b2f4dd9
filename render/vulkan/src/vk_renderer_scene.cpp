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
    auto device = ctx_->create_buffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!device) return device.error();
    if (auto ok = stage_into(*device, data, size); !ok) {
      ctx_->destroy(*device);
      return ok.error();
    }
    return *device;
  };
  // The raw vertex luminance records, once for all meshes (each binds it at its first record):
  // imported in place when the widened range stays inside the caller's mapping. All of them, used
  // by a mesh now or not: update_scene binds a mesh to its records when its cell comes in.
  const bool records_used = !scene.luminance_records.empty();
  stats_.luminance_path = "none";
  stats_.luminance_device_bytes = 0;
  records_imported_ = false;
  if (records_used) {
    bool imported = false;
    auto r = upload(scene.luminance_records.data(), scene.luminance_records.size_bytes(),
                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                    records_importable(scene), &imported);
    if (!r) return r.error();
    records_ = *r;
    records_imported_ = imported;
    stats_.luminance_path = imported ? "host-import" : "staging";
    if (!imported) stats_.luminance_device_bytes = records_.size;  // == scene.luminance_records.size_bytes()
  }
  for (const Mesh& mesh : scene.meshes) {
    GpuMesh g;
    if (!mesh.indices.empty()) {
      g.index_count = static_cast<std::uint32_t>(mesh.indices.size());
      bool imported = false;
      auto p = upload(mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                      true, &imported);
      if (!p) return p.error();
      g.position = *p;
      if (imported) g.position_in_place = mesh.positions.data();
      auto n = upload(mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                      true, &imported);
      if (!n) return n.error();
      g.normal = *n;
      if (imported) g.normal_in_place = mesh.normals.data();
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
  // The staged copies in one submit; the staging buffer is let go (update_scene grows its own).
  if (auto ok = flush_staged(); !ok) return ok;
  ctx_->destroy(update_staging_);

  // Per-mesh and per-box tables for the shading pass (small; always staged through host memory).
  std::vector<MeshInfo> mi(std::max<std::size_t>(scene.meshes.size(), 1));
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    put3(mi[m].albedo, scene.meshes[m].albedo, 1.0f);
    put3(mi[m].emission, scene.meshes[m].emission, 0.0f);
    mi[m].box[0] = scene.meshes[m].atlas_box;
    mi[m].box[1] = scene.meshes[m].per_pixel_probes ? 1u : 0u;
    mi[m].box[2] = scene.meshes[m].luminance_version;
  }
  // Per-pixel probe lighting: the decoded probes and the runtime's kd-tree over them, both sized
  // for every record (the node buffer's capacity), so update_scene rewrites them in place.
  const ProbeRecords& rec = lighting_.records;
  const std::size_t probe_capacity = std::max<std::size_t>(rec.positions.size(), 1);
  std::vector<GpuProbe> pg(probe_capacity);
  for (std::size_t i = 0; i < rec.positions.size(); ++i) pg[i] = render::pack_gpu_probe(rec, i);
  probes_have_occlusion_ = !rec.occlusion.empty();
  auto probe_buf = host_buffer(pg.data(), pg.size() * sizeof(GpuProbe), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!probe_buf) return probe_buf.error();
  probe_info_ = *probe_buf;
  auto node_buf = ctx_->create_buffer(probe_capacity * render::kGpuProbeNodeBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!node_buf) return node_buf.error();
  probe_nodes_buf_ = *node_buf;
  write_probe_nodes();
  stats_.probe_device_bytes = probe_info_.size + probe_nodes_buf_.size;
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
  stats_.probe_updates = 0;
  shape_ = render::SceneShape::of(scene);
  stats_.upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  descriptors_dirty_ = true;
  return {};
}

void VulkanRenderer::write_probe_nodes() {
  static_assert(sizeof(glm::vec4) == render::kGpuProbeNodeBytes);
  const auto& nodes = field_.index().nodes();
  auto* dst = static_cast<glm::vec4*>(probe_nodes_buf_.mapped);
  for (std::size_t i = 0; i < nodes.size(); ++i)
    dst[i] = glm::vec4(nodes[i].pos[0], nodes[i].pos[1], nodes[i].pos[2], std::bit_cast<float>(nodes[i].probe_axis));
  probe_nodes_ = static_cast<std::uint32_t>(nodes.size());
}

Result<void> VulkanRenderer::update_scene(const Scene& scene, const SceneChanges& changes) {
  OVERCAST_TRY(render::validate_scene_update(shape_, scene, changes));
  // A mesh that takes records now while none were uploaded at set_scene: the records buffer
  // does not exist yet, so this frame is a whole set_scene.
  for (std::uint32_t m : changes.luminance_meshes)
    if (scene.meshes[m].luminance_first != Mesh::kNoRecords && records_.buffer == VK_NULL_HANDLE &&
        !scene.meshes[m].positions.empty())
      return set_scene(scene);
  for (std::uint32_t m : changes.luminance_meshes)
    if (!scene.meshes[m].vertex_luminance.empty() || meshes_[m].has_luminance)
      return set_scene(scene);  // decoded luminance (scenes built in code) has buffers of its own
  for (std::uint32_t m : changes.moved_meshes) {
    const GpuMesh& g = meshes_[m];
    const Mesh& mesh = scene.meshes[m];
    if ((g.position_in_place != nullptr && g.position_in_place != mesh.positions.data()) ||
        (g.normal_in_place != nullptr && g.normal_in_place != mesh.normals.data()))
      return set_scene(scene);  // imported arrays the caller replaced: import the new ones
  }
  const auto start = std::chrono::steady_clock::now();
  // The tables below are host-coherent; the last frame finished (render waits for its fence).
  std::uint64_t bytes = 0;
  stats_.probe_updates = 0;
  // 1. Probes rewritten in place, then the kd-tree over the valid ones.
  if (!changes.probe_ranges.empty()) {
    auto* dst = static_cast<GpuProbe*>(probe_info_.mapped);
    for (const render::ProbeRange& r : changes.probe_ranges) {
      for (std::uint64_t i = r.first; i < r.first + r.count; ++i) dst[i] = render::pack_gpu_probe(lighting_.records, i);
      bytes += r.count * sizeof(GpuProbe);
      stats_.probe_updates += r.count;
    }
    field_ = ProbeField(lighting_.records);
    write_probe_nodes();
    bytes += std::uint64_t{probe_nodes_} * render::kGpuProbeNodeBytes;
  }
  // 2. Boxes: the table and the cached blocks (every block again when the probes changed).
  for (std::uint32_t b : changes.boxes) {
    lighting_.boxes[b] = scene.lighting.boxes[b];
    put_box(static_cast<BoxInfo*>(box_info_.mapped)[b], scene.lighting.boxes[b]);
    bytes += sizeof(BoxInfo);
  }
  for (std::uint32_t b : changes.blocks) lighting_.blocks[b] = scene.lighting.blocks[b];
  // New probes change every evaluated block; the caller's given blocks stay as they are.
  if (!changes.probe_ranges.empty() && !object_atlas_.given()) {
    object_atlas_.reset(lighting_, field_);
  } else {
    for (std::uint32_t b : changes.boxes) OVERCAST_TRY(object_atlas_.set_box(b, lighting_.boxes[b]));
    for (std::uint32_t b : changes.blocks) OVERCAST_TRY(object_atlas_.set_block(b, lighting_.blocks[b]));
  }
  // 3. Records rewritten in place (a LuminanceResidency's pool): staged again; imported ones are
  // the caller's memory, which the device reads as it is now.
  if (!records_imported_ && records_.buffer != VK_NULL_HANDLE) {
    for (const render::RecordRange& r : changes.luminance_ranges) {
      Buffer part = records_;
      part.offset = records_.offset + r.first * sizeof(codec::VertexLuminanceRecord);
      const std::size_t size = static_cast<std::size_t>(r.count) * sizeof(codec::VertexLuminanceRecord);
      OVERCAST_TRY(stage_into(part, scene.luminance_records.data() + r.first, size));
      bytes += size;
    }
  }
  // Luminance bindings: offsets into the records buffer, which covers every record.
  for (std::uint32_t m : changes.luminance_meshes) {
    GpuMesh& g = meshes_[m];
    const Mesh& mesh = scene.meshes[m];
    g.has_records = mesh.luminance_first != Mesh::kNoRecords && records_.buffer != VK_NULL_HANDLE && !mesh.indices.empty();
    g.records_offset = g.has_records ? records_.offset + mesh.luminance_first * sizeof(codec::VertexLuminanceRecord) : 0;
  }
  // 4. Moved meshes: positions and normals copied into their device buffers.
  for (std::uint32_t m : changes.moved_meshes) {
    const Mesh& mesh = scene.meshes[m];
    if (mesh.indices.empty() || mesh.positions.empty()) continue;
    const GpuMesh& g = meshes_[m];
    // Imported in place: the device reads the caller's arrays, already rewritten.
    if (g.position_in_place == nullptr)
      OVERCAST_TRY(stage_into(g.position, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3)));
    if (g.normal_in_place == nullptr)
      OVERCAST_TRY(stage_into(g.normal, mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3)));
    bytes += 2 * mesh.positions.size() * sizeof(glm::vec3);
  }
  OVERCAST_TRY(flush_staged());
  stats_.uploaded_bytes = bytes;
  stats_.upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return {};
}

Result<void> VulkanRenderer::stage_into(const Buffer& device, const void* data, std::size_t size) {
  if (device.mapped != nullptr) {  // host-visible: written directly
    std::memcpy(static_cast<std::byte*>(device.mapped) + device.offset, data, size);
    return {};
  }
  if (staged_used_ + size > update_staging_.size) {
    // Grow the update staging buffer: what is queued is copied first.
    OVERCAST_TRY(flush_staged());
    const VkDeviceSize grown = std::max<VkDeviceSize>(size, 2 * update_staging_.size);
    ctx_->destroy(update_staging_);
    auto s = ctx_->create_buffer(grown, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (!s) return s.error();
    update_staging_ = *s;
  }
  std::memcpy(static_cast<std::byte*>(update_staging_.mapped) + staged_used_, data, size);
  staged_copies_.push_back({device.buffer, VkBufferCopy{staged_used_, device.offset, size}});
  staged_used_ += size;
  return {};
}

Result<void> VulkanRenderer::flush_staged() {
  if (staged_copies_.empty()) return {};
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  OVERCAST_VK_TRY(vkResetCommandBuffer(cmd_, 0));
  OVERCAST_VK_TRY(vkBeginCommandBuffer(cmd_, &bi));
  for (const auto& [dst, region] : staged_copies_) vkCmdCopyBuffer(cmd_, update_staging_.buffer, dst, 1, &region);
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_INDEX_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, 0, 1, &mb, 0, nullptr, 0,
                       nullptr);
  OVERCAST_VK_TRY(vkEndCommandBuffer(cmd_));
  staged_copies_.clear();
  staged_used_ = 0;
  return submit_and_wait();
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
  atlas_whole_ = true;
  stats_.atlas_device_bytes = texels * 16 * kAtlasTextures + atlas_staging_.size;  // == render::gpu_atlas_bytes
  return {};
}

void VulkanRenderer::fill_atlas_staging(bool occlusion, bool object_shadow) {
  stats_.atlas_evaluations = object_atlas_.update(occlusion, object_shadow);
  object_atlas_.take_changed(atlas_changed_);
  const render::detail::AtlasExtent e = atlas_extent_;
  const std::size_t texels = static_cast<std::size_t>(e.width) * e.height * e.depth;
  auto* dst = static_cast<float*>(atlas_staging_.mapped);
  if (atlas_whole_) std::memset(dst, 0, texels * 16 * kAtlasTextures);  // the first upload: every texel
  // The staging buffer keeps every block; only the changed ones are rewritten and copied.
  for (const std::uint32_t b : atlas_changed_) {
    const AtlasBlock block = object_atlas_.block(b);
    const std::size_t bx = std::size_t{b % kAtlasBlocksPerRow} * kAtlasBlockTexels;
    const std::size_t by = std::size_t{b / kAtlasBlocksPerRow} * kAtlasBlockTexels;
    for (std::size_t c = 0; c < 8; ++c) {
      const std::size_t x = bx + (c & 1), y = by + ((c >> 1) & 1), z = (c >> 2) & 1;
      const std::size_t texel = x + e.width * (y + static_cast<std::size_t>(e.height) * z);
      const runtime::GpuTexel flat = runtime::pack_gpu_texel(block[c]);  // the runtime's packing, as the World's atlas
      for (std::size_t k = 0; k < kAtlasTextures; ++k) std::memcpy(dst + (k * texels + texel) * 4, flat.data() + 4 * k, 16);
    }
  }
  stats_.atlas_upload_bytes = atlas_whole_ ? texels * 16 * kAtlasTextures
                                           : atlas_changed_.size() * 8 * std::uint64_t{16} * kAtlasTextures;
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
