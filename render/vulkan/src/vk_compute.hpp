// One compute dispatch from start to finish, for the backend's diagnostics that hold a GLSL
// function to its C++ counterpart (the luminance decoder, the shading steps): host-visible storage
// buffers in, one out, push constants, wait, copy back, everything released on every path out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <overcast/vulkan/vulkan_backend.hpp>
#include "vk_context.hpp"

namespace overcast::vulkan::detail {

/// Runs `spirv` (entry point "main") as `groups` x 1 x 1 work groups on ctx's queue. inputs[i] is
/// bound as the storage buffer at binding i (copied in), `output` at binding inputs.size() (copied
/// back after the dispatch); `push` are its push constants (at most 128 bytes). Every span is
/// non-empty.
Result<void> run_compute_once(Context& ctx, std::span<const std::uint32_t> spirv,
                              std::span<const std::span<const std::byte>> inputs, std::span<std::byte> output,
                              std::span<const std::byte> push, std::uint32_t groups);

}  // namespace overcast::vulkan::detail
