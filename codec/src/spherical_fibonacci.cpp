#include <overcast/codec/spherical_fibonacci.hpp>

#include <algorithm>
#include <cmath>

namespace overcast::codec {
namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr double kPhi = 1.61803398874989484820;  // golden ratio
constexpr double kPhiMinus1 = 0.61803398874989484820;
constexpr double kSqrt5 = 2.23606797749978969641;

std::uint32_t clamp_n(std::uint32_t n) { return std::clamp<std::uint32_t>(n, 1u, kSfMaxPoints - 1u); }

// frac(a * b) without the cancellation of a*b - floor(a*b) computed in two roundings.
double madfrac(double a, double b) { return std::fma(a, b, -std::floor(a * b)); }

void point(std::uint32_t i, std::uint32_t n, double out[3]) {
  const double phi = 2.0 * kPiD * madfrac(static_cast<double>(i), kPhiMinus1);
  const double z = 1.0 - (2.0 * i + 1.0) / n;
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  out[0] = std::cos(phi) * s;
  out[1] = std::sin(phi) * s;
  out[2] = z;
}

}  // namespace

void sf_direction_d(std::uint32_t i, std::uint32_t n, double out[3]) {
  n = clamp_n(n);
  point(std::min(i, n - 1u), n, out);
}

glm::vec3 sf_direction(std::uint32_t i, std::uint32_t n) {
  double p[3];
  sf_direction_d(i, n, p);
  return {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
}

std::uint32_t sf_index(const glm::vec3& d, std::uint32_t n) {
  n = clamp_n(n);
  const double dx = static_cast<double>(d.x), dy = static_cast<double>(d.y), dz = static_cast<double>(d.z);
  const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(len > 0.0) || !std::isfinite(len)) return 0;
  const double p[3] = {dx / len, dy / len, dz / len};

  std::uint32_t best = 0;
  double best_dot = -2.0;
  const auto consider = [&](std::uint32_t i) {
    double q[3];
    point(i, n, q);
    const double dot = q[0] * p[0] + q[1] * p[1] + q[2] * p[2];
    // Ties (measure zero) go to the smaller index so the result is deterministic.
    if (dot > best_dot || (dot == best_dot && i < best)) {
      best_dot = dot;
      best = i;
    }
  };

  // Tiny sets: the lattice argument below needs a few points per zone; 32 dot products is
  // still constant time.
  if (n <= 32u) {
    for (std::uint32_t i = 0; i < n; ++i) consider(i);
    return best;
  }

  // Keinert et al. 2015, section 3.3: the points form a lattice in (phi, cos theta); the
  // Fibonacci zone k (from the local point density at this latitude) gives a reduced basis made
  // of two consecutive Fibonacci numbers, in which the query falls in one cell.
  const double phi = std::min(std::atan2(p[1], p[0]), kPiD);
  const double z = p[2];
  const double log_phi2 = std::log(kPhi * kPhi);
  const double k = std::max(
      2.0, std::floor(std::log(n * kPiD * kSqrt5 * std::max(1e-300, 1.0 - z * z)) / log_phi2));
  const double fk = std::pow(kPhi, k) / kSqrt5;
  const double f0 = std::round(fk);
  const double f1 = std::round(fk * kPhi);
  // Basis columns: the (phi, z) step of index increments f0 and f1, phi wrapped to its small
  // signed representative.
  const double b00 = 2.0 * kPiD * madfrac(f0 + 1.0, kPhiMinus1) - 2.0 * kPiD * kPhiMinus1;
  const double b01 = 2.0 * kPiD * madfrac(f1 + 1.0, kPhiMinus1) - 2.0 * kPiD * kPhiMinus1;
  const double b10 = -2.0 * f0 / n;
  const double b11 = -2.0 * f1 / n;
  const double det = b00 * b11 - b01 * b10;
  const double z0 = 1.0 - 1.0 / n;
  const double rz = z - z0;
  const double c0 = std::floor((b11 * phi - b01 * rz) / det);
  const double c1 = std::floor((-b10 * phi + b00 * rz) / det);

  // The nearest point is one of the cell's 4 corners (the paper's claim; in double precision it
  // agrees with brute force on every sample tested, spec/records/spherical_fibonacci.md).
  for (int s1 = 0; s1 <= 1; ++s1) {
    for (int s0 = 0; s0 <= 1; ++s0) {
      double cz = b10 * (c0 + s0) + b11 * (c1 + s1) + z0;
      // Reflect corners that fall beyond a pole back onto the sphere.
      cz = std::clamp(cz, -1.0, 1.0) * 2.0 - cz;
      const double fi = std::floor(n * 0.5 - cz * n * 0.5);
      if (!(fi >= 0.0)) {
        consider(0);
      } else if (fi >= n) {
        consider(n - 1u);
      } else {
        consider(static_cast<std::uint32_t>(fi));
      }
    }
  }
  return best;
}

}  // namespace overcast::codec
