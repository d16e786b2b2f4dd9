// The renderer interface's checks of its input, on the CPU backend (the Vulkan backend runs the
// same checks, render/src/scene.cpp): a mesh indexing past its vertices, an atlas box out of
// range, an empty image, a camera looking at its own eye.
#include <gtest/gtest.h>

#include <string>

#include <overcast/render/renderer.hpp>

namespace overcast::render {
namespace {

TEST(RenderChecks, InvalidScenesAndRequestsAreRejected) {
  auto cpu = make_cpu_renderer();
  Scene s;
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.indices = {0, 1, 3};
  s.meshes = {m};
  s.lighting.boxes.resize(1);
  auto r = cpu->set_scene(s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("index 3"), std::string::npos) << r.error().message;
  s.meshes[0].indices = {0, 1, 2};
  s.meshes[0].atlas_box = 4;
  EXPECT_FALSE(cpu->set_scene(s).ok());
  s.meshes[0].atlas_box = 0;
  ASSERT_TRUE(cpu->set_scene(s).ok());
  RenderRequest req;
  req.width = 0;
  EXPECT_FALSE(cpu->render(req).ok());
  req.width = 8;
  req.camera.target = req.camera.eye;
  EXPECT_FALSE(cpu->render(req).ok());
}

}  // namespace
}  // namespace overcast::render
