// The container versions this build of overcast reads and writes (spec/container.md).
#pragma once

#include <cstdint>

namespace overcast::format {

/// Newest container version this library writes. A reader accepts any file with this major
/// version (any minor); it rejects other majors.
inline constexpr std::uint16_t kContainerVersionMajor = 1;
inline constexpr std::uint16_t kContainerVersionMinor = 3;

}  // namespace overcast::format
