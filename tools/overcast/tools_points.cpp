#include "tools_points.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/csv.hpp>
#include <overcast/runtime/lighting.hpp>

namespace overcast::tools {
namespace {

std::string_view trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

std::string trimmed_number(float v) { return std::string(trim(std::to_string(v))); }

}  // namespace

format::Result<std::vector<SamplePoint>> parse_sample_points(std::string_view text, const std::string& name) {
  // spec/interchange.md, "CSV rules": an optional header, then x,y,z,nx,ny,nz per line.
  format::CsvReader reader(text, name);
  if (auto h = reader.read_header(format::CsvHeaderRule::kOptional); !h) return h.error();
  std::vector<SamplePoint> out;
  format::CsvRecord rec;
  while (reader.next(rec)) {
    float v[6];
    if (auto r = format::csv_floats(reader, rec, v, "x,y,z,nx,ny,nz"); !r) return r.error();
    const auto point = sample_point(glm::vec3(v[0], v[1], v[2]), glm::vec3(v[3], v[4], v[5]));
    if (!point) {
      return reader.error_at(rec, "the normal (" + trimmed_number(v[3]) + ", " + trimmed_number(v[4]) + ", " +
                             trimmed_number(v[5]) + ") has zero length");
    }
    out.push_back(*point);
  }
  return out;
}

std::optional<SamplePoint> sample_point(const glm::vec3& p, const glm::vec3& n) {
  // In double: the squares of finite floats cannot overflow there, so any finite direction
  // normalizes, (1e30, 0, 0) included.
  const glm::dvec3 d(n);
  const double len = glm::length(d);
  if (!(len > 1e-12) || !std::isfinite(len)) return std::nullopt;
  return SamplePoint{p, glm::vec3(d / len)};
}

namespace {
runtime::WorldOptions sampling_options() {
  runtime::WorldOptions wo;
  wo.worker_thread = false;  // a tool wants everything, now
  wo.atlas_blocks = 1;
  return wo;
}

// Every cell loaded now; `name` names the file in the error.
runtime::Result<std::unique_ptr<runtime::World>> loaded(runtime::Result<std::unique_ptr<runtime::World>> world,
                                                        const std::string& name) {
  if (!world) return world.error();
  runtime::World& w = **world;
  w.update_all();
  w.wait_idle();
  if (w.streaming().stats().load_failures != 0) {
    return runtime::Error{runtime::Errc::kLoadFailed, name + ": some streaming cells could not be loaded"};
  }
  return world;
}
}  // namespace

runtime::Result<std::unique_ptr<runtime::World>> open_sampling_world(const std::string& file) {
  return loaded(runtime::World::open(file, sampling_options()), file);
}

runtime::Result<std::unique_ptr<runtime::World>> open_sampling_world(std::span<const std::byte> mapping,
                                                                     const std::string& name) {
  return loaded(runtime::World::from_memory(mapping, sampling_options()), name);
}

runtime::Result<std::vector<glm::vec3>> sample_irradiance(const runtime::World& world, const std::vector<SamplePoint>& points,
                                                         bool at_surface, bool occlusion) {
  runtime::WeightOptions opt;
  opt.occlusion = occlusion;
  std::vector<glm::vec3> out;
  out.reserve(points.size());
  for (const SamplePoint& p : points) {
    auto e = at_surface ? world.static_irradiance(p.p, p.n, opt) : world.irradiance(p.p, p.n, opt);
    if (!e) return e.error();
    out.push_back(*e);
  }
  return out;
}

glm::vec3 static_vertex_irradiance(const runtime::World& world, codec::VertexLuminanceRecord record,
                                   std::uint32_t record_version, const glm::vec3& p, const glm::vec3& n, bool by_probes,
                                   bool& fallback) {
  fallback = false;
  auto sample = world.static_sample(p, n);
  if (sample && by_probes) return runtime::irradiance(sample->radiance, n);
  if (sample) return runtime::shade_hybrid(record, record_version, n, sample->radiance);
  fallback = true;  // no probe nearby: white chroma, full cosine
  const codec::VertexLuminance l = codec::decode_vertex_luminance(record);
  return glm::vec3(l.base + l.directional);
}

std::optional<std::string> extrapolation_warning(const runtime::World& world, const std::vector<SamplePoint>& points) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (std::uint32_t c = 0; c < world.cell_count(); ++c) {
    const runtime::Residency::Cell rc = world.cell_residency(c);
    lo = glm::min(lo, rc.bounds_min);
    hi = glm::max(hi, rc.bounds_max);
  }
  const format::ProbeLayoutHeader& layout = world.layout();
  const float margin = std::max({layout.spacing[0], layout.spacing[1], layout.spacing[2], 0.0f});
  std::size_t outside = 0, farthest_row = 0;
  double farthest = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = static_cast<double>(runtime::distance_to_box(points[i].p, lo, hi));
    if (d > static_cast<double>(margin)) {
      ++outside;
      if (d > farthest) {
        farthest = d;
        farthest_row = i;
      }
    }
  }
  if (outside == 0) return std::nullopt;
  char line[256];
  std::snprintf(line, sizeof line,
                "%zu of %zu points lie more than %g m (a probe spacing) outside the level's cells; their light is "
                "extrapolated from the nearest probes (farthest: point %zu, %.6g m away)",
                outside, points.size(), static_cast<double>(margin), farthest_row + 1, farthest);
  return std::string(line);
}

}  // namespace overcast::tools
