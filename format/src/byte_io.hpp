// Little-endian field access on untrusted bytes. Everything goes through memcpy so no read is
// misaligned and no pointer into the file is ever dereferenced as a struct.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>

namespace overcast::format::detail {

// The on-disk structs (lighting.hpp) are memcpy'd as they are; that is only the spec's
// little-endian layout on a little-endian host.
static_assert(std::endian::native == std::endian::little, "overcast's container code assumes a little-endian host");

template <class T>
T load(std::span<const std::byte> bytes, std::size_t at) {
  static_assert(std::is_trivially_copyable_v<T>);
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  return v;
}

template <class T>
void store(std::span<std::byte> bytes, std::size_t at, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}

constexpr std::uint64_t align_up(std::uint64_t v, std::uint64_t a) { return (v + a - 1) / a * a; }

/// a + b <= limit, without overflow.
constexpr bool fits(std::uint64_t a, std::uint64_t b, std::uint64_t limit) { return a <= limit && b <= limit - a; }

}  // namespace overcast::format::detail
