// The --json fields of a bake's report, shared by `bake` and `merge` (a merged file is the bake).
#pragma once

#include <nlohmann/json.hpp>

#include <overcast/baker/bake.hpp>

namespace overcast::cli {

/// Writes the report's counts (probes ... rays_traced) into j, in this order.
inline void put_bake_report(nlohmann::ordered_json& j, const baker::BakeReport& r) {
  j["probes"] = r.probes;
  j["invalid_probes"] = r.invalid_probes;
  j["moved_probes"] = r.moved_probes;
  j["refined_probes"] = r.refined_probes;
  j["refined_vertices"] = r.refined_vertices;
  j["vertices"] = r.vertices;
  j["meshes"] = r.meshes;
  j["meshes_lit_by_probes"] = r.meshes_lit_by_probes;
  j["mesh_test_points"] = r.mesh_test_points;
  j["light_sources"] = r.light_sources;
  j["punctual_lights"] = r.punctual_lights;
  j["emissive_meshes"] = r.emissive_meshes;
  j["mesh_vertex_miss"] = r.mesh_vertex_miss;  // per scene mesh: share of tested area missed; -1: not tested
  j["rays_traced"] = r.rays_traced;
}

}  // namespace overcast::cli
