// The level and view the residency tests share (tests/render/residency_test.cpp on the CPU
// backend, tests/vulkan/residency_vulkan_test.cpp on Vulkan): 4 x 4 streaming cells of 4 m, each
// with 32 jittered probes whose radiance varies across the level, and a 16 m floor lit per pixel.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/renderer.hpp>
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

}  // namespace overcast::render::test
