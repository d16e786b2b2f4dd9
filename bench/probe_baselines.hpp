// Comparison layouts for the 24-byte SH3 probe record, and the probe test-environment set shared
// by tests/codec/probe_record_test.cpp and bench/bench_probe_record.cpp.
//
//  - Unreal volumetric lightmap, 28 bytes: L0 (radiance) in R11G11B10F, the 24 coefficients of
//    bands 1-2 as 6 BGRA8 texels, each divided by its channel's L0 and mapped from the range a
//    non-negative function can reach (|Y_1m / Y_00| <= sqrt(3), |Y_2m / Y_00| <= sqrt(5)).
//  - Unity APV L2, 32 bytes (spec/records/probe_sh.md): L0.rgb + L1R.x in RGBA16F, L1G.xyz + L1R.y and
//    L1B.xyz + L1R.z in two RGBA8, the 15 L2 coefficients in 4 RGBA8 (one byte unused); L1 and L2
//    divided by L0 per channel as above. Our reading of the public layout, not Unity's code.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>

namespace overcast::bench {

namespace codec = overcast::codec;

// ---------------------------------------------------------------------------------------------
// Small float formats.

/// Unsigned float with 5 exponent bits (bias 15) and `mbits` mantissa bits (R11G11B10F channels).
inline std::uint32_t encode_ufloat(float v, int mbits) {
  if (!(v > 0.0f)) return 0;
  const float max_v = std::ldexp(2.0f - std::ldexp(1.0f, -mbits), 15);
  v = std::min(v, max_v);
  int e;
  std::frexp(v, &e);  // v in [2^(e-1), 2^e)
  int be = e - 1 + 15;
  if (be <= 0) {  // denormal: v = m * 2^(-14 - mbits)
    const auto m = static_cast<std::uint32_t>(std::nearbyint(std::ldexp(v, 14 + mbits)));
    return m;  // m may round up to 1 << mbits, which is exactly the smallest normal
  }
  auto m = static_cast<std::uint32_t>(std::nearbyint((std::ldexp(v, -(e - 1)) - 1.0f) * std::ldexp(1.0f, mbits)));
  if (m == (1u << mbits)) {
    m = 0;
    ++be;
  }
  if (be >= 31) return (30u << mbits) | ((1u << mbits) - 1u);
  return (static_cast<std::uint32_t>(be) << mbits) | m;
}
inline float decode_ufloat(std::uint32_t bits, int mbits) {
  const std::uint32_t m = bits & ((1u << mbits) - 1u), e = bits >> mbits;
  if (e == 0) return std::ldexp(static_cast<float>(m), -14 - mbits);
  if (e == 31) return std::ldexp(2.0f - std::ldexp(1.0f, -mbits), 15);  // no inf/NaN here
  return std::ldexp(1.0f + static_cast<float>(m) * std::ldexp(1.0f, -mbits), static_cast<int>(e) - 15);
}

/// IEEE binary16 (finite values only; round to nearest).
inline std::uint16_t encode_half(float v) {
  std::uint32_t sign = 0;
  if (v < 0.0f) {
    sign = 0x8000u;
    v = -v;
  }
  if (!(v == v)) v = 0.0f;
  const std::uint32_t mag = encode_ufloat(v, 10);
  return static_cast<std::uint16_t>(sign | mag);
}
inline float decode_half(std::uint16_t h) {
  const float m = decode_ufloat(h & 0x7fffu, 10);
  return (h & 0x8000u) ? -m : m;
}

inline std::uint8_t encode_snorm_range(float x, float range) {
  const float u = std::clamp(x / range, -1.0f, 1.0f) * 0.5f + 0.5f;
  return static_cast<std::uint8_t>(std::nearbyint(u * 255.0f));
}
inline float decode_snorm_range(std::uint8_t b, float range) { return (static_cast<float>(b) / 255.0f * 2.0f - 1.0f) * range; }

inline constexpr float kRangeBand1 = 1.7320508f;  // max |Y_1m / Y_00| over the sphere
inline constexpr float kRangeBand2 = 2.2360680f;  // max |Y_2m / Y_00|
inline float band_range(int i) { return codec::sh3_band(i) == 1 ? kRangeBand1 : kRangeBand2; }

inline float channel(const glm::vec3& v, int ch) { return v[ch]; }

// ---------------------------------------------------------------------------------------------
// Unreal, 28 bytes.

struct UnrealProbe {
  std::array<std::uint8_t, 28> bytes{};
};

inline UnrealProbe encode_unreal(const codec::Sh3Rgb& f) {
  UnrealProbe p;
  const glm::vec3 l0 = glm::max(f.c[0], glm::vec3(0.0f));
  const std::uint32_t packed = encode_ufloat(l0.x, 6) | (encode_ufloat(l0.y, 6) << 11) | (encode_ufloat(l0.z, 5) << 22);
  std::memcpy(p.bytes.data(), &packed, 4);
  const glm::vec3 l0d(decode_ufloat(packed & 0x7ffu, 6), decode_ufloat((packed >> 11) & 0x7ffu, 6),
                      decode_ufloat(packed >> 22, 5));
  for (int i = 1; i < codec::kSh3Count; ++i)
    for (int ch = 0; ch < 3; ++ch) {
      const float x = l0d[ch] > 0.0f ? f.c[i][ch] / l0d[ch] : 0.0f;
      p.bytes[4 + 3 * (i - 1) + ch] = encode_snorm_range(x, band_range(i));
    }
  return p;
}

inline codec::Sh3Rgb decode_unreal(const UnrealProbe& p) {
  std::uint32_t packed;
  std::memcpy(&packed, p.bytes.data(), 4);
  codec::Sh3Rgb f;
  f.c[0] = glm::vec3(decode_ufloat(packed & 0x7ffu, 6), decode_ufloat((packed >> 11) & 0x7ffu, 6),
                     decode_ufloat(packed >> 22, 5));
  for (int i = 1; i < codec::kSh3Count; ++i)
    for (int ch = 0; ch < 3; ++ch)
      f.c[i][ch] = decode_snorm_range(p.bytes[4 + 3 * (i - 1) + ch], band_range(i)) * f.c[0][ch];
  return f;
}

// ---------------------------------------------------------------------------------------------
// Unity APV L2, 32 bytes.

struct UnityApvProbe {
  std::array<std::uint8_t, 32> bytes{};
};

inline UnityApvProbe encode_unity_apv(const codec::Sh3Rgb& f) {
  UnityApvProbe p;
  std::uint16_t h[4];
  for (int ch = 0; ch < 3; ++ch) h[ch] = encode_half(std::max(0.0f, f.c[0][ch]));
  const glm::vec3 l0d(decode_half(h[0]), decode_half(h[1]), decode_half(h[2]));
  auto norm = [&](int i, int ch) { return l0d[ch] > 0.0f ? f.c[i][ch] / l0d[ch] : 0.0f; };
  // L1 in (x, y, z) order = SH indices 3, 1, 2.
  const int l1[3] = {3, 1, 2};
  h[3] = encode_half(norm(l1[0], 0));
  std::memcpy(p.bytes.data(), h, 8);
  p.bytes[8] = encode_snorm_range(norm(l1[0], 1), kRangeBand1);
  p.bytes[9] = encode_snorm_range(norm(l1[1], 1), kRangeBand1);
  p.bytes[10] = encode_snorm_range(norm(l1[2], 1), kRangeBand1);
  p.bytes[11] = encode_snorm_range(norm(l1[1], 0), kRangeBand1);
  p.bytes[12] = encode_snorm_range(norm(l1[0], 2), kRangeBand1);
  p.bytes[13] = encode_snorm_range(norm(l1[1], 2), kRangeBand1);
  p.bytes[14] = encode_snorm_range(norm(l1[2], 2), kRangeBand1);
  p.bytes[15] = encode_snorm_range(norm(l1[2], 0), kRangeBand1);
  for (int k = 0; k < 15; ++k) p.bytes[16 + k] = encode_snorm_range(norm(4 + k / 3, k % 3), kRangeBand2);
  p.bytes[31] = 0;
  return p;
}

inline codec::Sh3Rgb decode_unity_apv(const UnityApvProbe& p) {
  std::uint16_t h[4];
  std::memcpy(h, p.bytes.data(), 8);
  codec::Sh3Rgb f;
  f.c[0] = glm::vec3(decode_half(h[0]), decode_half(h[1]), decode_half(h[2]));
  const int l1[3] = {3, 1, 2};
  f.c[l1[0]].x = decode_half(h[3]);
  f.c[l1[0]].y = decode_snorm_range(p.bytes[8], kRangeBand1);
  f.c[l1[1]].y = decode_snorm_range(p.bytes[9], kRangeBand1);
  f.c[l1[2]].y = decode_snorm_range(p.bytes[10], kRangeBand1);
  f.c[l1[1]].x = decode_snorm_range(p.bytes[11], kRangeBand1);
  f.c[l1[0]].z = decode_snorm_range(p.bytes[12], kRangeBand1);
  f.c[l1[1]].z = decode_snorm_range(p.bytes[13], kRangeBand1);
  f.c[l1[2]].z = decode_snorm_range(p.bytes[14], kRangeBand1);
  f.c[l1[2]].x = decode_snorm_range(p.bytes[15], kRangeBand1);
  for (int k = 0; k < 15; ++k) f.c[4 + k / 3][k % 3] = decode_snorm_range(p.bytes[16 + k], kRangeBand2);
  for (int i = 1; i < codec::kSh3Count; ++i) f.c[i] *= f.c[0];
  return f;
}

// ---------------------------------------------------------------------------------------------
// The probe test-environment set (spec/records/probe_sh.md, "Test set"): radiance SH3 in five
// categories, deterministic for a seed, mean irradiance spread over 1e-4 .. 2e4.

enum class EnvKind { kRandomSh, kSkyGradient, kSunAmbient, kColouredBounce, kNearBlack };
inline constexpr int kEnvKindCount = 5;

struct ProbeEnvironment {
  EnvKind kind;
  codec::Sh3Rgb radiance;
};

namespace detail {

inline glm::vec3 unit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  for (;;) {
    glm::vec3 v(g(rng), g(rng), g(rng));
    const float l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (l > 1e-3f) return v / l;
  }
}
inline float uniform(std::mt19937& rng, float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); }
inline glm::vec3 tint(std::mt19937& rng, float saturation) {
  const glm::vec3 c(uniform(rng, 0.0f, 1.0f), uniform(rng, 0.0f, 1.0f), uniform(rng, 0.0f, 1.0f));
  const glm::vec3 t = glm::mix(glm::vec3(1.0f), c, saturation) + glm::vec3(0.02f);
  return t / codec::luminance(t);
}

// Projects a radiance function by quadrature on a spherical Fibonacci set.
template <class Fn>
codec::Sh3Rgb project(Fn radiance, int n = 2048) {
  codec::Sh3Rgb acc;
  const double golden = 0.5 * (1.0 + std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double fr = i * golden - std::floor(i * golden), phi = 2.0 * M_PI * fr;
    const glm::vec3 d(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    codec::sh3_accumulate(acc, d, radiance(d), 4.0f * codec::kPi / n);
  }
  return acc;
}

inline float dot3(const glm::vec3& a, const glm::vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

inline codec::Sh3Rgb scaled(const codec::Sh3Rgb& f, float target_mean_irradiance) {
  // Mean irradiance over the sphere of normals is pi * Y00 * L00; scale by the brightest channel.
  const float mean = codec::kPi * 0.28209479f * std::max({f.c[0].x, f.c[0].y, f.c[0].z});
  codec::Sh3Rgb out = f;
  if (mean > 0.0f)
    for (auto& c : out.c) c *= target_mean_irradiance / mean;
  return out;
}

inline codec::Sh3Rgb sky(std::mt19937& rng, const glm::vec3& up, float sharpness) {
  const glm::vec3 zenith = tint(rng, 0.6f) * uniform(rng, 0.5f, 2.0f);
  const glm::vec3 horizon = tint(rng, 0.3f) * uniform(rng, 0.5f, 2.0f);
  const glm::vec3 ground = tint(rng, 0.7f) * uniform(rng, 0.02f, 0.5f);
  return project([&](const glm::vec3& d) {
    const float h = dot3(d, up);
    if (h < 0.0f) return glm::mix(horizon, ground, std::min(1.0f, -h * sharpness));
    return glm::mix(horizon, zenith, std::pow(h, 0.5f));
  });
}

}  // namespace detail

/// `per_kind` environments of each of the five kinds, in kind order.
inline std::vector<ProbeEnvironment> probe_test_environments(int per_kind, std::uint32_t seed = 20200817u) {
  using detail::uniform;
  std::vector<ProbeEnvironment> out;
  out.reserve(static_cast<std::size_t>(per_kind) * kEnvKindCount);
  std::mt19937 rng(seed);
  const float y00 = 0.28209479f;
  auto log_uniform = [&](float lo, float hi) { return std::exp(uniform(rng, std::log(lo), std::log(hi))); };
  for (int k = 0; k < per_kind; ++k) {  // random real SH, raised until non-negative
    std::normal_distribution<float> g;
    codec::Sh3Rgb f;
    const float s1 = uniform(rng, 0.0f, 1.0f), s2 = uniform(rng, 0.0f, 1.0f);
    for (int i = 1; i < codec::kSh3Count; ++i)
      for (int ch = 0; ch < 3; ++ch) f.c[i][ch] = g(rng) * (codec::sh3_band(i) == 1 ? s1 : s2);
    for (int ch = 0; ch < 3; ++ch) {
      codec::Sh3 s;
      for (int i = 0; i < codec::kSh3Count; ++i) s.c[i] = f.c[i][ch];
      const float m = codec::sh3_minimum(s);
      f.c[0][ch] = (-m + uniform(rng, 0.0f, 0.3f)) / y00;
    }
    out.push_back({EnvKind::kRandomSh, detail::scaled(f, log_uniform(1e-3f, 2e4f))});
  }
  for (int k = 0; k < per_kind; ++k) {  // sky gradients, the up axis tilted up to 30 degrees
    const glm::vec3 up = glm::normalize(glm::vec3(0, 1, 0) + 0.5f * detail::unit(rng) * uniform(rng, 0.0f, 1.0f));
    const codec::Sh3Rgb f = detail::sky(rng, up, uniform(rng, 1.0f, 20.0f));
    out.push_back({EnvKind::kSkyGradient, detail::scaled(f, log_uniform(1e-2f, 1e4f))});
  }
  for (int k = 0; k < per_kind; ++k) {  // a strong sun (a delta, 5 to 200 times the sky) + ambient
    const glm::vec3 up(0, 1, 0);
    codec::Sh3Rgb f = detail::sky(rng, up, 10.0f);
    glm::vec3 d = detail::unit(rng);
    d.y = std::abs(d.y);
    d = glm::normalize(d);
    const glm::vec3 sun = glm::vec3(1.0f, uniform(rng, 0.8f, 0.95f), uniform(rng, 0.6f, 0.9f)) *
                          (log_uniform(5.0f, 200.0f) * codec::kPi * y00 * f.c[0].y);
    const codec::Sh3 y = codec::sh3_basis(d);
    for (int i = 0; i < codec::kSh3Count; ++i) f.c[i] += sun * y.c[i];
    out.push_back({EnvKind::kSunAmbient, detail::scaled(f, log_uniform(1.0f, 2e4f))});
  }
  for (int k = 0; k < per_kind; ++k) {  // coloured bounce: saturated lobes from the ground and walls
    const glm::vec3 up(0, 1, 0);
    const glm::vec3 sky = detail::tint(rng, 0.4f);
    const glm::vec3 bounce_dir = glm::normalize(-up + detail::unit(rng) * uniform(rng, 0.0f, 0.8f));
    const glm::vec3 bounce = detail::tint(rng, 1.0f) * uniform(rng, 0.3f, 3.0f);
    const glm::vec3 wall_dir = detail::unit(rng);
    const glm::vec3 wall = detail::tint(rng, 1.0f) * uniform(rng, 0.0f, 2.0f);
    const float p1 = uniform(rng, 1.0f, 8.0f), p2 = uniform(rng, 1.0f, 8.0f);
    const codec::Sh3Rgb f = detail::project([&](const glm::vec3& d) {
      const float a = std::max(0.0f, detail::dot3(d, bounce_dir)), b = std::max(0.0f, detail::dot3(d, wall_dir));
      return sky * (0.2f + 0.8f * std::max(0.0f, d.y)) + bounce * std::pow(a, p1) + wall * std::pow(b, p2);
    });
    out.push_back({EnvKind::kColouredBounce, detail::scaled(f, log_uniform(1e-2f, 1e3f))});
  }
  for (int k = 0; k < per_kind; ++k) {  // near-black interiors: a dim window and a dimmer room
    const glm::vec3 window_dir = detail::unit(rng);
    const glm::vec3 window = detail::tint(rng, 0.5f);
    const glm::vec3 room = detail::tint(rng, 0.8f) * uniform(rng, 0.0f, 0.2f);
    const float p = uniform(rng, 4.0f, 64.0f);
    const codec::Sh3Rgb f = detail::project([&](const glm::vec3& d) {
      return room + window * std::pow(std::max(0.0f, detail::dot3(d, window_dir)), p);
    });
    out.push_back({EnvKind::kNearBlack, detail::scaled(f, log_uniform(1e-4f, 1e-2f))});
  }
  return out;
}

}  // namespace overcast::bench
