// Byte positions of the header and table fields (spec/container.md, sections 2 and 3).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <overcast/format/container.hpp>

namespace overcast::format::detail {

inline constexpr std::array<std::uint8_t, 8> kIdentifier = {0x89, 'O', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};

inline constexpr std::uint32_t kHeaderSize = 64;  // written by 1.0; readers accept larger
inline constexpr std::uint32_t kEntrySize = 64;
inline constexpr std::uint32_t kMaxHeaderSize = 4096;
inline constexpr std::uint32_t kMaxEntrySize = 1024;
/// No zstd frame decodes to more than this many bytes per stored byte (an RLE block: 4 bytes,
/// 128 KiB), so larger decoded_size values are lies.
inline constexpr std::uint64_t kMaxZstdRatio = 32768;

namespace hdr {
inline constexpr std::size_t kMajor = 8, kMinor = 10, kHeaderSizeField = 12, kFileSize = 16,
                             kSectionCount = 24, kEntrySizeField = 28, kChecksum = 32;
}
namespace ent {
inline constexpr std::size_t kType = 0, kFlags = 4, kCompression = 8, kRecordVersion = 12,
                             kRecordSize = 16, kRecordCount = 24, kOffset = 32, kStoredSize = 40,
                             kDecodedSize = 48, kHash = 56;
}

/// XXH3-64 of [0, table_end) with the checksum field read as zero.
std::uint64_t header_checksum(std::span<const std::byte> file, std::uint64_t table_end);
std::uint64_t hash_bytes(std::span<const std::byte> bytes);

/// What the reader learnt from the header and table; every section range has been checked.
struct ParsedContainer {
  std::uint16_t major = 0;
  std::uint16_t minor = 0;
  std::uint32_t header_size = 0;
  std::uint32_t entry_size = 0;
  std::uint64_t table_end = 0;
  std::vector<SectionInfo> sections;
};

/// All of the open-time checks of spec/container.md section 2-4 (stops at the first failure).
Result<ParsedContainer> parse_container(std::span<const std::byte> file);

/// zstd frame-header checks done at open (window, declared content size, ratio bound).
Result<void> check_zstd_frame_header(const SectionInfo& s, std::span<const std::byte> stored);
/// Decodes one whole zstd frame into dst (dst.size() == s.decoded_size).
Result<void> zstd_decode(const SectionInfo& s, std::span<const std::byte> stored, std::span<std::byte> dst);
/// Decodes one whole zstd frame into new memory that grows with the bytes the frame produces.
Result<std::vector<std::byte>> zstd_decode_growing(const SectionInfo& s, std::span<const std::byte> stored);

}  // namespace overcast::format::detail
