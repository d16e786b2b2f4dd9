// The shading backends: a scene of triangle meshes lit by baked probe lighting, rendered
// headless to a linear HDR image. Two backends share this interface: Vulkan (the product) and a
// CPU reference (the oracle the GPU path is tested against; slow, single-threaded, exact).
//
// Conventions: glTF frame (+Y up, right-handed, metres); radiance SH3 as in codec/sh.hpp;
// image rows top to bottom; pixel values are linear exit radiance of a Lambertian surface
// (albedo / pi times irradiance).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/result.hpp>
#include <overcast/runtime/atlas.hpp>

namespace overcast::render {

/// An object-oriented box carrying one 2x2x2 block of the volumetric atlas: the lighting is
/// interpolated from the probes at its 8 corners and trilinearly in between (spec/lighting.md 11).
struct AtlasBox {
  glm::vec3 center{0.0f};
  std::array<glm::vec3, 3> axes{glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};  ///< orthonormal
  glm::vec3 half_extent{1.0f};  ///< metres along each axis, > 0
};

/// The box of `positions` (world space) in the frame of a node's world transform: its axes are
/// the transform's columns made orthonormal (Gram-Schmidt, x first; world axes replace a
/// degenerate one), its extent the positions' extent along them, so a rotated object gets a box
/// turned with it that holds every vertex. Each half extent is at least `min_half` metres.
/// An identity (or pure translation / scale) transform gives the axis-aligned bounds.
AtlasBox oriented_box(std::span<const glm::vec3> positions, const glm::mat4& node_to_world, float min_half = 0.05f);

/// The same box as the runtime's object box (runtime::World::add_object / set_object_box).
runtime::Obb to_obb(const AtlasBox& box);

/// One triangle mesh in world space. positions/normals have one entry per vertex; indices are
/// triangles (3 per face, counter-clockwise seen from the front). Both faces are rasterized.
struct Mesh {
  std::vector<glm::vec3> positions;  ///< metres
  std::vector<glm::vec3> normals;    ///< unit length
  std::vector<std::uint32_t> indices;
  /// Optional hybrid vertex luminance (empty, or one per vertex): when present, the pixel's
  /// irradiance luminance comes from here and only its chroma from the atlas (spec/lighting.md 8).
  std::vector<codec::VertexLuminance> vertex_luminance;
  /// Alternatively (leave vertex_luminance empty), the mesh's hybrid luminance is the raw 4-byte
  /// records Scene::luminance_records[luminance_first + v], v = 0..positions.size()-1 (the bake's
  /// MeshEntry::first_vertex). The Vulkan backend decodes them in the vertex shader, the CPU
  /// backend with codec::decode_vertex_luminance. kNoRecords: not used.
  static constexpr std::uint64_t kNoRecords = ~std::uint64_t{0};
  std::uint64_t luminance_first = kNoRecords;
  /// What the luminance values mean (spec/records/vertex_luminance.md): 2 (what bakes hold) the
  /// directional value at the vertex's own normal, 1 at n.l = 1 (the renderer applies the probes'
  /// cosine: codec::hybrid_cosine).
  std::uint32_t luminance_version = codec::kVertexLuminanceRecordVersion;
  std::uint32_t atlas_box = 0;      ///< index into Lighting::boxes (ignored when per_pixel_probes)
  /// Static level geometry: every pixel takes its light from the probes around it (the runtime's
  /// model, runtime::probe_weights over the 10 nearest valid probes of Lighting::records with
  /// the pixel's normal as orientation, at p + ProbeRecords::normal_bias n), never from an atlas block
  /// spanning the mesh, whose corners lie outside its walls. Needs Lighting::records.
  /// false: a dynamic object lit through its atlas box (the 8-corner scheme of spec/lighting.md 11).
  bool per_pixel_probes = false;
  glm::vec3 albedo{0.8f};           ///< diffuse reflectance, each channel in [0, 1]
  /// Radiance the mesh's front faces emit (linear, each channel >= 0; glTF emissiveFactor x
  /// KHR_materials_emissive_strength), added to the shaded colour where the surface faces the
  /// viewer (its interpolated normal towards the eye), as the path tracer adds a front face's
  /// emission. 0: none.
  glm::vec3 emission{0.0f};
};

/// A probe as a scene built in code gives it (decoded values); encode_probes turns a list into
/// the ProbeRecords every renderer reads.
struct Probe {
  glm::vec3 position{0.0f};
  codec::Sh3Rgb radiance;          ///< deringed at bake time
  bool has_occlusion = false;
  codec::OcclusionFit occlusion;   ///< depths in metres
};

/// A sun (directional) or local (point) light shadowed by the narrow screen-space cone.
struct DirectLight {
  enum class Kind : std::uint32_t { kNone = 0, kDirectional = 1, kPoint = 2 };
  Kind kind = Kind::kNone;
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  ///< directional: unit, towards the light
  glm::vec3 position{0.0f};               ///< point: metres
  glm::vec3 irradiance{0.0f};             ///< directional: at normal incidence; point: at 1 m
};

/// The bake's probe records exactly as the runtime reads them from a container, not copied: spans
/// into a mapped container (format::view_lighting) or into records built in code, kept alive by
/// `owner` (copies of a ProbeRecords share it). Every probe lookup (atlas corners, per-pixel
/// static lighting) is the runtime's model over them (runtime::probe_weights +
/// runtime::blend_probes over the 10 nearest valid probes, the same numbers `overcast sample`
/// gives).
struct ProbeRecords {
  std::span<const format::ProbePosition> positions;
  std::span<const codec::ProbeShRecord> sh;           ///< one per position
  std::span<const codec::OcclusionRecord> occlusion;  ///< empty, or one per position
  float occlusion_max_distance = 0.0f;                ///< metres (ProbeLayoutHeader)
  /// How the occlusion records are read: the probe_occlusion section's record_version
  /// (spec/records/occlusion.md; kBlend for records encoded in code by encode_probes).
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBlend;
  /// Metres static geometry samples its probes off the surface (runtime::static_normal_bias of
  /// the layout; runtime::static_lookup_point).
  float normal_bias = 0.6f;
  /// Whatever holds the memory the spans point into (a container and its view, or owned vectors).
  std::shared_ptr<const void> owner;
};

/// Records that own their memory (scenes built in code, tests): the spans point into vectors
/// held by the returned owner.
ProbeRecords own_probe_records(std::vector<format::ProbePosition> positions, std::vector<codec::ProbeShRecord> sh,
                               std::vector<codec::OcclusionRecord> occlusion = {}, float occlusion_max_distance = 0.0f);

/// Encodes decoded probes (scenes built in code) into records: SH by codec::encode_probe_sh,
/// occlusion fits by codec::encode_occlusion at `occlusion_max_distance` metres (every probe
/// gets an occlusion record when any has one; the others get a fit that sees nothing nearer than
/// the maximum). All probes are valid.
ProbeRecords encode_probes(std::span<const Probe> probes, float occlusion_max_distance = 16.0f);

/// 8 corner values of one box, corner index x + 2y + 4z along the box axes (0: -half, 1: +half):
/// runtime::VolumeAtlas's corner order.
using AtlasBlock = std::array<codec::Sh3Rgb, 8>;

struct Lighting {
  ProbeRecords records;
  std::vector<AtlasBox> boxes;
  /// Optional, one per box: the blocks the caller evaluates (a runtime::World's atlas, each
  /// object's block read from World::atlas()). Given, the renderer evaluates no block itself
  /// (RenderStats::atlas_evaluations stays 0) and lights box b's mesh from blocks[b];
  /// SceneChanges::blocks lists the ones a frame rewrote. Empty: the renderer evaluates each box
  /// from Lighting::records.
  std::vector<AtlasBlock> blocks;
  DirectLight direct;
};

struct Scene {
  std::vector<Mesh> meshes;
  Lighting lighting;
  /// Raw hybrid vertex luminance records (spec/records/vertex_luminance.md), not owned: typically
  /// the kVertexLuminance section of a memory-mapped container (format::Container::view). Vulkan
  /// imports this range in place with VK_EXT_external_memory_host when it can, so with import
  /// the memory must outlive the renderer or the next set_scene. Needs 4-byte alignment.
  std::span<const codec::VertexLuminanceRecord> luminance_records;
  /// Optional: the whole mapping luminance_records lies in (the container's bytes()). When set,
  /// the import range (the records widened to the device's import alignment) must lie inside it,
  /// else the records are staged; when empty, the widening is assumed to stay in owned pages.
  std::span<const std::byte> luminance_mapping;
};

/// Probes [first, first + count) of Lighting::records.
struct ProbeRange {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

/// Records [first, first + count) of Scene::luminance_records.
struct RecordRange {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

/// What changed in a scene since the renderer was given it (set_scene, or the last update_scene):
/// the engine loop's work of one frame, uploaded alone. Everything not listed is as before.
struct SceneChanges {
  /// Probes rewritten in place (a ProbeResidency's filled and freed slots: changed_probe_ranges).
  /// The records must be the ones the renderer holds: the same spans over the same memory.
  std::vector<ProbeRange> probe_ranges;
  std::vector<std::uint32_t> moved_meshes;      ///< positions and normals changed (same vertex count)
  std::vector<std::uint32_t> boxes;             ///< Lighting::boxes entries changed (objects moved)
  std::vector<std::uint32_t> luminance_meshes;  ///< Mesh::luminance_first changed (their cell loaded or left)
  /// Scene::luminance_records rewritten in place (a LuminanceResidency's filled and freed ranges:
  /// changed_ranges), the same span over the same memory.
  std::vector<RecordRange> luminance_ranges;
  std::vector<std::uint32_t> blocks;            ///< Lighting::blocks entries rewritten (given blocks only)
  bool empty() const {
    return probe_ranges.empty() && moved_meshes.empty() && boxes.empty() && luminance_meshes.empty() &&
           luminance_ranges.empty() && blocks.empty();
  }
};

struct Camera {
  glm::vec3 eye{0.0f, 1.0f, 5.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_degrees = 60.0f;  ///< vertical field of view, in (0, 180)
  float z_near = 0.05f;        ///< metres
  float z_far = 500.0f;
};

/// Feature switches (all on by default). With all off the shading is plain SH3 irradiance of
/// the atlas at the pixel (the benchmark baseline).
struct Features {
  bool masking = true;          ///< triple-product hemisphere masking before extraction
  bool dominant = true;         ///< per-pixel dominant light extraction
  bool dering = true;           ///< runtime deringing: less extraction away from the pre-mask direction
  bool occlusion = true;        ///< probe occlusion when interpolating probes into the atlas
  /// With occlusion: an atlas-lit object's shadow on its surroundings, as its own corners see them
  /// (runtime::shadow_surroundings, spec/lighting.md 11)
  bool object_shadow = true;
  bool hybrid = true;           ///< vertex luminance with atlas chroma (meshes that have it)
  bool cone_dominant = true;    ///< wide screen-space cone: soft self-shadow of the dominant light
  bool cone_direct = true;      ///< narrow cone: shadow of the sun / local light

  /// All switches off.
  static Features none();
  /// Parses "all", "none", or a comma list of names, each optionally prefixed by '-' (off) or
  /// '+'/nothing (on), applied left to right starting from all on: "-masking,-cone_direct".
  /// Names: masking, dominant, dering, occlusion, object_shadow, hybrid, cone, cone_dominant,
  /// cone_direct.
  static Result<Features> parse(const std::string& text);
  std::string to_string() const;
};

/// Screen-space cone tracing parameters (the depth buffer as a height field).
struct ConeParams {
  float dominant_tan_half_angle = 0.35f;  ///< wide cone for the extracted light
  /// Pixels lit by the probes alone (no vertex luminance) widen the dominant light's cone to the
  /// angular radius of its lobe (IrradianceTerms::lobe_tan_half), at most this; >= the narrowest.
  float dominant_max_tan_half_angle = 1.0f;
  float direct_tan_half_angle = 0.06f;    ///< narrow cone for the sun / local light
  float max_distance = 2.0f;              ///< metres marched from the surface
  float thickness = 0.5f;                 ///< metres: deeper height-field differences are not occluders
  std::uint32_t steps = 16;               ///< samples along the cone axis, 1..64
};

struct RenderRequest {
  Camera camera;
  std::uint32_t width = 160;   ///< pixels, 1..8192
  std::uint32_t height = 120;
  Features features;
  ConeParams cone;
  glm::vec3 background{0.0f};  ///< radiance where no geometry was hit
};

/// A linear HDR RGBA float image, rows top to bottom; alpha is 1 where geometry was hit, else 0.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> rgba;  ///< width * height * 4
  glm::vec3 rgb(std::uint32_t x, std::uint32_t y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
    return {rgba[i], rgba[i + 1], rgba[i + 2]};
  }
  float alpha(std::uint32_t x, std::uint32_t y) const {
    return rgba[(static_cast<std::size_t>(y) * width + x) * 4 + 3];
  }
};

/// What a backend did, for reports and benchmarks.
struct RenderStats {
  std::string backend;      ///< "vulkan" or "cpu"
  std::string device_name;  ///< Vulkan device, or "cpu"
  std::string upload_path;  ///< "host-import" (VK_EXT_external_memory_host), "staging", or "none"
  std::uint64_t uploaded_bytes = 0;  ///< last set_scene or update_scene: bytes written for the device
  double upload_ms = 0.0;   ///< last set_scene or update_scene
  double frame_ms = 0.0;    ///< last render: submit to fence signalled (GPU), or shading (CPU)
  std::uint64_t validation_messages = 0;  ///< warnings + errors reported by the validation layer
  /// Atlas objects (Lighting::boxes) whose 8 corners the last render evaluated: every box after
  /// set_scene or a switch of the occlusion feature, then only those set_atlas_box moved.
  std::uint64_t atlas_evaluations = 0;
  /// How Scene::luminance_records reached the shaders: "host-import" (the mapped records used in
  /// place), "staging" (copied to a device buffer), "cpu" (CPU backend decode), or "none".
  std::string luminance_path = "none";
  /// Device bytes allocated for the per-pixel probes (Vulkan: the GpuProbe buffer and the kd-tree
  /// node buffer, one of each per record of Lighting::records; render/gpu_layout.hpp). With a
  /// ProbeResidency's records this is its pool_bytes(), to the byte. 0 on the CPU backend.
  std::uint64_t probe_device_bytes = 0;
  /// Device bytes of the object atlas (Vulkan: its 7 RGBA32F 3D textures and their staging
  /// buffer, render::detail::atlas_device_bytes). 0 on the CPU backend.
  std::uint64_t atlas_device_bytes = 0;
  /// Device bytes allocated for Scene::luminance_records (Vulkan staging them: their size, to the
  /// byte; 0 when imported in place, without records, or on the CPU backend).
  std::uint64_t luminance_device_bytes = 0;
  std::uint64_t probe_updates = 0;  ///< probes the last update_scene rewrote
  /// Bytes of atlas texels the last render copied to the device (Vulkan): every block after
  /// set_scene, then only the blocks that changed (an object that did not move costs nothing).
  std::uint64_t atlas_upload_bytes = 0;
};

/// One backend instance. Thread safety: none inside one instance (set_scene, render and stats
/// must come from one thread at a time, or be serialised by the caller); separate instances may
/// be used from separate threads at once.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Validates and uploads the scene. The renderer keeps no pointer into `scene` after return,
  /// except with host-memory import, where the vertex/index arrays are used in place: the scene
  /// must then outlive the renderer or the next set_scene.
  virtual Result<void> set_scene(const Scene& scene) = 0;
  /// Moves, turns or resizes atlas box `index` of the current scene (a dynamic object moved):
  /// the next render re-evaluates that object's block, and only when the box changed.
  virtual Result<void> set_atlas_box(std::size_t index, const AtlasBox& box) = 0;
  /// The frame's changes to the scene last given (`scene` is the whole scene as it is now, with
  /// the same meshes, vertex counts, boxes and records): only what `changes` lists is uploaded.
  /// After it the renderer renders exactly what set_scene(scene) would. kInvalidArgument when
  /// the scene is not the one the renderer holds (another mesh count, vertex count or record
  /// span) or a listed index is out of range; the renderer is unchanged then.
  virtual Result<void> update_scene(const Scene& scene, const SceneChanges& changes) = 0;
  virtual Result<Image> render(const RenderRequest& request) = 0;
  virtual RenderStats stats() const = 0;
  /// Whether set_scene(scene) would read scene.luminance_records in place (Vulkan importing the
  /// mapping with VK_EXT_external_memory_host) rather than copy or decode them: a streaming
  /// caller then binds resident meshes to the mapping, else it gives a LuminanceResidency's pool.
  virtual bool imports_records(const Scene& scene) const {
    (void)scene;
    return false;
  }
};

/// The CPU reference backend (always available).
std::unique_ptr<Renderer> make_cpu_renderer();

/// Checks a scene: sizes agree, indices in range, finite values, boxes exist. Shared by backends.
Result<void> validate_scene(const Scene& scene);
/// An atlas box of index `index` (for the message): finite centre, half extents > 0.
Result<void> validate_atlas_box(const AtlasBox& box, std::size_t index);
Result<void> validate_request(const RenderRequest& request);

/// What update_scene needs unchanged from set_scene: the meshes' vertex counts, the box count,
/// and where the probe and luminance records lie. Shared by backends.
struct SceneShape {
  std::vector<std::size_t> vertices;  ///< per mesh
  std::size_t boxes = 0;
  bool given_blocks = false;  ///< Lighting::blocks given
  const void* probe_positions = nullptr;
  std::size_t probes = 0;
  const void* luminance_records = nullptr;
  std::size_t luminance_record_count = 0;
  static SceneShape of(const Scene& scene);
};
/// update_scene's checks: `scene` has `held`'s shape, every index `changes` lists is in range
/// (in any order, repeats allowed), each probe range lies in the records, moved meshes have finite vertices, changed boxes are valid and changed luminance
/// bindings lie in the records given. Costs what the changes list, not the scene.
Result<void> validate_scene_update(const SceneShape& held, const Scene& scene, const SceneChanges& changes);

}  // namespace overcast::render
