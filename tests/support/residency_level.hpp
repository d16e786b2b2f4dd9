// The level and view the residency tests share (tests/render/residency_test.cpp on the CPU
// backend, tests/render/vulkan/residency_vulkan_test.cpp on Vulkan): 4 x 4 streaming cells of 4 m, each
// with 32 jittered probes whose radiance varies across the level, and a 16 m floor lit per pixel.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/residency.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::render::test {

inline constexpr float kCell = 4.0f;
inline constexpr int kCellsX = 4, kCellsZ = 4;

// 4 x 4 cells of 4 m, each with 4 x 2 x 4 probes about 1 m apart (jittered, so no two neighbours
// tie), radiance varying across the level so a wrong probe shows.
inline format::BakeData level(bool occlusion) {
  format::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  d.layout.occlusion_max_distance = 8.0f;
  d.streaming.cell_size = kCell;
  std::uint32_t seed = 12345;
  const auto jitter = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f) * 0.2f;
  };
  for (int cz = 0; cz < kCellsZ; ++cz)
    for (int cx = 0; cx < kCellsX; ++cx) {
      format::StreamingCell cell;
      cell.coord[0] = cx;
      cell.coord[2] = cz;
      cell.first_probe = static_cast<std::uint32_t>(d.probes.size());
      glm::vec3 lo(1e30f), hi(-1e30f);
      for (int iy = 0; iy < 2; ++iy)
        for (int iz = 0; iz < 4; ++iz)
          for (int ix = 0; ix < 4; ++ix) {
            const glm::vec3 p(kCell * cx + 0.5f + ix + jitter(), 0.5f + iy + jitter(), kCell * cz + 0.5f + iz + jitter());
            format::ProbePosition pp;
            pp.position[0] = p.x;
            pp.position[1] = p.y;
            pp.position[2] = p.z;
            d.probes.push_back(pp);
            codec::Sh3Rgb sh;
            sh.c[0] = glm::vec3(1.0f + 0.1f * p.x, 1.0f + 0.07f * p.z, 1.2f - 0.03f * p.x) * 3.5f;
            sh.c[2] = glm::vec3(0.4f + 0.02f * p.z);  // light from above, varying
            d.probe_sh.push_back(codec::encode_probe_sh(sh));
            if (occlusion) {
              codec::OcclusionFit fit;
              for (float& depth : fit.depth) depth = 2.0f + 0.1f * p.x;
              d.occlusion.push_back(codec::encode_occlusion(fit, d.layout.occlusion_max_distance));
            }
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
          }
      cell.probe_count = 32;
      for (int a = 0; a < 3; ++a) {
        cell.bounds_min[a] = lo[a];
        cell.bounds_max[a] = hi[a];
      }
      d.cells.push_back(cell);
    }
  d.layout.probe_count = static_cast<std::uint32_t>(d.probes.size());
  d.streaming.cell_count = static_cast<std::uint32_t>(d.cells.size());
  return d;
}

/// The meshes of level_with_meshes: cell c holds 1 + c % 3 of them, strips of 4, 6 or 8
/// vertices (by mesh index) lying just above the floor inside the cell; every 4th mesh is
/// probe-lit (its records stay in the file, and no pool takes them).
inline constexpr std::uint32_t kMeshStripRows = 2;
inline std::uint32_t strip_vertices(std::uint32_t mesh) { return 4 + 2 * (mesh % 3); }
inline bool strip_probe_lit(std::uint32_t mesh) { return mesh % 4 == 3; }

/// level(occlusion) with the strips' mesh entries and vertex records (each record its own
/// value, so a wrong one shows) in cell order.
inline format::BakeData level_with_meshes(bool occlusion) {
  format::BakeData d = level(occlusion);
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    format::StreamingCell& cell = d.cells[c];
    cell.first_mesh = static_cast<std::uint32_t>(d.meshes.size());
    cell.mesh_count = 1 + static_cast<std::uint32_t>(c % 3);
    cell.first_vertex = d.vertices.size();
    for (std::uint32_t k = 0; k < cell.mesh_count; ++k) {
      const auto m = static_cast<std::uint32_t>(d.meshes.size());
      format::MeshEntry e;
      e.gltf_node = e.gltf_mesh = m;
      e.vertex_count = strip_vertices(m);
      e.first_vertex = d.vertices.size();
      e.cell = static_cast<std::uint32_t>(c);
      d.meshes.push_back(e);
      d.mesh_lighting.push_back(strip_probe_lit(m) ? format::MeshLighting::kProbes : format::MeshLighting::kVertex);
      for (std::uint32_t v = 0; v < e.vertex_count; ++v) {
        const float x = static_cast<float>(d.vertices.size() % 17);
        d.vertices.push_back(codec::encode_vertex_luminance({1.0f + 0.25f * x, 0.2f + 0.05f * static_cast<float>(v)}));
      }
    }
    cell.vertex_count = d.vertices.size() - cell.first_vertex;
  }
  return d;
}

/// Strip mesh `m` of level_with_meshes (entry `e`) for rendering: per-pixel probe lighting,
/// bound to no records yet.
inline Mesh strip_mesh(const format::MeshEntry& e, std::uint32_t index_in_cell) {
  Mesh mesh;
  const float x0 = kCell * static_cast<float>(e.cell % kCellsX) + 0.3f;
  const float z0 = kCell * static_cast<float>(e.cell / kCellsX) + 0.3f + 1.2f * static_cast<float>(index_in_cell);
  const std::uint32_t columns = e.vertex_count / kMeshStripRows;
  for (std::uint32_t i = 0; i < columns; ++i)
    for (std::uint32_t r = 0; r < kMeshStripRows; ++r)
      mesh.positions.emplace_back(x0 + 3.4f * static_cast<float>(i) / static_cast<float>(columns - 1), 0.02f,
                                  z0 + 0.9f * static_cast<float>(r));
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 1, 0));
  for (std::uint32_t i = 0; i + 1 < columns; ++i) {
    const std::uint32_t a = 2 * i, b = a + 1, c = a + 2, dd = a + 3;
    mesh.indices.insert(mesh.indices.end(), {a, b, c, c, b, dd});
  }
  mesh.per_pixel_probes = true;
  mesh.albedo = glm::vec3(0.6f);
  return mesh;
}

inline std::vector<std::byte> write(const format::BakeData& d) {
  auto sections = format::bake_sections(d);
  EXPECT_TRUE(sections.ok());
  auto bytes = format::write_container(*sections);
  EXPECT_TRUE(bytes.ok());
  return *bytes;
}

inline std::unique_ptr<runtime::World> open(const std::vector<std::byte>& bytes) {
  runtime::WorldOptions o;
  o.worker_thread = false;
  auto w = runtime::World::from_memory(bytes, o);
  EXPECT_TRUE(w.ok()) << w.error().message;
  return std::move(*w);
}

// A 16 m floor at y = 0 lit per pixel, seen from above.
inline Scene floor_scene(const ProbeRecords& records) {
  Scene s;
  Mesh m;
  m.positions = {{0, 0, 0}, {16, 0, 0}, {16, 0, 16}, {0, 0, 16}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.indices = {0, 2, 1, 0, 3, 2};
  m.per_pixel_probes = true;
  m.albedo = glm::vec3(0.5f);
  s.meshes.push_back(m);
  s.lighting.records = records;
  return s;
}

inline RenderRequest view(const glm::vec3& target) {
  RenderRequest r;
  r.width = 48;
  r.height = 36;
  r.camera.eye = target + glm::vec3(0.0f, 6.0f, 3.0f);
  r.camera.target = target;
  r.features.cone_dominant = r.features.cone_direct = false;
  return r;
}

/// `records` on `r` (the CPU backend when null).
inline Image render(const ProbeRecords& records, const RenderRequest& req, Renderer* backend = nullptr) {
  auto own = backend ? nullptr : make_cpu_renderer();
  Renderer* r = backend ? backend : own.get();
  const Scene scene = floor_scene(records);
  auto ok = r->set_scene(scene);
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  auto img = r->render(req);
  EXPECT_TRUE(img.ok()) << img.error().message;
  return img ? *img : Image{};
}

/// The engine loop's frames two ways: `incremental` is given the scene once and then only each
/// frame's SceneChanges (the pool's changed slots, a crate that moves, strips whose vertex records
/// come and go with their cells through a LuminanceResidency), a fresh renderer from `fresh` is given the whole scene each frame.
/// Every frame must be the same image, bit for bit; the camera path evicts and reloads cells
/// under a pool smaller than the World's resident set. Returns the frames compared.
/// With `given_blocks` the crate's atlas block is the caller's (as a World's), changed with it.
inline int expect_incremental_equals_whole(Renderer& incremental, const std::function<std::unique_ptr<Renderer>()>& fresh,
                                           bool given_blocks = false) {
  const format::BakeData d = level_with_meshes(true);
  const auto bytes = write(d);
  auto world = open(bytes);
  ResidencyOptions o;
  o.slot_probes = 16;
  o.budget_bytes = 9 * ProbeResidency::slot_bytes(16);  // 4 cells of 32 probes, and one slot more
  o.upload_bytes_per_frame = 3 * 32 * sizeof(GpuProbe);  // a burst waits
  auto pool = ProbeResidency::create(*world, o);
  EXPECT_TRUE(pool.ok()) << pool.error().message;
  if (!pool) return 0;
  Scene scene = floor_scene((*pool)->records());
  // A crate lit through its atlas box, moving every other frame.
  Mesh crate;
  for (int i = 0; i < 8; ++i) crate.positions.emplace_back(i & 1 ? 0.5f : -0.5f, i & 2 ? 1.0f : 0.0f, i & 4 ? 0.5f : -0.5f);
  for (const glm::vec3& p : crate.positions) crate.normals.push_back(glm::normalize(p - glm::vec3(0, 0.5f, 0)));
  crate.indices = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  crate.atlas_box = 0;
  crate.albedo = glm::vec3(0.7f, 0.6f, 0.5f);
  const std::vector<glm::vec3> rest = crate.positions;
  scene.meshes.push_back(crate);
  scene.lighting.boxes.push_back(AtlasBox{});
  if (given_blocks) scene.lighting.blocks.emplace_back();
  // The level's strips, hybrid while their records are in the vertex-record pool (a budget that
  // holds fewer than the resident cells' meshes: some wait, freed ranges are taken again).
  LuminanceResidencyOptions lo;
  lo.budget_bytes = 40 * LuminanceResidency::kRecordBytes;
  auto records = LuminanceResidency::create(*world, lo);
  EXPECT_TRUE(records.ok()) << records.error().message;
  if (!records) return 0;
  const std::size_t first_strip = scene.meshes.size();
  for (std::uint32_t c = 0; c < d.cells.size(); ++c)
    for (std::uint32_t k = 0; k < d.cells[c].mesh_count; ++k)
      scene.meshes.push_back(strip_mesh(d.meshes[d.cells[c].first_mesh + k], k));
  scene.luminance_records = (*records)->records();
  const glm::vec3 path[] = {{2, 1, 2}, {2, 1, 2}, {8, 1, 8}, {14, 1, 14}, {14, 1, 14}, {14, 1, 2}, {2, 1, 14}, {8, 1, 8}};
  RenderRequest req = view({8.0f, 0.0f, 8.0f});
  req.camera.eye = {8.0f, 12.0f, 18.0f};
  int compared = 0;
  for (int frame = 0; frame < static_cast<int>(std::size(path)); ++frame) {
    world->update(path[frame], 5.0f);
    world->wait_idle();
    (*pool)->sync(*world, path[frame]);
    SceneChanges changes;
    changes.probe_ranges = (*pool)->changed_probe_ranges();
    if (frame % 2 == 0) {
      const glm::vec3 at(2.0f + 1.5f * frame, 0.0f, 4.0f + 0.5f * frame);
      for (std::size_t v = 0; v < rest.size(); ++v) scene.meshes[1].positions[v] = rest[v] + at;
      scene.lighting.boxes[0].center = at + glm::vec3(0, 0.5f, 0);
      scene.lighting.boxes[0].half_extent = glm::vec3(0.5f);
      changes.moved_meshes.push_back(1);
      changes.boxes.push_back(0);
      if (given_blocks) {
        for (int c = 0; c < 8; ++c) {
          scene.lighting.blocks[0][static_cast<std::size_t>(c)] = codec::Sh3Rgb{};
          scene.lighting.blocks[0][static_cast<std::size_t>(c)].c[0] = glm::vec3(1.0f + 0.2f * c, 2.0f - 0.1f * frame, 1.5f);
          scene.lighting.blocks[0][static_cast<std::size_t>(c)].c[2] = glm::vec3(0.3f * (c & 1));
        }
        changes.blocks.push_back(0);
      }
    }
    const LuminanceStats ls = (*records)->sync(*world, path[frame]);
    EXPECT_LE(ls.pool_bytes, lo.budget_bytes);
    EXPECT_LE(ls.used_bytes, ls.pool_bytes);
    const auto ranges = (*records)->changed_ranges();
    changes.luminance_ranges.assign(ranges.begin(), ranges.end());
    for (std::uint32_t m = 0; m < d.meshes.size(); ++m) {
      const std::uint64_t want = (*records)->first(m);
      Mesh& strip = scene.meshes[first_strip + m];
      if (strip.luminance_first == want) continue;
      strip.luminance_first = want;
      changes.luminance_meshes.push_back(static_cast<std::uint32_t>(first_strip + m));
    }
    if (frame == 0) {
      auto ok = incremental.set_scene(scene);
      EXPECT_TRUE(ok.ok()) << ok.error().message;
    } else {
      auto ok = incremental.update_scene(scene, changes);
      EXPECT_TRUE(ok.ok()) << ok.error().message;
      std::uint64_t probes = 0;
      for (const ProbeRange& r : changes.probe_ranges) probes += r.count;
      EXPECT_EQ(incremental.stats().probe_updates, probes) << "frame " << frame;
    }
    auto a = incremental.render(req);
    auto whole = fresh();
    EXPECT_TRUE(whole != nullptr);
    if (!whole) return compared;
    auto ok = whole->set_scene(scene);
    EXPECT_TRUE(ok.ok()) << ok.error().message;
    auto b = whole->render(req);
    EXPECT_TRUE(a.ok() && b.ok());
    if (!a || !b) return compared;
    EXPECT_EQ(a->rgba.size(), b->rgba.size());
    if (a->rgba.size() != b->rgba.size()) return compared;
    EXPECT_EQ(std::memcmp(a->rgba.data(), b->rgba.data(), a->rgba.size() * sizeof(float)), 0) << "frame " << frame;
    ++compared;
  }
  return compared;
}

}  // namespace overcast::render::test
