#include <overcast/baker/sky.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfRgbaFile.h>

namespace overcast::baker {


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
  auto bad = [&](const std::string& why) { return Error{ErrorCode::kInvalidArgument, "sky '" + spec + "': " + why}; };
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
  if (spec == "uniform") return bad("expected uniform:R,G,B");
  // Anything else is an EXR file; a name that is neither an .exr nor a file there is a mistyped
  // kind ("overcast"), not a missing file.
  const std::size_t dot = spec.find_last_of('.');
  std::string ext = dot == std::string::npos ? std::string() : spec.substr(dot);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  std::error_code ec;
  if (ext != ".exr" && !std::filesystem::exists(spec, ec)) {
    return bad(std::string("neither a sky kind (uniform:R,G,B, cie-overcast, cie-overcast:LZ) nor an .exr file") +
               (spec.find("overcast") != std::string::npos ? " (the overcast sky is cie-overcast)" : ""));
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
// Texels decoded per readPixels call (whole rows, at least one): the half-float staging buffer
// holds this many (2 MiB), so memory grows with the pixels the file actually delivers, not with
// what its header claims.
constexpr long long kSkyTexelsPerRead = 1ll << 18;

std::string size_problem(long long w, long long h) {
  if (w > 0 && h > 0 && w <= kMaxSkyAxis && h <= kMaxSkyAxis && w * h <= kMaxSkyTexels) return "";
  return "sky image has an unusable size (" + std::to_string(w) + " x " + std::to_string(h) + "; at most " +
         std::to_string(kMaxSkyAxis) + " per axis)";
}

/// Checks of the raw OpenEXR header (openexr.com, "OpenEXR File Layout") done before OpenEXR
/// reads it: OpenEXR 3.1 allocates what the header declares before it reads the bytes (a string
/// attribute claiming 1.6 GB in a 242-byte file; an offset table sized by the data window), so
/// every declared size is compared with the bytes the file holds first. Returns "" when the header
/// is fit to be handed to OpenEXR, which then checks the rest.
std::string exr_header_problem(std::span<const std::byte> f) {
  auto u8 = [&](std::size_t at) { return std::to_integer<std::uint32_t>(f[at]); };
  auto u32 = [&](std::size_t at) { return u8(at) | u8(at + 1) << 8 | u8(at + 2) << 16 | u8(at + 3) << 24; };
  auto i32 = [&](std::size_t at) { return static_cast<std::int32_t>(u32(at)); };
  if (f.size() < 8) return "the OpenEXR header is truncated";
  const std::uint32_t version = u32(4);
  if ((version & 0xFFu) != 2) return "OpenEXR file format version " + std::to_string(version & 0xFFu) + " is not supported";
  if ((version & 0x1800u) != 0) return "multi-part and deep OpenEXR files are not supported as skies";
  const bool tiled = (version & 0x200u) != 0;
  const std::size_t max_name = (version & 0x400u) != 0 ? 255 : 31;
  std::size_t pos = 8;
  // A NUL-terminated name of at most max_name characters at pos.
  auto read_name = [&](std::string& out) {
    for (std::size_t i = 0; i <= max_name && pos + i < f.size(); ++i) {
      if (u8(pos + i) == 0) {
        out.assign(reinterpret_cast<const char*>(f.data() + pos), i);
        pos += i + 1;
        return true;
      }
    }
    return false;
  };
  bool have_window = false, have_tiles = false;
  long long w = 0, h = 0;
  int compression = -1;
  std::uint32_t tile_x = 0, tile_y = 0;
  while (true) {
    if (pos >= f.size()) return "the OpenEXR header is truncated";
    if (u8(pos) == 0) {  // the header's terminating NUL
      ++pos;
      break;
    }
    std::string attr, type;
    if (!read_name(attr) || !read_name(type) || f.size() - pos < 4) {
      return "the OpenEXR header is truncated or an attribute name is too long";
    }
    const std::int32_t size = i32(pos);
    pos += 4;
    if (size < 0 || static_cast<std::uint64_t>(size) > f.size() - pos) {
      return "OpenEXR attribute '" + attr + "' claims " + std::to_string(size) + " bytes, more than the file holds";
    }
    const std::size_t end = pos + static_cast<std::size_t>(size);
    if (attr == "dataWindow" && type == "box2i" && size == 16) {
      have_window = true;
      w = static_cast<long long>(i32(pos + 8)) - i32(pos) + 1;
      h = static_cast<long long>(i32(pos + 12)) - i32(pos + 4) + 1;
    } else if (attr == "compression" && type == "compression" && size == 1) {
      compression = static_cast<int>(u8(pos));
    } else if (attr == "tiles" && type == "tiledesc" && size == 9) {
      have_tiles = true;
      tile_x = u32(pos);
      tile_y = u32(pos + 4);
    } else if (type == "preview") {  // width, height, then 4 bytes per pixel
      if (size < 8 || std::uint64_t{u32(pos)} * u32(pos + 4) * 4 + 8 != static_cast<std::uint64_t>(size)) {
        return "OpenEXR preview image '" + attr + "' does not match its attribute size";
      }
    } else if (type == "stringvector") {  // (length, bytes) pairs
      for (std::size_t p = pos; p < end;) {
        if (end - p < 4 || i32(p) < 0 || static_cast<std::size_t>(i32(p)) > end - p - 4) {
          return "OpenEXR attribute '" + attr + "' holds a string longer than the attribute";
        }
        p += 4 + static_cast<std::size_t>(i32(p));
      }
    }
    pos = end;
  }
  if (!have_window) return "";  // OpenEXR refuses it
  if (std::string p = size_problem(w, h); !p.empty()) return p;
  // Every chunk (a block of scanlines, or a tile) has an 8-byte entry in the offset table after
  // the header: a file that cannot hold the table is truncated. Level 0 alone (tiles) and the
  // largest block (an unknown compression) keep this a lower bound.
  std::uint64_t chunks = 0;
  if (tiled) {
    if (!have_tiles || tile_x == 0 || tile_y == 0) return "the tiled OpenEXR file has no usable tile description";
    chunks = ((static_cast<std::uint64_t>(w) + tile_x - 1) / tile_x) * ((static_cast<std::uint64_t>(h) + tile_y - 1) / tile_y);
  } else {
    static constexpr int kLinesPerChunk[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};  // NO .. DWAB
    const int lines = compression >= 0 && compression < 10 ? kLinesPerChunk[compression] : 256;
    chunks = (static_cast<std::uint64_t>(h) + static_cast<std::uint64_t>(lines) - 1) / static_cast<std::uint64_t>(lines);
  }
  if (chunks > (f.size() - pos) / 8) {
    return "the OpenEXR offset table (" + std::to_string(chunks) + " chunks) runs past the end of the file (truncated)";
  }
  return "";
}

}  // namespace

Result<Sky> Sky::load_exr(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, path + ": cannot open sky file"};
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{ErrorCode::kIo, path + ": cannot read sky file"};
  Result<Sky> sky = load_exr_memory(std::as_bytes(std::span<const char>(bytes)), path);
  return sky;
}

Result<Sky> Sky::load_exr_memory(std::span<const std::byte> bytes, const std::string& name) {
  const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (bytes.size() < 4 || std::memcmp(bytes.data(), exr_magic, 4) != 0) {
    return Error{ErrorCode::kBadInput, name + ": sky file is not an OpenEXR image (bad magic number)"};
  }
  if (const std::string problem = exr_header_problem(bytes); !problem.empty()) {
    return Error{ErrorCode::kBadInput, name + ": " + problem};
  }
  try {
    MemoryIStream stream(bytes, name);
    Imf::RgbaInputFile file(stream);
    const Imath::Box2i dw = file.dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (const std::string problem = size_problem(w, h); !problem.empty()) {
      return Error{ErrorCode::kBadInput, name + ": " + problem};
    }
    std::vector<glm::vec3> texels;
    std::vector<Imf::Rgba> rows;
    const long long rows_per_read = std::max(1ll, kSkyTexelsPerRead / w);
    for (long long y0 = 0; y0 < h; y0 += rows_per_read) {
      const long long n = std::min(rows_per_read, h - y0);
      rows.assign(static_cast<std::size_t>(n * w), Imf::Rgba(0.0f, 0.0f, 0.0f, 0.0f));
      // OpenEXR addresses the frame buffer by absolute pixel coordinates: its base is where pixel
      // (0, 0) would be, so that pixel (dw.min.x, dw.min.y + y0) lands on rows[0]. That base may
      // lie far outside rows (data windows can start anywhere), so it is computed as an address,
      // not by pointer arithmetic on rows.
      const long long shift = -(static_cast<long long>(dw.min.x) + (dw.min.y + y0) * w);
      const auto base = reinterpret_cast<std::uintptr_t>(rows.data()) +
                        static_cast<std::uintptr_t>(shift) * sizeof(Imf::Rgba);
      // NOLINTNEXTLINE(performance-no-int-to-ptr): OpenEXR's frame buffer base may lie outside the rows (see above)
      file.setFrameBuffer(reinterpret_cast<Imf::Rgba*>(base), 1, static_cast<std::size_t>(w));
      file.readPixels(static_cast<int>(dw.min.y + y0), static_cast<int>(dw.min.y + y0 + n - 1));
      for (long long y = 0; y < n; ++y) {
        for (long long x = 0; x < w; ++x) {
          const Imf::Rgba& p = rows[static_cast<std::size_t>(y * w + x)];
          glm::vec3 c(static_cast<float>(p.r), static_cast<float>(p.g), static_cast<float>(p.b));
          if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || c.x < 0 || c.y < 0 || c.z < 0) {
            return Error{ErrorCode::kBadInput,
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
    return Error{ErrorCode::kBadInput, name + ": cannot read OpenEXR sky: " + e.what()};
  }
}

glm::vec2 Sky::lat_long_uv(const glm::vec3& dir) {
  return {0.5f + std::atan2(dir.x, -dir.z) / (2.0f * kPiF), std::acos(std::clamp(dir.y, -1.0f, 1.0f)) / kPiF};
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
      const glm::vec2 uv = lat_long_uv(dir);
      const float u = uv.x, v = uv.y;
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

std::size_t Sky::sampling_bytes() const {
  if (kind_ != Kind::kEnvironment || !texels_ || width_ < 1 || height_ < 1) return 0;
  const auto cells = static_cast<std::size_t>(kSkyCellsMax) * static_cast<std::size_t>(kSkyCellsMax / 2);
  // weights and counts while the cells are made; the tracer's column CDFs and densities; row CDF
  return cells * 4 * sizeof(float) + static_cast<std::size_t>(kSkyCellsMax / 2) * sizeof(double);
}

Sky::Cells Sky::sampling_cells() const {
  Cells c;
  if (kind_ != Kind::kEnvironment || !texels_ || width_ < 1 || height_ < 1) return c;
  c.width = kSkyCellsMax;
  c.height = kSkyCellsMax / 2;
  c.weights.assign(static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height), 0.0f);
  // Each cell's weight is the largest channel of the mean over it of radiance() (bilinear between
  // texel centres). A map at least as wide as the grid: each cell averages the means of its
  // texels, each of which is 9/16 of the texel, 3/32 of each edge neighbour and 1/64 of each
  // corner one (wrapped in u, clamped in v). A smaller map: the mean of 4 x 4 points of the cell,
  // so a one-texel sun spreads over the cells its bilinear footprint covers, in proportion.
  // Every cell where radiance() is not 0 gets a weight (up to the point rule for small maps).
  if (width_ >= c.width && height_ >= c.height) {
    const auto& t = *texels_;
    constexpr float kW[3] = {0.125f, 0.75f, 0.125f};
    std::vector<float> count(c.weights.size(), 0.0f);
    for (int y = 0; y < height_; ++y) {
      const int cy = static_cast<int>(static_cast<std::int64_t>(y) * c.height / height_);
      for (int x = 0; x < width_; ++x) {
        glm::vec3 mean(0.0f);
        for (int dy = -1; dy <= 1; ++dy) {
          const int yy = std::clamp(y + dy, 0, height_ - 1);
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = ((x + dx) % width_ + width_) % width_;
            mean += t[static_cast<std::size_t>(yy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(xx)] *
                    (kW[dy + 1] * kW[dx + 1]);
          }
        }
        const int cx = static_cast<int>(static_cast<std::int64_t>(x) * c.width / width_);
        const std::size_t k = static_cast<std::size_t>(cy) * static_cast<std::size_t>(c.width) + static_cast<std::size_t>(cx);
        c.weights[k] += std::max({mean.x, mean.y, mean.z, 0.0f});
        count[k] += 1.0f;
      }
    }
    for (std::size_t k = 0; k < c.weights.size(); ++k)
      if (count[k] > 0.0f) c.weights[k] /= count[k];
  } else {
    constexpr double kPi = 3.14159265358979323846;
    for (int cy = 0; cy < c.height; ++cy) {
      for (int cx = 0; cx < c.width; ++cx) {
        glm::vec3 mean(0.0f);
        for (int j = 0; j < 4; ++j) {
          const double th = kPi * (cy + (j + 0.5) / 4.0) / c.height;
          for (int i = 0; i < 4; ++i) {
            const double ph = 2.0 * kPi * ((cx + (i + 0.5) / 4.0) / c.width - 0.5);
            const glm::vec3 d(static_cast<float>(std::sin(th) * std::sin(ph)), static_cast<float>(std::cos(th)),
                              static_cast<float>(-std::sin(th) * std::cos(ph)));
            mean += radiance(d) * (1.0f / 16.0f);
          }
        }
        c.weights[static_cast<std::size_t>(cy) * static_cast<std::size_t>(c.width) + static_cast<std::size_t>(cx)] =
            std::max({mean.x, mean.y, mean.z, 0.0f});
      }
    }
  }
  return c;
}

}  // namespace overcast::baker
