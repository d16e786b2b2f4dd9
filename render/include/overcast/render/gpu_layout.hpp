// The device layout of the probes a GPU backend shades static geometry from (the Vulkan backend's
// shade.comp binds these as its Probes and Nodes buffers). It lives here, beside the residency
// that sizes a pool of them, so that a GPU budget, the audit and the backend count the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>

#include <overcast/render/renderer.hpp>

namespace overcast::render {

/// One probe decoded for the GPU (std430): position, the 27 radiance SH floats (coefficient-major
/// RGB, one float of padding), the occlusion fit's frame and its 6 face depths in metres (zero
/// without occlusion), then the reading (codec::OcclusionModel as a float: 1 blend, 2 box) and
/// one float of padding. Mirrors shade.comp's ProbeGpu.
struct GpuProbe {
  float position[4];
  float sh[28];
  float primary[4];
  float secondary[4];
  float depth[8];
};
static_assert(sizeof(GpuProbe) == 192);

/// One node of the runtime's kd-tree over the valid probes (xyz and the probe | axis << 30 bits as
/// a float's bits), as shade.comp's Nodes buffer reads it.
inline constexpr std::uint64_t kGpuProbeNodeBytes = 16;
/// What one probe costs on the device: its GpuProbe and the node that may index it.
inline constexpr std::uint64_t kGpuBytesPerProbe = sizeof(GpuProbe) + kGpuProbeNodeBytes;

/// Device bytes of the object atlas for `blocks` objects: its kAtlasTextures RGBA32F 3D textures
/// (render::detail::atlas_extent texels each) and the host-visible staging buffer of the same
/// size they are filled from. What the Vulkan backend creates (RenderStats::atlas_device_bytes).
std::uint64_t gpu_atlas_bytes(std::size_t blocks);

/// Probe i of `records` decoded for the device (codec::decode_probe_sh, codec::decode_occlusion).
GpuProbe pack_gpu_probe(const ProbeRecords& records, std::size_t i);

}  // namespace overcast::render
