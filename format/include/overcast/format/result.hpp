// Errors are values: nothing in format/ (or any overcast library) throws across its API.
#pragma once

#include <cstdint>
#include <string>
#include <overcast/base/result.hpp>

namespace overcast::format {

/// Numbered diagnostics, printed as OVC#### (spec/container.md lists every code). The numbers
/// are frozen: new codes are appended, none is reused.
enum class ErrorCode : std::uint16_t {
  kOk = 0,
  kIo = 1,                  ///< OVC0001: cannot open, read, map or write a file
  kTruncated = 2,           ///< OVC0002: file shorter than its header or its declared size
  kBadMagic = 3,            ///< OVC0003: file identifier wrong (not .ovc, or text-mode damage)
  kUnsupportedMajor = 4,    ///< OVC0004: major version this reader does not know
  kBadHeader = 5,           ///< OVC0005: header field out of range
  kHeaderChecksum = 6,      ///< OVC0006: header + section table checksum mismatch
  kBadSectionTable = 7,     ///< OVC0007: section entry out of range, overlapping or misaligned
  kUnknownRequired = 8,     ///< OVC0008: unknown section type marked required
  kSectionHash = 9,         ///< OVC0009: stored bytes do not match the section hash
  kDecompress = 10,         ///< OVC0010: zstd frame invalid, window too large or size mismatch
  kBadSectionContent = 11,  ///< OVC0011: a known section's payload is inconsistent
  kBufferTooSmall = 12,     ///< OVC0012: caller-provided buffer is too small
  kNotFound = 13,           ///< OVC0013: requested section absent
  kInvalidArgument = 14,    ///< OVC0014: caller passed something the API does not accept
  kNonZeroPadding = 15,     ///< OVC0015: padding bytes between sections are not zero
};

struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::uint64_t offset = 0;  ///< byte offset in the file the problem was found at (0 if n/a)
  std::string message;       ///< human-readable, names the field and the value
};

/// "OVC0007" for ErrorCode::kBadSectionTable.
std::string error_code_name(ErrorCode code);
/// "bad_section_table" for ErrorCode::kBadSectionTable (snake case of the enumerator).
const char* name(ErrorCode code);
/// "OVC0007 at byte 96: ..." 
std::string to_string(const Error& e);

/// A value or an Error (base/result.hpp; OVERCAST_TRY passes an error on).
template <class T>
using Result = overcast::Result<T, Error>;

}  // namespace overcast::format
