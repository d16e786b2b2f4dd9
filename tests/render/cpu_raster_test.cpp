// The CPU backend's rasterizer on geometry that breaks float rasterizers: a floor 5 cm above a
// large lit ground, seen by a camera with a millimetre near plane (what `overcast render` uses for
// a level 20 m across). Triangles clipped at the near plane get a vertex 1e5 pixels off screen;
// the floor must still hide the ground in every pixel. (The quality suite's closed room with 5 cm
// walls, this camera: with float edge functions 188 of its 6912 pixels showed the ground, 7.5% of
// the lit ground's radiance inside a sealed room, on the CPU backend only.)
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/render/constants_shading.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>

namespace overcast::render {
namespace {

Mesh quad(float half, float y, float base) {
  Mesh m;
  m.positions = {{-half, y, -half}, {half, y, -half}, {half, y, half}, {-half, y, half}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.indices = {0, 2, 1, 0, 3, 2};
  m.vertex_luminance.assign(4, codec::VertexLuminance{base, 0.0f});
  m.albedo = glm::vec3(1.0f);
  return m;
}

TEST(CpuRaster, FloorHidesAGround5cmBelowWithAMillimetreNearPlane) {
  Scene scene;
  // A closed dark room 6.1 x 4 x 6.1 m (one quad per face) on a lit ground 5 cm under its floor.
  scene.meshes.push_back(quad(3.05f, 0.0f, 0.0f));
  scene.meshes.push_back(quad(8.0f, -0.05f, 1.0f));
  Mesh room;
  const glm::vec3 lo(-3.05f, 0.0f, -3.05f), hi(3.05f, 4.0f, 3.05f);
  const int faces[5][4][3] = {{{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}},
                              {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}},
                              {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}};  // -X, +X, -Z, +Z walls, ceiling
  for (const auto& f : faces) {
    const auto base = static_cast<std::uint32_t>(room.positions.size());
    for (const auto& c : f) room.positions.emplace_back(c[0] ? hi.x : lo.x, c[1] ? hi.y : lo.y, c[2] ? hi.z : lo.z);
    const glm::vec3 n = glm::normalize(glm::cross(room.positions[base + 1] - room.positions[base],
                                                  room.positions[base + 2] - room.positions[base]));
    room.normals.insert(room.normals.end(), 4, n);
    room.indices.insert(room.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  room.vertex_luminance.assign(room.positions.size(), codec::VertexLuminance{0.0f, 0.0f});
  scene.meshes.push_back(room);
  Probe p;
  p.position = {0, 1, 0};
  p.radiance.c[0] = glm::vec3(3.544907702f);  // uniform sky: chroma white
  scene.lighting.records = encode_probes(std::vector<Probe>{p});
  AtlasBox box;
  box.half_extent = glm::vec3(8.0f);
  scene.lighting.boxes = {box};
  RenderRequest req;
  req.width = 96;
  req.height = 72;
  req.features = *Features::parse("none,hybrid");
  req.camera.eye = {-2.0f, 1.6f, -2.0f};
  req.camera.target = {3.0f, 1.0f, 3.0f};
  req.camera.fovy_degrees = 75.0f;
  req.camera.z_near = 2.3e-3f;  // extent 23 m x 1e-4, as render picks
  req.camera.z_far = 2300.0f;
  auto r = make_cpu_renderer();
  ASSERT_TRUE(r->set_scene(scene).ok());
  auto img = r->render(req);
  ASSERT_TRUE(img.ok()) << img.error().message;
  std::size_t floor = 0, lit = 0;
  for (std::uint32_t y = 0; y < req.height; ++y)
    for (std::uint32_t x = 0; x < req.width; ++x) {
      if (img->alpha(x, y) < 0.5f) continue;
      ++floor;
      lit += img->rgb(x, y).y > 0.0f;
    }
  EXPECT_EQ(floor, std::size_t{req.width} * req.height) << "the room fills the view";
  EXPECT_EQ(lit, 0u) << "pixels where the lit ground 5 cm below shows through the floor";
}

}  // namespace
}  // namespace overcast::render

namespace overcast::render {
namespace {
using runtime::kStaticNormalBias;
using runtime::static_normal_bias;

// Static geometry samples its probes kStaticNormalBias probe spacings off the surface: the grid's
// smallest spacing sets it, explicit probes (no spacing) take kStaticNormalBias metres.
TEST(StaticNormalBias, IsHalfTheGridSpacing) {
  format::ProbeLayoutHeader grid;
  grid.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid);
  grid.spacing[0] = 2.0f;
  grid.spacing[1] = 3.0f;
  grid.spacing[2] = 2.5f;
  EXPECT_FLOAT_EQ(static_normal_bias(grid), 2.0f * kStaticNormalBias);
  format::ProbeLayoutHeader explicit_probes;
  explicit_probes.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  EXPECT_FLOAT_EQ(static_normal_bias(explicit_probes), kStaticNormalBias);
  grid.spacing[1] = 0.0f;  // degenerate: the default
  EXPECT_FLOAT_EQ(static_normal_bias(grid), kStaticNormalBias);
  // The field interpolates its probes at p + kStaticLookupFraction normal_bias n (records.normal_bias,
  // not the constant).
  std::vector<Probe> probes(2);
  probes[0].position = {0, 1, 0};
  probes[0].radiance.c[0] = glm::vec3(2.0f);
  probes[1].position = {0, -1, 0};
  probes[1].radiance.c[0] = glm::vec3(8.0f);
  ProbeRecords rec = encode_probes(probes);
  rec.normal_bias = 2.0f;
  const ProbeField field(rec);
  const codec::Sh3Rgb at = field.radiance({0, 0, 0}, {0, 1, 0}, false);
  const float near = runtime::kStaticLookupFraction * rec.normal_bias;
  const codec::Sh3Rgb want = field.radiance_at({0, near, 0}, {0, 1, 0}, runtime::WeightOptions(false));
  const codec::Sh3Rgb constant = field.radiance_at({0, runtime::kStaticLookupFraction * kStaticNormalBias, 0}, {0, 1, 0},
                                                   runtime::WeightOptions(false));
  EXPECT_EQ(at.c[0], want.c[0]);
  EXPECT_NE(at.c[0], constant.c[0]);
}

}  // namespace
}  // namespace overcast::render
