// format::view_lighting: the zero-copy typed view of the lighting sections that the runtime, the
// renderers' scene build, read_bake and audit share (spec/container.md 5).
#include <gtest/gtest.h>

#include <cstring>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "format_gtest_util.hpp"

namespace overcast::format {
namespace {

using testing::bake_bytes;
using testing::Bytes;

template <class T>
bool inside(std::span<const T> span, std::span<const std::byte> bytes) {
  const auto* p = reinterpret_cast<const std::byte*>(span.data());
  return !span.empty() && p >= bytes.data() && p + span.size_bytes() <= bytes.data() + bytes.size();
}

template <class T>
bool same(std::span<const T> view, const std::vector<T>& want) {
  return view.size() == want.size() && (want.empty() || std::memcmp(view.data(), want.data(), view.size_bytes()) == 0);
}

void expect_same_records(const LightingView& v, const BakeData& d) {
  EXPECT_EQ(std::string(v.metadata_json), d.metadata_json);
  EXPECT_TRUE(v.has_probe_layout);
  EXPECT_EQ(std::memcmp(&v.layout, &d.layout, sizeof d.layout), 0);  // NOLINT(bugprone-suspicious-memory-comparison): the view must hand back the stored header's exact bytes
  EXPECT_TRUE(same(v.probes, d.probes));
  EXPECT_TRUE(same(v.probe_sh, d.probe_sh));
  EXPECT_TRUE(same(v.occlusion, d.occlusion));
  EXPECT_TRUE(same(v.meshes, d.meshes));
  EXPECT_TRUE(same(v.vertices, d.vertices));
  EXPECT_EQ(v.vertex_record_version, d.vertex_record_version);
  EXPECT_TRUE(same(v.cells, d.cells));
  EXPECT_TRUE(same(v.authoring_sh, d.authoring_sh));
  EXPECT_TRUE(same(v.authoring_occlusion, d.authoring_occlusion));
  EXPECT_TRUE(same(v.authoring_vertex, d.authoring_vertex));
}

/// The view moved into a new one; a test failure unless the span `member` stays where it was.
template <class Span>
LightingView move_keeping(LightingView& v, Span LightingView::*member) {
  const auto* first = (v.*member).data();
  LightingView moved = std::move(v);
  EXPECT_EQ((moved.*member).data(), first);
  return moved;
}

/// `d` written with every record section zstd-compressed.
Bytes compressed_bytes(const BakeData& d) {
  BakeWriteOptions o;
  o.compress_records = true;
  return bake_bytes(d, o);
}

TEST(LightingView, UncompressedRecordsAreTheMappingItself) {
  BakeData d = testing::sample_bake();
  BakeWriteOptions o;
  o.compress_authoring = false;
  const Bytes b = bake_bytes(d, o);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c) << to_string(c.error());
  auto v = view_lighting(*c);
  ASSERT_TRUE(v) << to_string(v.error());
  expect_same_records(*v, d);
  // Zero-copy: every record span lies inside the container's bytes, nothing is decoded.
  EXPECT_TRUE(inside(v->probes, c->bytes()));
  EXPECT_TRUE(inside(v->probe_sh, c->bytes()));
  EXPECT_TRUE(inside(v->occlusion, c->bytes()));
  EXPECT_TRUE(inside(v->meshes, c->bytes()));
  EXPECT_TRUE(inside(v->vertices, c->bytes()));
  EXPECT_TRUE(inside(v->cells, c->bytes()));
  EXPECT_TRUE(inside(v->authoring_sh, c->bytes()));
  EXPECT_EQ(v->decoded_bytes(), 0u);
  EXPECT_TRUE(v->in_place(SectionType::kVertexLuminance));
  // A move keeps the spans (they point into the container, not the view).
  move_keeping(*v, &LightingView::probes);
}

TEST(LightingView, ZstdSectionsAreDecodedOnceIntoTheView) {
  const BakeData d = testing::sample_bake();
  const Bytes b = compressed_bytes(d);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  std::uint64_t declared = 0;
  for (const auto& s : c->sections()) declared += s.compression == Compression::kZstd ? s.decoded_size : 0;
  ASSERT_GT(declared, 0u);
  EXPECT_EQ(lighting_decoded_size(*c), declared);
  auto v = view_lighting(*c);
  ASSERT_TRUE(v) << to_string(v.error());
  expect_same_records(*v, d);
  EXPECT_FALSE(inside(v->probe_sh, c->bytes()));
  EXPECT_FALSE(v->in_place(SectionType::kProbeSh));
  EXPECT_EQ(v->decoded_bytes(), declared);
  EXPECT_EQ(v->decoded_bytes(SectionType::kProbeSh), d.probe_sh.size() * sizeof(codec::ProbeShRecord));
  // The owned buffers move with the view: the spans stay valid and equal.
  expect_same_records(move_keeping(*v, &LightingView::probe_sh), d);
}

TEST(LightingView, TheDecodeLimitIsCheckedBeforeDecoding) {
  const Bytes b = compressed_bytes(testing::sample_bake());
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  LightingViewOptions lo;
  lo.max_decoded_bytes = lighting_decoded_size(*c) - 1;
  auto v = view_lighting(*c, lo);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code, ErrorCode::kBufferTooSmall);
  lo.max_decoded_bytes = lighting_decoded_size(*c);
  EXPECT_TRUE(view_lighting(*c, lo));
  // Without the authoring sections (a runtime's view) less is decoded, and they read as absent.
  lo.authoring = false;
  EXPECT_LT(lighting_decoded_size(*c, lo), lighting_decoded_size(*c));
  auto r = view_lighting(*c, lo);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->authoring_sh.empty() && r->authoring_occlusion.empty() && r->authoring_vertex.empty());
  EXPECT_EQ(r->decoded_bytes(), lighting_decoded_size(*c, lo));
}

TEST(LightingView, MisalignedMemoryIsCopiedNotReadUnaligned) {
  const BakeData d = testing::sample_bake();
  const Bytes b = bake_bytes(d);
  std::vector<std::byte> shifted(b.size() + 1);
  std::memcpy(shifted.data() + 1, b.data(), b.size());
  auto c = Container::from_memory(std::span<const std::byte>(shifted).subspan(1));
  ASSERT_TRUE(c) << to_string(c.error());  // the container takes memory at any address
  auto v = view_lighting(*c);
  ASSERT_TRUE(v) << to_string(v.error());
  expect_same_records(*v, d);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v->meshes.data()) % alignof(MeshEntry), 0u);
  EXPECT_FALSE(v->in_place(SectionType::kMeshTable));
}

TEST(LightingView, RefusesWhatValidateRejectsWithTheSameFirstFinding) {
  // A mesh stream that runs past vertex_luminance, and a cell that does not start where the last
  // one ended: the view's error is validate's first diagnostic.
  BakeData d = testing::sample_bake();
  auto sections = bake_sections(d);
  ASSERT_TRUE(sections);
  for (auto& s : *sections) {
    if (s.type == static_cast<std::uint32_t>(SectionType::kMeshTable)) {
      std::uint32_t count = 0;
      std::memcpy(&count, s.data.data() + 12, 4);
      count += 7;
      std::memcpy(s.data.data() + 12, &count, 4);
    }
  }
  const Bytes b = testing::must(write_container(*sections));
  const auto report = validate_memory(b);
  ASSERT_FALSE(report.valid);
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  auto v = view_lighting(*c);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().message, report.diagnostics.front().message);
  EXPECT_FALSE(read_bake(*c));
}

TEST(LightingView, HashesAreCheckedUnlessTheCallerOptsOut) {
  const BakeData d = testing::sample_bake();
  Bytes b = bake_bytes(d);
  auto c0 = Container::from_memory(b);
  ASSERT_TRUE(c0);
  const SectionInfo* sh = c0->find(SectionType::kProbeSh);
  ASSERT_NE(sh, nullptr);
  const std::uint64_t at = sh->offset;
  b[at] = std::byte(static_cast<unsigned char>(b[at]) ^ 0x40);  // one SH byte: no rule can see it
  auto c = Container::from_memory(b);
  ASSERT_TRUE(c);
  auto v = view_lighting(*c);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code, ErrorCode::kSectionHash);
  LightingViewOptions lo;
  lo.verify_hashes = false;  // the runtime: it maps and streams, reading only what it uses
  EXPECT_TRUE(view_lighting(*c, lo));
}

}  // namespace
}  // namespace overcast::format
