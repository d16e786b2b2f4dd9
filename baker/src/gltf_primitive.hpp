// Private pieces of glTF -> Scene conversion (gltf_convert.cpp) that live in their own files:
// materials and textures (gltf_material.cpp) and Draco primitives (gltf_draco.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <overcast/baker/gltf_accessor.hpp>
#include <overcast/baker/scene.hpp>

namespace tinygltf {
class Model;
class Value;
}  // namespace tinygltf

namespace overcast::baker::detail {


/// A texture a material uses: which texture, which uv set, and its KHR_texture_transform
/// (u' = m[0] u + m[1] v + m[2], v' = m[3] u + m[4] v + m[5]).
struct TextureRef {
  int texture = -1;
  int texcoord = 0;
  std::array<double, 6> m{1, 0, 0, 0, 1, 0};
};

/// A material as the baker uses it.
struct MaterialInfo {
  glm::vec3 albedo{1.0f};
  float alpha = 1.0f;
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;
  TextureRef albedo_texture;
  glm::vec3 emissive{0.0f};
  TextureRef emissive_texture;
};

/// A primitive decoded in object space, before any node transform.
struct DecodedPrimitive {
  std::vector<glm::dvec3> pos, nrm;
  std::vector<std::uint32_t> tris;
  std::vector<glm::vec2> uvs, emissive_uvs;
  MaterialInfo material;
  int albedo_texture = -1, emissive_texture = -1;  // Scene::textures
};

/// The materials and textures of one model, each texture decoded once into `textures()`.
class Materials {
 public:
  Materials(const std::string& path, const tinygltf::Model& model, const std::filesystem::path* folder)
      : path_(path), model_(model), folder_(folder) {}

  /// Material `material_index` (-1: none) into out.material and its texture indices; `where`
  /// ("mesh M primitive P") names the primitive in errors.
  Result<void> material(const std::string& where, int material_index, DecodedPrimitive& out);

  /// The decoded textures (Scene::textures), moved out.
  std::vector<AlbedoTexture> take_textures() { return std::move(textures_); }

 private:
  Result<int> texture(const std::string& where, int tex, const std::string& role);

  const std::string& path_;
  const tinygltf::Model& model_;
  const std::filesystem::path* folder_;
  std::vector<AlbedoTexture> textures_;
  std::map<int, int> image_to_texture_;
};

/// uvs through the texture's KHR_texture_transform.
void transform_uvs(std::vector<glm::vec2>& uvs, const TextureRef& ref);

/// Attributes and faces of a Draco-compressed primitive (object space); `ext` is its
/// KHR_draco_mesh_compression object, `where` names it in errors.
Result<void> decode_draco(const std::string& path, gltf::AccessorReader& reader, const std::string& where,
                          const tinygltf::Value& ext, DecodedPrimitive& out, int albedo_set, int emissive_set);

}  // namespace overcast::baker::detail
