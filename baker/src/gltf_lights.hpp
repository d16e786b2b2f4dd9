// KHR_lights_punctual in the glTF loader (gltf_lights.cpp): kept apart from gltf_convert.cpp.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include <overcast/baker/lights.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/format/result.hpp>

namespace tinygltf {
class Model;
class Node;
struct Material;
}

namespace overcast::baker::detail {

/// When node `node_index` (world transform `world`) carries a KHR_lights_punctual light, appends
/// it to `out` in world space. Errors (kInvalidArgument, naming `path`, the light and the node):
/// a light index that does not exist, an unknown type, a colour that is not 3 numbers, a
/// negative, NaN or infinite intensity or colour, a negative range, spot cone angles outside
/// 0 <= inner < outer <= pi / 2.
Result<void> node_light(const std::string& path, const tinygltf::Model& model, const tinygltf::Node& node,
                                int node_index, const glm::dmat4& world, std::vector<PunctualLight>& out);

/// Appends each light as a node (translation = position, rotation taking -Z to its direction)
/// and the model's KHR_lights_punctual list; adds the name to extensionsUsed (save_gltf).
void add_lights_to_model(tinygltf::Model& model, const std::vector<PunctualLight>& lights);

}  // namespace overcast::baker::detail
