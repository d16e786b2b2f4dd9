#include "cli_common.hpp"

#include <unistd.h>

#include <chrono>
#include <iostream>

namespace overcast::cli {

void print_error(std::string_view command, std::string_view message) {
  std::cerr << "overcast " << command << ": " << message << '\n';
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
