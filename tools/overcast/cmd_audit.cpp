#include "cli_common.hpp"

namespace overcast::cli {

void register_audit(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "audit", "Audit a container against a memory budget");
}

}  // namespace overcast::cli
