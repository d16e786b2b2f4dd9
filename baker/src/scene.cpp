// Scene, MeshInstance and AlbedoTexture queries (bounds, counts, texture sampling).
#include <algorithm>
#include <cmath>
#include <limits>

#include <overcast/baker/scene.hpp>

namespace overcast::baker {

std::size_t AlbedoTexture::texel_index(const glm::vec2& uv) const {
  const float fu = std::isfinite(uv.x) ? uv.x - std::floor(uv.x) : 0.0f;
  const float fv = std::isfinite(uv.y) ? uv.y - std::floor(uv.y) : 0.0f;
  int x = static_cast<int>(fu * static_cast<float>(width));
  int y = static_cast<int>(fv * static_cast<float>(height));
  x = std::clamp(x, 0, width - 1);
  y = std::clamp(y, 0, height - 1);
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
}

glm::vec3 AlbedoTexture::sample(const glm::vec2& uv) const {
  if (width <= 0 || height <= 0 || texels.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return glm::vec3(1.0f);
  }
  return texels[texel_index(uv)];
}

float AlbedoTexture::sample_alpha(const glm::vec2& uv) const {
  if (width <= 0 || height <= 0 || alpha.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return 1.0f;
  }
  const std::size_t at = texel_index(uv);
  return alpha[at];
}

void Scene::place_dynamic_as_static() {
  for (MeshInstance& m : dynamic_meshes) meshes.push_back(std::move(m));
  dynamic_meshes.clear();
}

void Scene::bounds(glm::vec3& lo, glm::vec3& hi) const {
  lo = glm::vec3(std::numeric_limits<float>::max());
  hi = glm::vec3(-std::numeric_limits<float>::max());
  for (const MeshInstance& m : meshes) {
    for (const glm::vec3& p : m.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
}

std::size_t Scene::vertex_count() const {
  std::size_t n = 0;
  for (const MeshInstance& m : meshes) n += m.positions.size();
  return n;
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  for (const MeshInstance& m : meshes) n += m.triangle_count();
  return n;
}

}  // namespace overcast::baker
