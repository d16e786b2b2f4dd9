#include "demo_render.hpp"

#include "render_scene.hpp"

#include <map>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/backends/open_renderer.hpp>

namespace overcast::tools {
namespace {

format::Error err(const std::string& m) { return format::Error{format::ErrorCode::kInvalidArgument, 0, m}; }

}  // namespace

format::Result<DemoRenderResult> render_bake(const std::string& ovc, const baker::Scene& scene,
                                             const glm::vec3& eye, const glm::vec3& target, std::uint32_t width,
                                             std::uint32_t height, const std::string& backend) {
  // The same file read and scene build as `overcast render` (render_scene.hpp): static geometry
  // lit per pixel.
  auto bake = open_bake(ovc);
  if (!bake) return err(ovc + ": " + format::to_string(bake.error()));
  auto built = build_render_scene(*bake, scene, ProbeLighting::kPerPixel);
  if (!built) return err(built.error().message);
  const render::Scene& vs = built->scene;
  render::RenderRequest req;
  req.width = width;
  req.height = height;
  req.camera.eye = eye;
  req.camera.target = target;
  req.camera.fovy_degrees = 60.0f;
  req.camera.z_near = 0.05f;
  req.camera.z_far = 200.0f;
  // A pale sky behind the geometry so the PNG reads as outdoors.
  req.background = glm::vec3(0.8f, 0.85f, 0.9f);

  DemoRenderResult out;
  backends::BackendOptions bo;
  auto choice = backends::parse_backend(backend);
  if (!choice) return err(choice.error().message);
  bo.backend = *choice;
  auto opened = backends::open_renderer(bo);
  if (!opened) return format::Error{format::ErrorCode::kIo, 0, opened.error().message};
  std::unique_ptr<render::Renderer> renderer = std::move(opened->renderer);
  out.fallback_reason = opened->fallback_reason;
  if (auto ok = renderer->set_scene(vs); !ok) return err("set_scene: " + ok.error().message);
  auto image = renderer->render(req);
  if (!image) return err("render: " + image.error().message);
  out.image = std::move(*image);
  out.stats = renderer->stats();
  return out;
}

}  // namespace overcast::tools
