// Sky models: parsing, CIE overcast formula, EXR orientation and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <vector>

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfRgbaFile.h>

#include <overcast/baker/sky.hpp>
#include <overcast/baker/tracer.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("overcast_sky_" + std::to_string(::getpid()) + "_" + name);
}

/// Writes a lat-long EXR whose texel (x, y) is f(x, y).
template <class F>
void write_exr(const fs::path& p, int w, int h, F f) {
  Imf::Array2D<Imf::Rgba> px(h, w);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::vec3 c = f(x, y);
      px[y][x] = Imf::Rgba(c.x, c.y, c.z, 1.0f);
    }
  }
  Imf::RgbaOutputFile out(p.string().c_str(), w, h, Imf::WRITE_RGBA);
  out.setFrameBuffer(&px[0][0], 1, w);
  out.writePixels(h);
}

TEST(BakerSky, ParsesSpecs) {
  auto u = baker::Sky::parse("uniform:0.5,1,2");
  ASSERT_TRUE(u.ok()) << u.error().message;
  EXPECT_EQ(u->radiance({0, -1, 0}), glm::vec3(0.5f, 1.0f, 2.0f));  // below the horizon too
  auto c = baker::Sky::parse("cie-overcast:6");
  ASSERT_TRUE(c.ok());
  // L = LZ (1 + 2 cos theta) / 3
  const float ct = 0.6f;
  EXPECT_FLOAT_EQ(c->radiance({0.8f, ct, 0}).x, 6.0f * (1 + 2 * ct) / 3);
  EXPECT_EQ(c->radiance({0.8f, -ct, 0}), glm::vec3(0.0f));
  EXPECT_TRUE(baker::Sky::parse("cie-overcast").ok());
  for (const char* bad : {"uniform:", "uniform:1,2", "uniform:-1,0,0", "uniform:a,b,c", "cie-overcast:x", "cie-overcast:-2",
                          "cie-overcastic"}) {
    auto r = baker::Sky::parse(bad);
    EXPECT_FALSE(r.ok()) << bad;
  }
  // A bare word is a mistyped kind, not a missing file (issue 25: `--sky overcast`).
  for (const char* word : {"overcast", "uniform", "sunny"}) {
    auto r = baker::Sky::parse(word);
    ASSERT_FALSE(r.ok()) << word;
    EXPECT_EQ(r.error().message.find("cannot open"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(std::string("sky '") + word + "'"), std::string::npos) << r.error().message;
  }
  EXPECT_NE(baker::Sky::parse("overcast").error().message.find("the overcast sky is cie-overcast"), std::string::npos);
}

TEST(BakerSky, FileThatIsNotExrIsRefused) {
  const fs::path p = temp_file("fake.exr");
  std::ofstream(p) << "this is not an image";
  auto r = baker::Sky::parse(p.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not an OpenEXR"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(p.string()), std::string::npos);
  fs::remove(p);
  auto missing = baker::Sky::parse(p.string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
  // A truncated EXR: right magic, garbage after.
  std::ofstream(p, std::ios::binary) << std::string("\x76\x2f\x31\x01garbage", 11);
  auto trunc = baker::Sky::parse(p.string());
  ASSERT_FALSE(trunc.ok());
  EXPECT_NE(trunc.error().message.find(p.string()), std::string::npos);
  fs::remove(p);
}

TEST(BakerSky, ExrOrientation) {
  const fs::path p = temp_file("orient.exr");
  const int W = 64, H = 32;
  // Each texel stores the direction at its centre, by the documented mapping, shifted to >= 0.
  write_exr(p, W, H, [&](int x, int y) {
    const double kPi = 3.14159265358979323846;
    const double u = (x + 0.5) / W, v = (y + 0.5) / H;
    const double theta = v * kPi, phi = (u - 0.5) * 2 * kPi;  // atan2(x, -z)
    const glm::vec3 d(static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta)),
                      static_cast<float>(-std::sin(theta) * std::cos(phi)));
    return d + glm::vec3(1.0f);
  });
  auto sky = baker::Sky::parse(p.string());
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  for (glm::vec3 d : {glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 0, 1),
                      glm::normalize(glm::vec3(1, 1, 1)), glm::normalize(glm::vec3(-0.3f, -0.8f, 0.2f))}) {
    const glm::vec3 got = sky->radiance(d) - glm::vec3(1.0f);
    EXPECT_GT(glm::dot(glm::normalize(got), d), 0.99f) << d.x << " " << d.y << " " << d.z;
  }
  fs::remove(p);
}

TEST(BakerSky, FromMemoryMatchesTheFileAndRefusesHostileHeaders) {
  const fs::path p = temp_file("memory.exr");
  write_exr(p, 8, 4, [&](int x, int y) { return glm::vec3(0.25f * x, 1.0f, 0.5f * y); });
  std::ifstream in(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto file = baker::Sky::load_exr(p.string());
  auto mem = baker::Sky::load_exr_memory(std::as_bytes(std::span<const char>(bytes)), "mem.exr");
  ASSERT_TRUE(file.ok() && mem.ok()) << (mem.ok() ? "" : mem.error().message);
  EXPECT_EQ(mem->description(), "mem.exr");
  for (glm::vec3 d : {glm::vec3(0, 1, 0), glm::vec3(0, 0, -1), glm::normalize(glm::vec3(1, -0.5f, 0.25f))}) {
    EXPECT_EQ(mem->radiance(d), file->radiance(d));
  }
  // The header's declared sizes are checked against the file before OpenEXR allocates them.
  auto refused = [&](std::vector<char> b) {
    auto r = baker::Sky::load_exr_memory(std::as_bytes(std::span<const char>(b)), "bad.exr");
    return r.ok() ? std::string("(loaded)") : r.error().message;
  };
  const std::string window = std::string("dataWindow") + '\0' + "box2i" + '\0';
  const auto at = std::search(bytes.begin(), bytes.end(), window.begin(), window.end()) - bytes.begin();
  ASSERT_LT(static_cast<std::size_t>(at), bytes.size());
  {
    std::vector<char> b = bytes;  // 16384 x 16384 texels in a file of a few hundred bytes
    const std::int32_t box[4] = {0, 0, 16383, 16383};
    std::memcpy(b.data() + at + window.size() + 4, box, sizeof box);
    EXPECT_NE(refused(b).find("offset table"), std::string::npos) << refused(b);
  }
  {
    std::vector<char> b = bytes;  // the attribute claims 1.6 GB
    const std::int32_t size = 1660973932;
    std::memcpy(b.data() + at + window.size(), &size, 4);
    EXPECT_NE(refused(b).find("more than the file holds"), std::string::npos) << refused(b);
  }
  EXPECT_NE(refused(std::vector<char>(bytes.begin(), bytes.begin() + 20)).find("truncated"), std::string::npos);
  fs::remove(p);
}

TEST(BakerSky, UniformExrEqualsUniformSky) {
  const fs::path p = temp_file("uniform.exr");
  const glm::vec3 L(0.5f, 0.75f, 1.25f);  // exact in half floats
  write_exr(p, 16, 8, [&](int, int) { return L; });
  auto exr = baker::Sky::parse(p.string());
  ASSERT_TRUE(exr.ok()) << exr.error().message;
  const baker::Sky uni = baker::Sky::uniform(L);
  baker::Scene scene;
  test::add_window_room(scene, glm::vec3(0.5f));
  auto te = baker::Tracer::create(scene, *exr);
  auto tu = baker::Tracer::create(scene, uni);
  ASSERT_TRUE(te.ok() && tu.ok());
  const auto a = te->trace_probe({2, 1.5f, 2}, 512, 2, 42);
  const auto b = tu->trace_probe({2, 1.5f, 2}, 512, 2, 42);
  for (int i = 0; i < codec::kSh3Count; ++i) {
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_NEAR(a.radiance.c[i][ch], b.radiance.c[i][ch], 1e-5f * (1.0f + std::abs(b.radiance.c[i][ch])));
    }
  }
  fs::remove(p);
}

}  // namespace
