// Pieces bake() and estimate_bake() share, so that the estimate counts what the bake does.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/format/result.hpp>

namespace overcast::baker::detail {

/// Streaming cell coordinates stay below this many cells from the origin on every axis (they are
/// int32 in the file, spec/container.md; the bound leaves room for neighbour offsets).
inline constexpr float kMaxCellCoordinate = 1073741824.0f;  // 2^30

/// Whether `p` (>= origin on every axis) lies in a cell whose coordinate fits: false for a
/// coordinate of 2^30 cells or more, and for non-finite ones. cell_of() needs this to hold.
inline bool cell_fits(const glm::vec3& p, const glm::vec3& origin, float size) {
  const glm::vec3 c = (p - origin) / size;
  return c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f && c.x < kMaxCellCoordinate && c.y < kMaxCellCoordinate &&
         c.z < kMaxCellCoordinate;
}

/// The error for a point that fails cell_fits(): the level spans too many streaming cells.
Error cell_range_error(const glm::vec3& p, float size);

/// The streaming origin of a level's probe positions and mesh-bounds centres: the floor of their
/// smallest coordinates (0 when there are none), or cell_range_error() for the first point whose
/// cell does not fit (cell_fits). bake(), check_shards() and merge_shards() all use it.
Result<glm::vec3> streaming_origin(std::span<const glm::vec3> probes, std::span<const glm::vec3> centres, float size);

/// The cell of `p`; cell_fits(p, origin, size) must hold.
inline glm::ivec3 cell_of(const glm::vec3& p, const glm::vec3& origin, float size) {
  const glm::vec3 c = glm::floor((p - origin) / size);
  return glm::ivec3(static_cast<int>(c.x), static_cast<int>(c.y), static_cast<int>(c.z));
}

struct CoordLess {
  bool operator()(const glm::ivec3& a, const glm::ivec3& b) const {
    if (a.z != b.z) return a.z < b.z;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
  }
};

/// bake()'s checks of the settings that do not depend on the scene: the error it gives, or none.
Result<void> check_settings(const BakeSettings& s);

/// The triangles of `mesh` whose centres test its vertex lighting (lighting.md 10): (area, first
/// index) of those with an edge longer than `spacing`, largest first (ties by index), at most
/// kMeshTestTriangles.
std::vector<std::pair<float, std::size_t>> mesh_test_triangles(const MeshInstance& mesh, float spacing);

/// Bounds of one mesh's vertices (min > max when it has none).
void mesh_bounds(const MeshInstance& mesh, glm::vec3& lo, glm::vec3& hi);

/// Area of the triangle whose indices start at `first_index`; 0 when an index is out of range or
/// the area is not finite (such triangles are never tested). The mesh tests' candidates (the
/// largest triangles, the wall crossings) and the estimate's count of them use it alike.
float triangle_area(const MeshInstance& mesh, std::size_t first_index);

/// The container's metadata section (tool, source, settings).
std::string metadata_json(const Scene& scene, const Sky& sky, const BakeSettings& s, float occlusion_max, bool grid);

/// Escaped occlusion rays count as this distance.
inline float occlusion_max_distance(const BakeSettings& s) {
  return s.occlusion_max_distance > 0.0f ? s.occlusion_max_distance : 4.0f * s.spacing;
}

/// Effective probe_rays_max (0 means 4 x rays).
inline std::uint64_t probe_rays_max(const BakeSettings& s) {
  return s.probe_rays_max == 0 ? 4ull * s.rays : s.probe_rays_max;
}

/// Whether a bake reads a bounce cache (lighting.md 12.5), and the cache it builds then.
inline bool uses_bounce_cache(const BakeSettings& s) { return s.bounce_cache && s.bounces > 0 && s.rays > 0; }
inline BounceCacheSettings bounce_cache_settings(const BakeSettings& s) {
  BounceCacheSettings cs;
  cs.cell = s.bounce_cache_cell > 0.0f ? s.bounce_cache_cell : 0.5f * s.spacing;
  cs.paths = s.bounce_cache_paths > 0 ? s.bounce_cache_paths : std::max<std::uint32_t>(128, s.rays / 4);
  cs.bounces = s.bounces;
  cs.seed = s.seed;
  return cs;
}

/// Worker threads of a bake.
unsigned bake_threads(const BakeSettings& s);

/// Rays of the buried-point test of vertex samples and mesh test points (lighting.md 8.1, 10).
inline constexpr std::uint32_t kBuriedTestRays = 32;
/// A buried vertex tries the centroids of at most this many adjacent triangles (largest first),
/// each at these fractions of the way from the vertex: at most 1 + 6 x 6 buried-point tests.
inline constexpr std::size_t kBuriedTriangles = 6;
inline constexpr float kVertexSampleSteps[] = {0.05f, 0.15f, 0.3f, 0.5f, 0.75f, 1.0f};
inline constexpr std::uint64_t kVertexBuriedTestsMax = 1 + kBuriedTriangles * std::size(kVertexSampleSteps);

}  // namespace overcast::baker::detail
