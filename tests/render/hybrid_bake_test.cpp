// The hybrid reproduces its bake (spec/lighting.md 8): at a vertex, with full visibility, what the
// renderers shade is the irradiance the baker traced there, whatever direction the probes' light
// has. Checked against a closed form: black quads tilted at several angles, far apart, over a
// black ground 1 km across, under a uniform sky L. A point whose normal n sees the sky above the
// horizon and black below gets E = pi L (1 + n_y) / 2 exactly (the upper hemisphere's irradiance
// is linear in n_y); the quads and the ground are black, so no bounce adds to it. The probes'
// masked light direction there is not the vertex's own (for the vertical quad it leans towards
// n), which is what a version-1 record (directional at n.l = 1, the probes' cosine applied) missed.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/runtime/lighting.hpp>

namespace overcast::render {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kSky = 1.5f;

struct Tilted {
  float degrees;  // normal's angle from +Y, tilting towards +X
  glm::vec3 centre;
  glm::vec3 normal() const {
    const float t = glm::radians(degrees);
    return {std::sin(t), std::cos(t), 0.0f};
  }
};

// A 1 m square quad at `q` facing q.normal(), two triangles, counter-clockwise seen from the front.
baker::MeshInstance quad_mesh(const Tilted& q, std::uint32_t id) {
  const glm::vec3 n = q.normal();
  const glm::vec3 u(0.0f, 0.0f, 1.0f);  // in the plane (normals tilt in x-y)
  const glm::vec3 v = glm::cross(n, u);
  baker::MeshInstance m;
  m.gltf_node = m.gltf_mesh = id;
  m.positions = {q.centre - 0.5f * u - 0.5f * v, q.centre + 0.5f * u - 0.5f * v, q.centre + 0.5f * u + 0.5f * v,
                 q.centre - 0.5f * u + 0.5f * v};
  if (glm::dot(glm::cross(m.positions[1] - m.positions[0], m.positions[2] - m.positions[0]), n) < 0.0f)
    std::swap(m.positions[1], m.positions[3]);
  m.normals.assign(4, n);
  m.indices = {0, 1, 2, 0, 2, 3};
  m.albedo_factor = glm::vec3(0.0f);
  return m;
}

float truth(const glm::vec3& n) { return kPi * kSky * (1.0f + n.y) * 0.5f; }

class HybridBake : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    quads_ = {{0.0f, {0, 1.5f, 0}}, {60.0f, {25, 1.5f, 0}}, {90.0f, {50, 1.5f, 0}}, {120.0f, {75, 1.5f, 0}}};
    baker::Scene scene;
    baker::MeshInstance ground;
    ground.gltf_node = ground.gltf_mesh = 100;
    const float h = 1000.0f;
    ground.positions = {{-h, 0, h}, {h, 0, h}, {h, 0, -h}, {-h, 0, -h}};
    ground.normals.assign(4, glm::vec3(0, 1, 0));
    ground.indices = {0, 1, 2, 0, 2, 3};
    ground.albedo_factor = glm::vec3(0.0f);
    scene.meshes.push_back(ground);
    baker::BakeSettings s;
    for (std::size_t i = 0; i < quads_.size(); ++i) {
      scene.meshes.push_back(quad_mesh(quads_[i], static_cast<std::uint32_t>(i)));
      // Probes in front of each quad: where its pixels look them up, and off to the sides.
      const glm::vec3 n = quads_[i].normal();
      for (float d : {0.4f, 1.0f}) s.probes.push_back(quads_[i].centre + d * n);
      s.probes.push_back(quads_[i].centre + glm::vec3(0, 0, 1.2f) + 0.5f * n);
    }
    s.rays = 4096;
    s.probe_rays_max = 4096;
    s.bounces = 1;
    s.occlusion_rays = 0;
    s.keep_authoring = true;
    s.mesh_lighting = baker::MeshLightingChoice::kVertex;
    auto r = baker::bake(scene, baker::Sky::uniform(glm::vec3(kSky)), s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    bake_ = new format::BakeData(std::move(r->data));
    scene_ = new baker::Scene(std::move(scene));
  }
  static void TearDownTestSuite() {
    delete bake_;
    delete scene_;
  }

  // The mesh entry of quad i (mesh i + 1 of the scene).
  static const format::MeshEntry& entry(std::size_t i) {
    for (const auto& e : bake_->meshes)
      if (e.gltf_mesh == i) return e;
    ADD_FAILURE() << "no mesh entry for quad " << i;
    return bake_->meshes.front();
  }

  static ProbeRecords records() {
    ProbeRecords rec;
    rec.positions = bake_->probes;
    rec.sh = bake_->probe_sh;
    rec.normal_bias = runtime::static_normal_bias(bake_->layout);
    return rec;
  }

  static inline std::vector<Tilted> quads_;
  static inline format::BakeData* bake_ = nullptr;
  static inline baker::Scene* scene_ = nullptr;
};

// Every vertex: the runtime's hybrid (export's and both renderers' rule at full visibility) with
// the probes the renderer looks up there equals the closed form to the bake's noise, and equals
// the stored base + directional to the record's quantisation.
TEST_F(HybridBake, AtEveryVertexTheRuntimeGivesTheBakedIrradiance) {
  ASSERT_EQ(bake_->vertex_record_version, codec::kVertexLuminanceRecordVersion);
  const ProbeRecords rec = records();
  const ProbeField field(rec);
  for (std::size_t i = 0; i < quads_.size(); ++i) {
    const format::MeshEntry& e = entry(i);
    const glm::vec3 n = quads_[i].normal();
    ASSERT_EQ(e.vertex_count, 4u);
    for (std::uint32_t v = 0; v < 4; ++v) {
      const codec::VertexLuminanceRecord record = bake_->vertices[e.first_vertex + v];
      const codec::VertexLuminance dec = codec::decode_vertex_luminance(record);
      const float stored = bake_->authoring_vertex[2 * (e.first_vertex + v)] + bake_->authoring_vertex[2 * (e.first_vertex + v) + 1];
      EXPECT_NEAR(dec.base + dec.directional, stored, 2e-4f * stored) << "quad " << i << " vertex " << v;
      const glm::vec3 p = scene_->meshes[i + 1].positions[v];
      const codec::Sh3Rgb radiance = field.radiance(p, n, false);
      const float shaded = codec::luminance(runtime::shade_hybrid(record, bake_->vertex_record_version, n, radiance));
      EXPECT_NEAR(shaded, dec.base + dec.directional, 1e-4f * shaded) << "quad " << i << " vertex " << v;
      EXPECT_NEAR(shaded, truth(n), 0.04f * kPi * kSky) << "quad " << quads_[i].degrees << " deg, vertex " << v;
      // A version-1 reading of the same values (the probes' cosine on `directional`) is not the bake
      // wherever the probes' light is not along n: the rule version 2 replaced.
      if (quads_[i].degrees == 90.0f && dec.directional > 0.05f * stored) {
        const float v1 = codec::luminance(
            runtime::shade_hybrid(record, codec::kVertexLuminanceRecordVersionUnitCosine, n, radiance));
        EXPECT_LT(v1, 0.99f * shaded) << "vertex " << v;
      }
    }
  }
}

// The CPU renderer with the bake's records (no cone shadows: full visibility) shades every pixel
// of each quad with the closed form: its four vertices agree, so the interpolation does too.
TEST_F(HybridBake, CpuRenderOfEachQuadMatchesTheClosedForm) {
  for (std::size_t i = 0; i < quads_.size(); ++i) {
    Scene scene;
    scene.lighting.records = records();
    scene.luminance_records = bake_->vertices;
    Mesh m;
    const auto& src = scene_->meshes[i + 1];
    m.positions = src.positions;
    m.normals = src.normals;
    m.indices = src.indices;
    m.albedo = glm::vec3(1.0f);
    m.per_pixel_probes = true;
    m.luminance_first = entry(i).first_vertex;
    m.luminance_version = bake_->vertex_record_version;
    scene.meshes.push_back(m);
    RenderRequest req;
    req.width = 48;
    req.height = 48;
    req.features = *Features::parse("-cone");
    const glm::vec3 n = quads_[i].normal();
    req.camera.eye = quads_[i].centre + 1.6f * n + glm::vec3(0.0f, 0.0f, 0.3f);
    req.camera.target = quads_[i].centre;
    req.camera.fovy_degrees = 60.0f;
    auto r = make_cpu_renderer();
    ASSERT_TRUE(r->set_scene(scene).ok());
    auto img = r->render(req);
    ASSERT_TRUE(img.ok()) << img.error().message;
    std::size_t covered = 0;
    for (std::uint32_t y = 0; y < req.height; ++y)
      for (std::uint32_t x = 0; x < req.width; ++x) {
        if (img->alpha(x, y) < 0.5f) continue;
        ++covered;
        const float e = kPi * codec::luminance(img->rgb(x, y));  // albedo 1: radiance E / pi
        ASSERT_NEAR(e, truth(n), 0.04f * kPi * kSky) << quads_[i].degrees << " deg at pixel " << x << "," << y;
      }
    EXPECT_GT(covered, 200u) << quads_[i].degrees << " deg";
  }
}

}  // namespace
}  // namespace overcast::render
