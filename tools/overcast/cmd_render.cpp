#include "cli_common.hpp"

namespace overcast::cli {

void register_render(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "render", "Render a scene with the baked lighting");
}

}  // namespace overcast::cli
