// Shared pieces of the overcast command-line tool: exit codes, error output, progress.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace overcast::cli {

/// Documented exit codes of every subcommand (README, "Exit codes").
enum ExitCode : int {
  kExitOk = 0,          ///< success
  kExitFailure = 1,     ///< environment or internal failure (I/O error writing output, no device)
  kExitBadInput = 2,    ///< bad input: arguments, unreadable or invalid files
  kExitOverBudget = 3,  ///< audit: the data does not fit the budget; bake: the estimated peak memory is over --max-memory
  kExitMismatch = 4,    ///< merge: valid shard files that do not make one bake (other scene/settings/seed/N, gap, overlap)
};

/// What a command was doing when a module returned an error: reading its inputs (a file that
/// cannot be opened is bad input) or writing its output (a file that cannot be written is an
/// environment failure).
enum class Stage { kReading, kWriting };

/// One row of the table from module error codes to exit codes: `module` and `code` are the
/// module's namespace and the name() of its code ("format", "io").
struct ExitCodeRule {
  std::string_view module;
  std::string_view code;
  ExitCode reading;  ///< the exit code when the error came from reading the command's inputs
  ExitCode writing;  ///< the exit code when it came from writing the command's output
};

/// The one table every command's exit code for a module error comes from (README, "Exit
/// codes"); a row for every error code of format, baker, runtime and render.
std::span<const ExitCodeRule> exit_code_table();

/// The table's exit code for `code` of `module` at `stage`; kExitFailure for a code it does not
/// list. exit_codes.hpp has the typed forms (exit_code(format::ErrorCode, Stage), ...).
ExitCode exit_code_for(std::string_view module, std::string_view code, Stage stage);

/// Where a subcommand stores its exit code; set from its CLI11 callback.
struct CommandContext {
  int exit_code = kExitOk;
};

/// Prints "overcast <command>: <message>" to stderr.
void print_error(std::string_view command, std::string_view message);
/// A small text input (a camera path, a points file) read whole; ok false when it cannot be read.
std::string read_text(const std::string& path, bool& ok);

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

// Option helpers: the rules live in CLI11 (validators, delimiters, counts), so a bad argument is a
// CLI11 parse error: "<option>: <problem>" on stderr and exit code kExitBadInput, before the
// subcommand runs.

/// Image sizes (`render --size`, `demo --size`): WxH, each side 1..kMaxImageSide pixels.
inline constexpr std::uint32_t kMaxImageSide = 8192;
struct ImageSize {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};
/// "640x360" (or "640X360"): two decimal integers 1..kMaxImageSide, nothing else (no sign, no
/// spaces, no trailing text).
std::optional<ImageSize> parse_image_size(std::string_view text);
/// --size WxH into `size` (which holds the default, shown in the help with `why`, the reason for
/// this command's default).
CLI::Option* add_size_option(CLI::App& sub, ImageSize& size, std::string_view why);

/// --json: print the command's report as JSON on stdout. `what` says what the JSON holds.
CLI::Option* add_json_flag(CLI::App& sub, bool& json, const std::string& what = "print the report as JSON");

/// 16 lower-case hex digits: how the metadata writes a 64-bit file hash (source.xxh3).
std::string hex64(std::uint64_t v);

/// The --help formatter of the tool (set on the app before the commands are added): every
/// option's default reads "(default X)" at the end of its description.
std::shared_ptr<CLI::Formatter> help_formatter();

/// --any-scene: what render, export, play and report do when --scene is not the scene the level
/// was baked from (check_scene): a warning instead of exit 2.
CLI::Option* add_any_scene_flag(CLI::App& sub, bool& any_scene);

/// Empty when `scene_path`, whose file hash is `scene_hash`, is the scene the level at
/// `level_path` was baked from by the level's metadata (`source.xxh3`; a level that records no
/// hash, or 0, takes any scene); else the message naming both files and both hashes.
std::string check_scene(std::string_view metadata_json, const std::string& level_path, const std::string& scene_path,
                        std::uint64_t scene_hash);
/// check_scene as the commands apply it: kExitOk when the scene is the bake's; otherwise, with
/// `any_scene`, kExitOk after a warning, and without, kExitBadInput after the error, both printed
/// for `command`.
int accept_scene(std::string_view command, std::string_view metadata_json, const std::string& level_path,
                 const std::string& scene_path, std::uint64_t scene_hash, bool any_scene);

/// A comma list of exactly `count` finite numbers ("ex,ey,ez,..."), into `values`.
CLI::Option* add_number_list_option(CLI::App& sub, const std::string& name, std::vector<float>& values,
                                    std::size_t count, const std::string& help);

/// Number checks that, unlike CLI::PositiveNumber and CLI::NonNegativeNumber, refuse "inf" and
/// "nan" and say what they want: finite; finite and > 0; finite and >= 0.
extern const CLI::Validator kFinite;
extern const CLI::Validator kPositiveFinite;
extern const CLI::Validator kNonNegativeFinite;

/// A subcommand added by add_command, and the arguments its options fill in.
template <class Args>
struct Command {
  CLI::App* sub;
  Args* args;  ///< owned by the subcommand's callback, so it lives as long as the app
};

/// The exit codes every command shares (README, Exit codes), the --help footer add_command
/// gives each command; a command with more says so with exit_codes_footer(sub, extra).
inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 ok, 1 environment or internal failure (an output that cannot be written, no Vulkan\n"
    "device, out of memory), 2 bad input (arguments, unreadable or invalid files)";
/// kExitCodesHelp, then `extra` ("3 over budget") as the footer of `sub`.
void exit_codes_footer(CLI::App& sub, const std::string& extra);

/// Adds subcommand `name` to `parent` with the arguments `run` takes: the subcommand's options
/// fill them in, and its callback runs `run` on them and stores the exit code in `ctx`. Its --help
/// ends with kExitCodesHelp.
template <class Args>
Command<Args> add_command(CLI::App& parent, CommandContext& ctx, const std::string& name, const std::string& summary,
                          int (*run)(const Args&)) {
  auto args = std::make_shared<Args>();
  CLI::App* sub = parent.add_subcommand(name, summary);
  sub->footer(std::string(kExitCodesHelp) + ".");
  sub->callback([args, run, &ctx] { ctx.exit_code = run(*args); });
  return {sub, args.get()};
}

// Each subcommand registers itself on the app: register_<name> is defined in cmd_<name>.cpp.
using RegisterCommand = void(CLI::App& app, CommandContext& ctx);
RegisterCommand register_bake, register_convert, register_inspect, register_validate, register_audit, register_sample,
    register_render, register_export, register_demo, register_compare, register_merge, register_generate, register_report,
    register_play;

/// For commands not in this build yet: registers `name` so that it answers clearly.
void register_unavailable(CLI::App& app, CommandContext& ctx, const std::string& name,
                          const std::string& summary);

}  // namespace overcast::cli
