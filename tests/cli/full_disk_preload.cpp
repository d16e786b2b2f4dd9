// LD_PRELOAD shim of the e2e tests: a full disk for the atomic writer's temporary files (names
// holding ".tmp."), without root or a small file system. Set in the child's environment:
//   OVERCAST_TEST_DISK_FREE=N     writes to temporary files succeed for N bytes in all, then the
//                                 write that crosses N is short (as on a disk that fills up) and
//                                 the next fails with ENOSPC;
//   OVERCAST_TEST_FSYNC_ERRNO=E   fsync() of a temporary file fails with errno E (e.g. 5 = EIO).
// Everything else goes to the C library unchanged.
#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

bool is_temp(int fd) {
  char link[64], path[4096];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = ::readlink(link, path, sizeof path - 1);
  if (n <= 0) return false;
  path[n] = '\0';
  return std::strstr(path, ".tmp.") != nullptr;
}

std::uint64_t g_written = 0;  // to temporary files, this process

}  // namespace

extern "C" ssize_t write(int fd, const void* buf, size_t count) {
  using WriteFn = ssize_t (*)(int, const void*, size_t);
  static const auto real = reinterpret_cast<WriteFn>(::dlsym(RTLD_NEXT, "write"));
  const char* free_text = std::getenv("OVERCAST_TEST_DISK_FREE");
  if (free_text != nullptr && count > 0 && is_temp(fd)) {
    const std::uint64_t free_bytes = std::strtoull(free_text, nullptr, 10);
    if (g_written >= free_bytes) {
      errno = ENOSPC;
      return -1;
    }
    if (g_written + count > free_bytes) count = static_cast<size_t>(free_bytes - g_written);
    const ssize_t n = real(fd, buf, count);
    if (n > 0) g_written += static_cast<std::uint64_t>(n);
    return n;
  }
  return real(fd, buf, count);
}

extern "C" int fsync(int fd) {
  using FsyncFn = int (*)(int);
  static const auto real = reinterpret_cast<FsyncFn>(::dlsym(RTLD_NEXT, "fsync"));
  const char* e = std::getenv("OVERCAST_TEST_FSYNC_ERRNO");
  if (e != nullptr && is_temp(fd)) {
    errno = static_cast<int>(std::strtol(e, nullptr, 10));  // the test sets a valid errno number
    return -1;
  }
  return real(fd);
}
