// SH3 RGB probe in 24 bytes (spec/records/probe_sh.md), plus the shipping engines'
// layouts used as comparison baselines (Unreal 28 bytes, Unity APV L2 32 bytes).
#pragma once

#include "overcast/codec/records.hpp"
#include "overcast/codec/sh.hpp"

namespace overcast::codec {

/// Encodes a radiance SH3 probe. Non-finite or negative-DC input is clamped (documented).
ProbeShRecord encode_probe_sh(const Sh3Rgb& radiance);
/// Decodes any 24 bytes to finite coefficients.
Sh3Rgb decode_probe_sh(const ProbeShRecord& record);

}  // namespace overcast::codec
