// glTF model -> Scene: node hierarchy, instancing, primitives decoded (accessors through
// gltf::AccessorReader, Draco in gltf_draco.cpp, materials in gltf_material.cpp) and placed in
// world space.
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

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#include <xxhash.h>

#include "gltf_lights.hpp"
#include "gltf_primitive.hpp"
#include "gltf_util.hpp"
#include "gltf_value.hpp"
#include <overcast/baker/scene.hpp>

namespace overcast::baker {

using detail::DecodedPrimitive;
using detail::MaterialInfo;
using detail::scene_error;
using detail::value_index;
using gltf::AccessorView;

namespace {

constexpr std::size_t kMaxSceneTriangles = std::size_t{1} << 28;

class Loader {
 public:
  Loader(const std::string& path, const tinygltf::Model& model, const LoadOptions& options,
         const std::filesystem::path* folder)
      : path_(path), model_(model), options_(options), reader_(path, model), materials_(path, model, folder) {}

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
    if (auto moved = find_moved_nodes(); !moved) return moved.error();
    if (auto graph = read_animation(scene.animation); !graph) return graph.error();
    std::vector<bool> on_path(model_.nodes.size(), false);
    for (int r : roots) {
      auto ok = visit(scene, r, glm::dmat4(1.0), on_path, false);
      if (!ok) return ok.error();
    }
    if (!scene.dynamic_meshes.empty()) {
      note("dynamic", std::to_string(scene.dynamic_meshes.size()) +
                          " meshes of dynamic nodes (animated, or extras.overcast.dynamic) are left out of the bake: "
                          "they are not occluders and get no vertex lighting; the runtime lights them through atlas blocks");
    }
    scene.textures = materials_.take_textures();
    summary_.notes.clear();
    for (const auto& [key, text] : notes_) summary_.notes.push_back(text);
    scene.load_summary = std::move(summary_);
    return scene;
  }

 private:
  void note(const std::string& key, const std::string& text) { notes_.emplace(key, text); }

  // spec/lighting.md 13: the nodes an animation channel moves (translation, rotation or scale;
  // morph weights move nothing), and the skins with such a joint.
  Result<void> find_moved_nodes() {
    moved_.assign(model_.nodes.size(), false);
    for (std::size_t a = 0; a < model_.animations.size(); ++a) {
      const auto& channels = model_.animations[a].channels;
      for (std::size_t c = 0; c < channels.size(); ++c) {
        const std::string& what = channels[c].target_path;
        if (what != "translation" && what != "rotation" && what != "scale") continue;
        const int n = channels[c].target_node;
        if (n < 0) continue;  // no node: an extension's target
        if (static_cast<std::size_t>(n) >= model_.nodes.size()) {
          return scene_error(path_, "animation " + std::to_string(a) + " channel " + std::to_string(c) +
                                        " targets node " + std::to_string(n) + ", which does not exist");
        }
        moved_[static_cast<std::size_t>(n)] = true;
      }
    }
    return {};
  }

  // The node graph (parents, rest transforms) and every T/R/S channel's keys, checked: times
  // finite and strictly increasing, one value per key (three for CUBICSPLINE), values finite.
  Result<void> read_animation(SceneAnimation& out) {
    out.nodes.assign(model_.nodes.size(), SceneNode{});
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      const tinygltf::Node& n = model_.nodes[i];
      SceneNode& sn = out.nodes[i];
      for (int c : n.children) {
        if (c >= 0 && static_cast<std::size_t>(c) < out.nodes.size()) out.nodes[static_cast<std::size_t>(c)].parent = static_cast<int>(i);
      }
      if (n.matrix.size() == 16) {
        sn.has_matrix = true;
        sn.matrix = glm::make_mat4(n.matrix.data());
      }
      if (n.translation.size() == 3) sn.translation = glm::make_vec3(n.translation.data());
      if (n.rotation.size() == 4) sn.rotation = glm::normalize(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
      if (n.scale.size() == 3) sn.scale = glm::make_vec3(n.scale.data());
    }
    for (std::size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& anim = model_.animations[a];
      for (std::size_t c = 0; c < anim.channels.size(); ++c) {
        const tinygltf::AnimationChannel& ch = anim.channels[c];
        AnimationChannel out_ch;
        if (ch.target_path == "translation") {
          out_ch.path = AnimationPath::kTranslation;
        } else if (ch.target_path == "rotation") {
          out_ch.path = AnimationPath::kRotation;
        } else if (ch.target_path == "scale") {
          out_ch.path = AnimationPath::kScale;
        } else {
          continue;  // weights (morph targets) move no node
        }
        if (ch.target_node < 0) continue;
        const std::string name = "animation " + std::to_string(a) + " channel " + std::to_string(c);
        if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= anim.samplers.size()) {
          return scene_error(path_, name + ": sampler " + std::to_string(ch.sampler) + " does not exist");
        }
        const tinygltf::AnimationSampler& smp = anim.samplers[static_cast<std::size_t>(ch.sampler)];
        if (smp.interpolation.empty() || smp.interpolation == "LINEAR") {
          out_ch.interpolation = Interpolation::kLinear;
        } else if (smp.interpolation == "STEP") {
          out_ch.interpolation = Interpolation::kStep;
        } else if (smp.interpolation == "CUBICSPLINE") {
          out_ch.interpolation = Interpolation::kCubicSpline;
        } else {
          return scene_error(path_, name + ": interpolation '" + smp.interpolation + "' is not LINEAR, STEP or CUBICSPLINE");
        }
        auto in = reader_.view(smp.input, name + " input", {TINYGLTF_TYPE_SCALAR});
        if (!in) return in.error();
        const bool rotation = out_ch.path == AnimationPath::kRotation;
        auto vals = reader_.view(smp.output, name + " output", {rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3});
        if (!vals) return vals.error();
        const std::size_t per_key = out_ch.interpolation == Interpolation::kCubicSpline ? 3 : 1;
        if (vals->count != in->count * per_key) {
          return scene_error(path_, name + ": " + std::to_string(vals->count) + " output values for " +
                                        std::to_string(in->count) + " keyframes (want " + std::to_string(per_key) + " per key)");
        }
        out_ch.node = static_cast<std::uint32_t>(ch.target_node);  // in range: find_moved_nodes checked it
        for (std::size_t k = 0; k < in->count; ++k) {
          const double t = in->component(k, 0);
          if (!std::isfinite(t) || (k > 0 && !(t > out_ch.times.back()))) {
            return scene_error(path_, name + ": keyframe times must be finite and strictly increasing (key " +
                                          std::to_string(k) + ")");
          }
          out_ch.times.push_back(t);
        }
        for (std::size_t k = 0; k < vals->count; ++k) {
          glm::dvec4 v(0.0);
          for (int e = 0; e < vals->components; ++e) v[e] = vals->component(k, e);
          if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || !std::isfinite(v.w)) {
            return scene_error(path_, name + ": output value " + std::to_string(k) + " is not finite");
          }
          out_ch.values.push_back(v);
        }
        out.duration = std::max(out.duration, out_ch.times.back());
        out.channels.push_back(std::move(out_ch));
      }
    }
    return {};
  }

  // Whether node `index` itself is dynamic: moved by an animation, or `extras.overcast.dynamic`
  // true. Anything but a boolean there is refused, naming the node.
  Result<bool> marked_dynamic(const tinygltf::Node& node, int index) const {
    bool dynamic = moved_[static_cast<std::size_t>(index)];
    if (!node.extras.IsObject() || !node.extras.Has("overcast")) return dynamic;
    const tinygltf::Value& ours = node.extras.Get("overcast");
    const std::string where = "node " + std::to_string(index) + (node.name.empty() ? "" : " (" + node.name + ")");
    if (!ours.IsObject()) return scene_error(path_, where + ": extras.overcast must be an object");
    if (ours.Has("dynamic")) {
      const tinygltf::Value& v = ours.Get("dynamic");
      if (!v.IsBool()) return scene_error(path_, where + ": extras.overcast.dynamic must be true or false");
      dynamic = dynamic || v.Get<bool>();
    }
    return dynamic;
  }

  // A skinned mesh follows its joints: it is dynamic when an animation moves any of them.
  bool skin_moved(int skin) const {
    if (skin < 0 || static_cast<std::size_t>(skin) >= model_.skins.size()) return false;
    for (int j : model_.skins[static_cast<std::size_t>(skin)].joints) {
      if (j >= 0 && static_cast<std::size_t>(j) < moved_.size() && moved_[static_cast<std::size_t>(j)]) return true;
    }
    return false;
  }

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
      auto v = reader_.view(value_index(attrs.Get(key)), name + " " + key, types);
      if (!v) return v.error();
      if (any && v->count != count) return scene_error(path_, name + ": attribute counts differ");
      count = v->count;
      any = true;
      out = *v;
      return {};
    };
    for (const auto& ok : {get("TRANSLATION", {TINYGLTF_TYPE_VEC3}, t), get("ROTATION", {TINYGLTF_TYPE_VEC4}, r),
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
                     bool dynamic_parent, int depth = 0) {
    if (depth > 256) return scene_error(path_, "node hierarchy is deeper than 256 levels");
    if (node_index < 0 || static_cast<std::size_t>(node_index) >= model_.nodes.size()) {
      return scene_error(path_, "node " + std::to_string(node_index) + " does not exist");
    }
    const auto ni = static_cast<std::size_t>(node_index);
    if (on_path[ni]) return scene_error(path_, "node " + std::to_string(node_index) + " is its own ancestor");
    const tinygltf::Node& node = model_.nodes[ni];
    auto marked = marked_dynamic(node, node_index);
    if (!marked) return marked.error();
    const bool dynamic = dynamic_parent || *marked;  // a moved node carries its subtree along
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
        note("skin", "skinned meshes are placed in their bind pose (one skinned to an animated joint is dynamic: not baked)");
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
          (dynamic || skin_moved(node.skin) ? scene.dynamic_meshes : scene.meshes).push_back(std::move(inst));
        }
      }
    }
    if (auto light = detail::node_light(path_, model_, node, node_index, world, scene.lights); !light) return light.error();
    on_path[ni] = true;
    for (int c : node.children) {
      auto ok = visit(scene, c, world, on_path, dynamic, depth + 1);
      if (!ok) return ok.error();
    }
    on_path[ni] = false;
    return {};
  }

  std::string where(const MeshInstance& inst) const {
    return "mesh " + std::to_string(inst.gltf_mesh) + " primitive " + std::to_string(inst.gltf_primitive);
  }

  /// TEXCOORD_set of a primitive (empty when it has none).
  Result<std::vector<glm::vec2>> texcoords(const MeshInstance& inst, const tinygltf::Primitive& prim, int set, std::size_t count) {
    std::vector<glm::vec2> uvs;
    const auto tit = prim.attributes.find("TEXCOORD_" + std::to_string(set));
    if (tit == prim.attributes.end()) return uvs;
    auto tv = reader_.view(tit->second, where(inst) + " TEXCOORD_" + std::to_string(set), {TINYGLTF_TYPE_VEC2});
    if (!tv) return tv.error();
    if (tv->count != count) return scene_error(path_, where(inst) + " TEXCOORD and POSITION counts differ");
    uvs.resize(tv->count);
    for (std::size_t i = 0; i < tv->count; ++i) {
      uvs[i] = glm::vec2(static_cast<float>(tv->component(i, 0)), static_cast<float>(tv->component(i, 1)));
    }
    return uvs;
  }

  /// Decodes a primitive in object space. false: nothing to bake (points, lines).
  Result<bool> decode(const MeshInstance& inst, const tinygltf::Primitive& prim, DecodedPrimitive& out) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++summary_.point_line_primitives;
      note("points", "point and line primitives are ignored (they have no surface to light or occlude)");
      return false;
    }
    auto mat = materials_.material(where(inst), prim.material, out);
    if (!mat) return mat.error();
    if (!prim.targets.empty()) note("morph", "morph targets are ignored: meshes are baked in their base shape");
    std::vector<std::uint32_t> raw_indices;
    const auto draco_it = prim.extensions.find("KHR_draco_mesh_compression");
    if (draco_it != prim.extensions.end()) {
      if (mode != TINYGLTF_MODE_TRIANGLES) return scene_error(path_, where(inst) + ": Draco primitive is not TRIANGLES");
      auto ok = detail::decode_draco(path_, reader_, where(inst), draco_it->second, out, out.material.albedo_texture.texcoord, out.material.emissive_texture.texcoord);
      if (!ok) return ok.error();
      raw_indices = std::move(out.tris);
      out.tris.clear();
    } else {
      const auto pit = prim.attributes.find("POSITION");
      if (pit == prim.attributes.end()) return scene_error(path_, where(inst) + " has no POSITION attribute");
      auto pv = reader_.view(pit->second, where(inst) + " POSITION", {TINYGLTF_TYPE_VEC3});
      if (!pv) return pv.error();
      out.pos.resize(pv->count);
      for (std::size_t i = 0; i < pv->count; ++i) out.pos[i] = {pv->component(i, 0), pv->component(i, 1), pv->component(i, 2)};
      const auto nit = prim.attributes.find("NORMAL");
      if (nit != prim.attributes.end()) {
        auto nv = reader_.view(nit->second, where(inst) + " NORMAL", {TINYGLTF_TYPE_VEC3});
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
        auto iv = reader_.view(prim.indices, where(inst) + " indices", {TINYGLTF_TYPE_SCALAR});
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
    detail::transform_uvs(out.uvs, out.material.albedo_texture);
    detail::transform_uvs(out.emissive_uvs, out.material.emissive_texture);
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
    // Normals: from the file when usable (a zero or non-finite one: the area-weighted face
    // normals there), and flat without NORMAL (unwelded below).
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
    if (dec.nrm.empty()) unweld_flat(inst);
    return {};
  }

  /// glTF 2.0 (3.7.2.1): a primitive without NORMAL is shaded with flat normals. Each triangle
  /// gets 3 vertices of its own with its face normal (vertex lighting is per vertex, so a corner
  /// shared by faces turned apart needs one per face); source_vertices says where each came from.
  static void unweld_flat(MeshInstance& inst) {
    const std::size_t corners = inst.indices.size();
    std::vector<glm::vec3> positions(corners), normals(corners);
    std::vector<glm::vec2> uvs(inst.uvs.empty() ? 0 : corners), emissive_uvs(inst.emissive_uvs.empty() ? 0 : corners);
    std::vector<std::uint32_t> source(corners);
    for (std::size_t t = 0; t + 2 < corners; t += 3) {
      const glm::dvec3 pa(inst.positions[inst.indices[t]]), pb(inst.positions[inst.indices[t + 1]]),
          pc(inst.positions[inst.indices[t + 2]]);
      const glm::dvec3 face = glm::cross(pb - pa, pc - pa);  // non-zero: degenerate triangles are gone
      const glm::vec3 flat(face / glm::length(face));
      for (std::size_t k = t; k < t + 3; ++k) {
        const std::uint32_t v = inst.indices[k];
        positions[k] = inst.positions[v];
        normals[k] = flat;
        if (!uvs.empty()) uvs[k] = inst.uvs[v];
        if (!emissive_uvs.empty()) emissive_uvs[k] = inst.emissive_uvs[v];
        source[k] = v;
        inst.indices[k] = static_cast<std::uint32_t>(k);
      }
    }
    inst.positions = std::move(positions);
    inst.normals = std::move(normals);
    inst.uvs = std::move(uvs);
    inst.emissive_uvs = std::move(emissive_uvs);
    inst.source_vertices = std::move(source);
  }

  const std::string& path_;
  const tinygltf::Model& model_;
  LoadOptions options_;
  gltf::AccessorReader reader_;
  detail::Materials materials_;
  LoadSummary summary_;
  std::map<std::string, std::string> notes_;
  std::vector<bool> moved_;  // per node: an animation channel moves it (find_moved_nodes)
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
