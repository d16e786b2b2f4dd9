#include "tools_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "tools_budget.hpp"

namespace overcast::tools {
namespace {

std::string num(double v) { return svg_number(v); }

/// Shortest of %.3f without trailing zeros: 0.25, 1.5, 40.
std::string trimmed(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

/// "1.5%", "42%", "<0.1%" of a limit; "over a 0 B budget" style text is the caller's.
std::string percent(double share) {
  const double p = 100.0 * share;
  char buf[32];
  if (p > 0 && p < 0.05) return "<0.1%";
  std::snprintf(buf, sizeof buf, p < 10.0 ? "%.1f%%" : "%.0f%%", p);
  return buf;
}

/// Keeps a title within `max` bytes, dropping the front (paths are most telling at the end).
std::string ellipsize_front(const std::string& s, std::size_t max) {
  if (s.size() <= max) return s;
  std::size_t cut = s.size() - max;
  while (cut < s.size() && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) ++cut;  // UTF-8 boundary
  return "\xE2\x80\xA6" + s.substr(cut);
}

// Text drawn over the plot gets a white halo so the curve and grid do not cut through it.
constexpr const char* kHalo = " stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\"";

// A plot's frame on the page, and where a frame index and a byte value land in it.
struct PlotBox {
  double left = 0, span = 0, top = 0, bottom = 0;
  std::size_t frames = 1;
  double top_bytes = 1;
  double x(std::size_t i) const {
    return left + (frames <= 1 ? 0.0 : span * static_cast<double>(i) / static_cast<double>(frames - 1));
  }
  double y(double bytes) const { return bottom - (bottom - top) * bytes / top_bytes; }
};

// The y axis: grid lines and round byte ticks, its title turned along it.
void y_axis(std::ostringstream& o, const ByteAxis& axis, const PlotBox& b, const std::string& title) {
  o << "<g class=\"y-axis\" data-top=\"" << trimmed(axis.top) << "\">\n";
  for (int k = 0; k <= axis.ticks; ++k) {
    const double v = axis.step * k;
    const double y = b.y(v);
    if (k > 0) {
      o << "<line x1=\"" << svg_number(b.left) << "\" y1=\"" << svg_number(y) << "\" x2=\"" << svg_number(b.left + b.span)
        << "\" y2=\"" << svg_number(y) << "\" stroke=\"#e3e3e3\"/>\n";
    }
    o << "<text class=\"tick\" x=\"" << svg_number(b.left - 8) << "\" y=\"" << svg_number(y + 4) << "\" text-anchor=\"end\">"
      << xml_escape(axis_label(axis, v)) << "</text>\n";
  }
  const double mid = (b.top + b.bottom) / 2;
  o << "<text class=\"axis-title\" x=\"30\" y=\"" << svg_number(mid) << "\" transform=\"rotate(-90 30 " << svg_number(mid)
    << ")\" text-anchor=\"middle\">" << xml_escape(title) << "</text>\n</g>\n";
}

// The x axis: frame numbers (0 = the path's first position) at a round step, and its title.
void x_axis(std::ostringstream& o, const PlotBox& b, const std::string& title) {
  const std::size_t last = b.frames - 1;
  std::size_t xstep = 1;
  for (std::size_t p = 1; last / xstep > 10; p *= 10) {
    for (std::size_t mult : {1u, 2u, 5u}) {
      xstep = mult * p;
      if (last / xstep <= 10) break;
    }
  }
  o << "<g class=\"x-axis\">\n";
  for (std::size_t i = 0; i <= last; i += xstep) {
    o << "<line x1=\"" << svg_number(b.x(i)) << "\" y1=\"" << svg_number(b.bottom) << "\" x2=\"" << svg_number(b.x(i))
      << "\" y2=\"" << svg_number(b.bottom + 4) << "\" stroke=\"#888\"/>\n"
      << "<text class=\"tick\" x=\"" << svg_number(b.x(i)) << "\" y=\"" << svg_number(b.bottom + 17)
      << "\" text-anchor=\"middle\">" << i << "</text>\n";
  }
  o << "<text class=\"axis-title\" x=\"" << svg_number(b.left + b.span / 2) << "\" y=\"" << svg_number(b.bottom + 36)
    << "\" text-anchor=\"middle\">" << xml_escape(title) << "</text>\n</g>\n";
}

// The document's opening: the SVG element, a white page and the title line.
void svg_head(std::ostringstream& o, double width, double height, const std::string& title) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << svg_number(width) << "\" height=\""
    << svg_number(height) << "\" viewBox=\"0 0 " << svg_number(width) << ' ' << svg_number(height)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"20\" y=\"28\" font-size=\"15\">" << xml_escape(ellipsize_front(title, 84)) << "</text>\n";
}

}  // namespace

std::string svg_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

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

ByteAxis byte_axis(std::uint64_t max_bytes) {
  const double m = static_cast<double>(std::max<std::uint64_t>(max_bytes, 1));
  ByteAxis a;
  static const char* const kNames[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (u < 4 && m >= a.unit * 1024.0) {
    a.unit *= 1024.0;
    ++u;
  }
  a.unit_name = kNames[u];
  const double t = m * 1.05 / a.unit;  // the top must clear the data by a little
  bool found = false;
  // NOLINTNEXTLINE(clang-analyzer-security.FloatLoopCounter): the decades 1e-3, 1e-2, ... up to 10 t
  for (double p = 1e-3; p <= t * 10.0; p *= 10.0) {
    for (double mult : {1.0, 2.0, 2.5, 5.0}) {
      const double step = mult * p;
      if (u == 0 && (step < 1.0 || std::floor(step) != step)) continue;  // whole bytes only
      const double n = std::ceil(t / step - 1e-9);
      if (n < 4 || n > 8) continue;
      const double top = n * step;
      if (!found || top < a.top / a.unit - 1e-9) {
        a.top = top * a.unit;
        a.step = step * a.unit;
        a.ticks = static_cast<int>(n);
        found = true;
      }
    }
  }
  if (!found) {  // a handful of bytes: one-byte steps
    a.step = 1.0;
    a.ticks = static_cast<int>(std::max(1.0, std::ceil(t)));
    a.top = a.ticks;
  }
  return a;
}

std::string axis_label(const ByteAxis& axis, double bytes) {
  if (bytes <= 0) return "0";
  return trimmed(bytes / axis.unit) + " " + axis.unit_name;
}

std::string render_audit_svg(const AuditChart& chart) {
  constexpr double kWidth = 800, kLeft = 130, kRight = 40;
  constexpr double kTrack = 380;                     // 100 % of a category's budget
  constexpr double kBarTop = 84, kBarRow = 32, kBarHeight = 18;
  constexpr double kValueX = kLeft + kTrack + 24;    // after the overflow marker
  const double plot_height = chart.resident_per_frame.empty() ? 60.0 : 220.0;  // just the note without a path
  const double bars_end = kBarTop + kBarRow * static_cast<double>(chart.bars.size());
  const double plot_top = bars_end + 56;
  const double plot_bottom = plot_top + plot_height;
  const double height = plot_bottom + (chart.resident_per_frame.empty() ? 24 : 76);
  const double span = kWidth - kLeft - kRight;

  std::ostringstream o;
  svg_head(o, kWidth, height, chart.title);

  // Bars: each category against its own budget; the track is 100 % of that budget.
  o << "<text x=\"20\" y=\"56\" font-size=\"14\">peak resident bytes, each category against its own budget</text>\n"
    << "<text x=\"" << num(kLeft) << "\" y=\"76\" text-anchor=\"middle\" fill=\"#555\">0%</text>\n"
    << "<text x=\"" << num(kLeft + kTrack / 2) << "\" y=\"76\" text-anchor=\"middle\" fill=\"#555\">50%</text>\n"
    << "<text x=\"" << num(kLeft + kTrack) << "\" y=\"76\" text-anchor=\"middle\" fill=\"#555\">100%</text>\n";
  for (std::size_t i = 0; i < chart.bars.size(); ++i) {
    const auto& b = chart.bars[i];
    const double y = kBarTop + kBarRow * static_cast<double>(i);
    const double bar_y = y + (kBarRow - kBarHeight) / 2;
    const double text_y = bar_y + kBarHeight - 5;
    o << "<g class=\"bar\" data-category=\"" << xml_escape(b.label) << "\" data-bytes=\"" << b.bytes << "\"";
    if (b.limit) o << " data-limit=\"" << *b.limit << "\"";
    o << ">\n"
      << "<text x=\"" << num(kLeft - 10) << "\" y=\"" << num(text_y) << "\" text-anchor=\"end\">" << xml_escape(b.label)
      << "</text>\n";
    std::string value = format_bytes(b.bytes);
    if (b.limit) {
      const bool over = b.bytes > *b.limit;
      const double share = *b.limit == 0 ? (b.bytes ? 2.0 : 0.0)
                                          : static_cast<double>(b.bytes) / static_cast<double>(*b.limit);
      double w = kTrack * std::min(share, 1.0);
      if (b.bytes > 0) w = std::max(w, 1.0);  // a byte resident is never an invisible bar
      o << "<rect class=\"track\" x=\"" << num(kLeft) << "\" y=\"" << num(bar_y) << "\" width=\"" << num(kTrack)
        << "\" height=\"" << num(kBarHeight) << "\" fill=\"#eef2f5\"/>\n"
        << "<line x1=\"" << num(kLeft + kTrack / 2) << "\" y1=\"" << num(bar_y) << "\" x2=\"" << num(kLeft + kTrack / 2)
        << "\" y2=\"" << num(bar_y + kBarHeight) << "\" stroke=\"#d5dde3\"/>\n"
        << "<rect class=\"fill\" x=\"" << num(kLeft) << "\" y=\"" << num(bar_y) << "\" width=\"" << num(w)
        << "\" height=\"" << num(kBarHeight) << "\" fill=\"" << (over ? "#c0392b" : "#2e86c1") << "\"/>\n"
        << "<line class=\"limit\" x1=\"" << num(kLeft + kTrack) << "\" y1=\"" << num(bar_y - 3) << "\" x2=\""
        << num(kLeft + kTrack) << "\" y2=\"" << num(bar_y + kBarHeight + 3) << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
      if (over) {  // the bar is cut at the budget; an arrow says it goes on
        const double x0 = kLeft + kTrack + 4, ym = bar_y + kBarHeight / 2;
        o << "<polygon class=\"overflow\" points=\"" << num(x0) << ',' << num(bar_y) << ' ' << num(x0 + 12) << ','
          << num(ym) << ' ' << num(x0) << ',' << num(bar_y + kBarHeight) << "\" fill=\"#c0392b\"/>\n";
      }
      value += "  (";
      value += *b.limit == 0 ? std::string("over a 0 B budget")
                             : percent(share) + " of " + format_bytes(*b.limit) + (over ? ", over" : "");
      value += ")";
    } else {
      o << "<rect class=\"track\" x=\"" << num(kLeft) << "\" y=\"" << num(bar_y) << "\" width=\"" << num(kTrack)
        << "\" height=\"" << num(kBarHeight) << "\" fill=\"none\" stroke=\"#ccc\" stroke-dasharray=\"4,3\"/>\n";
      value += "  (no limit)";
    }
    o << "<text class=\"value\" x=\"" << num(kValueX) << "\" y=\"" << num(text_y) << "\""
      << (b.limit && b.bytes > *b.limit ? " fill=\"#c0392b\"" : "") << ">" << xml_escape(value) << "</text>\n</g>\n";
  }

  // The resident-bytes plot, scaled to its own data.
  o << "<text x=\"20\" y=\"" << num(plot_top - 16) << "\" font-size=\"14\">resident bytes along the camera path</text>\n";
  o << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(plot_top) << "\" width=\"" << num(span) << "\" height=\""
    << num(plot_height) << "\" fill=\"none\" stroke=\"#888\"/>\n";
  const auto& frames = chart.resident_per_frame;
  if (frames.empty()) {
    o << "<text x=\"" << num(kLeft + 10) << "\" y=\"" << num(plot_top + plot_height / 2 + 4) << "\">"
      << xml_escape(chart.plot_note.empty() ? "no camera path given" : chart.plot_note) << "</text>\n";
    o << "</svg>\n";
    return o.str();
  }
  const auto peak_it = std::max_element(frames.begin(), frames.end());
  const std::uint64_t peak = *peak_it;
  const auto peak_frame = static_cast<std::size_t>(peak_it - frames.begin());
  const ByteAxis axis = byte_axis(peak);
  const PlotBox box{kLeft, span, plot_top, plot_bottom, frames.size(), axis.top};
  const auto fx = [&](std::size_t i) { return box.x(i); };
  const auto fy = [&](double bytes) { return box.y(bytes); };
  y_axis(o, axis, box, "resident bytes");
  x_axis(o, box, "frame (" + std::to_string(frames.size()) + (frames.size() == 1 ? " frame" : " frames") +
                     " along the camera path)");

  // Budget: a line when it is on the chart, a note when it is above it.
  if (chart.total_limit) {
    const double limit = static_cast<double>(*chart.total_limit);
    if (limit <= axis.top) {
      const double y = fy(limit);
      const double ty = y - plot_top < 16 ? y + 14 : y - 5;
      o << "<line class=\"budget\" x1=\"" << num(kLeft) << "\" y1=\"" << num(y) << "\" x2=\"" << num(kLeft + span)
        << "\" y2=\"" << num(y) << "\" stroke=\"#c0392b\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n"
        << "<text class=\"budget-label\" x=\"" << num(kLeft + span - 6) << "\" y=\"" << num(ty)
        << "\" text-anchor=\"end\" fill=\"#c0392b\"" << kHalo << ">"
        << xml_escape("budget " + format_bytes(*chart.total_limit)) << "</text>\n";
    } else {
      std::string note = "budget " + format_bytes(*chart.total_limit) + " (off the chart, ";
      if (peak == 0) {
        note += "nothing resident)";
      } else {
        const double r = limit / static_cast<double>(peak);
        char buf[32];
        std::snprintf(buf, sizeof buf, r >= 10.0 ? "%.0fx" : "%.1fx", r);
        note += std::string(buf) + " the peak)";
      }
      o << "<text class=\"budget-note\" x=\"" << num(kLeft) << "\" y=\"" << num(plot_bottom + 60)
        << "\" fill=\"#c0392b\">" << xml_escape(note) << "</text>\n";
    }
  } else {
    o << "<text class=\"budget-note\" x=\"" << num(kLeft) << "\" y=\"" << num(plot_bottom + 60)
      << "\" fill=\"#555\">no total budget</text>\n";
  }

  o << "<polyline class=\"resident\" fill=\"none\" stroke=\"#2e86c1\" stroke-width=\"1.5\" points=\"";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    o << (i ? " " : "") << num(fx(i)) << ',' << num(fy(static_cast<double>(frames[i])));
  }
  o << "\"/>\n";

  // The peak frame: a dot on the curve, a guide down to its frame number, the value in the heading row.
  const double px = fx(peak_frame), py = fy(static_cast<double>(peak));
  o << "<g class=\"peak\" data-frame=\"" << peak_frame << "\" data-bytes=\"" << peak << "\">\n"
    << "<line x1=\"" << num(px) << "\" y1=\"" << num(py) << "\" x2=\"" << num(px) << "\" y2=\"" << num(plot_bottom)
    << "\" stroke=\"#2e86c1\" stroke-dasharray=\"2,3\"/>\n"
    << "<circle cx=\"" << num(px) << "\" cy=\"" << num(py) << "\" r=\"4\" fill=\"#2e86c1\" stroke=\"white\"/>\n"
    << "<text x=\"" << num(kLeft + span) << "\" y=\"" << num(plot_top - 16) << "\" text-anchor=\"end\">"
    << xml_escape("peak " + format_bytes(peak) + " at frame " + std::to_string(peak_frame)) << "</text>\n</g>\n";
  o << "</svg>\n";
  return o.str();
}

std::string render_play_svg(const PlayChart& chart) {
  constexpr double kWidth = 800, kLeft = 130, kRight = 40, kPlotHeight = 180;
  const double span = kWidth - kLeft - kRight;
  std::size_t frames = 1;
  for (const auto& panel : chart.panels)
    for (const auto& series : panel.series) frames = std::max(frames, series.values.size());
  const double panel_height = 56 + kPlotHeight + 76;
  const double height = 44 + panel_height * static_cast<double>(chart.panels.size());
  std::ostringstream o;
  svg_head(o, kWidth, height, chart.title);
  for (std::size_t p = 0; p < chart.panels.size(); ++p) {
    const PlayPanel& panel = chart.panels[p];
    const double top = 44 + panel_height * static_cast<double>(p) + 56;
    std::uint64_t peak = panel.limit.value_or(0);
    for (const auto& series : panel.series)
      for (std::uint64_t v : series.values) peak = std::max(peak, v);
    const ByteAxis axis = byte_axis(peak);
    const PlotBox box{kLeft, span, top, top + kPlotHeight, frames, axis.top};
    o << "<g class=\"panel\" data-panel=\"" << p << "\">\n"
      << "<text x=\"20\" y=\"" << num(top - 30) << "\" font-size=\"14\">" << xml_escape(panel.heading) << "</text>\n"
      << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(top) << "\" width=\"" << num(span) << "\" height=\""
      << num(kPlotHeight) << "\" fill=\"none\" stroke=\"#888\"/>\n";
    y_axis(o, axis, box, panel.axis_title);
    x_axis(o, box, "frame (" + std::to_string(frames) + (frames == 1 ? " frame)" : " frames)"));
    if (panel.limit) {
      const double y = box.y(static_cast<double>(*panel.limit));
      o << "<line class=\"budget\" x1=\"" << num(kLeft) << "\" y1=\"" << num(y) << "\" x2=\"" << num(kLeft + span)
        << "\" y2=\"" << num(y) << "\" stroke=\"#c0392b\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n"
        << "<text class=\"budget-label\" x=\"" << num(kLeft + span - 6) << "\" y=\"" << num(y - 5 < top + 12 ? y + 14 : y - 5)
        << "\" text-anchor=\"end\" fill=\"#c0392b\"" << kHalo << ">"
        << xml_escape(panel.limit_label + " " + format_bytes(*panel.limit)) << "</text>\n";
    }
    // The legend above the plot, then one polyline (or a dot for a single frame) per series.
    double lx = kLeft;
    for (const auto& series : panel.series) {
      o << "<rect x=\"" << num(lx) << "\" y=\"" << num(top - 20) << "\" width=\"12\" height=\"4\" fill=\""
        << xml_escape(series.colour) << "\"/>\n<text x=\"" << num(lx + 16) << "\" y=\"" << num(top - 14) << "\">"
        << xml_escape(series.label) << "</text>\n";
      lx += 28 + 7.0 * static_cast<double>(series.label.size());
    }
    for (const auto& series : panel.series) {
      o << "<polyline class=\"series\" data-label=\"" << xml_escape(series.label) << "\" fill=\"none\" stroke=\""
        << xml_escape(series.colour) << "\" stroke-width=\"1.5\" points=\"";
      for (std::size_t i = 0; i < series.values.size(); ++i)
        o << (i ? " " : "") << num(box.x(i)) << ',' << num(box.y(static_cast<double>(series.values[i])));
      o << "\"/>\n";
      if (series.values.size() == 1)
        o << "<circle cx=\"" << num(box.x(0)) << "\" cy=\"" << num(box.y(static_cast<double>(series.values[0])))
          << "\" r=\"3\" fill=\"" << xml_escape(series.colour) << "\"/>\n";
    }
    o << "</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace overcast::tools
