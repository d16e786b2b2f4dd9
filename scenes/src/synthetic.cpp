#include <overcast/scenes/synthetic.hpp>

#include <algorithm>
#include <cmath>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::scenes {

format::BakeData tiled_level(std::uint32_t cells_x, std::uint32_t cells_z, const CellDensity& d) {
  format::BakeData out;
  const auto per_side = static_cast<std::uint32_t>(std::max(1.0f, std::floor(d.cell_size / d.probe_spacing)));
  const std::uint64_t probes_per_cell = std::uint64_t{per_side} * per_side * d.probe_layers;
  // The layers stay inside the cell's coordinate box (a probe lies in the cell of its coordinates,
  // spec/container.md 5.2 rule 7), closer than the spacing when they would not fit.
  const float layer_step = std::min(d.probe_spacing, d.cell_size / static_cast<float>(std::max(d.probe_layers, 1u)));
  const std::uint64_t cells = std::uint64_t{cells_x} * cells_z;
  out.probes.reserve(cells * probes_per_cell);
  out.probe_sh.reserve(cells * probes_per_cell);
  // A sky over a ground: radiance 1 from above, 0.2 from below, 0.6 + 0.4 sign(y), as SH3 (CS
  // phase): band 0 0.6 sqrt(4 pi); sign(y) has zonal l = 1 coefficient sqrt(3 pi) about +y, which
  // lands on i = 1 (-0.488603 y) with the opposite sign.
  codec::Sh3Rgb sky{};
  sky.c[0] = glm::vec3(0.6f * 3.5449077f);
  sky.c[1] = glm::vec3(-0.4f * 3.0699801f);
  const codec::ProbeShRecord sh = codec::encode_probe_sh(sky);
  codec::OcclusionFit open;
  for (auto& depth : open.depth) depth = 4.0f * d.probe_spacing;
  const codec::OcclusionRecord occ = codec::encode_occlusion(open, 4.0f * d.probe_spacing);
  codec::VertexLuminance lum;
  lum.base = 1.0f;
  lum.directional = 0.25f;
  const codec::VertexLuminanceRecord vrec = codec::encode_vertex_luminance(lum);
  out.layout.kind = 1;  // explicit positions
  out.layout.occlusion_max_distance = d.occlusion ? 4.0f * d.probe_spacing : 0.0f;
  out.streaming.cell_size = d.cell_size;
  std::uint32_t node = 0;
  for (std::uint32_t j = 0; j < cells_z; ++j) {
    for (std::uint32_t i = 0; i < cells_x; ++i) {
      format::StreamingCell c;
      c.coord[0] = static_cast<std::int32_t>(i);
      c.coord[1] = 0;
      c.coord[2] = static_cast<std::int32_t>(j);
      c.first_probe = static_cast<std::uint32_t>(out.probes.size());
      c.probe_count = static_cast<std::uint32_t>(probes_per_cell);
      c.first_mesh = static_cast<std::uint32_t>(out.meshes.size());
      c.mesh_count = d.meshes_per_cell;
      c.first_vertex = out.vertices.size();
      c.vertex_count = std::uint64_t{d.meshes_per_cell} * d.vertices_per_mesh;
      const float x0 = d.cell_size * static_cast<float>(i), z0 = d.cell_size * static_cast<float>(j);
      for (std::uint32_t y = 0; y < d.probe_layers; ++y) {
        for (std::uint32_t z = 0; z < per_side; ++z) {
          for (std::uint32_t x = 0; x < per_side; ++x) {
            format::ProbePosition p;
            p.position[0] = x0 + d.probe_spacing * (static_cast<float>(x) + 0.5f);
            p.position[1] = layer_step * (static_cast<float>(y) + 0.5f);
            p.position[2] = z0 + d.probe_spacing * (static_cast<float>(z) + 0.5f);
            p.flags = format::kProbeValid;
            out.probes.push_back(p);
            out.probe_sh.push_back(sh);
            if (d.occlusion) out.occlusion.push_back(occ);
          }
        }
      }
      for (std::uint32_t m = 0; m < d.meshes_per_cell; ++m) {
        format::MeshEntry e;
        e.gltf_node = e.gltf_mesh = node++;
        e.vertex_count = d.vertices_per_mesh;
        e.first_vertex = out.vertices.size();
        e.cell = static_cast<std::uint32_t>(out.cells.size());
        out.meshes.push_back(e);
        out.vertices.insert(out.vertices.end(), d.vertices_per_mesh, vrec);
      }
      // Bounds of its probes and meshes (the meshes lie inside the cell's column).
      c.bounds_min[0] = x0;
      c.bounds_min[1] = 0.0f;
      c.bounds_min[2] = z0;
      c.bounds_max[0] = x0 + d.cell_size;
      c.bounds_max[1] = layer_step * static_cast<float>(d.probe_layers);
      c.bounds_max[2] = z0 + d.cell_size;
      out.cells.push_back(c);
    }
  }
  out.layout.probe_count = static_cast<std::uint32_t>(out.probes.size());
  out.streaming.cell_count = static_cast<std::uint32_t>(out.cells.size());
  return out;
}

}  // namespace overcast::scenes
