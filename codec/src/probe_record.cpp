// The 24-byte SH3 probe record, version 1 (spec/records/probe_sh.md).
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/codec/probe_record.hpp>

namespace overcast::codec {
namespace {

constexpr float kCosine[3] = {kProbeShCosineBand0, kProbeShCosineBand1, kProbeShCosineBand2};
constexpr std::uint32_t kDcMantissaMax = (1u << kProbeShDcMantissaBits) - 1u;
constexpr int kBand1Max = static_cast<int>(kProbeShBand1Steps);
constexpr int kBand2Max = static_cast<int>(kProbeShBand2Steps);

float sanitize(float v) {
  if (std::isnan(v)) return 0.0f;
  return std::clamp(v, -FLT_MAX, FLT_MAX);
}

// Range tables: R = max * 2^(-code / per_octave), built at compile time by repeated products
// (constant-initialized, so usable from any static initializer).
template <std::size_t N>
constexpr std::array<float, N> range_table(double max, double step) {
  std::array<float, N> t{};
  double r = max;
  for (std::size_t c = 0; c < N; ++c, r *= step) t[c] = static_cast<float>(r);
  return t;
}
constexpr auto kRange1 = range_table<(1u << kProbeShRange1Bits)>(static_cast<double>(kProbeShRange1Max), 0.84089641525371454);  // 2^-1/4
constexpr auto kRange2 = range_table<(1u << kProbeShRange2Bits)>(static_cast<double>(kProbeShRange2Max), 0.70710678118654752);  // 2^-1/2
static_assert(kProbeShRange1PerOctave == 4.0f && kProbeShRange2PerOctave == 2.0f, "tables above assume these");

// Smallest tabulated range that still covers `needed` (the largest one, code 0, when none does).
template <std::size_t N>
std::uint32_t pick_range(float needed, const std::array<float, N>& table) {
  std::uint32_t best = 0;
  for (std::uint32_t c = 0; c < N; ++c)
    if (table[c] >= needed) best = c;
  return best;
}

// 2^(e - bias) for e in 0..31, built from the bits: the exponent stays well inside float's.
float dc_unit(int e) {
  const auto bits = static_cast<std::uint32_t>(e - kProbeShDcExponentBias + 127) << 23;
  float f = 0.0f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::uint32_t quantize(float x, float range, int steps, int offset) {
  const float q = std::nearbyint(std::clamp(x / range, -1.0f, 1.0f) * static_cast<float>(steps));
  return static_cast<std::uint32_t>(static_cast<int>(q) + offset);
}


// Field positions inside words 1..5 (no field crosses a word boundary).
struct FieldPos {
  std::uint8_t word, shift;
};
constexpr FieldPos band1_pos(int k) {  // k = 3 (i - 1) + channel, 0..8
  return k == 8 ? FieldPos{5, 0}
                : FieldPos{static_cast<std::uint8_t>(1 + k / 2),
                           static_cast<std::uint8_t>(kProbeShBand1Stride * static_cast<std::uint32_t>(k % 2))};
}
constexpr FieldPos band2_pos(int k) {  // k = 3 (i - 4) + channel, 0..14
  return k >= 12 ? FieldPos{5, static_cast<std::uint8_t>(kProbeShBand2Word5Shift +
                                                         kProbeShBand2Stride * static_cast<std::uint32_t>(k - 12))}
                 : FieldPos{static_cast<std::uint8_t>(1 + k / 3),
                            static_cast<std::uint8_t>(kProbeShBand2FirstShift +
                                                      kProbeShBand2Stride * static_cast<std::uint32_t>(k % 3))};
}
static_assert(kProbeShBand2Word5Shift + 3 * kProbeShBand2Stride <= kProbeShRange1Shift &&
                  kProbeShRange1Shift + kProbeShRange1Bits <= kProbeShRange2Shift &&
                  kProbeShRange2Shift + kProbeShRange2Bits == 32 && kProbeShBand2FirstShift + 3 * kProbeShBand2Stride == 32 &&
                  2 * kProbeShBand1Stride == kProbeShBand2FirstShift,
              "every word is filled exactly, no field crosses a word boundary");

float channel(const glm::vec3& v, int ch) { return ch == 0 ? v.x : (ch == 1 ? v.y : v.z); }

}  // namespace

ProbeShRecord encode_probe_sh(const Sh3Rgb& radiance) {
  std::uint32_t w[kProbeShWordCount] = {};

  // Band 0 as mean irradiance per channel, shared exponent (like RGB9E5, wider range).
  float dc[3];
  for (int ch = 0; ch < 3; ++ch)
    dc[ch] = std::max(0.0f, sanitize(channel(radiance.c[0], ch)) * kProbeShCosineBand0 * kProbeShY00);
  const float dc_limit = static_cast<float>(kDcMantissaMax) *
                         std::exp2(static_cast<float>(static_cast<int>(kProbeShDcExponentMax) - kProbeShDcExponentBias));
  for (float& v : dc) v = std::min(v, dc_limit);
  const float dc_max = std::max({dc[0], dc[1], dc[2]});
  int e = 0;
  if (dc_max > 0.0f) {
    int exp2_of_max = 0;
    std::frexp(dc_max, &exp2_of_max);  // dc_max in [2^(x-1), 2^x)
    e = std::clamp(exp2_of_max - static_cast<int>(kProbeShDcMantissaBits) + kProbeShDcExponentBias, 0,
                   static_cast<int>(kProbeShDcExponentMax));
    if (std::nearbyint(dc_max / dc_unit(e)) >
            static_cast<float>(kDcMantissaMax) &&
        e < static_cast<int>(kProbeShDcExponentMax))
      ++e;
  }
  const float unit = dc_unit(e);
  float dc_dec[3];
  w[0] = static_cast<std::uint32_t>(e) << kProbeShDcExponentShift;
  for (int ch = 0; ch < 3; ++ch) {
    const float m = std::min(std::nearbyint(dc[ch] / unit), static_cast<float>(kDcMantissaMax));
    const auto mi = static_cast<std::uint32_t>(m);
    w[0] |= mi << (kProbeShDcMantissaBits * static_cast<std::uint32_t>(ch));
    dc_dec[ch] = static_cast<float>(mi) * unit;
  }

  // Bands 1-2 as irradiance coefficients normalized by the largest decoded band-0 term, so
  // the decoder divides by nothing and a quantization step is a fixed fraction of the probe's
  // mean irradiance.
  const float m = std::max({dc_dec[0], dc_dec[1], dc_dec[2]});
  float x1[9] = {}, x2[15] = {};
  float need1 = 0.0f, need2 = 0.0f;
  if (m > 0.0f) {
    for (int i = 1; i < kSh3Count; ++i) {
      const int l = sh3_band(i);
      for (int ch = 0; ch < 3; ++ch) {
        const float x = sanitize(channel(radiance.c[i], ch)) * (kCosine[l] * kProbeShY00) / m;
        const float xs = std::isfinite(x) ? x : (x > 0.0f ? FLT_MAX : -FLT_MAX);
        if (l == 1) {
          x1[3 * (i - 1) + ch] = xs;
          need1 = std::max(need1, std::abs(xs));
        } else {
          x2[3 * (i - 4) + ch] = xs;
          need2 = std::max(need2, std::abs(xs));
        }
      }
    }
  }
  const std::uint32_t r1 = pick_range(need1, kRange1);
  const std::uint32_t r2 = pick_range(need2, kRange2);
  const float range_1 = kRange1[r1], range_2 = kRange2[r2];
  for (int k = 0; k < 9; ++k) {
    const FieldPos p = band1_pos(k);
    w[p.word] |= quantize(x1[k], range_1, kBand1Max, kProbeShBand1Offset) << p.shift;
  }
  for (int k = 0; k < 15; ++k) {
    const FieldPos p = band2_pos(k);
    w[p.word] |= quantize(x2[k], range_2, kBand2Max, kProbeShBand2Offset) << p.shift;
  }
  w[5] |= (r1 << kProbeShRange1Shift) | (r2 << kProbeShRange2Shift);

  ProbeShRecord rec;
  for (std::uint32_t i = 0; i < kProbeShWordCount; ++i)
    for (std::uint32_t b = 0; b < 4; ++b) rec.bytes[4 * i + b] = static_cast<std::uint8_t>(w[i] >> (8 * b));
  return rec;
}

Sh3Rgb decode_probe_sh(const ProbeShRecord& record) {
  std::uint32_t w[kProbeShWordCount];
  for (std::uint32_t i = 0; i < kProbeShWordCount; ++i) {
    w[i] = 0;
    for (std::uint32_t b = 0; b < 4; ++b) w[i] |= static_cast<std::uint32_t>(record.bytes[4 * i + b]) << (8 * b);
  }
  const float unit = dc_unit(static_cast<int>(w[0] >> kProbeShDcExponentShift));
  float dc[3];
  for (int ch = 0; ch < 3; ++ch)
    dc[ch] = static_cast<float>((w[0] >> (kProbeShDcMantissaBits * static_cast<std::uint32_t>(ch))) & kDcMantissaMax) *
             unit;
  const float m = std::max({dc[0], dc[1], dc[2]});
  const float range_1 = kRange1[(w[5] >> kProbeShRange1Shift) & ((1u << kProbeShRange1Bits) - 1u)];
  const float range_2 = kRange2[(w[5] >> kProbeShRange2Shift) & ((1u << kProbeShRange2Bits) - 1u)];

  // One scale per band folds dequantization, the band-0 normalization and the cosine factor.
  const float s1 = range_1 / kProbeShBand1Steps * m / (kCosine[1] * kProbeShY00);
  const float s2 = range_2 / kProbeShBand2Steps * m / (kCosine[2] * kProbeShY00);
  int q1[9], q2[15];
  for (int k = 0; k < 9; ++k) {
    const FieldPos p = band1_pos(k);
    q1[k] = static_cast<int>((w[p.word] >> p.shift) & ((1u << kProbeShBand1Bits) - 1u)) - kProbeShBand1Offset;
  }
  for (int k = 0; k < 15; ++k) {
    const FieldPos p = band2_pos(k);
    q2[k] = static_cast<int>((w[p.word] >> p.shift) & ((1u << kProbeShBand2Bits) - 1u)) - kProbeShBand2Offset;
  }
  Sh3Rgb out;
  out.c[0] = glm::vec3(dc[0], dc[1], dc[2]) * (1.0f / (kCosine[0] * kProbeShY00));
  for (std::size_t i = 1; i < 4; ++i)
    out.c[i] = glm::vec3(static_cast<float>(q1[3 * (i - 1)]), static_cast<float>(q1[3 * (i - 1) + 1]),
                         static_cast<float>(q1[3 * (i - 1) + 2])) * s1;
  for (std::size_t i = 4; i < static_cast<std::size_t>(kSh3Count); ++i)
    out.c[i] = glm::vec3(static_cast<float>(q2[3 * (i - 4)]), static_cast<float>(q2[3 * (i - 4) + 1]),
                         static_cast<float>(q2[3 * (i - 4) + 2])) * s2;
  return out;
}

}  // namespace overcast::codec
