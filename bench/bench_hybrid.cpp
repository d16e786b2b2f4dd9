// Hybrid vertex luminance (4 bytes a vertex, the probes' chroma) against a 16-byte RGB vertex
// baseline (the baker's own RGB irradiance at each vertex, 3 floats + padding) and against the
// probes alone (issue 10, item 5).
//   bench_hybrid              per-vertex cost of turning stored data into irradiance: decode +
//                             combine with a probe chroma (hybrid) as a ratio against loading RGB
//                             floats, measured in the same iteration (x_rgb16)
//   bench_hybrid --study      bakes the quality suite's room with a window, faces in 0.5 m quads,
//                             grey and with a red and a green wall, with baker::bake at 1 m
//                             spacing (vertices lit, keep_vertex_rgb), and compares at points on
//                             every inner face with Tracer::irradiance; prints the markdown table
//                             of bench/README.md
//       [--paths N]           reference paths per point (default 2048)
//       [--threads N]         bake and reference threads (default 1; the output does not depend on it)
//       [--rays N]            bake rays per probe and vertex (default 256, the bake's default)
// Deterministic: fixed bake seed, per-point random streams (baker::stream_id).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/runtime/lighting.hpp>

#include "../tests/baker/scene_builders.hpp"

namespace bk = overcast::baker;
namespace oc = overcast::codec;
namespace rd = overcast::render;
namespace rt = overcast::runtime;

namespace {

constexpr std::uint64_t kSeed = 1;
constexpr std::uint32_t kBounces = 3;
constexpr std::uint32_t kPhaseReference = 111;  // stream phase of this benchmark's reference
constexpr float kCell = 0.5f;                   // faces split into quads of this size
constexpr float kFloor = 0.01f;                 // errors divide by max(lum(ref), 1% of pi)

// ---- the scene: the quality suite's window room, one mesh per box so walls can be coloured --

struct Builder {
  bk::Scene& scene;
  void box(glm::vec3 lo, glm::vec3 hi, glm::vec3 albedo) {
    bk::MeshInstance m;
    m.gltf_node = m.gltf_mesh = static_cast<std::uint32_t>(scene.meshes.size());
    m.albedo_factor = albedo;
    overcast::test::append_split_box(m, lo, hi, kCell);
    scene.meshes.push_back(std::move(m));
  }
};

constexpr float kX = 3, kY = 4, kZ = 3, kWall = 0.2f;  // interior [-3,3] x [0,4] x [-3,3]

bk::Scene window_room(glm::vec3 minus_x_wall, glm::vec3 minus_z_wall) {
  bk::Scene s;
  const glm::vec3 grey(0.5f);
  Builder b{s};
  b.box({-8, -0.4f, -8}, {8, -0.2f, 8}, grey);  // ground (a slab, its top 0.2 m below the floor)
  const float t = kWall;
  b.box({-kX - t, -t, -kZ - t}, {kX + t, 0, kZ + t}, grey);
  b.box({-kX - t, kY, -kZ - t}, {kX + t, kY + t, kZ + t}, grey);
  b.box({-kX - t, 0, -kZ - t}, {-kX, kY, kZ + t}, minus_x_wall);
  b.box({-kX, 0, -kZ - t}, {kX, kY, -kZ}, minus_z_wall);
  b.box({-kX, 0, kZ}, {kX, kY, kZ + t}, grey);
  b.box({kX, 0, -kZ - t}, {kX + t, 1, kZ + t}, grey);  // +X wall around a window y 1..2.5, z -1..1
  b.box({kX, 2.5f, -kZ - t}, {kX + t, kY, kZ + t}, grey);
  b.box({kX, 1, -kZ - t}, {kX + t, 2.5f, -1}, grey);
  b.box({kX, 1, 1}, {kX + t, 2.5f, kZ + t}, grey);
  return s;
}

bool interior(const glm::vec3& p) {
  const float e = 1e-3f;
  return p.x > -kX - e && p.x < kX + e && p.y > -e && p.y < kY + e && p.z > -kZ - e && p.z < kZ + e;
}

// ---- the three ways of lighting a surface point ----------------------------------------------

struct Point {
  glm::vec3 p, n;
  std::uint32_t v[3];  ///< global vertex indices (data.vertices order)
  glm::vec3 w;         ///< barycentric weights
};

struct Errors {
  std::vector<double> rel, lum, chroma;
  void add(const glm::vec3& e, const glm::vec3& ref) {
    const float scale = std::max(oc::luminance(ref), kFloor * 3.14159265f);
    const glm::vec3 d = glm::abs(e - ref);
    rel.push_back(std::max({d.x, d.y, d.z}) / scale);
    lum.push_back(std::abs(oc::luminance(e) - oc::luminance(ref)) / scale);
    auto chroma_of = [](const glm::vec3& c) {
      const float l = oc::luminance(c);
      return l > 1e-6f ? c / l : glm::vec3(1.0f);
    };
    const glm::vec3 dc = glm::abs(chroma_of(e) - chroma_of(ref));
    chroma.push_back(std::max({dc.x, dc.y, dc.z}));
  }
  static double mean(const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return x.empty() ? 0.0 : s / static_cast<double>(x.size());
  }
  static double p90(std::vector<double> x) {
    if (x.empty()) return 0.0;
    std::sort(x.begin(), x.end());
    return x[static_cast<std::size_t>(0.9 * static_cast<double>(x.size() - 1))];
  }
};

int run_study(std::uint32_t paths, unsigned threads, std::uint32_t rays) {
  struct Case {
    const char* name;
    glm::vec3 minus_x, minus_z;
  };
  const Case cases[] = {{"window room, grey", glm::vec3(0.5f), glm::vec3(0.5f)},
                        {"window room, red and green walls", {0.7f, 0.12f, 0.1f}, {0.1f, 0.6f, 0.15f}}};
  std::printf("Hybrid vertex lighting study: baker::bake at 1 m spacing (rays %u, bounces %u, seed %llu), faces in "
              "%.1f m quads, uniform sky 1; reference Tracer::irradiance with %u paths per point.\n\n",
              rays, kBounces, static_cast<unsigned long long>(kSeed), kCell, paths);
  std::printf("| scene | lighting | bytes per vertex | vertex bytes | points | mean rel. error | p90 | luminance error | "
              "chroma error |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const bk::Scene scene = window_room(c.minus_x, c.minus_z);
    const bk::Sky sky = bk::Sky::uniform(glm::vec3(1.0f));
    bk::BakeSettings s;
    s.spacing = 1.0f;
    s.rays = rays;
    s.bounces = kBounces;
    s.seed = kSeed;
    s.threads = threads;
    s.mesh_lighting = bk::MeshLightingChoice::kVertex;
    s.keep_vertex_rgb = true;
    auto baked = bk::bake(scene, sky, s);
    if (!baked) {
      std::fprintf(stderr, "bake failed: %s\n", baked.error().message.c_str());
      return 1;
    }
    const overcast::format::BakeData& data = baked->data;
    std::map<std::uint32_t, std::uint64_t> first;  // gltf_mesh -> first vertex
    for (const auto& e : data.meshes) first[e.gltf_mesh] = e.first_vertex;

    // Points: each inner face triangle's centroid and two random points.
    std::vector<Point> pts;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (const auto& m : scene.meshes) {
      const std::uint64_t f = first.at(m.gltf_mesh);
      for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const std::uint32_t a = m.indices[t], b = m.indices[t + 1], d = m.indices[t + 2];
        const glm::vec3 n = m.normals[a];
        for (int k = 0; k < 3; ++k) {
          glm::vec3 w(1.0f / 3.0f);
          if (k > 0) {
            float r1 = u01(rng), r2 = u01(rng);
            if (r1 + r2 > 1.0f) {
              r1 = 1.0f - r1;
              r2 = 1.0f - r2;
            }
            w = {1.0f - r1 - r2, r1, r2};
          }
          const glm::vec3 p = w.x * m.positions[a] + w.y * m.positions[b] + w.z * m.positions[d];
          if (!interior(p) || !interior(p + 0.05f * n)) continue;
          pts.push_back({p, n, {static_cast<std::uint32_t>(f + a), static_cast<std::uint32_t>(f + b),
                                static_cast<std::uint32_t>(f + d)}, w});
        }
      }
    }

    // The reference, in parallel (each point its own stream).
    auto tracer = bk::Tracer::create(scene, sky);
    if (!tracer) {
      std::fprintf(stderr, "tracer: %s\n", tracer.error().message.c_str());
      return 1;
    }
    std::vector<glm::vec3> ref(pts.size());
    {
      const unsigned nt = std::max(1u, threads);
      std::vector<std::thread> pool;
      for (unsigned k = 0; k < nt; ++k)
        pool.emplace_back([&, k] {
          for (std::size_t i = k; i < pts.size(); i += nt)
            ref[i] = tracer->irradiance(pts[i].p, pts[i].n, paths, kBounces, bk::stream_id(kSeed, kPhaseReference, i));
        });
      for (auto& th : pool) th.join();
    }

    rd::ProbeRecords rec;
    rec.positions = data.probes;
    rec.sh = data.probe_sh;
    rec.occlusion = data.occlusion;
    rec.occlusion_max_distance = data.layout.occlusion_max_distance;
    rec.normal_bias = overcast::runtime::static_normal_bias(data.layout);
    const rd::ProbeField field(rec);
    Errors hybrid, rgb, probes;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Point& q = pts[i];
      const oc::Sh3Rgb radiance = field.radiance(q.p, q.n, true);
      const glm::vec3 probe_e = rt::shade_probe_lit(radiance, q.n).irradiance;
      float lum = 0.0f;
      glm::vec3 rgb_e(0.0f);
      for (int k = 0; k < 3; ++k) {
        const oc::VertexLuminance v = oc::decode_vertex_luminance(data.vertices[q.v[k]]);
        lum += q.w[k] * (v.base + v.directional * oc::hybrid_cosine(data.vertex_record_version, 1.0f));
        rgb_e += q.w[k] * baked->vertex_rgb[q.v[k]];
      }
      hybrid.add(oc::combine_hybrid({lum, 0.0f}, 0.0f, probe_e), ref[i]);
      rgb.add(rgb_e, ref[i]);
      probes.add(probe_e, ref[i]);
    }
    const std::size_t vertices = data.vertices.size();
    auto row = [&](const char* name, std::size_t bytes, const Errors& e) {
      std::printf("| %s | %s | %zu | %zu | %zu | %.3f | %.3f | %.3f | %.3f |\n", c.name, name, bytes, bytes * vertices,
                  e.rel.size(), Errors::mean(e.rel), Errors::p90(e.rel), Errors::mean(e.lum), Errors::mean(e.chroma));
    };
    row("hybrid (luminance + probe chroma)", 4, hybrid);
    row("RGB vertex baseline", 16, rgb);
    row("probes per pixel", 0, probes);
  }
  return 0;
}

// ---- per-vertex cost ---------------------------------------------------------------------------

void BM_VertexIrradiance(benchmark::State& state) {
  const std::size_t n = 1 << 16;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.01f, 4.0f);
  std::vector<oc::VertexLuminanceRecord> records(n);
  std::vector<glm::vec3> chroma(n), rgb(n);
  for (std::size_t i = 0; i < n; ++i) {
    records[i] = oc::encode_vertex_luminance({u(rng), u(rng)});
    chroma[i] = {u(rng), u(rng), u(rng)};
    rgb[i] = {u(rng), u(rng), u(rng)};
  }
  double hybrid_s = 0.0, rgb_s = 0.0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    glm::vec3 acc(0.0f);
    auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i)
      acc += oc::combine_hybrid(oc::decode_vertex_luminance(records[i]), 1.0f, chroma[i]);
    auto t1 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i) acc += rgb[i];
    auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(acc);
    hybrid_s += std::chrono::duration<double>(t1 - t0).count();
    rgb_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["x_rgb16"] = rgb_s > 0.0 ? hybrid_s / rgb_s : 0.0;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_VertexIrradiance);

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark's failure may end it
  bool study = false;
  std::uint32_t paths = 2048;
  unsigned threads = 1;
  std::uint32_t rays = 256;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--study") == 0) study = true;
    if (std::strcmp(argv[i], "--paths") == 0 && i + 1 < argc) paths = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = overcast::bench::arg_u32(argv[++i]);
    if (std::strcmp(argv[i], "--rays") == 0 && i + 1 < argc) rays = overcast::bench::arg_u32(argv[++i]);
  }
  if (study) return run_study(std::max(paths, 1u), std::max(threads, 1u), std::max(rays, 1u));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
