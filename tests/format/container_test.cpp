// Container and lighting sections: round trips, versioning rules, table checks, truncation.
#include <gtest/gtest.h>

#include <zstd.h>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "format_gtest_util.hpp"

namespace overcast::format {
namespace {

using testing::bake_bytes;
using testing::Bytes;
using testing::get;
using testing::put;

ErrorCode open_code(const Bytes& b) {
  auto c = Container::from_memory(b);
  return c ? ErrorCode::kOk : c.error().code;
}

SectionInput raw_section(std::uint32_t type, std::uint32_t flags, std::size_t n, Compression comp = Compression::kNone) {
  SectionInput s;
  s.type = type;
  s.flags = flags;
  s.compression = comp;
  s.record_size = 1;
  s.record_count = n;
  for (std::size_t i = 0; i < n; ++i) s.data.push_back(std::byte(static_cast<unsigned char>(i * 13 + 1)));
  return s;
}

TEST(FormatContainer, RoundTripEverySectionKindUncompressed) {
  const BakeData d = testing::sample_bake();
  const Bytes b = bake_bytes(d);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c) << to_string(c.error());
  EXPECT_EQ(c->sections().size(), 10u);  // all ten known kinds
  for (std::uint32_t t : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 257u, 258u, 259u}) {
    EXPECT_NE(c->find(static_cast<SectionType>(t)), nullptr) << section_type_name(t);
  }
  auto back = read_bake(c.value());
  ASSERT_TRUE(back) << to_string(back.error());
  EXPECT_TRUE(testing::same_bake(d, back.value()));
  EXPECT_TRUE(validate_memory(b).valid);
}

TEST(FormatContainer, RoundTripEverySectionKindZstd) {
  const BakeData d = testing::sample_bake();
  BakeWriteOptions o;
  o.compress_records = true;
  o.compress_authoring = true;
  const Bytes b = bake_bytes(d, o);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c) << to_string(c.error());
  int zstd = 0;
  for (const auto& s : c->sections()) zstd += s.compression == Compression::kZstd;
  EXPECT_EQ(zstd, 9);  // all but metadata
  auto back = read_bake(c.value());
  ASSERT_TRUE(back) << to_string(back.error());
  EXPECT_TRUE(testing::same_bake(d, back.value()));
  const auto report = validate_memory(b);
  EXPECT_TRUE(report.valid) << (report.diagnostics.empty() ? "" : report.diagnostics[0].message);
}

TEST(FormatContainer, LayoutFollowsSpecByteForByte) {
  const Bytes b = bake_bytes(testing::sample_bake(false));
  const unsigned char id[8] = {0x89, 'O', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
  EXPECT_EQ(std::memcmp(b.data(), id, 8), 0);
  EXPECT_EQ(get<std::uint16_t>(b, 8), 1);
  EXPECT_EQ(get<std::uint16_t>(b, 10), 3);  // this build writes 1.3
  EXPECT_EQ(get<std::uint32_t>(b, 12), 64u);
  EXPECT_EQ(get<std::uint64_t>(b, 16), b.size());
  EXPECT_EQ(b.size() % 4096, 0u);
  EXPECT_EQ(get<std::uint32_t>(b, 28), 64u);
  EXPECT_EQ(get<std::uint64_t>(b, 32), testing::spec_checksum(b));
  const std::uint32_t n = testing::section_count(b);
  EXPECT_EQ(n, 7u);
  std::uint64_t prev_end = testing::table_end(b);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::size_t e = testing::entry_at(b, i);
    const auto off = get<std::uint64_t>(b, e + 32), size = get<std::uint64_t>(b, e + 40);
    EXPECT_EQ(off % 4096, 0u);
    EXPECT_GE(off, prev_end);
    EXPECT_EQ(get<std::uint64_t>(b, e + 48), size);  // uncompressed
    EXPECT_EQ(get<std::uint64_t>(b, e + 56), XXH3_64bits(b.data() + off, size));
    for (std::uint64_t k = prev_end; k < off; ++k) ASSERT_EQ(b[k], std::byte{0}) << "padding at " << k;
    prev_end = off + size;
  }
  // The sample's vertex records are version 1 (it is the 1.0 sample), written as such in 1.2.
  EXPECT_EQ(get<std::uint32_t>(b, testing::entry_at(b, testing::entry_of_type(b, 6)) + 12), 1u);
  // probe_sh: 24 probes x 24 bytes; record 3 byte 5 is (3*31 + 5*7) & 255 as the sample defines.
  const std::size_t sh = testing::entry_at(b, 2);
  EXPECT_EQ(get<std::uint32_t>(b, sh), 3u);
  EXPECT_EQ(get<std::uint32_t>(b, sh + 16), 24u);
  EXPECT_EQ(get<std::uint64_t>(b, sh + 24), 24u);
  EXPECT_EQ(std::to_integer<int>(b[get<std::uint64_t>(b, sh + 32) + std::uint64_t{3} * 24 + 5]), (3 * 31 + 5 * 7) & 255);
}

TEST(FormatContainer, ViewsAreZeroCopyAndPageAligned) {
  const Bytes b = bake_bytes(testing::sample_bake());
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  const SectionInfo* sh = c->find(SectionType::kProbeSh);
  ASSERT_NE(sh, nullptr);
  auto v = typed_view<codec::ProbeShRecord>(c.value(), *sh);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->size(), 24u);
  EXPECT_EQ(reinterpret_cast<const std::byte*>(v->data()), b.data() + sh->offset);
  EXPECT_EQ(sh->offset % kSectionAlignment, 0u);
  const SectionInfo* layout = c->find(SectionType::kProbeLayout);
  auto probes = typed_view<ProbePosition>(c.value(), *layout, sizeof(ProbeLayoutHeader));
  ASSERT_TRUE(probes);
  EXPECT_EQ((*probes)[13].position[0], 1.0f);
  EXPECT_EQ((*probes)[13].position[2], 4.0f);
  // Wrong record type: refused rather than reinterpreted.
  EXPECT_FALSE(typed_view<codec::OcclusionRecord>(c.value(), *sh));
}

TEST(FormatContainer, DecodeIntoCallerMemory) {
  BakeWriteOptions o;
  o.compress_records = true;
  const Bytes b = bake_bytes(testing::sample_bake(), o);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  const SectionInfo* occ = c->find(SectionType::kProbeOcclusion);
  ASSERT_NE(occ, nullptr);
  ASSERT_EQ(occ->compression, Compression::kZstd);
  EXPECT_EQ(c->view(*occ).error().code, ErrorCode::kInvalidArgument);
  std::vector<std::byte> small(occ->decoded_size - 1);
  EXPECT_EQ(c->decode_into(*occ, small).error().code, ErrorCode::kBufferTooSmall);
  std::vector<codec::OcclusionRecord> dst(24);
  ASSERT_TRUE(c->decode_into(*occ, std::as_writable_bytes(std::span(dst))));
  for (std::uint64_t i = 0; i < 24; ++i) EXPECT_EQ(dst[i].bits, (i + 1) * 0x9E3779B97F4A7C15ull);
}

TEST(FormatContainer, DeterministicBytes) {
  BakeWriteOptions o;
  o.compress_records = true;
  const Bytes a = bake_bytes(testing::sample_bake(), o);
  const Bytes b = bake_bytes(testing::sample_bake(), o);
  EXPECT_EQ(a, b);
  // Re-writing what was read gives the same bytes again.
  auto back = testing::read_back(a);
  ASSERT_TRUE(back);
  EXPECT_EQ(bake_bytes(back.value(), o), a);
}

TEST(FormatContainer, UnknownOptionalSkippedAndCarriedThrough) {
  BakeData d = testing::sample_bake(false);
  SectionInput future = raw_section(1000, 0, 5000, Compression::kZstd);
  auto enc = write_container(std::span(&future, 1));
  ASSERT_TRUE(enc);
  auto tmp = Container::from_memory(enc.value());
  ASSERT_TRUE(tmp);
  const SectionInfo& fs = tmp->sections()[0];
  SectionInput carried;
  carried.type = 1000;
  carried.flags = 0;
  carried.compression = Compression::kZstd;
  carried.record_size = 1;
  carried.record_count = 5000;
  const auto stored = tmp->stored_bytes(fs);
  carried.data.assign(stored.begin(), stored.end());
  carried.pre_encoded = true;
  carried.decoded_size = 5000;
  d.unknown_optional.push_back(carried);
  const Bytes b = bake_bytes(d);
  EXPECT_TRUE(validate_memory(b).valid);
  auto back = testing::read_back(b);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->unknown_optional.size(), 1u);
  EXPECT_EQ(back->unknown_optional[0].data, carried.data);  // stored bytes kept, not recompressed
  EXPECT_EQ(section_type_name(1000), "unknown_1000");
  // Convert-style rewrite keeps it byte for byte.
  EXPECT_EQ(bake_bytes(back.value()), b);
  // And the carried section still decodes to what was first written.
  auto c2 = Container::from_memory(b);
  const SectionInfo& s = c2->sections().back();
  std::vector<std::byte> out(s.decoded_size);
  ASSERT_TRUE(c2->decode_into(s, out));
  EXPECT_EQ(out, future.data);
}

TEST(FormatContainer, UnknownRequiredRejected) {
  std::vector<SectionInput> s = {raw_section(1, kSectionRequired, 0), raw_section(4242, kSectionRequired, 10)};
  s[0].data = {std::byte{'{'}, std::byte{'}'}};
  s[0].record_size = 0;
  const Bytes b = testing::must(write_container(s));
  auto c = Container::from_memory(b);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kUnknownRequired);
  EXPECT_EQ(c.error().offset, testing::entry_at(b, 1));  // the entry's type field
  EXPECT_NE(c.error().message.find("4242"), std::string::npos);
}

TEST(FormatContainer, NewerMinorReadAndFutureMajorRejected) {
  Bytes b = bake_bytes(testing::sample_bake(false));
  put<std::uint16_t>(b, 10, 9);
  testing::reseal_header(b);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->version_minor(), 9);
  put<std::uint16_t>(b, 8, 2);  // checksum left stale: the major check comes first
  auto f = Container::from_memory(b);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::kUnsupportedMajor);
  EXPECT_NE(f.error().message.find("2.9"), std::string::npos);
  SectionInput none;
  WriteOptions w;
  w.version_major = 2;
  EXPECT_FALSE(write_container(std::span(&none, 0), w));
}

TEST(FormatContainer, LargerHeaderAndEntriesOfANewerMinorAreRead) {
  // A 1.x writer may grow the header and the entries; build such a file by hand from a 1.0 one.
  const Bytes old = bake_bytes(testing::sample_bake(false));
  const std::uint32_t n = testing::section_count(old);
  Bytes b(old.size(), std::byte{0});
  std::memcpy(b.data(), old.data(), 64);
  put<std::uint32_t>(b, 12, 128);
  put<std::uint32_t>(b, 28, 96);
  put<std::uint16_t>(b, 10, 4);
  b[100] = std::byte{0x5A};  // a field 1.0 does not know, inside the grown header
  for (std::uint32_t i = 0; i < n; ++i) {
    std::memcpy(b.data() + 128 + std::size_t{i} * 96, old.data() + 64 + std::size_t{i} * 64, 64);
    b[128 + i * 96 + 70] = std::byte{0x33};  // unknown entry field
  }
  ASSERT_LE(128 + n * 96, 4096u);
  std::memcpy(b.data() + 4096, old.data() + 4096, old.size() - 4096);
  testing::reseal_header(b);
  auto back = testing::read_back(b);
  ASSERT_TRUE(back);
  EXPECT_TRUE(testing::same_bake(testing::sample_bake(false), back.value()));
}

TEST(FormatContainer, EveryTruncationRejected) {
  const Bytes b = bake_bytes(testing::sample_bake());
  for (std::size_t len = 0; len < b.size(); ++len) {
    const std::span<const std::byte> part(b.data(), len);
    auto c = Container::from_memory(part);
    ASSERT_FALSE(c) << "length " << len;
    ASSERT_EQ(c.error().code, ErrorCode::kTruncated) << "length " << len;
  }
  Bytes longer = b;
  longer.push_back(std::byte{0});
  EXPECT_EQ(open_code(longer), ErrorCode::kBadHeader);
}

TEST(FormatContainer, TextModeDamageNamed) {
  Bytes b = bake_bytes(testing::sample_bake(false));
  b.erase(b.begin() + 4);  // "\r\n" -> "\n"
  auto c = Container::from_memory(b);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kBadMagic);
  EXPECT_NE(c.error().message.find("text-mode"), std::string::npos);
  Bytes junk = {std::byte{'{'}, std::byte{'"'}};
  EXPECT_EQ(open_code(junk), ErrorCode::kBadMagic);
}

// Each table rule, reached by editing one field and re-sealing the checksum.
TEST(FormatContainer, TableRulesEachRejectedWithItsCode) {
  const Bytes good = bake_bytes(testing::sample_bake(false));
  const std::size_t e2 = testing::entry_at(good, 2);
  auto edited = [&](auto edit) {
    Bytes b = good;
    edit(b);
    testing::reseal_header(b);
    return b;
  };
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint64_t>(b, e2 + 32, get<std::uint64_t>(b, e2 + 32) + 8); })),
            ErrorCode::kBadSectionTable);  // misaligned
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint64_t>(b, e2 + 32, get<std::uint64_t>(b, e2 + 32) - 4096); })),
            ErrorCode::kBadSectionTable);  // overlaps section 1
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint64_t>(b, e2 + 40, ~0ull - 100); })),
            ErrorCode::kBadSectionTable);  // size overflows offset + size
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint64_t>(b, e2 + 32, ~0ull & ~4095ull); })),
            ErrorCode::kBadSectionTable);  // offset far past the end
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint64_t>(b, e2 + 48, 7); })),
            ErrorCode::kBadSectionTable);  // decoded != stored for none
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint8_t>(b, e2 + 8, 7); })),
            ErrorCode::kBadSectionTable);  // unknown compression
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint32_t>(b, e2, 2); })),
            ErrorCode::kBadSectionTable);  // second probe_layout
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint32_t>(b, 24, 1u << 30); })),
            ErrorCode::kBadHeader);  // table past the end: refused before allocating for it
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint32_t>(b, 12, 60); })), ErrorCode::kBadHeader);
  EXPECT_EQ(open_code(edited([&](Bytes& b) { put<std::uint32_t>(b, 28, 65); })), ErrorCode::kBadHeader);
  Bytes stale = good;
  put<std::uint64_t>(stale, e2 + 32, get<std::uint64_t>(stale, e2 + 32) + 8);
  EXPECT_EQ(open_code(stale), ErrorCode::kHeaderChecksum);
}

TEST(FormatContainer, ValidateFindsHashPaddingAndContentProblems) {
  const Bytes good = bake_bytes(testing::sample_bake(false));
  ASSERT_TRUE(validate_memory(good).valid);
  const std::uint32_t sh = testing::entry_of_type(good, 3);
  const auto sh_off = get<std::uint64_t>(good, testing::entry_at(good, sh) + 32);

  Bytes hash = good;
  hash[sh_off + 10] ^= std::byte{1};
  auto r = validate_memory(hash);
  ASSERT_FALSE(r.valid);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::kSectionHash);
  EXPECT_EQ(r.diagnostics[0].offset, sh_off);
  EXPECT_TRUE(Container::from_memory(hash));  // open does not hash (cheap), validate does
  EXPECT_FALSE(read_bake(Container::from_memory(hash).value()));

  Bytes pad = good;
  pad[sh_off + std::uint64_t{24} * 24 + 3] = std::byte{9};
  r = validate_memory(pad);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::kNonZeroPadding);
  EXPECT_EQ(r.diagnostics[0].offset, sh_off + std::uint64_t{24} * 24 + 3);

  // Content: a mesh whose first_vertex leaves a gap (hash re-sealed so only the rule trips).
  Bytes gap = good;
  const std::uint32_t mt = testing::entry_of_type(gap, 5);
  const auto mt_off = get<std::uint64_t>(gap, testing::entry_at(gap, mt) + 32);
  put<std::uint64_t>(gap, mt_off + std::uint64_t{2} * 32 + 16, 6);  // mesh 2 should start at vertex 5
  testing::reseal_section(gap, mt);
  r = validate_memory(gap);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::kBadSectionContent);
  EXPECT_EQ(r.diagnostics[0].offset, mt_off + std::uint64_t{2} * 32 + 16);
  EXPECT_EQ(read_bake(Container::from_memory(gap).value()).error().code, ErrorCode::kBadSectionContent);
}

TEST(FormatLighting, ConsistencyRulesRejectedByTheWriter) {
  auto code = [](const BakeData& d) {
    auto s = bake_sections(d);
    return s ? ErrorCode::kOk : s.error().code;
  };
  EXPECT_EQ(code(testing::sample_bake()), ErrorCode::kOk);
  BakeData d = testing::sample_bake();
  d.probe_sh.pop_back();
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.layout.dims[0] = 5;  // 5x3x2 != 24
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.cells[1].first_probe = 11;  // overlaps cell 0
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.cells[1].probe_count = 11;  // a probe in no cell
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.meshes[2].cell = 0;  // lies in cell 1
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.cells[0].bounds_max[0] = 2.5f;  // probe 3 at x = 3 is outside
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.vertices.push_back({});
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.metadata_json = "[1, 2]";
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d.metadata_json = "{\"a\": \"\xC3\x28\"}";  // invalid UTF-8
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.cells[1].coord[2] = 0;  // same coordinates as cell 0
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.authoring_vertex.pop_back();
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
  d = testing::sample_bake();
  d.probes[0].position[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(code(d), ErrorCode::kInvalidArgument);
}

TEST(FormatLighting, ProbesLieInTheirCellsCoordinateBox) {
  // sample_bake: cell size 4, cell (0, 0, 1) holds probes with z = 4 (its lower face).
  BakeData d = testing::sample_bake();
  ASSERT_TRUE(bake_sections(d));
  // Other coordinates, still unique and inside the declared bounds' cell: refused by name.
  d.cells[1].coord[0] = 2;
  auto s = bake_sections(d);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(to_string(s.error()).find("outside the coordinate box of cell 1"), std::string::npos) << to_string(s.error());
  // The box is the closed cell grown by the rounding tolerance (format::cell_box): a probe on
  // the face z = 4 belongs to cell z = 0 as well as z = 1, and 1/2000 of a cell past it too.
  d = testing::sample_bake();
  double lo[3], hi[3];
  cell_box(d.streaming, d.cells[0], lo, hi);
  const double t = cell_box_slack(d.streaming, d.cells[0]) * 4.0;
  EXPECT_NEAR(t, 4.0 * (1e-3 + 1e-6 * 1.0), 1e-12);  // max |coord| + 1 = 1, origin 0
  EXPECT_DOUBLE_EQ(hi[2], 4.0 + t);
  EXPECT_DOUBLE_EQ(lo[0], -t);
  d.cells[1].coord[2] = 0;
  d.cells[0].coord[2] = -1;  // cell 0's probes at z = 0 now on the upper face of [-4, 0]
  EXPECT_TRUE(bake_sections(d));
  d.cells[0].bounds_max[2] = 0.01f;
  d.probes[0].position[2] = 0.002f;  // inside the tolerance (0.004 m)
  EXPECT_TRUE(bake_sections(d));
  d.probes[0].position[2] = 0.01f;  // past it
  EXPECT_FALSE(bake_sections(d));
}

TEST(FormatLighting, EmptyBakeRoundTrips) {
  BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(ProbeLayoutKind::kExplicit);
  const Bytes b = bake_bytes(d);
  EXPECT_TRUE(validate_memory(b).valid);
  auto back = testing::read_back(b);
  ASSERT_TRUE(back);
  EXPECT_TRUE(testing::same_bake(d, back.value()));
}

TEST(FormatLighting, RecordVersionMustBeKnown) {
  Bytes b = bake_bytes(testing::sample_bake(false));
  const std::uint32_t sh = testing::entry_of_type(b, 3);
  put<std::uint32_t>(b, testing::entry_at(b, sh) + 12, 2);
  testing::reseal_header(b);
  const auto r = validate_memory(b);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::kBadSectionContent);
  EXPECT_NE(r.diagnostics[0].message.find("record_version 2"), std::string::npos);
}

}  // namespace
}  // namespace overcast::format
