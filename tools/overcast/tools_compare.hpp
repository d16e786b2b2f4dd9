// Image comparison against a reference (`overcast compare`, the quality suite): how far a
// rendered view is from the path-traced truth of the same camera. Plain data, no I/O.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace overcast::tools {

/// A linear RGBA float image view, rows top to bottom, alpha > 0 where geometry was hit.
struct ImageView {
  std::uint32_t width = 0, height = 0;
  std::span<const float> rgba;  ///< width * height * 4
};

struct CompareOptions {
  std::uint32_t block = 8;  ///< block side in pixels for the block-mean error
  /// Radiance of "lit": the leak is measured where the reference is below dark_fraction x lit.
  /// <= 0: the reference's 90th-percentile block mean (the view's lit surfaces).
  double lit = 0.0;
  double dark_fraction = 0.05;
  /// Relative errors divide by max(reference, floor_fraction x reference mean): Monte Carlo noise
  /// and true black pixels would otherwise dominate.
  double floor_fraction = 0.05;
  /// Per-pixel relative tolerance for `over_tolerance`.
  double tolerance = 1e-3;
};

/// Every figure is on Rec. 709 luminance of linear RGB, over the compared pixels: those that hit
/// geometry in both images.
struct CompareResult {
  std::uint64_t compared = 0;          ///< pixels hit in both
  std::uint64_t coverage_mismatch = 0; ///< pixels hit in one image only
  double mean_ours = 0.0, mean_reference = 0.0;
  double bias = 0.0;            ///< mean_ours / mean_reference - 1 (0 when both are 0)
  double mean_relative = 0.0;   ///< mean |o - r| / max(r, floor) per pixel
  /// Pixels whose |o - r| / max(r, floor) exceeds options.tolerance (two renderers of one model
  /// differ only where rasterization picks another triangle: silhouettes, creases).
  std::uint64_t over_tolerance = 0;
  double block_relative = 0.0;  ///< the same on block means (block x block pixels)
  double max_block_relative = 0.0;
  double lit = 0.0;             ///< the lit level used for the leak
  bool lit_from_reference = false;  ///< lit is the reference's 90th-percentile block (no options.lit)
  std::uint64_t dark_blocks = 0;  ///< blocks whose reference mean is < dark_fraction x lit
  double leak = 0.0;            ///< mean of max(0, ours - reference) over the dark blocks (radiance)
  double leak_ratio = 0.0;      ///< leak / lit
  /// Worst dark block (largest excess): its pixel origin, for reports.
  std::uint32_t worst_leak_x = 0, worst_leak_y = 0;
};

/// Rec. 709 luminance of the linear RGB at p[0..2].
inline double luminance709(const float* p) {
  return 0.2126 * static_cast<double>(p[0]) + 0.7152 * static_cast<double>(p[1]) + 0.0722 * static_cast<double>(p[2]);
}

/// Errors: sizes differ or are 0, spans shorter than width x height x 4, block 0.
bool compare_images(const ImageView& ours, const ImageView& reference, const CompareOptions& options,
                    CompareResult& out, std::string& error);

}  // namespace overcast::tools
