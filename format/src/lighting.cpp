// Typed lighting sections: BakeData <-> section list (spec/container.md section 5).
#include "overcast/format/lighting.hpp"

#include <cstring>

#include "layout.hpp"
#include "lighting_checks.hpp"
#include "overcast/codec/vertex_luminance.hpp"

namespace overcast::format {
namespace {

static_assert(sizeof(codec::Sh3Rgb) == 108, "authoring_probe_sh records are 27 packed floats");

template <class T>
std::vector<std::byte> to_bytes(const T* data, std::size_t count, std::span<const std::byte> prefix = {}) {
  std::vector<std::byte> out(prefix.size() + count * sizeof(T));
  if (!prefix.empty()) std::memcpy(out.data(), prefix.data(), prefix.size());
  if (count != 0) std::memcpy(out.data() + prefix.size(), data, count * sizeof(T));
  return out;
}

template <class T>
std::span<const std::byte> as_bytes_of(const T& v) {
  return std::span<const std::byte>(reinterpret_cast<const std::byte*>(&v), sizeof(T));
}

template <class T>
std::vector<T> records_from(std::span<const std::byte> payload, std::size_t header, std::uint64_t count) {
  std::vector<T> out(count);  // count * sizeof(T) == payload.size() - header: checked by check_lighting
  if (count != 0) std::memcpy(out.data(), payload.data() + header, count * sizeof(T));
  return out;
}

}  // namespace

Result<std::vector<SectionInput>> bake_sections(const BakeData& data, const BakeWriteOptions& options) {
  using namespace detail;
  if (data.probes.size() > UINT32_MAX || data.cells.size() > UINT32_MAX) {
    return Error{ErrorCode::kInvalidArgument, 0, "more than 2^32 probes or cells"};
  }
  if (data.vertex_record_version != codec::kVertexLuminanceRecordVersion &&
      data.vertex_record_version != codec::kVertexLuminanceRecordVersionUnitCosine) {
    return Error{ErrorCode::kInvalidArgument, 0,
                 "vertex_record_version " + std::to_string(data.vertex_record_version) + " is not 1 or 2"};
  }
  if (data.authoring_vertex.size() % 2 != 0) {
    return Error{ErrorCode::kInvalidArgument, 0, "authoring_vertex holds 2 floats per vertex (odd size given)"};
  }
  ProbeLayoutHeader layout = data.layout;
  layout.probe_count = static_cast<std::uint32_t>(data.probes.size());
  StreamingIndexHeader streaming = data.streaming;
  streaming.cell_count = static_cast<std::uint32_t>(data.cells.size());

  std::vector<SectionInput> out;
  auto add = [&](std::size_t slot, std::vector<std::byte> payload, std::uint64_t count, bool compress) {
    const SectionShape& shape = section_shape(slot);
    SectionInput s;
    s.type = shape.type;
    s.flags = shape.required ? kSectionRequired : 0u;
    s.compression = compress ? Compression::kZstd : Compression::kNone;
    s.record_version = 1;
    s.record_size = shape.record_size;
    s.record_count = count;
    s.data = std::move(payload);
    out.push_back(std::move(s));
  };
  const bool rec = options.compress_records;
  const bool aut = options.compress_authoring;
  add(kSlotMetadata, to_bytes(data.metadata_json.data(), data.metadata_json.size()), 0, false);
  add(kSlotProbeLayout, to_bytes(data.probes.data(), data.probes.size(), as_bytes_of(layout)), data.probes.size(), rec);
  add(kSlotProbeSh, to_bytes(data.probe_sh.data(), data.probe_sh.size()), data.probe_sh.size(), rec);
  if (!data.occlusion.empty()) {
    add(kSlotOcclusion, to_bytes(data.occlusion.data(), data.occlusion.size()), data.occlusion.size(), rec);
  }
  add(kSlotMeshTable, to_bytes(data.meshes.data(), data.meshes.size()), data.meshes.size(), rec);
  // 1.0 and 1.1 know only version-1 vertex records: version-2 values are folded into them.
  const std::uint32_t vertex_version =
      options.container.version_minor >= 2 ? data.vertex_record_version : codec::kVertexLuminanceRecordVersionUnitCosine;
  const bool fold = vertex_version != data.vertex_record_version;
  std::vector<codec::VertexLuminanceRecord> folded;
  std::vector<float> folded_authoring;
  if (fold) {
    folded.resize(data.vertices.size());
    for (std::size_t i = 0; i < folded.size(); ++i) {
      folded[i] = codec::encode_vertex_luminance(
          codec::vertex_luminance_as_version1(codec::decode_vertex_luminance(data.vertices[i])));
    }
    folded_authoring.resize(data.authoring_vertex.size());
    for (std::size_t i = 0; i + 1 < folded_authoring.size(); i += 2) {
      const codec::VertexLuminance v =
          codec::vertex_luminance_as_version1({data.authoring_vertex[i], data.authoring_vertex[i + 1]});
      folded_authoring[i] = v.base;
      folded_authoring[i + 1] = v.directional;
    }
  }
  const auto& vertices = fold ? folded : data.vertices;
  const auto& authoring_vertex = fold ? folded_authoring : data.authoring_vertex;
  add(kSlotVertex, to_bytes(vertices.data(), vertices.size()), vertices.size(), rec);
  out.back().record_version = vertex_version;
  add(kSlotStreaming, to_bytes(data.cells.data(), data.cells.size(), as_bytes_of(streaming)), data.cells.size(), rec);
  if (!data.authoring_sh.empty()) {
    add(kSlotAuthoringSh, to_bytes(data.authoring_sh.data(), data.authoring_sh.size()), data.authoring_sh.size(), aut);
  }
  if (!data.authoring_occlusion.empty()) {
    add(kSlotAuthoringOcclusion, to_bytes(data.authoring_occlusion.data(), data.authoring_occlusion.size()),
        data.authoring_occlusion.size(), aut);
  }
  if (!authoring_vertex.empty()) {
    add(kSlotAuthoringVertex, to_bytes(authoring_vertex.data(), authoring_vertex.size()), authoring_vertex.size() / 2,
        aut);
    out.back().record_version = vertex_version;
  }
  if (!data.mesh_lighting.empty() && options.container.version_minor >= 1) {
    static_assert(sizeof(MeshLighting) == 4);
    add(kSlotMeshLighting, to_bytes(data.mesh_lighting.data(), data.mesh_lighting.size()), data.mesh_lighting.size(),
        rec);
  }

  // Same rules as the validator, on what is about to be written.
  std::vector<SectionInfo> infos(out.size());
  LightingPayloads payloads;
  for (std::size_t i = 0; i < out.size(); ++i) {
    infos[i].type = out[i].type;
    infos[i].flags = out[i].flags;
    infos[i].record_version = out[i].record_version;
    infos[i].record_size = out[i].record_size;
    infos[i].record_count = out[i].record_count;
    infos[i].compression = Compression::kZstd;  // offsets in messages are meaningless before writing
    infos[i].decoded_size = out[i].data.size();
    const std::size_t slot = lighting_slot(out[i].type);
    payloads.info[slot] = &infos[i];
    payloads.payload[slot] = out[i].data;
  }
  std::vector<Diagnostic> problems;
  check_lighting(payloads, problems);
  if (!problems.empty()) {
    return Error{ErrorCode::kInvalidArgument, 0, "inconsistent bake data: " + problems.front().message};
  }
  for (const SectionInput& u : data.unknown_optional) {
    if (is_known_section_type(u.type) || u.required()) {
      return Error{ErrorCode::kInvalidArgument, 0,
                   "unknown_optional holds section type " + std::to_string(u.type) + " that is known or required"};
    }
    // Copied through as stored (convert): a zstd frame that does not decode to decoded_size would
    // make the written file fail validation, so it is decoded once here.
    if (u.pre_encoded && u.compression == Compression::kZstd) {
      SectionInfo s;
      s.type = u.type;
      s.compression = u.compression;
      s.stored_size = u.data.size();
      s.decoded_size = u.decoded_size;
      if (auto d = detail::zstd_decode_growing(s, u.data); !d) {
        return Error{ErrorCode::kInvalidArgument, 0,
                     "unknown_optional section type " + std::to_string(u.type) + ": " + d.error().message};
      }
    }
    out.push_back(u);
  }
  return out;
}

Result<void> write_bake_file(const std::string& path, const BakeData& data, const BakeWriteOptions& options) {
  auto sections = bake_sections(data, options);
  if (!sections) return sections.error();
  return write_container_file(path, sections.value(), options.container);
}

Result<BakeData> read_bake(const Container& container) {
  using namespace detail;
  LightingPayloads payloads;
  std::vector<std::vector<std::byte>> decoded(kSlotCount);
  BakeData out;
  for (const SectionInfo& s : container.sections()) {
    if (auto h = container.verify_section(s); !h) return h.error();
    const std::size_t slot = lighting_slot(s.type);
    if (slot == kSlotCount) {
      // Only optional ones get here: open() rejects unknown required sections. Kept as stored,
      // but a zstd frame must decode (as validate checks): a copy of a corrupt one would make
      // the file written from this bake invalid.
      if (s.compression == Compression::kZstd) {
        if (auto d = container.decode(s); !d) return d.error();
      }
      SectionInput u;
      u.type = s.type;
      u.flags = s.flags;
      u.compression = s.compression;
      u.record_version = s.record_version;
      u.record_size = s.record_size;
      u.record_count = s.record_count;
      const auto stored = container.stored_bytes(s);
      u.data.assign(stored.begin(), stored.end());
      u.pre_encoded = true;
      u.decoded_size = s.decoded_size;
      out.unknown_optional.push_back(std::move(u));
      continue;
    }
    payloads.info[slot] = &s;
    if (s.compression == Compression::kNone) {
      auto v = container.view(s);
      if (!v) return v.error();
      payloads.payload[slot] = v.value();
    } else {
      // Grows with what the frame produces; open() capped the total at kMaxZstdDecodedTotal.
      auto d = container.decode(s);
      if (!d) return d.error();
      decoded[slot] = std::move(d.value());
      payloads.payload[slot] = decoded[slot];
    }
  }
  std::vector<Diagnostic> problems;
  check_lighting(payloads, problems);
  if (!problems.empty()) return Error{problems.front().code, problems.front().offset, problems.front().message};

  auto count = [&](std::size_t slot) { return payloads.info[slot] ? payloads.info[slot]->record_count : 0; };
  const auto& pl = payloads.payload;
  if (payloads.info[kSlotMetadata]) {
    out.metadata_json.assign(reinterpret_cast<const char*>(pl[kSlotMetadata].data()), pl[kSlotMetadata].size());
  }
  if (payloads.info[kSlotProbeLayout]) {
    std::memcpy(&out.layout, pl[kSlotProbeLayout].data(), sizeof(ProbeLayoutHeader));
    out.probes = records_from<ProbePosition>(pl[kSlotProbeLayout], sizeof(ProbeLayoutHeader), count(kSlotProbeLayout));
  }
  out.probe_sh = records_from<codec::ProbeShRecord>(pl[kSlotProbeSh], 0, count(kSlotProbeSh));
  out.occlusion = records_from<codec::OcclusionRecord>(pl[kSlotOcclusion], 0, count(kSlotOcclusion));
  out.meshes = records_from<MeshEntry>(pl[kSlotMeshTable], 0, count(kSlotMeshTable));
  out.vertices = records_from<codec::VertexLuminanceRecord>(pl[kSlotVertex], 0, count(kSlotVertex));
  out.vertex_record_version = payloads.info[kSlotVertex] ? payloads.info[kSlotVertex]->record_version
                                                         : codec::kVertexLuminanceRecordVersion;
  if (payloads.info[kSlotStreaming]) {
    std::memcpy(&out.streaming, pl[kSlotStreaming].data(), sizeof(StreamingIndexHeader));
    out.cells = records_from<StreamingCell>(pl[kSlotStreaming], sizeof(StreamingIndexHeader), count(kSlotStreaming));
  }
  out.authoring_sh = records_from<codec::Sh3Rgb>(pl[kSlotAuthoringSh], 0, count(kSlotAuthoringSh));
  out.authoring_occlusion = records_from<codec::OcclusionFit>(pl[kSlotAuthoringOcclusion], 0, count(kSlotAuthoringOcclusion));
  out.authoring_vertex = records_from<float>(pl[kSlotAuthoringVertex], 0, 2 * count(kSlotAuthoringVertex));
  out.mesh_lighting = records_from<MeshLighting>(pl[kSlotMeshLighting], 0, count(kSlotMeshLighting));
  return out;
}

}  // namespace overcast::format
