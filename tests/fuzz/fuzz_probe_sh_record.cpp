// codec: decode_probe_sh on any 24 bytes (spec/records/probe_sh.md: "decodes any 24 bytes to
// finite coefficients"), and re-encoding what was decoded decodes to finite values again.
#include <cstring>

#include "fuzz_common.hpp"
#include <overcast/codec/probe_record.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  for (std::size_t at = 0; at + sizeof(codec::ProbeShRecord) <= size; at += sizeof(codec::ProbeShRecord)) {
    codec::ProbeShRecord r;
    std::memcpy(r.bytes.data(), data + at, r.bytes.size());
    const codec::Sh3Rgb sh = codec::decode_probe_sh(r);
    for (const glm::vec3& c : sh.c) OVERCAST_FUZZ_CHECK(fuzz::finite(c));
    const codec::Sh3Rgb again = codec::decode_probe_sh(codec::encode_probe_sh(sh));
    for (const glm::vec3& c : again.c) OVERCAST_FUZZ_CHECK(fuzz::finite(c));
    if (at == 0) {  // the metric costs 1024 evaluations: the first record only
      const codec::ProbeShError e = codec::probe_sh_irradiance_error(sh, again);
      OVERCAST_FUZZ_CHECK(std::isfinite(e.mean) && std::isfinite(e.max) && e.mean <= e.max);
    }
  }
  // The encoder takes any floats (NaN, infinities included): raw input as coefficients.
  if (size >= sizeof(codec::Sh3Rgb)) {
    codec::Sh3Rgb raw;
    std::memcpy(raw.c.data(), data, sizeof(codec::Sh3Rgb));
    const codec::Sh3Rgb decoded = codec::decode_probe_sh(codec::encode_probe_sh(raw));
    for (const glm::vec3& c : decoded.c) OVERCAST_FUZZ_CHECK(fuzz::finite(c));
  }
  return 0;
}
