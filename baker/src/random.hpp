// Small deterministic random streams: every probe and vertex gets its own, so results do not
// depend on which thread ran it or in which order.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

namespace overcast::baker::detail {

constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// PCG32 (O'Neill): 64-bit state, 32-bit output.
class Pcg32 {
 public:
  explicit Pcg32(std::uint64_t stream) {
    state_ = splitmix64(stream);
    inc_ = splitmix64(stream ^ 0xDA3E39CB94B95BDBull) | 1u;
    next();
  }
  std::uint32_t next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  /// Uniform in [0, 1).
  float uniform() { return static_cast<float>(next() >> 8) * (1.0f / 16777216.0f); }

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_ = 1;
};

/// Orthonormal basis (t, b) around unit n (Duff et al. 2017).
inline void basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

}  // namespace overcast::baker::detail
