// overcast: bake, convert, inspect, validate, audit, sample, render, export, demo, compare, merge, generate,
// report, play.
#include <exception>
#include <new>
#include <iostream>

#include "cli_common.hpp"
#include <overcast/format/version.hpp>
#include <overcast/version.hpp>

// Before parse() the set-up only allocates; parse() and the commands run inside the try below, and
// a std::bad_alloc during set-up ends the process.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): see above
  using namespace overcast::cli;
  CLI::App app{"overcast: bakes, encodes, audits and streams baked ambient lighting"};
  app.name("overcast");
  app.formatter(help_formatter());
  app.set_version_flag(
      "--version",
      std::string("overcast ") + overcast::kToolVersion + "\ncontainer format " +
          std::to_string(overcast::format::kContainerVersionMajor) + "." +
          std::to_string(overcast::format::kContainerVersionMinor) + " (newest written)");
  app.require_subcommand(1);

  CommandContext ctx;
  register_bake(app, ctx);
  register_convert(app, ctx);
  register_inspect(app, ctx);
  register_validate(app, ctx);
  register_audit(app, ctx);
  register_sample(app, ctx);
  register_render(app, ctx);
  register_export(app, ctx);
  register_demo(app, ctx);
  register_compare(app, ctx);
  register_merge(app, ctx);
  register_generate(app, ctx);
  register_report(app, ctx);
  register_play(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    // Hostile sizes are refused before anything is allocated (spec/container.md section 4);
    // this is a real shortage: the inputs need more memory than the machine gives.
    std::string what = "overcast";
    for (const CLI::App* sub : app.get_subcommands()) {
      what += " " + sub->get_name();
      for (const CLI::Option* opt : sub->get_options()) {
        if (opt->get_positional() && opt->count() > 0) what += " " + opt->as<std::string>();
      }
    }
    std::cerr << what << ": out of memory (std::bad_alloc): the input needs more memory than is available\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "overcast: internal error: " << e.what() << '\n';
    return kExitFailure;
  }
  return ctx.exit_code;
}
