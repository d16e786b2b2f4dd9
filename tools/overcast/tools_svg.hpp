// The picture `overcast audit --svg` draws: one bar per category (peak resident bytes) against
// its budget line, and resident bytes per frame along the camera path against the total budget.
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
  /// Resident total per camera-path frame; empty when audited without a path.
  std::vector<std::uint64_t> resident_per_frame;
  std::optional<std::uint64_t> total_limit;
  std::string plot_note;  ///< shown instead of the plot when there is no path
};

/// A standalone SVG 1.1 document (no scripts, no external references). Labels are XML-escaped.
std::string render_audit_svg(const AuditChart& chart);

/// XML text escaping (&, <, >, ", ').
std::string xml_escape(const std::string& s);

}  // namespace overcast::tools
