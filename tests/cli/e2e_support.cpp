#include "e2e_support.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>

namespace overcast::clitest {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

nlohmann::json RunResult::json() const {
  auto j = nlohmann::json::parse(out, nullptr, false);
  if (j.is_discarded()) {
    ADD_FAILURE() << "stdout is not JSON:\n" << out << "\nstderr:\n" << err;
    return nullptr;
  }
  return j;
}

std::string overcast_binary() { return std::string(OVERCAST_BINARY_DIR) + "/bin/overcast"; }

namespace {

// Runs argv[0] with argv (no shell unless argv is one), stdin from /dev/null, stdout and stderr
// into files read back; the exit code (128 + signal when killed) and the child's peak RSS.
RunResult run_process(const std::vector<std::string>& argv_s) {
  static int counter = 0;
  const std::string base =
      ::testing::TempDir() + "overcast_run_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string out = base + ".out", err = base + ".err";
  RunResult r;
  std::vector<char*> argv;
  std::vector<std::string> copy = argv_s;
  argv.reserve(copy.size() + 1);
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int in_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (in_fd < 0 || out_fd < 0 || err_fd < 0) {
    ADD_FAILURE() << "cannot open the output files " << base << ".*";
    return r;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {  // only async-signal-safe calls until exec
    if (::dup2(in_fd, 0) < 0 || ::dup2(out_fd, 1) < 0 || ::dup2(err_fd, 2) < 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(in_fd);
  ::close(out_fd);
  ::close(err_fd);
  int status = 0;
  struct rusage ru {};
  if (pid < 0 || ::wait4(pid, &status, 0, &ru) != pid) {
    ADD_FAILURE() << "cannot run " << argv_s.front();
    return r;
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.max_rss_kib = ru.ru_maxrss;
  r.out = read_text(out);
  r.err = read_text(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

}  // namespace

RunResult run_overcast(const std::string& args) {
  // The shell splits and unquotes `args`, then exec replaces it: the rusage is the tool's own.
  return run_process({"/bin/sh", "-c", "exec " + quote(overcast_binary()) + " " + args});
}

RunResult run_overcast_argv(const std::vector<std::string>& args) {
  std::vector<std::string> argv{overcast_binary()};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv);
}

std::string scratch_dir(const std::string& name) {
  // The pid keeps tests of one suite apart when ctest runs them in parallel processes.
  std::string dir = ::testing::TempDir() + "overcast_cli_" + name + "_" + std::to_string(::getpid()) + "/";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) { return std::filesystem::exists(path); }

std::uint64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto s = std::filesystem::file_size(path, ec);
  return ec ? 0 : s;
}

format::BakeData row_of_cells(std::uint32_t cells, float pitch, std::uint32_t probes_per_cell,
                              std::uint32_t meshes_per_cell, std::uint32_t vertices_per_mesh, bool occlusion) {
  format::BakeData d;
  d.metadata_json = R"({"fixture":"row_of_cells"})";
  d.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  d.layout.occlusion_max_distance = occlusion ? 4.0f : 0.0f;
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(3.544908f);
  d.streaming.cell_size = pitch;
  for (std::uint32_t c = 0; c < cells; ++c) {
    format::StreamingCell cell;
    cell.coord[0] = static_cast<std::int32_t>(c);
    cell.first_probe = c * probes_per_cell;
    cell.probe_count = probes_per_cell;
    cell.first_mesh = c * meshes_per_cell;
    cell.mesh_count = meshes_per_cell;
    cell.first_vertex = std::uint64_t{c} * meshes_per_cell * vertices_per_mesh;
    cell.vertex_count = std::uint64_t{meshes_per_cell} * vertices_per_mesh;
    const float x0 = static_cast<float>(c) * pitch;
    cell.bounds_min[0] = x0;
    cell.bounds_max[0] = x0 + 1.0f;
    cell.bounds_max[1] = 1.0f;
    cell.bounds_max[2] = 1.0f;
    for (std::uint32_t p = 0; p < probes_per_cell; ++p) {
      format::ProbePosition pos;
      pos.position[0] = x0 + static_cast<float>(p) / static_cast<float>(std::max(probes_per_cell, 1u));
      pos.position[1] = 0.5f;
      pos.position[2] = 0.5f;
      d.probes.push_back(pos);
      d.probe_sh.push_back(codec::encode_probe_sh(sky));
      if (occlusion) d.occlusion.push_back(codec::OcclusionRecord{0x0123456789abcdefull});
    }
    for (std::uint32_t m = 0; m < meshes_per_cell; ++m) {
      format::MeshEntry e;
      e.gltf_node = c * meshes_per_cell + m;
      e.gltf_mesh = e.gltf_node;
      e.vertex_count = vertices_per_mesh;
      e.first_vertex = d.vertices.size();
      e.cell = c;
      d.meshes.push_back(e);
      for (std::uint32_t v = 0; v < vertices_per_mesh; ++v) {
        d.vertices.push_back(codec::encode_vertex_luminance({1.0f, 0.5f}));
      }
    }
    d.cells.push_back(cell);
  }
  return d;
}

RowBytes row_bytes(std::uint32_t cells, std::uint32_t probes_per_cell, std::uint32_t meshes_per_cell,
                   std::uint32_t vertices_per_mesh, bool occlusion, std::uint64_t index_bytes_per_probe,
                   std::uint64_t atlas_bytes) {
  RowBytes b;
  b.per_cell = std::uint64_t{probes_per_cell} * (16 + 24 + (occlusion ? 8 : 0) + index_bytes_per_probe) +
               std::uint64_t{meshes_per_cell} * 32 + std::uint64_t{meshes_per_cell} * vertices_per_mesh * 4 +
               72;  // its streaming index entry
  // The layout and streaming index headers, the lookup's one row (every cell has z = y = 0).
  b.fixed = 64 + 32 + 16 + atlas_bytes;
  b.total = b.fixed + cells * b.per_cell;
  return b;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Child::Child(const std::vector<std::string>& args, const SpawnOptions& o) {
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  const std::string binary = std::string(OVERCAST_BINARY_DIR) + "/bin/overcast";
  std::vector<std::string> argv_s{binary};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_s.size() + 1);
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('=') + 1);
    bool replaced = false;
    for (const std::string& x : o.env) replaced = replaced || x.rfind(name, 0) == 0;
    if (!replaced) env_s.push_back(entry);
  }
  env_s.insert(env_s.end(), o.env.begin(), o.env.end());
  std::vector<char*> envp;
  envp.reserve(env_s.size() + 1);
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  if (o.stderr_terminal) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    char name[128];
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0 || ::ptsname_r(master_, name, sizeof name) != 0) {
      ADD_FAILURE() << "cannot open a pseudo-terminal: " << std::strerror(errno);
      return;
    }
    slave_ = ::open(name, O_RDWR | O_NOCTTY);  // kept open here too: reads never hit EIO early
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  const int out = ::open(o.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = o.stderr_terminal ? slave_ : ::open(o.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (out < 0 || err < 0 || in < 0) {
    ADD_FAILURE() << "cannot open the child's stdout/stderr";
    return;
  }
  start_ = now_seconds();
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (o.file_size_limit > 0) {
      ::signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
      const rlimit lim{o.file_size_limit, o.file_size_limit};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(out);
  if (!o.stderr_terminal) ::close(err);
  ::close(in);
  if (pid_ < 0) ADD_FAILURE() << "fork failed: " << std::strerror(errno);
}

Child::~Child() {
  if (pid_ > 0 && !reaped_) reap(true);
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

double Child::elapsed() const { return now_seconds() - start_; }

void Child::pump() {
  if (master_ < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master_, buf, sizeof buf);
    if (n <= 0) break;
    terminal_.append(buf, static_cast<std::size_t>(n));
  }
}

bool Child::run_until(double seconds) {
  for (;;) {
    pump();
    if (pid_ <= 0) return true;
    int status = 0;
    rusage ru{};
    const int r = ::wait4(pid_, &status, WNOHANG, &ru);
    if (r == pid_) {
      record_exit(status, ru.ru_maxrss);
      return true;
    }
    const double left = start_ + seconds - now_seconds();
    if (left <= 0.0) return false;
    // Short naps: the kill lands within about 0.2 ms of its time.
    if (master_ >= 0) {
      pollfd p{master_, POLLIN, 0};
      ::poll(&p, 1, 0);
    }
    const double nap = std::min(left, 0.0002);
    ::usleep(static_cast<useconds_t>(nap * 1e6) + 1);
  }
}

ChildExit Child::reap(bool kill_first) {
  if (reaped_ || pid_ <= 0) return exit_;
  if (kill_first) ::kill(pid_, SIGKILL);
  int status = 0;
  rusage ru{};
  while (::wait4(pid_, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  record_exit(status, ru.ru_maxrss);
  return exit_;
}

void Child::record_exit(int status, long max_rss_kib) {
  reaped_ = true;
  exit_.exited = WIFEXITED(status);
  exit_.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  exit_.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  exit_.max_rss_kib = max_rss_kib;
  pump();
}

ChildExit Child::kill_and_wait() { return reap(true); }

ChildExit Child::wait() {
  if (master_ < 0) return reap(false);
  while (!reaped_) {
    pollfd p{master_, POLLIN, 0};
    ::poll(&p, 1, 5);  // drain the terminal so the child never blocks on it
    run_until(0.0);
  }
  return exit_;
}

}  // namespace overcast::clitest
