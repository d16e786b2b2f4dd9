// overcast convert INPUT -o OUT.ovc: baked data to a shipping container.
//   INPUT.ovc   re-encodes the float authoring sections (bake --keep-authoring), optionally to a
//               pinned container version (--format-version); unknown optional sections are kept.
//   INPUT.json / INPUT.csv   probe data from another baker (spec/interchange.md).
//   INPUT.gltf / INPUT.glb --probes P.ovc   baked RGB vertex lighting to hybrid luminance
//               (convert_gltf.hpp).
// Prints a quality report (per record kind, mean and max error against the input) and the bytes
// before and after.
#include <nlohmann/json.hpp>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <system_error>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/format/version.hpp>
#include "convert_gltf.hpp"
#include "tools_budget.hpp"
#include "tools_convert.hpp"
#include "tools_interchange.hpp"

namespace overcast::cli {
namespace {

struct ConvertArgs {
  std::string input;
  std::string output;
  std::string format_version;
  std::string rays;
  std::string probes;
  std::optional<float> occlusion_max_distance;
  float cell_size = 16.0f;
  bool keep_authoring = false;
  bool dering = false;
  std::optional<std::string> occlusion_model;  // interchange rays only
  bool compress = false;
  bool json = false;
};

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

bool read_file(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return static_cast<bool>(in) || in.eof();
}

// "1.0" -> (1, 0): two decimal integers and a dot, nothing else; only versions this build can
// write are accepted. `why` does not name the option (CLI11 prefixes it).
bool parse_version(const std::string& text, std::uint16_t& major, std::uint16_t& minor, std::string& why) {
  unsigned ma = 0, mi = 0;
  const char* end = text.data() + text.size();
  const auto [dot, e1] = std::from_chars(text.data(), end, ma);
  bool ok = e1 == std::errc() && dot != text.data() && dot != end && *dot == '.';
  if (ok) {
    const auto [last, e2] = std::from_chars(dot + 1, end, mi);
    ok = e2 == std::errc() && last == end && last != dot + 1;
  }
  if (!ok) {
    why = "'" + text + "' is not MAJOR.MINOR";
    return false;
  }
  const std::string writable = "this build writes container " + std::to_string(format::kContainerVersionMajor) +
                               ".0 to " + std::to_string(format::kContainerVersionMajor) + "." +
                               std::to_string(format::kContainerVersionMinor);
  if (ma != format::kContainerVersionMajor || mi > format::kContainerVersionMinor) {
    why = text + ": " + writable;
    return false;
  }
  major = static_cast<std::uint16_t>(ma);
  minor = static_cast<std::uint16_t>(mi);
  return true;
}

int run_convert(const ConvertArgs& args) {
  const char* cmd = "convert";
  format::BakeWriteOptions write;
  write.compress_records = args.compress;
  if (!args.format_version.empty()) {
    std::string why;
    if (!parse_version(args.format_version, write.container.version_major, write.container.version_minor, why)) {
      print_error(cmd, "--format-version: " + why);  // CLI11 has checked it already
      return kExitBadInput;
    }
  }
  std::error_code ec;
  const auto bytes_before = std::filesystem::file_size(args.input, ec);
  if (ec) {
    print_error(cmd, args.input + ": cannot read (" + ec.message() + ")");
    return kExitBadInput;
  }
  tools::ConvertOptions options;
  options.cell_size = args.cell_size;
  options.keep_authoring = args.keep_authoring;
  options.dering = args.dering;
  if (args.occlusion_model) codec::parse_occlusion_model(*args.occlusion_model, options.occlusion_model);  // CLI11 checked
  const std::string ext = extension(args.input);
  if (args.occlusion_model && ext != ".json" && ext != ".csv") {
    print_error(cmd, "--occlusion-model is for probe data with rays (.json, .csv): a container's or a glTF's occlusion "
                     "is copied as it was baked");
    return kExitBadInput;
  }

  std::vector<tools::RecordQuality> quality;
  format::BakeData out;
  std::string kind;
  std::vector<std::string> notes;
  if (ext == ".gltf" || ext == ".glb") {
    if (args.probes.empty()) {
      print_error(cmd, args.input + ": glTF vertex lighting needs --chroma-from LEVEL.ovc (the probes that give its chroma)");
      return kExitBadInput;
    }
    auto bake = tools::bake_from_gltf_lighting(args.input, args.probes, quality);
    if (!bake) return fail(cmd, bake.error().message, bake.error().code, Stage::kReading);
    out = std::move(*bake);
    kind = "gltf-vertex-lighting";
    for (const auto& q : quality) {
      if (q.kind == "vertex_luminance") notes.push_back("_OVERCAST_LUMINANCE stored as it was exported (base and directional)");
      if (q.kind == "vertex_rgb") notes.push_back("vertex colours stored as hybrid luminance (directional 0)");
    }
    notes.push_back("chroma from the probes of " + args.probes);
  } else if (ext == ".json" || ext == ".csv") {
    std::string text;
    if (!read_file(args.input, text)) {
      print_error(cmd, args.input + ": cannot read");
      return kExitBadInput;
    }
    format::Result<tools::InterchangeData> data = format::Error{};
    if (ext == ".json") {
      if (!args.rays.empty()) {
        print_error(cmd, "--rays is for CSV input; JSON probes carry their rays inline (spec/interchange.md)");
        return kExitBadInput;
      }
      data = tools::parse_interchange_json(text, args.input);
      kind = "interchange-json";
    } else {
      std::string rays;
      if (!args.rays.empty() && !read_file(args.rays, rays)) {
        print_error(cmd, args.rays + ": cannot read");
        return kExitBadInput;
      }
      if (!args.rays.empty() && rays.empty()) {
        print_error(cmd, args.rays + ": empty ray file");
        return kExitBadInput;
      }
      data = tools::parse_interchange_csv(text, args.input, rays, args.rays, args.occlusion_max_distance);
      kind = "interchange-csv";
    }
    if (!data) return fail(cmd, data.error().message, data.error().code, Stage::kReading);
    if (args.occlusion_model && !data->has_rays()) {
      print_error(cmd, args.input + ": --occlusion-model needs probes with rays (there is no occlusion to fit)");
      return kExitBadInput;
    }
    auto bake = tools::bake_from_interchange(*data, options, quality);
    if (!bake) return fail(cmd, args.input + ": " + bake.error().message, bake.error().code, Stage::kReading);
    out = std::move(*bake);
    notes.push_back("probes are stored in streaming-cell order (spec/interchange.md)");
  } else {
    // Anything else must be a container; its content decides, not its name.
    auto container = format::Container::open(args.input);
    if (!container) {
      print_error(cmd, args.input + ": " + error_text(container.error()) +
                           (ext == ".ovc" ? "" : " (inputs are .ovc containers, .json or .csv probe data)"));
      return exit_code(container.error().code, Stage::kReading);
    }
    for (const auto& s : container->sections()) {
      if (auto v = container->verify_section(s); !v) {
        print_error(cmd, args.input + ": " + error_text(v.error()));
        return kExitBadInput;
      }
    }
    auto bake = format::read_bake(*container);
    if (!bake) return fail(cmd, args.input + ": " + error_text(bake.error()), bake.error().code, Stage::kReading);
    auto re = tools::reencode_authoring(*bake, options, quality);
    if (!re) return fail(cmd, args.input + ": " + re.error().message, re.error().code, Stage::kReading);
    out = std::move(*re);
    kind = "container";
    if (quality.empty()) notes.push_back("no authoring sections: records copied unchanged");
    if (!out.unknown_optional.empty()) {
      notes.push_back(std::to_string(out.unknown_optional.size()) + " unknown optional section(s) carried over");
    }
  }

  if (out.occlusion_record_version == codec::kOcclusionRecordVersionBox && !out.occlusion.empty() &&
      write.container.version_minor < 3) {
    notes.push_back("box occlusion (record version 2) folded into blend records for container " +
                    std::to_string(write.container.version_major) + "." + std::to_string(write.container.version_minor));
  }
  auto written = format::write_bake_file(args.output, out, write);
  if (!written) {
    return fail(cmd, args.output + ": " + error_text(written.error()), written.error().code, Stage::kWriting);
  }
  const auto bytes_after = std::filesystem::file_size(args.output, ec);
  const std::string version = std::to_string(write.container.version_major) + "." +
                              std::to_string(write.container.version_minor);

  if (args.json) {
    nlohmann::json j;
    j["input"] = args.input;
    j["input_kind"] = kind;
    j["output"] = args.output;
    j["format_version"] = version;
    j["probes"] = out.probes.size();
    j["vertices"] = out.vertices.size();
    j["bytes_before"] = bytes_before;
    j["bytes_after"] = ec ? 0 : bytes_after;
    j["unknown_sections_carried"] = out.unknown_optional.size();
    j["quality"] = tools::quality_json(quality);
    j["notes"] = notes;
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("%s (%s) -> %s (container %s)\n", args.input.c_str(), kind.c_str(), args.output.c_str(), version.c_str());
    std::printf("%zu probes, %zu vertices\n", out.probes.size(), out.vertices.size());
    if (!quality.empty()) {
      std::printf("\n%-18s %9s %12s %12s  %s\n", "record", "records", "mean error", "max error", "metric");
      for (const auto& q : quality) {
        std::printf("%-18s %9llu %12.4g %12.4g  %s\n", q.kind.c_str(), static_cast<unsigned long long>(q.records), q.mean,
                    q.max, q.metric.c_str());
      }
    }
    std::printf("\nbytes: %s before, %s after", tools::format_bytes(bytes_before).c_str(),
                tools::format_bytes(ec ? 0 : bytes_after).c_str());
    if (!ec && bytes_after > 0) {
      std::printf(" (%.2fx)", static_cast<double>(bytes_before) / static_cast<double>(bytes_after));
    }
    std::printf("\n");
    for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
  }
  return kExitOk;
}

}  // namespace

void register_convert(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "convert",
                                 "Convert baked data (.ovc authoring, JSON/CSV probes) to a shipping container", run_convert);
  sub->add_option("input", args->input, "Input: .ovc with authoring sections, .json/.csv probes (spec/interchange.md), or .gltf/.glb with COLOR_0/_LIGHTING")
      ->required();
  sub->add_option("-o,--output", args->output, "Output container (.ovc), written atomically")->required();
  sub->add_option("--format-version", args->format_version, "Container version to write, MAJOR.MINOR (default: newest)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            std::uint16_t major = 0, minor = 0;
            std::string why;
            return parse_version(text, major, minor, why) ? std::string() : why;
          },
          "MAJOR.MINOR"));
  sub->add_option("--chroma-from,--probes", args->probes,
                  "glTF input: the level (.ovc) whose probes give the vertex lighting its chroma; the output carries its "
                  "probes and cells (--probes: the older name; bake's --probes are probe positions)");
  sub->add_option("--rays", args->rays, "CSV input: ray file probe,dx,dy,dz,distance for the occlusion fit");
  sub->add_option("--occlusion-max-distance", args->occlusion_max_distance, "CSV rays: escaped-ray distance, metres")
      ->check(kPositiveFinite);
  sub->add_option("--cell,--cell-size", args->cell_size,
                  "Streaming cell size for probe data, metres (default 16; --cell as in bake, --cell-size the older name)")
      ->check(kPositiveFinite);
  sub->add_flag("--keep-authoring", args->keep_authoring, "Also store the float input as authoring sections");
  sub->add_flag("--dering", args->dering, "Dering input SH before encoding (codec::sh3_dering)");
  sub->add_option("--occlusion-model", args->occlusion_model,
                  "probe data with rays: blend (record version 1, the default) | box (version 2, container 1.3), as in bake")
      ->check(CLI::IsMember({"blend", "box"}));
  sub->add_flag("--compress", args->compress, "zstd-compress the record sections");
  add_json_flag(*sub, args->json, "Print a JSON report");
}

}  // namespace overcast::cli
