#include "tools_convert.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/version.hpp>

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;

constexpr std::uint32_t kQualityDirections = 64;
constexpr float kY00 = 0.282095f;

template <class T>
void permute(std::vector<T>& v, const std::vector<std::size_t>& order) {
  if (v.empty()) return;
  std::vector<T> out;
  out.reserve(v.size());
  for (std::size_t i : order) out.push_back(v[i]);
  v = std::move(out);
}

struct Accumulator {
  double sum = 0.0;
  double max = 0.0;
  std::uint64_t n = 0;
  void add(double e) {
    sum += e;
    max = std::max(max, e);
    ++n;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
};

RecordQuality occlusion_quality_rays(const InterchangeData& in, const std::vector<codec::OcclusionRecord>& enc,
                                     codec::OcclusionModel model) {
  Accumulator acc;
  for (std::size_t i = 0; i < in.probes.size(); ++i) {
    const auto fit = codec::decode_occlusion(enc[i], in.occlusion_max_distance);
    const auto& p = in.probes[i];
    for (std::size_t r = 0; r < p.ray_directions.size(); ++r) {
      acc.add(std::fabs(static_cast<double>(codec::occlusion_depth(fit, p.ray_directions[r], model) - p.ray_distances[r])));
    }
  }
  return {"occlusion", "|reconstructed depth - input hit distance| per ray, metres", enc.size(), acc.mean(), acc.max};
}

RecordQuality occlusion_quality_fits(const std::vector<codec::OcclusionFit>& fits,
                                     const std::vector<codec::OcclusionRecord>& enc, float max_distance,
                                     codec::OcclusionModel model) {
  Accumulator acc;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const auto dec = codec::decode_occlusion(enc[i], max_distance);
    for (std::uint32_t k = 0; k < kQualityDirections; ++k) {
      const glm::vec3 d = codec::sf_direction(k, kQualityDirections);
      acc.add(std::fabs(static_cast<double>(codec::occlusion_depth(dec, d, model) - codec::occlusion_depth(fits[i], d, model))));
    }
  }
  return {"occlusion", "|depth(decoded) - depth(authoring fit)| over 64 directions, metres", enc.size(), acc.mean(),
          acc.max};
}

RecordQuality vertex_quality(const std::vector<float>& authoring, const std::vector<codec::VertexLuminanceRecord>& enc) {
  Accumulator acc;
  for (std::size_t i = 0; i < enc.size(); ++i) {
    const auto dec = codec::decode_vertex_luminance(enc[i]);
    const double base = static_cast<double>(authoring[2 * i]), dir = static_cast<double>(authoring[2 * i + 1]);
    // Relative to the vertex's brightest response (base + directional), so dark vertices do
    // not dominate with meaningless relative errors.
    const double scale = std::max(std::fabs(base) + std::fabs(dir), 1e-6);
    acc.add(std::max(std::fabs(static_cast<double>(dec.base) - base), std::fabs(static_cast<double>(dec.directional) - dir)) / scale);
  }
  return {"vertex_luminance", "max(|base error|, |directional error|) / (base + directional)", enc.size(), acc.mean(),
          acc.max};
}

std::string metadata(const std::string& source_kind, const ConvertOptions& options) {
  nlohmann::json m;
  m["tool"] = std::string("overcast ") + kToolVersion;
  m["command"] = "convert";
  m["source"] = source_kind;
  m["dering"] = options.dering;
  return m.dump();
}

}  // namespace

RecordQuality sh_quality(const std::vector<codec::Sh3Rgb>& input, const std::vector<codec::ProbeShRecord>& encoded) {
  Accumulator acc;
  for (std::size_t i = 0; i < input.size(); ++i) {
    const auto dec = codec::decode_probe_sh(encoded[i]);
    const double mean_e = static_cast<double>(codec::kPi * codec::luminance(input[i].c[0]) * kY00);
    if (!(mean_e > 1e-9)) continue;  // black (or invalid, zeroed) probes have no relative error
    for (std::uint32_t k = 0; k < kQualityDirections; ++k) {
      const glm::vec3 n = codec::sf_direction(k, kQualityDirections);
      const glm::vec3 d = codec::sh3_irradiance(dec, n) - codec::sh3_irradiance(input[i], n);
      const double worst = std::max({std::fabs(static_cast<double>(d.x)), std::fabs(static_cast<double>(d.y)),
                                     std::fabs(static_cast<double>(d.z))});
      acc.add(worst / mean_e);
    }
  }
  return {"probe_sh", "|E decoded - E input| / mean E over 64 normals (largest channel)", encoded.size(), acc.mean(),
          acc.max};
}

format::Result<void> assign_probe_cells(format::BakeData& data, float cell_size) {
  if (!(cell_size > 0.0f) || !std::isfinite(cell_size)) {
    return Error{ErrorCode::kInvalidArgument, 0, "cell size must be a finite number of metres > 0"};
  }
  if (!data.meshes.empty()) {
    return Error{ErrorCode::kInvalidArgument, 0, "assign_probe_cells: data with meshes keeps its bake's cells"};
  }
  const std::size_t n = data.probes.size();
  glm::vec3 origin(std::numeric_limits<float>::max());
  for (const auto& p : data.probes) origin = glm::min(origin, glm::vec3(p.position[0], p.position[1], p.position[2]));
  if (n == 0) origin = glm::vec3(0.0f);
  using Coord = std::array<std::int32_t, 3>;
  std::vector<Coord> coord(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double c = std::floor((static_cast<double>(data.probes[i].position[k]) - static_cast<double>(origin[k])) / static_cast<double>(cell_size));
      if (c > 2.0e9) return Error{ErrorCode::kInvalidArgument, 0, "probes span more than 2^31 cells; use a larger cell size"};
      coord[i][static_cast<std::size_t>(k)] = static_cast<std::int32_t>(c);
    }
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto key = [&](std::size_t i) { return std::make_tuple(coord[i][2], coord[i][1], coord[i][0]); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  permute(data.probes, order);
  permute(data.probe_sh, order);
  permute(data.occlusion, order);
  permute(data.authoring_sh, order);
  permute(data.authoring_occlusion, order);
  std::vector<Coord> sorted;
  sorted.reserve(order.size());
  for (std::size_t i : order) sorted.push_back(coord[i]);

  data.cells.clear();
  data.streaming = format::StreamingIndexHeader{};
  data.streaming.cell_size = cell_size;
  for (int k = 0; k < 3; ++k) data.streaming.origin[k] = origin[k];
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = data.probes[i].position;
    if (data.cells.empty() || sorted[i] != sorted[i - 1]) {
      format::StreamingCell c;
      for (int k = 0; k < 3; ++k) {
        c.coord[k] = sorted[i][static_cast<std::size_t>(k)];
        c.bounds_min[k] = p[k];
        c.bounds_max[k] = p[k];
      }
      c.first_probe = static_cast<std::uint32_t>(i);
      data.cells.push_back(c);
    }
    auto& c = data.cells.back();
    ++c.probe_count;
    for (int k = 0; k < 3; ++k) {
      c.bounds_min[k] = std::min(c.bounds_min[k], p[k]);
      c.bounds_max[k] = std::max(c.bounds_max[k], p[k]);
    }
  }
  data.streaming.cell_count = static_cast<std::uint32_t>(data.cells.size());
  return {};
}

format::Result<format::BakeData> bake_from_interchange(const InterchangeData& in, const ConvertOptions& options,
                                                       std::vector<RecordQuality>& quality) {
  format::BakeData out;
  out.metadata_json = metadata("interchange", options);
  out.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  out.layout.occlusion_max_distance = in.has_rays() ? in.occlusion_max_distance : 0.0f;
  std::vector<codec::Sh3Rgb> input_sh;
  input_sh.reserve(in.probes.size());
  for (const auto& p : in.probes) {
    format::ProbePosition pos;
    for (int k = 0; k < 3; ++k) pos.position[k] = p.position[k];
    pos.flags = format::kProbeValid;
    out.probes.push_back(pos);
    const codec::Sh3Rgb sh = options.dering ? codec::sh3_dering(p.sh) : p.sh;
    input_sh.push_back(p.sh);
    out.probe_sh.push_back(codec::encode_probe_sh(sh));
    if (options.keep_authoring) out.authoring_sh.push_back(sh);
    if (in.has_rays()) {
      const auto fit = codec::fit_occlusion_for(p.ray_directions, p.ray_distances, in.occlusion_max_distance, options.occlusion_model);
      out.occlusion.push_back(codec::encode_occlusion(fit, in.occlusion_max_distance));
      if (options.keep_authoring) out.authoring_occlusion.push_back(fit);
    }
  }
  // Quality against the file's input (before deringing: the report shows what conversion changed).
  quality.push_back(sh_quality(input_sh, out.probe_sh));
  if (in.has_rays()) {
    out.occlusion_record_version = static_cast<std::uint32_t>(options.occlusion_model);
    quality.push_back(occlusion_quality_rays(in, out.occlusion, options.occlusion_model));
  }
  out.layout.probe_count = static_cast<std::uint32_t>(out.probes.size());
  if (auto r = assign_probe_cells(out, options.cell_size); !r) return r.error();
  return out;
}

format::Result<format::BakeData> reencode_authoring(const format::BakeData& in, const ConvertOptions& options,
                                                    std::vector<RecordQuality>& quality) {
  format::BakeData out = in;
  if (!in.authoring_sh.empty()) {
    if (in.authoring_sh.size() != in.probes.size()) {
      return Error{ErrorCode::kBadSectionContent, 0, "authoring SH holds " + std::to_string(in.authoring_sh.size()) +
                   " probes, the layout " + std::to_string(in.probes.size())};
    }
    std::vector<codec::Sh3Rgb> source = in.authoring_sh;
    out.probe_sh.clear();
    for (std::size_t i = 0; i < source.size(); ++i) {
      // Invalid (buried) probes keep their zero SH: the runtime never reads them.
      const codec::Sh3Rgb sh = options.dering ? codec::sh3_dering(source[i]) : source[i];
      out.probe_sh.push_back(codec::encode_probe_sh(sh));
    }
    quality.push_back(sh_quality(source, out.probe_sh));
  }
  if (!in.authoring_occlusion.empty()) {
    if (in.authoring_occlusion.size() != in.probes.size()) {
      return Error{ErrorCode::kBadSectionContent, 0, "authoring occlusion holds " +
                   std::to_string(in.authoring_occlusion.size()) + " fits, the layout " + std::to_string(in.probes.size())};
    }
    out.occlusion.clear();
    for (const auto& fit : in.authoring_occlusion) {
      out.occlusion.push_back(codec::encode_occlusion(fit, in.layout.occlusion_max_distance));
    }
    quality.push_back(occlusion_quality_fits(in.authoring_occlusion, out.occlusion, in.layout.occlusion_max_distance,
                                             codec::occlusion_model_of(in.occlusion_record_version)));
  }
  if (!in.authoring_vertex.empty()) {
    if (in.authoring_vertex.size() != 2 * in.vertices.size()) {
      return Error{ErrorCode::kBadSectionContent, 0, "authoring vertex data holds " +
                   std::to_string(in.authoring_vertex.size() / 2) + " vertices, the mesh table " +
                   std::to_string(in.vertices.size())};
    }
    for (std::size_t i = 0; i < in.vertices.size(); ++i) {
      out.vertices[i] = codec::encode_vertex_luminance({in.authoring_vertex[2 * i], in.authoring_vertex[2 * i + 1]});
    }
    quality.push_back(vertex_quality(in.authoring_vertex, out.vertices));
  }
  if (!options.keep_authoring) {
    out.authoring_sh.clear();
    out.authoring_occlusion.clear();
    out.authoring_vertex.clear();
  }
  return out;
}

nlohmann::json quality_json(const std::vector<RecordQuality>& quality) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& q : quality) {
    out.push_back({{"kind", q.kind}, {"metric", q.metric}, {"records", q.records}, {"mean", q.mean}, {"max", q.max}});
  }
  return out;
}

}  // namespace overcast::tools
