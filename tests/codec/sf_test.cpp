// Spherical Fibonacci mapping against spec/records/spherical_fibonacci.md and a brute-force nearest search.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <overcast/codec/spherical_fibonacci.hpp>

namespace oc = overcast::codec;

namespace {

// Uniform random unit vector (Marsaglia via normals), deterministic per seed.
glm::vec3 random_dir(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    const double x = g(rng), y = g(rng), z = g(rng);
    const double l = std::sqrt(x * x + y * y + z * z);
    if (l > 1e-6) return {float(x / l), float(y / l), float(z / l)};
  }
}

// Exact nearest index by exhaustive search restricted to a provably sufficient band: a point q
// nearer to p than the chord c satisfies |q.z - p.z| <= |q - p| < c, and z is monotonic in the
// index, so every other index can be skipped without losing the true nearest.
struct BruteForce {
  std::uint32_t n;
  std::vector<double> pts;  // 3 per point, or empty for on-the-fly evaluation
  explicit BruteForce(std::uint32_t n_, bool precompute) : n(n_) {
    if (!precompute) return;
    pts.resize(3 * std::size_t(n));
    for (std::uint32_t i = 0; i < n; ++i) oc::sf_direction_d(i, n, &pts[3 * std::size_t(i)]);
  }
  void at(std::uint32_t i, double q[3]) const {
    if (pts.empty()) {
      oc::sf_direction_d(i, n, q);
    } else {
      q[0] = pts[3 * std::size_t(i)], q[1] = pts[3 * std::size_t(i) + 1], q[2] = pts[3 * std::size_t(i) + 2];
    }
  }
  double dot(std::uint32_t i, const double p[3]) const {
    double q[3];
    at(i, q);
    return q[0] * p[0] + q[1] * p[1] + q[2] * p[2];
  }
  // Returns the best dot product over all points (given a starting candidate).
  double best_dot(const double p[3], std::uint32_t start, std::uint32_t* arg) const {
    double best = dot(start, p);
    *arg = start;
    const double chord = std::sqrt(std::max(0.0, 2.0 - 2.0 * best)) + 1e-12;
    const double lo = std::floor((n * (1.0 - p[2] - chord) - 1.0) * 0.5) - 1.0;
    const double hi = std::ceil((n * (1.0 - p[2] + chord) - 1.0) * 0.5) + 1.0;
    const std::uint32_t i0 = lo < 0 ? 0u : std::uint32_t(lo);
    const std::uint32_t i1 = hi >= n - 1.0 ? n - 1 : std::uint32_t(hi);
    for (std::uint32_t i = i0; i <= i1; ++i) {
      const double d = dot(i, p);
      if (d > best) best = d, *arg = i;
    }
    return best;
  }
};

int count_mismatches(std::uint32_t n, int samples, bool precompute, std::uint64_t seed) {
  BruteForce bf(n, precompute);
  std::mt19937_64 rng(seed);
  int mismatches = 0;
  for (int s = 0; s < samples; ++s) {
    const glm::vec3 d = random_dir(rng);
    const double l = std::sqrt(double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z);
    const double p[3] = {d.x / l, d.y / l, d.z / l};
    const std::uint32_t got = oc::sf_index(d, n);
    EXPECT_LT(got, n);
    std::uint32_t arg = 0;
    const double best = bf.best_dot(p, got, &arg);
    // A mismatch is any point strictly nearer than the one returned; an exact tie is not.
    if (best > bf.dot(got, p) + 1e-15) {
      if (++mismatches <= 5)
        ADD_FAILURE() << "n=" << n << " d=(" << d.x << "," << d.y << "," << d.z << ") got " << got
                      << " nearest " << arg;
    }
  }
  return mismatches;
}

double angle_deg(const glm::vec3& a, const glm::vec3& b) {
  const double c = double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
  const double la = std::sqrt(double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z);
  const double lb = std::sqrt(double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z);
  return std::acos(std::clamp(c / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

TEST(SphericalFibonacci, MatchesFactsVectors) {
  const struct {
    std::uint32_t i;
    float x, y, z;
  } v[] = {{0, 0.141067360f, 0.0f, 0.99f},
           {1, -0.179257999f, -0.164215011f, 0.97f},
           {2, 0.027298674f, 0.311054308f, 0.95f},
           {99, 0.055727639f, 0.129593326f, -0.99f}};
  for (const auto& t : v) {
    const glm::vec3 p = oc::sf_direction(t.i, 100);
    EXPECT_NEAR(p.x, t.x, 1e-6f) << t.i;
    EXPECT_NEAR(p.y, t.y, 1e-6f) << t.i;
    EXPECT_NEAR(p.z, t.z, 1e-6f) << t.i;
  }
}

TEST(SphericalFibonacci, PointsAreUnitAndInverseOfForward) {
  for (std::uint32_t n : {1u, 2u, 3u, 7u, 33u, 100u, 4096u, 65537u, (1u << 24) - 1u}) {
    const std::uint32_t step = n > 5000 ? n / 4999 : 1;
    for (std::uint32_t i = 0; i < n; i += step) {
      const glm::vec3 p = oc::sf_direction(i, n);
      EXPECT_NEAR(p.x * p.x + p.y * p.y + p.z * p.z, 1.0f, 1e-6f);
      EXPECT_EQ(oc::sf_index(p, n), i) << "n=" << n;
    }
    EXPECT_EQ(oc::sf_index(oc::sf_direction(n - 1, n), n), n - 1);
  }
}

TEST(SphericalFibonacci, InverseAgreesWithBruteForce) {
  EXPECT_EQ(count_mismatches(100, 100000, true, 1), 0);
  EXPECT_EQ(count_mismatches(4096, 100000, true, 2), 0);
  EXPECT_EQ(count_mismatches(65536, 100000, true, 3), 0);
  EXPECT_EQ(count_mismatches(1u << 17, 100000, true, 4), 0);  // the occlusion record's set
  EXPECT_EQ(count_mismatches(1u << 20, 100000, true, 5), 0);
  EXPECT_EQ(count_mismatches(12345, 100000, true, 6), 0);      // not a power of two
}

TEST(SphericalFibonacci, InverseAgreesWithBruteForceLargestN) {
  EXPECT_EQ(count_mismatches((1u << 24) - 1u, 20000, false, 7), 0);
}

TEST(SphericalFibonacci, InverseAgreesNearPolesAndSeam) {
  // The regions where the zone formula and the reflection trick matter.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::uint32_t n : {33u, 100u, 4096u, 1u << 17}) {
    BruteForce bf(n, true);
    int bad = 0;
    for (int s = 0; s < 20000; ++s) {
      const double z = (s & 1 ? 1.0 : -1.0) * (1.0 - 1e-3 * u(rng) * u(rng));
      const double phi = (s & 2) ? M_PI - 1e-7 * u(rng) : 2.0 * M_PI * u(rng);
      const double r = std::sqrt(1.0 - z * z);
      const glm::vec3 d(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
      const double l = std::sqrt(double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z);
      const double p[3] = {d.x / l, d.y / l, d.z / l};
      const std::uint32_t got = oc::sf_index(d, n);
      std::uint32_t arg = 0;
      if (bf.best_dot(p, got, &arg) > bf.dot(got, p) + 1e-15) ++bad;
    }
    EXPECT_EQ(bad, 0) << "n=" << n;
  }
}

TEST(SphericalFibonacci, DegenerateInputsAreSafe) {
  EXPECT_EQ(oc::sf_index({0.0f, 0.0f, 0.0f}, 100), 0u);
  EXPECT_EQ(oc::sf_index({NAN, 0.0f, 1.0f}, 100), 0u);
  EXPECT_LT(oc::sf_index({0.0f, 0.0f, 5.0f}, 100), 100u);
  EXPECT_EQ(oc::sf_index({0.0f, 0.0f, 1.0f}, 0), 0u);
  const glm::vec3 p = oc::sf_direction(500, 10);  // clamped to the last point
  EXPECT_NEAR(p.z, -0.9f, 1e-6f);
}

// spec/records/spherical_fibonacci.md (Measured accuracy): mean and max angular quantization error of random directions.
TEST(SphericalFibonacci, AngularErrorMatchesFactsTable) {
  const struct {
    int bits;
    double mean, max;
  } table[] = {{12, 1.211, 2.386}, {14, 0.605, 1.134}, {16, 0.303, 0.581}, {18, 0.151, 0.280}};
  for (const auto& t : table) {
    const std::uint32_t n = 1u << t.bits;
    std::mt19937_64 rng(100 + t.bits);
    double sum = 0.0, mx = 0.0;
    const int samples = 400000;
    for (int s = 0; s < samples; ++s) {
      const glm::vec3 d = random_dir(rng);
      const double a = angle_deg(d, oc::sf_direction(oc::sf_index(d, n), n));
      sum += a;
      mx = std::max(mx, a);
    }
    const double mean = sum / samples;
    RecordProperty("sf_mean_deg_" + std::to_string(t.bits), std::to_string(mean));
    std::printf("SF %d bits: mean %.4f deg (table %.3f), max %.4f deg (table %.3f)\n", t.bits, mean,
                t.mean, mx, t.max);
    EXPECT_NEAR(mean, t.mean, 0.03 * t.mean) << t.bits << " bits";
    EXPECT_NEAR(mx, t.max, 0.05 * t.max) << t.bits << " bits";
  }
}
