// Levels synthesised directly as container data (format::BakeData), for streaming at scales that
// are too slow to bake: a flat grid of streaming cells, each with the probe, mesh and vertex
// counts a baked level has per cell (CellDensity; the defaults are those of the baked city,
// tools/city_figures.sh). The lighting values are plausible, not baked: one sky-like SH and open
// occlusion for every probe, a constant luminance per vertex.
#pragma once

#include <cstdint>

#include <overcast/format/lighting.hpp>

namespace overcast::scenes {

/// Per 16 m column of the city baked at spacing 2 m (scenes::city, tools/city_figures.sh): 26010
/// probes, 58788 vertices and 77 meshes over its 100 x 100 m probe grid (2 x 2 blocks), i.e.
/// 2.6 probes and 6.4 vertices a square metre: 666 probes and 1630 vertices a column.
struct CellDensity {
  float cell_size = 16.0f;               ///< streaming cell edge, metres (bake --cell)
  float probe_spacing = 2.0f;            ///< metres between probes (bake --spacing)
  std::uint32_t probe_layers = 10;       ///< probes per cell column, stacked from y = 0 (closer than
                                         ///< probe_spacing when they would not fit in one cell size)
  std::uint32_t meshes_per_cell = 2;     ///< meshes whose bounds' centre falls in the cell
  std::uint32_t vertices_per_mesh = 800;
  bool occlusion = true;                 ///< occlusion records (8 B per probe)
};

/// cells_x x cells_z cells in the XZ plane, cell (i, j) covering [i, i + 1) x [j, j + 1) cell
/// sizes, with (cell_size / probe_spacing)^2 x probe_layers probes on a grid inside it. Passes
/// format::bake_sections' checks. Deterministic.
format::BakeData tiled_level(std::uint32_t cells_x, std::uint32_t cells_z, const CellDensity& density = {});

}  // namespace overcast::scenes
