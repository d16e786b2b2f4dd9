#include "cli_common.hpp"

namespace overcast::cli {

void register_sample(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "sample", "Sample baked irradiance at points");
}

}  // namespace overcast::cli
