// estimate_bake(): counts, rays, output bytes and memory of a bake, before it traces anything.
#include <overcast/baker/estimate.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "bake_plan.hpp"
#include <overcast/baker/shard.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

namespace overcast::baker {


namespace {

template <class T>
std::uint64_t bytes_of(const std::vector<T>& v) {
  return static_cast<std::uint64_t>(v.capacity()) * sizeof(T);
}

/// Distinct values of floor((lo + k spacing - origin) / cell), k in [0, n): one axis of a grid,
/// computed with the same float operations as bake()'s positions and cell_of().
std::vector<int> axis_cells(float lo, float spacing, unsigned n, float origin, float cell) {
  std::vector<int> out;
  out.reserve(std::min<unsigned>(n, 1u << 16));
  for (unsigned k = 0; k < n; ++k) {
    const float p = lo + static_cast<float>(k) * spacing;
    const int c = static_cast<int>(std::floor((p - origin) / cell));
    if (out.empty() || out.back() != c) out.push_back(c);
  }
  return out;  // increasing: p grows with k
}

bool in_sorted(const std::vector<int>& v, int x) { return std::binary_search(v.begin(), v.end(), x); }

/// The streaming cells bake() makes of probes at their initial positions and the lit meshes.
Result<std::uint64_t> count_cells(const Scene& scene, const BakeSettings& s, const ProbeGrid* grid, std::size_t lit_meshes) {
  std::vector<glm::vec3> centres(lit_meshes);
  for (std::size_t m = 0; m < lit_meshes; ++m) {
    glm::vec3 lo, hi;
    detail::mesh_bounds(scene.meshes[m], lo, hi);
    centres[m] = (lo + hi) * 0.5f;
  }
  const std::uint64_t probes = grid ? grid->count : s.probes.size();
  glm::vec3 origin(std::numeric_limits<float>::max());
  if (grid && grid->count > 0) origin = grid->origin;  // the first probe is the smallest on every axis
  if (!grid) {
    for (const glm::vec3& p : s.probes) origin = glm::min(origin, p);
  }
  for (const glm::vec3& c : centres) origin = glm::min(origin, c);
  if (probes == 0 && lit_meshes == 0) return std::uint64_t{0};
  origin = glm::floor(origin);
  // bake()'s range check: the grid's far corner, every explicit probe, every mesh centre.
  if (grid && grid->count > 0) {
    const glm::vec3 far = grid->origin + s.spacing * glm::vec3(grid->dims - glm::uvec3(1));
    if (!detail::cell_fits(far, origin, s.cell)) return detail::cell_range_error(far, s.cell);
  }
  if (!grid)
    for (const glm::vec3& p : s.probes)
      if (!detail::cell_fits(p, origin, s.cell)) return detail::cell_range_error(p, s.cell);
  for (const glm::vec3& c : centres)
    if (!detail::cell_fits(c, origin, s.cell)) return detail::cell_range_error(c, s.cell);

  std::vector<glm::ivec3> extra;  // cells not already counted
  std::uint64_t count = 0;
  if (grid) {
    std::vector<int> axes[3];
    for (int a = 0; a < 3; ++a) axes[a] = axis_cells(grid->origin[a], s.spacing, grid->dims[a], origin[a], s.cell);
    count = grid->count == 0 ? 0 : std::uint64_t{axes[0].size()} * axes[1].size() * axes[2].size();
    for (const glm::vec3& c : centres) {
      const glm::ivec3 k = detail::cell_of(c, origin, s.cell);
      if (grid->count == 0 || !in_sorted(axes[0], k.x) || !in_sorted(axes[1], k.y) || !in_sorted(axes[2], k.z)) extra.push_back(k);
    }
  } else {
    extra.reserve(s.probes.size() + centres.size());
    for (const glm::vec3& p : s.probes) extra.push_back(detail::cell_of(p, origin, s.cell));
    for (const glm::vec3& c : centres) extra.push_back(detail::cell_of(c, origin, s.cell));
  }
  const detail::CoordLess less;
  std::sort(extra.begin(), extra.end(), less);
  extra.erase(std::unique(extra.begin(), extra.end(), [&](const glm::ivec3& a, const glm::ivec3& b) { return !less(a, b) && !less(b, a); }),
              extra.end());
  return count + extra.size();
}

std::uint64_t file_size_or_zero(const std::string& path) {
  if (path.empty()) return 0;
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<std::uint64_t>(n);
}

}  // namespace

Result<BakeEstimate> estimate_bake(const Scene& scene, const Sky& sky, const BakeSettings& s) {
  if (auto ok = detail::check_settings(s); !ok) return ok.error();
  BakeEstimate e;
  e.threads = detail::bake_threads(s);
  const bool grid = s.probes.empty();
  ProbeGrid g;
  if (grid) {
    auto r = probe_grid(scene, s);
    if (!r) return r.error();
    g = *r;
  }
  const std::uint64_t n = grid ? g.count : s.probes.size();
  const bool lit = s.vertex_lighting == VertexLighting::kAll;
  const std::uint64_t all_vertices = scene.vertex_count();
  const std::uint64_t v = lit ? all_vertices : 0;
  const std::uint64_t meshes = scene.meshes.size();
  const std::uint64_t lit_meshes = lit ? meshes : 0;
  const bool occlusion = s.occlusion_rays > 0;
  std::uint64_t max_mesh_vertices = 0, max_mesh_triangles = 0, unlit_normals = 0;
  for (const MeshInstance& m : scene.meshes) {
    max_mesh_vertices = std::max<std::uint64_t>(max_mesh_vertices, m.positions.size());
    max_mesh_triangles = std::max<std::uint64_t>(max_mesh_triangles, m.triangle_count());
    if (m.normals.size() != m.positions.size()) unlit_normals += m.positions.size();
  }
  e.probes = n;
  e.vertices = v;
  e.triangles = scene.triangle_count();
  e.meshes = meshes;
  if (lit && s.mesh_lighting == MeshLightingChoice::kAuto) {
    for (const MeshInstance& m : scene.meshes) {
      std::uint64_t triangles = 0;  // of non-zero area: each can cross a wall (bake.cpp, place_crossing_tests)
      for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) triangles += detail::triangle_area(m, t) > 0.0f;
      e.mesh_test_points += detail::mesh_test_triangles(m, s.spacing).size() + std::min<std::uint64_t>(triangles, kMeshTestTriangles);
    }
  }
  const std::uint64_t p = e.mesh_test_points;

  // Rays: every path at full length, every probe moved (a second trace) and refined.
  // With the scene's lights, every path vertex and the traced point cast one shadow ray per
  // punctual light and, with emissive surfaces, one for a light sample on them (lighting.md
  // 12.2): at most (1 + bounces) (1 + lights + 1) rays a path.
  std::uint64_t shadow = 0;
  if (auto used = resolve_light_sources(s.light_sources, scene); used && *used != LightSources::kSky) {
    shadow = scene.lights.size() + (scene.emissive_mesh_count() > 0 ? 1 : 0);
  }
  const std::uint64_t path = (1 + std::uint64_t{s.bounces}) * (1 + shadow);
  const std::uint64_t r = s.rays, rmax = detail::probe_rays_max(s);
  e.rays_max = n * (r + rmax) * path + (occlusion ? n * s.occlusion_rays : 0) +
               v * (detail::kVertexBuriedTestsMax * detail::kBuriedTestRays + rmax * path) +
               p * (detail::kBuriedTestRays + r * path);
  // The bounce cache (lighting.md 12.5): per point one visibility ray; per entry (at most one a
  // point) max(paths, its points) paths with a sky sample each; a primary ray that reads it casts
  // one visibility ray where its path would have cast at least one more segment.
  BounceCachePlan cache;
  if (detail::uses_bounce_cache(s)) {
    cache = Tracer::bounce_cache_size(scene, detail::bounce_cache_settings(s));
    e.rays_max += cache.points * (1 + (std::uint64_t{detail::bounce_cache_settings(s).paths} + 1) * (path + s.bounces + 1));
  }

  // Output: the sections bake_sections() makes of the BakeData bake() assembles.
  auto counted = count_cells(scene, s, grid ? &g : nullptr, lit_meshes);
  if (!counted) return counted.error();
  const std::uint64_t cells = *counted;
  const std::string metadata = detail::metadata_json(scene, sky, s, occlusion ? detail::occlusion_max_distance(s) : 0.0f, grid);
  const format::BakeWriteOptions write_options;  // what write_bake() uses
  std::vector<std::uint64_t> raw;     // payload bytes per section, uncompressed
  std::vector<std::uint64_t> stored;  // as stored in the file
  std::vector<std::uint64_t> zstd;    // decoded bytes of the compressed sections
  auto section = [&](std::uint64_t bytes, bool compressed) {
    raw.push_back(bytes);
    stored.push_back(compressed ? format::zstd_stored_bound(bytes) : bytes);
    if (compressed) zstd.push_back(bytes);
  };
  const bool rec = write_options.compress_records, aut = write_options.compress_authoring;
  section(metadata.size(), false);
  section(sizeof(format::ProbeLayoutHeader) + n * sizeof(format::ProbePosition), rec);
  section(n * sizeof(codec::ProbeShRecord), rec);
  if (occlusion && n > 0) section(n * sizeof(codec::OcclusionRecord), rec);
  section(lit_meshes * sizeof(format::MeshEntry), rec);
  section(v * sizeof(codec::VertexLuminanceRecord), rec);
  section(sizeof(format::StreamingIndexHeader) + cells * sizeof(format::StreamingCell), rec);
  if (s.keep_authoring) {
    if (n > 0) section(n * sizeof(codec::Sh3Rgb), aut);
    if (occlusion && n > 0) section(n * sizeof(codec::OcclusionFit), aut);
    if (v > 0) section(v * 2 * sizeof(float), aut);
  }
  if (lit_meshes > 0 && write_options.container.version_minor >= 1) section(lit_meshes * sizeof(format::MeshLighting), rec);
  e.output_bytes = format::container_file_size(stored);

  // Memory.
  MemoryEstimate& mem = e.memory;
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  mem.fixed = kEstimateFixedBytes + kEstimateBytesPerHardwareThread * hardware;
  const std::uint64_t ray_buffers = sizeof(glm::vec3) * r + sizeof(glm::vec3) * std::max<std::uint64_t>(r, s.occlusion_rays) +
                                    (sizeof(glm::vec3) + sizeof(float)) * s.occlusion_rays;
  mem.workers = e.threads * (kEstimateBytesPerWorker + ray_buffers);
  mem.scene = bytes_of(scene.meshes) + bytes_of(scene.textures) + sky.texel_bytes() + sky.sampling_bytes();
  for (const MeshInstance& m : scene.meshes) {
    mem.scene += bytes_of(m.positions) + bytes_of(m.normals) + bytes_of(m.uvs) + bytes_of(m.indices) + bytes_of(m.emissive_uvs);
  }
  for (const AlbedoTexture& t : scene.textures) mem.scene += bytes_of(t.texels) + bytes_of(t.alpha);
  // The loader holds the file, tinygltf's decoded buffers and images and the scene being built.
  mem.loading = 2 * mem.scene + 2 * file_size_or_zero(scene.source_path);
  constexpr std::uint64_t kPerGeometry = 1024;  // Embree geometry objects, buffer headers
  mem.tracer = meshes * (kPerGeometry + 16) + all_vertices * sizeof(float) * 3 +
               e.triangles * (3 * sizeof(unsigned) + sizeof(glm::vec3) + kEstimateBvhBytesPerTriangle);
  mem.tracer += cache.bytes;
  constexpr std::uint64_t kTestPointBytes = 64;   // bake()'s TestPoint
  constexpr std::uint64_t kCellNodeBytes = 192;   // a std::map node with its Cell and two small vectors
  constexpr std::uint64_t kProbeResultBytes = 128;
  constexpr std::uint64_t kWorkCellNodeBytes = 64;  // a std::map node of an ivec3 and a u64 or u32
  // Per probe: its position, its ShardProbe (bake_shard's result), its work cell, its entry in the
  // shard's item list and in merge_shards' index, and the streaming cell's probe list.
  mem.bake = n * (sizeof(glm::vec3) + sizeof(ShardProbe) + sizeof(glm::ivec3) + sizeof(std::size_t) +
                  sizeof(void*) + 2 * sizeof(std::uint32_t)) +
             (meshes + 1) * sizeof(std::size_t) + meshes * 2 * sizeof(std::vector<glm::vec3>) +
             // per lit vertex: the traced result (luminance, irradiance, RGB, sample point, refined
             // flag), its entry in the shard's item list, its copy in the ShardMesh (luminance,
             // refined flag, RGB and sample point with keep_vertex_rgb), owner, adjacency offsets
             // and 3 adjacency entries per triangle (+ one fill array per mesh)
             v * (sizeof(codec::VertexLuminance) + sizeof(float) + 2 * sizeof(glm::vec3) + 4 + sizeof(std::size_t) +
                  sizeof(codec::VertexLuminance) + sizeof(std::uint8_t) + (s.keep_vertex_rgb ? 2 * sizeof(glm::vec3) : 0) +
                  2 * sizeof(std::uint32_t)) +
             (lit ? meshes * sizeof(std::uint32_t) + e.triangles * 3 * sizeof(std::uint32_t) +
                        max_mesh_vertices * sizeof(std::uint32_t) + unlit_normals * sizeof(glm::vec3)
                  : 0) +
             p * kTestPointBytes + 2 * max_mesh_triangles * sizeof(std::pair<float, std::size_t>) +
             lit_meshes * (sizeof(float) + 2 * sizeof(double) + 2 * sizeof(glm::vec3) + sizeof(format::MeshLighting) +
                           2 * sizeof(std::uint32_t)) +
             // the work plan's two maps (cost and shard per work cell, about as many as streaming
             // cells), per lit mesh its work cell, centre, test range, ShardMesh and merge index
             cells * (kCellNodeBytes + 2 * kWorkCellNodeBytes) +
             lit_meshes * (sizeof(glm::ivec3) + sizeof(glm::vec3) + 2 * sizeof(std::size_t) + sizeof(ShardMesh) +
                           sizeof(void*)) +
             p * sizeof(ShardTest) + 64 * kProbeResultBytes * e.threads;
  mem.data = metadata.size() + n * (sizeof(format::ProbePosition) + sizeof(codec::ProbeShRecord) +
                                    (occlusion ? sizeof(codec::OcclusionRecord) : 0)) +
             lit_meshes * (sizeof(format::MeshEntry) + sizeof(format::MeshLighting)) +
             v * (sizeof(codec::VertexLuminanceRecord) + (s.keep_vertex_rgb ? 2 * sizeof(glm::vec3) : 0)) +
             cells * sizeof(format::StreamingCell);
  if (s.keep_authoring) {
    mem.data += n * (sizeof(codec::Sh3Rgb) + (occlusion ? sizeof(codec::OcclusionFit) : 0)) + v * 2 * sizeof(float);
  }
  std::uint64_t zstd_peak = 0, zstd_kept = 0;
  for (std::uint64_t bytes : zstd) {
    zstd_peak = std::max(zstd_peak, format::zstd_section_memory(bytes, write_options.container.zstd_level));
    zstd_kept += format::zstd_stored_bound(bytes);
  }
  std::uint64_t payloads = 0;
  for (std::uint64_t bytes : raw) payloads += bytes;
  mem.writing = payloads + zstd_kept + zstd_peak + e.output_bytes;
  const std::uint64_t loading = mem.scene + mem.loading;
  const std::uint64_t tracing = mem.scene + mem.tracer + mem.bake + mem.data + mem.workers;
  const std::uint64_t writing = mem.scene + mem.data + mem.writing;
  mem.peak = mem.fixed + std::max({loading, tracing, writing});
  return e;
}

std::vector<std::string> scale_warnings(const Scene& scene, const BakeSettings& s) {
  std::vector<std::string> out;
  if (scene.meshes.empty() || !(s.spacing > 0.0f) || !std::isfinite(s.spacing)) return out;
  glm::vec3 lo, hi;
  scene.bounds(lo, hi);
  if (!(lo.x <= hi.x)) return out;
  // The grid's probes, uncapped (probe_grid refuses past max_probes).
  double grid_probes = 1.0;
  if (s.probes.empty()) {
    glm::vec3 glo = lo - glm::vec3(s.spacing), ghi = hi + glm::vec3(s.spacing);
    if (s.bounds) {
      glo = s.bounds->first;
      ghi = s.bounds->second;
    }
    for (int a = 0; a < 3; ++a) {
      grid_probes *= std::max(1.0, std::floor(static_cast<double>(ghi[a] - glo[a]) / static_cast<double>(s.spacing) + 1e-4) + 1.0);
    }
  } else {
    grid_probes = static_cast<double>(s.probes.size());
  }
  char probes_text[32];
  std::snprintf(probes_text, sizeof probes_text, "%.0f", grid_probes);
  const glm::vec3 size = hi - lo;
  const float longest = std::max({size.x, size.y, size.z});
  char dims[96];
  std::snprintf(dims, sizeof dims, "%.3g x %.3g x %.3g m", static_cast<double>(size.x), static_cast<double>(size.y),
                static_cast<double>(size.z));
  char spacing[32];
  std::snprintf(spacing, sizeof spacing, "%g m", static_cast<double>(s.spacing));
  if (longest > kUnitsLargeExtent ||
      (grid_probes > static_cast<double>(kUnitsLargeProbes) && longest > kUnitsLargeSpacings * s.spacing)) {
    out.push_back(std::string("the scene is ") + dims + " (" + probes_text + " probes at spacing " + spacing +
                  "): glTF positions are metres, so a model authored in centimetres comes out 100x too large; if it "
                  "is, scale it by 0.01 on export, or bake with a larger --spacing (100 for centimetres)");
  } else if (longest < kUnitsTinySpacings * s.spacing) {
    out.push_back(std::string("the scene is ") + dims + ", less than " + std::to_string(static_cast<int>(kUnitsTinySpacings)) +
                  " probe spacings (" + spacing + ") across: only " + probes_text +
                  " probes sample it; if the model is not in metres (glTF's unit) rescale it on export, else bake "
                  "with a smaller --spacing");
  }
  return out;
}

}  // namespace overcast::baker
