#include "cli_common.hpp"

namespace overcast::cli {

void register_convert(CLI::App& app, CommandContext& ctx) {
  register_unavailable(app, ctx, "convert", "Convert baked data into a shipping container");
}

}  // namespace overcast::cli
