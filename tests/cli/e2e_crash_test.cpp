// Crash consistency of `overcast bake` and `overcast convert`: SIGKILL at many moments of a run
// (fixed seed; times spread over the run, and aimed at the write window, which is measured with
// inotify on an uninterrupted run) leaves the destination either as it was (byte for byte: the old
// file, or no file) or the complete new file (byte-identical to an uninterrupted run, valid),
// never partial; the temporary files a kill leaves behind never break the next run. A full disk
// (an LD_PRELOAD shim failing write()/fsync() of the temporary file, and RLIMIT_FSIZE) leaves the
// destination untouched, no temporary file, exit 1 and a message naming the file and the error.
//
// Kills per phase are printed; the bake's phase at the kill is read from the progress it draws on
// its terminal (a pseudo-terminal here), the write phase from the temporary file being there.
#include <gtest/gtest.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "e2e_support.hpp"
#include <overcast/format/container.hpp>

namespace overcast::clitest {
namespace {

namespace fs = std::filesystem;

#ifdef OVERCAST_CRASH_LONG
constexpr int kBakeKills = 600;
constexpr int kConvertKills = 600;
#else
constexpr int kBakeKills = 100;
constexpr int kConvertKills = 100;
#endif

const std::string kSample = std::string(OVERCAST_SOURCE_DIR) + "/samples/box_on_ground.gltf";
// On the demo scene (`overcast demo`, 1221 vertices) about 0.2 s on two cores: 1805 probes,
// every phase, authoring sections (a 340 KB file, zstd level 19).
// The blend's occlusion fit: the default box fit costs 5.7x more and took this test from 52 s to
// 90 s in the default suite; what it tests, the atomic write of whatever the bake computed, is
// the same for both.
const std::vector<std::string> kBakeSettings = {"--spacing",        "1.5", "--rays",    "32", "--probe-rays-max",
                                                "64",               "--occlusion-rays", "32", "--bounces", "1",
                                                "--occlusion-model", "blend",
                                                "--keep-authoring", "--threads",        "2"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string shell_args(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += quote(a) + " ";
  return s;
}

/// The atomic writer's temporary files for `dest` (".NAME.tmp.XXXXXX" in its folder).
std::set<std::string> temp_files(const std::string& dest) {
  std::set<std::string> out;
  const fs::path d = fs::path(dest).parent_path();
  const std::string prefix = "." + fs::path(dest).filename().string() + ".tmp.";
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.insert(name);
  }
  return out;
}

/// Everything in dest's folder that is neither dest nor one of its temporary files.
std::vector<std::string> strangers(const std::string& dest) {
  std::vector<std::string> out;
  const std::string prefix = "." + fs::path(dest).filename().string() + ".tmp.";
  for (const auto& e : fs::directory_iterator(fs::path(dest).parent_path())) {
    const std::string name = e.path().filename().string();
    if (name != fs::path(dest).filename().string() && name.rfind(prefix, 0) != 0) out.push_back(name);
  }
  return out;
}

/// inotify on dest's folder: when dest's temporary file appears and when it is renamed onto dest
/// (seconds of the child's clock, stamped when poll() reads the event).
class WriteWatch {
 public:
  explicit WriteWatch(const std::string& dest) : name_(fs::path(dest).filename().string()) {
    fd_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    EXPECT_GE(fd_, 0);
    if (fd_ >= 0) ::inotify_add_watch(fd_, fs::path(dest).parent_path().c_str(), IN_CREATE | IN_MOVED_TO);
  }
  ~WriteWatch() {
    if (fd_ >= 0) ::close(fd_);
  }
  WriteWatch(const WriteWatch&) = delete;
  WriteWatch& operator=(const WriteWatch&) = delete;
  void poll(double t) {
    alignas(inotify_event) char buf[4096];
    for (;;) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      for (ssize_t off = 0; off < n;) {
        const auto* ev = reinterpret_cast<const inotify_event*>(buf + off);
        const std::string file = ev->len ? std::string(ev->name) : std::string();
        if ((ev->mask & IN_CREATE) && file.rfind("." + name_ + ".tmp.", 0) == 0 && created < 0) created = t;
        if ((ev->mask & IN_MOVED_TO) && file == name_ && renamed < 0) renamed = t;
        off += static_cast<ssize_t>(sizeof(inotify_event) + ev->len);
      }
    }
  }
  double created = -1.0, renamed = -1.0;

 private:
  std::string name_;
  int fd_ = -1;
};

/// When an uninterrupted run creates its temporary file, renames it onto dest and exits
/// (seconds after the start; medians of three runs).
struct Timeline {
  double created = 0.0, renamed = 0.0, exited = 0.0;
};

Timeline measure(const std::vector<std::string>& args, const std::string& dest) {
  std::vector<double> c, r, x;
  for (int run = 0; run < 3; ++run) {
    fs::remove(dest);
    WriteWatch watch(dest);
    SpawnOptions o;
    o.stderr_terminal = true;
    Child child(args, o);
    while (!child.run_until(child.elapsed() + 0.0001)) watch.poll(child.elapsed());
    const double exited = child.elapsed();
    watch.poll(exited);
    const ChildExit e = child.wait();
    EXPECT_TRUE(e.exited && e.code == 0) << child.terminal();
    EXPECT_GT(watch.created, 0.0);
    EXPECT_GE(watch.renamed, watch.created);
    c.push_back(watch.created);
    r.push_back(watch.renamed);
    x.push_back(exited);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  return {median(c), median(r), median(x)};
}

/// The bake's phase at the moment of a kill, from what it drew on its terminal: the last progress
/// line names the phase it was in, or (at 100%) the phase that had just ended.
std::string bake_phase(const std::string& terminal) {
  static const std::vector<std::string> order = {"probes", "occlusion", "vertices", "mesh tests"};
  if (terminal.find("estimate:") == std::string::npos) return "1 load, BVH, calibration";
  std::string last;
  std::size_t pos = 0;
  while (pos < terminal.size()) {
    std::size_t next = terminal.find("\r\033[K", pos);
    if (next == std::string::npos) next = terminal.size();
    std::string seg = terminal.substr(pos, next - pos);
    if (!seg.empty() && seg.find('%') != std::string::npos) last = seg;
    pos = next + 4;
  }
  if (last.empty()) return "2 probes";
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (last.rfind(order[k] + " ", 0) != 0) continue;
    const bool ended = last.find("100.0%") != std::string::npos;
    if (!ended) return std::to_string(k + 2) + " " + order[k];
    return k + 1 < order.size() ? std::to_string(k + 3) + " " + order[k + 1] : "6 assemble, serialise";
  }
  return "? " + last;
}

struct KillPlan {
  std::string what;                  // "bake", "convert"
  std::vector<std::string> args;     // writing to dest
  std::string dest;
  std::string expected;              // bytes of an uninterrupted run
  std::string old;                   // bytes of the file that is there before (some kills: none)
  bool terminal_phases = false;      // classify by the bake's progress
  int kills = 0;
};

/// Kills `plan.kills` runs at seeded moments and checks every outcome; counts kills per phase.
void kill_runs(const KillPlan& plan, std::map<std::string, int>& phases) {
  const Timeline tl = measure(plan.args, plan.dest);
  std::printf("%s: temporary file at %.4f s, renamed at %.4f s, exit at %.4f s\n", plan.what.c_str(), tl.created,
              tl.renamed, tl.exited);
  std::mt19937_64 rng(20240601);
  auto uniform = [&](double a, double b) {
    return a + (b - a) * static_cast<double>(rng() >> 11) / static_cast<double>(std::uint64_t{1} << 53);
  };
  int write_kills = 0;
  const int max_runs = plan.kills + 100;  // extra write-window kills if none landed there
  for (int i = 0; i < max_runs; ++i) {
    if (i >= plan.kills && write_kills > 0) break;
    // Kill moments: half uniform over the whole run; a third in the write window, a random delay
    // after the temporary file appears (seen by inotify: the window is well under a millisecond,
    // too short to aim at by the clock); the rest a random delay after the rename.
    const int k = i >= plan.kills ? 3 : i % 6;
    const double write_window = std::max(tl.renamed - tl.created, 0.0001);
    const double at = k < 3 ? uniform(0.0, tl.exited * 1.05) : 0.0;
    const double delay = k < 3 ? 0.0 : k < 5 ? uniform(0.0, 1.2 * write_window) : uniform(0.0, tl.exited - tl.renamed + 0.001);
    const bool had_old = i % 4 != 0;
    fs::remove(plan.dest);
    if (had_old) write_text(plan.dest, plan.old);
    const std::set<std::string> temps_before = temp_files(plan.dest);

    WriteWatch watch(plan.dest);
    SpawnOptions o;
    o.stderr_terminal = plan.terminal_phases;
    Child child(plan.args, o);
    bool finished = false;
    if (k < 3) {
      finished = child.run_until(at);
    } else {
      double event = -1.0;
      while (event < 0.0 && !finished) {
        finished = child.run_until(child.elapsed() + 0.00005);
        watch.poll(child.elapsed());
        event = k < 5 ? watch.created : watch.renamed;
      }
      if (!finished) finished = child.run_until(event + delay);
    }
    const double killed_at = child.elapsed();
    const ChildExit e = child.kill_and_wait();

    const std::set<std::string> temps_after = temp_files(plan.dest);
    const bool new_temp = temps_after.size() > temps_before.size();
    const bool present = exists(plan.dest);
    const std::string now = present ? read_text(plan.dest) : std::string();
    const bool is_new = present && now == plan.expected;
    const bool is_old = had_old ? present && now == plan.old : !present;
    ASSERT_TRUE(is_new || is_old) << plan.what << " kill " << i << " at " << killed_at << " s: destination "
                                  << (present ? "holds " + std::to_string(now.size()) + " bytes, neither old nor new"
                                              : "vanished");
    EXPECT_TRUE(strangers(plan.dest).empty()) << plan.what << " kill " << i;
    if (is_new) {
      EXPECT_TRUE(format::validate_file(plan.dest).valid) << plan.what << " kill " << i;
    }
    if (finished) {
      EXPECT_TRUE(e.exited && e.code == 0) << plan.what << " kill " << i << ": exit " << e.code;
      EXPECT_TRUE(is_new);
    }

    std::string phase;
    if (finished) phase = "9 finished before the kill";
    else if (is_new) phase = "8 after the rename";
    else if (new_temp) phase = "7 write (temporary file, not renamed)";
    else if (plan.terminal_phases) phase = bake_phase(child.terminal());
    else phase = "1 read, encode, serialise";
    if (new_temp && !is_new && !finished) ++write_kills;
    ++phases[phase];

    // The next run, with whatever the kills left behind, succeeds with the right bytes.
    {
      const RunResult r = run_overcast(shell_args(plan.args));
      ASSERT_EQ(r.exit_code, 0) << plan.what << " after kill " << i << ": " << r.err;
      ASSERT_TRUE(read_text(plan.dest) == plan.expected) << plan.what << " after kill " << i << ": wrong bytes";
      EXPECT_EQ(temp_files(plan.dest), temps_after) << "the next run left a temporary file of its own";
    }
  }
  EXPECT_GT(write_kills, 0) << plan.what << ": no kill landed in the write window";
  int total = 0;
  std::printf("%s: kills per phase (%zu temporary files left behind, all harmless):\n", plan.what.c_str(),
              temp_files(plan.dest).size());
  for (const auto& [p, n] : phases) {
    std::printf("  %-40s %4d\n", p.c_str() + 2, n);
    total += n;
  }
  std::printf("  %-40s %4d\n", "total", total);
  EXPECT_GE(total, plan.kills);
}

class CliCrashE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(scratch_dir("crash"));
    fs::create_directories(*dir_ + "ref");
    fs::create_directories(*dir_ + "kill/bake");
    fs::create_directories(*dir_ + "kill/convert");
    const RunResult demo = run_overcast("demo --out " + quote(*dir_ + "demo") + " --no-render");
    ASSERT_EQ(demo.exit_code, 0) << demo.err;
    scene_ = new std::string(*dir_ + "demo/demo_scene.gltf");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    dir_ = scene_ = nullptr;
  }
  static std::string bake_to(const std::string& out, const std::vector<std::string>& extra = {}) {
    const RunResult r = run_overcast(shell_args(cat(cat({"bake", *scene_, "-o", out}, kBakeSettings), extra)));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_text(out);
  }
  static std::string* dir_;
  static std::string* scene_;
};
std::string* CliCrashE2E::dir_ = nullptr;
std::string* CliCrashE2E::scene_ = nullptr;

// The long build's tests need names of their own: CTest labels tests by name.
#ifdef OVERCAST_CRASH_LONG
class CliCrashLongE2E : public CliCrashE2E {};
#define CRASH_SUITE CliCrashLongE2E
#else
#define CRASH_SUITE CliCrashE2E
#endif

TEST_F(CRASH_SUITE, KilledBakeLeavesOldOrCompleteNewFile) {
  const std::string expected = bake_to(*dir_ + "ref/new.ovc");
  ASSERT_TRUE(bake_to(*dir_ + "ref/again.ovc") == expected) << "the bake must be deterministic for this test";
  const std::string old = bake_to(*dir_ + "ref/old.ovc", {"--seed", "2"});
  ASSERT_TRUE(old != expected);
  KillPlan plan;
  plan.what = "bake";
  plan.dest = *dir_ + "kill/bake/level.ovc";
  plan.args = cat({"bake", *scene_, "-o", plan.dest}, kBakeSettings);
  plan.expected = expected;
  plan.old = old;
  plan.terminal_phases = true;
  plan.kills = kBakeKills;
  std::map<std::string, int> phases;
  kill_runs(plan, phases);
  // The kills reached the tracing phases, not only the start and the end.
  int tracing = 0;
  for (const auto& [p, n] : phases) tracing += (p[0] >= '2' && p[0] <= '5') ? n : 0;
  EXPECT_GT(tracing, 0);
}

TEST_F(CRASH_SUITE, KilledConvertLeavesOldOrCompleteNewFile) {
  // An authoring bake to re-encode: 4.5k probes, a 230 KB shipping file.
  const std::string input = *dir_ + "ref/authoring.ovc";
  const RunResult b = run_overcast("bake " + quote(kSample) + " -o " + quote(input) +
                                   " --spacing 0.75 --rays 8 --occlusion-rays 16 --bounces 0 --probe-rays-max 8 "
                                   "--keep-authoring --threads 2");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto convert_to = [&](const std::string& out, const std::string& extra) {
    const RunResult r = run_overcast("convert " + quote(input) + " -o " + quote(out) + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_text(out);
  };
  const std::string expected = convert_to(*dir_ + "ref/shipping.ovc", "");
  ASSERT_TRUE(convert_to(*dir_ + "ref/shipping2.ovc", "") == expected) << "convert must be deterministic for this test";
  const std::string old = convert_to(*dir_ + "ref/old.ovc", " --format-version 1.0");
  ASSERT_TRUE(old != expected);
  KillPlan plan;
  plan.what = "convert";
  plan.dest = *dir_ + "kill/convert/shipping.ovc";
  plan.args = {"convert", input, "-o", plan.dest};
  plan.expected = expected;
  plan.old = old;
  plan.kills = kConvertKills;
  std::map<std::string, int> phases;
  kill_runs(plan, phases);
}

#ifndef OVERCAST_CRASH_LONG

/// A run that must fail to write: exit 1, a message naming dest and `error`, dest as it was,
/// no temporary file.
void expect_write_failure(const std::vector<std::string>& args, const std::string& dest, const std::string& old,
                          const SpawnOptions& base, const std::string& error, const std::string& what) {
  write_text(dest, old);
  SpawnOptions o = base;
  o.stderr_path = dest + ".stderr";
  Child child(args, o);
  const ChildExit e = child.wait();
  const std::string err = read_text(o.stderr_path);
  fs::remove(o.stderr_path);
  EXPECT_TRUE(e.exited) << what;
  EXPECT_EQ(e.code, 1) << what << ": " << err;
  EXPECT_NE(err.find(dest), std::string::npos) << what << ": " << err;
  EXPECT_NE(err.find(error), std::string::npos) << what << ": " << err;
  EXPECT_EQ(err.find("internal error"), std::string::npos) << what << ": " << err;
  EXPECT_TRUE(read_text(dest) == old) << what << ": the destination changed";
  EXPECT_TRUE(temp_files(dest).empty()) << what << ": a temporary file was left behind";
  EXPECT_TRUE(strangers(dest).empty()) << what;
}

TEST_F(CliCrashE2E, FullDiskLeavesTheDestinationUntouched) {
  const std::string old = bake_to(*dir_ + "ref/disk_old.ovc", {"--seed", "3"});
  const std::string out = *dir_ + "disk/";
  fs::create_directories(out + "bake");
  fs::create_directories(out + "convert");
  std::string asan = "verify_asan_link_order=0";  // the shim comes before an ASan runtime
  if (const char* a = std::getenv("ASAN_OPTIONS")) asan = std::string(a) + ":" + asan;
  const std::string preload = std::string("LD_PRELOAD=") + OVERCAST_FULL_DISK_PRELOAD;
  const std::vector<std::string> bake = cat({"bake", *scene_, "-o", out + "bake/level.ovc"}, kBakeSettings);
  const std::vector<std::string> convert = {"convert", *dir_ + "ref/disk_old.ovc", "-o", out + "convert/shipping.ovc"};

  // The shim works: with room enough the same runs succeed through it.
  {
    SpawnOptions o;
    o.env = {preload, "ASAN_OPTIONS=" + asan, "OVERCAST_TEST_DISK_FREE=100000000"};
    Child child(bake, o);
    const ChildExit e = child.wait();
    EXPECT_TRUE(e.exited && e.code == 0);
    EXPECT_TRUE(format::validate_file(out + "bake/level.ovc").valid);
    fs::remove(out + "bake/level.ovc");
  }
  for (const auto& [args, dest] : {std::pair{bake, out + "bake/level.ovc"}, std::pair{convert, out + "convert/shipping.ovc"}}) {
    const std::string what = args[0];
    for (const char* free_bytes : {"0", "1000", "100000"}) {  // the first write, a short write, a later chunk
      SpawnOptions o;
      o.env = {preload, "ASAN_OPTIONS=" + asan, std::string("OVERCAST_TEST_DISK_FREE=") + free_bytes};
      expect_write_failure(args, dest, old, o, "No space left on device", what + " with " + free_bytes + " bytes free");
    }
    SpawnOptions fsync_fails;
    fsync_fails.env = {preload, "ASAN_OPTIONS=" + asan, "OVERCAST_TEST_FSYNC_ERRNO=28"};  // ENOSPC at fsync (NFS, quotas)
    expect_write_failure(args, dest, old, fsync_fails, "cannot fsync", what + " failing fsync");
    // No injection: the kernel refuses to grow files past RLIMIT_FSIZE (EFBIG).
    SpawnOptions limit;
    limit.file_size_limit = std::uint64_t{64} * 1024;
    expect_write_failure(args, dest, old, limit, "File too large", what + " under RLIMIT_FSIZE");
    // And with the disk back, the same command writes the file.
    const RunResult r = run_overcast(shell_args(args));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(read_text(dest) != old);
    EXPECT_TRUE(format::validate_file(dest).valid);
  }
  // Rendered images go through the same atomic writer (encoded in memory first).
  for (const char* image : {"view.exr", "view.png"}) {
    fs::create_directories(out + "render_" + image);  // one folder each: nothing else beside dest
    const std::string dest = out + "render_" + image + "/" + image;
    const std::vector<std::string> render = {"render", *dir_ + "ref/disk_old.ovc", "--scene", *scene_, "-o", dest,
                                             "--backend", "cpu", "--size", "160x120"};
    for (const char* free_bytes : {"0", "512"}) {  // the first write, a short write (either image is larger)
      SpawnOptions o;
      o.env = {preload, "ASAN_OPTIONS=" + asan, std::string("OVERCAST_TEST_DISK_FREE=") + free_bytes};
      expect_write_failure(render, dest, old, o, "No space left on device", std::string(image) + " with " + free_bytes + " bytes free");
    }
    SpawnOptions fsync_fails;
    fsync_fails.env = {preload, "ASAN_OPTIONS=" + asan, "OVERCAST_TEST_FSYNC_ERRNO=28"};
    expect_write_failure(render, dest, old, fsync_fails, "cannot fsync", std::string(image) + " failing fsync");
    const RunResult r = run_overcast(shell_args(render));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(read_text(dest) != old);
    EXPECT_GT(fs::file_size(dest), 100u);
  }
}

#endif  // OVERCAST_CRASH_LONG

}  // namespace
}  // namespace overcast::clitest
