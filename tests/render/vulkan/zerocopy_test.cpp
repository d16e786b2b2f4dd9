// Zero-copy vertex luminance: the raw 4-byte records of a container's kVertexLuminance section,
// mapped from the file, reach the shaders in place (VK_EXT_external_memory_host) and are decoded
// there. Oracles: the same scene with the records decoded on the CPU by codec (the path
// `overcast render` took before), the CPU backend, and the forced staging fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include "test_scenes.hpp"
#include "vulkan_test_util.hpp"

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kLead = 37;  // records before the floor's: the mesh starts mid-section

RenderRequest request() { return test::showcase_request(128, 96); }

// The records section: kLead random records, then the floor's encoded luminance.
std::vector<codec::VertexLuminanceRecord> make_records(const Mesh& floor) {
  std::mt19937 rng(7);
  std::vector<codec::VertexLuminanceRecord> r;
  for (std::uint64_t i = 0; i < kLead; ++i) r.push_back({static_cast<std::uint32_t>(rng())});
  for (const auto& v : floor.vertex_luminance) r.push_back(codec::encode_vertex_luminance(v));
  return r;
}

std::string write_container(const std::string& name, const std::vector<codec::VertexLuminanceRecord>& records,
                            format::Compression compression) {
  std::string path = (fs::temp_directory_path() / ("overcast_zerocopy_" + name + ".ovc")).string();
  format::SectionInput s;
  s.type = static_cast<std::uint32_t>(format::SectionType::kVertexLuminance);
  s.compression = compression;
  s.record_version = codec::kVertexLuminanceRecordVersion;
  s.record_size = sizeof(codec::VertexLuminanceRecord);
  s.record_count = records.size();
  s.data.resize(records.size() * sizeof(codec::VertexLuminanceRecord));
  std::memcpy(s.data.data(), records.data(), s.data.size());
  const std::vector<format::SectionInput> sections{s};
  auto ok = format::write_container_file(path, sections);
  EXPECT_TRUE(ok.ok()) << format::to_string(ok.error());
  return path;
}

// The showcase with the floor's luminance taken from `records` (no decoded floats).
Scene with_records(std::span<const codec::VertexLuminanceRecord> records, std::span<const std::byte> mapping) {
  Scene s = test::showcase_scene();
  s.meshes[0].vertex_luminance.clear();
  s.meshes[0].luminance_first = kLead;
  s.luminance_records = records;
  s.luminance_mapping = mapping;
  return s;
}

// The previous path: records decoded on the CPU by the codec into floats.
Scene cpu_decoded(const std::vector<codec::VertexLuminanceRecord>& records) {
  Scene s = test::showcase_scene();
  for (std::size_t v = 0; v < s.meshes[0].positions.size(); ++v)
    s.meshes[0].vertex_luminance[v] = codec::decode_vertex_luminance(records[kLead + v]);
  return s;
}

Image render(Renderer& r, const Scene& s) {
  auto ok = r.set_scene(s);
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  auto img = r.render(request());
  EXPECT_TRUE(img.ok()) << img.error().message;
  return img ? *img : Image{};
}

bool device_imports() {
  auto devs = list_vulkan_devices();
  if (!devs) return false;
  for (const auto& d : *devs)
    if (d.usable) return d.external_memory_host;  // the default choice on a one-device machine
  return false;
}

// GPU decode vs CPU decode of the same records differ only by exp2 rounding, so the images agree
// to float precision, far inside the Vulkan-vs-CPU tolerance.
void expect_same(const Image& a, const Image& b, const char* what) {
  const test::ImageDiff d = test::compare(a, b, 1e-6, 1e-5);
  EXPECT_EQ(d.outliers, 0u) << what;
  EXPECT_EQ(d.coverage_mismatch, 0u) << what;
}

TEST(ZeroCopy, MappedRecordsRenderLikeCpuDecodedFloats) {
  const Scene base = test::showcase_scene();
  const auto records = make_records(base.meshes[0]);
  auto file = format::Container::open(write_container("plain", records, format::Compression::kNone));
  ASSERT_TRUE(file.ok()) << format::to_string(file.error());
  const format::SectionInfo* sec = file->find(format::SectionType::kVertexLuminance);
  ASSERT_NE(sec, nullptr);
  auto view = file->view(*sec);
  ASSERT_TRUE(view.ok());
  ASSERT_EQ(reinterpret_cast<std::uintptr_t>(view->data()) % 4096, 0u) << "sections start on a page";
  const std::span<const codec::VertexLuminanceRecord> mapped(
      reinterpret_cast<const codec::VertexLuminanceRecord*>(view->data()), records.size());
  const Scene zero = with_records(mapped, file->bytes());
  const Scene old = cpu_decoded(records);

  // CPU backend: the mapped records decode to exactly the old path's floats.
  auto cpu = make_cpu_renderer();
  const Image cpu_zero = render(*cpu, zero);
  EXPECT_EQ(cpu->stats().luminance_path, "cpu");
  const Image cpu_old = render(*cpu, old);
  EXPECT_EQ(cpu->stats().luminance_path, "none");
  ASSERT_EQ(cpu_zero.rgba.size(), cpu_old.rgba.size());
  EXPECT_EQ(std::memcmp(cpu_zero.rgba.data(), cpu_old.rgba.data(), cpu_zero.rgba.size() * sizeof(float)), 0);

  OVERCAST_VULKAN_OR_SKIP(gpu, /*validation=*/true);
  const Image gpu_zero = render(*gpu, zero);
  EXPECT_EQ(gpu->stats().luminance_path, device_imports() ? "host-import" : "staging");
  const Image gpu_old = render(*gpu, old);
  EXPECT_EQ(gpu->stats().luminance_path, "none");
  expect_same(gpu_zero, gpu_old, "mapped records (GPU decode) vs CPU-decoded floats");

  // Vulkan vs CPU within the documented tolerance (README, render_compare_test).
  const test::ImageDiff d = test::compare(gpu_zero, cpu_zero, 2e-3, 0.01);
  EXPECT_LE(d.outliers + d.coverage_mismatch, d.pixels / 100) << d.outliers << " outliers";
  double lit = 0.0;
  for (std::size_t i = 0; i < gpu_zero.rgba.size(); i += 4) lit += gpu_zero.rgba[i + 1];
  EXPECT_GT(lit, 0.0);
  EXPECT_EQ(validation_messages().size(), 0u) << (validation_messages().empty() ? "" : validation_messages()[0]);

  // The floor's hybrid luminance really comes from the records: other records, other image.
  std::vector<codec::VertexLuminanceRecord> brighter(mapped.begin(), mapped.end());
  for (std::size_t i = kLead; i < brighter.size(); ++i) {
    auto v = codec::decode_vertex_luminance(brighter[i]);
    brighter[i] = codec::encode_vertex_luminance({v.base * 4.0f, v.directional * 4.0f});
  }
  const Image gpu_bright = render(*gpu, with_records(brighter, {}));
  EXPECT_GT(test::compare(gpu_bright, gpu_zero, 1e-3, 0.01).outliers, d.pixels / 20);
}

TEST(ZeroCopy, ForcedStagingAndZstdSectionGiveTheSameImage) {
  const Scene base = test::showcase_scene();
  const auto records = make_records(base.meshes[0]);
  auto file = format::Container::open(write_container("plain2", records, format::Compression::kNone));
  ASSERT_TRUE(file.ok());
  auto view = file->view(*file->find(format::SectionType::kVertexLuminance));
  ASSERT_TRUE(view.ok());
  const std::span<const codec::VertexLuminanceRecord> mapped(
      reinterpret_cast<const codec::VertexLuminanceRecord*>(view->data()), records.size());

  OVERCAST_VULKAN_OR_SKIP(gpu, /*validation=*/true, /*host_import=*/true);
  const Image imported = render(*gpu, with_records(mapped, file->bytes()));
  auto staging = test::vulkan_or_skip(true, /*host_import=*/false);
  ASSERT_TRUE(staging);
  const Image staged = render(*staging, with_records(mapped, file->bytes()));
  EXPECT_EQ(staging->stats().luminance_path, "staging");
  ASSERT_EQ(staged.rgba.size(), imported.rgba.size());
  EXPECT_EQ(std::memcmp(staged.rgba.data(), imported.rgba.data(), staged.rgba.size() * sizeof(float)), 0);

  // A mapping that ends right after the records cannot hold the widened import range (unless
  // the records happen to end on an alignment boundary): the renderer stages instead of failing.
  std::vector<codec::VertexLuminanceRecord> heap(records.size() + 1);
  std::memcpy(heap.data() + 1, records.data(), records.size() * sizeof(codec::VertexLuminanceRecord));
  const std::span<const codec::VertexLuminanceRecord> inner(heap.data() + 1, records.size());
  const Image tight = render(*gpu, with_records(inner, std::as_bytes(inner)));
  if (reinterpret_cast<std::uintptr_t>(inner.data()) % 4096 != 0) {
    EXPECT_EQ(gpu->stats().luminance_path, "staging");
  }
  EXPECT_EQ(std::memcmp(tight.rgba.data(), imported.rgba.data(), tight.rgba.size() * sizeof(float)), 0);

  // zstd section: decode_into a buffer, then the same upload.
  auto zfile = format::Container::open(write_container("zstd", records, format::Compression::kZstd));
  ASSERT_TRUE(zfile.ok());
  const format::SectionInfo* zs = zfile->find(format::SectionType::kVertexLuminance);
  ASSERT_NE(zs, nullptr);
  ASSERT_EQ(zs->compression, format::Compression::kZstd);
  std::vector<codec::VertexLuminanceRecord> decoded(zs->decoded_size / sizeof(codec::VertexLuminanceRecord));
  ASSERT_TRUE(zfile->decode_into(*zs, std::as_writable_bytes(std::span(decoded))).ok());
  const Image from_zstd = render(*gpu, with_records(decoded, {}));
  EXPECT_EQ(std::memcmp(from_zstd.rgba.data(), imported.rgba.data(), from_zstd.rgba.size() * sizeof(float)), 0);
  EXPECT_EQ(validation_messages().size(), 0u) << (validation_messages().empty() ? "" : validation_messages()[0]);
}

// The GLSL decoder (the vertex shader's) vs codec::decode_vertex_luminance: every 16-bit code in
// both halves, plus random records. Code 0 must be exactly 0; otherwise only exp2 may round: the
// exponent x = (c - 32768) / 2048 is exact, Vulkan bounds GLSL exp2 to 3 + 2|x| ulp and std::exp2
// rounds within 1 ulp, so a difference beyond (4 + 2|x|) * 2^-23 relative is a decode mismatch.
TEST(ZeroCopy, GlslDecodeMatchesCodecOnEveryCode) {
  std::vector<codec::VertexLuminanceRecord> recs;
  for (std::uint32_t c = 0; c < 65536; ++c) recs.push_back({c | ((65535u - c) << 16)});
  std::mt19937 rng(2020);
  for (int i = 0; i < 200000; ++i) recs.push_back({static_cast<std::uint32_t>(rng())});
  auto gpu = decode_vertex_luminance_on_device(recs);
  if (!gpu && gpu.error().code == ErrorCode::kNoDevice) OVERCAST_SKIP_WITHOUT_VULKAN(gpu.error().message);
  ASSERT_TRUE(gpu.ok()) << gpu.error().message;
  ASSERT_EQ(gpu->size(), recs.size());
  std::size_t mismatches = 0, inexact = 0;
  float worst_rel = 0.0f;
  auto check = [&](float g, float c, std::uint32_t code) {
    if (code == 0) {
      mismatches += g != 0.0f;
      return;
    }
    const float rel = std::abs(g - c) / c;
    worst_rel = std::max(worst_rel, rel);
    inexact += g != c;
    const float x = std::abs((float(code) - 32768.0f) / 2048.0f);
    mismatches += rel > (4.0f + 2.0f * x) * 0x1p-23f;
  };
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const codec::VertexLuminance c = codec::decode_vertex_luminance(recs[i]);
    check((*gpu)[i].base, c.base, recs[i].bits & 0xFFFFu);
    check((*gpu)[i].directional, c.directional, recs[i].bits >> 16);
  }
  EXPECT_EQ(mismatches, 0u) << "worst relative difference " << worst_rel;
  RecordProperty("inexact", std::to_string(inexact));
  RecordProperty("worst_rel", std::to_string(worst_rel));
  std::printf("GLSL vs codec decode: %zu values, %zu not bit-equal, worst relative difference %.3g\n",
              recs.size() * 2, inexact, double(worst_rel));
}

TEST(ZeroCopy, RecordRangesAreValidated) {
  Scene s = test::showcase_scene();
  std::vector<codec::VertexLuminanceRecord> few(10);
  s.meshes[0].vertex_luminance.clear();
  s.meshes[0].luminance_first = 5;  // needs positions.size() records from 5
  s.luminance_records = few;
  auto r = validate_scene(s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("exceed"), std::string::npos) << r.error().message;
  s = test::showcase_scene();
  std::vector<codec::VertexLuminanceRecord> many(s.meshes[0].positions.size());
  s.meshes[0].luminance_first = 0;  // and keeps its floats: ambiguous
  s.luminance_records = many;
  EXPECT_FALSE(validate_scene(s).ok());
  s.meshes[0].vertex_luminance.clear();
  EXPECT_TRUE(validate_scene(s).ok());
  s.luminance_mapping = std::as_bytes(std::span(many)).subspan(4);  // records not inside
  EXPECT_FALSE(validate_scene(s).ok());
}

}  // namespace
}  // namespace overcast::vulkan
