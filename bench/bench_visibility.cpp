// Probe visibility: the 8-byte occlusion record against a DDGI-style Chebyshev baseline
// (bench/chebyshev_visibility.hpp, 1 KB per probe) and against no occlusion (issue 10, item 4).
//   bench_visibility              per-sample cost of the runtime's probe weights + blend +
//                                 irradiance with each visibility term, as a ratio against no
//                                 occlusion measured in the same iteration (x_none)
//   bench_visibility --study      bakes generated scenes (closed rooms with 20 cm and 5 cm walls,
//                                 the window room, an open plane) with baker::bake at 1 m spacing,
//                                 traces the Chebyshev maps at the baked probe positions, and
//                                 compares the probe irradiance at surface points with
//                                 Tracer::irradiance; prints the markdown table of bench/README.md
//       [--paths N]               reference paths per point (default 4096)
//       [--threads N]             bake threads (default 1; the output does not depend on it)
//       [--cheb-rays N]           rays per probe for the Chebyshev maps (default 2048; the
//                                 occlusion record is fitted to the bake's 256)
//   bench_visibility --crate      the window room's crate: the light field at its 8 atlas corners
//                                 against the path tracer, bake and corner query variants
//   bench_visibility --static     the static lookup against leaks: the sealed rooms' inner faces
//                                 lit as probe-lit static geometry, interpolated 0.05-0.6
//                                 spacings off the surface, tested there or from 0.6, over 5
//                                 grid phases (truth black)
//   bench_visibility --points     point queries beside thin walls (issue 23): the sealed rooms
//                                 baked as above, E / (pi sky) of the probe blend at free points
//                                 5 cm - 1 m from the inner faces and at the corners of boxes
//                                 against the walls (truth black: nothing is path traced)
// Deterministic: fixed bake seed, per-point and per-probe random streams (baker::stream_id).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "chebyshev_visibility.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/constants_occlusion.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/render/constants_shading.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>

namespace bk = overcast::baker;
namespace oc = overcast::codec;
namespace rt = overcast::runtime;
namespace fmt = overcast::format;
namespace ddgi = overcast::bench::ddgi;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr float kSpacing = 1.0f;
constexpr std::uint32_t kChebyshevRays = 2048;   // per probe, default (DDGI accumulates ~256 a frame over many frames)
constexpr std::uint32_t kBounces = 3;            // the bake's default; the reference uses the same
constexpr std::uint64_t kSeed = 1;
constexpr std::uint32_t kPhaseChebyshev = 101;   // stream phases of this benchmark (bake.cpp uses 1-5)
constexpr std::uint32_t kPhaseReference = 102;
constexpr float kSky = 1.0f;                     // uniform sky radiance: lit ground E = pi
constexpr float kErrorFloor = 0.01f;             // relative errors divide by max(ref, 1% of pi sky)

// ---- scenes: the quality suite's builders (tests/quality/quality_test.cpp), copied -----------

struct MeshBuilder {
  bk::MeshInstance m;
  explicit MeshBuilder(std::uint32_t id, glm::vec3 albedo) {
    m.gltf_node = m.gltf_mesh = id;
    m.albedo_factor = albedo;
  }
  /// Quad a b c d (counter-clockwise seen from the front).
  void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    for (const glm::vec3& p : {a, b, c, d}) {
      m.positions.push_back(p);
      m.normals.push_back(n);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  /// Solid axis-aligned box, outward faces.
  void box(glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
    for (const auto& q : f) quad(p[q[0]], p[q[1]], p[q[2]], p[q[3]]);
  }
};

constexpr glm::vec3 kGrey{0.5f};
constexpr float kRoomX = 3, kRoomY = 4, kRoomZ = 3;  // interior [-3,3] x [0,4] x [-3,3]

void add_ground(bk::Scene& s, float half, float y) {
  MeshBuilder g(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  g.quad({-half, y, half}, {half, y, half}, {half, y, -half}, {-half, y, -half});
  s.meshes.push_back(g.m);
}

/// The 6 x 4 x 6 m room with walls of `t`; a 2 x 1.5 m window in the +X wall (y in [1, 2.5],
/// z in [-1, 1]) when `window`.
void add_room(bk::Scene& s, float t, bool window) {
  MeshBuilder r(static_cast<std::uint32_t>(s.meshes.size()), kGrey);
  const float X = kRoomX, Y = kRoomY, Z = kRoomZ;
  r.box({-X - t, -t, -Z - t}, {X + t, 0, Z + t});     // floor slab (its top is the ground level)
  r.box({-X - t, Y, -Z - t}, {X + t, Y + t, Z + t});  // roof
  r.box({-X - t, 0, -Z - t}, {-X, Y, Z + t});         // -X wall
  r.box({-X, 0, -Z - t}, {X, Y, -Z});                 // -Z wall
  r.box({-X, 0, Z}, {X, Y, Z + t});                   // +Z wall
  if (!window) {
    r.box({X, 0, -Z - t}, {X + t, Y, Z + t});
  } else {
    r.box({X, 0, -Z - t}, {X + t, 1, Z + t});
    r.box({X, 2.5f, -Z - t}, {X + t, Y, Z + t});
    r.box({X, 1, -Z - t}, {X + t, 2.5f, -1});
    r.box({X, 1, 1}, {X + t, 2.5f, Z + t});
  }
  s.meshes.push_back(r.m);
}

bool in_window(const glm::vec3& p) { return p.x > kRoomX - 1e-3f && p.y > 1.0f && p.y < 2.5f && p.z > -1.0f && p.z < 1.0f; }

struct SurfacePoint {
  glm::vec3 p, n;
  bool inside = false;
};

struct Case {
  std::string name;
  bk::Scene scene;
  bool room = false;    ///< has the room (inside points)
  bool sealed = false;  ///< the inside is black (the reference is checked)
  float wall = 0.0f;
  float ground_y = 0.0f;
};

std::vector<Case> make_cases() {
  std::vector<Case> out;
  for (float t : {0.2f, 0.05f}) {
    Case c;
    c.name = t > 0.1f ? "closed room, 20 cm walls" : "closed room, 5 cm walls";
    add_ground(c.scene, 8.0f, -t);
    add_room(c.scene, t, false);
    c.room = c.sealed = true;
    c.wall = t;
    c.ground_y = -t;
    out.push_back(std::move(c));
  }
  {
    Case c;
    c.name = "window room, 20 cm walls";
    add_ground(c.scene, 8.0f, -0.2f);
    add_room(c.scene, 0.2f, true);
    c.room = true;
    c.wall = 0.2f;
    c.ground_y = -0.2f;
    out.push_back(std::move(c));
  }
  {
    Case c;
    c.name = "open plane";
    add_ground(c.scene, 8.0f, 0.0f);
    out.push_back(std::move(c));
  }
  return out;
}

/// Inside: floor, ceiling and the four walls on a 0.5 m lattice (0.25 m from the edges), the
/// window's opening left out; outside: the ground on a 0.5 m lattice over [-6.75, 6.75]^2, the
/// building's footprint (plus 5 cm) left out.
std::vector<SurfacePoint> surface_points(const Case& c) {
  std::vector<SurfacePoint> pts;
  std::vector<float> h, v;
  for (int i = 0; i < 12; ++i) h.push_back(-2.75f + 0.5f * static_cast<float>(i));  // -2.75 .. 2.75
  for (int i = 0; i < 8; ++i) v.push_back(0.25f + 0.5f * static_cast<float>(i));    // 0.25 .. 3.75
  if (c.room) {
    for (float a : h)
      for (float b : h) {
        pts.push_back({{a, 0.0f, b}, {0, 1, 0}, true});
        pts.push_back({{a, kRoomY, b}, {0, -1, 0}, true});
      }
    for (float a : h)
      for (float y : v) {
        pts.push_back({{-kRoomX, y, a}, {1, 0, 0}, true});
        if (!in_window({kRoomX, y, a})) pts.push_back({{kRoomX, y, a}, {-1, 0, 0}, true});
        pts.push_back({{a, y, -kRoomZ}, {0, 0, 1}, true});
        pts.push_back({{a, y, kRoomZ}, {0, 0, -1}, true});
      }
  }
  const float foot = c.room ? kRoomX + c.wall + 0.05f : -1.0f;
  for (int i = 0; i < 28; ++i)  // -6.75 .. 6.75, exact in float as the half-metre steps were
    for (int k = 0; k < 28; ++k) {
      const float x = -6.75f + 0.5f * static_cast<float>(i), z = -6.75f + 0.5f * static_cast<float>(k);
      if (std::abs(x) > foot || std::abs(z) > foot) pts.push_back({{x, c.ground_y, z}, {0, 1, 0}, false});
    }
  return pts;
}

// ---- a baked case: the product's records and the Chebyshev maps of the same probes ----------

struct Baked {
  fmt::BakeData data;
  std::vector<ddgi::ChebyshevMap> maps;  ///< per probe (global order); invalid probes: default
  rt::ProbeData probes() const {
    return {data.probes, data.probe_sh, data.occlusion, data.layout.occlusion_max_distance};
  }
};

/// `phase`: the grid's lower corner moves by -phase from the default (scene bounds - 1 spacing),
/// so the probe layers fall elsewhere against the walls.
std::optional<Baked> bake_case(const bk::Scene& scene, const bk::Tracer& tracer, const bk::Sky& sky, unsigned threads,
                               std::uint32_t rays, std::uint32_t cheb_rays, glm::vec3 phase = glm::vec3(0.0f),
                               float near_surface = -1.0f) {
  bk::BakeSettings s;
  s.spacing = kSpacing;
  if (near_surface >= 0.0f) s.near_surface_spacings = near_surface;
  if (phase != glm::vec3(0.0f)) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const auto& m : scene.meshes)
      for (const glm::vec3& p : m.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    s.bounds = std::make_pair(lo - glm::vec3(kSpacing) - phase, hi + glm::vec3(kSpacing));
  }
  s.rays = rays;
  // The blend: the studies read these records as version 1 (probes()) and fit the box reading's
  // records themselves (box_records), whatever the bake's default.
  s.occlusion_model = oc::OcclusionModel::kBlend;
  s.vertex_lighting = bk::VertexLighting::kNone;
  s.mesh_lighting = bk::MeshLightingChoice::kVertex;
  s.threads = threads;
  s.seed = kSeed;
  auto out = bk::bake(scene, sky, s);
  if (!out) {
    std::fprintf(stderr, "bake failed: %s\n", out.error().message.c_str());
    return std::nullopt;
  }
  Baked b;
  b.data = std::move(out->data);
  b.maps.resize(b.data.probes.size());
  const float maxd = ddgi::max_distance(kSpacing);
  std::vector<glm::vec3> dirs(cheb_rays);
  std::vector<float> dist(cheb_rays);
  for (std::size_t i = 0; i < b.data.probes.size(); ++i) {
    const auto& pp = b.data.probes[i];
    if (!(pp.flags & fmt::kProbeValid)) continue;
    bk::stratified_sphere(cheb_rays, bk::stream_id(kSeed, kPhaseChebyshev, i), dirs);
    tracer.closest_distances({pp.position[0], pp.position[1], pp.position[2]}, dirs, maxd, dist);
    b.maps[i] = ddgi::decode_chebyshev(ddgi::bake_chebyshev(dirs, dist, maxd));
  }
  return b;
}

enum class Visibility { kNone, kOurs, kChebyshev, kChebyshevDdgi };

/// One row of the table: a visibility term, and where the probes are queried. `render_bias`:
/// at q = p + runtime::kStaticNormalBias n (metres at 1 m spacing), distances measured from q, as the renderer
/// lit static geometry when this study was made (it now interpolates at p + 0.15 n and tests from
/// q: spec/lighting.md 9, --static); otherwise at the
/// surface point p itself (runtime::probe_weights as World::irradiance calls it). The Chebyshev
/// visibility test is always moved by DDGI's own surface bias from the query point (so the last
/// row biases twice: 0.5 m, then 0.225 m for the test alone).
struct Variant {
  const char* name;
  Visibility visibility;
  bool render_bias;
};
constexpr Variant kVariants[] = {
    {"none, at p", Visibility::kNone, false},
    {"none, at p + b n", Visibility::kNone, true},
    {"ours (8-byte record), at p", Visibility::kOurs, false},
    {"ours (8-byte record), at p + b n (renderer)", Visibility::kOurs, true},
    {"Chebyshev, pure", Visibility::kChebyshev, false},
    {"Chebyshev, DDGI floor + crush", Visibility::kChebyshevDdgi, false},
    {"Chebyshev, pure, at p + b n", Visibility::kChebyshev, true},
};

int bytes_per_probe(Visibility v) {
  switch (v) {
    case Visibility::kNone: return 0;
    case Visibility::kOurs: return static_cast<int>(sizeof(oc::OcclusionRecord));
    default: return static_cast<int>(sizeof(ddgi::ChebyshevRecord));
  }
}

/// The runtime's probe weights with visibility `v` for a sample at `q` facing n (p, or
/// p + kStaticNormalBias n); `neighbors` are q's. The viewer is taken head-on (v = n) for the
/// DDGI surface bias.
/// `group`: the record's visible group (World::irradiance at p does it; the renderer's static
/// lookup at p + b n does not).
rt::ProbeWeights weights(const Baked& b, const rt::ProbeData& pd, std::span<const rt::ProbeNeighbor> neighbors,
                         const glm::vec3& q, const glm::vec3& n, Visibility v, bool group) {
  if (v == Visibility::kNone || v == Visibility::kOurs) {
    rt::WeightOptions opt;
    opt.occlusion = v == Visibility::kOurs;
    opt.visible_group = group;
    return rt::probe_weights(pd, neighbors, q, n, opt);
  }
  const glm::vec3 biased = q + ddgi::surface_bias(n, n, kSpacing);
  return ddgi::chebyshev_probe_weights(pd, b.maps, neighbors, q, n, biased,
                                       v == Visibility::kChebyshev ? ddgi::Blend::kPure : ddgi::Blend::kDdgi);
}

/// Irradiance at n of the probes blended with `w` (the runtime's blend_probes + irradiance).
glm::vec3 probe_irradiance(const rt::ProbeData& pd, const rt::ProbeWeights& w, const glm::vec3& n) {
  return rt::irradiance(rt::blend_probes(pd, w), n);
}

glm::vec3 query_point(const SurfacePoint& sp, bool render_bias) {
  return render_bias ? sp.p + overcast::runtime::kStaticNormalBias * sp.n : sp.p;
}

// ---- the study ----------------------------------------------------------------------------

bool check_octahedral() {
  std::mt19937 rng(5);
  std::normal_distribution<float> g;
  float worst = 0.0f;
  for (int i = 0; i < 100000; ++i) {
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    worst = std::max(worst, glm::length(ddgi::oct_decode(ddgi::oct_encode(d)) - d));
  }
  if (worst > 1e-5f) std::fprintf(stderr, "octahedral round trip error %g\n", double(worst));
  return worst <= 1e-5f;
}

int run_study(std::uint32_t paths, unsigned threads, std::uint32_t cheb_rays) {
  if (!check_octahedral()) return 1;
  const bk::Sky sky = bk::Sky::uniform(glm::vec3(kSky));
  const double lit = oc::kPi * kSky;
  std::printf("Probe visibility study: baker::bake at %.0f m spacing (rays 256, bounces %u, seed %llu), Chebyshev maps "
              "from %u rays per probe at the baked positions, reference Tracer::irradiance with %u paths, %u bounces; "
              "uniform sky %.0f (lit ground E = pi), albedo 0.5; b = the renderer's static normal bias, %.2f m.\n\n",
              double(kSpacing), kBounces, static_cast<unsigned long long>(kSeed), cheb_rays, paths, kBounces, double(kSky),
              double(overcast::runtime::kStaticNormalBias * kSpacing));
  std::printf("| scene | visibility | bytes / probe | inside: mean E / (pi sky) | inside: mean rel. error | "
              "ground outside: mean rel. error | fallbacks |\n|---|---|---|---|---|---|---|\n");
  for (const Case& c : make_cases()) {
    auto tracer = bk::Tracer::create(c.scene, sky);
    if (!tracer) {
      std::fprintf(stderr, "%s: tracer: %s\n", c.name.c_str(), tracer.error().message.c_str());
      return 1;
    }
    const auto t0 = Clock::now();
    auto baked = bake_case(c.scene, *tracer, sky, threads, 256, cheb_rays);
    if (!baked) return 1;
    const double t_bake = seconds_since(t0);
    const rt::ProbeData pd = baked->probes();
    const std::vector<SurfacePoint> pts = surface_points(c);
    std::vector<double> ref(pts.size());
    const auto t1 = Clock::now();
    for (std::size_t i = 0; i < pts.size(); ++i)
      ref[i] = oc::luminance(tracer->irradiance(pts[i].p, pts[i].n, paths, kBounces, bk::stream_id(kSeed, kPhaseReference, i)));
    const double t_ref = seconds_since(t1);
    std::size_t n_in = 0, n_out = 0;
    double ref_in = 0.0, ref_max_in = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pts[i].inside) {
        ++n_in;
        ref_in += ref[i];
        ref_max_in = std::max(ref_max_in, ref[i]);
      } else {
        ++n_out;
      }
    }
    if (c.sealed && ref_max_in > 1e-6) {
      std::fprintf(stderr, "%s: the reference inside is not black (max %g)\n", c.name.c_str(), ref_max_in);
      return 1;
    }
    auto cell = [](std::size_t n, double v, bool percent) {
      char buf[32];
      if (n == 0) return std::string("-");
      std::snprintf(buf, sizeof buf, percent ? "%.2f%%" : "%.3f", percent ? 100.0 * v : v);
      return std::string(buf);
    };
    std::printf("| %s | reference (path traced) | - | %s | - | - | - |\n", c.name.c_str(),
                cell(n_in, ref_in / double(std::max<std::size_t>(n_in, 1)) / lit, true).c_str());
    rt::NeighborList list;
    for (const Variant& var : kVariants) {
      double e_in = 0.0, err_in = 0.0, err_out = 0.0;
      std::size_t fallbacks = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const glm::vec3 q = query_point(pts[i], var.render_bias);
        list.clear();
        rt::nearest_probes_linear(pd.positions, 0, q, list);
        const rt::ProbeWeights w = weights(*baked, pd, list.items(), q, pts[i].n, var.visibility, !var.render_bias);
        const double e = oc::luminance(probe_irradiance(pd, w, pts[i].n));
        fallbacks += w.fallback ? 1 : 0;
        const double rel = std::abs(e - ref[i]) / std::max(ref[i], double(kErrorFloor) * lit);
        if (pts[i].inside) {
          e_in += e;
          err_in += rel;
        } else {
          err_out += rel;
        }
      }
      const double nin = double(std::max<std::size_t>(n_in, 1)), nout = double(std::max<std::size_t>(n_out, 1));
      std::printf("| %s | %s | %d | %s | %s | %s | %zu / %zu |\n", c.name.c_str(), var.name, bytes_per_probe(var.visibility),
                  cell(n_in, e_in / nin / lit, true).c_str(), c.sealed ? "(black)" : cell(n_in, err_in / nin, false).c_str(),
                  cell(n_out, err_out / nout, false).c_str(), fallbacks, pts.size());
    }
    std::size_t valid = 0;
    for (const auto& p : baked->data.probes) valid += (p.flags & fmt::kProbeValid) ? 1 : 0;
    std::fprintf(stderr, "%s: %zu probes (%zu valid), %zu points (%zu inside); bake + maps %.1f s, reference %.1f s\n",
                 c.name.c_str(), baked->data.probes.size(), valid, pts.size(), n_in, t_bake, t_ref);
  }
  return 0;
}

// ---- point queries beside thin walls (issue 23, item 1) -------------------------------------
// What a dynamic object reads: the probes blended at a free point (World::irradiance, `sample
// --at point`) and at the 8 corners of its atlas box (VolumeAtlas: orientation = the corner's
// outward direction). Inside the sealed rooms the truth is black, so the leak needs no path
// tracing: E / (pi sky) of the blend, the largest over the 6 axis normals (a face of the object
// turned any way).

/// The 6 axis normals a point's leak is taken over.
constexpr glm::vec3 kAxes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

struct PointQuery {
  glm::vec3 p;
  glm::vec3 orientation;  ///< the normal's axis for free points (each of the 6 in turn), or the corner's
  bool corner = false;
  float offset = 0.0f;  ///< distance to the nearest inner face of the room
  glm::vec3 centre{0.0f};  ///< corners: the box's centre
};

/// Free points on the 0.5 m lattice of each inner face, `offset` inside it.
std::vector<PointQuery> free_points(float offset) {
  std::vector<PointQuery> out;
  std::vector<float> h, v;
  for (int i = 0; i < 12; ++i) h.push_back(-2.75f + 0.5f * static_cast<float>(i));
  for (int i = 0; i < 8; ++i) v.push_back(0.25f + 0.5f * static_cast<float>(i));
  auto keep = [&](glm::vec3 p) {
    const float d = std::min({p.x + kRoomX, kRoomX - p.x, p.y, kRoomY - p.y, p.z + kRoomZ, kRoomZ - p.z});
    if (d >= offset - 1e-4f) out.push_back({p, glm::vec3(0.0f), false, offset});
  };
  for (float a : h)
    for (float b : h) {
      keep({a, offset, b});
      keep({a, kRoomY - offset, b});
    }
  for (float a : h)
    for (float y : v) {
      keep({-kRoomX + offset, y, a});
      keep({kRoomX - offset, y, a});
      keep({a, y, -kRoomZ + offset});
      keep({a, y, kRoomZ - offset});
    }
  return out;
}

/// The corners of 0.6 m boxes resting on the floor against each wall (and in the room's corners):
/// four corners on the wall, two on the floor as well.
std::vector<PointQuery> box_corners() {
  std::vector<PointQuery> out;
  const float e = 0.6f;
  std::vector<glm::vec3> lows;
  for (float a : {-2.7f, -1.3f, 0.2f, 1.7f, 2.4f}) {
    lows.push_back({-kRoomX, 0.0f, a - e / 2});
    lows.push_back({kRoomX - e, 0.0f, a - e / 2});
    lows.push_back({a - e / 2, 0.0f, -kRoomZ});
    lows.push_back({a - e / 2, 0.0f, kRoomZ - e});
  }
  for (glm::vec3& lo : lows) {  // inside the room
    lo.x = std::clamp(lo.x, -kRoomX, kRoomX - e);
    lo.z = std::clamp(lo.z, -kRoomZ, kRoomZ - e);
  }
  for (const glm::vec3& lo : lows) {
    const glm::vec3 centre = lo + glm::vec3(e / 2);
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 c = lo + e * glm::vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
      out.push_back({c, glm::normalize(c - centre), true, 0.0f, centre});
    }
  }
  return out;
}

/// The visibility terms for point queries: none, the record as the renderer's static lookup
/// blends it (no group; what point queries did before issue 23), the record with the visible
/// group, with the atlas corners tested from the box centre as well (the runtime's point query),
/// and the Chebyshev maps of the same probes (pure, at the point).
/// `box`: the same 8 bytes per probe fitted and read as the box (codec::fit_occlusion_box,
/// OcclusionModel::kBox; spec/records/occlusion.md, "The box reading"), from the baker's own
/// occlusion rays traced again at the baked positions.
struct PointVariant {
  const char* name = "";
  Visibility visibility = Visibility::kNone;
  bool group = false;
  bool centre = false;
  bool box = false;
};
constexpr PointVariant kPointVariants[] = {
    {"none", Visibility::kNone, false, false},
    {"ours, plain blend (as static lookups)", Visibility::kOurs, false, false},
    {"ours + visible group", Visibility::kOurs, true, false},
    {"ours + visible group + corners from the centre (runtime)", Visibility::kOurs, true, true},
    {"box reading, plain blend (as static lookups)", Visibility::kOurs, false, false, true},
    {"box reading + visible group + corners from the centre", Visibility::kOurs, true, true, true},
    {"Chebyshev, pure", Visibility::kChebyshev, false, false},
};

/// The baker's occlusion rays of every valid probe (bake.cpp: stream phase 2, occlusion_rays,
/// the layout's max distance), traced again at the baked positions and fitted as the box.
std::vector<oc::OcclusionRecord> box_records(const bk::Tracer& tracer, const fmt::BakeData& data, std::uint32_t rays) {
  constexpr std::uint32_t kBakerPhaseOcclusion = 2;
  const float maxd = data.layout.occlusion_max_distance;
  std::vector<oc::OcclusionRecord> out(data.occlusion.size());
  std::vector<glm::vec3> dirs(rays);
  std::vector<float> dist(rays);
  for (std::size_t i = 0; i < out.size() && i < data.probes.size(); ++i) {
    const auto& pp = data.probes[i];
    if (!(pp.flags & fmt::kProbeValid)) {
      out[i] = data.occlusion[i];  // all depths 0, as the baker writes a buried probe
      continue;
    }
    bk::stratified_sphere(rays, bk::stream_id(kSeed, kBakerPhaseOcclusion, i), dirs);
    tracer.closest_distances({pp.position[0], pp.position[1], pp.position[2]}, dirs, maxd, dist);
    out[i] = oc::encode_occlusion(oc::fit_occlusion_box(dirs, dist, maxd), maxd);
  }
  return out;
}

rt::ProbeWeights point_weights(const Baked& b, const rt::ProbeData& pd, std::span<const rt::ProbeNeighbor> nb,
                               const PointQuery& q, const glm::vec3& o, const PointVariant& v) {
  if (v.visibility == Visibility::kChebyshev) {
    return ddgi::chebyshev_probe_weights(pd, b.maps, nb, q.p, o, q.p, ddgi::Blend::kPure);
  }
  rt::WeightOptions opt;
  opt.occlusion = v.visibility == Visibility::kOurs;
  opt.visible_group = v.group;
  if (q.corner && v.centre) opt.visibility_from = q.centre;
  // As the runtime's point queries (World::sample, the atlas corners): with the visible group,
  // the visible probes among the kProbeWideQuery nearest when the nearest are all hidden.
  return rt::point_probe_weights(
      pd, nb, [&](rt::NeighborList& wide) { rt::nearest_probes_linear(pd.positions, 0, q.p, wide); }, q.p, o, opt);
}

int run_point_study(unsigned threads, std::uint32_t cheb_rays) {
  const bk::Sky sky = bk::Sky::uniform(glm::vec3(kSky));
  const double lit = oc::kPi * kSky;
  const float offsets[] = {0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 1.0f};
  std::printf("Point queries inside the sealed rooms (truth black; baker::bake at %.0f m spacing, 256 rays, seed %llu; "
              "Chebyshev maps from %u rays): E / (pi sky), the largest over the 6 axis normals, mean / max over the "
              "points at each distance from the nearest inner face, and over the 8 corners of 0.6 m boxes on the "
              "floor against the walls.\n\n| scene | visibility | bytes / probe |",
              double(kSpacing), static_cast<unsigned long long>(kSeed), cheb_rays);
  for (float o : offsets) std::printf(" %.0f cm |", double(100.0f * o));
  std::printf(" box corners | fallbacks |\n|---|---|---|");
  for (std::size_t i = 0; i < std::size(offsets) + 2; ++i) std::printf("---|");
  std::printf("\n");
  // Grid phases: where the probe layers fall against the walls decides which probes the baker
  // moves and where; every figure is over all of them.
  const glm::vec3 phases[] = {{0, 0, 0}, {0.1f, 0.1f, 0.1f}, {0.25f, 0.25f, 0.25f}, {0.5f, 0.5f, 0.5f}, {0.1f, 0.4f, 0.3f}};
  // Over the phases, per scene and variant: the mean of the means and the largest maximum of each
  // class (the summary table printed last).
  constexpr std::size_t kClasses = std::size(offsets) + 1;
  struct Summary {
    std::string scene;
    std::array<std::array<double, kClasses>, std::size(kPointVariants)> mean{}, max{};
  };
  std::vector<Summary> summaries;
  for (const Case& c : make_cases()) {
    if (!c.sealed) continue;
    auto tracer = bk::Tracer::create(c.scene, sky);
    if (!tracer) return 1;
    Summary& summary = summaries.emplace_back();
    summary.scene = c.name;
    for (const glm::vec3& phase : phases) {
    auto baked = bake_case(c.scene, *tracer, sky, threads, 256, cheb_rays, phase);
    if (!baked) return 1;
    const rt::ProbeData blend = baked->probes();
    const std::vector<oc::OcclusionRecord> boxes = box_records(*tracer, baked->data, 256);
    rt::ProbeData box = blend;
    box.occlusion = boxes;
    box.occlusion_model = oc::OcclusionModel::kBox;
    std::vector<std::vector<PointQuery>> classes;
    for (float o : offsets) classes.push_back(free_points(o));
    classes.push_back(box_corners());
    rt::NeighborList list;
    for (std::size_t vi = 0; vi < std::size(kPointVariants); ++vi) {
      const PointVariant& v = kPointVariants[vi];
      const rt::ProbeData& pd = v.box ? box : blend;
      std::printf("| %s, phase %.2g %.2g %.2g | %s | %d |", c.name.c_str(), double(phase.x), double(phase.y), double(phase.z),
                  v.name, bytes_per_probe(v.visibility));
      std::size_t fallbacks = 0, queries = 0;
      for (std::size_t ci = 0; ci < classes.size(); ++ci) {
        const auto& cls = classes[ci];
        double sum = 0.0, worst = 0.0;
        for (const PointQuery& q : cls) {
          list.clear();
          rt::nearest_probes_linear(pd.positions, 0, q.p, list);
          double e = 0.0;
          if (q.corner) {  // one blend per corner (the atlas texel), read at any normal
            const rt::ProbeWeights w = point_weights(*baked, pd, list.items(), q, q.orientation, v);
            fallbacks += w.fallback;
            ++queries;
            const oc::Sh3Rgb sh = rt::blend_probes(pd, w);
            for (const glm::vec3& n : kAxes) e = std::max(e, double(oc::luminance(rt::irradiance(sh, n))));
          } else {  // World::irradiance(p, n): orientation n
            for (const glm::vec3& n : kAxes) {
              const rt::ProbeWeights w = point_weights(*baked, pd, list.items(), q, n, v);
              fallbacks += w.fallback;
              ++queries;
              e = std::max(e, double(oc::luminance(probe_irradiance(pd, w, n))));
            }
          }
          sum += e / lit;
          worst = std::max(worst, e / lit);
        }
        const double mean = sum / double(std::max<std::size_t>(cls.size(), 1));
        std::printf(" %.4f / %.3f |", mean, worst);
        summary.mean[vi][ci] += mean / static_cast<double>(std::size(phases));
        summary.max[vi][ci] = std::max(summary.max[vi][ci], worst);
      }
      std::printf(" %zu / %zu |\n", fallbacks, queries);
    }
    }
  }
  std::printf("\nOver the %zu phases (mean of the means / largest maximum):\n\n| scene | visibility | bytes / probe |",
              std::size(phases));
  for (float o : offsets) std::printf(" %.0f cm |", double(100.0f * o));
  std::printf(" box corners |\n|---|---|---|");
  for (std::size_t i = 0; i < kClasses; ++i) std::printf("---|");
  std::printf("\n");
  for (const Summary& sm : summaries) {
    for (std::size_t vi = 0; vi < std::size(kPointVariants); ++vi) {
      std::printf("| %s | %s | %d |", sm.scene.c_str(), kPointVariants[vi].name, bytes_per_probe(kPointVariants[vi].visibility));
      for (std::size_t ci = 0; ci < kClasses; ++ci) std::printf(" %.4f / %.3f |", sm.mean[vi][ci], sm.max[vi][ci]);
      std::printf("\n");
    }
  }
  return 0;
}

// The static lookup against leaks (spec/lighting.md 9): surface points on the 0.5 m lattice of
// every inner face of the sealed rooms, each with its inward normal n, lit as the renderers light
// probe-lit static geometry (the plain blend with occlusion, orientation n) with the probes
// interpolated at q = p + b n for biases b from 0.05 to 0.6 spacings, the occlusion test taken at
// q itself or from p + 0.6 n (the renderers since issue 23), over the 5 grid phases of --points.
// Truth black.
int run_static_study(unsigned threads) {
  const bk::Sky sky = bk::Sky::uniform(glm::vec3(kSky));
  const double lit = oc::kPi * kSky;
  const float biases[] = {0.05f, 0.1f, 0.15f, 0.2f, 0.3f, 0.45f, 0.6f};
  const glm::vec3 phases[] = {{0, 0, 0}, {0.1f, 0.1f, 0.1f}, {0.25f, 0.25f, 0.25f}, {0.5f, 0.5f, 0.5f}, {0.1f, 0.4f, 0.3f}};
  std::printf("Static lookups on the inner faces of the sealed rooms (truth black; baker::bake at %.0f m spacing, 256 "
              "rays): E / (pi sky) of the plain blend with occlusion, the probes interpolated at p + b n, mean over the "
              "phases of the mean over the points / the largest, by bias b in spacings.\n\n| scene | occlusion test |",
              double(kSpacing));
  for (float b : biases) std::printf(" b = %.2f |", double(b));
  std::printf("\n|---|---|");
  for (std::size_t i = 0; i < std::size(biases); ++i) std::printf("---|");
  std::printf("\n");
  // The faces' lattice points with their inward normals.
  std::vector<std::pair<glm::vec3, glm::vec3>> pts;
  for (int i = 0; i < 12; ++i)
    for (int k = 0; k < 12; ++k) {
      const float a = -2.75f + 0.5f * static_cast<float>(i), c = -2.75f + 0.5f * static_cast<float>(k);
      pts.push_back({{a, 0.0f, c}, {0, 1, 0}});
      pts.push_back({{a, kRoomY, c}, {0, -1, 0}});
    }
  for (int i = 0; i < 12; ++i)
    for (int k = 0; k < 8; ++k) {
      const float a = -2.75f + 0.5f * static_cast<float>(i), y = 0.25f + 0.5f * static_cast<float>(k);
      pts.push_back({{-kRoomX, y, a}, {1, 0, 0}});
      pts.push_back({{kRoomX, y, a}, {-1, 0, 0}});
      pts.push_back({{a, y, -kRoomZ}, {0, 0, 1}});
      pts.push_back({{a, y, kRoomZ}, {0, 0, -1}});
    }
  for (const Case& c : make_cases()) {
    if (!c.sealed) continue;
    auto tracer = bk::Tracer::create(c.scene, sky);
    if (!tracer) return 1;
    std::vector<Baked> keep;
    keep.reserve(std::size(phases));
    for (const glm::vec3& phase : phases) {
      auto baked = bake_case(c.scene, *tracer, sky, threads, 256, 1, phase);
      if (!baked) return 1;
      keep.push_back(std::move(*baked));
    }
    // Tested at the interpolation point itself, or from `from` spacings off the surface.
    for (const float from : {0.0f, 0.6f}) {
      std::vector<double> mean(std::size(biases), 0.0), worst(std::size(biases), 0.0);
      for (const Baked& baked : keep) {
        const rt::ProbeData pd = baked.probes();
        rt::NeighborList list;
        for (std::size_t bi = 0; bi < std::size(biases); ++bi) {
          double sum = 0.0;
          for (const auto& [p, n] : pts) {
            const glm::vec3 q = p + biases[bi] * kSpacing * n;
            list.clear();
            rt::nearest_probes_linear(pd.positions, 0, q, list);
            rt::WeightOptions opt;
            opt.visible_group = false;  // the renderers' static lookup
            if (from > 0.0f) opt.visibility_from = p + from * kSpacing * n;
            const rt::ProbeWeights w = rt::probe_weights(pd, list.items(), q, n, opt);
            const double e = oc::luminance(probe_irradiance(pd, w, n)) / lit;
            sum += e;
            worst[bi] = std::max(worst[bi], e);
          }
          mean[bi] += sum / static_cast<double>(pts.size()) / static_cast<double>(std::size(phases));
        }
      }
      if (from > 0.0f) {
        std::printf("| %s | from p + %.1f n |", c.name.c_str(), double(from));
      } else {
        std::printf("| %s | at q |", c.name.c_str());
      }
      for (std::size_t bi = 0; bi < std::size(biases); ++bi) std::printf(" %.4f / %.3f |", mean[bi], worst[bi]);
      std::printf("\n");
    }
  }
  return 0;
}

// The window room's crate (tests/quality, DynamicCrateInTheWindowRoom: 0.6 m at [1.6, 0, -0.3]):
// the light field at its 8 atlas corners against the path tracer (Tracer::irradiance, 8192
// paths, at each corner for the 6 axis normals, the floor's own -Y left out), for the bake
// without and with the near-surface moves and the corner query plain, with the visible group,
// and with the test from the box centre (the runtime). Mean relative error per corner.
int run_crate_study() {
  const bk::Sky sky = bk::Sky::uniform(glm::vec3(kSky));
  Case c = std::move(make_cases()[2]);
  auto tracer = bk::Tracer::create(c.scene, sky);
  if (!tracer) return 1;
  const glm::vec3 lo(1.6f, 0.0f, -0.3f), centre = lo + glm::vec3(0.3f);
  std::vector<glm::vec3> corners;
  corners.reserve(8);
  for (int k = 0; k < 8; ++k) corners.push_back(lo + 0.6f * glm::vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
  std::vector<double> ref(48, -1.0);
  for (int k = 0; k < 8; ++k) {
    for (int a = 0; a < 6; ++a) {
      if (corners[k].y < 1e-3f && a == 3) continue;
      ref[k * 6 + a] = oc::luminance(tracer->irradiance(corners[k] + 1e-3f * kAxes[a], kAxes[a], 8192, kBounces,
                                                         bk::stream_id(kSeed, kPhaseReference, k * 6 + a)));
    }
  }
  std::printf("Crate corners in the window room against the path tracer: mean relative error over the 6 normals per "
              "corner (bit order x, y, z), and over all.\n\n| bake | corner query | corners 0-7 | all | mean E ours / "
              "reference |\n|---|---|---|---|---|\n");
  const char* queries[] = {"plain", "visible group", "visible group, tested from the centre (runtime)"};
  for (float near : {0.0f, 0.25f}) {
    auto baked = bake_case(c.scene, *tracer, sky, 1, 256, 1, glm::vec3(0.0f), near);
    if (!baked) return 1;
    const rt::ProbeData pd = baked->probes();
    for (int mode = 0; mode < 3; ++mode) {
      rt::WeightOptions opt;
      opt.visible_group = mode >= 1;
      if (mode == 2) opt.visibility_from = centre;
      double all = 0.0, sum_o = 0.0, sum_r = 0.0;
      int n = 0;
      std::string cells;
      for (int k = 0; k < 8; ++k) {
        rt::NeighborList list;
        rt::nearest_probes_linear(pd.positions, 0, corners[k], list);
        const rt::ProbeWeights w = rt::probe_weights(pd, list.items(), corners[k], glm::normalize(corners[k] - centre), opt);
        const oc::Sh3Rgb sh = rt::blend_probes(pd, w);
        double ce = 0.0;
        int cn = 0;
        for (int a = 0; a < 6; ++a) {
          if (ref[k * 6 + a] < 0.0) continue;
          const double e = oc::luminance(rt::irradiance(sh, kAxes[a]));
          ce += std::abs(e - ref[k * 6 + a]) / std::max(ref[k * 6 + a], 0.01 * oc::kPi);
          sum_o += e;
          sum_r += ref[k * 6 + a];
          ++cn;
        }
        all += ce;
        n += cn;
        char buf[16];
        std::snprintf(buf, sizeof buf, "%s%.2f", k ? " " : "", ce / cn);
        cells += buf;
      }
      std::printf("| %s | %s | %s | %.2f | %.4f / %.4f |\n", near > 0.0f ? "near-surface moves" : "no near-surface moves",
                  queries[mode], cells.c_str(), all / n, sum_o / n, sum_r / n);
    }
  }
  return 0;
}

// ---- per-sample cost ----------------------------------------------------------------------

struct BenchCase {
  Case c;
  std::optional<bk::Tracer> tracer;
  std::optional<Baked> baked;
  std::vector<SurfacePoint> pts;
  std::vector<std::vector<rt::ProbeNeighbor>> neighbors;
};

/// The window room, baked small (64 rays, 1 thread); neighbours precomputed so that the timings
/// hold only the weights, the blend and the irradiance.
BenchCase& bench_case() {
  // Built in place: the tracer keeps a reference to the scene, which must not move.
  static BenchCase b;
  static const bool ready = [] {
    b.c = std::move(make_cases()[2]);
    const bk::Sky sky = bk::Sky::uniform(glm::vec3(kSky));
    auto tr = bk::Tracer::create(b.c.scene, sky);
    if (!tr) return false;
    b.tracer.emplace(std::move(*tr));
    b.baked = bake_case(b.c.scene, *b.tracer, sky, 1, 64, 256);
    if (!b.baked) return false;
    b.pts = surface_points(b.c);
    const rt::ProbeData pd = b.baked->probes();
    rt::NeighborList list;
    for (const auto& p : b.pts) {
      list.clear();
      rt::nearest_probes_linear(pd.positions, 0, p.p, list);
      b.neighbors.emplace_back(list.items().begin(), list.items().end());
    }
    return true;
  }();
  (void)ready;
  return b;
}

// Both benchmarks time visibility kV and no occlusion over the same points in the same
// iteration; x_none = time(kV) / time(none). BM_Weights: the weights alone (where the visibility
// term is); BM_Sample: weights + blend + irradiance (a blend skips probes of weight 0, so a term
// that zeroes probes can make the whole sample cheaper than none).
template <Visibility kV, bool kFull>
void BM_Visibility(benchmark::State& state) {
  BenchCase& bc = bench_case();
  if (!bc.baked) {
    state.SkipWithError("could not bake the benchmark scene");
    return;
  }
  const rt::ProbeData pd = bc.baked->probes();
  auto run = [&](Visibility v, glm::vec3& acc) {
    for (std::size_t i = 0; i < bc.pts.size(); ++i) {
      const rt::ProbeWeights w = weights(*bc.baked, pd, bc.neighbors[i], bc.pts[i].p, bc.pts[i].n, v, false);
      if (kFull) {
        acc += probe_irradiance(pd, w, bc.pts[i].n);
      } else {
        acc.x += w.items[0].weight;
      }
    }
  };
  double t_v = 0.0, t_none = 0.0;
  std::uint64_t n = 0;
  for (auto _ : state) {
    glm::vec3 acc(0.0f);
    auto t = Clock::now();
    run(kV, acc);
    t_v += seconds_since(t);
    t = Clock::now();
    run(Visibility::kNone, acc);
    t_none += seconds_since(t);
    n += bc.pts.size();
    benchmark::DoNotOptimize(acc);
  }
  state.counters["ns_per_sample"] = t_v / double(n) * 1e9;
  state.counters["x_none"] = t_v / t_none;
  state.counters["bytes_per_probe"] = bytes_per_probe(kV);
}
#define OVERCAST_VISIBILITY_BENCH(kind, label)                                                                      \
  BENCHMARK(BM_Visibility<Visibility::kind, false>)->Name("BM_Weights/" label)->Unit(benchmark::kMicrosecond)->UseRealTime(); \
  BENCHMARK(BM_Visibility<Visibility::kind, true>)->Name("BM_Sample/" label)->Unit(benchmark::kMicrosecond)->UseRealTime()
OVERCAST_VISIBILITY_BENCH(kNone, "none");
OVERCAST_VISIBILITY_BENCH(kOurs, "ours");
OVERCAST_VISIBILITY_BENCH(kChebyshev, "chebyshev");
OVERCAST_VISIBILITY_BENCH(kChebyshevDdgi, "chebyshev_ddgi");

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t paths = 4096;
  unsigned threads = 1;
  std::uint32_t cheb_rays = kChebyshevRays;
  bool study = false, points = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--study") == 0) study = true;
    if (std::strcmp(argv[i], "--points") == 0) points = true;
    if (std::strcmp(argv[i], "--paths") == 0 && i + 1 < argc) paths = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--cheb-rays") == 0 && i + 1 < argc) cheb_rays = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = overcast::bench::arg_u32(argv[++i]);
  }
  if (points) return run_point_study(threads, std::max(cheb_rays, 1u));
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--crate") == 0) return run_crate_study();
    if (std::strcmp(argv[i], "--static") == 0) return run_static_study(threads);
  }
  if (study) return run_study(std::max(paths, 1u), threads, std::max(cheb_rays, 1u));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
