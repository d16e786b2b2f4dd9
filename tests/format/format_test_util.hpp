// Shared by the format tests and the golden-file generator: a small bake defined in closed form,
// and byte-level edits of container files that re-seal the checksums (so a test can reach the
// check it aims at instead of tripping the header checksum first).
#pragma once

#define XXH_INLINE_ALL
#include <xxhash.h>

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <overcast/format/lighting.hpp>

namespace overcast::format::testing {

using Bytes = std::vector<std::byte>;

/// A 4x3x2 probe grid in two streaming cells (z = 0 and z = 4), three meshes (5, 0 and 7
/// vertices). Every record is a closed-form function of its index. Its vertex records are
/// version 1 (what 1.0 and 1.1 hold).
inline BakeData sample_bake(bool authoring = true) {
  BakeData b;
  b.vertex_record_version = 1;
  b.metadata_json = R"({"tool_version":"0.1.0","source_scene_hash":"0123456789abcdef","settings":{"samples":64}})";
  b.layout.kind = static_cast<std::uint32_t>(ProbeLayoutKind::kGrid);
  b.layout.probe_count = 24;
  b.layout.spacing[2] = 4.0f;
  b.layout.dims[0] = 4;
  b.layout.dims[1] = 3;
  b.layout.dims[2] = 2;
  b.layout.occlusion_max_distance = 10.0f;
  for (std::uint32_t i = 0; i < 24; ++i) {
    ProbePosition p;
    p.position[0] = static_cast<float>(i % 4);
    p.position[1] = static_cast<float>((i / 4) % 3);
    p.position[2] = static_cast<float>((i / 12) * 4);
    p.flags = (i % 5 == 0) ? (kProbeValid | kProbeMoved) : kProbeValid;
    b.probes.push_back(p);
    codec::ProbeShRecord r;
    for (std::uint32_t j = 0; j < 24; ++j) r.bytes[j] = static_cast<std::uint8_t>((i * 31 + j * 7) & 0xFF);
    b.probe_sh.push_back(r);
    b.occlusion.push_back({std::uint64_t{i + 1} * 0x9E3779B97F4A7C15ull});
  }
  const std::uint32_t counts[3] = {5, 0, 7};
  std::uint64_t first = 0;
  for (std::uint32_t m = 0; m < 3; ++m) {
    MeshEntry e;
    e.gltf_node = m + 10;
    e.gltf_mesh = m;
    e.gltf_primitive = m % 2;
    e.vertex_count = counts[m];
    e.first_vertex = first;
    e.cell = m < 2 ? 0 : 1;
    first += counts[m];
    b.meshes.push_back(e);
  }
  for (std::uint32_t v = 0; v < 12; ++v) b.vertices.push_back({v * 2654435761u});
  b.streaming.cell_size = 4.0f;
  b.streaming.cell_count = 2;
  for (std::uint32_t c = 0; c < 2; ++c) {
    StreamingCell cell;
    cell.coord[2] = static_cast<std::int32_t>(c);
    cell.first_probe = 12 * c;
    cell.probe_count = 12;
    cell.first_mesh = c == 0 ? 0 : 2;
    cell.mesh_count = c == 0 ? 2 : 1;
    cell.bounds_min[2] = 4.0f * c;
    cell.bounds_max[0] = 3.0f;
    cell.bounds_max[1] = 2.0f;
    cell.bounds_max[2] = 4.0f * c;
    cell.first_vertex = c == 0 ? 0 : 5;
    cell.vertex_count = c == 0 ? 5 : 7;
    b.cells.push_back(cell);
  }
  if (authoring) {
    for (std::uint32_t i = 0; i < 24; ++i) {
      codec::Sh3Rgb sh;
      for (int k = 0; k < 9; ++k) sh.c[k] = {0.5f + i, 0.25f * k, -0.125f * (i + k)};
      b.authoring_sh.push_back(sh);
      codec::OcclusionFit fit;
      for (int k = 0; k < 6; ++k) fit.depth[k] = 0.5f * (k + 1) + i;
      b.authoring_occlusion.push_back(fit);
    }
    for (std::uint32_t v = 0; v < 12; ++v) {
      b.authoring_vertex.push_back(1.0f + v);
      b.authoring_vertex.push_back(-0.5f * v);
    }
  }
  return b;
}

/// The 1.1 sample: the sample bake with a mesh_lighting section (mesh 1 lit by probes).
inline BakeData sample_bake_11(bool authoring = true) {
  BakeData b = sample_bake(authoring);
  b.mesh_lighting = {MeshLighting::kVertex, MeshLighting::kProbes, MeshLighting::kVertex};
  return b;
}

/// The 1.2 sample: the 1.1 sample with version-2 vertex records (the same bits, the 1.2 meaning).
inline BakeData sample_bake_12(bool authoring = true) {
  BakeData b = sample_bake_11(authoring);
  b.vertex_record_version = 2;
  return b;
}

/// The 1.3 sample: the 1.2 sample with version-2 occlusion records (the same bits, read as boxes).
inline BakeData sample_bake_13(bool authoring = true) {
  BakeData b = sample_bake_12(authoring);
  b.occlusion_record_version = 2;
  return b;
}

template <class T>
bool same_records(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <class T>
bool same_pod(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// Field by field (records compared as bytes); layout.probe_count and streaming.cell_count of
/// `expected` are taken as the writer writes them (the vector sizes).
inline bool same_bake(const BakeData& expected, const BakeData& got) {
  ProbeLayoutHeader layout = expected.layout;
  layout.probe_count = static_cast<std::uint32_t>(expected.probes.size());
  StreamingIndexHeader streaming = expected.streaming;
  streaming.cell_count = static_cast<std::uint32_t>(expected.cells.size());
  if (expected.unknown_optional.size() != got.unknown_optional.size()) return false;
  for (std::size_t i = 0; i < got.unknown_optional.size(); ++i) {
    const auto& a = expected.unknown_optional[i];
    const auto& b = got.unknown_optional[i];
    if (a.type != b.type || a.flags != b.flags || a.compression != b.compression || a.data != b.data ||
        a.record_count != b.record_count || a.record_size != b.record_size || a.record_version != b.record_version)
      return false;
  }
  return expected.metadata_json == got.metadata_json && same_pod(layout, got.layout) &&
         same_records(expected.probes, got.probes) && same_records(expected.probe_sh, got.probe_sh) &&
         same_records(expected.occlusion, got.occlusion) && same_records(expected.meshes, got.meshes) &&
         same_records(expected.vertices, got.vertices) && same_pod(streaming, got.streaming) &&
         same_records(expected.cells, got.cells) && same_records(expected.authoring_sh, got.authoring_sh) &&
         same_records(expected.authoring_occlusion, got.authoring_occlusion) &&
         same_records(expected.authoring_vertex, got.authoring_vertex) &&
         same_records(expected.mesh_lighting, got.mesh_lighting) &&
         expected.vertex_record_version == got.vertex_record_version &&
         expected.occlusion_record_version == got.occlusion_record_version;
}

// --- Byte-level access, written from spec/container.md independently of format/src. ---

template <class T>
T get(const Bytes& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
void put(Bytes& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

inline std::uint32_t section_count(const Bytes& b) { return get<std::uint32_t>(b, 24); }
inline std::size_t entry_at(const Bytes& b, std::uint32_t i) {
  return get<std::uint32_t>(b, 12) + std::size_t{i} * get<std::uint32_t>(b, 28);
}
inline std::uint64_t table_end(const Bytes& b) { return entry_at(b, section_count(b)); }

/// XXH3-64 of [0, table end) with the checksum field as zero (spec section 2).
inline std::uint64_t spec_checksum(const Bytes& b) {
  const std::uint64_t end = std::min<std::uint64_t>(table_end(b), b.size());  // tests write absurd counts
  Bytes copy(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(end));
  put<std::uint64_t>(copy, 32, 0);
  return XXH3_64bits(copy.data(), copy.size());
}
inline void reseal_header(Bytes& b) { put<std::uint64_t>(b, 32, spec_checksum(b)); }
/// Recomputes section i's hash from its stored bytes, then the header checksum.
inline void reseal_section(Bytes& b, std::uint32_t i) {
  const std::size_t e = entry_at(b, i);
  const auto off = get<std::uint64_t>(b, e + 32);
  const auto size = get<std::uint64_t>(b, e + 40);
  put<std::uint64_t>(b, e + 56, XXH3_64bits(b.data() + off, size));
  reseal_header(b);
}
/// Index of the first entry of the given type, or section_count().
inline std::uint32_t entry_of_type(const Bytes& b, std::uint32_t type) {
  std::uint32_t i = 0;
  while (i < section_count(b) && get<std::uint32_t>(b, entry_at(b, i)) != type) ++i;
  return i;
}

inline Bytes read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  Bytes out(c.size());
  if (!c.empty()) std::memcpy(out.data(), c.data(), c.size());
  return out;
}

inline Bytes must(Result<std::vector<std::byte>> r) { return r ? std::move(r).value() : Bytes{}; }

}  // namespace overcast::format::testing
