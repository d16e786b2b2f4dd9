// Baker throughput against the Embree ceiling, and how bake time scales.
//
//   BM_ClosestHitVsRawEmbree   the baker's occlusion rays (Tracer::closest_distances) and a raw
//                              rtcIntersect1 loop over the same scene and the same rays, timed
//                              alternately in one process: counter ratio = baker / raw rays/s.
//   BM_BakeTraceVsReplay/scene/threads   the probe and vertex phases of a whole bake against raw
//       Embree replaying exactly the rays that bake cast. scene 0: the demo scene with `overcast
//       demo`'s settings (1 m probe spacing, 96 rays, 2 bounces); scene 1: the city district
//       scenes::city, 2 x 2 blocks (seed 1), 4 m spacing, 32 rays, 2 bounces. The bake runs once with a baker::RayRecorder that records every ray of the
//       "probes" and "vertices" phases (origin, direction, tnear, tfar; per thread, in the
//       order that thread cast them); then each iteration times a bake without the recorder
//       (its PhaseReport seconds, thread start to join) and two replays of the recorded rays on
//       the same number of threads over an Embree scene built like the tracer's (robust, high
//       quality, geometry id = mesh index):
//         replay1  a plain rtcIntersect1 loop, one call per recorded ray;
//         replay1M each run of at least 8 rays sharing an origin (a probe's or vertex's
//                  primary rays, an occlusion test's) cast as one rtcIntersect1M stream with
//                  the default (incoherent) context, in recorded order, as the tracer casts
//                  them; every other ray as in replay1;
//         replayM  the same runs sorted by baker::direction_order_key and cast with a
//                  coherent context (packets of neighbouring directions).
//       Counters: ratio = baker rays/s / replay1 rays/s (the honest "x of raw Embree"),
//       ratio_1M = baker / replay1M (what the baker's own work around Embree costs),
//       ratio_stream = baker / replayM; Mrays/s of all four.
//   BM_EmbreeCeiling/scene   what Embree itself allows for those recorded rays (scene as above,
//       1 thread, one list in bake order): the plain rtcIntersect1 loop over the baker's build
//       against the same loop with flush-to-zero/denormals-are-zero set (x_ftz), over quads made
//       of triangle pairs (x_quads), and without RTC_SCENE_FLAG_ROBUST (x_nonrobust); *_escaped
//       counts the rays that met nothing: more escapes than "plain" are rays leaking through
//       shared edges, which is why the baker cannot drop robust mode.
//   BM_BakeScaling/probes/rays/triangles   a whole bake; ns_per_probe_ray should stay flat.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>
#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>

#include <overcast/scenes/city.hpp>

#include "demo_scene.hpp"

namespace {

using namespace overcast;

void add_quad(baker::Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 albedo) {
  baker::MeshInstance m;
  m.positions = {a, b, c, d};
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  m.normals = {n, n, n, n};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.albedo_factor = albedo;
  s.meshes.push_back(m);
}

/// A room with a window on a ground plane subdivided into about `triangles` triangles.
baker::Scene bench_scene(int triangles) {
  baker::Scene s;
  const int n = std::max(1, static_cast<int>(std::sqrt(triangles / 2.0)));
  baker::MeshInstance g;
  const float half = 20.0f;
  for (int z = 0; z <= n; ++z) {
    for (int x = 0; x <= n; ++x) {
      // A gentle height field so the BVH is not trivially flat.
      const float px = -half + 2 * half * x / n, pz = -half + 2 * half * z / n;
      g.positions.push_back({px, 0.05f * std::sin(px) * std::cos(pz) - 0.1f, pz});
      g.normals.push_back({0, 1, 0});
    }
  }
  for (int z = 0; z < n; ++z) {
    for (int x = 0; x < n; ++x) {
      const std::uint32_t i = z * (n + 1) + x;
      g.indices.insert(g.indices.end(), {i, i + n + 1, i + 1, i + 1, i + n + 1, i + n + 2});
    }
  }
  g.albedo_factor = glm::vec3(0.4f);
  s.meshes.push_back(g);
  const glm::vec3 w(0.7f);
  add_quad(s, {0, 3, 0}, {4, 3, 0}, {4, 3, 4}, {0, 3, 4}, w);
  add_quad(s, {0, 0, 0}, {0, 3, 0}, {0, 3, 4}, {0, 0, 4}, w);
  add_quad(s, {0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}, w);
  add_quad(s, {0, 0, 4}, {0, 3, 4}, {4, 3, 4}, {4, 0, 4}, w);
  add_quad(s, {4, 0, 0}, {4, 0, 4}, {4, 1, 4}, {4, 1, 0}, w);
  add_quad(s, {4, 2, 0}, {4, 2, 4}, {4, 3, 4}, {4, 3, 0}, w);
  return s;
}

std::vector<glm::vec3> probe_grid() {
  std::vector<glm::vec3> p;
  for (int z = -2; z <= 6; z += 2) {
    for (int x = -2; x <= 6; x += 2) {
      for (int y = 1; y <= 2; ++y) p.push_back({x + 0.5f, y + 0.25f, z + 0.5f});
    }
  }
  return p;
}

RTCRayHit ray_hit(const baker::TracedRay& r) {
  RTCRayHit rh;  // NOLINT(cppcoreguidelines-pro-type-member-init): every field Embree reads is set below, as the tracer does
  rh.ray.org_x = r.origin.x;
  rh.ray.org_y = r.origin.y;
  rh.ray.org_z = r.origin.z;
  rh.ray.dir_x = r.dir.x;
  rh.ray.dir_y = r.dir.y;
  rh.ray.dir_z = r.dir.z;
  rh.ray.tnear = r.tnear;
  rh.ray.tfar = r.tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

/// How RawEmbree builds its scene. The defaults are the baker's own build (baker/src/tracer.cpp,
/// Tracer::create): robust, high quality, triangles, the thread's default float mode.
struct RawBuild {
  bool robust = true;
  bool quads = false;  ///< consecutive triangles (a,b,c),(a,c,d) as one Embree quad a,b,c,d
};

/// The ceiling: plain Embree over its own scene of the same triangles, built as
/// baker/src/tracer.cpp (Tracer::create) builds the baker's: robust, high quality, geometry id =
/// mesh index (or as RawBuild says). Opaque scenes only (no alpha filter).
struct RawEmbree {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  explicit RawEmbree(const baker::Scene& s, RawBuild build = {}) {
    if (build.robust) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
      const auto& m = s.meshes[i];
      if (m.triangle_count() == 0 || m.positions.empty()) continue;
      std::vector<unsigned> index;
      unsigned corners = 3;
      if (!build.quads) {
        index.assign(m.indices.begin(), m.indices.end());
      } else {  // a lone triangle is a quad with its last corner repeated
        corners = 4;
        const auto& t = m.indices;
        for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
          if (k + 5 < t.size() && t[k + 3] == t[k] && t[k + 4] == t[k + 2]) {
            index.insert(index.end(), {t[k], t[k + 1], t[k + 2], t[k + 5]});
            k += 3;
          } else {
            index.insert(index.end(), {t[k], t[k + 1], t[k + 2], t[k + 2]});
          }
        }
      }
      RTCGeometry g = rtcNewGeometry(device, build.quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                                                 build.quads ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3,
                                                                 4 * corners, index.size() / corners));
      for (std::size_t k = 0; k < m.positions.size(); ++k) {
        v[3 * k] = m.positions[k].x;
        v[3 * k + 1] = m.positions[k].y;
        v[3 * k + 2] = m.positions[k].z;
      }
      std::copy(index.begin(), index.end(), idx);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(scene, g, static_cast<unsigned>(i));
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
  }
  RawEmbree(const RawEmbree&) = delete;
  RawEmbree& operator=(const RawEmbree&) = delete;
  ~RawEmbree() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  /// One closest-hit query as a plain loop makes it.
  RTCRayHit closest(const baker::TracedRay& r) const {
    RTCIntersectContext ctx{};
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = ray_hit(r);
    rtcIntersect1(scene, &ctx, &rh);
    return rh;
  }
  /// The hit distance, or 0 for a miss.
  float cast(const baker::TracedRay& r) const {
    const RTCRayHit rh = closest(r);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? 0.0f : rh.ray.tfar;
  }
  /// True when the ray meets nothing (a hit at t = 0, from an origin on a surface, is a hit).
  bool escapes(const baker::TracedRay& r) const { return closest(r).hit.geomID == RTC_INVALID_GEOMETRY_ID; }
  float trace(glm::vec3 o, const std::vector<glm::vec3>& dirs, float tmax) const {
    float sum = 0;
    for (const glm::vec3& d : dirs) {
      const float t = cast(baker::TracedRay{o, d, 0.0f, tmax});
      sum += t > 0.0f ? t : tmax;
    }
    return sum;
  }
  /// replay1M (coherent = false) or replayM over one thread's rays: a run of at least 8 rays
  /// from one origin goes as one rtcIntersect1M stream, sorted by direction when coherent.
  float cast_streams(const std::vector<baker::TracedRay>& rays, bool coherent) const {
    float sum = 0.0f;
    std::vector<std::uint64_t> order;
    std::vector<RTCRayHit> batch;
    RTCIntersectContext ctx{};
    rtcInitIntersectContext(&ctx);
    if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (std::size_t i = 0; i < rays.size();) {
      std::size_t j = i + 1;
      while (j < rays.size() && rays[j].origin == rays[i].origin) ++j;
      if (j - i < 8) {
        for (; i < j; ++i) sum += cast(rays[i]);
        continue;
      }
      order.clear();
      for (std::size_t k = i; k < j; ++k) {
        order.push_back((std::uint64_t{coherent ? baker::direction_order_key(rays[k].dir) : 0u} << 32) | k);
      }
      if (coherent) std::sort(order.begin(), order.end());
      batch.clear();
      for (const std::uint64_t o : order) batch.push_back(ray_hit(rays[o & 0xFFFFFFFFu]));
      rtcIntersect1M(scene, &ctx, batch.data(), static_cast<unsigned>(batch.size()), sizeof(RTCRayHit));
      for (const RTCRayHit& rh : batch) sum += rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? 0.0f : rh.ray.tfar;
      i = j;
    }
    return sum;
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_ClosestHitVsRawEmbree(benchmark::State& state) {
  const baker::Scene scene = bench_scene(20000);
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  auto tracer = baker::Tracer::create(scene, sky);
  const RawEmbree raw(scene);
  const auto probes = probe_grid();
  const std::uint32_t rays = 256;
  std::vector<std::vector<glm::vec3>> dirs(probes.size(), std::vector<glm::vec3>(rays));
  for (std::size_t i = 0; i < probes.size(); ++i) baker::stratified_sphere(rays, baker::stream_id(1, 2, i), dirs[i]);
  std::vector<float> out(rays);
  double t_raw = 0, t_baker = 0;
  std::uint64_t n = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    float sum = 0;
    for (std::size_t i = 0; i < probes.size(); ++i) sum += raw.trace(probes[i], dirs[i], 8.0f);
    t_raw += seconds_since(t0);
    benchmark::DoNotOptimize(sum);
    t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < probes.size(); ++i) tracer->closest_distances(probes[i], dirs[i], 8.0f, out);
    t_baker += seconds_since(t0);
    benchmark::DoNotOptimize(out.data());
    n += probes.size() * rays;
  }
  state.counters["raw_Mrays_s"] = n / t_raw / 1e6;
  state.counters["baker_Mrays_s"] = n / t_baker / 1e6;
  state.counters["ratio"] = t_raw / t_baker;
}
BENCHMARK(BM_ClosestHitVsRawEmbree)->Unit(benchmark::kMillisecond);

const char* const kPhases[] = {"probes", "vertices"};

/// Every ray of every phase, per thread, in the order each thread cast them.
class PhaseRecorder final : public baker::RayRecorder {
 public:
  void begin_phase(std::string_view name) override {
    std::lock_guard<std::mutex> lock(mutex_);
    phase_ = std::string(name);
  }
  void record(std::span<const baker::TracedRay> rays) override {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& list = phases_[phase_][std::this_thread::get_id()];
    list.insert(list.end(), rays.begin(), rays.end());
  }
  std::vector<std::vector<baker::TracedRay>> take(const std::string& phase) {
    std::vector<std::vector<baker::TracedRay>> out;
    for (auto& [id, list] : phases_[phase]) out.push_back(std::move(list));
    return out;
  }

 private:
  std::mutex mutex_;
  std::string phase_;
  std::map<std::string, std::map<std::thread::id, std::vector<baker::TracedRay>>> phases_;
};

/// Wall seconds to cast every thread's list on its own thread (thread start to join).
template <class Cast>
double replay(const std::vector<std::vector<baker::TracedRay>>& lists, Cast&& cast) {
  std::vector<float> sums(lists.size(), 0.0f);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < lists.size(); ++t) pool.emplace_back([&, t] { sums[t] = cast(lists[t]); });
  for (auto& th : pool) th.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  benchmark::DoNotOptimize(std::accumulate(sums.begin(), sums.end(), 0.0f));
  return seconds;
}

/// The scene and settings of BM_BakeTraceVsReplay's first argument.
std::pair<baker::Scene, baker::BakeSettings> bench_bake(int which, unsigned threads) {
  baker::BakeSettings s;
  s.seed = 1;
  s.threads = threads;
  s.bounces = 2;
  if (which == 0) {  // as cmd_demo.cpp bakes
    s.spacing = 1.0f;
    s.rays = 96;
    s.occlusion_rays = 96;
    s.cell = 8.0f;
    return {tools::make_demo_scene().scene, s};
  }
  s.spacing = 4.0f;
  s.rays = 32;
  s.occlusion_rays = 32;
  scenes::CityOptions city;
  city.blocks_x = city.blocks_z = 2;
  return {scenes::city(city), s};
}

/// The rays of the "probes" and "vertices" phases of one bake of `scene` (per phase, per thread,
/// in the order each thread cast them); false (and the bench skipped) when the scene has alpha
/// or the recorder's count differs from the bake's report.
bool record_bake_rays(benchmark::State& state, const baker::Scene& scene, const baker::Sky& sky,
                      baker::BakeSettings settings, std::vector<std::vector<baker::TracedRay>> (&lists)[2],
                      std::uint64_t& rays) {
  for (const auto& m : scene.meshes) {
    if (m.alpha_mode != baker::AlphaMode::kOpaque) {
      state.SkipWithError("the replay has no alpha filter: the scene must be opaque");
      return false;
    }
  }
  PhaseRecorder recorder;
  settings.ray_recorder = &recorder;
  auto recorded = baker::bake(scene, sky, settings);
  if (!recorded) {
    state.SkipWithError(recorded.error().message.c_str());
    return false;
  }
  rays = 0;
  for (int p = 0; p < 2; ++p) {
    lists[p] = recorder.take(kPhases[p]);
    std::uint64_t n = 0;
    for (const auto& l : lists[p]) n += l.size();
    std::uint64_t reported = 0;
    for (const auto& ph : recorded->report.phases) {
      if (ph.name == kPhases[p]) reported = ph.rays_traced;
    }
    if (n != reported || n == 0) {
      state.SkipWithError("the recorder saw a different number of rays than the bake reports");
      return false;
    }
    rays += n;
  }
  return true;
}

void BM_BakeTraceVsReplay(benchmark::State& state) {
  auto [scene, settings] = bench_bake(static_cast<int>(state.range(0)), static_cast<unsigned>(state.range(1)));
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  std::vector<std::vector<baker::TracedRay>> lists[2];
  std::uint64_t rays = 0;
  if (!record_bake_rays(state, scene, sky, settings, lists, rays)) return;
  const RawEmbree raw(scene);
  const auto one = [&](const std::vector<baker::TracedRay>& l) {
    float sum = 0.0f;
    for (const auto& r : l) sum += raw.cast(r);
    return sum;
  };
  const auto incoherent = [&](const std::vector<baker::TracedRay>& l) { return raw.cast_streams(l, false); };
  const auto sorted = [&](const std::vector<baker::TracedRay>& l) { return raw.cast_streams(l, true); };

  double t_baker = 0, t_one = 0, t_incoherent = 0, t_sorted = 0;
  for (auto _ : state) {
    auto r = baker::bake(scene, sky, settings);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    for (const auto& ph : r->report.phases) {
      if (ph.name == kPhases[0] || ph.name == kPhases[1]) t_baker += ph.seconds;
    }
    for (int p = 0; p < 2; ++p) {
      t_one += replay(lists[p], one);
      t_incoherent += replay(lists[p], incoherent);
      t_sorted += replay(lists[p], sorted);
    }
  }
  const double n = static_cast<double>(rays) * static_cast<double>(state.iterations());
  state.counters["baker_Mrays_s"] = n / t_baker / 1e6;
  state.counters["replay1_Mrays_s"] = n / t_one / 1e6;
  state.counters["replay1M_Mrays_s"] = n / t_incoherent / 1e6;
  state.counters["replayM_Mrays_s"] = n / t_sorted / 1e6;
  state.counters["ratio"] = t_one / t_baker;
  state.counters["ratio_1M"] = t_incoherent / t_baker;
  state.counters["ratio_stream"] = t_sorted / t_baker;
  state.counters["rays"] = static_cast<double>(rays);
}
BENCHMARK(BM_BakeTraceVsReplay)->ArgsProduct({{0, 1}, {1, 2}})->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Sets the calling thread's MXCSR flush-to-zero and denormals-are-zero bits (Embree's advice).
void set_flush_to_zero(bool on) {
  _MM_SET_FLUSH_ZERO_MODE(on ? _MM_FLUSH_ZERO_ON : _MM_FLUSH_ZERO_OFF);
  _MM_SET_DENORMALS_ZERO_MODE(on ? _MM_DENORMALS_ZERO_ON : _MM_DENORMALS_ZERO_OFF);
}

void BM_EmbreeCeiling(benchmark::State& state) {
  auto [scene, settings] = bench_bake(static_cast<int>(state.range(0)), 1);
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  std::vector<std::vector<baker::TracedRay>> lists[2];
  std::uint64_t rays = 0;
  if (!record_bake_rays(state, scene, sky, settings, lists, rays)) return;
  std::vector<baker::TracedRay> all;
  for (const auto& phase : lists) {
    for (const auto& l : phase) all.insert(all.end(), l.begin(), l.end());
  }
  struct Variant {
    const char* name;
    RawBuild build;
    bool flush_to_zero;
  };
  const Variant variants[] = {{"plain", {}, false},
                              {"ftz", {}, true},
                              {"quads", {true, true}, false},
                              {"nonrobust", {false, false}, false}};
  std::vector<std::unique_ptr<RawEmbree>> raws;
  for (const Variant& v : variants) raws.push_back(std::make_unique<RawEmbree>(scene, v.build));
  double seconds[4] = {0, 0, 0, 0};
  std::uint64_t misses[4] = {0, 0, 0, 0};
  for (auto _ : state) {
    for (std::size_t v = 0; v < 4; ++v) {  // in turn, so a load change on the machine hits all alike
      set_flush_to_zero(variants[v].flush_to_zero);
      std::uint64_t missed = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& r : all) missed += raws[v]->escapes(r) ? 1u : 0u;
      seconds[v] += seconds_since(t0);
      set_flush_to_zero(false);
      misses[v] = missed;
    }
  }
  for (std::size_t v = 0; v < 4; ++v) {
    const std::string name = variants[v].name;
    state.counters[name + "_Mrays_s"] = static_cast<double>(all.size()) * static_cast<double>(state.iterations()) / seconds[v] / 1e6;
    if (v > 0) state.counters["x_" + name] = seconds[0] / seconds[v];
    state.counters[name + "_escaped"] = static_cast<double>(misses[v]);
  }
  state.counters["rays"] = static_cast<double>(all.size());
}
BENCHMARK(BM_EmbreeCeiling)->Arg(0)->Arg(1)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BakeScaling(benchmark::State& state) {
  const baker::Scene scene = bench_scene(static_cast<int>(state.range(2)));
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  baker::BakeSettings s;
  s.rays = static_cast<std::uint32_t>(state.range(1));
  s.occlusion_rays = s.rays;
  s.bounces = 2;
  s.vertex_lighting = baker::VertexLighting::kNone;
  s.threads = 1;
  const int probes = static_cast<int>(state.range(0));
  for (int i = 0; i < probes; ++i) s.probes.push_back({-3.0f + 0.37f * (i % 23), 0.5f + 0.11f * (i % 19), -3.0f + 0.29f * (i % 31)});
  double seconds = 0;
  for (auto _ : state) {
    auto r = baker::bake(scene, sky, s);
    if (!r.ok()) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    seconds += r->report.seconds;
  }
  state.counters["ns_per_probe_ray"] = seconds / state.iterations() / (double(probes) * s.rays) * 1e9;
  state.counters["triangles"] = static_cast<double>(scene.triangle_count());
}
BENCHMARK(BM_BakeScaling)
    ->Args({64, 64, 2000})
    ->Args({256, 64, 2000})
    ->Args({64, 256, 2000})
    ->Args({256, 256, 2000})
    ->Args({256, 256, 200000})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
