// The one way the tools turn a bake and its glTF scene into a render::Scene (`overcast render`
// and `overcast demo` alike, so both show the same image for the same bake).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/lights.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/renderer.hpp>

namespace overcast::tools {

enum class ProbeLighting {
  kPerPixel,  ///< static level geometry: each pixel lit by the probes around it (the default)
  kAtlas,     ///< the dynamic-object scheme: one 2x2x2 atlas block over each mesh's bounds
};

/// A bake opened for rendering: the mapped container and its lighting view (format::view_lighting:
/// spans into the mapping, or into the view's own decoded zstd sections). The render scene's
/// probe records share it, so it lives as long as a renderer reads them; nothing is copied.
struct OpenBake {
  std::optional<format::Container> container;
  format::LightingView view;
};

/// Opens and checks FILE.ovc (every section hash and consistency rule, as validate). Errors are
/// the format's, without the file name (the caller adds it).
format::Result<std::shared_ptr<const OpenBake>> open_bake(const std::string& path);

struct RenderScene {
  render::Scene scene;
  std::size_t hybrid_meshes = 0;
  std::size_t probe_lit_meshes = 0;  ///< meshes the bake marks MeshLighting::kProbes (vertex stream not shaded)
  std::size_t dynamic_meshes = 0;    ///< meshes of dynamic nodes: each lit through its atlas block
  /// Per render mesh: the bake's mesh-table entry it takes its vertex stream from, or -1 (no
  /// stream, probe-lit, or dynamic); and for each rendered dynamic mesh, its index in
  /// baker::Scene::dynamic_meshes and its render mesh.
  std::vector<std::int64_t> mesh_entry;
  std::vector<std::pair<std::size_t, std::size_t>> dynamic_render_mesh;
  std::size_t valid_probes = 0;
  glm::vec3 lo{0.0f}, hi{0.0f};  ///< bounds of every rendered vertex
  /// Where the vertex luminance records are read: "mapped" (in place in the file), "decoded" (a
  /// zstd section, decoded once by the view) or "none".
  std::string luminance_source = "none";
};

/// The bake's probe records and vertex luminance (raw records, in place when the file stores them
/// uncompressed, so Vulkan can import them with VK_EXT_external_memory_host), the glTF's triangle
/// meshes, and hybrid vertex luminance for the meshes whose (node, mesh, primitive) stream the
/// bake has. The dynamic nodes' meshes (baker::Scene::dynamic_meshes) follow the static ones, each
/// lit through an atlas block over its oriented box, whatever `lighting` says. When the bake took
/// the scene's lights (its recorded light sources are lights or both), emissive meshes carry
/// their emission (render::Mesh::emission: the factor times the emissive texture's mean texel).
/// Errors: no valid probes, no triangles (messages without a file name: the caller adds it).
format::Result<RenderScene> build_render_scene(const std::shared_ptr<const OpenBake>& bake, const baker::Scene& gltf,
                                               ProbeLighting lighting);

/// What lights the path-traced reference of a bake (`render --backend pathtrace`, `report`): the
/// light sources and sky its metadata records (lighting.md 12.3; a bake from before lights were
/// recorded was lit by its sky), unless `sources_override` / `sky_override` (non-empty) say
/// otherwise. Errors are messages for the user ("--sky: ..."); `file` names the bake in them.
struct ReferenceLighting {
  baker::LightSources sources = baker::LightSources::kSky;
  std::string sources_name;  ///< "sky", "lights", "both" or "auto"
  std::string sky_spec;      ///< "none" when the sky does not light it
  baker::Sky sky = baker::Sky::uniform(glm::vec3(0.0f));
};
format::Result<ReferenceLighting> reference_lighting(std::string_view metadata_json, const std::string& file,
                                                     const std::string& sources_override,
                                                     const std::string& sky_override);

}  // namespace overcast::tools
