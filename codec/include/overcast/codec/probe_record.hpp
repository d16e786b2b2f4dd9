// SH3 RGB probe in 24 bytes (spec/records/probe_sh.md). The shipping engines' layouts used as
// comparison baselines (Unreal 28 bytes, Unity APV L2 32 bytes) live in bench/probe_baselines.hpp.
#pragma once

#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>

namespace overcast::codec {

/// Encodes a radiance SH3 probe (units: radiance, so irradiance E = sum A_l L_lm Y_lm).
/// Clamping (spec/records/probe_sh.md, "Input domain"): NaN coefficients become 0, infinities
/// the largest finite float; a negative band-0 channel encodes as 0; band-0 mean irradiance
/// above 261632 saturates; band coefficients beyond the representable range (only reachable by
/// implausible, strongly negative radiance) are clipped. Deterministic, allocation-free.
ProbeShRecord encode_probe_sh(const Sh3Rgb& radiance);
/// Decodes any 24 bytes to finite coefficients.
Sh3Rgb decode_probe_sh(const ProbeShRecord& record);

/// The record's error metric (spec/records/probe_sh.md): over a fixed set of 1024 spherical
/// Fibonacci normals n and the three channels, e(n, ch) = |E_test(n, ch) - E_ref(n, ch)| / S
/// with S = the peak irradiance of the reference over those normals and channels. `mean` and
/// `max` aggregate e over normals and channels. S <= 0 (a black or invalid reference) gives
/// the absolute error instead.
struct ProbeShError {
  float mean = 0.0f;
  float max = 0.0f;
};
ProbeShError probe_sh_irradiance_error(const Sh3Rgb& reference, const Sh3Rgb& test);

}  // namespace overcast::codec
