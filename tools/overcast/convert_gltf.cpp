#include "convert_gltf.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include <glm/common.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;

Error bad(const std::string& m) { return Error{ErrorCode::kInvalidArgument, 0, m}; }

// Reads accessor `index` as RGB floats (VEC3/VEC4; float, or normalized u8/u16).
format::Result<std::vector<glm::vec3>> read_rgb(const tinygltf::Model& m, int index, const std::string& where) {
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size()) return bad(where + ": accessor out of range");
  const auto& acc = m.accessors[static_cast<std::size_t>(index)];
  const int comps = acc.type == TINYGLTF_TYPE_VEC3 ? 3 : (acc.type == TINYGLTF_TYPE_VEC4 ? 4 : 0);
  if (comps == 0) return bad(where + ": lighting attribute must be VEC3 or VEC4");
  int size = 0;
  double scale = 1.0;
  if (acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    size = 4;
  } else if (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && acc.normalized) {
    size = 1;
    scale = 1.0 / 255.0;
  } else if (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && acc.normalized) {
    size = 2;
    scale = 1.0 / 65535.0;
  } else {
    return bad(where + ": lighting attribute must be float or normalized unsigned byte/short");
  }
  if (acc.sparse.isSparse || acc.bufferView < 0 || static_cast<std::size_t>(acc.bufferView) >= m.bufferViews.size()) {
    return bad(where + ": sparse or buffer-less lighting accessors are not supported");
  }
  const auto& view = m.bufferViews[static_cast<std::size_t>(acc.bufferView)];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= m.buffers.size()) return bad(where + ": buffer out of range");
  const auto& buf = m.buffers[static_cast<std::size_t>(view.buffer)].data;
  const std::size_t elem = static_cast<std::size_t>(comps * size);
  const std::size_t stride = view.byteStride ? view.byteStride : elem;
  const std::size_t start = view.byteOffset + acc.byteOffset;
  if (acc.count > 0 && (acc.byteOffset + (acc.count - 1) * stride + elem > view.byteLength ||
                        start + (acc.count - 1) * stride + elem > buf.size())) {
    return bad(where + ": lighting accessor runs past its buffer");
  }
  std::vector<glm::vec3> out(acc.count);
  for (std::size_t i = 0; i < acc.count; ++i) {
    const unsigned char* p = buf.data() + start + i * stride;
    for (int k = 0; k < 3; ++k) {
      double v = 0.0;
      if (size == 4) {
        float f = 0.0f;
        std::memcpy(&f, p + 4 * k, 4);
        v = static_cast<double>(f);
      } else if (size == 2) {
        std::uint16_t u = 0;
        std::memcpy(&u, p + 2 * k, 2);
        v = u * scale;
      } else {
        v = p[k] * scale;
      }
      if (!std::isfinite(v) || v < 0.0) return bad(where + ": vertex " + std::to_string(i) + " lighting is negative or not finite");
      out[i][k] = static_cast<float>(v);
    }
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
  };
  std::vector<Stream> streams;
  double sum = 0.0, worst = 0.0;
  std::uint64_t n = 0;
  std::map<std::tuple<std::int32_t, std::int32_t, std::int32_t>, std::uint32_t> cell_of;
  for (std::uint32_t c = 0; c < out.cells.size(); ++c) cell_of[{out.cells[c].coord[0], out.cells[c].coord[1], out.cells[c].coord[2]}] = c;
  const float cs = out.streaming.cell_size > 0.0f ? out.streaming.cell_size : 16.0f;
  for (const auto& inst : scene->meshes) {
    if (inst.gltf_mesh >= model.meshes.size() || inst.gltf_primitive >= model.meshes[inst.gltf_mesh].primitives.size()) continue;
    const auto& prim = model.meshes[inst.gltf_mesh].primitives[inst.gltf_primitive];
    auto it = prim.attributes.find("_LIGHTING");
    if (it == prim.attributes.end()) it = prim.attributes.find("COLOR_0");
    if (it == prim.attributes.end()) continue;
    const std::string where = gltf_path + ": mesh " + std::to_string(inst.gltf_mesh) + " primitive " +
                              std::to_string(inst.gltf_primitive) + " " + it->first;
    auto rgb = read_rgb(model, it->second, where);
    if (!rgb) return rgb.error();
    if (rgb->size() != inst.positions.size()) return bad(where + ": count differs from the positions");
    Stream s;
    s.entry.gltf_node = inst.gltf_node;
    s.entry.gltf_mesh = inst.gltf_mesh;
    s.entry.gltf_primitive = inst.gltf_primitive;
    s.entry.gltf_instance = inst.gltf_instance;
    s.entry.vertex_count = static_cast<std::uint32_t>(rgb->size());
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
    for (std::size_t v = 0; v < rgb->size(); ++v) {
      const glm::vec3 in = (*rgb)[v];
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
  if (streams.empty()) return bad(gltf_path + ": no primitive has a COLOR_0 or _LIGHTING attribute");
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
  quality.push_back({"vertex_luminance", "|hybrid(decoded, probe chroma) - input rgb| / luminance(input) (largest channel)",
                     out.vertices.size(), n ? sum / static_cast<double>(n) : 0.0, worst});
  return out;
}

}  // namespace overcast::tools
