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
// Deterministic: fixed bake seed, per-point and per-probe random streams (baker::stream_id).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "chebyshev_visibility.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>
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

std::optional<Baked> bake_case(const bk::Scene& scene, const bk::Tracer& tracer, const bk::Sky& sky, unsigned threads,
                               std::uint32_t rays, std::uint32_t cheb_rays) {
  bk::BakeSettings s;
  s.spacing = kSpacing;
  s.rays = rays;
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
/// lights static geometry (spec/lighting.md 9, render::ProbeField::radiance); otherwise at the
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
rt::ProbeWeights weights(const Baked& b, const rt::ProbeData& pd, std::span<const rt::ProbeNeighbor> neighbors,
                         const glm::vec3& q, const glm::vec3& n, Visibility v) {
  if (v == Visibility::kNone || v == Visibility::kOurs) return rt::probe_weights(pd, neighbors, q, n, {v == Visibility::kOurs});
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
        const rt::ProbeWeights w = weights(*baked, pd, list.items(), q, pts[i].n, var.visibility);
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
      const rt::ProbeWeights w = weights(*bc.baked, pd, bc.neighbors[i], bc.pts[i].p, bc.pts[i].n, v);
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
  bool study = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--study") == 0) study = true;
    if (std::strcmp(argv[i], "--paths") == 0 && i + 1 < argc) paths = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--cheb-rays") == 0 && i + 1 < argc) cheb_rays = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = overcast::bench::arg_u32(argv[++i]);
  }
  if (study) return run_study(std::max(paths, 1u), threads, std::max(cheb_rays, 1u));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
