// Monte Carlo path tracing over Embree 3.
#include <overcast/baker/tracer.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <thread>
#include <atomic>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include "random.hpp"

namespace overcast::baker {


namespace {
constexpr double kPiD = 3.14159265358979323846;
constexpr double kGoldenRatio = 1.6180339887498948482;

/// Uniformly distributed random rotation (Shoemake's method), as a 3x3 matrix of rows.
void random_rotation(detail::Pcg32& rng, glm::vec3 rows[3]) {
  const double u1 = static_cast<double>(rng.uniform());
  const double u2 = static_cast<double>(rng.uniform());
  const double u3 = static_cast<double>(rng.uniform());
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double qx = a * std::sin(2.0 * kPiD * u2), qy = a * std::cos(2.0 * kPiD * u2);
  const double qz = b * std::sin(2.0 * kPiD * u3), qw = b * std::cos(2.0 * kPiD * u3);
  rows[0] = glm::vec3(static_cast<float>(1 - 2 * (qy * qy + qz * qz)), static_cast<float>(2 * (qx * qy - qz * qw)),
                      static_cast<float>(2 * (qx * qz + qy * qw)));
  rows[1] = glm::vec3(static_cast<float>(2 * (qx * qy + qz * qw)), static_cast<float>(1 - 2 * (qx * qx + qz * qz)),
                      static_cast<float>(2 * (qy * qz - qx * qw)));
  rows[2] = glm::vec3(static_cast<float>(2 * (qx * qz - qy * qw)), static_cast<float>(2 * (qy * qz + qx * qw)),
                      static_cast<float>(1 - 2 * (qx * qx + qy * qy)));
}

glm::vec3 fibonacci(std::uint32_t i, std::uint32_t n, double z_min) {
  // z uniform in (z_min, 1]: uniform in solid angle over the cap.
  const double z = 1.0 - (1.0 - z_min) * (2.0 * i + 1.0) / (2.0 * n);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double f = static_cast<double>(i) * kGoldenRatio;
  const double phi = 2.0 * kPiD * (f - std::floor(f));
  return glm::vec3(static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)), static_cast<float>(z));
}

enum : std::uint64_t { kSubDirections = 0x1111, kSubPaths = 0x2222, kSubEmitters = 0x3333 };

// The bounce cache (spec/lighting.md 12.5).
constexpr std::uint32_t kBounceCachePhase = 0x42434331u;  // "BCC1": its own random streams
constexpr std::uint64_t kNoCell = ~std::uint64_t{0};
constexpr float kCellLimit = 524287.0f;  // cell coordinates fit 20 bits

bool cacheable(const MeshInstance& m) {
  return m.alpha_mode == AlphaMode::kOpaque && m.triangle_count() > 0 && !m.positions.empty();
}

/// Cell of a point on a surface of unit normal n: 20 bits per cell coordinate, then the normal's
/// dominant axis and its sign (0..5). kNoCell beyond the coordinates' range (or NaN).
std::uint64_t cell_key(const glm::vec3& p, const glm::vec3& n, float cell) {
  const glm::vec3 c(std::floor(p.x / cell), std::floor(p.y / cell), std::floor(p.z / cell));
  if (!(std::abs(c.x) <= kCellLimit && std::abs(c.y) <= kCellLimit && std::abs(c.z) <= kCellLimit)) return kNoCell;
  const auto bits = [](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + 524288) & 0xFFFFFu; };
  const glm::vec3 a(std::abs(n.x), std::abs(n.y), std::abs(n.z));
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  const std::uint64_t bin = std::uint64_t{2} * static_cast<std::uint64_t>(axis) + (n[axis] < 0.0f ? 1u : 0u);
  return bits(c.x) | (bits(c.y) << 20) | (bits(c.z) << 40) | (bin << 60);
}

/// Calls f(mesh index, triangle index, a, b, c, cross(b - a, c - a), its length) for every
/// triangle of nonzero finite area on the scene's opaque meshes (the bounce cache's surfaces).
template <class F>
void for_each_cacheable_triangle(const Scene& scene, F&& f) {
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const MeshInstance& mesh = scene.meshes[m];
    if (!cacheable(mesh)) continue;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const std::uint32_t ia = mesh.indices[3 * t], ib = mesh.indices[3 * t + 1], ic = mesh.indices[3 * t + 2];
      if (ia >= mesh.positions.size() || ib >= mesh.positions.size() || ic >= mesh.positions.size()) continue;
      const glm::vec3 a = mesh.positions[ia], b = mesh.positions[ib], c = mesh.positions[ic];
      const glm::vec3 cr = glm::cross(b - a, c - a);
      const float len = glm::length(cr);
      if (len > 0.0f && std::isfinite(len)) f(m, t, a, b, c, cr, len);
    }
  }
}

/// Calls point(p, n) for the bounce cache's points on the scene's opaque front faces: per
/// triangle of area A, A x samples_per_cell / cell^2 of them in expectation (the fraction
/// rounded by the triangle's own random number), uniform over it. The same points on every run.
template <class Point>
void cache_points(const Scene& scene, float cell, float samples_per_cell, std::uint64_t seed, Point&& point) {
  const double density = static_cast<double>(samples_per_cell) / (static_cast<double>(cell) * static_cast<double>(cell));
  for_each_cacheable_triangle(scene, [&](std::size_t m, std::size_t t, const glm::vec3& a, const glm::vec3& b,
                                         const glm::vec3& c, const glm::vec3& cr, float len) {
    const double expected = 0.5 * static_cast<double>(len) * density;
    detail::Pcg32 rng(detail::splitmix64(detail::splitmix64(seed ^ kBounceCachePhase) ^ ((static_cast<std::uint64_t>(m) << 32) | t)));
    const double whole = std::floor(expected);
    const auto count = static_cast<std::uint64_t>(whole) + (static_cast<double>(rng.uniform()) < expected - whole ? 1u : 0u);
    const glm::vec3 n = cr / len;
    for (std::uint64_t k = 0; k < count; ++k) {
      const float r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
      point(a * (1.0f - r1) + b * (r1 * (1.0f - r2)) + c * (r1 * r2), n);
    }
  });
}

/// The cell the settings ask for, or the larger one that keeps the expected points within
/// max_points; `points` gets the expected count.
float cache_cell(const Scene& scene, const BounceCacheSettings& s, double& points) {
  double area = 0.0;
  for_each_cacheable_triangle(scene, [&](std::size_t, std::size_t, const glm::vec3&, const glm::vec3&, const glm::vec3&,
                                         const glm::vec3&, float len) { area += 0.5 * static_cast<double>(len); });
  double cell = static_cast<double>(s.cell);
  points = area * static_cast<double>(s.samples_per_cell) / (cell * cell);
  const double cap = static_cast<double>(std::max<std::uint64_t>(1, s.max_points));
  if (points > cap) {
    cell *= std::sqrt(points / cap);
    points = cap;
  }
  return static_cast<float>(cell);
}

struct CachePoint {
  std::uint64_t key = 0;
  glm::vec3 p{0.0f}, n{0.0f};
};
struct CacheEntry {
  glm::vec3 point{0.0f};       // representative, off its surface: what a reader must see
  glm::vec3 irradiance{0.0f};  // without the punctual lights
};

/// What the intersection filter of a mesh with alpha (mask or blend) reads.
struct AlphaGeometry {
  const MeshInstance* mesh = nullptr;
  const AlbedoTexture* texture = nullptr;  // nullptr: alpha_factor alone
  std::uint32_t geometry = 0;
};

/// baseColorFactor.a x the texture's alpha at the hit's uv.
float hit_alpha(const AlphaGeometry& g, std::uint32_t prim, float u, float v) {
  const MeshInstance& m = *g.mesh;
  float a = m.alpha_factor;
  if (g.texture && static_cast<std::size_t>(prim) * 3 + 2 < m.indices.size()) {
    const std::uint32_t* tri = &m.indices[static_cast<std::size_t>(prim) * 3];
    const glm::vec2 uv = m.uvs[tri[0]] * (1.0f - u - v) + m.uvs[tri[1]] * u + m.uvs[tri[2]] * v;
    a *= g.texture->sample_alpha(uv);
  }
  return a;
}

/// A uniform number in [0, 1) from the ray and the triangle it met: the same ray (a function of
/// the bake seed) always makes the same choice, different rays choose independently.
float coverage_sample(const float org[3], const float dir[3], std::uint32_t geometry, std::uint32_t prim) {
  std::uint64_t h = detail::splitmix64((static_cast<std::uint64_t>(geometry) << 32) | prim);
  for (int k = 0; k < 3; ++k) {
    std::uint32_t a = 0, b = 0;
    std::memcpy(&a, &org[k], 4);
    std::memcpy(&b, &dir[k], 4);
    h = detail::splitmix64(h ^ ((static_cast<std::uint64_t>(a) << 32) | b));
  }
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

/// Embree intersection filter: alpha mask (a hit below alphaCutoff is a hole) and alpha blend
/// (a hit counts with probability alpha).
void alpha_filter(const RTCFilterFunctionNArguments* args) {
  const auto* g = static_cast<const AlphaGeometry*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    const float a = hit_alpha(*g, prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i));
    bool keep = true;
    if (g->mesh->alpha_mode == AlphaMode::kMask) {
      keep = a >= g->mesh->alpha_cutoff;
    } else {
      const float org[3] = {RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                            RTCRayN_org_z(args->ray, args->N, i)};
      const float dir[3] = {RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                            RTCRayN_dir_z(args->ray, args->N, i)};
      keep = coverage_sample(org, dir, g->geometry, prim) < a;
    }
    if (!keep) args->valid[i] = 0;
  }
}
}  // namespace

std::uint64_t stream_id(std::uint64_t seed, std::uint32_t phase, std::uint64_t index) {
  return detail::splitmix64(detail::splitmix64(detail::splitmix64(seed) ^ phase) ^ index);
}

std::uint32_t direction_order_key(const glm::vec3& d) {
  const float s = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
  if (!(s > 0.0f)) return 0;
  const auto cell = [s](float c) { return static_cast<std::uint32_t>(std::min(1023.0f, std::abs(c) / s * 1024.0f)); };
  const std::uint32_t x = cell(d.x), y = cell(d.y);
  std::uint32_t morton = 0;
  for (int b = 0; b < 10; ++b) morton |= (((x >> b) & 1u) << (2 * b)) | (((y >> b) & 1u) << (2 * b + 1));
  const std::uint32_t octant = (d.x < 0.0f ? 1u : 0u) | (d.y < 0.0f ? 2u : 0u) | (d.z < 0.0f ? 4u : 0u);
  return (octant << 20) | morton;
}

void stratified_sphere(std::uint32_t n, std::uint64_t stream, std::span<glm::vec3> out) {
  detail::Pcg32 rng(stream ^ kSubDirections);
  glm::vec3 rows[3];
  random_rotation(rng, rows);
  // The unrotated set depends only on n: computed once per thread (trig dominated the cost).
  thread_local std::vector<glm::vec3> base;
  if (base.size() != n) {
    base.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) base[i] = fibonacci(i, n, -1.0);
  }
  for (std::uint32_t i = 0; i < n && i < out.size(); ++i) {
    const glm::vec3 d = base[i];
    out[i] = glm::normalize(glm::vec3(glm::dot(rows[0], d), glm::dot(rows[1], d), glm::dot(rows[2], d)));
  }
}

struct Tracer::Impl {
  const Scene* scene = nullptr;
  Sky sky;  // a copy: environment texels are shared, not copied
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  std::vector<std::vector<glm::vec3>> face_normals;  // unit, per mesh per triangle (CCW front)
  std::vector<AlphaGeometry> alpha;                  // per mesh (read by alpha_filter)
  float offset = 1e-4f;
  bool use_sky = true;
  bool use_lights = true;                 // punctual lights and emissive surfaces
  std::vector<PunctualLight> lights;      // empty unless use_lights
  // Emissive triangles for next-event estimation (lighting.md 12.2), empty unless use_lights:
  // each (mesh, triangle) with its share of the emitted power (area x the largest channel of
  // emissive_factor), as a cumulative distribution, and per mesh per triangle the area density
  // of that choice, share / area (0 for what is not in the table).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> emitters;
  std::vector<double> emitter_cdf;
  std::vector<std::vector<float>> emitter_density;
  // Light samples of an environment sky (lighting.md 12.2), empty unless use_sky and the sky is
  // an environment map: cells of the map chosen in proportion to largest channel x solid angle
  // (a row by sky_row_cdf, a cell in it by sky_col_cdf), and per cell its probability over its
  // solid angle, the density of a direction it holds.
  int sky_w = 0, sky_h = 0;
  std::vector<double> sky_row_cdf;
  std::vector<float> sky_col_cdf, sky_density;
  RayRecorder* recorder = nullptr;        // benchmarks only (set_ray_recorder)
  // The bounce cache (lighting.md 12.5): entries sorted by cell key; read only when cache_on.
  BounceCacheSettings cache_settings;
  float cache_cell_size = 0.0f;
  bool cache_on = false;
  std::vector<CachePoint> cache_points_;          // sorted by key (stable); freed by finish
  std::vector<std::uint32_t> cache_first;         // entry i's points: [first[i], first[i + 1])
  std::vector<std::uint64_t> cache_keys;
  // Entries are gathered when a ray first reads them (compute_entry): each is a function of its
  // key alone, so which rays came first changes nothing. State 0 untouched, 1 being gathered,
  // 2 ready.
  mutable std::vector<CacheEntry> cache_entries;
  mutable std::unique_ptr<std::atomic<std::uint8_t>[]> cache_state;

  /// True when nothing blocks the segment from o towards the light (unit dir) over `distance`.
  bool unoccluded(const glm::vec3& o, const glm::vec3& dir, float distance) const {
    const float tmax = std::isfinite(distance) ? distance * (1.0f - 1e-5f) - offset : std::numeric_limits<float>::infinity();
    if (!(tmax > 0.0f)) return true;
    return !occluded(o, dir, tmax);
  }

  /// Whether anything (the alpha filter applied) lies along o + t d for t in [0, tmax]: an
  /// any-hit query, which can stop at the first hit. It answers exactly `intersect(...).hit`: the
  /// same robust triangle tests over the same range, and the filter's choice for a ray and a
  /// triangle does not depend on the order Embree meets them in.
  bool occluded(const glm::vec3& o, const glm::vec3& d, float tmax) const {
    RTCIntersectContext ctx{};
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = one_ray(o, d, tmax);
    rtcOccluded1(rtc, &ctx, &rh.ray);
    return rh.ray.tfar < 0.0f;  // Embree sets tfar to -inf when it found a hit
  }

  /// Sum over the punctual lights of E max(0, n . w), shadowed, at o (already off the surface).
  glm::vec3 direct_irradiance(const glm::vec3& o, const glm::vec3& n, std::uint64_t& rays) const {
    glm::vec3 e(0.0f);
    for (const PunctualLight& l : lights) {
      const LightSample ls = sample_light(l, o);
      const float c = glm::dot(n, ls.to_light);
      if (!(c > 0.0f) || !(ls.irradiance.x > 0.0f || ls.irradiance.y > 0.0f || ls.irradiance.z > 0.0f)) continue;
      ++rays;
      if (unoccluded(o, ls.to_light, ls.distance)) e += ls.irradiance * c;
    }
    return e;
  }

  /// A point on the emitters, chosen in proportion to emitted power, seen from o.
  struct EmitterSample {
    glm::vec3 dir{0.0f};       ///< unit, from o to the point
    float distance = 0.0f;
    float pdf = 0.0f;          ///< solid-angle density at o (0: the point faces away or is degenerate)
    glm::vec3 radiance{0.0f};  ///< its front-face emission
  };
  EmitterSample sample_emitter(const glm::vec3& o, detail::Pcg32& rng) const {
    EmitterSample es;
    const double u0 = static_cast<double>(rng.uniform());
    const float u1 = rng.uniform(), u2 = rng.uniform();
    if (emitters.empty()) return es;
    const auto it = std::upper_bound(emitter_cdf.begin(), emitter_cdf.end(), u0);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - emitter_cdf.begin()), emitters.size() - 1);
    const auto [mesh, tri] = emitters[k];
    const MeshInstance& m = scene->meshes[mesh];
    const std::size_t i0 = std::size_t{3} * tri;
    const glm::vec3 &a = m.positions[m.indices[i0]], &b = m.positions[m.indices[i0 + 1]], &c = m.positions[m.indices[i0 + 2]];
    // Uniform on the triangle: barycentrics (1 - u - v, u, v) as Embree reports a hit's.
    const float r = std::sqrt(u1);
    const float bu = u2 * r, bv = 1.0f - r;
    const glm::vec3 x = a * (1.0f - bu - bv) + b * bu + c * bv;
    const glm::vec3 to = x - o;
    const float d2 = glm::dot(to, to);
    if (!(d2 > 0.0f)) return es;
    es.distance = std::sqrt(d2);
    es.dir = to / es.distance;
    const float cos_l = -glm::dot(face_normals[mesh][tri], es.dir);
    if (!(cos_l > 1e-6f)) return es;  // its back face: emits nothing this way
    es.pdf = emitter_density[mesh][tri] * d2 / cos_l;
    es.radiance = surface_emission(*scene, mesh, tri, bu, bv);
    return es;
  }
  /// The solid-angle density with which sample_emitter, from the ray's origin, picks the point
  /// the ray along d met (0 for a surface not in the table or met from behind).
  float emitter_pdf(const RayHit& h, const glm::vec3& d) const {
    if (!h.hit || h.back_face || emitter_density.empty()) return 0.0f;
    const std::vector<float>& dens = emitter_density[h.mesh];
    if (dens.empty()) return 0.0f;
    const float cos_l = -glm::dot(face_normals[h.mesh][h.triangle], d);
    return cos_l > 1e-6f ? dens[h.triangle] * h.t * h.t / cos_l : 0.0f;
  }
  /// Fills the sky's light-sample tables from Sky::sampling_cells (nothing for analytic or black skies).
  void build_sky_sampling() {
    Sky::Cells c = sky.sampling_cells();
    if (c.width < 1 || c.height < 1) return;
    const auto W = static_cast<std::size_t>(c.width), H = static_cast<std::size_t>(c.height);
    // A cell's probability is its mean radiance x its solid angle over the total; its density,
    // that over its solid angle: its mean radiance over the total.
    std::vector<double> rows(H, 0.0), omega(H);
    double total = 0.0;
    for (std::size_t y = 0; y < H; ++y) {
      const double t0 = kPiD * static_cast<double>(y) / static_cast<double>(H), t1 = kPiD * static_cast<double>(y + 1) / static_cast<double>(H);
      omega[y] = (std::cos(t0) - std::cos(t1)) * 2.0 * kPiD / static_cast<double>(W);
      for (std::size_t x = 0; x < W; ++x) rows[y] += static_cast<double>(c.weights[y * W + x]) * omega[y];
      total += rows[y];
    }
    if (!(total > 0.0)) return;
    sky_w = c.width;
    sky_h = c.height;
    sky_row_cdf.resize(H);
    sky_col_cdf.resize(W * H);
    sky_density.resize(W * H);
    double run = 0.0;
    for (std::size_t y = 0; y < H; ++y) {
      run += rows[y];
      sky_row_cdf[y] = run / total;
      double in_row = 0.0;
      for (std::size_t x = 0; x < W; ++x) {
        const double mean = static_cast<double>(c.weights[y * W + x]);
        in_row += mean * omega[y];
        sky_col_cdf[y * W + x] = rows[y] > 0.0 ? static_cast<float>(in_row / rows[y]) : static_cast<float>(x + 1) / static_cast<float>(W);
        sky_density[y * W + x] = static_cast<float>(mean / total);
      }
      sky_col_cdf[y * W + W - 1] = 1.0f;
    }
    sky_row_cdf.back() = 1.0;
  }
  /// The solid-angle density with which sky_sample picks direction d (0 without sky samples).
  float sky_pdf(const glm::vec3& d) const {
    if (sky_w == 0) return 0.0f;
    const glm::vec2 uv = Sky::lat_long_uv(d);
    const int x = std::clamp(static_cast<int>(uv.x * static_cast<float>(sky_w)), 0, sky_w - 1);
    const int y = std::clamp(static_cast<int>(uv.y * static_cast<float>(sky_h)), 0, sky_h - 1);
    return sky_density[static_cast<std::size_t>(y) * static_cast<std::size_t>(sky_w) + static_cast<std::size_t>(x)];
  }
  /// A direction towards the sky, its cell chosen by sky_row_cdf / sky_col_cdf and the direction
  /// uniform in the cell's solid angle; `pdf` its density (0: none drawn).
  glm::vec3 sky_sample(detail::Pcg32& rng, float& pdf) const {
    const double u0 = static_cast<double>(rng.uniform());
    const float u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    pdf = 0.0f;
    if (sky_w == 0) return glm::vec3(0.0f);
    const auto W = static_cast<std::size_t>(sky_w);
    const std::size_t y = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(sky_row_cdf.begin(), sky_row_cdf.end(), u0) - sky_row_cdf.begin()), sky_row_cdf.size() - 1);
    const auto row = sky_col_cdf.begin() + static_cast<std::ptrdiff_t>(y * W);
    const std::size_t x = std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(row, row + static_cast<std::ptrdiff_t>(W), u1) - row), W - 1);
    pdf = sky_density[y * W + x];
    const double t0 = kPiD * static_cast<double>(y) / static_cast<double>(sky_h), t1 = kPiD * static_cast<double>(y + 1) / static_cast<double>(sky_h);
    const double cos_t = std::cos(t0) + (std::cos(t1) - std::cos(t0)) * static_cast<double>(u2);
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * kPiD * ((static_cast<double>(x) + static_cast<double>(u3)) / static_cast<double>(W) - 0.5);
    return glm::vec3(static_cast<float>(sin_t * std::sin(phi)), static_cast<float>(cos_t), static_cast<float>(-sin_t * std::cos(phi)));
  }
  /// One sky sample from o, as emitter_estimate: L p_own / (p_own + p_sky) along `dir`, zero when
  /// blocked or outside the estimator's directions.
  template <class Pdf>
  glm::vec3 sky_estimate(const glm::vec3& o, detail::Pcg32& rng, Pdf&& pdf_of, glm::vec3& dir, std::uint64_t& rays) const {
    float pdf = 0.0f;
    dir = sky_sample(rng, pdf);
    if (!(pdf > 0.0f)) return glm::vec3(0.0f);
    const float own = pdf_of(dir);
    if (!(own > 0.0f)) return glm::vec3(0.0f);
    ++rays;
    if (occluded(o, dir, std::numeric_limits<float>::infinity())) return glm::vec3(0.0f);
    return sky.radiance(dir) * (own / (own + pdf));
  }
  /// The sky's radiance along an escaped ray whose direction was drawn with density `pdf`,
  /// weighted against the sky's light samples (weight 1 without them, or for pdf <= 0).
  glm::vec3 weighted_sky(const glm::vec3& d, float pdf) const {
    const glm::vec3 l = sky.radiance(d);
    if (sky_w == 0 || !(pdf > 0.0f)) return l;
    return l * (pdf / (pdf + sky_pdf(d)));
  }

  /// The emitted radiance along a ray that met h, weighted against next-event estimation by
  /// the balance heuristic: `pdf` is the density the ray's own direction was drawn with (<= 0:
  /// no emitter samples compete, weight 1).
  glm::vec3 weighted_emission(const RayHit& h, const glm::vec3& d, float pdf) const {
    const glm::vec3 e = emission(h);
    if (!(pdf > 0.0f) || emitters.empty() || !(e.x > 0.0f || e.y > 0.0f || e.z > 0.0f)) return e;
    return e * (pdf / (pdf + emitter_pdf(h, d)));
  }
  /// One emitter sample from o for an estimator whose own directions have density pdf_of(dir),
  /// weighted by the balance heuristic: L w_light / p_light = L p_own / (p_own + p_light) / p_own,
  /// so the caller adds the returned L p_own / (p_own + p_light) along `dir` with the same weight
  /// (1 / (N p_own)) as one of its own samples. Zero when it is blocked, faces away or lies where
  /// the estimator has no directions (p_own = 0).
  template <class Pdf>
  glm::vec3 emitter_estimate(const glm::vec3& o, detail::Pcg32& rng, Pdf&& pdf_of, glm::vec3& dir,
                             std::uint64_t& rays) const {
    const EmitterSample es = sample_emitter(o, rng);
    dir = es.dir;
    if (!(es.pdf > 0.0f)) return glm::vec3(0.0f);
    const float own = pdf_of(es.dir);
    if (!(own > 0.0f)) return glm::vec3(0.0f);
    ++rays;
    if (!unoccluded(o, es.dir, es.distance)) return glm::vec3(0.0f);
    return es.radiance * (own / (own + es.pdf));
  }

  /// Fills the emitter table from the scene's emissive opaque meshes (alpha-tested ones are
  /// left to the rays: a sample could land in a hole).
  void build_emitters() {
    double total = 0.0;
    std::vector<double> power;
    emitter_density.assign(scene->meshes.size(), {});
    for (std::size_t i = 0; i < scene->meshes.size(); ++i) {
      const MeshInstance& m = scene->meshes[i];
      const float strength = std::max({m.emissive_factor.x, m.emissive_factor.y, m.emissive_factor.z});
      if (!(strength > 0.0f) || m.alpha_mode != AlphaMode::kOpaque || face_normals[i].empty()) continue;
      emitter_density[i].assign(m.triangle_count(), 0.0f);
      for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]],
                        &c = m.positions[m.indices[3 * t + 2]];
        const double area = 0.5 * static_cast<double>(glm::length(glm::cross(b - a, c - a)));
        if (!(area > 1e-12)) continue;
        emitters.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(t));
        power.push_back(area * static_cast<double>(strength));
        total += power.back();
      }
    }
    if (!(total > 0.0)) {
      emitters.clear();
      emitter_density.clear();
      return;
    }
    double run = 0.0;
    emitter_cdf.resize(emitters.size());
    for (std::size_t k = 0; k < emitters.size(); ++k) {
      run += power[k];
      emitter_cdf[k] = run / total;
      // P(triangle) / area = area x strength / total / area: the mesh's strength over the total.
      const auto [mesh, tri] = emitters[k];
      const glm::vec3& e = scene->meshes[mesh].emissive_factor;
      emitter_density[mesh][tri] = static_cast<float>(static_cast<double>(std::max({e.x, e.y, e.z})) / total);
    }
    emitter_cdf.back() = 1.0;
  }

  /// Front-face emission of the surface a ray met (0 when lights are off).
  glm::vec3 emission(const RayHit& h) const {
    if (!use_lights || h.back_face) return glm::vec3(0.0f);
    return surface_emission(*scene, h.mesh, h.triangle, h.u, h.v);
  }

  ~Impl() {
    if (rtc) rtcReleaseScene(rtc);
    if (device) rtcReleaseDevice(device);
  }

  RayHit intersect(const glm::vec3& o, const glm::vec3& d, float tmax) const {
    RTCIntersectContext ctx{};
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = one_ray(o, d, tmax);
    rtcIntersect1(rtc, &ctx, &rh);
    return to_hit(rh, d);
  }

  /// One ray for intersect() or occluded(), recorded first when a recorder is set.
  RTCRayHit one_ray(const glm::vec3& o, const glm::vec3& d, float tmax) const {
    if (recorder) [[unlikely]] {
      const TracedRay r{o, d, 0.0f, tmax};
      recorder->record({&r, 1});
    }
    RTCRayHit rh;  // NOLINT(cppcoreguidelines-pro-type-member-init): set_ray fills what Embree reads; Embree writes the rest
    set_ray(rh, o, d, tmax);
    return rh;
  }

  static void set_ray(RTCRayHit& rh, const glm::vec3& o, const glm::vec3& d, float tmax) {
    rh.ray.org_x = o.x;
    rh.ray.org_y = o.y;
    rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x;
    rh.ray.dir_y = d.y;
    rh.ray.dir_z = d.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }

  RayHit to_hit(const RTCRayHit& rh, const glm::vec3& d) const {
    RayHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.t = rh.ray.tfar;
    h.mesh = rh.hit.geomID;
    h.triangle = rh.hit.primID;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    h.back_face = glm::dot(face_normals[h.mesh][h.triangle], d) > 0.0f;
    return h;
  }

  /// Closest hits of rays from one point o (a probe's or a surface point's primary rays, an
  /// occlusion cube's rays): hits[i] along dirs[i], bounded by tmax.
  ///
  /// One rtcIntersect1M stream with an incoherent context: Embree casts it as packets of
  /// consecutive rays, which beats one rtcIntersect1 call per ray (bench_baker
  /// BM_BakeTraceVsReplay) and gave the same hits, bit for bit, on every bake we compared.
  /// A coherent context over rays sorted by direction (direction_order_key) was slower here
  /// and changed some hits in the last bits, so the output bytes: not used.
  void intersect_from(const glm::vec3& o, std::span<const glm::vec3> dirs, float tmax, std::span<RayHit> hits) const {
    if (recorder) [[unlikely]] {
      std::vector<TracedRay> rays;
      rays.reserve(dirs.size());
      for (const glm::vec3& d : dirs) rays.push_back(TracedRay{o, d, 0.0f, tmax});
      recorder->record(rays);
    }
    thread_local std::vector<RTCRayHit> stream;  // reused: no allocation per batch
    const std::size_t n = dirs.size();
    if (n == 0) return;
    stream.resize(n);
    for (std::size_t i = 0; i < n; ++i) set_ray(stream[i], o, dirs[i], tmax);
    RTCIntersectContext ctx{};
    rtcInitIntersectContext(&ctx);
    rtcIntersect1M(rtc, &ctx, stream.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
    for (std::size_t i = 0; i < n; ++i) hits[i] = to_hit(stream[i], dirs[i]);
  }

  glm::vec3 albedo(const RayHit& h) const {
    const MeshInstance& m = scene->meshes[h.mesh];
    glm::vec3 a = m.albedo_factor;
    if (m.albedo_texture >= 0 && static_cast<std::size_t>(m.albedo_texture) < scene->textures.size() &&
        m.uvs.size() == m.positions.size()) {
      const std::uint32_t* tri = &m.indices[static_cast<std::size_t>(h.triangle) * 3];
      const glm::vec2 uv = m.uvs[tri[0]] * (1.0f - h.u - h.v) + m.uvs[tri[1]] * h.u + m.uvs[tri[2]] * h.v;
      a *= scene->textures[static_cast<std::size_t>(m.albedo_texture)].sample(uv);
    }
    return a;
  }

  /// Continues a path whose first segment from `o` along `d` has hit `first`; `first_pdf` is
  /// the density that segment's direction was drawn with, against which emitter samples of the
  /// caller are weighted (multiple importance sampling; ignored when the scene has no emitters).
  /// At every bounce the emitters get one sample of their own (next-event estimation), weighted
  /// against the cosine-drawn continuation by the balance heuristic.
  glm::vec3 follow(glm::vec3 o, glm::vec3 d, RayHit h, std::uint32_t bounces, detail::Pcg32& rng,
                   std::uint64_t& rays, float first_pdf, bool read_cache = false) const {
    glm::vec3 radiance(0.0f), throughput(1.0f);
    float pdf = first_pdf;
    for (std::uint32_t b = 0;; ++b) {
      if (!h.hit) {
        if (use_sky) radiance += throughput * weighted_sky(d, pdf);
        break;
      }
      if (use_lights) radiance += throughput * weighted_emission(h, d, pdf);
      if (b >= bounces) break;
      glm::vec3 n = face_normals[h.mesh][h.triangle];
      if (glm::dot(n, d) > 0.0f) n = -n;
      const glm::vec3 a = albedo(h);
      throughput *= a;
      if (!(throughput.x > 0.0f || throughput.y > 0.0f || throughput.z > 0.0f)) break;
      const glm::vec3 at = o + d * h.t;
      o = at + n * offset;
      // The first hit of a primary ray on an opaque front face reads the bounce cache when its
      // cell has an entry whose point it sees (lighting.md 12.5): albedo / pi x (E + punctual).
      if (b == 0 && read_cache && cache_on && !h.back_face && alpha[h.mesh].mesh == nullptr) {
        const std::uint64_t key = cell_key(at + n * (offset * 10.0f), n, cache_cell_size);
        const auto it = std::lower_bound(cache_keys.begin(), cache_keys.end(), key);
        if (key != kNoCell && it != cache_keys.end() && *it == key) {
          const CacheEntry& e = entry(static_cast<std::size_t>(it - cache_keys.begin()), rays);
          const glm::vec3 to = e.point - o;
          const float dist = glm::length(to);
          ++rays;
          if (!(dist > 0.0f) || unoccluded(o, to / dist, dist)) {
            glm::vec3 irr = e.irradiance;
            if (!lights.empty()) irr += direct_irradiance(o, n, rays);
            radiance += throughput * irr * static_cast<float>(1.0 / kPiD);
            break;
          }
        }
      }
      // Next-event estimation: the punctual lights reflected here (Lambertian: albedo / pi x E).
      if (!lights.empty()) radiance += throughput * direct_irradiance(o, n, rays) * (1.0f / static_cast<float>(kPiD));
      constexpr float kInvPi = static_cast<float>(1.0 / kPiD);
      if (!emitters.empty()) {
        // (albedo / pi) L cos / (p_light + p_cos): the albedo is in the throughput already.
        glm::vec3 dir;
        const glm::vec3 l = emitter_estimate(o, rng, [&](const glm::vec3& w) { return std::max(0.0f, glm::dot(n, w)) * kInvPi; }, dir, rays);
        radiance += throughput * l;
      }
      if (sky_w != 0) {
        glm::vec3 dir;
        radiance += throughput * sky_estimate(o, rng, [&](const glm::vec3& w) { return std::max(0.0f, glm::dot(n, w)) * kInvPi; }, dir, rays);
      }
      // Beyond the first kCertainBounces the path goes on with probability q, the albedo's
      // largest channel (at most kRouletteSurvivalMax), and its throughput is divided by q
      // (Russian roulette, spec/lighting.md 12.2): unbiased, and a grey path of albedo a costs
      // a / (1 - a) more segments on average instead of every one up to `bounces`.
      if (b >= kCertainBounces) {
        const float q = std::min(kRouletteSurvivalMax, std::max({a.x, a.y, a.z}));
        if (!(rng.uniform() < q)) break;
        throughput /= q;
      }
      // Cosine-weighted bounce: the Lambertian BRDF's cos / pdf cancels to the albedo.
      const float r1 = rng.uniform(), r2 = rng.uniform();
      const float r = std::sqrt(r1);
      const float phi = 2.0f * static_cast<float>(kPiD) * r2;
      glm::vec3 t, bt;
      detail::basis(n, t, bt);
      d = glm::normalize(t * (r * std::cos(phi)) + bt * (r * std::sin(phi)) + n * std::sqrt(std::max(0.0f, 1.0f - r1)));
      pdf = std::max(0.0f, glm::dot(n, d)) * kInvPi;
      h = intersect(o, d, std::numeric_limits<float>::infinity());
      ++rays;
    }
    return radiance;
  }
  /// Irradiance at a surface point (Tracer::irradiance); `punctual` false leaves out the
  /// punctual lights' exact part (the bounce cache adds it where it is read).
  glm::vec3 gather(const glm::vec3& p, const glm::vec3& n, std::uint32_t paths, std::uint32_t bounces,
                   std::uint64_t stream, std::uint64_t& count, bool punctual) const {
    glm::vec3 sum(0.0);
    if (paths == 0) return sum;
    detail::Pcg32 dir_rng(stream ^ kSubDirections);
    detail::Pcg32 rng(stream ^ kSubPaths);
    glm::vec3 t, b;
    detail::basis(n, t, b);
    const glm::vec3 origin = p + n * (offset * 10.0f);
    const float shift_u = dir_rng.uniform(), shift_v = dir_rng.uniform();
    for (std::uint32_t i = 0; i < paths; ++i) {
      // Fibonacci lattice point i of `paths` in the unit square, shifted (Cranley-Patterson).
      float u1 = (static_cast<float>(i) + 0.5f) / static_cast<float>(paths) + shift_u;
      const double f = static_cast<double>(i) * kGoldenRatio;
      float u2 = static_cast<float>(f - std::floor(f)) + shift_v;
      u1 -= std::floor(u1);
      u2 -= std::floor(u2);
      const float r = std::sqrt(u1), phi = 2.0f * static_cast<float>(kPiD) * u2;
      const glm::vec3 d = glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) +
                                         n * std::sqrt(std::max(0.0f, 1.0f - u1)));
      const RayHit h = intersect(origin, d, std::numeric_limits<float>::infinity());
      ++count;
      const auto cosine_pdf = [&](const glm::vec3& w) { return std::max(0.0f, glm::dot(n, w)) * static_cast<float>(1.0 / kPiD); };
      sum += follow(origin, d, h, bounces, rng, count, cosine_pdf(d));
      glm::vec3 ldir;
      if (!emitters.empty()) sum += emitter_estimate(origin, rng, cosine_pdf, ldir, count);
      if (sky_w != 0) sum += sky_estimate(origin, rng, cosine_pdf, ldir, count);
    }
    sum *= static_cast<float>(kPiD) / static_cast<float>(paths);
    if (punctual && !lights.empty()) sum += direct_irradiance(origin, n, count);
    return sum;
  }
  /// Cache entry i, gathered first if no ray has read it yet (its rays are added to `rays`);
  /// a reader that finds another thread gathering it waits for it.
  const CacheEntry& entry(std::size_t i, std::uint64_t& rays) const {
    std::atomic<std::uint8_t>& state = cache_state[i];
    for (;;) {
      std::uint8_t seen = state.load(std::memory_order_acquire);
      if (seen == 2) return cache_entries[i];
      if (seen == 0 && state.compare_exchange_strong(seen, 1, std::memory_order_acq_rel)) {
        try {
          rays += compute_entry(i);
        } catch (...) {
          state.store(0, std::memory_order_release);  // a waiter takes it over: nobody waits forever
          throw;
        }
        state.store(2, std::memory_order_release);
        return cache_entries[i];
      }
      std::this_thread::yield();
    }
  }

  /// Gathers entry i (lighting.md 12.5): the point nearest its points' centroid represents it;
  /// the points it sees share `paths` paths. Returns the rays cast.
  std::uint64_t compute_entry(std::size_t i) const {
    const std::size_t first = cache_first[i], end = cache_first[i + 1];
    glm::dvec3 centroid(0.0);
    for (std::size_t k = first; k < end; ++k) centroid += glm::dvec3(cache_points_[k].p);
    centroid /= static_cast<double>(end - first);
    std::size_t rep = first;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = first; k < end; ++k) {
      const glm::dvec3 d = glm::dvec3(cache_points_[k].p) - centroid;
      const double d2 = glm::dot(d, d);
      if (d2 < best) {
        best = d2;
        rep = k;
      }
    }
    const float lift = offset * 10.0f;
    const glm::vec3 r = cache_points_[rep].p + cache_points_[rep].n * lift;
    // Only the points the representative sees gather: no entry averages both sides of a wall.
    std::uint64_t rays = 0;
    thread_local std::vector<std::uint32_t> seen;
    seen.clear();
    for (std::size_t k = first; k < end; ++k) {
      if (k != rep) {
        const glm::vec3 q = cache_points_[k].p + cache_points_[k].n * lift;
        const glm::vec3 to = q - r;
        const float dist = glm::length(to);
        ++rays;
        if (dist > 0.0f && !unoccluded(r, to / dist, dist)) continue;
      }
      seen.push_back(static_cast<std::uint32_t>(k));
    }
    const auto count = static_cast<std::uint32_t>(seen.size());
    const std::uint32_t paths = std::max<std::uint32_t>(1, (cache_settings.paths + count - 1) / count);
    const std::uint32_t bounces = cache_settings.bounces > 0 ? cache_settings.bounces - 1 : 0;
    const std::uint64_t stream = stream_id(cache_settings.seed, kBounceCachePhase, cache_keys[i]);
    glm::dvec3 sum(0.0);
    for (std::uint32_t k = 0; k < count; ++k) {
      const CachePoint& pt = cache_points_[seen[k]];
      sum += glm::dvec3(gather(pt.p, pt.n, paths, bounces, stream_id(stream, kBounceCachePhase, k), rays, false));
    }
    cache_entries[i] = CacheEntry{r, glm::vec3(sum / static_cast<double>(count))};
    return rays;
  }
};

Tracer::Tracer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Tracer::Tracer(Tracer&&) noexcept = default;
Tracer& Tracer::operator=(Tracer&&) noexcept = default;
Tracer::~Tracer() = default;

Result<Tracer> Tracer::create(const Scene& scene, const Sky& sky, LightSources sources, bool sample_sky) {
  auto impl = std::make_unique<Impl>();
  impl->scene = &scene;
  impl->sky = sky;
  impl->use_sky = sources != LightSources::kLights;
  impl->use_lights = sources != LightSources::kSky;
  if (impl->use_lights) {
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
      const std::string problem = punctual_light_problem(scene.lights[i]);
      if (!problem.empty()) return Error{ErrorCode::kBadInput, "light '" + scene.lights[i].name + "': " + problem};
      PunctualLight l = scene.lights[i];
      l.direction = glm::normalize(l.direction);
      impl->lights.push_back(l);
    }
  }
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) return Error{ErrorCode::kTracer, "Embree device creation failed"};
  impl->rtc = rtcNewScene(impl->device);
  // Robust mode: sealed geometry must not leak rays through shared edges.
  rtcSetSceneFlags(impl->rtc, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->rtc, RTC_BUILD_QUALITY_HIGH);
  glm::vec3 lo, hi;
  scene.bounds(lo, hi);
  const float extent = scene.meshes.empty() ? 1.0f : glm::length(hi - lo);
  impl->offset = std::max(1e-5f, 1e-5f * extent);
  impl->face_normals.resize(scene.meshes.size());
  impl->alpha.resize(scene.meshes.size());  // never resized again: geometries point into it
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const MeshInstance& m = scene.meshes[i];
    if (m.triangle_count() == 0 || m.positions.empty()) continue;  // nothing to hit; ids stay mesh indices
    RTCGeometry g = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), std::max<std::size_t>(m.positions.size(), 1)));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), m.triangle_count()));
    if (!v || !idx) {
      rtcReleaseGeometry(g);
      return Error{ErrorCode::kTracer, "Embree could not allocate geometry buffers"};
    }
    for (std::size_t k = 0; k < m.positions.size(); ++k) {
      v[3 * k] = m.positions[k].x;
      v[3 * k + 1] = m.positions[k].y;
      v[3 * k + 2] = m.positions[k].z;
    }
    auto& fn = impl->face_normals[i];
    fn.resize(m.triangle_count());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const std::uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
      if (a >= m.positions.size() || b >= m.positions.size() || c >= m.positions.size()) {
        rtcReleaseGeometry(g);
        return Error{ErrorCode::kBadInput, "mesh " + std::to_string(i) + " has an index out of range"};
      }
      idx[3 * t] = a;
      idx[3 * t + 1] = b;
      idx[3 * t + 2] = c;
      const glm::vec3 n = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
      const float len = glm::length(n);
      fn[t] = len > 0.0f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    if (m.alpha_mode != AlphaMode::kOpaque) {
      AlphaGeometry& ag = impl->alpha[i];
      ag.mesh = &m;
      ag.geometry = static_cast<std::uint32_t>(i);
      if (m.albedo_texture >= 0 && static_cast<std::size_t>(m.albedo_texture) < scene.textures.size() &&
          m.uvs.size() == m.positions.size() && !scene.textures[static_cast<std::size_t>(m.albedo_texture)].alpha.empty()) {
        ag.texture = &scene.textures[static_cast<std::size_t>(m.albedo_texture)];
      }
      const bool always = m.alpha_mode == AlphaMode::kMask ? m.alpha_factor >= m.alpha_cutoff && !ag.texture
                                                           : m.alpha_factor >= 1.0f && !ag.texture;
      if (!always) {
        rtcSetGeometryUserData(g, &ag);
        rtcSetGeometryIntersectFilterFunction(g, &alpha_filter);
        rtcSetGeometryOccludedFilterFunction(g, &alpha_filter);  // shadow rays see the same holes
      }
    }
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(impl->rtc, g, static_cast<unsigned>(i));
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl->rtc);
  if (impl->use_lights) impl->build_emitters();
  if (impl->use_sky && sample_sky && sky.kind() == Sky::Kind::kEnvironment) impl->build_sky_sampling();
  const RTCError err = rtcGetDeviceError(impl->device);
  if (err != RTC_ERROR_NONE) {
    return Error{ErrorCode::kTracer, "Embree failed to build the scene (error " + std::to_string(static_cast<int>(err)) + ")"};
  }
  return Tracer(std::move(impl));
}

RayHit Tracer::intersect(const glm::vec3& origin, const glm::vec3& dir, float tmax) const {
  return impl_->intersect(origin, dir, tmax);
}

void Tracer::intersect_from(const glm::vec3& origin, std::span<const glm::vec3> dirs, float tmax,
                            std::span<RayHit> hits) const {
  impl_->intersect_from(origin, dirs.first(std::min(dirs.size(), hits.size())), tmax, hits);
}

float Tracer::surface_offset() const { return impl_->offset; }

glm::vec3 Tracer::face_normal(std::uint32_t mesh, std::uint32_t triangle) const {
  return impl_->face_normals[mesh][triangle];
}

void ProbeNoise::merge(const ProbeNoise& o) {
  count += o.count;
  for (int k = 0; k < 6; ++k) {
    sum[k] += o.sum[k];
    sum_squares[k] += o.sum_squares[k];
  }
}

double ProbeNoise::relative_error(double floor_fraction) const {
  if (count < 2.0) return 0.0;
  double brightest = 0.0;
  for (int k = 0; k < 6; ++k) brightest = std::max(brightest, sum[k] / count);
  if (!(brightest > 0.0)) return 0.0;
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double mean = sum[k] / count;
    const double var = std::max(0.0, sum_squares[k] / count - mean * mean) * count / (count - 1.0);
    worst = std::max(worst, std::sqrt(var / count) / (mean + floor_fraction * brightest));
  }
  return worst;
}

ProbeTrace Tracer::trace_probe(const glm::vec3& p, std::uint32_t rays, std::uint32_t bounces, std::uint64_t stream) const {
  ProbeTrace out;
  if (rays == 0) return out;
  thread_local std::vector<glm::vec3> dirs;  // reused: no allocation per probe
  dirs.resize(rays);
  stratified_sphere(rays, stream, dirs);
  detail::Pcg32 rng(stream ^ kSubPaths);
  const float weight = static_cast<float>(4.0 * kPiD / rays);
  const float sphere_pdf = static_cast<float>(1.0 / (4.0 * kPiD));
  std::uint32_t hits = 0, back = 0;
  float nearest = std::numeric_limits<float>::infinity();
  float nearest_front = std::numeric_limits<float>::infinity();
  // Punctual lights are singular: their direction is projected analytically (lighting.md 12.2),
  // E Y(w), shadowed by one ray each; each noise sample gains their (noiseless) irradiance.
  double direct_axis[6] = {0, 0, 0, 0, 0, 0};
  for (const PunctualLight& l : impl_->lights) {
    const LightSample ls = sample_light(l, p);
    if (!(ls.irradiance.x > 0.0f || ls.irradiance.y > 0.0f || ls.irradiance.z > 0.0f)) continue;
    ++out.rays;
    if (!impl_->unoccluded(p, ls.to_light, ls.distance)) continue;
    codec::sh3_accumulate(out.radiance, ls.to_light, ls.irradiance, 1.0f);
    const double lum = static_cast<double>(codec::luminance(ls.irradiance));
    for (int k = 0; k < 6; ++k) {
      const float c = (k & 1) ? -ls.to_light[k / 2] : ls.to_light[k / 2];
      if (c > 0.0f) direct_axis[k] += lum * static_cast<double>(c);
    }
  }
  thread_local std::vector<RayHit> primary;
  primary.resize(rays);
  impl_->intersect_from(p, dirs, std::numeric_limits<float>::infinity(), primary);
  for (std::uint32_t i = 0; i < rays; ++i) {
    const RayHit& h = primary[i];
    ++out.rays;
    if (h.hit) {
      ++hits;
      if (h.back_face) {
        ++back;
        if (h.t < nearest) {
          nearest = h.t;
          out.nearest_back_face_dir = dirs[i];
          out.nearest_back_face_normal = face_normal(h.mesh, h.triangle);
        }
      } else {
        const glm::vec3 fn = face_normal(h.mesh, h.triangle);
        const float plane = h.t * std::abs(glm::dot(dirs[i], fn));
        if (plane < nearest_front) {
          nearest_front = plane;
          out.nearest_front_normal = fn;
        }
      }
    }
    const glm::vec3 L = impl_->follow(p, dirs[i], h, bounces, rng, out.rays, sphere_pdf, true);
    codec::sh3_accumulate(out.radiance, dirs[i], L, weight);
    const double lum = 4.0 * kPiD * static_cast<double>(codec::luminance(L));
    // One emitter sample per ray, paired with it (so the noise estimate sees their sum).
    glm::vec3 ldir(0.0f), le(0.0f), sdir(0.0f), se(0.0f);
    const auto own = [&](const glm::vec3&) { return sphere_pdf; };
    if (!impl_->emitters.empty()) {
      le = impl_->emitter_estimate(p, rng, own, ldir, out.rays);
      codec::sh3_accumulate(out.radiance, ldir, le, weight);
    }
    if (impl_->sky_w != 0) {
      se = impl_->sky_estimate(p, rng, own, sdir, out.rays);
      codec::sh3_accumulate(out.radiance, sdir, se, weight);
    }
    const double llum = 4.0 * kPiD * static_cast<double>(codec::luminance(le));
    const double slum = 4.0 * kPiD * static_cast<double>(codec::luminance(se));
    for (int k = 0; k < 6; ++k) {
      const float c = (k & 1) ? -dirs[i][k / 2] : dirs[i][k / 2];
      const float cl = (k & 1) ? -ldir[k / 2] : ldir[k / 2];
      const float cs = (k & 1) ? -sdir[k / 2] : sdir[k / 2];
      const double x = (c > 0.0f ? lum * static_cast<double>(c) : 0.0) + (cl > 0.0f ? llum * static_cast<double>(cl) : 0.0) +
                       (cs > 0.0f ? slum * static_cast<double>(cs) : 0.0) + direct_axis[k];
      out.noise.sum[k] += x;
      out.noise.sum_squares[k] += x * x;
    }
  }
  out.noise.count = static_cast<double>(rays);
  out.hit_fraction = static_cast<float>(hits) / static_cast<float>(rays);
  out.back_face_fraction = hits > 0 ? static_cast<float>(back) / static_cast<float>(hits) : 0.0f;
  out.nearest_back_face = back > 0 ? nearest : 0.0f;
  out.nearest_front_plane = std::isfinite(nearest_front) ? nearest_front : 0.0f;
  return out;
}

DirectLight Tracer::direct_light(const glm::vec3& p, const glm::vec3& n, std::uint64_t* rays_cast) const {
  DirectLight out;
  std::uint64_t count = 0;
  const glm::vec3 origin = p + n * (impl_->offset * 10.0f);
  for (const PunctualLight& l : impl_->lights) {
    const LightSample ls = sample_light(l, origin);
    const float c = glm::dot(n, ls.to_light);
    if (!(c > 0.0f) || !(ls.irradiance.x > 0.0f || ls.irradiance.y > 0.0f || ls.irradiance.z > 0.0f)) continue;
    ++count;
    if (!impl_->unoccluded(origin, ls.to_light, ls.distance)) continue;
    codec::sh3_accumulate(out.sh, ls.to_light, ls.irradiance, 1.0f);
    out.irradiance += ls.irradiance * c;
  }
  if (rays_cast) *rays_cast += count;
  return out;
}

codec::Sh3Rgb Tracer::trace_surface(const glm::vec3& p, const glm::vec3& n, std::uint32_t rays, std::uint32_t bounces,
                                    std::uint64_t stream, std::uint64_t* rays_cast, ProbeNoise* noise,
                                    DirectLight* direct) const {
  codec::Sh3Rgb sh;
  std::uint64_t count = 0;
  DirectLight dl;
  if (!impl_->lights.empty()) dl = direct_light(p, n, &count);
  sh = dl.sh;
  const double direct_lum = static_cast<double>(codec::luminance(dl.irradiance));
  if (direct) *direct = dl;
  if (rays > 0) {
    detail::Pcg32 dir_rng(stream ^ kSubDirections);
    detail::Pcg32 rng(stream ^ kSubPaths);
    glm::vec3 t, b;
    detail::basis(n, t, b);
    const float spin = dir_rng.uniform() * 2.0f * static_cast<float>(kPiD);
    const float cs = std::cos(spin), sn = std::sin(spin);
    const glm::vec3 origin = p + n * (impl_->offset * 10.0f);
    const float weight = static_cast<float>(2.0 * kPiD / rays);
    // The unrotated hemisphere set depends only on `rays`: computed once per thread.
    thread_local std::vector<glm::vec3> base;
    if (base.size() != rays) {
      base.resize(rays);
      for (std::uint32_t i = 0; i < rays; ++i) base[i] = fibonacci(i, rays, 0.0);
    }
    thread_local std::vector<glm::vec3> dirs;
    thread_local std::vector<RayHit> primary;
    dirs.resize(rays);
    primary.resize(rays);
    for (std::uint32_t i = 0; i < rays; ++i) {
      const glm::vec3 l = base[i];
      const float x = l.x * cs - l.y * sn, y = l.x * sn + l.y * cs;
      dirs[i] = glm::normalize(t * x + b * y + n * l.z);
    }
    impl_->intersect_from(origin, dirs, std::numeric_limits<float>::infinity(), primary);
    for (std::uint32_t i = 0; i < rays; ++i) {
      const glm::vec3& d = dirs[i];
      const RayHit& h = primary[i];
      ++count;
      const float hemisphere_pdf = static_cast<float>(1.0 / (2.0 * kPiD));
      const glm::vec3 L = impl_->follow(origin, d, h, bounces, rng, count, hemisphere_pdf, true);
      codec::sh3_accumulate(sh, d, L, weight);
      // One emitter sample per ray, paired with it, over the same hemisphere.
      glm::vec3 ldir(0.0f), le(0.0f), sdir(0.0f), se(0.0f);
      const auto own = [&](const glm::vec3& w) { return glm::dot(n, w) > 0.0f ? hemisphere_pdf : 0.0f; };
      if (!impl_->emitters.empty()) {
        le = impl_->emitter_estimate(origin, rng, own, ldir, count);
        codec::sh3_accumulate(sh, ldir, le, weight);
      }
      if (impl_->sky_w != 0) {
        se = impl_->sky_estimate(origin, rng, own, sdir, count);
        codec::sh3_accumulate(sh, sdir, se, weight);
      }
      if (noise) {
        const double e =
            2.0 * kPiD * static_cast<double>(codec::luminance(L)) * std::max(0.0, static_cast<double>(glm::dot(d, n))) +
            2.0 * kPiD * static_cast<double>(codec::luminance(le)) * std::max(0.0, static_cast<double>(glm::dot(ldir, n))) +
            2.0 * kPiD * static_cast<double>(codec::luminance(se)) * std::max(0.0, static_cast<double>(glm::dot(sdir, n))) +
            direct_lum;
        noise->sum[0] += e;
        noise->sum_squares[0] += e * e;
      }
    }
    if (noise) noise->count += static_cast<double>(rays);
  }
  if (rays_cast) *rays_cast += count;
  return sh;
}

glm::vec3 Tracer::irradiance(const glm::vec3& p, const glm::vec3& n, std::uint32_t paths, std::uint32_t bounces,
                             std::uint64_t stream, std::uint64_t* rays_cast) const {
  std::uint64_t count = 0;
  const glm::vec3 e = impl_->gather(p, n, paths, bounces, stream, count, true);
  if (rays_cast) *rays_cast += count;
  return e;
}

namespace {
/// Bytes of a bounce cache of `points` points in `entries` entries (Tracer::Impl's vectors).
std::uint64_t cache_bytes(std::uint64_t points, std::uint64_t entries) {
  return points * sizeof(CachePoint) +
         entries * (sizeof(std::uint64_t) + sizeof(std::uint32_t) + sizeof(CacheEntry) + sizeof(std::atomic<std::uint8_t>)) +
         sizeof(std::uint32_t);
}
}  // namespace

BounceCachePlan Tracer::bounce_cache_size(const Scene& scene, const BounceCacheSettings& settings) {
  BounceCachePlan plan;
  double expected = 0.0;
  plan.cell = cache_cell(scene, settings, expected);
  cache_points(scene, plan.cell, settings.samples_per_cell, settings.seed, [&](const glm::vec3&, const glm::vec3&) { ++plan.points; });
  plan.bytes = cache_bytes(plan.points, plan.points);  // at most an entry a point
  return plan;
}

void Tracer::reset_bounce_cache() {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.cache_entries.size(); ++i) m.cache_state[i].store(0, std::memory_order_relaxed);
}

BounceCachePlan Tracer::plan_bounce_cache(const BounceCacheSettings& settings) {
  Impl& m = *impl_;
  m.cache_on = false;
  m.cache_settings = settings;
  double expected = 0.0;
  m.cache_cell_size = cache_cell(*m.scene, settings, expected);
  std::size_t count = 0;
  cache_points(*m.scene, m.cache_cell_size, settings.samples_per_cell, settings.seed, [&](const glm::vec3&, const glm::vec3&) { ++count; });
  m.cache_points_.clear();
  m.cache_points_.shrink_to_fit();
  m.cache_points_.reserve(count);  // exactly: what bounce_cache_size() counts
  cache_points(*m.scene, m.cache_cell_size, settings.samples_per_cell, settings.seed, [&](const glm::vec3& p, const glm::vec3& n) {
    // Keyed 10 offsets off the face, on its normal's side: a face on a cell border (a wall at a
    // whole number of cells) falls in one cell, not in either by rounding.
    const std::uint64_t key = cell_key(p + n * (m.offset * 10.0f), n, m.cache_cell_size);
    if (key != kNoCell) m.cache_points_.push_back(CachePoint{key, p, n});
  });
  std::stable_sort(m.cache_points_.begin(), m.cache_points_.end(),
                   [](const CachePoint& a, const CachePoint& b) { return a.key < b.key; });
  std::size_t entries = 0;
  for (std::size_t i = 0; i < m.cache_points_.size(); ++i) {
    if (i == 0 || m.cache_points_[i].key != m.cache_points_[i - 1].key) ++entries;
  }
  m.cache_keys = {};
  m.cache_first = {};
  m.cache_keys.reserve(entries);
  m.cache_first.reserve(entries + 1);
  for (std::size_t i = 0; i < m.cache_points_.size(); ++i) {
    if (i == 0 || m.cache_points_[i].key != m.cache_points_[i - 1].key) {
      m.cache_keys.push_back(m.cache_points_[i].key);
      m.cache_first.push_back(static_cast<std::uint32_t>(i));
    }
  }
  m.cache_first.push_back(static_cast<std::uint32_t>(m.cache_points_.size()));
  m.cache_entries = std::vector<CacheEntry>(entries);
  m.cache_state = std::make_unique<std::atomic<std::uint8_t>[]>(entries);
  for (std::size_t i = 0; i < entries; ++i) m.cache_state[i].store(0, std::memory_order_relaxed);
  m.cache_on = entries > 0;
  BounceCachePlan plan;
  plan.cell = m.cache_cell_size;
  plan.points = m.cache_points_.size();
  plan.entries = entries;
  plan.bytes = cache_bytes(count, entries);  // the vectors were reserved to exactly these
  return plan;
}

void Tracer::set_ray_recorder(RayRecorder* recorder) { impl_->recorder = recorder; }

void Tracer::closest_distances(const glm::vec3& p, std::span<const glm::vec3> dirs, float max_distance,
                               std::span<float> out) const {
  const std::size_t n = std::min(dirs.size(), out.size());
  thread_local std::vector<RayHit> hits;
  hits.resize(n);
  impl_->intersect_from(p, dirs.first(n), max_distance, hits);
  for (std::size_t i = 0; i < n; ++i) out[i] = hits[i].hit ? std::min(hits[i].t, max_distance) : max_distance;
}

}  // namespace overcast::baker
