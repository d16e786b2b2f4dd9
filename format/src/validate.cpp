// validate(): every check of spec/container.md, reporting as many independent problems as it can.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lighting_checks.hpp"
#include "overcast/format/container.hpp"

namespace overcast::format {
namespace {

void add(ValidationReport& r, const Error& e) {
  r.valid = false;
  r.diagnostics.push_back({e.code, e.offset, e.message});
}

// First non-zero byte in [from, to), or `to`.
std::uint64_t first_nonzero(std::span<const std::byte> f, std::uint64_t from, std::uint64_t to) {
  for (std::uint64_t i = from; i < to; ++i) {
    if (f[i] != std::byte{0}) return i;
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
    if (auto h = c.verify_section(s); !h) {
      add(report, h.error());
      continue;  // damaged bytes: decoding them would only repeat the finding
    }
    const std::size_t slot = detail::lighting_slot(s.type);
    std::vector<std::byte> scratch;
    auto& buffer = slot < detail::kSlotCount ? decoded[slot] : scratch;
    std::span<const std::byte> payload;
    if (s.compression == Compression::kNone) {
      payload = c.stored_bytes(s);
    } else {
      buffer.resize(s.decoded_size);  // bounded by open(): <= 32768 x stored bytes
      if (auto d = c.decode_into(s, buffer); !d) {
        add(report, d.error());
        continue;
      }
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
  auto c = Container::open(path);
  if (!c) {
    ValidationReport r;
    add(r, c.error());
    return r;
  }
  return validate_memory(c->bytes());
}

}  // namespace overcast::format
