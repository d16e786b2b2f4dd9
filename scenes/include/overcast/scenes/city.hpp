// A procedural city district for benches, tests and figures: a grid of city blocks separated by
// streets, each block four closed buildings of rooms (exterior walls with windows, interior walls
// with doorways, a floor slab per storey, a roof), some with an arcade (a portico on pillars)
// along a street, on a ground tiled per block.
//
// Units and frame are glTF's: metres, +Y up. Every solid is an axis-aligned closed box with
// outward, counter-clockwise faces. Deterministic: the same options give the same scene (and
// baker::save_gltf writes the same bytes) on every machine; nothing depends on the standard
// library's random distributions.
//
// Layout (metres): a block tile is kTilePitch square, a street of kStreetWidth runs along its
// -X and -Z edges (half of it along each side of the tile boundary), tile (i, j) starts at
// (i, j) x kTilePitch. Storeys are kStoreyHeight high.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>

namespace overcast::scenes {

inline constexpr float kTilePitch = 48.0f;     ///< block + street, metres
inline constexpr float kStreetWidth = 12.0f;   ///< kerb to kerb plus pavements
inline constexpr float kStoreyHeight = 3.2f;   ///< floor to floor
inline constexpr float kSlabThickness = 0.25f;
inline constexpr float kExteriorWall = 0.3f;
inline constexpr float kInteriorWall = 0.15f;
inline constexpr float kGroundQuad = 2.0f;     ///< ground grid spacing (vertices for vertex lighting)

struct CityOptions {
  std::uint32_t blocks_x = 2, blocks_z = 2;  ///< city blocks along X and Z (size parameter)
  std::uint64_t seed = 1;                    ///< layout variation; same options -> same scene
  std::uint32_t min_storeys = 2;             ///< storeys per building, drawn in [min, max]
  std::uint32_t max_storeys = 4;
  /// false: no window openings (the walls are solid there), so every building is sealed; for
  /// tests of closedness.
  bool windows = true;
};

/// A window opening: the box of empty space through an exterior wall (its thickness included).
struct Opening {
  glm::vec3 lo{0.0f}, hi{0.0f};
};

/// Where things are, for tests and camera paths.
struct BuildingLayout {
  glm::vec3 lo{0.0f}, hi{0.0f};       ///< outer bounds of the shell (walls, floor slab, roof)
  std::uint32_t storeys = 0;
  bool arcade = false;                ///< an arcade in front of the building's street side
  std::vector<glm::vec3> room_centres;  ///< the middle of every room's air, metres
  std::vector<Opening> windows;       ///< every window of the building (empty if !windows)
  std::uint32_t first_mesh = 0;       ///< its meshes are [first_mesh, first_mesh + mesh_count)
  std::uint32_t mesh_count = 0;
};

struct CityLayout {
  glm::vec3 lo{0.0f}, hi{0.0f};  ///< the ground's extent (y: ground slab bottom to tallest roof)
  std::vector<BuildingLayout> buildings;
  /// Points along the middle of the streets at eye height (1.7 m), a closed loop around the
  /// district then through its inner streets: a camera path for streaming.
  std::vector<glm::vec3> street_path;
};

/// The district's geometry: per block tile one ground mesh, then per building one mesh per storey
/// (its floor slab, exterior and interior walls), one roof mesh and, with an arcade, one arcade
/// mesh. gltf_node / gltf_mesh number the meshes in order (baker::save_gltf's layout).
baker::Scene city(const CityOptions& options);

/// The layout city(options) builds (the same draws).
CityLayout city_layout(const CityOptions& options);

/// Both at once.
struct City {
  baker::Scene scene;
  CityLayout layout;
};
City make_city(const CityOptions& options);

/// Appends the closed box [lo, hi] (24 vertices, 12 triangles, outward counter-clockwise faces)
/// to `mesh`.
void append_box(baker::MeshInstance& mesh, const glm::vec3& lo, const glm::vec3& hi);

}  // namespace overcast::scenes
