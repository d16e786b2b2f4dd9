// Typed lighting sections: BakeData <-> section list (spec/container.md section 5).
#include <overcast/format/lighting.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "layout.hpp"
#include "lighting_checks.hpp"
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/vertex_luminance.hpp>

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
  if (data.occlusion_record_version != codec::kOcclusionRecordVersion &&
      data.occlusion_record_version != codec::kOcclusionRecordVersionBox) {
    return Error{ErrorCode::kInvalidArgument, 0,
                 "occlusion_record_version " + std::to_string(data.occlusion_record_version) + " is not 1 or 2"};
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
  // 1.2 and older know only version-1 occlusion records: box fits are folded into blends.
  const std::uint32_t occlusion_version =
      options.container.version_minor >= 3 ? data.occlusion_record_version : codec::kOcclusionRecordVersion;
  const bool fold_occlusion = occlusion_version != data.occlusion_record_version;
  std::vector<codec::OcclusionRecord> folded_occlusion;
  std::vector<codec::OcclusionFit> folded_authoring_occlusion;
  if (fold_occlusion) {
    const float range = data.layout.occlusion_max_distance;
    folded_occlusion.resize(data.occlusion.size());
    for (std::size_t i = 0; i < folded_occlusion.size(); ++i) {
      folded_occlusion[i] =
          codec::encode_occlusion(codec::occlusion_as_blend(codec::decode_occlusion(data.occlusion[i], range), range), range);
    }
    folded_authoring_occlusion.resize(data.authoring_occlusion.size());
    for (std::size_t i = 0; i < folded_authoring_occlusion.size(); ++i) {
      folded_authoring_occlusion[i] = codec::occlusion_as_blend(data.authoring_occlusion[i], range);
    }
  }
  const auto& occlusion = fold_occlusion ? folded_occlusion : data.occlusion;
  const auto& authoring_occlusion = fold_occlusion ? folded_authoring_occlusion : data.authoring_occlusion;
  if (!occlusion.empty()) {
    add(kSlotOcclusion, to_bytes(occlusion.data(), occlusion.size()), occlusion.size(), rec);
    out.back().record_version = occlusion_version;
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
  if (!authoring_occlusion.empty()) {
    add(kSlotAuthoringOcclusion, to_bytes(authoring_occlusion.data(), authoring_occlusion.size()),
        authoring_occlusion.size(), aut);
    out.back().record_version = occlusion_version;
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

bool LightingView::in_place(SectionType type) const {
  return std::find(mapped_.begin(), mapped_.end(), type) != mapped_.end();
}

std::uint64_t LightingView::decoded_bytes(SectionType type) const {
  std::uint64_t n = 0;
  for (const Owned& o : owned_) n += o.type == type ? o.bytes.size() : 0;
  return n;
}

std::uint64_t LightingView::decoded_bytes() const {
  std::uint64_t n = 0;
  for (const Owned& o : owned_) n += o.bytes.size();
  return n;
}

namespace {
bool viewed(std::uint32_t type, const LightingViewOptions& options) {
  const std::size_t slot = detail::lighting_slot(type);
  if (slot == detail::kSlotCount) return false;
  const bool authoring = slot == detail::kSlotAuthoringSh || slot == detail::kSlotAuthoringOcclusion ||
                         slot == detail::kSlotAuthoringVertex;
  return options.authoring || !authoring;
}
}  // namespace

std::uint64_t lighting_decoded_size(const Container& container, const LightingViewOptions& options) {
  std::uint64_t n = 0;
  for (const SectionInfo& s : container.sections()) {
    if (viewed(s.type, options) && s.compression != Compression::kNone) n += s.decoded_size;  // each < 2^40: no wrap
  }
  return n;
}

Result<LightingView> view_lighting(const Container& container, const LightingViewOptions& options) {
  using namespace detail;
  // The decode limit, from the declared sizes, before anything is decoded.
  const std::uint64_t to_decode = lighting_decoded_size(container, options);
  if (to_decode > options.max_decoded_bytes) {
    return Error{ErrorCode::kBufferTooSmall, 0,
                 "decoding the zstd lighting sections needs " + std::to_string(to_decode) + " bytes, over the limit of " +
                     std::to_string(options.max_decoded_bytes)};
  }
  LightingView out;
  LightingPayloads payloads;
  payloads.probe_positions = options.probe_positions;
  out.owned_.reserve(kSlotCount);
  for (const SectionInfo& s : container.sections()) {
    if (!viewed(s.type, options)) continue;
    const std::size_t slot = lighting_slot(s.type);
    if (options.verify_hashes) {
      OVERCAST_TRY(container.verify_section(s));
    }
    payloads.info[slot] = &s;
    const auto type = static_cast<SectionType>(s.type);
    if (s.compression == Compression::kNone) {
      auto v = container.view(s);
      if (!v) return v.error();
      // Sections start on 4096-byte boundaries of the file; only a misaligned from_memory buffer
      // can misalign the records, and then they are copied rather than read unaligned.
      if (reinterpret_cast<std::uintptr_t>(v->data()) % alignof(std::uint64_t) == 0) {
        payloads.payload[slot] = v.value();
        out.mapped_.push_back(type);
        continue;
      }
      out.owned_.push_back({type, std::vector<std::byte>(v->begin(), v->end())});
    } else {
      // Grows with what the frame produces; open() capped the total at kMaxZstdDecodedTotal.
      auto d = container.decode(s);
      if (!d) return d.error();
      out.owned_.push_back({type, std::move(d.value())});
    }
    payloads.payload[slot] = out.owned_.back().bytes;
  }
  std::vector<Diagnostic> problems;
  check_lighting(payloads, problems);
  if (!problems.empty()) return Error{problems.front().code, problems.front().offset, problems.front().message};

  // Every span below holds exactly record_count records: check_lighting proved the sizes.
  const auto& pl = payloads.payload;
  auto records = [&]<class T>(std::size_t slot, std::size_t header, std::uint64_t per_record, T*) {
    if (!payloads.info[slot]) return std::span<const T>{};
    return std::span<const T>(reinterpret_cast<const T*>(pl[slot].data() + header),
                              payloads.info[slot]->record_count * per_record);
  };
  if (payloads.info[kSlotMetadata]) {
    out.metadata_json = std::string_view(reinterpret_cast<const char*>(pl[kSlotMetadata].data()), pl[kSlotMetadata].size());
  }
  // The fixed header a section starts with, copied out; false when the section is absent.
  auto header = [&]<class H>(std::size_t slot, H& h) {
    if (!payloads.info[slot]) return false;
    std::memcpy(&h, pl[slot].data(), sizeof(H));
    return true;
  };
  out.has_probe_layout = header(kSlotProbeLayout, out.layout);
  out.has_streaming_index = header(kSlotStreaming, out.streaming);
  out.vertex_record_version =
      payloads.info[kSlotVertex] ? payloads.info[kSlotVertex]->record_version : codec::kVertexLuminanceRecordVersion;
  out.occlusion_record_version = payloads.info[kSlotOcclusion]         ? payloads.info[kSlotOcclusion]->record_version
                                 : payloads.info[kSlotAuthoringOcclusion] ? payloads.info[kSlotAuthoringOcclusion]->record_version
                                                                          : codec::kOcclusionRecordVersion;
  out.probes = records(kSlotProbeLayout, sizeof(ProbeLayoutHeader), 1, static_cast<ProbePosition*>(nullptr));
  out.probe_sh = records(kSlotProbeSh, 0, 1, static_cast<codec::ProbeShRecord*>(nullptr));
  out.occlusion = records(kSlotOcclusion, 0, 1, static_cast<codec::OcclusionRecord*>(nullptr));
  out.meshes = records(kSlotMeshTable, 0, 1, static_cast<MeshEntry*>(nullptr));
  out.vertices = records(kSlotVertex, 0, 1, static_cast<codec::VertexLuminanceRecord*>(nullptr));
  out.cells = records(kSlotStreaming, sizeof(StreamingIndexHeader), 1, static_cast<StreamingCell*>(nullptr));
  out.authoring_sh = records(kSlotAuthoringSh, 0, 1, static_cast<codec::Sh3Rgb*>(nullptr));
  out.authoring_occlusion = records(kSlotAuthoringOcclusion, 0, 1, static_cast<codec::OcclusionFit*>(nullptr));
  out.authoring_vertex = records(kSlotAuthoringVertex, 0, 2, static_cast<float*>(nullptr));
  out.mesh_lighting = records(kSlotMeshLighting, 0, 1, static_cast<MeshLighting*>(nullptr));
  return out;
}

Result<BakeData> read_bake(const Container& container) {
  BakeData out;
  // Unknown optional sections (open() rejects unknown required ones) are kept as stored, but
  // hash-checked and, when zstd, decoded once (as validate does): a copy of a corrupt one would
  // make the file written from this bake invalid.
  for (const SectionInfo& s : container.sections()) {
    if (detail::lighting_slot(s.type) != detail::kSlotCount) continue;
    OVERCAST_TRY(container.verify_section(s));
    if (s.compression == Compression::kZstd) {
      OVERCAST_TRY(container.decode(s));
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
  }
  auto view = view_lighting(container);
  if (!view) return view.error();
  const LightingView& v = *view;
  auto copy = [](auto span) { return std::vector<std::remove_const_t<typename decltype(span)::element_type>>(span.begin(), span.end()); };
  out.metadata_json.assign(v.metadata_json);
  if (v.has_probe_layout) out.layout = v.layout;
  if (v.has_streaming_index) out.streaming = v.streaming;
  out.vertex_record_version = v.vertex_record_version;
  out.occlusion_record_version = v.occlusion_record_version;
  out.probes = copy(v.probes);
  out.probe_sh = copy(v.probe_sh);
  out.occlusion = copy(v.occlusion);
  out.meshes = copy(v.meshes);
  out.vertices = copy(v.vertices);
  out.cells = copy(v.cells);
  out.authoring_sh = copy(v.authoring_sh);
  out.authoring_occlusion = copy(v.authoring_occlusion);
  out.authoring_vertex = copy(v.authoring_vertex);
  out.mesh_lighting = copy(v.mesh_lighting);
  return out;
}

double cell_box_slack(const StreamingIndexHeader& h, const StreamingCell& c) {
  const auto size = static_cast<double>(h.cell_size);
  double far = 1.0;
  for (int a = 0; a < 3; ++a) {
    far = std::max(far, std::abs(static_cast<double>(c.coord[a])) + 1.0);
  }
  for (int a = 0; a < 3; ++a) far += std::abs(static_cast<double>(h.origin[a])) / size;
  return 1e-3 + 1e-6 * far;
}

void cell_box(const StreamingIndexHeader& h, const StreamingCell& c, double lo[3], double hi[3]) {
  const auto size = static_cast<double>(h.cell_size);
  const double tol = cell_box_slack(h, c) * size;
  for (int a = 0; a < 3; ++a) {
    const double o = static_cast<double>(h.origin[a]) + static_cast<double>(c.coord[a]) * size;
    lo[a] = o - tol;
    hi[a] = o + size + tol;
  }
}

}  // namespace overcast::format
