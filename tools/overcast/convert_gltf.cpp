#include "convert_gltf.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

#include <glm/common.hpp>

#include <overcast/baker/gltf_accessor.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/runtime/world.hpp>
#include "cli_common.hpp"

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;

Error bad(const std::string& m) { return Error{ErrorCode::kInvalidArgument, 0, m}; }

// Reads accessor `index` as RGB floats (VEC3/VEC4; float, or normalized u8/u16) through the
// baker's accessor reader (strides, sparse accessors and bounds as the scene loader reads them);
// `what` names the attribute for the reader, `where` is the file and `what` for this function's errors.
format::Result<std::vector<glm::vec3>> read_rgb(baker::gltf::AccessorReader& reader, int index, const std::string& what,
                                                  const std::string& where) {
  auto acc = reader.view(index, what, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
  if (!acc) return bad(acc.error().message + " (a lighting attribute must be a VEC3 or VEC4 accessor)");
  const bool normalized_unsigned = acc->normalized && (acc->ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                       acc->ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  if (acc->ctype != TINYGLTF_COMPONENT_TYPE_FLOAT && !normalized_unsigned) {
    return bad(where + ": lighting attribute must be float or normalized unsigned byte/short");
  }
  std::vector<glm::vec3> out(acc->count);
  for (std::size_t i = 0; i < acc->count; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double v = acc->component(i, k);
      if (!std::isfinite(v) || v < 0.0) return bad(where + ": vertex " + std::to_string(i) + " lighting is negative or not finite");
      out[i][k] = static_cast<float>(v);
    }
  }
  return out;
}

// What a primitive's extras.overcast says (written by `overcast export`; spec/interchange.md):
// how to read its COLOR_0, how the mesh is lit and which record version _OVERCAST_LUMINANCE has.
struct Mark {
  bool tonemapped = false;  // COLOR_0 holds x / (1 + x) of E / pi
  bool by_probes = false;   // "lighting": "probes"
  std::uint32_t record_version = 0;  // 0: not said
};

// extras.overcast.`key`: "" when absent, else a string that must be `a` or `b`.
format::Result<std::string> read_choice(const tinygltf::Value& o, const char* key, const char* a, const char* b,
                                        const std::string& where) {
  if (!o.Has(key)) return std::string();
  const tinygltf::Value& v = o.Get(key);
  if (!v.IsString() || (v.Get<std::string>() != a && v.Get<std::string>() != b)) {
    return bad(where + ": extras.overcast." + key + " must be \"" + a + "\" or \"" + b + "\"");
  }
  return v.Get<std::string>();
}

format::Result<Mark> read_mark(const tinygltf::Primitive& prim, const std::string& where) {
  Mark m;
  if (!prim.extras.IsObject() || !prim.extras.Has("overcast")) return m;
  const tinygltf::Value& o = prim.extras.Get("overcast");
  if (!o.IsObject()) return bad(where + ": extras.overcast must be an object");
  auto colour = read_choice(o, "COLOR_0", "tonemapped", "linear", where);
  if (!colour) return colour.error();
  m.tonemapped = *colour == "tonemapped";
  auto lighting = read_choice(o, "lighting", "vertex", "probes", where);
  if (!lighting) return lighting.error();
  m.by_probes = *lighting == "probes";
  if (o.Has("vertex_record_version")) {
    const tinygltf::Value& v = o.Get("vertex_record_version");
    if (!v.IsInt() || (v.Get<int>() != 1 && v.Get<int>() != 2)) {
      return bad(where + ": extras.overcast.vertex_record_version must be 1 or 2");
    }
    m.record_version = static_cast<std::uint32_t>(v.Get<int>());
  }
  return m;
}

// The file's per-vertex values of a primitive loaded flat, one per mesh vertex (through
// source_vertices, each < values.size(): checked by the caller).
template <class T>
std::vector<T> per_mesh_vertex(const std::vector<T>& values, const std::vector<std::uint32_t>& source_vertices) {
  std::vector<T> out;
  out.reserve(source_vertices.size());
  for (std::uint32_t v : source_vertices) out.push_back(values[v]);
  return out;
}

// _OVERCAST_LUMINANCE: VEC2 float (base, directional), finite and >= 0.
format::Result<std::vector<codec::VertexLuminance>> read_luminance(baker::gltf::AccessorReader& reader, int index,
                                                                   const std::string& what, const std::string& where) {
  auto acc = reader.view(index, what, {TINYGLTF_TYPE_VEC2});
  if (!acc) return bad(acc.error().message + " (_OVERCAST_LUMINANCE must be a VEC2 float accessor)");
  if (acc->ctype != TINYGLTF_COMPONENT_TYPE_FLOAT) return bad(where + ": _OVERCAST_LUMINANCE must be float");
  std::vector<codec::VertexLuminance> out(acc->count);
  for (std::size_t i = 0; i < acc->count; ++i) {
    const double b = acc->component(i, 0), d = acc->component(i, 1);
    if (!(std::isfinite(b) && std::isfinite(d) && b >= 0.0 && d >= 0.0)) {
      return bad(where + ": vertex " + std::to_string(i) + " luminance is negative or not finite");
    }
    out[i] = {static_cast<float>(b), static_cast<float>(d)};
  }
  return out;
}

}  // namespace

format::Result<format::BakeData> bake_from_gltf_lighting(const std::string& gltf_path, const std::string& probes_path,
                                                         std::vector<RecordQuality>& quality) {
  auto container = format::Container::open(probes_path);
  if (!container) return bad(probes_path + ": " + format::to_string(container.error()));
  auto probes = format::read_bake(*container);
  if (!probes) return bad(probes_path + ": " + format::to_string(probes.error()));
  if (probes->probes.empty()) return bad(probes_path + ": no probes to take chroma from");
  runtime::WorldOptions wo;
  wo.worker_thread = false;
  auto world = runtime::World::open(probes_path, wo);
  if (!world) return bad(probes_path + ": " + world.error().message);
  (*world)->update_all();
  (*world)->wait_idle();

  auto scene = baker::load_gltf(gltf_path, {.drop_degenerate_triangles = true});
  if (!scene) return bad(scene.error().message);
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool glb = gltf_path.size() >= 4 && (gltf_path.ends_with(".glb") || gltf_path.ends_with(".GLB"));
  if (!(glb ? loader.LoadBinaryFromFile(&model, &err, &warn, gltf_path) : loader.LoadASCIIFromFile(&model, &err, &warn, gltf_path))) {
    return bad(gltf_path + ": " + err);
  }

  format::BakeData out = *probes;
  out.meshes.clear();
  out.vertices.clear();
  out.authoring_vertex.clear();
  for (auto& c : out.cells) {
    c.first_mesh = 0;
    c.mesh_count = 0;
    c.first_vertex = 0;
    c.vertex_count = 0;
  }
  struct Stream {
    std::uint32_t cell = 0;
    format::MeshEntry entry;
    std::vector<codec::VertexLuminanceRecord> records;
    bool by_probes = false;
  };
  std::vector<Stream> streams;
  baker::gltf::AccessorReader reader(gltf_path, model);
  double sum = 0.0, worst = 0.0;  // the colour attributes' records
  std::uint64_t n = 0;
  double lum_sum = 0.0, lum_worst = 0.0;  // _OVERCAST_LUMINANCE's
  std::uint64_t lum_n = 0, lum_records = 0, rgb_records = 0;
  std::uint32_t record_version = 0;  // said by the primitives with _OVERCAST_LUMINANCE
  std::map<std::tuple<std::int32_t, std::int32_t, std::int32_t>, std::uint32_t> cell_of;
  for (std::uint32_t c = 0; c < out.cells.size(); ++c) cell_of[{out.cells[c].coord[0], out.cells[c].coord[1], out.cells[c].coord[2]}] = c;
  const float cs = out.streaming.cell_size > 0.0f ? out.streaming.cell_size : 16.0f;
  for (const auto& inst : scene->meshes) {
    if (inst.gltf_mesh >= model.meshes.size() || inst.gltf_primitive >= model.meshes[inst.gltf_mesh].primitives.size()) continue;
    const auto& prim = model.meshes[inst.gltf_mesh].primitives[inst.gltf_primitive];
    // _OVERCAST_LUMINANCE (what export wrote: the records' own values) wins, then _LIGHTING, then COLOR_0.
    auto it = prim.attributes.find("_OVERCAST_LUMINANCE");
    if (it == prim.attributes.end()) it = prim.attributes.find("_LIGHTING");
    if (it == prim.attributes.end()) it = prim.attributes.find("COLOR_0");
    if (it == prim.attributes.end()) continue;
    const std::string what = "mesh " + std::to_string(inst.gltf_mesh) + " primitive " +
                             std::to_string(inst.gltf_primitive) + " " + it->first;
    const std::string where = gltf_path + ": " + what;
    auto mark = read_mark(prim, gltf_path + ": mesh " + std::to_string(inst.gltf_mesh) + " primitive " +
                                    std::to_string(inst.gltf_primitive));
    if (!mark) return mark.error();
    Stream s;
    s.by_probes = mark->by_probes;
    std::vector<glm::vec3> colours;
    std::vector<codec::VertexLuminance> pairs;
    const bool luminance = it->first == "_OVERCAST_LUMINANCE";
    if (luminance) {
      auto l = read_luminance(reader, it->second, what, where);
      if (!l) return l.error();
      pairs = std::move(*l);
      const std::uint32_t v = mark->record_version != 0 ? mark->record_version : codec::kVertexLuminanceRecordVersion;
      if (record_version != 0 && v != record_version) {
        return bad(where + ": vertex record version " + std::to_string(v) + ", another primitive's is " +
                   std::to_string(record_version) + " (one file holds one version)");
      }
      record_version = v;
    } else {
      auto rgb = read_rgb(reader, it->second, what, where);
      if (!rgb) return rgb.error();
      colours = std::move(*rgb);
      if (it->first == "COLOR_0" && mark->tonemapped) {
        // x / (1 + x) of E / pi, per channel (export): E = pi c / (1 - c); 1 has no finite E.
        for (std::size_t v = 0; v < colours.size(); ++v) {
          for (int k = 0; k < 3; ++k) {
            const float c = colours[v][k];
            if (!(c < 1.0f)) {
              return bad(where + ": vertex " + std::to_string(v) +
                         " is 1 in a tonemapped COLOR_0 (extras.overcast): no finite irradiance maps there");
            }
            colours[v][k] = codec::kPi * c / (1.0f - c);
          }
        }
      }
    }
    // A primitive without NORMAL is loaded flat, its triangles with vertices of their own: the
    // attribute (one value per glTF vertex) is read through source_vertices.
    if (!inst.source_vertices.empty()) {
      const std::size_t file_count = luminance ? pairs.size() : colours.size();
      for (std::uint32_t v : inst.source_vertices) {
        if (v >= file_count) return bad(where + ": count differs from the positions");
      }
      if (luminance) {
        pairs = per_mesh_vertex(pairs, inst.source_vertices);
      } else {
        colours = per_mesh_vertex(colours, inst.source_vertices);
      }
    }
    const std::size_t count = luminance ? pairs.size() : colours.size();
    if (count != inst.positions.size()) return bad(where + ": count differs from the positions");
    s.entry.gltf_node = inst.gltf_node;
    s.entry.gltf_mesh = inst.gltf_mesh;
    s.entry.gltf_primitive = inst.gltf_primitive;
    s.entry.gltf_instance = inst.gltf_instance;
    s.entry.vertex_count = static_cast<std::uint32_t>(count);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : inst.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    const glm::vec3 centre = (lo + hi) * 0.5f;
    std::array<std::int32_t, 3> coord{};
    for (int k = 0; k < 3; ++k) {
      coord[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(std::floor((centre[k] - out.streaming.origin[k]) / cs));
    }
    auto found = cell_of.find({coord[0], coord[1], coord[2]});
    if (found == cell_of.end()) {
      format::StreamingCell c;
      for (int k = 0; k < 3; ++k) {
        c.coord[k] = coord[static_cast<std::size_t>(k)];
        c.bounds_min[k] = lo[k];
        c.bounds_max[k] = hi[k];
      }
      c.first_probe = static_cast<std::uint32_t>(out.probes.size());
      out.cells.push_back(c);
      found = cell_of.emplace(std::make_tuple(coord[0], coord[1], coord[2]), static_cast<std::uint32_t>(out.cells.size() - 1)).first;
    }
    s.cell = found->second;
    auto& cell = out.cells[s.cell];
    for (int k = 0; k < 3; ++k) {
      cell.bounds_min[k] = std::min(cell.bounds_min[k], lo[k]);
      cell.bounds_max[k] = std::max(cell.bounds_max[k], hi[k]);
    }
    for (const codec::VertexLuminance& in : pairs) {
      const auto record = codec::encode_vertex_luminance(in);
      s.records.push_back(record);
      const codec::VertexLuminance back = codec::decode_vertex_luminance(record);
      const double total = static_cast<double>(in.base) + static_cast<double>(in.directional);
      if (total > 1e-9) {
        const double e = std::max(std::abs(static_cast<double>(back.base) - static_cast<double>(in.base)),
                                  std::abs(static_cast<double>(back.directional) - static_cast<double>(in.directional))) / total;
        lum_sum += e;
        lum_worst = std::max(lum_worst, e);
        ++lum_n;
      }
    }
    lum_records += pairs.size();
    rgb_records += colours.size();
    for (std::size_t v = 0; v < colours.size(); ++v) {
      const glm::vec3 in = colours[v];
      const auto record = codec::encode_vertex_luminance({codec::luminance(in), 0.0f});
      s.records.push_back(record);
      auto probe = (*world)->irradiance(inst.positions[v], inst.normals[v]);
      const glm::vec3 chroma_source = probe ? *probe : glm::vec3(1.0f);
      const glm::vec3 rec = codec::combine_hybrid(codec::decode_vertex_luminance(record), 0.0f, chroma_source);
      const double l = static_cast<double>(codec::luminance(in));
      if (l > 1e-9) {
        const glm::vec3 d = glm::abs(rec - in);
        const double e = static_cast<double>(std::max({d.x, d.y, d.z})) / l;
        sum += e;
        worst = std::max(worst, e);
        ++n;
      }
    }
    streams.push_back(std::move(s));
  }
  if (streams.empty()) return bad(gltf_path + ": no primitive has a COLOR_0, _LIGHTING or _OVERCAST_LUMINANCE attribute");
  if (record_version != 0) out.vertex_record_version = record_version;
  out.mesh_lighting.clear();  // the probe file's table named its own meshes
  // Meshes sorted (stably) by cell, so each cell's meshes are one contiguous range.
  std::stable_sort(streams.begin(), streams.end(), [](const Stream& a, const Stream& b) { return a.cell < b.cell; });
  for (auto& s : streams) {
    auto& cell = out.cells[s.cell];
    if (cell.mesh_count == 0) {
      cell.first_mesh = static_cast<std::uint32_t>(out.meshes.size());
      cell.first_vertex = out.vertices.size();
    }
    s.entry.first_vertex = out.vertices.size();
    s.entry.cell = s.cell;
    if (s.by_probes && out.mesh_lighting.size() < out.meshes.size()) {
      out.mesh_lighting.resize(out.meshes.size(), format::MeshLighting::kVertex);
    }
    if (!out.mesh_lighting.empty()) {
      out.mesh_lighting.push_back(s.by_probes ? format::MeshLighting::kProbes : format::MeshLighting::kVertex);
    }
    out.meshes.push_back(s.entry);
    out.vertices.insert(out.vertices.end(), s.records.begin(), s.records.end());
    ++cell.mesh_count;
    cell.vertex_count += s.entry.vertex_count;
  }
  // Cells without meshes keep first_mesh at the running mesh position (contiguity rule).
  std::uint32_t next_mesh = 0;
  for (auto& c : out.cells) {
    if (c.mesh_count == 0) c.first_mesh = next_mesh;
    next_mesh = c.first_mesh + c.mesh_count;
  }
  out.streaming.cell_count = static_cast<std::uint32_t>(out.cells.size());
  if (lum_records > 0) {
    quality.push_back({"vertex_luminance", "max(|base error|, |directional error|) / (base + directional), of _OVERCAST_LUMINANCE",
                       lum_records, lum_n ? lum_sum / static_cast<double>(lum_n) : 0.0, lum_worst});
  }
  if (rgb_records > 0) {
    quality.push_back({"vertex_rgb", "|hybrid(decoded, probe chroma) - input rgb| / luminance(input) (largest channel)",
                       rgb_records, n ? sum / static_cast<double>(n) : 0.0, worst});
  }
  // The vertex streams name the meshes of this file: it is the level's scene now.
  nlohmann::ordered_json meta = nlohmann::ordered_json::parse(out.metadata_json, nullptr, false);
  if (!meta.is_object()) meta = nlohmann::ordered_json::object();
  nlohmann::ordered_json src;
  src["file"] = std::filesystem::path(gltf_path).filename().string();
  src["xxh3"] = cli::hex64(scene->source_hash);
  src["meshes"] = scene->meshes.size();
  src["triangles"] = scene->triangle_count();
  src["vertices"] = scene->vertex_count();
  src["lighting_from"] = "vertex attributes";
  meta["source"] = src;
  out.metadata_json = meta.dump();
  return out;
}

}  // namespace overcast::tools
