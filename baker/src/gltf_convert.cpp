// glTF model -> Scene: node hierarchy, accessors (bounds-checked: tinygltf trusts the file),
// Draco primitives, materials and textures.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>

#include <draco/compression/decode.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#include <xxhash.h>

#include "gltf_lights.hpp"
#include "gltf_util.hpp"
#include "overcast/baker/scene.hpp"

namespace overcast::baker {

using format::Error;
using format::Result;
using detail::scene_error;

glm::vec3 AlbedoTexture::sample(const glm::vec2& uv) const {
  if (width <= 0 || height <= 0 || texels.empty()) return glm::vec3(1.0f);
  const float fu = uv.x - std::floor(uv.x);
  const float fv = uv.y - std::floor(uv.y);
  int x = static_cast<int>(fu * static_cast<float>(width));
  int y = static_cast<int>(fv * static_cast<float>(height));
  x = std::clamp(x, 0, width - 1);
  y = std::clamp(y, 0, height - 1);
  return texels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
}

void Scene::bounds(glm::vec3& lo, glm::vec3& hi) const {
  lo = glm::vec3(std::numeric_limits<float>::max());
  hi = glm::vec3(-std::numeric_limits<float>::max());
  for (const MeshInstance& m : meshes) {
    for (const glm::vec3& p : m.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
}

std::size_t Scene::vertex_count() const {
  std::size_t n = 0;
  for (const MeshInstance& m : meshes) n += m.positions.size();
  return n;
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  for (const MeshInstance& m : meshes) n += m.triangle_count();
  return n;
}

namespace {

int component_size(int ctype) {
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

/// A bounds-checked strided view of an accessor's elements.
struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t stride = 0;
  std::size_t count = 0;
  int components = 0;
  int ctype = 0;
  bool normalized = false;

  double component(std::size_t i, int c) const {
    const unsigned char* p = data + i * stride + static_cast<std::size_t>(c * component_size(ctype));
    switch (ctype) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return static_cast<double>(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? v / 4294967295.0 : static_cast<double>(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : static_cast<double>(v);
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : static_cast<double>(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : static_cast<double>(p[0]);
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto v = static_cast<std::int8_t>(p[0]);
        return normalized ? std::max(v / 127.0, -1.0) : static_cast<double>(v);
      }
      default: return 0.0;
    }
  }
  std::uint32_t index(std::size_t i) const {
    const unsigned char* p = data + i * stride;
    switch (ctype) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      default: return p[0];
    }
  }
};

class Loader {
 public:
  Loader(const std::string& path, const tinygltf::Model& model, const LoadOptions& options)
      : path_(path), model_(model), options_(options) {}

  Result<Scene> run() {
    Scene scene;
    std::vector<int> roots;
    const int scene_index = model_.defaultScene >= 0 ? model_.defaultScene : (model_.scenes.empty() ? -1 : 0);
    if (scene_index >= 0) {
      if (static_cast<std::size_t>(scene_index) >= model_.scenes.size()) {
        return scene_error(path_, "scene " + std::to_string(scene_index) + " does not exist");
      }
      roots = model_.scenes[static_cast<std::size_t>(scene_index)].nodes;
    } else {
      // No scenes: every node that is nobody's child is a root.
      std::vector<bool> child(model_.nodes.size(), false);
      for (const auto& n : model_.nodes) {
        for (int c : n.children) {
          if (c >= 0 && static_cast<std::size_t>(c) < child.size()) child[static_cast<std::size_t>(c)] = true;
        }
      }
      for (std::size_t i = 0; i < child.size(); ++i) {
        if (!child[i]) roots.push_back(static_cast<int>(i));
      }
    }
    std::vector<bool> on_path(model_.nodes.size(), false);
    for (int r : roots) {
      auto ok = visit(scene, r, glm::dmat4(1.0), on_path);
      if (!ok) return ok.error();
    }
    scene.textures = std::move(textures_);
    return scene;
  }

 private:
  Result<void> visit(Scene& scene, int node_index, const glm::dmat4& parent, std::vector<bool>& on_path,
                     int depth = 0) {
    if (depth > 256) return scene_error(path_, "node hierarchy is deeper than 256 levels");
    if (node_index < 0 || static_cast<std::size_t>(node_index) >= model_.nodes.size()) {
      return scene_error(path_, "node " + std::to_string(node_index) + " does not exist");
    }
    const auto ni = static_cast<std::size_t>(node_index);
    if (on_path[ni]) return scene_error(path_, "node " + std::to_string(node_index) + " is its own ancestor");
    const tinygltf::Node& node = model_.nodes[ni];
    glm::dmat4 local(1.0);
    if (node.matrix.size() == 16) {
      local = glm::make_mat4(node.matrix.data());
    } else {
      glm::dmat4 t(1.0), r(1.0), s(1.0);
      if (node.translation.size() == 3) t = glm::translate(glm::dmat4(1.0), glm::make_vec3(node.translation.data()));
      if (node.rotation.size() == 4) {
        const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        r = glm::mat4_cast(glm::normalize(q));
      }
      if (node.scale.size() == 3) s = glm::scale(glm::dmat4(1.0), glm::make_vec3(node.scale.data()));
      local = t * r * s;
    }
    const glm::dmat4 world = parent * local;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        if (!std::isfinite(world[c][r])) {
          return scene_error(path_, "node " + std::to_string(node_index) + " has a non-finite transform");
        }
      }
    }
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model_.meshes.size()) {
        return scene_error(path_, "node " + std::to_string(node_index) + " uses mesh " +
                                      std::to_string(node.mesh) + ", which does not exist");
      }
      const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(node.mesh)];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        MeshInstance inst;
        inst.gltf_node = static_cast<std::uint32_t>(node_index);
        inst.gltf_mesh = static_cast<std::uint32_t>(node.mesh);
        inst.gltf_primitive = static_cast<std::uint32_t>(p);
        inst.node_to_world = glm::mat4(world);
        auto ok = primitive(inst, mesh.primitives[p], world);
        if (!ok) return ok.error();
        if (!inst.indices.empty()) scene.meshes.push_back(std::move(inst));
      }
    }
    if (auto light = detail::node_light(path_, model_, node, node_index, world, scene.lights); !light) return light.error();
    on_path[ni] = true;
    for (int c : node.children) {
      auto ok = visit(scene, c, world, on_path, depth + 1);
      if (!ok) return ok.error();
    }
    on_path[ni] = false;
    return {};
  }

  std::string where(const MeshInstance& inst) const {
    return "mesh " + std::to_string(inst.gltf_mesh) + " primitive " + std::to_string(inst.gltf_primitive);
  }

  Result<AccessorView> view(int accessor_index, const std::string& what, std::initializer_list<int> types) {
    if (accessor_index < 0 || static_cast<std::size_t>(accessor_index) >= model_.accessors.size()) {
      return scene_error(path_, what + " accessor " + std::to_string(accessor_index) + " does not exist");
    }
    const std::string name = what + " accessor " + std::to_string(accessor_index);
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(accessor_index)];
    if (a.sparse.isSparse) return scene_error(path_, name + " is sparse (not supported)");
    AccessorView v;
    v.components = type_components(a.type);
    v.ctype = a.componentType;
    v.normalized = a.normalized;
    v.count = a.count;
    const int csize = component_size(a.componentType);
    if (v.components == 0 || csize == 0 || std::find(types.begin(), types.end(), a.type) == types.end()) {
      return scene_error(path_, name + " has an unsupported type or component type");
    }
    if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= model_.bufferViews.size()) {
      return scene_error(path_, name + " has no valid bufferView (" + std::to_string(a.bufferView) + ")");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model_.buffers.size()) {
      return scene_error(path_, name + ": bufferView " + std::to_string(a.bufferView) + " names missing buffer " +
                                    std::to_string(bv.buffer));
    }
    const tinygltf::Buffer& buf = model_.buffers[static_cast<std::size_t>(bv.buffer)];
    const std::size_t elem = static_cast<std::size_t>(v.components * csize);
    v.stride = bv.byteStride > 0 ? bv.byteStride : elem;
    if (v.stride < elem) return scene_error(path_, name + " has a byteStride smaller than its element");
    if (v.count == 0) return scene_error(path_, name + " is empty");
    if (v.stride > (1u << 20) || v.count > (std::uint64_t{1} << 40) / v.stride) {
      return scene_error(path_, name + " has an impossible count or byteStride");
    }
    const std::uint64_t need = static_cast<std::uint64_t>(a.byteOffset) + v.stride * (v.count - 1) + elem;
    if (need > bv.byteLength) {
      return scene_error(path_, name + " is out of range: needs " + std::to_string(need) + " bytes of bufferView " +
                                    std::to_string(a.bufferView) + ", which has " + std::to_string(bv.byteLength));
    }
    if (static_cast<std::uint64_t>(bv.byteOffset) + bv.byteLength > buf.data.size()) {
      return scene_error(path_, "bufferView " + std::to_string(a.bufferView) + " is out of range of buffer " +
                                    std::to_string(bv.buffer) + " (" + std::to_string(buf.data.size()) +
                                    " bytes; missing or short buffer?)");
    }
    v.data = buf.data.data() + bv.byteOffset + a.byteOffset;
    return v;
  }

  /// Attributes and faces of a Draco-compressed primitive, into the instance (object space).
  Result<void> draco(MeshInstance& inst, const tinygltf::Value& ext, const tinygltf::Primitive& prim,
                     std::vector<glm::dvec3>& pos, std::vector<glm::dvec3>& nrm) {
    const std::string name = where(inst) + " KHR_draco_mesh_compression";
    if (!ext.IsObject() || !ext.Get("bufferView").IsNumber() || !ext.Get("attributes").IsObject()) {
      return scene_error(path_, name + " lacks bufferView or attributes");
    }
    const int bvi = ext.Get("bufferView").GetNumberAsInt();
    if (bvi < 0 || static_cast<std::size_t>(bvi) >= model_.bufferViews.size()) {
      return scene_error(path_, name + " bufferView " + std::to_string(bvi) + " does not exist");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(bvi)];
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model_.buffers.size() ||
        static_cast<std::uint64_t>(bv.byteOffset) + bv.byteLength > model_.buffers[static_cast<std::size_t>(bv.buffer)].data.size()) {
      return scene_error(path_, name + " bufferView " + std::to_string(bvi) + " is out of range of its buffer");
    }
    const auto& buf = model_.buffers[static_cast<std::size_t>(bv.buffer)];
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char*>(buf.data.data() + bv.byteOffset), bv.byteLength);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&db);
    if (!decoded.ok()) return scene_error(path_, name + ": Draco decoding failed: " + decoded.status().error_msg_string());
    std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    const tinygltf::Value& attrs = ext.Get("attributes");
    auto attribute = [&](const std::string& key) -> const draco::PointAttribute* {
      if (!attrs.Has(key) || !attrs.Get(key).IsNumber()) return nullptr;
      return mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(attrs.Get(key).GetNumberAsInt()));
    };
    const draco::PointAttribute* pa = attribute("POSITION");
    if (!pa || pa->num_components() < 3) return scene_error(path_, name + " has no usable POSITION attribute");
    const draco::PointAttribute* na = attribute("NORMAL");
    if (na && na->num_components() < 3) na = nullptr;
    std::string uv_key = "TEXCOORD_0";
    const draco::PointAttribute* ta = attribute(uv_key);
    if (ta && ta->num_components() < 2) ta = nullptr;
    (void)prim;
    const std::size_t n = mesh->num_points();
    pos.resize(n);
    if (na) nrm.resize(n);
    if (ta) inst.uvs.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const draco::PointIndex pi(static_cast<std::uint32_t>(i));
      float v[3] = {0, 0, 0};
      pa->ConvertValue<float, 3>(pa->mapped_index(pi), v);
      pos[i] = glm::dvec3(v[0], v[1], v[2]);
      if (na) {
        na->ConvertValue<float, 3>(na->mapped_index(pi), v);
        nrm[i] = glm::dvec3(v[0], v[1], v[2]);
      }
      if (ta) {
        float t[2] = {0, 0};
        ta->ConvertValue<float, 2>(ta->mapped_index(pi), t);
        inst.uvs[i] = glm::vec2(t[0], t[1]);
      }
    }
    inst.indices.resize(static_cast<std::size_t>(mesh->num_faces()) * 3);
    for (std::uint32_t f = 0; f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
      for (int k = 0; k < 3; ++k) inst.indices[f * 3 + static_cast<std::uint32_t>(k)] = face[k].value();
    }
    return {};
  }

  Result<void> primitive(MeshInstance& inst, const tinygltf::Primitive& prim, const glm::dmat4& world) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      return {};  // points and lines carry no surface to light or occlude
    }
    std::vector<glm::dvec3> pos, nrm;
    std::vector<std::uint32_t> raw_indices;
    const auto draco_it = prim.extensions.find("KHR_draco_mesh_compression");
    if (draco_it != prim.extensions.end()) {
      if (mode != TINYGLTF_MODE_TRIANGLES) return scene_error(path_, where(inst) + ": Draco primitive is not TRIANGLES");
      auto ok = draco(inst, draco_it->second, prim, pos, nrm);
      if (!ok) return ok.error();
      raw_indices = std::move(inst.indices);
      inst.indices.clear();
    } else {
      const auto pit = prim.attributes.find("POSITION");
      if (pit == prim.attributes.end()) return scene_error(path_, where(inst) + " has no POSITION attribute");
      auto pv = view(pit->second, where(inst) + " POSITION", {TINYGLTF_TYPE_VEC3});
      if (!pv) return pv.error();
      pos.resize(pv->count);
      for (std::size_t i = 0; i < pv->count; ++i) pos[i] = {pv->component(i, 0), pv->component(i, 1), pv->component(i, 2)};
      const auto nit = prim.attributes.find("NORMAL");
      if (nit != prim.attributes.end()) {
        auto nv = view(nit->second, where(inst) + " NORMAL", {TINYGLTF_TYPE_VEC3});
        if (!nv) return nv.error();
        if (nv->count != pv->count) return scene_error(path_, where(inst) + " NORMAL and POSITION counts differ");
        nrm.resize(nv->count);
        for (std::size_t i = 0; i < nv->count; ++i) nrm[i] = {nv->component(i, 0), nv->component(i, 1), nv->component(i, 2)};
      }
      int texcoord = 0;
      if (prim.material >= 0 && static_cast<std::size_t>(prim.material) < model_.materials.size()) {
        texcoord = model_.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorTexture.texCoord;
      }
      const auto tit = prim.attributes.find("TEXCOORD_" + std::to_string(texcoord));
      if (tit != prim.attributes.end()) {
        auto tv = view(tit->second, where(inst) + " TEXCOORD", {TINYGLTF_TYPE_VEC2});
        if (!tv) return tv.error();
        if (tv->count != pv->count) return scene_error(path_, where(inst) + " TEXCOORD and POSITION counts differ");
        inst.uvs.resize(tv->count);
        for (std::size_t i = 0; i < tv->count; ++i) {
          inst.uvs[i] = glm::vec2(static_cast<float>(tv->component(i, 0)), static_cast<float>(tv->component(i, 1)));
        }
      }
      if (prim.indices >= 0) {
        auto iv = view(prim.indices, where(inst) + " indices", {TINYGLTF_TYPE_SCALAR});
        if (!iv) return iv.error();
        if (iv->ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && iv->ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            iv->ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
          return scene_error(path_, where(inst) + " indices have a non-unsigned component type");
        }
        raw_indices.resize(iv->count);
        for (std::size_t i = 0; i < iv->count; ++i) raw_indices[i] = iv->index(i);
      } else {
        raw_indices.resize(pos.size());
        for (std::size_t i = 0; i < pos.size(); ++i) raw_indices[i] = static_cast<std::uint32_t>(i);
      }
    }
    for (std::size_t i = 0; i < raw_indices.size(); ++i) {
      if (raw_indices[i] >= pos.size()) {
        return scene_error(path_, where(inst) + ": index " + std::to_string(raw_indices[i]) + " at position " +
                                      std::to_string(i) + " is out of range (" + std::to_string(pos.size()) +
                                      " vertices)");
      }
    }
    // Triangle list from the primitive mode.
    std::vector<std::uint32_t> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (raw_indices.size() % 3 != 0) {
        return scene_error(path_, where(inst) + ": " + std::to_string(raw_indices.size()) + " indices is not a multiple of 3");
      }
      tris = std::move(raw_indices);
    } else if (raw_indices.size() >= 3) {
      for (std::size_t i = 2; i < raw_indices.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
          const bool odd = (i % 2) == 1;
          tris.insert(tris.end(), {raw_indices[i - 2], odd ? raw_indices[i] : raw_indices[i - 1],
                                   odd ? raw_indices[i - 1] : raw_indices[i]});
        } else {
          tris.insert(tris.end(), {raw_indices[0], raw_indices[i - 1], raw_indices[i]});
        }
      }
    }
    // World space.
    const glm::dmat3 linear(world);
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(linear) < 0.0;
    inst.positions.resize(pos.size());
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (!std::isfinite(pos[i].x) || !std::isfinite(pos[i].y) || !std::isfinite(pos[i].z)) {
        return scene_error(path_, where(inst) + ": POSITION of vertex " + std::to_string(i) + " is NaN or infinite");
      }
      const glm::dvec3 w = glm::dvec3(world * glm::dvec4(pos[i], 1.0));
      inst.positions[i] = glm::vec3(w);
    }
    // Degenerate triangles are checked in world space, where the tracer sees them.
    std::vector<std::uint32_t> kept;
    kept.reserve(tris.size());
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
      const std::uint32_t a = tris[t], b = tris[t + 1], c = tris[t + 2];
      const glm::dvec3 pa(inst.positions[a]), pb(inst.positions[b]), pc(inst.positions[c]);
      const double area2 = glm::length(glm::cross(pb - pa, pc - pa));
      const double edge2 = std::max({glm::dot(pb - pa, pb - pa), glm::dot(pc - pa, pc - pa), glm::dot(pc - pb, pc - pb)});
      const bool degenerate = a == b || b == c || a == c || !(area2 > 1e-9 * edge2) || edge2 == 0.0;
      if (degenerate) {
        if (options_.drop_degenerate_triangles) continue;
        return scene_error(path_, where(inst) + ": triangle " + std::to_string(t / 3) + " (vertices " + std::to_string(a) +
                                      ", " + std::to_string(b) + ", " + std::to_string(c) + ") is degenerate (zero area)");
      }
      if (mirrored) {
        kept.insert(kept.end(), {a, c, b});
      } else {
        kept.insert(kept.end(), {a, b, c});
      }
    }
    inst.indices = std::move(kept);
    // Normals: from the file when usable, else area-weighted face normals.
    std::vector<glm::dvec3> face_n(pos.size(), glm::dvec3(0.0));
    for (std::size_t t = 0; t + 2 < inst.indices.size(); t += 3) {
      const glm::dvec3 pa(inst.positions[inst.indices[t]]), pb(inst.positions[inst.indices[t + 1]]),
          pc(inst.positions[inst.indices[t + 2]]);
      const glm::dvec3 n = glm::cross(pb - pa, pc - pa);
      for (int k = 0; k < 3; ++k) face_n[inst.indices[t + static_cast<std::size_t>(k)]] += n;
    }
    inst.normals.resize(pos.size());
    for (std::size_t i = 0; i < pos.size(); ++i) {
      glm::dvec3 n = nrm.empty() ? face_n[i] : normal_matrix * nrm[i];
      double len = glm::length(n);
      if (!(len > 1e-20) || !std::isfinite(len)) {
        n = face_n[i];
        len = glm::length(n);
      }
      inst.normals[i] = len > 1e-20 && std::isfinite(len) ? glm::vec3(n / len) : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    if (!inst.uvs.empty() && inst.uvs.size() != pos.size()) inst.uvs.clear();
    return material(inst, prim.material);
  }

  Result<void> material(MeshInstance& inst, int material_index) {
    if (material_index < 0) return {};
    if (static_cast<std::size_t>(material_index) >= model_.materials.size()) {
      return scene_error(path_, where(inst) + " uses material " + std::to_string(material_index) + ", which does not exist");
    }
    const auto& emissive = model_.materials[static_cast<std::size_t>(material_index)].emissiveFactor;
    if (emissive.size() >= 3) {  // emitted radiance, cd m^-2 (lighting.md 12.1); clamped to [0, 1] as glTF defines it
      inst.emissive_factor = glm::clamp(glm::vec3(static_cast<float>(emissive[0]), static_cast<float>(emissive[1]),
                                                  static_cast<float>(emissive[2])),
                                        glm::vec3(0.0f), glm::vec3(1.0f));
      if (!(inst.emissive_factor == inst.emissive_factor)) inst.emissive_factor = glm::vec3(0.0f);
    }
    const int uv_set = model_.materials[static_cast<std::size_t>(material_index)].pbrMetallicRoughness.baseColorTexture.texCoord;
    if (auto e = detail::emissive_texture(path_, model_, material_index, uv_set, inst, textures_, image_to_texture_); !e) return e.error();
    const auto& pbr = model_.materials[static_cast<std::size_t>(material_index)].pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() >= 3) {
      inst.albedo_factor = glm::vec3(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
                                     static_cast<float>(pbr.baseColorFactor[2]));
      inst.albedo_factor = glm::clamp(inst.albedo_factor, glm::vec3(0.0f), glm::vec3(1.0f));
    }
    const int tex = pbr.baseColorTexture.index;
    if (tex < 0) return {};
    if (static_cast<std::size_t>(tex) >= model_.textures.size()) {
      return scene_error(path_, where(inst) + ": baseColorTexture " + std::to_string(tex) + " does not exist");
    }
    const int source = model_.textures[static_cast<std::size_t>(tex)].source;
    if (source < 0 || static_cast<std::size_t>(source) >= model_.images.size()) {
      return scene_error(path_, "texture " + std::to_string(tex) + " has no valid image source");
    }
    auto cached = image_to_texture_.find(source);
    if (cached != image_to_texture_.end()) {
      inst.albedo_texture = cached->second;
      return {};
    }
    const tinygltf::Image& img = model_.images[static_cast<std::size_t>(source)];
    const int comps = img.component;
    const int bytes_per = img.bits == 16 ? 2 : 1;
    if (img.width <= 0 || img.height <= 0 || comps < 1 || comps > 4 ||
        img.image.size() < static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                               static_cast<std::size_t>(comps * bytes_per)) {
      return scene_error(path_, "image " + std::to_string(source) + " could not be decoded");
    }
    AlbedoTexture t;
    t.width = img.width;
    t.height = img.height;
    t.texels.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
    auto channel = [&](std::size_t texel, int c) {
      const std::size_t at = (texel * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)) * static_cast<std::size_t>(bytes_per);
      float v;
      if (bytes_per == 2) {
        std::uint16_t s;
        std::memcpy(&s, img.image.data() + at, 2);
        v = static_cast<float>(s) / 65535.0f;
      } else {
        v = static_cast<float>(img.image[at]) / 255.0f;
      }
      // baseColorTexture is sRGB-encoded; the tracer works in linear light.
      return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
    };
    for (std::size_t i = 0; i < t.texels.size(); ++i) {
      if (comps >= 3) {
        t.texels[i] = glm::vec3(channel(i, 0), channel(i, 1), channel(i, 2));
      } else {
        t.texels[i] = glm::vec3(channel(i, 0));
      }
    }
    const int id = static_cast<int>(textures_.size());
    textures_.push_back(std::move(t));
    image_to_texture_[source] = id;
    inst.albedo_texture = id;
    return {};
  }

  const std::string& path_;
  const tinygltf::Model& model_;
  LoadOptions options_;
  std::vector<AlbedoTexture> textures_;
  std::map<int, int> image_to_texture_;
};

}  // namespace

namespace detail {

Result<Scene> convert_model(const std::string& path, const tinygltf::Model& model, const LoadOptions& options) {
  return Loader(path, model, options).run();
}

}  // namespace detail

}  // namespace overcast::baker
