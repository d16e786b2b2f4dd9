// bake(): probes, occlusion, vertex luminance and streaming cells into format::BakeData.
#include <overcast/baker/bake.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <thread>
#include <utility>

#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t on the stack
#include <xxhash.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <span>
#include <nlohmann/json.hpp>

#include "format_error.hpp"
#include "bake_plan.hpp"
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/shard.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/version.hpp>
#include "parallel.hpp"
#include "random.hpp"

namespace overcast::baker {


namespace {

enum Phase : std::uint32_t { kPhaseProbes = 1, kPhaseOcclusion = 2, kPhaseVertices = 3, kPhaseMeshTests = 4, kPhaseProbeBatches = 5,
                             kPhaseVertexBatches = 6 };

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// CPU time of the calling thread.
double thread_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Error bad_setting(const std::string& what) { return Error{ErrorCode::kInvalidArgument, "bake settings: " + what}; }

using detail::cell_fits;
using detail::cell_range_error;
using detail::cell_of;
using detail::CoordLess;
using detail::kBuriedTestRays;

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::string detail::metadata_json(const Scene& scene, const Sky& sky, const BakeSettings& s, float occlusion_max, bool grid) {
  nlohmann::ordered_json j;
  j["tool"] = "overcast";
  j["tool_version"] = kToolVersion;
  nlohmann::ordered_json src;
  // Only the file name: the same scene baked from another folder gives the same bytes.
  src["file"] = scene.source_path.empty() ? std::string() : std::filesystem::path(scene.source_path).filename().string();
  src["xxh3"] = hex64(scene.source_hash);
  src["meshes"] = scene.meshes.size();
  // Which meshes the bake left out as dynamic (spec/lighting.md 13) decides its content too;
  // the key is absent without any, so such files keep their bytes.
  if (!scene.dynamic_meshes.empty()) src["dynamic_meshes"] = scene.dynamic_meshes.size();
  src["triangles"] = scene.triangle_count();
  src["vertices"] = scene.vertex_count();
  j["source"] = src;
  nlohmann::ordered_json st;
  // What lit the bake (lighting.md 12.3): resolved, so "auto" never reaches the file.
  auto sources = resolve_light_sources(s.light_sources, scene);
  const LightSources used = sources ? *sources : LightSources::kSky;
  st["light_sources"] = std::string(light_sources_name(used));
  st["sky"] = used == LightSources::kLights ? std::string("none") : sky.description();
  if (used != LightSources::kSky) {
    st["punctual_lights"] = scene.lights.size();
    st["emissive_meshes"] = scene.emissive_mesh_count();
  }
  st["probe_layout"] = grid ? "grid" : "explicit";
  st["spacing"] = s.spacing;
  if (s.bounds) {
    st["bounds"] = {s.bounds->first.x, s.bounds->first.y, s.bounds->first.z,
                    s.bounds->second.x, s.bounds->second.y, s.bounds->second.z};
  }
  st["rays"] = s.rays;
  st["probe_rays_max"] = detail::probe_rays_max(s);
  st["probe_noise"] = s.probe_noise;
  st["bounces"] = s.bounces;
  st["occlusion_rays"] = s.occlusion_rays;
  st["occlusion_max_distance"] = occlusion_max;
  st["occlusion_model"] = codec::occlusion_model_name(s.occlusion_model);
  st["vertex_lighting"] = vertex_lighting_name(s.vertex_lighting);
  st["mesh_lighting"] = mesh_lighting_name(s.mesh_lighting);
  st["cell"] = s.cell;
  st["seed"] = s.seed;
  st["keep_authoring"] = s.keep_authoring;
  st["buried_back_face_fraction"] = s.buried_back_face_fraction;
  st["near_surface_spacings"] = s.near_surface_spacings;
  st["bounce_cache"] = detail::uses_bounce_cache(s);
  if (detail::uses_bounce_cache(s)) {
    const BounceCacheSettings cs = detail::bounce_cache_settings(s);
    st["bounce_cache_cell"] = cs.cell;
    st["bounce_cache_paths"] = cs.paths;
  }
  // The thread count is left out on purpose: it must not change the file.
  j["settings"] = st;
  return j.dump(2);
}

namespace {

// Adaptive rays (lighting.md 7.4): a batch of `rays` rays merged into an estimate of `primary`
// rays, weighted by ray count. Probes and vertices use the same rule.
void merge_batch(codec::Sh3Rgb& estimate, std::uint64_t primary, const codec::Sh3Rgb& batch, std::uint32_t rays) {
  const float a = static_cast<float>(primary) / static_cast<float>(primary + rays), b = 1.0f - a;
  for (int c = 0; c < codec::kSh3Count; ++c) estimate.c[c] = estimate.c[c] * a + batch.c[c] * b;
}

/// Fraction of the hits of `rays` hemisphere rays from p (normal n) that meet back faces: a
/// vertex whose sample point lies inside other geometry (a floor corner under a wall) sees the
/// insides of that geometry. The rays (uniform over the hemisphere, golden-angle spiral) go as
/// one stream; their local frame set depends only on `rays`, so it is computed once per thread.
float back_face_fraction(const Tracer& tr, const glm::vec3& p, const glm::vec3& n, std::uint32_t rays) {
  thread_local std::vector<glm::vec3> local;  // (r cos phi, r sin phi, z) of ray i
  thread_local std::vector<glm::vec3> dirs;
  thread_local std::vector<RayHit> hits;
  if (local.size() != rays) {
    local.resize(rays);
    for (std::uint32_t i = 0; i < rays; ++i) {
      const float z = 1.0f - (static_cast<float>(i) + 0.5f) / static_cast<float>(rays);
      const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
      const float phi = 2.39996323f * static_cast<float>(i);  // golden angle
      local[i] = glm::vec3(r * std::cos(phi), r * std::sin(phi), z);
    }
  }
  glm::vec3 t, b;
  detail::basis(n, t, b);
  const glm::vec3 o = p + n * (tr.surface_offset() * 10.0f);
  dirs.resize(rays);
  hits.resize(rays);
  for (std::uint32_t i = 0; i < rays; ++i) dirs[i] = glm::normalize(t * local[i].x + b * local[i].y + n * local[i].z);
  tr.intersect_from(o, dirs, std::numeric_limits<float>::infinity(), hits);
  std::uint32_t hit = 0, back = 0;
  for (const RayHit& h : hits) {
    hit += h.hit ? 1u : 0u;
    back += h.hit && h.back_face ? 1u : 0u;
  }
  return hit ? static_cast<float>(back) / static_cast<float>(hit) : 0.0f;
}

// A buried vertex tries the centroids of at most this many adjacent triangles (largest first).
using detail::kBuriedTriangles;

/// Irradiance at n of a surface's traced radiance SH whose punctual part is `direct`: the SH
/// irradiance of the rest plus the punctual lights' exact irradiance (lighting.md 12.2).
glm::vec3 surface_irradiance(const codec::Sh3Rgb& incoming, const DirectLight& direct, const glm::vec3& n) {
  return codec::sh3_irradiance(incoming, n) - codec::sh3_irradiance(direct.sh, n) + direct.irradiance;
}

bool buried(const ProbeTrace& t, float threshold) { return t.hit_fraction > 0.0f && t.back_face_fraction > threshold; }

}  // namespace

Error detail::cell_range_error(const glm::vec3& p, float size) {
  char where[96];
  std::snprintf(where, sizeof where, "(%g, %g, %g)", static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z));
  return bad_setting(std::string("the level spans more than 2^30 streaming cells of ") + std::to_string(size) +
                     " m on an axis (a point at " + where + "); use a larger --cell or a smaller level");
}

Result<glm::vec3> detail::streaming_origin(std::span<const glm::vec3> probes, std::span<const glm::vec3> centres, float size) {
  if (probes.empty() && centres.empty()) return glm::vec3(0.0f);
  glm::vec3 origin(std::numeric_limits<float>::max());
  for (const glm::vec3& p : probes) origin = glm::min(origin, p);
  for (const glm::vec3& c : centres) origin = glm::min(origin, c);
  origin = glm::floor(origin);
  for (const glm::vec3& p : probes)
    if (!cell_fits(p, origin, size)) return cell_range_error(p, size);
  for (const glm::vec3& c : centres)
    if (!cell_fits(c, origin, size)) return cell_range_error(c, size);
  return origin;
}

Result<void> detail::check_settings(const BakeSettings& s) {
  if (!(s.spacing > 0.0f) || !std::isfinite(s.spacing)) return bad_setting("spacing must be a positive number of metres");
  if (s.probe_rays_max != 0 && s.probe_rays_max < s.rays) return bad_setting("probe_rays_max must be 0 or at least rays");
  if (!(s.probe_noise > 0.0f) || !std::isfinite(s.probe_noise)) return bad_setting("probe_noise must be a positive number");
  if (!(s.bounce_cache_cell >= 0.0f) || !std::isfinite(s.bounce_cache_cell)) {
    return bad_setting("bounce_cache_cell must be 0 (half the spacing) or a positive number of metres");
  }
  if (s.rays == 0) return bad_setting("rays must be at least 1");
  if (s.occlusion_rays != 0 && s.occlusion_rays < 6) return bad_setting("occlusion rays must be 0 (none) or at least 6");
  if (!(s.cell > 0.0f) || !std::isfinite(s.cell)) return bad_setting("cell must be a positive number of metres");
  if (s.bounces > 64) return bad_setting("bounces must be at most 64");
  if (!(s.near_surface_spacings >= 0.0f && s.near_surface_spacings <= 0.25f)) {
    return bad_setting("near_surface_spacings must be within [0, 0.25]");
  }
  for (std::size_t i = 0; i < s.probes.size(); ++i) {
    if (!finite(s.probes[i])) return bad_setting("probe " + std::to_string(i) + " has a non-finite position");
  }
  if (!s.probes.empty() && s.probes.size() > s.max_probes) return bad_setting("more explicit probes than max_probes");
  return {};
}

unsigned detail::bake_threads(const BakeSettings& s) {
  return s.threads > 0 ? s.threads : std::max(1u, std::thread::hardware_concurrency());
}

Result<ProbeGrid> probe_grid(const Scene& scene, const BakeSettings& s) {
  if (!(s.spacing > 0.0f) || !std::isfinite(s.spacing)) return bad_setting("spacing must be a positive number of metres");
  glm::vec3 lo, hi;
  if (s.bounds) {
    lo = s.bounds->first;
    hi = s.bounds->second;
    if (!finite(lo) || !finite(hi) || lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) {
      return bad_setting("bounds must be finite with min <= max on every axis");
    }
  } else {
    scene.bounds(lo, hi);
    if (scene.meshes.empty() || !(lo.x <= hi.x)) return bad_setting("the scene has no geometry; give bounds or explicit probes");
    lo -= glm::vec3(s.spacing);
    hi += glm::vec3(s.spacing);
  }
  ProbeGrid g;
  g.origin = lo;
  g.count = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = std::floor(static_cast<double>(hi[a] - lo[a]) / static_cast<double>(s.spacing) + 1e-4) + 1.0;
    if (n > static_cast<double>(s.max_probes)) return bad_setting("the probe grid is larger than max_probes");
    g.dims[a] = static_cast<unsigned>(n);
    g.count *= g.dims[a];
  }
  if (g.count > s.max_probes) {
    return bad_setting("the probe grid would hold " + std::to_string(g.count) + " probes, more than " +
                       std::to_string(s.max_probes) + " (use a larger spacing or smaller bounds)");
  }
  return g;
}

float detail::triangle_area(const MeshInstance& mesh, std::size_t t) {
  const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
  if (a >= mesh.positions.size() || b >= mesh.positions.size() || c >= mesh.positions.size()) return 0.0f;
  const glm::vec3 &pa = mesh.positions[a], &pb = mesh.positions[b], &pc = mesh.positions[c];
  const float area = 0.5f * glm::length(glm::cross(pb - pa, pc - pa));
  return std::isfinite(area) ? area : 0.0f;
}

std::vector<std::pair<float, std::size_t>> detail::mesh_test_triangles(const MeshInstance& mesh, float spacing) {
  std::vector<std::pair<float, std::size_t>> large;  // (area, first index), longest edge > spacing
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const float area = triangle_area(mesh, t);
    if (!(area > 0.0f)) continue;
    const glm::vec3 &pa = mesh.positions[mesh.indices[t]], &pb = mesh.positions[mesh.indices[t + 1]],
                    &pc = mesh.positions[mesh.indices[t + 2]];
    const float edge = std::max({glm::length(pb - pa), glm::length(pc - pb), glm::length(pa - pc)});
    if (edge > spacing) large.emplace_back(area, t);
  }
  // Largest first; ties by index, so the choice never depends on sort internals.
  std::sort(large.begin(), large.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  if (large.size() > kMeshTestTriangles) large.resize(kMeshTestTriangles);
  return large;
}

void detail::mesh_bounds(const MeshInstance& mesh, glm::vec3& lo, glm::vec3& hi) {
  lo = glm::vec3(std::numeric_limits<float>::max());
  hi = glm::vec3(-std::numeric_limits<float>::max());
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
}

namespace {

/// Calibration sample of n work items: about 2% of them (at least two per thread, at most 256 or
/// two per thread), a multiple of the thread count, in 8 runs of consecutive items spread evenly
/// over the index range (consecutive items are neighbours, as in the phase itself: an isolated
/// probe finds the BVH colder than the phase does).
std::vector<std::size_t> calibration_sample(std::size_t n, unsigned threads) {
  if (n == 0) return {};
  const std::size_t t = std::max(1u, threads);
  std::size_t k = std::clamp<std::size_t>(n / 50, 2 * t, std::max<std::size_t>(256, 2 * t));
  k = std::min(n, (k + t - 1) / t * t);
  const std::size_t runs = std::min<std::size_t>(8, k);
  std::vector<std::size_t> out;
  out.reserve(k);
  for (std::size_t r = 0; r < runs; ++r) {
    const std::size_t length = k / runs + (r < k % runs ? 1 : 0);
    const std::size_t first = static_cast<std::size_t>((2 * static_cast<std::uint64_t>(r) + 1) * (n - length) / (2 * runs));
    for (std::size_t j = 0; j < length; ++j) out.push_back(first + j);
  }
  return out;
}

// Phase 3's result for one vertex (lighting.md 8).
struct VertexResult {
  codec::VertexLuminance lum;
  float irradiance = 0.0f;  // luminance of E(n) at the vertex
  glm::vec3 rgb{0.0f};      // RGB irradiance at the normal (keep_vertex_rgb)
  glm::vec3 sample{0.0f};   // where it was traced (keep_vertex_rgb)
  bool refined = false;
};

// A phase 4 test point of a mesh (lighting.md 10).
struct TestPoint {
  std::uint32_t mesh = 0;
  std::size_t first_index = 0;
  glm::vec3 p{0.0f}, n{0.0f};
  glm::vec3 bary{1.0f / 3.0f};  ///< p's weights of the triangle's vertices (the centre's, or a crossing point's)
  float area = 0.0f, interpolated = 0.0f, traced = 0.0f;
  bool buried = false;
};

/// One shard's bake (spec/shard.md): the state its steps share. bake_shard() runs the steps in
/// order. Each work item (trace_*_item) is a function of its index and what earlier steps stored:
/// the calibration runs the same functions on a sample and throws the results away.
struct ShardRun {
  ShardRun(const Scene& scene_in, const Sky& sky_in, const BakeSettings& settings, std::uint32_t index, std::uint32_t count,
           const BakeProgress& progress_in, unsigned thread_count, double start)
      : scene(scene_in), sky(sky_in), s(settings), shard_index(index), shard_count(count), progress(progress_in),
        threads(thread_count), t_start(start) {}

  const Scene& scene;
  const Sky& sky;
  const BakeSettings& s;
  const std::uint32_t shard_index, shard_count;
  const BakeProgress& progress;
  const unsigned threads;
  const double t_start;

  ShardData out;
  std::vector<PhaseReport> phases;
  // place_probes()
  std::vector<glm::vec3> positions;
  bool grid = false;
  glm::vec3 grid_origin{0.0f};
  glm::uvec3 dims{0u};
  std::size_t probe_count = 0;
  float occlusion_max = 0.0f;
  // make_tracer()
  std::optional<Tracer> tracer;
  // prepare_vertices(): indexed by the scene's global vertex order
  std::vector<std::size_t> first_vertex;
  bool lit_vertices = false;
  std::size_t vertex_total = 0;
  std::vector<std::vector<glm::vec3>> fallback_normals;
  std::vector<std::uint32_t> owner;
  std::vector<std::vector<std::uint32_t>> adj_offset, adj_tris;
  // place_mesh_tests()
  bool test_meshes = false;
  std::vector<TestPoint> tests;
  // plan_work(): this shard's items, in increasing global index (vertices and tests mesh by mesh)
  std::size_t lit_mesh_count = 0;
  std::vector<std::size_t> share_probes, share_meshes, share_vertices, share_tests;
  // trace_vertices()
  std::vector<VertexResult> vertex_results;
  std::vector<std::size_t> local_first;  // where each shard mesh's vertices start in vertex_results

  // Probe positions: a grid over the bounds, `spacing` apart (probe_grid), or the explicit
  // probes, in the order the probe layout stores them (spec/container.md 5.1).
  Result<void> place_probes() {
    grid = s.probes.empty();
    if (grid) {
      auto g = probe_grid(scene, s);
      if (!g) return g.error();
      const glm::vec3 lo = g->origin;
      dims = g->dims;
      grid_origin = lo;
      positions.reserve(g->count);
      for (unsigned z = 0; z < dims.z; ++z) {
        for (unsigned y = 0; y < dims.y; ++y) {
          for (unsigned x = 0; x < dims.x; ++x) {
            positions.push_back(lo + glm::vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * s.spacing);
          }
        }
      }
    } else {
      positions = s.probes;
    }
    probe_count = positions.size();
    occlusion_max = detail::occlusion_max_distance(s);
    return {};
  }

  // The tracer of the bake's resolved light sources (lighting.md 12.2, 12.3), with the ray
  // recorder attached.
  Result<void> make_tracer() {
    auto sources = resolve_light_sources(s.light_sources, scene);
    if (!sources) return sources.error();
    auto created = Tracer::create(scene, sky, *sources, s.sample_sky);
    if (!created) return created.error();
    tracer.emplace(std::move(*created));
    tracer->set_ray_recorder(s.ray_recorder);
    return {};
  }

  // The bounce cache (lighting.md 12.5), when asked for: the same for every shard of the bake.
  Result<void> build_bounce_cache() {
    if (!detail::uses_bounce_cache(s)) return {};
    const BounceCacheSettings cs = detail::bounce_cache_settings(s);
    tracer->plan_bounce_cache(cs);
    return {};
  }

  // One phase over n items on the bake's threads: progress, ray counts and its PhaseReport.
  template <class Body>
  Result<void> run_phase(const std::string& name, std::size_t n, Body&& body) {
    PhaseReport ph;
    ph.name = name;
    ph.items = n;
    const double t0 = now_seconds();
    std::string error;
    if (s.ray_recorder) s.ray_recorder->begin_phase(name);
    auto tick = [&](std::size_t done, std::uint64_t rays) {
      if (progress) progress(name, n == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(n), rays, now_seconds() - t0);
    };
    const bool ok = detail::parallel_for(n, threads, body, tick, ph.rays_traced, error, s.cancel);
    ph.seconds = now_seconds() - t0;
    ph.rays_per_second = ph.seconds > 0.0 ? static_cast<double>(ph.rays_traced) / ph.seconds : 0.0;
    out.rays_traced += ph.rays_traced;
    phases.push_back(ph);
    if (!ok) return Error{ErrorCode::kInternal, "bake phase '" + name + "' failed: " + error};
    if (s.cancel != nullptr && s.cancel->load()) {
      return Error{ErrorCode::kCancelled, "bake cancelled during its '" + name + "' phase"};
    }
    return {};
  }

  // Phase 1 item (lighting.md 7.1, 7.4, 12.2): radiance SH of probe i, buried-probe detection
  // and the move out of a wall, then adaptive ray batches while the probe is noisy.
  std::uint64_t trace_probe_item(std::size_t i, ShardProbe& r) const {
    const Tracer& tr = *tracer;
    const std::uint64_t stream = stream_id(s.seed, kPhaseProbes, i);
    r.position = positions[i];
    r.flags = format::kProbeValid;
    ProbeTrace t = tr.trace_probe(r.position, s.rays, s.bounces, stream);
    std::uint64_t rays = t.rays;
    if (buried(t, s.buried_back_face_fraction)) {
      r.flags = 0;
      // A quarter spacing in front of the face it was behind (along the face's normal, not the
      // ray's, which can graze): an occlusion cube fitted right at a wall sees only the wall. A
      // probe in the corner of a wall and a floor is still buried after one move: up to three,
      // each from where the last one landed, all within half a spacing of the grid point.
      glm::vec3 at = r.position;
      ProbeTrace from = t;
      for (int move = 0; move < 3; ++move) {
        if (!(glm::length(from.nearest_back_face_dir) > 0.5f && from.nearest_back_face < 0.5f * s.spacing)) break;
        const glm::vec3 moved = at + from.nearest_back_face_dir * from.nearest_back_face +
                                from.nearest_back_face_normal * (0.25f * s.spacing);
        if (glm::length(moved - r.position) > 0.5f * s.spacing) break;
        ProbeTrace t2 = tr.trace_probe(moved, s.rays, s.bounces, stream);
        rays += t2.rays;
        if (!buried(t2, s.buried_back_face_fraction)) {
          r.position = moved;
          r.flags = format::kProbeValid | format::kProbeMoved;
          t = t2;
          break;
        }
        at = moved;
        from = t2;
      }
    }
    // Hugging a surface (a probe the grid put a few cm from a wall, floor or ceiling): its cube
    // would fit the near plane and reject lookups along it, handing the weight to the probes
    // behind the wall (issue 23). Moved to a quarter spacing off the nearest plane, then off the
    // next one (a room's corner), three moves at most, within half a spacing of the grid point,
    // each kept only when the new spot is not buried.
    const float near = s.near_surface_spacings * s.spacing;
    const glm::vec3 grid_point = positions[i];
    for (int move = 0; move < 3 && (r.flags & format::kProbeValid) && glm::length(t.nearest_front_normal) > 0.5f &&
                       t.nearest_front_plane < 0.999f * near;
         ++move) {
      const glm::vec3 moved = r.position + t.nearest_front_normal * (0.25f * s.spacing - t.nearest_front_plane);
      if (glm::length(moved - grid_point) > 0.5f * s.spacing) break;
      ProbeTrace t2 = tr.trace_probe(moved, s.rays, s.bounces, stream);
      rays += t2.rays;
      if (buried(t2, s.buried_back_face_fraction)) break;
      r.position = moved;
      r.flags = format::kProbeValid | format::kProbeMoved;
      t = t2;
    }
    // Adaptive rays (lighting.md 7.4): a valid probe keeps tracing batches of `rays` while its
    // irradiance is noisier than probe_noise, up to probe_rays_max in all.
    if (r.flags & format::kProbeValid) {
      const std::uint64_t max_rays = detail::probe_rays_max(s);
      std::uint64_t primary = s.rays;
      for (std::uint64_t batch = 1; primary + s.rays <= max_rays && t.noise.relative_error() > static_cast<double>(s.probe_noise);
           ++batch) {
        const ProbeTrace more =
            tr.trace_probe(r.position, s.rays, s.bounces, stream_id(stream_id(s.seed, kPhaseProbeBatches, i), kPhaseProbeBatches, batch));
        rays += more.rays;
        merge_batch(t.radiance, primary, more.radiance, s.rays);
        t.noise.merge(more.noise);
        primary += s.rays;
      }
      r.refined = primary > s.rays;
    }
    // Windowed only as much as keeps its irradiance (what is shaded) non-negative (lighting.md 7.1).
    r.sh = (r.flags & format::kProbeValid) ? codec::sh3_dering(t.radiance) : codec::Sh3Rgb{};
    return rays;
  }

  // Phase 2 item (spec/records/occlusion.md): the occlusion cube of probe i at p, fitted to its
  // closest-hit distances.
  std::uint64_t trace_occlusion_item(std::size_t i, const glm::vec3& p, bool valid, codec::OcclusionFit& fit) const {
    const Tracer& tr = *tracer;
    if (!valid) {
      fit = codec::OcclusionFit{};  // all depths 0: a buried probe occludes everything
      return 0;
    }
    std::vector<glm::vec3> dirs(s.occlusion_rays);
    std::vector<float> dist(s.occlusion_rays);
    stratified_sphere(s.occlusion_rays, stream_id(s.seed, kPhaseOcclusion, i), dirs);
    tr.closest_distances(p, dirs, occlusion_max, dist);
    fit = codec::fit_occlusion_for(dirs, dist, occlusion_max, s.occlusion_model);
    return s.occlusion_rays;
  }

  // Phase 3 inputs (lighting.md 8, 8.1): each vertex's mesh, fallback normals for meshes
  // without normals, and per-mesh vertex -> triangle adjacency for buried vertices.
  void prepare_vertices() {
    first_vertex.assign(scene.meshes.size() + 1, 0);
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) first_vertex[m + 1] = first_vertex[m] + scene.meshes[m].positions.size();
    lit_vertices = s.vertex_lighting == VertexLighting::kAll;
    vertex_total = lit_vertices ? first_vertex.back() : 0;
    fallback_normals.resize(scene.meshes.size());
    adj_offset.resize(scene.meshes.size());
    adj_tris.resize(scene.meshes.size());
    if (lit_vertices) {
      owner.resize(vertex_total);
      for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        std::fill(owner.begin() + static_cast<std::ptrdiff_t>(first_vertex[m]),
                  owner.begin() + static_cast<std::ptrdiff_t>(first_vertex[m + 1]), static_cast<std::uint32_t>(m));
      }
      // Scenes built in code may lack normals: area-weighted face normals stand in.
      for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const MeshInstance& mesh = scene.meshes[m];
        if (mesh.normals.size() == mesh.positions.size()) continue;
        auto& fn = fallback_normals[m];
        fn.assign(mesh.positions.size(), glm::vec3(0.0f));
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
          const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
          if (a >= fn.size() || b >= fn.size() || c >= fn.size()) continue;
          const glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
          fn[a] += n;
          fn[b] += n;
          fn[c] += n;
        }
        for (glm::vec3& n : fn) n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0.0f, 1.0f, 0.0f);
      }
      // Where a vertex lies inside other geometry (meshes that intersect: a floor running under a
      // wall), its lighting is sampled from the open side (lighting.md 8.1): the point moves toward
      // the centroid of each adjacent triangle in turn, largest first, until its rays stop meeting
      // back faces. Adjacency per mesh as offsets into a triangle list (vertex -> first indices).
      for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const MeshInstance& mesh = scene.meshes[m];
        const std::size_t nv = mesh.positions.size();
        auto& off = adj_offset[m];
        auto& tris = adj_tris[m];
        off.assign(nv + 1, 0);
        auto valid = [&](std::size_t t) {
          return mesh.indices[t] < nv && mesh.indices[t + 1] < nv && mesh.indices[t + 2] < nv;
        };
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
          if (valid(t))
            for (int j = 0; j < 3; ++j) ++off[mesh.indices[t + j] + 1];
        for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
        tris.assign(off[nv], 0);
        std::vector<std::uint32_t> fill(off.begin(), off.end() - 1);
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
          if (valid(t))
            for (int j = 0; j < 3; ++j) tris[fill[mesh.indices[t + j]]++] = static_cast<std::uint32_t>(t);
      }
    }
  }

  // The normal of vertex v of mesh m: the mesh's own, or the fallback prepare_vertices() made.
  glm::vec3 vertex_normal(std::size_t m, std::size_t v) const {
    return fallback_normals[m].empty() ? scene.meshes[m].normals[v] : fallback_normals[m][v];
  }

  // Phase 3 item (lighting.md 8, 8.1, 7.4, 12.2): hybrid vertex luminance of global vertex g,
  // sampled from the open side when buried, with adaptive ray batches.
  std::uint64_t trace_vertex_item(std::size_t g, VertexResult& r) const {
    const Tracer& tr = *tracer;
    const std::size_t m = owner[g];
    const MeshInstance& mesh = scene.meshes[m];
    const std::size_t k = g - first_vertex[m];
    const glm::vec3 n = vertex_normal(m, k);
    const glm::vec3 p = mesh.positions[k];
    std::uint64_t rays = kBuriedTestRays;
    glm::vec3 sample = p;
    float best_fraction = back_face_fraction(tr, p, n, kBuriedTestRays);
    if (best_fraction > s.buried_back_face_fraction) {
      // Adjacent triangles, largest first (ties by index: deterministic), at most kBuriedTriangles.
      std::vector<std::pair<float, std::uint32_t>> cand;
      for (std::uint32_t i = adj_offset[m][k]; i < adj_offset[m][k + 1]; ++i) {
        const std::uint32_t t = adj_tris[m][i];
        const glm::vec3 &a = mesh.positions[mesh.indices[t]], &b = mesh.positions[mesh.indices[t + 1]],
                        &c = mesh.positions[mesh.indices[t + 2]];
        cand.emplace_back(glm::length(glm::cross(b - a, c - a)), t);
      }
      std::sort(cand.begin(), cand.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
      });
      if (cand.size() > kBuriedTriangles) cand.resize(kBuriedTriangles);
      bool found = false;
      for (const auto& [area, t] : cand) {
        const glm::vec3 centroid =
            (mesh.positions[mesh.indices[t]] + mesh.positions[mesh.indices[t + 1]] + mesh.positions[mesh.indices[t + 2]]) / 3.0f;
        for (float step : detail::kVertexSampleSteps) {
          const glm::vec3 q = p + (centroid - p) * step;
          const float f = back_face_fraction(tr, q, n, kBuriedTestRays);
          rays += kBuriedTestRays;
          if (f < best_fraction) {
            best_fraction = f;
            sample = q;
          }
          if (f <= s.buried_back_face_fraction) {
            found = true;
            break;
          }
        }
        if (found) break;
      }
    }
    ProbeNoise noise;
    DirectLight direct;
    codec::Sh3Rgb incoming =
        tr.trace_surface(sample, n, s.rays, s.bounces, stream_id(s.seed, kPhaseVertices, g), &rays, &noise, &direct);
    // Adaptive rays, as for probes (lighting.md 7.4): a noisy vertex (a room lit through a
    // window) traces further batches, up to probe_rays_max, so a wall of small quads is not
    // blotched by per-vertex noise. A vertex still buried at its least-buried point (8.1) is
    // not refined: it reads the inside of other geometry, and its noise is not what is seen
    // (in a city district, 45% of the vertices, where walls, slabs and blocks meet).
    const bool still_buried = best_fraction > s.buried_back_face_fraction;
    const std::uint64_t max_rays = still_buried ? s.rays : detail::probe_rays_max(s);
    std::uint64_t primary = s.rays;
    for (std::uint64_t batch = 1; primary + s.rays <= max_rays && noise.relative_error() > static_cast<double>(s.probe_noise);
         ++batch) {
      const codec::Sh3Rgb more = tr.trace_surface(
          sample, n, s.rays, s.bounces, stream_id(stream_id(s.seed, kPhaseVertexBatches, g), kPhaseVertexBatches, batch),
          &rays, &noise);
      merge_batch(incoming, primary, more, s.rays);
      primary += s.rays;
    }
    r.refined = primary > s.rays;
    const codec::DominantLight light = codec::sh3_extract_dominant(incoming);
    // Record version 2 (lighting.md 8): the light's irradiance at the vertex's own normal, so
    // base + directional is the vertex's irradiance and the runtime reproduces it exactly.
    // Punctual lights enter at their exact irradiance, not their order-3 projection's (lighting.md 12.2).
    const glm::vec3 rgb = surface_irradiance(incoming, direct, n);
    const float e = std::max(0.0f, codec::luminance(rgb));
    r.lum.directional = std::min(
        e, std::max(0.0f, codec::luminance(codec::sh3_irradiance(codec::sh3_directional_light(light), n))));
    r.lum.base = e - r.lum.directional;
    r.irradiance = e;
    if (s.keep_vertex_rgb) {
      r.rgb = glm::max(rgb, glm::vec3(0.0f));
      r.sample = sample;
    }
    return rays;
  }

  // Phase 4 inputs (lighting.md 10): per mesh, vertex or probe lighting, tested at the centres
  // of its largest triangles.
  void place_mesh_tests() {
    test_meshes = lit_vertices && s.mesh_lighting == MeshLightingChoice::kAuto;
    if (test_meshes) {
      for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const MeshInstance& mesh = scene.meshes[m];
        for (const auto& [area, t] : detail::mesh_test_triangles(mesh, s.spacing)) {
          const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
          TestPoint tp;
          tp.mesh = static_cast<std::uint32_t>(m);
          tp.first_index = t;
          tp.p = (mesh.positions[a] + mesh.positions[b] + mesh.positions[c]) / 3.0f;
          const glm::vec3 sum = vertex_normal(m, a) + vertex_normal(m, b) + vertex_normal(m, c);
          const glm::vec3 face = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
          tp.n = glm::length(sum) > 1e-6f ? glm::normalize(sum) : glm::normalize(face);
          tp.area = area;
          tests.push_back(tp);
        }
        place_crossing_tests(static_cast<std::uint32_t>(m));
      }
    }
  }

  // Test points where a mesh's triangles span a wall (lighting.md 10): a triangle whose vertex
  // and centre are separated by other geometry (the segment between them, lifted off the face
  // by up to kCrossingLift spacings, is blocked) interpolates light across that wall, as terrain
  // running under a house does. Its test point is on the far side of the wall from the vertex,
  // halfway to the centre, weighted by the triangle's area; the largest kMeshTestTriangles such
  // triangles of a mesh are tested.
  void place_crossing_tests(std::uint32_t m) {
    const MeshInstance& mesh = scene.meshes[m];
    const Tracer& tr = *tracer;
    const float reach = kCrossingLift * s.spacing;
    std::vector<TestPoint> crossing;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const float area = detail::triangle_area(mesh, t);
      if (!(area > 0.0f)) continue;
      const std::uint32_t idx[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
      const glm::vec3 pos[3] = {mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]};
      glm::vec3 face = glm::normalize(glm::cross(pos[1] - pos[0], pos[2] - pos[0]));
      if (glm::dot(face, vertex_normal(m, idx[0]) + vertex_normal(m, idx[1]) + vertex_normal(m, idx[2])) < 0.0f) face = -face;
      // Lifted off the face, but at most halfway to what is in front of it (a corridor's far wall).
      auto lifted = [&](const glm::vec3& q) {
        const RayHit h = tr.intersect(q + face * 1e-4f, face, reach);
        return q + face * (h.hit ? std::min(reach, 0.5f * h.t) : reach);
      };
      const glm::vec3 centre = (pos[0] + pos[1] + pos[2]) / 3.0f;
      const glm::vec3 centre_up = lifted(centre);
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 from = lifted(pos[k]);
        const glm::vec3 d = centre_up - from;
        const float len = glm::length(d);
        if (!(len > 1e-4f)) continue;
        const RayHit h = tr.intersect(from, d / len, len);
        if (!h.hit) continue;
        // Halfway from the wall to the centre, dropped back onto the triangle.
        const float f = (h.t + 0.5f * (len - h.t)) / len;
        glm::vec3 bary(0.0f);
        bary[k] = 1.0f - f;
        bary += glm::vec3(f / 3.0f);
        TestPoint tp;
        tp.mesh = m;
        tp.first_index = t;
        tp.bary = bary;
        tp.p = bary.x * pos[0] + bary.y * pos[1] + bary.z * pos[2];
        const glm::vec3 nsum = bary.x * vertex_normal(m, idx[0]) + bary.y * vertex_normal(m, idx[1]) + bary.z * vertex_normal(m, idx[2]);
        tp.n = glm::length(nsum) > 1e-6f ? glm::normalize(nsum) : face;
        tp.area = area;
        crossing.push_back(tp);
        break;  // one point per triangle
      }
    }
    std::stable_sort(crossing.begin(), crossing.end(), [](const TestPoint& a, const TestPoint& b) { return a.area > b.area; });
    if (crossing.size() > kMeshTestTriangles) crossing.resize(kMeshTestTriangles);
    tests.insert(tests.end(), crossing.begin(), crossing.end());
  }

  // Phase 4 item (lighting.md 10, 12.2): the traced irradiance at test point i, unless buried.
  std::uint64_t trace_test_item(std::size_t i, TestPoint& tp) const {
    const Tracer& tr = *tracer;
    std::uint64_t rays = kBuriedTestRays;
    if (back_face_fraction(tr, tp.p, tp.n, kBuriedTestRays) > s.buried_back_face_fraction) {
      tp.buried = true;  // inside other geometry: nobody sees it
      return rays;
    }
    DirectLight direct;
    const codec::Sh3Rgb incoming =
        tr.trace_surface(tp.p, tp.n, s.rays, s.bounces, stream_id(s.seed, kPhaseMeshTests, i), &rays, nullptr, &direct);
    tp.traced = std::max(0.0f, codec::luminance(surface_irradiance(incoming, direct, tp.n)));
    return rays;
  }

  // The work plan (spec/shard.md 2): work cells of the unmoved probes and of the lit meshes,
  // costed in nominal rays, cut into count contiguous ranges. Every shard computes the same plan;
  // this shard keeps its own items.
  Result<void> plan_work() {
    lit_mesh_count = lit_vertices ? scene.meshes.size() : 0;
    std::vector<std::size_t> tests_of_mesh(lit_mesh_count + 1, 0);  // first test of each mesh
    for (const TestPoint& tp : tests) ++tests_of_mesh[tp.mesh + 1];
    for (std::size_t m = 0; m < lit_mesh_count; ++m) tests_of_mesh[m + 1] += tests_of_mesh[m];
    std::vector<glm::vec3> mesh_centre(lit_mesh_count);
    for (std::size_t m = 0; m < lit_mesh_count; ++m) {
      glm::vec3 lo, hi;
      detail::mesh_bounds(scene.meshes[m], lo, hi);
      mesh_centre[m] = (lo + hi) * 0.5f;
    }
    auto origin = detail::streaming_origin(positions, mesh_centre, s.cell);
    if (!origin) return origin.error();
    const glm::vec3 work_origin = *origin;
    const std::uint64_t path_rays = std::uint64_t{s.rays} * (std::uint64_t{s.bounces} + 1);
    std::map<glm::ivec3, std::uint64_t, CoordLess> work_cells;
    std::vector<glm::ivec3> probe_cell(probe_count), mesh_cell(lit_mesh_count);
    for (std::size_t i = 0; i < probe_count; ++i) {
      probe_cell[i] = cell_of(positions[i], work_origin, s.cell);
      work_cells[probe_cell[i]] += path_rays + s.occlusion_rays;
    }
    for (std::size_t m = 0; m < lit_mesh_count; ++m) {
      mesh_cell[m] = cell_of(mesh_centre[m], work_origin, s.cell);
      const std::uint64_t items = scene.meshes[m].positions.size() + (tests_of_mesh[m + 1] - tests_of_mesh[m]);
      work_cells[mesh_cell[m]] += items * (kBuriedTestRays + path_rays);
    }
    std::uint64_t total_cost = 0;
    for (const auto& [c, cost] : work_cells) total_cost += cost;
    std::map<glm::ivec3, std::uint32_t, CoordLess> cell_shard;
    {
      XXH3_state_t state;
      XXH3_64bits_reset(&state);
      std::uint64_t prefix = 0;
      std::uint32_t j = 0;
      out.first_cell = out.end_cell = 0;
      bool first_seen = false;
      for (const auto& [c, cost] : work_cells) {
        std::uint32_t k = 0;
        if (total_cost > 0) {
          const double f = (static_cast<double>(prefix) + 0.5 * static_cast<double>(cost)) / static_cast<double>(total_cost);
          k = static_cast<std::uint32_t>(std::min<double>(shard_count - 1, std::floor(f * static_cast<double>(shard_count))));
        }
        cell_shard[c] = k;
        const std::int32_t coord[3] = {c.x, c.y, c.z};
        XXH3_64bits_update(&state, coord, sizeof coord);
        XXH3_64bits_update(&state, &cost, sizeof cost);
        XXH3_64bits_update(&state, &k, sizeof k);
        if (k < shard_index) out.first_cell = out.end_cell = j + 1;
        if (k == shard_index) {
          if (!first_seen) out.first_cell = j;
          first_seen = true;
          out.end_cell = j + 1;
        }
        prefix += cost;
        ++j;
      }
      out.plan_cells = j;
      out.plan_hash = XXH3_64bits_digest(&state);
    }
    // This shard's items, in increasing global index (vertices and tests mesh by mesh).
    for (std::size_t i = 0; i < probe_count; ++i)
      if (cell_shard[probe_cell[i]] == shard_index) share_probes.push_back(i);
    for (std::size_t m = 0; m < lit_mesh_count; ++m) {
      if (cell_shard[mesh_cell[m]] != shard_index) continue;
      share_meshes.push_back(m);
      for (std::size_t g = first_vertex[m]; g < first_vertex[m + 1]; ++g) share_vertices.push_back(g);
      for (std::size_t t = tests_of_mesh[m]; t < tests_of_mesh[m + 1]; ++t) share_tests.push_back(t);
    }
    return {};
  }

  // Calibration (no spec section; the estimate documented in baker/estimate.hpp): a deterministic
  // sample of every phase's items, traced with the bake's threads.
  // Each item is timed in the CPU time of its thread (so neither thread start-up, which the
  // sample would multiply, nor other processes taking the cores for a moment count); a phase
  // takes the sample's mean item time x its items / its threads: its time on idle cores.
  Result<void> calibrate(BakeEstimate& estimate, const BakeStart& before_tracing) {
    const double t_calibration = now_seconds();
    double seconds_left = 0.0;
    double rays_expected = 0.0;
    auto sample_phase = [&](const std::vector<std::size_t>& sample, std::size_t n, auto&& body) {
      if (sample.empty()) return;
      std::vector<double> item_seconds(sample.size(), 0.0);
      std::uint64_t rays = 0;
      std::string error;
      detail::parallel_for(
          sample.size(), threads,
          [&](std::size_t j) {
            const double t0 = thread_cpu_seconds();
            const std::uint64_t cast = body(j);
            item_seconds[j] = thread_cpu_seconds() - t0;
            return cast;
          },
          [](std::size_t, std::uint64_t) {}, rays, error);
      double total = 0.0;
      for (double t : item_seconds) total += t;
      const double scale = static_cast<double>(n) / static_cast<double>(sample.size());
      seconds_left += total * scale / static_cast<double>(std::min<std::size_t>(threads, n));
      rays_expected += static_cast<double>(rays) * scale;
      estimate.calibration_items += sample.size();
    };
    // The sample is of this shard's own items (all of them in a single run).
    const std::vector<std::size_t> probe_sample = calibration_sample(share_probes.size(), threads);
    std::vector<ShardProbe> probe_results(probe_sample.size());
    sample_phase(probe_sample, share_probes.size(),
                 [&](std::size_t j) { return trace_probe_item(share_probes[probe_sample[j]], probe_results[j]); });
    if (s.occlusion_rays > 0) {
      sample_phase(probe_sample, share_probes.size(), [&](std::size_t j) {
        codec::OcclusionFit fit;
        return trace_occlusion_item(share_probes[probe_sample[j]], probe_results[j].position,
                                    (probe_results[j].flags & format::kProbeValid) != 0, fit);
      });
    }
    const std::vector<std::size_t> vertex_sample = calibration_sample(share_vertices.size(), threads);
    sample_phase(vertex_sample, share_vertices.size(), [&](std::size_t j) {
      VertexResult r;
      return trace_vertex_item(share_vertices[vertex_sample[j]], r);
    });
    const std::vector<std::size_t> test_sample = calibration_sample(share_tests.size(), threads);
    sample_phase(test_sample, share_tests.size(), [&](std::size_t j) {
      TestPoint tp = tests[share_tests[test_sample[j]]];
      return trace_test_item(share_tests[test_sample[j]], tp);
    });
    const double now = now_seconds();
    estimate.calibration_seconds = now - t_calibration;
    estimate.seconds = (now - t_start) + seconds_left;
    estimate.rays_expected = static_cast<std::uint64_t>(rays_expected);
    if (!before_tracing(estimate)) {
      return Error{ErrorCode::kCancelled, "bake cancelled before tracing"};
    }
    return {};
  }

  // Phase 1 (lighting.md 7.1, 7.4): this shard's probes.
  Result<void> trace_probes() {
    out.probes.resize(share_probes.size());
    auto probes_ok = run_phase("probes", share_probes.size(), [&](std::size_t j) -> std::uint64_t {
      const std::size_t i = share_probes[j];
      ShardProbe& sp = out.probes[j];
      sp.index = static_cast<std::uint32_t>(i);
      return trace_probe_item(i, sp);
    });
    if (!probes_ok) return probes_ok.error();
    return {};
  }

  // Phase 2 (spec/records/occlusion.md): the occlusion cubes of this shard's probes, when
  // occlusion rays are asked for.
  Result<void> trace_occlusion() {
    if (s.occlusion_rays > 0) {
      auto occ_ok = run_phase("occlusion", share_probes.size(), [&](std::size_t j) -> std::uint64_t {
        ShardProbe& sp = out.probes[j];
        return trace_occlusion_item(sp.index, sp.position, (sp.flags & format::kProbeValid) != 0, sp.fit);
      });
      if (!occ_ok) return occ_ok.error();
    }
    return {};
  }

  // Phase 3 (lighting.md 8): the vertices of this shard's meshes, when vertices are lit.
  Result<void> trace_vertices() {
    vertex_results.resize(share_vertices.size());
    if (lit_vertices) {
      auto v_ok = run_phase("vertices", share_vertices.size(), [&](std::size_t j) -> std::uint64_t {
        return trace_vertex_item(share_vertices[j], vertex_results[j]);
      });
      if (!v_ok) return v_ok.error();
      owner = {};
      adj_offset = {};
      adj_tris = {};
    }
    // Where each shard mesh's vertices start in vertex_results.
    local_first.assign(share_meshes.size() + 1, 0);
    for (std::size_t k = 0; k < share_meshes.size(); ++k) {
      const std::size_t m = share_meshes[k];
      local_first[k + 1] = local_first[k] + (first_vertex[m + 1] - first_vertex[m]);
    }
    return {};
  }

  // Phase 4 (lighting.md 10): the mesh tests of this shard's meshes (interpolated from their
  // own vertices), when mesh lighting is automatic.
  Result<void> trace_mesh_tests() {
    if (test_meshes) {
      std::size_t k = 0;
      for (std::size_t t : share_tests) {
        TestPoint& tp = tests[t];
        while (share_meshes[k] != tp.mesh) ++k;
        const MeshInstance& mesh = scene.meshes[tp.mesh];
        const std::uint32_t a = mesh.indices[tp.first_index], b = mesh.indices[tp.first_index + 1],
                            c = mesh.indices[tp.first_index + 2];
        const std::size_t g = local_first[k];
        tp.interpolated = tp.bary.x * vertex_results[g + a].irradiance + tp.bary.y * vertex_results[g + b].irradiance +
                          tp.bary.z * vertex_results[g + c].irradiance;
      }
      auto t_ok = run_phase("mesh tests", share_tests.size(),
                            [&](std::size_t j) -> std::uint64_t { return trace_test_item(share_tests[j], tests[share_tests[j]]); });
      if (!t_ok) return t_ok.error();
    }
    return {};
  }

  // The shard (spec/shard.md 3): what merge_shards needs of every traced item, and the bake's
  // global figures.
  ShardData finish() {
    out.metadata_json = detail::metadata_json(scene, sky, s, s.occlusion_rays > 0 ? occlusion_max : 0.0f, grid);
    out.shard_index = shard_index;
    out.shard_count = shard_count;
    out.probe_count = static_cast<std::uint32_t>(probe_count);
    out.mesh_count = static_cast<std::uint32_t>(lit_mesh_count);
    out.vertex_count = vertex_total;
    out.test_count = static_cast<std::uint32_t>(tests.size());
    out.grid = grid;
    out.grid_origin = grid_origin;
    out.dims = dims;
    out.spacing = s.spacing;
    out.occlusion_max_distance = s.occlusion_rays > 0 ? occlusion_max : 0.0f;
    out.cell_size = s.cell;
    out.keep_authoring = s.keep_authoring;
    out.test_meshes = test_meshes;
    out.occlusion_model = s.occlusion_model;
    out.mesh_lighting = s.mesh_lighting == MeshLightingChoice::kProbes ? format::MeshLighting::kProbes : format::MeshLighting::kVertex;
    out.meshes.resize(share_meshes.size());
    {
      std::size_t t = 0;
      for (std::size_t k = 0; k < share_meshes.size(); ++k) {
        const std::size_t m = share_meshes[k];
        const MeshInstance& mesh = scene.meshes[m];
        ShardMesh& sm = out.meshes[k];
        sm.index = static_cast<std::uint32_t>(m);
        sm.gltf_node = mesh.gltf_node;
        sm.gltf_mesh = mesh.gltf_mesh;
        sm.gltf_primitive = mesh.gltf_primitive;
        sm.gltf_instance = mesh.gltf_instance;
        detail::mesh_bounds(mesh, sm.bounds_min, sm.bounds_max);
        const std::size_t nv = local_first[k + 1] - local_first[k];
        sm.vertices.resize(nv);
        sm.refined.resize(nv);
        if (s.keep_vertex_rgb) {
          sm.rgb.resize(nv);
          sm.sample.resize(nv);
        }
        for (std::size_t v = 0; v < nv; ++v) {
          const VertexResult& r = vertex_results[local_first[k] + v];
          sm.vertices[v] = r.lum;
          sm.refined[v] = r.refined ? 1 : 0;
          if (s.keep_vertex_rgb) {
            sm.rgb[v] = r.rgb;
            sm.sample[v] = r.sample;
          }
          sm.brightest = std::max(sm.brightest, r.irradiance);
        }
        for (; t < share_tests.size() && tests[share_tests[t]].mesh == m; ++t) {
          const TestPoint& tp = tests[share_tests[t]];
          sm.tests.push_back(ShardTest{tp.area, tp.interpolated, tp.traced, tp.buried});
        }
      }
    }
    out.phases = std::move(phases);
    out.seconds = now_seconds() - t_start;
    return std::move(out);
  }
};

}  // namespace

Result<ShardData> bake_shard(const Scene& scene, const Sky& sky, const BakeSettings& s, std::uint32_t shard_index,
                             std::uint32_t shard_count, const BakeProgress& progress, const BakeStart& before_tracing) {
  const double t_start = now_seconds();
  if (shard_count == 0 || shard_index >= shard_count || shard_count > kMaxShards) {
    return bad_setting("shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) +
                       ": expected K/N with 0 <= K < N <= " + std::to_string(kMaxShards));
  }
  if (auto ok = detail::check_settings(s); !ok) return ok.error();
  const unsigned threads = detail::bake_threads(s);

  // The estimate is made first: it checks everything bake() would refuse, the same way.
  BakeEstimate estimate;
  if (before_tracing) {
    auto e = estimate_bake(scene, sky, s);
    if (!e) return e.error();
    estimate = *e;
  }

  ShardRun run(scene, sky, s, shard_index, shard_count, progress, threads, t_start);
  if (auto ok = run.place_probes(); !ok) return ok.error();
  if (auto ok = run.make_tracer(); !ok) return ok.error();
  if (auto ok = run.build_bounce_cache(); !ok) return ok.error();
  run.prepare_vertices();
  run.place_mesh_tests();
  if (auto ok = run.plan_work(); !ok) return ok.error();
  if (before_tracing) {
    if (auto ok = run.calibrate(estimate, before_tracing); !ok) return ok.error();
    run.tracer->reset_bounce_cache();
  }
  if (auto ok = run.trace_probes(); !ok) return ok.error();
  if (auto ok = run.trace_occlusion(); !ok) return ok.error();
  if (auto ok = run.trace_vertices(); !ok) return ok.error();
  if (auto ok = run.trace_mesh_tests(); !ok) return ok.error();
  return run.finish();
}

Result<BakeOutput> bake(const Scene& scene, const Sky& sky, const BakeSettings& s, const BakeProgress& progress,
                        const BakeStart& before_tracing) {
  const double t_start = now_seconds();
  // The one-shard bake assembled by the merge's own code: a merge of shards cannot differ.
  auto shard = bake_shard(scene, sky, s, 0, 1, progress, before_tracing);
  if (!shard) return shard.error();
  auto out = merge_shards(std::span<const ShardData>(&*shard, 1));
  if (!out) return out.error();
  out->report.seconds = now_seconds() - t_start;
  out->report.rays_per_second = out->report.seconds > 0.0 ? static_cast<double>(out->report.rays_traced) / out->report.seconds : 0.0;
  return out;
}

Result<void> write_bake(const std::string& path, const BakeOutput& output) {
  if (auto w = format::write_bake_file(path, output.data); !w) return detail::from_format(w.error());
  return {};
}

std::string_view vertex_lighting_name(VertexLighting v) { return v == VertexLighting::kAll ? "all" : "none"; }

std::optional<VertexLighting> parse_vertex_lighting(std::string_view name) {
  if (name == "all") return VertexLighting::kAll;
  if (name == "none") return VertexLighting::kNone;
  return std::nullopt;
}

std::string_view mesh_lighting_name(MeshLightingChoice m) {
  switch (m) {
    case MeshLightingChoice::kAuto: return "auto";
    case MeshLightingChoice::kVertex: return "vertex";
    case MeshLightingChoice::kProbes: return "probes";
  }
  return "auto";
}

std::optional<MeshLightingChoice> parse_mesh_lighting(std::string_view name) {
  if (name == "auto") return MeshLightingChoice::kAuto;
  if (name == "vertex") return MeshLightingChoice::kVertex;
  if (name == "probes") return MeshLightingChoice::kProbes;
  return std::nullopt;
}

}  // namespace overcast::baker
