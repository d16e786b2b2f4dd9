// Sharded bakes (spec/shard.md): bake_shard() traces shard K of N of a bake's work (a contiguous
// range of work cells, balanced by nominal rays) into ShardData; merge_shards() assembles shards
// into exactly the BakeOutput a single-run bake() gives (bake() itself is bake_shard(0, 1) and
// merge_shards of that one shard). Shard files: write_shard_file / read_shard_file.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

inline constexpr std::uint32_t kShardFormatVersion = 1;
/// The most shards of one bake (bake --shard K/N; shard files with a larger N are refused).
inline constexpr std::uint32_t kMaxShards = 65536;

struct ShardProbe {
  std::uint32_t index = 0;  ///< in the whole bake's probe order (grid x fastest, or explicit order)
  glm::vec3 position{0.0f};  ///< final (after relocation)
  std::uint32_t flags = format::kProbeValid;
  bool refined = false;
  codec::Sh3Rgb sh;          ///< deringed radiance SH (zero for an invalid probe)
  codec::OcclusionFit fit;   ///< meaningful only when the bake has occlusion
};

struct ShardTest {
  float area = 0.0f, interpolated = 0.0f, traced = 0.0f;
  bool buried = false;
};

struct ShardMesh {
  std::uint32_t index = 0;  ///< scene mesh index
  std::uint32_t gltf_node = 0, gltf_mesh = 0, gltf_primitive = 0;
  std::uint32_t gltf_instance = 0;  ///< EXT_mesh_gpu_instancing instance (0 without it)
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
  float brightest = 0.0f;  ///< largest vertex irradiance luminance of the mesh
  std::vector<codec::VertexLuminance> vertices;
  std::vector<std::uint8_t> refined;  ///< per vertex, 0/1
  std::vector<glm::vec3> rgb;         ///< keep_vertex_rgb only; never in a shard file
  std::vector<glm::vec3> sample;      ///< keep_vertex_rgb only: where each vertex was traced; never in a shard file
  std::vector<ShardTest> tests;
};

struct ShardData {
  std::string metadata_json;
  std::uint32_t shard_index = 0, shard_count = 1;
  std::uint32_t plan_cells = 0, first_cell = 0, end_cell = 0;
  std::uint64_t plan_hash = 0;
  std::uint32_t probe_count = 0, mesh_count = 0, test_count = 0;
  std::uint64_t vertex_count = 0;
  bool grid = true;
  glm::vec3 grid_origin{0.0f};
  glm::uvec3 dims{0u};
  float spacing = 1.0f;
  float occlusion_max_distance = 0.0f;  ///< 0: no occlusion
  float cell_size = 16.0f;
  bool keep_authoring = false;
  bool test_meshes = false;
  /// How the probes' fits are read (bake --occlusion-model): the probe_occlusion record version.
  codec::OcclusionModel occlusion_model = codec::OcclusionModel::kBlend;
  format::MeshLighting mesh_lighting = format::MeshLighting::kVertex;  ///< of untested meshes
  std::uint64_t rays_traced = 0;
  std::vector<ShardProbe> probes;  ///< increasing index
  std::vector<ShardMesh> meshes;   ///< increasing index
  /// Reports of this shard's phases (in memory only).
  std::vector<PhaseReport> phases;
  double seconds = 0.0;
};

/// Traces shard `index` of `count` (0 <= index < count <= kMaxShards) of the bake bake() would do. Same
/// settings checks, progress and before_tracing as bake() (the estimate is of the whole bake;
/// the calibration samples the shard's own work).
Result<ShardData> bake_shard(const Scene& scene, const Sky& sky, const BakeSettings& settings, std::uint32_t index,
                                     std::uint32_t count, const BakeProgress& progress = {},
                                     const BakeStart& before_tracing = {});

/// Whether `shards` make one bake (spec/shard.md 4): an error naming the files (`names[i]` is
/// shards[i]'s) otherwise. The message starts with "shards do not make one bake" for the exit-4
/// refusals.
Result<void> check_shards(std::span<const ShardData> shards, std::span<const std::string> names);

/// Assembles shards that passed check_shards (any order) into the bake's output.
Result<BakeOutput> merge_shards(std::span<const ShardData> shards);

/// Shard file bytes (spec/shard.md 3) and their atomic write.
Result<std::vector<std::byte>> shard_file_bytes(const ShardData& shard);
Result<void> write_shard_file(const std::string& path, const ShardData& shard);
/// Reads and checks one shard file (spec/shard.md 4, exit-2 checks); messages do not name the file.
Result<ShardData> read_shard_file(const std::string& path);
Result<ShardData> read_shard_memory(std::span<const std::byte> bytes);

}  // namespace overcast::baker
