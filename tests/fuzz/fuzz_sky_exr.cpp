// baker: the OpenEXR lat-long sky of `overcast bake --sky FILE.exr` from memory (sky.cpp,
// Sky::load_exr_memory). A loaded sky gives finite, non-negative radiance in every direction.
#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include <overcast/baker/sky.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  auto sky = baker::Sky::load_exr_memory(fuzz::as_bytes(data, size), "sky.exr");
  if (!sky) {
    OVERCAST_FUZZ_CHECK(sky.error().message.rfind("sky.exr", 0) == 0);
    return 0;
  }
  OVERCAST_FUZZ_CHECK(sky->kind() == baker::Sky::Kind::kEnvironment);
  for (const glm::vec3& d : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, -1),
                             glm::normalize(glm::vec3(1, 0.2f, -0.3f)), glm::normalize(glm::vec3(-1, -0.7f, 0.01f))}) {
    const glm::vec3 l = sky->radiance(d);
    OVERCAST_FUZZ_CHECK(fuzz::finite(l) && l.x >= 0.0f && l.y >= 0.0f && l.z >= 0.0f);
  }
  return 0;
}
