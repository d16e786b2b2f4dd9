// One frame's request (camera, features, cone parameters, image size) and the image a backend
// returns: linear HDR RGBA, rows top to bottom, pixel values the exit radiance of a Lambertian
// surface (albedo / pi times irradiance).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/render/result.hpp>

namespace overcast::render {

struct Camera {
  glm::vec3 eye{0.0f, 1.0f, 5.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_degrees = 60.0f;  ///< vertical field of view, in (0, 180)
  float z_near = 0.05f;        ///< metres
  float z_far = 500.0f;
};

/// Feature switches (all on by default). With all off the shading is plain SH3 irradiance of
/// the atlas at the pixel (the benchmark baseline).
struct Features {
  bool masking = true;          ///< triple-product hemisphere masking before extraction
  bool dominant = true;         ///< per-pixel dominant light extraction
  bool dering = true;           ///< runtime deringing: less extraction away from the pre-mask direction
  bool occlusion = true;        ///< probe occlusion when interpolating probes into the atlas
  /// With occlusion: an atlas-lit object's shadow on its surroundings, as its own corners see them
  /// (runtime::shadow_surroundings, spec/lighting.md 11)
  bool object_shadow = true;
  bool hybrid = true;           ///< vertex luminance with atlas chroma (meshes that have it)
  bool cone_dominant = true;    ///< wide screen-space cone: soft self-shadow of the dominant light
  bool cone_direct = true;      ///< narrow cone: shadow of the sun / local light

  /// All switches off.
  static Features none();
  /// Parses "all", "none", or a comma list of names, each optionally prefixed by '-' (off) or
  /// '+'/nothing (on), applied left to right starting from all on: "-masking,-cone_direct".
  /// Names: masking, dominant, dering, occlusion, object_shadow, hybrid, cone, cone_dominant,
  /// cone_direct.
  static Result<Features> parse(const std::string& text);
  std::string to_string() const;
};

/// Screen-space cone tracing parameters (the depth buffer as a height field).
struct ConeParams {
  float dominant_tan_half_angle = 0.35f;  ///< wide cone for the extracted light
  /// Pixels lit by the probes alone (no vertex luminance) widen the dominant light's cone to the
  /// angular radius of its lobe (IrradianceTerms::lobe_tan_half), at most this; >= the narrowest.
  float dominant_max_tan_half_angle = 1.0f;
  float direct_tan_half_angle = 0.06f;    ///< narrow cone for the sun / local light
  float max_distance = 2.0f;              ///< metres marched from the surface
  float thickness = 0.5f;                 ///< metres: deeper height-field differences are not occluders
  std::uint32_t steps = 16;               ///< samples along the cone axis, 1..64
};

struct RenderRequest {
  Camera camera;
  std::uint32_t width = 160;   ///< pixels, 1..8192
  std::uint32_t height = 120;
  Features features;
  ConeParams cone;
  glm::vec3 background{0.0f};  ///< radiance where no geometry was hit
};

/// A linear HDR RGBA float image, rows top to bottom; alpha is 1 where geometry was hit, else 0.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> rgba;  ///< width * height * 4
  glm::vec3 rgb(std::uint32_t x, std::uint32_t y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
    return {rgba[i], rgba[i + 1], rgba[i + 2]};
  }
  float alpha(std::uint32_t x, std::uint32_t y) const {
    return rgba[(static_cast<std::size_t>(y) * width + x) * 4 + 3];
  }
};

/// Checks a request: a non-empty image, a camera that looks somewhere, finite values. Shared by
/// backends.
Result<void> validate_request(const RenderRequest& request);

}  // namespace overcast::render
