// `overcast convert SCENE.gltf --probes P.ovc`: baked vertex colours to hybrid luminance. Closed
// form: under white probes the chroma is white, so the record must give back the input grey.
#include <gtest/gtest.h>

#include <cstring>

#include "e2e_support.hpp"
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::clitest {
namespace {

unsigned byte(const std::string& s, std::size_t i) { return static_cast<unsigned char>(s[i]); }

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = byte(in, i) << 16 | byte(in, i + 1) << 8 | byte(in, i + 2);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = byte(in, i) << 16;
    out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = byte(in, i) << 16 | byte(in, i + 1) << 8;
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

template <class T>
void put(std::string& buf, const std::vector<T>& v) {
  buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// A 2 m quad at y = 0 facing up; `attribute` holds its lighting (float VEC3, or u8 normalized VEC4).
std::string quad_gltf(const std::string& attribute, bool u8) {
  std::string buf;
  put(buf, std::vector<float>{-1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1});  // 48 B positions
  put(buf, std::vector<float>{0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0});     // 48 B normals
  put(buf, std::vector<std::uint16_t>{0, 2, 1, 0, 3, 2});               // 12 B indices (CCW from +y)
  std::size_t light_bytes = 0;
  if (u8) {
    put(buf, std::vector<std::uint8_t>(16, 255));
    light_bytes = 16;
  } else {
    put(buf, std::vector<float>(12, 0.5f));
    light_bytes = 48;
  }
  nlohmann::json j;
  j["asset"]["version"] = "2.0";
  j["scenes"] = {{{"nodes", {0}}}};
  j["scene"] = 0;
  j["nodes"] = {{{"mesh", 0}}};
  j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {attribute, 3}}}, {"indices", 2}}}}}};
  j["accessors"] = {
      {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {-1, 0, -1}}, {"max", {1, 0, 1}}},
      {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
      {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
      u8 ? nlohmann::json{{"bufferView", 3}, {"componentType", 5121}, {"normalized", true}, {"count", 4}, {"type", "VEC4"}}
         : nlohmann::json{{"bufferView", 3}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 12}},
                      {{"buffer", 0}, {"byteOffset", 108}, {"byteLength", light_bytes}}};
  j["buffers"] = {{{"byteLength", buf.size()}, {"uri", "data:application/octet-stream;base64," + base64(buf)}}};
  return j.dump();
}

std::string white_probes(const std::string& dir) {
  nlohmann::json doc;
  for (int i = 0; i < 8; ++i) {
    std::vector<double> sh(27, 0.0);
    sh[0] = sh[1] = sh[2] = 3.544908;
    doc["probes"].push_back({{"position", {(i & 1) ? 2.0 : -2.0, (i & 2) ? 1.0 : 0.2, (i & 4) ? 2.0 : -2.0}}, {"sh", sh}});
  }
  write_text(dir + "probes.json", doc.dump());
  EXPECT_EQ(run_overcast("convert " + quote(dir + "probes.json") + " -o " + quote(dir + "probes.ovc")).exit_code, 0);
  return dir + "probes.ovc";
}

TEST(CliConvertGltfE2E, GreyUnderWhiteProbesComesBackExactly) {
  const auto dir = scratch_dir("convert_gltf");
  const auto probes = white_probes(dir);
  struct Case { const char* attribute; bool u8; float grey; };
  for (const Case c : {Case{"_LIGHTING", false, 0.5f}, Case{"COLOR_0", true, 1.0f}}) {
    write_text(dir + "quad.gltf", quad_gltf(c.attribute, c.u8));
    auto r = run_overcast("convert " + quote(dir + "quad.gltf") + " --probes " + quote(probes) + " -o " +
                          quote(dir + "quad.ovc") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = r.json();
    EXPECT_EQ(j["vertices"], 4);
    ASSERT_EQ(j["quality"].size(), 1u);
    EXPECT_LT(j["quality"][0]["max"].get<double>(), 2e-3) << c.attribute;
    EXPECT_TRUE(format::validate_file(dir + "quad.ovc").valid);
    auto cont = format::Container::open(dir + "quad.ovc");
    ASSERT_TRUE(cont.ok());
    auto bake = format::read_bake(*cont);
    ASSERT_TRUE(bake.ok());
    ASSERT_EQ(bake->vertices.size(), 4u);
    EXPECT_EQ(bake->probes.size(), 8u);
    for (const auto& v : bake->vertices) {
      const auto l = codec::decode_vertex_luminance(v);
      EXPECT_NEAR(l.base, c.grey, 2e-3 * c.grey) << c.attribute;
      EXPECT_EQ(l.directional, 0.0f);
    }
  }
}

// A primitive without NORMAL is flat (glTF 2.0): its 2 triangles have 3 vertices each, and the
// file's lighting (one value per file vertex) is read for each through the vertex it was copied from.
TEST(CliConvertGltfE2E, FlatPrimitiveTakesEachVertexItsFileValue) {
  const auto dir = scratch_dir("convert_gltf_flat");
  const auto probes = white_probes(dir);
  auto j = nlohmann::json::parse(quad_gltf("_LIGHTING", false));
  j["meshes"][0]["primitives"][0]["attributes"].erase("NORMAL");
  write_text(dir + "flat.gltf", j.dump());
  auto r = run_overcast("convert " + quote(dir + "flat.gltf") + " --probes " + quote(probes) + " -o " + quote(dir + "flat.ovc") +
                        " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.json()["vertices"], 6);
  auto cont = format::Container::open(dir + "flat.ovc");
  ASSERT_TRUE(cont.ok());
  auto bake = format::read_bake(*cont);
  ASSERT_TRUE(bake.ok());
  ASSERT_EQ(bake->vertices.size(), 6u);
  for (const auto& v : bake->vertices) EXPECT_NEAR(codec::decode_vertex_luminance(v).base, 0.5f, 1e-3f);
}

// --chroma-from is convert's name for the level whose probes give the chroma (bake's --probes are
// probe positions); --probes, its older name, gives the same file.
TEST(CliConvertGltfE2E, ChromaFromIsTheOlderProbesOption) {
  const auto dir = scratch_dir("convert_gltf_chroma_from");
  const auto probes = white_probes(dir);
  write_text(dir + "quad.gltf", quad_gltf("_LIGHTING", false));
  ASSERT_EQ(run_overcast("convert " + quote(dir + "quad.gltf") + " --chroma-from " + quote(probes) + " -o " + quote(dir + "a.ovc")).exit_code, 0);
  ASSERT_EQ(run_overcast("convert " + quote(dir + "quad.gltf") + " --probes " + quote(probes) + " -o " + quote(dir + "b.ovc")).exit_code, 0);
  EXPECT_EQ(read_text(dir + "a.ovc"), read_text(dir + "b.ovc"));
}

TEST(CliConvertGltfE2E, BadInputs) {
  const auto dir = scratch_dir("convert_gltf_bad");
  const auto probes = white_probes(dir);
  write_text(dir + "plain.gltf", quad_gltf("TEXCOORD_1", false));  // no lighting attribute
  write_text(dir + "quad.gltf", quad_gltf("_LIGHTING", false));
  const std::string out = dir + "out.ovc";
  auto no_light = run_overcast("convert " + quote(dir + "plain.gltf") + " --probes " + quote(probes) + " -o " + quote(out));
  EXPECT_EQ(no_light.exit_code, 2);
  EXPECT_NE(no_light.err.find("COLOR_0, _LIGHTING or _OVERCAST_LUMINANCE"), std::string::npos) << no_light.err;
  auto no_probes = run_overcast("convert " + quote(dir + "quad.gltf") + " -o " + quote(out));
  EXPECT_EQ(no_probes.exit_code, 2);
  EXPECT_NE(no_probes.err.find("--chroma-from"), std::string::npos) << no_probes.err;
  auto bad_probes = run_overcast("convert " + quote(dir + "quad.gltf") + " --probes " + quote(dir + "quad.gltf") + " -o " + quote(out));
  EXPECT_EQ(bad_probes.exit_code, 2);
  EXPECT_FALSE(exists(out));
  // The lighting accessor is read by the scene loader's accessor reader: its errors name the
  // file, the primitive, the attribute and the accessor.
  struct Broken {
    const char* what;
    const char* key;
    nlohmann::json value;
    const char* expect;
  };
  for (const Broken& b : {Broken{"past its view", "count", 5, "out of range"}, Broken{"scalar", "type", "SCALAR", "unsupported type"},
                          Broken{"no view", "bufferView", 9, "no valid bufferView (9)"}}) {
    auto j = nlohmann::json::parse(quad_gltf("_LIGHTING", false));
    j["accessors"][3][b.key] = b.value;
    write_text(dir + "broken.gltf", j.dump());
    auto r = run_overcast("convert " + quote(dir + "broken.gltf") + " --probes " + quote(probes) + " -o " + quote(out));
    EXPECT_EQ(r.exit_code, 2) << b.what;
    EXPECT_NE(r.err.find("broken.gltf: mesh 0 primitive 0 _LIGHTING accessor 3"), std::string::npos) << b.what << ": " << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.what << ": " << r.err;
    EXPECT_FALSE(exists(out)) << b.what;
  }
}

}  // namespace
}  // namespace overcast::clitest
