// overcast merge SHARD... -o OUT.ovc: checks that shard files (bake --shard K/N, spec/shard.md)
// make one bake and writes the container a single-run bake with the same scene, settings and
// seed writes, byte for byte (atomically). Exit 0 ok, 1 I/O failure writing, 2 a shard file that
// cannot be read or is not a valid shard file, 4 valid shard files that do not make one bake
// (other scene, settings, seed or N; a gap; an overlap). Nothing is written unless it succeeds.
#include <chrono>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "bake_report.hpp"
#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/baker/bake.hpp>
#include <overcast/baker/shard.hpp>

namespace overcast::cli {
namespace {

struct MergeArgs {
  std::vector<std::string> shards;
  std::string output;
  bool json = false;
};

int fail_json(bool json, const std::string& error, int code) {
  if (json) {
    nlohmann::ordered_json j;
    j["error"] = error;
    j["output"] = nullptr;
    std::cout << j.dump(2) << '\n';
  }
  return code;
}

int run_merge(const MergeArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<baker::ShardData> shards;
  shards.reserve(a.shards.size());
  for (const std::string& path : a.shards) {
    auto sd = baker::read_shard_file(path);
    if (!sd) {
      const std::string message = path + ": " + sd.error().message;
      print_error("merge", message);
      return fail_json(a.json, message, exit_code(sd.error().code, Stage::kReading));
    }
    shards.push_back(std::move(*sd));
  }
  if (auto ok = baker::check_shards(shards, a.shards); !ok) {
    print_error("merge", ok.error().message);
    return fail_json(a.json, ok.error().message, exit_code(ok.error().code, Stage::kReading));
  }
  auto merged = baker::merge_shards(shards);
  if (!merged) {
    print_error("merge", merged.error().message);
    return fail_json(a.json, merged.error().message, exit_code(merged.error().code, Stage::kReading));
  }
  shards.clear();
  auto written = baker::write_bake(a.output, *merged);
  if (!written) {
    const std::string message = a.output + ": " + written.error().message;
    print_error("merge", message);
    return fail_json(a.json, message, exit_code(written.error().code, Stage::kWriting));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const baker::BakeReport& r = merged->report;
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    j["shards"] = a.shards.size();
    put_bake_report(j, r);
    j["seconds"] = seconds;
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << a.output << ": " << a.shards.size() << " shards merged: " << r.probes << " probes (" << r.invalid_probes
              << " invalid, " << r.moved_probes << " moved, " << r.refined_probes << " refined), " << r.vertices << " vertices ("
              << r.meshes << " meshes, " << r.meshes_lit_by_probes << " lit by probes), " << r.rays_traced << " rays traced, in "
              << seconds << " s\n";
  }
  return kExitOk;
}

}  // namespace

void register_merge(CLI::App& app, CommandContext& ctx) {
  auto [sub, a] = add_command(app, ctx, "merge",
                              "Merge the shard files of a sharded bake (bake --shard K/N) into one container", run_merge);
  sub->add_option("shards", a->shards, "the N shard files, any order")->required();
  sub->add_option("-o,--output", a->output, "the .ovc file to write")->required();
  add_json_flag(*sub, a->json,
                "print a JSON summary (output, shards, probes, invalid_probes, moved_probes, vertices, meshes, "
                "meshes_lit_by_probes, rays_traced, seconds; on failure error and output null)");
  sub->footer(
      "The files must be shards 0..N-1 of one bake: the same scene (hash), settings, seed and N, each\n"
      "shard once. The container written is byte-identical to `overcast bake` without --shard with the\n"
      "same scene, settings and seed. Nothing is written unless every check passes (spec/shard.md).\n"
      "Exit codes: 0 ok, 1 I/O failure writing the output, 2 a file that is unreadable or not a valid\n"
      "shard file, 4 shard files that do not make one bake (mismatch, gap or overlap).");
}

}  // namespace overcast::cli
