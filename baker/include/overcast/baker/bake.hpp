// bake(): a scene and a sky in, every lighting section of a .ovc container out.
//
// What is computed (the talk's sections 4-6):
//  - per probe, incoming radiance projected to SH3 by Monte Carlo path tracing, deringed
//    (codec::sh3_dering) and encoded (codec::encode_probe_sh);
//  - per probe, closest-hit distances of `occlusion_rays` rays (escaped rays count as
//    ProbeLayoutHeader::occlusion_max_distance), fitted and packed (codec::fit_occlusion,
//    codec::encode_occlusion);
//  - per vertex (vertex_lighting = all), the hybrid base / directional luminance: the upper
//    hemisphere's incoming radiance from p + offset n is projected to SH3, the dominant light is
//    extracted (codec::sh3_extract_dominant); record version 2: directional = luminance of the
//    extracted light's irradiance at the vertex normal (at most the total), base = the vertex
//    irradiance's luminance minus it, so the runtime's base + directional is the baked value;
//  - per mesh (mesh_lighting = auto), which lighting reproduces it (spec/lighting.md 10): where a
//    mesh has triangles longer than a probe spacing, the irradiance traced at up to
//    kMeshTestTriangles of its largest triangles' centres is compared with what its vertices
//    interpolate there; a mesh whose vertices miss by more than kMeshVertexMiss on more than
//    kMeshVertexMissShare of the tested area is lit by the probes per pixel
//    (format::MeshLighting::kProbes), every other mesh by its vertices;
//  - streaming cells: probes and meshes sorted by cell (cell of the probe position / of the mesh's
//    bounds centre), so each cell is one contiguous range of every section.
//
// Buried probes: a probe whose primary rays mostly meet back faces (more than
// `buried_back_face_fraction` of the hits) is inside geometry. It is moved to a quarter spacing in
// front of the nearest back face (along the face's normal) when that is closer than half a probe spacing and the new position passes the test
// (flags kProbeValid | kProbeMoved), otherwise it is marked invalid (flags 0, zero SH).
// Probes hugging a surface: a valid probe nearer than `near_surface_spacings` spacings to a front
// face is moved along that face's normal to a quarter spacing off its plane, then off the next
// nearest (corners): three moves at most, within half a spacing of the grid point, each kept only
// when the new spot is not buried.
//
// Probe order: grid probes are generated x fastest, then sorted (stably) by streaming cell; for a
// grid the position of every probe is stored in ProbePosition, so a reader never needs to assume
// the x-fastest order.
//
// Determinism: every probe and vertex draws from its own random stream, stream_id(seed, phase,
// index), and every sum runs in a fixed order inside one work item, so the output bytes do not
// depend on `threads`.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/baker/tracer.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

class RayRecorder;  // tracer.hpp

enum class VertexLighting { kNone, kAll };
/// How meshes are lit at runtime (format::MeshLighting per mesh): measured per mesh, or forced.
enum class MeshLightingChoice { kAuto, kVertex, kProbes };

/// Largest triangles of a mesh whose centres are traced to test its vertex lighting.
inline constexpr std::uint32_t kMeshTestTriangles = 64;
/// A test point is missed when |interpolated - traced| / (max of the two + 1% of the scene's
/// brightest vertex) exceeds this: the vertices are off by more than half (or the point is lit
/// 1.5x brighter than they say).
inline constexpr float kMeshVertexMiss = 1.0f / 3.0f;
/// Wall crossings (spec/lighting.md 10): a triangle's vertex-to-centre segment is tested this
/// many probe spacings off the face (less where something is nearer in front of it).
inline constexpr float kCrossingLift = 1.5f;
/// A mesh whose missed test points hold more than this share of its tested triangle area is lit
/// by the probes: a room's interior is about half of its faces, so one lit wrongly inside is.
inline constexpr float kMeshVertexMissShare = 0.1f;

struct BakeSettings {
  float spacing = 1.0f;  ///< metres between grid probes
  /// Grid bounds (min, max corners, metres). Default: the scene bounds expanded by one spacing.
  std::optional<std::pair<glm::vec3, glm::vec3>> bounds;
  /// Explicit probe positions (metres); when non-empty no grid is generated.
  std::vector<glm::vec3> probes;
  std::uint32_t rays = 256;            ///< primary rays per probe and per vertex
  /// Adaptive probe rays: a valid probe whose irradiance estimate is noisier than `probe_noise`
  /// (and likewise a vertex, on the irradiance at its normal)
  /// (ProbeNoise::relative_error) gets further batches of `rays` rays, up to this many in all.
  /// 0: 4 x rays; rays: off.
  std::uint32_t probe_rays_max = 0;
  float probe_noise = 0.1f;
  /// Lambertian bounces after the first hit, at most: the first kCertainBounces for certain,
  /// the rest by Russian roulette (tracer.hpp; spec/lighting.md 12.2).
  std::uint32_t bounces = kDefaultBounces;
  std::uint32_t occlusion_rays = 256;  ///< closest-hit rays per probe for the occlusion fit
  /// Escaped occlusion rays count as this distance; <= 0 means 4 spacings.
  float occlusion_max_distance = 0.0f;
  /// How the occlusion records are fitted and read (spec/records/occlusion.md): kBox (record
  /// version 2, container 1.3, the default: no light through thin walls at points beside them;
  /// the fit costs about 5.7x the blend's) or kBlend (record version 1, every container).
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBox;
  VertexLighting vertex_lighting = VertexLighting::kAll;
  MeshLightingChoice mesh_lighting = MeshLightingChoice::kAuto;
  float cell = 16.0f;              ///< streaming cell size, metres
  unsigned threads = 0;            ///< 0 = every hardware thread
  std::uint64_t seed = 1;
  bool keep_authoring = false;     ///< also store float SH / occlusion fits / vertex luminance
  /// Also return each vertex's traced RGB irradiance (BakeOutput::vertex_rgb; nothing in the
  /// file changes): the 16-byte RGB vertex baseline of bench_hybrid.
  bool keep_vertex_rgb = false;
  float buried_back_face_fraction = 0.25f;
  /// A valid probe nearer than this many spacings to a front face (by the plane of its nearest
  /// hit) is moved off it to a quarter spacing, as a buried one is (kProbeMoved); 0 keeps every
  /// valid probe where the grid put it.
  float near_surface_spacings = 0.25f;
  /// What lights the bake (resolve_light_sources): the sky, the scene's KHR_lights_punctual lights
  /// and emissive surfaces, or both; kAuto = both when the scene has lights, else the sky.
  LightSources light_sources = LightSources::kAuto;
  std::uint64_t max_probes = 1u << 22;  ///< refuse grids larger than this (bad bounds guard)
  /// Cancellation: when set and it becomes true (from any thread, the progress callback's
  /// included), the phase running starts no further work item and bake() fails with kCancelled.
  /// Must outlive the call.
  const std::atomic<bool>* cancel = nullptr;
  /// Benchmarks only: sees every ray the bake casts (Tracer::set_ray_recorder) and each phase's
  /// start. Changes nothing in the output; must outlive the call.
  RayRecorder* ray_recorder = nullptr;
  /// Benchmarks only: false leaves an environment sky to the paths (no sky light samples,
  /// spec/lighting.md 12.2), as bakes were before them.
  bool sample_sky = true;
  /// The bounce cache (Tracer::plan_bounce_cache, spec/lighting.md 12.5): primary rays whose
  /// first hit is in one of its cells take its irradiance there instead of a path of their own.
  bool bounce_cache = true;
  float bounce_cache_cell = 0.0f;        ///< metres; 0: half of `spacing`
  std::uint32_t bounce_cache_paths = 0;  ///< per cache entry; 0: max(128, rays / 4)
};

/// The settings' names, as the CLI's --vertex-lighting and --mesh-lighting and the metadata write
/// them ("none" / "all"; "auto" / "vertex" / "probes"), and back (nullopt for any other name).
std::string_view vertex_lighting_name(VertexLighting v);
std::optional<VertexLighting> parse_vertex_lighting(std::string_view name);
std::string_view mesh_lighting_name(MeshLightingChoice m);
std::optional<MeshLightingChoice> parse_mesh_lighting(std::string_view name);

/// Figures of one phase ("probes", "occlusion", "vertices", "mesh tests").
struct PhaseReport {
  std::string name;
  std::uint64_t items = 0;
  std::uint64_t rays_traced = 0;
  double seconds = 0.0;
  double rays_per_second = 0.0;
};

struct BakeReport {
  std::uint64_t probes = 0;
  std::uint64_t invalid_probes = 0;
  std::uint64_t moved_probes = 0;
  std::uint64_t refined_probes = 0;  ///< probes that got more than `rays` rays (adaptive)
  std::uint64_t refined_vertices = 0;  ///< vertices that got more than `rays` rays (adaptive)
  std::uint64_t vertices = 0;
  std::uint64_t meshes = 0;
  std::uint64_t meshes_lit_by_probes = 0;  ///< format::MeshLighting::kProbes
  std::uint64_t mesh_test_points = 0;      ///< triangle centres traced to choose
  /// Per mesh (scene order): the share of its tested area where the vertices miss the traced
  /// irradiance (kMeshVertexMiss), or -1 where nothing was tested (no triangle longer than a
  /// spacing, every test point buried, or mesh_lighting not auto).
  std::vector<float> mesh_vertex_miss;
  std::string light_sources;            ///< what was used: "sky", "lights" or "both"
  std::uint64_t punctual_lights = 0;    ///< KHR_lights_punctual lights used (0 with "sky")
  std::uint64_t emissive_meshes = 0;    ///< meshes with an emissive material used (0 with "sky")
  std::uint64_t rays_traced = 0;
  double seconds = 0.0;  ///< wall time of the whole bake, BVH build included
  double rays_per_second = 0.0;
  std::vector<PhaseReport> phases;
};

struct BakeOutput {
  format::BakeData data;
  BakeReport report;
  /// With keep_vertex_rgb: per vertex, in data.vertices' order, the RGB irradiance at its normal
  /// of the radiance its luminance was measured from (each channel >= 0).
  std::vector<glm::vec3> vertex_rgb;
  /// With keep_vertex_rgb: where each vertex was traced (its position, or the point on the open
  /// side a buried vertex was moved to, spec/lighting.md 8.1), in data.vertices' order.
  std::vector<glm::vec3> vertex_sample;
};

/// Called on the thread that called bake(), about 50 times a second while a phase runs and once
/// at its end: phase name ("probes", "occlusion", "vertices", "mesh tests"), fraction done in [0, 1], rays
/// traced so far in this phase, seconds spent in this phase. May be empty.
using BakeProgress = std::function<void(std::string_view phase, double fraction,
                                        std::uint64_t rays, double seconds)>;

struct BakeEstimate;  // estimate.hpp

/// Called once on the thread that called bake(), after the BVH is built and a calibration sample
/// of every phase has been traced, before the bake's own tracing: the estimate_bake() figures with
/// the calibrated time (BakeEstimate::seconds). Returning false cancels the bake, which then
/// fails with "bake cancelled before tracing". Without it bake() does not calibrate.
using BakeStart = std::function<bool(const BakeEstimate& estimate)>;

/// Bakes everything. Errors (kInvalidArgument) for settings out of range (spacing <= 0, rays = 0,
/// grids over max_probes, NaN bounds or probes) and for scenes Embree cannot build.
Result<BakeOutput> bake(const Scene& scene, const Sky& sky, const BakeSettings& settings,
                                const BakeProgress& progress = {}, const BakeStart& before_tracing = {});

/// Reads explicit probe positions: JSON ([[x,y,z], ...], or {"probes": [...]} whose items are
/// [x,y,z] or {"position": [x,y,z]}) or CSV (x,y,z per line; a header line and # comments are
/// skipped). The format is chosen by the extension (.json / .csv).
Result<std::vector<glm::vec3>> load_probe_positions(const std::string& path);
/// The same on the file's text; the format is chosen by the extension of `name`, which also
/// stands for the file in errors.
Result<std::vector<glm::vec3>> parse_probe_positions(std::string_view text, const std::string& name);

/// Writes a bake with format::write_bake_file (atomically).
Result<void> write_bake(const std::string& path, const BakeOutput& output);

}  // namespace overcast::baker
