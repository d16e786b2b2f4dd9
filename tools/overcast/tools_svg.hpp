// The picture `overcast audit --svg` draws: one bar per category (peak resident bytes) as a share
// of that category's own budget, and resident bytes per frame along the camera path, scaled to
// the data with the total budget marked (or noted, when it is far above the data).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace overcast::tools {

struct SvgBar {
  std::string label;
  std::uint64_t bytes = 0;
  std::optional<std::uint64_t> limit;
};

struct AuditChart {
  std::string title;
  std::vector<SvgBar> bars;
  /// Resident total per camera-path frame (frame 0 first); empty when audited without a path.
  std::vector<std::uint64_t> resident_per_frame;
  std::optional<std::uint64_t> total_limit;
  std::string plot_note;  ///< shown instead of the plot when there is no path
};

/// A y axis for byte values: ticks 0, step, 2 step, ... up to `top` (= ticks * step), in the
/// binary unit `unit` (1, 1024 or 1024^2 ...) named `unit_name`.
struct ByteAxis {
  double top = 1;   ///< bytes at the top of the axis
  double step = 1;  ///< bytes between ticks
  int ticks = 1;    ///< number of steps from 0 to top
  double unit = 1;
  std::string unit_name = "B";
};

/// The axis for data whose largest value is `max_bytes`: the top is a round tick value a little
/// above the data (between 1.05 and about 1.4 times it), with 4 to 8 steps of 1, 2, 2.5 or 5 times
/// a power of ten in B, KiB, MiB or GiB.
ByteAxis byte_axis(std::uint64_t max_bytes);

/// A tick value in the axis unit with its unit name: "250 KiB", "1.25 MiB", "0".
std::string axis_label(const ByteAxis& axis, double bytes);

/// A standalone SVG 1.1 document (no scripts, no external references). Labels are XML-escaped.
/// The same chart always gives the same bytes.
std::string render_audit_svg(const AuditChart& chart);

/// `overcast play`'s per-frame stats: panels of byte series over frames, each with its own axis
/// and an optional limit line (a budget).
struct PlaySeries {
  std::string label;
  std::string colour;  ///< an SVG colour ("#2e86c1")
  std::vector<std::uint64_t> values;  ///< one per frame
};
struct PlayPanel {
  std::string heading;
  std::string axis_title;
  std::vector<PlaySeries> series;
  std::optional<std::uint64_t> limit;
  std::string limit_label;
};
struct PlayChart {
  std::string title;
  std::vector<PlayPanel> panels;
};
/// A standalone SVG 1.1 document, the audit chart's axes and style; the same chart gives the same bytes.
std::string render_play_svg(const PlayChart& chart);

/// A coordinate or length in SVG markup: one decimal ("12.5").
std::string svg_number(double v);

/// XML text escaping (&, <, >, ", ').
std::string xml_escape(const std::string& s);

}  // namespace overcast::tools
