// Spherical Fibonacci point sets (Keinert et al. 2015): index <-> unit direction, any N < 2^24.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

namespace overcast::codec {

inline constexpr std::uint32_t kSfMaxPoints = 1u << 24;

/// Point i of n (0 <= i < n < 2^24), z axis as the pole: cos theta = 1 - (2i + 1) / n.
glm::vec3 sf_direction(std::uint32_t i, std::uint32_t n);
/// Index of the point nearest to unit direction d, in constant time.
std::uint32_t sf_index(const glm::vec3& d, std::uint32_t n);

}  // namespace overcast::codec
