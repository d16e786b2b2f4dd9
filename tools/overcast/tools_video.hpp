// MP4 from `overcast play`'s PNG frames through Debian's ffmpeg (tools/bootstrap.sh installs it):
// found on $PATH, run directly (no shell), its output written to a temporary name in the same
// folder, fsynced and renamed, so a failed or killed encode leaves no half-written video.
#pragma once

#include <cstdint>
#include <string>

#include <overcast/format/result.hpp>

namespace overcast::tools {

/// The path of an executable `ffmpeg` in $PATH, or empty.
std::string find_ffmpeg();

/// Encodes `dir`/frame_0000.png .. frame_(frames-1).png at `fps` into `out`: H.264 (libx264,
/// CRF 18, one thread: the same bytes on every run of the same ffmpeg), yuv420p, odd sizes padded
/// to even. kIo naming `out` and ffmpeg's last message when it fails.
format::Result<void> encode_mp4(const std::string& ffmpeg, const std::string& dir, std::uint32_t frames, float fps,
                                const std::string& out);

}  // namespace overcast::tools
