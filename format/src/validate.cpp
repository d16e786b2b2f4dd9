// validate(): every check of spec/container.md, reporting as many independent problems as it can.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>

#include "lighting_checks.hpp"
#include <overcast/format/container.hpp>

namespace overcast::format {
namespace {

void add(ValidationReport& r, const Error& e) {
  r.valid = false;
  r.diagnostics.push_back({e.code, e.offset, e.message});
}

// First non-zero byte in [from, to), or `to`. Compares page-sized runs against zeros first:
// padding is most of a small file, and a byte loop over it dominated validate().
std::uint64_t first_nonzero(std::span<const std::byte> f, std::uint64_t from, std::uint64_t to) {
  static const std::byte zeros[4096] = {};
  while (from < to) {
    const std::uint64_t n = std::min<std::uint64_t>(sizeof zeros, to - from);
    if (std::memcmp(f.data() + from, zeros, n) != 0) {
      for (std::uint64_t i = from; i < from + n; ++i) {
        if (f[i] != std::byte{0}) return i;
      }
    }
    from += n;
  }
  return to;
}

void check_padding(const Container& c, ValidationReport& r) {
  const auto f = c.bytes();
  std::uint64_t from = c.table_end();
  auto gap = [&](std::uint64_t to) {
    const std::uint64_t at = first_nonzero(f, from, to);
    if (at < to) add(r, {ErrorCode::kNonZeroPadding, at, "padding byte " + std::to_string(at) + " is not zero"});
  };
  for (const SectionInfo& s : c.sections()) {
    gap(s.offset);
    from = s.offset + s.stored_size;
  }
  gap(f.size());
}

}  // namespace

ValidationReport validate_memory(std::span<const std::byte> bytes) {
  ValidationReport report;
  auto opened = Container::from_memory(bytes);
  if (!opened) {
    add(report, opened.error());
    return report;
  }
  const Container& c = opened.value();
  check_padding(c, report);
  detail::LightingPayloads payloads;
  std::vector<std::vector<std::byte>> decoded(detail::kSlotCount);
  for (const SectionInfo& s : c.sections()) {
    const std::size_t slot = detail::lighting_slot(s.type);
    auto damaged = [&](const Error& e) {
      add(report, e);
      if (slot < detail::kSlotCount) {
        payloads.info[slot] = &s;
        payloads.damaged[slot] = true;
      }
    };
    if (auto h = c.verify_section(s); !h) {
      damaged(h.error());
      continue;  // decoding damaged bytes would only repeat the finding
    }
    std::vector<std::byte> scratch;
    auto& buffer = slot < detail::kSlotCount ? decoded[slot] : scratch;
    std::span<const std::byte> payload;
    if (s.compression == Compression::kNone) {
      payload = c.stored_bytes(s);
    } else {
      // Grows with what the frame produces; open() capped the total at kMaxZstdDecodedTotal.
      auto d = c.decode(s);
      if (!d) {
        damaged(d.error());
        continue;
      }
      buffer = std::move(d.value());
      payload = buffer;
    }
    if (slot < detail::kSlotCount) {
      payloads.info[slot] = &s;
      payloads.payload[slot] = payload;
    }
  }
  std::vector<Diagnostic> content;
  detail::check_lighting(payloads, content);
  for (auto& d : content) {
    report.valid = false;
    report.diagnostics.push_back(std::move(d));
  }
  return report;
}

ValidationReport validate_file(const std::string& path) {
  OpenOptions o;
  o.prefault = true;  // every byte is about to be hashed
  auto c = Container::open(path, o);
  if (!c) {
    ValidationReport r;
    add(r, c.error());
    return r;
  }
  return validate_memory(c->bytes());
}

}  // namespace overcast::format
