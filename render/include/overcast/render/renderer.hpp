// The shading backends: a scene of triangle meshes lit by baked probe lighting, rendered
// headless to a linear HDR image. Two backends share this interface: Vulkan (the product) and a
// CPU reference (the oracle the GPU path is tested against; slow, single-threaded, exact).
//
// Conventions: glTF frame (+Y up, right-handed, metres); radiance SH3 as in codec/sh.hpp;
// image rows top to bottom; pixel values are linear exit radiance of a Lambertian surface
// (albedo / pi times irradiance).
//
// The interface in pieces: scene.hpp (meshes, lighting, changes, checks), probe_records.hpp,
// atlas_box.hpp, request.hpp (camera, features, image), stats.hpp; this header has the
// Renderer itself and includes them all. A backend is chosen with backends::open_renderer
// (render/backends); make_cpu_renderer is the CPU one directly.
#pragma once

#include <memory>

#include <overcast/render/atlas_box.hpp>
#include <overcast/render/probe_records.hpp>
#include <overcast/render/request.hpp>
#include <overcast/render/result.hpp>
#include <overcast/render/scene.hpp>
#include <overcast/render/stats.hpp>

namespace overcast::render {

/// One backend instance. Thread safety: none inside one instance (set_scene, render and stats
/// must come from one thread at a time, or be serialised by the caller); separate instances may
/// be used from separate threads at once.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Validates and uploads the scene. The renderer keeps no pointer into `scene` after return,
  /// except with host-memory import, where the vertex/index arrays are used in place: the scene
  /// must then outlive the renderer or the next set_scene.
  virtual Result<void> set_scene(const Scene& scene) = 0;
  /// Moves, turns or resizes atlas box `index` of the current scene (a dynamic object moved):
  /// the next render re-evaluates that object's block, and only when the box changed.
  virtual Result<void> set_atlas_box(std::size_t index, const AtlasBox& box) = 0;
  /// The frame's changes to the scene last given (`scene` is the whole scene as it is now, with
  /// the same meshes, vertex counts, boxes and records): only what `changes` lists is uploaded.
  /// After it the renderer renders exactly what set_scene(scene) would. kInvalidArgument when
  /// the scene is not the one the renderer holds (another mesh count, vertex count or record
  /// span) or a listed index is out of range; the renderer is unchanged then.
  virtual Result<void> update_scene(const Scene& scene, const SceneChanges& changes) = 0;
  virtual Result<Image> render(const RenderRequest& request) = 0;
  virtual RenderStats stats() const = 0;
  /// Whether set_scene(scene) would read scene.luminance_records in place (Vulkan importing the
  /// mapping with VK_EXT_external_memory_host) rather than copy or decode them: a streaming
  /// caller then binds resident meshes to the mapping, else it gives a LuminanceResidency's pool.
  virtual bool imports_records(const Scene& scene) const {
    (void)scene;
    return false;
  }
};

/// The CPU reference backend (always available).
std::unique_ptr<Renderer> make_cpu_renderer();

}  // namespace overcast::render
