// The reader: maps the file, runs every open-time check, then hands out views.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "byte_io.hpp"
#include "layout.hpp"
#include <overcast/format/container.hpp>

namespace overcast::format {

struct Container::Impl {
  void* map = nullptr;
  std::size_t map_size = 0;
  std::span<const std::byte> bytes;
  detail::ParsedContainer parsed;
  ~Impl() {
    if (map != nullptr) ::munmap(map, map_size);
  }
};

Container::Container(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Container::Container(Container&&) noexcept = default;
Container& Container::operator=(Container&&) noexcept = default;
Container::~Container() = default;

namespace {

Error io_error(const std::string& path, const std::string& what, int e) {
  return Error{ErrorCode::kIo, 0, "cannot " + what + " '" + path + "': " + std::strerror(e)};
}

Error with_path(const std::string& path, Error e) {
  e.message = path + ": " + e.message;
  return e;
}

// The stored bytes of `s` (a caller may pass a copy it made: checked against this file, not
// trusted), after the checks decode and decode_into share: inside the file, a known compression,
// and decoded_size == stored_size when uncompressed.
Result<std::span<const std::byte>> decodable_bytes(std::span<const std::byte> bytes, const SectionInfo& s) {
  if (!detail::fits(s.offset, s.stored_size, bytes.size())) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "section is not inside this container"};
  }
  if (s.compression == Compression::kNone && s.decoded_size != s.stored_size) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "uncompressed section with decoded_size != stored_size"};
  }
  if (s.compression != Compression::kNone && s.compression != Compression::kZstd) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "unknown compression"};
  }
  return bytes.subspan(s.offset, s.stored_size);
}

}  // namespace

Result<Container> Container::open(const std::string& path) { return open(path, OpenOptions{}); }

Result<Container> Container::open(const std::string& path, const OpenOptions& options) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path, "open", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return io_error(path, "stat", e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{ErrorCode::kIo, 0, "cannot read '" + path + "': not a regular file"};
  }
  auto impl = std::make_unique<Impl>();
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > 0) {
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | (options.prefault ? MAP_POPULATE : 0), fd, 0);
    if (m == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      return io_error(path, "map", e);
    }
    impl->map = m;
    impl->map_size = size;
    impl->bytes = std::span<const std::byte>(static_cast<const std::byte*>(m), size);
  }
  ::close(fd);  // the mapping keeps the file alive
  auto parsed = detail::parse_container(impl->bytes);
  if (!parsed) return with_path(path, parsed.error());
  impl->parsed = std::move(parsed.value());
  return Container(std::move(impl));
}

Result<Container> Container::from_memory(std::span<const std::byte> bytes) {
  auto impl = std::make_unique<Impl>();
  impl->bytes = bytes;
  auto parsed = detail::parse_container(bytes);
  if (!parsed) return parsed.error();
  impl->parsed = std::move(parsed.value());
  return Container(std::move(impl));
}

std::uint16_t Container::version_major() const { return impl_->parsed.major; }
std::uint16_t Container::version_minor() const { return impl_->parsed.minor; }
std::uint64_t Container::file_size() const { return impl_->bytes.size(); }
std::span<const std::byte> Container::bytes() const { return impl_->bytes; }
std::span<const SectionInfo> Container::sections() const { return impl_->parsed.sections; }
std::uint32_t Container::header_size() const { return impl_->parsed.header_size; }
std::uint32_t Container::entry_size() const { return impl_->parsed.entry_size; }
std::uint64_t Container::table_end() const { return impl_->parsed.table_end; }

const SectionInfo* Container::find(SectionType type) const {
  for (const auto& s : impl_->parsed.sections) {
    if (s.type == static_cast<std::uint32_t>(type)) return &s;
  }
  return nullptr;
}

std::span<const std::byte> Container::stored_bytes(const SectionInfo& s) const {
  // s may be a caller-made copy: re-check it against this file rather than trust it.
  if (!detail::fits(s.offset, s.stored_size, impl_->bytes.size())) return {};
  return impl_->bytes.subspan(s.offset, s.stored_size);
}

Result<std::span<const std::byte>> Container::view(const SectionInfo& s) const {
  if (s.compression != Compression::kNone) {
    return Error{ErrorCode::kInvalidArgument, s.offset,
                 "section '" + section_type_name(s.type) + "' is zstd-compressed: use decode_into"};
  }
  if (!detail::fits(s.offset, s.stored_size, impl_->bytes.size())) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "section is not inside this container"};
  }
  return impl_->bytes.subspan(s.offset, s.stored_size);
}

Result<void> Container::decode_into(const SectionInfo& s, std::span<std::byte> dst) const {
  if (dst.size() < s.decoded_size) {
    return Error{ErrorCode::kBufferTooSmall, s.offset,
                 "section '" + section_type_name(s.type) + "' decodes to " + std::to_string(s.decoded_size) +
                     " bytes, the buffer holds " + std::to_string(dst.size())};
  }
  OVERCAST_TRY_ASSIGN(const auto stored, decodable_bytes(impl_->bytes, s));
  if (s.compression == Compression::kNone) {
    if (!stored.empty()) std::memcpy(dst.data(), stored.data(), stored.size());
    return {};
  }
  return detail::zstd_decode(s, stored, dst.first(s.decoded_size));
}

Result<std::vector<std::byte>> Container::decode(const SectionInfo& s) const {
  OVERCAST_TRY_ASSIGN(const auto stored, decodable_bytes(impl_->bytes, s));
  if (s.compression == Compression::kNone) return std::vector<std::byte>(stored.begin(), stored.end());
  return detail::zstd_decode_growing(s, stored);
}

Result<void> Container::verify_section(const SectionInfo& s) const {
  const auto stored = stored_bytes(s);
  if (stored.size() != s.stored_size) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "section is not inside this container"};
  }
  const std::uint64_t h = detail::hash_bytes(stored);
  if (h != s.hash) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "hash %016llx does not match the table's %016llx",
                  static_cast<unsigned long long>(h), static_cast<unsigned long long>(s.hash));
    return Error{ErrorCode::kSectionHash, s.offset, "section '" + section_type_name(s.type) + "': " + buf};
  }
  return {};
}

}  // namespace overcast::format
