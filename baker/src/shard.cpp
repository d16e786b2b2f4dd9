// Shard files (spec/shard.md 3) and the checks of a set of shards (spec/shard.md 4).
#include <overcast/baker/shard.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <type_traits>

#include <nlohmann/json.hpp>

#include <overcast/format/container.hpp>
#include <overcast/format/json_depth.hpp>

#include "format_error.hpp"
#include "bake_plan.hpp"

namespace overcast::baker {


namespace {

static_assert(std::endian::native == std::endian::little, "shard records are memcpy'd: little-endian host");

enum ShardSection : std::uint32_t {
  kShardHeader = 512,
  kShardProbes = 513,
  kShardMeshes = 514,
  kShardVertices = 515,
  kShardTests = 516,
};

struct HeaderRec {
  std::uint32_t version, shard_index, shard_count, plan_cells, first_cell, end_cell, probe_count, mesh_count;
  std::uint64_t vertex_count;
  std::uint32_t test_count, layout_kind;
  float grid_origin[3];
  std::uint32_t dims[3];
  float spacing, occlusion_max_distance, cell_size;
  std::uint32_t options, mesh_lighting, reserved;
  std::uint64_t rays_traced, plan_hash;
};
static_assert(sizeof(HeaderRec) == 112 && std::is_trivially_copyable_v<HeaderRec>);

struct ProbeRec {
  std::uint32_t index;
  float position[3];
  std::uint32_t flags, refined;
  float sh[27];
  float occlusion[12];
};
static_assert(sizeof(ProbeRec) == 180);

struct MeshRec {
  std::uint32_t index, gltf_node, gltf_mesh, gltf_primitive, vertex_count, test_count;
  float bounds_min[3], bounds_max[3];
  float brightest;
  std::uint32_t gltf_instance;
};
static_assert(sizeof(MeshRec) == 56);

struct VertexRec {
  float base, directional;
  std::uint32_t refined;
};
static_assert(sizeof(VertexRec) == 12);

struct TestRec {
  float area, interpolated, traced;
  std::uint32_t buried;
};
static_assert(sizeof(TestRec) == 16);

constexpr std::uint32_t kOptionKeepAuthoring = 1u << 0;
constexpr std::uint32_t kOptionTestMeshes = 1u << 1;
constexpr std::uint32_t kOptionBoxOcclusion = 1u << 2;

template <class T>
format::SectionInput records_section(std::uint32_t type, const std::vector<T>& records, format::Compression compression) {
  format::SectionInput in;
  in.type = type;
  in.flags = 0;  // spec/shard.md 3: not required, so the generic reader checks the file
  in.compression = compression;
  in.record_version = kShardFormatVersion;
  in.record_size = sizeof(T);
  in.record_count = records.size();
  in.data.resize(records.size() * sizeof(T));
  if (!records.empty()) std::memcpy(in.data.data(), records.data(), in.data.size());
  return in;
}

Error bad(const std::string& what) { return Error{ErrorCode::kBadInput, "not a valid shard file: " + what}; }

bool finite_all(const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

Result<std::vector<std::byte>> shard_file_bytes(const ShardData& sd) {
  HeaderRec h{};
  h.version = kShardFormatVersion;
  h.shard_index = sd.shard_index;
  h.shard_count = sd.shard_count;
  h.plan_cells = sd.plan_cells;
  h.first_cell = sd.first_cell;
  h.end_cell = sd.end_cell;
  h.probe_count = sd.probe_count;
  h.mesh_count = sd.mesh_count;
  h.vertex_count = sd.vertex_count;
  h.test_count = sd.test_count;
  h.layout_kind = sd.grid ? 0u : 1u;
  for (int a = 0; a < 3; ++a) {
    h.grid_origin[a] = sd.grid_origin[a];
    h.dims[a] = sd.dims[a];
  }
  h.spacing = sd.spacing;
  h.occlusion_max_distance = sd.occlusion_max_distance;
  h.cell_size = sd.cell_size;
  h.options = (sd.keep_authoring ? kOptionKeepAuthoring : 0u) | (sd.test_meshes ? kOptionTestMeshes : 0u) |
              (sd.occlusion_model == codec::OcclusionModel::kBox ? kOptionBoxOcclusion : 0u);
  h.mesh_lighting = static_cast<std::uint32_t>(sd.mesh_lighting);
  h.rays_traced = sd.rays_traced;
  h.plan_hash = sd.plan_hash;

  std::vector<ProbeRec> probes(sd.probes.size());
  for (std::size_t i = 0; i < probes.size(); ++i) {
    const ShardProbe& p = sd.probes[i];
    ProbeRec& r = probes[i];
    r = ProbeRec{};
    r.index = p.index;
    for (int a = 0; a < 3; ++a) r.position[a] = p.position[a];
    r.flags = p.flags;
    r.refined = p.refined ? 1u : 0u;
    for (int c = 0; c < codec::kSh3Count; ++c)
      for (int ch = 0; ch < 3; ++ch) r.sh[3 * c + ch] = p.sh.c[static_cast<std::size_t>(c)][ch];
    if (sd.occlusion_max_distance > 0.0f) {
      for (int a = 0; a < 3; ++a) {
        r.occlusion[a] = p.fit.primary[static_cast<std::size_t>(a)];
        r.occlusion[3 + a] = p.fit.secondary[static_cast<std::size_t>(a)];
      }
      for (int d = 0; d < 6; ++d) r.occlusion[6 + d] = p.fit.depth[static_cast<std::size_t>(d)];
    }
  }
  std::vector<MeshRec> meshes(sd.meshes.size());
  std::vector<VertexRec> vertices;
  std::vector<TestRec> tests;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    const ShardMesh& m = sd.meshes[k];
    MeshRec& r = meshes[k];
    r = MeshRec{};
    r.index = m.index;
    r.gltf_node = m.gltf_node;
    r.gltf_mesh = m.gltf_mesh;
    r.gltf_primitive = m.gltf_primitive;
    r.gltf_instance = m.gltf_instance;
    r.vertex_count = static_cast<std::uint32_t>(m.vertices.size());
    r.test_count = static_cast<std::uint32_t>(m.tests.size());
    for (int a = 0; a < 3; ++a) {
      r.bounds_min[a] = m.bounds_min[a];
      r.bounds_max[a] = m.bounds_max[a];
    }
    r.brightest = m.brightest;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      vertices.push_back(VertexRec{m.vertices[v].base, m.vertices[v].directional, v < m.refined.size() ? m.refined[v] : 0u});
    }
    for (const ShardTest& t : m.tests) tests.push_back(TestRec{t.area, t.interpolated, t.traced, t.buried ? 1u : 0u});
  }

  std::vector<format::SectionInput> sections;
  format::SectionInput meta;
  meta.type = static_cast<std::uint32_t>(format::SectionType::kMetadata);
  meta.data.resize(sd.metadata_json.size());
  std::memcpy(meta.data.data(), sd.metadata_json.data(), sd.metadata_json.size());
  sections.push_back(std::move(meta));
  sections.push_back(records_section(kShardHeader, std::vector<HeaderRec>{h}, format::Compression::kNone));
  sections.push_back(records_section(kShardProbes, probes, format::Compression::kZstd));
  sections.push_back(records_section(kShardMeshes, meshes, format::Compression::kZstd));
  sections.push_back(records_section(kShardVertices, vertices, format::Compression::kZstd));
  sections.push_back(records_section(kShardTests, tests, format::Compression::kZstd));
  format::WriteOptions options;
  options.zstd_level = 3;
  auto bytes = format::write_container(sections, options);
  if (!bytes) return detail::from_format(bytes.error());
  return std::move(*bytes);
}

Result<void> write_shard_file(const std::string& path, const ShardData& shard) {
  auto bytes = shard_file_bytes(shard);
  if (!bytes) return bytes.error();
  if (auto w = format::write_file_atomic(path, *bytes); !w) return detail::from_format(w.error());
  return {};
}

namespace {

template <class T>
Result<std::vector<T>> read_records(const format::Container& c, std::uint32_t type, const char* name) {
  const format::SectionInfo* s = c.find(static_cast<format::SectionType>(type));
  if (!s) return bad(std::string("no ") + name + " section");
  if (s->record_version != kShardFormatVersion) {
    return bad(std::string(name) + " record version " + std::to_string(s->record_version) + " (this build reads " +
               std::to_string(kShardFormatVersion) + ")");
  }
  if (s->record_size != sizeof(T) || s->decoded_size / sizeof(T) != s->record_count || s->decoded_size % sizeof(T) != 0) {
    return bad(std::string(name) + " holds " + std::to_string(s->record_count) + " records of " + std::to_string(s->record_size) +
               " bytes in " + std::to_string(s->decoded_size) + " bytes (expected records of " + std::to_string(sizeof(T)) +
               " bytes)");
  }
  auto bytes = c.decode(*s);
  if (!bytes) return bad(std::string(name) + ": " + bytes.error().message);
  if (bytes->size() != s->record_count * sizeof(T)) return bad(std::string(name) + " decodes to the wrong size");
  std::vector<T> out(s->record_count);
  if (!out.empty()) std::memcpy(out.data(), bytes->data(), bytes->size());
  return out;
}

// Record i of a table sorted by a unique index below `count`: what is wrong with its index
// ("probe index 7 out of range", "probe indices not increasing"), empty when nothing is.
template <class T>
std::string index_problem(const std::vector<T>& records, std::size_t i, std::uint64_t count, const std::string& noun) {
  if (records[i].index >= count) return noun + " index " + std::to_string(records[i].index) + " out of range";
  if (i > 0 && records[i].index <= records[i - 1].index) return noun + " indices not increasing";
  return {};
}

}  // namespace

Result<ShardData> read_shard_memory(std::span<const std::byte> bytes) {
  auto c = format::Container::from_memory(bytes);
  if (!c) return Error{ErrorCode::kBadInput, "not a valid shard file: " + format::to_string(c.error())};
  for (const format::SectionInfo& s : c->sections()) {
    if (auto ok = c->verify_section(s); !ok) {
      return Error{ErrorCode::kBadInput, "not a valid shard file: " + format::to_string(ok.error())};
    }
  }
  ShardData sd;
  // Metadata: the bake's JSON, kept as its bytes (the merged file holds exactly them).
  const format::SectionInfo* meta = c->find(format::SectionType::kMetadata);
  if (!meta) return bad("no metadata section");
  auto meta_bytes = c->decode(*meta);
  if (!meta_bytes) return bad("metadata: " + meta_bytes.error().message);
  sd.metadata_json.assign(reinterpret_cast<const char*>(meta_bytes->data()), meta_bytes->size());
  if (const std::string deep = format::json_nesting_problem(sd.metadata_json); !deep.empty()) return bad("metadata: " + deep);
  const nlohmann::json mj = nlohmann::json::parse(sd.metadata_json, nullptr, false);
  if (mj.is_discarded() || !mj.is_object()) return bad("metadata is not a JSON object");

  auto header = read_records<HeaderRec>(*c, kShardHeader, "shard_header");
  if (!header) return header.error();
  if (header->size() != 1) return bad("shard_header holds " + std::to_string(header->size()) + " records (expected 1)");
  const HeaderRec& h = header->front();
  if (h.version != kShardFormatVersion) return bad("shard format version " + std::to_string(h.version) + " (this build reads 1)");
  if (h.shard_count == 0 || h.shard_index >= h.shard_count || h.shard_count > kMaxShards) {
    return bad("shard " + std::to_string(h.shard_index) + "/" + std::to_string(h.shard_count) + " (expected K/N with K < N <= " +
               std::to_string(kMaxShards) + ")");
  }
  if (!(h.first_cell <= h.end_cell && h.end_cell <= h.plan_cells)) {
    return bad("cells [" + std::to_string(h.first_cell) + ", " + std::to_string(h.end_cell) + ") outside the plan's " +
               std::to_string(h.plan_cells));
  }
  if (h.layout_kind > 1 || (h.options & ~(kOptionKeepAuthoring | kOptionTestMeshes | kOptionBoxOcclusion)) != 0 || h.mesh_lighting > 1 || h.reserved != 0) {
    return bad("shard_header: layout kind, options, mesh lighting or reserved field out of range");
  }
  if (!finite_all(h.grid_origin, 3) || !(h.spacing > 0.0f) || !std::isfinite(h.spacing) || !(h.cell_size > 0.0f) ||
      !std::isfinite(h.cell_size) || !(h.occlusion_max_distance >= 0.0f) || !std::isfinite(h.occlusion_max_distance)) {
    return bad("shard_header: non-finite or non-positive spacing, cell size, origin or occlusion distance");
  }
  sd.shard_index = h.shard_index;
  sd.shard_count = h.shard_count;
  sd.plan_cells = h.plan_cells;
  sd.first_cell = h.first_cell;
  sd.end_cell = h.end_cell;
  sd.plan_hash = h.plan_hash;
  sd.probe_count = h.probe_count;
  sd.mesh_count = h.mesh_count;
  sd.vertex_count = h.vertex_count;
  sd.test_count = h.test_count;
  sd.grid = h.layout_kind == 0;
  sd.grid_origin = glm::vec3(h.grid_origin[0], h.grid_origin[1], h.grid_origin[2]);
  sd.dims = glm::uvec3(h.dims[0], h.dims[1], h.dims[2]);
  sd.spacing = h.spacing;
  sd.occlusion_max_distance = h.occlusion_max_distance;
  sd.cell_size = h.cell_size;
  sd.keep_authoring = (h.options & kOptionKeepAuthoring) != 0;
  sd.test_meshes = (h.options & kOptionTestMeshes) != 0;
  sd.occlusion_model = (h.options & kOptionBoxOcclusion) != 0 ? codec::OcclusionModel::kBox : codec::OcclusionModel::kBlend;
  sd.mesh_lighting = static_cast<format::MeshLighting>(h.mesh_lighting);
  sd.rays_traced = h.rays_traced;

  auto probes = read_records<ProbeRec>(*c, kShardProbes, "shard_probes");
  if (!probes) return probes.error();
  if (probes->size() > h.probe_count) return bad("more probes than the bake has");
  sd.probes.resize(probes->size());
  for (std::size_t i = 0; i < probes->size(); ++i) {
    const ProbeRec& r = (*probes)[i];
    const std::string at = "shard_probes record " + std::to_string(i) + ": ";
    if (const std::string problem = index_problem(*probes, i, h.probe_count, "probe"); !problem.empty()) return bad(at + problem);
    if ((r.flags & ~(format::kProbeValid | format::kProbeMoved)) != 0 || r.refined > 1) return bad(at + "flags out of range");
    if (!finite_all(r.position, 3) || !finite_all(r.sh, 27) || !finite_all(r.occlusion, 12)) return bad(at + "non-finite value");
    ShardProbe& p = sd.probes[i];
    p.index = r.index;
    p.position = glm::vec3(r.position[0], r.position[1], r.position[2]);
    p.flags = r.flags;
    p.refined = r.refined != 0;
    for (int k = 0; k < codec::kSh3Count; ++k)
      for (int ch = 0; ch < 3; ++ch) p.sh.c[static_cast<std::size_t>(k)][ch] = r.sh[3 * k + ch];
    if (h.occlusion_max_distance > 0.0f) {
      for (std::size_t a = 0; a < 3; ++a) {
        p.fit.primary[a] = r.occlusion[a];
        p.fit.secondary[a] = r.occlusion[3 + a];
      }
      for (std::size_t d = 0; d < 6; ++d) p.fit.depth[d] = r.occlusion[6 + d];
    }
  }

  auto meshes = read_records<MeshRec>(*c, kShardMeshes, "shard_meshes");
  if (!meshes) return meshes.error();
  auto vertices = read_records<VertexRec>(*c, kShardVertices, "shard_vertices");
  if (!vertices) return vertices.error();
  auto tests = read_records<TestRec>(*c, kShardTests, "shard_tests");
  if (!tests) return tests.error();
  if (meshes->size() > h.mesh_count) return bad("more meshes than the bake has");
  std::uint64_t v_at = 0, t_at = 0;
  sd.meshes.resize(meshes->size());
  for (std::size_t k = 0; k < meshes->size(); ++k) {
    const MeshRec& r = (*meshes)[k];
    const std::string at = "shard_meshes record " + std::to_string(k) + ": ";
    if (const std::string problem = index_problem(*meshes, k, h.mesh_count, "mesh"); !problem.empty()) return bad(at + problem);
    if (!finite_all(r.bounds_min, 3) || !finite_all(r.bounds_max, 3) || !std::isfinite(r.brightest) || r.brightest < 0.0f) {
      return bad(at + "non-finite bounds or brightness");
    }
    if (r.vertex_count > vertices->size() - v_at || r.test_count > tests->size() - t_at) {
      return bad(at + "its vertices or test points run past shard_vertices / shard_tests");
    }
    ShardMesh& m = sd.meshes[k];
    m.index = r.index;
    m.gltf_node = r.gltf_node;
    m.gltf_mesh = r.gltf_mesh;
    m.gltf_primitive = r.gltf_primitive;
    m.gltf_instance = r.gltf_instance;
    m.bounds_min = glm::vec3(r.bounds_min[0], r.bounds_min[1], r.bounds_min[2]);
    m.bounds_max = glm::vec3(r.bounds_max[0], r.bounds_max[1], r.bounds_max[2]);
    m.brightest = r.brightest;
    m.vertices.resize(r.vertex_count);
    m.refined.resize(r.vertex_count);
    for (std::uint32_t v = 0; v < r.vertex_count; ++v) {
      const VertexRec& vr = (*vertices)[v_at + v];
      if (!std::isfinite(vr.base) || !std::isfinite(vr.directional) || vr.refined > 1) {
        return bad("shard_vertices record " + std::to_string(v_at + v) + ": non-finite value or flag out of range");
      }
      m.vertices[v] = codec::VertexLuminance{vr.base, vr.directional};
      m.refined[v] = static_cast<std::uint8_t>(vr.refined);
    }
    for (std::uint32_t t = 0; t < r.test_count; ++t) {
      const TestRec& tr = (*tests)[t_at + t];
      if (!std::isfinite(tr.area) || !std::isfinite(tr.interpolated) || !std::isfinite(tr.traced) || tr.buried > 1) {
        return bad("shard_tests record " + std::to_string(t_at + t) + ": non-finite value or flag out of range");
      }
      m.tests.push_back(ShardTest{tr.area, tr.interpolated, tr.traced, tr.buried != 0});
    }
    v_at += r.vertex_count;
    t_at += r.test_count;
  }
  if (v_at != vertices->size() || t_at != tests->size()) {
    return bad("shard_vertices / shard_tests hold records no mesh of shard_meshes owns");
  }
  if (v_at > h.vertex_count || t_at > h.test_count) return bad("more vertices or test points than the bake has");
  return sd;
}

Result<ShardData> read_shard_file(const std::string& path) {
  auto c = format::Container::open(path);
  if (!c) {
    if (c.error().code == format::ErrorCode::kIo) return detail::from_format(c.error());
    return Error{ErrorCode::kBadInput, "not a valid shard file: " + format::to_string(c.error())};
  }
  return read_shard_memory(c->bytes());
}

namespace {

/// What differs between two metadata JSON texts, in words ("scene hash ...", "setting 'seed' ...").
std::string metadata_difference(const std::string& a, const std::string& b) {
  // In the file's order, so the first setting that differs is named (rays before probe_rays_max).
  const nlohmann::ordered_json ja = nlohmann::ordered_json::parse(a, nullptr, false),
                               jb = nlohmann::ordered_json::parse(b, nullptr, false);
  auto at = [](const nlohmann::ordered_json& j, const char* x, const char* y) -> std::string {
    if (!j.is_object() || !j.contains(x) || !j[x].is_object() || !j[x].contains(y)) return "(none)";
    return j[x][y].dump();
  };
  if (at(ja, "source", "xxh3") != at(jb, "source", "xxh3")) {
    return "the scene differs (scene hash " + at(ja, "source", "xxh3") + " vs " + at(jb, "source", "xxh3") + ")";
  }
  if (ja.is_object() && jb.is_object() && ja.contains("settings") && jb.contains("settings") && ja["settings"].is_object() &&
      jb["settings"].is_object()) {
    for (const auto& [key, value] : ja["settings"].items()) {
      const std::string other = jb["settings"].contains(key) ? jb["settings"][key].dump() : "(none)";
      if (value.dump() != other) {
        return std::string(key == "seed" ? "the seed differs" : "the settings differ") + " (" + key + " " + value.dump() +
               " vs " + other + ")";
      }
    }
    for (const auto& [key, value] : jb["settings"].items()) {
      if (!ja["settings"].contains(key)) return "the settings differ (" + key + " (none) vs " + value.dump() + ")";
    }
  }
  if (at(ja, "source", "file") != at(jb, "source", "file")) {
    return "the scene file name differs (" + at(ja, "source", "file") + " vs " + at(jb, "source", "file") + ")";
  }
  if ((ja.is_object() && ja.contains("tool_version") ? ja["tool_version"].dump() : "") !=
      (jb.is_object() && jb.contains("tool_version") ? jb["tool_version"].dump() : "")) {
    return "they were baked by different overcast versions";
  }
  return "their metadata differs";
}

Error mismatch(const std::string& what) {
  return Error{ErrorCode::kShardMismatch, "shards do not make one bake: " + what};
}

std::string shard_name(std::uint32_t k, std::uint32_t n) { return std::to_string(k) + "/" + std::to_string(n); }

}  // namespace

Result<void> check_shards(std::span<const ShardData> shards, std::span<const std::string> names) {
  if (shards.empty()) return mismatch("no shard files");
  const ShardData& a = shards.front();
  for (std::size_t i = 1; i < shards.size(); ++i) {
    const ShardData& b = shards[i];
    const std::string pair = names[0] + " and " + names[i] + ": ";
    if (a.metadata_json != b.metadata_json) return mismatch(pair + metadata_difference(a.metadata_json, b.metadata_json));
    if (a.shard_count != b.shard_count) {
      return mismatch(pair + "the shard count differs (" + names[0] + " is shard " + shard_name(a.shard_index, a.shard_count) +
                      ", " + names[i] + " is shard " + shard_name(b.shard_index, b.shard_count) + ")");
    }
    if (a.plan_hash != b.plan_hash || a.plan_cells != b.plan_cells || a.probe_count != b.probe_count ||
        a.mesh_count != b.mesh_count || a.vertex_count != b.vertex_count || a.test_count != b.test_count || a.grid != b.grid ||
        a.grid_origin != b.grid_origin || a.dims != b.dims || a.spacing != b.spacing ||
        a.occlusion_max_distance != b.occlusion_max_distance || a.cell_size != b.cell_size ||
        a.keep_authoring != b.keep_authoring || a.test_meshes != b.test_meshes || a.mesh_lighting != b.mesh_lighting ||
        a.occlusion_model != b.occlusion_model) {
      return mismatch(pair + "their work plans differ (same metadata, different grid, counts or plan)");
    }
  }
  const std::uint32_t n = a.shard_count;
  // Each K once (overlap), every K present (gap): sorted (K, file), never an array of N entries.
  std::vector<std::pair<std::uint32_t, std::size_t>> by_k;
  for (std::size_t i = 0; i < shards.size(); ++i) by_k.emplace_back(shards[i].shard_index, i);
  std::sort(by_k.begin(), by_k.end());
  for (std::size_t j = 1; j < by_k.size(); ++j) {
    if (by_k[j].first == by_k[j - 1].first) {
      return mismatch("overlap: " + names[by_k[j - 1].second] + " and " + names[by_k[j].second] + " are both shard " +
                      shard_name(by_k[j].first, n));
    }
  }
  std::string missing;
  std::uint64_t missing_count = 0;
  std::uint64_t next = 0;  // the first K not yet seen
  auto note_missing = [&](std::uint64_t from, std::uint64_t to) {  // [from, to) missing
    for (std::uint64_t k = from; k < to && k < from + 8; ++k) {
      if (missing_count + (k - from) < 8) missing += (missing.empty() ? "" : ", ") + shard_name(static_cast<std::uint32_t>(k), n);
    }
    missing_count += to - from;
  };
  for (const auto& [k, i] : by_k) {
    note_missing(next, k);
    next = std::uint64_t{k} + 1;
  }
  note_missing(next, n);
  if (missing_count > 0) {
    return mismatch("gap: " + std::to_string(missing_count) + " of " + std::to_string(n) + " shards missing (" + missing +
                    (missing_count > 8 ? ", ..." : "") + ")");
  }
  // The cell ranges tile the plan.
  std::uint32_t expected = 0;
  for (std::uint32_t k = 0; k < n; ++k) {
    const ShardData& sd = shards[by_k[k].second];
    if (sd.first_cell != expected) {
      return mismatch(std::string(sd.first_cell > expected ? "gap" : "overlap") + ": " + names[by_k[k].second] + " (shard " +
                      shard_name(k, n) + ") starts at plan cell " + std::to_string(sd.first_cell) + ", expected " +
                      std::to_string(expected));
    }
    expected = sd.end_cell;
  }
  if (expected != a.plan_cells) {
    return mismatch("gap: the shards end at plan cell " + std::to_string(expected) + " of " + std::to_string(a.plan_cells));
  }
  // Every probe and mesh in exactly one file. Sorted (index, file) lists, not arrays of the
  // header's counts: the memory is what the files hold, whatever a header claims.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> probe_files, mesh_files;
  std::uint64_t vertices = 0, tests = 0;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    for (const ShardProbe& p : shards[i].probes) probe_files.emplace_back(p.index, static_cast<std::uint32_t>(i));
    for (const ShardMesh& m : shards[i].meshes) {
      mesh_files.emplace_back(m.index, static_cast<std::uint32_t>(i));
      vertices += m.vertices.size();
      tests += m.tests.size();
    }
  }
  auto covers = [&](std::vector<std::pair<std::uint32_t, std::uint32_t>>& items, std::uint64_t count,
                    const char* what) -> Result<void> {
    std::sort(items.begin(), items.end());
    for (std::size_t j = 0; j < items.size(); ++j) {
      if (j > 0 && items[j].first == items[j - 1].first) {
        return mismatch("overlap: " + std::string(what) + " " + std::to_string(items[j].first) + " is in " +
                        names[items[j - 1].second] + " and " + names[items[j].second]);
      }
      if (items[j].first != j) return mismatch("gap: " + std::string(what) + " " + std::to_string(j) + " is in no shard file");
    }
    if (items.size() != count) {
      return mismatch("gap: " + std::string(what) + " " + std::to_string(items.size()) + " is in no shard file (the bake has " +
                      std::to_string(count) + ")");
    }
    return {};
  };
  if (auto ok = covers(probe_files, a.probe_count, "probe"); !ok) return ok;
  if (auto ok = covers(mesh_files, a.mesh_count, "mesh"); !ok) return ok;
  if (vertices != a.vertex_count || tests != a.test_count) {
    return mismatch("the shards hold " + std::to_string(vertices) + " vertices and " + std::to_string(tests) +
                    " test points, the bake has " + std::to_string(a.vertex_count) + " and " + std::to_string(a.test_count));
  }
  // merge_shards() puts every probe and mesh centre in a streaming cell: they must fit.
  std::vector<glm::vec3> positions, centres;
  for (const ShardData& sd : shards) {
    for (const ShardProbe& p : sd.probes) positions.push_back(p.position);
    for (const ShardMesh& m : sd.meshes) centres.push_back((m.bounds_min + m.bounds_max) * 0.5f);
  }
  if (auto origin = detail::streaming_origin(positions, centres, a.cell_size); !origin) return origin.error();
  return {};
}

}  // namespace overcast::baker
