#include "tools_video.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

extern char** environ;  // NOLINT: POSIX

namespace overcast::tools {

namespace {
format::Error io_error(const std::string& what) { return format::Error{format::ErrorCode::kIo, 0, what}; }

// The last non-empty line of a file (ffmpeg's error), at most 300 characters.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.size() > 300 ? last.substr(0, 300) : last;
}

bool fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

std::string find_ffmpeg() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::string_view rest(path);
  while (!rest.empty()) {
    const std::size_t colon = rest.find(':');
    const std::string_view dir = rest.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
    if (dir.empty()) continue;  // the current folder is not searched
    std::string candidate = std::string(dir) + "/ffmpeg";
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

format::Result<void> encode_mp4(const std::string& ffmpeg, const std::string& dir, std::uint32_t frames, float fps,
                                const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path target(out);
  const std::string partial = (target.parent_path() / ("." + target.filename().string() + ".partial")).string();
  const std::string log = partial + ".log";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.9g", static_cast<double>(fps));
  const std::string pattern = (fs::path(dir) / "frame_%04d.png").string();
  const std::string count = std::to_string(frames);
  std::vector<std::string> args = {ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", rate, "-start_number", "0",
                                   "-i", pattern, "-frames:v", count, "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt", "yuv420p",
                                   "-threads", "1", "-movflags", "+faststart", "-f", "mp4", partial};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  std::error_code ec;
  if (spawned != 0) {
    fs::remove(log, ec);
    return io_error(out + ": cannot run " + ffmpeg + " (" + std::strerror(spawned) + ")");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string message = last_line(log);
  fs::remove(log, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(partial, ec);
    return io_error(out + ": ffmpeg failed" + (message.empty() ? std::string() : ": " + message));
  }
  // Durable before it takes the name, and the rename itself durable.
  if (!fsync_path(partial, O_RDONLY)) {
    fs::remove(partial, ec);
    return io_error(out + ": cannot fsync the encoded video");
  }
  fs::rename(partial, target, ec);
  if (ec) {
    fs::remove(partial, ec);
    return io_error(out + ": cannot rename the encoded video into place");
  }
  const std::string parent = target.parent_path().empty() ? "." : target.parent_path().string();
  if (!fsync_path(parent, O_RDONLY | O_DIRECTORY)) return io_error(out + ": cannot fsync its folder");
  return {};
}

}  // namespace overcast::tools
