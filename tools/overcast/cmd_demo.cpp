#include "cli_common.hpp"

namespace overcast::cli {

void register_demo(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "demo", "Bake, audit and render the built-in scene");
}

}  // namespace overcast::cli
