// Test-only failure injection for write_file_atomic. Not part of the public API: tests include
// it from format/src to prove that a write failing midway leaves the destination untouched.
#pragma once

#include <cstdint>

namespace overcast::format::detail {

enum class AtomicWriteStep { kCreateTemp, kWrite, kFsync, kRename, kFsyncDir };

/// Called before each step (for kWrite: before each chunk, with the bytes written so far).
/// Returning true makes that step fail as if the system call had failed with EIO.
using AtomicWriteFailureHook = bool (*)(AtomicWriteStep step, std::uint64_t bytes_written);

/// nullptr (the default) disables injection. Not thread-safe: set it only in single-threaded tests.
void set_atomic_write_failure_hook(AtomicWriteFailureHook hook);

/// Bytes per write() call, so a test can fail between chunks.
inline constexpr std::uint64_t kAtomicWriteChunk = 64 * 1024;

}  // namespace overcast::format::detail
