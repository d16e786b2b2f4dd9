// Writes the binary seed inputs of corpus/ (run once; the files are committed, this program is
// not built by default: cmake --build build --target fuzz_make_corpus):
//   build/bin/fuzz_make_corpus samples/box_on_ground.gltf tests/fuzz/corpus
// glTF: samples/box_on_ground.gltf saved as .glb, Draco .gltf and Draco .glb, and a textured
// quad; EXR: small lat-long skies in several compressions, scanline and tiled; records: the
// records of the golden container's sections and a few edge bit patterns. The text seeds and
// the container files (copies of tests/golden) are checked in as they are.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfTiledRgbaFile.h>

#include <overcast/baker/scene.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace fs = std::filesystem;
using namespace overcast;

namespace {

bool g_ok = true;

void check(const baker::Result<void>& r, const std::string& what) {
  if (!r) {
    std::fprintf(stderr, "fuzz_make_corpus: %s: %s\n", what.c_str(), r.error().message.c_str());
    g_ok = false;
  }
}

void write(const fs::path& path, const void* data, std::size_t size) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void skies(const fs::path& dir) {
  fs::create_directories(dir);
  const int w = 8, h = 4;
  std::vector<Imf::Rgba> px(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) px[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] = Imf::Rgba(0.25f * static_cast<float>(x), 1.0f, static_cast<float>(h - y), 1.0f);
  }
  struct C { const char* name; Imf::Compression c; };
  for (const C& c : {C{"sky_none.exr", Imf::NO_COMPRESSION}, C{"sky_rle.exr", Imf::RLE_COMPRESSION},
                     C{"sky_zip.exr", Imf::ZIP_COMPRESSION}, C{"sky_piz.exr", Imf::PIZ_COMPRESSION},
                     C{"sky_b44.exr", Imf::B44_COMPRESSION}}) {
    Imf::RgbaOutputFile out((dir / c.name).c_str(), w, h, Imf::WRITE_RGBA, 1.0f, Imath::V2f(0, 0), 1.0f,
                            Imf::INCREASING_Y, c.c);
    out.setFrameBuffer(px.data(), 1, static_cast<std::size_t>(w));
    out.writePixels(h);
  }
  {
    Imf::RgbaOutputFile out((dir / "sky_rgb_zips.exr").c_str(), w, h, Imf::WRITE_RGB, 1.0f, Imath::V2f(0, 0), 1.0f,
                            Imf::DECREASING_Y, Imf::ZIPS_COMPRESSION);
    out.setFrameBuffer(px.data(), 1, static_cast<std::size_t>(w));
    out.writePixels(h);
  }
  {
    Imf::TiledRgbaOutputFile out((dir / "sky_tiled.exr").c_str(), w, h, 4, 2, Imf::ONE_LEVEL, Imf::ROUND_DOWN,
                                 Imf::WRITE_RGBA, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);
    out.setFrameBuffer(px.data(), 1, static_cast<std::size_t>(w));
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  }
}

void scenes(const fs::path& sample, const fs::path& dir) {
  auto box = baker::load_gltf(sample.string());
  if (!box) {
    std::fprintf(stderr, "fuzz_make_corpus: %s\n", box.error().message.c_str());
    g_ok = false;
    return;
  }
  fs::create_directories(dir);
  check(baker::save_gltf(*box, (dir / "box.glb").string(), {true, false, 14}), "box.glb");
  check(baker::save_gltf(*box, (dir / "box_draco.gltf").string(), {false, true, 14}), "box_draco.gltf");
  check(baker::save_gltf(*box, (dir / "box_draco.glb").string(), {true, true, 11}), "box_draco.glb");
  // A textured quad (two triangles, TEXCOORD_0, a 2x2 PNG base colour).
  baker::Scene quad;
  baker::MeshInstance m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, -1}, {0, 0, -1}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.albedo_factor = glm::vec3(0.8f, 0.7f, 0.6f);
  m.albedo_texture = 0;
  quad.meshes.push_back(m);
  baker::AlbedoTexture t;
  t.width = 2;
  t.height = 2;
  t.texels = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  quad.textures.push_back(t);
  check(baker::save_gltf(quad, (dir / "quad_textured.gltf").string(), {false, false, 14}), "quad_textured.gltf");
}

void records(const fs::path& dir) {
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(3.5f, 2.0f, 1.0f);
  sky.c[2] = glm::vec3(0.8f, 0.5f, -0.25f);
  sky.c[7] = glm::vec3(-0.1f, 0.05f, 0.0f);
  std::vector<codec::ProbeShRecord> sh = {codec::encode_probe_sh(sky), codec::encode_probe_sh(codec::Sh3Rgb{})};
  codec::ProbeShRecord ones;
  ones.bytes.fill(0xFF);
  sh.push_back(ones);
  write(dir / "probe_sh_record" / "records.bin", sh.data(), sh.size() * sizeof(codec::ProbeShRecord));

  codec::OcclusionFit fit;
  fit.depth = {0.5f, 4.0f, 1.0f, 2.0f, 8.0f, 0.125f};
  const codec::OcclusionRecord occ = codec::encode_occlusion(fit, 8.0f);
  std::vector<std::uint8_t> o(20, 0);
  std::memcpy(o.data(), &occ.bits, 8);
  const float max_distance = 8.0f, stops = 10.0f;
  std::memcpy(o.data() + 8, &max_distance, 4);
  o[12] = 16;  // the version 1 layout: sf 16, rot 6, depth 7, log
  o[13] = 6;
  o[14] = 7;
  o[15] = 2;
  std::memcpy(o.data() + 16, &stops, 4);
  write(dir / "occlusion_record" / "record_v1_layout.bin", o.data(), o.size());
  std::vector<std::uint8_t> all_ones(20, 0xFF);
  write(dir / "occlusion_record" / "all_ones.bin", all_ones.data(), all_ones.size());

  std::vector<codec::VertexLuminanceRecord> v = {codec::encode_vertex_luminance({1.0f, 0.5f}),
                                                 codec::encode_vertex_luminance({0.0f, 65000.0f}),
                                                 codec::VertexLuminanceRecord{0xFFFFFFFFu}, codec::VertexLuminanceRecord{0}};
  write(dir / "vertex_luminance" / "records.bin", v.data(), v.size() * sizeof(codec::VertexLuminanceRecord));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_make_corpus SAMPLES_BOX_GLTF CORPUS_DIR\n");
    return 2;
  }
  const fs::path corpus(argv[2]);
  try {
    skies(corpus / "sky_exr");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_corpus: EXR: %s\n", e.what());
    g_ok = false;
  }
  scenes(argv[1], corpus / "gltf");
  records(corpus);
  return g_ok ? 0 : 1;
}
