// Baker throughput against the Embree ceiling, and how bake time scales.
//
//   BM_ClosestHitVsRawEmbree   the baker's occlusion rays (Tracer::closest_distances) and a raw
//                              rtcIntersect1 loop over the same scene and the same rays, timed
//                              alternately in one process: counter ratio = baker / raw rays/s.
//   BM_ProbeTraceVsRawEmbree   the same for whole probe tracing (paths + sky + SH projection);
//                              the raw loop casts the probe's primary rays only, so with
//                              bounces > 0 the baker's rate also includes the slower incoherent
//                              bounce rays (arg = bounces).
//   BM_BakeScaling/probes/rays/triangles   a whole bake; ns_per_probe_ray should stay flat.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>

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

/// The ceiling: a plain rtcIntersect1 loop over its own Embree scene of the same triangles.
struct RawEmbree {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  explicit RawEmbree(const baker::Scene& s) {
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
      const auto& m = s.meshes[i];
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangle_count()));
      for (std::size_t k = 0; k < m.positions.size(); ++k) {
        v[3 * k] = m.positions[k].x;
        v[3 * k + 1] = m.positions[k].y;
        v[3 * k + 2] = m.positions[k].z;
      }
      for (std::size_t k = 0; k < m.indices.size(); ++k) idx[k] = m.indices[k];
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
  }
  ~RawEmbree() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  float trace(glm::vec3 o, const std::vector<glm::vec3>& dirs, float tmax) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    float sum = 0;
    for (const glm::vec3& d : dirs) {
      RTCRayHit rh{};
      rh.ray.org_x = o.x;
      rh.ray.org_y = o.y;
      rh.ray.org_z = o.z;
      rh.ray.dir_x = d.x;
      rh.ray.dir_y = d.y;
      rh.ray.dir_z = d.z;
      rh.ray.tnear = 0;
      rh.ray.tfar = tmax;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      sum += rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? tmax : rh.ray.tfar;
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

void BM_ProbeTraceVsRawEmbree(benchmark::State& state) {
  const baker::Scene scene = bench_scene(20000);
  const baker::Sky sky = baker::Sky::cie_overcast(1.0f);
  auto tracer = baker::Tracer::create(scene, sky);
  const RawEmbree raw(scene);
  const auto probes = probe_grid();
  const std::uint32_t rays = 256;
  std::vector<glm::vec3> dirs(rays);
  double t_raw = 0, t_baker = 0;
  std::uint64_t raw_rays = 0, baker_rays = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < probes.size(); ++i) {
      const std::uint64_t stream = baker::stream_id(1, 1, i);
      auto t0 = std::chrono::steady_clock::now();
      const baker::ProbeTrace t = tracer->trace_probe(probes[i], rays, static_cast<std::uint32_t>(state.range(0)), stream);
      t_baker += seconds_since(t0);
      baker_rays += t.rays;
      benchmark::DoNotOptimize(t.radiance.c[0]);
      // The raw loop casts the primary rays of the same probe (same directions), unbounded.
      baker::stratified_sphere(rays, stream, dirs);
      t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(raw.trace(probes[i], dirs, 1e30f));
      t_raw += seconds_since(t0);
      raw_rays += rays;
    }
  }
  const double raw_rate = raw_rays / t_raw, baker_rate = baker_rays / t_baker;
  state.counters["raw_Mrays_s"] = raw_rate / 1e6;
  state.counters["baker_Mrays_s"] = baker_rate / 1e6;
  state.counters["ratio"] = baker_rate / raw_rate;
}
BENCHMARK(BM_ProbeTraceVsRawEmbree)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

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
