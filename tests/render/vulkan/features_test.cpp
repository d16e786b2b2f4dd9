// Each feature switch changes the image where, and in the direction, the talk says it should.
// Every check runs on the CPU reference and, when a device exists, on Vulkan.
#include <gtest/gtest.h>

#include <functional>

#include <overcast/render/shading_model.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/render/shading_model.hpp>
#include "test_scenes.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

// Renders `scene` with `features` on every available backend.
void for_each_backend(const Scene& scene, const std::function<void(Renderer&, const char*)>& body) {
  auto cpu = make_cpu_renderer();
  ASSERT_TRUE(cpu->set_scene(scene).ok());
  body(*cpu, "cpu");
  VulkanOptions o;
  o.validation = true;
  auto gpu = make_vulkan_renderer(o);
  if (!gpu) {
    ASSERT_EQ(gpu.error().code, ErrorCode::kNoDevice) << gpu.error().message;
    std::printf("(Vulkan part skipped: %s)\n", gpu.error().message.c_str());
    return;
  }
  ASSERT_TRUE((*gpu)->set_scene(scene).ok());
  body(**gpu, "vulkan");
  EXPECT_EQ(validation_messages().size(), 0u);
}

Image render(Renderer& r, const RenderRequest& req) {
  auto img = r.render(req);
  EXPECT_TRUE(img.ok()) << img.error().message;
  return img ? *img : Image{};
}

// A scene lit by one probe at `position` with `radiance` (no meshes yet).
Scene one_probe_scene(const glm::vec3& position, const codec::Sh3Rgb& radiance) {
  Probe p;
  p.position = position;
  p.radiance = radiance;
  Scene s;
  s.lighting.records = encode_probes(std::vector<Probe>{p});
  return s;
}

// On every backend: `req` rendered as it is (`on`) and with `feature` switched off (`off`).
void for_each_backend_on_off(
    const Scene& scene, const RenderRequest& req, bool Features::*feature,
    const std::function<void(const Image& on, const Image& off, const char*)>& body) {
  for_each_backend(scene, [&](Renderer& r, const char* name) {
    const Image on = render(r, req);
    RenderRequest off_req = req;
    off_req.features.*feature = false;
    const Image off = render(r, off_req);
    body(on, off, name);
  });
}

// A sphere in a dim sky with a strong light from +x, seen from +z: its left half faces away from
// the light. Without masking, the light behind the surface leaks onto it through the SH lobes.
TEST(Features, MaskingOffBrightensBackFacingRegions) {
  Scene s =
      one_probe_scene({0.0f, 0.0f, 0.0f},
                      test::sky_and_light(glm::vec3(0.05f), {1.0f, 0.0f, 0.0f}, glm::vec3(1.0f)));
  s.lighting.boxes = {test::box_around({-1, -1, -1}, {1, 1, 1})};
  Mesh m;
  test::add_sphere(m, {0, 0, 0}, 1.0f, 24, 32);
  s.meshes = {m};
  RenderRequest req;
  req.camera.eye = {0.0f, 0.0f, 4.0f};
  req.camera.target = {0.0f, 0.0f, 0.0f};
  req.camera.fovy_degrees = 35.0f;
  req.width = req.height = 64;
  req.features.cone_dominant = false;  // isolate masking
  for_each_backend_on_off(
      s, req, &Features::masking, [&](const Image& on, const Image& off, const char* name) {
        // Columns 8..24: normals with x in about [-0.8, -0.25], facing away from the light.
        const float back_on = codec::luminance(test::mean_rgb(on, 8, 24, 24, 40));
        const float back_off = codec::luminance(test::mean_rgb(off, 8, 24, 24, 40));
        const float lit_on = codec::luminance(test::mean_rgb(on, 44, 24, 56, 40));
        std::printf("[%s] masking: back-facing %.4f masked, %.4f unmasked; lit side %.4f\n", name,
                    back_on, back_off, lit_on);
        EXPECT_GT(back_off, back_on * 1.2f)
            << name << ": back-facing " << back_off << " vs masked " << back_on;
        EXPECT_GT(lit_on, back_on * 3.0f) << name << ": the lit side must stay much brighter";
      });
}

// A sealed box seen from inside: dark probe inside, bright probes 0.5 m outside its walls whose
// occlusion cubes see the wall (0.5 m towards the box; the side faces take the hits at 45
// degrees, 0.7 m). With occlusion (the runtime's weights) the walls are lit by the inside probe
// only.
TEST(Features, OcclusionOffLeaksLightIntoSealedBox) {
  Scene s;
  Probe inside;
  inside.position = {0, 0, 0};
  inside.radiance = test::sky_and_light(glm::vec3(0.02f), {0, 1, 0}, glm::vec3(0.0f));
  inside.has_occlusion = true;
  inside.occlusion.depth = {1.6f, 1.6f, 1.6f, 1.6f, 1.6f, 1.6f};
  std::vector<Probe> probes = {inside};
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {-1.0f, 1.0f}) {
      Probe out;
      out.position = glm::vec3(0.0f);
      out.position[axis] = 1.5f * side;
      out.radiance = test::sky_and_light(glm::vec3(2.0f), {0, 1, 0}, glm::vec3(0.0f));
      out.has_occlusion = true;
      glm::vec3 inward(0.0f);
      inward[axis] = -side;
      const glm::vec3 other = axis == 0 ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
      out.occlusion.primary = {inward.x, inward.y, inward.z};
      out.occlusion.secondary = {other.x, other.y, other.z};
      out.occlusion.depth = {0.5f, 8.0f, 0.7f, 0.7f, 0.7f, 0.7f};
      probes.push_back(out);
    }
  s.lighting.records = encode_probes(probes, 10.0f);
  Mesh walls;
  test::add_box(walls, {-1, -1, -1}, {1, 1, 1}, /*inward=*/true);
  s.meshes = {walls};
  s.lighting.boxes = {test::box_around({-0.8f, -0.8f, -0.8f}, {0.8f, 0.8f, 0.8f})};
  RenderRequest req;
  req.camera.eye = {0.0f, 0.0f, 0.5f};
  req.camera.target = {0.0f, 0.0f, -1.0f};
  req.camera.fovy_degrees = 90.0f;
  req.width = req.height = 48;
  // The atlas itself: every corner sees only the inside probe with occlusion on (the outside
  // ones hold 100 times its light). Without the object's shadow that is the probe's value; with
  // it a little less, since the object fills most of the room and shadows its walls.
  const ProbeField field(s.lighting.records);
  ObjectAtlas atlas;
  atlas.reset(s.lighting, field);
  EXPECT_EQ(atlas.update(true, /*object_shadow=*/false), 1u);
  const float inside_decoded = codec::decode_probe_sh(s.lighting.records.sh[0]).c[0].y;
  for (const auto& corner : atlas.block(0)) EXPECT_NEAR(corner.c[0].y, inside_decoded, 1e-4f);
  EXPECT_EQ(atlas.update(true), 1u);  // the switch evaluates the box again
  for (const auto& corner : atlas.block(0)) {
    EXPECT_LT(corner.c[0].y, inside_decoded);
    EXPECT_GT(corner.c[0].y, 0.8f * inside_decoded);
  }
  // The atlas box lights the room's own walls here, it is no object standing in it: no shadow.
  req.features.object_shadow = false;
  for_each_backend_on_off(
      s, req, &Features::occlusion, [&](const Image& on, const Image& off, const char* name) {
        const float l_on = codec::luminance(test::mean_rgb(on, 0, 0, 48, 48));
        const float l_off = codec::luminance(test::mean_rgb(off, 0, 0, 48, 48));
        std::printf("[%s] sealed box: %.4f with occlusion, %.4f without\n", name, l_on, l_off);
        // Sky radiance 0.02 inside, albedo 0.8: exit radiance about 0.8 * 0.02 = 0.016.
        EXPECT_NEAR(l_on, 0.016f, 0.004f) << name;
        EXPECT_GT(l_off, 10.0f * l_on) << name << ": without occlusion the outside light leaks in";
      });
}

// A cube on a floor under a low sun: the floor beside the cube, away from the sun, is in its
// contact shadow only while cone tracing is on; far from the cube nothing changes.
TEST(Features, ConeTracingOffRemovesContactShadows) {
  Scene s =
      one_probe_scene({0, 1, 0}, test::sky_and_light(glm::vec3(0.05f), {0, 1, 0}, glm::vec3(0.0f)));
  Mesh floor;
  test::add_floor(floor, 3.0f, 0.0f, 4);
  floor.atlas_box = 0;
  Mesh cube;
  test::add_box(cube, {-0.4f, 0.0f, -0.4f}, {0.4f, 0.8f, 0.4f});
  cube.atlas_box = 0;
  s.meshes = {floor, cube};
  s.lighting.boxes = {test::box_around({-3, 0, -3}, {3, 1, 3})};
  s.lighting.direct.kind = DirectLight::Kind::kDirectional;
  s.lighting.direct.direction = glm::normalize(glm::vec3(1.0f, 0.7f, 0.0f));  // sun from +x
  s.lighting.direct.irradiance = glm::vec3(3.0f);
  RenderRequest req;
  req.camera.eye = {0.0f, 4.0f, 0.01f};  // looking down
  req.camera.target = {0.0f, 0.0f, 0.0f};
  req.camera.up = {0.0f, 0.0f, -1.0f};
  req.camera.fovy_degrees = 60.0f;
  req.width = req.height = 64;
  req.cone.max_distance = 1.5f;
  for_each_backend_on_off(
      s, req, &Features::cone_direct, [&](const Image& on, const Image& off, const char* name) {
        // Image x grows with world x. The cube spans about x in [-0.4, 0.4] -> columns 26..38; its
        // shadow falls on -x: columns ~18..25 at the cube's rows. Far field: the +x edge.
        const glm::vec3 shadow_on = test::mean_rgb(on, 19, 28, 25, 36),
                        shadow_off = test::mean_rgb(off, 19, 28, 25, 36);
        const glm::vec3 far_on = test::mean_rgb(on, 54, 4, 62, 12),
                        far_off = test::mean_rgb(off, 54, 4, 62, 12);
        std::printf("[%s] contact shadow: %.4f with cones, %.4f without; far %.4f / %.4f\n", name,
                    codec::luminance(shadow_on), codec::luminance(shadow_off),
                    codec::luminance(far_on), codec::luminance(far_off));
        EXPECT_LT(codec::luminance(shadow_on), 0.6f * codec::luminance(shadow_off)) << name;
        EXPECT_NEAR(codec::luminance(far_on), codec::luminance(far_off),
                    0.01f * codec::luminance(far_off))
            << name;
      });
}

// The dominant-light cone gives soft self-shadowing: switching it off only brightens.
TEST(Features, DominantConeOnlyDarkens) {
  const Scene s = test::showcase_scene();
  const RenderRequest req = test::showcase_request(80, 60);
  for_each_backend_on_off(
      s, req, &Features::cone_dominant, [&](const Image& on, const Image& off, const char* name) {
        std::size_t darker = 0;
        for (std::size_t i = 0; i < on.rgba.size(); i += 4) {
          EXPECT_LE(on.rgba[i + 1], off.rgba[i + 1] + 1e-5f) << name << " pixel " << i / 4;
          darker += on.rgba[i + 1] < off.rgba[i + 1] - 1e-3f;
        }
        EXPECT_GT(darker, 20u) << name
                               << ": some pixels must be in the dominant light's self-shadow";
      });
}

TEST(Features, HybridUsesVertexLuminanceWithAtlasChroma) {
  Scene s = one_probe_scene(
      {0, 1, 0}, test::sky_and_light(glm::vec3(0.3f, 0.2f, 0.1f), {0, 1, 0}, glm::vec3(0.0f)));
  Mesh floor;
  test::add_floor(floor, 1.0f, 0.0f, 2);
  for (std::size_t i = 0; i < floor.positions.size(); ++i) floor.vertex_luminance.push_back({2.0f, 0.0f});
  floor.albedo = glm::vec3(1.0f);
  s.meshes = {floor};
  s.lighting.boxes = {test::box_around({-1, -0.1f, -1}, {1, 0.1f, 1})};
  RenderRequest req;
  req.camera.eye = {0.0f, 2.0f, 0.01f};
  req.camera.target = {0.0f, 0.0f, 0.0f};
  req.camera.up = {0.0f, 0.0f, -1.0f};
  req.width = req.height = 32;
  for_each_backend(s, [&](Renderer& r, const char* name) {
    const Image img = render(r, req);
    const glm::vec3 c = img.rgb(16, 16);
    // Exit radiance = chroma(sky) * 2 / pi: luminance 2 / pi, colour ratios of the sky.
    EXPECT_NEAR(codec::luminance(c), 2.0f / codec::kPi, 2e-3f) << name;
    EXPECT_NEAR(c.x / c.z, 3.0f, 0.01f) << name;
    RenderRequest off_req = req;
    off_req.features.hybrid = false;
    const glm::vec3 probe_only = render(r, off_req).rgb(16, 16);
    // Without hybrid: an upward surface under a uniform sky L gets E = pi L, exit radiance L.
    EXPECT_NEAR(probe_only.x, 0.3f, 3e-3f) << name;
  });
}

}  // namespace
}  // namespace overcast::vulkan

namespace overcast::vulkan {
namespace {

// The talk's cache: a dynamic object's atlas block is evaluated when the scene is set and again
// only when the object moves; moving the sphere re-evaluates its block alone and changes the
// image only around it, identically on both backends.
TEST(Features, AtlasReevaluatesOnlyTheObjectThatMoved) {
  const Scene s = test::showcase_scene();
  ASSERT_EQ(s.lighting.boxes.size(), 3u);
  const RenderRequest req = test::showcase_request(80, 60);
  Image moved_images[2];
  int k = 0;
  for_each_backend(s, [&](Renderer& r, const char* name) {
    const Image first = render(r, req);
    EXPECT_EQ(r.stats().atlas_evaluations, 3u) << name;
    const Image again = render(r, req);
    EXPECT_EQ(r.stats().atlas_evaluations, 0u) << name;
    EXPECT_EQ(first.rgba, again.rgba) << name << ": a cached atlas gives the same image";
    AtlasBox box = s.lighting.boxes[2];
    box.center += glm::vec3(-2.0f, 0.0f, -1.5f);  // the sphere's box moves across the scene
    ASSERT_TRUE(r.set_atlas_box(2, box).ok());
    const Image moved = render(r, req);
    EXPECT_EQ(r.stats().atlas_evaluations, 1u) << name;
    std::size_t changed = 0;
    for (std::size_t i = 0; i < moved.rgba.size(); ++i) changed += moved.rgba[i] != first.rgba[i];
    EXPECT_GT(changed, 0u) << name << ": the sphere's lighting must follow its box";
    EXPECT_FALSE(r.set_atlas_box(3, box).ok()) << name;
    RenderRequest off = req;
    off.features.occlusion = false;
    render(r, off);
    EXPECT_EQ(r.stats().atlas_evaluations, 3u) << name << ": switching occlusion re-evaluates every block";
    if (k < 2) moved_images[k++] = moved;
  });
  if (k == 2) {
    const test::ImageDiff d = test::compare(moved_images[0], moved_images[1], 2e-3, 0.01);
    EXPECT_LE(d.outliers + d.coverage_mismatch, d.pixels / 100);
  }
}

}  // namespace
}  // namespace overcast::vulkan
