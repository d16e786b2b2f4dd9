#include <overcast/render/image_io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <sstream>

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
// stb_image_write compiled here, static: no clash with another module's copy.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wsign-compare"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>
#pragma GCC diagnostic pop

#include <overcast/format/container.hpp>

namespace overcast::render {

namespace {

Error io_error(const std::string& path, const std::string& what) { return Error{ErrorCode::kIo, path + ": " + what}; }

// Every image goes through the format's atomic writer (temporary file in the destination folder,
// fsync, rename, folder fsync), encoded to memory first: the same code and the same injected-
// failure tests as every other output.
Result<void> commit(const std::string& path, std::span<const std::byte> bytes) {
  if (auto w = format::write_file_atomic(path, bytes); !w) return io_error(path, w.error().message);
  return {};
}

bool ends_with_ci(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

}  // namespace

std::uint8_t tonemap_srgb8(float linear, float exposure) {
  float x = linear * exposure;
  if (!(x > 0.0f)) return 0;  // also NaN
  if (std::isinf(x)) return 255;
  x = x / (1.0f + x);
  const float s = x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::clamp(std::lround(s * 255.0f), 0L, 255L));
}

std::vector<std::uint8_t> tonemap_image(const Image& image, float exposure) {
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  std::vector<std::uint8_t> out(n * 4);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < 3; ++c) out[i * 4 + c] = tonemap_srgb8(image.rgba[i * 4 + c], exposure);
    out[i * 4 + 3] = static_cast<std::uint8_t>(std::clamp(std::lround(image.rgba[i * 4 + 3] * 255.0f), 0L, 255L));
  }
  return out;
}

Result<std::vector<std::byte>> encode_png_rgba8(std::uint32_t width, std::uint32_t height,
                                               std::span<const std::uint8_t> rgba) {
  if (width == 0 || height == 0 || width > 8192 || height > 8192 ||
      rgba.size() != static_cast<std::size_t>(width) * height * 4)
    return Error{ErrorCode::kInvalidArgument, "image is empty or its pixel count is inconsistent"};
  std::vector<std::byte> png;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<std::byte>*>(context);
    const auto* b = static_cast<const std::byte*>(data);
    out->insert(out->end(), b, b + size);
  };
  if (stbi_write_png_to_func(append, &png, static_cast<int>(width), static_cast<int>(height), 4, rgba.data(),
                             static_cast<int>(width * 4)) == 0)
    return Error{ErrorCode::kIo, "cannot encode PNG"};
  return png;
}

Result<std::vector<std::byte>> encode_png(const Image& image, float exposure) {
  if (image.width == 0 || image.height == 0 || image.rgba.size() != std::size_t(image.width) * image.height * 4)
    return Error{ErrorCode::kInvalidArgument, "image is empty or its pixel count is inconsistent"};
  const std::vector<std::uint8_t> px = tonemap_image(image, exposure);
  return encode_png_rgba8(image.width, image.height, px);
}

Result<void> write_png(const std::string& path, const Image& image, float exposure) {
  auto png = encode_png(image, exposure);
  if (!png) {
    if (png.error().code == ErrorCode::kInvalidArgument) return Error{ErrorCode::kInvalidArgument, path + ": " + png.error().message};
    return io_error(path, png.error().message);
  }
  return commit(path, *png);
}

Result<void> write_exr(const std::string& path, const Image& image) {
  if (image.width == 0 || image.height == 0 || image.rgba.size() != std::size_t(image.width) * image.height * 4)
    return Error{ErrorCode::kInvalidArgument, path + ": image is empty or its pixel count is inconsistent"};
  std::string encoded;
  try {  // OpenEXR reports errors by exceptions; they stop here.
    Imf::Header header(static_cast<int>(image.width), static_cast<int>(image.height));
    const char* names[4] = {"R", "G", "B", "A"};
    for (const char* n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    Imf::StdOSStream stream;  // an OpenEXR stream over its own std::ostringstream
    {
      Imf::OutputFile file(stream, header);
      Imf::FrameBuffer fb;
      auto* base = const_cast<char*>(reinterpret_cast<const char*>(image.rgba.data()));
      for (std::size_t c = 0; c < 4; ++c)
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 4 * sizeof(float), 4 * sizeof(float) * image.width));
      file.setFrameBuffer(fb);
      file.writePixels(static_cast<int>(image.height));
    }  // the file's destructor writes the line offset table
    encoded = stream.str();
  } catch (const std::exception& e) {
    return io_error(path, std::string("cannot encode EXR: ") + e.what());
  }
  return commit(path, std::as_bytes(std::span(encoded.data(), encoded.size())));
}

Result<void> write_image(const std::string& path, const Image& image, float exposure) {
  if (ends_with_ci(path, ".exr")) return write_exr(path, image);
  if (ends_with_ci(path, ".png")) return write_png(path, image, exposure);
  return Error{ErrorCode::kInvalidArgument, path + ": output must end in .exr or .png"};
}

Result<Image> read_exr(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const long w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536) return io_error(path, "EXR data window out of range");
    Image img;
    img.width = static_cast<std::uint32_t>(w);
    img.height = static_cast<std::uint32_t>(h);
    img.rgba.assign(static_cast<std::size_t>(w * h * 4), 0.0f);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(img.rgba.data()) -
                 (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * w) * 16;
    const char* names[4] = {"R", "G", "B", "A"};
    for (std::size_t c = 0; c < 4; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 16, static_cast<std::size_t>(16 * w), 1, 1, c == 3 ? 1.0 : 0.0));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return img;
  } catch (const std::exception& e) {
    return io_error(path, std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace overcast::render
