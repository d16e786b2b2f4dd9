// overcast inspect FILE [--json]: version, every section, totals. Reads the table only (cheap on
// big files); `validate` does the full check.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/format/container.hpp>
#include "tools_inspect.hpp"

namespace overcast::cli {
namespace {

struct InspectArgs {
  std::string file;
  bool json = false;
};

int run_inspect(const InspectArgs& a) {
  auto c = format::Container::open(a.file);
  if (!c) {
    return fail("inspect", format::error_code_name(c.error().code) + ": " + c.error().message,
                c.error().code, Stage::kReading);
  }
  const std::string version = std::to_string(c->version_major()) + "." + std::to_string(c->version_minor());
  std::uint64_t stored = 0, decoded = 0;
  for (const auto& s : c->sections()) {
    stored += s.stored_size;
    decoded += s.decoded_size;
  }
  if (a.json) {
    const nlohmann::json j = tools::inspect_json(a.file, *c);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::printf("%s: overcast container %s, %zu sections, %llu bytes\n", a.file.c_str(), version.c_str(),
              c->sections().size(), static_cast<unsigned long long>(c->file_size()));
  std::printf("  %-20s %-8s %-4s %3s %10s %8s %12s %12s\n", "section", "flags", "comp", "ver", "records",
              "rec_B", "stored_B", "decoded_B");
  for (const auto& s : c->sections()) {
    std::printf("  %-20s %-8s %-4s %3u %10llu %8u %12llu %12llu\n", format::section_type_name(s.type).c_str(),
                s.required() ? "required" : "optional", format::compression_name(s.compression).c_str(),
                s.record_version, static_cast<unsigned long long>(s.record_count), s.record_size,
                static_cast<unsigned long long>(s.stored_size), static_cast<unsigned long long>(s.decoded_size));
  }
  std::printf("  %-20s %-8s %-4s %3s %10s %8s %12llu %12llu\n", "total", "", "", "", "", "",
              static_cast<unsigned long long>(stored), static_cast<unsigned long long>(decoded));
  return kExitOk;
}

}  // namespace

void register_inspect(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "inspect", "Show a container's version and sections", run_inspect);
  sub->add_option("file", args->file, "the .ovc file")->required();
  add_json_flag(*sub, args->json, "print JSON (keys: version, sections[], total_bytes)");
}

}  // namespace overcast::cli
