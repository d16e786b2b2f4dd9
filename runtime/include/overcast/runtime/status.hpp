// Errors of the runtime API. Nothing in overcast::runtime throws across its API: every call that
// can fail returns a Result, and the error carries a stable code an engine can switch on.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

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

struct Error {
  Errc code = Errc::kOk;
  std::string message;  ///< human-readable; names the file, cell or value involved
};

/// A value or an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return std::get<0>(v_); }
  const T& operator*() const& { return std::get<0>(v_); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace overcast::runtime
