// Hybrid vertex lighting: separate object so that users of the probe model alone need no vertex codec.
#include <glm/geometric.hpp>

#include "overcast/codec/vertex_luminance.hpp"
#include "overcast/runtime/lighting.hpp"

namespace overcast::runtime {

glm::vec3 shade_hybrid(codec::VertexLuminanceRecord vertex, const glm::vec3& n, const codec::Sh3Rgb& radiance) {
  const codec::VertexLuminance v = codec::decode_vertex_luminance(vertex);
  const codec::DominantLight light = codec::sh3_extract_dominant(radiance);
  return codec::combine_hybrid(v, glm::dot(n, light.direction), irradiance(radiance, n));
}

}  // namespace overcast::runtime
