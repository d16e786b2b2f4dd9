// A container-layer error passed on by the baker, under the baker's codes (result.hpp).
#pragma once

#include <overcast/baker/result.hpp>
#include <overcast/format/result.hpp>

namespace overcast::baker::detail {

/// The same message; kIo stays an I/O failure, a refused argument stays one, and anything the
/// container layer found wrong with the bytes is bad input.
inline Error from_format(format::Error e) {
  const ErrorCode code = e.code == format::ErrorCode::kIo                ? ErrorCode::kIo
                         : e.code == format::ErrorCode::kInvalidArgument ? ErrorCode::kInvalidArgument
                                                                         : ErrorCode::kBadInput;
  return Error{code, std::move(e.message)};
}

}  // namespace overcast::baker::detail
