// The frame loop of `overcast play` and `overcast demo`'s fly-through: a Player along a camera
// path into a folder: frame_NNNN.png (or .exr), play.mp4 (Debian's ffmpeg, PNG frames only),
// stats.json (one object per frame) and stats.svg (its chart, as `report --play` draws it).
#pragma once

#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include <overcast/render/renderer.hpp>

#include "tools_play.hpp"

namespace overcast::cli {

struct PlayFolderOptions {
  std::string level, scene, output;  ///< the files (for stats.json) and the folder (created)
  float fps = 30.0f;
  bool exr = false;
  bool mp4 = true;
  std::string mp4_off_reason;  ///< said when mp4 is false
  bool progress = true;        ///< a progress bar on a terminal
};

struct PlayFolderResult {  // NOLINT(bugprone-exception-escape): the implicit members are nlohmann::json's and std::string's; nothing here adds a throw
  nlohmann::json stats;    ///< what stats.json holds
  std::string stats_text;  ///< its bytes
  bool video = false;      ///< play.mp4 written
  std::string video_note;  ///< why not, when not
};

/// Plays `path` into options.output. Returns the exit code: 0, 2 for a frame the player refused,
/// 1 (or the write's code) for a file not written, the message printed as `command`'s.
int play_to_folder(const char* command, tools::Player& player, render::Renderer& renderer,
                   std::span<const tools::PlayCamera> path, const PlayFolderOptions& options, PlayFolderResult& out);

/// One frame of stats.json.
nlohmann::json play_frame_json(const tools::PlayFrame& f, const std::string& image);

}  // namespace overcast::cli
