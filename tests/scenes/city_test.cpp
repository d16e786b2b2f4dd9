// scenes::city: deterministic bytes, sizes that follow the block count, a glTF that loads back,
// and buildings that are closed: from every room's centre each ray meets geometry, except rays
// that leave the building through one of its windows (Embree, through the baker's tracer).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <tuple>

#include <glm/geometric.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/scenes/city.hpp>

namespace overcast {
namespace {

std::filesystem::path temp_dir() {
  auto d = std::filesystem::path(OVERCAST_BINARY_DIR) / "tests" / "scenes_tmp";
  std::filesystem::create_directories(d);
  return d;
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string saved(const scenes::CityOptions& o, const std::string& name) {
  const auto path = temp_dir() / name;
  auto w = baker::save_gltf(scenes::city(o), path.string());
  EXPECT_TRUE(w) << w.error().message;
  return file_bytes(path);
}

TEST(City, SameOptionsWriteTheSameBytes) {
  scenes::CityOptions o;
  o.blocks_x = 2;
  o.blocks_z = 1;
  o.seed = 7;
  const std::string a = saved(o, "a.gltf"), b = saved(o, "b.gltf");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  o.seed = 8;
  EXPECT_NE(saved(o, "c.gltf"), a) << "the seed changes the layout";
}

// A building as a comparable key: its bounds, storeys and arcade.
using BuildingKey = std::tuple<float, float, float, float, float, std::uint32_t, bool>;
BuildingKey key(const scenes::BuildingLayout& b) { return {b.lo.x, b.lo.z, b.hi.x, b.hi.y, b.hi.z, b.storeys, b.arcade}; }

TEST(City, SizesFollowTheBlockCount) {
  std::size_t vertices_1x1 = 0;
  for (const auto& [bx, bz] : {std::pair{1u, 1u}, std::pair{3u, 2u}, std::pair{4u, 4u}}) {
    scenes::CityOptions o;
    o.blocks_x = bx;
    o.blocks_z = bz;
    const scenes::City c = scenes::make_city(o);
    const std::size_t blocks = std::size_t{bx} * bz;
    EXPECT_EQ(c.layout.buildings.size(), 4 * blocks);
    EXPECT_FLOAT_EQ(c.layout.hi.x, scenes::kTilePitch * static_cast<float>(bx));
    EXPECT_FLOAT_EQ(c.layout.hi.z, scenes::kTilePitch * static_cast<float>(bz));
    // Meshes: one ground tile per block, then per building one per storey, the roof, the arcade.
    // Ground: (48 / 2 + 1)^2 grid vertices and 5 slab faces per block.
    const std::size_t ground = 25 * 25 + 20;
    std::size_t meshes = 0, storeys = 0;
    for (std::size_t bi = 0; bi < c.layout.buildings.size(); ++bi) {
      const auto& b = c.layout.buildings[bi];
      if (bi % 4 == 0) {  // each block's ground tile comes before its four buildings
        EXPECT_EQ(c.scene.meshes[meshes].positions.size(), ground);
        ++meshes;
      }
      EXPECT_EQ(b.mesh_count, b.storeys + 1 + (b.arcade ? 1 : 0));
      EXPECT_EQ(b.first_mesh, meshes);
      meshes += b.mesh_count;
      storeys += b.storeys;
      EXPECT_GE(b.storeys, o.min_storeys);
      EXPECT_LE(b.storeys, o.max_storeys);
      EXPECT_EQ(b.room_centres.size(), 4u * b.storeys);
      EXPECT_EQ(b.windows.size(), 8u * b.storeys);  // every room has two exterior walls
      // Plausible metres: a building is 10..17 m on a side and kStoreyHeight a storey.
      EXPECT_GT(b.hi.x - b.lo.x, 10.0f);
      EXPECT_LT(b.hi.x - b.lo.x, 17.0f);
      EXPECT_GT(b.hi.z - b.lo.z, 10.0f);
      EXPECT_LT(b.hi.z - b.lo.z, 17.0f);
      EXPECT_NEAR(b.hi.y, scenes::kStoreyHeight * b.storeys + scenes::kSlabThickness, 1e-4);
    }
    EXPECT_EQ(c.scene.meshes.size(), meshes);
    // Every storey mesh has the same geometry whatever the footprint: the same vertex count.
    std::set<std::size_t> storey_vertices;
    for (const auto& b : c.layout.buildings) {
      for (std::uint32_t k = 0; k < b.storeys; ++k) storey_vertices.insert(c.scene.meshes[b.first_mesh + k].positions.size());
    }
    EXPECT_EQ(storey_vertices.size(), 1u);
    if (bx == 1 && bz == 1) vertices_1x1 = c.scene.vertex_count();
    // Vertices: linear in blocks up to the drawn storey counts (2..4, mean 3 per building).
    const double per_block = static_cast<double>(c.scene.vertex_count()) / static_cast<double>(blocks);
    EXPECT_GT(per_block, 0.5 * static_cast<double>(vertices_1x1));
    EXPECT_LT(per_block, 2.0 * static_cast<double>(vertices_1x1));
    EXPECT_EQ(c.scene.vertex_count(),
              blocks * ground + storeys * *storey_vertices.begin() + [&] {
                std::size_t rest = 0;
                for (const auto& b : c.layout.buildings) {
                  for (std::uint32_t k = b.storeys; k < b.mesh_count; ++k) rest += c.scene.meshes[b.first_mesh + k].positions.size();
                }
                return rest;
              }());
  }
  // A larger district with the same seed contains the smaller one, building for building.
  scenes::CityOptions small, large;
  small.blocks_x = small.blocks_z = 2;
  large.blocks_x = 3;
  large.blocks_z = 4;
  std::set<BuildingKey> in_large;
  for (const auto& b : scenes::city_layout(large).buildings) in_large.insert(key(b));
  for (const auto& b : scenes::city_layout(small).buildings) EXPECT_TRUE(in_large.count(key(b)));
}

TEST(City, GltfLoadsBackAsBuilt) {
  scenes::CityOptions o;
  o.blocks_x = 1;
  o.blocks_z = 2;
  const baker::Scene built = scenes::city(o);
  const auto path = (temp_dir() / "city_1x2.gltf").string();
  ASSERT_TRUE(baker::save_gltf(built, path));
  auto loaded = baker::load_gltf(path);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->load_summary.degenerate_triangles, 0u);
  EXPECT_EQ(loaded->load_summary.non_finite_triangles, 0u);
  ASSERT_EQ(loaded->meshes.size(), built.meshes.size());
  for (std::size_t i = 0; i < built.meshes.size(); ++i) {
    const auto& a = built.meshes[i];
    const auto& b = loaded->meshes[i];
    ASSERT_EQ(a.positions.size(), b.positions.size()) << "mesh " << i;
    ASSERT_EQ(a.indices, b.indices) << "mesh " << i;
    for (std::size_t v = 0; v < a.positions.size(); ++v) {
      ASSERT_EQ(a.positions[v], b.positions[v]) << "mesh " << i << " vertex " << v;
      ASSERT_LT(glm::length(a.normals[v] - b.normals[v]), 1e-6f);
    }
    EXPECT_LT(glm::length(a.albedo_factor - b.albedo_factor), 1e-6f);
  }
}

// Spherical Fibonacci directions.
std::vector<glm::vec3> directions(int n) {
  std::vector<glm::vec3> d;
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
    const double a = 2.0 * M_PI * (i * phi - std::floor(i * phi));
    d.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), static_cast<float>(z));
  }
  return d;
}

// Where the ray o + t d leaves the box [lo, hi] (o inside): the smallest positive slab exit.
float exit_distance(const glm::vec3& o, const glm::vec3& d, const glm::vec3& lo, const glm::vec3& hi) {
  float t = INFINITY;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0.0f) t = std::min(t, (hi[k] - o[k]) / d[k]);
    if (d[k] < 0.0f) t = std::min(t, (lo[k] - o[k]) / d[k]);
  }
  return t;
}

bool inside(const glm::vec3& p, const scenes::Opening& w, float eps) {
  return glm::all(glm::greaterThanEqual(p, w.lo - eps)) && glm::all(glm::lessThanEqual(p, w.hi + eps));
}

struct RoomRays {
  std::size_t rays = 0, escaped = 0, through_wall = 0, back_faces = 0;
};

RoomRays cast_from_rooms(const scenes::City& c, const std::vector<glm::vec3>& dirs) {
  auto tracer = baker::Tracer::create(c.scene, baker::Sky::uniform(glm::vec3(1.0f)));
  EXPECT_TRUE(tracer) << tracer.error().message;
  RoomRays r;
  if (!tracer) return r;
  for (const auto& b : c.layout.buildings) {
    for (const glm::vec3& o : b.room_centres) {
      std::size_t escaped_here = 0;
      for (const glm::vec3& d : dirs) {
        ++r.rays;
        const baker::RayHit h = tracer->intersect(o, d, 1e4f);
        const float t_exit = exit_distance(o, d, b.lo, b.hi);
        if (h.hit && h.t < t_exit) {
          r.back_faces += h.back_face;  // air sees the front faces of the solids around it
          continue;
        }
        // The ray leaves the building's box: it must be through one of its windows.
        ++escaped_here;
        const glm::vec3 p = o + t_exit * d;
        bool through_window = false;
        for (const auto& w : b.windows) through_window = through_window || inside(p, w, 1e-3f);
        r.through_wall += !through_window;
      }
      r.escaped += escaped_here;
    }
  }
  return r;
}

TEST(City, SealedBuildingsStopEveryRayFromEveryRoom) {
  scenes::CityOptions o;
  o.blocks_x = o.blocks_z = 1;
  o.windows = false;
  const scenes::City c = scenes::make_city(o);
  const RoomRays r = cast_from_rooms(c, directions(2048));
  EXPECT_GT(r.rays, 4u * 4u * 2u * 2048u - 1u);
  EXPECT_EQ(r.escaped, 0u);
  EXPECT_EQ(r.back_faces, 0u);
}

TEST(City, RaysLeaveARoomOnlyThroughWindows) {
  scenes::CityOptions o;
  o.blocks_x = o.blocks_z = 1;
  o.seed = 3;
  const scenes::City c = scenes::make_city(o);
  const RoomRays r = cast_from_rooms(c, directions(2048));
  EXPECT_EQ(r.through_wall, 0u) << "of " << r.escaped << " escaped rays";
  EXPECT_EQ(r.back_faces, 0u);
  // Each room has two windows of 1.4 x 1.5 m about 3.3 m away: about 2 x 1.5% of the sphere, so
  // some rays do get out (the windows are open).
  EXPECT_GT(r.escaped, r.rays / 200);
  EXPECT_LT(r.escaped, r.rays / 5);
}

}  // namespace
}  // namespace overcast
