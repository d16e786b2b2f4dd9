// baker: the explicit probe positions of `overcast bake --probes` (probe_file.cpp), the same
// text read as JSON and as CSV. Accepted positions must be finite and there must be some.
#include "fuzz_common.hpp"
#include <overcast/baker/bake.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  for (const char* name : {"probes.json", "probes.csv"}) {
    auto probes = baker::parse_probe_positions(fuzz::as_text(data, size), name);
    if (probes) {
      OVERCAST_FUZZ_CHECK(!probes->empty());
      for (const glm::vec3& p : *probes) OVERCAST_FUZZ_CHECK(fuzz::finite(p));
    } else {
      OVERCAST_FUZZ_CHECK(probes.error().message.rfind(name, 0) == 0);
    }
  }
  return 0;
}
