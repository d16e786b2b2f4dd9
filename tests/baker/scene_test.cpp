// glTF loading and saving: hierarchy, primitives, Draco, textures, and every refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <overcast/baker/scene.hpp>
#include "scene_builders.hpp"
#include "temp_dir.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;
using nlohmann::json;

fs::path temp_dir(const std::string& name) {
  return overcast::test::fresh_temp_dir("baker_" + name);
}

using test::base64;

template <class T>
void append(std::vector<unsigned char>& buf, const std::vector<T>& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  buf.insert(buf.end(), p, p + v.size() * sizeof(T));
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

/// A one-triangle document: buffer 0 holds 3 float3 positions at offset 0.
json one_triangle(const std::vector<float>& pos, const std::string& uri) {
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = json::array({{{"byteLength", pos.size() * 4}, {"uri", uri}}});
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos.size() * 4}}});
  j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", pos.size() / 3}, {"type", "VEC3"}}});
  j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}}})}}});
  j["nodes"] = json::array({{{"mesh", 0}}});
  j["scenes"] = json::array({{{"nodes", json::array({0})}}});
  j["scene"] = 0;
  return j;
}

std::string data_uri(const std::vector<float>& v) {
  std::vector<unsigned char> b;
  append(b, v);
  return "data:application/octet-stream;base64," + base64(b);
}

std::string load_error(const fs::path& p, const baker::LoadOptions& options = {}) {
  auto r = baker::load_gltf(p.string(), options);
  return r.ok() ? std::string("(loaded)") : r.error().message;
}

TEST(BakerScene, NodeHierarchyMatrixTrsAndPrimitives) {
  const fs::path dir = temp_dir("hierarchy");
  // Primitive 0: indexed (unsigned short), primitive 1: non-indexed.
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 1, 0, 1, 1, 0, 0, 1, -1};
  const std::vector<std::uint16_t> idx = {0, 1, 2, 0};  // padded to 4-byte multiple
  std::vector<unsigned char> buf;
  append(buf, pos);
  append(buf, idx);
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = json::array({{{"byteLength", buf.size()}, {"uri", "data:application/octet-stream;base64," + base64(buf)}}});
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 72}},
                                  {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 6}}});
  j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                                {{"bufferView", 0}, {"byteOffset", 36}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                                {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}});
  j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0.25, 0.5, 0.75, 1.0}}}}}});
  j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"material", 0}},
                                                          {{"attributes", {{"POSITION", 1}}}}})}}});
  const double s45 = std::sqrt(0.5);
  j["nodes"] = json::array({{{"children", {1}}, {"translation", {10, 0, 0}}, {"rotation", {0, s45, 0, s45}}, {"scale", {2, 2, 2}}},
                            {{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1}}}});
  j["scenes"] = json::array({{{"nodes", {0}}}});
  j["scene"] = 0;
  write_text(dir / "h.gltf", j.dump());
  auto scene = baker::load_gltf((dir / "h.gltf").string());
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->meshes.size(), 2u);
  // world = T(10,0,0) Ry(90) S(2) T(0,5,0): (x, y, z) -> (10 + 2z, 2(y + 5), -2x).
  auto expect = [](glm::vec3 p) { return glm::vec3(10 + 2 * p.z, 2 * (p.y + 5), -2 * p.x); };
  for (int m = 0; m < 2; ++m) {
    const auto& inst = scene->meshes[m];
    EXPECT_EQ(inst.gltf_node, 1u);
    EXPECT_EQ(inst.gltf_mesh, 0u);
    EXPECT_EQ(inst.gltf_primitive, static_cast<unsigned>(m));
    ASSERT_EQ(inst.positions.size(), 3u);
    ASSERT_EQ(inst.indices.size(), 3u);
    for (int v = 0; v < 3; ++v) {
      const glm::vec3 want = expect({pos[9 * m + 3 * v], pos[9 * m + 3 * v + 1], pos[9 * m + 3 * v + 2]});
      EXPECT_NEAR(glm::length(inst.positions[v] - want), 0.0f, 1e-5f) << "mesh " << m << " vertex " << v;
    }
    // The node's world transform is kept: it maps the file's positions to the world ones.
    for (int v = 0; v < 3; ++v) {
      const glm::vec4 w = inst.node_to_world * glm::vec4(pos[9 * m + 3 * v], pos[9 * m + 3 * v + 1], pos[9 * m + 3 * v + 2], 1.0f);
      EXPECT_NEAR(glm::length(glm::vec3(w) - inst.positions[v]), 0.0f, 1e-5f) << "mesh " << m << " vertex " << v;
    }
    // Rotation keeps the winding; the generated normal follows the transformed triangle.
    const glm::vec3 n = glm::normalize(glm::cross(inst.positions[1] - inst.positions[0], inst.positions[2] - inst.positions[0]));
    EXPECT_NEAR(glm::dot(inst.normals[0], n), 1.0f, 1e-5f);
  }
  EXPECT_FLOAT_EQ(scene->meshes[0].albedo_factor.x, 0.25f);
  EXPECT_FLOAT_EQ(scene->meshes[0].albedo_factor.z, 0.75f);
  EXPECT_FLOAT_EQ(scene->meshes[1].albedo_factor.y, 1.0f);
  EXPECT_NE(scene->source_hash, 0u);
  fs::remove_all(dir);
}

baker::Scene textured_scene() {
  baker::Scene s;
  test::add_window_room(s, glm::vec3(0.7f, 0.6f, 0.5f));
  test::add_ground(s, 20.0f, glm::vec3(0.3f), -0.01f);
  baker::AlbedoTexture tex;
  tex.width = 2;
  tex.height = 2;
  tex.texels = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), glm::vec3(0.5f, 0.5f, 0.5f)};
  s.textures.push_back(tex);
  s.meshes.back().albedo_texture = 0;
  return s;
}

TEST(BakerScene, SaveAndLoadAsGltfGlbAndDraco) {
  const fs::path dir = temp_dir("roundtrip");
  const baker::Scene original = textured_scene();
  struct Variant {
    const char* name = nullptr;
    baker::SaveOptions options;
    float tolerance = 0.0f;
  };
  // 14-bit Draco positions over the ~40 m extent: steps of 40 / 2^14 = 2.4 mm.
  const Variant variants[] = {{"s.gltf", {false, false, 14}, 0.0f}, {"s.glb", {true, false, 14}, 0.0f},
                              {"s_draco.glb", {true, true, 14}, 40.0f / 16384.0f}, {"s_draco.gltf", {false, true, 14}, 40.0f / 16384.0f}};
  for (const Variant& v : variants) {
    const std::string path = (dir / v.name).string();
    auto saved = baker::save_gltf(original, path, v.options);
    ASSERT_TRUE(saved.ok()) << saved.error().message;
    auto loaded = baker::load_gltf(path);
    ASSERT_TRUE(loaded.ok()) << v.name << ": " << loaded.error().message;
    ASSERT_EQ(loaded->meshes.size(), original.meshes.size()) << v.name;
    EXPECT_EQ(loaded->triangle_count(), original.triangle_count());
    for (std::size_t m = 0; m < original.meshes.size(); ++m) {
      const auto& a = original.meshes[m];
      const auto& b = loaded->meshes[m];
      ASSERT_EQ(b.positions.size(), a.positions.size());
      EXPECT_TRUE(b.source_vertices.empty());  // NORMAL given: the file's own vertices
      EXPECT_EQ(b.albedo_factor, a.albedo_factor);
      EXPECT_EQ(b.albedo_texture, a.albedo_texture);
      // Draco may reorder points: match every loaded triangle to an original one by position.
      for (std::size_t t = 0; t < b.triangle_count(); ++t) {
        float best = std::numeric_limits<float>::max();
        for (std::size_t u = 0; u < a.triangle_count(); ++u) {
          for (int rot = 0; rot < 3; ++rot) {  // same winding, any starting corner
            float worst = 0.0f;
            for (int k = 0; k < 3; ++k) {
              worst = std::max(worst, glm::length(b.positions[b.indices[3 * t + (k + rot) % 3]] - a.positions[a.indices[3 * u + k]]));
            }
            best = std::min(best, worst);
          }
        }
        EXPECT_LE(best, v.tolerance * 1.8f + 1e-6f) << v.name << " mesh " << m << " triangle " << t;
      }
    }
    ASSERT_EQ(loaded->textures.size(), 1u);
    for (std::size_t i = 0; i < 4; ++i) {
      // 8-bit sRGB storage: within half a step after decoding.
      EXPECT_NEAR(loaded->textures[0].texels[i].x, original.textures[0].texels[i].x, 0.01f);
      EXPECT_NEAR(loaded->textures[0].texels[i].y, original.textures[0].texels[i].y, 0.01f);
    }
  }
  fs::remove_all(dir);
}

TEST(BakerScene, TextureSamplingRepeats) {
  baker::AlbedoTexture t;
  t.width = 2;
  t.height = 1;
  t.texels = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
  EXPECT_EQ(t.sample({0.25f, 0.5f}), glm::vec3(1, 0, 0));
  EXPECT_EQ(t.sample({0.75f, 0.5f}), glm::vec3(0, 1, 0));
  EXPECT_EQ(t.sample({1.25f, 3.5f}), glm::vec3(1, 0, 0));
  EXPECT_EQ(t.sample({-0.25f, 0.5f}), glm::vec3(0, 1, 0));
  EXPECT_EQ(baker::AlbedoTexture{}.sample({0.5f, 0.5f}), glm::vec3(1.0f));
}

TEST(BakerScene, UriThatLeavesTheFolderIsRefused) {
  const fs::path dir = temp_dir("uri");
  fs::create_directories(dir / "scene");
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  {
    std::ofstream bin(dir / "outside.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(pos.data()), 36);
  }
  write_text(dir / "scene" / "up.gltf", one_triangle(pos, "../outside.bin").dump());
  EXPECT_NE(load_error(dir / "scene" / "up.gltf").find("leaves the scene's folder"), std::string::npos)
      << load_error(dir / "scene" / "up.gltf");
  write_text(dir / "scene" / "pct.gltf", one_triangle(pos, "%2E%2E/outside.bin").dump());
  EXPECT_NE(load_error(dir / "scene" / "pct.gltf").find("leaves the scene's folder"), std::string::npos);
  write_text(dir / "scene" / "deep.gltf", one_triangle(pos, "a/../../outside.bin").dump());
  EXPECT_NE(load_error(dir / "scene" / "deep.gltf").find("leaves the scene's folder"), std::string::npos);
  write_text(dir / "scene" / "abs.gltf", one_triangle(pos, (dir / "outside.bin").string()).dump());
  EXPECT_NE(load_error(dir / "scene" / "abs.gltf").find("absolute"), std::string::npos);
  write_text(dir / "scene" / "file.gltf", one_triangle(pos, "file:///etc/passwd").dump());
  EXPECT_NE(load_error(dir / "scene" / "file.gltf").find("absolute or remote"), std::string::npos);
  // A symbolic link inside the folder that points outside is refused by the file reader.
  fs::create_symlink(dir / "outside.bin", dir / "scene" / "link.bin");
  write_text(dir / "scene" / "link.gltf", one_triangle(pos, "link.bin").dump());
  EXPECT_NE(load_error(dir / "scene" / "link.gltf").find("outside the scene's folder"), std::string::npos)
      << load_error(dir / "scene" / "link.gltf");
  // The same file inside the folder, and a ./sub/.. path that stays inside, load.
  fs::copy_file(dir / "outside.bin", dir / "scene" / "inside.bin");
  write_text(dir / "scene" / "ok.gltf", one_triangle(pos, "./x/../inside.bin").dump());
  EXPECT_EQ(load_error(dir / "scene" / "ok.gltf"), "(loaded)");
  fs::remove_all(dir);
}

// glTF 2.0 (3.7.2.1): a primitive without NORMAL has flat normals. The shipped sample's box has
// none: each of its triangles gets 3 vertices of its own carrying the face normal (the loader
// used to average them, and the box rendered as a rounded blob), copies of the file's vertices.
TEST(BakerScene, PrimitiveWithoutNormalIsFlat) {
  const fs::path sample = fs::path(OVERCAST_SOURCE_DIR) / "samples" / "box_on_ground.gltf";
  auto scene = baker::load_gltf(sample.string());
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const auto file = nlohmann::json::parse(std::ifstream(sample));
  ASSERT_EQ(scene->meshes.size(), 2u);  // the ground and the box, one mesh each
  const std::size_t file_vertices[] = {4, 8}, triangles[] = {2, 12};
  for (std::size_t m = 0; m < 2; ++m) {
    const baker::MeshInstance& mesh = scene->meshes[m];
    ASSERT_EQ(mesh.triangle_count(), triangles[m]);
    ASSERT_EQ(mesh.positions.size(), 3 * triangles[m]);
    ASSERT_EQ(mesh.source_vertices.size(), mesh.positions.size());
    EXPECT_EQ(file["accessors"][m]["count"].get<std::size_t>(), file_vertices[m]);
    std::vector<bool> used(file_vertices[m], false);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                      c = mesh.positions[mesh.indices[3 * t + 2]];
      const glm::vec3 face = glm::normalize(glm::cross(b - a, c - a));
      // An axis (the box's and ground's faces), the same at the triangle's three vertices.
      EXPECT_NEAR(std::abs(face.x) + std::abs(face.y) + std::abs(face.z), 1.0f, 1e-6f) << m << " " << t;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.indices[3 * t + static_cast<std::size_t>(k)];
        EXPECT_LT(glm::length(mesh.normals[v] - face), 1e-6f) << m << " " << t;
        ASSERT_LT(mesh.source_vertices[v], file_vertices[m]);
        used[mesh.source_vertices[v]] = true;
      }
    }
    for (std::size_t v = 0; v < file_vertices[m]; ++v) EXPECT_TRUE(used[v]) << "file vertex " << v << " of mesh " << m;
  }
  // The box's faces point out of it: every normal away from its centre (1, 1, 1).
  const baker::MeshInstance& box = scene->meshes[1];
  for (std::size_t v = 0; v < box.positions.size(); ++v) {
    EXPECT_GT(glm::dot(box.normals[v], box.positions[v] - glm::vec3(1.0f)), 0.0f) << v;
  }
}

TEST(BakerScene, FromMemoryMatchesTheFileAndReadsNoFiles) {
  const fs::path dir = temp_dir("memory");
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  {
    std::ofstream bin(dir / "tri.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(pos.data()), 36);
  }
  const fs::path sample = fs::path(OVERCAST_SOURCE_DIR) / "samples" / "box_on_ground.gltf";
  std::ifstream in(sample, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto file = baker::load_gltf(sample.string());
  auto mem = baker::load_gltf_memory(bytes, "box.gltf");
  ASSERT_TRUE(file.ok() && mem.ok()) << (mem.ok() ? "" : mem.error().message);
  EXPECT_EQ(mem->source_hash, file->source_hash);
  EXPECT_TRUE(mem->source_path.empty());
  ASSERT_EQ(mem->meshes.size(), file->meshes.size());
  for (std::size_t i = 0; i < mem->meshes.size(); ++i) {
    EXPECT_EQ(mem->meshes[i].positions, file->meshes[i].positions);
    EXPECT_EQ(mem->meshes[i].indices, file->meshes[i].indices);
  }
  // A buffer in a file beside it loads from the folder, never from memory.
  const std::string text = one_triangle(pos, "tri.bin").dump();
  write_text(dir / "tri.gltf", text);
  EXPECT_EQ(load_error(dir / "tri.gltf"), "(loaded)");
  auto refused = baker::load_gltf_memory(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                                         "tri.gltf");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message.rfind("tri.gltf: ", 0), 0u) << refused.error().message;
  EXPECT_NE(refused.error().message.find("loaded from memory"), std::string::npos) << refused.error().message;
  fs::remove_all(dir);
}

TEST(BakerScene, UnsupportedRequiredExtensionIsRefused) {
  const fs::path dir = temp_dir("ext");
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  json j = one_triangle(pos, data_uri(pos));
  j["extensionsUsed"] = {"KHR_materials_unlit", "EXT_future_thing"};
  j["extensionsRequired"] = {"EXT_future_thing"};
  write_text(dir / "e.gltf", j.dump());
  const std::string err = load_error(dir / "e.gltf");
  EXPECT_NE(err.find("unsupported extension 'EXT_future_thing'"), std::string::npos) << err;
  EXPECT_NE(err.find("e.gltf"), std::string::npos);
  // Used-but-not-required extensions are fine.
  j.erase("extensionsRequired");
  write_text(dir / "e.gltf", j.dump());
  EXPECT_EQ(load_error(dir / "e.gltf"), "(loaded)");
  fs::remove_all(dir);
}

TEST(BakerScene, BadScenesGiveErrorsNamingFileAndProblem) {
  const fs::path dir = temp_dir("bad");
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  struct Case {
    std::string name;
    json doc;
    std::string expect;
  };
  std::vector<Case> cases;
  cases.push_back({"missing_buffer", one_triangle(pos, "nowhere.bin"), "nowhere.bin"});
  {
    json j = one_triangle(pos, data_uri(pos));
    j["accessors"][0]["count"] = 4;  // 48 bytes from a 36-byte view
    cases.push_back({"accessor_range", j, "out of range"});
  }
  {
    json j = one_triangle(pos, data_uri(pos));
    j["accessors"][0]["bufferView"] = 7;
    cases.push_back({"accessor_view", j, "bufferView"});
  }
  {
    json j = one_triangle(pos, data_uri(pos));
    j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 3;
    cases.push_back({"accessor_index", j, "accessor 3 does not exist"});
  }
  {
    json j = one_triangle(pos, data_uri(pos));
    j["nodes"][0]["mesh"] = 5;
    cases.push_back({"mesh_index", j, "mesh 5"});
  }
  {
    const std::vector<float> six = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    json j = one_triangle(six, data_uri(six));
    cases.push_back({"not_multiple_of_3", j, "multiple of 3"});
  }
  for (const Case& c : cases) {
    const fs::path p = dir / (c.name + ".gltf");
    write_text(p, c.doc.dump());
    const std::string err = load_error(p);
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
    EXPECT_NE(err.find(p.string()), std::string::npos) << c.name << ": " << err;
  }
  write_text(dir / "garbage.gltf", "{ not json");
  EXPECT_NE(load_error(dir / "garbage.gltf").find("not a valid glTF"), std::string::npos);
  write_text(dir / "short.glb", std::string("glTF\x02\0\0\0", 8));
  EXPECT_NE(load_error(dir / "short.glb").find("glb"), std::string::npos) << load_error(dir / "short.glb");
  EXPECT_NE(load_error(dir / "absent.gltf").find("cannot open"), std::string::npos);
  fs::remove_all(dir);
}

TEST(BakerScene, DegenerateAndNonFiniteTrianglesAreSkippedAndCounted) {
  const fs::path dir = temp_dir("skip");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  // One good triangle, one collinear, one with a repeated vertex, one NaN, one infinite.
  const std::vector<float> mixed = {0, 0, 0, 1, 0, 0, 0, 1, 0,  0, 0, 0, 1, 1, 1, 2, 2, 2,  0, 0, 0, 0, 0, 0, 1, 0, 0,
                                    0, 0, 0, nan, 0, 0, 0, 1, 0,  0, 0, 0, 1, 0, 0, 0, inf, 0};
  write_text(dir / "mixed.gltf", one_triangle(mixed, data_uri(mixed)).dump());
  auto loaded = baker::load_gltf((dir / "mixed.gltf").string());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->triangle_count(), 1u);
  EXPECT_EQ(loaded->load_summary.degenerate_triangles, 2u);
  EXPECT_EQ(loaded->load_summary.non_finite_triangles, 2u);
  // No NORMAL: flat, so the good triangle alone keeps vertices (its own 3, copies of 0, 1, 2),
  // with its face normal (+z).
  ASSERT_EQ(loaded->meshes.size(), 1u);
  const baker::MeshInstance& m = loaded->meshes[0];
  EXPECT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.source_vertices, (std::vector<std::uint32_t>{0, 1, 2}));
  for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0.0f, 0.0f, 1.0f));
  glm::vec3 lo, hi;
  loaded->bounds(lo, hi);
  EXPECT_EQ(lo, glm::vec3(0.0f));
  EXPECT_EQ(hi, glm::vec3(1.0f, 1.0f, 0.0f));
  // Strict loading refuses them, naming the triangle's problem.
  const baker::LoadOptions strict{.drop_degenerate_triangles = false};
  const std::vector<float> degenerate = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  write_text(dir / "degenerate.gltf", one_triangle(degenerate, data_uri(degenerate)).dump());
  EXPECT_NE(load_error(dir / "degenerate.gltf", strict).find("degenerate"), std::string::npos);
  const std::vector<float> bad = {0, 0, 0, nan, 0, 0, 0, 1, 0};
  write_text(dir / "nan.gltf", one_triangle(bad, data_uri(bad)).dump());
  EXPECT_NE(load_error(dir / "nan.gltf", strict).find("NaN"), std::string::npos) << load_error(dir / "nan.gltf", strict);
  // A scene of nothing but skipped triangles loads empty.
  auto empty = baker::load_gltf((dir / "degenerate.gltf").string());
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->meshes.size(), 0u);
  EXPECT_EQ(empty->load_summary.degenerate_triangles, 1u);
  fs::remove_all(dir);
}

// JSON text whose "extras" value nests `depth` arrays (the document itself adds one level).
std::string with_deep_extras(const json& doc, std::size_t depth) {
  std::string text = doc.dump();
  text.pop_back();  // the closing brace of the document
  return text + ",\"extras\":" + std::string(depth, '[') + std::string(depth, ']') + "}";
}

std::string glb_of(std::string json_text) {
  while (json_text.size() % 4 != 0) json_text.push_back(' ');
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  return "glTF" + u32(2) + u32(static_cast<std::uint32_t>(20 + json_text.size())) +
         u32(static_cast<std::uint32_t>(json_text.size())) + "JSON" + json_text;
}

TEST(BakerScene, DeeplyNestedJsonIsRefusedBeforeTinygltfSeesIt) {
  // 20k levels in extras (40 KB) overflowed the stack in tinygltf's recursive value conversion.
  const fs::path dir = temp_dir("deep");
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const json doc = one_triangle(pos, data_uri(pos));
  write_text(dir / "deep.gltf", with_deep_extras(doc, 20000));
  write_text(dir / "deep.glb", glb_of(with_deep_extras(doc, 20000)));
  for (const char* name : {"deep.gltf", "deep.glb"}) {
    const std::string err = load_error(dir / name);
    EXPECT_NE(err.find("nests deeper than"), std::string::npos) << name << ": " << err;
    EXPECT_NE(err.find((dir / name).string()), std::string::npos) << name << ": " << err;
  }
  // Ordinary nesting in extras still loads, as text and as .glb.
  write_text(dir / "ok.gltf", with_deep_extras(doc, 20));
  write_text(dir / "ok.glb", glb_of(with_deep_extras(doc, 20)));
  EXPECT_EQ(load_error(dir / "ok.gltf"), "(loaded)");
  EXPECT_EQ(load_error(dir / "ok.glb"), "(loaded)");
  fs::remove_all(dir);
}

}  // namespace
