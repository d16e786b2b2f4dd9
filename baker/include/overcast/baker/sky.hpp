// Sky models: the radiance a ray that leaves the scene picks up.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// Radiance (linear RGB, W sr^-1 m^-2 up to the scene's exposure scale) arriving from direction
/// `dir` (unit, towards the sky) for rays that escape the scene.
///
///  - uniform:R,G,B    the same radiance from every direction, below the horizon too.
///  - cie-overcast:LZ  CIE standard overcast sky, L(theta) = LZ (1 + 2 cos theta) / 3 with theta
///                     from the zenith (+Y); zero below the horizon (there is no implicit
///                     ground: geometry must be there to be lit or to reflect light).
///  - FILE.exr         latitude-longitude HDR environment covering the whole sphere. Orientation:
///                     row 0 is the zenith (+Y), the last row the nadir, v = theta / pi; the centre
///                     column looks towards -Z, u = 0.75 towards +X, u = 0.25 towards -X and the
///                     left/right edges towards +Z, i.e. u = 0.5 + atan2(x, -z) / (2 pi).
///                     Sampled bilinearly; R, G, B channels (A ignored).
/// Light samples of an environment sky choose among this many cells along u (half as many along
/// v), whatever the map's size: 512 x 256 cells, 512 KiB of weights.
inline constexpr int kSkyCellsMax = 512;

class Sky {
 public:
  enum class Kind { kUniform, kCieOvercast, kEnvironment };

  static Sky uniform(const glm::vec3& radiance);
  static Sky cie_overcast(float zenith_radiance);
  /// From lat-long texels (row-major, width*height, orientation as above). width, height >= 1.
  static Sky environment(int width, int height, std::vector<glm::vec3> texels);

  /// Parses "uniform:R,G,B", "cie-overcast:LZ" or a path to an OpenEXR file. Errors name the
  /// argument or the file and the problem (not an EXR file, unreadable, negative or NaN values).
  static Result<Sky> parse(const std::string& spec);
  /// Reads an OpenEXR lat-long map.
  static Result<Sky> load_exr(const std::string& path);
  /// The same from the file's bytes in memory; `name` stands for the file in errors and is the
  /// description. Any bytes give a Sky or an error, never a crash; at most 65536 texels per axis
  /// and 2^28 in all, and memory grows with the rows the file actually holds (2^18 texels at a time).
  static Result<Sky> load_exr_memory(std::span<const std::byte> bytes, const std::string& name);

  glm::vec3 radiance(const glm::vec3& dir) const;
  /// Where a direction falls on the lat-long map, u and v in [0, 1] (orientation as above).
  static glm::vec2 lat_long_uv(const glm::vec3& dir);

  /// Environment skies only (empty otherwise): the grid of cells light samples choose from
  /// (spec/lighting.md 12.2), kSkyCellsMax x kSkyCellsMax / 2; `weights` (row-major, width x
  /// height) is the largest channel of each cell's mean radiance() (the tracer weighs it by the
  /// cell's solid angle). All zero for a black sky.
  struct Cells {
    int width = 0, height = 0;
    std::vector<float> weights;
  };
  Cells sampling_cells() const;
  /// Most bytes a tracer's light samples of this sky hold at once (the cells, their
  /// distributions): 0 for the analytic skies.
  std::size_t sampling_bytes() const;

  Kind kind() const { return kind_; }
  /// The spec it was made from, for the bake metadata ("uniform:1,1,1", "file.exr", ...).
  const std::string& description() const { return description_; }
  /// Bytes the environment texels hold (0 for the analytic skies).
  std::size_t texel_bytes() const { return texels_ ? texels_->capacity() * sizeof(glm::vec3) : 0; }

 private:
  Kind kind_ = Kind::kCieOvercast;
  glm::vec3 uniform_{1.0f};
  float zenith_ = 1.0f;
  int width_ = 0;
  int height_ = 0;
  std::shared_ptr<const std::vector<glm::vec3>> texels_;
  std::string description_ = "cie-overcast:1";
};

}  // namespace overcast::baker
