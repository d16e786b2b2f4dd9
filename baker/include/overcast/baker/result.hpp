// Errors of the baker (scene loading, sky, probe lists, bake, shards, reference renders): values,
// no exceptions across the API. The codes are the baker's own, so a caller (the CLI's exit-code
// table) can tell a refused setting from an unreadable file or a failed Embree call without reading
// the message.
#pragma once

#include <cstdint>
#include <string>

#include <overcast/base/result.hpp>

namespace overcast::baker {

/// Stable codes (values frozen; new codes are appended, none is reused).
enum class ErrorCode : std::uint8_t {
  kInvalidArgument = 1,  ///< a setting or request the API does not accept ("bake settings: ...")
  kBadInput = 2,         ///< an input (scene, sky, probe list, shard file) is malformed or inconsistent
  kIo = 3,               ///< a file cannot be opened, read or written
  kTracer = 4,           ///< Embree failed: device creation, buffer allocation or scene build
  kCancelled = 5,        ///< the caller stopped the bake (before-tracing callback, BakeSettings::cancel)
  kShardMismatch = 6,    ///< valid shard files that do not make one bake (scene, settings, gap, overlap)
  kInternal = 7,         ///< a bake phase or an encoder (Draco, PNG, glTF writer) failed
};

/// Every code, in value order (for tables and tests that must cover them all).
inline constexpr ErrorCode kErrorCodes[] = {ErrorCode::kInvalidArgument, ErrorCode::kBadInput, ErrorCode::kIo,
                                            ErrorCode::kTracer, ErrorCode::kCancelled, ErrorCode::kShardMismatch,
                                            ErrorCode::kInternal};

/// "invalid_argument", "bad_input", "io", "tracer", "cancelled", "shard_mismatch", "internal".
constexpr const char* name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kBadInput: return "bad_input";
    case ErrorCode::kIo: return "io";
    case ErrorCode::kTracer: return "tracer";
    case ErrorCode::kCancelled: return "cancelled";
    case ErrorCode::kShardMismatch: return "shard_mismatch";
    case ErrorCode::kInternal: return "internal";
  }
  return "unknown";
}

/// A code and a message that names the file, setting or value involved (base/result.hpp).
using Error = overcast::CodedError<ErrorCode, ErrorCode::kInvalidArgument>;
/// A value or an Error (OVERCAST_TRY passes an error on).
template <class T>
using Result = overcast::Result<T, Error>;

}  // namespace overcast::baker
