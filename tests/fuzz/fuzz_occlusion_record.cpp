// codec: decode_occlusion on any 8 bytes and any max_distance (spec/records/occlusion.md:
// "unpacks any 8 bytes to a finite fit with an orthonormal frame"), also under the study layouts
// of detail:: (an invalid layout decodes the default fit), and the reconstruction on the result.
#include <cstring>

#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include <overcast/codec/occlusion.hpp>

namespace {

using namespace overcast;

bool orthonormal(const codec::OcclusionFit& f) {
  const glm::vec3 a(f.primary[0], f.primary[1], f.primary[2]);
  const glm::vec3 b(f.secondary[0], f.secondary[1], f.secondary[2]);
  return std::fabs(glm::length(a) - 1.0f) < 1e-3f && std::fabs(glm::length(b) - 1.0f) < 1e-3f &&
         std::fabs(glm::dot(a, b)) < 1e-3f;
}

void check_fit(const codec::OcclusionFit& f, float max_distance) {
  for (float v : f.primary) OVERCAST_FUZZ_CHECK(std::isfinite(v));
  for (float v : f.secondary) OVERCAST_FUZZ_CHECK(std::isfinite(v));
  for (float d : f.depth) OVERCAST_FUZZ_CHECK(std::isfinite(d) && d >= 0.0f);
  OVERCAST_FUZZ_CHECK(orthonormal(f));
  for (const glm::vec3& dir : {glm::vec3(0, 1, 0), glm::normalize(glm::vec3(1, -2, 0.5f))}) {
    const float depth = codec::occlusion_depth(f, dir);
    OVERCAST_FUZZ_CHECK(std::isfinite(depth));
    const float v = codec::occlusion_visibility(depth, 0.5f * max_distance);
    OVERCAST_FUZZ_CHECK(v >= 0.0f && v <= 1.0f);
    // The box reading of the same bytes (record version 2: spec/records/occlusion.md): positive, never
    // NaN; the visibility stays a weight.
    const float box = codec::occlusion_depth(f, dir, codec::OcclusionModel::kBox);
    OVERCAST_FUZZ_CHECK(!std::isnan(box) && box >= 0.0f);
    const float vb = codec::occlusion_visibility(box, 0.5f * max_distance);
    OVERCAST_FUZZ_CHECK(vb >= 0.0f && vb <= 1.0f);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 12) return 0;
  codec::OcclusionRecord record;
  std::memcpy(&record.bits, data, 8);
  float max_distance = 0.0f;
  std::memcpy(&max_distance, data + 8, 4);
  // The decoder's contract is about max_distance values a file can hold: finite and > 0.
  if (!std::isfinite(max_distance) || max_distance <= 0.0f || max_distance > 1e6f) max_distance = 8.0f;
  check_fit(codec::decode_occlusion(record, max_distance), max_distance);
  const codec::OcclusionFit fit = codec::decode_occlusion(record, max_distance);
  check_fit(codec::decode_occlusion(codec::encode_occlusion(fit, max_distance), max_distance), max_distance);
  if (size >= 20) {
    codec::detail::OcclusionLayout layout;
    layout.sf_bits = data[12] % 40;
    layout.rot_bits = data[13] % 40;
    layout.depth_bits = data[14] % 16;
    layout.quantization = static_cast<codec::detail::DepthQuantization>(data[15] % 3);
    float stops = 10.0f;
    std::memcpy(&stops, data + 16, 4);
    if (std::isfinite(stops) && stops > 0.0f && stops < 64.0f) layout.log_stops = stops;
    const codec::OcclusionFit f = codec::detail::decode_occlusion(record, max_distance, layout);
    check_fit(f, max_distance);
    check_fit(codec::detail::decode_occlusion(codec::detail::encode_occlusion(f, max_distance, layout),
                                              max_distance, layout),
              max_distance);
  }
  return 0;
}
