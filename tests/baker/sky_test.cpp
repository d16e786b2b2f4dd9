// Sky models: parsing, CIE overcast formula, EXR orientation and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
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
#include <overcast/codec/sh.hpp>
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

// A uniform EXR is the uniform sky, but as an environment map its directions are also light
// samples (spec/lighting.md 12.2), weighted against the paths: the two estimators differ ray by
// ray and agree in the mean, bounces included: a room lit through its window, on the floor.
TEST(BakerSky, UniformExrAgreesWithTheUniformSky) {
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
  for (const glm::vec3& at : {glm::vec3(2, 0, 2), glm::vec3(3.5f, 0, 0.5f)}) {
    const glm::vec3 a = te->irradiance(at, {0, 1, 0}, 65536, 3, 42);
    const glm::vec3 b = tu->irradiance(at, {0, 1, 0}, 65536, 3, 43);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a[ch], b[ch], 0.02f * b[ch]) << "channel " << ch << " at " << at.x << "," << at.z;
  }
  fs::remove(p);
}

/// A black sky with a small sun (1 x 1 texel of 64 x 32, radiance 2000, about 37 degrees up) over a dim
/// upper hemisphere (0.05): most of the light comes from 0.03% of the sphere.
baker::Sky sun_sky() {
  constexpr std::size_t kW = 64, kH = 32;
  std::vector<glm::vec3> t(kW * kH, glm::vec3(0.0f));
  for (std::size_t y = 0; y < kH / 2; ++y)
    for (std::size_t x = 0; x < kW; ++x) t[y * kW + x] = glm::vec3(0.05f);
  t[9 * kW + 40] = glm::vec3(2000.0f, 1800.0f, 1500.0f);  // row 9: about 53 degrees from the zenith
  return baker::Sky::environment(static_cast<int>(kW), static_cast<int>(kH), std::move(t));
}

/// Integral over the upper hemisphere of sky.radiance(w) x f(w), midpoint rule on a fine grid.
template <class F>
glm::dvec3 hemisphere_integral(const baker::Sky& sky, F&& f) {
  constexpr int kTheta = 1024, kPhi = 2048;
  constexpr double kPi = 3.14159265358979323846;
  glm::dvec3 sum(0.0);
  for (int i = 0; i < kTheta; ++i) {
    const double th = (i + 0.5) / kTheta * kPi / 2;
    for (int j = 0; j < kPhi; ++j) {
      const double ph = (j + 0.5) / kPhi * 2 * kPi;
      const glm::vec3 w(static_cast<float>(std::sin(th) * std::cos(ph)), static_cast<float>(std::cos(th)),
                        static_cast<float>(std::sin(th) * std::sin(ph)));
      sum += glm::dvec3(sky.radiance(w)) * f(w) * (std::sin(th) * (kPi / 2 / kTheta) * (2 * kPi / kPhi));
    }
  }
  return sum;
}

// The sun's texels are light samples: a cosine path meets this sun with probability about 0.3%
// (its bilinear footprint x cos / pi), so 64 paths alone see it in one estimate of five and read
// the dim sky's 2% of the light otherwise; with a sky sample each they give the irradiance within
// a few percent, and a probe's SH its projection.
TEST(BakerSky, SunTexelsAreSampledAsLights) {
  const baker::Sky sky = sun_sky();
  baker::Scene scene;
  test::add_ground(scene, 1000.0f, glm::vec3(0.0f));  // black: no bounce
  auto tr = baker::Tracer::create(scene, sky, baker::LightSources::kSky);
  ASSERT_TRUE(tr.ok());
  const glm::dvec3 want = hemisphere_integral(sky, [](const glm::vec3& w) { return static_cast<double>(w.y); });
  double worst = 0.0;
  for (std::uint64_t stream = 1; stream <= 8; ++stream) {
    const glm::vec3 e = tr->irradiance({0, 0, 0}, {0, 1, 0}, 64, 0, stream);
    worst = std::max(worst, std::abs(static_cast<double>(e.x) / want.x - 1.0));
  }
  std::printf("sun sky, 64 paths: worst of 8 streams %.2f%% off the quadrature %.3f\n", 100.0 * worst, want.x);
  EXPECT_LT(worst, 0.06);
  // A probe 1 m above the black ground: band 0 and band 1 (y) of its radiance.
  const baker::ProbeTrace t = tr->trace_probe({0, 1, 0}, 256, 0, 9);
  const double y00 = 0.28209479177387814, y1 = codec::sh3_basis({0, 1, 0}).c[1];
  const glm::dvec3 c0 = hemisphere_integral(sky, [&](const glm::vec3&) { return y00; });
  const glm::dvec3 c1 = hemisphere_integral(sky, [&](const glm::vec3& w) { return y1 * static_cast<double>(w.y); });
  EXPECT_NEAR(t.radiance.c[0].x, c0.x, 0.02 * c0.x);
  EXPECT_NEAR(t.radiance.c[1].x, c1.x, 0.02 * std::abs(c1.x));
  // At a bounce: 1 m over a grey ground of albedo 0.5, facing down, a point sees only the ground,
  // lit everywhere by E: its irradiance is 0.5 E (one bounce; the sky is black below the horizon).
  baker::Scene grey;
  test::add_ground(grey, 1000.0f, glm::vec3(0.5f));
  auto tg = baker::Tracer::create(grey, sky, baker::LightSources::kSky);
  ASSERT_TRUE(tg.ok());
  const glm::vec3 down = tg->irradiance({0, 1, 0}, {0, -1, 0}, 4096, 1, 10);
  std::printf("sun sky, one bounce off the ground: %.3f, closed form %.3f\n", down.x, 0.5 * want.x);
  EXPECT_NEAR(down.x, 0.5 * want.x, 0.02 * 0.5 * want.x);
}

}  // namespace
