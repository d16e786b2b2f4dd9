// What a renderer draws: triangle meshes, their probe lighting (records, atlas boxes and blocks)
// and one direct light, the hybrid vertex luminance, what a frame changed, and the checks both
// backends run on them. Conventions: glTF frame (+Y up, right-handed, metres); radiance SH3 as
// in codec/sh.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/render/atlas_box.hpp>
#include <overcast/render/probe_records.hpp>
#include <overcast/render/result.hpp>

namespace overcast::render {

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


/// A sun (directional) or local (point) light shadowed by the narrow screen-space cone.
struct DirectLight {
  enum class Kind : std::uint32_t { kNone = 0, kDirectional = 1, kPoint = 2 };
  Kind kind = Kind::kNone;
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  ///< directional: unit, towards the light
  glm::vec3 position{0.0f};               ///< point: metres
  glm::vec3 irradiance{0.0f};             ///< directional: at normal incidence; point: at 1 m
};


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


/// Checks a scene: sizes agree, indices in range, finite values, boxes exist. Shared by backends.
Result<void> validate_scene(const Scene& scene);
/// An atlas box of index `index` (for the message): finite centre, half extents > 0.
Result<void> validate_atlas_box(const AtlasBox& box, std::size_t index);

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
