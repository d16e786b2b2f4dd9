// run_shading_step_on_device: one compute dispatch of shaders/shading_steps.comp.
#include <array>
#include <cstddef>
#include <cstdint>

#include <overcast/render/shading_model.hpp>
#include <overcast/vulkan/vulkan_backend.hpp>
#include "vk_compute.hpp"
#include "vk_context.hpp"

namespace overcast::vulkan {

namespace {

const std::uint32_t kStepsComp[] = {
#include "shading_steps.comp.inc"
};

}  // namespace

Result<std::vector<glm::vec4>> run_shading_step_on_device(ShadingStep step, std::span<const ShadingStepCase> cases,
                                                         const VulkanOptions& options) {
  if (cases.size() > (std::size_t{1} << 24)) return Error{ErrorCode::kInvalidArgument, "at most 2^24 cases per dispatch"};
  if (cases.empty()) return std::vector<glm::vec4>{};
  // The cases as the shader reads them: 32 floats each.
  std::vector<float> packed;
  packed.reserve(cases.size() * 32);
  for (const ShadingStepCase& c : cases) {
    for (const glm::vec3& k : c.radiance.c) packed.insert(packed.end(), {k.x, k.y, k.z});
    packed.insert(packed.end(), {c.v.x, c.v.y, c.v.z, c.a, c.b});
  }
  // The masking tensor as the renderer uploads it into its frame block ([k * 9 + i] = G_i*k).
  std::vector<float> triple;
  const render::TripleMaskTable& t = render::triple_mask_table();
  for (std::size_t k = 0; k < 9; ++k)
    for (std::size_t i = 0; i < 9; ++i)
      for (std::size_t j = 0; j < 4; ++j) triple.push_back(t[k][i][j]);
  auto ctx = detail::Context::create(options);
  if (!ctx) return ctx.error();
  std::vector<glm::vec4> out(cases.size());
  static_assert(sizeof(glm::vec4) == 16);
  const std::array<std::uint32_t, 2> push = {static_cast<std::uint32_t>(cases.size()), static_cast<std::uint32_t>(step)};
  const std::span<const std::byte> in[] = {std::as_bytes(std::span(packed)), std::as_bytes(std::span(triple))};
  OVERCAST_TRY(detail::run_compute_once(**ctx, kStepsComp, in, std::as_writable_bytes(std::span(out)),
                                        std::as_bytes(std::span(push)), (push[0] + 63) / 64));
  return out;
}

}  // namespace overcast::vulkan
