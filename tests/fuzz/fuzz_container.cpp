// The .ovc container from memory (format module): Container::from_memory, every section through
// view / decode / decode_into / verify_section, validate_memory, read_bake and
// read_bake_metadata; a file read as a bake must write back (bake_sections, write_container) into
// a file that validates. Each input runs twice: as it is, and repaired (ovc_fixup.hpp) so that
// hashes and checksum match.
#include <vector>

#include "fuzz_common.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/format/metadata.hpp>
#include "ovc_fixup.hpp"

namespace {

using namespace overcast;

void exercise(std::span<const std::byte> bytes) {
  const format::ValidationReport report = format::validate_memory(bytes);
  OVERCAST_FUZZ_CHECK(report.valid == report.diagnostics.empty());
  auto opened = format::Container::from_memory(bytes);
  if (!opened) {
    OVERCAST_FUZZ_CHECK(!report.valid);
    return;
  }
  const format::Container& c = *opened;
  OVERCAST_FUZZ_CHECK(c.file_size() == bytes.size());
  for (const format::SectionInfo& s : c.sections()) {
    OVERCAST_FUZZ_CHECK(s.offset <= c.file_size() && s.stored_size <= c.file_size() - s.offset);
    (void)c.stored_bytes(s);
    (void)c.verify_section(s);
    if (auto v = c.view(s)) OVERCAST_FUZZ_CHECK(v->size() == s.stored_size);
    auto d = c.decode(s);
    if (report.valid) OVERCAST_FUZZ_CHECK(d.ok());
    if (d) {
      OVERCAST_FUZZ_CHECK(d->size() == s.decoded_size);
      // decode_into on a buffer of exactly decoded_size gives the same bytes.
      std::vector<std::byte> again(d->size());
      auto r = c.decode_into(s, again);
      OVERCAST_FUZZ_CHECK(r.ok() && again == *d);
    }
    if (s.decoded_size > 0) {
      std::vector<std::byte> small(static_cast<std::size_t>(std::min<std::uint64_t>(s.decoded_size - 1, 64)));
      OVERCAST_FUZZ_CHECK(!c.decode_into(s, small).ok());
    }
  }
  auto bake = format::read_bake(c);
  if (report.valid) OVERCAST_FUZZ_CHECK(bake.ok());
  if (!bake) return;
  // The typed metadata every reader takes (tools, bindings): any text reads; a valid file's is
  // one JSON object (spec/container.md 5.2 rule 3).
  const format::BakeMetadata meta = format::read_bake_metadata(bake->metadata_json);
  if (report.valid) OVERCAST_FUZZ_CHECK(meta.is_object);
  // What convert does with a file it read: write it back. It must validate. The writer always
  // emits a streaming_index whose cells partition the probes and meshes, while a file without
  // one reads as one implicit cell (spec/container.md 5.2 rule 7): only files that have one are
  // promised to write back.
  if (c.find(format::SectionType::kStreamingIndex) == nullptr) return;
  format::BakeWriteOptions wo;
  wo.container.version_minor = c.version_minor() == 0 ? 0 : format::kContainerVersionMinor;
  wo.container.zstd_level = 1;
  wo.compress_authoring = false;
  auto sections = format::bake_sections(*bake, wo);
  OVERCAST_FUZZ_CHECK(sections.ok());
  auto written = format::write_container(*sections, wo.container);
  OVERCAST_FUZZ_CHECK(written.ok());
  const format::ValidationReport back = format::validate_memory(*written);
  if (!back.valid) {
    for (const auto& d : back.diagnostics) std::fprintf(stderr, "rewritten: %s\n", d.message.c_str());
  }
  OVERCAST_FUZZ_CHECK(back.valid);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return overcast::fuzz::exercise_as_is_and_repaired(data, size, exercise);
}
