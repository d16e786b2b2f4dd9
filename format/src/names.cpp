// Stable names of codes, section types and compressions (spec/container.md sections 5 and 7).
#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t on the stack
#include <xxhash.h>

#include <cstdio>

#include "layout.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/result.hpp>

namespace overcast::format {

std::string error_code_name(ErrorCode code) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "OVC%04u", static_cast<unsigned>(code));
  return buf;
}

const char* name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kIo: return "io";
    case ErrorCode::kTruncated: return "truncated";
    case ErrorCode::kBadMagic: return "bad_magic";
    case ErrorCode::kUnsupportedMajor: return "unsupported_major";
    case ErrorCode::kBadHeader: return "bad_header";
    case ErrorCode::kHeaderChecksum: return "header_checksum";
    case ErrorCode::kBadSectionTable: return "bad_section_table";
    case ErrorCode::kUnknownRequired: return "unknown_required";
    case ErrorCode::kSectionHash: return "section_hash";
    case ErrorCode::kDecompress: return "decompress";
    case ErrorCode::kBadSectionContent: return "bad_section_content";
    case ErrorCode::kBufferTooSmall: return "buffer_too_small";
    case ErrorCode::kNotFound: return "not_found";
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kNonZeroPadding: return "non_zero_padding";
  }
  return "unknown";
}

std::string to_string(const Error& e) {
  return error_code_name(e.code) + " at byte " + std::to_string(e.offset) + ": " + e.message;
}

std::string section_type_name(std::uint32_t type) {
  switch (static_cast<SectionType>(type)) {
    case SectionType::kMetadata: return "metadata";
    case SectionType::kProbeLayout: return "probe_layout";
    case SectionType::kProbeSh: return "probe_sh";
    case SectionType::kProbeOcclusion: return "probe_occlusion";
    case SectionType::kMeshTable: return "mesh_table";
    case SectionType::kVertexLuminance: return "vertex_luminance";
    case SectionType::kStreamingIndex: return "streaming_index";
    case SectionType::kAuthoringProbeSh: return "authoring_probe_sh";
    case SectionType::kAuthoringOcclusion: return "authoring_occlusion";
    case SectionType::kAuthoringVertex: return "authoring_vertex";
    case SectionType::kMeshLighting: return "mesh_lighting";
  }
  return "unknown_" + std::to_string(type);
}

bool is_known_section_type(std::uint32_t type) { return section_type_name(type).rfind("unknown_", 0) != 0; }

std::string compression_name(Compression c) {
  switch (c) {
    case Compression::kNone: return "none";
    case Compression::kZstd: return "zstd";
  }
  return "unknown_" + std::to_string(static_cast<unsigned>(c));
}

namespace detail {

std::uint64_t hash_bytes(std::span<const std::byte> bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

std::uint64_t header_checksum(std::span<const std::byte> file, std::uint64_t table_end) {
  // Streamed so the checksum field counts as zero without copying the table.
  XXH3_state_t state;
  XXH3_64bits_reset(&state);
  const std::byte zeros[8] = {};
  XXH3_64bits_update(&state, file.data(), hdr::kChecksum);
  XXH3_64bits_update(&state, zeros, sizeof zeros);
  XXH3_64bits_update(&state, file.data() + hdr::kChecksum + 8, table_end - hdr::kChecksum - 8);
  return XXH3_64bits_digest(&state);
}

}  // namespace detail
}  // namespace overcast::format
