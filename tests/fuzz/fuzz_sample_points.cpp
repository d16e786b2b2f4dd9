// tools: the points file of `overcast sample --points` (tools_points.cpp): x,y,z,nx,ny,nz per
// line. Accepted points are finite with unit normals.
#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include "tools_points.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  auto points = tools::parse_sample_points(fuzz::as_text(data, size), "points.csv");
  if (points) {
    for (const tools::SamplePoint& p : *points) {
      OVERCAST_FUZZ_CHECK(fuzz::finite(p.p) && fuzz::finite(p.n));
      OVERCAST_FUZZ_CHECK(std::fabs(glm::length(p.n) - 1.0f) < 1e-4f);
    }
  } else {
    OVERCAST_FUZZ_CHECK(points.error().message.rfind("points.csv:", 0) == 0);
  }
  return 0;
}
