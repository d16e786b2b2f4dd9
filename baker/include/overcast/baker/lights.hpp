// Punctual lights (glTF KHR_lights_punctual) and the choice of light sources a bake or a
// reference render uses. Units and falloff: spec/lighting.md section 12.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// One KHR_lights_punctual light placed by a node, in world space. `intensity` is in the
/// extension's units: lux (lm m^-2) for directional lights, candela (lm sr^-1) for point and spot
/// lights. overcast's radiance unit is cd m^-2 (nit), so its irradiance unit is the lux and the
/// light enters the bake with factor 1 (spec/lighting.md 12.1).
struct PunctualLight {
  enum class Type { kDirectional, kPoint, kSpot };
  Type type = Type::kPoint;
  std::string name;                 ///< the light's name, or "light N" when it has none
  glm::vec3 color{1.0f};            ///< linear RGB, each channel >= 0
  float intensity = 1.0f;           ///< lux (directional) or candela (point, spot), >= 0
  glm::vec3 position{0.0f};         ///< world space, metres (point, spot)
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  ///< unit, the way the light travels (node's -Z)
  float range = 0.0f;               ///< metres; 0 = infinite (point, spot)
  float inner_cone = 0.0f;          ///< radians, 0 <= inner < outer (spot)
  float outer_cone = 0.78539816f;   ///< radians, <= pi / 2 (spot)
};

/// An empty string when the light is usable, else what is wrong with it ("intensity is
/// negative", ...): NaN or infinite values, negative intensity or colour, range < 0, cone angles
/// out of 0 <= inner < outer <= pi / 2, a zero direction.
std::string punctual_light_problem(const PunctualLight& light);

/// The extension's range falloff, clamp(1 - (d / range)^4, 0, 1) (1 when range is 0: infinite).
float range_falloff(float distance, float range);
/// The extension's smooth cone falloff for cos_angle = cos of the angle between the spot's axis
/// and the direction from the light to the point: t = clamp((cos_angle - cos outer) /
/// max(1e-3, cos inner - cos outer), 0, 1), falloff t^2 (1 inside the inner cone, 0 outside the outer).
float spot_falloff(const PunctualLight& light, float cos_angle);

/// Unshadowed light arriving at p: the irradiance on a surface facing the light (lux per
/// channel: colour x intensity x falloff / d^2, or colour x intensity for directional lights),
/// the unit direction from p towards the light and the distance to it (infinity for directional).
/// Zero irradiance where p is at the light's position.
struct LightSample {
  glm::vec3 irradiance{0.0f};
  glm::vec3 to_light{0.0f, 1.0f, 0.0f};
  float distance = 0.0f;
};
LightSample sample_light(const PunctualLight& light, const glm::vec3& p);

/// Which light a bake or a render uses: the sky, the scene's lights (punctual lights and
/// emissive surfaces), or both. kAuto: both when the scene has lights, else the sky.
enum class LightSources { kAuto, kSky, kLights, kBoth };

std::string_view light_sources_name(LightSources s);  ///< "auto", "sky", "lights", "both"
std::optional<LightSources> parse_light_sources(std::string_view name);

struct Scene;
/// Emitted radiance of the front face of triangle `triangle` of mesh `mesh` at barycentrics (u, v)
/// of its vertices 1 and 2: emissive_factor x the emissive texture's texel there (lighting.md 12.1).
glm::vec3 surface_emission(const Scene& scene, std::uint32_t mesh, std::uint32_t triangle, float u, float v);
/// kSky, kLights or kBoth: kAuto becomes kBoth when the scene has lights (Scene::has_lights),
/// else kSky. kLights or kBoth on a scene without lights is an error (kInvalidArgument) naming
/// what is missing: the bake would be black or the choice would be a no-op by mistake.
Result<LightSources> resolve_light_sources(LightSources requested, const Scene& scene);

}  // namespace overcast::baker
