#include "cli_common.hpp"

namespace overcast::cli {

void register_export(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "export", "Write the scene with baked vertex lighting as glTF");
}

}  // namespace overcast::cli
