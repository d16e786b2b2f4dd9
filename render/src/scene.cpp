// Scene and request checks shared by both backends, and the feature switches' text form.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <cstdint>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include <overcast/render/constants_shading.hpp>
#include <overcast/render/renderer.hpp>

namespace overcast::render {

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
Error invalid(std::string message) { return Error{ErrorCode::kInvalidArgument, std::move(message)}; }
}  // namespace

Features Features::none() {
  Features f;
  f.masking = f.dominant = f.dering = f.occlusion = f.object_shadow = f.hybrid = f.cone_dominant = f.cone_direct = false;
  return f;
}

Result<Features> Features::parse(const std::string& text) {
  Features f;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool on = true;
    if (item[0] == '-' || item[0] == '+') {
      on = item[0] == '+';
      item = item.substr(1);
    }
    if (item == "all") {
      f = on ? Features{} : none();
    } else if (item == "none") {
      f = on ? none() : Features{};
    } else if (item == "masking") {
      f.masking = on;
    } else if (item == "dominant") {
      f.dominant = on;
    } else if (item == "dering") {
      f.dering = on;
    } else if (item == "occlusion") {
      f.occlusion = on;
    } else if (item == "object_shadow") {
      f.object_shadow = on;
    } else if (item == "hybrid") {
      f.hybrid = on;
    } else if (item == "cone") {
      f.cone_dominant = f.cone_direct = on;
    } else if (item == "cone_dominant") {
      f.cone_dominant = on;
    } else if (item == "cone_direct") {
      f.cone_direct = on;
    } else {
      return invalid("unknown feature '" + item +
                     "' (known: all, none, masking, dominant, dering, occlusion, object_shadow, hybrid, "
                     "cone, cone_dominant, cone_direct)");
    }
  }
  return f;
}

std::string Features::to_string() const {
  std::string s;
  auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += name;
  };
  add(masking, "masking");
  add(dominant, "dominant");
  add(dering, "dering");
  add(occlusion, "occlusion");
  add(object_shadow, "object_shadow");
  add(hybrid, "hybrid");
  add(cone_dominant, "cone_dominant");
  add(cone_direct, "cone_direct");
  return s.empty() ? "none" : s;
}

namespace {
Result<void> validate_block(const AtlasBlock& block, std::size_t index) {
  for (const codec::Sh3Rgb& corner : block)
    for (const glm::vec3& c : corner.c)
      if (!finite(c)) return invalid("atlas block " + std::to_string(index) + " is not finite");
  return {};
}
}  // namespace

SceneShape SceneShape::of(const Scene& scene) {
  SceneShape s;
  s.vertices.reserve(scene.meshes.size());
  for (const Mesh& m : scene.meshes) s.vertices.push_back(m.positions.size());
  s.boxes = scene.lighting.boxes.size();
  s.given_blocks = !scene.lighting.blocks.empty();
  s.probe_positions = scene.lighting.records.positions.data();
  s.probes = scene.lighting.records.positions.size();
  s.luminance_records = scene.luminance_records.data();
  s.luminance_record_count = scene.luminance_records.size();
  return s;
}

Result<void> validate_scene_update(const SceneShape& held, const Scene& scene, const SceneChanges& changes) {
  const std::string where = "update_scene: ";
  if (scene.meshes.size() != held.vertices.size())
    return invalid(where + std::to_string(scene.meshes.size()) + " meshes, the renderer holds " +
                   std::to_string(held.vertices.size()) + " (call set_scene)");
  if (scene.lighting.boxes.size() != held.boxes)
    return invalid(where + std::to_string(scene.lighting.boxes.size()) + " atlas boxes, the renderer holds " +
                   std::to_string(held.boxes) + " (call set_scene)");
  const ProbeRecords& r = scene.lighting.records;
  if (r.positions.data() != held.probe_positions || r.positions.size() != held.probes ||
      r.sh.size() != r.positions.size() || (!r.occlusion.empty() && r.occlusion.size() != r.positions.size()))
    return invalid(where + "the probe records are not the ones the renderer holds (call set_scene)");
  if (scene.luminance_records.size() != held.luminance_record_count ||
      (!scene.luminance_records.empty() && scene.luminance_records.data() != held.luminance_records))
    return invalid(where + "the luminance records are not the ones the renderer holds (call set_scene)");
  for (const RecordRange& lr : changes.luminance_ranges)
    if (lr.first > held.luminance_record_count || held.luminance_record_count - lr.first < lr.count)
      return invalid(where + "luminance range " + std::to_string(lr.first) + "+" + std::to_string(lr.count) +
                     " exceeds the " + std::to_string(held.luminance_record_count) + " luminance records");
  for (const ProbeRange& pr : changes.probe_ranges)
    if (pr.first > held.probes || held.probes - pr.first < pr.count)
      return invalid(where + "probe range " + std::to_string(pr.first) + "+" + std::to_string(pr.count) +
                     " exceeds the " + std::to_string(held.probes) + " probe records");
  for (std::uint32_t m : changes.moved_meshes) {
    if (m >= scene.meshes.size()) return invalid(where + "moved mesh " + std::to_string(m) + " does not exist");
    const Mesh& mesh = scene.meshes[m];
    if (mesh.positions.size() != held.vertices[m] || mesh.normals.size() != held.vertices[m])
      return invalid(where + "mesh " + std::to_string(m) + " has " + std::to_string(mesh.positions.size()) +
                     " vertices, the renderer holds " + std::to_string(held.vertices[m]) + " (call set_scene)");
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      if (!finite(mesh.positions[v]) || !finite(mesh.normals[v]))
        return invalid(where + "mesh " + std::to_string(m) + ": vertex " + std::to_string(v) + " is not finite");
  }
  for (std::uint32_t b : changes.boxes) {
    if (b >= held.boxes) return invalid(where + "atlas box " + std::to_string(b) + " does not exist");
    if (auto ok = validate_atlas_box(scene.lighting.boxes[b], b); !ok) return ok;
  }
  if (scene.lighting.blocks.empty() == held.given_blocks)
    return invalid(where + (held.given_blocks ? "the atlas blocks are gone" : "atlas blocks appeared") + " (call set_scene)");
  if (!scene.lighting.blocks.empty() && scene.lighting.blocks.size() != held.boxes)
    return invalid(where + std::to_string(scene.lighting.blocks.size()) + " atlas blocks for " + std::to_string(held.boxes) +
                   " boxes");
  for (std::uint32_t b : changes.blocks) {
    if (!held.given_blocks || b >= held.boxes) return invalid(where + "atlas block " + std::to_string(b) + " is not a given block");
    if (auto ok = validate_block(scene.lighting.blocks[b], b); !ok) return ok;
  }
  for (std::uint32_t m : changes.luminance_meshes) {
    if (m >= scene.meshes.size()) return invalid(where + "mesh " + std::to_string(m) + " does not exist");
    const Mesh& mesh = scene.meshes[m];
    if (mesh.luminance_first == Mesh::kNoRecords) continue;
    if (!mesh.vertex_luminance.empty())
      return invalid(where + "mesh " + std::to_string(m) + " has both decoded vertex luminance and records (use one)");
    const std::uint64_t n = scene.luminance_records.size();
    if (mesh.luminance_first > n || n - mesh.luminance_first < mesh.positions.size())
      return invalid(where + "mesh " + std::to_string(m) + ": luminance records " + std::to_string(mesh.luminance_first) +
                     ".." + std::to_string(mesh.luminance_first + mesh.positions.size()) + " exceed the " +
                     std::to_string(n) + " records given");
  }
  return {};
}

Result<void> validate_scene(const Scene& scene) {
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    const std::string where = "mesh " + std::to_string(m) + ": ";
    if (mesh.normals.size() != mesh.positions.size())
      return invalid(where + std::to_string(mesh.positions.size()) + " positions but " +
                     std::to_string(mesh.normals.size()) + " normals");
    if (!mesh.vertex_luminance.empty() && mesh.vertex_luminance.size() != mesh.positions.size())
      return invalid(where + "vertex luminance count " + std::to_string(mesh.vertex_luminance.size()) +
                     " is not the vertex count " + std::to_string(mesh.positions.size()));
    if (mesh.luminance_first != Mesh::kNoRecords) {
      if (!mesh.vertex_luminance.empty())
        return invalid(where + "has both decoded vertex luminance and records (use one)");
      const std::uint64_t n = scene.luminance_records.size();
      if (mesh.luminance_first > n || n - mesh.luminance_first < mesh.positions.size())
        return invalid(where + "luminance records " + std::to_string(mesh.luminance_first) + ".." +
                       std::to_string(mesh.luminance_first + mesh.positions.size()) + " exceed the " +
                       std::to_string(n) + " records given");
    }
    if (mesh.luminance_version != codec::kVertexLuminanceRecordVersion &&
        mesh.luminance_version != codec::kVertexLuminanceRecordVersionUnitCosine)
      return invalid(where + "luminance_version " + std::to_string(mesh.luminance_version) + " is not 1 or 2");
    if (mesh.indices.size() % 3 != 0)
      return invalid(where + "index count " + std::to_string(mesh.indices.size()) + " is not a multiple of 3");
    for (std::uint32_t i : mesh.indices)
      if (i >= mesh.positions.size())
        return invalid(where + "index " + std::to_string(i) + " out of range (" +
                       std::to_string(mesh.positions.size()) + " vertices)");
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      if (!finite(mesh.positions[v]) || !finite(mesh.normals[v]))
        return invalid(where + "vertex " + std::to_string(v) + " is not finite");
    for (const auto& l : mesh.vertex_luminance)
      if (!(l.base >= 0.0f && l.directional >= 0.0f && std::isfinite(l.base) && std::isfinite(l.directional)))
        return invalid(where + "vertex luminance must be finite and >= 0");
    if (mesh.per_pixel_probes && scene.lighting.records.positions.empty())
      return invalid(where + "per-pixel probe lighting needs the probe records (Lighting::records)");
    if (!mesh.per_pixel_probes && mesh.atlas_box >= scene.lighting.boxes.size())
      return invalid(where + "atlas box " + std::to_string(mesh.atlas_box) + " does not exist (" +
                     std::to_string(scene.lighting.boxes.size()) + " boxes)");
    if (!finite(mesh.albedo)) return invalid(where + "albedo is not finite");
    if (!finite(mesh.emission) || mesh.emission.x < 0.0f || mesh.emission.y < 0.0f || mesh.emission.z < 0.0f)
      return invalid(where + "emission must be finite and >= 0");
  }
  if (!scene.luminance_records.empty() && reinterpret_cast<std::uintptr_t>(scene.luminance_records.data()) % 4 != 0)
    return invalid("luminance records must be 4-byte aligned");
  if (!scene.luminance_mapping.empty() && !scene.luminance_records.empty()) {
    const auto lo = reinterpret_cast<std::uintptr_t>(scene.luminance_mapping.data());
    const auto rec = reinterpret_cast<std::uintptr_t>(scene.luminance_records.data());
    if (rec < lo || rec - lo > scene.luminance_mapping.size() ||
        scene.luminance_mapping.size() - (rec - lo) < scene.luminance_records.size_bytes())
      return invalid("luminance records are not inside luminance_mapping");
  }
  for (std::size_t b = 0; b < scene.lighting.boxes.size(); ++b)
    if (auto ok = validate_atlas_box(scene.lighting.boxes[b], b); !ok) return ok;
  if (!scene.lighting.blocks.empty() && scene.lighting.blocks.size() != scene.lighting.boxes.size())
    return invalid("atlas blocks: " + std::to_string(scene.lighting.blocks.size()) + " given for " +
                   std::to_string(scene.lighting.boxes.size()) + " boxes (give one per box, or none)");
  for (std::size_t b = 0; b < scene.lighting.blocks.size(); ++b)
    if (auto ok = validate_block(scene.lighting.blocks[b], b); !ok) return ok;
  const ProbeRecords& r = scene.lighting.records;
  if (r.sh.size() != r.positions.size() || (!r.occlusion.empty() && r.occlusion.size() != r.positions.size()))
    return invalid("probe records: " + std::to_string(r.positions.size()) + " positions, " +
                   std::to_string(r.sh.size()) + " SH records, " + std::to_string(r.occlusion.size()) +
                   " occlusion records (must match, occlusion may be empty)");
  if (!r.occlusion.empty() && !(r.occlusion_max_distance > 0.0f && std::isfinite(r.occlusion_max_distance)))
    return invalid("probe records: occlusion_max_distance must be > 0 with occlusion records");
  if (!(r.normal_bias >= 0.0f && std::isfinite(r.normal_bias)))
    return invalid("probe records: normal_bias must be finite and >= 0");
  for (std::size_t p = 0; p < r.positions.size(); ++p) {
    const auto& q = r.positions[p].position;
    if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])))
      return invalid("probe " + std::to_string(p) + " has a non-finite position");
  }

  const DirectLight& d = scene.lighting.direct;
  if (!finite(d.direction) || !finite(d.position) || !finite(d.irradiance))
    return invalid("direct light has non-finite values");
  if (d.kind == DirectLight::Kind::kDirectional && !(std::abs(glm::dot(d.direction, d.direction) - 1.0f) < 1e-3f))
    return invalid("directional light direction must be a unit vector");
  return {};
}

AtlasBox oriented_box(std::span<const glm::vec3> positions, const glm::mat4& node_to_world, float min_half) {
  // Gram-Schmidt in double on the linear part's columns; a column that vanishes (zero scale, or
  // dependent on the earlier ones) is replaced by the first world axis independent of those.
  std::array<glm::dvec3, 3> axes{};
  int have = 0;
  auto try_add = [&](glm::dvec3 v) {
    for (int k = 0; k < have; ++k) v -= glm::dot(v, axes[k]) * axes[k];
    const double len = glm::length(v);
    if (!(len > 1e-9) || !std::isfinite(len)) return false;
    axes[have++] = v / len;
    return true;
  };
  for (int c = 0; c < 3 && have < 3; ++c) {
    const glm::dvec3 col(node_to_world[c]);
    if (!try_add(col)) {
      for (int w = 0; w < 3; ++w) {
        glm::dvec3 e(0.0);
        e[w] = 1.0;
        if (try_add(e)) break;
      }
    }
  }
  AtlasBox box;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const glm::vec3& p : positions) {
    const glm::dvec3 q(p);
    for (int k = 0; k < 3; ++k) {
      const double t = glm::dot(q, axes[k]);
      lo[k] = std::min(lo[k], t);
      hi[k] = std::max(hi[k], t);
    }
  }
  if (positions.empty()) lo = hi = glm::dvec3(0.0);
  glm::dvec3 centre(0.0);
  for (int k = 0; k < 3; ++k) {
    box.axes[k] = glm::vec3(axes[k]);
    centre += 0.5 * (lo[k] + hi[k]) * axes[k];
    box.half_extent[k] = std::max(static_cast<float>(0.5 * (hi[k] - lo[k])), min_half);
  }
  box.center = glm::vec3(centre);
  return box;
}

Result<void> validate_atlas_box(const AtlasBox& box, std::size_t index) {
  if (!finite(box.center) || !(box.half_extent.x > 0.0f && box.half_extent.y > 0.0f && box.half_extent.z > 0.0f) ||
      !finite(box.half_extent))
    return invalid("atlas box " + std::to_string(index) + ": centre must be finite and half extents > 0");
  return {};
}

Result<void> validate_request(const RenderRequest& r) {
  if (r.width < 1 || r.height < 1 || r.width > 8192 || r.height > 8192)
    return invalid("image size " + std::to_string(r.width) + "x" + std::to_string(r.height) +
                   " out of range (1..8192 per side)");
  const Camera& c = r.camera;
  if (!finite(c.eye) || !finite(c.target) || !finite(c.up)) return invalid("camera has non-finite values");
  const glm::vec3 fwd = c.target - c.eye;
  if (glm::dot(fwd, fwd) < 1e-12f) return invalid("camera eye and target coincide");
  const glm::vec3 side = glm::cross(fwd, c.up);
  if (glm::dot(side, side) < 1e-12f * glm::dot(fwd, fwd)) return invalid("camera up is parallel to the view direction");
  if (!(c.fovy_degrees > 0.0f && c.fovy_degrees < 180.0f)) return invalid("fovy must be in (0, 180) degrees");
  if (!(c.z_near > 0.0f && c.z_far > c.z_near)) return invalid("need 0 < z_near < z_far");
  if (r.cone.steps < 1 || r.cone.steps > 64) return invalid("cone steps must be 1..64");
  if (!(r.cone.max_distance > kConeStartDistance) || !(r.cone.thickness > 0.0f) ||
      !(r.cone.dominant_tan_half_angle > 0.0f) || !(r.cone.direct_tan_half_angle > 0.0f))
    return invalid("cone parameters must be positive (max_distance above the start distance)");
  if (!(r.cone.dominant_max_tan_half_angle >= r.cone.dominant_tan_half_angle) ||
      !std::isfinite(r.cone.dominant_max_tan_half_angle))
    return invalid("cone dominant_max_tan_half_angle must be finite and at least dominant_tan_half_angle");
  return {};
}

}  // namespace overcast::render
