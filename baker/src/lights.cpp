// Punctual lights (lights.hpp): validation and the KHR_lights_punctual falloff.
#include <overcast/baker/lights.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include <overcast/baker/scene.hpp>

namespace overcast::baker {

namespace {
constexpr float kHalfPi = 1.57079632679489662f;
bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

std::string punctual_light_problem(const PunctualLight& l) {
  if (!std::isfinite(l.intensity)) return "intensity is not a finite number";
  if (l.intensity < 0.0f) return "intensity is negative";
  if (!finite3(l.color)) return "color is not finite";
  if (l.color.x < 0.0f || l.color.y < 0.0f || l.color.z < 0.0f) return "color has a negative channel";
  if (!finite3(l.position)) return "position is not finite";
  if (!finite3(l.direction) || !(glm::length(l.direction) > 0.5f)) return "direction is not a unit vector";
  if (!std::isfinite(l.range) || l.range < 0.0f) return "range must be a positive number of metres";
  if (l.type == PunctualLight::Type::kSpot) {
    if (!std::isfinite(l.inner_cone) || !std::isfinite(l.outer_cone)) return "spot cone angles are not finite";
    if (l.inner_cone < 0.0f) return "spot innerConeAngle is negative";
    if (!(l.outer_cone > l.inner_cone)) return "spot outerConeAngle must be larger than innerConeAngle";
    if (l.outer_cone > kHalfPi + 1e-6f) return "spot outerConeAngle exceeds pi / 2";
  }
  return {};
}

float range_falloff(float distance, float range) {
  if (!(range > 0.0f)) return 1.0f;
  const float r = distance / range;
  const float r2 = r * r;
  return std::clamp(1.0f - r2 * r2, 0.0f, 1.0f);
}

float spot_falloff(const PunctualLight& l, float cos_angle) {
  const float co = std::cos(l.outer_cone), ci = std::cos(l.inner_cone);
  const float t = std::clamp((cos_angle - co) / std::max(1e-3f, ci - co), 0.0f, 1.0f);
  return t * t;
}

LightSample sample_light(const PunctualLight& l, const glm::vec3& p) {
  LightSample s;
  if (l.type == PunctualLight::Type::kDirectional) {
    s.to_light = -l.direction;
    s.distance = std::numeric_limits<float>::infinity();
    s.irradiance = l.color * l.intensity;
    return s;
  }
  const glm::vec3 v = l.position - p;
  const float d2 = glm::dot(v, v);
  if (!(d2 > 0.0f)) return s;
  const float d = std::sqrt(d2);
  s.to_light = v / d;
  s.distance = d;
  float k = range_falloff(d, l.range) / d2;
  if (l.type == PunctualLight::Type::kSpot) k *= spot_falloff(l, glm::dot(l.direction, -s.to_light));
  s.irradiance = l.color * (l.intensity * k);
  return s;
}

std::string_view light_sources_name(LightSources s) {
  switch (s) {
    case LightSources::kSky: return "sky";
    case LightSources::kLights: return "lights";
    case LightSources::kBoth: return "both";
    case LightSources::kAuto: break;
  }
  return "auto";
}

std::optional<LightSources> parse_light_sources(std::string_view name) {
  if (name == "auto") return LightSources::kAuto;
  if (name == "sky") return LightSources::kSky;
  if (name == "lights") return LightSources::kLights;
  if (name == "both") return LightSources::kBoth;
  return std::nullopt;
}

std::size_t Scene::emissive_mesh_count() const {
  std::size_t n = 0;
  for (const MeshInstance& m : meshes) n += (m.emissive_factor.x > 0.0f || m.emissive_factor.y > 0.0f || m.emissive_factor.z > 0.0f);
  return n;
}

glm::vec3 surface_emission(const Scene& scene, std::uint32_t mesh, std::uint32_t triangle, float u, float v) {
  const MeshInstance& m = scene.meshes[mesh];
  glm::vec3 e = m.emissive_factor;
  if (!(e.x > 0.0f || e.y > 0.0f || e.z > 0.0f)) return glm::vec3(0.0f);
  // The emissive texture's own uv set (KHR_texture_transform applied), else the base colour's.
  const std::vector<glm::vec2>& uvs = m.emissive_uvs.size() == m.positions.size() ? m.emissive_uvs : m.uvs;
  if (m.emissive_texture >= 0 && static_cast<std::size_t>(m.emissive_texture) < scene.textures.size() &&
      uvs.size() == m.positions.size() && (static_cast<std::size_t>(triangle) + 1) * 3 <= m.indices.size()) {
    const std::uint32_t* tri = &m.indices[static_cast<std::size_t>(triangle) * 3];
    const glm::vec2 uv = uvs[tri[0]] * (1.0f - u - v) + uvs[tri[1]] * u + uvs[tri[2]] * v;
    e *= scene.textures[static_cast<std::size_t>(m.emissive_texture)].sample(uv);
  }
  return e;
}

Result<LightSources> resolve_light_sources(LightSources requested, const Scene& scene) {
  if (requested == LightSources::kAuto) return scene.has_lights() ? LightSources::kBoth : LightSources::kSky;
  if (requested != LightSources::kSky && !scene.has_lights()) {
    return Error{ErrorCode::kInvalidArgument,
                         "light sources '" + std::string(light_sources_name(requested)) +
                             "' need lights, but the scene has no KHR_lights_punctual light and no emissive material"};
  }
  return requested;
}

}  // namespace overcast::baker
