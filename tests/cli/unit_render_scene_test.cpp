// tools::open_bake + build_render_scene: `overcast render` and `overcast demo` read a bake's
// records in place (issue 10: no read_bake copies), and the scene keeps what it points into alive.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include <overcast/baker/scene.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/shading_model.hpp>
#include "render_scene.hpp"

namespace overcast::tools {
namespace {

// A 3x1x3 probe grid over a 2 m quad (one mesh, 4 vertices, one streaming cell).
format::BakeData small_bake() {
  format::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid);
  d.layout.dims[0] = 3;
  d.layout.dims[1] = 1;
  d.layout.dims[2] = 3;
  d.layout.origin[0] = d.layout.origin[2] = -1.0f;
  d.layout.origin[1] = 0.5f;
  d.layout.occlusion_max_distance = 8.0f;
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(0.5f);
  for (std::uint32_t i = 0; i < 9; ++i) {
    format::ProbePosition p;
    p.position[0] = -1.0f + static_cast<float>(i % 3);
    p.position[1] = 0.5f;
    const std::uint32_t row = i / 3;  // integer division: the probes' grid row
    p.position[2] = -1.0f + static_cast<float>(row);
    d.probes.push_back(p);
    d.probe_sh.push_back(codec::encode_probe_sh(sky));
  }
  d.layout.probe_count = 9;
  format::MeshEntry m;
  m.vertex_count = 4;
  d.meshes.push_back(m);
  for (int v = 0; v < 4; ++v) d.vertices.push_back(codec::encode_vertex_luminance({1.0f, 0.25f}));
  format::StreamingCell cell;
  cell.probe_count = 9;
  cell.mesh_count = 1;
  cell.vertex_count = 4;
  cell.bounds_min[0] = cell.bounds_min[2] = -1.0f;
  cell.bounds_min[1] = cell.bounds_max[1] = 0.5f;
  cell.bounds_max[0] = cell.bounds_max[2] = 1.0f;
  d.cells.push_back(cell);
  // Cell (0, 0, 0) starts at the lowest probe (its probes lie in its coordinate box).
  d.streaming.origin[0] = d.streaming.origin[2] = -1.0f;
  return d;
}

baker::Scene quad() {
  baker::Scene s;
  baker::MeshInstance m;
  m.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.indices = {0, 2, 1, 0, 3, 2};
  m.albedo_factor = glm::vec3(0.5f);
  s.meshes.push_back(m);
  return s;
}

std::string temp_path(const char* name) {
  return ::testing::TempDir() + "overcast_render_scene_" + std::to_string(::getpid()) + "_" + name + ".ovc";
}

template <class T>
bool inside(std::span<const T> span, std::span<const std::byte> bytes) {
  const auto* p = reinterpret_cast<const std::byte*>(span.data());
  return !span.empty() && p >= bytes.data() && p + span.size_bytes() <= bytes.data() + bytes.size();
}

TEST(RenderScene, RecordsAreReadInPlaceFromTheMappedFile) {
  const std::string path = temp_path("mapped");
  const format::BakeData d = small_bake();
  ASSERT_TRUE(format::write_bake_file(path, d));
  auto bake = open_bake(path);
  ASSERT_TRUE(bake) << format::to_string(bake.error());
  const std::span<const std::byte> mapping = (*bake)->container->bytes();
  auto built = build_render_scene(*bake, quad(), ProbeLighting::kPerPixel);
  ASSERT_TRUE(built) << built.error().message;
  const render::ProbeRecords& rec = built->scene.lighting.records;
  // Not copies: the renderer's spans are the file's records.
  EXPECT_TRUE(inside(rec.positions, mapping));
  EXPECT_TRUE(inside(rec.sh, mapping));
  EXPECT_TRUE(inside(built->scene.luminance_records, mapping));
  EXPECT_EQ(built->luminance_source, "mapped");
  EXPECT_EQ(built->scene.luminance_mapping.data(), mapping.data());
  EXPECT_EQ(built->hybrid_meshes, 1u);
  EXPECT_EQ(built->valid_probes, 9u);
  // The scene owns the mapping through its records: dropping every other handle keeps it valid,
  // and the probe lookups still read the file's values.
  bake->reset();
  const render::ProbeField field(rec);
  const codec::Sh3Rgb r = field.radiance({0, 0, 0}, {0, 1, 0}, false);
  EXPECT_NEAR(r.c[0].x, codec::decode_probe_sh(d.probe_sh[4]).c[0].x, 1e-6f);
  std::remove(path.c_str());
}

TEST(RenderScene, ZstdRecordsAreDecodedOnceByTheView) {
  const std::string path = temp_path("zstd");
  format::BakeWriteOptions o;
  o.compress_records = true;
  ASSERT_TRUE(format::write_bake_file(path, small_bake(), o));
  auto bake = open_bake(path);
  ASSERT_TRUE(bake) << format::to_string(bake.error());
  auto built = build_render_scene(*bake, quad(), ProbeLighting::kPerPixel);
  ASSERT_TRUE(built) << built.error().message;
  EXPECT_EQ(built->luminance_source, "decoded");
  EXPECT_TRUE(built->scene.luminance_mapping.empty());
  EXPECT_EQ(built->scene.luminance_records.data(), (*bake)->view.vertices.data());
  EXPECT_EQ(built->scene.lighting.records.sh.data(), (*bake)->view.probe_sh.data());
  std::remove(path.c_str());
}

TEST(RenderScene, ABrokenFileIsRefusedByTheSameChecksAsValidate) {
  // A mesh stream longer than vertex_luminance (written section by section: bake_sections itself
  // refuses it, since the writer and the readers share one rule set).
  auto sections = format::bake_sections(small_bake());
  ASSERT_TRUE(sections);
  for (auto& s : *sections) {
    if (s.type != static_cast<std::uint32_t>(format::SectionType::kMeshTable)) continue;
    const std::uint32_t more = 5;
    std::memcpy(s.data.data() + 12, &more, 4);  // MeshEntry::vertex_count
  }
  auto bytes = format::write_container(*sections);
  ASSERT_TRUE(bytes);
  const std::string path = temp_path("broken");
  ASSERT_TRUE(format::write_file_atomic(path, *bytes));
  const auto report = format::validate_memory(*bytes);
  ASSERT_FALSE(report.valid);
  auto bake = open_bake(path);
  ASSERT_FALSE(bake);
  EXPECT_EQ(bake.error().message, report.diagnostics.front().message);
  EXPECT_FALSE(open_bake(temp_path("absent")));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace overcast::tools

namespace overcast::tools {
namespace {

// spec/lighting.md 13: a dynamic node's mesh is lit through its own atlas block, turned with its
// node, never per pixel and never from a vertex stream, even one whose (node, mesh, primitive)
// matches (a file baked before the node was marked); the static meshes keep their lighting.
TEST(RenderScene, DynamicMeshesAreLitThroughTheirAtlasBlocks) {
  const std::string path = temp_path("dynamic");
  ASSERT_TRUE(format::write_bake_file(path, small_bake()));
  auto bake = open_bake(path);
  ASSERT_TRUE(bake) << format::to_string(bake.error());
  baker::Scene gltf = quad();
  baker::MeshInstance crate = gltf.meshes[0];  // node 0 mesh 0 primitive 0: the bake's stream key
  const float c = std::cos(0.5f), s = std::sin(0.5f);
  crate.node_to_world = glm::mat4(glm::vec4(c, 0, s, 0), glm::vec4(0, 1, 0, 0), glm::vec4(-s, 0, c, 0), glm::vec4(0, 1, 0, 1));
  for (auto& p : crate.positions) p = glm::vec3(crate.node_to_world * glm::vec4(p * 0.25f, 1.0f));
  gltf.dynamic_meshes.push_back(crate);
  auto built = build_render_scene(*bake, gltf, ProbeLighting::kPerPixel);
  ASSERT_TRUE(built) << built.error().message;
  ASSERT_EQ(built->scene.meshes.size(), 2u);
  EXPECT_EQ(built->dynamic_meshes, 1u);
  EXPECT_EQ(built->hybrid_meshes, 1u);  // the static quad only
  const render::Mesh& fixed = built->scene.meshes[0];
  EXPECT_TRUE(fixed.per_pixel_probes);
  EXPECT_NE(fixed.luminance_first, render::Mesh::kNoRecords);
  const render::Mesh& moving = built->scene.meshes[1];
  EXPECT_FALSE(moving.per_pixel_probes);
  EXPECT_EQ(moving.luminance_first, render::Mesh::kNoRecords);
  ASSERT_EQ(built->scene.lighting.boxes.size(), 1u);
  EXPECT_EQ(moving.atlas_box, 0u);
  const render::AtlasBox& box = built->scene.lighting.boxes[0];
  EXPECT_NEAR(glm::dot(box.axes[0], glm::vec3(c, 0, s)), 1.0f, 1e-5f);  // turned with the node
  EXPECT_NEAR(box.center.y, 1.0f, 1e-5f);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace overcast::tools
