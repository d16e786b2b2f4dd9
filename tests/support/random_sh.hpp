// Random inputs of the SH tests: unit directions and SH3 coefficient sets from normal draws,
// deterministic per seed.
#pragma once

#include <cmath>
#include <random>

#include <overcast/codec/sh.hpp>

namespace overcast::test {

/// A uniform random unit vector: three normal draws, normalised.
inline glm::vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  glm::vec3 v(g(rng), g(rng), g(rng));
  return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

/// One channel of SH3, every coefficient a standard normal draw.
inline codec::Sh3 random_sh(std::mt19937& rng) {
  std::normal_distribution<float> g;
  codec::Sh3 f;
  for (float& c : f.c) c = g(rng);
  return f;
}

/// RGB SH3 with standard normal coefficients and 4 added to the DC term of each channel (mostly
/// positive, with a random direction of strongest light).
inline codec::Sh3Rgb random_rgb(std::mt19937& rng) {
  std::normal_distribution<float> g;
  codec::Sh3Rgb f;
  for (auto& c : f.c) c = glm::vec3(g(rng), g(rng), g(rng));
  f.c[0] += glm::vec3(4.0f);
  return f;
}

}  // namespace overcast::test
