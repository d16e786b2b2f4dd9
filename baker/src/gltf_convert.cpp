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
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>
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
#include <overcast/baker/scene.hpp>

namespace overcast::baker {

using detail::scene_error;

std::size_t AlbedoTexture::texel_index(const glm::vec2& uv) const {
  const float fu = std::isfinite(uv.x) ? uv.x - std::floor(uv.x) : 0.0f;
  const float fv = std::isfinite(uv.y) ? uv.y - std::floor(uv.y) : 0.0f;
  int x = static_cast<int>(fu * static_cast<float>(width));
  int y = static_cast<int>(fv * static_cast<float>(height));
  x = std::clamp(x, 0, width - 1);
  y = std::clamp(y, 0, height - 1);
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
}

glm::vec3 AlbedoTexture::sample(const glm::vec2& uv) const {
  if (width <= 0 || height <= 0 || texels.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return glm::vec3(1.0f);
  }
  return texels[texel_index(uv)];
}

float AlbedoTexture::sample_alpha(const glm::vec2& uv) const {
  if (width <= 0 || height <= 0 || alpha.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return 1.0f;
  }
  const std::size_t at = texel_index(uv);
  return alpha[at];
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
  std::shared_ptr<const std::vector<unsigned char>> owned;  ///< a sparse accessor's dense copy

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

/// A texture a material uses: which texture, which uv set, and its KHR_texture_transform
/// (u' = m[0] u + m[1] v + m[2], v' = m[3] u + m[4] v + m[5]).
struct TextureRef {
  int texture = -1;
  int texcoord = 0;
  std::array<double, 6> m{1, 0, 0, 0, 1, 0};
};

double value_number(const tinygltf::Value& obj, const char* key, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  if (!v.IsNumber()) return fallback;
  const double d = v.GetNumberAsDouble();
  return std::isfinite(d) ? d : fallback;
}

/// A JSON number as an int index: -1 when it is not a number, not whole or out of int range
/// (tinygltf's GetNumberAsInt casts any double, undefined behaviour when it does not fit).
int value_index(const tinygltf::Value& v) {
  if (!v.IsNumber()) return -1;
  const double d = v.GetNumberAsDouble();
  if (!(d >= -1.0 && d <= 2147483647.0) || d != std::floor(d)) return -1;
  return static_cast<int>(d);
}

int value_index(const tinygltf::Value& obj, const char* key, int fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  return value_index(obj.Get(key));
}

/// Component k of the numeric array obj[key], or fallback.
double value_array(const tinygltf::Value& obj, const char* key, int k, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& a = obj.Get(key);
  if (!a.IsArray() || static_cast<int>(a.ArrayLen()) <= k || !a.Get(k).IsNumber()) return fallback;
  const double d = a.Get(k).GetNumberAsDouble();
  return std::isfinite(d) ? d : fallback;
}

/// KHR_texture_transform (`ext`: the extension's object) into `ref`. The rotation follows the
/// implementations and the sample model (KhronosGroup/glTF#1563): rotation r turns uv (1, 0)
/// into (cos r, -sin r), i.e. counter-clockwise in the v-down uv space.
void texture_transform(const tinygltf::Value& ext, TextureRef& ref) {
  if (!ext.IsObject()) return;
  const double ox = value_array(ext, "offset", 0, 0.0), oy = value_array(ext, "offset", 1, 0.0);
  const double sx = value_array(ext, "scale", 0, 1.0), sy = value_array(ext, "scale", 1, 1.0);
  const double r = value_number(ext, "rotation", 0.0);
  const double c = std::cos(r), s = std::sin(r);
  ref.m = {c * sx, s * sy, ox, -s * sx, c * sy, oy};
  if (ext.Has("texCoord") && ext.Get("texCoord").IsNumber()) ref.texcoord = value_index(ext.Get("texCoord"));
}

TextureRef texture_ref(const tinygltf::TextureInfo& info) {
  TextureRef ref;
  ref.texture = info.index;
  ref.texcoord = info.texCoord;
  const auto it = info.extensions.find("KHR_texture_transform");
  if (it != info.extensions.end()) texture_transform(it->second, ref);
  return ref;
}

/// A textureInfo given as a JSON value (inside another extension).
TextureRef texture_ref(const tinygltf::Value& info) {
  TextureRef ref;
  if (!info.IsObject()) return ref;
  ref.texture = value_index(info, "index", -1);
  ref.texcoord = value_index(info, "texCoord", 0);
  if (info.Has("extensions") && info.Get("extensions").IsObject() && info.Get("extensions").Has("KHR_texture_transform")) {
    texture_transform(info.Get("extensions").Get("KHR_texture_transform"), ref);
  }
  return ref;
}

/// A material as the baker uses it.
struct MaterialInfo {
  glm::vec3 albedo{1.0f};
  float alpha = 1.0f;
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;
  TextureRef albedo_texture;
  glm::vec3 emissive{0.0f};
  TextureRef emissive_texture;
};

/// A primitive decoded in object space, before any node transform.
struct DecodedPrimitive {
  std::vector<glm::dvec3> pos, nrm;
  std::vector<std::uint32_t> tris;
  std::vector<glm::vec2> uvs, emissive_uvs;
  MaterialInfo material;
  int albedo_texture = -1, emissive_texture = -1;  // Scene::textures
};

constexpr std::size_t kMaxSceneTriangles = std::size_t{1} << 28;

class Loader {
 public:
  Loader(const std::string& path, const tinygltf::Model& model, const LoadOptions& options,
         const std::filesystem::path* folder)
      : path_(path), model_(model), options_(options), folder_(folder) {}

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
    summary_.notes.clear();
    for (const auto& [key, text] : notes_) summary_.notes.push_back(text);
    scene.load_summary = std::move(summary_);
    return scene;
  }

 private:
  void note(const std::string& key, const std::string& text) { notes_.emplace(key, text); }

  static glm::dmat4 trs(const glm::dvec3& t, const glm::dquat& q, const glm::dvec3& s) {
    return glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(q) * glm::scale(glm::dmat4(1.0), s);
  }

  static bool finite(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        if (!std::isfinite(m[c][r])) return false;
      }
    }
    return true;
  }

  /// EXT_mesh_gpu_instancing: the instances' local transforms (TRS from per-instance accessors).
  Result<std::vector<glm::dmat4>> instances(int node_index, const tinygltf::Value& ext) {
    const std::string name = "node " + std::to_string(node_index) + " EXT_mesh_gpu_instancing";
    if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject()) {
      return scene_error(path_, name + " has no attributes object");
    }
    const tinygltf::Value& attrs = ext.Get("attributes");
    std::optional<AccessorView> t, r, s;
    std::size_t count = 0;
    bool any = false;
    auto get = [&](const char* key, std::initializer_list<int> types, std::optional<AccessorView>& out) -> Result<void> {
      if (!attrs.Has(key)) return {};
      if (!attrs.Get(key).IsNumber()) return scene_error(path_, name + " " + key + " is not an accessor index");
      auto v = view(value_index(attrs.Get(key)), name + " " + key, types);
      if (!v) return v.error();
      if (any && v->count != count) return scene_error(path_, name + ": attribute counts differ");
      count = v->count;
      any = true;
      out = *v;
      return {};
    };
    for (auto ok : {get("TRANSLATION", {TINYGLTF_TYPE_VEC3}, t), get("ROTATION", {TINYGLTF_TYPE_VEC4}, r),
                    get("SCALE", {TINYGLTF_TYPE_VEC3}, s)}) {
      if (!ok) return ok.error();
    }
    if (!any) return scene_error(path_, name + " has none of TRANSLATION, ROTATION, SCALE");
    std::vector<glm::dmat4> out(count);
    for (std::size_t i = 0; i < count; ++i) {
      glm::dvec3 tv(0.0), sv(1.0);
      glm::dquat q(1.0, 0.0, 0.0, 0.0);
      if (t) tv = {t->component(i, 0), t->component(i, 1), t->component(i, 2)};
      if (s) sv = {s->component(i, 0), s->component(i, 1), s->component(i, 2)};
      if (r) {
        q = glm::dquat(r->component(i, 3), r->component(i, 0), r->component(i, 1), r->component(i, 2));
        const double len = glm::length(q);
        if (!(len > 1e-12) || !std::isfinite(len)) {
          return scene_error(path_, name + ": ROTATION of instance " + std::to_string(i) + " is not a rotation");
        }
        q = q / len;
      }
      out[i] = trs(tv, q, sv);
    }
    return out;
  }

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
      glm::dvec3 t(0.0), s(1.0);
      glm::dquat q(1.0, 0.0, 0.0, 0.0);
      if (node.translation.size() == 3) t = glm::make_vec3(node.translation.data());
      if (node.rotation.size() == 4) q = glm::normalize(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
      if (node.scale.size() == 3) s = glm::make_vec3(node.scale.data());
      local = trs(t, q, s);
    }
    const glm::dmat4 world = parent * local;
    if (!finite(world)) return scene_error(path_, "node " + std::to_string(node_index) + " has a non-finite transform");
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model_.meshes.size()) {
        return scene_error(path_, "node " + std::to_string(node_index) + " uses mesh " +
                                      std::to_string(node.mesh) + ", which does not exist");
      }
      // A skinned mesh is baked in its bind pose: the stored positions, in world space (glTF:
      // the skinned node's own transform is not applied, the joints place the mesh).
      glm::dmat4 mesh_world = world;
      if (node.skin >= 0) {
        mesh_world = glm::dmat4(1.0);
        note("skin", "skinned meshes are baked in their bind pose (joints and animations are ignored)");
      }
      std::vector<glm::dmat4> placements{mesh_world};
      const auto inst_it = node.extensions.find("EXT_mesh_gpu_instancing");
      if (inst_it != node.extensions.end()) {
        auto locals = instances(node_index, inst_it->second);
        if (!locals) return locals.error();
        placements.clear();
        for (const glm::dmat4& l : *locals) {
          placements.push_back(mesh_world * l);
          if (!finite(placements.back())) {
            return scene_error(path_, "node " + std::to_string(node_index) + " has a non-finite instance transform");
          }
        }
      }
      const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(node.mesh)];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        MeshInstance tmpl;
        tmpl.gltf_node = static_cast<std::uint32_t>(node_index);
        tmpl.gltf_mesh = static_cast<std::uint32_t>(node.mesh);
        tmpl.gltf_primitive = static_cast<std::uint32_t>(p);
        DecodedPrimitive dec;
        auto ok = decode(tmpl, mesh.primitives[p], dec);
        if (!ok) return ok.error();
        if (!*ok) continue;
        for (std::size_t k = 0; k < placements.size(); ++k) {
          MeshInstance inst = tmpl;
          inst.gltf_instance = static_cast<std::uint32_t>(k);
          inst.node_to_world = glm::mat4(placements[k]);
          auto placed = place(inst, dec, placements[k]);
          if (!placed) return placed.error();
          if (inst.indices.empty()) continue;
          triangles_ += inst.triangle_count();
          if (triangles_ > kMaxSceneTriangles) {
            return scene_error(path_, "the scene has more than " + std::to_string(kMaxSceneTriangles) +
                                          " triangles after instancing; split it or reduce EXT_mesh_gpu_instancing counts");
          }
          scene.meshes.push_back(std::move(inst));
        }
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

  /// The bytes of a bufferView (bounds-checked), EXT_meshopt_compression decoded on first use.
  Result<std::span<const unsigned char>> view_bytes(int bv_index, const std::string& name) {
    if (bv_index < 0 || static_cast<std::size_t>(bv_index) >= model_.bufferViews.size()) {
      return scene_error(path_, name + " has no valid bufferView (" + std::to_string(bv_index) + ")");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(bv_index)];
    const auto mo = bv.extensions.find("EXT_meshopt_compression");
    if (mo != bv.extensions.end()) {
      auto cached = meshopt_views_.find(bv_index);
      if (cached == meshopt_views_.end()) {
        auto decoded = meshopt(bv_index, bv, mo->second);
        if (!decoded) return decoded.error();
        cached = meshopt_views_.emplace(bv_index, std::move(*decoded)).first;
      }
      return std::span<const unsigned char>(cached->second);
    }
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model_.buffers.size()) {
      return scene_error(path_, name + ": bufferView " + std::to_string(bv_index) + " names missing buffer " +
                                    std::to_string(bv.buffer));
    }
    const tinygltf::Buffer& buf = model_.buffers[static_cast<std::size_t>(bv.buffer)];
    if (static_cast<std::uint64_t>(bv.byteOffset) + bv.byteLength > buf.data.size()) {
      return scene_error(path_, "bufferView " + std::to_string(bv_index) + " is out of range of buffer " +
                                    std::to_string(bv.buffer) + " (" + std::to_string(buf.data.size()) +
                                    " bytes; missing or short buffer?)");
    }
    return std::span<const unsigned char>(buf.data.data() + bv.byteOffset, bv.byteLength);
  }

  /// EXT_meshopt_compression: the decoded bytes of one bufferView (byteLength of it, zero-padded).
  Result<std::vector<unsigned char>> meshopt(int bv_index, const tinygltf::BufferView& bv, const tinygltf::Value& ext) {
    const std::string name = "bufferView " + std::to_string(bv_index) + " EXT_meshopt_compression";
    if (!ext.IsObject()) return scene_error(path_, name + " is not an object");
    const int buffer = value_index(ext, "buffer", -1);
    const double offset = value_number(ext, "byteOffset", 0.0);
    const double length = value_number(ext, "byteLength", -1.0), stride = value_number(ext, "byteStride", -1.0);
    const double count = value_number(ext, "count", -1.0);
    const std::string mode = ext.Has("mode") && ext.Get("mode").IsString() ? ext.Get("mode").Get<std::string>() : "";
    const std::string filter = ext.Has("filter") && ext.Get("filter").IsString() ? ext.Get("filter").Get<std::string>() : "NONE";
    if (buffer < 0 || static_cast<std::size_t>(buffer) >= model_.buffers.size()) {
      return scene_error(path_, name + " names buffer " + std::to_string(buffer) + ", which does not exist");
    }
    const tinygltf::Buffer& src = model_.buffers[static_cast<std::size_t>(buffer)];
    if (offset < 0 || length < 0 || offset + length > static_cast<double>(src.data.size())) {
      return scene_error(path_, name + ": byteOffset + byteLength is out of range of buffer " +
                                    std::to_string(buffer) + " (" + std::to_string(src.data.size()) +
                                    " bytes; missing or short buffer?)");
    }
    if (!(stride >= 1 && stride <= 256) || !(count >= 0) || count * stride > static_cast<double>(bv.byteLength) ||
        count * stride > static_cast<double>(std::size_t{1} << 31)) {
      return scene_error(path_, name + ": count x byteStride does not fit the bufferView's byteLength");
    }
    const auto n = static_cast<std::size_t>(count), size = static_cast<std::size_t>(stride);
    std::vector<unsigned char> out(bv.byteLength, 0);
    const unsigned char* in = src.data.data() + static_cast<std::size_t>(offset);
    const auto in_size = static_cast<std::size_t>(length);
    int rc = -1;
    if (mode == "ATTRIBUTES") {
      if (size % 4 != 0) return scene_error(path_, name + ": ATTRIBUTES byteStride must be a multiple of 4");
      rc = meshopt_decodeVertexBuffer(out.data(), n, size, in, in_size);
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (size != 2 && size != 4) return scene_error(path_, name + ": " + mode + " byteStride must be 2 or 4");
      if (mode == "TRIANGLES") {
        if (n % 3 != 0) return scene_error(path_, name + ": TRIANGLES count is not a multiple of 3");
        rc = meshopt_decodeIndexBuffer(out.data(), n, size, in, in_size);
      } else {
        rc = meshopt_decodeIndexSequence(out.data(), n, size, in, in_size);
      }
    } else {
      return scene_error(path_, name + " has unknown mode '" + mode +
                                    "' (supported: ATTRIBUTES, TRIANGLES, INDICES); re-export with gltfpack or without compression");
    }
    if (rc != 0) return scene_error(path_, name + ": the compressed data is corrupt (meshoptimizer error " + std::to_string(rc) + ")");
    if (filter == "OCTAHEDRAL") {
      if (mode != "ATTRIBUTES" || (size != 4 && size != 8)) return scene_error(path_, name + ": OCTAHEDRAL filter needs ATTRIBUTES with byteStride 4 or 8");
      meshopt_decodeFilterOct(out.data(), n, size);
    } else if (filter == "QUATERNION") {
      if (mode != "ATTRIBUTES" || size != 8) return scene_error(path_, name + ": QUATERNION filter needs ATTRIBUTES with byteStride 8");
      meshopt_decodeFilterQuat(out.data(), n, size);
    } else if (filter == "EXPONENTIAL") {
      if (mode != "ATTRIBUTES") return scene_error(path_, name + ": EXPONENTIAL filter needs ATTRIBUTES");
      meshopt_decodeFilterExp(out.data(), n, size);
    } else if (filter != "NONE") {
      return scene_error(path_, name + " has unknown filter '" + filter + "' (supported: NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL)");
    }
    return out;
  }

  Result<AccessorView> view(int accessor_index, const std::string& what, std::initializer_list<int> types) {
    if (accessor_index < 0 || static_cast<std::size_t>(accessor_index) >= model_.accessors.size()) {
      return scene_error(path_, what + " accessor " + std::to_string(accessor_index) + " does not exist");
    }
    const std::string name = what + " accessor " + std::to_string(accessor_index);
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(accessor_index)];
    AccessorView v;
    v.components = type_components(a.type);
    v.ctype = a.componentType;
    v.normalized = a.normalized;
    v.count = a.count;
    const int csize = component_size(a.componentType);
    if (v.components == 0 || csize == 0 || std::find(types.begin(), types.end(), a.type) == types.end()) {
      return scene_error(path_, name + " has an unsupported type or component type");
    }
    const std::size_t elem = static_cast<std::size_t>(v.components * csize);
    if (v.count == 0) return scene_error(path_, name + " is empty");
    if (a.bufferView >= 0) {
      auto bytes = view_bytes(a.bufferView, name);
      if (!bytes) return bytes.error();
      const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
      v.stride = bv.byteStride > 0 ? bv.byteStride : elem;
      if (v.stride < elem) return scene_error(path_, name + " has a byteStride smaller than its element");
      if (v.stride > (1u << 20) || v.count > (std::uint64_t{1} << 40) / v.stride) {
        return scene_error(path_, name + " has an impossible count or byteStride");
      }
      const std::uint64_t need = static_cast<std::uint64_t>(a.byteOffset) + v.stride * (v.count - 1) + elem;
      if (need > bytes->size()) {
        return scene_error(path_, name + " is out of range: needs " + std::to_string(need) + " bytes of bufferView " +
                                      std::to_string(a.bufferView) + ", which has " + std::to_string(bytes->size()));
      }
      v.data = bytes->data() + a.byteOffset;
    } else if (!a.sparse.isSparse) {
      return scene_error(path_, name + " has no bufferView and is not sparse");
    }
    if (!a.sparse.isSparse) return v;
    // Sparse: a dense copy (zeros without a bufferView) with the listed elements replaced.
    // Without a bufferView nothing in the file bounds the count: 2^22 elements at most then.
    if (!v.data && v.count > (std::size_t{1} << 22)) {
      return scene_error(path_, name + " is a sparse accessor of more than 2^22 elements without a bufferView");
    }
    auto dense = std::make_shared<std::vector<unsigned char>>(v.count * elem, 0);
    if (v.data) {
      for (std::size_t i = 0; i < v.count; ++i) std::memcpy(dense->data() + i * elem, v.data + i * v.stride, elem);
    }
    const auto& sp = a.sparse;
    if (sp.count < 1 || static_cast<std::size_t>(sp.count) > v.count) {
      return scene_error(path_, name + ": sparse count " + std::to_string(sp.count) + " is not in 1.." + std::to_string(v.count));
    }
    const auto k = static_cast<std::size_t>(sp.count);
    const int isize = sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                      : sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                      : sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                           : 0;
    if (isize == 0) return scene_error(path_, name + ": sparse indices have a non-unsigned component type");
    auto ib = view_bytes(sp.indices.bufferView, name + " sparse indices");
    if (!ib) return ib.error();
    auto vb = view_bytes(sp.values.bufferView, name + " sparse values");
    if (!vb) return vb.error();
    if (sp.indices.byteOffset < 0 || static_cast<std::uint64_t>(sp.indices.byteOffset) + k * static_cast<std::size_t>(isize) > ib->size() ||
        sp.values.byteOffset < 0 || static_cast<std::uint64_t>(sp.values.byteOffset) + k * elem > vb->size()) {
      return scene_error(path_, name + ": sparse indices or values are out of range of their bufferViews");
    }
    for (std::size_t j = 0; j < k; ++j) {
      const unsigned char* ip = ib->data() + sp.indices.byteOffset + j * static_cast<std::size_t>(isize);
      std::uint32_t idx = 0;
      if (isize == 1) idx = ip[0];
      if (isize == 2) {
        std::uint16_t s16;
        std::memcpy(&s16, ip, 2);
        idx = s16;
      }
      if (isize == 4) std::memcpy(&idx, ip, 4);
      if (idx >= v.count) return scene_error(path_, name + ": sparse index " + std::to_string(idx) + " is out of range");
      std::memcpy(dense->data() + idx * elem, vb->data() + sp.values.byteOffset + j * elem, elem);
    }
    v.owned = dense;
    v.data = dense->data();
    v.stride = elem;
    return v;
  }

  /// Attributes and faces of a Draco-compressed primitive (object space).
  Result<void> draco(const MeshInstance& inst, const tinygltf::Value& ext, DecodedPrimitive& out,
                     int albedo_set, int emissive_set) {
    const std::string name = where(inst) + " KHR_draco_mesh_compression";
    if (!ext.IsObject() || !ext.Get("bufferView").IsNumber() || !ext.Get("attributes").IsObject()) {
      return scene_error(path_, name + " lacks bufferView or attributes");
    }
    auto bytes = view_bytes(value_index(ext.Get("bufferView")), name);
    if (!bytes) return bytes.error();
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&db);
    if (!decoded.ok()) return scene_error(path_, name + ": Draco decoding failed: " + decoded.status().error_msg_string());
    std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    const tinygltf::Value& attrs = ext.Get("attributes");
    auto attribute = [&](const std::string& key) -> const draco::PointAttribute* {
      if (!attrs.Has(key) || value_index(attrs.Get(key)) < 0) return nullptr;
      return mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(value_index(attrs.Get(key))));
    };
    const draco::PointAttribute* pa = attribute("POSITION");
    if (!pa || pa->num_components() < 3) return scene_error(path_, name + " has no usable POSITION attribute");
    const draco::PointAttribute* na = attribute("NORMAL");
    if (na && na->num_components() < 3) na = nullptr;
    const draco::PointAttribute* ta = attribute("TEXCOORD_" + std::to_string(albedo_set));
    if (ta && ta->num_components() < 2) ta = nullptr;
    const draco::PointAttribute* ea = attribute("TEXCOORD_" + std::to_string(emissive_set));
    if (ea && ea->num_components() < 2) ea = nullptr;
    const std::size_t n = mesh->num_points();
    out.pos.resize(n);
    if (na) out.nrm.resize(n);
    if (ta) out.uvs.resize(n);
    if (ea) out.emissive_uvs.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const draco::PointIndex pi(static_cast<std::uint32_t>(i));
      float v[3] = {0, 0, 0};
      pa->ConvertValue<float, 3>(pa->mapped_index(pi), v);
      out.pos[i] = glm::dvec3(v[0], v[1], v[2]);
      if (na) {
        na->ConvertValue<float, 3>(na->mapped_index(pi), v);
        out.nrm[i] = glm::dvec3(v[0], v[1], v[2]);
      }
      float t[2] = {0, 0};
      if (ta) {
        ta->ConvertValue<float, 2>(ta->mapped_index(pi), t);
        out.uvs[i] = glm::vec2(t[0], t[1]);
      }
      if (ea) {
        ea->ConvertValue<float, 2>(ea->mapped_index(pi), t);
        out.emissive_uvs[i] = glm::vec2(t[0], t[1]);
      }
    }
    out.tris.resize(static_cast<std::size_t>(mesh->num_faces()) * 3);
    for (std::uint32_t f = 0; f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
      for (int k = 0; k < 3; ++k) out.tris[f * 3 + static_cast<std::uint32_t>(k)] = face[k].value();
    }
    return {};
  }

  /// TEXCOORD_set of a primitive (empty when it has none).
  Result<std::vector<glm::vec2>> texcoords(const MeshInstance& inst, const tinygltf::Primitive& prim, int set, std::size_t count) {
    std::vector<glm::vec2> uvs;
    const auto tit = prim.attributes.find("TEXCOORD_" + std::to_string(set));
    if (tit == prim.attributes.end()) return uvs;
    auto tv = view(tit->second, where(inst) + " TEXCOORD_" + std::to_string(set), {TINYGLTF_TYPE_VEC2});
    if (!tv) return tv.error();
    if (tv->count != count) return scene_error(path_, where(inst) + " TEXCOORD and POSITION counts differ");
    uvs.resize(tv->count);
    for (std::size_t i = 0; i < tv->count; ++i) {
      uvs[i] = glm::vec2(static_cast<float>(tv->component(i, 0)), static_cast<float>(tv->component(i, 1)));
    }
    return uvs;
  }

  static void transform_uvs(std::vector<glm::vec2>& uvs, const TextureRef& ref) {
    const auto& m = ref.m;
    for (glm::vec2& uv : uvs) {
      const double u = static_cast<double>(uv.x), v = static_cast<double>(uv.y);
      const double tu = m[0] * u + m[1] * v + m[2], tv = m[3] * u + m[4] * v + m[5];
      // Beyond 2^24 a float uv has no fraction left: any texel is as good (REPEAT wraps).
      uv = std::fabs(tu) < 1e30 && std::fabs(tv) < 1e30 ? glm::vec2(static_cast<float>(tu), static_cast<float>(tv)) : glm::vec2(0.0f);
    }
  }

  /// Decodes a primitive in object space. false: nothing to bake (points, lines).
  Result<bool> decode(const MeshInstance& inst, const tinygltf::Primitive& prim, DecodedPrimitive& out) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++summary_.point_line_primitives;
      note("points", "point and line primitives are ignored (they have no surface to light or occlude)");
      return false;
    }
    auto mat = material(inst, prim.material, out);
    if (!mat) return mat.error();
    if (!prim.targets.empty()) note("morph", "morph targets are ignored: meshes are baked in their base shape");
    std::vector<std::uint32_t> raw_indices;
    const auto draco_it = prim.extensions.find("KHR_draco_mesh_compression");
    if (draco_it != prim.extensions.end()) {
      if (mode != TINYGLTF_MODE_TRIANGLES) return scene_error(path_, where(inst) + ": Draco primitive is not TRIANGLES");
      auto ok = draco(inst, draco_it->second, out, out.material.albedo_texture.texcoord, out.material.emissive_texture.texcoord);
      if (!ok) return ok.error();
      raw_indices = std::move(out.tris);
      out.tris.clear();
    } else {
      const auto pit = prim.attributes.find("POSITION");
      if (pit == prim.attributes.end()) return scene_error(path_, where(inst) + " has no POSITION attribute");
      auto pv = view(pit->second, where(inst) + " POSITION", {TINYGLTF_TYPE_VEC3});
      if (!pv) return pv.error();
      out.pos.resize(pv->count);
      for (std::size_t i = 0; i < pv->count; ++i) out.pos[i] = {pv->component(i, 0), pv->component(i, 1), pv->component(i, 2)};
      const auto nit = prim.attributes.find("NORMAL");
      if (nit != prim.attributes.end()) {
        auto nv = view(nit->second, where(inst) + " NORMAL", {TINYGLTF_TYPE_VEC3});
        if (!nv) return nv.error();
        if (nv->count != pv->count) return scene_error(path_, where(inst) + " NORMAL and POSITION counts differ");
        out.nrm.resize(nv->count);
        for (std::size_t i = 0; i < nv->count; ++i) out.nrm[i] = {nv->component(i, 0), nv->component(i, 1), nv->component(i, 2)};
      }
      auto uvs = texcoords(inst, prim, out.material.albedo_texture.texcoord, pv->count);
      if (!uvs) return uvs.error();
      out.uvs = std::move(*uvs);
      if (out.emissive_texture >= 0) {
        auto euvs = texcoords(inst, prim, out.material.emissive_texture.texcoord, pv->count);
        if (!euvs) return euvs.error();
        out.emissive_uvs = std::move(*euvs);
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
        raw_indices.resize(out.pos.size());
        for (std::size_t i = 0; i < out.pos.size(); ++i) raw_indices[i] = static_cast<std::uint32_t>(i);
      }
    }
    if (out.albedo_texture < 0) out.uvs.clear();
    if (out.emissive_texture < 0) out.emissive_uvs.clear();
    transform_uvs(out.uvs, out.material.albedo_texture);
    transform_uvs(out.emissive_uvs, out.material.emissive_texture);
    for (std::size_t i = 0; i < raw_indices.size(); ++i) {
      if (raw_indices[i] >= out.pos.size()) {
        return scene_error(path_, where(inst) + ": index " + std::to_string(raw_indices[i]) + " at position " +
                                      std::to_string(i) + " is out of range (" + std::to_string(out.pos.size()) +
                                      " vertices)");
      }
    }
    // Triangle list from the primitive mode.
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (raw_indices.size() % 3 != 0) {
        return scene_error(path_, where(inst) + ": " + std::to_string(raw_indices.size()) + " indices is not a multiple of 3");
      }
      out.tris = std::move(raw_indices);
    } else if (raw_indices.size() >= 3) {
      for (std::size_t i = 2; i < raw_indices.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
          const bool odd = (i % 2) == 1;
          out.tris.insert(out.tris.end(), {raw_indices[i - 2], odd ? raw_indices[i] : raw_indices[i - 1],
                                           odd ? raw_indices[i - 1] : raw_indices[i]});
        } else {
          out.tris.insert(out.tris.end(), {raw_indices[0], raw_indices[i - 1], raw_indices[i]});
        }
      }
    }
    return true;
  }

  /// A decoded primitive placed by one world transform: world-space geometry, skipped
  /// (degenerate, non-finite) triangles counted, normals, material.
  Result<void> place(MeshInstance& inst, const DecodedPrimitive& dec, const glm::dmat4& world) {
    const glm::dmat3 linear(world);
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(linear) < 0.0;
    const std::size_t n = dec.pos.size();
    inst.positions.resize(n);
    std::vector<bool> bad(n, false);
    std::size_t first_good = n;
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 w = glm::dvec3(world * glm::dvec4(dec.pos[i], 1.0));
      bad[i] = !std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) ||
               std::fabs(w.x) > 3e38 || std::fabs(w.y) > 3e38 || std::fabs(w.z) > 3e38;
      if (!bad[i]) {
        inst.positions[i] = glm::vec3(w);
        if (first_good == n) first_good = i;
      }
    }
    // A non-finite vertex keeps its index (vertex records are per vertex) at a finite spot.
    for (std::size_t i = 0; i < n; ++i) {
      if (bad[i]) inst.positions[i] = first_good < n ? inst.positions[first_good] : glm::vec3(0.0f);
    }
    std::vector<std::uint32_t> kept;
    kept.reserve(dec.tris.size());
    const auto& tris = dec.tris;
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
      const std::uint32_t a = tris[t], b = tris[t + 1], c = tris[t + 2];
      if (bad[a] || bad[b] || bad[c]) {
        if (!options_.drop_degenerate_triangles) {
          return scene_error(path_, where(inst) + ": triangle " + std::to_string(t / 3) +
                                        " has a NaN or infinite POSITION (vertices " + std::to_string(a) + ", " +
                                        std::to_string(b) + ", " + std::to_string(c) + ")");
        }
        ++summary_.non_finite_triangles;
        continue;
      }
      // Degenerate triangles are checked in world space, where the tracer sees them.
      const glm::dvec3 pa(inst.positions[a]), pb(inst.positions[b]), pc(inst.positions[c]);
      const double area2 = glm::length(glm::cross(pb - pa, pc - pa));
      const double edge2 = std::max({glm::dot(pb - pa, pb - pa), glm::dot(pc - pa, pc - pa), glm::dot(pc - pb, pc - pb)});
      const bool degenerate = a == b || b == c || a == c || !(area2 > 1e-9 * edge2) || edge2 == 0.0 || !std::isfinite(area2);
      if (degenerate) {
        if (!options_.drop_degenerate_triangles) {
          return scene_error(path_, where(inst) + ": triangle " + std::to_string(t / 3) + " (vertices " + std::to_string(a) +
                                        ", " + std::to_string(b) + ", " + std::to_string(c) + ") is degenerate (zero area)");
        }
        ++summary_.degenerate_triangles;
        continue;
      }
      if (mirrored) {
        kept.insert(kept.end(), {a, c, b});
      } else {
        kept.insert(kept.end(), {a, b, c});
      }
    }
    inst.indices = std::move(kept);
    // Normals: from the file when usable, else area-weighted face normals.
    std::vector<glm::dvec3> face_n(n, glm::dvec3(0.0));
    for (std::size_t t = 0; t + 2 < inst.indices.size(); t += 3) {
      const glm::dvec3 pa(inst.positions[inst.indices[t]]), pb(inst.positions[inst.indices[t + 1]]),
          pc(inst.positions[inst.indices[t + 2]]);
      const glm::dvec3 fnrm = glm::cross(pb - pa, pc - pa);
      for (int k = 0; k < 3; ++k) face_n[inst.indices[t + static_cast<std::size_t>(k)]] += fnrm;
    }
    inst.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      glm::dvec3 nv = dec.nrm.empty() ? face_n[i] : normal_matrix * dec.nrm[i];
      double len = glm::length(nv);
      if (!(len > 1e-20) || !std::isfinite(len)) {
        nv = face_n[i];
        len = glm::length(nv);
      }
      inst.normals[i] = len > 1e-20 && std::isfinite(len) ? glm::vec3(nv / len) : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    const MaterialInfo& m = dec.material;
    inst.albedo_factor = m.albedo;
    inst.alpha_factor = m.alpha;
    inst.alpha_mode = m.alpha_mode;
    inst.alpha_cutoff = m.alpha_cutoff;
    inst.emissive_factor = m.emissive;
    inst.albedo_texture = dec.uvs.size() == n ? dec.albedo_texture : -1;
    inst.uvs = inst.albedo_texture >= 0 ? dec.uvs : std::vector<glm::vec2>{};
    inst.emissive_texture = dec.emissive_uvs.size() == n ? dec.emissive_texture : -1;
    inst.emissive_uvs = inst.emissive_texture >= 0 ? dec.emissive_uvs : std::vector<glm::vec2>{};
    return {};
  }

  Result<void> material(const MeshInstance& inst, int material_index, DecodedPrimitive& out) {
    if (material_index < 0) return {};
    if (static_cast<std::size_t>(material_index) >= model_.materials.size()) {
      return scene_error(path_, where(inst) + " uses material " + std::to_string(material_index) + ", which does not exist");
    }
    const tinygltf::Material& mat = model_.materials[static_cast<std::size_t>(material_index)];
    MaterialInfo& info = out.material;
    const auto& pbr = mat.pbrMetallicRoughness;
    std::array<double, 4> base{1, 1, 1, 1};
    for (std::size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k) base[k] = pbr.baseColorFactor[k];
    info.albedo_texture = texture_ref(pbr.baseColorTexture);
    // KHR_materials_pbrSpecularGlossiness: the diffuse colour is the albedo.
    const auto sg = mat.extensions.find("KHR_materials_pbrSpecularGlossiness");
    if (sg != mat.extensions.end() && sg->second.IsObject()) {
      for (int k = 0; k < 4; ++k) base[static_cast<std::size_t>(k)] = value_array(sg->second, "diffuseFactor", k, 1.0);
      info.albedo_texture = sg->second.Has("diffuseTexture") ? texture_ref(sg->second.Get("diffuseTexture")) : TextureRef{};
    }
    // KHR_materials_unlit: the base colour is the albedo too (nothing else to do).
    for (int k = 0; k < 3; ++k) {
      const double c = std::isfinite(base[static_cast<std::size_t>(k)]) ? base[static_cast<std::size_t>(k)] : 1.0;
      info.albedo[k] = static_cast<float>(std::clamp(c, 0.0, 1.0));
    }
    info.alpha = static_cast<float>(std::isfinite(base[3]) ? std::clamp(base[3], 0.0, 1.0) : 1.0);
    if (mat.alphaMode == "MASK") {
      info.alpha_mode = AlphaMode::kMask;
      info.alpha_cutoff = static_cast<float>(std::isfinite(mat.alphaCutoff) ? std::clamp(mat.alphaCutoff, 0.0, 2.0) : 0.5);
    } else if (mat.alphaMode == "BLEND") {
      info.alpha_mode = AlphaMode::kBlend;
    }
    // Emission: emissiveFactor x KHR_materials_emissive_strength.
    double strength = 1.0;
    const auto es = mat.extensions.find("KHR_materials_emissive_strength");
    if (es != mat.extensions.end()) strength = std::max(0.0, value_number(es->second, "emissiveStrength", 1.0));
    for (int k = 0; k < 3 && static_cast<std::size_t>(k) < mat.emissiveFactor.size(); ++k) {
      const double e = mat.emissiveFactor[static_cast<std::size_t>(k)];
      info.emissive[k] = static_cast<float>(std::isfinite(e) ? std::clamp(e, 0.0, 1.0) * std::min(strength, 1e30) : 0.0);
    }
    info.emissive_texture = texture_ref(mat.emissiveTexture);
    if (info.albedo_texture.texture >= 0) {
      auto t = texture(inst, info.albedo_texture.texture, "base colour texture");
      if (!t) return t.error();
      out.albedo_texture = *t;
    }
    if (info.emissive_texture.texture >= 0) {
      auto t = texture(inst, info.emissive_texture.texture, "emissiveTexture");
      if (!t) return t.error();
      out.emissive_texture = *t;
    }
    return {};
  }

  /// glTF texture `tex` decoded into Scene::textures (sRGB removed, alpha kept); its index there.
  Result<int> texture(const MeshInstance& inst, int tex, const std::string& role) {
    if (tex < 0 || static_cast<std::size_t>(tex) >= model_.textures.size()) {
      return scene_error(path_, where(inst) + ": " + role + " " + std::to_string(tex) + " does not exist");
    }
    const int source = model_.textures[static_cast<std::size_t>(tex)].source;
    if (source < 0 || static_cast<std::size_t>(source) >= model_.images.size()) {
      return scene_error(path_, "texture " + std::to_string(tex) + " has no valid image source (texture extensions such as "
                                "KHR_texture_basisu or EXT_texture_webp are not supported: add a PNG or JPEG source)");
    }
    auto cached = image_to_texture_.find(source);
    if (cached != image_to_texture_.end()) return cached->second;
    const tinygltf::Image& img = model_.images[static_cast<std::size_t>(source)];
    const std::string image_name = "image " + std::to_string(source);
    if (img.image.empty() && !img.uri.empty() && img.uri.rfind("data:", 0) != 0) {
      std::string tried = detail::percent_decode(img.uri);
      if (folder_) tried = (*folder_ / tried).lexically_normal().string();
      return scene_error(path_, image_name + " ('" + img.uri + "') could not be read: file not found or unreadable (tried " +
                                    tried + ")");
    }
    const int comps = img.component;
    const int bytes_per = img.bits == 16 ? 2 : 1;
    if (img.width <= 0 || img.height <= 0 || comps < 1 || comps > 4 ||
        img.image.size() < static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                               static_cast<std::size_t>(comps * bytes_per)) {
      return scene_error(path_, image_name + (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? "" : " ('" + img.uri + "')") +
                                    " could not be decoded (PNG and JPEG are supported)");
    }
    AlbedoTexture t;
    t.width = img.width;
    t.height = img.height;
    t.texels.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
    auto raw = [&](std::size_t texel, int c) {
      const std::size_t at = (texel * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)) * static_cast<std::size_t>(bytes_per);
      if (bytes_per == 2) {
        std::uint16_t s;
        std::memcpy(&s, img.image.data() + at, 2);
        return static_cast<float>(s) / 65535.0f;
      }
      return static_cast<float>(img.image[at]) / 255.0f;
    };
    // Colour textures are sRGB-encoded; the tracer works in linear light. Alpha is linear.
    auto channel = [&](std::size_t texel, int c) {
      const float v = raw(texel, c);
      return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
    };
    const bool has_alpha = comps == 2 || comps == 4;
    if (has_alpha) t.alpha.resize(t.texels.size());
    bool opaque = true;
    for (std::size_t i = 0; i < t.texels.size(); ++i) {
      if (comps >= 3) {
        t.texels[i] = glm::vec3(channel(i, 0), channel(i, 1), channel(i, 2));
      } else {
        t.texels[i] = glm::vec3(channel(i, 0));
      }
      if (has_alpha) {
        t.alpha[i] = raw(i, comps - 1);
        opaque = opaque && t.alpha[i] >= 1.0f;
      }
    }
    if (opaque) t.alpha.clear();
    const int id = static_cast<int>(textures_.size());
    textures_.push_back(std::move(t));
    image_to_texture_[source] = id;
    return id;
  }

  const std::string& path_;
  const tinygltf::Model& model_;
  LoadOptions options_;
  const std::filesystem::path* folder_;
  std::vector<AlbedoTexture> textures_;
  std::map<int, int> image_to_texture_;
  std::map<int, std::vector<unsigned char>> meshopt_views_;
  LoadSummary summary_;
  std::map<std::string, std::string> notes_;
  std::size_t triangles_ = 0;
};

}  // namespace

namespace detail {

Result<Scene> convert_model(const std::string& path, const tinygltf::Model& model, const LoadOptions& options,
                            const std::filesystem::path* folder) {
  return Loader(path, model, options, folder).run();
}

}  // namespace detail

}  // namespace overcast::baker
