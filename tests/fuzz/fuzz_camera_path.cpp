// tools: the camera path CSVs of `overcast audit --camera-path` (parse_camera_path in
// tools_audit.cpp: x,y,z per line in metres) and of `overcast play --camera-path`
// (parse_play_path in tools_camera_path.cpp: the same rows, or x,y,z,tx,ty,tz look-at rows).
// Accepted positions must be finite and within the play path's bound, a look-at never at its eye.
#include "fuzz_common.hpp"
#include "tools_audit.hpp"
#include "tools_camera_path.hpp"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  auto path = tools::parse_camera_path(fuzz::as_text(data, size), "path.csv");
  if (path) {
    OVERCAST_FUZZ_CHECK(!path->empty());
    for (const glm::vec3& p : *path) OVERCAST_FUZZ_CHECK(fuzz::finite(p));
  } else {
    OVERCAST_FUZZ_CHECK(path.error().message.rfind("path.csv", 0) == 0);
  }
  auto play = tools::parse_play_path(fuzz::as_text(data, size), "play.csv");
  if (play) {
    OVERCAST_FUZZ_CHECK(!play->empty());
    for (const tools::PlayCamera& c : *play) {
      OVERCAST_FUZZ_CHECK(fuzz::finite(c.eye) && fuzz::finite(c.target) && c.eye != c.target);
      OVERCAST_FUZZ_CHECK(glm::all(glm::lessThanEqual(glm::abs(c.eye), glm::vec3(tools::kMaxPathCoordinate))));
    }
  } else {
    OVERCAST_FUZZ_CHECK(play.error().message.rfind("play.csv", 0) == 0);
  }
  return 0;
}
