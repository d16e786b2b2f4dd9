// The pieces of `overcast report` that are plain data in, text or pixels out (no I/O, no
// renderer): base64 for data: URIs, the level's top view (SVG), the per-block error heat map and
// its colour scale, the search for the blocks where our render is brighter than a dark
// reference (the leaks), the framing cameras, and the HTML page that holds them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/format/lighting.hpp>

#include "tools_compare.hpp"
#include "tools_svg.hpp"
#include <overcast/format/result.hpp>

namespace overcast::tools {

/// RFC 4648 base64 (standard alphabet, '=' padding, no line breaks).
std::string base64(std::span<const std::byte> bytes);

/// The level seen from above (+y up, glTF): x to the right, z downwards.
struct TopViewProbe {
  float x = 0.0f, z = 0.0f;
  std::uint32_t flags = 0;  ///< format::ProbeFlags: valid, moved
};
struct TopViewRect {
  float x0 = 0.0f, z0 = 0.0f, x1 = 0.0f, z1 = 0.0f;
  std::uint64_t bytes = 0;  ///< cells: resident bytes of every streaming cell in this column
};
struct TopView {
  std::string title;
  float x0 = 0.0f, z0 = 0.0f, x1 = 1.0f, z1 = 1.0f;  ///< the area drawn (metres)
  std::vector<TopViewRect> cells;   ///< streaming cell footprints, shaded by bytes
  std::vector<TopViewRect> meshes;  ///< mesh bounds, outlined
  std::vector<TopViewProbe> probes;
  std::vector<glm::vec3> marks;  ///< numbered markers (the leaks), 1-based in order
};
/// Counts of what render_top_view_svg drew, for its caption and the tests.
struct TopViewCounts {
  std::size_t valid = 0, moved = 0, invalid = 0;
};
TopViewCounts count_probes(const TopView& view);
/// An inline SVG element (no XML declaration, no scripts or external references): cells shaded
/// from white to blue by bytes with a legend, mesh outlines, probes as dots (valid green, moved
/// orange, invalid red), markers. The same view gives the same bytes.
std::string render_top_view_svg(const TopView& view);

/// The heat map's colour of a relative error t (0 = none, 1 = 100 % or more): dark blue through
/// teal and yellow to red, increasing in luminance up to yellow. RGB 0..255.
std::array<std::uint8_t, 3> heat_colour(double t);
/// The colour scale as an inline SVG element: a bar from 0 to `max_relative` with ticks.
std::string heat_scale_svg(double max_relative);

/// Per block of `block` x `block` pixels: |mean ours - mean reference| / max(mean reference,
/// floor), on Rec. 709 luminance over the pixels hit in both (negative where no pixel is).
struct BlockError {
  std::uint32_t block = 8;
  std::uint32_t columns = 0, rows = 0;
  std::vector<double> relative;  ///< rows x columns, row 0 at the top; < 0: no compared pixel
};
/// `floor` in radiance (> 0). The images must have the same size (the caller checks: compare_images).
BlockError block_error(const ImageView& ours, const ImageView& reference, std::uint32_t block, double floor);
/// RGBA8 at the image's size (each block one colour, uncompared blocks grey), t = relative /
/// max_relative.
std::vector<std::uint8_t> heat_map_rgba8(const BlockError& e, std::uint32_t width, std::uint32_t height,
                                         double max_relative);

/// A block where our render is brighter than a dark reference.
struct LeakBlock {
  std::uint32_t block_x = 0, block_y = 0;  ///< pixel origin of the block
  std::uint32_t pixel_x = 0, pixel_y = 0;  ///< its pixel of largest excess (for the position)
  double ours = 0.0, reference = 0.0;      ///< block means (luminance)
  double excess = 0.0;                     ///< ours - reference, > 0
};
struct LeakOptions {
  std::uint32_t block = 8;
  /// Radiance of "lit" (> 0): a block is dark when its reference mean is below dark_fraction x lit.
  double lit = 1.0;
  double dark_fraction = 0.1;
  /// Blocks whose excess is below min_excess_fraction x lit are not leaks (Monte Carlo noise).
  double min_excess_fraction = 0.02;
};
/// Dark blocks (reference mean < dark_fraction x lit) with an excess of at least
/// min_excess_fraction x lit, largest excess first (ties: top-left first). Same-size images.
std::vector<LeakBlock> find_leak_blocks(const ImageView& ours, const ImageView& reference, const LeakOptions& options);

/// The framing cameras of a level with bounds [lo, hi] (y up): an overview from above at an angle
/// that sees all of it, and inside views from free points (valid probe positions) near the
/// middle of the level and of one of its quarters, looking level across it.
struct ReportCamera {
  std::string name;
  glm::vec3 eye{0.0f}, target{0.0f};
  float fovy_degrees = 60.0f;
};
/// `free_points` are positions known to be in open space (valid probes); without any, only the
/// overview. At most `count` cameras (>= 1). `aspect`: image width / height; the overview is the
/// closest view from its direction whose frame holds every corner of the bounds. The other views
/// start at free points at about eye height: named "inside-N" when `enclosed` (the points are
/// closed in: inside_points), else "eye-level-N".
std::vector<ReportCamera> framing_cameras(const glm::vec3& lo, const glm::vec3& hi,
                                          std::span<const glm::vec3> free_points, std::size_t count, float aspect,
                                          bool enclosed = true);

/// The valid probes of a level that are closed in on every side (their occlusion depth along each
/// of +-x, +-y, +-z under 90% of the occlusion range: a roof, a floor and walls around): where an
/// "inside" view can stand. Empty without occlusion records. Only probes inside [lo, hi].
std::vector<glm::vec3> inside_points(const format::LightingView& view, const glm::vec3& lo, const glm::vec3& hi);

/// The chart of `overcast play`'s stats.json (`name` for messages): memory per frame (the World's
/// CPU bytes and the renderer's GPU bytes in use, against the GPU budget) and bytes uploaded per
/// frame (probes into the pool, everything the renderer wrote, atlas texels). kInvalidArgument
/// naming the file and the key for anything else than play's keys with byte counts.
format::Result<PlayChart> play_chart_from_stats(std::string_view json_text, const std::string& name);

/// The page: each part is already escaped or markup we made; the strings in `rows` of a table are
/// escaped here.
struct ReportTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
struct ReportFigure {
  std::string caption;           ///< plain text (escaped here)
  std::string png_base64;        ///< an image (inlined as a data: URI), or
  std::string svg;               ///< inline SVG markup
  std::uint32_t width = 0, height = 0;
  bool pixelated = false;        ///< scaled without smoothing (block maps)
};
struct ReportSection {
  std::string id, heading;    ///< plain text
  std::string intro;          ///< plain text (escaped here)
  std::vector<ReportTable> tables;
  std::vector<ReportFigure> figures;
  std::size_t figures_per_row = 0;  ///< 0: as many as fit
};
struct ReportPage {
  std::string title;     ///< plain text
  std::string subtitle;  ///< plain text
  std::vector<ReportSection> sections;
};
/// A self-contained HTML5 document: inline CSS, no scripts, no external references.
std::string render_report_html(const ReportPage& page);

}  // namespace overcast::tools
