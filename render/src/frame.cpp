#include <overcast/render/frame.hpp>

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

float cone_visibility(const Frame& frame, const DepthView& depth, const ConeParams& cone,
                      const glm::vec3& p, const glm::vec3& n, const glm::vec3& l,
                      float max_distance, float tan_half) {
  const glm::vec3 origin = p + n * kConeNormalBias;
  const float w = static_cast<float>(frame.width), h = static_cast<float>(frame.height);
  float vis = 1.0f;
  for (std::uint32_t i = 0; i < cone.steps; ++i) {
    const float t = kConeStartDistance + (max_distance - kConeStartDistance) *
                                             (static_cast<float>(i + 1) / static_cast<float>(cone.steps));
    const glm::vec3 q = origin + l * t;
    const glm::vec4 clip = frame.view_proj * glm::vec4(q, 1.0f);
    if (clip.w <= 1e-6f) break;
    const float px = (clip.x / clip.w * 0.5f + 0.5f) * w;
    const float py = (clip.y / clip.w * 0.5f + 0.5f) * h;
    if (!(px >= 0.0f && py >= 0.0f && px < w && py < h)) break;
    const auto ix = static_cast<std::uint32_t>(px), iy = static_cast<std::uint32_t>(py);
    const float scene = depth.position_depth[static_cast<std::size_t>(iy) * depth.width + ix].w;
    if (scene <= 0.0f) continue;  // background: nothing to occlude
    const float delta = glm::dot(q - frame.eye, frame.forward) - scene;  // > 0: behind the surface
    if (delta > cone.thickness) continue;  // far behind a thin occluder: the ray passes
    const float r = std::max(t * tan_half, 1e-4f);
    vis = std::min(vis, std::clamp((r - delta) / (2.0f * r), 0.0f, 1.0f));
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
