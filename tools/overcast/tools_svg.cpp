#include "tools_svg.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "tools_budget.hpp"

namespace overcast::tools {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string render_audit_svg(const AuditChart& chart) {
  constexpr double kWidth = 720, kBarTop = 60, kBarRow = 34, kLeft = 150, kRight = 40;
  const double bars_height = kBarRow * static_cast<double>(chart.bars.size());
  const double plot_top = kBarTop + bars_height + 60;
  constexpr double kPlotHeight = 200;
  const double height = plot_top + kPlotHeight + 60;
  const double span = kWidth - kLeft - kRight;

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << num(kWidth) << "\" height=\""
    << num(height) << "\" viewBox=\"0 0 " << num(kWidth) << ' ' << num(height) << "\" font-family=\"sans-serif\" "
    << "font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"20\" y=\"28\" font-size=\"16\">" << xml_escape(chart.title) << "</text>\n";

  // Bars: each scaled to the larger of its bytes and its limit, so over-budget bars visibly
  // cross their limit line.
  std::uint64_t scale = 1;
  for (const auto& b : chart.bars) scale = std::max({scale, b.bytes, b.limit.value_or(0)});
  for (std::size_t i = 0; i < chart.bars.size(); ++i) {
    const auto& b = chart.bars[i];
    const double y = kBarTop + kBarRow * static_cast<double>(i);
    const double w = span * static_cast<double>(b.bytes) / static_cast<double>(scale);
    const bool over = b.limit && b.bytes > *b.limit;
    o << "<g class=\"bar\" data-category=\"" << xml_escape(b.label) << "\" data-bytes=\"" << b.bytes << "\"";
    if (b.limit) o << " data-limit=\"" << *b.limit << "\"";
    o << ">\n"
      << "<text x=\"" << num(kLeft - 8) << "\" y=\"" << num(y + 17) << "\" text-anchor=\"end\">"
      << xml_escape(b.label) << "</text>\n"
      << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(y + 4) << "\" width=\"" << num(w) << "\" height=\"20\" fill=\""
      << (over ? "#c0392b" : "#2e86c1") << "\"/>\n";
    if (b.limit) {
      const double lx = kLeft + span * static_cast<double>(*b.limit) / static_cast<double>(scale);
      o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(y) << "\" x2=\"" << num(lx) << "\" y2=\"" << num(y + 28)
        << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
    }
    o << "<text x=\"" << num(kLeft + 4) << "\" y=\"" << num(y + 17) << "\" fill=\"white\">"
      << xml_escape(format_bytes(b.bytes) + (b.limit ? " / " + format_bytes(*b.limit) : std::string(" (no limit)")))
      << "</text>\n</g>\n";
  }

  o << "<text x=\"20\" y=\"" << num(plot_top - 16) << "\" font-size=\"14\">resident bytes along the camera path</text>\n";
  o << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(plot_top) << "\" width=\"" << num(span) << "\" height=\""
    << num(kPlotHeight) << "\" fill=\"none\" stroke=\"#888\"/>\n";
  if (chart.resident_per_frame.empty()) {
    o << "<text x=\"" << num(kLeft + 10) << "\" y=\"" << num(plot_top + kPlotHeight / 2) << "\">"
      << xml_escape(chart.plot_note.empty() ? "no camera path given" : chart.plot_note) << "</text>\n";
  } else {
    std::uint64_t top = std::max<std::uint64_t>(1, chart.total_limit.value_or(0));
    for (auto v : chart.resident_per_frame) top = std::max(top, v);
    const auto frames = chart.resident_per_frame.size();
    o << "<polyline class=\"resident\" fill=\"none\" stroke=\"#2e86c1\" stroke-width=\"1.5\" points=\"";
    for (std::size_t i = 0; i < frames; ++i) {
      const double x = kLeft + (frames == 1 ? 0.0 : span * static_cast<double>(i) / static_cast<double>(frames - 1));
      const double y = plot_top + kPlotHeight -
                       kPlotHeight * static_cast<double>(chart.resident_per_frame[i]) / static_cast<double>(top);
      o << (i ? " " : "") << num(x) << ',' << num(y);
    }
    o << "\"/>\n";
    if (chart.total_limit) {
      const double y = plot_top + kPlotHeight -
                       kPlotHeight * static_cast<double>(*chart.total_limit) / static_cast<double>(top);
      o << "<line class=\"budget\" x1=\"" << num(kLeft) << "\" y1=\"" << num(y) << "\" x2=\"" << num(kLeft + span)
        << "\" y2=\"" << num(y) << "\" stroke=\"#c0392b\" stroke-dasharray=\"6,4\"/>\n"
        << "<text x=\"" << num(kLeft + span - 4) << "\" y=\"" << num(y - 4) << "\" text-anchor=\"end\" fill=\"#c0392b\">"
        << xml_escape("budget " + format_bytes(*chart.total_limit)) << "</text>\n";
    }
    o << "<text x=\"" << num(kLeft - 8) << "\" y=\"" << num(plot_top + 10) << "\" text-anchor=\"end\">"
      << xml_escape(format_bytes(top)) << "</text>\n"
      << "<text x=\"" << num(kLeft - 8) << "\" y=\"" << num(plot_top + kPlotHeight) << "\" text-anchor=\"end\">0</text>\n"
      << "<text x=\"" << num(kLeft + span / 2) << "\" y=\"" << num(plot_top + kPlotHeight + 20)
      << "\" text-anchor=\"middle\">frame (" << frames << " frames)</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace overcast::tools
