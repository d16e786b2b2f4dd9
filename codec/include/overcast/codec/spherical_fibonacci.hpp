// Spherical Fibonacci point sets (Keinert et al. 2015): index <-> unit direction, any N < 2^24.
// The mapping is pinned in spec/records/spherical_fibonacci.md; the occlusion record stores its
// primary axis as an index of this set.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

namespace overcast::codec {

inline constexpr std::uint32_t kSfMaxPoints = 1u << 24;

/// Point i of n (0 <= i < n < 2^24), z axis as the pole: cos theta = 1 - (2i + 1) / n,
/// phi = 2 pi frac(i * golden ratio). Computed in double, rounded to float at the end.
/// Out-of-range arguments are clamped (n to [1, 2^24 - 1], i to n - 1), never undefined.
glm::vec3 sf_direction(std::uint32_t i, std::uint32_t n);
/// The same point in double precision (for oracles and for encoders that compare distances).
void sf_direction_d(std::uint32_t i, std::uint32_t n, double out[3]);
/// Index of the point nearest (Euclidean, equivalently angular) to direction d, in constant
/// time: no tables, a bounded number of candidates. d need not be normalized; a zero or
/// non-finite d returns 0. n is clamped as in sf_direction.
std::uint32_t sf_index(const glm::vec3& d, std::uint32_t n);

}  // namespace overcast::codec
