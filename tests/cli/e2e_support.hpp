// Helpers of the end-to-end CLI tests: run the built binary, scratch folders, fixture bakes
// built by hand (not by the code under test).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <overcast/format/lighting.hpp>

namespace overcast::clitest {

/// What a run of the tool left: its exit code, stdout, stderr, peak memory.
struct RunResult {
  int exit_code = -1;  ///< the exit status; 128 + the signal when it was killed
  std::string out;
  std::string err;
  long max_rss_kib = 0;  ///< the command's peak resident set (wait4's rusage, KiB)
  nlohmann::json json() const;  ///< stdout parsed; a test failure (and null) when it is not JSON
};

/// OVERCAST_BINARY_DIR/bin/overcast, the binary under test.
std::string overcast_binary();

/// The one way the tests run the tool to completion: stdin /dev/null, stdout and stderr
/// captured apart. `args` is a shell-quoted argument string (see quote()).
RunResult run_overcast(const std::string& args);
/// The same with the arguments as they are (no shell).
RunResult run_overcast_argv(const std::vector<std::string>& args);

/// A fresh, empty folder for one test (under the test temp dir, unique per process), ending in '/'.
std::string scratch_dir(const std::string& name);
void write_text(const std::string& path, const std::string& text);
std::string read_text(const std::string& path);
bool exists(const std::string& path);
std::uint64_t file_size(const std::string& path);

/// `cells` streaming cells along +x, cell i covering [i * pitch, i * pitch + 1] x [0,1] x [0,1],
/// each with `probes_per_cell` probes (SH: a constant sky of radiance 1, no occlusion unless
/// `occlusion`) and `meshes_per_cell` meshes of `vertices_per_mesh` vertices.
format::BakeData row_of_cells(std::uint32_t cells, float pitch, std::uint32_t probes_per_cell,
                              std::uint32_t meshes_per_cell, std::uint32_t vertices_per_mesh, bool occlusion);

/// Resident bytes of row_of_cells, from the record sizes of spec/budgets.md, with the runtime's
/// probe index (`index_bytes_per_probe` per probe of a resident cell) and atlas (`atlas_bytes`,
/// fixed).
struct RowBytes {
  std::uint64_t per_cell = 0;
  std::uint64_t fixed = 0;  ///< layout header + streaming index + atlas
  std::uint64_t total = 0;
};
RowBytes row_bytes(std::uint32_t cells, std::uint32_t probes_per_cell, std::uint32_t meshes_per_cell,
                   std::uint32_t vertices_per_mesh, bool occlusion, std::uint64_t index_bytes_per_probe = 0,
                   std::uint64_t atlas_bytes = 0);

std::string quote(const std::string& s);

/// How spawn_overcast starts the binary.
struct SpawnOptions {
  std::string stdout_path = "/dev/null";
  std::string stderr_path = "/dev/null";
  /// stderr on a pseudo-terminal instead (so the command draws its progress); read it with
  /// Child::pump.
  bool stderr_terminal = false;
  std::vector<std::string> env;     ///< extra NAME=VALUE entries
  std::uint64_t file_size_limit = 0;  ///< RLIMIT_FSIZE in bytes (0: none); SIGXFSZ is ignored
};

struct ChildExit {
  bool exited = false;  ///< exited on its own (else killed by `signal`)
  int code = -1;
  int signal = 0;
  long max_rss_kib = 0;  ///< its peak resident set (getrusage of the child, KiB)
};

/// The built overcast running as a child process (no shell in between).
class Child {
 public:
  Child(const std::vector<std::string>& args, const SpawnOptions& options);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  /// Reads its terminal until `seconds` after the start (returns early when it has exited:
  /// true then).
  bool run_until(double seconds);
  /// SIGKILL unless it has exited already, then waits; reads the rest of its terminal.
  ChildExit kill_and_wait();
  ChildExit wait();
  /// What it wrote to its terminal (stderr_terminal only).
  const std::string& terminal() const { return terminal_; }
  double elapsed() const;  ///< seconds since the start

 private:
  void pump();
  /// Records the reaped child's wait status and resource use in exit_, then reads what is left
  /// of its terminal output.
  void record_exit(int status, long max_rss_kib);
  ChildExit reap(bool kill_first);
  int pid_ = -1;
  int master_ = -1, slave_ = -1;
  double start_ = 0.0;
  bool reaped_ = false;
  ChildExit exit_;
  std::string terminal_;
};

/// Steady-clock seconds.
double now_seconds();

}  // namespace overcast::clitest
