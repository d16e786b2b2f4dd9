// Time to quality (issue 27): how long a bake takes to reach a given error against a converged
// reference, rather than how many rays a second it casts.
//
//   bench_time_to_quality --study   for each scene, bakes with baker::bake at several --rays (each
//       configuration below), and compares the baked probes and vertices with a reference bake of
//       the same points: 16384 rays and 8 bounces at each point (the baked irradiance, not a render).
//         probes    the valid probes' deringed SH (BakeData::authoring_sh) read as irradiance along the
//                   6 axes, against Tracer::trace_probe at the probe's baked position, deringed the
//                   same way (codec::sh3_dering);
//         vertices  each vertex's traced irradiance at its normal (keep_vertex_rgb), against
//                   Tracer::trace_surface at the point the bake traced it from (vertex_sample),
//                   read at the normal through SH3 as the bake reads it.
//       Error = the mean over points of |E - E_ref| / max(E_ref, 5% of the mean E_ref) (luminance;
//       a probe's E summed over its 6 axes): each point's relative error, so a dim room counts as
//       much as the sunny ground beside it. Up to 64 valid probes and 128 vertices a scene (in the
//       window room, those inside it), evenly strided; the reference of a point is traced once and
//       kept for every bake whose point is the same.
//       Prints the curve (seconds of the whole bake, errors) and, per configuration, the bake
//       seconds at which the worse of the two errors reaches 10%, 5% and 2% (interpolated in log-log
//       between the bracketing --rays; "-" when no bake of the sweep gets there).
//       [--threads N]   bake and reference threads (default: every hardware thread)
//       [--scenes a,b]  window, panel, sunroom, demo, city (default: all but sunroom)
//       [--max-rays N]  largest --rays of the sweep (default 1024)
//       [--reference-rays N]  rays of each reference point (default 16384)
// Deterministic (fixed seeds, per-point streams); only the seconds vary from run to run.
#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/scenes/city.hpp>

#include "../tests/baker/scene_builders.hpp"
#include "demo_scene.hpp"

namespace bk = overcast::baker;
namespace oc = overcast::codec;

namespace {

std::uint32_t g_reference_rays = 16384;  // --reference-rays
constexpr std::uint32_t kReferenceBounces = 8;
constexpr std::uint32_t kPhaseReference = 127;  // stream phase of this benchmark's reference
constexpr std::size_t kProbeSamples = 64;
constexpr std::size_t kVertexSamples = 128;
constexpr double kFloor = 0.05;  // relative errors divide by max(E_ref, 5% of the scene's mean E_ref)

struct StudyScene {
  std::string name;
  bk::Scene scene;
  bk::Sky sky = bk::Sky::uniform(glm::vec3(1.0f));
  bk::BakeSettings settings;  ///< everything but rays, bounces and threads
  /// Only probes and vertex sample points inside this box are measured (none: all).
  std::optional<std::pair<glm::vec3, glm::vec3>> region;
};

/// The quality suite's room with a 2 x 1.5 m window (20 cm walls, faces in 0.5 m quads) on open
/// ground, under a uniform sky: the room is lit through its window alone.
StudyScene window_room() {
  StudyScene s{"window", {}, bk::Sky::uniform(glm::vec3(1.0f)), {}, std::nullopt};
  bk::MeshInstance m;
  const float X = 3, Y = 4, Z = 3, t = 0.2f, cell = 0.5f;
  auto box = [&](glm::vec3 lo, glm::vec3 hi) { overcast::test::append_split_box(m, lo, hi, cell); };
  box({-8, -0.4f, -8}, {8, -0.2f, 8});
  box({-X - t, -t, -Z - t}, {X + t, 0, Z + t});
  box({-X - t, Y, -Z - t}, {X + t, Y + t, Z + t});
  box({-X - t, 0, -Z - t}, {-X, Y, Z + t});
  box({-X, 0, -Z - t}, {X, Y, -Z});
  box({-X, 0, Z}, {X, Y, Z + t});
  box({X, 0, -Z - t}, {X + t, 1, Z + t});  // +X wall around a window y 1..2.5, z -1..1
  box({X, 2.5f, -Z - t}, {X + t, Y, Z + t});
  box({X, 1, -Z - t}, {X + t, 2.5f, -1});
  box({X, 1, 1}, {X + t, 2.5f, Z + t});
  m.albedo_factor = glm::vec3(0.5f);
  s.scene.meshes.push_back(std::move(m));
  s.settings.spacing = 1.0f;
  s.settings.bounds = std::make_pair(glm::vec3(-X - 1, -0.5f, -Z - 1), glm::vec3(X + 1, Y + 1, Z + 1));
  s.region = std::make_pair(glm::vec3(-X, 0, -Z), glm::vec3(X, Y, Z));  // the room's interior
  return s;
}

/// A closed 4 x 3 x 4 m box (20 cm walls in 0.5 m quads) lit only by a 0.8 x 0.8 m emissive panel
/// under its ceiling: every ray that reaches the light is one that finds a small target.
StudyScene panel_box() {
  StudyScene s{"panel", {}, bk::Sky::uniform(glm::vec3(0.0f)), {}, std::nullopt};
  bk::MeshInstance room;
  const float X = 2, Y = 3, Z = 2, t = 0.2f, cell = 0.5f;
  auto box = [&](glm::vec3 lo, glm::vec3 hi) { overcast::test::append_split_box(room, lo, hi, cell); };
  box({-X - t, -t, -Z - t}, {X + t, 0, Z + t});
  box({-X - t, Y, -Z - t}, {X + t, Y + t, Z + t});
  box({-X - t, 0, -Z - t}, {-X, Y, Z + t});
  box({X, 0, -Z - t}, {X + t, Y, Z + t});
  box({-X, 0, -Z - t}, {X, Y, -Z});
  box({-X, 0, Z}, {X, Y, Z + t});
  room.albedo_factor = glm::vec3(0.5f);
  s.scene.meshes.push_back(std::move(room));
  bk::MeshInstance panel;
  const float h = 0.4f, y = Y - 0.01f;
  panel.positions = {{-h, y, -h}, {h, y, -h}, {h, y, h}, {-h, y, h}};
  panel.normals.assign(4, glm::vec3(0, -1, 0));
  panel.indices = {0, 1, 2, 0, 2, 3};
  panel.albedo_factor = glm::vec3(0.5f);
  panel.emissive_factor = glm::vec3(10.0f);
  panel.gltf_node = panel.gltf_mesh = 1;
  s.scene.meshes.push_back(std::move(panel));
  s.settings.spacing = 1.0f;
  s.settings.bounds = std::make_pair(glm::vec3(-X, 0, -Z), glm::vec3(X, Y, Z));
  s.settings.light_sources = bk::LightSources::kLights;
  return s;
}

/// The window room under a sunny environment map (256 x 128): a 1-texel sun of radiance 3000
/// 35 degrees up towards +X, so it shines through the window onto the floor, over a sky of 0.3
/// above the horizon and black below (there is ground).
StudyScene sun_room() {
  StudyScene s = window_room();
  s.name = "sunroom";
  constexpr std::size_t kW = 256, kH = 128;
  std::vector<glm::vec3> t(kW * kH, glm::vec3(0.0f));
  for (std::size_t y = 0; y < kH / 2; ++y)
    for (std::size_t x = 0; x < kW; ++x) t[y * kW + x] = glm::vec3(0.3f, 0.35f, 0.45f);
  t[39 * kW + 192] = glm::vec3(3000.0f, 2800.0f, 2500.0f);  // u = 0.75: +X; v = 55/180
  s.sky = bk::Sky::environment(static_cast<int>(kW), static_cast<int>(kH), std::move(t));
  return s;
}

StudyScene demo_scene() {
  StudyScene s{"demo", overcast::tools::make_demo_scene().scene, bk::Sky::uniform(glm::vec3(1.0f)),
               overcast::tools::demo_bake_settings(), std::nullopt};
  return s;
}

/// The city district (2 x 2 blocks, seed 1) at 2 m spacing.
StudyScene city_scene() {
  overcast::scenes::CityOptions o;
  o.blocks_x = o.blocks_z = 2;
  StudyScene s{"city", overcast::scenes::city(o), bk::Sky::uniform(glm::vec3(1.0f)), {}, std::nullopt};
  s.settings.spacing = 2.0f;
  return s;
}

std::uint32_t g_cache_paths = 0;  // --cache-paths (0: the default)
float g_cache_cell = 0.0f;        // --cache-cell, metres (0: the default)

/// One way of baking: the sweep's bakes all use it, with their own --rays.
struct Config {
  std::string name;
  std::uint32_t bounces = bk::kDefaultBounces;
  bool sample_sky = true;  ///< false: an environment sky left to the paths (BakeSettings::sample_sky)
  bool bounce_cache = true;  ///< BakeSettings::bounce_cache
  std::string id;            ///< what --configs names it by
};

/// The reference of one point, traced once (keyed by its exact coordinates and normal).
using PointKey = std::tuple<float, float, float, float, float, float>;

class References {
 public:
  References(const bk::Tracer& tracer, unsigned threads) : tracer_(tracer), threads_(threads) {}
  /// Irradiance luminance along the 6 axes of a probe at p (deringed SH, as the bake stores it).
  std::vector<std::array<double, 6>> probes(const std::vector<glm::vec3>& points) {
    std::vector<std::array<double, 6>> out(points.size());
    run(points.size(), [&](std::size_t i) {
      const PointKey key{points[i].x, points[i].y, points[i].z, 0.0f, 0.0f, 0.0f};
      if (auto it = probe_cache_.find(key); it != probe_cache_.end()) {
        out[i] = it->second;
        return false;
      }
      const bk::ProbeTrace t = tracer_.trace_probe(points[i], g_reference_rays, kReferenceBounces,
                                                   bk::stream_id(1, kPhaseReference, hash(key)));
      out[i] = axes(oc::sh3_dering(t.radiance));
      return true;
    });
    for (std::size_t i = 0; i < points.size(); ++i)
      probe_cache_.emplace(PointKey{points[i].x, points[i].y, points[i].z, 0.0f, 0.0f, 0.0f}, out[i]);
    return out;
  }
  /// Irradiance luminance at n of a surface point traced from p.
  std::vector<double> surfaces(const std::vector<glm::vec3>& points, const std::vector<glm::vec3>& normals) {
    std::vector<double> out(points.size());
    auto key_of = [&](std::size_t i) {
      return PointKey{points[i].x, points[i].y, points[i].z, normals[i].x, normals[i].y, normals[i].z};
    };
    run(points.size(), [&](std::size_t i) {
      const PointKey key = key_of(i);
      if (auto it = surface_cache_.find(key); it != surface_cache_.end()) {
        out[i] = it->second;
        return false;
      }
      const oc::Sh3Rgb sh = tracer_.trace_surface(points[i], normals[i], g_reference_rays, kReferenceBounces,
                                                  bk::stream_id(1, kPhaseReference, hash(key)));
      out[i] = std::max(0.0, static_cast<double>(oc::luminance(oc::sh3_irradiance(sh, normals[i]))));
      return true;
    });
    for (std::size_t i = 0; i < points.size(); ++i) surface_cache_.emplace(key_of(i), out[i]);
    return out;
  }
  static std::array<double, 6> axes(const oc::Sh3Rgb& sh) {
    std::array<double, 6> e{};
    for (int k = 0; k < 6; ++k) {
      glm::vec3 n(0.0f);
      n[k / 2] = (k & 1) ? -1.0f : 1.0f;
      e[static_cast<std::size_t>(k)] = std::max(0.0, static_cast<double>(oc::luminance(oc::sh3_irradiance(sh, n))));
    }
    return e;
  }
  double seconds = 0.0;

 private:
  static std::uint64_t hash(const PointKey& k) {
    std::uint64_t h = 1469598103934665603ull;
    const float v[6] = {std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k), std::get<4>(k), std::get<5>(k)};
    for (float f : v) {
      std::uint32_t b = 0;
      std::memcpy(&b, &f, sizeof b);
      h = (h ^ b) * 1099511628211ull;
    }
    return h;
  }
  // Runs f(i) for every i on threads_ threads; f returns whether it traced.
  template <class F>
  void run(std::size_t n, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads_; ++t)
      pool.emplace_back([&] {
        for (std::size_t i = next++; i < n; i = next++) f(i);
      });
    for (auto& th : pool) th.join();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const bk::Tracer& tracer_;
  unsigned threads_;
  std::map<PointKey, std::array<double, 6>> probe_cache_;
  std::map<PointKey, double> surface_cache_;
};

struct CurvePoint {
  std::uint32_t rays = 0;
  double seconds = 0, probe_error = 0, vertex_error = 0;
  std::uint64_t rays_traced = 0;
  double worst() const { return std::max(probe_error, vertex_error); }
};

/// The mean over points of |E - E_ref| / max(E_ref, 5% of the mean E_ref): every point's relative
/// error, with a floor so the darkest corners (truth near 0) do not decide it alone.
double mean_relative(const std::vector<double>& diff, const std::vector<double>& ref) {
  if (ref.empty()) return 0.0;
  double mean_ref = 0;
  for (double r : ref) mean_ref += r;
  mean_ref /= static_cast<double>(ref.size());
  double sum = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) sum += diff[i] / std::max(ref[i], kFloor * mean_ref);
  return sum / static_cast<double>(ref.size());
}

/// Bakes `s` with `config` at `rays` and measures both errors against the references.
std::optional<CurvePoint> measure(const StudyScene& s, const Config& config, std::uint32_t rays, unsigned threads,
                                  References& refs) {
  bk::BakeSettings settings = s.settings;
  settings.rays = rays;
  settings.bounces = config.bounces;
  settings.sample_sky = config.sample_sky;
  settings.bounce_cache = config.bounce_cache;
  if (g_cache_paths > 0) settings.bounce_cache_paths = g_cache_paths;
  if (g_cache_cell > 0.0f) settings.bounce_cache_cell = g_cache_cell;
  settings.threads = threads;
  settings.keep_authoring = true;
  settings.keep_vertex_rgb = true;
  auto out = bk::bake(s.scene, s.sky, settings);
  if (!out) {
    std::fprintf(stderr, "%s: bake failed: %s\n", s.name.c_str(), out.error().message.c_str());
    return std::nullopt;
  }
  const overcast::format::BakeData& d = out->data;
  CurvePoint c;
  c.rays = rays;
  c.seconds = out->report.seconds;
  c.rays_traced = out->report.rays_traced;
  auto inside = [&](const glm::vec3& p) {
    return !s.region || (glm::all(glm::greaterThanEqual(p, s.region->first)) && glm::all(glm::lessThanEqual(p, s.region->second)));
  };
  // Probes: every valid one in the region, evenly strided down to kProbeSamples.
  std::vector<std::size_t> valid;
  for (std::size_t i = 0; i < d.probes.size(); ++i) {
    const glm::vec3 p(d.probes[i].position[0], d.probes[i].position[1], d.probes[i].position[2]);
    if ((d.probes[i].flags & overcast::format::kProbeValid) && inside(p)) valid.push_back(i);
  }
  std::vector<glm::vec3> pos;
  std::vector<std::array<double, 6>> baked_probe;
  const std::size_t np = std::min(valid.size(), kProbeSamples);
  for (std::size_t k = 0; k < np; ++k) {
    const std::size_t i = valid[k * valid.size() / np];
    pos.emplace_back(d.probes[i].position[0], d.probes[i].position[1], d.probes[i].position[2]);
    baked_probe.push_back(References::axes(d.authoring_sh[i]));
  }
  const auto ref = refs.probes(pos);
  std::vector<double> num(np, 0.0), den(np, 0.0);
  for (std::size_t k = 0; k < np; ++k)
    for (std::size_t a = 0; a < 6; ++a) {
      num[k] += std::abs(baked_probe[k][a] - ref[k][a]);
      den[k] += ref[k][a];
    }
  c.probe_error = mean_relative(num, den);
  // Vertices: evenly strided over the baked vertices traced in the region, each with its normal
  // (the file's meshes are sorted by streaming cell: each entry names its scene mesh).
  std::map<std::array<std::uint32_t, 4>, std::size_t> scene_mesh;
  for (std::size_t m = 0; m < s.scene.meshes.size(); ++m) {
    const bk::MeshInstance& mi = s.scene.meshes[m];
    scene_mesh.emplace(std::array<std::uint32_t, 4>{mi.gltf_node, mi.gltf_mesh, mi.gltf_primitive, mi.gltf_instance}, m);
  }
  std::vector<glm::vec3> normals_all(d.vertices.size(), glm::vec3(0.0f));
  for (const overcast::format::MeshEntry& e : d.meshes) {
    const auto it = scene_mesh.find({e.gltf_node, e.gltf_mesh, e.gltf_primitive, e.gltf_instance});
    if (it == scene_mesh.end()) continue;
    const bk::MeshInstance& mi = s.scene.meshes[it->second];
    for (std::uint32_t v = 0; v < e.vertex_count && v < mi.normals.size(); ++v)
      normals_all[e.first_vertex + v] = glm::normalize(mi.normals[v]);
  }
  std::vector<std::size_t> in_region;
  for (std::size_t i = 0; i < std::min({out->vertex_sample.size(), out->vertex_rgb.size(), normals_all.size()}); ++i)
    if (inside(out->vertex_sample[i]) && glm::dot(normals_all[i], normals_all[i]) > 0.5f) in_region.push_back(i);
  const std::size_t nv = std::min(in_region.size(), kVertexSamples);
  std::vector<glm::vec3> vp, vn;
  std::vector<double> baked;
  for (std::size_t k = 0; k < nv; ++k) {
    const std::size_t i = in_region[k * in_region.size() / nv];
    vp.push_back(out->vertex_sample[i]);
    vn.push_back(normals_all[i]);
    baked.push_back(static_cast<double>(oc::luminance(out->vertex_rgb[i])));
  }
  const auto vref = refs.surfaces(vp, vn);
  num.assign(nv, 0.0);
  for (std::size_t k = 0; k < nv; ++k) num[k] = std::abs(baked[k] - vref[k]);
  c.vertex_error = mean_relative(num, vref);
  return c;
}

/// Bake seconds at which the curve's worse error first reaches `target` (log-log between the
/// bracketing points), or a negative value when no point of the sweep gets there.
double seconds_to(const std::vector<CurvePoint>& curve, double target) {
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (curve[i].worst() > target) continue;
    if (i == 0) return curve[0].seconds;
    const CurvePoint &a = curve[i - 1], &b = curve[i];
    const double la = std::log(a.worst()), lb = std::log(b.worst()), lt = std::log(target);
    const double f = la > lb ? (la - lt) / (la - lb) : 1.0;
    return std::exp(std::log(a.seconds) + f * (std::log(b.seconds) - std::log(a.seconds)));
  }
  return -1.0;
}

std::string fmt_seconds(double s) {
  if (s < 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", s);
  return b;
}

struct StudyArgs {
  unsigned threads = 0;
  std::vector<std::string> scenes{"window", "panel", "demo", "city"};
  std::uint32_t max_rays = 1024;
  std::vector<std::string> configs{"3", "paths", "cache"};
};
StudyArgs g_args;

int run_study() {
  const unsigned threads = g_args.threads > 0 ? g_args.threads : std::max(1u, std::thread::hardware_concurrency());
  // Before: 3 bounces, every path to its end. Now (the default): 16, the first 3 for certain,
  // the rest by Russian roulette (spec/lighting.md 12.2).
  // The bounce cache (spec/lighting.md 12.5) is the default since; "paths" is the bake before it.
  std::vector<Config> configs;
  for (const Config& c : {Config{"3 bounces, paths (issue 27 opened)", 3, true, false, "3"},
                          Config{"16 bounces, paths (before)", bk::kDefaultBounces, true, false, "paths"},
                          Config{"16 bounces, bounce cache (default)", bk::kDefaultBounces, true, true, "cache"}}) {
    if (std::find(g_args.configs.begin(), g_args.configs.end(), c.id) != g_args.configs.end()) configs.push_back(c);
  }
  std::printf("| scene | bake | --rays | bake s | rays traced | probe error | vertex error |\n|---|---|---|---|---|---|---|\n");
  std::ostringstream summary;
  summary << "\n| scene | bake | s to 10% | s to 5% | s to 2% |\n|---|---|---|---|---|\n";
  for (const std::string& name : g_args.scenes) {
    StudyScene s = name == "window"  ? window_room()
                   : name == "panel" ? panel_box()
                   : name == "sunroom" ? sun_room()
                   : name == "demo"  ? demo_scene()
                   : name == "city"  ? city_scene()
                                     : StudyScene{};
    if (s.name.empty()) {
      std::fprintf(stderr, "unknown scene '%s' (window, panel, sunroom, demo, city)\n", name.c_str());
      return 2;
    }
    auto sources = bk::resolve_light_sources(s.settings.light_sources, s.scene);
    if (!sources) {
      std::fprintf(stderr, "%s: %s\n", s.name.c_str(), sources.error().message.c_str());
      return 1;
    }
    auto tracer = bk::Tracer::create(s.scene, s.sky, *sources);
    if (!tracer) {
      std::fprintf(stderr, "%s: %s\n", s.name.c_str(), tracer.error().message.c_str());
      return 1;
    }
    References refs(*tracer, threads);
    std::vector<Config> these = configs;
    if (s.sky.kind() == bk::Sky::Kind::kEnvironment &&
        std::find(g_args.configs.begin(), g_args.configs.end(), "nosky") != g_args.configs.end()) {
      these.push_back({"16 bounces, sky left to the paths", bk::kDefaultBounces, false, true, "nosky"});
    }
    for (const Config& config : these) {
      std::vector<CurvePoint> curve;
      for (std::uint32_t rays = 32; rays <= g_args.max_rays; rays *= 2) {
        auto c = measure(s, config, rays, threads, refs);
        if (!c) return 1;
        curve.push_back(*c);
        std::printf("| %s | %s | %u | %.2f | %llu | %.4f | %.4f |\n", s.name.c_str(), config.name.c_str(), rays,
                    c->seconds, static_cast<unsigned long long>(c->rays_traced), c->probe_error, c->vertex_error);
        std::fflush(stdout);
      }
      summary << "| " << s.name << " | " << config.name << " | " << fmt_seconds(seconds_to(curve, 0.10)) << " | "
              << fmt_seconds(seconds_to(curve, 0.05)) << " | " << fmt_seconds(seconds_to(curve, 0.02)) << " |\n";
    }
    std::fprintf(stderr, "%s: references %.1f s\n", s.name.c_str(), refs.seconds);
  }
  std::printf("%s", summary.str().c_str());
  return 0;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// The benchmark: one window-room bake at 256 rays, its seconds per million rays traced.
void BM_WindowRoomBake(benchmark::State& state) {
  const StudyScene s = window_room();
  bk::BakeSettings settings = s.settings;
  settings.threads = 1;
  std::uint64_t rays = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    auto out = bk::bake(s.scene, s.sky, settings);
    if (!out) {
      state.SkipWithError(out.error().message.c_str());
      return;
    }
    rays += out->report.rays_traced;
  }
  state.counters["Mrays"] = benchmark::Counter(static_cast<double>(rays) * 1e-6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WindowRoomBake)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark's failure may end it
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0) g_args.threads = overcast::bench::arg_u32(argv[i + 1]);
    if (std::strcmp(argv[i], "--scenes") == 0) g_args.scenes = split(argv[i + 1]);
    if (std::strcmp(argv[i], "--reference-rays") == 0) g_reference_rays = std::max(1024u, overcast::bench::arg_u32(argv[i + 1]));
    if (std::strcmp(argv[i], "--configs") == 0) g_args.configs = split(argv[i + 1]);
    if (std::strcmp(argv[i], "--cache-paths") == 0) g_cache_paths = overcast::bench::arg_u32(argv[i + 1]);
    if (std::strcmp(argv[i], "--cache-cell") == 0) g_cache_cell = std::strtof(argv[i + 1], nullptr);
    if (std::strcmp(argv[i], "--max-rays") == 0) g_args.max_rays = std::max(32u, overcast::bench::arg_u32(argv[i + 1]));
  }
  return overcast::bench::main_with_study(argc, argv, run_study);
}
