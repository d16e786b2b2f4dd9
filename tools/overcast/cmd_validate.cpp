// overcast validate FILE [--json]: the full check (format::validate_file): header, table, every
// section hash, zstd decode, lighting consistency. Exit 0 valid, 2 invalid or unreadable.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include <overcast/format/container.hpp>
#include "tools_inspect.hpp"

namespace overcast::cli {
namespace {

struct ValidateArgs {
  std::string file;
  bool json = false;
};

int run_validate(const ValidateArgs& a) {
  const format::ValidationReport r = format::validate_file(a.file);
  if (a.json) {
    const nlohmann::json j = tools::validate_json(a.file, r);
    std::cout << j.dump(2) << '\n';
  } else if (r.valid) {
    std::cout << a.file << ": valid\n";
  } else {
    for (const auto& d : r.diagnostics) {
      std::cout << format::error_code_name(d.code) << ": " << d.message << " (at byte " << d.offset << ")\n";
    }
    const bool unreadable = r.diagnostics.size() == 1 && r.diagnostics[0].code == format::ErrorCode::kIo;
    std::cout << a.file << (unreadable ? ": unreadable" : ": invalid") << " (" << r.diagnostics.size() << " problem"
              << (r.diagnostics.size() == 1 ? "" : "s") << ")\n";
  }
  return r.valid ? kExitOk : kExitBadInput;
}

}  // namespace

void register_validate(CLI::App& app, CommandContext& ctx) {
  auto [sub, args] = add_command(app, ctx, "validate",
                                 "Check a container completely (exit 0 valid, 2 invalid)", run_validate);
  sub->add_option("file", args->file, "the .ovc file")->required();
  add_json_flag(*sub, args->json, "print JSON (keys: file, valid, diagnostics[])");
  exit_codes_footer(*sub, "2 also for a container that is not valid (its OVC#### diagnostics printed)");
}

}  // namespace overcast::cli
