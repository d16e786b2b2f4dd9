// For the container fuzz targets: a copy of the input with what random mutation almost never gets
// right put right (file_size and the 4096-byte length, every section hash, the header checksum),
// so that mutations also reach the section content checks behind them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include <xxhash.h>

namespace overcast::fuzz {

namespace ovc_detail {
inline std::uint64_t load(const std::vector<std::byte>& f, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  std::memcpy(&v, f.data() + at, n);  // little-endian host (x86-64, as the format)
  return v;
}
inline void store(std::vector<std::byte>& f, std::size_t at, std::uint64_t v, std::size_t n) {
  std::memcpy(f.data() + at, &v, n);
}
}  // namespace ovc_detail

/// Empty when the input does not start with the .ovc identifier or its table cannot be located
/// (then there is nothing to repair); otherwise the repaired copy (spec/container.md 2-3).
inline std::vector<std::byte> repaired_container(std::span<const std::byte> in) {
  using namespace ovc_detail;
  static constexpr std::uint8_t kId[8] = {0x89, 'O', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
  if (in.size() < 64 || in.size() > (std::size_t{1} << 30) || std::memcmp(in.data(), kId, 8) != 0) return {};
  const std::size_t size = (in.size() + 4095) / 4096 * 4096;
  std::vector<std::byte> f(in.begin(), in.end());
  f.resize(size, std::byte{0});
  store(f, 16, size, 8);  // file_size
  const std::uint64_t header_size = load(f, 12, 4);
  const std::uint64_t count = load(f, 24, 4);
  const std::uint64_t entry_size = load(f, 28, 4);
  if (header_size < 64 || header_size > 4096 || entry_size < 64 || entry_size > 1024) return {};
  const std::uint64_t table_end = header_size + count * entry_size;
  if (table_end > size) return {};
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::size_t e = static_cast<std::size_t>(header_size + i * entry_size);
    const std::uint64_t offset = load(f, e + 32, 8);
    const std::uint64_t stored = load(f, e + 40, 8);
    if (offset <= size && stored <= size - offset) {
      store(f, e + 56, XXH3_64bits(f.data() + offset, static_cast<std::size_t>(stored)), 8);
    }
  }
  store(f, 32, 0, 8);
  store(f, 32, XXH3_64bits(f.data(), static_cast<std::size_t>(table_end)), 8);
  return f;
}

/// The body of a container target's LLVMFuzzerTestOneInput: `exercise` runs on an aligned copy of
/// the input (sections are read in place and their records need the buffer 8-byte aligned, as a
/// mapping is), then again on its repaired copy when that differs, so mutations get past the
/// hashes and checksum.
template <class Exercise>
int exercise_as_is_and_repaired(const std::uint8_t* data, std::size_t size, Exercise&& exercise) {
  const auto in = std::span<const std::byte>(reinterpret_cast<const std::byte*>(data), size);
  const std::vector<std::byte> bytes(in.begin(), in.end());
  exercise(std::span<const std::byte>(bytes));
  const std::vector<std::byte> repaired = repaired_container(bytes);
  if (!repaired.empty() && repaired != bytes) exercise(std::span<const std::byte>(repaired));
  return 0;
}

}  // namespace overcast::fuzz
