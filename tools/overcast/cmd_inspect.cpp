#include "cli_common.hpp"

namespace overcast::cli {

void register_inspect(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "inspect", "Show a container's version and sections");
}

}  // namespace overcast::cli
