// Scratch folders of the tests that write files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace overcast::test {

/// A fresh empty folder <system temp>/overcast_<name>_<pid>: what a previous run left there is
/// removed first, and the pid keeps concurrent runs apart.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("overcast_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace overcast::test
