// Shared pieces of the fuzz targets (tests/fuzz/README.md). Each fuzz_<name>.cpp defines
// LLVMFuzzerTestOneInput; the clang build (OVERCAST_FUZZ=ON) links it with libFuzzer, the
// ordinary build with standalone_main.cpp, which replays the checked-in inputs.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

#include <glm/vec3.hpp>

/// A broken invariant is a finding: report it and abort, which libFuzzer records as a crash and
/// the standalone driver as a failed test.
#define OVERCAST_FUZZ_CHECK(cond)                                                                   \
  do {                                                                                              \
    if (!(cond)) {                                                                                  \
      std::fprintf(stderr, "%s:%d: fuzz invariant failed: %s\n", __FILE__, __LINE__, #cond);       \
      std::abort();                                                                                 \
    }                                                                                               \
  } while (false)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace overcast::fuzz {

inline std::span<const std::byte> as_bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const std::byte*>(data), size};
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline bool finite(float v) { return std::isfinite(v); }
inline bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace overcast::fuzz
