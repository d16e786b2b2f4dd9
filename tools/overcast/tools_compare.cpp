#include "tools_compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace overcast::tools {

bool compare_images(const ImageView& ours, const ImageView& reference, const CompareOptions& options,
                    CompareResult& out, std::string& error) {
  out = {};
  if (ours.width != reference.width || ours.height != reference.height) {
    error = "image sizes differ (" + std::to_string(ours.width) + "x" + std::to_string(ours.height) + " vs " +
            std::to_string(reference.width) + "x" + std::to_string(reference.height) + ")";
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(ours.width) * ours.height;
  if (n == 0) {
    error = "images are empty";
    return false;
  }
  if (ours.rgba.size() < n * 4 || reference.rgba.size() < n * 4) {
    error = "image data is shorter than width x height x 4";
    return false;
  }
  if (options.block == 0) {
    error = "block size must be >= 1";
    return false;
  }
  std::vector<double> lo(n), lr(n);
  std::vector<char> both(n);
  double so = 0.0, sr = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool ho = ours.rgba[i * 4 + 3] > 0.0f, hr = reference.rgba[i * 4 + 3] > 0.0f;
    if (ho != hr) ++out.coverage_mismatch;
    both[i] = ho && hr;
    if (!both[i]) continue;
    lo[i] = luminance709(&ours.rgba[i * 4]);
    lr[i] = luminance709(&reference.rgba[i * 4]);
    if (!std::isfinite(lo[i])) lo[i] = 0.0;  // a broken pixel counts as black, not as NaN everywhere
    if (!std::isfinite(lr[i])) lr[i] = 0.0;
    so += lo[i];
    sr += lr[i];
    ++out.compared;
  }
  if (out.compared == 0) return true;
  const double cnt = static_cast<double>(out.compared);
  out.mean_ours = so / cnt;
  out.mean_reference = sr / cnt;
  out.bias = out.mean_reference > 0.0 ? out.mean_ours / out.mean_reference - 1.0 : (out.mean_ours > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
  const double floor = std::max(options.floor_fraction * out.mean_reference, 1e-12);
  double rel = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!both[i]) continue;
    const double e = std::abs(lo[i] - lr[i]) / std::max(lr[i], floor);
    rel += e;
    out.over_tolerance += e > options.tolerance ? 1 : 0;
  }
  out.mean_relative = rel / cnt;

  struct Block {
    std::uint32_t x, y;
    double ours, reference;
  };
  std::vector<Block> blocks;
  const std::uint32_t b = options.block;
  for (std::uint32_t by = 0; by < ours.height; by += b) {
    for (std::uint32_t bx = 0; bx < ours.width; bx += b) {
      double bo = 0.0, br = 0.0;
      std::uint64_t c = 0;
      for (std::uint32_t y = by; y < std::min(by + b, ours.height); ++y) {
        for (std::uint32_t x = bx; x < std::min(bx + b, ours.width); ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * ours.width + x;
          if (!both[i]) continue;
          bo += lo[i];
          br += lr[i];
          ++c;
        }
      }
      if (c > 0) blocks.push_back({bx, by, bo / static_cast<double>(c), br / static_cast<double>(c)});
    }
  }
  // The lit level: given, or the reference's 90th-percentile block (the view's lit surfaces; its
  // mean would sink into a dark view and find no dark block at all).
  if (options.lit > 0.0) {
    out.lit = options.lit;
  } else if (!blocks.empty()) {
    std::vector<double> refs;
    refs.reserve(blocks.size());
    for (const Block& k : blocks) refs.push_back(k.reference);
    const std::size_t at = (refs.size() - 1) * 9 / 10;
    std::nth_element(refs.begin(), refs.begin() + static_cast<std::ptrdiff_t>(at), refs.end());
    out.lit = refs[at];
    out.lit_from_reference = true;
  }
  const double dark = options.dark_fraction * out.lit;
  double block_sum = 0.0, leak_sum = 0.0, worst = -1.0;
  for (const Block& k : blocks) {
    const double e = std::abs(k.ours - k.reference) / std::max(k.reference, floor);
    block_sum += e;
    out.max_block_relative = std::max(out.max_block_relative, e);
    if (k.reference < dark) {
      ++out.dark_blocks;
      const double excess = std::max(0.0, k.ours - k.reference);
      leak_sum += excess;
      if (excess > worst) {
        worst = excess;
        out.worst_leak_x = k.x;
        out.worst_leak_y = k.y;
      }
    }
  }
  out.block_relative = blocks.empty() ? 0.0 : block_sum / static_cast<double>(blocks.size());
  out.leak = out.dark_blocks ? leak_sum / static_cast<double>(out.dark_blocks) : 0.0;
  out.leak_ratio = out.lit > 0.0 ? out.leak / out.lit : 0.0;
  return true;
}

}  // namespace overcast::tools
