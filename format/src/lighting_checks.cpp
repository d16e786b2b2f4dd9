// spec/container.md section 5.2, rule by rule. Payloads are untrusted: every record is read by
// memcpy after its size has been checked, and every count is compared before it is used as a
// loop bound or an index.
#include "lighting_checks.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "byte_io.hpp"
#include <overcast/format/lighting.hpp>

namespace overcast::format::detail {
namespace {

constexpr std::array<SectionShape, kSlotCount> kShapes = {{
    {1, true, 0, 0},
    {2, true, sizeof(ProbePosition), sizeof(ProbeLayoutHeader)},
    {3, true, sizeof(codec::ProbeShRecord), 0},
    {4, true, sizeof(codec::OcclusionRecord), 0},
    {5, true, sizeof(MeshEntry), 0},
    {6, true, sizeof(codec::VertexLuminanceRecord), 0},
    {7, true, sizeof(StreamingCell), sizeof(StreamingIndexHeader)},
    {257, false, 108, 0},
    {258, false, sizeof(codec::OcclusionFit), 0},
    {259, false, 8, 0},
    {260, false, 4, 0},
}};

bool finite3(const float v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

class Checker {
 public:
  Checker(const LightingPayloads& p, std::vector<Diagnostic>& out) : p_(p), out_(out) {}

  void run() {
    for (std::size_t slot = 0; slot < kSlotCount; ++slot) usable_[slot] = p_.info[slot] != nullptr && !p_.damaged[slot] && shape_ok(slot);
    presence();
    if (usable_[kSlotMetadata]) metadata();
    const bool layout_ok = usable_[kSlotProbeLayout] && layout();
    if (layout_ok) {
      const std::uint64_t probes = p_.info[kSlotProbeLayout]->record_count;
      for (std::size_t slot : {kSlotProbeSh, kSlotOcclusion, kSlotAuthoringSh, kSlotAuthoringOcclusion}) {
        if (usable_[slot] && p_.info[slot]->record_count != probes) {
          add(slot, 0, "holds " + std::to_string(p_.info[slot]->record_count) + " records but probe_layout has " +
                           std::to_string(probes) + " probes");
        }
      }
    }
    const bool meshes_ok = usable_[kSlotMeshTable] && meshes();
    if (usable_[kSlotStreaming] && (layout_ok || !p_.info[kSlotProbeLayout]) &&
        (meshes_ok || !p_.info[kSlotMeshTable])) {
      streaming();
    } else if (meshes_ok && !p_.info[kSlotStreaming]) {
      for (std::uint64_t i = 0; i < mesh_count_; ++i) {
        if (mesh(i).cell != 0) {
          add(kSlotMeshTable, i * sizeof(MeshEntry), "mesh " + std::to_string(i) + " names cell " +
                                                         std::to_string(mesh(i).cell) + " but there is no streaming_index");
          break;
        }
      }
    }
  }

 private:
  void add(std::size_t slot, std::uint64_t at, const std::string& msg) {
    const SectionInfo* s = p_.info[slot];
    const std::uint64_t offset = s->compression == Compression::kNone ? s->offset + at : s->offset;
    out_.push_back({ErrorCode::kBadSectionContent, offset, "section '" + section_type_name(s->type) + "': " + msg});
  }

  bool shape_ok(std::size_t slot) {
    const SectionInfo& s = *p_.info[slot];
    const SectionShape& shape = kShapes[slot];
    const bool vertex_stream = slot == kSlotVertex || slot == kSlotAuthoringVertex;
    const bool occlusion = slot == kSlotOcclusion || slot == kSlotAuthoringOcclusion;
    const bool known = s.record_version == 1 ||
                       (vertex_stream && s.record_version == codec::kVertexLuminanceRecordVersion) ||
                       (occlusion && s.record_version == codec::kOcclusionRecordVersionBox);
    if (!known) {
      add(slot, 0, "record_version " + std::to_string(s.record_version) + " is not known to this reader (knows " +
                       (vertex_stream || occlusion ? "1 and 2" : "1") + ")");
      return false;
    }
    // An authoring section's values mean what its shipping section's records mean.
    const std::size_t pair = slot == kSlotAuthoringVertex ? kSlotVertex : slot == kSlotAuthoringOcclusion ? kSlotOcclusion : slot;
    if (pair != slot && p_.info[pair] && p_.info[pair]->record_version != s.record_version) {
      add(slot, 0, "record_version " + std::to_string(s.record_version) + " differs from " +
                       section_type_name(p_.info[pair]->type) + "'s " + std::to_string(p_.info[pair]->record_version));
      return false;
    }
    if (s.record_size != shape.record_size) {
      add(slot, 0, "record_size " + std::to_string(s.record_size) + " should be " + std::to_string(shape.record_size));
      return false;
    }
    const std::uint64_t size = p_.payload[slot].size();
    const bool ok = shape.record_size == 0
                        ? s.record_count == 0
                        : size >= shape.header_bytes && (size - shape.header_bytes) % shape.record_size == 0 &&
                              (size - shape.header_bytes) / shape.record_size == s.record_count;
    if (!ok) {
      add(slot, 0, std::to_string(size) + " bytes do not hold a " + std::to_string(shape.header_bytes) +
                       "-byte header and record_count = " + std::to_string(s.record_count) + " records of " +
                       std::to_string(shape.record_size) + " bytes");
    }
    return ok;
  }

  void presence() {
    auto need = [&](std::size_t have, std::size_t needed) {
      if (p_.info[have] && !p_.info[needed]) {
        add(have, 0, "present without a '" + section_type_name(kShapes[needed].type) + "' section");
      }
    };
    for (std::size_t s : {kSlotProbeSh, kSlotOcclusion, kSlotAuthoringSh, kSlotAuthoringOcclusion}) need(s, kSlotProbeLayout);
    need(kSlotProbeLayout, kSlotProbeSh);
    need(kSlotMeshTable, kSlotVertex);
    need(kSlotVertex, kSlotMeshTable);
    need(kSlotAuthoringVertex, kSlotMeshTable);
    need(kSlotMeshLighting, kSlotMeshTable);
  }

  void metadata() {
    const auto bytes = p_.payload[kSlotMetadata];
    const char* b = reinterpret_cast<const char*>(bytes.data());
    // accept() parses without building a tree (and iteratively: nesting depth cannot overflow the stack).
    if (!nlohmann::json::accept(b, b + bytes.size())) {
      add(kSlotMetadata, 0, "not valid UTF-8 JSON");
      return;
    }
    const auto first = std::find_if(b, b + bytes.size(), [](char c) { return c != ' ' && c != '\t' && c != '\n' && c != '\r'; });
    if (first == b + bytes.size() || *first != '{') add(kSlotMetadata, 0, "JSON is not an object");
  }

  bool layout() {
    const auto bytes = p_.payload[kSlotProbeLayout];
    const auto h = load<ProbeLayoutHeader>(bytes, 0);
    const std::uint64_t count = p_.info[kSlotProbeLayout]->record_count;
    bool ok = true;
    auto bad = [&](std::uint64_t at, const std::string& msg) {
      add(kSlotProbeLayout, at, msg);
      ok = false;
    };
    if (h.probe_count != count) {
      bad(4, "probe_count " + std::to_string(h.probe_count) + " != record_count " + std::to_string(count));
    }
    if (h.kind == static_cast<std::uint32_t>(ProbeLayoutKind::kGrid)) {
      const std::uint64_t xy = std::uint64_t{h.dims[0]} * h.dims[1];
      const bool overflow = h.dims[2] != 0 && xy > UINT64_MAX / h.dims[2];
      if (overflow || xy * h.dims[2] != count) {
        bad(32, "grid dims " + std::to_string(h.dims[0]) + "x" + std::to_string(h.dims[1]) + "x" +
                    std::to_string(h.dims[2]) + " do not make " + std::to_string(count) + " probes");
      }
      if (!finite3(h.spacing) || !(h.spacing[0] > 0 && h.spacing[1] > 0 && h.spacing[2] > 0)) {
        bad(20, "grid spacing must be finite and > 0");
      }
      if (!finite3(h.origin)) bad(8, "grid origin is not finite");
    } else if (h.kind == static_cast<std::uint32_t>(ProbeLayoutKind::kExplicit)) {
      if (h.dims[0] != 0 || h.dims[1] != 0 || h.dims[2] != 0) bad(32, "explicit layout with non-zero grid dims");
    } else {
      bad(0, "unknown layout kind " + std::to_string(h.kind));
    }
    if (!std::isfinite(h.occlusion_max_distance) || h.occlusion_max_distance < 0) {
      bad(44, "occlusion_max_distance must be finite and >= 0");
    }
    for (std::uint64_t i = 0; p_.probe_positions && i < count; ++i) {
      const std::uint64_t at = sizeof(ProbeLayoutHeader) + i * sizeof(ProbePosition);
      if (!finite3(load<ProbePosition>(bytes, at).position)) {
        bad(at, "probe " + std::to_string(i) + " position is not finite");
        break;
      }
    }
    probe_count_ = count;
    return ok;
  }

  MeshEntry mesh(std::uint64_t i) const { return load<MeshEntry>(p_.payload[kSlotMeshTable], i * sizeof(MeshEntry)); }

  bool meshes() {
    mesh_count_ = p_.info[kSlotMeshTable]->record_count;
    std::uint64_t next = 0;
    for (std::uint64_t i = 0; i < mesh_count_; ++i) {
      const MeshEntry m = mesh(i);
      if (m.first_vertex != next) {
        add(kSlotMeshTable, i * sizeof(MeshEntry) + 16,
            "mesh " + std::to_string(i) + " starts at vertex " + std::to_string(m.first_vertex) + ", expected " +
                std::to_string(next) + " (streams must be contiguous, in mesh order)");
        return false;
      }
      next += m.vertex_count;  // <= 2^32 per mesh, < 2^64 / 2^32 meshes: no overflow
    }
    vertex_total_ = next;
    bool ok = true;
    if (usable_[kSlotMeshLighting]) {
      const std::uint64_t n = p_.info[kSlotMeshLighting]->record_count;
      if (n != mesh_count_) {
        add(kSlotMeshLighting, 0, "holds " + std::to_string(n) + " records but the mesh table has " +
                                      std::to_string(mesh_count_) + " meshes");
      } else {
        for (std::uint64_t i = 0; i < n; ++i) {
          const auto v = load<std::uint32_t>(p_.payload[kSlotMeshLighting], i * 4);
          if (v > static_cast<std::uint32_t>(MeshLighting::kProbes)) {
            add(kSlotMeshLighting, i * 4, "mesh " + std::to_string(i) + " has lighting " + std::to_string(v) +
                                              " (known: 0 vertex, 1 probes)");
            break;
          }
        }
      }
    }
    for (std::size_t slot : {kSlotVertex, kSlotAuthoringVertex}) {
      if (usable_[slot] && p_.info[slot]->record_count != next) {
        add(slot, 0, "holds " + std::to_string(p_.info[slot]->record_count) + " records but the mesh table has " +
                         std::to_string(next) + " vertices");
        ok = false;
      }
    }
    return ok;
  }

  void streaming() {
    const auto bytes = p_.payload[kSlotStreaming];
    const auto h = load<StreamingIndexHeader>(bytes, 0);
    const std::uint64_t cells = p_.info[kSlotStreaming]->record_count;
    if (!std::isfinite(h.cell_size) || !(h.cell_size > 0)) return add(kSlotStreaming, 0, "cell_size must be finite and > 0");
    if (!finite3(h.origin)) return add(kSlotStreaming, 4, "origin is not finite");
    if (h.cell_count != cells) {
      return add(kSlotStreaming, 16, "cell_count " + std::to_string(h.cell_count) + " != record_count " + std::to_string(cells));
    }
    std::uint64_t next_probe = 0, next_mesh = 0;
    std::vector<std::tuple<std::int32_t, std::int32_t, std::int32_t>> coords;
    coords.reserve(cells);  // bounded by the payload size already checked
    for (std::uint64_t c = 0; c < cells; ++c) {
      const std::uint64_t at = sizeof(StreamingIndexHeader) + c * sizeof(StreamingCell);
      const auto cell = load<StreamingCell>(bytes, at);
      const std::string name = "cell " + std::to_string(c);
      if (cell.first_probe != next_probe || cell.first_mesh != next_mesh) {
        return add(kSlotStreaming, at + 12, name + " does not start where the previous cell ends (probe " +
                                                std::to_string(next_probe) + ", mesh " + std::to_string(next_mesh) + ")");
      }
      next_probe += cell.probe_count;
      next_mesh += cell.mesh_count;
      if (next_probe > probe_count_ || next_mesh > mesh_count_) {
        return add(kSlotStreaming, at + 16, name + " runs past the probes or meshes of the file");
      }
      const std::uint64_t first_vertex = cell.mesh_count == 0 ? 0 : mesh(cell.first_mesh).first_vertex;
      std::uint64_t vertices = 0;
      for (std::uint64_t m = cell.first_mesh; m < next_mesh; ++m) {
        const MeshEntry e = mesh(m);
        if (e.cell != c) {
          return add(kSlotMeshTable, m * sizeof(MeshEntry) + 24,
                     "mesh " + std::to_string(m) + " names cell " + std::to_string(e.cell) + " but lies in " + name);
        }
        vertices += e.vertex_count;
      }
      if ((cell.mesh_count != 0 && cell.first_vertex != first_vertex) || cell.vertex_count != vertices) {
        return add(kSlotStreaming, at + 56, name + " vertex range does not match its meshes (first " +
                                                std::to_string(first_vertex) + ", count " + std::to_string(vertices) + ")");
      }
      if (cell.probe_count + cell.mesh_count > 0) {
        const bool ordered = finite3(cell.bounds_min) && finite3(cell.bounds_max) &&
                             cell.bounds_min[0] <= cell.bounds_max[0] && cell.bounds_min[1] <= cell.bounds_max[1] &&
                             cell.bounds_min[2] <= cell.bounds_max[2];
        if (!ordered) return add(kSlotStreaming, at + 32, name + " bounds are not finite with min <= max");
        double box_lo[3], box_hi[3];
        cell_box(h, cell, box_lo, box_hi);
        for (std::uint64_t i = cell.first_probe; p_.probe_positions && i < next_probe; ++i) {
          const auto pos = load<ProbePosition>(p_.payload[kSlotProbeLayout], sizeof(ProbeLayoutHeader) + i * sizeof(ProbePosition));
          for (int k = 0; k < 3; ++k) {
            if (!(pos.position[k] >= cell.bounds_min[k] && pos.position[k] <= cell.bounds_max[k])) {
              return add(kSlotStreaming, at + 32, "probe " + std::to_string(i) + " lies outside the bounds of " + name);
            }
            const auto v = static_cast<double>(pos.position[k]);
            if (!(v >= box_lo[k] && v <= box_hi[k])) {
              return add(kSlotStreaming, at, "probe " + std::to_string(i) + " lies outside the coordinate box of " + name +
                                                 " (its coordinates are not floor((p - origin) / cell_size))");
            }
          }
        }
      }
      coords.emplace_back(cell.coord[0], cell.coord[1], cell.coord[2]);
    }
    if (next_probe != probe_count_ || next_mesh != mesh_count_) {
      return add(kSlotStreaming, 0, "cells cover " + std::to_string(next_probe) + " probes and " +
                                        std::to_string(next_mesh) + " meshes of " + std::to_string(probe_count_) +
                                        " and " + std::to_string(mesh_count_));
    }
    std::sort(coords.begin(), coords.end());
    if (std::adjacent_find(coords.begin(), coords.end()) != coords.end()) {
      add(kSlotStreaming, 0, "two cells have the same coordinates");
    }
  }

  const LightingPayloads& p_;
  std::vector<Diagnostic>& out_;
  std::array<bool, kSlotCount> usable_{};
  std::uint64_t probe_count_ = 0;
  std::uint64_t mesh_count_ = 0;
  std::uint64_t vertex_total_ = 0;
};

}  // namespace

std::size_t lighting_slot(std::uint32_t type) {
  for (std::size_t i = 0; i < kSlotCount; ++i) {
    if (kShapes[i].type == type) return i;
  }
  return kSlotCount;
}

const SectionShape& section_shape(std::size_t slot) { return kShapes[slot]; }

void check_lighting(const LightingPayloads& p, std::vector<Diagnostic>& out) { Checker(p, out).run(); }

}  // namespace overcast::format::detail
