// The baker's view of a glTF scene: every (node, mesh, primitive) instance flattened to
// world-space triangles, with the Lambertian albedo the path tracer needs.
//
// Units and frame are glTF's: metres, +Y up, right-handed. Errors are values (format::Result);
// nothing here throws, whatever the file holds.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "overcast/baker/lights.hpp"
#include "overcast/format/result.hpp"

namespace overcast::baker {

/// A base-colour texture decoded to linear RGB (sRGB transfer removed), row 0 = top of the image
/// (glTF's uv (0,0) is the top-left corner).
struct AlbedoTexture {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> texels;  ///< width * height, row-major
  /// Nearest texel with glTF's default REPEAT wrapping; white when the texture is empty.
  glm::vec3 sample(const glm::vec2& uv) const;
};

/// One glTF primitive placed by one node, in world space.
struct MeshInstance {
  std::uint32_t gltf_node = 0;
  std::uint32_t gltf_mesh = 0;
  std::uint32_t gltf_primitive = 0;
  std::vector<glm::vec3> positions;  ///< world space, metres
  std::vector<glm::vec3> normals;    ///< world space, unit; from the file or area-weighted
  std::vector<glm::vec2> uvs;        ///< TEXCOORD_0, empty when the primitive has none
  std::vector<std::uint32_t> indices;  ///< 3 per triangle, counter-clockwise = front face
  glm::vec3 albedo_factor{1.0f};     ///< baseColorFactor.rgb (linear)
  /// The glTF node's world transform (positions and normals are already in world space): the
  /// frame of the mesh's oriented bounding box (identity for meshes built in code).
  glm::mat4 node_to_world{1.0f};
  int albedo_texture = -1;           ///< index into Scene::textures, -1 for none
  /// Emitted radiance of the front face (material emissiveFactor, linear RGB, cd m^-2; the
  /// back face emits nothing): a light source for bakes and renders that use the scene's lights.
  glm::vec3 emissive_factor{0.0f};
  /// Material emissiveTexture (index into Scene::textures, linear RGB), -1 for none: the emitted
  /// radiance is emissive_factor x its texel at the hit uv (uvs: the base colour's TEXCOORD set).
  int emissive_texture = -1;

  std::size_t triangle_count() const { return indices.size() / 3; }
};

struct Scene {
  std::vector<MeshInstance> meshes;
  std::vector<AlbedoTexture> textures;
  /// KHR_lights_punctual lights placed by the scene's nodes, world space (node order, depth first).
  std::vector<PunctualLight> lights;
  std::string source_path;        ///< the file it was loaded from ("" when built in code)
  std::uint64_t source_hash = 0;  ///< XXH3-64 of the file's bytes (0 when built in code)

  /// Axis-aligned bounds of every vertex; min > max when the scene is empty.
  void bounds(glm::vec3& lo, glm::vec3& hi) const;
  std::size_t vertex_count() const;
  std::size_t triangle_count() const;
  /// Meshes whose emissive_factor is non-zero.
  std::size_t emissive_mesh_count() const;
  /// Punctual lights or emissive surfaces: what LightSources::kAuto takes as "the file has lights".
  bool has_lights() const { return !lights.empty() || emissive_mesh_count() > 0; }
};

struct LoadOptions {
  /// Degenerate (zero-area or repeated-index) triangles are an error by default, since they
  /// usually mean a broken exporter; when true they are dropped silently instead.
  bool drop_degenerate_triangles = false;
};

/// Loads a .gltf or .glb file (the extension does not matter, the content decides).
///
/// Supported: the default scene's node hierarchy (matrix or TRS), several primitives per mesh,
/// indexed and non-indexed TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN, KHR_draco_mesh_compression,
/// baseColorFactor x baseColorTexture (TEXCOORD_0). Points and lines are skipped.
/// Refused with a message naming the file and the problem: a name in extensionsRequired this
/// loader does not know; a buffer or image uri that is absolute or leaves the scene's folder
/// (data: uris are fine); missing buffers; accessors or indices out of range; sparse accessors;
/// NaN or infinite positions; degenerate triangles (unless LoadOptions says otherwise).
format::Result<Scene> load_gltf(const std::string& path, const LoadOptions& options = {});
/// The same on a .gltf's or .glb's bytes in memory; `name` stands for the file in errors. There
/// is no folder: buffers and images must be data: uris or the .glb's BIN chunk, any other uri is
/// refused. source_path is left empty, source_hash is the hash of `bytes`.
format::Result<Scene> load_gltf_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                       const LoadOptions& options = {});

struct SaveOptions {
  bool binary = false;  ///< .glb (one file) instead of .gltf + a data: uri buffer
  bool draco = false;   ///< meshes compressed with KHR_draco_mesh_compression (required)
  int draco_position_bits = 14;
};

/// Writes the scene as glTF 2.0: one node per mesh instance with the world-space geometry
/// (identity transform), one material per instance. Textures are written as PNG data: uris.
/// The file is written atomically.
format::Result<void> save_gltf(const Scene& scene, const std::string& path, const SaveOptions& options = {});

}  // namespace overcast::baker
