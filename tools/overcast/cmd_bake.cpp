#include "cli_common.hpp"

namespace overcast::cli {

void register_bake(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "bake", "Bake probe and vertex lighting for a glTF scene");
}

}  // namespace overcast::cli
