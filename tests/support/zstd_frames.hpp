// Hand-built zstd frames (RFC 8878) for the tests of hostile input: the container reader, the CLI
// and the fuzz regression generator use the same lying frame.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <overcast/format/container.hpp>

namespace overcast::test {

/// A zstd frame whose header declares `content_size` bytes (8-byte frame content size, a 1 MiB
/// window, not single-segment, so the window check passes) but holds only `payload` bytes in raw
/// blocks of at most 128 KiB: enough stored bytes for the reader's 32768:1 ratio rule, far too few
/// for what it declares.
inline std::vector<std::byte> lying_zstd_frame(std::uint64_t content_size, std::size_t payload) {
  std::vector<std::uint8_t> f = {0x28, 0xB5, 0x2F, 0xFD, 0xC0, 0x50};  // magic; FCS 8 bytes, window 2^20
  for (int i = 0; i < 8; ++i) f.push_back(static_cast<std::uint8_t>(content_size >> (8 * i)));
  std::size_t left = payload;
  do {
    const std::size_t n = std::min<std::size_t>(left, 128 * 1024);
    left -= n;
    const std::uint32_t block = static_cast<std::uint32_t>(n << 3) | (left == 0 ? 1u : 0u);  // raw, last
    f.push_back(static_cast<std::uint8_t>(block & 0xFF));
    f.push_back(static_cast<std::uint8_t>((block >> 8) & 0xFF));
    f.push_back(static_cast<std::uint8_t>((block >> 16) & 0xFF));
    f.insert(f.end(), n, 7);
  } while (left > 0);
  std::vector<std::byte> out(f.size());
  std::memcpy(out.data(), f.data(), f.size());
  return out;
}

/// Makes every section of `type` in `sections` a pre-encoded zstd section holding
/// lying_zstd_frame(claimed, payload) and declaring `claimed` decoded bytes; written with the
/// writer's hashes and checksum, only the decoded size is a lie.
inline void replace_with_lying_frame(std::vector<format::SectionInput>& sections,
                                     format::SectionType type, std::uint64_t claimed,
                                     std::size_t payload) {
  for (auto& s : sections) {
    if (s.type != static_cast<std::uint32_t>(type)) continue;
    s.compression = format::Compression::kZstd;
    s.data = lying_zstd_frame(claimed, payload);
    s.pre_encoded = true;
    s.decoded_size = claimed;
  }
}

}  // namespace overcast::test
