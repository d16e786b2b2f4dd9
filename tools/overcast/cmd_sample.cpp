// overcast sample FILE.ovc --points PTS.csv [--no-occlusion] [--json]: baked irradiance at points.
// Each points line is x,y,z,nx,ny,nz (metres, any non-zero normal; an optional header, blank lines
// and # comments: the CSV rules of spec/interchange.md). Prints r,g,b per point (irradiance, spec/lighting.md units: a uniform sky of radiance
// L gives pi L on an open up-facing point), or a JSON array of [r,g,b]. Exit 0 ok, 2 bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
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
  runtime::WorldOptions wo;
  wo.worker_thread = false;  // a tool wants everything, now
  wo.atlas_blocks = 1;
  auto world = runtime::World::open(a.file, wo);
  if (!world) return fail("sample", world.error().message, world.error().code, Stage::kReading);
  runtime::World& w = **world;
  w.update_all();
  w.wait_idle();
  if (w.streaming().stats().load_failures != 0) {
    print_error("sample", a.file + ": some streaming cells could not be loaded");
    return kExitBadInput;
  }
  runtime::WeightOptions opt;
  opt.occlusion = !a.no_occlusion;
  // Surface points are looked up where the renderer lights static geometry: off the surface by
  // runtime::static_normal_bias of the layout (spec/lighting.md 9; World::static_irradiance), so
  // the probes behind a thin wall are farther than those in front of it. --at point queries the
  // point itself.
  const bool surface = a.at == "surface";
  // Points away from the level get the nearest probes' light, extrapolated: say so on stderr.
  // Away is more than one probe spacing outside every cell's box.
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (std::uint32_t c = 0; c < w.cell_count(); ++c) {
    const runtime::Residency::Cell rc = w.cell_residency(c);
    lo = glm::min(lo, rc.bounds_min);
    hi = glm::max(hi, rc.bounds_max);
  }
  const format::ProbeLayoutHeader& layout = w.layout();
  const float margin = std::max({layout.spacing[0], layout.spacing[1], layout.spacing[2], 0.0f});
  std::size_t outside = 0, farthest_row = 0;
  double farthest = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = static_cast<double>(runtime::distance_to_box(pts[i].p, lo, hi));
    if (d > static_cast<double>(margin)) {
      ++outside;
      if (d > farthest) {
        farthest = d;
        farthest_row = i;
      }
    }
  }
  if (outside > 0) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "%zu of %zu points lie more than %g m (a probe spacing) outside the level's cells; their light is "
                  "extrapolated from the nearest probes (farthest: point %zu, %.6g m away)",
                  outside, pts.size(), static_cast<double>(margin), farthest_row + 1, farthest);
    print_error("sample", std::string("warning: ") + line);
  }
  std::vector<glm::vec3> results;
  results.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto e = surface ? w.static_irradiance(pts[i].p, pts[i].n, opt) : w.irradiance(pts[i].p, pts[i].n, opt);
    if (!e) {
      return fail("sample", a.file + ": " + e.error().message + " (the file has no valid probes)",
                  e.error().code, Stage::kReading);
    }
    results.push_back(*e);
  }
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
