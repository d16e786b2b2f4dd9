// Command-line options that mean the same wherever a command renders (render, play).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <overcast/render/renderer.hpp>

namespace overcast::cli {

/// --features LIST (render::Features::parse: all, none, or a list like -masking,-cone); a bad
/// list is a parse error naming what is wrong, before the command runs.
inline CLI::Option* add_features_option(CLI::App& sub, std::string& features) {
  return sub
      .add_option("--features", features,
                  "all, none, or a list like -masking,-cone (masking, dominant, dering, occlusion, object_shadow, "
                  "hybrid, cone, cone_dominant, cone_direct)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            auto f = render::Features::parse(text);
            return f ? std::string() : f.error().message;
          },
          "LIST"));
}

}  // namespace overcast::cli
