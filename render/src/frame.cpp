#include "frame.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <overcast/render/constants_shading.hpp>

namespace overcast::render::detail {

Frame make_frame(const Camera& camera, std::uint32_t width, std::uint32_t height) {
  Frame f;
  f.width = width;
  f.height = height;
  f.eye = camera.eye;
  f.forward = glm::normalize(camera.target - camera.eye);
  const glm::mat4 view = glm::lookAtRH(camera.eye, camera.target, camera.up);
  glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(camera.fovy_degrees),
                                         static_cast<float>(width) / static_cast<float>(height),
                                         camera.z_near, camera.z_far);
  proj[1][1] *= -1.0f;  // Vulkan's framebuffer y points down: row 0 is the top of the image.
  f.view_proj = proj * view;
  return f;
}

namespace {

/// The screen position of world point q: false when it is behind the eye or off the image.
bool screen_of(const Frame& frame, const glm::vec3& q, float& px, float& py) {
  const glm::vec4 clip = frame.view_proj * glm::vec4(q, 1.0f);
  if (clip.w <= 1e-6f) return false;
  px = (clip.x / clip.w * 0.5f + 0.5f) * static_cast<float>(frame.width);
  py = (clip.y / clip.w * 0.5f + 0.5f) * static_cast<float>(frame.height);
  return px >= 0.0f && py >= 0.0f && px < static_cast<float>(frame.width) && py < static_cast<float>(frame.height);
}

/// One tap's visibility, q already projected to pixel (px, py) on the image: 1 over the
/// background or far behind a thin occluder (deeper than cone.thickness: the ray passes); else the
/// share of a disc of radius r in front of the depth buffer's surface, linear in delta (> 0:
/// behind the surface).
float tap_visibility(const Frame& frame, const DepthView& depth, const ConeParams& cone, const glm::vec3& q, float px,
                     float py, float r) {
  const auto ix = static_cast<std::uint32_t>(px), iy = static_cast<std::uint32_t>(py);
  const float scene = depth.position_depth[static_cast<std::size_t>(iy) * depth.width + ix].w;
  if (scene <= 0.0f) return 1.0f;
  const float delta = glm::dot(q - frame.eye, frame.forward) - scene;
  if (delta > cone.thickness) return 1.0f;
  return std::clamp((r - delta) / (2.0f * r), 0.0f, 1.0f);
}

}  // namespace

static_assert(kConeRays == 3u, "cone_visibility's (and shade.comp's) points are written out: the axis and +-u");

float cone_visibility(const Frame& frame, const DepthView& depth, const ConeParams& cone,
                      const glm::vec3& p, const glm::vec3& n, const glm::vec3& l,
                      float max_distance, float tan_half, bool across) {
  const glm::vec3 origin = p + n * kConeNormalBias;
  // The direction across the cone along the surface (perpendicular to l and n): a long occluder
  // parallel to the surface (a wall's top edge, a rail) crosses the three points alike, so the
  // cone reads it as its axis does; a vertical edge (a pillar) hides only the points behind it.
  glm::vec3 u = glm::cross(l, n);
  if (!(glm::dot(u, u) > 1e-8f)) u = glm::cross(l, std::abs(l.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0));
  u = glm::normalize(u);
  // Each step samples the cone's cross-section: its axis alone, or with 2 more points
  // kConeTapOffset of its radius off it across the surface (+-u), and takes their mean; the cone's
  // visibility is the least of its steps'.
  const std::uint32_t points = across ? kConeRays : 1u;
  float vis = 1.0f;
  for (std::uint32_t i = 0; i < cone.steps; ++i) {
    const float t = kConeStartDistance + (max_distance - kConeStartDistance) *
                                             (static_cast<float>(i + 1) / static_cast<float>(cone.steps));
    const glm::vec3 c = origin + l * t;
    float px = 0.0f, py = 0.0f;
    if (!screen_of(frame, c, px, py)) break;  // the axis left the image: nothing more to test
    const float r = std::max(t * tan_half, 1e-4f);
    float sum = tap_visibility(frame, depth, cone, c, px, py, r);  // the axis, projected above
    const glm::vec3 o = u * (kConeTapOffset * r);
    for (std::uint32_t k = 1; k < points; ++k) {
      glm::vec3 q = k == 1 ? c + o : c - o;
      const float above = glm::dot(q - origin, n);
      if (above < 0.0f) q -= n * above;  // samples stay above the surface's own plane
      float qx = 0.0f, qy = 0.0f;
      sum += screen_of(frame, q, qx, qy) ? tap_visibility(frame, depth, cone, q, qx, qy, r) : 1.0f;
    }
    vis = std::min(vis, sum / static_cast<float>(points));
  }
  return vis * vis * (3.0f - 2.0f * vis);
}

float dominant_cone_tan(const ConeParams& cone, float lobe_tan_half, bool hybrid) {
  if (hybrid) return cone.dominant_tan_half_angle;
  return std::clamp(lobe_tan_half, cone.dominant_tan_half_angle, cone.dominant_max_tan_half_angle);
}

AtlasExtent atlas_extent(std::size_t blocks) {
  AtlasExtent e;
  const std::size_t b = std::max<std::size_t>(blocks, 1);
  e.width = kAtlasBlockTexels * static_cast<std::uint32_t>(std::min<std::size_t>(b, kAtlasBlocksPerRow));
  e.height = kAtlasBlockTexels * static_cast<std::uint32_t>((b + kAtlasBlocksPerRow - 1) / kAtlasBlocksPerRow);
  e.depth = kAtlasBlockTexels;
  return e;
}

}  // namespace overcast::render::detail
