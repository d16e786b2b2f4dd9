// overcast compare OURS.exr REFERENCE.exr [--block N] [--lit L] [--json]
// How far a rendered view is from its reference (typically `render --backend pathtrace` of the
// same camera): mean and block-mean relative error, bias, and the leak (light where the reference
// is dark). Figures are defined in tools_compare.hpp. Exit 0 compared, 2 bad input.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include "tools_compare.hpp"

#include <overcast/render/image_io.hpp>

namespace overcast::cli {
namespace {

constexpr const char* kCommand = "compare";

struct CompareArgs {
  std::string ours, reference;
  std::uint32_t block = 8;
  double lit = 0.0;
  double tolerance = 1e-3;
  bool json = false;
};

// A PNG is tonemapped 8-bit: say so instead of "not an image file" from the EXR reader.
bool is_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  return in.gcount() == 8 && std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0;
}

int run_compare(const CompareArgs& a) {
  // CLI11 has checked --block, --tolerance and --lit (register_compare below).
  for (const std::string* f : {&a.ours, &a.reference}) {
    if (is_png(*f)) {
      print_error(kCommand, *f + " is a PNG (tonemapped, 8-bit): compare reads linear EXR images (render -o VIEW.exr)");
      return kExitBadInput;
    }
  }
  auto ours = render::read_exr(a.ours);
  if (!ours) return fail(kCommand, a.ours + ": " + ours.error().message, ours.error().code, Stage::kReading);
  auto ref = render::read_exr(a.reference);
  if (!ref) return fail(kCommand, a.reference + ": " + ref.error().message, ref.error().code, Stage::kReading);
  tools::CompareOptions opt;
  opt.block = a.block;
  opt.lit = a.lit;
  opt.tolerance = a.tolerance;
  tools::CompareResult r;
  std::string error;
  if (!tools::compare_images({ours->width, ours->height, ours->rgba}, {ref->width, ref->height, ref->rgba}, opt, r,
                             error)) {
    print_error(kCommand, a.ours + " vs " + a.reference + ": " + error);
    return kExitBadInput;
  }
  if (a.json) {
    nlohmann::json j;
    j["ours"] = a.ours;
    j["reference"] = a.reference;
    j["compared_pixels"] = r.compared;
    j["coverage_mismatch_pixels"] = r.coverage_mismatch;
    j["mean_ours"] = r.mean_ours;
    j["mean_reference"] = r.mean_reference;
    j["bias"] = std::isfinite(r.bias) ? nlohmann::json(r.bias) : nlohmann::json(nullptr);  // null: reference black
    j["mean_relative_error"] = r.mean_relative;
    j["tolerance"] = a.tolerance;
    j["pixels_over_tolerance"] = r.over_tolerance;
    j["block_relative_error"] = r.block_relative;
    j["max_block_relative_error"] = r.max_block_relative;
    j["block"] = a.block;
    j["lit"] = r.lit;
    j["lit_from"] = r.lit_from_reference ? "reference 90th-percentile block" : "--lit";
    j["dark_blocks"] = r.dark_blocks;
    j["leak"] = r.leak;
    j["leak_ratio"] = r.leak_ratio;
    j["worst_leak_pixel"] = {r.worst_leak_x, r.worst_leak_y};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s vs %s: %llu pixels (%llu coverage mismatches)\n", a.ours.c_str(), a.reference.c_str(),
                static_cast<unsigned long long>(r.compared), static_cast<unsigned long long>(r.coverage_mismatch));
    std::printf("  mean radiance   ours %.5g, reference %.5g, bias %+.1f%%\n", r.mean_ours, r.mean_reference,
                r.bias * 100.0);
    std::printf("  relative error  per pixel %.3f (%llu pixels over %g), block mean (%ux%u) %.3f, worst block %.3f\n",
                r.mean_relative, static_cast<unsigned long long>(r.over_tolerance), a.tolerance, a.block, a.block,
                r.block_relative, r.max_block_relative);
    std::printf("  leak            %.5g over %llu dark blocks (%.2f%% of lit %.5g%s), worst at pixel %u,%u\n", r.leak,
                static_cast<unsigned long long>(r.dark_blocks), r.leak_ratio * 100.0, r.lit,
                r.lit_from_reference ? ", the reference's 90th-percentile block" : "", r.worst_leak_x, r.worst_leak_y);
    if (r.lit_from_reference && r.dark_blocks == 0) {
      std::printf("note: no block of the reference is below %.0f%% of that lit level; in a view with no lit surface, "
                  "--lit gives the radiance of one (e.g. the open ground's)\n", 100.0 * opt.dark_fraction);
    }
  }
  return kExitOk;
}

}  // namespace

void register_compare(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "compare",
                                 "Compare a rendered EXR with its path-traced reference", run_compare);
  sub->add_option("ours", args->ours, "the rendered view (EXR)")->required();
  sub->add_option("reference", args->reference, "the reference of the same camera (EXR)")->required();
  sub->add_option("--block", args->block, "block side in pixels for the block-mean error (default 8)")
      ->check(CLI::Range(1u, 4096u));
  sub->add_option("--lit", args->lit,
                  "radiance (linear, as the EXRs hold it) of lit surfaces for the leak figure: blocks of the reference below 5% of it are dark (default: the reference's 90th-percentile block)")
      ->check(kNonNegativeFinite);
  sub->add_option("--tolerance", args->tolerance,
                  "per-pixel relative tolerance counted in pixels_over_tolerance (default 1e-3)")
      ->check(kPositiveFinite);
  add_json_flag(*sub, args->json, "print the figures as JSON");
}

}  // namespace overcast::cli
