// Runtime side of the occlusion record: the 64-bit layout, reconstruction and visibility.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <overcast/codec/constants_occlusion.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>

namespace overcast::codec {
namespace {

constexpr double kHalfPiD = 1.57079632679489661923;

constexpr detail::OcclusionLayout kLayoutV1{static_cast<int>(kOcclusionSfBits),
                                            static_cast<int>(kOcclusionRotationBits),
                                            static_cast<int>(kOcclusionDepthBits),
                                            detail::DepthQuantization::kLog,
                                            kOcclusionDepthLogStops};
static_assert(kOcclusionSfBits + kOcclusionRotationBits + 6 * kOcclusionDepthBits == 64);
static_assert(kOcclusionSfPoints == 2u << kOcclusionSfBits);
static_assert(kOcclusionDepthMaxCode == (1u << kOcclusionDepthBits) - 1u);
// The literal shader constants, checked against their definitions.
static_assert(kOcclusionSfPhiScale == static_cast<float>(4.0 * kHalfPiD / 4294967296.0));
static_assert(kOcclusionRotationStep == static_cast<float>(kHalfPiD / (1u << kOcclusionRotationBits)));

bool layout_ok(const detail::OcclusionLayout& l) {
  return l.sf_bits >= 1 && l.sf_bits <= 22 && l.rot_bits >= 0 && l.rot_bits <= 16 &&
         l.depth_bits >= 1 && l.depth_bits <= 10 && l.sf_bits + l.rot_bits + 6 * l.depth_bits == 64 &&
         std::isfinite(l.log_stops) && l.log_stops > 0.0f;
}

float sanitize_max(float m) { return (std::isfinite(m) && m > 0.0f) ? m : 0.0f; }

struct D3 {
  double x, y, z;
};
double dot(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 scale(const D3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
D3 sub(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
bool normalize(D3& a) {
  const double l = std::sqrt(dot(a, a));
  if (!(l > 1e-12) || !std::isfinite(l)) return false;
  a = scale(a, 1.0 / l);
  return true;
}

// Tangent basis of a unit n with n.z >= 0 (Duff et al. 2017, the n.z >= 0 branch): continuous on
// the upper hemisphere, which is where every encoded primary lies. b2 = n x b1.
void reference_basis(const D3& n, D3& b1, D3& b2) {
  const double a = -1.0 / (1.0 + n.z);
  const double b = n.x * n.y * a;
  b1 = {1.0 + n.x * n.x * a, b, -n.x};
  b2 = {b, 1.0 + n.y * n.y * a, -n.y};
}

std::uint32_t quantize_depth(float depth, float maxd, const detail::OcclusionLayout& l) {
  const std::uint32_t q = (1u << l.depth_bits) - 1u;
  if (!(maxd > 0.0f)) return q;
  double x = std::isnan(depth) ? 1.0 : std::clamp(static_cast<double>(depth) / static_cast<double>(maxd), 0.0, 1.0);
  const double qd = q;
  switch (l.quantization) {
    case detail::DepthQuantization::kLinear:
      return static_cast<std::uint32_t>(std::lround(x * qd));
    case detail::DepthQuantization::kSqrt:
      return static_cast<std::uint32_t>(std::lround(std::sqrt(x) * qd));
    case detail::DepthQuantization::kLog: {
      const double lo = std::exp2(-static_cast<double>(l.log_stops));
      if (x < 0.5 * lo) return 0;  // nearer to 0 than to the smallest non-zero code
      x = std::max(x, lo);
      const double c = qd - (qd - 1.0) * (-std::log2(x)) / static_cast<double>(l.log_stops);
      return static_cast<std::uint32_t>(std::clamp(std::lround(c), 1L, static_cast<long>(q)));
    }
  }
  return q;
}

float dequantize_depth(std::uint32_t code, float maxd, const detail::OcclusionLayout& l) {
  const double qd = static_cast<double>((1u << l.depth_bits) - 1u);
  const double c = code;
  double x = 1.0;
  switch (l.quantization) {
    case detail::DepthQuantization::kLinear:
      x = c / qd;
      break;
    case detail::DepthQuantization::kSqrt:
      x = (c / qd) * (c / qd);
      break;
    case detail::DepthQuantization::kLog:
      x = code == 0 ? 0.0 : std::exp2(-static_cast<double>(l.log_stops) * (qd - c) / (qd - 1.0));
      break;
  }
  return static_cast<float>(x * static_cast<double>(maxd));
}

// Face order +p, -p, +s, -s, +t, -t. A quarter turn of the frame about p (s -> -t, t -> s)
// relabels the faces without changing the reconstruction.
void quarter_turn(std::array<float, 6>& d) {
  const std::array<float, 6> o = d;
  d[2] = o[5];
  d[3] = o[4];
  d[4] = o[2];
  d[5] = o[3];
}

}  // namespace

namespace detail {

OcclusionRecord encode_occlusion(const OcclusionFit& fit, float max_distance,
                                 const OcclusionLayout& layout) {
  if (!layout_ok(layout)) return {};
  const float maxd = sanitize_max(max_distance);
  D3 p{static_cast<double>(fit.primary[0]), static_cast<double>(fit.primary[1]),
       static_cast<double>(fit.primary[2])};
  if (!normalize(p)) p = {0.0, 0.0, 1.0};
  D3 s{static_cast<double>(fit.secondary[0]), static_cast<double>(fit.secondary[1]),
       static_cast<double>(fit.secondary[2])};
  s = sub(s, scale(p, dot(s, p)));
  if (!normalize(s)) {
    s = std::abs(p.x) < 0.9 ? D3{1, 0, 0} : D3{0, 1, 0};
    s = sub(s, scale(p, dot(s, p)));
    normalize(s);
  }
  std::array<float, 6> depth = fit.depth;

  // The primary is stored on the upper hemisphere: flipping p (and so t = p x s) swaps the
  // +-p and +-t faces and gains a bit of direction resolution.
  if (p.z < 0.0) {
    p = scale(p, -1.0);
    std::swap(depth[0], depth[1]);
    std::swap(depth[4], depth[5]);
  }
  const std::uint32_t n = 2u << layout.sf_bits;
  const std::uint32_t half = n / 2u;
  std::uint32_t index = sf_index(glm::vec3(static_cast<float>(p.x), static_cast<float>(p.y),
                                           static_cast<float>(p.z)),
                                 n);
  if (index >= half) {
    // p within a point spacing of the equator and nearest to a lower point: take the nearest
    // upper point; the band of candidates is a few point spacings of z wide.
    const double span = 4.0 * std::sqrt(static_cast<double>(n)) + 8.0;
    const std::uint32_t lo = half > span ? static_cast<std::uint32_t>(half - span) : 0u;
    double best = -2.0;
    for (std::uint32_t i = lo; i < half; ++i) {
      double q[3];
      sf_direction_d(i, n, q);
      const double c = q[0] * p.x + q[1] * p.y + q[2] * p.z;
      if (c > best) best = c, index = i;
    }
  }
  double q[3];
  sf_direction_d(index, n, q);
  const D3 pq{q[0], q[1], q[2]};
  D3 b1{}, b2{};
  reference_basis(pq, b1, b2);
  D3 sp = sub(s, scale(pq, dot(s, pq)));
  if (!normalize(sp)) sp = b1;
  double angle = std::atan2(dot(sp, b2), dot(sp, b1));
  if (angle < 0.0) angle += 4.0 * kHalfPiD;
  const std::uint32_t steps = 1u << layout.rot_bits;
  const auto turns_total = static_cast<std::uint32_t>(std::lround(angle / kHalfPiD * steps));
  const std::uint32_t rot = turns_total % steps;
  const std::uint32_t quarters = (turns_total / steps) % 4u;
  for (std::uint32_t k = 0; k < quarters; ++k) quarter_turn(depth);

  std::uint64_t bits = index;
  int shift = layout.sf_bits;
  bits |= static_cast<std::uint64_t>(rot) << shift;
  shift += layout.rot_bits;
  for (std::size_t f = 0; f < 6; ++f) {
    bits |= static_cast<std::uint64_t>(quantize_depth(depth[f], maxd, layout)) << shift;
    shift += layout.depth_bits;
  }
  return OcclusionRecord{bits};
}

OcclusionFit decode_occlusion(OcclusionRecord record, float max_distance,
                              const OcclusionLayout& layout) {
  OcclusionFit fit;
  if (!layout_ok(layout)) return fit;
  const float maxd = sanitize_max(max_distance);
  const std::uint64_t bits = record.bits;
  const auto field = [&](int shift, int width) {
    return static_cast<std::uint32_t>((bits >> shift) & ((std::uint64_t{1} << width) - 1u));
  };
  const std::uint32_t index = field(0, layout.sf_bits);
  const std::uint32_t rot = field(layout.sf_bits, layout.rot_bits);
  double q[3];
  sf_direction_d(index, 2u << layout.sf_bits, q);
  const D3 p{q[0], q[1], q[2]};
  D3 b1{}, b2{};
  reference_basis(p, b1, b2);
  const double angle = kHalfPiD * rot / static_cast<double>(1u << layout.rot_bits);
  D3 s{std::cos(angle) * b1.x + std::sin(angle) * b2.x, std::cos(angle) * b1.y + std::sin(angle) * b2.y,
       std::cos(angle) * b1.z + std::sin(angle) * b2.z};
  normalize(s);
  fit.primary = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
  fit.secondary = {static_cast<float>(s.x), static_cast<float>(s.y), static_cast<float>(s.z)};
  int shift = layout.sf_bits + layout.rot_bits;
  for (std::size_t f = 0; f < 6; ++f) {
    fit.depth[f] = dequantize_depth(field(shift, layout.depth_bits), maxd, layout);
    shift += layout.depth_bits;
  }
  return fit;
}

}  // namespace detail

OcclusionRecord encode_occlusion(const OcclusionFit& fit, float max_distance) {
  return detail::encode_occlusion(fit, max_distance, kLayoutV1);
}

namespace {

// Version 1 decode in float with tables: the per-sample runtime path (and what a shader does).
// It agrees with the generic double path to float rounding (tests: EncodeOfDecodeIsIdentity).
struct V1Tables {
  std::array<float, 1u << kOcclusionDepthBits> depth_ratio{};
  std::array<float, 1u << kOcclusionRotationBits> cos_rot{}, sin_rot{};
  V1Tables() {
    for (std::uint32_t c = 0; c < depth_ratio.size(); ++c)
      depth_ratio[c] = dequantize_depth(c, 1.0f, kLayoutV1);
    for (std::uint32_t r = 0; r < cos_rot.size(); ++r) {
      const double a = kHalfPiD * r / static_cast<double>(cos_rot.size());
      cos_rot[r] = static_cast<float>(std::cos(a));
      sin_rot[r] = static_cast<float>(std::sin(a));
    }
  }
};

const V1Tables& v1_tables() {
  static const V1Tables t;
  return t;
}

}  // namespace

OcclusionFit decode_occlusion(OcclusionRecord record, float max_distance) {
  const V1Tables& tab = v1_tables();
  const float maxd = sanitize_max(max_distance);
  const std::uint64_t bits = record.bits;
  const auto index = static_cast<std::uint32_t>(bits & 0xFFFFu);
  const auto rot = static_cast<std::uint32_t>((bits >> kOcclusionSfBits) & ((1u << kOcclusionRotationBits) - 1u));

  // SF point `index` of kOcclusionSfPoints: z = 1 - (2i + 1) / N is exact in float (N = 2^17).
  const float u = static_cast<float>(2u * index + 1u) * (1.0f / static_cast<float>(kOcclusionSfPoints));
  const float z = 1.0f - u;
  const float r = std::sqrt(u * (2.0f - u));  // sqrt(1 - z^2) without cancellation near the pole
  // frac(i (Phi - 1)) in 32-bit fixed point from the 64-bit constant (Phi - 1) 2^64 split in two
  // words: i hi + mulhi(i, lo), wrapping mod 2^32 (GLSL: umulExtended). Exact to 2^-32 turns.
  const auto lo_product = static_cast<std::uint64_t>(index) * kOcclusionSfGoldenFracLo32;
  const std::uint32_t frac = index * kOcclusionSfGoldenFrac32 + static_cast<std::uint32_t>(lo_product >> 32);
  const float phi = static_cast<float>(frac) * kOcclusionSfPhiScale;  // 2 pi / 2^32
  const float px = std::cos(phi) * r, py = std::sin(phi) * r;

  // Reference tangent basis (see reference_basis), then the stored rotation.
  const float a = -1.0f / (1.0f + z);
  const float b = px * py * a;
  const float b1x = 1.0f + px * px * a, b1y = b, b1z = -px;
  const float b2x = b, b2y = 1.0f + py * py * a, b2z = -py;
  const float c = tab.cos_rot[rot], s = tab.sin_rot[rot];

  OcclusionFit fit;
  fit.primary = {px, py, z};
  fit.secondary = {c * b1x + s * b2x, c * b1y + s * b2y, c * b1z + s * b2z};
  unsigned shift = kOcclusionSfBits + kOcclusionRotationBits;
  for (std::size_t f = 0; f < 6; ++f) {
    fit.depth[f] = tab.depth_ratio[(bits >> shift) & kOcclusionDepthMaxCode] * maxd;
    shift += kOcclusionDepthBits;
  }
  return fit;
}

float occlusion_depth(const OcclusionFit& fit, const glm::vec3& d) {
  const glm::vec3 p(fit.primary[0], fit.primary[1], fit.primary[2]);
  const glm::vec3 s(fit.secondary[0], fit.secondary[1], fit.secondary[2]);
  const glm::vec3 t(p.y * s.z - p.z * s.y, p.z * s.x - p.x * s.z, p.x * s.y - p.y * s.x);
  const float c0 = p.x * d.x + p.y * d.y + p.z * d.z;
  const float c1 = s.x * d.x + s.y * d.y + s.z * d.z;
  const float c2 = t.x * d.x + t.y * d.y + t.z * d.z;
  return c0 * c0 * fit.depth[c0 >= 0.0f ? 0 : 1] + c1 * c1 * fit.depth[c1 >= 0.0f ? 2 : 3] +
         c2 * c2 * fit.depth[c2 >= 0.0f ? 4 : 5];
}

float occlusion_depth(const OcclusionFit& fit, const glm::vec3& d, OcclusionModel model) {
  if (model != OcclusionModel::kBox) return occlusion_depth(fit, d);
  const glm::vec3 p(fit.primary[0], fit.primary[1], fit.primary[2]);
  const glm::vec3 s(fit.secondary[0], fit.secondary[1], fit.secondary[2]);
  const glm::vec3 t(p.y * s.z - p.z * s.y, p.z * s.x - p.x * s.z, p.x * s.y - p.y * s.x);
  const float c[3] = {p.x * d.x + p.y * d.y + p.z * d.z, s.x * d.x + s.y * d.y + s.z * d.z,
                      t.x * d.x + t.y * d.y + t.z * d.z};
  float depth = std::numeric_limits<float>::max();
  for (std::size_t k = 0; k < 3; ++k) {
    const float a = std::abs(c[k]);
    if (a > 1e-6f) depth = std::min(depth, fit.depth[2 * k + (c[k] >= 0.0f ? 0 : 1)] / a);
  }
  return depth;
}

float occlusion_visibility(float depth, float distance) {
  if (std::isnan(depth) || std::isnan(distance)) return 0.0f;
  const float e0 = depth * (1.0f + kOcclusionVisibilityBias);
  const float e1 = e0 + depth * kOcclusionVisibilityWidth;
  if (!(e1 > e0)) return distance <= e0 ? 1.0f : 0.0f;
  const float t = std::clamp((distance - e0) / (e1 - e0), 0.0f, 1.0f);
  return 1.0f - t * t * (3.0f - 2.0f * t);
}

}  // namespace overcast::codec
