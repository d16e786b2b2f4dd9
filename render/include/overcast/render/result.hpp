// Errors of the render module and its backends (CPU, Vulkan): values, no exceptions across the API.
#pragma once

#include <cstdint>
#include <string>

#include <overcast/base/result.hpp>

namespace overcast::render {

/// Stable codes (values frozen; new codes are appended).
enum class ErrorCode : std::uint8_t {
  kNoDevice = 1,         ///< no Vulkan driver or no device meeting the requirements
  kVulkan = 2,           ///< a Vulkan call failed (message names it and the VkResult)
  kInvalidArgument = 3,  ///< the scene or request breaks a documented precondition
  kIo = 4,               ///< an output file could not be written
};

/// "no_device", "vulkan", "invalid_argument", "io".
constexpr const char* name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kNoDevice: return "no_device";
    case ErrorCode::kVulkan: return "vulkan";
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kIo: return "io";
  }
  return "unknown";
}

/// A code and a message (base/result.hpp).
using Error = overcast::CodedError<ErrorCode, ErrorCode::kInvalidArgument>;
/// A value or an Error (OVERCAST_TRY passes an error on).
template <class T>
using Result = overcast::Result<T, Error>;

}  // namespace overcast::render
