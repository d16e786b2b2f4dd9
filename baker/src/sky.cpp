#include "overcast/baker/sky.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <span>
#include <sstream>
#include <stdexcept>

#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfRgbaFile.h>

namespace overcast::baker {

using format::Error;
using format::ErrorCode;
using format::Result;

namespace {
constexpr float kPiF = 3.14159265358979323846f;

bool parse_floats(const std::string& text, std::vector<float>& out) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const float v = std::strtof(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    out.push_back(v);
  }
  return true;
}
}  // namespace

Sky Sky::uniform(const glm::vec3& radiance) {
  Sky s;
  s.kind_ = Kind::kUniform;
  s.uniform_ = radiance;
  std::ostringstream d;
  d << "uniform:" << radiance.x << ',' << radiance.y << ',' << radiance.z;
  s.description_ = d.str();
  return s;
}

Sky Sky::cie_overcast(float zenith_radiance) {
  Sky s;
  s.kind_ = Kind::kCieOvercast;
  s.zenith_ = zenith_radiance;
  std::ostringstream d;
  d << "cie-overcast:" << zenith_radiance;
  s.description_ = d.str();
  return s;
}

Sky Sky::environment(int width, int height, std::vector<glm::vec3> texels) {
  Sky s;
  s.kind_ = Kind::kEnvironment;
  s.width_ = std::max(width, 1);
  s.height_ = std::max(height, 1);
  texels.resize(static_cast<std::size_t>(s.width_) * static_cast<std::size_t>(s.height_), glm::vec3(0.0f));
  s.texels_ = std::make_shared<const std::vector<glm::vec3>>(std::move(texels));
  s.description_ = "environment";
  return s;
}

Result<Sky> Sky::parse(const std::string& spec) {
  auto bad = [&](const std::string& why) { return Error{ErrorCode::kInvalidArgument, 0, "sky '" + spec + "': " + why}; };
  if (spec.rfind("uniform:", 0) == 0) {
    std::vector<float> v;
    if (!parse_floats(spec.substr(8), v) || (v.size() != 1 && v.size() != 3)) return bad("expected uniform:R,G,B");
    if (v.size() == 1) v = {v[0], v[0], v[0]};
    if (v[0] < 0 || v[1] < 0 || v[2] < 0) return bad("radiance must be >= 0");
    return uniform({v[0], v[1], v[2]});
  }
  if (spec.rfind("cie-overcast", 0) == 0) {
    if (spec == "cie-overcast") return cie_overcast(1.0f);
    if (spec.size() < 13 || spec[12] != ':') return bad("expected cie-overcast:LZ");
    std::vector<float> v;
    if (!parse_floats(spec.substr(13), v) || v.size() != 1) return bad("expected cie-overcast:LZ");
    if (v[0] < 0) return bad("zenith radiance must be >= 0");
    return cie_overcast(v[0]);
  }
  return load_exr(spec);
}

namespace {

/// OpenEXR reads a sky through this: caller memory, bounds-checked (a read past the end throws,
/// as a truncated file does for OpenEXR's own file stream).
class MemoryIStream final : public Imf::IStream {
 public:
  MemoryIStream(std::span<const std::byte> bytes, const std::string& name) : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || static_cast<std::uint64_t>(n) > bytes_.size() - pos_) {
      throw std::runtime_error("unexpected end of file");
    }
    std::memcpy(c, bytes_.data() + pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::uint64_t>(n);
    return pos_ < bytes_.size();
  }
  std::uint64_t tellg() override { return pos_; }
  void seekg(std::uint64_t pos) override {
    if (pos > bytes_.size()) throw std::runtime_error("seek past the end of the file");
    pos_ = pos;
  }
  void clear() override {}

 private:
  std::span<const std::byte> bytes_;
  std::uint64_t pos_ = 0;
};

// The largest sky accepted, per axis and in texels: a 32k x 16k lat-long map fits; bigger
// header values are a damaged or hostile file.
constexpr long long kMaxSkyAxis = 1 << 16;
constexpr long long kMaxSkyTexels = 1ll << 28;
// Rows decoded per readPixels call: the half-float staging buffer holds this many rows, so memory
// grows with the pixels the file actually delivers, not with what its header claims.
constexpr long long kSkyRowsPerRead = 64;

}  // namespace

Result<Sky> Sky::load_exr(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, 0, path + ": cannot open sky file"};
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{ErrorCode::kIo, 0, path + ": cannot read sky file"};
  Result<Sky> sky = load_exr_memory(std::as_bytes(std::span<const char>(bytes)), path);
  return sky;
}

Result<Sky> Sky::load_exr_memory(std::span<const std::byte> bytes, const std::string& name) {
  const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (bytes.size() < 4 || std::memcmp(bytes.data(), exr_magic, 4) != 0) {
    return Error{ErrorCode::kInvalidArgument, 0, name + ": sky file is not an OpenEXR image (bad magic number)"};
  }
  try {
    MemoryIStream stream(bytes, name);
    Imf::RgbaInputFile file(stream);
    const Imath::Box2i dw = file.dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > kMaxSkyAxis || h > kMaxSkyAxis || w * h > kMaxSkyTexels) {
      return Error{ErrorCode::kInvalidArgument, 0,
                   name + ": sky image has an unusable size (" + std::to_string(w) + " x " + std::to_string(h) +
                       "; at most " + std::to_string(kMaxSkyAxis) + " per axis)"};
    }
    std::vector<glm::vec3> texels;
    std::vector<Imf::Rgba> rows;
    for (long long y0 = 0; y0 < h; y0 += kSkyRowsPerRead) {
      const long long n = std::min(kSkyRowsPerRead, h - y0);
      rows.assign(static_cast<std::size_t>(n * w), Imf::Rgba(0.0f, 0.0f, 0.0f, 0.0f));
      // OpenEXR addresses the frame buffer by absolute pixel coordinates: its base is where pixel
      // (0, 0) would be, so that pixel (dw.min.x, dw.min.y + y0) lands on rows[0]. That base may
      // lie far outside rows (data windows can start anywhere), so it is computed as an address,
      // not by pointer arithmetic on rows.
      const long long shift = -(static_cast<long long>(dw.min.x) + (dw.min.y + y0) * w);
      const auto base = reinterpret_cast<std::uintptr_t>(rows.data()) +
                        static_cast<std::uintptr_t>(shift) * sizeof(Imf::Rgba);
      file.setFrameBuffer(reinterpret_cast<Imf::Rgba*>(base), 1, static_cast<std::size_t>(w));
      file.readPixels(static_cast<int>(dw.min.y + y0), static_cast<int>(dw.min.y + y0 + n - 1));
      for (long long y = 0; y < n; ++y) {
        for (long long x = 0; x < w; ++x) {
          const Imf::Rgba& p = rows[static_cast<std::size_t>(y * w + x)];
          glm::vec3 c(static_cast<float>(p.r), static_cast<float>(p.g), static_cast<float>(p.b));
          if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || c.x < 0 || c.y < 0 || c.z < 0) {
            return Error{ErrorCode::kInvalidArgument, 0,
                         name + ": sky pixel (" + std::to_string(x) + ", " + std::to_string(y0 + y) +
                             ") is negative or not finite"};
          }
          texels.push_back(c);
        }
      }
    }
    Sky s = environment(static_cast<int>(w), static_cast<int>(h), std::move(texels));
    s.description_ = name;
    return s;
  } catch (const std::exception& e) {
    return Error{ErrorCode::kInvalidArgument, 0, name + ": cannot read OpenEXR sky: " + e.what()};
  }
}

glm::vec3 Sky::radiance(const glm::vec3& dir) const {
  switch (kind_) {
    case Kind::kUniform: return uniform_;
    case Kind::kCieOvercast: {
      const float cos_theta = dir.y;
      if (cos_theta < 0.0f) return glm::vec3(0.0f);
      return glm::vec3(zenith_ * (1.0f + 2.0f * cos_theta) / 3.0f);
    }
    case Kind::kEnvironment: {
      const float u = 0.5f + std::atan2(dir.x, -dir.z) / (2.0f * kPiF);
      const float v = std::acos(std::clamp(dir.y, -1.0f, 1.0f)) / kPiF;
      // Bilinear between texel centres, wrapping in u and clamping in v.
      const float fx = u * static_cast<float>(width_) - 0.5f;
      const float fy = std::clamp(v * static_cast<float>(height_) - 0.5f, 0.0f, static_cast<float>(height_ - 1));
      const float x0f = std::floor(fx), y0f = std::floor(fy);
      const float tx = fx - x0f, ty = fy - y0f;
      auto wrap = [&](int x) { return ((x % width_) + width_) % width_; };
      const int x0 = wrap(static_cast<int>(x0f)), x1 = wrap(static_cast<int>(x0f) + 1);
      const int y0 = static_cast<int>(y0f), y1 = std::min(y0 + 1, height_ - 1);
      const auto& t = *texels_;
      auto at = [&](int x, int y) { return t[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)]; };
      return (at(x0, y0) * (1.0f - tx) + at(x1, y0) * tx) * (1.0f - ty) + (at(x0, y1) * (1.0f - tx) + at(x1, y1) * tx) * ty;
    }
  }
  return glm::vec3(0.0f);
}

}  // namespace overcast::baker
