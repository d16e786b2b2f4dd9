#include <overcast/scenes/city.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace overcast::scenes {
namespace {

// Storey and opening sizes, metres.
constexpr float kWindowWidth = 1.4f;
constexpr float kWindowSill = 0.9f;    // above the floor
constexpr float kWindowHeight = 1.5f;
constexpr float kDoorWidth = 1.0f;
constexpr float kDoorHeight = 2.1f;
constexpr float kLotSize = 18.0f;           // a block is 2 x 2 lots
constexpr float kArcadeDepth = 3.0f;        // from the facade to the pillars' outer face
constexpr float kStreetSideMargin = 3.5f;   // lot edge to facade on the arcade side
constexpr float kSideMargin = 1.0f;         // lot edge to facade on the other street side
constexpr float kPillar = 0.45f;
constexpr float kPillarPitch = 3.5f;
constexpr float kParapetHeight = 0.9f;
constexpr float kParapetThickness = 0.2f;
constexpr float kEyeHeight = 1.7f;

// splitmix64: a fixed, portable generator (std:: distributions differ between libraries).
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 24 bits: exact in float, the same everywhere.
  float unit() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }
  float range(float lo, float hi) { return lo + (hi - lo) * unit(); }
  std::uint32_t between(std::uint32_t lo, std::uint32_t hi) {  // inclusive
    return lo + static_cast<std::uint32_t>(next() % (static_cast<std::uint64_t>(hi - lo) + 1));
  }
};

// A lot's draws depend on the seed and the lot's place only, not on the district's size: a larger
// district contains a smaller one with the same seed, building for building.
Rng lot_rng(std::uint64_t seed, std::uint32_t i, std::uint32_t j, std::uint32_t lot) {
  Rng r{seed};
  r.state ^= Rng{(static_cast<std::uint64_t>(i) << 34) ^ (static_cast<std::uint64_t>(j) << 2) ^ lot}.next();
  r.next();
  return r;
}

// Face bits of a box: +X, -X, +Y, -Y, +Z, -Z.
constexpr unsigned kAllFaces = 0x3F;
constexpr unsigned kTop = 1u << 2;

void append_box_faces(baker::MeshInstance& m, const glm::vec3& lo, const glm::vec3& hi, unsigned faces) {
  // Corner c has x = hi.x if (c & 1), y = hi.y if (c & 2), z = hi.z if (c & 4).
  const auto corner = [&](int c) {
    return glm::vec3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
  };
  struct Face { glm::vec3 normal; std::array<int, 4> corners; };  // counter-clockwise from outside
  static constexpr std::array<Face, 6> kFaces = {{
      {{1, 0, 0}, {1, 3, 7, 5}},
      {{-1, 0, 0}, {0, 4, 6, 2}},
      {{0, 1, 0}, {2, 6, 7, 3}},
      {{0, -1, 0}, {0, 1, 5, 4}},
      {{0, 0, 1}, {4, 5, 7, 6}},
      {{0, 0, -1}, {0, 2, 3, 1}},
  }};
  for (std::size_t f = 0; f < kFaces.size(); ++f) {
    if ((faces & (1u << f)) == 0) continue;
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    for (int c : kFaces[f].corners) {
      m.positions.push_back(corner(c));
      m.normals.push_back(kFaces[f].normal);
    }
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
  }
}

// The ground of one tile: a 0.5 m slab whose top is a grid of kGroundQuad quads at y = 0.
baker::MeshInstance ground_tile(float x0, float z0, float size, const glm::vec3& albedo) {
  baker::MeshInstance m;
  m.albedo_factor = albedo;
  append_box_faces(m, {x0, -0.5f, z0}, {x0 + size, 0.0f, z0 + size}, kAllFaces & ~kTop);
  const auto n = static_cast<std::uint32_t>(std::lround(size / kGroundQuad));
  const float step = size / static_cast<float>(n);
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (std::uint32_t z = 0; z <= n; ++z) {
    for (std::uint32_t x = 0; x <= n; ++x) {
      m.positions.emplace_back(x0 + step * static_cast<float>(x), 0.0f, z0 + step * static_cast<float>(z));
      m.normals.emplace_back(0.0f, 1.0f, 0.0f);
    }
  }
  const std::uint32_t row = n + 1;
  for (std::uint32_t z = 0; z < n; ++z) {
    for (std::uint32_t x = 0; x < n; ++x) {
      const std::uint32_t a = base + z * row + x, b = a + 1, c = a + row, d = c + 1;
      for (std::uint32_t v : {a, c, d, a, d, b}) m.indices.push_back(v);  // counter-clockwise from +Y
    }
  }
  return m;
}

// An axis-aligned box with one coordinate axis (`along`, 0 = X or 2 = Z) running along a wall:
// [a, b] along it, [c0, c1] across it, [y0, y1] up.
void wall_box(baker::MeshInstance& m, int along, float a, float b, float c0, float c1, float y0, float y1) {
  if (b - a <= 1e-4f || y1 - y0 <= 1e-4f) return;
  if (along == 0) {
    append_box(m, {a, y0, c0}, {b, y1, c1});
  } else {
    append_box(m, {c0, y0, a}, {c1, y1, b});
  }
}

glm::vec3 along_box_point(int along, float a, float c, float y) {
  return along == 0 ? glm::vec3(a, y, c) : glm::vec3(c, y, a);
}

// A wall segment [a, b] (along `along`, across [c0, c1]) from floor to ceiling with an opening of
// `width` centred on the segment, from `bottom` to `top`.
void wall_with_opening(baker::MeshInstance& m, int along, float a, float b, float c0, float c1, float floor,
                       float ceiling, float width, float bottom, float top, Opening* opening) {
  const float mid = 0.5f * (a + b), o0 = mid - 0.5f * width, o1 = mid + 0.5f * width;
  wall_box(m, along, a, o0, c0, c1, floor, ceiling);
  wall_box(m, along, o1, b, c0, c1, floor, ceiling);
  wall_box(m, along, o0, o1, c0, c1, floor, bottom);
  wall_box(m, along, o0, o1, c0, c1, top, ceiling);
  if (opening) {
    const glm::vec3 p = along_box_point(along, o0, c0, bottom), q = along_box_point(along, o1, c1, top);
    opening->lo = glm::min(p, q);
    opening->hi = glm::max(p, q);
  }
}

struct Palette {
  glm::vec3 plaster, slab, roof, stone;
};

// One building on footprint [lo.x, hi.x] x [lo.z, hi.z] standing on y = 0. `arcade_side`: -1 for
// an arcade on the -Z facade, +1 on the +Z facade, 0 for none.
void add_building(City& city, const glm::vec3& lo, const glm::vec3& hi, std::uint32_t storeys, int arcade_side,
                  bool windows, const Palette& pal) {
  auto& meshes = city.scene.meshes;
  BuildingLayout b;
  b.storeys = storeys;
  b.arcade = arcade_side != 0;
  b.first_mesh = static_cast<std::uint32_t>(meshes.size());
  const float te = kExteriorWall, ti = kInteriorWall;
  const float xm = 0.5f * (lo.x + hi.x), zm = 0.5f * (lo.z + hi.z);
  // Room spans along X and Z (the air between the walls).
  const std::array<std::array<float, 2>, 2> rx = {{{lo.x + te, xm - 0.5f * ti}, {xm + 0.5f * ti, hi.x - te}}};
  const std::array<std::array<float, 2>, 2> rz = {{{lo.z + te, zm - 0.5f * ti}, {zm + 0.5f * ti, hi.z - te}}};
  for (std::uint32_t k = 0; k < storeys; ++k) {
    baker::MeshInstance m;
    m.albedo_factor = pal.plaster;
    const float y0 = kStoreyHeight * static_cast<float>(k), floor = y0 + kSlabThickness;
    const float ceiling = kStoreyHeight * static_cast<float>(k + 1);
    append_box(m, {lo.x, y0, lo.z}, {hi.x, floor, hi.z});  // the floor slab, under the walls too
    const float sill = floor + kWindowSill, top = sill + kWindowHeight;
    // Exterior walls: along X on the -Z and +Z sides (full length), along Z on the -X and +X
    // sides (between those). One window per room and exterior wall.
    for (int side = 0; side < 2; ++side) {
      const float cz0 = side == 0 ? lo.z : hi.z - te;
      const float cx0 = side == 0 ? lo.x : hi.x - te;
      const std::array<float, 3> xs = {lo.x, xm, hi.x}, zs = {lo.z + te, zm, hi.z - te};
      for (int r = 0; r < 2; ++r) {
        Opening wx, wz;
        if (windows) {
          wall_with_opening(m, 0, xs[r], xs[r + 1], cz0, cz0 + te, floor, ceiling, kWindowWidth, sill, top, &wx);
          wall_with_opening(m, 2, zs[r], zs[r + 1], cx0, cx0 + te, floor, ceiling, kWindowWidth, sill, top, &wz);
          b.windows.push_back(wx);
          b.windows.push_back(wz);
        } else {
          wall_box(m, 0, xs[r], xs[r + 1], cz0, cz0 + te, floor, ceiling);
          wall_box(m, 2, zs[r], zs[r + 1], cx0, cx0 + te, floor, ceiling);
        }
      }
    }
    // Interior walls: one along X at zm and one along Z at xm, a doorway into every room pair.
    for (int r = 0; r < 2; ++r) {
      wall_with_opening(m, 0, rx[r][0], rx[r][1], zm - 0.5f * ti, zm + 0.5f * ti, floor, ceiling, kDoorWidth, floor,
                        floor + kDoorHeight, nullptr);
      wall_with_opening(m, 2, rz[r][0], rz[r][1], xm - 0.5f * ti, xm + 0.5f * ti, floor, ceiling, kDoorWidth, floor,
                        floor + kDoorHeight, nullptr);
    }
    wall_box(m, 0, xm - 0.5f * ti, xm + 0.5f * ti, zm - 0.5f * ti, zm + 0.5f * ti, floor, ceiling);  // the crossing
    for (const auto& x : rx) {
      for (const auto& z : rz) {
        b.room_centres.emplace_back(0.5f * (x[0] + x[1]), 0.5f * (floor + ceiling), 0.5f * (z[0] + z[1]));
      }
    }
    meshes.push_back(std::move(m));
  }
  // Roof: the slab over the top storey and a parapet around it.
  const float roof = kStoreyHeight * static_cast<float>(storeys), roof_top = roof + kSlabThickness;
  baker::MeshInstance r;
  r.albedo_factor = pal.roof;
  append_box(r, {lo.x, roof, lo.z}, {hi.x, roof_top, hi.z});
  const float pt = kParapetThickness, ph = roof_top + kParapetHeight;
  append_box(r, {lo.x, roof_top, lo.z}, {hi.x, ph, lo.z + pt});
  append_box(r, {lo.x, roof_top, hi.z - pt}, {hi.x, ph, hi.z});
  append_box(r, {lo.x, roof_top, lo.z + pt}, {lo.x + pt, ph, hi.z - pt});
  append_box(r, {hi.x - pt, roof_top, lo.z + pt}, {hi.x, ph, hi.z - pt});
  meshes.push_back(std::move(r));
  b.lo = {lo.x, 0.0f, lo.z};
  b.hi = {hi.x, roof_top, hi.z};
  if (arcade_side != 0) {
    // A portico on the street side: a roof slab at the first floor's level from the facade out to
    // a row of pillars.
    baker::MeshInstance a;
    a.albedo_factor = pal.stone;
    const float f = arcade_side < 0 ? lo.z : hi.z;
    const float out = arcade_side < 0 ? f - kArcadeDepth : f + kArcadeDepth;
    const float z0 = std::min(f, out), z1 = std::max(f, out);
    append_box(a, {lo.x, kStoreyHeight, z0}, {hi.x, kStoreyHeight + kSlabThickness, z1});
    const float pz0 = arcade_side < 0 ? z0 : z1 - kPillar;
    const auto gaps = static_cast<std::uint32_t>(std::max(1L, std::lround((hi.x - lo.x - kPillar) / kPillarPitch)));
    const float pitch = (hi.x - lo.x - kPillar) / static_cast<float>(gaps);
    for (std::uint32_t i = 0; i <= gaps; ++i) {
      const float px = lo.x + pitch * static_cast<float>(i);
      append_box(a, {px, 0.0f, pz0}, {px + kPillar, kStoreyHeight, pz0 + kPillar});
    }
    meshes.push_back(std::move(a));
  }
  b.mesh_count = static_cast<std::uint32_t>(meshes.size()) - b.first_mesh;
  city.layout.buildings.push_back(std::move(b));
}

std::vector<glm::vec3> street_path(std::uint32_t bx, std::uint32_t bz) {
  const float w = kTilePitch * static_cast<float>(bx), d = kTilePitch * static_cast<float>(bz);
  const float e = 0.25f * kStreetWidth;  // the middle of the half street along the district's edge
  std::vector<glm::vec3> p = {{e, kEyeHeight, e}, {w - e, kEyeHeight, e}, {w - e, kEyeHeight, d - e},
                              {e, kEyeHeight, d - e}, {e, kEyeHeight, e}};
  // Then up and down the inner streets along Z (a serpentine), and back along the edge.
  for (std::uint32_t i = 1; i < bx; ++i) {
    const float x = kTilePitch * static_cast<float>(i);
    const bool up = (i % 2) == 1;
    p.emplace_back(x, kEyeHeight, up ? e : d - e);
    p.emplace_back(x, kEyeHeight, up ? d - e : e);
  }
  return p;
}

}  // namespace

void append_box(baker::MeshInstance& mesh, const glm::vec3& lo, const glm::vec3& hi) {
  append_box_faces(mesh, lo, hi, kAllFaces);
}

City make_city(const CityOptions& o) {
  City city;
  const std::uint32_t min_storeys = std::max(1u, std::min(o.min_storeys, o.max_storeys));
  const std::uint32_t max_storeys = std::max(min_storeys, o.max_storeys);
  static constexpr std::array<glm::vec3, 4> kPlasters = {
      {{0.78f, 0.74f, 0.66f}, {0.72f, 0.60f, 0.48f}, {0.66f, 0.68f, 0.70f}, {0.80f, 0.70f, 0.58f}}};
  const glm::vec3 asphalt(0.18f, 0.18f, 0.19f);
  for (std::uint32_t j = 0; j < o.blocks_z; ++j) {
    for (std::uint32_t i = 0; i < o.blocks_x; ++i) {
      const float tx = kTilePitch * static_cast<float>(i), tz = kTilePitch * static_cast<float>(j);
      city.scene.meshes.push_back(ground_tile(tx, tz, kTilePitch, asphalt));
      const float bx0 = tx + 0.5f * kStreetWidth, bz0 = tz + 0.5f * kStreetWidth;
      for (std::uint32_t lz = 0; lz < 2; ++lz) {
        for (std::uint32_t lx = 0; lx < 2; ++lx) {
          Rng rng = lot_rng(o.seed, i, j, lz * 2 + lx);
          const float x0 = bx0 + kLotSize * static_cast<float>(lx), z0 = bz0 + kLotSize * static_cast<float>(lz);
          // The street sides are -X/-Z for lot 0 and +X/+Z for lot 1; the inner sides face the
          // block's courtyard, with a drawn margin.
          const float inner_x = rng.range(1.0f, 2.5f), inner_z = rng.range(1.0f, 2.5f);
          glm::vec3 lo, hi;
          lo.x = lx == 0 ? x0 + kSideMargin : x0 + inner_x;
          hi.x = lx == 0 ? x0 + kLotSize - inner_x : x0 + kLotSize - kSideMargin;
          lo.z = lz == 0 ? z0 + kStreetSideMargin : z0 + inner_z;
          hi.z = lz == 0 ? z0 + kLotSize - inner_z : z0 + kLotSize - kStreetSideMargin;
          lo.y = hi.y = 0.0f;
          const std::uint32_t storeys = rng.between(min_storeys, max_storeys);
          const bool arcade = rng.unit() < 0.5f;
          const Palette pal{kPlasters[rng.next() % kPlasters.size()], glm::vec3(0.55f, 0.54f, 0.52f),
                            glm::vec3(0.30f, 0.26f, 0.24f), glm::vec3(0.62f, 0.58f, 0.52f)};
          add_building(city, lo, hi, storeys, arcade ? (lz == 0 ? -1 : 1) : 0, o.windows, pal);
        }
      }
    }
  }
  for (std::size_t k = 0; k < city.scene.meshes.size(); ++k) {
    auto& m = city.scene.meshes[k];
    m.gltf_node = m.gltf_mesh = static_cast<std::uint32_t>(k);
    m.gltf_primitive = 0;
  }
  float top = 0.0f;
  for (const auto& b : city.layout.buildings) top = std::max(top, b.hi.y);
  city.layout.lo = {0.0f, -0.5f, 0.0f};
  city.layout.hi = {kTilePitch * static_cast<float>(o.blocks_x), top, kTilePitch * static_cast<float>(o.blocks_z)};
  city.layout.street_path = street_path(o.blocks_x, o.blocks_z);
  return city;
}

baker::Scene city(const CityOptions& options) { return make_city(options).scene; }

CityLayout city_layout(const CityOptions& options) { return make_city(options).layout; }

}  // namespace overcast::scenes
