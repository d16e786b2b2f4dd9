// The probe record's irradiance error metric (spec/records/probe_sh.md, "Error metric").
#include <algorithm>
#include <array>
#include <cmath>

#include <overcast/codec/probe_record.hpp>

namespace overcast::codec {
namespace {

constexpr int kNormals = 1024;

// A spherical Fibonacci set, computed here rather than through sf_direction() so that the
// metric does not move when the occlusion record's mapping does.
struct NormalSet {
  std::array<glm::vec3, kNormals> n{};
  NormalSet() {
    const double golden = 0.5 * (1.0 + std::sqrt(5.0));
    for (int i = 0; i < kNormals; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / kNormals;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double f = i * golden;
      const double phi = 2.0 * 3.14159265358979323846 * (f - std::floor(f));
      n[i] = glm::vec3(static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)),
                       static_cast<float>(z));
    }
  }
};

const NormalSet& normals() {
  static const NormalSet set;
  return set;
}

}  // namespace

ProbeShError probe_sh_irradiance_error(const Sh3Rgb& reference, const Sh3Rgb& test) {
  const NormalSet& set = normals();
  float peak = 0.0f;
  for (const glm::vec3& n : set.n) {
    const glm::vec3 e = sh3_irradiance(reference, n);
    peak = std::max({peak, e.x, e.y, e.z});
  }
  const float scale = peak > 0.0f ? 1.0f / peak : 1.0f;
  double sum = 0.0;
  float worst = 0.0f;
  for (const glm::vec3& n : set.n) {
    const glm::vec3 d = sh3_irradiance(test, n) - sh3_irradiance(reference, n);
    for (int ch = 0; ch < 3; ++ch) {
      const float err = std::abs(d[ch]) * scale;
      sum += static_cast<double>(err);
      worst = std::max(worst, std::isnan(err) ? INFINITY : err);
    }
  }
  return {static_cast<float>(sum / (3.0 * kNormals)), worst};
}

}  // namespace overcast::codec
