// What a backend did in its last set_scene / update_scene / render, for reports and benchmarks.
#pragma once

#include <cstdint>
#include <string>

namespace overcast::render {

/// What a backend did, for reports and benchmarks.
struct RenderStats {
  std::string backend;      ///< "vulkan" or "cpu"
  std::string device_name;  ///< Vulkan device, or "cpu"
  std::string upload_path;  ///< "host-import" (VK_EXT_external_memory_host), "staging", or "none"
  std::uint64_t uploaded_bytes = 0;  ///< last set_scene or update_scene: bytes written for the device
  double upload_ms = 0.0;   ///< last set_scene or update_scene
  double frame_ms = 0.0;    ///< last render: submit to fence signalled (GPU), or shading (CPU)
  std::uint64_t validation_messages = 0;  ///< warnings + errors reported by the validation layer
  /// Atlas objects (Lighting::boxes) whose 8 corners the last render evaluated: every box after
  /// set_scene or a switch of the occlusion feature, then only those set_atlas_box moved.
  std::uint64_t atlas_evaluations = 0;
  /// How Scene::luminance_records reached the shaders: "host-import" (the mapped records used in
  /// place), "staging" (copied to a device buffer), "cpu" (CPU backend decode), or "none".
  std::string luminance_path = "none";
  /// Device bytes allocated for the per-pixel probes (Vulkan: the GpuProbe buffer and the kd-tree
  /// node buffer, one of each per record of Lighting::records; render/gpu_layout.hpp). With a
  /// ProbeResidency's records this is its pool_bytes(), to the byte. 0 on the CPU backend.
  std::uint64_t probe_device_bytes = 0;
  /// Device bytes of the object atlas (Vulkan: its 7 RGBA32F 3D textures and their staging
  /// buffer, render::gpu_atlas_bytes). 0 on the CPU backend.
  std::uint64_t atlas_device_bytes = 0;
  /// Device bytes allocated for Scene::luminance_records (Vulkan staging them: their size, to the
  /// byte; 0 when imported in place, without records, or on the CPU backend).
  std::uint64_t luminance_device_bytes = 0;
  std::uint64_t probe_updates = 0;  ///< probes the last update_scene rewrote
  /// Bytes of atlas texels the last render copied to the device (Vulkan): every block after
  /// set_scene, then only the blocks that changed (an object that did not move costs nothing).
  std::uint64_t atlas_upload_bytes = 0;
};

}  // namespace overcast::render
