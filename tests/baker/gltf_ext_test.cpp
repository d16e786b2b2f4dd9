// glTF as exporters write it: extensions and features the loader honours, each on a small file
// the test writes, checked by what they change (uvs, albedo, positions, light through holes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>
#include <stb/stb_image_write.h>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/tracer.hpp>

#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

constexpr int kFloat = 5126, kUShort = 5123, kShort = 5122, kUInt = 5125, kByte = 5120;

using test::base64;

/// A glTF document under construction: one data: uri buffer, views and accessors appended.
struct Doc {
  json j;
  std::vector<unsigned char> bin;
  Doc() {
    j["asset"] = {{"version", "2.0"}};
    j["bufferViews"] = json::array();
    j["accessors"] = json::array();
  }
  int view(const void* data, std::size_t bytes, int stride = 0) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (stride > 0) v["byteStride"] = stride;
    const auto* p = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    j["bufferViews"].push_back(v);
    return static_cast<int>(j["bufferViews"].size()) - 1;
  }
  int accessor(int view_index, int ctype, std::size_t count, const char* type, bool normalized = false) {
    json a = {{"componentType", ctype}, {"count", count}, {"type", type}};
    if (view_index >= 0) a["bufferView"] = view_index;
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return static_cast<int>(j["accessors"].size()) - 1;
  }
  template <class T>
  int add(const std::vector<T>& v, int ctype, const char* type, std::size_t count, bool normalized = false, int stride = 0) {
    return accessor(view(v.data(), v.size() * sizeof(T), stride), ctype, count, type, normalized);
  }
  int add_vec3(const std::vector<float>& v) { return add(v, kFloat, "VEC3", v.size() / 3); }
  int add_vec2(const std::vector<float>& v) { return add(v, kFloat, "VEC2", v.size() / 2); }
  /// One node per mesh given, in the default scene.
  void mesh(const json& primitive, const json& node_extra = json::object()) {
    j["meshes"].push_back({{"primitives", json::array({primitive})}});
    json node = node_extra;
    node["mesh"] = j["meshes"].size() - 1;
    j["nodes"].push_back(node);
    if (!j.contains("scenes")) j["scenes"] = json::array({{{"nodes", json::array()}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    j["scene"] = 0;
  }
  /// `primitive` as one mesh (mesh()) with material 0 of `materials`, the one glTF extension they
  /// use listed as required and used.
  void material_mesh(json primitive, json materials, const std::string& extension) {
    j["materials"] = std::move(materials);
    j["extensionsRequired"] = {extension};
    j["extensionsUsed"] = {extension};
    primitive["material"] = 0;
    mesh(primitive);
  }
  int png(int w, int h, int comps, const std::vector<unsigned char>& pixels) {
    std::vector<unsigned char> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
          auto* o = static_cast<std::vector<unsigned char>*>(ctx);
          o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &out, w, h, comps, pixels.data(), w * comps);
    j["images"].push_back({{"uri", "data:image/png;base64," + base64(out)}});
    j["textures"].push_back({{"source", j["images"].size() - 1}});
    return static_cast<int>(j["textures"].size()) - 1;
  }
  std::string text() const {
    json out = j;
    out["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return out.dump();
  }
};

baker::Result<baker::Scene> load(const Doc& d) {
  const std::string t = d.text();
  return baker::load_gltf_memory(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()),
                                 "test.gltf");
}

/// A square |x|, |z| <= half at height y, facing up (+Y) or down, with uv set 0 = `uv` at every
/// corner (when given) or the corners' (x, z) mapped to [0, 1].
json square(Doc& d, float half, float y, bool up, const std::vector<float>& uv0 = {}, const std::vector<float>& uv1 = {}) {
  std::vector<float> pos = {-half, y, -half, half, y, -half, half, y, half, -half, y, half};
  std::vector<std::uint32_t> idx = up ? std::vector<std::uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3};
  json prim = {{"attributes", {{"POSITION", d.add_vec3(pos)}}}, {"indices", d.add(idx, kUInt, "SCALAR", 6)}};
  auto uv_set = [&](const std::vector<float>& uv) {
    std::vector<float> uvs;
    for (int k = 0; k < 4; ++k) {
      if (uv.size() == 2) {
        uvs.insert(uvs.end(), uv.begin(), uv.end());
      } else {
        uvs.push_back((pos[static_cast<std::size_t>(k) * 3] / half + 1.0f) / 2.0f);
        uvs.push_back((pos[static_cast<std::size_t>(k) * 3 + 2] / half + 1.0f) / 2.0f);
      }
    }
    return d.add_vec2(uvs);
  };
  prim["attributes"]["TEXCOORD_0"] = uv_set(uv0);
  if (!uv1.empty()) prim["attributes"]["TEXCOORD_1"] = uv_set(uv1);
  return prim;
}

float down_irradiance(const baker::Scene& scene, const baker::Sky& sky) {
  auto tracer = baker::Tracer::create(scene, sky);
  EXPECT_TRUE(tracer.ok());
  return tracer->irradiance({0, 1, 0}, {0, -1, 0}, 4096, 1, 5).y;
}

// A white Lambertian ground under the CIE overcast sky (LZ = 1) has radiance 7/9 (E = 7 pi / 9),
// so a point above it facing down sees E = albedo x 7 pi / 9 (one bounce).
constexpr double kWhiteGround = 7.0 * kPi / 9.0;

// These primitives have no NORMAL, so the loader gives each triangle vertices of its own (flat
// normals, glTF 2.0 3.7.2.1): the first of them copied from glTF vertex v.
std::size_t copy_of(const baker::MeshInstance& m, std::uint32_t v) {
  for (std::size_t k = 0; k < m.source_vertices.size(); ++k)
    if (m.source_vertices[k] == v) return k;
  ADD_FAILURE() << "no copy of vertex " << v;
  return 0;
}

TEST(BakerGltfExtensions, TextureTransformMovesTheSampledTexel) {
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  struct Case {
    const char* name;
    json transform;
    int texcoord;  // the textureInfo's texCoord
    glm::vec2 expect_uv;
    float albedo;
  };
  // Texture 2 x 1: black u < 0.5, white u >= 0.5. Raw uv0 = (0.2, 0.9), uv1 = (0.1, 0.5).
  const std::vector<Case> cases = {
      {"none", json(), 0, {0.2f, 0.9f}, 0.0f},
      {"offset", {{"offset", {0.5, 0.0}}}, 0, {0.7f, 0.9f}, 1.0f},
      // rotation pi/2: (u, v) -> (v, -u); the other direction would give (-0.9, 0.2): black.
      {"rotation", {{"rotation", kPi / 2}}, 0, {0.9f, -0.2f}, 1.0f},
      {"scale", {{"scale", {3.0, 1.0}}}, 0, {0.6f, 0.9f}, 1.0f},
      // All three: T R S (scale first): (0.2 * 2, 0.9) -> rotate by pi -> (-0.4, -0.9) -> + (1, 0).
      {"all", {{"offset", {1.0, 0.0}}, {"rotation", kPi}, {"scale", {2.0, 1.0}}}, 0, {0.6f, -0.9f}, 1.0f},
      // texCoord override: set 1 scaled by 8 -> u = 0.8.
      {"texcoord", {{"texCoord", 1}, {"scale", {8.0, 1.0}}}, 0, {0.8f, 0.5f}, 1.0f},
  };
  for (const Case& c : cases) {
    Doc d;
    const int tex = d.png(2, 1, 3, {0, 0, 0, 255, 255, 255});
    json prim = square(d, 1000.0f, 0.0f, true, {0.2f, 0.9f}, {0.1f, 0.5f});
    json info = {{"index", tex}, {"texCoord", c.texcoord}};
    if (!c.transform.is_null()) info["extensions"]["KHR_texture_transform"] = c.transform;
    d.material_mesh(prim, json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", info}}}}}),
                    "KHR_texture_transform");
    auto scene = load(d);
    ASSERT_TRUE(scene.ok()) << c.name << ": " << scene.error().message;
    ASSERT_EQ(scene->meshes.size(), 1u);
    const baker::MeshInstance& m = scene->meshes[0];
    ASSERT_EQ(m.uvs.size(), 6u);  // 2 triangles, flat
    EXPECT_NEAR(m.uvs[copy_of(m, 0)].x, c.expect_uv.x, 1e-5f) << c.name;
    EXPECT_NEAR(m.uvs[copy_of(m, 0)].y, c.expect_uv.y, 1e-5f) << c.name;
    EXPECT_NEAR(down_irradiance(*scene, sky), c.albedo * kWhiteGround, 0.03 * kWhiteGround) << c.name;
  }
}

TEST(BakerGltfExtensions, UnlitAndSpecularGlossinessColourIsTheAlbedo) {
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  {
    Doc d;
    json prim = square(d, 1000.0f, 0.0f, true);
    d.material_mesh(
        prim,
        json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}}},
                      {"extensions", {{"KHR_materials_unlit", json::object()}}}}}),
        "KHR_materials_unlit");
    auto scene = load(d);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_EQ(scene->meshes[0].albedo_factor, glm::vec3(0.5f, 0.25f, 1.0f));
    auto tracer = baker::Tracer::create(*scene, sky);
    ASSERT_TRUE(tracer.ok());
    const glm::vec3 e = tracer->irradiance({0, 1, 0}, {0, -1, 0}, 4096, 1, 5);
    EXPECT_NEAR(e.x, 0.5 * kWhiteGround, 0.02 * kWhiteGround);
    EXPECT_NEAR(e.y, 0.25 * kWhiteGround, 0.02 * kWhiteGround);
    EXPECT_NEAR(e.z, 1.0 * kWhiteGround, 0.02 * kWhiteGround);
  }
  {
    // The diffuse factor x diffuse texture is the albedo (not the metallic-roughness base colour).
    Doc d;
    const int white_black = d.png(2, 1, 3, {255, 255, 255, 0, 0, 0});
    json prim = square(d, 1000.0f, 0.0f, true, {0.25f, 0.5f});
    d.material_mesh(
        prim,
        json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0.1, 0.1, 0.1, 1.0}}}},
                      {"extensions",
                       {{"KHR_materials_pbrSpecularGlossiness",
                         {{"diffuseFactor", {0.5, 0.5, 0.5, 1.0}},
                          {"diffuseTexture", {{"index", white_black}}},
                          {"specularFactor", {1.0, 1.0, 1.0}},
                          {"glossinessFactor", 0.2}}}}}}}),
        "KHR_materials_pbrSpecularGlossiness");
    auto scene = load(d);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_EQ(scene->meshes[0].albedo_factor, glm::vec3(0.5f));
    EXPECT_GE(scene->meshes[0].albedo_texture, 0);
    EXPECT_NEAR(down_irradiance(*scene, sky), 0.5 * kWhiteGround, 0.02 * kWhiteGround);
  }
}

TEST(BakerGltfExtensions, SparseAccessorsReplaceTheListedElements) {
  Doc d;
  const std::vector<float> base = {0, 0, 0, 1, 0, 0, 1, 0, -1, 0, 0, -1};
  const int pos = d.add_vec3(base);
  // Vertex 2 moved up by 1, vertex 0 moved to x = -1 (indices in ascending order).
  const std::vector<std::uint16_t> sidx = {0, 2};
  const std::vector<float> svals = {-1, 0, 0, 1, 1, -1};
  const int iv = d.view(sidx.data(), sidx.size() * 2), vv = d.view(svals.data(), svals.size() * 4);
  d.j["accessors"][pos]["sparse"] = {{"count", 2},
                                    {"indices", {{"bufferView", iv}, {"componentType", kUShort}}},
                                    {"values", {{"bufferView", vv}}}};
  // A sparse accessor without a bufferView: zeros except the listed normals... used as uvs here.
  const int uv = d.accessor(-1, kFloat, 4, "VEC2");
  const std::vector<std::uint8_t> uidx = {3, 0, 0, 0};  // one index, padded
  const std::vector<float> uvals = {0.25f, 0.75f};
  d.j["accessors"][uv]["sparse"] = {{"count", 1},
                                   {"indices", {{"bufferView", d.view(uidx.data(), 4)}, {"componentType", 5121}}},
                                   {"values", {{"bufferView", d.view(uvals.data(), 8)}}}};
  const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
  const int tex = d.png(1, 1, 3, {255, 255, 255});
  d.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", tex}}}}}}});
  d.mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", d.add(idx, kUInt, "SCALAR", 6)}, {"material", 0}});
  auto scene = load(d);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const baker::MeshInstance& m = scene->meshes[0];
  const auto& p = m.positions;
  ASSERT_EQ(p.size(), 6u);  // 2 triangles, flat
  EXPECT_EQ(p[copy_of(m, 0)], glm::vec3(-1, 0, 0));
  EXPECT_EQ(p[copy_of(m, 1)], glm::vec3(1, 0, 0));
  EXPECT_EQ(p[copy_of(m, 2)], glm::vec3(1, 1, -1));
  EXPECT_EQ(p[copy_of(m, 3)], glm::vec3(0, 0, -1));
  const auto& uvs = m.uvs;
  ASSERT_EQ(uvs.size(), 6u);
  EXPECT_EQ(uvs[copy_of(m, 0)], glm::vec2(0.0f));
  EXPECT_EQ(uvs[copy_of(m, 3)], glm::vec2(0.25f, 0.75f));
  // An index past the accessor's count is refused, naming the accessor.
  d.j["accessors"][pos]["sparse"]["indices"]["byteOffset"] = 0;
  std::vector<std::uint16_t> bad = {0, 9};
  d.j["accessors"][pos]["sparse"]["indices"]["bufferView"] = d.view(bad.data(), 4);
  auto refused = load(d);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("sparse index 9"), std::string::npos) << refused.error().message;
}

TEST(BakerGltfExtensions, MeshQuantizationDequantizes) {
  Doc d;
  // Positions: normalized SHORT (stride 8, 4-byte aligned), dequantized by the node's scale 2.
  const std::vector<std::int16_t> pos = {0, 0, 0, 0, 32767, 0, 0, 0, 0, 0, -32767, 0, 0, 16384, 0, 0};
  const std::vector<std::int8_t> nrm = {0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0};
  const std::vector<std::uint16_t> uv = {0, 0, 65535, 0, 0, 65535};
  const std::vector<std::uint8_t> idx = {0, 1, 2, 0};
  const int p = d.add(pos, kShort, "VEC3", 3, true, 8);
  const int n = d.add(nrm, kByte, "VEC3", 3, true, 4);
  const int t = d.add(uv, kUShort, "VEC2", 3, true);
  const int i = d.accessor(d.view(idx.data(), 3), 5121, 3, "SCALAR");
  const int tex = d.png(1, 1, 3, {255, 255, 255});
  d.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", tex}}}}}}});
  d.mesh({{"attributes", {{"POSITION", p}, {"NORMAL", n}, {"TEXCOORD_0", t}}}, {"indices", i}, {"material", 0}},
         {{"scale", {2.0, 2.0, 2.0}}});
  d.j["extensionsRequired"] = {"KHR_mesh_quantization"};
  d.j["extensionsUsed"] = {"KHR_mesh_quantization"};
  auto scene = load(d);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const baker::MeshInstance& m = scene->meshes[0];
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[0], glm::vec3(0.0f));
  EXPECT_NEAR(m.positions[1].x, 2.0f, 1e-6f);
  EXPECT_NEAR(m.positions[2].z, -2.0f, 1e-6f);
  for (const glm::vec3& nv : m.normals) EXPECT_NEAR(nv.y, 1.0f, 1e-6f);
  EXPECT_NEAR(m.uvs[1].x, 1.0f, 1e-6f);
  EXPECT_NEAR(m.uvs[2].y, 1.0f, 1e-6f);
  (void)kUInt;
}

TEST(BakerGltfExtensions, EmissiveStrengthAndTextureReachTheMaterial) {
  Doc d;
  const int tex = d.png(2, 1, 3, {255, 255, 255, 0, 0, 0});
  json prim = square(d, 1.0f, 0.0f, true, {0.1f, 0.2f});
  d.j["materials"] = json::array(
      {{{"emissiveFactor", {1.0, 0.5, 0.25}},
        {"emissiveTexture", {{"index", tex}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0.0}}}}}}}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}}}}}});
  d.j["extensionsRequired"] = {"KHR_materials_emissive_strength", "KHR_texture_transform"};
  prim["material"] = 0;
  d.mesh(prim);
  auto scene = load(d);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const baker::MeshInstance& m = scene->meshes[0];
  EXPECT_EQ(m.emissive_factor, glm::vec3(4.0f, 2.0f, 1.0f));
  ASSERT_GE(m.emissive_texture, 0);
  ASSERT_EQ(m.emissive_uvs.size(), 6u);  // 2 triangles, flat
  const std::size_t v0 = copy_of(m, 0);
  EXPECT_NEAR(m.emissive_uvs[v0].x, 0.6f, 1e-6f);
  // The transformed uv reads the black texel.
  EXPECT_EQ(scene->textures[static_cast<std::size_t>(m.emissive_texture)].sample(m.emissive_uvs[v0]), glm::vec3(0.0f));
  EXPECT_EQ(m.albedo_texture, -1);  // no base colour texture
}

/// A black square |x|, |z| <= 50, 1 m above the origin (facing down), its alpha texture 2 x 1:
/// `left` on x < 0, `right` on x > 0. (Not larger: the tracer starts paths 10 surface offsets,
/// 1e-4 of the scene's size, above the point; here 1.4 cm of the 1 m.)
baker::Result<baker::Scene> alpha_scene(const std::string& mode, double cutoff, unsigned char left, unsigned char right,
                                         double factor_alpha = 1.0) {
  Doc d;
  json prim = square(d, 50.0f, 1.0f, false);
  json mat = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, factor_alpha}}}}, {"alphaMode", mode}};
  if (left != 255 || right != 255) {
    const int tex = d.png(2, 1, 4, {0, 0, 0, left, 0, 0, 0, right});
    mat["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", tex}};
  }
  if (mode == "MASK") mat["alphaCutoff"] = cutoff;
  d.j["materials"] = json::array({mat});
  prim["material"] = 0;
  d.mesh(prim);
  return load(d);
}

TEST(BakerGltfExtensions, AlphaMaskHolesLetTheSkyThrough) {
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  const glm::vec3 up(0, 1, 0);
  // Under a half-plane at height h whose edge is D away, a point facing up sees the fraction
  // F = (1 - D / sqrt(D^2 + h^2)) / 2 of its cosine-weighted sky blocked.
  const double h = 1.0, D = 1.0;
  const double F = 0.5 * (1.0 - D / std::sqrt(D * D + h * h));
  auto masked = alpha_scene("MASK", 0.5, 51, 230);  // alpha 0.2 (hole) on x < 0, 0.9 on x > 0
  ASSERT_TRUE(masked.ok()) << masked.error().message;
  EXPECT_EQ(masked->meshes[0].alpha_mode, baker::AlphaMode::kMask);
  auto tracer = baker::Tracer::create(*masked, sky);
  ASSERT_TRUE(tracer.ok());
  const float open = tracer->irradiance({-25, 0, 0}, up, 8192, 1, 1).y;
  const float near_hole = tracer->irradiance({static_cast<float>(-D), 0, 0}, up, 8192, 1, 2).y;
  const float near_solid = tracer->irradiance({static_cast<float>(D), 0, 0}, up, 8192, 1, 3).y;
  EXPECT_NEAR(open, kPi, 0.01 * kPi);  // the unoccluded value
  EXPECT_NEAR(near_hole, kPi * (1.0 - F), 0.02 * kPi);
  EXPECT_NEAR(near_solid, kPi * F, 0.02 * kPi);
  // A ray straight up through the hole escapes; through the solid half it hits.
  EXPECT_FALSE(tracer->intersect({-5, 0, 0}, up, 1e30f).hit);
  EXPECT_TRUE(tracer->intersect({5, 0, 0}, up, 1e30f).hit);
  // A cutoff below both alphas closes the hole; OPAQUE ignores alpha altogether.
  for (const std::string mode : {"MASK", "OPAQUE"}) {
    auto closed = alpha_scene(mode, 0.1, 51, 230);
    ASSERT_TRUE(closed.ok());
    auto t = baker::Tracer::create(*closed, sky);
    ASSERT_TRUE(t.ok());
    EXPECT_LT(t->irradiance({-25, 0, 0}, up, 4096, 1, 1).y, 0.01f) << mode;
  }
}

TEST(BakerGltfExtensions, AlphaBlendIsAStochasticDeterministicHit) {
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  const glm::vec3 up(0, 1, 0);
  // Coverage 0.3 (the factor) x texture alpha (1 on x < 0, 0.5 on x > 0): far from the edge a
  // point sees the sky through 1 - coverage.
  auto blend = alpha_scene("BLEND", 0.5, 255, 128, 0.3);
  ASSERT_TRUE(blend.ok()) << blend.error().message;
  auto tracer = baker::Tracer::create(*blend, sky);
  ASSERT_TRUE(tracer.ok());
  const float left = tracer->irradiance({-25, 0, 0}, up, 16384, 1, 1).y;
  const float right = tracer->irradiance({25, 0, 0}, up, 16384, 1, 1).y;
  EXPECT_NEAR(left, kPi * (1.0 - 0.3), 0.02 * kPi);
  EXPECT_NEAR(right, kPi * (1.0 - 0.3 * 128.0 / 255.0), 0.02 * kPi);
  // The same stream gives the same answer (the choice is a function of the ray); another differs.
  EXPECT_EQ(tracer->irradiance({-25, 0, 0}, up, 16384, 1, 1).y, left);
  EXPECT_NE(tracer->irradiance({-25, 0, 0}, up, 16384, 1, 2).y, left);
  // A bake through the blended square is the same for the same seed on any thread count, and
  // another seed changes it.
  baker::BakeSettings settings = test::quick_bake(32, 1);
  settings.spacing = 10.0f;
  settings.bounds = std::make_pair(glm::vec3(-20, -2, -20), glm::vec3(20, 4, 20));
  auto probe_bytes = [&](unsigned threads, std::uint64_t seed) {
    settings.threads = threads;
    settings.seed = seed;
    auto r = baker::bake(*blend, sky, settings);
    EXPECT_TRUE(r.ok());
    std::vector<std::uint8_t> out;
    for (const auto& rec : r->data.probe_sh) out.insert(out.end(), rec.bytes.begin(), rec.bytes.end());
    return out;
  };
  const auto one = probe_bytes(1, 7);
  EXPECT_EQ(probe_bytes(3, 7), one);
  EXPECT_NE(probe_bytes(1, 8), one);
}

TEST(BakerGltfExtensions, GpuInstancingGivesOneMeshPerInstance) {
  Doc d;
  const std::vector<float> tri = {0, 0, 0, 1, 0, 0, 0, 0, -1};
  const int pos = d.add_vec3(tri);
  const float s = std::sqrt(0.5f);
  const std::vector<float> t = {0, 0, 0, 10, 0, 0, 0, 0, 5};
  const std::vector<float> r = {0, 0, 0, 1, 0, s, 0, s, 0, 0, 0, 1};  // identity, 90 deg about +Y, identity
  const std::vector<float> sc = {1, 1, 1, 1, 1, 1, 2, 2, 2};
  json inst = {{"attributes", {{"TRANSLATION", d.add_vec3(t)}, {"ROTATION", d.add(r, kFloat, "VEC4", 3)}, {"SCALE", d.add_vec3(sc)}}}};
  d.mesh({{"attributes", {{"POSITION", pos}}}},
         {{"translation", {0.0, 3.0, 0.0}}, {"extensions", {{"EXT_mesh_gpu_instancing", inst}}}});
  d.j["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
  auto scene = load(d);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->meshes.size(), 3u);
  // Vertex (1, 0, 0) of each instance: node (0, 3, 0) + instance T R S.
  const glm::vec3 expect[3] = {{1, 3, 0}, {10, 3, -1}, {2, 3, 5}};
  for (std::uint32_t k = 0; k < 3; ++k) {
    const baker::MeshInstance& m = scene->meshes[k];
    EXPECT_EQ(m.gltf_instance, k);
    EXPECT_NEAR(glm::length(m.positions[1] - expect[k]), 0.0f, 1e-5f) << k;
    const glm::vec3 via_matrix(m.node_to_world * glm::vec4(1, 0, 0, 1));
    EXPECT_NEAR(glm::length(via_matrix - expect[k]), 0.0f, 1e-5f) << k;
  }
  EXPECT_NEAR(glm::length(scene->meshes[2].positions[2] - glm::vec3(0, 3, 3)), 0.0f, 1e-5f);  // (0,0,-1) x 2 + (0,3,5)
  // The bake keeps one mesh entry and vertex stream per instance, named by its instance index.
  baker::BakeSettings settings = test::quick_bake(16, 0);
  settings.spacing = 2.0f;
  settings.mesh_lighting = baker::MeshLightingChoice::kVertex;
  auto baked = baker::bake(*scene, baker::Sky::uniform(glm::vec3(1.0f)), settings);
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  ASSERT_EQ(baked->data.meshes.size(), 3u);
  std::vector<std::uint32_t> seen;
  for (const format::MeshEntry& e : baked->data.meshes) {
    EXPECT_EQ(e.gltf_node, 0u);
    EXPECT_EQ(e.vertex_count, 3u);
    seen.push_back(e.gltf_instance);
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(BakerGltfExtensions, MeshoptCompressedBuffersDecode) {
  // Positions through the EXPONENTIAL filter (15-bit mantissa) and ATTRIBUTES mode, indices in
  // TRIANGLES mode, with meshoptimizer's own encoder; the fallback buffer has no data.
  const std::vector<float> pos = {0, 0, 0, 1.5f, 0, 0, 1.5f, 0, -2.25f, 0, 0.125f, -2.25f};
  const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
  std::vector<std::uint32_t> filtered(pos.size());
  meshopt_encodeFilterExp(filtered.data(), 4, 12, 15, pos.data());
  std::vector<unsigned char> vbuf(meshopt_encodeVertexBufferBound(4, 12));
  vbuf.resize(meshopt_encodeVertexBuffer(vbuf.data(), vbuf.size(), filtered.data(), 4, 12));
  std::vector<unsigned char> ibuf(meshopt_encodeIndexBufferBound(6, 4));
  ibuf.resize(meshopt_encodeIndexBuffer(ibuf.data(), ibuf.size(), idx.data(), 6));
  std::vector<unsigned char> compressed = vbuf;
  while (compressed.size() % 4 != 0) compressed.push_back(0);
  const std::size_t ioff = compressed.size();
  compressed.insert(compressed.end(), ibuf.begin(), ibuf.end());
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = json::array({{{"byteLength", compressed.size()}, {"uri", "data:application/octet-stream;base64," + base64(compressed)}},
                              {{"byteLength", 72}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}});
  auto mo = [&](std::size_t off, std::size_t len, int stride, int count, const char* mode, const char* filter) {
    json e = {{"buffer", 0}, {"byteOffset", off}, {"byteLength", len}, {"byteStride", stride}, {"count", count}, {"mode", mode}};
    if (filter) e["filter"] = filter;
    return e;
  };
  j["bufferViews"] = json::array(
      {{{"buffer", 1}, {"byteLength", 48}, {"byteStride", 12}, {"extensions", {{"EXT_meshopt_compression", mo(0, vbuf.size(), 12, 4, "ATTRIBUTES", "EXPONENTIAL")}}}},
       {{"buffer", 1}, {"byteOffset", 48}, {"byteLength", 24}, {"extensions", {{"EXT_meshopt_compression", mo(ioff, ibuf.size(), 4, 6, "TRIANGLES", nullptr)}}}}});
  j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}},
                                {{"bufferView", 1}, {"componentType", kUInt}, {"count", 6}, {"type", "SCALAR"}}});
  j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}})}}});
  j["nodes"] = json::array({{{"mesh", 0}}});
  j["scenes"] = json::array({{{"nodes", json::array({0})}}});
  j["extensionsRequired"] = {"EXT_meshopt_compression"};
  j["extensionsUsed"] = {"EXT_meshopt_compression"};
  {
    const std::string t = j.dump();
    auto scene = baker::load_gltf_memory(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()),
                                         "m.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_EQ(scene->meshes.size(), 1u);
    const baker::MeshInstance& m = scene->meshes[0];
    // Flat (no NORMAL): vertex k of the mesh is a copy of glTF vertex idx[k].
    ASSERT_EQ(m.positions.size(), idx.size());
    ASSERT_EQ(m.source_vertices.size(), idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      EXPECT_EQ(m.source_vertices[k], idx[k]);
      // 15-bit mantissas: a relative error of at most 2^-14.
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(m.positions[k][c], pos[std::size_t{idx[k]} * 3 + static_cast<std::size_t>(c)], 3e-4f) << k;
      }
      EXPECT_EQ(m.indices[k], k);
    }
  }
  // Corrupt compressed bytes are refused with the bufferView named.
  j["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 3;
  const std::string t = j.dump();
  auto bad = baker::load_gltf_memory(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()), "m.gltf");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bufferView 1 EXT_meshopt_compression"), std::string::npos) << bad.error().message;
}

TEST(BakerGltfExtensions, SkinsMorphTargetsAndPointsInTheirBindPose) {
  Doc d;
  const std::vector<float> tri = {0, 0, 0, 1, 0, 0, 0, 0, -1};
  const std::vector<float> delta = {0, 5, 0, 0, 5, 0, 0, 5, 0};
  const std::vector<std::uint8_t> joints = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  json prim = {{"attributes", {{"POSITION", d.add_vec3(tri)}, {"JOINTS_0", d.add(joints, 5121, "VEC4", 3)},
                               {"WEIGHTS_0", d.add(weights, kFloat, "VEC4", 3)}}},
               {"targets", json::array({{{"POSITION", d.add_vec3(delta)}}})}};
  d.j["meshes"] = json::array({{{"primitives", json::array({prim})}, {"weights", {1.0}}},
                               {{"primitives", json::array({{{"attributes", {{"POSITION", d.add_vec3(tri)}}}, {"mode", 0}}})}}});
  d.j["skins"] = json::array({{{"joints", {1}}, {"inverseBindMatrices", d.add(ibm, kFloat, "MAT4", 1)}}});
  // The skinned node's own translation is not applied (glTF), nor the joint's pose.
  d.j["nodes"] = json::array({{{"mesh", 0}, {"skin", 0}, {"translation", {7.0, 0.0, 0.0}}},
                              {{"translation", {0.0, 9.0, 0.0}}},
                              {{"mesh", 1}}});
  d.j["scenes"] = json::array({{{"nodes", {0, 1, 2}}}});
  auto scene = load(d);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->meshes.size(), 1u);  // the point primitive is skipped
  for (std::size_t v = 0; v < 3; ++v) {
    EXPECT_EQ(scene->meshes[0].positions[v], glm::vec3(tri[v * 3], tri[v * 3 + 1], tri[v * 3 + 2]));
  }
  const baker::LoadSummary& s = scene->load_summary;
  EXPECT_EQ(s.point_line_primitives, 1u);
  std::string notes;
  for (const std::string& n : s.notes) notes += n + "\n";
  EXPECT_NE(notes.find("bind pose"), std::string::npos) << notes;
  EXPECT_NE(notes.find("morph targets"), std::string::npos) << notes;
  EXPECT_NE(notes.find("point and line"), std::string::npos) << notes;
}

TEST(BakerGltfExtensions, MissingFilesAreNamedWithThePathTried) {
  const fs::path dir = fs::temp_directory_path() / ("overcast_gltfx_missing_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  Doc d;
  json prim = square(d, 1.0f, 0.0f, true);
  d.j["images"] = json::array({{{"uri", "textures/wood.png"}}});
  d.j["textures"] = json::array({{{"source", 0}}});
  d.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  prim["material"] = 0;
  d.mesh(prim);
  {
    std::ofstream(dir / "sub" / "tex.gltf") << d.text();
    auto r = baker::load_gltf((dir / "sub" / "tex.gltf").string());
    ASSERT_FALSE(r.ok());
    const std::string& e = r.error().message;
    EXPECT_NE(e.find("textures/wood.png"), std::string::npos) << e;
    EXPECT_NE(e.find((fs::weakly_canonical(dir) / "sub" / "textures" / "wood.png").string()), std::string::npos) << e;
  }
  {
    json j = json::parse(d.text());
    j["buffers"][0]["uri"] = "data/level.bin";
    std::ofstream(dir / "sub" / "buf.gltf") << j.dump();
    auto r = baker::load_gltf((dir / "sub" / "buf.gltf").string());
    ASSERT_FALSE(r.ok());
    const std::string& e = r.error().message;
    EXPECT_NE(e.find((fs::weakly_canonical(dir) / "sub" / "data" / "level.bin").string()), std::string::npos) << e;
  }
  fs::remove_all(dir);
}

TEST(BakerGltfExtensions, RefusalsNameTheExtensionAndWhatToDo) {
  Doc d;
  d.mesh(square(d, 1.0f, 0.0f, true));
  for (const char* ext : {"KHR_texture_basisu", "EXT_future_thing"}) {
    d.j["extensionsRequired"] = {ext};
    auto r = load(d);
    ASSERT_FALSE(r.ok());
    const std::string& e = r.error().message;
    EXPECT_NE(e.find(std::string("'") + ext + "'"), std::string::npos) << e;
    EXPECT_NE(e.find("re-export"), std::string::npos) << e;
    EXPECT_NE(e.find("KHR_texture_transform"), std::string::npos) << e;  // the supported list
  }
}

}  // namespace

namespace {
// A ground square at y = 0 and a roof square at y = 2 (facing down) over it; `roof` adds to the
// roof's node, `animate` gives the document an animation channel on node `target` with `path`.
Doc roofed(const json& roof = json::object(), int target = -1, const std::string& path = "translation") {
  Doc d;
  d.mesh(square(d, 3.0f, 0.0f, true));
  d.mesh(square(d, 3.0f, 2.0f, false), roof);
  if (target >= 0) {
    const std::vector<float> times = {0.0f, 1.0f}, values = {0, 0, 0, 0, 1, 0};
    const int in = d.add(times, kFloat, "SCALAR", 2);
    d.j["accessors"][in]["min"] = {0.0};
    d.j["accessors"][in]["max"] = {1.0};
    const int out = path == "weights" ? d.add(times, kFloat, "SCALAR", 2) : d.add_vec3(values);
    d.j["animations"] = json::array({{{"samplers", json::array({{{"input", in}, {"output", out}}})},
                                      {"channels", json::array({{{"sampler", 0}, {"target", {{"node", target}, {"path", path}}}}})}}});
  }
  return d;
}
}  // namespace

// spec/lighting.md 13: a node moved by an animation (or below one), or marked
// extras.overcast.dynamic, is dynamic: its meshes are not traced by the bake, so a dynamic roof
// leaves the ground lit as open sky, to the bit, while a static one shadows it.
TEST(BakerGltfExtensions, DynamicNodesAreNotOccludersOfTheBake) {
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  Doc open;
  open.mesh(square(open, 3.0f, 0.0f, true));
  auto open_scene = load(open);
  ASSERT_TRUE(open_scene.ok()) << open_scene.error().message;
  const float e_open = down_irradiance(*open_scene, sky);

  auto roofed_static = load(roofed());
  ASSERT_TRUE(roofed_static.ok()) << roofed_static.error().message;
  EXPECT_EQ(roofed_static->meshes.size(), 2u);
  EXPECT_TRUE(roofed_static->dynamic_meshes.empty());
  const float e_static = down_irradiance(*roofed_static, sky);
  EXPECT_LT(e_static, 0.8f * e_open);  // the static roof shadows the ground

  // Three ways to be dynamic; a morph-weights channel moves nothing.
  struct Case {
    const char* what = "";
    Doc doc;
    bool dynamic = false;
  };
  Doc parent = roofed();
  // The roof under an animated empty node: the node carries its subtree.
  parent.j["nodes"].push_back({{"children", json::array({1})}});
  parent.j["scenes"][0]["nodes"] = json::array({0, 2});
  {
    const std::vector<float> times = {0.0f, 1.0f}, values = {0, 0, 0, 1, 0, 0.1f, 0, 0.995f};  // quaternions
    const int in = parent.add(times, kFloat, "SCALAR", 2);
    parent.j["accessors"][in]["min"] = {0.0};
    parent.j["accessors"][in]["max"] = {1.0};
    const int out = parent.add(values, kFloat, "VEC4", 2);
    parent.j["animations"] = json::array({{{"samplers", json::array({{{"input", in}, {"output", out}}})},
                                           {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}})}}});
  }
  Case cases[] = {{"extras", roofed({{"extras", {{"overcast", {{"dynamic", true}}}}}}), true},
                  {"translation channel", roofed(json::object(), 1, "translation"), true},
                  {"animated parent", std::move(parent), true},
                  {"weights channel", roofed(json::object(), 1, "weights"), false},
                  {"extras false", roofed({{"extras", {{"overcast", {{"dynamic", false}}}}}}), false}};
  for (Case& c : cases) {
    auto scene = load(c.doc);
    ASSERT_TRUE(scene.ok()) << c.what << ": " << scene.error().message;
    EXPECT_EQ(scene->dynamic_meshes.size(), c.dynamic ? 1u : 0u) << c.what;
    EXPECT_EQ(scene->meshes.size(), c.dynamic ? 1u : 2u) << c.what;
    std::string notes;
    for (const std::string& n : scene->load_summary.notes) notes += n + "\n";
    EXPECT_EQ(notes.find("dynamic nodes") != std::string::npos, c.dynamic) << c.what << ": " << notes;
    if (!c.dynamic) continue;
    EXPECT_EQ(scene->dynamic_meshes[0].gltf_node, 1u) << c.what;
    EXPECT_EQ(down_irradiance(*scene, sky), e_open) << c.what;  // the same traced scene, bit for bit
    // Placed as static (the reference of one frame), it shadows again.
    scene->place_dynamic_as_static();
    EXPECT_EQ(scene->meshes.size(), 2u);
    EXPECT_EQ(down_irradiance(*scene, sky), e_static) << c.what;
  }
}

TEST(BakerGltfExtensions, DynamicMarksThatAreNotBooleansAreRefusedByNode) {
  auto word = load(roofed({{"name", "crate"}, {"extras", {{"overcast", {{"dynamic", "yes"}}}}}}));
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.error().message.find("node 1 (crate): extras.overcast.dynamic must be true or false"), std::string::npos)
      << word.error().message;
  auto not_object = load(roofed({{"extras", {{"overcast", 1}}}}));
  ASSERT_FALSE(not_object.ok());
  EXPECT_NE(not_object.error().message.find("extras.overcast must be an object"), std::string::npos)
      << not_object.error().message;
  auto missing = load(roofed(json::object(), 99, "translation"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("targets node 99, which does not exist"), std::string::npos)
      << missing.error().message;
}

namespace {
// Appends one channel (and its sampler) to animation 0 of `d`: `values` flat, 3 or 4 per value.
void animate(Doc& d, int node, const std::string& path, const std::string& interpolation, const std::vector<float>& times,
             const std::vector<float>& values) {
  const int in = d.add(times, kFloat, "SCALAR", times.size());
  d.j["accessors"][in]["min"] = {times.front()};
  d.j["accessors"][in]["max"] = {times.back()};
  const int width = path == "rotation" ? 4 : 3;
  const int out = d.add(values, kFloat, width == 4 ? "VEC4" : "VEC3", values.size() / static_cast<std::size_t>(width));
  if (!d.j.contains("animations")) d.j["animations"] = json::array({{{"samplers", json::array()}, {"channels", json::array()}}});
  json& a = d.j["animations"][0];
  a["samplers"].push_back({{"input", in}, {"output", out}, {"interpolation", interpolation}});
  a["channels"].push_back({{"sampler", a["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
}

// Node 0: an empty parent; node 1: its child at rest (0, 1, 0) holding a small square.
Doc parent_and_child() {
  Doc d;
  d.mesh(square(d, 0.5f, 0.0f, true), {{"translation", {0.0, 1.0, 0.0}}});  // node 0 (the child)
  d.j["nodes"].push_back({{"children", json::array({0})}});                   // node 1 (the parent)
  d.j["scenes"][0]["nodes"] = json::array({1});
  return d;
}

glm::dvec3 moved(const baker::Scene& s, glm::dvec3 p, double t) {
  return glm::dvec3(s.animation.motion(0, t) * glm::dvec4(p, 1.0));
}
}  // namespace

// The glTF sampling rules against closed forms: LINEAR through a parent, clamping outside the keys,
// STEP, slerp the short way round, and CUBICSPLINE's Hermite.
TEST(BakerGltfAnimation, ChannelsMoveTheirSubtreeAsGltfSays) {
  Doc d = parent_and_child();
  animate(d, 1, "translation", "LINEAR", {0.0f, 1.0f}, {0, 0, 0, 2, 0, 0});
  auto s = load(d);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->dynamic_meshes.size(), 1u);  // the child, under an animated parent
  EXPECT_DOUBLE_EQ(s->animation.duration, 1.0);
  const glm::dvec3 rest = glm::dvec3(s->dynamic_meshes[0].positions[0]);
  EXPECT_NEAR(rest.y, 1.0, 1e-6);  // placed at rest
  const glm::dvec3 half = moved(*s, rest, 0.5) - rest, late = moved(*s, rest, 7.0) - rest, early = moved(*s, rest, -1.0) - rest;
  EXPECT_NEAR(half.x, 1.0, 1e-9);
  EXPECT_NEAR(late.x, 2.0, 1e-9);   // clamped to the last key
  EXPECT_NEAR(early.x, 0.0, 1e-9);  // and to the first
  EXPECT_NEAR(glm::dvec3(s->animation.world(0, 0.25)[3]).y, 1.0, 1e-9);
  EXPECT_NEAR(glm::dvec3(s->animation.world(0, 0.25)[3]).x, 0.5, 1e-9);

  // STEP and LINEAR rotations of the child about +y (90 degrees), the second key given as -q.
  const float h = std::sqrt(0.5f);
  Doc r = parent_and_child();
  animate(r, 0, "rotation", "LINEAR", {0.0f, 2.0f}, {0, 0, 0, 1, 0, -h, 0, -h});
  auto rs = load(r);
  ASSERT_TRUE(rs.ok()) << rs.error().message;
  const glm::dvec3 x_axis = glm::dvec3(rs->animation.world(0, 1.0) * glm::dvec4(1, 0, 0, 0));
  EXPECT_NEAR(x_axis.x, std::cos(kPi / 4), 1e-6);  // 45 degrees halfway, not 135 the long way
  EXPECT_NEAR(x_axis.z, -std::sin(kPi / 4), 1e-6);
  Doc st = parent_and_child();
  animate(st, 0, "rotation", "STEP", {0.0f, 1.0f}, {0, 0, 0, 1, 0, h, 0, h});
  auto ss = load(st);
  ASSERT_TRUE(ss.ok()) << ss.error().message;
  EXPECT_NEAR(glm::dvec3(ss->animation.world(0, 0.99) * glm::dvec4(1, 0, 0, 0)).x, 1.0, 1e-9);
  EXPECT_NEAR(glm::dvec3(ss->animation.world(0, 1.0) * glm::dvec4(1, 0, 0, 0)).z, -1.0, 1e-6);

  // CUBICSPLINE: keys (0, x 0, out-tangent 0.5) and (2, x 1, in-tangent 0); at s = 0.5 the Hermite
  // gives (s^3 - 2 s^2 + s) td b0 + (-2 s^3 + 3 s^2) v1 = 0.125 + 0.5.
  Doc c = parent_and_child();
  animate(c, 1, "translation", "CUBICSPLINE", {0.0f, 2.0f}, {0, 0, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0});
  auto cs = load(c);
  ASSERT_TRUE(cs.ok()) << cs.error().message;
  EXPECT_NEAR(glm::dvec3(cs->animation.world(1, 1.0)[3]).x, 0.625, 1e-9);
  EXPECT_NEAR(glm::dvec3(cs->animation.world(1, 2.0)[3]).x, 1.0, 1e-9);
  // A static scene has no motion.
  Doc still = parent_and_child();
  auto none = load(still);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->animation.empty());
  EXPECT_TRUE(none->dynamic_meshes.empty());
  EXPECT_EQ(none->animation.motion(0, 3.0), glm::dmat4(1.0));
}

TEST(BakerGltfAnimation, BadKeyframesAreRefusedNamingTheChannel) {
  struct Bad {
    std::vector<float> times, values;
    std::string interpolation, want;
  };
  const Bad cases[] = {
      {{0.0f, 1.0f, 1.0f}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "LINEAR", "animation 0 channel 0: keyframe times must be finite and strictly increasing (key 2)"},
      {{0.0f, 1.0f}, {0, 0, 0}, "LINEAR", "animation 0 channel 0: 1 output values for 2 keyframes"},
      {{0.0f, 1.0f}, {0, 0, 0, 1, 0, 0}, "CUBICSPLINE", "2 output values for 2 keyframes (want 3 per key)"},
      {{0.0f, 1.0f}, {0, 0, 0, 1, 0, 0}, "SMOOTH", "interpolation 'SMOOTH' is not LINEAR, STEP or CUBICSPLINE"},
  };
  for (const Bad& b : cases) {
    Doc d = parent_and_child();
    animate(d, 1, "translation", b.interpolation, b.times, b.values);
    auto s = load(d);
    ASSERT_FALSE(s.ok()) << b.want;
    EXPECT_NE(s.error().message.find(b.want), std::string::npos) << s.error().message;
  }
}

// save_gltf writes dynamic meshes as dynamic nodes and their translation tracks as LINEAR
// channels: read back, the mesh is dynamic, at rest where it was, and moves by the track's
// interpolation (closed form) and clamps past its ends. Bad tracks are refused.
TEST(BakerGltfSave, DynamicMeshesAndTranslationTracksRoundTrip) {
  baker::Scene scene;
  test::add_ground(scene, 4.0f, glm::vec3(0.5f), 0.0f);
  test::add_box(scene, {2.0f, 0.0f, 2.0f}, {2.5f, 0.5f, 2.5f}, glm::vec3(0.7f), false);  // six quads
  // Two of the box's quads become dynamic: one moved by a track, one only marked.
  const baker::MeshInstance moving = scene.meshes[scene.meshes.size() - 2], marked = scene.meshes.back();
  scene.meshes.resize(scene.meshes.size() - 2);
  scene.dynamic_meshes = {moving, marked};
  baker::SaveOptions o;
  o.tracks.push_back({0, {0.0f, 1.0f, 3.0f}, {glm::vec3(0.0f), glm::vec3(2.0f, 0.0f, 0.0f), glm::vec3(2.0f, 0.0f, -4.0f)}});
  const std::string path = (fs::temp_directory_path() / ("overcast_save_tracks_" + std::to_string(::getpid()) + ".gltf")).string();
  ASSERT_TRUE(baker::save_gltf(scene, path, o).ok());
  auto s = baker::load_gltf(path);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->dynamic_meshes.size(), 2u);  // the tracked one, and the one only marked
  EXPECT_EQ(s->meshes.size(), scene.meshes.size());
  EXPECT_DOUBLE_EQ(s->animation.duration, 3.0);
  const baker::MeshInstance& m = s->dynamic_meshes[0];
  EXPECT_EQ(m.positions, moving.positions);  // at rest where it was written
  const auto at = [&](double t) {
    return glm::dvec3(s->animation.motion(m.gltf_node, t) * glm::dvec4(glm::dvec3(m.positions[0]), 1.0)) -
           glm::dvec3(m.positions[0]);
  };
  const glm::dvec3 half = at(0.5), two = at(2.0), past = at(9.0), before = at(-1.0);
  EXPECT_NEAR(half.x, 1.0, 1e-6);
  EXPECT_NEAR(two.x, 2.0, 1e-6);
  EXPECT_NEAR(two.z, -2.0, 1e-6);
  EXPECT_NEAR(past.z, -4.0, 1e-6);
  EXPECT_NEAR(glm::length(before), 0.0, 1e-9);
  // The marked one does not move.
  const baker::MeshInstance& still = s->dynamic_meshes[1];
  EXPECT_EQ(glm::dmat4(s->animation.motion(still.gltf_node, 2.0)), glm::dmat4(1.0));
  fs::remove(path);
  // A track naming no dynamic mesh, or unordered keys, is refused (and nothing is written).
  baker::SaveOptions bad;
  bad.tracks.push_back({5, {0.0f}, {glm::vec3(0.0f)}});
  auto r = baker::save_gltf(scene, path, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("dynamic mesh 5"), std::string::npos) << r.error().message;
  bad.tracks = {{0, {1.0f, 0.5f}, {glm::vec3(0.0f), glm::vec3(1.0f)}}};
  r = baker::save_gltf(scene, path, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("increasing times"), std::string::npos) << r.error().message;
  EXPECT_FALSE(fs::exists(path));
}
