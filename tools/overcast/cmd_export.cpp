// overcast export FILE.ovc --scene SCENE.gltf -o OUT.glb: the scene with its baked lighting, for
// any glTF viewer. Every primitive that has a vertex luminance stream in the bake gets
//   COLOR_0              linear RGB, the hybrid vertex irradiance (4-byte luminance x probe
//                        chroma, runtime::shade_hybrid) as exit radiance of a white surface
//                        (E / pi), tonemapped x / (1 + x) into [0, 1] so viewers show it as is;
//   _OVERCAST_LUMINANCE  VEC2 float: the decoded base and directional luminance (HDR, raw; the
//                        meaning of record version 2: base + directional is the baked irradiance);
//   extras.overcast      {"COLOR_0": "tonemapped", "lighting": "vertex" | "probes",
//                        "vertex_record_version": N}: what `convert` needs to read them back.
// The probe chroma and, for version-1 records, the direction are looked up where the renderer
// looks for static geometry. A mesh the bake lights with the probes (container 1.1 mesh_lighting = probes) gets the probe
// irradiance at each vertex instead, looked up where the renderer looks for static geometry
// (runtime::World::static_sample: p + runtime::static_normal_bias(layout) n).
// A mesh placed by several nodes is duplicated per node (each placement has its own lighting).
#include <tiny_gltf.h>

#include <glm/glm.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "scene_instances.hpp"
#include "tools_points.hpp"
#include <overcast/baker/gltf_accessor.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/render/shading_model.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::cli {
namespace {

struct ExportArgs {
  std::string file, scene, output;
  bool json = false, any_scene = false;
};

constexpr const char* kCmd = "export";

int fail(int code, const std::string& m) {
  print_error(kCmd, m);
  return code;
}

// Appends floats to buffer 0 (the GLB binary chunk) as a VEC2 or VEC3 accessor; its index.
/// A float VEC2, VEC3 or VEC4 accessor (`components` 2..4) over a new buffer view of `values`.
int add_float_accessor(tinygltf::Model& model, const std::vector<float>& values, int components) {
  const int view = baker::gltf::append_buffer_view(model, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  const int type = components == 2 ? TINYGLTF_TYPE_VEC2 : (components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4);
  return baker::gltf::add_accessor(model, view, TINYGLTF_COMPONENT_TYPE_FLOAT, type,
                                   values.size() / static_cast<std::size_t>(components));
}

/// A primitive without NORMAL was loaded flat (glTF 2.0 3.7.2.1), each triangle with vertices of
/// its own (`mesh.source_vertices`), and its lighting is per those vertices: it is written again
/// that way, non-indexed, with the flat normals. Exported vertex j is mesh vertex order[j]
/// (triangles in the file's own winding: the loader turned mirrored ones). POSITION comes from
/// the mesh (back to the node's space), TEXCOORD_n and COLOR_n (n > 0) are copied per vertex as
/// float; other attributes (tangents, joints, weights) and morph targets are left out. Returns
/// the number of attributes left out.
std::size_t write_flat(tinygltf::Model& model, const std::string& path, tinygltf::Primitive& prim,
                       const baker::MeshInstance& mesh, std::vector<std::uint32_t>& order) {
  baker::gltf::AccessorReader reader(path, model);
  const glm::dmat4 to_node = glm::inverse(glm::dmat4(mesh.node_to_world));
  const bool mirrored = glm::determinant(glm::dmat3(mesh.node_to_world)) < 0.0;
  const std::size_t n = mesh.positions.size();
  order.resize(n);
  for (std::size_t j = 0; j < n; ++j) order[j] = static_cast<std::uint32_t>(mirrored && j % 3 != 0 ? (j % 3 == 1 ? j + 1 : j - 1) : j);
  std::vector<float> pos(3 * n), nrm(3 * n);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());  // POSITION's min/max
  for (std::size_t j = 0; j < n; ++j) {
    const glm::vec3 p(to_node * glm::dvec4(glm::dvec3(mesh.positions[order[j]]), 1.0));
    for (int k = 0; k < 3; ++k) pos[3 * j + static_cast<std::size_t>(k)] = p[k];
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  for (std::size_t t = 0; t + 2 < n; t += 3) {
    const glm::dvec3 a(pos[3 * t], pos[3 * t + 1], pos[3 * t + 2]), b(pos[3 * t + 3], pos[3 * t + 4], pos[3 * t + 5]),
        c(pos[3 * t + 6], pos[3 * t + 7], pos[3 * t + 8]);
    const glm::dvec3 f = glm::cross(b - a, c - a);
    const double len = glm::length(f);
    const glm::vec3 flat = len > 0.0 && std::isfinite(len) ? glm::vec3(f / len) : glm::vec3(0.0f, 1.0f, 0.0f);
    for (std::size_t k = 3 * t; k < 3 * t + 9; k += 3) {
      nrm[k] = flat.x;
      nrm[k + 1] = flat.y;
      nrm[k + 2] = flat.z;
    }
  }
  // Every copy is read before the first accessor is added (adding one grows the buffer the views point into).
  struct Copy {
    std::string name;
    std::size_t comps = 0;
    std::vector<float> values;
  };
  std::vector<Copy> copies;
  std::size_t dropped = prim.targets.empty() ? 0 : 1;
  for (const auto& [name, index] : prim.attributes) {
    if (name == "POSITION" || name == "NORMAL" || name == "COLOR_0" || name == "_OVERCAST_LUMINANCE") continue;
    if (!name.starts_with("TEXCOORD_") && !name.starts_with("COLOR_")) {
      ++dropped;
      continue;
    }
    auto view = reader.view(index, name, {TINYGLTF_TYPE_VEC2, TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
    if (!view || view->components < 2 || view->components > 4) {
      ++dropped;
      continue;
    }
    Copy c{name, static_cast<std::size_t>(view->components), {}};
    c.values.resize(c.comps * n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t src = mesh.source_vertices[order[j]];
      for (std::size_t k = 0; k < c.comps; ++k) {
        c.values[c.comps * j + k] = src < view->count ? static_cast<float>(view->component(src, static_cast<int>(k))) : 0.0f;
      }
    }
    copies.push_back(std::move(c));
  }
  std::map<std::string, int> attributes;
  for (const Copy& c : copies) attributes[c.name] = add_float_accessor(model, c.values, static_cast<int>(c.comps));
  attributes["POSITION"] = add_float_accessor(model, pos, 3);
  auto& acc = model.accessors[static_cast<std::size_t>(attributes["POSITION"])];
  acc.minValues = {lo.x, lo.y, lo.z};
  acc.maxValues = {hi.x, hi.y, hi.z};
  attributes["NORMAL"] = add_float_accessor(model, nrm, 3);
  prim.attributes = std::move(attributes);
  prim.indices = -1;
  prim.targets.clear();
  prim.extensions.erase("KHR_draco_mesh_compression");
  return dropped;
}

int run_export(const ExportArgs& a) {
  if (a.output.size() < 4 || (a.output.substr(a.output.size() - 4) != ".glb" && a.output.substr(a.output.size() - 4) != ".GLB")) {
    return fail(kExitBadInput, "-o '" + a.output + "' must end in .glb");
  }
  auto container = format::Container::open(a.file);
  if (!container) return fail(exit_code(container.error().code, Stage::kReading), a.file + ": " + error_text(container.error()));
  auto bake = format::view_lighting(*container);  // checked, not copied
  if (!bake) return fail(exit_code(bake.error().code, Stage::kReading), a.file + ": " + error_text(bake.error()));
  if (bake->meshes.empty()) return fail(kExitBadInput, a.file + ": the bake has no vertex lighting to export");

  // World-space vertices as the baker saw them, for the probe lookups.
  auto scene = baker::load_gltf(a.scene, {.drop_degenerate_triangles = true});
  if (!scene) return fail(exit_code(scene.error().code, Stage::kReading), error_text(scene.error()));
  if (const int code = accept_scene(kCmd, bake->metadata_json, a.file, a.scene, scene->source_hash, a.any_scene); code != kExitOk) {
    return code;
  }
  const tools::SceneInstances instances(*scene);

  // The file itself, kept intact apart from the added attributes.
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = a.scene.size() >= 4 && (a.scene.substr(a.scene.size() - 4) == ".glb" || a.scene.substr(a.scene.size() - 4) == ".GLB");
  const bool loaded = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, a.scene)
                             : loader.LoadASCIIFromFile(&model, &err, &warn, a.scene);
  if (!loaded) return fail(kExitBadInput, a.scene + ": " + err);
  if (model.buffers.empty()) return fail(kExitBadInput, a.scene + ": no buffers");

  runtime::WorldOptions wo;
  wo.worker_thread = false;
  auto world = runtime::World::from_memory(container->bytes(), wo);  // the same mapping
  if (!world) return fail(exit_code(world.error().code, Stage::kReading), a.file + ": " + world.error().message);
  (*world)->update_all();
  (*world)->wait_idle();

  std::map<int, int> node_uses;
  for (const auto& n : model.nodes) {
    if (n.mesh >= 0) ++node_uses[n.mesh];
  }
  std::size_t exported = 0, vertices = 0, fallback = 0, probe_lit = 0, flat = 0, left_out = 0;
  for (std::size_t mi = 0; mi < bake->meshes.size(); ++mi) {
    const format::MeshEntry& entry = bake->meshes[mi];
    // An EXT_mesh_gpu_instancing node has one primitive for all its instances: the file can carry
    // one instance's lighting, instance 0's.
    if (entry.gltf_instance > 0) continue;
    const bool by_probes = format::mesh_lighting_of(*bake, mi) == format::MeshLighting::kProbes;
    probe_lit += by_probes;
    if (entry.gltf_node >= model.nodes.size()) {
      return fail(kExitBadInput, a.scene + ": the bake names node " + std::to_string(entry.gltf_node) +
                                     ", the scene has " + std::to_string(model.nodes.size()) + " (is it the baked scene?)");
    }
    auto& node = model.nodes[entry.gltf_node];
    if (node.mesh != static_cast<int>(entry.gltf_mesh) && node.mesh < 0) {
      return fail(kExitBadInput, a.scene + ": node " + std::to_string(entry.gltf_node) + " has no mesh");
    }
    const baker::MeshInstance* inst = instances.find(entry);
    if (inst == nullptr || entry.gltf_mesh >= model.meshes.size() || entry.gltf_primitive >= model.meshes[entry.gltf_mesh].primitives.size()) {
      return fail(kExitBadInput, a.scene + ": node " + std::to_string(entry.gltf_node) + " mesh " +
                                     std::to_string(entry.gltf_mesh) + " primitive " + std::to_string(entry.gltf_primitive) +
                                     " does not match the bake (is it the baked scene?)");
    }
    // A mesh used by several nodes gets its own copy for this node (once).
    if (node_uses[node.mesh] > 1 && node.mesh == static_cast<int>(entry.gltf_mesh)) {
      model.meshes.push_back(model.meshes[entry.gltf_mesh]);
      --node_uses[node.mesh];
      node.mesh = static_cast<int>(model.meshes.size() - 1);
      node_uses[node.mesh] = 1;
    }
    auto& prim = model.meshes[static_cast<std::size_t>(node.mesh)].primitives[entry.gltf_primitive];
    // Mesh vertex of exported vertex j: itself, or (a flat primitive, written again) order[j].
    std::vector<std::uint32_t> order;
    if (!inst->source_vertices.empty()) {
      left_out += write_flat(model, a.scene, prim, *inst, order);
      ++flat;
    } else {
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end() || model.accessors[static_cast<std::size_t>(pos_it->second)].count != entry.vertex_count) {
        return fail(kExitBadInput, a.scene + ": primitive vertex count differs from the bake's stream");
      }
    }
    std::vector<float> color, lum;
    color.reserve(3 * static_cast<std::size_t>(entry.vertex_count));
    lum.reserve(2 * static_cast<std::size_t>(entry.vertex_count));
    for (std::uint32_t j = 0; j < entry.vertex_count; ++j) {
      const std::uint32_t v = order.empty() ? j : order[j];
      const auto record = bake->vertices[entry.first_vertex + v];
      const auto l = codec::decode_vertex_luminance(record);
      const glm::vec3 p = inst->positions[v], n = inst->normals[v];
      bool no_probe = false;
      const glm::vec3 e = tools::static_vertex_irradiance(**world, record, bake->vertex_record_version, p, n, by_probes, no_probe);
      fallback += no_probe;
      for (int k = 0; k < 3; ++k) {
        const float x = std::isfinite(e[k]) ? std::max(e[k], 0.0f) / codec::kPi : 0.0f;
        color.push_back(x / (1.0f + x));
      }
      lum.push_back(l.base);
      lum.push_back(l.directional);
    }
    prim.attributes["COLOR_0"] = add_float_accessor(model, color, 3);
    prim.attributes["_OVERCAST_LUMINANCE"] = add_float_accessor(model, lum, 2);
    // What the attributes hold, so that `convert` reads them back as they were written
    // (spec/interchange.md, glTF vertex lighting): the primitive's other extras are kept.
    tinygltf::Value::Object mark;
    mark["COLOR_0"] = tinygltf::Value(std::string("tonemapped"));
    mark["lighting"] = tinygltf::Value(std::string(by_probes ? "probes" : "vertex"));
    mark["vertex_record_version"] = tinygltf::Value(static_cast<int>(bake->vertex_record_version));
    tinygltf::Value::Object extras;
    if (prim.extras.IsObject()) extras = prim.extras.Get<tinygltf::Value::Object>();
    extras["overcast"] = tinygltf::Value(std::move(mark));
    prim.extras = tinygltf::Value(std::move(extras));
    ++exported;
    vertices += entry.vertex_count;
  }
  model.buffers[0].uri.clear();  // the GLB binary chunk
  model.buffers[0].name = model.buffers[0].name.empty() ? "overcast" : model.buffers[0].name;
  model.asset.generator = "overcast export";

  std::ostringstream glb;
  if (!loader.WriteGltfSceneToStream(&model, glb, false, true)) return fail(kExitFailure, a.output + ": cannot serialize");
  const std::string bytes = glb.str();
  if (auto w = format::write_file_atomic(a.output, std::as_bytes(std::span(bytes.data(), bytes.size()))); !w) {
    return fail(exit_code(w.error().code, Stage::kWriting), a.output + ": " + error_text(w.error()));
  }
  if (a.json) {
    nlohmann::json j = {{"output", a.output}, {"primitives", exported}, {"vertices", vertices},
                        {"vertices_without_probes", fallback}, {"probe_lit_primitives", probe_lit},
                        {"flat_primitives", flat}, {"attributes_left_out", left_out},
                        {"bytes", bytes.size()}};
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("%s: %zu primitives, %zu vertices with COLOR_0 and _OVERCAST_LUMINANCE (%s)\n", a.output.c_str(), exported,
                vertices, std::to_string(bytes.size()).append(" bytes").c_str());
    if (fallback) std::printf("note: %zu vertices had no resident probe nearby (white chroma)\n", fallback);
    if (probe_lit) std::printf("note: %zu primitives are lit by the probes (the bake's mesh_lighting)\n", probe_lit);
    if (flat) {
      std::printf("note: %zu primitives without NORMAL written flat (a triangle's own vertices and its normal, as loaded)%s\n",
                  flat, left_out ? (", " + std::to_string(left_out) + " attributes or morph target sets left out").c_str() : "");
    }
  }
  return kExitOk;
}

}  // namespace

void register_export(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "export",
                                 "Export a scene with its baked vertex lighting as .glb", run_export);
  sub->add_option("file", args->file, "The .ovc bake")->required();
  sub->add_option("--scene", args->scene, "The glTF scene the bake was made from")->required();
  add_any_scene_flag(*sub, args->any_scene);
  sub->add_option("-o,--output", args->output, "OUT.glb, written atomically")->required();
  add_json_flag(*sub, args->json, "Print a JSON report");
  exit_codes_footer(*sub, "2 also for a --scene other than the one the level was baked from (unless --any-scene)");
}

}  // namespace overcast::cli
