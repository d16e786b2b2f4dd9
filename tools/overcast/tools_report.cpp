#include "tools_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <glm/trigonometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include "tools_budget.hpp"
#include "tools_svg.hpp"
#include <nlohmann/json.hpp>
#include <overcast/format/json_depth.hpp>

namespace overcast::tools {
namespace {

std::string num(double v) { return svg_number(v); }

std::string hex_colour(const std::array<std::uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

std::array<std::uint8_t, 3> mix(const std::array<double, 3>& a, const std::array<double, 3>& b, double t) {
  std::array<std::uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k)
    out[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(
        std::clamp(a[static_cast<std::size_t>(k)] + (b[static_cast<std::size_t>(k)] - a[static_cast<std::size_t>(k)]) * t, 0.0, 255.0)));
  return out;
}

// Cells: white to blue by bytes.
constexpr std::array<double, 3> kCellLow{246, 248, 251}, kCellHigh{120, 164, 214};
// Probe kinds: valid, moved, invalid (#2ca02c, #ff7f0e, #d62728).
constexpr std::array<std::array<double, 3>, 3> kProbeKindRgb{{{44, 160, 44}, {255, 127, 14}, {214, 39, 40}}};

bool is_valid(std::uint32_t flags) { return (flags & 1u) != 0; }
bool is_moved(std::uint32_t flags) { return (flags & 2u) != 0; }

}  // namespace

std::string base64(std::span<const std::byte> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = std::to_integer<std::uint32_t>(bytes[i]) << 16 | std::to_integer<std::uint32_t>(bytes[i + 1]) << 8 |
                            std::to_integer<std::uint32_t>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::to_integer<std::uint32_t>(bytes[i]) << 16;
    if (rest == 2) v |= std::to_integer<std::uint32_t>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += rest == 2 ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

TopViewCounts count_probes(const TopView& view) {
  TopViewCounts c;
  for (const auto& p : view.probes) {
    if (!is_valid(p.flags)) {
      ++c.invalid;
    } else if (is_moved(p.flags)) {
      ++c.moved;
    } else {
      ++c.valid;
    }
  }
  return c;
}

std::string render_top_view_svg(const TopView& view) {
  constexpr double kPlot = 560.0, kMargin = 20.0, kLegend = 96.0;
  const double vx0 = static_cast<double>(view.x0), vz0 = static_cast<double>(view.z0);
  const double dx = std::max(static_cast<double>(view.x1) - vx0, 1e-3);
  const double dz = std::max(static_cast<double>(view.z1) - vz0, 1e-3);
  const double s = kPlot / std::max(dx, dz);
  const double w = dx * s + 2 * kMargin, h = dz * s + 2 * kMargin;
  const double width = std::max(w, 420.0), height = h + kLegend;
  auto px = [&](float x) { return kMargin + (static_cast<double>(x) - vx0) * s; };
  auto pz = [&](float z) { return kMargin + (static_cast<double>(z) - vz0) * s; };
  auto len = [&](float a, float b) { return static_cast<double>(b - a) * s; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"topview\" width=\"" << num(width) << "\" height=\""
    << num(height) << "\" viewBox=\"0 0 " << num(width) << ' ' << num(height) << "\" role=\"img\">\n";
  o << "<title>" << xml_escape(view.title) << "</title>\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << num(width) << "\" height=\"" << num(height) << "\" fill=\"white\"/>\n";
  std::uint64_t max_bytes = 0;
  for (const auto& c : view.cells) max_bytes = std::max(max_bytes, c.bytes);
  o << "<g class=\"cells\" stroke=\"#9aa7b8\" stroke-width=\"0.5\">\n";
  for (const auto& c : view.cells) {
    const double t = max_bytes ? static_cast<double>(c.bytes) / static_cast<double>(max_bytes) : 0.0;
    o << "<rect x=\"" << num(px(c.x0)) << "\" y=\"" << num(pz(c.z0)) << "\" width=\"" << num(len(c.x0, c.x1))
      << "\" height=\"" << num(len(c.z0, c.z1)) << "\" fill=\"" << hex_colour(mix(kCellLow, kCellHigh, t))
      << "\"><title>" << xml_escape(format_bytes(c.bytes)) << "</title></rect>\n";
  }
  o << "</g>\n<g class=\"meshes\" fill=\"none\" stroke=\"#555\" stroke-width=\"0.75\" stroke-opacity=\"0.6\">\n";
  for (const auto& m : view.meshes) {
    o << "<rect x=\"" << num(px(m.x0)) << "\" y=\"" << num(pz(m.z0)) << "\" width=\"" << num(std::max(len(m.x0, m.x1), 0.5))
      << "\" height=\"" << num(std::max(len(m.z0, m.z1), 0.5)) << "\"/>\n";
  }
  o << "</g>\n";
  // Probes: a top view stacks every probe above one spot, so nothing is drawn over anything: one
  // dot per spot (a bin of the dot's size), coloured by the mix of valid, moved and invalid probes
  // above it, its counts in its tooltip.
  const double r = std::clamp(kPlot / std::sqrt(static_cast<double>(std::max<std::size_t>(view.probes.size(), 1))) * 0.18, 1.2, 4.0);
  struct Spot {
    double x = 0, y = 0;
    std::uint32_t n[3] = {0, 0, 0};
  };
  std::map<std::pair<long long, long long>, Spot> spots;
  for (const auto& p : view.probes) {
    const double x = px(p.x), y = pz(p.z);
    Spot& spot = spots[{std::llround(std::floor(x / (2.0 * r))), std::llround(std::floor(y / (2.0 * r)))}];
    const std::uint32_t total = spot.n[0] + spot.n[1] + spot.n[2];
    spot.x = (spot.x * total + x) / (total + 1);  // the mean position of the spot's probes
    spot.y = (spot.y * total + y) / (total + 1);
    ++spot.n[!is_valid(p.flags) ? 2 : is_moved(p.flags) ? 1 : 0];
  }
  o << "<g class=\"probes\">\n";
  for (const auto& [key, spot] : spots) {
    const double total = static_cast<double>(spot.n[0] + spot.n[1] + spot.n[2]);
    std::array<double, 3> rgb{0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) rgb[c] += kProbeKindRgb[k][c] * spot.n[k] / total;
    }
    o << "<circle cx=\"" << num(spot.x) << "\" cy=\"" << num(spot.y) << "\" r=\"" << num(r) << "\" fill=\""
      << hex_colour(mix(rgb, rgb, 0.0)) << "\"><title>valid " << spot.n[0] << ", moved " << spot.n[1] << ", invalid "
      << spot.n[2] << "</title></circle>\n";
  }
  o << "</g>\n";
  o << "<g class=\"marks\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">\n";
  for (std::size_t i = 0; i < view.marks.size(); ++i) {
    const double x = px(view.marks[i].x), y = pz(view.marks[i].z);
    o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"8\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>"
      << "<text x=\"" << num(x) << "\" y=\"" << num(y + 4) << "\">" << (i + 1) << "</text>\n";
  }
  o << "</g>\n";
  // Legend: probe kinds with their counts, the cell shading from 0 to the largest column.
  const TopViewCounts n = count_probes(view);
  const double ly = h + 18;
  o << "<g class=\"legend\" font-family=\"sans-serif\" font-size=\"12\">\n";
  const std::string kinds[3] = {"valid " + std::to_string(n.valid), "moved " + std::to_string(n.moved),
                                "invalid " + std::to_string(n.invalid)};
  for (int k = 0; k < 3; ++k) {
    const double x = kMargin + 170.0 * k;
    o << "<circle cx=\"" << num(x + 5) << "\" cy=\"" << num(ly - 4) << "\" r=\"5\" fill=\""
      << hex_colour(mix(kProbeKindRgb[k], kProbeKindRgb[k], 0.0)) << "\"/>"
      << "<text x=\"" << num(x + 14) << "\" y=\"" << num(ly) << "\">probes " << kinds[k] << "</text>\n";
  }
  const double gy = ly + 22;
  o << "<defs><linearGradient id=\"overcast-cell-scale\" x1=\"0\" x2=\"1\" y1=\"0\" y2=\"0\">"
    << "<stop offset=\"0\" stop-color=\"" << hex_colour(mix(kCellLow, kCellHigh, 0.0)) << "\"/>"
    << "<stop offset=\"1\" stop-color=\"" << hex_colour(mix(kCellLow, kCellHigh, 1.0)) << "\"/></linearGradient></defs>\n";
  o << "<text x=\"" << num(kMargin) << "\" y=\"" << num(gy + 11) << "\">streaming cell bytes</text>\n";
  o << "<rect x=\"" << num(kMargin + 140) << "\" y=\"" << num(gy) << "\" width=\"200\" height=\"14\" "
    << "fill=\"url(#overcast-cell-scale)\" stroke=\"#9aa7b8\"/>\n";
  o << "<text x=\"" << num(kMargin + 140) << "\" y=\"" << num(gy + 28) << "\">0</text>"
    << "<text x=\"" << num(kMargin + 340) << "\" y=\"" << num(gy + 28) << "\" text-anchor=\"end\">"
    << xml_escape(format_bytes(max_bytes)) << "</text>\n";
  o << "<text x=\"" << num(kMargin) << "\" y=\"" << num(gy + 48) << "\" fill=\"#555\">x to the right, z down; "
    << num(dx) << " m x " << num(dz) << " m; a dot: the probes above a spot, by kind</text>\n";
  o << "</g>\n</svg>\n";
  return o.str();
}

std::array<std::uint8_t, 3> heat_colour(double t) {
  static constexpr std::array<std::array<double, 3>, 5> kStops{{{20, 24, 82}, {31, 104, 160}, {38, 168, 140}, {245, 220, 60}, {205, 32, 32}}};
  if (!(t > 0.0)) return mix(kStops[0], kStops[0], 0.0);
  if (t >= 1.0) return mix(kStops[4], kStops[4], 0.0);
  const double f = t * 4.0;
  const auto i = static_cast<std::size_t>(std::floor(f));
  return mix(kStops[i], kStops[i + 1], f - static_cast<double>(i));
}

std::string heat_scale_svg(double max_relative) {
  constexpr double kW = 320.0, kX = 10.0;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"heatscale\" width=\"" << num(kW + 2 * kX + 40)
    << "\" height=\"44\" role=\"img\"><title>relative error colour scale</title>\n<defs><linearGradient "
       "id=\"overcast-heat-scale\" x1=\"0\" x2=\"1\" y1=\"0\" y2=\"0\">";
  for (int k = 0; k <= 8; ++k) {
    o << "<stop offset=\"" << num(k / 8.0) << "\" stop-color=\"" << hex_colour(heat_colour(k / 8.0)) << "\"/>";
  }
  o << "</linearGradient></defs>\n<rect x=\"" << num(kX) << "\" y=\"4\" width=\"" << num(kW)
    << "\" height=\"14\" fill=\"url(#overcast-heat-scale)\"/>\n<g font-family=\"sans-serif\" font-size=\"11\" "
       "text-anchor=\"middle\">";
  for (int k = 0; k <= 4; ++k) {
    const double x = kX + kW * k / 4.0;
    char label[32];
    std::snprintf(label, sizeof label, "%s%.0f%%", k == 4 ? "\xE2\x89\xA5" : "", 100.0 * max_relative * k / 4.0);
    o << "<line x1=\"" << num(x) << "\" x2=\"" << num(x) << "\" y1=\"18\" y2=\"23\" stroke=\"black\"/><text x=\""
      << num(x) << "\" y=\"36\">" << label << "</text>";
  }
  o << "</g></svg>\n";
  return o.str();
}

BlockError block_error(const ImageView& ours, const ImageView& reference, std::uint32_t block, double floor) {
  BlockError e;
  e.block = std::max(block, 1u);
  e.columns = (ours.width + e.block - 1) / e.block;
  e.rows = (ours.height + e.block - 1) / e.block;
  e.relative.assign(static_cast<std::size_t>(e.columns) * e.rows, -1.0);
  for (std::uint32_t r = 0; r < e.rows; ++r) {
    for (std::uint32_t c = 0; c < e.columns; ++c) {
      double so = 0.0, sr = 0.0;
      std::uint64_t n = 0;
      for (std::uint32_t y = r * e.block; y < std::min((r + 1) * e.block, ours.height); ++y) {
        for (std::uint32_t x = c * e.block; x < std::min((c + 1) * e.block, ours.width); ++x) {
          const std::size_t i = (static_cast<std::size_t>(y) * ours.width + x) * 4;
          if (!(ours.rgba[i + 3] > 0.0f && reference.rgba[i + 3] > 0.0f)) continue;
          const double lo = luminance709(&ours.rgba[i]), lr = luminance709(&reference.rgba[i]);
          so += std::isfinite(lo) ? lo : 0.0;
          sr += std::isfinite(lr) ? lr : 0.0;
          ++n;
        }
      }
      if (n == 0) continue;
      const double mo = so / static_cast<double>(n), mr = sr / static_cast<double>(n);
      e.relative[static_cast<std::size_t>(r) * e.columns + c] = std::abs(mo - mr) / std::max(mr, floor);
    }
  }
  return e;
}

std::vector<std::uint8_t> heat_map_rgba8(const BlockError& e, std::uint32_t width, std::uint32_t height,
                                         double max_relative) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width) * height * 4);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::uint32_t c = x / e.block, r = y / e.block;
      const double v = c < e.columns && r < e.rows ? e.relative[static_cast<std::size_t>(r) * e.columns + c] : -1.0;
      const std::array<std::uint8_t, 3> rgb = v < 0.0 ? std::array<std::uint8_t, 3>{200, 200, 200}
                                                      : heat_colour(max_relative > 0.0 ? v / max_relative : 1.0);
      const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
      px[i] = rgb[0];
      px[i + 1] = rgb[1];
      px[i + 2] = rgb[2];
      px[i + 3] = 255;
    }
  }
  return px;
}

std::vector<LeakBlock> find_leak_blocks(const ImageView& ours, const ImageView& reference, const LeakOptions& options) {
  std::vector<LeakBlock> out;
  const std::uint32_t b = std::max(options.block, 1u);
  const double dark = options.dark_fraction * options.lit, least = options.min_excess_fraction * options.lit;
  for (std::uint32_t by = 0; by < ours.height; by += b) {
    for (std::uint32_t bx = 0; bx < ours.width; bx += b) {
      LeakBlock k;
      k.block_x = bx;
      k.block_y = by;
      double so = 0.0, sr = 0.0, best = -std::numeric_limits<double>::infinity();
      std::uint64_t n = 0;
      for (std::uint32_t y = by; y < std::min(by + b, ours.height); ++y) {
        for (std::uint32_t x = bx; x < std::min(bx + b, ours.width); ++x) {
          const std::size_t i = (static_cast<std::size_t>(y) * ours.width + x) * 4;
          if (!(ours.rgba[i + 3] > 0.0f && reference.rgba[i + 3] > 0.0f)) continue;
          double lo = luminance709(&ours.rgba[i]), lr = luminance709(&reference.rgba[i]);
          if (!std::isfinite(lo)) lo = 0.0;
          if (!std::isfinite(lr)) lr = 0.0;
          so += lo;
          sr += lr;
          ++n;
          if (lo - lr > best) {
            best = lo - lr;
            k.pixel_x = x;
            k.pixel_y = y;
          }
        }
      }
      if (n == 0) continue;
      k.ours = so / static_cast<double>(n);
      k.reference = sr / static_cast<double>(n);
      k.excess = k.ours - k.reference;
      if (k.reference < dark && k.excess > 0.0 && k.excess >= least) out.push_back(k);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const LeakBlock& a, const LeakBlock& c) { return a.excess > c.excess; });
  return out;
}

std::vector<glm::vec3> inside_points(const format::LightingView& view, const glm::vec3& lo, const glm::vec3& hi) {
  std::vector<glm::vec3> out;
  if (view.occlusion.size() != view.probes.size()) return out;
  const float range = view.layout.occlusion_max_distance;
  for (std::size_t i = 0; i < view.probes.size(); ++i) {
    const format::ProbePosition& p = view.probes[i];
    const glm::vec3 q(p.position[0], p.position[1], p.position[2]);
    if (!(p.flags & format::kProbeValid) || glm::any(glm::lessThan(q, lo)) || glm::any(glm::greaterThan(q, hi))) continue;
    const codec::OcclusionFit fit = codec::decode_occlusion(view.occlusion[i], range);
    bool closed = true;
    for (int axis = 0; axis < 6 && closed; ++axis) {
      glm::vec3 d(0.0f);
      d[axis / 2] = axis % 2 == 0 ? 1.0f : -1.0f;
      closed = codec::occlusion_depth(fit, d, codec::occlusion_model_of(view.occlusion_record_version)) < 0.9f * range;
    }
    if (closed) out.push_back(q);
  }
  return out;
}

std::vector<ReportCamera> framing_cameras(const glm::vec3& lo, const glm::vec3& hi,
                                          std::span<const glm::vec3> free_points, std::size_t count, float aspect,
                                          bool enclosed) {
  std::vector<ReportCamera> out;
  const glm::vec3 c = (lo + hi) * 0.5f, d = hi - lo;
  const float r = std::max(glm::length(d) * 0.5f, 0.1f);
  {
    ReportCamera o;
    o.name = "overview";
    o.fovy_degrees = 45.0f;
    // From above at about 40 degrees, as close as lets every corner of the bounds inside the view
    // (with a 5 % margin): the smallest distance found by bisection, between the sphere that
    // touches the bounds and the one that holds them in the narrower field of view.
    const glm::vec3 dir = glm::normalize(glm::vec3(0.6f, 0.8f, 0.75f));
    const float ty = std::tan(0.5f * glm::radians(o.fovy_degrees)) * 0.95f, tx = ty * std::max(aspect, 1e-3f);
    auto fits = [&](float dist) {
      const glm::vec3 eye = c + dir * dist, f = -dir;
      const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0))), up = glm::cross(right, f);
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        const glm::vec3 v = p - eye;
        const float z = glm::dot(v, f);
        if (!(z > 0.0f) || std::abs(glm::dot(v, right)) > tx * z || std::abs(glm::dot(v, up)) > ty * z) return false;
      }
      return true;
    };
    float near_d = r, far_d = r / std::sin(std::atan(std::min(tx, ty))) * 1.001f;
    for (int i = 0; i < 40; ++i) {
      const float mid = 0.5f * (near_d + far_d);
      (fits(mid) ? far_d : near_d) = mid;
    }
    o.eye = c + dir * far_d;
    o.target = c;
    out.push_back(o);
  }
  if (free_points.empty() || count < 2) return out;
  // Inside views at about eye height over the floor of the level.
  const float eye_y = lo.y + std::min(1.6f, 0.5f * d.y);
  auto nearest = [&](const glm::vec3& q) {
    std::size_t best = 0;
    float bd = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < free_points.size(); ++i) {
      const glm::vec3 e = free_points[i] - q;
      const float dd = e.x * e.x + e.z * e.z + 4.0f * e.y * e.y;  // height matters more
      if (dd < bd) {
        bd = dd;
        best = i;
      }
    }
    return free_points[best];
  };
  const glm::vec3 along = d.x >= d.z ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
  {
    ReportCamera v;
    v.name = enclosed ? "inside-1" : "eye-level-1";
    v.fovy_degrees = 70.0f;
    v.eye = nearest(glm::vec3(c.x, eye_y, c.z));
    v.target = v.eye + along * std::max(r, 1.0f);
    out.push_back(v);
  }
  if (count >= 3) {
    ReportCamera v;
    v.name = enclosed ? "inside-2" : "eye-level-2";
    v.fovy_degrees = 70.0f;
    v.eye = nearest(glm::vec3(lo.x + 0.25f * d.x, eye_y, lo.z + 0.25f * d.z));
    glm::vec3 to = glm::vec3(c.x, v.eye.y, c.z) - v.eye;
    if (glm::length(to) < 1e-3f) to = -along;
    v.target = v.eye + glm::normalize(to) * std::max(r, 1.0f);
    if (glm::length(v.eye - out.back().eye) > 1e-3f) out.push_back(v);
  }
  return out;
}

std::string render_report_html(const ReportPage& page) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << xml_escape(page.title)
    << "</title>\n<style>\n"
       "body{font-family:sans-serif;margin:16px auto;padding:0 16px;max-width:1200px;box-sizing:border-box;color:#222;"
       "background:#fafafa}\n"
       "h1{font-size:22px;margin-bottom:2px}h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ccc}\n"
       ".subtitle{color:#555;margin-top:0}\n"
       "table{border-collapse:collapse;margin:8px 0 16px 0;font-size:13px}\n"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}\n"
       "th{background:#eee}caption{text-align:left;font-weight:bold;padding:4px 0}\n"
       ".figures{display:flex;flex-wrap:wrap;gap:8px}\n"
       "figure{margin:0;background:white;border:1px solid #ddd;padding:4px;min-width:0}\n"
       "figure img,figure svg{max-width:100%;height:auto;display:block}\n"
       "figcaption{font-size:12px;color:#444;margin-top:4px;max-width:640px}\n"
       ".tables{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}\n"
       "img.map{image-rendering:pixelated}\n"
       "</style>\n</head>\n<body>\n";
  o << "<h1>" << xml_escape(page.title) << "</h1>\n<p class=\"subtitle\">" << xml_escape(page.subtitle) << "</p>\n";
  for (const auto& s : page.sections) {
    o << "<section id=\"" << xml_escape(s.id) << "\">\n<h2>" << xml_escape(s.heading) << "</h2>\n";
    if (!s.intro.empty()) o << "<p>" << xml_escape(s.intro) << "</p>\n";
    if (!s.tables.empty()) o << "<div class=\"tables\">\n";
    for (const auto& t : s.tables) {
      o << "<table>\n";
      if (!t.caption.empty()) o << "<caption>" << xml_escape(t.caption) << "</caption>\n";
      if (!t.header.empty()) {
        o << "<tr>";
        for (const auto& h : t.header) o << "<th>" << xml_escape(h) << "</th>";
        o << "</tr>\n";
      }
      for (const auto& row : t.rows) {
        o << "<tr>";
        for (const auto& cell : row) o << "<td>" << xml_escape(cell) << "</td>";
        o << "</tr>\n";
      }
      o << "</table>\n";
    }
    if (!s.tables.empty()) o << "</div>\n";
    if (!s.figures.empty()) {
      o << "<div class=\"figures\"";
      if (s.figures_per_row > 0) {
        // Columns shrink (and their images with them) to keep the page within 1200 px.
        o << " style=\"display:grid;grid-template-columns:repeat(" << s.figures_per_row << ",minmax(0,max-content))\"";
      }
      o << ">\n";
      for (const auto& f : s.figures) {
        o << "<figure>";
        if (!f.png_base64.empty()) {
          o << "<img" << (f.pixelated ? " class=\"map\"" : "") << " src=\"data:image/png;base64,"
            << f.png_base64 << "\" width=\"" << f.width << "\" height=\"" << f.height << "\" alt=\"" << xml_escape(f.caption)
            << "\">";
        } else {
          o << f.svg;
        }
        if (!f.caption.empty()) o << "<figcaption>" << xml_escape(f.caption) << "</figcaption>";
        o << "</figure>\n";
      }
      o << "</div>\n";
    }
    o << "</section>\n";
  }
  o << "</body>\n</html>\n";
  return o.str();
}

format::Result<PlayChart> play_chart_from_stats(std::string_view json_text, const std::string& name) {
  const auto bad = [&](const std::string& what) {
    return format::Error{format::ErrorCode::kInvalidArgument, 0, name + ": " + what};
  };
  if (const std::string deep = format::json_nesting_problem(json_text); !deep.empty()) return bad(deep);
  const nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return bad("not valid JSON");
  if (!doc.is_object()) return bad("play's stats.json is a JSON object");
  const auto frames = doc.find("per_frame");
  if (frames == doc.end() || !frames->is_array() || frames->empty())
    return bad("'per_frame' must be a non-empty array (overcast play's stats.json)");
  const auto bytes_of = [&](const nlohmann::json& v, const std::string& where) -> format::Result<std::uint64_t> {
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
      return bad(where + " must be a byte count (a non-negative integer)");
    return v.get<std::uint64_t>();
  };
  PlayChart chart;
  const auto level = doc.find("level");
  chart.title = "overcast play: " + (level != doc.end() && level->is_string() ? level->get<std::string>() : name);
  PlayPanel memory{"resident bytes per frame", "bytes", {}, std::nullopt, "gpu budget"};
  PlayPanel uploads{"bytes uploaded per frame", "bytes", {}, std::nullopt, ""};
  PlaySeries cpu{"CPU: the World's pool", "#2e86c1", {}}, gpu{"GPU: atlas + probe slots + vertex records in use", "#27ae60", {}};
  PlaySeries probes{"probes into the pool", "#8e44ad", {}}, device{"all the renderer wrote", "#e67e22", {}},
      atlas{"atlas texels", "#16a085", {}};
  const std::pair<const char*, PlaySeries*> keys[] = {{"cpu_resident_bytes", &cpu},
                                                      {"gpu_used_bytes", &gpu},
                                                      {"uploaded_bytes", &probes},
                                                      {"device_uploaded_bytes", &device},
                                                      {"atlas_upload_bytes", &atlas}};
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const nlohmann::json& f = (*frames)[i];
    if (!f.is_object()) return bad("per_frame[" + std::to_string(i) + "] must be an object");
    for (const auto& [key, series] : keys) {
      const auto it = f.find(key);
      if (it == f.end()) return bad("per_frame[" + std::to_string(i) + "] has no '" + key + "'");
      auto v = bytes_of(*it, "per_frame[" + std::to_string(i) + "]." + key);
      if (!v) return v.error();
      series->values.push_back(*v);
    }
  }
  if (const auto g = doc.find("gpu"); g != doc.end() && g->is_object()) {
    if (const auto b = g->find("budget_bytes"); b != g->end()) {
      auto v = bytes_of(*b, "gpu.budget_bytes");
      if (!v) return v.error();
      memory.limit = *v;
    }
  }
  memory.series = {cpu, gpu};
  uploads.series = {probes, device, atlas};
  chart.panels = {memory, uploads};
  return chart;
}

}  // namespace overcast::tools
