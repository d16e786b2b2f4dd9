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

#include <overcast/baker/animation.hpp>
#include <overcast/baker/lights.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// A base-colour texture decoded to linear RGB (sRGB transfer removed), row 0 = top of the image
/// (glTF's uv (0,0) is the top-left corner).
struct AlbedoTexture {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> texels;  ///< width * height, row-major
  /// The image's alpha channel (linear, 0..1), width * height; empty when the image has none or
  /// it is 1 everywhere.
  std::vector<float> alpha;
  /// Nearest texel with glTF's default REPEAT wrapping; white when the texture is empty.
  glm::vec3 sample(const glm::vec2& uv) const;
  /// The same texel's alpha; 1 when there is no alpha channel.
  float sample_alpha(const glm::vec2& uv) const;
  /// Index of the nearest texel to uv (REPEAT wrapping; non-finite uv reads texel 0); width and
  /// height must be positive.
  std::size_t texel_index(const glm::vec2& uv) const;
};

/// glTF's material.alphaMode.
enum class AlphaMode : std::uint8_t {
  kOpaque,  ///< every hit counts
  kMask,    ///< a hit counts when alpha >= alpha_cutoff (the rest is a hole)
  kBlend,   ///< a hit counts with probability alpha (coverage), deterministic per ray
};

/// One glTF primitive placed by one node, in world space.
struct MeshInstance {
  std::uint32_t gltf_node = 0;
  std::uint32_t gltf_mesh = 0;
  std::uint32_t gltf_primitive = 0;
  std::vector<glm::vec3> positions;  ///< world space, metres
  /// World space, unit: the file's NORMAL; a primitive without one gets flat normals (glTF 2.0
  /// 3.7.2.1), each of its triangles with 3 vertices of its own (see source_vertices).
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;        ///< TEXCOORD_0, empty when the primitive has none
  std::vector<std::uint32_t> indices;  ///< 3 per triangle, counter-clockwise = front face
  /// Empty when vertex i is the primitive's glTF vertex i. For a primitive without NORMAL, whose
  /// triangles were given vertices of their own for their flat normals: the glTF vertex each
  /// vertex was copied from (what export and convert map the file's attributes through).
  std::vector<std::uint32_t> source_vertices;
  glm::vec3 albedo_factor{1.0f};     ///< baseColorFactor.rgb (linear)
  /// The glTF node's world transform (positions and normals are already in world space): the
  /// frame of the mesh's oriented bounding box (identity for meshes built in code).
  glm::mat4 node_to_world{1.0f};
  int albedo_texture = -1;           ///< index into Scene::textures, -1 for none
  /// Which instance of the node's EXT_mesh_gpu_instancing this is (0 without the extension).
  std::uint32_t gltf_instance = 0;
  /// Alpha: baseColorFactor.a x the albedo texture's alpha at the hit uv (`uvs`, which already
  /// carry the base colour texture's KHR_texture_transform).
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;  ///< alphaCutoff (kMask only)
  float alpha_factor = 1.0f;  ///< baseColorFactor.a (or diffuseFactor.a)
  /// Emitted radiance of the front face (the back face emits nothing), linear RGB, cd m^-2:
  /// emissiveFactor x KHR_materials_emissive_strength (0 for none): a light source for bakes and
  /// renders that use the scene's lights. At a hit it is scaled by the emissive texture's texel at
  /// emissive_uvs (uvs when emissive_uvs is empty).
  glm::vec3 emissive_factor{0.0f};
  int emissive_texture = -1;             ///< index into Scene::textures (sRGB decoded), -1 for none
  std::vector<glm::vec2> emissive_uvs;  ///< the emissive texture's uv set, transformed; empty: uvs

  std::size_t triangle_count() const { return indices.size() / 3; }
};

/// What the loader skipped rather than refusing the file.
struct LoadSummary {
  std::size_t degenerate_triangles = 0;  ///< zero area or a repeated index (world space)
  std::size_t non_finite_triangles = 0;  ///< a vertex with a NaN or infinite position
  std::size_t point_line_primitives = 0;
  /// One line per kind of thing ignored or approximated (points/lines, skins, morph targets, ...).
  std::vector<std::string> notes;
};

struct Scene {
  /// The static level geometry: what the bake traces (occluders, emitters) and lights.
  std::vector<MeshInstance> meshes;
  /// The meshes of dynamic nodes (spec/lighting.md 13: moved by an animation channel on the node
  /// or an ancestor, skinned to an animated joint, or marked `extras.overcast.dynamic`), placed
  /// in the pose the file stores. Not in `meshes`: the bake neither traces nor lights them; the
  /// runtime lights each through its atlas block.
  std::vector<MeshInstance> dynamic_meshes;
  /// The file's node graph and its translation/rotation/scale channels: animation.motion(node, t)
  /// moves a dynamic mesh of that node (placed at rest) to where it is at time t. Empty when built
  /// in code.
  SceneAnimation animation;
  std::vector<AlbedoTexture> textures;
  /// KHR_lights_punctual lights placed by the scene's nodes, world space (node order, depth first).
  std::vector<PunctualLight> lights;
  std::string source_path;        ///< the file it was loaded from ("" when built in code)
  std::uint64_t source_hash = 0;  ///< XXH3-64 of the file's bytes (0 when built in code)
  LoadSummary load_summary;       ///< empty when built in code

  /// Axis-aligned bounds of every vertex; min > max when the scene is empty.
  void bounds(glm::vec3& lo, glm::vec3& hi) const;
  std::size_t vertex_count() const;
  std::size_t triangle_count() const;
  /// Meshes whose emissive_factor is non-zero.
  std::size_t emissive_mesh_count() const;
  /// Punctual lights or emissive surfaces: what LightSources::kAuto takes as "the file has lights".
  bool has_lights() const { return !lights.empty() || emissive_mesh_count() > 0; }
  /// Moves dynamic_meshes to the end of meshes: every object in place, as static geometry (the
  /// path-traced reference of one frame).
  void place_dynamic_as_static();
};

struct LoadOptions {
  /// Degenerate (zero-area or repeated-index) and non-finite triangles are skipped and counted
  /// in Scene::load_summary by default; false refuses the file at the first one instead.
  bool drop_degenerate_triangles = true;
};

/// Loads a .gltf or .glb file (the extension does not matter, the content decides).
///
/// Supported: the default scene's node hierarchy (matrix or TRS), several primitives per mesh,
/// indexed and non-indexed TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN, sparse accessors,
/// KHR_draco_mesh_compression, EXT_meshopt_compression, KHR_mesh_quantization,
/// EXT_mesh_gpu_instancing (one MeshInstance per instance), baseColorFactor x baseColorTexture
/// with KHR_texture_transform and any TEXCOORD_n, KHR_materials_pbrSpecularGlossiness (diffuse as
/// albedo), KHR_materials_unlit, alphaMode / alphaCutoff, emissiveFactor x emissiveTexture x
/// KHR_materials_emissive_strength. Skinned meshes and morph targets are taken in their bind
/// pose (the stored positions). Points and lines, degenerate and non-finite triangles are skipped
/// and counted in Scene::load_summary (baker/README.md lists every extension).
/// Refused with a message naming the file and the problem: a name in extensionsRequired this
/// loader does not know; a buffer or image uri that is absolute or leaves the scene's folder
/// (data: uris are fine); missing buffers or (used) images, named with the path tried;
/// accessors or indices out of range.
Result<Scene> load_gltf(const std::string& path, const LoadOptions& options = {});
/// The same on a .gltf's or .glb's bytes in memory; `name` stands for the file in errors. There
/// is no folder: buffers and images must be data: uris or the .glb's BIN chunk, any other uri is
/// refused. source_path is left empty, source_hash is the hash of `bytes`.
Result<Scene> load_gltf_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                       const LoadOptions& options = {});

/// A dynamic mesh's motion for save_gltf: a LINEAR translation channel on its node (metres, from
/// its rest pose; keyframe times in seconds, strictly increasing, one translation per time).
struct TranslationTrack {
  std::size_t dynamic_mesh = 0;  ///< index into Scene::dynamic_meshes
  std::vector<float> times;
  std::vector<glm::vec3> translations;
};

struct SaveOptions {
  bool binary = false;  ///< .glb (one file) instead of .gltf + a data: uri buffer
  bool draco = false;   ///< meshes compressed with KHR_draco_mesh_compression (required)
  int draco_position_bits = 14;
  std::vector<TranslationTrack> tracks = {};  ///< one animation holding every track
};

/// Writes the scene as glTF 2.0: one node per mesh instance with the world-space geometry
/// (identity transform), one material per instance. Textures are written as PNG data: uris.
/// Scene::dynamic_meshes follow the static ones, each node marked `extras.overcast.dynamic`
/// (spec/lighting.md 13) and moved by its track, if it has one. The file is written atomically;
/// a track naming no dynamic mesh, or with bad keyframes, is kInvalidArgument.
Result<void> save_gltf(const Scene& scene, const std::string& path, const SaveOptions& options = {});

}  // namespace overcast::baker
