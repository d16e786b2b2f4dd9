// codec: decode_vertex_luminance on any 4 bytes (spec/records/vertex_luminance.md: finite and
// non-negative), the code round trip, and combine_hybrid's documented brightness rule.
#include <algorithm>
#include <cstring>

#include "fuzz_common.hpp"
#include <overcast/codec/vertex_luminance.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  for (std::size_t at = 0; at + 4 <= size; at += 4) {
    codec::VertexLuminanceRecord r;
    std::memcpy(&r.bits, data + at, 4);
    const codec::VertexLuminance v = codec::decode_vertex_luminance(r);
    OVERCAST_FUZZ_CHECK(std::isfinite(v.base) && v.base >= 0.0f);
    OVERCAST_FUZZ_CHECK(std::isfinite(v.directional) && v.directional >= 0.0f);
    // Every code is exact: encoding the decoded value gives the same record.
    OVERCAST_FUZZ_CHECK(codec::encode_vertex_luminance(v).bits == r.bits);
    float raw = 0.0f;
    std::memcpy(&raw, data + at, 4);  // the encoder takes any float (NaN, inf, negative)
    const float back = codec::decode_luminance_log16(codec::encode_luminance_log16(raw));
    OVERCAST_FUZZ_CHECK(std::isfinite(back) && back >= 0.0f);
    // A cosine (or NaN, which counts as 0) and finite probe irradiance, negative lobes included.
    const float n_dot_l = std::isnan(raw) ? raw : std::clamp(raw, -1.0f, 1.0f);
    const glm::vec3 probe(0.25f, -1.0f, std::isfinite(raw) ? raw : 2.0f);
    const glm::vec3 e = codec::combine_hybrid(v, n_dot_l, probe);
    OVERCAST_FUZZ_CHECK(fuzz::finite(e) && e.x >= 0.0f && e.y >= 0.0f && e.z >= 0.0f);
  }
  return 0;
}
