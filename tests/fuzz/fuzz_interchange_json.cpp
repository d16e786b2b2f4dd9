// tools: the interchange JSON of `overcast convert` (tools_interchange.cpp, spec/interchange.md).
// Accepted data must be what the format promises: finite positions and SH, rays all-or-nothing,
// at least 6 unit-direction rays per probe with distances in [0, occlusion_max_distance].
#include "fuzz_common.hpp"
#include "fuzz_interchange_checks.hpp"
#include "tools_interchange.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = overcast::tools::parse_interchange_json(overcast::fuzz::as_text(data, size), "fuzz.json");
  if (parsed) {
    overcast::fuzz::check_interchange(*parsed);
  } else {
    OVERCAST_FUZZ_CHECK(parsed.error().message.rfind("fuzz.json", 0) == 0);
  }
  return 0;
}
