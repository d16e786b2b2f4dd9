// Shared pieces of the overcast command-line tool: exit codes, error output, progress.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <string_view>

namespace overcast::cli {

/// Documented exit codes of every subcommand (README, "Exit codes").
enum ExitCode : int {
  kExitOk = 0,          ///< success
  kExitFailure = 1,     ///< environment or internal failure (I/O error writing output, no device)
  kExitBadInput = 2,    ///< bad input: arguments, unreadable or invalid files
  kExitOverBudget = 3,  ///< audit: the data does not fit the budget; bake: the estimated peak memory is over --max-memory
  kExitMismatch = 4,    ///< merge: valid shard files that do not make one bake (other scene/settings/seed/N, gap, overlap)
};

/// Where a subcommand stores its exit code; set from its CLI11 callback.
struct CommandContext {
  int exit_code = kExitOk;
};

/// Prints "overcast <command>: <message>" to stderr.
void print_error(std::string_view command, std::string_view message);

/// True when stderr is a terminal (progress is drawn only then).
bool stderr_is_terminal();

/// A one-line progress display on stderr, redrawn in place; silent when stderr is not a terminal
/// or when disabled. Thread-compatible (call from one thread).
class Progress {
 public:
  explicit Progress(bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  /// fraction in [0, 1]; detail is appended after the percentage (e.g. "1.2 Mrays/s, 12 s left").
  void update(std::string_view phase, double fraction, std::string_view detail = {});
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
  double last_draw_ = -1.0;
};

// Each subcommand registers itself on the app. Declared here, defined in cmd_<name>.cpp.
void register_bake(CLI::App& app, CommandContext& ctx);
void register_convert(CLI::App& app, CommandContext& ctx);
void register_inspect(CLI::App& app, CommandContext& ctx);
void register_validate(CLI::App& app, CommandContext& ctx);
void register_audit(CLI::App& app, CommandContext& ctx);
void register_sample(CLI::App& app, CommandContext& ctx);
void register_render(CLI::App& app, CommandContext& ctx);
void register_export(CLI::App& app, CommandContext& ctx);
void register_demo(CLI::App& app, CommandContext& ctx);
void register_compare(CLI::App& app, CommandContext& ctx);
void register_merge(CLI::App& app, CommandContext& ctx);

/// For commands not in this build yet: registers `name` so that it answers clearly.
void register_unavailable(CLI::App& app, CommandContext& ctx, const std::string& name,
                          const std::string& summary);

}  // namespace overcast::cli
