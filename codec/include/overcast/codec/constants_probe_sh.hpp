// Every constant a decoder of the 24-byte SH3 probe record (spec/records/probe_sh.md) and of the
// runtime deringing curve (spec/lighting.md) needs. One `inline constexpr` per line: a CMake
// script turns these lines into a GLSL header, so keep them literal (no expressions).
#pragma once

#include <cstdint>

namespace overcast::codec {

// Record layout: six little-endian 32-bit words; no field crosses a word boundary.
inline constexpr std::uint32_t kProbeShWordCount = 6;
// Word 0: band-0 mean irradiance per channel as 9-bit mantissas with a shared 5-bit exponent.
inline constexpr std::uint32_t kProbeShDcMantissaBits = 9;
inline constexpr std::uint32_t kProbeShDcExponentShift = 27;
inline constexpr int32_t kProbeShDcExponentBias = 22;
inline constexpr std::uint32_t kProbeShDcExponentMax = 31;
// Bands 1 and 2: signed mid-tread codes, value = (code - kProbeShBandNOffset) / kProbeShBandNSteps * range.
inline constexpr std::uint32_t kProbeShBand1Bits = 7;
inline constexpr std::uint32_t kProbeShBand2Bits = 6;
inline constexpr int32_t kProbeShBand1Offset = 64;
inline constexpr int32_t kProbeShBand2Offset = 32;
inline constexpr float kProbeShBand1Steps = 63.0f;
inline constexpr float kProbeShBand2Steps = 31.0f;
// Field positions. Words 1..4: band-1 codes 2(w-1) + j at bit kProbeShBand1Stride * j (j = 0, 1),
// band-2 codes 3(w-1) + j at bit kProbeShBand2FirstShift + kProbeShBand2Stride * j (j = 0..2).
// Word 5: band-1 code 8 at bit 0, band-2 codes 12 + j at kProbeShBand2Word5Shift + 6 j.
inline constexpr std::uint32_t kProbeShBand1Stride = 7;
inline constexpr std::uint32_t kProbeShBand2FirstShift = 14;
inline constexpr std::uint32_t kProbeShBand2Stride = 6;
inline constexpr std::uint32_t kProbeShBand2Word5Shift = 7;
// Ranges: range = kProbeShRangeNMax * exp2(-code / kProbeShRangeNPerOctave).
inline constexpr std::uint32_t kProbeShRange1Shift = 25;
inline constexpr std::uint32_t kProbeShRange1Bits = 4;
inline constexpr float kProbeShRange1Max = 1.25f;
inline constexpr float kProbeShRange1PerOctave = 4.0f;
inline constexpr std::uint32_t kProbeShRange2Shift = 29;
inline constexpr std::uint32_t kProbeShRange2Bits = 3;
inline constexpr float kProbeShRange2Max = 0.625f;
inline constexpr float kProbeShRange2PerOctave = 2.0f;
// Band-0 basis constant and cosine-lobe factors (irradiance = sum A_l L_lm Y_lm).
inline constexpr float kProbeShY00 = 0.282094791773878f;
inline constexpr float kProbeShCosineBand0 = 3.14159265358979f;
inline constexpr float kProbeShCosineBand1 = 2.09439510239320f;
inline constexpr float kProbeShCosineBand2 = 0.785398163397448f;

// Dominant light extraction (spec/lighting.md 6): a unit light projects as kDominantLightNorm y(d)
// (16 pi / 17); its intensity is the least squares over bands 1-2 after the normalized cosine
// convolution (2/3, 1/4): weights (2/3)^2 and (1/4)^2, then the scale 204 / 79.
inline constexpr float kDominantLightNorm = 2.95679307f;
inline constexpr float kDominantBand1Weight = 0.444444448f;
inline constexpr float kDominantBand2Weight = 0.0625f;
inline constexpr float kDominantIntensityScale = 2.58227849f;

// Runtime deringing: extraction fraction = smoothstep(lo, hi, dot(n, dominant direction)).
inline constexpr float kRuntimeDeringCosLo = -1.0f;
inline constexpr float kRuntimeDeringCosHi = 0.0f;

}  // namespace overcast::codec
