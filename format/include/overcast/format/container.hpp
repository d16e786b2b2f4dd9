// The .ovc container: a header, a section table, and sections each starting on a 4096-byte
// boundary (spec/container.md is the byte-exact definition). Low level: sections are typed
// byte ranges; lighting.hpp gives the typed lighting sections on top.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <overcast/format/result.hpp>
#include <overcast/format/version.hpp>

namespace overcast::format {

inline constexpr std::uint64_t kSectionAlignment = 4096;
/// zstd sections must decode with a window of at most this many bytes (hostile-file guard).
inline constexpr std::uint64_t kMaxZstdWindow = 8u << 20;
/// The decoded sizes of a file's zstd sections add up to at most this many bytes (1 GiB,
/// spec/container.md section 4): the most memory a reader that decodes every section holds for
/// them. Larger data is stored uncompressed (used in place; the file supplies every byte).
inline constexpr std::uint64_t kMaxZstdDecodedTotal = std::uint64_t{1} << 30;

/// Section types (spec/container.md, "Section types"). Values are frozen.
enum class SectionType : std::uint32_t {
  kMetadata = 1,            ///< UTF-8 JSON: tool version, source scene hash, settings
  kProbeLayout = 2,         ///< ProbeLayoutHeader + ProbePosition[count]
  kProbeSh = 3,             ///< codec SH3 probe records (24 bytes each), probe order
  kProbeOcclusion = 4,      ///< codec occlusion records (8 bytes each), probe order
  kMeshTable = 5,           ///< MeshEntry[count]
  kVertexLuminance = 6,     ///< codec hybrid vertex luminance (4 bytes each), mesh order
  kStreamingIndex = 7,      ///< StreamingIndexHeader + StreamingCell[count]
  kAuthoringProbeSh = 257,  ///< float SH3 RGB, 27 floats per probe (optional)
  kAuthoringOcclusion = 258,///< float occlusion fits (optional)
  kAuthoringVertex = 259,   ///< float base/directional luminance per vertex (optional)
  kMeshLighting = 260,      ///< 1.1: u32 MeshLighting per mesh (optional)
};

/// Short stable name ("probe_sh", ...) for tools and JSON; "unknown_<n>" for unknown types.
std::string section_type_name(std::uint32_t type);
/// True for types this build understands.
bool is_known_section_type(std::uint32_t type);

enum SectionFlags : std::uint32_t {
  kSectionRequired = 1u << 0,  ///< a reader that does not know the type must reject the file
};

enum class Compression : std::uint8_t { kNone = 0, kZstd = 1 };
std::string compression_name(Compression c);  // "none", "zstd"

/// One section entry as the reader sees it (decoded from the little-endian table).
struct SectionInfo {
  std::uint32_t type = 0;
  std::uint32_t flags = 0;
  Compression compression = Compression::kNone;
  std::uint32_t record_version = 0;  ///< per-section record-format version
  std::uint32_t record_size = 0;     ///< bytes per record (decoded); 0 = variable
  std::uint64_t record_count = 0;
  std::uint64_t offset = 0;        ///< from file start; multiple of kSectionAlignment
  std::uint64_t stored_size = 0;   ///< bytes in the file
  std::uint64_t decoded_size = 0;  ///< bytes after decompression (== stored_size when none)
  std::uint64_t hash = 0;          ///< XXH3-64 of the stored bytes
  bool required() const { return (flags & kSectionRequired) != 0; }
};

/// What the writer is given for one section. `data` is the decoded payload; the writer
/// compresses it when compression is kZstd.
struct SectionInput {
  std::uint32_t type = 0;
  std::uint32_t flags = kSectionRequired;
  Compression compression = Compression::kNone;
  std::uint32_t record_version = 1;
  std::uint32_t record_size = 0;
  std::uint64_t record_count = 0;
  std::vector<std::byte> data;
  /// Copy-through of a section from another file (convert keeps unknown optional sections):
  /// when set, `data` holds the *stored* bytes and `decoded_size` the decoded size, and the writer
  /// copies them without recompressing.
  bool pre_encoded = false;
  std::uint64_t decoded_size = 0;
  bool required() const { return (flags & kSectionRequired) != 0; }
};

struct WriteOptions {
  std::uint16_t version_major = kContainerVersionMajor;
  std::uint16_t version_minor = kContainerVersionMinor;
  int zstd_level = 19;
};

/// Serializes sections into container bytes. Deterministic: same sections, same bytes. Writes
/// any types and record fields it is given (tests and convert need that); the lighting rules of
/// spec/container.md 5.2 are enforced by bake_sections (lighting.hpp). Only major version 1.
Result<std::vector<std::byte>> write_container(std::span<const SectionInput> sections,
                                               const WriteOptions& options = {});

/// Size of the file write_container makes of sections storing `stored_sizes` bytes each (header,
/// section table, every section aligned to kSectionAlignment). For estimates before writing.
std::uint64_t container_file_size(std::span<const std::uint64_t> stored_sizes);
/// Most bytes a zstd section of `decoded_size` bytes can store (ZSTD_compressBound).
std::uint64_t zstd_stored_bound(std::uint64_t decoded_size);
/// Memory write_container takes to compress one section of `decoded_size` bytes at `level`: the
/// zstd context (its tables shrink to fit small inputs) and the output buffer.
std::uint64_t zstd_section_memory(std::uint64_t decoded_size, int level);

/// Writes atomically: temporary file in the destination's folder, fsync, rename, fsync of the
/// folder. On any error the destination is untouched and the temporary file is removed.
Result<void> write_container_file(const std::string& path, std::span<const SectionInput> sections,
                                  const WriteOptions& options = {});
/// Atomic write of arbitrary bytes (used by every tool that writes a file).
Result<void> write_file_atomic(const std::string& path, std::span<const std::byte> bytes);

/// A read-only, memory-mapped (or in-memory) container whose header and section table have been
/// checked: every offset and size is within the file, aligned, non-overlapping. Section hashes are
/// checked by validate() or verify_section(), not by open (so opening a big file is cheap).
/// How Container::open maps the file.
struct OpenOptions {
  /// Fault every page in at open (MAP_POPULATE). For callers that read the whole file right away
  /// (validate, convert): one kernel call instead of a page fault per page. Off by default so that
  /// opening a big file stays cheap for a runtime that streams cells on demand.
  bool prefault = false;
};

/// A read-only, opened container. Thread safety: every const member may be called from any
/// number of threads at once (the mapping is immutable and nothing is cached lazily); moving or
/// destroying it must not race with those calls.
class Container {
 public:
  /// Maps the file. Fails with a typed error, never crashes, on any content. The file must not be
  /// truncated by another process while mapped (that is a SIGBUS no reader can prevent); writers
  /// of overcast replace files by rename, which is safe.
  static Result<Container> open(const std::string& path);
  static Result<Container> open(const std::string& path, const OpenOptions& options);
  /// Uses caller memory (must outlive the Container); same checks as open().
  static Result<Container> from_memory(std::span<const std::byte> bytes);

  Container(Container&&) noexcept;
  Container& operator=(Container&&) noexcept;
  ~Container();

  std::uint16_t version_major() const;
  std::uint16_t version_minor() const;
  std::uint64_t file_size() const;
  std::span<const std::byte> bytes() const;  ///< the whole file
  std::uint32_t header_size() const;  ///< bytes of header (64 in 1.0; larger in newer minors)
  std::uint32_t entry_size() const;   ///< bytes per section table entry (64 in 1.0)
  std::uint64_t table_end() const;    ///< first byte after the section table

  std::span<const SectionInfo> sections() const;
  /// First section of the given type, or nullptr.
  const SectionInfo* find(SectionType type) const;

  /// Zero-copy view of an uncompressed section's bytes (kInvalidArgument for zstd sections).
  Result<std::span<const std::byte>> view(const SectionInfo& s) const;
  /// The stored bytes as they are in the file (compressed or not).
  std::span<const std::byte> stored_bytes(const SectionInfo& s) const;
  /// Decodes (or copies) the section into dst; dst.size() must be >= decoded_size. Never
  /// allocates more than the zstd decoder's bounded workspace.
  Result<void> decode_into(const SectionInfo& s, std::span<std::byte> dst) const;
  /// Decodes (or copies) the section into new memory of decoded_size bytes. decoded_size is not
  /// trusted for the allocation: the buffer grows as the zstd frame actually produces bytes, so a
  /// frame that declares more than it holds fails (OVC0010) having held at most three times what
  /// it produced (old and doubled buffer), never more than decoded_size <= kMaxZstdDecodedTotal
  /// plus the buffer being grown, and the decoder's bounded workspace (window <= 8 MiB).
  Result<std::vector<std::byte>> decode(const SectionInfo& s) const;
  /// Checks the section's XXH3-64 hash against its stored bytes.
  Result<void> verify_section(const SectionInfo& s) const;

 private:
  struct Impl;
  explicit Container(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// One numbered finding of validate().
struct Diagnostic {
  ErrorCode code = ErrorCode::kOk;
  std::uint64_t offset = 0;
  std::string message;
};

struct ValidationReport {
  bool valid = true;
  std::vector<Diagnostic> diagnostics;
};

/// The full check: header, table, every section hash, zstd decode sizes, and the content of every
/// known section (lighting.hpp's consistency rules). Never throws, never crashes.
ValidationReport validate_file(const std::string& path);
ValidationReport validate_memory(std::span<const std::byte> bytes);

}  // namespace overcast::format
