// The deterministic writer and the atomic file write (spec/container.md sections 1-4).
#define ZSTD_STATIC_LINKING_ONLY
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include "atomic_write_hook.hpp"
#include "byte_io.hpp"
#include "layout.hpp"
#include <overcast/format/container.hpp>

namespace overcast::format {
namespace detail {
namespace {
AtomicWriteFailureHook g_failure_hook = nullptr;

bool inject(AtomicWriteStep step, std::uint64_t written) {
  return g_failure_hook != nullptr && g_failure_hook(step, written);
}
}  // namespace

void set_atomic_write_failure_hook(AtomicWriteFailureHook hook) { g_failure_hook = hook; }
}  // namespace detail

namespace {

struct CctxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};

Result<std::vector<std::byte>> zstd_compress(std::span<const std::byte> src, int level) {
  std::unique_ptr<ZSTD_CCtx, CctxDeleter> cctx(ZSTD_createCCtx());
  if (!cctx) return Error{ErrorCode::kIo, 0, "cannot create a zstd compressor (out of memory)"};
  // Window capped at 8 MiB (readers reject more); one thread so the bytes are deterministic.
  ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_windowLog, 23);
  ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_contentSizeFlag, 1);
  ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_checksumFlag, 0);
  std::vector<std::byte> out(ZSTD_compressBound(src.size()));
  const std::size_t n = ZSTD_compress2(cctx.get(), out.data(), out.size(), src.data(), src.size());
  if (ZSTD_isError(n)) return Error{ErrorCode::kInvalidArgument, 0, std::string("zstd: ") + ZSTD_getErrorName(n)};
  out.resize(n);
  return out;
}

}  // namespace

std::uint64_t container_file_size(std::span<const std::uint64_t> stored_sizes) {
  using namespace detail;
  std::uint64_t cursor = align_up(kHeaderSize + std::uint64_t{kEntrySize} * stored_sizes.size(), kSectionAlignment);
  for (std::uint64_t size : stored_sizes) cursor = align_up(cursor + size, kSectionAlignment);
  return cursor;
}

std::uint64_t zstd_stored_bound(std::uint64_t decoded_size) {
  return ZSTD_compressBound(static_cast<std::size_t>(decoded_size));
}

std::uint64_t zstd_section_memory(std::uint64_t decoded_size, int level) {
  // The level's tables for this source size, with the window zstd_compress sets (23): an upper
  // bound of what ZSTD_compress2 allocates for one section.
  ZSTD_compressionParameters p = ZSTD_getCParams(level, decoded_size, 0);
  p.windowLog = 23;
  return ZSTD_estimateCCtxSize_usingCParams(p) + zstd_stored_bound(decoded_size);
}

Result<std::vector<std::byte>> write_container(std::span<const SectionInput> sections, const WriteOptions& options) {
  using namespace detail;
  if (options.version_major != kContainerVersionMajor) {
    return Error{ErrorCode::kInvalidArgument, 0,
                 "this writer only writes container major version " + std::to_string(kContainerVersionMajor)};
  }
  if (sections.size() > 0xFFFFFFFFu) return Error{ErrorCode::kInvalidArgument, 0, "too many sections"};
  // Encode first: stored bytes either borrowed from the input or owned (compressed).
  std::vector<std::vector<std::byte>> owned(sections.size());
  std::vector<std::span<const std::byte>> stored(sections.size());
  std::vector<std::uint64_t> decoded(sections.size());
  std::uint64_t zstd_total = 0;  // decoded bytes of the zstd sections so far (readers cap it)
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const SectionInput& in = sections[i];
    const std::string what = "section " + std::to_string(i) + " ('" + section_type_name(in.type) + "')";
    if (in.compression != Compression::kNone && in.compression != Compression::kZstd) {
      return Error{ErrorCode::kInvalidArgument, 0, what + ": unknown compression"};
    }
    if (in.pre_encoded) {
      if (in.compression == Compression::kNone && in.decoded_size != in.data.size()) {
        return Error{ErrorCode::kInvalidArgument, 0, what + ": pre-encoded uncompressed data with decoded_size != size"};
      }
      stored[i] = in.data;
      decoded[i] = in.decoded_size;
      // Copied through as given (tests write hostile sizes on purpose); counted for the cap.
      if (in.compression == Compression::kZstd) zstd_total += std::min(in.decoded_size, kMaxZstdDecodedTotal + 1);
    } else if (in.compression == Compression::kZstd) {
      if (in.data.size() > kMaxZstdDecodedTotal - std::min(zstd_total, kMaxZstdDecodedTotal)) {
        return Error{ErrorCode::kInvalidArgument, 0,
                     what + ": " + std::to_string(in.data.size()) + " bytes would take the zstd sections past " +
                         std::to_string(kMaxZstdDecodedTotal) + " decoded bytes (1 GiB), more than readers accept; "
                         "store it uncompressed"};
      }
      auto c = zstd_compress(in.data, options.zstd_level);
      if (!c) return Error{c.error().code, 0, what + ": " + c.error().message};
      owned[i] = std::move(c.value());
      stored[i] = owned[i];
      decoded[i] = in.data.size();
      zstd_total += decoded[i];
    } else {
      stored[i] = in.data;
      decoded[i] = in.data.size();
    }
  }
  const std::uint64_t table_end = kHeaderSize + std::uint64_t{kEntrySize} * sections.size();
  std::vector<std::uint64_t> offsets(sections.size());
  std::uint64_t cursor = align_up(table_end, kSectionAlignment);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    offsets[i] = cursor;
    cursor = align_up(cursor + stored[i].size(), kSectionAlignment);
  }
  std::vector<std::byte> file(cursor);  // zero-filled: padding and reserved fields are zero
  std::span<std::byte> f(file);
  for (std::size_t k = 0; k < kIdentifier.size(); ++k) f[k] = std::byte{kIdentifier[k]};
  store<std::uint16_t>(f, hdr::kMajor, options.version_major);
  store<std::uint16_t>(f, hdr::kMinor, options.version_minor);
  store<std::uint32_t>(f, hdr::kHeaderSizeField, kHeaderSize);
  store<std::uint64_t>(f, hdr::kFileSize, cursor);
  store<std::uint32_t>(f, hdr::kSectionCount, static_cast<std::uint32_t>(sections.size()));
  store<std::uint32_t>(f, hdr::kEntrySizeField, kEntrySize);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const SectionInput& in = sections[i];
    const std::size_t e = kHeaderSize + i * kEntrySize;
    store<std::uint32_t>(f, e + ent::kType, in.type);
    store<std::uint32_t>(f, e + ent::kFlags, in.flags);
    store<std::uint8_t>(f, e + ent::kCompression, static_cast<std::uint8_t>(in.compression));
    store<std::uint32_t>(f, e + ent::kRecordVersion, in.record_version);
    store<std::uint32_t>(f, e + ent::kRecordSize, in.record_size);
    store<std::uint64_t>(f, e + ent::kRecordCount, in.record_count);
    store<std::uint64_t>(f, e + ent::kOffset, offsets[i]);
    store<std::uint64_t>(f, e + ent::kStoredSize, stored[i].size());
    store<std::uint64_t>(f, e + ent::kDecodedSize, decoded[i]);
    store<std::uint64_t>(f, e + ent::kHash, hash_bytes(stored[i]));
    if (!stored[i].empty()) std::memcpy(file.data() + offsets[i], stored[i].data(), stored[i].size());
  }
  store<std::uint64_t>(f, hdr::kChecksum, header_checksum(f, table_end));
  return file;
}

namespace {

Error sys_error(const std::string& what, const std::string& path, int e) {
  return Error{ErrorCode::kIo, 0, "cannot " + what + " '" + path + "': " + std::strerror(e)};
}

}  // namespace

Result<void> write_file_atomic(const std::string& path, std::span<const std::byte> bytes) {
  using detail::AtomicWriteStep;
  using detail::inject;
  namespace fs = std::filesystem;
  const fs::path dest(path);
  const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  // Same folder as the destination, so rename() is atomic (never crosses a file system).
  std::string tmpl = (dir / ("." + dest.filename().string() + ".tmp.XXXXXX")).string();
  int fd = inject(AtomicWriteStep::kCreateTemp, 0) ? (errno = EIO, -1) : ::mkstemp(tmpl.data());
  if (fd < 0) return sys_error("create a temporary file next to", path, errno);
  const std::string tmp = tmpl;
  auto fail = [&](const std::string& what, int e) -> Result<void> {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    return sys_error(what, path, e);
  };
  std::uint64_t written = 0;
  while (written < bytes.size()) {
    if (inject(AtomicWriteStep::kWrite, written)) return fail("write", EIO);
    const std::size_t chunk = static_cast<std::size_t>(std::min<std::uint64_t>(detail::kAtomicWriteChunk, bytes.size() - written));
    const ssize_t n = ::write(fd, bytes.data() + written, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write", errno);
    }
    written += static_cast<std::uint64_t>(n);
  }
  if (inject(AtomicWriteStep::kFsync, written)) return fail("fsync", EIO);
  // mkstemp makes 0600 files: keep the mode of the file being replaced, else the usual 0644.
  struct stat old {};
  ::fchmod(fd, ::stat(path.c_str(), &old) == 0 ? (old.st_mode & 07777) : 0644);
  if (::fsync(fd) != 0) return fail("fsync", errno);
  const int fd_to_close = fd;
  fd = -1;
  if (::close(fd_to_close) != 0) return fail("close", errno);
  if (inject(AtomicWriteStep::kRename, written)) return fail("rename into", EIO);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail("rename into", errno);
  // The rename is durable only once the folder entry is on disk.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    int e = 0;
    if (inject(AtomicWriteStep::kFsyncDir, written)) {
      e = EIO;
    } else if (::fsync(dfd) != 0) {
      e = errno;
    }
    const bool bad = e != 0;
    ::close(dfd);
    // The new file is already in place: reporting the failure is all that is left to do.
    if (bad) return sys_error("fsync the folder of", path, e);
  }
  return {};
}

Result<void> write_container_file(const std::string& path, std::span<const SectionInput> sections,
                                  const WriteOptions& options) {
  auto bytes = write_container(sections, options);
  if (!bytes) return bytes.error();
  return write_file_atomic(path, bytes.value());
}

}  // namespace overcast::format
