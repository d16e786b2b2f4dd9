// The one way the tools turn a bake and its glTF scene into a render::Scene (`overcast render`
// and `overcast demo` alike, so both show the same image for the same bake).
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include <glm/vec3.hpp>

#include "overcast/baker/scene.hpp"
#include "overcast/codec/records.hpp"
#include "overcast/format/lighting.hpp"
#include "overcast/render/renderer.hpp"

namespace overcast::tools {

enum class ProbeLighting {
  kPerPixel,  ///< static level geometry: each pixel lit by the probes around it (the default)
  kAtlas,     ///< the dynamic-object scheme: one 2x2x2 atlas block over each mesh's bounds
};

struct RenderScene {
  render::Scene scene;
  std::size_t hybrid_meshes = 0;
  std::size_t probe_lit_meshes = 0;  ///< meshes the bake marks MeshLighting::kProbes (vertex stream not shaded)
  std::size_t valid_probes = 0;
  glm::vec3 lo{0.0f}, hi{0.0f};  ///< bounds of every rendered vertex
};

/// The bake's probe records (copied), the glTF's triangle meshes, and hybrid vertex luminance for
/// the meshes whose (node, mesh, primitive) stream the bake has: `records` are the raw 4-byte
/// records (not owned, they must outlive the scene: a mapped section or decoded memory) and
/// `mapping` the whole mapping they lie in (empty when they are not mapped). Errors: no valid
/// probes, no triangles (messages without a file name: the caller adds it).
format::Result<RenderScene> build_render_scene(const format::BakeData& bake,
                                               std::span<const codec::VertexLuminanceRecord> records,
                                               std::span<const std::byte> mapping, const baker::Scene& gltf,
                                               ProbeLighting lighting);

}  // namespace overcast::tools
