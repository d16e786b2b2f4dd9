#include "cli_common.hpp"

namespace overcast::cli {

void register_validate(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "validate", "Check a container completely");
}

}  // namespace overcast::cli
