// What a bake will take before it traces anything: probes, vertices, rays, peak memory, output
// bytes (estimate_bake, arithmetic on the scene and the settings) and time (bake() traces a
// small deterministic sample of its work items and extrapolates, BakeEstimate::seconds).
//
// Peak memory is an upper bound of what the bake process holds at its peak, by three stages that
// do not overlap (baker/README.md, "Estimate"):
//   loading  the scene + the glTF loader's transient copies (before the estimate is made);
//   tracing  the scene + the tracer (Embree buffers, BVH: kEstimateBvhBytesPerTriangle per
//            triangle, measured about 85-120) + every per-probe / per-vertex array of bake() + the
//            BakeData being assembled + per-thread buffers;
//   writing  the scene + the BakeData + the section payloads + the zstd contexts + the file bytes;
// peak = kEstimateFixedBytes + kEstimateBytesPerHardwareThread x hardware threads + the largest
// stage. Every array term is its element count times the sizeof of the type bake() stores.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// The process before it bakes: the binary's and libraries' resident pages, the Embree device,
/// allocator slack. (`overcast --version` peaks at about 10 MiB, a 12-triangle bake at 13 MiB.)
inline constexpr std::uint64_t kEstimateFixedBytes = std::uint64_t{32} << 20;
/// Per hardware thread (Embree's task threads): touched stack, thread-local allocator blocks.
inline constexpr std::uint64_t kEstimateBytesPerHardwareThread = std::uint64_t{2} << 20;
/// Per bake worker thread: touched stack, malloc arena, besides its ray buffers (counted apart).
inline constexpr std::uint64_t kEstimateBytesPerWorker = std::uint64_t{1} << 20;
/// Embree's BVH (robust, high-quality build, spatial splits) at its build peak, per triangle.
/// Measured: 85 B on a 1M-triangle terrain, 117 B on 300k overlapping random triangles.
inline constexpr std::uint64_t kEstimateBvhBytesPerTriangle = 256;

/// The grid bake() lays out: settings.bounds, else the scene bounds grown by one spacing.
struct ProbeGrid {
  glm::vec3 origin{0.0f};
  glm::uvec3 dims{0u};
  std::uint64_t count = 0;
};
/// The grid, or the error bake() gives for it (bad spacing or bounds, no geometry, more than
/// settings.max_probes probes).
Result<ProbeGrid> probe_grid(const Scene& scene, const BakeSettings& settings);

/// Bytes of each stage (see the top of this file); peak = fixed + threads + max(stages).
struct MemoryEstimate {
  std::uint64_t fixed = 0;    ///< kEstimateFixedBytes + per hardware thread
  std::uint64_t workers = 0;  ///< per bake worker: kEstimateBytesPerWorker + its ray buffers
  std::uint64_t scene = 0;    ///< the loaded scene (capacities of its arrays)
  std::uint64_t loading = 0;  ///< loader transients on top of the scene
  std::uint64_t tracer = 0;   ///< Embree buffers, BVH, face normals
  std::uint64_t bake = 0;     ///< bake()'s own arrays while tracing (probes, vertices, mesh tests, cells)
  std::uint64_t data = 0;     ///< the assembled BakeData (and BakeOutput::vertex_rgb)
  std::uint64_t writing = 0;  ///< section payloads, zstd, the file bytes (on top of the BakeData)
  std::uint64_t peak = 0;
};

struct BakeEstimate {
  std::uint64_t probes = 0;
  std::uint64_t vertices = 0;          ///< lit vertices (0 with vertex_lighting none)
  std::uint64_t triangles = 0;
  std::uint64_t meshes = 0;
  /// At most what report.mesh_test_points will be: the largest triangles' points (exact) and one
  /// wall-crossing point per triangle, at most kMeshTestTriangles a mesh (found by tracing).
  std::uint64_t mesh_test_points = 0;
  unsigned threads = 0;                ///< bake worker threads
  /// Most rays the bake can cast: every path bounces `bounces` times, every probe is moved and
  /// refined to probe_rays_max, every vertex tries every buried-point test and is refined.
  std::uint64_t rays_max = 0;
  /// Output file size: exact for a bake without authoring sections unless buried probes move into
  /// new streaming cells (each 72 bytes, mostly inside the section's 4096-byte padding); with
  /// --keep-authoring the zstd sections are counted at their bound.
  std::uint64_t output_bytes = 0;
  MemoryEstimate memory;
  // Filled by bake()'s calibration (0 until then):
  /// bake() from its start to its return (not the file write): the time already spent (building
  /// the BVH, calibrating) plus every phase's sampled CPU time per item x its items / threads,
  /// i.e. on otherwise idle cores (a loaded machine takes longer).
  double seconds = 0.0;
  double calibration_seconds = 0.0;  ///< of `seconds`: tracing the sample
  std::uint64_t calibration_items = 0;
  std::uint64_t rays_expected = 0;   ///< extrapolated from the sample's rays per item
};

/// The estimate of bake(scene, sky, settings) without its calibrated time. Fails like bake()
/// does for settings it would refuse (the same message).
Result<BakeEstimate> estimate_bake(const Scene& scene, const Sky& sky, const BakeSettings& settings);

/// Hints that the scene is not in metres (glTF's unit): empty when nothing looks wrong.
///  - the scene is more than kUnitsLargeExtent metres across, or the grid holds more than
///    kUnitsLargeProbes probes and the scene is more than kUnitsLargeSpacings spacings across:
///    a model authored in centimetres (or millimetres) comes out 100x (1000x) too large;
///  - the scene is smaller than kUnitsTinySpacings spacings on its longest axis: a few probes
///    sample all of it (a model in kilometres, or a prop that needs a smaller --spacing).
inline constexpr float kUnitsLargeExtent = 2000.0f;
inline constexpr std::uint64_t kUnitsLargeProbes = 100000;
inline constexpr float kUnitsLargeSpacings = 50.0f;
inline constexpr float kUnitsTinySpacings = 2.0f;
/// The probe count is the grid's even when it is over settings.max_probes (a model in centimetres
/// usually is), so the warning can come with that refusal.
std::vector<std::string> scale_warnings(const Scene& scene, const BakeSettings& settings);

}  // namespace overcast::baker
