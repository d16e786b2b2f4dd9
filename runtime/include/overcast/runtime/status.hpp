// Errors of the runtime API. Nothing in overcast::runtime throws across its API: every call that
// can fail returns a Result, and the error carries a stable code an engine can switch on.
#pragma once

#include <cstdint>
#include <string>
#include <overcast/base/result.hpp>

namespace overcast::runtime {

/// Stable error codes (values frozen; new codes are appended).
enum class Errc : std::uint8_t {
  kOk = 0,
  kOverBudget = 1,       ///< the request cannot fit the hard byte budget (pinned/fixed set too big)
  kInvalidArgument = 2,  ///< the caller passed something the API does not accept
  kBadContainer = 3,     ///< the container cannot be opened or its lighting sections are inconsistent
  kNotResident = 4,      ///< no resident probe data covers the query
  kAtlasFull = 5,        ///< every block of the volumetric atlas is in use
  kLoadFailed = 6,       ///< a cell's data could not be loaded (kept failed, not retried)
};

/// "over_budget", "invalid_argument", ...
const char* errc_name(Errc code);
/// The same name, by the name every module's codes have.
inline const char* name(Errc code) { return errc_name(code); }

/// A code and a message that names the file, cell or value involved (base/result.hpp).
using Error = overcast::CodedError<Errc, Errc::kOk>;
/// A value or an Error (OVERCAST_TRY passes an error on).
template <class T>
using Result = overcast::Result<T, Error>;

}  // namespace overcast::runtime
