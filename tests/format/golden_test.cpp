// Golden files per container version (tests/golden/<version>/manifest.txt): files that must
// decode to the sample bake, and files that must fail with a given diagnostic. The committed
// bytes are read as they are; nothing here regenerates them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "format_test_util.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::format {
namespace {

namespace fs = std::filesystem;

struct GoldenCase {
  fs::path file;
  std::string expect;  // "valid" or "OVC####"
};

std::vector<GoldenCase> load_manifest(const fs::path& dir) {
  std::vector<GoldenCase> out;
  std::ifstream m(dir / "manifest.txt");
  std::string line;
  while (std::getline(m, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    GoldenCase c;
    std::string name;
    in >> name >> c.expect;
    c.file = dir / name;
    out.push_back(c);
  }
  return out;
}

const fs::path kGolden = fs::path(OVERCAST_SOURCE_DIR) / "tests" / "golden";

TEST(FormatGolden, EveryVersionFolderHasCases) {
  int versions = 0;
  for (const auto& d : fs::directory_iterator(kGolden)) {
    if (!d.is_directory()) continue;
    ++versions;
    const auto cases = load_manifest(d.path());
    EXPECT_GE(cases.size(), 10u) << d.path();
    for (const auto& c : cases) EXPECT_TRUE(fs::exists(c.file)) << c.file;
  }
  EXPECT_GE(versions, 1);
}

TEST(FormatGolden, FilesDecodeOrFailAsRecorded) {
  for (const auto& d : fs::directory_iterator(kGolden)) {
    if (!d.is_directory()) continue;
    for (const auto& c : load_manifest(d.path())) {
      SCOPED_TRACE(c.file.string());
      const auto report = validate_file(c.file.string());
      auto opened = Container::open(c.file.string());
      if (c.expect == "valid") {
        EXPECT_TRUE(report.valid) << (report.diagnostics.empty() ? "" : report.diagnostics[0].message);
        ASSERT_TRUE(opened) << to_string(opened.error());
        auto back = read_bake(opened.value());
        ASSERT_TRUE(back) << to_string(back.error());
        const bool authoring = c.file.filename().string().find("noauth") == std::string::npos;
        // 1.0 holds the 1.0 sample, 1.1 the 1.1 sample (with mesh_lighting), 1.2 the 1.2 sample
        // (version-2 vertex records), 1.3 and later the 1.3 sample (version-2 occlusion records).
        const std::string folder = d.path().filename().string();
        BakeData expected = folder == "1.0"   ? testing::sample_bake(authoring)
                            : folder == "1.1" ? testing::sample_bake_11(authoring)
                            : folder == "1.2" ? testing::sample_bake_12(authoring)
                                              : testing::sample_bake_13(authoring);
        expected.unknown_optional = back->unknown_optional;  // compared separately below
        EXPECT_TRUE(testing::same_bake(expected, back.value()));
        for (const auto& u : back->unknown_optional) {
          EXPECT_FALSE(u.required());
          EXPECT_FALSE(is_known_section_type(u.type));
        }
      } else {
        ASSERT_FALSE(report.valid);
        ASSERT_FALSE(report.diagnostics.empty());
        EXPECT_EQ(error_code_name(report.diagnostics[0].code), c.expect) << report.diagnostics[0].message;
        if (!opened) {
          EXPECT_EQ(error_code_name(opened.error().code), c.expect);
        }
      }
    }
  }
}

TEST(FormatGolden, UnknownOptionalSectionOfMinor3IsKept) {
  auto c = Container::open((kGolden / "1.0" / "valid_minor3_unknown_optional_noauth.ovc").string());
  ASSERT_TRUE(c) << to_string(c.error());
  EXPECT_EQ(c->version_minor(), 3);
  auto back = read_bake(c.value());
  ASSERT_TRUE(back);
  ASSERT_EQ(back->unknown_optional.size(), 1u);
  const auto& u = back->unknown_optional[0];
  EXPECT_EQ(u.type, 4000u);
  ASSERT_EQ(u.data.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(std::to_integer<int>(u.data[i]), 0xA0 + i);
}

// The writer is frozen for 1.0: the uncompressed sample (no zstd version in the way) written as
// 1.0 must still come out as the committed bytes, so an accidental layout change cannot pass
// unnoticed; so must the 1.1 sample written as 1.1 and the 1.2 sample as 1.2.
TEST(FormatGolden, WriterStillWritesTheCommitted10Bytes) {
  const auto committed = testing::read_all((kGolden / "1.0" / "valid_plain_noauth.ovc").string());
  BakeWriteOptions o;
  o.container.version_minor = 0;
  auto sections = bake_sections(testing::sample_bake_11(false), o);  // 1.0 leaves mesh_lighting out
  ASSERT_TRUE(sections);
  auto bytes = write_container(sections.value(), o.container);
  ASSERT_TRUE(bytes);
  EXPECT_EQ(bytes.value(), committed);
  const auto committed11 = testing::read_all((kGolden / "1.1" / "valid_plain_noauth.ovc").string());
  BakeWriteOptions o11;
  o11.container.version_minor = 1;
  auto sections11 = bake_sections(testing::sample_bake_11(false), o11);
  ASSERT_TRUE(sections11);
  auto bytes11 = write_container(sections11.value(), o11.container);
  ASSERT_TRUE(bytes11);
  EXPECT_EQ(bytes11.value(), committed11);
  const auto committed12 = testing::read_all((kGolden / "1.2" / "valid_plain_noauth.ovc").string());
  BakeWriteOptions o12;
  o12.container.version_minor = 2;
  auto sections12 = bake_sections(testing::sample_bake_12(false), o12);
  ASSERT_TRUE(sections12);
  auto bytes12 = write_container(sections12.value(), o12.container);
  ASSERT_TRUE(bytes12);
  EXPECT_EQ(bytes12.value(), committed12);
  const auto committed13 = testing::read_all((kGolden / "1.3" / "valid_plain_noauth.ovc").string());
  auto sections13 = bake_sections(testing::sample_bake_13(false));  // the default: 1.3
  ASSERT_TRUE(sections13);
  auto bytes13 = write_container(sections13.value());
  ASSERT_TRUE(bytes13);
  EXPECT_EQ(bytes13.value(), committed13);
}

// A 1.2 (or older) file written from version-2 occlusion data holds version-1 records: each box
// fit folded into the blend fit of its own distances (codec::occlusion_as_blend), authoring fits
// too; the 1.3 file keeps the records' bits and says version 2.
TEST(FormatGolden, Version2OcclusionDataIsFoldedIntoA12File) {
  const BakeData v2 = testing::sample_bake_13(true);
  const float range = v2.layout.occlusion_max_distance;
  ASSERT_GT(range, 0.0f);
  for (std::uint16_t minor : {0, 1, 2, 3}) {
    SCOPED_TRACE(minor);
    BakeWriteOptions o;
    o.container.version_minor = minor;
    auto bytes = write_container(bake_sections(v2, o).value(), o.container);
    ASSERT_TRUE(bytes);
    auto c = Container::from_memory(bytes.value());
    ASSERT_TRUE(c) << to_string(c.error());
    auto back = read_bake(c.value());
    ASSERT_TRUE(back) << to_string(back.error());
    ASSERT_EQ(back->occlusion.size(), v2.occlusion.size());
    ASSERT_EQ(back->authoring_occlusion.size(), v2.authoring_occlusion.size());
    if (minor == 3) {
      EXPECT_EQ(back->occlusion_record_version, 2u);
      EXPECT_TRUE(testing::same_records(back->occlusion, v2.occlusion));
      EXPECT_TRUE(testing::same_records(back->authoring_occlusion, v2.authoring_occlusion));
      continue;
    }
    EXPECT_EQ(back->occlusion_record_version, 1u);
    for (std::size_t i = 0; i < v2.occlusion.size(); ++i) {
      const auto want = overcast::codec::encode_occlusion(
          overcast::codec::occlusion_as_blend(overcast::codec::decode_occlusion(v2.occlusion[i], range), range), range);
      EXPECT_EQ(back->occlusion[i].bits, want.bits) << i;
    }
    for (std::size_t i = 0; i < v2.authoring_occlusion.size(); ++i) {
      const auto want = overcast::codec::occlusion_as_blend(v2.authoring_occlusion[i], range);
      EXPECT_EQ(back->authoring_occlusion[i].depth, want.depth) << i;
      EXPECT_EQ(back->authoring_occlusion[i].primary, want.primary) << i;
    }
  }
}

// A 1.1 (or 1.0) file written from version-2 vertex data holds version-1 records with the
// directional value folded into base (spec/records/vertex_luminance.md), authoring values too.
TEST(FormatGolden, Version2VertexDataIsFoldedIntoA11File) {
  const BakeData v2 = testing::sample_bake_12(true);
  for (std::uint16_t minor : {0, 1}) {
    SCOPED_TRACE(minor);
    BakeWriteOptions o;
    o.container.version_minor = minor;
    auto bytes = write_container(bake_sections(v2, o).value(), o.container);
    ASSERT_TRUE(bytes);
    auto c = Container::from_memory(bytes.value());
    ASSERT_TRUE(c) << to_string(c.error());
    auto back = read_bake(c.value());
    ASSERT_TRUE(back) << to_string(back.error());
    EXPECT_EQ(back->vertex_record_version, 1u);
    ASSERT_EQ(back->vertices.size(), v2.vertices.size());
    for (std::size_t i = 0; i < v2.vertices.size(); ++i) {
      const auto a = overcast::codec::decode_vertex_luminance(v2.vertices[i]);
      const auto b = overcast::codec::decode_vertex_luminance(back->vertices[i]);
      EXPECT_EQ(b.directional, 0.0f);
      EXPECT_NEAR(b.base, a.base + a.directional, 2e-4f * (a.base + a.directional)) << i;  // one more rounding
    }
    ASSERT_EQ(back->authoring_vertex.size(), v2.authoring_vertex.size());
    for (std::size_t i = 0; i + 1 < v2.authoring_vertex.size(); i += 2) {
      EXPECT_EQ(back->authoring_vertex[i], v2.authoring_vertex[i] + v2.authoring_vertex[i + 1]);
      EXPECT_EQ(back->authoring_vertex[i + 1], 0.0f);
    }
  }
}

}  // namespace
}  // namespace overcast::format
