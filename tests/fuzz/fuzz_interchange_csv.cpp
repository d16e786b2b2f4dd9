// tools: the interchange CSV of `overcast convert` with its optional ray CSV
// (tools_interchange.cpp, spec/interchange.md). The input is the probe CSV, then optionally a NUL
// byte and the ray CSV. Rays are parsed with --occlusion-max-distance 10 and without it.
#include <optional>

#include "fuzz_common.hpp"
#include "fuzz_interchange_checks.hpp"
#include "tools_interchange.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  const std::string_view all = fuzz::as_text(data, size);
  const std::size_t nul = all.find('\0');
  const std::string_view probes = all.substr(0, nul);
  const std::string_view rays = nul == std::string_view::npos ? std::string_view() : all.substr(nul + 1);
  for (const std::optional<float> max_distance : {std::optional<float>(10.0f), std::optional<float>()}) {
    auto parsed = tools::parse_interchange_csv(probes, "probes.csv", rays, "rays.csv", max_distance);
    if (parsed) {
      fuzz::check_interchange(*parsed);
      if (parsed->has_rays()) OVERCAST_FUZZ_CHECK(max_distance.has_value());
    } else {
      const std::string& m = parsed.error().message;
      OVERCAST_FUZZ_CHECK(m.rfind("probes.csv", 0) == 0 || m.rfind("rays.csv", 0) == 0);
    }
  }
  return 0;
}
