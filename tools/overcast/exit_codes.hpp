// The typed forms of the CLI's exit-code table (cli_common.hpp, exit_code_table): a module's error
// code, and whether the command was reading its inputs or writing its output, to the exit code.
// Header-only over the modules' result headers, for the subcommands (which link every module).
#pragma once

#include <string>
#include <string_view>

#include "cli_common.hpp"
#include <overcast/baker/result.hpp>
#include <overcast/format/result.hpp>
#include <overcast/render/result.hpp>
#include <overcast/runtime/status.hpp>

namespace overcast::cli {

inline ExitCode exit_code(format::ErrorCode code, Stage stage) { return exit_code_for("format", format::name(code), stage); }
inline ExitCode exit_code(baker::ErrorCode code, Stage stage) { return exit_code_for("baker", baker::name(code), stage); }
inline ExitCode exit_code(runtime::Errc code, Stage stage) { return exit_code_for("runtime", runtime::name(code), stage); }
inline ExitCode exit_code(render::ErrorCode code, Stage stage) { return exit_code_for("render", render::name(code), stage); }

/// Prints "overcast <command>: <message>" and returns the table's exit code for `code` at `stage`:
/// how a command gives up on a module's error.
template <class Code>
ExitCode fail(std::string_view command, const std::string& message, Code code, Stage stage) {
  print_error(command, message);
  return exit_code(code, stage);
}

/// A container-layer error as the tools print it: "OVC0009 at byte 96: ..." for what the
/// container layer found in a file, the bare message for a refused argument (no OVC code: the
/// problem is the command line, not a container).
inline std::string error_text(const format::Error& e) {
  return e.code == format::ErrorCode::kInvalidArgument ? e.message : format::to_string(e);
}

/// A baker error as the tools print it: its message (the baker's messages name the file or setting).
inline const std::string& error_text(const baker::Error& e) { return e.message; }

}  // namespace overcast::cli
