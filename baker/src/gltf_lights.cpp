// KHR_lights_punctual: the lights tinygltf parsed, placed by their nodes and checked.
#include "gltf_lights.hpp"

#include <cmath>

#include <glm/geometric.hpp>
#include <tiny_gltf.h>

#include "gltf_util.hpp"

namespace overcast::baker::detail {

Result<void> node_light(const std::string& path, const tinygltf::Model& model, const tinygltf::Node& node,
                                int node_index, const glm::dmat4& world, std::vector<PunctualLight>& out) {
  const auto ext = node.extensions.find("KHR_lights_punctual");
  if (ext == node.extensions.end()) return {};
  const std::string where_node = "node " + std::to_string(node_index);
  const tinygltf::Value& v = ext->second;
  if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt()) {
    return scene_error(path, where_node + ": KHR_lights_punctual has no integer 'light' index");
  }
  const int index = v.Get("light").GetNumberAsInt();
  if (index < 0 || static_cast<std::size_t>(index) >= model.lights.size()) {
    return scene_error(path, where_node + " uses KHR_lights_punctual light " + std::to_string(index) +
                                 ", which does not exist (" + std::to_string(model.lights.size()) + " lights)");
  }
  const tinygltf::Light& src = model.lights[static_cast<std::size_t>(index)];
  PunctualLight l;
  l.name = src.name.empty() ? "light " + std::to_string(index) : src.name;
  const std::string where = "light " + std::to_string(index) + " '" + l.name + "' (" + where_node + ")";
  if (src.type == "directional") {
    l.type = PunctualLight::Type::kDirectional;
  } else if (src.type == "point") {
    l.type = PunctualLight::Type::kPoint;
  } else if (src.type == "spot") {
    l.type = PunctualLight::Type::kSpot;
  } else {
    return scene_error(path, where + " has unknown type '" + src.type + "' (directional, point or spot)");
  }
  if (!src.color.empty()) {
    if (src.color.size() != 3) return scene_error(path, where + ": color must be 3 numbers");
    l.color = glm::vec3(static_cast<float>(src.color[0]), static_cast<float>(src.color[1]), static_cast<float>(src.color[2]));
  }
  l.intensity = static_cast<float>(src.intensity);
  // tinygltf stores an absent range as 0: infinite, as the extension says for an absent one.
  l.range = static_cast<float>(src.range);
  l.inner_cone = static_cast<float>(src.spot.innerConeAngle);
  l.outer_cone = static_cast<float>(src.spot.outerConeAngle);
  const glm::dvec4 pos = world * glm::dvec4(0.0, 0.0, 0.0, 1.0);
  const glm::dvec3 dir = glm::dvec3(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
  const double len = glm::length(dir);
  l.position = glm::vec3(pos);
  l.direction = len > 1e-12 && std::isfinite(len) ? glm::vec3(dir / len) : glm::vec3(0.0f);
  if (src.intensity > 3.0e38 || src.range > 3.0e38) return scene_error(path, where + ": intensity or range out of range");
  if (const std::string problem = punctual_light_problem(l); !problem.empty()) {
    return scene_error(path, where + ": " + problem + (l.direction == glm::vec3(0.0f) ? " (the node's transform is singular)" : ""));
  }
  out.push_back(std::move(l));
  return {};
}

void add_lights_to_model(tinygltf::Model& model, const std::vector<PunctualLight>& lights) {
  for (const PunctualLight& l : lights) {
    tinygltf::Light g;
    g.name = l.name;
    g.type = l.type == PunctualLight::Type::kDirectional ? "directional" : l.type == PunctualLight::Type::kPoint ? "point" : "spot";
    g.color = {static_cast<double>(l.color.x), static_cast<double>(l.color.y), static_cast<double>(l.color.z)};
    g.intensity = static_cast<double>(l.intensity);
    g.range = static_cast<double>(l.range);
    g.spot.innerConeAngle = static_cast<double>(l.inner_cone);
    g.spot.outerConeAngle = static_cast<double>(l.outer_cone);
    model.lights.push_back(g);
    tinygltf::Node node;
    node.translation = {static_cast<double>(l.position.x), static_cast<double>(l.position.y), static_cast<double>(l.position.z)};
    // The shortest rotation from -Z to the direction (half-way quaternion); -Z to +Z: about +Y.
    const glm::dvec3 a(0.0, 0.0, -1.0), b = glm::normalize(glm::dvec3(l.direction));
    const double w = 1.0 + glm::dot(a, b);
    const glm::dvec3 c = glm::cross(a, b);
    glm::dvec4 q = w > 1e-9 ? glm::dvec4(c, w) : glm::dvec4(0.0, 1.0, 0.0, 0.0);  // (x, y, z, w)
    q /= glm::length(q);
    node.rotation = {q.x, q.y, q.z, q.w};
    tinygltf::Value::Object ext;
    ext["light"] = tinygltf::Value(static_cast<int>(model.lights.size() - 1));
    node.extensions["KHR_lights_punctual"] = tinygltf::Value(ext);
    model.nodes.push_back(node);
  }
}

}  // namespace overcast::baker::detail
