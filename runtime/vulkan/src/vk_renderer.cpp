// The Vulkan backend: a G-buffer raster pass (position + view depth, normal + mesh, vertex
// luminance; depth-tested) followed by one compute shading pass, then a read-back.
#include <algorithm>
#include <array>
#include <chrono>
#include <bit>
#include <cstddef>
#include <cstring>

#include <overcast/render/frame.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/render/constants_shading.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>
#include "vk_context.hpp"
#include "vk_pipelines.hpp"

namespace overcast::vulkan {

namespace {

using detail::Buffer;
using detail::Context;
using detail::Image2D;

using detail::GbufferPush;
using detail::kDepthFormat;
using detail::kGbufferFormat;
// shade.comp's FrameUbo (std140), from the one field list both include.
namespace glsl {
using vec4 = float[4];
using uvec4 = std::uint32_t[4];
using mat4 = float[16];
}  // namespace glsl
struct FrameUbo {
#define OVERCAST_FRAME_FIELD(type, name) glsl::type name;
#define OVERCAST_FRAME_ARRAY(type, name, count) glsl::type name[count];
#include <overcast/render/frame_ubo.def>
#undef OVERCAST_FRAME_FIELD
#undef OVERCAST_FRAME_ARRAY
};
static_assert(sizeof(FrameUbo) % 16 == 0 && offsetof(FrameUbo, triple) % 16 == 0, "std140 needs 16-byte fields");
using render::kFeatureConeDirect;
using render::kFeatureConeDominant;
using render::kFeatureDering;
using render::kFeatureDominant;
using render::kFeatureHybrid;
using render::kFeatureMasking;
using render::kFeatureOcclusion;

// Mirrors shade.comp's ProbeGpu (std430): a decoded probe for per-pixel static lighting.
struct ProbeGpu {
  float position[4];
  float sh[28];
  float primary[4];
  float secondary[4];
  float depth[8];
};
static_assert(sizeof(ProbeGpu) == 192);

struct MeshInfo {
  float albedo[4];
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
};

void put3(float* dst, const glm::vec3& v, float w = 0.0f) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
  dst[3] = w;
}

void put_box(BoxInfo& dst, const AtlasBox& box) {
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

  Result<void> init() {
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

  Result<void> set_scene(const Scene& scene) override {
    if (auto ok = validate_scene(scene); !ok) return ok;
    vkDeviceWaitIdle(ctx_->device());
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

  Result<Image> render(const RenderRequest& req) override {
    OVERCAST_TRY(validate_request(req));
    if (mesh_info_.buffer == VK_NULL_HANDLE) return Error{ErrorCode::kInvalidArgument, "render before set_scene"};
    if (req.width != width_ || req.height != height_) {
      vkDeviceWaitIdle(ctx_->device());
      OVERCAST_TRY(create_targets(req.width, req.height));
    }
    if (descriptors_dirty_) update_descriptors();
    const render::detail::Frame frame = render::detail::make_frame(req.camera, req.width, req.height);
    fill_atlas_staging(req.features.occlusion);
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

  Result<void> set_atlas_box(std::size_t index, const AtlasBox& box) override {
    if (auto ok = object_atlas_.set_box(index, box); !ok) return ok;
    // The box table is host-coherent and the last frame has finished (render waits for it).
    put_box(static_cast<BoxInfo*>(box_info_.mapped)[index], box);
    return {};
  }

  RenderStats stats() const override {
    RenderStats s = stats_;
    s.validation_messages = validation_ ? validation_messages().size() : 0;
    return s;
  }

 private:
  // Host import widens the records to the import alignment at both ends; with a mapping given,
  // that widened range must lie inside it (a container section starts on a 4096-byte boundary
  // and the file is padded to 4096, so it does whenever the alignment is at most 4096).
  bool records_importable(const Scene& scene) const {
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

  Result<Buffer> host_buffer(const void* data, std::size_t size, VkBufferUsageFlags usage) {
    auto b = ctx_->create_buffer(size, usage, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (!b) return b;
    std::memcpy(b->mapped, data, size);
    return b;
  }

  Result<void> submit_and_wait() {
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    OVERCAST_VK_TRY(vkResetFences(ctx_->device(), 1, &fence_));
    OVERCAST_VK_TRY(vkQueueSubmit(ctx_->queue(), 1, &si, fence_));
    OVERCAST_VK_TRY(vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX));
    return {};
  }

  Result<void> create_atlas(render::detail::AtlasExtent e) {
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

  // The atlas blocks are cached (ObjectAtlas: only boxes that moved, or all after the occlusion
  // switch, are evaluated again) and copied to the staging texels every frame. Texture k holds
  // floats 4k..4k+3 of the texel's 27 (coefficient-major RGB).
  void fill_atlas_staging(bool occlusion) {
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
        float flat[28] = {};
        for (std::size_t i = 0; i < 9; ++i)
          for (int ch = 0; ch < 3; ++ch) flat[i * 3 + static_cast<std::size_t>(ch)] = block[c].c[i][ch];
        for (std::size_t k = 0; k < kAtlasTextures; ++k) std::memcpy(dst + (k * texels + texel) * 4, flat + 4 * k, 16);
      }
    }
  }

  void fill_ubo(const RenderRequest& req, const render::detail::Frame& frame) {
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

  Result<void> create_targets(std::uint32_t w, std::uint32_t h) {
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

  void update_descriptors() {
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

  Result<void> record(const RenderRequest& req, const render::detail::Frame& frame) {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    OVERCAST_VK_TRY(vkResetCommandBuffer(cmd_, 0));
    OVERCAST_VK_TRY(vkBeginCommandBuffer(cmd_, &bi));

    // Atlas upload (the previous frame's reads finished: we waited on its fence).
    std::array<VkImageMemoryBarrier, kAtlasTextures> to_dst{}, to_read{};
    for (std::size_t k = 0; k < kAtlasTextures; ++k) {
      to_dst[k] = image_barrier(atlas_[k].image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                                VK_ACCESS_TRANSFER_WRITE_BIT);
      to_read[k] = image_barrier(atlas_[k].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT);
    }
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr,
                         kAtlasTextures, to_dst.data());
    const VkDeviceSize texels = static_cast<VkDeviceSize>(atlas_extent_.width) * atlas_extent_.height * atlas_extent_.depth;
    for (std::size_t k = 0; k < kAtlasTextures; ++k) {
      VkBufferImageCopy c{};
      c.bufferOffset = k * texels * 16;
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {atlas_extent_.width, atlas_extent_.height, atlas_extent_.depth};
      vkCmdCopyBufferToImage(cmd_, atlas_staging_.buffer, atlas_[k].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
    }
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0,
                         nullptr, kAtlasTextures, to_read.data());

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

  void release_targets() {
    VkDevice dev = ctx_->device();
    if (framebuffer_ != VK_NULL_HANDLE) vkDestroyFramebuffer(dev, framebuffer_, nullptr);
    framebuffer_ = VK_NULL_HANDLE;
    for (Image2D* img : {&gpos_, &gnrm_, &glum_, &depth_, &out_}) ctx_->destroy(*img);
    ctx_->destroy(readback_);
    width_ = height_ = 0;
  }

  void release_scene() {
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

  void release_all() {
    if (!ctx_ || ctx_->device() == VK_NULL_HANDLE) return;
    VkDevice dev = ctx_->device();
    vkDeviceWaitIdle(dev);
    release_scene();
    release_targets();
    ctx_->destroy(ubo_);
    detail::destroy_pipelines(*ctx_, pipes_);
    if (nearest_ != VK_NULL_HANDLE) vkDestroySampler(dev, nearest_, nullptr);
    if (linear_ != VK_NULL_HANDLE) vkDestroySampler(dev, linear_, nullptr);
    if (fence_ != VK_NULL_HANDLE) vkDestroyFence(dev, fence_, nullptr);
    if (pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(dev, pool_, nullptr);
  }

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
  std::vector<GpuMesh> meshes_;
  std::array<Image2D, kAtlasTextures> atlas_{};
  render::detail::AtlasExtent atlas_extent_;
  Image2D gpos_, gnrm_, glum_, depth_, out_;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  std::uint32_t width_ = 0, height_ = 0;
  bool descriptors_dirty_ = true;
  Lighting lighting_;
  ProbeField field_;   // points into lighting_.records
  ObjectAtlas object_atlas_;  // points to field_
  RenderStats stats_;
};

}  // namespace

Result<std::unique_ptr<Renderer>> make_vulkan_renderer(const VulkanOptions& options) {
  auto ctx = Context::create(options);
  if (!ctx) return ctx.error();
  auto r = std::make_unique<VulkanRenderer>(std::move(*ctx), options.validation);
  OVERCAST_TRY(r->init());
  return std::unique_ptr<Renderer>(std::move(r));
}

}  // namespace overcast::vulkan
