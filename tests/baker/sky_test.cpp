// Sky models: parsing, CIE overcast formula, EXR orientation and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfRgbaFile.h>

#include "overcast/baker/sky.hpp"
#include "overcast/baker/tracer.hpp"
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
