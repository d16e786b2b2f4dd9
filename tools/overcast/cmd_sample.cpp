// overcast sample FILE.ovc --points PTS.csv [--no-occlusion] [--json]: baked irradiance at points.
// Each points line is x,y,z,nx,ny,nz (metres, any non-zero normal; an optional header, blank lines
// and # comments: the CSV rules of spec/interchange.md). Prints r,g,b per point (irradiance, spec/lighting.md units: a uniform sky of radiance
// L gives pi L on an open up-facing point), or a JSON array of [r,g,b]. Exit 0 ok, 2 bad input.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/runtime/world.hpp>
#include "tools_points.hpp"

namespace overcast::cli {
namespace {

struct SampleArgs {
  std::string file;
  std::string points;
  bool no_occlusion = false;
  bool json = false;
  std::string at = "surface";
};

// Reads and parses the points file (tools_points.hpp); on error returns false with a message
// naming the file and line.
bool read_points(const std::string& path, std::vector<tools::SamplePoint>& out, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open the points file";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    error = path + ": read error";
    return false;
  }
  auto points = tools::parse_sample_points(text.str(), path);
  if (!points) {
    error = points.error().message;
    return false;
  }
  out = std::move(*points);
  return true;
}

int run_sample(const SampleArgs& a) {
  std::vector<tools::SamplePoint> pts;
  std::string err;
  if (!read_points(a.points, pts, err)) {
    print_error("sample", err);
    return kExitBadInput;
  }
  auto world = tools::open_sampling_world(a.file);
  if (!world) return fail("sample", world.error().message, world.error().code, Stage::kReading);
  const runtime::World& w = **world;
  // Surface points are looked up where the renderer lights static geometry: off the surface by
  // runtime::static_normal_bias of the layout (spec/lighting.md 9; World::static_irradiance), so
  // the probes behind a thin wall are farther than those in front of it. --at point queries the
  // point itself. Points away from the level get the nearest probes' light, extrapolated: said on
  // stderr.
  if (const auto warning = tools::extrapolation_warning(w, pts)) print_error("sample", "warning: " + *warning);
  auto sampled = tools::sample_irradiance(w, pts, a.at == "surface", !a.no_occlusion);
  if (!sampled) {
    return fail("sample", a.file + ": " + sampled.error().message + " (the file has no valid probes)",
                sampled.error().code, Stage::kReading);
  }
  const std::vector<glm::vec3>& results = *sampled;
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();  // the warnings stay on stderr: the array is the same shape always
    for (const auto& r : results) j.push_back({r.x, r.y, r.z});
    std::cout << j.dump() << '\n';
  } else {
    char buf[96];
    for (const auto& r : results) {
      std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g\n", double(r.x), double(r.y), double(r.z));
      std::cout << buf;
    }
  }
  std::cout.flush();
  if (!std::cout) {
    print_error("sample", "cannot write the output");
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void register_sample(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "sample",
                                 "Sample baked irradiance at points (r,g,b per line: linear irradiance, lux in overcast's units; pi x radiance under a uniform sky)", run_sample);
  sub->add_option("file", args->file, "the .ovc file")->required();
  sub->add_option("--points", args->points, "CSV file: x,y,z,nx,ny,nz per line (metres; any non-zero normal)")->required();
  sub->add_flag("--no-occlusion", args->no_occlusion, "disable the probe occlusion weights (for comparisons)");
  sub->add_option("--at", args->at,
                  "surface (default: look the probes up off the surface along n, as the renderer lights static "
                  "geometry) or point (at the point itself, as for a dynamic object)")
      ->capture_default_str()
      ->check(CLI::IsMember({"surface", "point"}));
  add_json_flag(*sub, args->json, "print a JSON array of [r,g,b]");
}

}  // namespace overcast::cli
