// Open-time checks of the header and section table (spec/container.md sections 2-4). Every
// field is untrusted: sizes are compared with overflow-safe arithmetic before any use, and
// nothing is allocated until the table is known to fit inside the file.
#include <cstring>
#include <string>

#include "byte_io.hpp"
#include "layout.hpp"

namespace overcast::format::detail {
namespace {

Error err(ErrorCode code, std::uint64_t at, std::string msg) { return Error{code, at, std::move(msg)}; }

std::string n(std::uint64_t v) { return std::to_string(v); }

// True when the first bytes look like the identifier after CRLF <-> LF conversion.
bool looks_text_converted(std::span<const std::byte> f) {
  auto b = [&](std::size_t i) { return std::to_integer<std::uint8_t>(f[i]); };
  if (f.size() < 7 || b(0) != 0x89 || b(1) != 'O' || b(2) != 'V' || b(3) != 'C') return false;
  const bool crlf_to_lf = b(4) == 0x0A && b(5) == 0x1A;           // "\r\n" became "\n"
  const bool lf_to_crlf = b(4) == 0x0D && b(5) == 0x0D && b(6) == 0x0A;  // "\r\n" became "\r\r\n"
  return crlf_to_lf || lf_to_crlf;
}

Result<void> check_identifier(std::span<const std::byte> f) {
  const std::size_t k = std::min<std::size_t>(f.size(), kIdentifier.size());
  for (std::size_t i = 0; i < k; ++i) {
    if (std::to_integer<std::uint8_t>(f[i]) != kIdentifier[i]) {
      if (looks_text_converted(f)) {
        return err(ErrorCode::kBadMagic, i, "file identifier damaged by text-mode (CR/LF) conversion");
      }
      return err(ErrorCode::kBadMagic, i, "not an .ovc file: file identifier mismatch at byte " + n(i));
    }
  }
  if (f.size() < kIdentifier.size()) {
    return err(ErrorCode::kTruncated, f.size(), "file is " + n(f.size()) + " bytes, shorter than the identifier");
  }
  return {};
}

}  // namespace

Result<ParsedContainer> parse_container(std::span<const std::byte> f) {
  OVERCAST_TRY(check_identifier(f));
  if (f.size() < 12) return err(ErrorCode::kTruncated, f.size(), "file is " + n(f.size()) + " bytes, header truncated");
  ParsedContainer p;
  p.major = load<std::uint16_t>(f, hdr::kMajor);
  p.minor = load<std::uint16_t>(f, hdr::kMinor);
  if (p.major != kContainerVersionMajor) {
    return err(ErrorCode::kUnsupportedMajor, hdr::kMajor,
               "container version " + n(p.major) + "." + n(p.minor) + " is not supported (this reader knows " +
                   n(kContainerVersionMajor) + ".x)");
  }
  if (f.size() < kHeaderSize) {
    return err(ErrorCode::kTruncated, f.size(), "file is " + n(f.size()) + " bytes, header truncated");
  }
  p.header_size = load<std::uint32_t>(f, hdr::kHeaderSizeField);
  p.entry_size = load<std::uint32_t>(f, hdr::kEntrySizeField);
  const auto file_size = load<std::uint64_t>(f, hdr::kFileSize);
  const auto count = load<std::uint32_t>(f, hdr::kSectionCount);
  if (p.header_size < kHeaderSize || p.header_size % 8 != 0 || p.header_size > kMaxHeaderSize) {
    return err(ErrorCode::kBadHeader, hdr::kHeaderSizeField, "header_size " + n(p.header_size) + " out of range");
  }
  if (p.entry_size < kEntrySize || p.entry_size % 8 != 0 || p.entry_size > kMaxEntrySize) {
    return err(ErrorCode::kBadHeader, hdr::kEntrySizeField, "entry_size " + n(p.entry_size) + " out of range");
  }
  if (file_size > f.size()) {
    return err(ErrorCode::kTruncated, f.size(),
               "file is " + n(f.size()) + " bytes but its header says " + n(file_size) + " (truncated)");
  }
  if (file_size < f.size()) {
    return err(ErrorCode::kBadHeader, hdr::kFileSize,
               "file is " + n(f.size()) + " bytes but its header says " + n(file_size) + " (trailing bytes)");
  }
  if (file_size % kSectionAlignment != 0) {
    return err(ErrorCode::kBadHeader, hdr::kFileSize, "file_size " + n(file_size) + " is not a multiple of 4096");
  }
  // count < 2^32 and entry_size <= 1024: the product cannot overflow 64 bits.
  p.table_end = std::uint64_t{p.header_size} + std::uint64_t{count} * p.entry_size;
  if (p.table_end > file_size) {
    return err(ErrorCode::kBadHeader, hdr::kSectionCount,
               "section table of " + n(count) + " entries ends at byte " + n(p.table_end) + ", past the file end");
  }
  const auto stored_checksum = load<std::uint64_t>(f, hdr::kChecksum);
  const auto actual_checksum = header_checksum(f, p.table_end);
  if (stored_checksum != actual_checksum) {
    return err(ErrorCode::kHeaderChecksum, hdr::kChecksum, "header and section table checksum mismatch");
  }

  p.sections.reserve(count);  // bounded: the table fits in the file
  std::uint64_t cursor = align_up(p.table_end, kSectionAlignment);
  bool seen_known[16] = {};
  std::uint64_t zstd_decoded_total = 0;  // <= kMaxZstdDecodedTotal: no overflow
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint64_t e = p.header_size + std::uint64_t{i} * p.entry_size;
    const auto entry = f.subspan(e, p.entry_size);
    SectionInfo s;
    s.type = load<std::uint32_t>(entry, ent::kType);
    s.flags = load<std::uint32_t>(entry, ent::kFlags);
    const auto comp = load<std::uint8_t>(entry, ent::kCompression);
    s.record_version = load<std::uint32_t>(entry, ent::kRecordVersion);
    s.record_size = load<std::uint32_t>(entry, ent::kRecordSize);
    s.record_count = load<std::uint64_t>(entry, ent::kRecordCount);
    s.offset = load<std::uint64_t>(entry, ent::kOffset);
    s.stored_size = load<std::uint64_t>(entry, ent::kStoredSize);
    s.decoded_size = load<std::uint64_t>(entry, ent::kDecodedSize);
    s.hash = load<std::uint64_t>(entry, ent::kHash);
    const std::string what = "section " + n(i) + " ('" + section_type_name(s.type) + "')";
    if (comp > static_cast<std::uint8_t>(Compression::kZstd)) {
      return err(ErrorCode::kBadSectionTable, e + ent::kCompression, what + ": unknown compression " + n(comp));
    }
    s.compression = static_cast<Compression>(comp);
    if (s.offset % kSectionAlignment != 0) {
      return err(ErrorCode::kBadSectionTable, e + ent::kOffset,
                 what + ": offset " + n(s.offset) + " is not a multiple of 4096");
    }
    if (s.offset < cursor) {
      return err(ErrorCode::kBadSectionTable, e + ent::kOffset,
                 what + ": offset " + n(s.offset) + " overlaps the table or the previous section (first free byte " +
                     n(cursor) + ")");
    }
    if (!fits(s.offset, s.stored_size, file_size)) {
      return err(ErrorCode::kBadSectionTable, e + ent::kStoredSize,
                 what + ": " + n(s.stored_size) + " bytes at offset " + n(s.offset) + " run past the file end (" +
                     n(file_size) + ")");
    }
    if (s.compression == Compression::kNone && s.decoded_size != s.stored_size) {
      return err(ErrorCode::kBadSectionTable, e + ent::kDecodedSize,
                 what + ": uncompressed but decoded_size " + n(s.decoded_size) + " != stored_size " + n(s.stored_size));
    }
    if (is_known_section_type(s.type)) {
      const std::size_t slot = s.type < 256 ? s.type : s.type - 256 + 8;
      if (seen_known[slot]) {
        return err(ErrorCode::kBadSectionTable, e + ent::kType, what + ": second section of this type");
      }
      seen_known[slot] = true;
    }
    if (s.compression == Compression::kZstd) {
      OVERCAST_TRY(check_zstd_frame_header(s, f.subspan(s.offset, s.stored_size)));
      if (s.decoded_size > kMaxZstdDecodedTotal - zstd_decoded_total) {
        return err(ErrorCode::kDecompress, e + ent::kDecodedSize,
                   what + ": decoded_size " + n(s.decoded_size) +
                       (zstd_decoded_total == 0 ? "" : " on top of " + n(zstd_decoded_total) + " in earlier zstd sections") +
                       " is over the limit of " + n(kMaxZstdDecodedTotal) + " bytes (1 GiB) for the zstd sections of one file");
      }
      zstd_decoded_total += s.decoded_size;
    }
    if (!is_known_section_type(s.type) && s.required()) {
      return err(ErrorCode::kUnknownRequired, e + ent::kType,
                 what + ": unknown section type " + n(s.type) + " is marked required (written by a newer overcast?)");
    }
    cursor = align_up(s.offset + s.stored_size, kSectionAlignment);
    p.sections.push_back(s);
  }
  return p;
}

}  // namespace overcast::format::detail
