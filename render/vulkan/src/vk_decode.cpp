// decode_vertex_luminance_on_device: one compute dispatch of shaders/decode_luminance.comp.
#include <cstddef>
#include <cstdint>

#include <overcast/vulkan/vulkan_backend.hpp>
#include "vk_compute.hpp"
#include "vk_context.hpp"

namespace overcast::vulkan {

namespace {

const std::uint32_t kDecodeComp[] = {
#include "decode_luminance.comp.inc"
};

}  // namespace

Result<std::vector<codec::VertexLuminance>> decode_vertex_luminance_on_device(
    std::span<const codec::VertexLuminanceRecord> records, const VulkanOptions& options) {
  if (records.size() > (std::size_t{1} << 26))
    return Error{ErrorCode::kInvalidArgument, "at most 2^26 records per decode"};
  if (records.empty()) return std::vector<codec::VertexLuminance>{};
  auto ctx = detail::Context::create(options);
  if (!ctx) return ctx.error();
  static_assert(sizeof(codec::VertexLuminance) == 8 && sizeof(codec::VertexLuminanceRecord) == 4);
  std::vector<codec::VertexLuminance> out(records.size());
  const auto count = static_cast<std::uint32_t>(records.size());
  const std::span<const std::byte> in[] = {std::as_bytes(records)};
  OVERCAST_TRY(detail::run_compute_once(**ctx, kDecodeComp, in, std::as_writable_bytes(std::span(out)),
                                        std::as_bytes(std::span(&count, 1)), (count + 63) / 64));
  return out;
}

}  // namespace overcast::vulkan
