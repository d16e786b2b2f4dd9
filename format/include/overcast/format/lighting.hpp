// Typed lighting sections of the .ovc container (spec/container.md, "Lighting sections").
// Every struct here is the exact little-endian on-disk layout; sizes are static_asserted.
#pragma once

#include <cstdint>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <overcast/codec/records.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/format/container.hpp>

namespace overcast::format {

enum class ProbeLayoutKind : std::uint32_t { kGrid = 0, kExplicit = 1 };

/// Start of the kProbeLayout section; ProbePosition[probe_count] follow it.
struct ProbeLayoutHeader {
  std::uint32_t kind = 0;         ///< ProbeLayoutKind
  std::uint32_t probe_count = 0;
  float origin[3] = {0, 0, 0};    ///< grid: position of probe (0,0,0), metres
  float spacing[3] = {1, 1, 1};   ///< grid: metres between probes per axis
  std::uint32_t dims[3] = {0, 0, 0};  ///< grid: probes per axis (x fastest); 0 for explicit
  float occlusion_max_distance = 0;   ///< metres; escaped rays count as this distance
  std::uint32_t reserved[4] = {0, 0, 0, 0};
};
static_assert(sizeof(ProbeLayoutHeader) == 64);

enum ProbeFlags : std::uint32_t {
  kProbeValid = 1u << 0,  ///< not buried in geometry; runtime uses only valid probes
  kProbeMoved = 1u << 1,  ///< relocated out of geometry by the baker
};

struct ProbePosition {
  float position[3] = {0, 0, 0};
  std::uint32_t flags = kProbeValid;
};
static_assert(sizeof(ProbePosition) == 16);

/// One vertex luminance stream: the lit vertices of one glTF primitive under one node.
struct MeshEntry {
  std::uint32_t gltf_node = 0;
  std::uint32_t gltf_mesh = 0;
  std::uint32_t gltf_primitive = 0;
  std::uint32_t vertex_count = 0;
  std::uint64_t first_vertex = 0;  ///< index of its first record in kVertexLuminance
  std::uint32_t cell = 0;          ///< streaming cell index
  /// Which EXT_mesh_gpu_instancing instance of the node (0 without it; written as a reserved 0
  /// before the baker read that extension, so older files read as instance 0).
  std::uint32_t gltf_instance = 0;
};
static_assert(sizeof(MeshEntry) == 32);

/// How a mesh is lit (kMeshLighting, 1.1; spec/container.md 5.3). Values are frozen.
enum class MeshLighting : std::uint32_t {
  kVertex = 0,  ///< hybrid: its vertex luminance stream with the probes' chroma
  kProbes = 1,  ///< every pixel lit by the probes around it; the vertex stream is not shaded
};

/// Start of the kStreamingIndex section; StreamingCell[cell_count] follow it. Probes and meshes
/// are stored sorted by cell, so each cell's records are one contiguous range in every section.
struct StreamingIndexHeader {
  float cell_size = 16.0f;  ///< metres
  float origin[3] = {0, 0, 0};
  std::uint32_t cell_count = 0;
  std::uint32_t reserved[3] = {0, 0, 0};
};
static_assert(sizeof(StreamingIndexHeader) == 32);

struct StreamingCell {
  std::int32_t coord[3] = {0, 0, 0};  ///< integer cell coordinates: floor((p - origin) / cell_size)
  std::uint32_t first_probe = 0;
  std::uint32_t probe_count = 0;
  std::uint32_t first_mesh = 0;
  std::uint32_t mesh_count = 0;
  std::uint32_t reserved = 0;
  float bounds_min[3] = {0, 0, 0};  ///< of the cell's probes and meshes, metres
  float bounds_max[3] = {0, 0, 0};
  std::uint64_t first_vertex = 0;   ///< of its meshes' records in kVertexLuminance
  std::uint64_t vertex_count = 0;
};
static_assert(sizeof(StreamingCell) == 72);

/// A streaming cell's coordinate box: [origin + coord x cell_size, origin + (coord + 1) x
/// cell_size] per axis, grown on every side by cell_size x cell_box_slack(h, c) for the float
/// rounding of a writer's floor((p - origin) / cell_size). Every probe of a cell lies in it
/// (spec/container.md 5.2 rule 7), so a reader finds the cells near a point from their
/// coordinates alone. binary64; h.cell_size must be finite and > 0.
double cell_box_slack(const StreamingIndexHeader& h, const StreamingCell& c);
void cell_box(const StreamingIndexHeader& h, const StreamingCell& c, double lo[3], double hi[3]);

/// Everything a bake produces, decoded and copied. Tools that rewrite a bake (convert) and tests
/// use it; readers use the sections in place instead (view_lighting).
struct BakeData {
  std::string metadata_json = "{}";
  ProbeLayoutHeader layout;
  std::vector<ProbePosition> probes;
  std::vector<codec::ProbeShRecord> probe_sh;          ///< one per probe
  std::vector<codec::OcclusionRecord> occlusion;       ///< one per probe (may be empty)
  /// How `occlusion` (and authoring_occlusion) are read (spec/records/occlusion.md): 1, the blend
  /// of 3 faces (codec::kOcclusionRecordVersion), or 2, the oriented box (1.3,
  /// codec::kOcclusionRecordVersionBox). A file of 1.2 or older written from version-2 data gets
  /// the fits folded (codec::occlusion_as_blend).
  std::uint32_t occlusion_record_version = codec::kOcclusionRecordVersion;
  std::vector<MeshEntry> meshes;
  std::vector<codec::VertexLuminanceRecord> vertices;  ///< all streams, mesh order
  /// What `vertices` (and authoring_vertex) mean: codec::kVertexLuminanceRecordVersion (2: the
  /// directional value at the vertex's normal) or 1 (at n.l = 1; 1.0 and 1.1 files). A 1.0/1.1
  /// file written from version-2 data gets the values folded (codec::vertex_luminance_as_version1).
  std::uint32_t vertex_record_version = codec::kVertexLuminanceRecordVersion;
  StreamingIndexHeader streaming;
  std::vector<StreamingCell> cells;
  // Optional authoring data (bake --keep-authoring); empty when absent.
  std::vector<codec::Sh3Rgb> authoring_sh;
  std::vector<codec::OcclusionFit> authoring_occlusion;
  std::vector<float> authoring_vertex;  ///< 2 floats per vertex: base, directional
  /// 1.1: one per mesh (empty: every mesh kVertex, as in 1.0). Written only to 1.1+ files.
  std::vector<MeshLighting> mesh_lighting;
  /// Sections of types this build does not know, kept as stored (convert carries them over).
  std::vector<SectionInput> unknown_optional;
};

/// How mesh-table entry `mesh` is lit: its mesh_lighting value, kVertex when the file has none
/// (every 1.0 file) or the index is out of range (spec/container.md 5.3).
inline MeshLighting mesh_lighting_of(const BakeData& data, std::size_t mesh) {
  return mesh < data.mesh_lighting.size() ? data.mesh_lighting[mesh] : MeshLighting::kVertex;
}

struct BakeWriteOptions {
  WriteOptions container;
  /// Compress the big record sections with zstd (the runtime then decodes them into its pool).
  /// Off by default: uncompressed sections are mapped and used in place.
  bool compress_records = false;
  bool compress_authoring = true;
};

/// Builds the section list for a bake. Checks every consistency rule of spec/container.md 5.2
/// (kInvalidArgument naming the first broken one), so a written bake always validates; a zstd
/// section in unknown_optional must decode to its decoded_size. layout.probe_count and
/// streaming.cell_count are written as probes.size() and cells.size().
/// A 1.0 file (options.container.version_minor 0) leaves out what 1.0 does not have (mesh_lighting);
/// a 1.0 or 1.1 file holds version-1 vertex records (version-2 data is folded, spec/records/
/// vertex_luminance.md), a 1.2 or older file version-1 occlusion records (version-2 fits are
/// folded, codec::occlusion_as_blend). kInvalidArgument for a vertex_record_version or an
/// occlusion_record_version other than 1 and 2.
Result<std::vector<SectionInput>> bake_sections(const BakeData& data, const BakeWriteOptions& options = {});
Result<void> write_bake_file(const std::string& path, const BakeData& data, const BakeWriteOptions& options = {});
/// Decodes every known section (and keeps unknown optional ones, as stored, once their zstd frames
/// are known to decode), after checking every section hash and every consistency rule; the first
/// problem is returned as the error.
Result<BakeData> read_bake(const Container& container);

/// What view_lighting may do.
struct LightingViewOptions {
  /// Check every lighting section's hash before it is used (reads each section whole). The
  /// runtime leaves it off: it maps a level and touches only the cells it streams in.
  bool verify_hashes = true;
  /// Most bytes the view may decode zstd sections into (kBufferTooSmall above it, decided from
  /// the sections' declared decoded sizes before anything is decoded).
  std::uint64_t max_decoded_bytes = UINT64_MAX;
  /// false: the authoring sections (257-259) are left out as if absent: not decoded, not checked,
  /// empty spans (a runtime does not read them).
  bool authoring = true;
  /// false: the checks that read every probe position (spec/container.md 5.2 rule 4: finite;
  /// rule 7: inside its cell's bounds and coordinate box) are not made, so a view of a large level
  /// does not read its positions. The caller then checks a cell's probes before it uses them (the
  /// runtime's World does, when the cell loads). Every other rule is checked as before.
  bool probe_positions = true;
};

/// The lighting sections of a container, typed and checked, without copying them: each span
/// points into the container's mapping when its section is stored uncompressed (so the container
/// must outlive the view), or into memory the view owns when it is zstd (decoded once, here).
/// view_lighting checks every consistency rule of spec/container.md 5.2 (the rules validate and
/// read_bake check, in the same code), so each span holds exactly its section's record_count
/// records and every index in them (mesh streams, cell ranges) is in range. Absent sections give
/// empty spans. Built once, it is immutable: reading it from any number of threads is safe.
/// Movable (the owned buffers move with it), not copyable.
struct LightingView {
  std::string_view metadata_json = "{}";
  bool has_probe_layout = false;
  ProbeLayoutHeader layout;
  std::span<const ProbePosition> probes;
  std::span<const codec::ProbeShRecord> probe_sh;
  std::span<const codec::OcclusionRecord> occlusion;
  std::uint32_t occlusion_record_version = codec::kOcclusionRecordVersion;  ///< as BakeData's
  std::span<const MeshEntry> meshes;
  std::span<const codec::VertexLuminanceRecord> vertices;
  std::uint32_t vertex_record_version = codec::kVertexLuminanceRecordVersion;  ///< as BakeData's
  bool has_streaming_index = false;
  StreamingIndexHeader streaming;
  std::span<const StreamingCell> cells;
  std::span<const codec::Sh3Rgb> authoring_sh;
  std::span<const codec::OcclusionFit> authoring_occlusion;
  std::span<const float> authoring_vertex;  ///< 2 floats per vertex
  std::span<const MeshLighting> mesh_lighting;

  /// The known lighting section of `type` is present and read in place from the mapping (false:
  /// absent, or decoded into the view).
  bool in_place(SectionType type) const;
  /// Bytes the view holds decoded for the section of `type` (0 when absent or in place).
  std::uint64_t decoded_bytes(SectionType type) const;
  /// Bytes the view holds decoded, all sections together.
  std::uint64_t decoded_bytes() const;

  LightingView() = default;
  LightingView(LightingView&&) noexcept = default;
  LightingView& operator=(LightingView&&) noexcept = default;
  LightingView(const LightingView&) = delete;
  LightingView& operator=(const LightingView&) = delete;

 private:
  friend Result<LightingView> view_lighting(const Container& container, const LightingViewOptions& options);
  struct Owned {
    SectionType type;
    std::vector<std::byte> bytes;
  };
  std::vector<Owned> owned_;  // heap buffers: their addresses survive a move of the view
  std::vector<SectionType> mapped_;
};

/// Types and checks the lighting sections of `container` (see LightingView). Errors: the first
/// broken consistency rule (kBadSectionContent, as read_bake), a section hash (kSectionHash, when
/// verify_hashes), a zstd frame (kDecompress), or the decode limit (kBufferTooSmall).
Result<LightingView> view_lighting(const Container& container, const LightingViewOptions& options = {});

/// Bytes view_lighting(container, options) decodes: the declared decoded sizes of the zstd
/// lighting sections it reads.
std::uint64_t lighting_decoded_size(const Container& container, const LightingViewOptions& options = {});

/// How mesh-table entry `mesh` of a view is lit (as mesh_lighting_of for BakeData).
inline MeshLighting mesh_lighting_of(const LightingView& view, std::size_t mesh) {
  return mesh < view.mesh_lighting.size() ? view.mesh_lighting[mesh] : MeshLighting::kVertex;
}

/// Zero-copy typed view of one uncompressed section whose records are T (checks record_size, that
/// the section holds exactly record_count records after header_bytes, and alignment). Content
/// rules (spec/container.md 5.2) are not checked here: view_lighting checks them for every
/// lighting section at once.
template <class T>
Result<std::span<const T>> typed_view(const Container& c, const SectionInfo& s, std::size_t header_bytes = 0) {
  auto bytes = c.view(s);
  if (!bytes) return bytes.error();
  // Sections start on 4096-byte boundaries of the file; a Container::from_memory buffer that is
  // itself misaligned would make the records misaligned.
  if (reinterpret_cast<std::uintptr_t>(bytes->data() + header_bytes) % alignof(T) != 0) {
    return Error{ErrorCode::kInvalidArgument, s.offset, "section '" + section_type_name(s.type) +
                 "' is not aligned for its records (container memory misaligned)"};
  }
  if (s.record_size != sizeof(T) || bytes->size() < header_bytes ||
      (bytes->size() - header_bytes) / sizeof(T) != s.record_count ||
      (bytes->size() - header_bytes) % sizeof(T) != 0) {
    return Error{ErrorCode::kBadSectionContent, s.offset, "section '" + section_type_name(s.type) +
                 "' does not hold record_count records of " + std::to_string(sizeof(T)) + " bytes"};
  }
  return std::span<const T>(reinterpret_cast<const T*>(bytes->data() + header_bytes), s.record_count);
}

}  // namespace overcast::format
