// Hybrid vertex lighting: separate object so that users of the probe model alone need no vertex codec.
#include <glm/geometric.hpp>

#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/runtime/lighting.hpp>

namespace overcast::runtime {

glm::vec3 shade_hybrid(codec::VertexLuminanceRecord vertex, std::uint32_t record_version, const glm::vec3& n,
                       const codec::Sh3Rgb& radiance) {
  // As the renderers shade it (full visibility): the chroma of the probe-lit irradiance at n; for
  // version-1 records the cosine against the probes' light masked to the hemisphere around n.
  const codec::VertexLuminance v = codec::decode_vertex_luminance(vertex);
  const glm::vec3 d = codec::sh3_dominant_direction(codec::sh3_mask_hemisphere(radiance, n));
  return codec::combine_hybrid(v, codec::hybrid_cosine(record_version, glm::dot(n, d)),
                               shade_probe_lit(radiance, n).irradiance);
}

}  // namespace overcast::runtime
