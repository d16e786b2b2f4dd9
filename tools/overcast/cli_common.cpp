#include "cli_common.hpp"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>
#include <utility>

#include <overcast/format/metadata.hpp>

namespace overcast::cli {

std::string read_text(const std::string& path, bool& ok) {
  std::ifstream in(path, std::ios::binary);
  ok = static_cast<bool>(in);
  std::ostringstream ss;
  if (ok) ss << in.rdbuf();
  return ss.str();
}

void print_error(std::string_view command, std::string_view message) {
  std::cerr << "overcast " << command << ": " << message << '\n';
}

namespace {
// Reading: an input that cannot be opened or parsed is bad input (2); writing: an output that
// cannot be written is an environment failure (1), while a request the writer refuses is still
// bad input. Codes that only a bug or the machine can cause are 1 either way.
constexpr ExitCodeRule kExitCodeTable[] = {
    // format (container layer, spec/container.md)
    {"format", "io", kExitBadInput, kExitFailure},
    {"format", "truncated", kExitBadInput, kExitFailure},
    {"format", "bad_magic", kExitBadInput, kExitFailure},
    {"format", "unsupported_major", kExitBadInput, kExitFailure},
    {"format", "bad_header", kExitBadInput, kExitFailure},
    {"format", "header_checksum", kExitBadInput, kExitFailure},
    {"format", "bad_section_table", kExitBadInput, kExitFailure},
    {"format", "unknown_required", kExitBadInput, kExitFailure},
    {"format", "section_hash", kExitBadInput, kExitFailure},
    {"format", "decompress", kExitBadInput, kExitFailure},
    {"format", "bad_section_content", kExitBadInput, kExitFailure},
    {"format", "buffer_too_small", kExitBadInput, kExitFailure},
    {"format", "not_found", kExitBadInput, kExitFailure},
    {"format", "invalid_argument", kExitBadInput, kExitBadInput},
    {"format", "non_zero_padding", kExitBadInput, kExitFailure},
    // baker
    {"baker", "invalid_argument", kExitBadInput, kExitBadInput},
    {"baker", "bad_input", kExitBadInput, kExitFailure},
    {"baker", "io", kExitBadInput, kExitFailure},
    {"baker", "tracer", kExitFailure, kExitFailure},
    {"baker", "cancelled", kExitFailure, kExitFailure},
    {"baker", "shard_mismatch", kExitMismatch, kExitMismatch},
    {"baker", "internal", kExitFailure, kExitFailure},
    // runtime (a tool opens the world with its default budget: not fitting it is the machine's limit)
    {"runtime", "over_budget", kExitFailure, kExitFailure},
    {"runtime", "invalid_argument", kExitBadInput, kExitBadInput},
    {"runtime", "bad_container", kExitBadInput, kExitFailure},
    {"runtime", "not_resident", kExitFailure, kExitFailure},
    {"runtime", "atlas_full", kExitFailure, kExitFailure},
    {"runtime", "load_failed", kExitBadInput, kExitFailure},
    // render
    {"render", "no_device", kExitFailure, kExitFailure},
    {"render", "vulkan", kExitFailure, kExitFailure},
    {"render", "invalid_argument", kExitBadInput, kExitBadInput},
    {"render", "io", kExitBadInput, kExitFailure},
};
}  // namespace

std::span<const ExitCodeRule> exit_code_table() { return kExitCodeTable; }

ExitCode exit_code_for(std::string_view module, std::string_view code, Stage stage) {
  for (const ExitCodeRule& r : kExitCodeTable) {
    if (r.module == module && r.code == code) return stage == Stage::kReading ? r.reading : r.writing;
  }
  return kExitFailure;
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

namespace {
double now_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(bool enabled) : enabled_(enabled && stderr_is_terminal()) {}

Progress::~Progress() { finish(); }

void Progress::update(std::string_view phase, double fraction, std::string_view detail) {
  if (!enabled_) return;
  const double t = now_seconds();
  if (fraction < 1.0 && t - last_draw_ < 0.1) return;  // at most 10 redraws a second
  last_draw_ = t;
  if (fraction < 0.0) fraction = 0.0;
  if (fraction > 1.0) fraction = 1.0;
  char pct[16];
  std::snprintf(pct, sizeof pct, "%5.1f%%", fraction * 100.0);
  std::cerr << "\r\033[K" << phase << ' ' << pct;
  if (!detail.empty()) std::cerr << "  " << detail;
  std::cerr << std::flush;
  drawn_ = true;
}

void Progress::finish() {
  if (enabled_ && drawn_) std::cerr << "\r\033[K" << std::flush;
  drawn_ = false;
}

std::optional<ImageSize> parse_image_size(std::string_view text) {
  const std::size_t x = text.find_first_of("xX");
  if (x == std::string_view::npos) return std::nullopt;
  const auto side = [](std::string_view s) -> std::optional<std::uint32_t> {
    std::uint32_t v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || v < 1 || v > kMaxImageSide) {
      return std::nullopt;
    }
    return v;
  };
  const auto w = side(text.substr(0, x));
  const auto h = side(text.substr(x + 1));
  if (!w || !h) return std::nullopt;
  return ImageSize{*w, *h};
}

CLI::Option* add_size_option(CLI::App& sub, ImageSize& size, std::string_view why) {
  const std::string dflt = std::to_string(size.width) + "x" + std::to_string(size.height) +
                           (why.empty() ? std::string() : ": " + std::string(why));
  const CLI::Validator valid(
      [](std::string& s) -> std::string {
        if (parse_image_size(s)) return {};
        return "'" + s + "' is not WxH with 1.." + std::to_string(kMaxImageSide) + " pixels per side";
      },
      "WxH");
  return sub
      .add_option_function<std::string>(
          "--size", [&size](const std::string& s) { size = *parse_image_size(s); },
          "image size WxH in pixels, 1.." + std::to_string(kMaxImageSide) + " per side (default " + dflt + ")")
      ->check(valid);
}

CLI::Option* add_json_flag(CLI::App& sub, bool& json, const std::string& what) {
  return sub.add_flag("--json", json, what);
}

void exit_codes_footer(CLI::App& sub, const std::string& extra) {
  sub.footer(std::string(kExitCodesHelp) + ", " + extra + ".");
}

namespace {
/// CLI11's formatter, with one change: an option's default is shown as the other options show it,
/// "(default X)" at the end of its description, not as "=X" after its type.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    std::string out;
    if (!opt->get_option_text().empty()) return " " + opt->get_option_text();
    if (opt->get_type_size() != 0) {
      if (!opt->get_type_name().empty()) out += " " + get_label(opt->get_type_name());
      if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) {
        out += " ...";
      } else if (opt->get_expected_min() > 1) {
        out += " x " + std::to_string(opt->get_expected());
      }
      if (opt->get_required()) out += " " + get_label("REQUIRED");
    }
    if (!opt->get_envname().empty()) out += " (" + get_label("Env") + ":" + opt->get_envname() + ")";
    for (const char* kind : {"Needs", "Excludes"}) {
      const auto& others = std::string_view(kind) == "Needs" ? opt->get_needs() : opt->get_excludes();
      if (others.empty()) continue;
      out += " " + get_label(kind) + ":";
      for (const CLI::Option* o : others) out += " " + o->get_name();
    }
    return out;
  }
  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string desc = opt->get_description();
    const std::string dflt = opt->get_default_str();
    if (!dflt.empty() && desc.find("(default") == std::string::npos && desc.find("; default") == std::string::npos) {
      desc += " (default " + dflt + ")";
    }
    return desc;
  }
};
}  // namespace

std::shared_ptr<CLI::Formatter> help_formatter() { return std::make_shared<HelpFormatter>(); }

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

CLI::Option* add_any_scene_flag(CLI::App& sub, bool& any_scene) {
  return sub.add_flag("--any-scene", any_scene,
                      "take a --scene other than the one the level was baked from (its file hash differs): a warning "
                      "instead of exit 2");
}

std::string check_scene(std::string_view metadata_json, const std::string& level_path, const std::string& scene_path,
                        std::uint64_t scene_hash) {
  const format::BakeMetadata meta = format::read_bake_metadata(metadata_json);
  if (!meta.source) return {};
  const std::string& recorded = meta.source->xxh3;
  if (recorded == hex64(0) || recorded == hex64(scene_hash)) return {};
  const std::string& name = meta.source->file;
  return scene_path + " is not the scene " + level_path + " was baked from (that was '" + name + "', xxh3 " + recorded +
         "; this file's xxh3 is " + hex64(scene_hash) + "; --any-scene takes it anyway)";
}

int accept_scene(std::string_view command, std::string_view metadata_json, const std::string& level_path,
                 const std::string& scene_path, std::uint64_t scene_hash, bool any_scene) {
  const std::string wrong = check_scene(metadata_json, level_path, scene_path, scene_hash);
  if (wrong.empty()) return kExitOk;
  print_error(command, any_scene ? "warning: " + wrong : wrong);
  return any_scene ? kExitOk : kExitBadInput;
}

namespace {
// A validator accepting a finite number v for which ok(v) holds; `want` names the condition.
template <class Ok>
CLI::Validator number_check(Ok ok, std::string want, std::string name) {
  return CLI::Validator(
      [ok, want = std::move(want)](std::string& s) -> std::string {
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v) || !ok(v)) {
          return "'" + s + "' is not " + want;
        }
        return {};
      },
      std::move(name));
}
}  // namespace

const CLI::Validator kFinite = number_check([](double) { return true; }, "a finite number", "FINITE");
const CLI::Validator kPositiveFinite = number_check([](double v) { return v > 0.0; }, "a finite number > 0", "POSITIVE");
const CLI::Validator kNonNegativeFinite =
    number_check([](double v) { return v >= 0.0; }, "a finite number >= 0", "NONNEGATIVE");

CLI::Option* add_number_list_option(CLI::App& sub, const std::string& name, std::vector<float>& values,
                                    std::size_t count, const std::string& help) {
  return sub.add_option(name, values, help)
      ->delimiter(',')
      ->expected(static_cast<int>(count))
      ->check(kFinite)
      ->type_name("N,N,...");
}

void register_unavailable(CLI::App& app, CommandContext& ctx, const std::string& name,
                          const std::string& summary) {
  CLI::App* sub = app.add_subcommand(name, summary + " (not yet available in this build)");
  sub->allow_extras();
  sub->callback([&ctx, name] {
    print_error(name, "not yet available in this build");
    ctx.exit_code = kExitFailure;
  });
}

}  // namespace overcast::cli
