// What parse_interchange_json and parse_interchange_csv promise about data they accept.
#pragma once

#include <cmath>

#include <glm/geometric.hpp>

#include "fuzz_common.hpp"
#include "tools_interchange.hpp"

namespace overcast::fuzz {

inline void check_interchange(const tools::InterchangeData& d) {
  const bool rays = d.has_rays();
  if (rays) OVERCAST_FUZZ_CHECK(std::isfinite(d.occlusion_max_distance) && d.occlusion_max_distance > 0.0f);
  for (const tools::InterchangeProbe& p : d.probes) {
    OVERCAST_FUZZ_CHECK(finite(p.position));
    for (const glm::vec3& c : p.sh.c) OVERCAST_FUZZ_CHECK(finite(c));
    OVERCAST_FUZZ_CHECK(p.ray_directions.size() == p.ray_distances.size());
    if (!rays) {
      OVERCAST_FUZZ_CHECK(p.ray_directions.empty());
      continue;
    }
    OVERCAST_FUZZ_CHECK(p.ray_directions.size() >= 6);
    for (std::size_t i = 0; i < p.ray_directions.size(); ++i) {
      OVERCAST_FUZZ_CHECK(finite(p.ray_directions[i]));
      OVERCAST_FUZZ_CHECK(std::fabs(glm::length(p.ray_directions[i]) - 1.0f) < 1e-3f);
      const float t = p.ray_distances[i];
      OVERCAST_FUZZ_CHECK(std::isfinite(t) && t >= 0.0f && t <= d.occlusion_max_distance);
    }
  }
}

}  // namespace overcast::fuzz
