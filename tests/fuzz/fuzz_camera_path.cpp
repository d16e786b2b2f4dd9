// tools: the camera path CSV of `overcast audit --camera-path` (parse_camera_path in
// tools_audit.cpp): x,y,z per line in metres. Accepted positions must be finite.
#include "fuzz_common.hpp"
#include "tools_audit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  auto path = tools::parse_camera_path(fuzz::as_text(data, size), "path.csv");
  if (path) {
    OVERCAST_FUZZ_CHECK(!path->empty());
    for (const glm::vec3& p : *path) OVERCAST_FUZZ_CHECK(fuzz::finite(p));
  } else {
    OVERCAST_FUZZ_CHECK(path.error().message.rfind("path.csv", 0) == 0);
  }
  return 0;
}
