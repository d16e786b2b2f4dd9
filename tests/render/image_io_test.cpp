// The image writers and readers: EXR exact, PNG tonemapped, bad paths refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <overcast/render/image_io.hpp>

namespace overcast::render {
namespace {

std::string tmp_dir() {
  // One folder per process: ctest runs each test in its own process, in parallel.
  const auto d = std::filesystem::path(OVERCAST_BINARY_DIR) / "tests" / "render" / ("io_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

Image gradient(std::uint32_t w, std::uint32_t h) {
  Image img;
  img.width = w;
  img.height = h;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) img.rgba.insert(img.rgba.end(), {0.01f * x, 100.0f * y, 1e-4f, (x + y) % 2 * 1.0f});
  return img;
}

TEST(ImageIo, ExrRoundTripIsExactFloat) {
  const Image img = gradient(17, 9);
  const std::string path = tmp_dir() + "/g.exr";
  ASSERT_TRUE(write_image(path, img).ok());
  auto back = read_exr(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->width, 17u);
  EXPECT_EQ(back->height, 9u);
  EXPECT_EQ(back->rgba, img.rgba);
}

TEST(ImageIo, TonemapIsSrgbOfReinhard) {
  EXPECT_EQ(tonemap_srgb8(0.0f), 0);
  EXPECT_EQ(tonemap_srgb8(-1.0f), 0);
  EXPECT_EQ(tonemap_srgb8(std::nanf("")), 0);
  EXPECT_EQ(tonemap_srgb8(INFINITY), 255);
  // x = 1 -> 0.5 after Reinhard -> sRGB 0.7354 -> 188.
  EXPECT_EQ(tonemap_srgb8(1.0f), 188);
  // Linear segment: 0.001 -> 0.000999 -> 12.92 * 0.000999 * 255 = 3.29 -> 3.
  EXPECT_EQ(tonemap_srgb8(0.001f), 3);
  EXPECT_EQ(tonemap_srgb8(0.5f, 2.0f), tonemap_srgb8(1.0f));
  for (float x = 0.0f; x < 50.0f; x += 0.37f)  // NOLINT(clang-analyzer-security.FloatLoopCounter): the accumulated 0.37 steps are the sampled values
    EXPECT_LE(tonemap_srgb8(x), tonemap_srgb8(x + 0.37f));
}

TEST(ImageIo, PngInMemoryIsTheFilesBytes) {
  const Image img = gradient(8, 4);
  const std::string path = tmp_dir() + "/same.png";
  ASSERT_TRUE(write_png(path, img, 2.0f).ok());
  std::ifstream f(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto mem = encode_png(img, 2.0f);
  ASSERT_TRUE(mem.ok()) << mem.error().message;
  ASSERT_EQ(mem->size(), file.size());
  EXPECT_EQ(std::memcmp(mem->data(), file.data(), file.size()), 0);
  // The same pixels through encode_png_rgba8 give the same bytes; bad sizes are refused.
  const auto px = tonemap_image(img, 2.0f);
  auto raw = encode_png_rgba8(img.width, img.height, px);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(*raw, *mem);
  EXPECT_EQ(encode_png_rgba8(0, 4, {}).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png_rgba8(8, 3, px).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png(Image{}).error().code, ErrorCode::kInvalidArgument);
}

TEST(ImageIo, PngIsWrittenAndBadPathsAreErrors) {
  const Image img = gradient(8, 4);
  const std::string path = tmp_dir() + "/g.png";
  ASSERT_TRUE(write_image(path, img).ok());
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  auto bad = write_image(tmp_dir() + "/no/such/dir/x.png", img);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kIo);
  EXPECT_NE(bad.error().message.find("x.png"), std::string::npos);
  EXPECT_EQ(write_image(tmp_dir() + "/x.tiff", img).error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(write_exr(tmp_dir() + "/no/such/dir/x.exr", img).ok());
  EXPECT_FALSE(read_exr(path).ok());  // a PNG is not an EXR: error, no crash
  // No temporary files left behind by failures or successes.
  for (const auto& e : std::filesystem::directory_iterator(tmp_dir()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

}  // namespace
}  // namespace overcast::render
