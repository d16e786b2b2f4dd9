// The path-traced reference view: what a rendered view of the bake should look like. The same
// Embree tracer, sky and Lambertian materials the baker uses, through a pinhole camera with the
// renderers' conventions, so `overcast compare` can hold a shaded image against the truth.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// Pinhole camera. Pixel (x, y), row 0 at the top, looks through its centre (x + 0.5, y + 0.5):
/// the view of glm::lookAtRH(eye, target, up) with a vertical field of view fovy and aspect
/// width / height, exactly the frame the raster backends build.
struct ReferenceCamera {
  glm::vec3 eye{0.0f, 1.0f, 5.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_degrees = 60.0f;
};

struct ReferenceSettings {
  std::uint32_t width = 160;
  std::uint32_t height = 120;
  std::uint32_t paths = 256;   ///< cosine-weighted paths per pixel (the irradiance estimate)
  std::uint32_t bounces = kDefaultBounces;  ///< Lambertian bounces after the first hit off the visible surface, at most
  std::uint64_t seed = 1;
  unsigned threads = 0;        ///< 0 = every hardware thread; the image does not depend on it
  glm::vec3 background{0.0f};  ///< radiance of pixels that see no geometry (alpha 0)
  /// What emits (Tracer::create); resolved against the scene (resolve_light_sources), so kAuto
  /// uses the scene's lights when it has any, and kLights on a scene without lights is an error.
  LightSources light_sources = LightSources::kAuto;
};

/// Linear RGBA, rows top to bottom, alpha 1 where geometry was hit. A hit pixel holds the exit
/// radiance of a Lambertian surface, albedo / pi x irradiance, the irradiance estimated by
/// `paths` cosine-weighted paths from the visible point (both faces shade; the normal faces the
/// viewer, as in the raster backends). The albedo is the material's base colour factor, as the
/// raster backends shade (bounces use the full textured albedo, as in the bake). Punctual lights
/// are sampled by next-event estimation (shadow rays) at the visible point and at every bounce;
/// a visible emissive front face adds its emission to the pixel.
struct ReferenceImage {
  std::uint32_t width = 0, height = 0;
  std::vector<float> rgba;
  std::uint64_t rays = 0;
  double seconds = 0.0;
};

/// Rows done so far of the total, called on the calling thread about 10 times a second.
using ReferenceProgress = std::function<void(std::uint32_t rows_done, std::uint32_t rows)>;

/// kInvalidArgument for sizes out of 1..8192, paths 0, a degenerate camera, a bad scene.
/// Deterministic: pixel i draws from stream_id(seed, kReferencePhase, i).
Result<ReferenceImage> render_reference(const Scene& scene, const Sky& sky, const ReferenceCamera& camera,
                                                const ReferenceSettings& settings,
                                                const ReferenceProgress& progress = {});

/// Unit direction of the ray through the centre of pixel (x, y).
glm::vec3 reference_ray(const ReferenceCamera& camera, std::uint32_t width, std::uint32_t height,
                        std::uint32_t x, std::uint32_t y);

}  // namespace overcast::baker
