// The path-traced reference view (reference.hpp).
#include <overcast/baker/reference.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include <glm/geometric.hpp>

#include <overcast/baker/tracer.hpp>
#include "parallel.hpp"

namespace overcast::baker {


namespace {
constexpr std::uint32_t kReferencePhase = 0x52454631u;  // "REF1": its own random streams
constexpr float kPi = 3.14159265358979323846f;
}  // namespace

glm::vec3 reference_ray(const ReferenceCamera& camera, std::uint32_t width, std::uint32_t height, std::uint32_t x,
                        std::uint32_t y) {
  const glm::vec3 f = glm::normalize(camera.target - camera.eye);
  const glm::vec3 r = glm::normalize(glm::cross(f, camera.up));
  const glm::vec3 u = glm::cross(r, f);
  const float tan_half = std::tan(camera.fovy_degrees * (kPi / 360.0f));
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float sx = (2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(width) - 1.0f) * tan_half * aspect;
  const float sy = (1.0f - 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(height)) * tan_half;
  return glm::normalize(f + r * sx + u * sy);
}

Result<ReferenceImage> render_reference(const Scene& scene, const Sky& sky, const ReferenceCamera& camera,
                                        const ReferenceSettings& s, const ReferenceProgress& progress) {
  if (s.width < 1 || s.height < 1 || s.width > 8192 || s.height > 8192)
    return Error{ErrorCode::kInvalidArgument, "reference image size must be 1..8192 pixels per side"};
  if (s.paths == 0) return Error{ErrorCode::kInvalidArgument, "reference paths per pixel must be >= 1"};
  const glm::vec3 f = camera.target - camera.eye;
  const bool finite = std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z) &&
                      std::isfinite(camera.fovy_degrees);
  if (!finite || !(glm::length(f) > 0.0f) || !(glm::length(glm::cross(glm::normalize(f), camera.up)) > 1e-6f) ||
      !(camera.fovy_degrees > 0.0f && camera.fovy_degrees < 180.0f))
    return Error{ErrorCode::kInvalidArgument,
                 "reference camera: eye and target must differ, up must not be parallel to the view, fovy in (0, 180)"};
  auto sources = resolve_light_sources(s.light_sources, scene);
  if (!sources) return sources.error();
  const bool emit = *sources != LightSources::kSky;
  auto tracer = Tracer::create(scene, sky, *sources);
  if (!tracer) return tracer.error();
  const auto start = std::chrono::steady_clock::now();

  ReferenceImage img;
  img.width = s.width;
  img.height = s.height;
  const std::size_t pixels = static_cast<std::size_t>(s.width) * s.height;
  img.rgba.assign(pixels * 4, 0.0f);
  const unsigned threads = s.threads ? s.threads : std::max(1u, std::thread::hardware_concurrency());
  // One work item per row: each pixel draws from its own stream, so rows are independent.
  auto row = [&](std::size_t y) -> std::uint64_t {
    std::uint64_t rays = 0;
    for (std::uint32_t x = 0; x < s.width; ++x) {
      const std::size_t i = y * s.width + x;
      float* out = &img.rgba[i * 4];
      const glm::vec3 d = reference_ray(camera, s.width, s.height, x, static_cast<std::uint32_t>(y));
      const RayHit h = tracer->intersect(camera.eye, d, std::numeric_limits<float>::infinity());
      ++rays;
      if (!h.hit) {
        out[0] = s.background.x;
        out[1] = s.background.y;
        out[2] = s.background.z;
        continue;
      }
      const MeshInstance& m = scene.meshes[h.mesh];
      glm::vec3 n = tracer->face_normal(h.mesh, h.triangle);
      if (glm::dot(n, d) > 0.0f) n = -n;  // the face the camera sees
      const glm::vec3 p = camera.eye + d * h.t;
      const glm::vec3 e = tracer->irradiance(p, n, s.paths, s.bounces, stream_id(s.seed, kReferencePhase, i), &rays);
      glm::vec3 c = m.albedo_factor * e * (1.0f / kPi);
      if (emit && !h.back_face) c += surface_emission(scene, h.mesh, h.triangle, h.u, h.v);
      out[0] = c.x;
      out[1] = c.y;
      out[2] = c.z;
      out[3] = 1.0f;
    }
    return rays;
  };
  std::string error;
  auto tick = [&](std::size_t done, std::uint64_t) {
    if (progress) progress(static_cast<std::uint32_t>(done), s.height);
  };
  if (!detail::parallel_for(s.height, threads, row, tick, img.rays, error))
    return Error{ErrorCode::kInternal, "reference render failed: " + error};
  img.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return img;
}

}  // namespace overcast::baker
