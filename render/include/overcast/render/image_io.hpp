// Writing rendered images: OpenEXR (linear HDR, 32-bit float RGBA) and PNG (tonemapped, sRGB).
// Both are encoded in memory and written by format::write_file_atomic (temporary file in the
// destination folder, fsync, rename): a failed write leaves the old file or none.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <overcast/render/renderer.hpp>

namespace overcast::render {

/// Linear -> display: exposure scale, Reinhard x / (1 + x) per channel, then the sRGB transfer
/// curve, quantized to 8 bits with rounding. Non-finite and negative values map to 0.
std::uint8_t tonemap_srgb8(float linear, float exposure = 1.0f);

/// RGBA8 pixels of the tonemapped image (alpha = 255 * coverage).
std::vector<std::uint8_t> tonemap_image(const Image& image, float exposure = 1.0f);

/// PNG bytes of RGBA8 pixels (rows top to bottom), encoded in memory (for files and data: URIs).
/// kInvalidArgument when a side is 0 or above 8192 or the pixel count is not width x height x 4.
Result<std::vector<std::byte>> encode_png_rgba8(std::uint32_t width, std::uint32_t height,
                                               std::span<const std::uint8_t> rgba);
/// PNG bytes of the tonemapped image (tonemap_image), what write_png writes.
Result<std::vector<std::byte>> encode_png(const Image& image, float exposure = 1.0f);

Result<void> write_exr(const std::string& path, const Image& image);
Result<void> write_png(const std::string& path, const Image& image, float exposure = 1.0f);
/// By extension: ".exr" or ".png" (case-insensitive); kInvalidArgument otherwise.
Result<void> write_image(const std::string& path, const Image& image, float exposure = 1.0f);

/// Reads an EXR written by write_exr (tests, tools); RGBA float.
Result<Image> read_exr(const std::string& path);

}  // namespace overcast::render
