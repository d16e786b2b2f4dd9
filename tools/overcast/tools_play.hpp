// `overcast play`: a level streamed into a renderer as an engine does it, frame by frame. The camera
// steps along a path, the glTF animation clock moves the dynamic nodes (spec/lighting.md 13), and
// each frame runs World::update (cells stream under the CPU budget), the World's objects (one
// atlas object per dynamic mesh, evaluated when it moved; the renderer reads the World's blocks),
// the renderer's residency (its probe and vertex-record pools under the GPU budget and per-frame
// upload cap; the records read in place instead where the backend imports the mapping), one
// update_scene with what changed, and the render. Parsing and the loop live
// here; cmd_play.cpp parses the command line and prints.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/format/result.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/residency.hpp>
#include <overcast/runtime/world.hpp>

#include "render_scene.hpp"
#include "tools_camera_path.hpp"

namespace overcast::tools {

struct PlayOptions {
  float fps = 30.0f;        ///< frames per second of the animation clock, > 0
  float radius = 48.0f;     ///< metres around the camera whose cells are wanted
  float fovy_degrees = 60.0f;
  render::RenderRequest request;  ///< size, features, cone (the camera is set per frame)
  /// The renderer's GPU budget for streamed lighting: the object atlas of the scene's dynamic
  /// objects, then the probe pool (render::plan_gpu_budget).
  std::uint64_t gpu_budget_bytes = 64ull << 20;
  render::ResidencyOptions residency;  ///< slot size and upload cap (its budget comes from the plan)
};

/// What one frame did.
struct PlayFrame {
  std::uint32_t index = 0;
  double time = 0.0;  ///< seconds on the animation clock
  PlayCamera camera;
  std::uint64_t cpu_resident_bytes = 0;  ///< the World's pool (fixed + resident cells)
  std::uint64_t gpu_pool_bytes = 0;      ///< the renderer's probe pool (fixed at creation)
  std::uint32_t gpu_slots_used = 0;
  /// The atlas, the slots and the vertex records in use (audit's used_bytes_per_frame)
  std::uint64_t gpu_used_bytes = 0;
  std::uint64_t uploaded_bytes = 0;      ///< probe bytes copied into the pool this frame
  std::uint64_t luminance_uploaded_bytes = 0;  ///< vertex-record bytes copied into their pool this frame
  /// The renderer's vertex-record pool (fixed at creation; 0 when the backend reads the mapping in place)
  std::uint64_t luminance_pool_bytes = 0;
  std::uint64_t luminance_used_bytes = 0;  ///< the records of the meshes it mirrors
  std::uint32_t meshes_mirrored = 0, meshes_gpu_waiting = 0;  ///< vertex-lit meshes of resident cells in / not in it
  std::uint32_t cells_resident = 0, cells_loaded = 0, cells_evicted = 0;
  std::uint32_t cells_missed = 0;        ///< wanted cells not resident when the frame asked (StreamingStats::misses)
  std::uint32_t cells_mirrored = 0, cells_gpu_waiting = 0;
  std::uint32_t objects_moved = 0;       ///< dynamic meshes whose box changed this frame
  std::uint32_t atlas_evaluations = 0;   ///< the World's objects evaluated this frame
  bool scene_updated = false;            ///< the renderer was given the whole scene (the first frame)
  /// Bytes the renderer wrote for the device this frame: the whole scene on the first frame, then
  /// only the changes (slots filled or freed and the kd-tree over them, moved meshes and boxes).
  std::uint64_t device_uploaded_bytes = 0;
  std::uint64_t gpu_probe_bytes = 0;     ///< the backend's probe buffers (Vulkan; == gpu_pool_bytes), 0 on the CPU
  std::uint64_t gpu_atlas_bytes = 0;     ///< the backend's object atlas (Vulkan), 0 on the CPU
  /// The backend's device copy of the vertex records (Vulkan staging: == luminance_pool_bytes), 0
  /// when imported in place and on the CPU
  std::uint64_t gpu_luminance_bytes = 0;
  /// Atlas texel bytes the backend copied to the device this frame (Vulkan): the blocks of the
  /// objects the World evaluated again, every block on the first frame.
  std::uint64_t atlas_upload_bytes = 0;
  double frame_ms = 0.0;                 ///< the backend's last render
};

/// Moves the render mesh of dynamic mesh `rest` (placed at rest) by `motion`: positions, normals
/// (by the inverse transpose), and returns its atlas box turned with it.
render::AtlasBox place_dynamic_mesh(render::Mesh& mesh, const baker::MeshInstance& rest, const glm::mat4& motion);

class Player {
 public:
  /// `world` streams the level; `bake` is the same file opened for rendering, `gltf` its scene.
  /// The renderer is borrowed. kInvalidArgument for a bad fps, radius or residency option.
  static format::Result<std::unique_ptr<Player>> create(runtime::World& world, const std::shared_ptr<const OpenBake>& bake,
                                                        const baker::Scene& gltf, render::Renderer& renderer,
                                                        const PlayOptions& options);
  /// Frame `index` seen from `camera`: streams, moves the dynamic meshes to the clock's
  /// index / fps seconds, mirrors the resident cells and renders into `image`.
  format::Result<PlayFrame> frame(std::uint32_t index, const PlayCamera& camera, render::Image& image);
  std::size_t dynamic_objects() const { return objects_.size(); }
  /// How the GPU budget was split (what a GPU backend allocates: allocated_bytes).
  const render::GpuBudgetPlan& gpu_plan() const { return plan_; }

 private:
  Player() = default;
  struct Object {
    std::size_t dynamic = 0;      ///< index in gltf.dynamic_meshes
    std::size_t render_mesh = 0;  ///< index in the render scene
    runtime::ObjectId id = 0;     ///< the World's atlas object
    glm::mat4 motion{1.0f};       ///< applied last frame
    std::uint32_t box = 0;        ///< its Lighting::boxes / blocks entry
  };
  runtime::World* world_ = nullptr;
  const baker::Scene* gltf_ = nullptr;
  render::Renderer* renderer_ = nullptr;
  PlayOptions options_;
  RenderScene built_;
  std::vector<std::uint64_t> luminance_first_;  // per render mesh: its stream, or kNoRecords
  render::GpuBudgetPlan plan_;
  std::unique_ptr<render::ProbeResidency> residency_;
  /// The vertex records' pool, unless the renderer reads the mapping in place (then null: a
  /// resident mesh binds its records in the mapping).
  std::unique_ptr<render::LuminanceResidency> luminance_;
  std::vector<Object> objects_;
  render::SceneChanges changes_;  // the frame's, kept to reuse its memory
  std::unordered_map<std::uint32_t, std::uint32_t> box_of_block_;  // the World's atlas block -> box
  std::vector<std::uint32_t> world_blocks_;  // the frame's changed World blocks (scratch)
  bool first_ = true;
};

}  // namespace overcast::tools
