// The one error shape of every overcast module: a call that can fail returns Result<T, E>, a value
// or its module's Error; nothing throws across a module's API. Each module defines
//   - a code enum with pinned values (new codes are appended) and name(code) for every code,
//   - struct Error { Code code; ...; std::string message; } (CodedError<Code> where that is all),
//   - template <class T> using Result = overcast::Result<T, Error>;
// and OVERCAST_TRY / OVERCAST_TRY_ASSIGN pass an error on to the caller. Header-only, below codec.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace overcast {

/// The Error of a module whose errors are a code and a message: `kDefault` is the code of a
/// default-constructed one.
template <class Code, Code kDefault>
struct CodedError {
  Code code = kDefault;
  std::string message;  ///< human-readable; names the file, setting, cell or value involved
};

template <class T, class E>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(E error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return std::get<0>(v_); }
  const T& operator*() const& { return std::get<0>(v_); }
  const E& error() const& { return std::get<1>(v_); }
  E&& error() && { return std::get<1>(std::move(v_)); }

 private:
  std::variant<T, E> v_;
};

template <class E>
class [[nodiscard]] Result<void, E> {
 public:
  Result() = default;
  Result(E error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const E& error() const& { return error_; }
  E&& error() && { return std::move(error_); }

 private:
  E error_{};
  bool ok_ = true;
};

}  // namespace overcast

#define OVERCAST_CONCAT_INNER_(a, b) a##b
#define OVERCAST_CONCAT_(a, b) OVERCAST_CONCAT_INNER_(a, b)

/// Evaluates a Result; when it holds an error, returns that error from the enclosing function
/// (whose Result must take the same Error type).
#define OVERCAST_TRY(...)                                            \
  do {                                                               \
    auto&& overcast_try_result_ = (__VA_ARGS__);                     \
    if (!overcast_try_result_.ok()) return std::move(overcast_try_result_).error(); \
  } while (false)

/// `OVERCAST_TRY_ASSIGN(auto x, f());` declares (or assigns) x from f()'s value, or returns f()'s
/// error from the enclosing function.
#define OVERCAST_TRY_ASSIGN(lhs, ...) \
  OVERCAST_TRY_ASSIGN_IMPL_(OVERCAST_CONCAT_(overcast_try_value_, __LINE__), lhs, __VA_ARGS__)
#define OVERCAST_TRY_ASSIGN_IMPL_(tmp, lhs, ...)     \
  auto tmp = (__VA_ARGS__);                          \
  if (!tmp.ok()) return std::move(tmp).error();      \
  lhs = std::move(tmp).value()
