// An engine's first frame through the installed backend factory: the CPU backend draws one
// triangle (one atlas block, no probes) into a 16x16 image. (Not auto: under the sanitizer
// builds this runs with leak detection, and Mesa's Vulkan driver leaks at unload; the factory's
// auto and vulkan paths are tested in tests/render/backends_test.cpp.)
#include <cstdio>

#include <overcast/backends/open_renderer.hpp>

int main() {
  using namespace overcast;
  backends::BackendOptions o;
  o.backend = backends::Backend::kCpu;
  auto opened = backends::open_renderer(o);
  if (!opened) {
    std::fprintf(stderr, "consumer_backends: %s\n", opened.error().message.c_str());
    return 1;
  }
  render::Renderer& r = *opened->renderer;
  render::Scene s;
  render::Mesh m;
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.indices = {0, 1, 2};
  s.meshes = {m};
  s.lighting.boxes.resize(1);
  if (auto ok = r.set_scene(s); !ok) {
    std::fprintf(stderr, "consumer_backends: set_scene: %s\n", ok.error().message.c_str());
    return 1;
  }
  render::RenderRequest req;
  req.width = 16;
  req.height = 16;
  req.camera.eye = {0, 0, 3};
  req.camera.target = {0, 0, 0};
  auto img = r.render(req);
  if (!img) {
    std::fprintf(stderr, "consumer_backends: render: %s\n", img.error().message.c_str());
    return 1;
  }
  if (img->width != 16 || img->height != 16 || img->rgba.size() != 16u * 16u * 4u) {
    std::fprintf(stderr, "consumer_backends: a %ux%u image\n", img->width, img->height);
    return 1;
  }
  std::printf("consumer_backends: cpu rendered %ux%u\n", img->width, img->height);
  return 0;
}
